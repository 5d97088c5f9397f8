/*
 * Stiff and extreme cases: for each, every engine renders a coordinate sky
 * into a guarded, padded, poisoned buffer, and the test checks that
 * nothing was written outside the water (guards, padding, sky rows
 * byte-identical), that every water pixel shows a pixel of the saved sky,
 * and, where the case is well-conditioned, that the fast engines are
 * within the accuracy bound of the reference (at most 1 px on 99.5 % of
 * the water, 2 px outside fallbacks and clamps).  Ill-conditioned cases
 * report their conditioning instead (docs/model.md §10.3).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/measure.h"
#include "pixels/memfb.h"
#include "render/reference.h"
#include "render/render.h"
#include "test.h"
#include "testutil.h"

typedef struct xcase {
	const char *name;
	const char *kv[7];
	int W, S;
	int well_conditioned; /* hold the fast engines to the bound */
} xcase;

static const xcase cases[] = {
	{ "grazing", { "height=0.01", "distance=1000", "preset=breeze", NULL },
	  160, 120, 0 },
	{ "straight-down", { "height=10", "distance=0.001", "fov=90",
			     "preset=breeze", NULL },
	  160, 120, 1 },
	{ "shore-1px-below-vanishing", { "shore=91", "preset=calm", NULL }, 160,
	  120, 0 },
	{ "shore-at-bottom", { "shore=119", "preset=breeze", NULL }, 160, 120, 1 },
	{ "Y-near-minus-H", { "fov=170", "sky-distance=-29.8", "preset=calm",
			      NULL },
	  160, 120, 0 },
	{ "steep-fallback-dive", { "waves=none", "wave=0.3,1.0,90",
				   "wave=0.2,0.7,30", NULL },
	  160, 120, 0 },
	{ "tiny-wavelength", { "waves=none", "wave=0.00002,0.001,70", NULL }, 160,
	  120, 0 },
	{ "huge-wavelength", { "waves=none", "wave=50,100000,80", NULL }, 160,
	  120, 1 },
	{ "fov-1", { "fov=1", "distance=3000", "height=2", "shore=70",
		     "preset=calm", NULL },
	  160, 120, 1 },
	{ "fov-170", { "fov=170", "preset=breeze", NULL }, 160, 120, 1 },
	{ "sphere-fov-170", { "fov=170", "projection=sphere", "preset=breeze",
			      NULL },
	  160, 120, 1 },
	{ "sphere-grazing", { "projection=sphere", "height=0.05",
			      "distance=500", "preset=breeze", NULL },
	  160, 120, 0 },
	{ "7x5", { "preset=breeze", "shore=3", NULL }, 7, 5, 1 },
	{ "2x2", { "preset=breeze", "shore=1", "height=5", "distance=5", NULL },
	  2, 2, 1 },
	{ "huge-H-small-V", { "distance=1e6", "height=0.001", "preset=calm",
			      NULL },
	  160, 120, 0 },
	{ "small-H-huge-V", { "distance=0.001", "height=1e6", "fov=100",
			      "preset=calm", NULL },
	  160, 120, 1 },
	{ "huge-Y", { "sky-distance=1e9", "height=2", "preset=calm", NULL }, 160,
	  120, 0 },
	{ "tiny-everything", { "distance=0.001", "height=0.001",
			       "wave=0.000001,0.0005,90", NULL },
	  160, 120, 0 },
	{ "time-0", { "preset=choppy", "time=0", NULL }, 160, 120, 1 },
	{ "time-1e6", { "preset=choppy", "time=1e6", NULL }, 160, 120, 1 },
	{ "time-1e9", { "preset=choppy", "time=1e9", NULL }, 160, 120, 1 },
};

static const render_engine engines[] = { RENDER_ENGINE_FIXED, RENDER_ENGINE_FLOAT,
					RENDER_ENGINE_REFERENCE };

/* Renders sc on a W x S coordinate sky with every engine and checks the
 * invariants.  Returns the number of water pixels. */
