/*
 * --follow-sky: the sampled check (display/skywatch.h) sees every change
 * of the sky and none of the water; the loop, over an in-memory screen
 * whose sky another "program" repaints between frames (a fake clock),
 * takes the new sky by the next frame, never draws a frame from two
 * skies, keeps going when the sky changes every frame, and its display
 * puts back the last sky at exit.
 */
#include <stdlib.h>
#include <string.h>

#include "app/loop.h"
#include "display/memdisplay.h"
#include "display/skywatch.h"
#include "pixels/memfb.h"
#include "test.h"
#include "testutil.h"
#include "app/view.h"

static memfb *screen_of(int W, int S, const char *fmt_name)
{
	canvas_format f;

	canvas_format_by_name(fmt_name, &f);
	return memfb_new(W, S, &f, 12);
}

/* A sky pixel changed anywhere is seen within skywatch_cycle() checks; a
 * water pixel never; a new sky at the first check. */
TEST(skywatch_sees_every_sky_pixel_and_no_water)
{
	const int W = 37, S = 23;
	int top[37];
	memfb *known = screen_of(W, S, "rgb565"), *seen = screen_of(W, S, "rgb565");
	skywatch w;
	uint64_t cycle, worst = 0;

	REQUIRE(known && seen);
	for (int i = 0; i < W; i++)
		top[i] = i == 3 ? 0 : 5 + i % 7;
	tu_coord_fill(&known->cv);
	/* one run a check: the cycle is the number of runs, a block's
	 * highest sky in each of its three blocks */
	REQUIRE(skywatch_init(&w, top, W, S, 2, SKYWATCH_RUN, 4) == 0);
	cycle = skywatch_cycle(&w);
	CHECKF(cycle == 3 * 11, "cycle %llu", (unsigned long long)cycle);
	for (int i = 0; i < W; i++)
		for (int j = 0; j < S; j++) {
			uint32_t v = canvas_get_native(&known->cv, i, j);
			uint64_t n = 0, checks = 2 * cycle;

			canvas_copy_rows(seen->cv.pixels, seen->cv.stride,
					 known->cv.pixels, known->cv.stride,
					 (size_t)W * 2, S);
			canvas_put_native(&seen->cv, i, j, v ^ 0x8000);
			w.pos[1] = 0; /* each pixel from the same start */
			while (n < checks && !skywatch_sample(&w, 1, &seen->cv,
							      &known->cv))
				n++;
			if (j < top[i]) {
				CHECKF(n < cycle, "sky pixel %d,%d seen after %llu "
				       "checks (cycle %llu)", i, j,
				       (unsigned long long)n,
				       (unsigned long long)cycle);
				if (n > worst)
					worst = n;
			} else {
				CHECKF(n == checks, "water pixel %d,%d seen", i, j);
			}
		}
	/* the bound is tight: some pixel takes the whole cycle */
	CHECK(worst + 1 == cycle);
	tu_coord_fill_tag(&seen->cv, 1);
	CHECK(skywatch_sample(&w, 0, &seen->cv, &known->cv) == 1);
	/* the copy takes the sky pixels, only those */
	skywatch_copy(&w, &known->cv, &seen->cv);
	for (int i = 0; i < W; i++)
		for (int j = 0; j < S; j++)
			CHECK(tu_coord_tag(&known->cv,
					   canvas_get_native(&known->cv, i, j)) ==
			      (j < top[i]));
	CHECK(memfb_guard_ok(known));
	skywatch_fini(&w);
	memfb_free(known);
	memfb_free(seen);
}

/* After a full read, gap frames without a look; before the first, none. */
TEST(skywatch_rate_limits_full_reads)
{
	int top[4] = { 2, 2, 2, 2 };
	skywatch w;

	REQUIRE(skywatch_init(&w, top, 4, 4, 4, 1024, 8) == 0);
	CHECK(skywatch_due(&w, 0) && skywatch_cycle(&w) == 1);
	skywatch_taken(&w, 100);
	CHECK(!skywatch_due(&w, 101) && !skywatch_due(&w, 107));
	CHECK(skywatch_due(&w, 108));
	skywatch_fini(&w);
}

/*
 * The other program and the fake clock: every wait between two frames
 * first checks the frame just shown (its water all from one sky, which
 * one), then repaints the sky as the plan says.
 */
