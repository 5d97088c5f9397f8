/*
 * The frame loop over more than a year at 60 Hz, in compressed time.
 *
 * A fake clock and console drive loop_run over an in-memory screen; keys
 * are tapped and held through an evdev pipe and the console is switched
 * away and back, at random moments (seeded).  Each wait of the loop ends
 * at the next moment anything can change (a press, a release, a repeat, a
 * switch) or at the next of every SOAK_STRIDE-th frame, whichever comes
 * first: the loop renders there and drops the deadlines in between, as it
 * does after any late wake-up.
 *
 * At the end: heap, resident memory and open files are where they were
 * after warm-up; the loop applied exactly the presses made; its viewpoint
 * is the one a fresh start reaches with the same net presses, and its
 * last frame is the one a fresh start shows at that moment, byte for byte
 * (docs/model.md §7); closing puts the screen back as it was.
 */
#include <dirent.h>
#include <linux/input.h>
#include <malloc.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/loop.h"
#include "app/view.h"
#include "base/clock.h"
#include "display/memdisplay.h"
#include "input/keys.h"
#include "pixels/memfb.h"
#include "test.h"
#include "testutil.h"

#define NS CLOCK_NS_PER_S
#define MS 1000000LL
#define MINUTE (60 * NS)
#define HOUR (3600 * NS)
#define DAY (86400 * NS)
#define SOAK_DAYS 415      /* past 2^31 frames at 60 Hz (414.3 days) */
#define SOAK_STRIDE 10000  /* frames per rendered frame, between events */
#define SOAK_W 32
#define SOAK_S 24
#define NEVER INT64_MAX

#ifdef __SANITIZE_ADDRESS__
/* The sanitizer's allocator is not malloc's: ask it for its count. */
size_t __sanitizer_get_current_allocated_bytes(void);
static size_t heap_in_use(void)
{
	return __sanitizer_get_current_allocated_bytes();
}
#else
/* malloc's count of bytes in use includes the chunks its per-thread cache
 * keeps for reuse, a few kilobytes that fill up as sizes come along; with
 * every cache slot taken by a chunk held here for the count, what is left
 * is what the program holds, plus a constant. */
#define CACHED_SIZES 64
#define CACHED_PER_SIZE 16
static size_t heap_in_use(void)
{
	static void *held[CACHED_SIZES * CACHED_PER_SIZE];
	size_t n = 0, bytes;

	for (size_t k = 0; k < CACHED_SIZES; k++)
		for (int m = 0; m < CACHED_PER_SIZE; m++)
			held[n++] = malloc(16 * k + 24);
	bytes = mallinfo2().uordblks;
	for (size_t k = 0; k < n; k++)
		free(held[k]);
	return bytes;
}
#endif

static long resident_pages(void)
{
	long size = 0, rss = -1;
	FILE *f = fopen("/proc/self/statm", "r");

	if (f) {
		if (fscanf(f, "%ld %ld", &size, &rss) != 2)
			rss = -1;
		fclose(f);
	}
	return rss;
}

static int open_fds(void)
{
	DIR *d = opendir("/proc/self/fd");
	int n = 0;

	if (!d)
		return -1;
	while (readdir(d))
		n++;
	closedir(d);
	return n;
}

/* splitmix64: the same moments on every machine */
static uint64_t rnd(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);

	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

/* In [lo, hi). */
static int64_t rnd_in(uint64_t *s, int64_t lo, int64_t hi)
{
	return lo + (int64_t)(rnd(s) % (uint64_t)(hi - lo));
}

enum { AXIS_HEIGHT, AXIS_DISTANCE, AXIS_FOV, AXIS_WAVES, AXES };

typedef struct world {
	int64_t t, start, end, period;
	int64_t next_frame; /* the next frame rendered between events */
	uint64_t rng;
	int key_r, key_w;   /* the evdev pipe */
	loop_inputs *in;
	volatile sig_atomic_t *stop;
	memfb *screen;
	/* the next key event: a press, or the release of the key held */
	int64_t key_at, pressed_at;
	int held;
	unsigned code;
	/* the console: the next switch */
	int64_t vt_at;
	int away, came_back;
	/* what the loop should have done: the presses on a view of its own */
	view model;
	int net[AXES];      /* steps since the last reset, per axis */
	int64_t paused_at, paused_total;
	/* what it did */
	int64_t last_present, presents, away_presents, presses, holds,
		switches;
	size_t heap_warm, heap_max;
	long rss_warm, rss_max;
	int fds_warm, fds_max;
} world;

