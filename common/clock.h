/*
 * clock.h - the monotonic clock every timing, progress and ETA uses.
 */
#ifndef CRASHPULSE_CLOCK_H
#define CRASHPULSE_CLOCK_H

/* Seconds on CLOCK_MONOTONIC (an arbitrary origin: use differences). */
double clock_mono_s(void);

#endif
