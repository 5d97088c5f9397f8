/*
 * The fixed renderer's coarser accuracy settings (docs/model.md §10.7):
 * each held to its own bound against the reference on named scenes (odd
 * widths among them), the same samples from every kernel set, and the
 * invariants every renderer keeps (no write outside the water, no sample
 * outside the saved sky) on a coordinate sky with guard bytes.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"
#include "render/condition.h"
#include "render/measure.h"
#include "render/reference.h"
#include "render/render.h"
#include "render/simd.h"
#include "test.h"
#include "testutil.h"

static const render_accuracy settings[] = {
	RENDER_ACCURACY_HALF_RATE, RENDER_ACCURACY_FIRST_ORDER,
	RENDER_ACCURACY_FIRST_ORDER_HALF_RATE
};

typedef struct approx_case {
	const char *name;
	const char *kv[8];
	int W, S;
	int uses; /* 1: rows of every setting must take it (not vacuous) */
} approx_case;

static const approx_case cases[] = {
	{ "breeze", { "preset=breeze", NULL }, 321, 201, 1 },
	{ "calm-preset", { "preset=calm", NULL }, 319, 199, 1 },
	{ "choppy", { "preset=choppy", NULL }, 255, 161, 0 },
	{ "grazing", { "preset=breeze", "height=0.3", "distance=200", "shore=110",
		       NULL },
	  321,
	  201, 0 },
	{ "far-shore", { "preset=breeze", "height=2", "sky-distance=20000", NULL },
	  321, 201, 0 },
	{ "steep", { "waves=none", "wave=0.08,1.0,80", "wave=0.04,0.5,130", NULL },
	  161, 101, 0 },
	{ "wide", { "preset=breeze", "fov=160", "height=3", NULL }, 321, 201, 0 },
	{ "narrow", { "preset=breeze", "fov=5", "distance=300", "height=2",
		      "shore=120", NULL },
	  321, 201, 0 },
	{ "near", { "preset=breeze", "distance=1", NULL }, 321, 201, 0 },
	{ "sphere", { "preset=breeze", "projection=sphere", "fov=120", NULL }, 161,
	  101, 0 },
	{ "flat", { "waves=none", NULL }, 161, 101, 0 },
	{ "odd", { "preset=breeze", NULL }, 23, 7, 0 },
	{ "one-column", { "preset=breeze", "shore=6", NULL }, 1, 9, 0 },
};

/* A renderer of the setting for sc on g (its screen in *fb), or NULL. */
static render *make(const scene *sc, const scene_geom *g, render_accuracy a,
		    memfb **fb)
{
	canvas_format fmt;
	char err[256];
	render *rd;

	canvas_format_by_name("xrgb8888", &fmt);
	*fb = memfb_new(g->W, g->S, &fmt, 0);
	if (!*fb)
		return NULL;
	rd = render_new(RENDER_ENGINE_FIXED, sc, g, &(*fb)->cv, err, sizeof(err));
	if (rd && render_set_accuracy(rd, a, err, sizeof(err)) < 0) {
		test_fail(__FILE__, __LINE__, "%s", err);
		render_free(rd);
		rd = NULL;
	}
	return rd;
}

/* Case c under setting a against the reference: docs/model.md §10.7's
 * claim at every pixel outside §10.2's exclusions. */
static void check_bound(const approx_case *c, const scene *sc,
			const scene_geom *g, render_accuracy a)
{
	const char *an = render_accuracy_names[a];
	int32_t *map = malloc((size_t)g->W * (size_t)g->S * sizeof(*map));
	reference *ref = reference_new(sc, g);
	condition cd;
	memfb *fb = NULL;
	render *rd = make(sc, g, a, &fb);
	int used = 0, above, bad = 0;

	if (!map || !ref || !rd || condition_init(&cd, sc, g, ref) < 0)
		abort();
	render_samples(rd, map);
	above = render_above_rows(rd);
	for (int j = 0; j < g->S; j++) {
		double ex, ey, pos;

		render_accuracy_bound(rd, j, &ex, &ey, &pos);
		used |= (a != RENDER_ACCURACY_FIRST_ORDER && ex > 0) |
			(a != RENDER_ACCURACY_HALF_RATE && pos > 0) << 1;
		for (int i = 0; i < g->W; i++) {
			int32_t v = map[(size_t)j * g->W + i];
			reference_sample s;
			double cond, d;

			if (reference_sample_at(ref, i, j, &s) == REF_SKY ||
			    measure_excluded(ref, g, &s))
				continue;
			if (v < 0) {
				bad++;
				continue;
			}
			cond = condition_at_widened(&cd, i, j, ex, ey) + pos;
			d = fmax(abs(v % g->W - s.si), abs(v / g->W - above - s.sj));
			if (d > cond + 1 || (cond < 1 && d > 1)) {
				if (bad < 5)
					test_fail(__FILE__, __LINE__,
						  "%s %s pixel (%d, %d): %g px off, bound "
						  "c + b = %g px",
						  c->name, an, i, j, d, cond);
				bad++;
			}
		}
	}
	CHECKF(!bad, "%s %s: %d pixels off their bound", c->name, an, bad);
	if (c->uses)
		CHECKF(used == (a == RENDER_ACCURACY_HALF_RATE     ? 1
				: a == RENDER_ACCURACY_FIRST_ORDER ? 2
								   : 3),
		       "%s %s: no row takes the setting (%d)", c->name, an, used);
	condition_free(&cd);
	render_free(rd);
	memfb_free(fb);
	reference_free(ref);
	free(map);
}

