/*
 * buttons.h - button specs, debounce and auto-repeat, as pure logic.
 *
 * Nothing here does I/O or reads a clock: every input carries its own
 * timestamp (ns on CLOCK_MONOTONIC, like the kernel's GPIO edge events), so
 * the tests drive it with a fake clock.  buttons_gpiod.c feeds it from
 * libgpiod; keys_evdev.c reuses it (debounce 0) for evdev key repeat.
 *
 * Debounce: a level counts once it has been stable for debounce_ns; any
 * edges within that time (contact bounce) restart the wait, so a bouncing
 * press yields one event, debounce_ns after the last bounce, and a glitch
 * shorter than debounce_ns yields none.
 *
 * Repeat: a held button whose action repeats (actions_repeats()) fires again
 * repeat_delay_ns after the press was recognised, then every
 * repeat_interval_ns, on a fixed grid so late ticks do not slow the rate;
 * at most BUTTONS_CATCHUP_MAX events are emitted per call when a stalled
 * loop is far behind (the rest are skipped, not queued).  Release stops it.
 * A button already held when added does not fire until pressed again.
 *
 * The frame loop calls buttons_tick() at each frame and sleeps in poll() no
 * longer than buttons_timeout_ms(buttons_next_deadline(), now).  Inputs
 * older than the last time seen are taken as happening at that time.
 */
#ifndef BUTTONS_H
#define BUTTONS_H

#include <stddef.h>
#include <stdint.h>

#include "input/actions.h"

#define BUTTONS_MAX 32
#define BUTTONS_LINE_MAX 32	/* the kernel's limit for a GPIO line name */
#define BUTTONS_CATCHUP_MAX 3
#define BUTTONS_NO_DEADLINE INT64_MAX

#define BUTTONS_DEBOUNCE_NS_DEFAULT (10 * 1000000LL)
#define BUTTONS_REPEAT_DELAY_NS_DEFAULT (400 * 1000000LL)
#define BUTTONS_REPEAT_INTERVAL_NS_DEFAULT (100 * 1000000LL) /* 10/s */

enum buttons_bias {
	BUTTONS_BIAS_PULL_UP,	/* default for active-low: button to ground */
	BUTTONS_BIAS_PULL_DOWN,	/* default for active-high: button to 3V3 */
	BUTTONS_BIAS_DISABLE,	/* "no-pull": the board has its own resistor */
};

/* One --button ACTION=LINE[,OPTION...] argument. */
struct buttons_spec {
	enum action action;
	char line[BUTTONS_LINE_MAX];	/* as given: a line name or a number */
	int offset;			/* the number, or -1 for a name */
	int active_low;
	enum buttons_bias bias;
};

/*
 * Parses ACTION=LINE[,OPTION...].  LINE is a line offset (decimal) on the
 * chip given to buttons_gpiod_open(), or a line name.  OPTIONs:
 * active-low (default) | active-high, pull-up | pull-down | no-pull (default
 * pull-up when active-low, pull-down when active-high).  Returns 0, or -1
 * with errno = EINVAL and a one-line message in err (without the argument
 * itself, which the caller prints).
 */

int buttons_parse_spec(const char *arg, struct buttons_spec *out,
		       char *err, size_t errlen);

struct buttons_timing {
	int64_t debounce_ns;
	int64_t repeat_delay_ns;
	int64_t repeat_interval_ns;	/* 0: no auto-repeat */
};

void buttons_timing_default(struct buttons_timing *t);

struct buttons_button {
	enum action action;
	int active_low;
	int raw;		/* last level seen on the wire, 0 or 1 */
	int stable;		/* debounced level */
	int64_t raw_since;	/* when raw last changed */
	int64_t next_repeat;	/* BUTTONS_NO_DEADLINE when not repeating */
};

struct buttons {
	struct buttons_timing timing;
	int64_t now;		/* latest time seen */
	size_t n;
	struct buttons_button b[BUTTONS_MAX];
};

void buttons_init(struct buttons *bs, const struct buttons_timing *t);
/* Adds a button whose wire is at level (0/1) at time now; returns its
 * index, or -1 with errno = ENOSPC. */
int buttons_add(struct buttons *bs, enum action action, int active_low,
		int level, int64_t now);
/* The wire of button i is at level (0/1, physical, before polarity) at t:
 * an edge event or a read of the current value (repeats are harmless). */
void buttons_input(struct buttons *bs, size_t i, int level, int64_t t,
		   struct actions_queue *q);
/* Advances time: pending debounces settle, held buttons repeat. */
void buttons_tick(struct buttons *bs, int64_t now, struct actions_queue *q);
/* Forgets button i's state as if released, without an event (its line went
 * away): it stops repeating and has no deadline. */
void buttons_release(struct buttons *bs, size_t i, int64_t t);
/* 1 if button i is pressed after debounce. */
int buttons_pressed(const struct buttons *bs, size_t i);
/* The earliest time at which buttons_tick() would change something, or
 * BUTTONS_NO_DEADLINE. */
int64_t buttons_next_deadline(const struct buttons *bs);
/* A poll() timeout for a deadline: -1 for none, 0 if due, else whole ms
 * rounded up (never wakes early and spins). */
int buttons_timeout_ms(int64_t deadline, int64_t now);

#endif
