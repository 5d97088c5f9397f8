/*
 * The fast renderers against the reference: the accuracy bound (at most
 * 1 px on 99.5 % of the water, 2 px outside fallbacks and clamps) on the
 * report's scenes, the constant tables against libm, every kernel set
 * against the portable C one and REFLECT_KERNEL's choice of a set, and the
 * stiff and extreme cases (no overflow, no sample outside the saved sky, no
 * write outside the water).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/fixed/fx.h"
#include "render/measure.h"
#include "pixels/memfb.h"
#include "render/reference.h"
#include "render/render.h"
#include "render/simd.h"
#include "render/fixed/fixed.h"
#include "render/float.h"
#include "render/tables.h"
#include "test.h"
#include "testutil.h"

#include "base/pi.h"

TEST(fixed_tables_match_libm)
{
	double worst = 0;

	for (int k = 0; k < FX_COS_SIZE; k++) {
		double want = cos(2 * PI * k / FX_COS_SIZE) * 16384;

		CHECKF(fabs(fx_cos_table[k] - want) <= 0.5 + 1e-9, "cos %d", k);
	}
	for (int k = 0; k <= FX_ATAN_SIZE; k++) {
		double want = atan((double)k / FX_ATAN_SIZE) / (2 * PI) * 4294967296.0;

		CHECKF(fabs((double)fx_atan_table[k] - want) <= 0.5 + 1e-6,
		       "atan %d", k);
	}
	for (int k = 1; k <= FX_ATANR_SIZE; k++) {
		double s = (double)k * FX_ATANR_RANGE / FX_ATANR_SIZE;
		double want = atan(sqrt(s)) / sqrt(s) * (1 << 30);

		if (fabs(fx_atanr_table[k] - want) > worst)
			worst = fabs(fx_atanr_table[k] - want);
	}
	CHECKF(worst <= 0.5 + 1e-6, "atanr worst %g", worst);
}

typedef struct acc_case {
	const char *name;
	const char *kv[8];
	int W, S;
} acc_case;

/* The report's scenes, smaller where the reference would be slow. */
static const acc_case acc_cases[] = {
	{ "calm", { "waves=none", NULL }, 320, 200 },
	{ "gentle", { NULL }, 320, 200 },
	{ "steep", { "waves=none", "wave=0.08,1.0,80", "wave=0.04,0.5,130", NULL },
	  320, 200 },
	{ "grazing", { "height=0.3", "distance=200", NULL }, 320, 200 },
	{ "far-shore", { "height=2", "distance=30", "sky-distance=20000", NULL },
	  320, 200 },
	{ "sphere", { "projection=sphere", "fov=120", NULL }, 320, 200 },
	{ "wide", { "fov=160", "height=3", NULL }, 320, 200 },
	{ "narrow", { "fov=5", "distance=300", "height=2", "shore=120", NULL },
	  320, 200 },
	{ "down", { "distance=0.2", "height=5", "fov=90", NULL }, 320, 200 },
	{ "odd", { NULL }, 23, 7 },
};

static void check_accuracy(render_engine engine)
{
	for (size_t k = 0; k < ARRAY_LEN(acc_cases); k++) {
		const acc_case *c = &acc_cases[k];
		measure_result m;
		scene sc;
		char err[256];

		tu_scene(&sc, c->kv);
		sc.time.sec = 7;
		if (measure_compare(engine, &sc, c->W, c->S, -1, 0, &m, err,
				    sizeof(err)) < 0) {
			test_fail(__FILE__, __LINE__, "%s: %s", c->name, err);
			continue;
		}
		/* the bound: <= 1 px on 99.5 % of the water, <= 2 px outside
		 * fallbacks and clamps */
		CHECKF((double)m.within1 >= 0.995 * (double)m.water,
		       "%s %s: only %zu of %zu within 1 px", render_engine_name(engine),
		       c->name, m.within1, m.water);
		CHECKF(m.max <= 2, "%s %s: max error %.2f px (mean %.4f p99 %.2f)",
		       render_engine_name(engine), c->name, m.max, m.mean, m.p99);
	}
}

TEST(fixed_accuracy_against_reference)
{
	check_accuracy(RENDER_ENGINE_FIXED);
}

TEST(float_accuracy_against_reference)
{
	check_accuracy(RENDER_ENGINE_FLOAT);
}

TEST(fixed_cossin_table_matches_libm)
{
	for (int k = 0; k < FX_COS_SIZE; k++) {
		uint32_t v = fx_cossin_table[k];

		CHECKF(fx_cossin_c(v) == fx_cos_table[k], "cos %d", k);
		CHECKF(fabs(fx_cossin_s(v) - sin(2 * PI * k / FX_COS_SIZE) * 16384) <=
			       0.5 + 1e-9,
		       "sin %d", k);
	}
}

TEST(fixed_recip_table_matches_libm)
{
	for (int k = 0; k < FX_RECIP_SIZE; k++) {
		double want = 4294967296.0 / (1 + (k + 0.5) / FX_RECIP_SIZE);

		CHECKF(fabs((double)fx_recip_table[k] - want) <= 0.5 + 1e-6,
		       "recip %d", k);
	}
}

