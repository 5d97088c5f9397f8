/*
 * clock.h - the one clock: CLOCK_MONOTONIC in nanoseconds.
 *
 * Every timestamp in the program (frame deadlines, button edges, stage
 * timers) is on this clock, so that any two can be subtracted.  int64_t
 * nanoseconds last 292 years from boot.
 */
#ifndef BASE_CLOCK_H
#define BASE_CLOCK_H

#include <stdint.h>

#define CLOCK_NS_PER_S 1000000000LL

int64_t clock_mono_ns(void);

#endif
