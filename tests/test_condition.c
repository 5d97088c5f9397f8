/*
 * The conditioning of docs/model.md §10.3 (render/condition.c): its box of
 * slopes, and that the reference's sample moves across the box by no more
 * than it says.
 */
#include <math.h>
#include <stdlib.h>

#include "base/pi.h"
#include "pixels/memfb.h"
#include "render/condition.h"
#include "render/fixed/fx.h"
#include "render/measure.h"
#include "render/reference.h"
#include "render/render.h"
#include "test.h"
#include "testutil.h"

typedef struct fixture {
	scene sc;
	scene_geom g;
	reference *ref;
	condition c;
} fixture;

/* Scene kv on a W x S screen, its height chosen by docs/model.md §4.7
 * if kv gives none. */
static int setup(fixture *f, const char *const *kv, int W, int S)
{
	char err[256];

	tu_scene(&f->sc, kv);
	scene_choose_eye(&f->sc, W, S, -1, err, sizeof(err));
	if (scene_geom_init(&f->g, &f->sc, W, S, -1, err, sizeof(err)) < 0)
		return -1;
	f->ref = reference_new(&f->sc, &f->g);
	if (!f->ref)
		return -1;
	return condition_init(&f->c, &f->sc, &f->g, f->ref);
}

static void teardown(fixture *f)
{
	condition_free(&f->c);
	reference_free(f->ref);
}

/* The reference's own position, through the slopes it reports. */
TEST(condition_position_at_own_slopes_is_the_sample)
{
	static const char *const kv[] = { "preset=choppy", "time=3", NULL };
	fixture f;
	int bad = 0, n = 0;

	REQUIRE(setup(&f, kv, 64, 48) == 0);
	for (int j = 0; j < 48; j++)
		for (int i = 0; i < 64; i++) {
			reference_sample s;
			double q[3], hx, hy, u, w;

			if (reference_sample_at(f.ref, i, j, &s) != REF_WATER)
				continue;
			REQUIRE(reference_slopes_at(f.ref, i, j, q, &hx, &hy));
			CHECK(reference_position_at(f.ref, i, j, hx, hy, &u, &w) ==
			      REF_WATER);
			bad += u != s.su || w != s.sw;
			n++;
		}
	CHECK(n > 500 && !bad);
	teardown(&f);
}

/* The box: one Q24 unit, plus per wave A K times the phase's half table
 * step and the entries' rounding, split by the wave's direction, and the
 * rotation pairs' unit. */
TEST(condition_slope_box_follows_the_formats)
{
	static const char *const kv[] = { "waves=none", "wave=0.01,2,0", NULL };
	fixture f;
	double q[3], hx, hy, ex, ey, ak = 0.01 * 2 * PI / 2, e, pair;

	REQUIRE(setup(&f, kv, 80, 60) == 0);
	REQUIRE(reference_slopes_at(f.ref, 40, 50, q, &hx, &hy));
	condition_slope_error(&f.c, 50, q, &ex, &ey);
	e = 2 * PI * ldexp(1, -(FX_COS_BITS + 1)) + ldexp(1, -13);
	/* the slope stage's int16 pairs: the largest unit 2^-f with
	 * A K 2^f <= 32767 */
	pair = ldexp(1, -(int)floor(log2(32767 / ak)));
	CHECKF(fabs(ex - (ak * e + 2 * ldexp(1, -24) + pair)) < 1e-3 * ex, "ex %g",
	       ex);
	CHECKF(fabs(ey - (2 * ldexp(1, -24) + pair)) < 1e-12, "ey %g", ey);
	teardown(&f);
}

/* Inside the box the sample moves no further than the corners say (the
 * map from slopes to positions is smooth at this scale). */
TEST(condition_bounds_moves_inside_the_box)
{
	static const char *const kv[] = { "preset=breeze", "projection=sphere",
					  "fov=120", "time=7", NULL };
	fixture f;
	uint64_t seed = 99;
	int bad = 0, n = 0;

	REQUIRE(setup(&f, kv, 96, 64) == 0);
	for (int j = 0; j < 64; j += 3)
		for (int i = 0; i < 96; i += 5) {
			double q[3], hx, hy, ex, ey, u, w, c;

			c = condition_at(&f.c, i, j);
			if (!reference_slopes_at(f.ref, i, j, q, &hx, &hy) ||
			    isinf(c) ||
			    reference_position_at(f.ref, i, j, hx, hy, &u, &w) !=
				    REF_WATER)
				continue;
			condition_slope_error(&f.c, j, q, &ex, &ey);
			CHECK(c > 0);
			for (int k = 0; k < 8; k++) {
				double a, b, u2, w2;

				seed = seed * 6364136223846793005ull + 1;
				a = (double)(seed >> 11) / 9007199254740992.0 * 2 - 1;
				seed = seed * 6364136223846793005ull + 1;
				b = (double)(seed >> 11) / 9007199254740992.0 * 2 - 1;
				reference_position_at(f.ref, i, j, hx + a * ex,
						      hy + b * ey, &u2, &w2);
				bad += fmax(fabs(u2 - u), fabs(w2 - w)) > c * 1.001;
				n++;
			}
		}
	CHECKF(n > 500 && !bad, "%d of %d inside the box moved further", bad, n);
	teardown(&f);
}

