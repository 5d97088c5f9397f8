/*
 * Animation: time as phase over long uptimes, thread-count independence,
 * the plan's omissions (no normals for calm water, no blend without a
 * tint), the frame loop's counting, and the viewpoint actions' limits.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "app/loop.h"
#include "display/memdisplay.h"
#include "pixels/memfb.h"
#include "render/pool.h"
#include "render/render.h"
#include "test.h"
#include "testutil.h"
#include "app/view.h"

#include "base/pi.h"

/* Two waves whose periods divide 2 s: omega = pi and 2 pi; their
 * wavelengths l = 2 pi g / omega^2 are set in full precision below, since
 * a wavelength off by 1e-8 is a different wave after a year. */
static const char *const periodic[] = { "waves=none", "wave=0.004,6,80,10",
					"wave=0.002,1.5,120,70", NULL };

static render *make(const char *const *kv, int W, int S, memfb **screen,
		    render_engine eng)
{
	canvas_format f;
	scene sc;
	scene_geom g;
	char err[256];
	render *rd;

	canvas_format_by_name("xrgb8888", &f);
	tu_scene(&sc, kv);
	if (kv == periodic)
		for (int k = 0; k < 2; k++)
			sc.waves[k].length =
				2 * PI * SCENE_G / ((k + 1) * PI * (k + 1) * PI);
	*screen = memfb_new(W, S, &f, 8);
	if (!*screen || scene_geom_init(&g, &sc, W, S, -1, err, sizeof(err)) < 0)
		return NULL;
	tu_coord_fill(&(*screen)->cv);
	rd = render_new(eng, &sc, &g, &(*screen)->cv, err, sizeof(err));
	return rd;
}

static size_t map_diff(const int32_t *a, const int32_t *b, size_t n, int W,
		       double *maxd)
{
	size_t d = 0;

	*maxd = 0;
	for (size_t k = 0; k < n; k++)
		if (a[k] != b[k]) {
			double di = a[k] % W - b[k] % W, dj = a[k] / W - b[k] / W;
			double e = sqrt(di * di + dj * dj);

			d++;
			if (e > *maxd)
				*maxd = e;
		}
	return d;
}

/* A frame after N whole periods is the frame itself, and the motion from
 * one frame to the next is the same at 2 s, 30 days and 400 days. */
TEST(loop_time_is_a_phase_over_long_uptimes)
{
	static const int64_t uptimes[] = { 2, 30LL * 86400, 400LL * 86400,
					   1000000000 };
	const int W = 160, S = 120;
	size_t n = (size_t)W * S;
	int32_t *first = malloc(n * 4), *next0 = malloc(n * 4);
	int32_t *a = malloc(n * 4), *b = malloc(n * 4);
	memfb *screen;
	render *rd = make(periodic, W, S, &screen, RENDER_ENGINE_FIXED);

	REQUIRE(rd && first && next0 && a && b);
	for (size_t u = 0; u < ARRAY_LEN(uptimes); u++) {
		scene_time t = { uptimes[u], 250000000 };
		scene_time t2 = { uptimes[u], 250000000 + 16666667 };
		double maxd;
		size_t d;

		render_set_time(rd, t);
		render_samples(rd, a);
		render_set_time(rd, t2);
		render_samples(rd, b);
		if (u == 0) {
			memcpy(first, a, n * 4);
			memcpy(next0, b, n * 4);
			/* the waves do move within a frame */
			CHECK(map_diff(a, b, n, W, &maxd) > 0);
			continue;
		}
		/* 2^-32 turns of rounding may flip a sample on a pixel edge */
		d = map_diff(first, a, n, W, &maxd);
		CHECKF(d <= n / 2000 && maxd <= 1.5,
		       "uptime %lld s: %zu samples differ (max %.2f px)",
		       (long long)uptimes[u], d, maxd);
		d = map_diff(next0, b, n, W, &maxd);
		CHECKF(d <= n / 2000 && maxd <= 1.5,
		       "uptime %lld s, next frame: %zu samples differ",
		       (long long)uptimes[u], d);
	}
	render_free(rd);
	memfb_free(screen);
	free(first);
	free(next0);
	free(a);
	free(b);
}

/* One frame of rd into out (poisoned first) at time t: by the pool, or by
 * render_frame without one. */
