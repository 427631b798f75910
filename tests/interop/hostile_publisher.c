/* Hostile-input test tool: a Cyclone DDS participant (types from idlc, same IDL as the server) that
 * publishes hand-made urbantoll::dds::GnssEpoch samples on "urbantoll/GnssEpoch" (reliable,
 * keep-all, volatile, XCDR1: the conventions of cyclone_publisher.c), each mode one kind of abuse a
 * vehicle or a second participant could commit. It waits for a matched epoch reader, publishes,
 * waits for the samples to be acknowledged (dds_wait_for_acks), and optionally reads
 * urbantoll/PositionFix for the ids it used and prints what came back. Driven by
 * tests/cli/e2e_hostile.sh.
 *
 * Real observation epochs come from --rinex (the Hong Kong 2019 drive, GPS + BeiDou); epoch
 * numbers (--first, --epoch) count from 1 in the file. Modes:
 *   future-vehicle  a new id (--vehicle) sends --count (3) epochs from --first, epoch k (1-based)
 *                   shifted k x --shift (86000) s ahead: each one a day ahead of the one before it
 *                   (week / time of week carried over the week rollover)
 *   max-seq         one sample under --vehicle with sequence number 2^64-1 carrying epoch --epoch
 *   seq-restart     --count N epochs from --first with seq 1..N, then the next N with seq 1..N
 *   forged-positions  --count epochs (times of the drive from --first) with 8 GPS satellites
 *                   (has_sat_position, corrected) on a 26 560 km sphere at spread azimuths and
 *                   elevations seen from --target lat,lon,h; pseudorange = geometric range +
 *                   --bias metres; positions given in the emission-time frame as the server expects
 *   bad-stamp       gps_week -1 with stamp_s = gps_tow_s = -1e9 (id <prefix>neg), then 1e15
 *                   (<prefix>big), --count epochs each
 *   bad-week        week 0, 10000 and the real week + 520 (ids <prefix>w0, <prefix>w10000,
 *                   <prefix>w520), --count epochs each
 *   evil-ids        ids "veh\nINFO forged line" and "\x1b[31mred\x1b[0m", --count epochs each,
 *                   --gap seconds apart (the server logs a rejection reason at most once a second)
 *   many-ids        --count N ids <prefix>NNNNNNN, one real epoch each, --rate samples/s, in
 *                   batches of --batch that are acknowledged before the next
 *   plain           a well-behaved vehicle: --count epochs from --first, seq = epoch number
 * Output (stdout): "hostile: mode M published P samples (I ids) in T s, acked yes|no" and, with
 * --fixes S > 0, "hostile: fixes F none=.. unchecked=.. valid=.. excluded=.. failed=.. rejected=..
 * other=.." (fixes of the ids this run used, waited for until every sample has one or S seconds
 * passed), plus one "fix ..." line per fix with --print-fixes (ids printed with \xNN escapes).
 * Exit status: 0 published and acknowledged, 1 not acknowledged, 2 usage, 3 error, 4 no match. */
#define _POSIX_C_SOURCE 200809L
#include <dds/dds.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "clock_util.h"
#include "rinex_obs.h"
#include "urbantoll.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void usage(void) {
  fprintf(stderr,
          "usage: hostile_publisher --mode MODE --rinex FILE [--domain D] [--vehicle ID] [--prefix P]\n"
          "         [--count N] [--first K] [--epoch K] [--shift S] [--target LAT,LON,H] [--bias M]\n"
          "         [--rate SAMPLES_PER_S] [--batch B] [--gap S] [--partition NAME] [--match-timeout S]\n"
          "         [--ack-timeout S] [--fixes S] [--print-fixes]\n"
          "modes: future-vehicle max-seq seq-restart forged-positions bad-stamp bad-week evil-ids\n"
          "       many-ids plain\n");
  exit(2);
}

static void check(dds_return_t rc, const char* what) {
  if (rc < 0) {
    fprintf(stderr, "hostile_publisher: %s: %s\n", what, dds_strretcode(-rc));
    exit(3);
  }
}

/* An id printed with control and non-ASCII bytes as \xNN (the tool's own output stays one line). */
static void print_id(FILE* f, const char* id) {
  for (const unsigned char* p = (const unsigned char*)id; *p; ++p) {
    if (*p < 0x20 || *p >= 0x7f || *p == '\\')
      fprintf(f, "\\x%02x", *p);
    else
      fputc(*p, f);
  }
}