/* The Fresnel reciprocal square roots: every entry against libm, and the
 * worst relative error over each entry's interval of [1, 4), endpoints
 * included, within the 2^-10 that fx.h states. */
TEST(fixed_rsqrt_table_matches_libm)
{
	double worst = 0;

	for (int k = 0; k < FX_RSQRT_SIZE; k++) {
		double lo = 1 + (double)k / (1 << FX_RSQRT_BITS);
		double hi = 1 + (double)(k + 1) / (1 << FX_RSQRT_BITS);
		double want = 65536 / sqrt(1 + (k + 0.5) / (1 << FX_RSQRT_BITS));
		double y = fx_rsqrt_table[k] / 65536.0;

		CHECKF(fabs(fx_rsqrt_table[k] - want) <= 0.5 + 1e-9, "rsqrt %d", k);
		worst = fmax(worst, fmax(fabs(y * sqrt(lo) - 1), fabs(y * sqrt(hi) - 1)));
	}
	CHECKF(worst <= 1.0 / 1024 + 1e-12, "rsqrt worst relative error %g", worst);
}

/* Schlick's term by the cosine: every entry against libm, entry 0 = 256
 * (the branch-free B <= 0 case relies on it), and the worst error over
 * each step of c within the 0.65 (Q8 units) that fx.h states. */
TEST(fixed_schlick_table_matches_libm)
{
	double worst = 0;

	for (int k = 0; k <= FX_SCHLICK_SIZE; k++) {
		double c = k < FX_SCHLICK_SIZE ? (k + 0.5) / FX_SCHLICK_SIZE : 1;
		double lo = (double)k / FX_SCHLICK_SIZE;
		double hi = k < FX_SCHLICK_SIZE ? (double)(k + 1) / FX_SCHLICK_SIZE : 1;
		double v = fx_schlick_table[k];

		CHECKF(fabs(v - 256 * (0.02 + 0.98 * pow(1 - c, 5))) <= 0.5 + 1e-9,
		       "schlick %d", k);
		worst = fmax(worst, fmax(fabs(v - 256 * (0.02 + 0.98 * pow(1 - lo, 5))),
					 fabs(v - 256 * (0.02 + 0.98 * pow(1 - hi, 5)))));
	}
	CHECK(fx_schlick_table[0] == 256);
	CHECKF(worst <= 0.65, "schlick worst error %g/256", worst);
}

/* Scenes for the row-level tests: every path of rfixed_row (fast rows,
 * exact rows, fallbacks, dives, clamps, sphere), odd widths for the SIMD
 * tails. */
typedef struct row_case {
	const char *name;
	const char *kv[12];
	int W, S;
} row_case;

static const row_case row_cases[] = {
	{ "breeze", { "preset=breeze", NULL }, 203, 120 },
	{ "calm", { "preset=calm", NULL }, 160, 100 },
	{ "flat", { "waves=none", NULL }, 97, 60 },
	{ "steep", { "waves=none", "wave=0.08,1.0,80", "wave=0.04,0.5,130", NULL },
	  160, 100 },
	{ "grazing", { "preset=breeze", "height=0.3", "distance=200", NULL }, 161,
	  100 },
	{ "far-shore", { "preset=breeze", "height=2", "sky-distance=20000", NULL },
	  150, 90 },
	{ "wide", { "preset=choppy", "fov=160", "height=3", NULL }, 143, 80 },
	{ "eight-waves",
	  { "waves=none", "wave=0.003,2.1,80", "wave=0.0016,1.1,112",
	    "wave=0.0006,0.5,60", "wave=0.00025,0.21,95", "wave=0.001,3,10",
	    "wave=0.0005,0.7,170", "wave=0.0002,0.3,45", "wave=0.0001,0.1,130",
	    NULL },
	  131, 90 },
	{ "sphere", { "projection=sphere", "fov=120", "preset=breeze", NULL }, 120,
	  80 },
	/* an odd width (the centre column, the SIMD tails), calm water, and
	 * a tall wide view whose columns hold water as a band */
	{ "sphere-odd", { "projection=sphere", "fov=120", "preset=breeze", NULL },
	  121, 77 },
	{ "sphere-calm", { "projection=sphere", "preset=calm", NULL }, 97, 61 },
	{ "sphere-band", { "projection=sphere", "fov=170", "preset=breeze", NULL },
	  61, 150 },
	{ "odd", { "preset=breeze", NULL }, 23, 7 },
	/* slopes of a few tenths: delta up to ~0.4, three Newton steps; a
	 * chunk of RF_CHUNK and an odd one per row */
	{ "choppy-three-steps",
	  { "waves=none", "wave=0.015,1.0,80", "wave=0.008,0.5,130",
	    "wave=0.004,0.3,40", NULL },
	  613, 96 },
	/* an eye 1 m back: rows on two and three Newton steps, and exact
	 * ones */
	{ "near", { "preset=breeze", "distance=1", NULL }, 331, 200 },
	/* slopes saturated at FX_SLOPE_MAX, most pixels falling back: the
	 * exact kernels' lanes left to C */
	{ "saturated",
	  { "waves=none", "wave=1,1.0,80", "wave=0.8,0.7,100", "wave=0.5,0.5,20",
	    NULL },
	  97, 60 },
};