static void frame_at(render *rd, pool *p, memfb *out, scene_time t)
{
	render_set_time(rd, t);
	if (p)
		CHECK(pool_frame(p, rd, &out->cv) == 0);
	else
		render_frame(rd, &out->cv);
	CHECK(memfb_guard_ok(out) && memfb_padding_ok(out, 0x5a));
}

/*
 * The same frames, byte for byte, and the same counts, for every thread
 * count and any split of the rows: odd sizes (rows fewer than the threads
 * and chunks too), the exact path, the sphere, on a sky whose every pixel
 * says where it came from; a second frame into the same page, where the
 * row hash leaves the rows that did not change.  Each pool serves the
 * renderers of every case in turn, of different widths, freed between.
 */
TEST(loop_threads_give_identical_frames)
{
	static const char *const choppy[] = { "preset=choppy",
					      "reflectance=fresnel", NULL };
	static const char *const steep[] = { "waves=none", "wave=0.015,1.0,80",
					     "wave=0.008,0.5,130", NULL };
	static const char *const sphere[] = { "preset=breeze",
					      "projection=sphere", "fov=120", NULL };
	static const char *const calm[] = { "preset=calm", NULL };
	static const char *const tiny[] = { "preset=choppy", "shore=3", NULL };
	static const struct {
		const char *const *kv;
		int W, S;
	} cases[] = { { choppy, 97, 71 },  { steep, 161, 123 }, { sphere, 131, 97 },
		      { calm, 203, 151 },  { tiny, 7, 5 },    { steep, 53, 37 },
		      { choppy, 301, 211 } };
	static const int counts[] = { 1, 2, 3, 4, 7 };
	pool *p[ARRAY_LEN(counts)];

	for (size_t c = 0; c < ARRAY_LEN(counts); c++)
		REQUIRE((p[c] = pool_new(counts[c])));
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const int W = cases[k].W, S = cases[k].S;
		/* then 2 ms later (some rows change), then the same again */
		const scene_time t[3] = { { 100, 0 }, { 100, 2000000 }, { 100, 2000000 } };
		memfb *screen, *ref[3], *out;
		render *rd = make(cases[k].kv, W, S, &screen, RENDER_ENGINE_FIXED);
		render_stats st[3];

		REQUIRE(rd);
		for (int f = 0; f < 3; f++) {
			REQUIRE((ref[f] = memfb_new(W, S, &screen->cv.fmt, 8)));
			memfb_poison(ref[f], 0x5a);
		}
		memfb_free(screen);
		/* every frame into one page, as the pool's below */
		for (int f = 0; f < 3; f++) {
			frame_at(rd, NULL, ref[2], t[f]);
			st[f] = *render_get_stats(rd);
			memcpy(ref[f]->mem, ref[2]->mem, ref[2]->body + 2 * MEMFB_GUARD);
		}
		CHECK(st[2].rows_skipped > 0);
		render_free(rd);
		for (size_t c = 0; c < ARRAY_LEN(counts); c++) {
			rd = make(cases[k].kv, W, S, &screen, RENDER_ENGINE_FIXED);
			REQUIRE(rd);
			out = memfb_new(W, S, &screen->cv.fmt, 8);
			memfb_free(screen);
			REQUIRE(out);
			memfb_poison(out, 0x5a);
			for (int f = 0; f < 3; f++) {
				const render_stats *s = render_get_stats(rd);

				frame_at(rd, p[c], out, t[f]);
				CHECKF(!memcmp(out->mem, ref[f]->mem,
					       ref[f]->body + 2 * MEMFB_GUARD),
				       "%dx%d, frame %d: %d threads differ from one",
				       W, S, f, counts[c]);
				CHECKF(s->water == st[f].water &&
					       s->rows_skipped == st[f].rows_skipped &&
					       s->normals == st[f].normals &&
					       s->fallback == st[f].fallback &&
					       s->fast == st[f].fast,
				       "%dx%d, frame %d: %d threads count otherwise",
				       W, S, f, counts[c]);
			}
			render_free(rd);
			memfb_free(out);
		}
		for (int f = 0; f < 3; f++)
			memfb_free(ref[f]);
	}
	for (size_t c = 0; c < ARRAY_LEN(counts); c++)
		pool_free(p[c]);
}

