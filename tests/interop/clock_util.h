/* Clock helpers of the Cyclone DDS test tools (cyclone_publisher.c, hostile_publisher.c): a clock
 * read in seconds and a sleep that takes seconds. */
#ifndef URBANTOLL_INTEROP_CLOCK_UTIL_H
#define URBANTOLL_INTEROP_CLOCK_UTIL_H

#include <time.h>

static inline double now_s(clockid_t clock) {
  struct timespec ts;
  clock_gettime(clock, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static inline void sleep_s(double s) {
  if (s <= 0) return;
  struct timespec ts;
  ts.tv_sec = (time_t)s;
  ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
  nanosleep(&ts, NULL);
}

#endif