typedef struct rowrun {
	uint32_t *idx; /* every row's indices, nrows * (W + guard) */
	engine_stats st;
} rowrun;

#define ROW_GUARD 5
#define POISON 0xdeadbeefu

/* Every row of tables t at time `sec` with the given flags and kernel
 * set; 0 on success, -1 if a guard entry after a row was written. */
static int run_rows_k(const tables *t, double sec, unsigned flags,
		      simd_set simd, rowrun *out)
{
	size_t stride = (size_t)t->W + ROW_GUARD;
	rfixed_frame fr;
	scene_time tm = { (int64_t)sec, (int32_t)((sec - floor(sec)) * 1e9) };

	rfixed_frame_init(&fr, t, tm, 0);
	fr.flags = flags;
	fr.simd = simd;
	memset(&out->st, 0, sizeof(out->st));
	out->idx = malloc((size_t)t->nrows * stride * sizeof(*out->idx));
	if (!out->idx)
		return -1;
	for (size_t k = 0; k < (size_t)t->nrows * stride; k++)
		out->idx[k] = POISON;
	for (int r = 0; r < t->nrows; r++) {
		const tables_row *row = &t->rows[r];
		uint32_t *idx = out->idx + (size_t)r * stride;

		rfixed_row(t, &fr, row, idx, NULL, &out->st);
		for (int g = row->last - row->first; g < t->W + ROW_GUARD; g++)
			if (idx[g] != POISON)
				return -1;
	}
	return 0;
}

/* The same with the machine's best kernels. */
static int run_rows(const tables *t, double sec, unsigned flags, rowrun *out)
{
	return run_rows_k(t, sec, flags, simd_best(), out);
}

/* The float engine's indices of every row (its slope stage with kernel
 * set simd), rows W apart. */
static void float_rows(const tables *t, simd_set simd, uint32_t *idx)
{
	rfloat_frame fr;
	engine_stats st = { 0 };

	rfloat_frame_init(&fr, t, (scene_time){ 4, 250000000 });
	fr.simd = simd;
	for (int r = 0; r < t->nrows; r++)
		rfloat_row(t, &fr, &t->rows[r], idx + (size_t)r * (size_t)t->W, NULL,
			   &st);
}

static tables *row_tables(const row_case *c, scene_geom *g)
{
	scene sc;
	char err[256];

	tu_scene(&sc, c->kv);
	if (scene_geom_init(g, &sc, c->W, c->S, -1, err, sizeof(err)) < 0) {
		test_fail(__FILE__, __LINE__, "%s: %s", c->name, err);
		return NULL;
	}
	return tables_build(&sc, g);
}

/* Kernel set s against C on every row of t at time sec, with the frame
 * flags given (RFIXED_EXACT: every row by the exact path); returns the
 * pixels that s did in an exact kernel's lanes. */
static uint64_t check_set(const tables *t, const char *name, double sec,
			  simd_set s, unsigned flags)
{
	size_t stride = (size_t)t->W + ROW_GUARD, diff = 0;
	rowrun a, b;
	uint64_t lanes;

	CHECKF(run_rows_k(t, sec, flags, s, &a) == 0, "%s: guard (%s)", name,
	       simd_name(s));
	CHECKF(run_rows_k(t, sec, flags, SIMD_C, &b) == 0, "%s: guard (c)",
	       name);
	for (size_t q = 0; q < (size_t)t->nrows * stride; q++)
		diff += a.idx && b.idx && a.idx[q] != b.idx[q];
	CHECKF(diff == 0, "%s t=%g flags %u: %zu indices differ (%s vs c)", name,
	       sec, flags, diff, simd_name(s));
	CHECK(b.st.exact_lanes == 0);
	lanes = a.st.exact_lanes;
	a.st.exact_lanes = 0;
	CHECKF(!memcmp(&a.st, &b.st, sizeof(a.st)),
	       "%s %s: counts differ (fallback %llu/%llu dive %llu/%llu "
	       "clamped %llu/%llu)",
	       name, simd_name(s), (unsigned long long)a.st.fallback,
	       (unsigned long long)b.st.fallback, (unsigned long long)a.st.dive,
	       (unsigned long long)b.st.dive, (unsigned long long)a.st.clamped,
	       (unsigned long long)b.st.clamped);
	free(a.idx);
	free(b.idx);
	return lanes;
}

/* Every SIMD kernel set this machine runs against the portable C one:
 * the same indices and counts, bit for bit, and no write past a row; and
 * the float engine's rows, whose slope stage is the same kernels'. */