static size_t check_invariants(const char *name, const scene *sc,
			       const scene_geom *g, const char *format)
{
	const int W = g->W, S = g->S;
	canvas_format fmt;
	size_t water = 0;
	/* mirror: every virtual row above the sky (docs/model.md §5.8) is a
	 * copy of a sky pixel of its column, which the coordinate sky names */
	scene msc = *sc;

	msc.above = SCENE_ABOVE_MIRROR;

	canvas_format_by_name(format, &fmt);
	for (size_t e = 0; e < ARRAY_LEN(engines); e++) {
		memfb *fb = memfb_new(W, S, &fmt, 11), *pristine;
		reference *ref = reference_new(&msc, g);
		render *rd;
		char err[256];
		int bad_write = 0, bad_sample = 0;

		pristine = memfb_new(W, S, &fmt, 0);
		if (!fb || !pristine || !ref)
			abort();
		memfb_poison(fb, 0xc3);
		tu_coord_fill(&fb->cv);
		tu_coord_fill(&pristine->cv);
		rd = render_new(engines[e], &msc, g, &fb->cv, err, sizeof(err));
		if (!rd)
			abort();
		render_frame(rd, &fb->cv);
		CHECKF(memfb_guard_ok(fb), "%s %s: guard", name,
		       render_engine_name(engines[e]));
		CHECKF(memfb_padding_ok(fb, 0xc3), "%s %s: padding", name,
		       render_engine_name(engines[e]));
		water = 0;
		for (int j = 0; j < S; j++)
			for (int i = 0; i < W; i++) {
				uint32_t v = canvas_get_native(&fb->cv, i, j);
				int si, sj;
				reference_sample s;

				if (reference_sample_at(ref, i, j, &s) == REF_SKY) {
					bad_write +=
						v != canvas_get_native(&pristine->cv, i, j);
					continue;
				}
				water++;
				tu_coord_decode(&fb->cv, v, &si, &sj);
				bad_sample += si >= W || sj >= S ||
					      sj >= reference_first_water_row(ref, si);
			}
		CHECKF(!bad_write, "%s %s: %d sky pixels written", name,
		       render_engine_name(engines[e]), bad_write);
		CHECKF(!bad_sample, "%s %s: %d samples outside the saved sky", name,
		       render_engine_name(engines[e]), bad_sample);
		render_free(rd);
		reference_free(ref);
		memfb_free(fb);
		memfb_free(pristine);
	}
	return water;
}

TEST(extreme_cases_stay_inside_and_within_bounds)
{
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const xcase *c = &cases[k];
		scene sc;
		scene_geom g;
		char err[256];

		tu_scene(&sc, c->kv);
		if (scene_geom_init(&g, &sc, c->W, c->S, -1, err, sizeof(err)) < 0) {
			test_fail(__FILE__, __LINE__, "%s: %s", c->name, err);
			continue;
		}
		if (!check_invariants(c->name, &sc, &g, k % 2 ? "rgb565" : "xrgb8888"))
			test_fail(__FILE__, __LINE__, "%s: no water", c->name);
		for (size_t e = 0; e < 2; e++) {
			measure_result m;

			if (measure_compare(engines[e], &sc, c->W, c->S, -1, 0, &m,
					    err, sizeof(err)) < 0) {
				test_fail(__FILE__, __LINE__, "%s: %s", c->name, err);
				continue;
			}
			if (c->well_conditioned) {
				CHECKF((double)m.within1 >= 0.995 * (double)m.water &&
					       m.max <= 2,
				       "%s %s: %zu/%zu within 1 px, max %.2f px "
				       "(conditioning p99 %.2f px)",
				       c->name, render_engine_name(engines[e]),
				       m.within1, m.water, m.max, m.cond_p99);
			}
		}
	}
}

/* A screen without room for both sky and water is refused, not drawn. */
TEST(extreme_screens_too_small_are_refused)
{
	static const int sizes[][2] = { { 1, 1 }, { 5, 1 }, { 0, 10 } };

	for (size_t k = 0; k < ARRAY_LEN(sizes); k++) {
		scene sc;
		scene_geom g;
		char err[256] = "";

		scene_defaults(&sc);
		CHECK(scene_geom_init(&g, &sc, sizes[k][0], sizes[k][1], -1, err,
				      sizeof(err)) == -1);
		CHECK(strstr(err, "too small") != NULL);
	}
}

/* The largest screen the renderer is meant for (4096x2160): the fast
 * engines stay inside it. */
TEST(extreme_4096x2160_stays_inside)
{
	const int W = 4096, S = 2160;
	canvas_format fmt;
	scene sc;
	scene_geom g;
	char err[256];
	memfb *fb;

	scene_defaults(&sc);
	scene_set(&sc, "preset", "choppy", err, sizeof(err));
	canvas_format_by_name("xrgb8888", &fmt);
	REQUIRE(scene_geom_init(&g, &sc, W, S, -1, err, sizeof(err)) == 0);
	fb = memfb_new(W, S, &fmt, 64);
	REQUIRE(fb);
	for (size_t e = 0; e < 2; e++) {
		render *rd;
		int bad = 0;

		memfb_poison(fb, 0x77);
		tu_coord_fill(&fb->cv);
		rd = render_new(engines[e], &sc, &g, &fb->cv, err, sizeof(err));
		REQUIRE(rd);
		render_frame(rd, &fb->cv);
		CHECK(memfb_guard_ok(fb) && memfb_padding_ok(fb, 0x77));
		for (int j = 0; j < g.shore_row; j++)
			for (int i = 0; i < W; i += 7) {
				int si, sj;

				tu_coord_decode(&fb->cv, canvas_get_native(&fb->cv, i, j),
						&si, &sj);
				bad += si != i || sj != j;
			}
		for (int j = g.shore_row; j < S; j += 3)
			for (int i = 0; i < W; i += 5) {
				int si, sj;

				tu_coord_decode(&fb->cv, canvas_get_native(&fb->cv, i, j),
						&si, &sj);
				bad += si >= W || sj >= g.shore_row;
			}
		CHECKF(!bad, "%s: %d bad pixels", render_engine_name(engines[e]), bad);
		render_free(rd);
	}
	memfb_free(fb);
}