/* Calm water computes no normals; a scene without tint blends nothing. */
TEST(loop_plan_leaves_out_unused_stages)
{
	static const struct {
		const char *kv[4];
		int normals, blend;
	} cases[] = {
		{ { "waves=none", NULL }, 0, 0 },
		{ { "preset=breeze", NULL }, 1, 0 },
		{ { "waves=none", "reflectance=0.7", NULL }, 0, 1 },
		{ { "preset=calm", "water-colour=203040", NULL }, 1, 1 },
	};
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		memfb *screen;
		render *rd = make(cases[k].kv, 64, 48, &screen, RENDER_ENGINE_FIXED);
		const render_stats *st;

		REQUIRE(rd);
		render_frame(rd, &screen->cv);
		st = render_get_stats(rd);
		CHECKF((st->normals > 0) == cases[k].normals, "case %zu normals %llu",
		       k, (unsigned long long)st->normals);
		CHECKF((st->blended > 0) == cases[k].blend, "case %zu blended %llu",
		       k, (unsigned long long)st->blended);
		render_free(rd);
		memfb_free(screen);
	}
}

static int run_loop(const char *const *kv, int64_t frames, int paced,
		    loop_result *res)
{
	canvas_format f;
	memfb *screen;
	display *d;
	view v;
	view_steps steps;
	scene sc;
	loop_config cfg = { 0 };
	loop_inputs in = { 0 };
	volatile sig_atomic_t stop = 0;
	char err[256];
	int rc;

	canvas_format_by_name("rgb565", &f);
	screen = memfb_new(40, 30, &f, 0);
	if (!screen)
		return -1;
	tu_coord_fill(&screen->cv);
	d = memdisplay_new(screen, NULL);
	tu_scene(&sc, kv);
	view_steps_default(&steps);
	if (!d || view_init(&v, &sc, &steps, 40, 30, -1, err, sizeof(err)) < 0)
		return -1;
	cfg.fps = 200;
	cfg.frames = frames;
	cfg.threads = 2;
	cfg.paced = paced;
	cfg.engine = RENDER_ENGINE_FIXED;
	rc = loop_run(d, &v, &cfg, &in, &stop, res, err, sizeof(err));
	display_close(d, 0);
	memfb_free(screen);
	return rc;
}

/* Waves render every frame; on a display calm water is rendered once,
 * then only counted; an image run writes every frame. */
TEST(loop_counts_and_skips_unchanged_frames)
{
	static const char *const waves[] = { "preset=breeze", NULL };
	static const char *const calm[] = { "waves=none", NULL };
	loop_result r;

	REQUIRE(run_loop(waves, 12, 0, &r) == 0);
	CHECK(r.frames == 12 && r.rendered == 12 && r.normals > 0);
	REQUIRE(run_loop(calm, 12, 0, &r) == 0);
	CHECKF(r.frames == 12 && r.rendered == 12 && r.normals == 0,
	       "calm image run: %lld frames, %lld rendered", (long long)r.frames,
	       (long long)r.rendered);
	/* paced at 200 fps: 60 ms */
	REQUIRE(run_loop(calm, 12, 1, &r) == 0);
	CHECKF(r.frames == 12 && r.rendered == 1 && r.normals == 0,
	       "calm: %lld frames, %lld rendered", (long long)r.frames,
	       (long long)r.rendered);
}