static void model_apply(world *w, enum action a)
{
	static const struct {
		enum action a;
		int axis, step;
	} steps[] = {
		{ ACTION_HEIGHT_UP, AXIS_HEIGHT, 1 },
		{ ACTION_HEIGHT_DOWN, AXIS_HEIGHT, -1 },
		{ ACTION_FARTHER, AXIS_DISTANCE, 1 },
		{ ACTION_NEARER, AXIS_DISTANCE, -1 },
		{ ACTION_WIDER, AXIS_FOV, 1 },
		{ ACTION_NARROWER, AXIS_FOV, -1 },
		{ ACTION_ROUGHER, AXIS_WAVES, 1 },
		{ ACTION_CALMER, AXIS_WAVES, -1 },
	};
	char msg[256];
	view_result r = view_apply(&w->model, a, msg, sizeof(msg));

	if (r == VIEW_PAUSE && w->model.paused)
		w->paused_at = w->t;
	else if (r == VIEW_PAUSE)
		w->paused_total += w->t - w->paused_at;
	if (r != VIEW_CHANGED)
		return;
	if (a == ACTION_RESET)
		memset(w->net, 0, sizeof(w->net));
	for (size_t k = 0; k < ARRAY_LEN(steps); k++)
		if (steps[k].a == a)
			w->net[steps[k].axis] += steps[k].step;
}

static void put_key(world *w, unsigned code, int value)
{
	struct input_event ev[2];

	memset(ev, 0, sizeof(ev));
	ev[0].type = EV_KEY;
	ev[0].code = (unsigned short)code;
	ev[0].value = value;
	ev[1].type = EV_SYN;
	ev[1].code = SYN_REPORT;
	CHECK(write(w->key_w, ev, sizeof(ev)) == (ssize_t)sizeof(ev));
}

/* BTN_0 .. BTN_9 are the actions from height-up to reset (keys.h). */
static enum action key_action(unsigned code)
{
	return (enum action)(ACTION_HEIGHT_UP + (int)(code - BTN_0));
}

/* The next press comes at least a minute after the last release, none in
 * the last two hours. */
static void schedule_press(world *w)
{
	w->key_at = w->t + rnd_in(&w->rng, MINUTE, 4 * HOUR);
	/* a reset now and then, so that the steps pile up in between */
	w->code = BTN_0 + (unsigned)rnd_in(&w->rng, 0, 9);
	if (rnd_in(&w->rng, 0, 100) == 0)
		w->code = BTN_9;
	if (w->key_at > w->end - 2 * HOUR)
		w->key_at = NEVER;
}

/* A third of the presses are held for 0.45 .. 3 s, the others tapped;
 * held half a millisecond off the repeat grid, so that which repeats
 * come before the release is not a tie. */
static void key_event(world *w)
{
	enum action a = key_action(w->code);

	if (!w->held) {
		int hold = rnd_in(&w->rng, 0, 3) == 0;

		put_key(w, w->code, 1);
		model_apply(w, a);
		w->held = 1;
		w->pressed_at = w->t;
		w->key_at = w->t + MS / 2 +
			    (hold ? rnd_in(&w->rng, 450, 3000)
				  : rnd_in(&w->rng, 20, 300)) * MS;
		w->presses++;
		w->holds += hold;
		return;
	}
	put_key(w, w->code, 0);
	if (actions_repeats(a)) {
		/* keys_evdev: no debounce, default delay and rate */
		int64_t d = w->t - w->pressed_at - BUTTONS_REPEAT_DELAY_NS_DEFAULT;

		for (int64_t k = 0; d >= 0 && k <= d / BUTTONS_REPEAT_INTERVAL_NS_DEFAULT;
		     k++)
			model_apply(w, a);
	}
	w->held = 0;
	schedule_press(w);
}

/* Away for 1 s .. 2 h, while another console scribbles over the screen;
 * back 1 min .. 3 days later; shown for the last two hours. */