TEST(approx_settings_keep_their_bounds)
{
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const approx_case *c = &cases[k];
		scene sc;
		scene_geom g;
		char err[256];

		tu_scene(&sc, c->kv);
		sc.time.sec = 7;
		if (scene_geom_init(&g, &sc, c->W, c->S, -1, err, sizeof(err)) < 0) {
			test_fail(__FILE__, __LINE__, "%s: %s", c->name, err);
			continue;
		}
		for (size_t a = 0; a < ARRAY_LEN(settings); a++)
			check_bound(c, &sc, &g, settings[a]);
	}
}

/* Every kernel set the machine runs gives the C set's samples under each
 * setting (the half-rate slopes run the sets' slope kernels). */
TEST(approx_settings_same_on_every_kernel_set)
{
	const char *was = getenv("REFLECT_KERNEL");
	char saved[32] = "";

	if (was)
		snprintf(saved, sizeof(saved), "%s", was);
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const approx_case *c = &cases[k];
		size_t n = (size_t)c->W * (size_t)c->S;
		int32_t *want = malloc(n * sizeof(*want)), *got = malloc(n * sizeof(*got));
		scene sc;
		scene_geom g;
		char err[256];

		tu_scene(&sc, c->kv);
		sc.time.sec = 3;
		if (!want || !got || scene_geom_init(&g, &sc, c->W, c->S, -1, err,
						     sizeof(err)) < 0)
			abort();
		for (size_t a = 0; a < ARRAY_LEN(settings); a++)
			for (simd_set s = SIMD_C; s < SIMD_NSETS; s++) {
				memfb *fb;
				render *rd;

				if (!simd_available(s))
					continue;
				setenv("REFLECT_KERNEL", simd_name(s), 1);
				rd = make(&sc, &g, settings[a], &fb);
				if (!rd)
					abort();
				render_samples(rd, s == SIMD_C ? want : got);
				CHECKF(s == SIMD_C || !memcmp(want, got, n * sizeof(*got)),
				       "%s %s: %s differs from c", c->name,
				       render_accuracy_names[settings[a]], simd_name(s));
				render_free(rd);
				memfb_free(fb);
			}
		free(want);
		free(got);
	}
	if (was)
		setenv("REFLECT_KERNEL", saved, 1);
	else
		unsetenv("REFLECT_KERNEL");
}

/* Each setting on a coordinate sky with guard bytes, untinted and with
 * Fresnel: nothing written outside the water or the screen's rows, and
 * every sample a pixel of the saved sky of its column (mirror: the rows
 * above are copies of sky pixels). */
