/* Minimal RINEX 3 observation reader: see rinex_obs.h for what it does not do. */
#include "rinex_obs.h"

#include <stdlib.h>
#include <string.h>

enum { OBS_C = 0, OBS_L = 1, OBS_D = 2, OBS_S = 3 };

static int system_index(char c) {
  switch (c) {
    case 'G':
      return 0;
    case 'R':
      return 1;
    case 'E':
      return 2;
    case 'C':
      return 3;
    case 'J':
      return 4;
    case 'S':
      return 5;
    default:
      return -1;
  }
}

/* Value of the field [start, start+len) of line, or 0 when blank or beyond the end. */
static double field(const char* line, size_t start, size_t len) {
  char buf[32];
  size_t n = strlen(line);
  if (start >= n) return 0.0;
  if (start + len > n) len = n - start;
  if (len >= sizeof buf) len = sizeof buf - 1;
  memcpy(buf, line + start, len);
  buf[len] = '\0';
  char* end = NULL;
  double v = strtod(buf, &end);
  return end == buf ? 0.0 : v;
}

static int label_is(const char* line, const char* label) {
  return strlen(line) > 60 && strncmp(line + 60, label, strlen(label)) == 0;
}

static void chomp(char* line) {
  size_t n = strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r')) line[--n] = '\0';
}

/* days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil) */
static long days_from_civil(long y, long m, long d) {
  y -= m <= 2;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const long yoe = y - era * 400;
  const long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

int rnx_open(struct rnx_reader* r, const char* path) {
  memset(r, 0, sizeof *r);
  for (int s = 0; s < 6; ++s)
    for (int k = 0; k < 4; ++k) r->col[s][k] = -1;
  r->f = fopen(path, "r");
  if (!r->f) {
    perror(path);
    return -1;
  }
  char line[4096];
  char types[6][64][4];
  int cur_sys = -1;
  int version_ok = 0;
  while (fgets(line, sizeof line, r->f)) {
    ++r->line;
    chomp(line);
    if (label_is(line, "RINEX VERSION / TYPE")) {
      double v = field(line, 0, 9);
      if (v < 3.0 || v >= 4.0) {
        fprintf(stderr, "%s: RINEX version %.2f, only RINEX 3 is supported\n", path, v);
        return -1;
      }
      version_ok = 1;
    } else if (label_is(line, "SYS / # / OBS TYPES")) {
      if (line[0] != ' ') {
        cur_sys = system_index(line[0]);
        if (cur_sys >= 0) r->ntypes[cur_sys] = 0;
      }
      if (cur_sys < 0) continue;
      for (int i = 0; i < 13; ++i) {
        size_t at = 7u + 4u * (size_t)i;
        if (at + 3 > strlen(line) || line[at] == ' ' || r->ntypes[cur_sys] >= 64) break;
        memcpy(types[cur_sys][r->ntypes[cur_sys]], line + at, 3);
        types[cur_sys][r->ntypes[cur_sys]][3] = '\0';
        ++r->ntypes[cur_sys];
      }
    } else if (label_is(line, "GLONASS SLOT / FRQ #")) {
      for (int i = 0; i < 8; ++i) {
        size_t at = 4u + 7u * (size_t)i;
        if (at + 6 > strlen(line) || line[at] != 'R') break;
        int slot = (int)field(line, at + 1, 2);
        int k = (int)field(line, at + 3, 3);
        if (slot >= 1 && slot < 64) r->glo_k[slot] = (signed char)k;
      }
    } else if (label_is(line, "END OF HEADER")) {
      if (!version_ok) {
        fprintf(stderr, "%s: no RINEX VERSION / TYPE line\n", path);
        return -1;
      }
      /* choose the primary signal per system */
      for (int s = 0; s < 6; ++s) {
        const char* cands[2] = {"C1C", NULL};
        if (s == 3) {
          cands[0] = "C2I";
          cands[1] = "C1I";
        }
        int c = -1;
        for (int i = 0; i < r->ntypes[s] && c < 0; ++i)
          for (int k = 0; k < 2 && cands[k]; ++k)
            if (strcmp(types[s][i], cands[k]) == 0) c = i;
        if (c < 0) continue;
        r->col[s][OBS_C] = c;
        const char letters[3] = {'L', 'D', 'S'};
        for (int k = 0; k < 3; ++k)
          for (int i = 0; i < r->ntypes[s]; ++i)
            if (types[s][i][0] == letters[k] && types[s][i][1] == types[s][c][1] &&
                types[s][i][2] == types[s][c][2]) {
              r->col[s][k + 1] = i;
              break;
            }
      }
      return 0;
    }
  }
  fprintf(stderr, "%s: no END OF HEADER\n", path);
  return -1;
}

int rnx_next(struct rnx_reader* r, struct rnx_epoch* e) {
  char line[4096];
  for (;;) {
    if (!fgets(line, sizeof line, r->f)) return 0;
    ++r->line;
    chomp(line);
    if (line[0] != '>') continue; /* tolerate stray lines between epochs */
    int y, mo, d, h, mi, flag, n;
    double sec;
    if (sscanf(line + 1, "%d %d %d %d %d %lf %d %d", &y, &mo, &d, &h, &mi, &sec, &flag, &n) != 8) {
      fprintf(stderr, "line %ld: bad epoch line\n", r->line);
      return -1;
    }
    if (flag > 1) { /* events and special records: skip them */
      for (int i = 0; i < n; ++i)
        if (!fgets(line, sizeof line, r->f)) return 0;
      r->line += n;
      continue;
    }
    const long days = days_from_civil(y, mo, d) - days_from_civil(1980, 1, 6);
    e->gps_week = (int32_t)(days / 7);
    e->gps_tow_s = (double)(days % 7) * 86400.0 + (double)h * 3600.0 + (double)mi * 60.0 + sec;
    e->nsats = 0;
    for (int i = 0; i < n; ++i) {
      if (!fgets(line, sizeof line, r->f)) return 0;
      ++r->line;
      chomp(line);
      const int s = system_index(line[0]);
      if (s < 0 || r->col[s][OBS_C] < 0 || e->nsats >= RNX_MAX_SATS) continue;
      const int prn = (int)field(line, 1, 2);
      if (prn < 1 || prn > 255) continue;
      struct rnx_sat* o = &e->sats[e->nsats];
      memset(o, 0, sizeof *o);
      o->system = (uint8_t)s;
      o->prn = (uint8_t)prn;
      const size_t c = 3u + 16u * (size_t)r->col[s][OBS_C];
      o->pseudorange_m = field(line, c, 14);
      if (o->pseudorange_m == 0.0) continue; /* no range on the primary signal */
      if (r->col[s][OBS_L] >= 0) {
        const size_t l = 3u + 16u * (size_t)r->col[s][OBS_L];
        o->carrier_cycles = field(line, l, 14);
        if (strlen(line) > l + 14 && line[l + 14] != ' ') o->lli = (uint8_t)(line[l + 14] - '0');
      }
      if (r->col[s][OBS_D] >= 0) o->doppler_hz = field(line, 3u + 16u * (size_t)r->col[s][OBS_D], 14);
      if (r->col[s][OBS_S] >= 0) o->cn0_dbhz = (float)field(line, 3u + 16u * (size_t)r->col[s][OBS_S], 14);
      if (s == 1 && prn < 64) o->glonass_channel = r->glo_k[prn];
      ++e->nsats;
    }
    return 1;
  }
}

void rnx_close(struct rnx_reader* r) {
  if (r->f) fclose(r->f);
  r->f = NULL;
}