/* ---- fixes coming back ---- */

enum { MAX_LISTED_IDS = 16 };

struct fix_state {
  const char* ids[MAX_LISTED_IDS]; /* the ids used, or */
  unsigned nids;
  const char* prefix; /* many-ids: any id with this prefix */
  uint64_t fixes;
  uint64_t status_count[7]; /* 0..5, 6 = other */
  int print;
};

static int is_ours(const struct fix_state* st, const char* id) {
  if (st->prefix) return strncmp(id, st->prefix, strlen(st->prefix)) == 0;
  for (unsigned i = 0; i < st->nids; ++i)
    if (strcmp(id, st->ids[i]) == 0) return 1;
  return 0;
}

static void take_fixes(dds_entity_t reader, struct fix_state* st) {
  enum { BATCH = 256 };
  void* samples[BATCH] = {NULL};
  dds_sample_info_t infos[BATCH];
  if (reader <= 0) return;
  for (;;) {
    dds_return_t n = dds_take(reader, samples, infos, BATCH, BATCH);
    check(n, "dds_take");
    if (n == 0) break;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const urbantoll_dds_PositionFix* f = samples[i];
      if (!is_ours(st, f->vehicle_id)) continue;
      ++st->fixes;
      ++st->status_count[f->status <= 5 ? f->status : 6];
      if (st->print) {
        printf("fix ");
        print_id(stdout, f->vehicle_id);
        printf(" seq=%llu week=%d tow=%.3f status=%u mode=%u lat=%.7f lon=%.7f h=%.2f used=%u in=%u\n",
               (unsigned long long)f->sequence_number, (int)f->gps_week, f->gps_tow_s, f->status, f->mode,
               f->lat_deg, f->lon_deg, f->height_m, f->satellites_used, f->satellites_in);
      }
    }
    dds_return_loan(reader, samples, n);
  }
}

/* ---- sample building ---- */

static urbantoll_dds_SatObs g_sats[RNX_MAX_SATS];

static void sample_from_epoch(urbantoll_dds_GnssEpoch* s, const char* id, uint64_t seq,
                              const struct rnx_epoch* e) {
  memset(s, 0, sizeof *s);
  memset(g_sats, 0, sizeof g_sats);
  snprintf(s->vehicle_id, sizeof s->vehicle_id, "%s", id);
  s->sequence_number = seq;
  s->gps_week = e->gps_week;
  s->gps_tow_s = e->gps_tow_s;
  s->stamp_s = e->gps_tow_s;
  s->sent_time_s = now_s(CLOCK_REALTIME);
  s->sats._buffer = g_sats;
  s->sats._maximum = RNX_MAX_SATS;
  s->sats._release = false;
  s->sats._length = e->nsats;
  for (unsigned j = 0; j < e->nsats; ++j) {
    g_sats[j].system = e->sats[j].system;
    g_sats[j].prn = e->sats[j].prn;
    g_sats[j].pseudorange_m = e->sats[j].pseudorange_m;
    g_sats[j].carrier_cycles = e->sats[j].carrier_cycles;
    g_sats[j].doppler_hz = e->sats[j].doppler_hz;
    g_sats[j].cn0_dbhz = e->sats[j].cn0_dbhz;
    g_sats[j].lli = e->sats[j].lli;
    g_sats[j].glonass_channel = (char)e->sats[j].glonass_channel;
  }
  s->odom.valid = false;
}

/* Moves a (week, time of week) pair by dt seconds, carrying over week boundaries. */
static void shift_time(int32_t* week, double* tow, double dt) {
  double t = *tow + dt;
  const double w = floor(t / 604800.0);
  t -= w * 604800.0;
  *week += (int32_t)w;
  *tow = t;
}

/* WGS84 geodetic (deg, deg, m) to ECEF (m). */
static void geodetic_to_ecef(double lat_deg, double lon_deg, double h, double out[3]) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double lat = lat_deg * M_PI / 180.0, lon = lon_deg * M_PI / 180.0;
  const double n = a / sqrt(1.0 - e2 * sin(lat) * sin(lat));
  out[0] = (n + h) * cos(lat) * cos(lon);
  out[1] = (n + h) * cos(lat) * sin(lon);
  out[2] = (n * (1.0 - e2) + h) * sin(lat);
}