TEST(approx_settings_write_only_the_water)
{
	for (size_t k = 0; k < ARRAY_LEN(cases); k++)
		for (size_t a = 0; a < ARRAY_LEN(settings); a++)
			for (int tint = 0; tint < 2; tint++) {
				const approx_case *c = &cases[k];
				canvas_format fmt;
				scene sc;
				scene_geom g;
				memfb *fb, *pristine;
				reference *ref;
				render *rd;
				char err[256];
				int bad_write = 0, bad_sample = 0;

				tu_scene(&sc, c->kv);
				sc.above = SCENE_ABOVE_MIRROR;
				if (tint)
					scene_set(&sc, "reflectance", "fresnel", err,
						  sizeof(err));
				canvas_format_by_name("xrgb8888", &fmt);
				fb = memfb_new(c->W, c->S, &fmt, 11);
				pristine = memfb_new(c->W, c->S, &fmt, 0);
				if (!fb || !pristine ||
				    scene_geom_init(&g, &sc, c->W, c->S, -1, err,
						    sizeof(err)) < 0 ||
				    !(ref = reference_new(&sc, &g)))
					abort();
				memfb_poison(fb, 0xc3);
				tu_coord_fill(&fb->cv);
				tu_coord_fill(&pristine->cv);
				rd = render_new(RENDER_ENGINE_FIXED, &sc, &g, &fb->cv, err,
						sizeof(err));
				if (!rd || render_set_accuracy(rd, settings[a], err,
							       sizeof(err)) < 0)
					abort();
				render_frame(rd, &fb->cv);
				CHECKF(memfb_guard_ok(fb) && memfb_padding_ok(fb, 0xc3),
				       "%s: guard or padding", c->name);
				for (int j = 0; j < c->S; j++)
					for (int i = 0; i < c->W; i++) {
						uint32_t v = canvas_get_native(&fb->cv, i, j);
						reference_sample s;
						int si, sj;

						if (reference_sample_at(ref, i, j, &s) ==
						    REF_SKY) {
							bad_write += v != canvas_get_native(
										  &pristine->cv,
										  i, j);
							continue;
						}
						if (tint)
							continue; /* a blend names no pixel */
						tu_coord_decode(&fb->cv, v, &si, &sj);
						bad_sample += si >= c->W || sj >= c->S ||
							      sj >= reference_first_water_row(
									    ref, si);
					}
				CHECKF(!bad_write && !bad_sample,
				       "%s %s%s: %d sky pixels written, %d samples "
				       "outside the saved sky",
				       c->name, render_accuracy_names[settings[a]],
				       tint ? " fresnel" : "", bad_write, bad_sample);
				render_free(rd);
				reference_free(ref);
				memfb_free(fb);
				memfb_free(pristine);
			}
}

/* The default stays as it was: exact set again gives a fresh renderer's
 * samples; a new view (render_renew) keeps the setting; the other
 * engines refuse a coarser one. */
TEST(approx_settings_default_renew_and_refusal)
{
	static const char *const kv[] = { "preset=breeze", NULL };
	canvas_format fmt;
	scene sc, s2;
	scene_geom g, g2;
	memfb *fb;
	render *a, *b, *f;
	int32_t *ma, *mb;
	size_t n = 161 * 101;
	char err[256];

	tu_scene(&sc, kv);
	canvas_format_by_name("xrgb8888", &fmt);
	fb = memfb_new(161, 101, &fmt, 0);
	ma = malloc(n * sizeof(*ma));
	mb = malloc(n * sizeof(*mb));
	if (!fb || !ma || !mb || scene_geom_init(&g, &sc, 161, 101, -1, err,
						 sizeof(err)) < 0)
		abort();
	a = render_new(RENDER_ENGINE_FIXED, &sc, &g, &fb->cv, err, sizeof(err));
	b = render_new(RENDER_ENGINE_FIXED, &sc, &g, &fb->cv, err, sizeof(err));
	REQUIRE(a && b);
	REQUIRE(render_set_accuracy(b, RENDER_ACCURACY_FIRST_ORDER, err,
				    sizeof(err)) == 0);
	CHECK(strstr(render_describe(b), "accuracy first-order") != NULL);
	REQUIRE(render_set_accuracy(b, RENDER_ACCURACY_EXACT, err, sizeof(err)) == 0);
	render_samples(a, ma);
	render_samples(b, mb);
	CHECK(!memcmp(ma, mb, n * sizeof(*ma)));
	CHECK(!strstr(render_describe(b), "accuracy"));
	REQUIRE(render_set_accuracy(b, RENDER_ACCURACY_HALF_RATE, err,
				    sizeof(err)) == 0);
	s2 = sc;
	s2.H *= 1.05;
	REQUIRE(scene_geom_init(&g2, &s2, 161, 101, -1, err, sizeof(err)) == 0);
	f = render_renew(b, &s2, &g2, &fb->cv, err, sizeof(err));
	REQUIRE(f);
	CHECK(render_get_accuracy(f) == RENDER_ACCURACY_HALF_RATE);
	render_free(f);
	render_free(b);
	render_free(a);
	a = render_new(RENDER_ENGINE_FLOAT, &sc, &g, &fb->cv, err, sizeof(err));
	REQUIRE(a);
	errno = 0;
	CHECK(render_set_accuracy(a, RENDER_ACCURACY_HALF_RATE, err, sizeof(err)) < 0 &&
	      errno == EINVAL && strstr(err, "fixed renderer"));
	CHECK(render_set_accuracy(a, RENDER_ACCURACY_EXACT, err, sizeof(err)) == 0);
	render_free(a);
	memfb_free(fb);
	free(ma);
	free(mb);
}