TEST(loop_view_actions_stay_valid)
{
	view v;
	view_steps steps;
	scene sc;
	char err[256], msg[256];
	int refused = 0, msgs = 0;

	scene_defaults(&sc);
	view_steps_default(&steps);
	REQUIRE(view_init(&v, &sc, &steps, 320, 200, -1, err, sizeof(err)) == 0);
	/* holding 'wider' runs into the 170 degree limit: refused, said once */
	for (int k = 0; k < 100; k++) {
		view_result r = view_apply(&v, ACTION_WIDER, msg, sizeof(msg));

		if (r == VIEW_REFUSED) {
			refused++;
			msgs += msg[0] != '\0';
		}
		CHECK(v.cur.fov_deg <= 170);
	}
	CHECK(refused > 0 && msgs == 1);
	/* lowering the eye forever never makes an invalid scene */
	for (int k = 0; k < 500; k++) {
		scene_geom g;

		view_apply(&v, ACTION_HEIGHT_DOWN, msg, sizeof(msg));
		CHECK(scene_geom_init(&g, &v.cur, 320, 200, -1, err, sizeof(err)) == 0);
	}
	CHECK(view_apply(&v, ACTION_RESET, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(v.cur.V == sc.V && v.cur.fov_deg == sc.fov_deg);
	CHECK(view_apply(&v, ACTION_PAUSE, msg, sizeof(msg)) == VIEW_PAUSE &&
	      v.paused);
	CHECK(view_apply(&v, ACTION_PAUSE, msg, sizeof(msg)) == VIEW_PAUSE &&
	      !v.paused);
	CHECK(view_apply(&v, ACTION_CALMER, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(fabs(v.cur.waves[0].amplitude - sc.waves[0].amplitude / 1.25) < 1e-12);
}

/* A row left as it was at a new time (one the engine says the waves
 * cannot move, render.c's row_gen_for) shows what a full frame of that
 * time writes, byte for byte, for both table engines, with and without
 * Fresnel; some rows are left, and not all. */
TEST(loop_rows_left_at_a_new_time_are_right)
{
	static const char *const kv[2][4] = {
		{ "preset=calm", "height=3", NULL },
		{ "preset=calm", "height=3", "reflectance=fresnel", NULL },
	};
	static const render_engine eng[2] = { RENDER_ENGINE_FIXED,
					      RENDER_ENGINE_FLOAT };

	for (int e = 0; e < 2; e++)
		for (int f = 0; f < 2; f++) {
			memfb *screen, *full;
			render *rd = make(kv[f], 320, 240, &screen, eng[e]);
			const render_stats *st;
			scene_time t1 = { 5, 0 }, t2 = { 5, 500000000 };
			canvas *cv;
			size_t bytes;
			uint64_t left;

			REQUIRE(rd);
			cv = &screen->cv;
			bytes = (size_t)cv->height * cv->stride;
			full = memfb_new(cv->width, cv->height, &cv->fmt, 8);
			REQUIRE(full);
			memcpy(full->cv.pixels, cv->pixels, bytes);
			st = render_get_stats(rd);
			render_set_time(rd, t1);
			render_frame(rd, cv);
			render_set_time(rd, t2);
			render_frame(rd, cv);
			left = st->rows_skipped;
			/* the other page: every row written at t2 */
			render_frame(rd, &full->cv);
			CHECK(st->rows_skipped == 0);
			CHECKF(f ? left == 0 : left > 0 && left < (uint64_t)render_rows(rd),
			       "%s%s: %llu of %d rows left",
			       render_engine_name(eng[e]), f ? " fresnel" : "",
			       (unsigned long long)left, render_rows(rd));
			CHECK(!memcmp(cv->pixels, full->cv.pixels, bytes));
			render_free(rd);
			memfb_free(screen);
			memfb_free(full);
		}
}

/* A row whose samples did not change is not rewritten; after an
 * invalidation it is. */
TEST(loop_unchanged_rows_are_not_rewritten)
{
	static const char *const kv[] = { "preset=breeze", NULL };
	memfb *screen;
	render *rd = make(kv, 64, 48, &screen, RENDER_ENGINE_FIXED);
	const render_stats *st;
	scene_time t = { 5, 0 };
	uint32_t probe;

	REQUIRE(rd);
	st = render_get_stats(rd);
	render_set_time(rd, t);
	render_frame(rd, &screen->cv);
	CHECK(st->rows_skipped == 0);
	render_frame(rd, &screen->cv);
	CHECKF(st->rows_skipped == (uint64_t)render_rows(rd),
	       "skipped %llu of %d", (unsigned long long)st->rows_skipped,
	       render_rows(rd));
	/* someone else wrote the page: without invalidation it would stay */
	probe = canvas_get_native(&screen->cv, 10, 47);
	canvas_put_native(&screen->cv, 10, 47, probe ^ 1);
	render_invalidate(rd);
	render_frame(rd, &screen->cv);
	CHECK(st->rows_skipped == 0);
	CHECK(canvas_get_native(&screen->cv, 10, 47) == probe);
	render_free(rd);
	memfb_free(screen);
}