/* Twice the waves, twice the conditioning where the waves' terms rule. */
TEST(condition_scales_with_the_waves)
{
	static const char *const one[] = { "waves=none", "wave=0.01,2,80", NULL };
	static const char *const two[] = { "waves=none", "wave=0.02,2,80", NULL };
	fixture a, b;
	double c1, c2;

	REQUIRE(setup(&a, one, 80, 60) == 0);
	REQUIRE(setup(&b, two, 80, 60) == 0);
	c1 = condition_at(&a.c, 40, 55);
	c2 = condition_at(&b.c, 40, 55);
	CHECKF(c1 > 0 && c2 > 1.8 * c1 && c2 < 2.2 * c1, "%g, %g", c1, c2);
	teardown(&a);
	teardown(&b);
}

/* Sky is 0; flat water small but not 0; a wave the fixed renderer
 * saturates, or a pixel whose box reaches a fallback, unbounded. */
TEST(condition_sky_flat_and_unbounded)
{
	static const char *const flat[] = { "waves=none", NULL };
	static const char *const sat[] = { "waves=none", "wave=1,1,0", NULL };
	static const char *const steep[] = { "waves=none", "wave=0.3,1,90",
					     "wave=0.2,0.7,30", NULL };
	fixture f;
	int inf = 0, water = 0;

	REQUIRE(setup(&f, flat, 80, 60) == 0);
	CHECK(condition_at(&f.c, 40, 0) == 0);
	CHECKF(condition_at(&f.c, 40, 50) > 0 && condition_at(&f.c, 40, 50) < 1e-3,
	       "%g", condition_at(&f.c, 40, 50));
	teardown(&f);
	REQUIRE(setup(&f, sat, 80, 60) == 0);
	CHECK(f.c.saturated && isinf(condition_at(&f.c, 40, 50)));
	teardown(&f);
	REQUIRE(setup(&f, steep, 80, 60) == 0);
	for (int j = 30; j < 60; j++)
		for (int i = 0; i < 80; i++) {
			reference_sample s;

			if (reference_sample_at(f.ref, i, j, &s) != REF_WATER)
				continue;
			water++;
			inf += isinf(condition_at(&f.c, i, j));
		}
	CHECKF(water > 0 && inf > 0, "%d of %d unbounded", inf, water);
	teardown(&f);
}

/* Pixels of scene kv on a W x S screen where engine e breaks the claim of
 * docs/model.md §10.4, or -1 if it cannot be set up. */
static int claim_breaks(const char *const *kv, int W, int S, render_engine e)
{
	canvas_format fmt;
	fixture f;
	memfb *fb;
	render *rd;
	int32_t *map;
	char err[256];
	int bad = 0;

	if (setup(&f, kv, W, S) < 0)
		return -1;
	canvas_format_by_name("xrgb8888", &fmt);
	fb = memfb_new(W, S, &fmt, 0);
	map = malloc((size_t)W * (size_t)S * sizeof(*map));
	rd = fb ? render_new(e, &f.sc, &f.g, &fb->cv, err, sizeof(err)) : NULL;
	if (!rd || !map) {
		bad = -1;
		goto free_all;
	}
	render_samples(rd, map);
	for (int j = 0; j < S; j++)
		for (int i = 0; i < W; i++) {
			reference_sample s;
			int32_t m = map[(size_t)j * (size_t)W + (size_t)i];
			double c, d;

			if (reference_sample_at(f.ref, i, j, &s) == REF_SKY ||
			    measure_excluded(f.ref, &f.g, &s))
				continue;
			c = condition_at(&f.c, i, j);
			d = m < 0 ? HUGE_VAL
				  : fmax(abs(m % W - s.si),
					 abs(m / W - render_above_rows(rd) - s.sj));
			bad += (c < 1 && d > 1) || d > c + 1;
		}
free_all:
	render_free(rd);
	memfb_free(fb);
	free(map);
	teardown(&f);
	return bad;
}