TEST(fixed_kernels_agree_bit_for_bit)
{
	for (size_t k = 0; k < ARRAY_LEN(row_cases); k++) {
		const row_case *c = &row_cases[k];
		scene_geom g;
		tables *t = row_tables(c, &g);
		size_t n;
		uint32_t *fa, *fb;

		REQUIRE(t);
		n = (size_t)t->nrows * (size_t)t->W;
		fa = calloc(n + 1, sizeof(*fa));
		fb = calloc(n + 1, sizeof(*fb));
		REQUIRE(fa && fb);
		float_rows(t, SIMD_C, fb);
		for (simd_set s = SIMD_C + 1; s < SIMD_NSETS; s++) {
			if (!simd_available(s))
				continue;
			float_rows(t, s, fa);
			CHECKF(!memcmp(fa, fb, n * sizeof(*fa)),
			       "%s: float rows differ (%s vs c)", c->name, simd_name(s));
			for (double sec = 0; sec < 30; sec += 7.3) {
				uint64_t lanes = check_set(t, c->name, sec, s, 0);

				/* the near shore's exact rows run in the lanes */
				if (!strcmp(c->name, "near") && s == SIMD_AVX512)
					CHECKF(lanes > 0, "near: no exact pixel in %s lanes",
					       simd_name(s));
				check_set(t, c->name, sec, s, RFIXED_EXACT);
			}
		}
		free(fa);
		free(fb);
		tables_free(t);
	}
}

/* The fast path against the exact one: both approximate the same
 * geometry, so they may differ only where a position is within their
 * errors of a pixel edge (or at a fallback's edge, s_y ~ 0), by one
 * pixel. */
TEST(fixed_fast_path_matches_exact_path)
{
	for (size_t k = 0; k < ARRAY_LEN(row_cases); k++) {
		const row_case *c = &row_cases[k];
		scene_geom g;
		tables *t = row_tables(c, &g);
		rowrun a, b;
		size_t stride, n = 0, diff = 0, far = 0;

		REQUIRE(t);
		stride = (size_t)t->W + ROW_GUARD;
		REQUIRE(run_rows(t, 11.5, 0, &a) == 0);
		REQUIRE(run_rows(t, 11.5, RFIXED_EXACT, &b) == 0);
		for (int r = 0; r < t->nrows; r++)
			for (int x = 0; x < t->rows[r].last - t->rows[r].first; x++) {
				uint32_t p = a.idx[(size_t)r * stride + (size_t)x];
				uint32_t q = b.idx[(size_t)r * stride + (size_t)x];
				long di = (long)(p % (uint32_t)t->W) - (long)(q % (uint32_t)t->W);
				long dj = (long)(p / (uint32_t)t->W) - (long)(q / (uint32_t)t->W);

				n++;
				diff += p != q;
				far += labs(di) > 1 || labs(dj) > 1;
			}
		/* one sample may sit on such an edge in a screen of 92 (23x7,
		 * a position just above the top edge, docs/model.md §5.8) */
		CHECKF(diff * 200 <= n || diff <= 1, "%s: %zu of %zu samples differ",
		       c->name, diff,
		       n);
		CHECKF(far * 1000 <= n, "%s: %zu of %zu samples differ by > 1 px",
		       c->name, far, n);
		if (t->projection == SCENE_RECTILINEAR && t->nwaves)
			CHECKF(a.st.normals + a.st.skipped == a.st.water, "%s", c->name);
		free(a.idx);
		free(b.idx);
		tables_free(t);
	}
}

/* The fast rows of row case k, and how many take each Newton count. */
static int fast_rows(size_t k, int steps[4])
{
	scene_geom g;
	tables *t = row_tables(&row_cases[k], &g);
	int fast = 0;

	steps[0] = steps[1] = steps[2] = steps[3] = 0;
	if (!t)
		return -1;
	for (int r = 0; r < t->nrows; r++) {
		fast += t->rows[r].fast.newton > 0;
		steps[t->rows[r].fast.newton & 3]++;
	}
	tables_free(t);
	return fast;
}

/* Which rows the fast path takes is a performance contract: all of the
 * breeze preset's, all of a choppy scene's (slopes of a few tenths, three
 * Newton steps), none of the steep scene's (slopes beyond 1/2), and the
 * near shore's rows on two and three steps and on the exact path. */
TEST(fixed_fast_path_admission)
{
	int n[4], k;

	CHECKF(fast_rows(0, n) == n[1], "breeze: %d of %d rows on one step",
	       n[1], n[0] + n[1] + n[2] + n[3]);
	CHECK(n[0] == 0);
	CHECK(fast_rows(3, n) == 0);
	for (k = 0; k < (int)ARRAY_LEN(row_cases); k++)
		if (!strcmp(row_cases[k].name, "choppy-three-steps"))
			break;
	REQUIRE(k < (int)ARRAY_LEN(row_cases));
	CHECK(fast_rows((size_t)k, n) > 0);
	CHECKF(n[0] == 0 && n[3] > 0, "choppy: %d exact, %d on three steps",
	       n[0], n[3]);
	CHECK(fast_rows((size_t)k + 1, n) > 0);
	CHECKF(n[0] && n[2] && n[3],
	       "near: %d exact, %d and %d on two and three steps", n[0], n[2],
	       n[3]);
}