typedef struct painter {
	int64_t t;
	memfb *screen;
	memfb *sky[2]; /* tagged 0 and 1 */
	int top[64];
	int W, S;
	int frame;        /* frames seen so far */
	int paint_at;     /* the wait that paints sky 1 (-1: never) */
	int every;        /* 1: sky 1, 0, 1, ... one a wait */
	int painted;      /* the tag on the screen's sky now */
	int slow_water;   /* paint_at paints the sky, the next wait the water
			   * rows too, as a program painting a whole screen */
	int mixed;        /* frames whose water came from both skies */
	int foreign[512]; /* water pixels of each frame that are no sample */
	int water[512];   /* the tag of each frame's water */
} painter;

static void paint_sky(painter *p, int tag)
{
	for (int i = 0; i < p->W; i++)
		for (int j = 0; j < p->top[i]; j++)
			canvas_put_native(&p->screen->cv, i, j,
					  canvas_get_native(&p->sky[tag]->cv, i, j));
	p->painted = tag;
}

static void look(painter *p)
{
	int seen[2] = { 0, 0 }, foreign = 0;

	for (int i = 0; i < p->W; i++)
		for (int j = p->top[i]; j < p->S; j++) {
			uint32_t v = canvas_get_native(&p->screen->cv, i, j);
			int si, sj;

			seen[tu_coord_tag(&p->screen->cv, v)]++;
			tu_coord_decode(&p->screen->cv, v, &si, &sj);
			si &= 0x7fff;
			foreign += si >= p->W || sj >= p->top[si];
		}
	if (seen[0] && seen[1])
		p->mixed++;
	if (p->frame < (int)ARRAY_LEN(p->water)) {
		p->water[p->frame] = seen[1] ? 1 : 0;
		p->foreign[p->frame] = foreign;
	}
	p->frame++;
}

static int64_t p_now(void *ctx)
{
	return ((painter *)ctx)->t;
}

static int p_poll(void *ctx, struct pollfd *fds, nfds_t n, int timeout_ms)
{
	(void)fds;
	(void)n;
	((painter *)ctx)->t += timeout_ms > 0 ? timeout_ms * 1000000LL : 0;
	return 0;
}

static void p_sleep_until(void *ctx, int64_t t)
{
	painter *p = ctx;

	if (t > p->t)
		p->t = t;
	look(p);
	if (p->every)
		paint_sky(p, !p->painted);
	else if (p->frame - 1 == p->paint_at)
		paint_sky(p, 1);
	else if (p->slow_water && p->frame - 1 == p->paint_at + 1)
		for (int i = 0; i < p->W; i++)
			for (int j = p->top[i]; j < p->S; j++)
				canvas_put_native(&p->screen->cv, i, j,
						  canvas_get_native(&p->sky[1]->cv,
								    i, j));
}

/* Runs `frames` frames of kv on a W x S xrgb8888 screen showing sky 0;
 * display_close(0) after, so p->screen shows what the restore put back. */
static int follow_run(painter *p, const char *const *kv, int W, int S,
		      int64_t frames, loop_result *res)
{
	static const loop_clock clk_ops = { p_now, p_poll, p_sleep_until, NULL };
	loop_clock clk = clk_ops;
	loop_config cfg = { 0 };
	loop_inputs in = { 0 };
	volatile sig_atomic_t stop = 0;
	view v;
	view_steps steps;
	scene sc;
	display *d;
	char err[256];
	int rc;

	p->W = W;
	p->S = S;
	p->screen = screen_of(W, S, "xrgb8888");
	p->sky[0] = screen_of(W, S, "xrgb8888");
	p->sky[1] = screen_of(W, S, "xrgb8888");
	if (!p->screen || !p->sky[0] || !p->sky[1])
		return -1;
	tu_coord_fill_tag(&p->sky[0]->cv, 0);
	tu_coord_fill_tag(&p->sky[1]->cv, 1);
	tu_coord_fill_tag(&p->screen->cv, 0);
	tu_scene(&sc, kv);
	view_steps_default(&steps);
	if (view_init(&v, &sc, &steps, W, S, -1, err, sizeof(err)) < 0)
		return -1;
	for (int i = 0; i < W; i++)
		p->top[i] = scene_first_water_row(&v.g, i);
	d = memdisplay_new(p->screen, NULL);
	if (!d)
		return -1;
	clk.ctx = p;
	cfg.fps = 30;
	cfg.frames = frames;
	cfg.threads = 2;
	cfg.paced = 1;
	cfg.engine = RENDER_ENGINE_FIXED;
	cfg.clock = &clk;
	cfg.follow_sky = 1;
	rc = loop_run(d, &v, &cfg, &in, &stop, res, err, sizeof(err));
	display_close(d, 0);
	return rc;
}