static void vt_switch(world *w)
{
	w->switches++;
	if (!w->away) {
		w->away = 1;
		for (int j = 0; j < w->screen->cv.height; j++)
			memset(w->screen->cv.pixels + (size_t)j * w->screen->cv.stride,
			       0xa5, (size_t)w->screen->cv.width * 4);
		w->vt_at = w->t + rnd_in(&w->rng, NS, 2 * HOUR);
		return;
	}
	w->away = 0;
	w->came_back = 1;
	w->vt_at = w->t + rnd_in(&w->rng, MINUTE, 3 * DAY);
	if (w->vt_at > w->end - 4 * HOUR)
		w->vt_at = NEVER;
}

static int64_t min64(int64_t a, int64_t b)
{
	return a < b ? a : b;
}

static int64_t fake_now(void *ctx)
{
	return ((world *)ctx)->t;
}

static void fake_sleep_until(void *ctx, int64_t t)
{
	world *w = ctx;

	if (t > w->t)
		w->t = t;
}

/* An event due within the timeout happens, at its moment; else the wait
 * runs late, to the next moment anything can change. */
static int fake_poll(void *ctx, struct pollfd *fds, nfds_t n, int timeout_ms)
{
	world *w = ctx;
	int64_t until = timeout_ms < 0 ? NEVER : w->t + timeout_ms * MS;
	int64_t ev = min64(w->key_at, w->vt_at);
	int ready = 0;

	for (nfds_t k = 0; k < n; k++)
		fds[k].revents = 0;
	if (ev <= until) {
		w->t = ev;
		if (ev == w->key_at) {
			key_event(w);
			ready = 1;
		} else {
			vt_switch(w);
		}
	} else {
		int64_t wake = min64(min64(ev, w->next_frame),
				     keys_evdev_next_deadline(w->in->evdev));

		w->t = wake > until ? wake : until;
	}
	for (nfds_t k = 0; k < n && ready; k++)
		if (fds[k].fd == w->key_r)
			fds[k].revents = POLLIN;
	while (w->next_frame <= w->t)
		w->next_frame += SOAK_STRIDE * w->period;
	if (w->t >= w->end)
		*w->stop = 1;
	return ready;
}

/* The console around the in-memory display: switched away, nothing may
 * be shown; back, every page must be redrawn. */
typedef struct soak_display {
	display d;
	display *md;
	world *w;
} soak_display;

static soak_display *sd_of(display *d)
{
	return (soak_display *)(void *)d;
}

static canvas *sd_back(display *d)
{
	return display_back(sd_of(d)->md);
}

static void sample(world *w)
{
	size_t heap = heap_in_use();
	long rss = resident_pages();
	int fds = open_fds();

	if (!w->heap_warm) {
		w->heap_warm = w->heap_max = heap;
		w->rss_warm = w->rss_max = rss;
		w->fds_warm = w->fds_max = fds;
	}
	if (heap > w->heap_max)
		w->heap_max = heap;
	if (rss > w->rss_max)
		w->rss_max = rss;
	if (fds > w->fds_max)
		w->fds_max = fds;
}

static int sd_present(display *d)
{
	world *w = sd_of(d)->w;

	w->away_presents += w->away;
	w->last_present = w->t;
	/* after a day of warm-up, every 256th frame */
	if (w->t - w->start > DAY && !(w->presents & 255))
		sample(w);
	w->presents++;
	return display_present(sd_of(d)->md);
}

static int sd_poll(display *d, int *repaint)
{
	world *w = sd_of(d)->w;

	*repaint = w->came_back;
	w->came_back = 0;
	return !w->away;
}

static void sd_close(display *d, int keep)
{
	if (d)
		display_close(sd_of(d)->md, keep);
	free(d);
}

static const char *sd_describe(display *d)
{
	return display_describe(sd_of(d)->md);
}

static const display_ops sd_ops = { sd_back,	sd_present,  sd_poll,
				    sd_close,	sd_describe, NULL,
				    NULL };

static memfb *sky(void)
{
	canvas_format f;
	memfb *m;

	canvas_format_by_name("xrgb8888", &f);
	m = memfb_new(SOAK_W, SOAK_S, &f, 8);
	if (m) {
		memfb_poison(m, 0x3c);
		tu_coord_fill(&m->cv);
	}
	return m;
}

static const char *const soak_scene[] = { "preset=breeze", "time=86400.25",
					  NULL };