/* The sphere's fast path takes nearly every row of a breeze at fov 120
 * (not the few at the shore, where the sums cancel) and every row of
 * calm water (the bit-for-bit test of the kernels takes every row, the
 * first water row and the rows the fast path leaves to the exact one). */
TEST(fixed_sphere_fast_path_admission)
{
	static const struct {
		size_t k;
		int least; /* percent of the water rows */
	} want[] = { { 8, 90 }, { 9, 90 }, { 10, 100 } };

	for (size_t q = 0; q < ARRAY_LEN(want); q++) {
		const row_case *c = &row_cases[want[q].k];
		scene_geom g;
		tables *t = row_tables(c, &g);
		int fast = 0, rows = 0;

		REQUIRE(t);
		for (int r = 0; r < t->nrows; r++) {
			rows += t->rows[r].last > t->rows[r].first;
			fast += t->rows[r].sfast.newton > 0;
		}
		CHECKF(fast * 100 >= rows * want[q].least, "%s: %d of %d rows fast",
		       c->name, fast, rows);
		tables_free(t);
	}
}

/* wave_reach is an upper bound: at several times, every water pixel's
 * sample position (the reference's, in double) is within wave_reach of
 * its flat-water position. */
TEST(fixed_wave_reach_bounds_every_displacement)
{
	static const acc_case cases[] = {
		{ "breeze", { "preset=breeze", NULL }, 160, 100 },
		{ "calm", { "preset=calm", NULL }, 160, 100 },
		{ "grazing", { "preset=breeze", "height=0.3", "distance=200", NULL },
		  160, 100 },
		{ "far-shore",
		  { "preset=breeze", "height=2", "sky-distance=20000", NULL }, 160,
		  100 },
		{ "one-wave", { "waves=none", "wave=0.01,1.5,90", NULL }, 160, 100 },
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const acc_case *c = &cases[k];
		scene sc, flat;
		scene_geom g;
		reference *ref, *ref0;
		tables *t;
		char err[256];
		int bounded = 0;

		tu_scene(&sc, c->kv);
		flat = sc;
		flat.nwaves = 0;
		REQUIRE(scene_geom_init(&g, &sc, c->W, c->S, -1, err, sizeof(err)) == 0);
		t = tables_build(&sc, &g);
		ref = reference_new(&sc, &g);
		ref0 = reference_new(&flat, &g);
		REQUIRE(t && ref && ref0);
		for (int r = 0; r < t->nrows; r++)
			bounded += isfinite(t->rows[r].wave_reach);
		CHECKF(bounded == t->nrows, "%s: %d of %d rows bounded", c->name,
		       bounded, t->nrows);
		for (int step = 0; step < 6; step++) {
			scene_time tm = { 3 + 17 * step, 123456789 * step % 1000000000 };

			reference_set_time(ref, tm);
			for (int r = 0; r < t->nrows; r++) {
				const tables_row *row = &t->rows[r];

				for (int i = row->first; i < row->last; i++) {
					reference_sample s, s0;
					double e;

					if (reference_sample_at(ref, i, row->j, &s) == REF_SKY ||
					    s.kind == REF_ABOVE ||
					    reference_sample_at(ref0, i, row->j, &s0) !=
						    REF_WATER)
						continue;
					e = hypot(s.su - s0.su, s.sw - s0.sw);
					CHECKF(e <= (double)row->wave_reach * (1 + 1e-6) + 1e-6,
					       "%s row %d pixel %d: moved %.6f px, reach %.6f",
					       c->name, row->j, i, e, (double)row->wave_reach);
				}
			}
		}
		reference_free(ref);
		reference_free(ref0);
		tables_free(t);
	}
}

/* A row that skips its waves (reach below half a pixel) takes the flat
 * sample: its sampled pixel is within the reach (plus the pixel's own
 * half-width and the fixed path's error) of the exact wavy position, and
 * at most one pixel from what the exact path computes with waves. */