static void painter_free(painter *p)
{
	memfb_free(p->screen);
	memfb_free(p->sky[0]);
	memfb_free(p->sky[1]);
}

/* A new sky painted after frame 5 is in the water of frame 6 (the first
 * check after it sees a repaint of the whole sky), no frame mixes the two,
 * and the restore puts back the new sky above the water found at start. */
TEST(follow_takes_a_new_sky_by_the_next_frame)
{
	static const char *const calm[] = { "waves=none", NULL };
	static const char *const waves[] = { "preset=choppy", NULL };
	const char *const *kvs[] = { calm, waves };

	for (size_t c = 0; c < ARRAY_LEN(kvs); c++) {
		painter p = { 0 };
		loop_result r;

		p.paint_at = 5;
		REQUIRE(follow_run(&p, kvs[c], 48, 36, 20, &r) == 0);
		CHECKF(p.mixed == 0, "case %zu: %d frames mixed two skies", c,
		       p.mixed);
		for (int f = 0; f < p.frame; f++)
			CHECKF(p.water[f] == (f > 5), "case %zu: frame %d from "
			       "sky %d", c, f, p.water[f]);
		CHECK(r.frames == 20 && r.skies == 1 && r.sky_reads == 1);
		for (int i = 0; i < p.W; i++)
			for (int j = 0; j < p.S; j++) {
				uint32_t v = canvas_get_native(&p.screen->cv, i, j);
				int want = j < p.top[i];

				CHECKF(v == canvas_get_native(&p.sky[want]->cv, i, j),
				       "case %zu: restored %d,%d is not sky %d", c,
				       i, j, want);
			}
		CHECK(memfb_guard_ok(p.screen));
		painter_free(&p);
	}
}

/* A program that paints the whole screen, its water rows after the sky
 * was taken: calm water, drawn only when something changed, is drawn
 * once more SKYWATCH_GAP frames after the new sky. */
TEST(follow_draws_the_water_again_after_a_whole_screen_paint)
{
	static const char *const calm[] = { "waves=none", NULL };
	painter p = { 0 };
	loop_result r;
	const int frames = 5 + SKYWATCH_GAP + 6;

	p.paint_at = 5;
	p.slow_water = 1;
	REQUIRE(follow_run(&p, calm, 48, 36, frames, &r) == 0);
	CHECK(p.mixed == 0 && r.skies == 1);
	/* the sky is taken at frame 6, the painter's water comes after it
	 * and stays on the screen until the water is drawn again */
	CHECK(p.foreign[7] > 0);
	for (int f = 0; f < p.frame; f++)
		if (f < 7 || f >= 6 + SKYWATCH_GAP)
			CHECKF(p.foreign[f] == 0, "frame %d: %d water pixels "
			       "are the painter's", f, p.foreign[f]);
	painter_free(&p);
}

/* A sky that changes between every two frames: the frames keep coming,
 * each from one sky, with one full read per SKYWATCH_GAP frames at most,
 * and the water follows the sky that many frames late at most. */
TEST(follow_a_sky_changing_every_frame_does_not_stall)
{
	static const char *const kv[] = { "preset=breeze", NULL };
	painter p = { 0 };
	loop_result r;
	const int frames = 200;
	int switches = 0;

	p.every = 1;
	p.paint_at = -1;
	REQUIRE(follow_run(&p, kv, 40, 30, frames, &r) == 0);
	/* no wait after the last frame */
	CHECK(r.frames == frames && p.frame == frames - 1);
	CHECK(p.mixed == 0);
	CHECKF(r.sky_reads <= frames / SKYWATCH_GAP + 1 && r.sky_reads >= 10,
	       "%lld full reads in %d frames", (long long)r.sky_reads, frames);
	CHECK(r.skies == r.sky_reads);
	for (int f = 1; f < p.frame; f++)
		switches += p.water[f] != p.water[f - 1];
	CHECK(switches >= 10);
	painter_free(&p);
}