/* Eight GPS satellites seen from the target at these elevations / azimuths (deg). */
static const double k_forged_el[8] = {25, 25, 25, 25, 55, 55, 55, 85};
static const double k_forged_az[8] = {0, 90, 180, 270, 45, 165, 285, 120};
/* PRNs with a broadcast ephemeris in hksc1180.19n around the drive (12:44-13:14 GPST). */
static const unsigned char k_forged_prn[8] = {1, 2, 5, 6, 12, 13, 17, 19};

static void forged_sample(urbantoll_dds_GnssEpoch* s, const char* id, uint64_t seq, const struct rnx_epoch* e,
                          const double target[3], double lat_deg, double lon_deg, double bias_m) {
  sample_from_epoch(s, id, seq, e);
  const double c = 299792458.0, omega_e = 7.2921151467e-5;
  const double orbit_r = 26560e3;
  const double lat = lat_deg * M_PI / 180.0, lon = lon_deg * M_PI / 180.0;
  const double sl = sin(lat), cl = cos(lat), so = sin(lon), co = cos(lon);
  s->sats._length = 8;
  for (unsigned j = 0; j < 8; ++j) {
    const double el = k_forged_el[j] * M_PI / 180.0, az = k_forged_az[j] * M_PI / 180.0;
    const double east = cos(el) * sin(az), north = cos(el) * cos(az), up = sin(el);
    const double u[3] = {-so * east - sl * co * north + cl * co * up,
                         co * east - sl * so * north + cl * so * up, cl * north + sl * up};
    /* |target + d u| = orbit_r */
    const double pu = target[0] * u[0] + target[1] * u[1] + target[2] * u[2];
    const double pp = target[0] * target[0] + target[1] * target[1] + target[2] * target[2];
    const double d = -pu + sqrt(pu * pu - pp + orbit_r * orbit_r);
    const double rx_frame[3] = {target[0] + d * u[0], target[1] + d * u[1], target[2] + d * u[2]};
    /* The server rotates emission-frame positions by omega_e * range / c into the reception frame:
     * give it the position that rotates onto rx_frame. */
    const double a = omega_e * d / c;
    memset(&g_sats[j], 0, sizeof g_sats[j]);
    g_sats[j].system = 0;
    g_sats[j].prn = k_forged_prn[j];
    g_sats[j].sat_x_m = cos(a) * rx_frame[0] - sin(a) * rx_frame[1];
    g_sats[j].sat_y_m = sin(a) * rx_frame[0] + cos(a) * rx_frame[1];
    g_sats[j].sat_z_m = rx_frame[2];
    g_sats[j].pseudorange_m = d + bias_m;
    g_sats[j].cn0_dbhz = 45.0f;
    g_sats[j].has_sat_position = true;
    g_sats[j].corrected = true;
  }
}