TEST(fixed_skipped_rows_stay_within_the_reach)
{
	static const acc_case cases[] = {
		{ "ripples", { "waves=none", "wave=0.00001,1.5,90",
			       "wave=0.000004,0.6,40", NULL },
		  160, 100 },
		{ "calm", { "preset=calm", NULL }, 320, 200 },
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const acc_case *c = &cases[k];
		scene sc;
		scene_geom g;
		reference *ref;
		tables *t;
		rowrun a, b;
		char err[256];
		size_t stride;
		int skipped = 0;

		tu_scene(&sc, c->kv);
		sc.time.sec = 5;
		REQUIRE(scene_geom_init(&g, &sc, c->W, c->S, -1, err, sizeof(err)) == 0);
		t = tables_build(&sc, &g);
		ref = reference_new(&sc, &g);
		REQUIRE(t && ref);
		stride = (size_t)t->W + ROW_GUARD;
		REQUIRE(run_rows(t, 5, 0, &a) == 0);
		REQUIRE(run_rows(t, 5, RFIXED_EXACT, &b) == 0);
		for (int r = 0; r < t->nrows; r++) {
			const tables_row *row = &t->rows[r];

			if (!row->skip_waves)
				continue;
			skipped++;
			CHECK(row->wave_reach < 0.5f);
			for (int i = row->first; i < row->last; i++) {
				uint32_t p = a.idx[(size_t)r * stride + (size_t)(i - row->first)];
				uint32_t q = b.idx[(size_t)r * stride + (size_t)(i - row->first)];
				long pi = (long)(p % (uint32_t)t->W),
				     pj = (long)(p / (uint32_t)t->W) - t->above;
				long qi = (long)(q % (uint32_t)t->W),
				     qj = (long)(q / (uint32_t)t->W) - t->above;
				reference_sample s;
				double fi, fj;
				double lim = 0.5 + (double)row->wave_reach + 0.01;

				CHECKF(labs(pi - qi) <= 1 && labs(pj - qj) <= 1,
				       "%s row %d: skipped (%ld,%ld) exact (%ld,%ld)",
				       c->name, row->j, pi, pj, qi, qj);
				if (reference_sample_at(ref, i, row->j, &s) != REF_WATER)
					continue;
				fi = s.su + g.W / 2.0;
				fj = g.S / 2.0 - s.sw;
				if (fi < 0 || fi >= g.W || fj < -t->above ||
				    fj >= reference_first_water_row(ref, s.si))
					continue; /* clamped: no position to compare */
				CHECKF(fabs(pi + 0.5 - fi) <= lim && fabs(pj + 0.5 - fj) <= lim,
				       "%s row %d pixel %d: sampled (%ld,%ld), exact (%.3f,%.3f),"
				       " reach %.3f",
				       c->name, row->j, i, pi, pj, fi, fj,
				       (double)row->wave_reach);
			}
		}
		CHECKF(skipped > 0, "%s: no row skipped its waves", c->name);
		CHECK(a.st.skipped > 0 && b.st.skipped == 0);
		free(a.idx);
		free(b.idx);
		reference_free(ref);
		tables_free(t);
	}
}

/* ENGINE_TIME_STAGES fills the stage timers; without it they stay 0. */
/* A renderer of `engine` for scene kv on a small screen, or NULL with
 * errno and the message in err. */
static render *small_render(render_engine engine, const char *const *kv,
			    memfb **screen, char *err, size_t errlen)
{
	canvas_format fmt;
	scene sc;
	scene_geom g;

	tu_scene(&sc, kv);
	canvas_format_by_name("xrgb8888", &fmt);
	*screen = memfb_new(64, 40, &fmt, 0);
	if (!*screen || scene_geom_init(&g, &sc, 64, 40, -1, err, errlen) < 0)
		return NULL;
	return render_new(engine, &sc, &g, &(*screen)->cv, err, errlen);
}

/* REFLECT_KERNEL picks the kernel set, render_describe names it, and a
 * set this machine cannot run (or no set) is an EINVAL naming the
 * variable; calm water says that it bypasses the engine. */
TEST(fixed_kernel_set_by_environment)
{
	static const char *const breeze[] = { "preset=breeze", NULL };
	static const char *const calm[] = { "waves=none", NULL };
	static const char *const bad[] = { "sse3", "AVX2", "neon", "avx512" };
	const char *was = getenv("REFLECT_KERNEL");
	char saved[32] = "", err[256], want[64];
	memfb *screen;
	render *rd;

	if (was)
		snprintf(saved, sizeof(saved), "%s", was);
	for (simd_set s = SIMD_C; s < SIMD_NSETS; s++) {
		if (!simd_available(s))
			continue;
		setenv("REFLECT_KERNEL", simd_name(s), 1);
		rd = small_render(RENDER_ENGINE_FIXED, breeze, &screen, err, sizeof(err));
		snprintf(want, sizeof(want), "fixed, %s kernels", simd_name(s));
		CHECKF(rd && !strcmp(render_describe(rd), want), "%s: %s",
		       simd_name(s), rd ? render_describe(rd) : err);
		render_free(rd);
		memfb_free(screen);
		rd = small_render(RENDER_ENGINE_FLOAT, breeze, &screen, err, sizeof(err));
		snprintf(want, sizeof(want), "float, %s slope kernels", simd_name(s));
		CHECKF(rd && !strcmp(render_describe(rd), want), "%s: %s",
		       simd_name(s), rd ? render_describe(rd) : err);
		render_free(rd);
		memfb_free(screen);
	}
	for (size_t k = 0; k < ARRAY_LEN(bad); k++) {
		simd_set s = SIMD_C;

		while (s < SIMD_NSETS && strcmp(simd_name(s), bad[k]))
			s++;
		if (s < SIMD_NSETS && simd_available(s))
			continue;
		setenv("REFLECT_KERNEL", bad[k], 1);
		errno = 0;
		rd = small_render(RENDER_ENGINE_FIXED, breeze, &screen, err, sizeof(err));
		CHECKF(!rd && errno == EINVAL && strstr(err, "REFLECT_KERNEL") &&
			       !strchr(err, '\n'),
		       "REFLECT_KERNEL=%s: %s", bad[k], rd ? "accepted" : err);
		render_free(rd);
		memfb_free(screen);
	}
	unsetenv("REFLECT_KERNEL");
	rd = small_render(RENDER_ENGINE_FLOAT, calm, &screen, err, sizeof(err));
	CHECKF(rd && strstr(render_describe(rd), "calm water"), "%s",
	       rd ? render_describe(rd) : err);
	render_free(rd);
	memfb_free(screen);
	rd = small_render(RENDER_ENGINE_REFERENCE, breeze, &screen, err, sizeof(err));
	CHECK(rd && !strcmp(render_describe(rd), "reference"));
	render_free(rd);
	memfb_free(screen);
	if (was)
		setenv("REFLECT_KERNEL", saved, 1);
}

