/*
 * loop.h - the frame loop: time, pacing, input, rendering, statistics.
 *
 * Pacing is on CLOCK_MONOTONIC with absolute deadlines k / fps after the
 * start, so frames do not drift; a frame that runs late makes the loop skip
 * the deadlines already past (dropped, counted) rather than queue them.
 * The waves' time is the scene's time plus the monotonic time since start
 * (or, for a bounded run of N frames, frame k at k / fps after it, as for
 * images), as whole seconds and nanoseconds (scene_time), so the motion is the same
 * after a year as after a second.  Input (buttons, keys) is read from
 * poll() while waiting for the next deadline: a press costs nothing between
 * frames and never blocks a frame.  A touch panel's drags and pinches are
 * added up between frames and move the view once per frame, by the sum;
 * the view is logged once when the gesture ends.
 */
#ifndef LOOP_H
#define LOOP_H

#include <poll.h>
#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "display/display.h"
#include "app/view.h"
#include "render/render.h"

struct buttons_gpiod;
struct keys_tty;
struct keys_evdev;
struct touch_evdev;
struct snapshot;

/*
 * What the loop reads the time from and waits with: clock_mono_ns(),
 * poll() and clock_nanosleep() on CLOCK_MONOTONIC unless a test gives its
 * own, so that a fake clock can run months of frames in seconds.  A wait
 * may return late (so may the real ones, on a busy machine).
 */
typedef struct loop_clock {
	int64_t (*now)(void *ctx);
	/* as poll(): timeout_ms 0 does not wait, -1 without limit */
	int (*poll)(void *ctx, struct pollfd *fds, nfds_t n, int timeout_ms);
	/* until the clock reads t or later */
	void (*sleep_until)(void *ctx, int64_t t);
	void *ctx;
} loop_clock;

typedef struct loop_config {
	double fps;       /* frames per second (> 0) */
	int64_t frames;   /* stop after this many; 0: until stopped */
	int stats;        /* print a line per second to log */
	int threads;      /* render threads, >= 1 */
	int paced;        /* 1: real time; 0: as fast as possible, frame k at
			   * time t0 + k / fps (image output) */
	render_engine engine;
	render_accuracy accuracy; /* the fixed engine's (0: exact) */
	FILE *log;        /* stats and action messages (stderr) */
	const loop_clock *clock; /* NULL: the real one */
	/* --follow-sky: a sky another program repaints is noticed
	 * (display/skywatch.h) and taken from the next frame on; a
	 * display that cannot follow says so in log and runs without */
	int follow_sky;
	/* Where a snapshot action or a nonzero *snapshot_request (a
	 * signal; cleared when taken) sends the frame shown (snapshot.h);
	 * NULL: nowhere.  A request waits while one is written. */
	struct snapshot *snapshot;
	volatile sig_atomic_t *snapshot_request;
} loop_config;

typedef struct loop_inputs {
	struct buttons_gpiod *buttons;
	struct keys_tty *tty;
	struct keys_evdev *evdev;
	struct touch_evdev *touch;
} loop_inputs;

/* Counters the loop keeps, for tests and the final --stats line. */
typedef struct loop_result {
	int64_t frames;    /* frames presented */
	int64_t rendered;    /* frames whose water was computed */
	int64_t dropped;    /* deadlines skipped */
	int64_t rebuilds;    /* table rebuilds (viewpoint changes) */
	uint64_t normals; /* pixels whose normal was computed, in all */
	scene_time shown;  /* the scene's time in the last frame drawn */
	int64_t skies;     /* new skies taken (--follow-sky) */
	int64_t sky_reads; /* full reads of the sky (--follow-sky) */
} loop_result;

/*
 * Runs until cfg->frames are shown, *stop becomes nonzero (a signal), or a
 * quit action.  Returns 0, or -1 with a message in err (a renderer that
 * cannot be built, a failed present).
 */
int loop_run(display *d, view *v, const loop_config *cfg, loop_inputs *in,
	     volatile sig_atomic_t *stop, loop_result *res, char *err,
	     size_t errlen);

#endif