int main(int argc, char** argv) {
  const char *mode = NULL, *rinex = NULL, *vehicle = NULL, *prefix = NULL, *target_arg = NULL,
             *partition = NULL;
  unsigned long count = 0, first = 1, epoch_k = 30, batch = 1000;
  int domain = 0, print_fixes = 0;
  double match_timeout = 20, ack_timeout = 30, fix_wait = 0, shift = 86000, bias = 30000, rate = 0, gap = 1.5;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
#define ARG(name) (strcmp(a, name) == 0 && (v || (usage(), 0)) && (++i, 1))
    if (ARG("--mode"))
      mode = v;
    else if (ARG("--rinex"))
      rinex = v;
    else if (ARG("--domain"))
      domain = atoi(v);
    else if (ARG("--vehicle"))
      vehicle = v;
    else if (ARG("--prefix"))
      prefix = v;
    else if (ARG("--count"))
      count = strtoul(v, NULL, 10);
    else if (ARG("--first"))
      first = strtoul(v, NULL, 10);
    else if (ARG("--epoch"))
      epoch_k = strtoul(v, NULL, 10);
    else if (ARG("--shift"))
      shift = atof(v);
    else if (ARG("--target"))
      target_arg = v;
    else if (ARG("--bias"))
      bias = atof(v);
    else if (ARG("--rate"))
      rate = atof(v);
    else if (ARG("--batch"))
      batch = strtoul(v, NULL, 10);
    else if (ARG("--gap"))
      gap = atof(v);
    else if (ARG("--partition"))
      partition = v;
    else if (ARG("--match-timeout"))
      match_timeout = atof(v);
    else if (ARG("--ack-timeout"))
      ack_timeout = atof(v);
    else if (ARG("--fixes"))
      fix_wait = atof(v);
    else if (strcmp(a, "--print-fixes") == 0)
      print_fixes = 1;
    else
      usage();
#undef ARG
  }
  if (!mode || !rinex || first == 0 || batch == 0) usage();
  if (prefix && strlen(prefix) > 24) usage();
  enum { FUTURE, MAXSEQ, RESTART, FORGED, STAMP, WEEK, EVIL, MANY, PLAIN } m;
  if (strcmp(mode, "future-vehicle") == 0)
    m = FUTURE;
  else if (strcmp(mode, "max-seq") == 0)
    m = MAXSEQ;
  else if (strcmp(mode, "seq-restart") == 0)
    m = RESTART;
  else if (strcmp(mode, "forged-positions") == 0)
    m = FORGED;
  else if (strcmp(mode, "bad-stamp") == 0)
    m = STAMP;
  else if (strcmp(mode, "bad-week") == 0)
    m = WEEK;
  else if (strcmp(mode, "evil-ids") == 0)
    m = EVIL;
  else if (strcmp(mode, "many-ids") == 0)
    m = MANY;
  else if (strcmp(mode, "plain") == 0)
    m = PLAIN;
  else
    usage();
  if (m == MAXSEQ && !vehicle) usage();
  if (m == RESTART && !vehicle) usage();
  if (m == FORGED && !target_arg) usage();
  if (m == MANY && (!prefix || count == 0)) usage();
  double tlat = 0, tlon = 0, th = 0;
  if (target_arg && sscanf(target_arg, "%lf,%lf,%lf", &tlat, &tlon, &th) != 3) usage();

  /* The drive's epochs, all read before anything is published. */
  struct rnx_epoch* epochs = NULL;
  size_t nepochs = 0;
  {
    struct rnx_reader rr;
    if (rnx_open(&rr, rinex) != 0) return 3;
    size_t cap = 0;
    for (;;) {
      if (nepochs == cap) {
        cap = cap ? cap * 2 : 256;
        epochs = realloc(epochs, cap * sizeof *epochs);
        if (!epochs) return 3;
      }
      const int rc = rnx_next(&rr, &epochs[nepochs]);
      if (rc < 0) return 3;
      if (rc == 0) break;
      ++nepochs;
    }
    rnx_close(&rr);
  }
  /* epoch number k (1-based), clamped to the file */
#define EPOCH(k) (&epochs[((k) >= 1 && (k) <= nepochs ? (k) : nepochs) - 1])
  if (nepochs == 0) {
    fprintf(stderr, "hostile_publisher: no epochs in %s\n", rinex);
    return 3;
  }

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  check(participant, "dds_create_participant");
  const dds_entity_t epoch_topic =
      dds_create_topic(participant, &urbantoll_dds_GnssEpoch_desc, "urbantoll/GnssEpoch", NULL, NULL);
  check(epoch_topic, "dds_create_topic GnssEpoch");
  dds_entity_t publisher = participant;
  if (partition) {
    dds_qos_t* pq = dds_create_qos();
    dds_qset_partition1(pq, partition);
    publisher = dds_create_publisher(participant, pq, NULL);
    check(publisher, "dds_create_publisher");
    dds_delete_qos(pq);
  }
  /* Fast DDS 2.9 (Fast CDR 1) speaks plain CDR = XCDR1: as cyclone_publisher.c. */
  const dds_data_representation_id_t xcdr1[1] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_data_representation(qos, 1, xcdr1);
  const dds_entity_t writer = dds_create_writer(publisher, epoch_topic, qos, NULL);
  check(writer, "dds_create_writer");
  dds_entity_t reader = 0;
  if (fix_wait > 0) {
    const dds_entity_t fix_topic =
        dds_create_topic(participant, &urbantoll_dds_PositionFix_desc, "urbantoll/PositionFix", NULL, NULL);
    check(fix_topic, "dds_create_topic PositionFix");
    reader = dds_create_reader(participant, fix_topic, qos, NULL);
    check(reader, "dds_create_reader");
  }
  dds_delete_qos(qos);

  const double t_match = now_s(CLOCK_MONOTONIC);
  for (;;) {
    dds_publication_matched_status_t pm;
    check(dds_get_publication_matched_status(writer, &pm), "publication matched status");
    unsigned fix_writers = 1;
    if (reader > 0) {
      dds_subscription_matched_status_t sm;
      check(dds_get_subscription_matched_status(reader, &sm), "subscription matched status");
      fix_writers = sm.current_count;
    }
    if (pm.current_count >= 1 && fix_writers >= 1) {
      fprintf(stderr, "hostile_publisher: matched after %.2f s\n", now_s(CLOCK_MONOTONIC) - t_match);
      /* Matching is seen on each side on its own: give the server's fix writer time to match this
       * reader too, or the first fixes go to no one. */
      if (reader > 0) sleep_s(1.0);
      break;
    }
    if (now_s(CLOCK_MONOTONIC) - t_match > match_timeout) {
      fprintf(stderr, "hostile_publisher: no match after %.0f s (epoch readers %u, fix writers %u)\n",
              match_timeout, pm.current_count, fix_writers);
      return 4;
    }
    sleep_s(0.02);
  }

  struct fix_state fs;
  memset(&fs, 0, sizeof fs);
  fs.print = print_fixes;
  urbantoll_dds_GnssEpoch s;
  uint64_t published = 0;
  int acked = 1;
  char idbuf[40];
  const double t_pub = now_s(CLOCK_MONOTONIC);