TEST(fixed_stage_timers)
{
	scene_geom g;
	tables *t = row_tables(&row_cases[0], &g);
	rowrun a, b;

	REQUIRE(t);
	REQUIRE(run_rows(t, 1, ENGINE_TIME_STAGES, &a) == 0);
	REQUIRE(run_rows(t, 1, 0, &b) == 0);
	CHECK(a.st.ns_slopes > 0 && a.st.ns_geometry > 0);
	CHECK(b.st.ns_slopes == 0 && b.st.ns_geometry == 0 && b.st.ns_fresnel == 0);
	CHECK(a.st.fast == a.st.water && a.st.normals == a.st.water);
	free(a.idx);
	free(b.idx);
	{
		/* the float engine times the same stages */
		rfloat_frame fr;
		engine_stats st = { 0 };
		uint32_t idx[256];

		REQUIRE(t->W <= (int)ARRAY_LEN(idx));
		rfloat_frame_init(&fr, t, (scene_time){ 1, 0 });
		CHECK(fr.flags == 0);
		fr.flags = ENGINE_TIME_STAGES;
		for (int r = 0; r < t->nrows; r++)
			rfloat_row(t, &fr, &t->rows[r], idx, NULL, &st);
		CHECK(st.ns_slopes > 0 && st.ns_geometry > 0);
		CHECK(st.normals == st.water && st.fast == 0);
	}
	tables_free(t);
}

/* The accuracy knob: coarser cosine tables cost accuracy, in order, and
 * every setting still samples the saved sky (the report's settings). */
TEST(fixed_cos_bits_settings_order_the_error)
{
	static const unsigned bits[] = { 14, 12, 10, 8 };
	double prev = -1;
	scene sc;

	tu_scene(&sc, (const char *const[]){ "preset=breeze", NULL });
	sc.time.sec = 3;
	for (size_t k = 0; k < ARRAY_LEN(bits); k++) {
		measure_result m;
		char err[256];

		REQUIRE(measure_compare(RENDER_ENGINE_FIXED, &sc, 320, 200, -1, bits[k],
					&m, err, sizeof(err)) == 0);
		CHECKF(m.mean >= prev, "cos%u: mean %.4f after %.4f", bits[k], m.mean,
		       prev);
		CHECKF(isfinite(m.max_all), "cos%u: a pixel was missed", bits[k]);
		prev = m.mean;
	}
}

/* Schlick's reflectance per pixel (reflectance=fresnel) against the
 * reference's, for both table engines: the same normal up to the cosine
 * table, so within a few Q8 steps. */
TEST(fixed_fresnel_matches_reference)
{
	static const char *const kv[] = { "preset=choppy", "reflectance=fresnel",
					  NULL };
	scene sc;
	scene_geom g;
	char err[256];
	tables *t;
	reference *ref;
	uint32_t idx[160];
	uint16_t refl[160 + ROW_GUARD];

	tu_scene(&sc, kv);
	sc.time.sec = 9;
	REQUIRE(scene_geom_init(&g, &sc, 160, 100, -1, err, sizeof(err)) == 0);
	t = tables_build(&sc, &g);
	ref = reference_new(&sc, &g);
	REQUIRE(t && ref);
	for (int e = 0; e < 2; e++) {
		double worst = 0;
		size_t n = 0;

		for (int r = 0; r < t->nrows; r++) {
			const tables_row *row = &t->rows[r];
			engine_stats st = { 0 };

			for (size_t k = 0; k < ARRAY_LEN(refl); k++)
				refl[k] = 0xbeef;
			if (e == 0) {
				rfixed_frame fr;

				rfixed_frame_init(&fr, t, sc.time, 0);
				rfixed_row(t, &fr, row, idx, refl, &st);
			} else {
				rfloat_frame fr;

				rfloat_frame_init(&fr, t, sc.time);
				rfloat_row(t, &fr, row, idx, refl, &st);
			}
			for (int k = row->last - row->first; k < (int)ARRAY_LEN(refl); k++)
				CHECK(refl[k] == 0xbeef);
			for (int i = row->first; i < row->last; i++) {
				reference_sample s;
				double d;

				if (reference_sample_at(ref, i, row->j, &s) != REF_WATER)
					continue;
				d = fabs(refl[i - row->first] / 256.0 - s.reflectance);
				worst = d > worst ? d : worst;
				n++;
			}
		}
		CHECKF(n > 0 && worst <= 6 / 256.0, "%s: reflectance off by %.4f",
		       e ? "float" : "fixed", worst);
	}
	reference_free(ref);
	tables_free(t);
}