static void init_view(view *v)
{
	scene sc;
	view_steps st;
	char err[256];

	tu_scene(&sc, soak_scene);
	view_steps_default(&st);
	CHECK(view_init(v, &sc, &st, SOAK_W, SOAK_S, -1, err, sizeof(err)) == 0);
}

/* A fresh start: the net presses of each axis, then one frame at time t,
 * into screen.  0, or -1. */
static int fresh_start(const world *w, scene_time t, memfb *screen, view *v)
{
	static const enum action up[AXES] = { ACTION_HEIGHT_UP, ACTION_FARTHER,
					      ACTION_WIDER, ACTION_ROUGHER };
	static const enum action down[AXES] = { ACTION_HEIGHT_DOWN, ACTION_NEARER,
						ACTION_NARROWER, ACTION_CALMER };
	loop_config cfg = { .fps = 60, .frames = 1, .threads = 1,
			    .engine = RENDER_ENGINE_FIXED };
	loop_inputs in = { 0 };
	loop_result res;
	volatile sig_atomic_t stop = 0;
	char msg[256], err[256];
	display *d;
	int rc;

	init_view(v);
	for (int x = 0; x < AXES; x++)
		for (int k = 0; k < abs(w->net[x]); k++)
			CHECKF(view_apply(v, w->net[x] > 0 ? up[x] : down[x], msg,
					  sizeof(msg)) == VIEW_CHANGED,
			       "fresh start: press %d of axis %d refused: %s",
			       k, x, msg);
	v->cur.time = t;
	d = memdisplay_new(screen, NULL);
	if (!d)
		return -1;
	rc = loop_run(d, v, &cfg, &in, &stop, &res, err, sizeof(err));
	/* keep: the frame is what is compared */
	display_close(d, 1);
	return rc;
}

static scene_time add_ns(scene_time t, int64_t ns)
{
	int64_t n = t.nsec + ns % NS;

	t.sec += ns / NS + n / NS;
	t.nsec = (int32_t)(n % NS);
	return t;
}

static int same_view(const scene *a, const scene *b)
{
	if (a->V != b->V || a->H != b->H || a->fov_deg != b->fov_deg ||
	    a->nwaves != b->nwaves)
		return 0;
	for (int k = 0; k < a->nwaves; k++)
		if (a->waves[k].amplitude != b->waves[k].amplitude)
			return 0;
	return 1;
}

static int same_rows(const memfb *a, const memfb *b)
{
	for (int j = 0; j < a->cv.height; j++)
		if (memcmp(a->cv.pixels + (size_t)j * a->cv.stride,
			   b->cv.pixels + (size_t)j * b->cv.stride,
			   (size_t)a->cv.width * 4))
			return 0;
	return 1;
}

/* What the run went through, and what it held on to. */
static void check_run(const world *w, const loop_result *res)
{
	CHECKF(res->frames + res->dropped >= (1LL << 31) && w->presses > 1000 &&
	       w->holds > 300 && w->switches > 100,
	       "%lld frames and %lld dropped, %lld presses (%lld held), %lld "
	       "console switches", (long long)res->frames,
	       (long long)res->dropped, (long long)w->presses,
	       (long long)w->holds, (long long)w->switches);
	CHECKF(w->away_presents == 0 && w->presents == res->rendered,
	       "%lld frames shown, %lld of them while switched away; %lld "
	       "drawn", (long long)w->presents, (long long)w->away_presents,
	       (long long)res->rendered);
	/* a few chunks' worth of rounding in the count; a leak of 32 bytes
	 * per console switch would be several times as much */
	CHECKF(w->heap_max <= w->heap_warm + 4096,
	       "heap in use %zu bytes after a day, up to %zu later",
	       w->heap_warm, w->heap_max);
#ifndef __SANITIZE_ADDRESS__
	/* the sanitizer keeps freed memory in quarantine: its resident size
	 * says nothing about the program's */
	CHECKF(w->rss_max <= w->rss_warm + 256,
	       "resident %ld pages after a day, up to %ld later", w->rss_warm,
	       w->rss_max);
#endif
	CHECKF(w->fds_max == w->fds_warm, "%d files open after a day, up to %d",
	       w->fds_warm, w->fds_max);
}