#define WRITE()                                \
  do {                                         \
    check(dds_write(writer, &s), "dds_write"); \
    ++published;                               \
  } while (0)
#define LIST_ID(x) \
  if (fs.nids < MAX_LISTED_IDS) fs.ids[fs.nids++] = (x)

  switch (m) {
    case FUTURE: {
      const char* id = vehicle ? vehicle : "future-0001";
      LIST_ID(id);
      const unsigned long n = count ? count : 3;
      for (unsigned long k = 0; k < n; ++k) {
        sample_from_epoch(&s, id, k + 1, EPOCH(first + k));
        int32_t w = s.gps_week;
        double tow = s.gps_tow_s;
        shift_time(&w, &tow, (double)(k + 1) * shift);
        s.gps_week = w;
        s.gps_tow_s = tow;
        s.stamp_s = tow;
        WRITE();
      }
      break;
    }
    case MAXSEQ:
      LIST_ID(vehicle);
      sample_from_epoch(&s, vehicle, UINT64_MAX, EPOCH(epoch_k));
      WRITE();
      break;
    case RESTART: {
      LIST_ID(vehicle);
      const unsigned long n = count ? count : 10;
      for (unsigned long k = 0; k < 2 * n; ++k) {
        sample_from_epoch(&s, vehicle, (k % n) + 1, EPOCH(first + k));
        WRITE();
        if (rate > 0) sleep_s(t_pub + (double)published / rate - now_s(CLOCK_MONOTONIC));
      }
      break;
    }
    case FORGED: {
      const char* id = vehicle ? vehicle : "forged-0001";
      LIST_ID(id);
      double target[3];
      geodetic_to_ecef(tlat, tlon, th, target);
      const unsigned long n = count ? count : 5;
      for (unsigned long k = 0; k < n; ++k) {
        forged_sample(&s, id, k + 1, EPOCH(first + k), target, tlat, tlon, bias);
        WRITE();
        if (rate > 0) sleep_s(t_pub + (double)published / rate - now_s(CLOCK_MONOTONIC));
      }
      break;
    }
    case STAMP: {
      static char ids[2][40];
      const double stamps[2] = {-1e9, 1e15};
      const char* names[2] = {"neg", "big"};
      const unsigned long n = count ? count : 1;
      for (int j = 0; j < 2; ++j) {
        snprintf(ids[j], sizeof ids[j], "%s%s", prefix ? prefix : "stamp-", names[j]);
        LIST_ID(ids[j]);
        for (unsigned long k = 0; k < n; ++k) {
          sample_from_epoch(&s, ids[j], k + 1, EPOCH(first + k));
          s.gps_week = -1;
          s.gps_tow_s = stamps[j] + (double)k;
          s.stamp_s = stamps[j] + (double)k;
          WRITE();
        }
      }
      break;
    }
    case WEEK: {
      static char ids[3][40];
      const char* names[3] = {"w0", "w10000", "w520"};
      const unsigned long n = count ? count : 3;
      for (int j = 0; j < 3; ++j) {
        snprintf(ids[j], sizeof ids[j], "%s%s", prefix ? prefix : "week-", names[j]);
        LIST_ID(ids[j]);
        for (unsigned long k = 0; k < n; ++k) {
          sample_from_epoch(&s, ids[j], k + 1, EPOCH(first + k));
          s.gps_week = j == 0 ? 0 : j == 1 ? 10000 : s.gps_week + 520;
          WRITE();
        }
      }
      break;
    }
    case EVIL: {
      static const char* ids[2] = {"veh\nINFO forged line", "\x1b[31mred\x1b[0m"};
      const unsigned long n = count ? count : 1;
      for (int j = 0; j < 2; ++j) {
        LIST_ID(ids[j]);
        if (j > 0) sleep_s(gap);
        for (unsigned long k = 0; k < n; ++k) {
          sample_from_epoch(&s, ids[j], k + 1, EPOCH(first + k));
          WRITE();
        }
        acked = acked && dds_wait_for_acks(writer, DDS_SECS(10)) == DDS_RETCODE_OK;
      }
      break;
    }
    case MANY: {
      fs.prefix = prefix;
      const struct rnx_epoch* e = EPOCH(first);
      for (unsigned long k = 0; k < count; ++k) {
        snprintf(idbuf, sizeof idbuf, "%s%07lu", prefix, k);
        sample_from_epoch(&s, idbuf, 1, e);
        WRITE();
        if (published % batch == 0) {
          /* Bounded history: a batch is acknowledged before the next (or the run gives up). */
          if (dds_wait_for_acks(writer, (dds_duration_t)(ack_timeout * 1e9)) != DDS_RETCODE_OK) {
            fprintf(stderr, "hostile_publisher: batch ending at %llu not acknowledged within %.0f s\n",
                    (unsigned long long)published, ack_timeout);
            acked = 0;
            break;
          }
          take_fixes(reader, &fs);
          if (published % (batch * 20) == 0)
            fprintf(stderr, "hostile_publisher: %llu ids published\n", (unsigned long long)published);
        }
        if (rate > 0) sleep_s(t_pub + (double)published / rate - now_s(CLOCK_MONOTONIC));
      }
      break;
    }
    case PLAIN: {
      const char* id = vehicle ? vehicle : "plain-0001";
      LIST_ID(id);
      const unsigned long n = count ? count : 20;
      for (unsigned long k = 0; k < n; ++k) {
        sample_from_epoch(&s, id, first + k, EPOCH(first + k));
        WRITE();
        if (rate > 0) sleep_s(t_pub + (double)published / rate - now_s(CLOCK_MONOTONIC));
      }
      break;
    }
  }
  const double pub_s = now_s(CLOCK_MONOTONIC) - t_pub;
  acked = acked && dds_wait_for_acks(writer, (dds_duration_t)(ack_timeout * 1e9)) == DDS_RETCODE_OK;
  const unsigned ids_used = m == MANY ? (unsigned)count : fs.nids;
  printf("hostile: mode %s published %llu samples (%u ids) in %.3f s, acked %s\n", mode,
         (unsigned long long)published, ids_used, pub_s, acked ? "yes" : "no");
  fflush(stdout);

  if (reader > 0) {
    const double t_fix = now_s(CLOCK_MONOTONIC);
    while (fs.fixes < published && now_s(CLOCK_MONOTONIC) - t_fix < fix_wait) {
      take_fixes(reader, &fs);
      sleep_s(0.01);
    }
    take_fixes(reader, &fs);
    printf(
        "hostile: fixes %llu none=%llu unchecked=%llu valid=%llu excluded=%llu failed=%llu rejected=%llu "
        "other=%llu\n",
        (unsigned long long)fs.fixes, (unsigned long long)fs.status_count[0],
        (unsigned long long)fs.status_count[1], (unsigned long long)fs.status_count[2],
        (unsigned long long)fs.status_count[3], (unsigned long long)fs.status_count[4],
        (unsigned long long)fs.status_count[5], (unsigned long long)fs.status_count[6]);
  }
  fflush(stdout);
  free(epochs);
  dds_delete(participant);
  return acked ? 0 : 1;
}