/* A deterministic generator for the random scenes below. */
static double rnd(uint64_t *s)
{
	*s = *s * 6364136223846793005ull + 1442695040888963407ull;
	return (double)(*s >> 11) * (1.0 / 9007199254740992.0);
}

static double log_uniform(uint64_t *s, double lo, double hi)
{
	return lo * pow(hi / lo, rnd(s));
}

/* Random scene n's rows by kernel set s, against C's (b): the same
 * indices, each in the saved sky, no write past a row. */
static void check_random_rows(const tables *t, int n, double sec,
			      unsigned flags, simd_set s, const rowrun *b)
{
	size_t stride = (size_t)t->W + ROW_GUARD;
	rowrun a;

	CHECKF(run_rows_k(t, sec, flags, s, &a) == 0,
	       "scene %d: a row wrote past its end (%s)", n, simd_name(s));
	for (int r = 0; a.idx && r < t->nrows; r++)
		for (int x = 0; x < t->rows[r].last - t->rows[r].first; x++) {
			uint32_t p = a.idx[(size_t)r * stride + (size_t)x];

			CHECKF(p == b->idx[(size_t)r * stride + (size_t)x],
			       "scene %d row %d pixel %d: %s differs from c", n,
			       t->rows[r].j, x, simd_name(s));
			CHECKF(p == ENGINE_SKY ||
				       p < (uint32_t)t->W *
						   (uint32_t)(t->sky_rows + t->above),
			       "scene %d: index %u outside the saved sky", n, p);
		}
	free(a.idx);
}

/*
 * Random viewpoints, screens and waves (slopes from 1e-5 to 3): every
 * kernel set gives the C kernels' indices, every index lands in the saved sky,
 * and (under UBSan, build/unit-san) the C arithmetic of both paths never
 * overflows: the admission bounds of tables.c hold for scenes nobody
 * picked.
 */
TEST(fixed_random_scenes_stay_in_range)
{
	uint64_t seed = 12345;
	int done = 0, fast_rows = 0;

	for (int n = 0; n < 400; n++) {
		scene sc;
		scene_geom g;
		char err[256];
		tables *t;
		int W = 8 + (int)(rnd(&seed) * 90), S = 6 + (int)(rnd(&seed) * 60);

		scene_defaults(&sc);
		sc.H = log_uniform(&seed, 0.05, 2000);
		sc.V = log_uniform(&seed, 0.02, 200);
		sc.fov_deg = 1 + rnd(&seed) * 169;
		sc.projection = rnd(&seed) < 0.2 ? SCENE_SPHERE : SCENE_RECTILINEAR;
		sc.nwaves = (int)(rnd(&seed) * (SCENE_MAX_WAVES + 1));
		for (int k = 0; k < sc.nwaves; k++) {
			double l = log_uniform(&seed, 0.01, 100);

			sc.waves[k].length = l;
			sc.waves[k].amplitude = log_uniform(&seed, 1e-5, 0.5) * l / (2 * PI);
			sc.waves[k].direction = rnd(&seed) * 360;
			sc.waves[k].phase = rnd(&seed) * 360;
		}
		if (scene_geom_init(&g, &sc, W, S, -1, err, sizeof(err)) < 0)
			continue;
		t = tables_build(&sc, &g);
		REQUIRE(t);
		for (int r = 0; r < t->nrows; r++)
			fast_rows += t->rows[r].fast.newton > 0;
		for (int f = 0; f < 2; f++) {
			unsigned flags = f ? RFIXED_EXACT : 0;
			double sec = rnd(&seed) * 1e6;
			rowrun b;

			CHECKF(run_rows_k(t, sec, flags, SIMD_C, &b) == 0,
			       "scene %d: a row wrote past its end (c)", n);
			for (simd_set s = SIMD_C; s < SIMD_NSETS; s++)
				if (simd_available(s))
					check_random_rows(t, n, sec, flags, s, &b);
			free(b.idx);
		}
		{
			rfloat_frame fr;
			uint32_t idx[128];
			engine_stats st = { 0 };

			REQUIRE(t->W <= (int)ARRAY_LEN(idx));
			rfloat_frame_init(&fr, t, (scene_time){ 77, 5 });
			for (int r = 0; r < t->nrows; r++) {
				rfloat_row(t, &fr, &t->rows[r], idx, NULL, &st);
				for (int x = 0; x < t->rows[r].last - t->rows[r].first; x++)
					CHECKF(idx[x] == ENGINE_SKY ||
						       idx[x] < (uint32_t)t->W *
								       (uint32_t)(t->sky_rows + t->above),
					       "scene %d: float index %u outside", n, idx[x]);
			}
		}
		tables_free(t);
		done++;
	}
	CHECKF(done > 300 && fast_rows > 1500, "%d scenes, %d fast rows", done,
	       fast_rows);
}