/* The end of the run, against what the presses and the clock say. */
static void check_end(world *w, const view *v, const loop_result *res)
{
	memfb *again = sky();
	view fresh;
	int64_t shown = (w->model.paused ? w->paused_at : w->last_present) -
			w->start - w->paused_total;
	scene_time t = add_ns(w->model.base.time, shown);

	CHECKF(same_view(&v->cur, &w->model.cur),
	       "the loop's view (V %.17g, H %.17g, fov %.17g) is not the "
	       "presses' (V %.17g, H %.17g, fov %.17g)", v->cur.V, v->cur.H,
	       v->cur.fov_deg, w->model.cur.V, w->model.cur.H,
	       w->model.cur.fov_deg);
	CHECKF(res->shown.sec == t.sec && res->shown.nsec == t.nsec,
	       "the last frame shows %lld.%09d s, the clock and the pauses "
	       "say %lld.%09d s", (long long)res->shown.sec, res->shown.nsec,
	       (long long)t.sec, t.nsec);
	REQUIRE(again && fresh_start(w, t, again, &fresh) == 0);
	CHECKF(same_view(&v->cur, &fresh.cur),
	       "after the year V %.17g H %.17g fov %.17g amplitude %.17g; a "
	       "fresh start with the same net presses (%d %d %d %d): V %.17g "
	       "H %.17g fov %.17g amplitude %.17g",
	       v->cur.V, v->cur.H, v->cur.fov_deg, v->cur.waves[0].amplitude,
	       w->net[0], w->net[1], w->net[2], w->net[3], fresh.cur.V,
	       fresh.cur.H, fresh.cur.fov_deg, fresh.cur.waves[0].amplitude);
	CHECKF(same_rows(w->screen, again),
	       "the last frame (shown at %lld.%09d s) is not a fresh start's",
	       (long long)t.sec, t.nsec);
	memfb_free(again);
}

TEST(soak_a_year_of_frames_with_presses_and_switches)
{
	loop_clock fake = { fake_now, fake_poll, fake_sleep_until, NULL };
	loop_config cfg = { .fps = 60, .threads = 1, .paced = 1,
			    .engine = RENDER_ENGINE_FIXED };
	loop_inputs in = { 0 };
	volatile sig_atomic_t stop = 0;
	loop_result res;
	soak_display *sd = calloc(1, sizeof(*sd));
	memfb *orig = sky();
	world *w = calloc(1, sizeof(*w));
	view v;
	char err[256];
	int pipefd[2], fds_before = open_fds(), rc;

	REQUIRE(sd && orig && w && pipe(pipefd) == 0);
	w->screen = sky();
	REQUIRE(w->screen);
	w->key_r = pipefd[0];
	w->key_w = pipefd[1];
	w->rng = 20260101;
	w->t = w->start = 1000 * DAY; /* a machine up for a while */
	w->end = w->start + SOAK_DAYS * DAY;
	w->period = (int64_t)((double)NS / cfg.fps);
	w->next_frame = w->start + w->period / 2;
	w->stop = &stop;
	w->in = &in;
	w->vt_at = w->start + rnd_in(&w->rng, MINUTE, DAY);
	schedule_press(w);
	in.evdev = keys_evdev_adopt(w->key_r, NULL);
	REQUIRE(in.evdev);
	sd->md = memdisplay_new(w->screen, NULL);
	REQUIRE(sd->md);
	sd->w = w;
	sd->d = *sd->md;
	sd->d.ops = &sd_ops;
	init_view(&v);
	init_view(&w->model);
	fake.ctx = w;
	cfg.clock = &fake;
	rc = loop_run(&sd->d, &v, &cfg, &in, &stop, &res, err, sizeof(err));
	CHECKF(rc == 0, "loop: %s", err);
	check_run(w, &res);
	check_end(w, &v, &res);
	keys_evdev_close(in.evdev);
	close(w->key_w);
	display_close(&sd->d, 0);
	/* pixels, row padding and guard zones as they were */
	CHECKF(!memcmp(w->screen->mem, orig->mem, orig->body + 2 * MEMFB_GUARD),
	       "the screen is not restored");
	CHECKF(open_fds() == fds_before, "%d files open before, %d after",
	       fds_before, open_fds());
	memfb_free(w->screen);
	memfb_free(orig);
	free(w);
}