/* Scenes of the random check that once broke the claim. */
TEST(condition_claim_holds_where_it_once_broke)
{
	/* Flat water straight down from 6 km: the sight ray's s'_y t'_x
	 * kept a few units of Q24 in the exact path, 3 to 6 px off. */
	static const char *const down[] = { "projection=sphere", "fov=8.20479",
					    "distance=1.61443", "height=6103.67",
					    "waves=none", NULL };

	/* 12 columns at fov 165 (F = 0.8 px): ratios Nw / Dn of 130 to 240
	 * are rows on the screen, and were saturated at 128 to 256. */
	static const char *const narrow[] = { "fov=164.795", "distance=88784.5",
					      "height=43.4818",
					      "sky-distance=-88784.339643680578",
					      "waves=none", NULL };

	/* 4 columns at fov 161 (F = 0.34 px): rows 200 px from the centre
	 * are ratios Nw / Dn of 650, and F in Q8 (0.340 for 0.342) put the
	 * float engine's samples 2 rows off. */
	static const char *const fq8[] = { "fov=160.616", "distance=0.161576",
					   "shore=278", "waves=none",
					   "wave=7.33377e-11,3.81602e-05,358.9,37.36",
					   NULL };

	/* Steep water in a wide sphere view: the row reaches the eye's
	 * horizon (sigma 6e4), its middle pixels' t' are 1e-5 and s' in
	 * Q24 kept hundreds of units, the fixed engine's samples 2 rows
	 * off along the row. */
	static const char *const wide[] = { "projection=sphere", "fov=164.427",
					    "distance=0.430909", "waves=none",
					    "wave=0.00160008,1927.87,99.43,30.58",
					    "wave=46.2859,10136.7,154.6,317.3",
					    "wave=8.67047,40.4172,263.9,13.68",
					    "wave=7.37432e-09,0.00569391,347.1,232.6",
					    NULL };

	/* A sphere view whose shore line falls steeply at the side: the
	 * reference samples row 35 of column 35, the renderers, 2 columns
	 * on (conditioning 3 px), a column whose sky ends above row 1, and
	 * show its row 0.  The conditioning now covers that clamp. */
	static const char *const curved[] = { "projection=sphere", "fov=155.188",
					      "distance=80230.1", "waves=none",
					      "wave=1.42784e-07,1.53506e-05,295.1,342.6",
					      "wave=1.04854e-11,4.73788e-05,208.7,139.1",
					      "wave=0.00688218,0.0473813,337.3,79.9",
					      "wave=9.62134e-05,0.0446487,291.2,289.2",
					      NULL };

	/* 12 columns at fov 158 (F = 1.18 px) with a wave the fast path
	 * does not admit: the exact path's F in Q8 put samples 770 px out
	 * 2 rows off (conditioning 0.2 px). */
	static const char *const fexact[] = { "fov=157.726", "distance=40659",
					      "waves=none",
					      "wave=4.65818e-06,0.0996606,276.2,323.4",
					      NULL };

	/* The sky at the eye's plane (Y + H = 3e-6 m): one scale for Dn and
	 * Nw left V dY 58 units of Q28, and both engines' samples 2 rows off
	 * (conditioning 0.02 px). */
	static const char *const eyeplane[] = { "fov=160.347", "distance=3.50706",
						"height=0.00884856", "shore=1178",
						"waves=none", NULL };

	/* From high above a close shore (H = 3 mm, V = 213 m): Nw's terms
	 * kept a few thousand units and cancel to a fiftieth, the fixed
	 * engine 3 rows off (conditioning 1.8 px). */
	static const char *const above[] = { "projection=sphere", "fov=1.44187",
					     "distance=0.00299981",
					     "height=213.113", "waves=none",
					     "wave=0.000396372,1.30142,351.2,67.32",
					     "time=-37146794607955.203", NULL };

	for (int e = 0; e < 2; e++) {
		render_engine en = e ? RENDER_ENGINE_FLOAT : RENDER_ENGINE_FIXED;

		CHECKF(claim_breaks(eyeplane, 13, 1561, en) == 0, "13x1561, %s",
		       e ? "float" : "fixed");
		CHECKF(claim_breaks(above, 877, 127, en) == 0, "877x127, %s",
		       e ? "float" : "fixed");

		CHECKF(claim_breaks(down, 668, 14, en) == 0, "straight down, %s",
		       e ? "float" : "fixed");
		CHECKF(claim_breaks(narrow, 12, 485, en) == 0, "12x485, %s",
		       e ? "float" : "fixed");
		CHECKF(claim_breaks(fq8, 4, 892, en) == 0, "4x892, %s",
		       e ? "float" : "fixed");
		CHECKF(claim_breaks(wide, 920, 822, en) == 0, "920x822, %s",
		       e ? "float" : "fixed");
		CHECKF(claim_breaks(curved, 40, 93, en) == 0, "40x93, %s",
		       e ? "float" : "fixed");
		CHECKF(claim_breaks(fexact, 12, 1824, en) == 0, "12x1824, %s",
		       e ? "float" : "fixed");
	}
}

