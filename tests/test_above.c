/*
 * test_above.c - the sky above the top edge (docs/model.md §5.8): each
 * rule's virtual rows on odd widths, recomputed when the sky changes, and
 * every renderer taking the reference's virtual row.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"
#include "render/above.h"
#include "render/measure.h"
#include "render/reference.h"
#include "render/render.h"
#include "test.h"
#include "testutil.h"

/* A sky painted by a rule of its own, as 8-bit channels. */
typedef canvas_rgb (*paint_fn)(int i, int j);

static canvas_rgb paint_flat(int i, int j)
{
	(void)i, (void)j;
	return 0x4080c0;
}

/* Brighter downward by 3 a row in red, darker by 2 in blue: a line the
 * fit recovers exactly. */
static canvas_rgb paint_ramp(int i, int j)
{
	(void)i;
	return (canvas_rgb)(60 + 3 * j) << 16 | 0x80u << 8 |
	       (canvas_rgb)(200 - 2 * j);
}

static canvas_rgb paint_noise(int i, int j)
{
	uint32_t h = (uint32_t)i * 73856093u ^ (uint32_t)j * 19349663u;

	h *= 0x9e3779b1u;
	return h >> 8;
}

/* The saved sky of a W x S screen whose shore is at row R (E virtual
 * rows, then the screen's rows 0 .. R-1), painted and filled. */
static memfb *make_sky(const scene_geom *g, int E, int R, paint_fn paint,
		       scene_above rule, const char *format)
{
	canvas_format f;
	memfb *m;

	canvas_format_by_name(format, &f);
	m = memfb_new(g->W, E + R, &f, 0);
	if (!m)
		abort();
	for (int j = 0; j < R; j++)
		for (int i = 0; i < g->W; i++)
			canvas_put(&m->cv, i, E + j, paint(i, j));
	CHECK(above_fill(&m->cv, E, rule, g) == 0);
	return m;
}

static int geom(scene_geom *g, int W, int S, int shore)
{
	char err[256], row[32];
	const char *kv[] = { row, "waves=none", NULL };
	scene sc;

	snprintf(row, sizeof(row), "shore=%d", shore);
	tu_scene(&sc, kv);
	return scene_geom_init(g, &sc, W, S, -1, err, sizeof(err));
}

static int chan(canvas_rgb c, int ch)
{
	return (int)(c >> (16 - 8 * ch)) & 0xff;
}

TEST(above_rows_by_rule)
{
	static const struct {
		scene_above rule;
		int rows, want;
	} cases[] = {
		{ SCENE_ABOVE_CLAMP, 264, 0 },
		{ SCENE_ABOVE_EXTEND, 264, 264 },
		{ SCENE_ABOVE_MIRROR, 1, 1 },
		{ SCENE_ABOVE_EXTEND, 5000, ABOVE_MAX_ROWS },
		{ SCENE_ABOVE_MIRROR, 15000, MEMFB_MAX_SIDE - 15000 },
		{ SCENE_ABOVE_EXTEND, MEMFB_MAX_SIDE, 0 },
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++)
		CHECKF(above_rows(cases[k].rule, cases[k].rows) == cases[k].want,
		       "case %zu: %d", k, above_rows(cases[k].rule, cases[k].rows));
}

/* Each rule on odd widths and formats: the virtual rows as §5.8 defines
 * them, the real rows untouched. */
TEST(above_fill_each_rule)
{
	static const struct {
		scene_above rule;
		paint_fn paint;
		int W, S, R;
		const char *format;
	} cases[] = {
		{ SCENE_ABOVE_CLAMP, paint_noise, 7, 16, 9, "xrgb8888" },
		{ SCENE_ABOVE_MIRROR, paint_noise, 7, 16, 9, "xrgb8888" },
		{ SCENE_ABOVE_MIRROR, paint_noise, 33, 30, 17, "rgb888" },
		{ SCENE_ABOVE_MIRROR, paint_noise, 1, 5, 3, "rgb565" },
		{ SCENE_ABOVE_EXTEND, paint_flat, 7, 16, 9, "xrgb8888" },
		{ SCENE_ABOVE_EXTEND, paint_flat, 1, 2, 1, "bgr888" },
		{ SCENE_ABOVE_EXTEND, paint_ramp, 33, 55, 30, "xbgr8888" },
		{ SCENE_ABOVE_EXTEND, paint_ramp, 5, 18, 10, "rgb888" },
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		scene_geom g;
		int W = cases[k].W, R = cases[k].R, E = R, bad = 0;
		memfb *m;

		if (geom(&g, W, cases[k].S, R) < 0 || g.shore_row != R) {
			CHECKF(0, "case %zu: no scene", k);
			continue;
		}
		m = make_sky(&g, E, R, cases[k].paint, cases[k].rule,
			     cases[k].format);
		for (int i = 0; i < W; i++) {
			for (int j = 0; j < R; j++)
				bad += canvas_get(&m->cv, i, E + j) !=
				       canvas_unpack(&m->cv.fmt,
						     canvas_pack(&m->cv.fmt,
								 cases[k].paint(i, j)));
			for (int e = 1; e <= E; e++) {
				canvas_rgb got = canvas_get(&m->cv, i, E - e);
				canvas_rgb src;

				switch (cases[k].rule) {
				case SCENE_ABOVE_CLAMP:
					bad += got != canvas_get(&m->cv, i, E);
					break;
				case SCENE_ABOVE_MIRROR:
					src = canvas_get(&m->cv, i, E + e - 1);
					bad += got != src;
					break;
				case SCENE_ABOVE_EXTEND:
					/* the line through the top 16 rows,
					 * its slope tapered: a - b T e/(e+T) */
					for (int ch = 0; ch < 3; ch++) {
						int want = cases[k].paint == paint_flat
								   ? chan(0x4080c0, ch)
								   : (int)lround(
									     chan(paint_ramp(0, 0), ch) -
									     (ch == 0 ? 3.0 : ch == 2 ? -2.0 : 0) *
										     16 * e / (e + 16.0));

						want = want < 0 ? 0 : want > 255 ? 255 : want;
						bad += abs(chan(got, ch) - want) > 0;
					}
					break;
				}
			}
		}
		CHECKF(bad == 0, "case %zu (%s, %d wide): %d pixels off", k,
		       cases[k].format, W, bad);
		memfb_free(m);
	}
}

/* Steep rows, alternating dark and bright, in a different phase per
 * channel and column band: large slopes whose extension changes on many
 * rows. */
static canvas_rgb paint_stripes(int i, int j)
{
	canvas_rgb c = 0;

	for (int ch = 0; ch < 3; ch++)
		c |= (canvas_rgb)(((j + ch + i / 5) & 1) ? 250 - 7 * j : 3 * j) << (8 * ch);
	return c;
}

/* Row -e of column i, per channel, as docs/model.md §5.8 states it: the
 * least-squares line through the pooled top rows, the slope tapered.
 * Written out pixel by pixel, with the fill's double expressions. */
static canvas_rgb extend_by_definition(const canvas *sky, int E, const scene_geom *g,
				       int i, int e)
{
	int rows = sky->height - E, W = sky->width;
	double n = 0, sj = 0, sjj = 0, sc[3] = { 0, 0, 0 }, sjc[3] = { 0, 0, 0 };
	double den, f = 16 * (double)e / (e + 16);
	canvas_rgb out = 0;

	for (int x = i - 8; x <= i + 8; x++) {
		int top;

		if (x < 0 || x >= W)
			continue;
		top = scene_first_water_row(g, x);
		top = top < 1 ? 1 : top > rows ? rows : top;
		for (int j = 0; j < top && j < 16; j++) {
			canvas_rgb c = canvas_get(sky, x, E + j);

			n += 1;
			sj += j;
			sjj += (double)j * j;
			for (int ch = 0; ch < 3; ch++) {
				sc[ch] += chan(c, ch);
				sjc[ch] += j * chan(c, ch);
			}
		}
	}
	den = n * sjj - sj * sj;
	for (int ch = 0; ch < 3; ch++) {
		double b = den > 0 ? (n * sjc[ch] - sj * sc[ch]) / den : 0;
		double a = (sc[ch] - b * sj) / n, v = a - b * f;
		canvas_rgb k = v <= 0 ? 0 : v >= 255 ? 255 : (canvas_rgb)(v + 0.5);

		out |= k << (16 - 8 * ch);
	}
	return canvas_unpack(&sky->fmt, canvas_pack(&sky->fmt, out));
}

/* The fill, which copies the rows where no column changes and writes
 * only the columns that do, is the definition bit for bit: every
 * virtual pixel, on skies whose lines change on few rows and on many,
 * with column tops that differ (the sphere) and that reach above the
 * fit's 16 rows. */
TEST(above_extend_is_the_definition_bit_for_bit)
{
	static const struct {
		paint_fn paint;
		int W, S, shore;
		const char *format, *projection;
	} cases[] = {
		{ paint_noise, 61, 90, 45, "xrgb8888", "rectilinear" },
		{ paint_stripes, 40, 200, 150, "xrgb8888", "rectilinear" },
		{ paint_stripes, 17, 30, 20, "rgb565", "rectilinear" },
		{ paint_ramp, 3, 120, 100, "rgb888", "rectilinear" },
		{ paint_noise, 101, 99, 50, "bgr888", "sphere" },
		{ paint_stripes, 87, 120, 70, "xbgr8888", "sphere" },
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		char err[256], row[32];
		const char *kv[] = { row, "waves=none", NULL };
		scene sc;
		scene_geom g;
		canvas_format f;
		memfb *m;
		int M = 1, E, bad = 0;

		snprintf(row, sizeof(row), "shore=%d", cases[k].shore);
		tu_scene(&sc, kv);
		REQUIRE(scene_set(&sc, "projection", cases[k].projection, err,
				  sizeof(err)) == 0);
		if (!strcmp(cases[k].projection, "sphere"))
			REQUIRE(scene_set(&sc, "fov", "150", err, sizeof(err)) == 0);
		if (scene_geom_init(&g, &sc, cases[k].W, cases[k].S, -1, err,
				    sizeof(err)) < 0) {
			CHECKF(0, "case %zu: %s", k, err);
			continue;
		}
		for (int i = 0; i < g.W; i++)
			if (scene_first_water_row(&g, i) > M)
				M = scene_first_water_row(&g, i);
		E = above_rows(SCENE_ABOVE_EXTEND, M);
		canvas_format_by_name(cases[k].format, &f);
		m = memfb_new(g.W, E + M, &f, 0);
		REQUIRE(m);
		for (int j = 0; j < M; j++)
			for (int i = 0; i < g.W; i++)
				canvas_put(&m->cv, i, E + j, cases[k].paint(i, j));
		REQUIRE(above_fill(&m->cv, E, SCENE_ABOVE_EXTEND, &g) == 0);
		for (int e = 1; e <= E; e++)
			for (int i = 0; i < g.W; i++)
				bad += canvas_get(&m->cv, i, E - e) !=
				       extend_by_definition(&m->cv, E, &g, i, e);
		CHECKF(bad == 0, "case %zu (%s, %dx%d): %d of %d virtual pixels differ",
		       k, cases[k].format, g.W, E, bad, g.W * E);
		memfb_free(m);
	}
}

/* Where above_tops_shared says so, every column's first water row is
 * column 0's, as scene_first_water_row finds it column by column; the
 * sphere's columns may differ and are asked one by one. */
TEST(above_tops_shared_only_where_every_column_agrees)
{
	static const char *const views[][4] = {
		{ "shore=40", "height=3", NULL },
		{ "sky-distance=7", "height=3", NULL },
		{ "fov=170", "shore=70", NULL },
		{ "fov=3", "distance=500", "height=9", NULL },
		{ "projection=sphere", "fov=140", "distance=2", NULL },
	};

	for (size_t v = 0; v < ARRAY_LEN(views); v++) {
		scene sc;
		scene_geom g;
		char err[256];
		int differ = 0;

		tu_scene(&sc, views[v]);
		REQUIRE(scene_geom_init(&g, &sc, 333, 121, -1, err, sizeof(err)) == 0);
		for (int i = 1; i < g.W; i++)
			differ += scene_first_water_row(&g, i) !=
				  scene_first_water_row(&g, 0);
		CHECKF(above_tops_shared(&g) ? differ == 0
					     : g.projection == SCENE_SPHERE,
		       "view %zu: %d columns differ from column 0", v, differ);
	}
}

/* Noise in the top rows does not draw a streak up from its column: the
 * fit pools the columns either side, so neighbours differ by little. */
TEST(above_extend_is_smooth_across_columns)
{
	scene_geom g;
	memfb *m;
	int W = 101, R = 40, worst = 0;

	REQUIRE(geom(&g, W, 80, R) == 0);
	m = make_sky(&g, R, R, paint_noise, SCENE_ABOVE_EXTEND, "xrgb8888");
	for (int i = 1; i < W; i++)
		for (int ch = 0; ch < 3; ch++) {
			int d = abs(chan(canvas_get(&m->cv, i, 0), ch) -
				    chan(canvas_get(&m->cv, i - 1, 0), ch));

			worst = d > worst ? d : worst;
		}
	/* noise of +-128 a pixel; one column of 272 pooled pixels in 17
	 * columns' worth changes a mean by about 2 x 128 / 17 */
	CHECKF(worst <= 40, "neighbouring columns differ by %d", worst);
	memfb_free(m);
}

/* The extension is a function of the sky's pixels: recomputed after they
 * change, it is what a fresh fill gives. */
TEST(above_fill_recomputes)
{
	scene_geom g;
	memfb *a, *b;
	int W = 23, R = 12;

	REQUIRE(geom(&g, W, 20, R) == 0);
	for (int rule = 0; rule < 3; rule++) {
		a = make_sky(&g, R, R, paint_noise, (scene_above)rule, "xrgb8888");
		b = make_sky(&g, R, R, paint_ramp, (scene_above)rule, "xrgb8888");
		for (int j = 0; j < R; j++)
			memcpy(canvas_row(&a->cv, R + j), canvas_row(&b->cv, R + j),
			       (size_t)W * 4);
		CHECK(above_fill(&a->cv, R, (scene_above)rule, &g) == 0);
		CHECKF(memcmp(a->cv.pixels, b->cv.pixels, (size_t)W * 4 * 2 * R) == 0,
		       "rule %d: a refill differs from a fresh one", rule);
		memfb_free(a);
		memfb_free(b);
	}
}

/* Scenes whose near water reflects above the top edge. */
static const struct {
	const char *kv[4];
	int W, S;
} near_views[] = {
	{ { "distance=1", "shore=132", NULL }, 401, 240 },
	{ { "distance=2", "shore=50", "preset=breeze", NULL }, 163, 91 },
	{ { "height=10", "shore=60", "preset=choppy", NULL }, 77, 101 },
	{ { "projection=sphere", "fov=140", "distance=2", NULL }, 121, 99 },
};

/* Each table engine's sample map: (i', j') per water pixel, j' < 0 a
 * virtual row. */
static int engine_samples(render_engine e, const scene *sc, const scene_geom *g,
			  int32_t *map)
{
	canvas_format f;
	memfb *fb;
	render *rd;
	char err[256];

	canvas_format_by_name("xrgb8888", &f);
	fb = memfb_new(g->W, g->S, &f, 0);
	rd = fb ? render_new(e, sc, g, &fb->cv, err, sizeof(err)) : NULL;
	if (!rd) {
		memfb_free(fb);
		return -1;
	}
	render_samples(rd, map);
	for (size_t k = 0; k < (size_t)g->W * (size_t)g->S; k++)
		if (map[k] >= 0)
			map[k] -= render_above_rows(rd) * g->W;
	render_free(rd);
	memfb_free(fb);
	return 0;
}

/* Per rule, the fixed and float engines take the reference's sample,
 * virtual rows included, to within a pixel where it is not excluded by
 * §10.2; and with the virtual rows, some do. */
TEST(above_renderers_agree_with_reference_per_rule)
{
	static const render_engine engines[] = { RENDER_ENGINE_FIXED,
						 RENDER_ENGINE_FLOAT,
						 RENDER_ENGINE_REFERENCE };

	for (size_t v = 0; v < ARRAY_LEN(near_views); v++)
		for (int rule = 0; rule < 3; rule++) {
			int W = near_views[v].W, S = near_views[v].S;
			int32_t *map = malloc(sizeof(*map) * (size_t)W * (size_t)S);
			scene sc;
			scene_geom g;
			char err[256];
			reference *ref;

			tu_scene(&sc, near_views[v].kv);
			sc.above = (scene_above)rule;
			REQUIRE(map);
			REQUIRE(scene_geom_init(&g, &sc, W, S, -1, err, sizeof(err)) == 0);
			ref = reference_new(&sc, &g);
			REQUIRE(ref);
			for (size_t e = 0; e < ARRAY_LEN(engines); e++) {
				int far = 0, virt = 0;

				REQUIRE(engine_samples(engines[e], &sc, &g, map) == 0);
				for (int j = 0; j < S; j++)
					for (int i = 0; i < W; i++) {
						int32_t m = map[(size_t)j * W + i];
						reference_sample s;
						int si, sj;

						if (reference_sample_at(ref, i, j, &s) == REF_SKY)
							continue;
						REQUIRE(m >= -reference_above_rows(ref) * W);
						si = (int)((m + (int32_t)reference_above_rows(ref) * W) % W);
						sj = (int)((m - si) / W);
						virt += s.sj < 0;
						if (measure_excluded(ref, &g, &s))
							continue;
						far += abs(si - s.si) > 1 || abs(sj - s.sj) > 1;
					}
				CHECKF(far == 0, "view %zu rule %d %s: %d samples > 1 px off",
				       v, rule, render_engine_name(engines[e]), far);
				CHECKF((virt > 0) == (rule != SCENE_ABOVE_CLAMP),
				       "view %zu rule %d: %d virtual-row samples", v, rule,
				       virt);
			}
			reference_free(ref);
			free(map);
		}
}

/* A pixel whose clamp sample is not held at row 0 takes the same sample
 * under every rule: renders whose rays never leave the top are the same
 * pictures. */
TEST(above_rules_agree_below_the_top)
{
	static const render_engine engines[] = { RENDER_ENGINE_FIXED,
						 RENDER_ENGINE_FLOAT,
						 RENDER_ENGINE_REFERENCE };

	for (size_t v = 0; v < ARRAY_LEN(near_views); v++)
		for (size_t e = 0; e < ARRAY_LEN(engines); e++) {
			int W = near_views[v].W, S = near_views[v].S, bad = 0, same = 0;
			size_t n = (size_t)W * (size_t)S;
			int32_t *c = malloc(sizeof(*c) * n), *x = malloc(sizeof(*x) * n);
			scene sc;
			scene_geom g;
			char err[256];

			REQUIRE(c && x);
			tu_scene(&sc, near_views[v].kv);
			REQUIRE(scene_geom_init(&g, &sc, W, S, -1, err, sizeof(err)) == 0);
			sc.above = SCENE_ABOVE_CLAMP;
			REQUIRE(engine_samples(engines[e], &sc, &g, c) == 0);
			for (int rule = 1; rule < 3; rule++) {
				sc.above = (scene_above)rule;
				REQUIRE(engine_samples(engines[e], &sc, &g, x) == 0);
				for (size_t k = 0; k < n; k++) {
					if (c[k] < 0 || c[k] / W == 0)
						continue;
					bad += x[k] != c[k];
					same++;
				}
			}
			CHECKF(bad == 0 && same > 0, "view %zu %s: %d of %d samples moved",
			       v, render_engine_name(engines[e]), bad, same);
			free(c);
			free(x);
		}
}

/* A frame of sc from a renderer made fresh, for comparing with one made
 * by render_renew. */
static memfb *frame_of(render *rd, const scene_geom *g, const memfb *sky)
{
	memfb *out = memfb_new(g->W, g->S, &sky->cv.fmt, 0);

	if (!out)
		abort();
	memcpy(out->cv.pixels, sky->cv.pixels, sky->cv.stride * (size_t)g->S);
	render_frame(rd, &out->cv);
	return out;
}

/* A new view of the same sky (a button step): render_renew takes the
 * old renderer's saved sky over where the view leaves it as it was (the
 * shore row kept), fills its own where the column tops move (the shore
 * row moved), and either way draws what a fresh renderer draws. */
TEST(above_renew_takes_the_sky_over_only_when_it_fits)
{
	static const struct {
		const char *to; /* the new view's one change */
		int taken;
	} steps[] = {
		{ "height=3.1", 1 },
		{ "distance=12", 1 },
		{ "shore=70", 0 },
	};

	for (size_t k = 0; k < ARRAY_LEN(steps); k++)
		for (int rule = 0; rule < 3; rule++) {
			const char *kv0[] = { "shore=60", "distance=1", "preset=breeze", NULL };
			const char *kv1[] = { "shore=60", "distance=1", "preset=breeze",
					      steps[k].to, NULL };
			canvas_format f;
			memfb *sky, *a, *b;
			render *r0, *r1, *fresh;
			const canvas *old;
			scene s0, s1;
			scene_geom g0, g1;
			char err[256];

			canvas_format_by_name("rgb565", &f);
			tu_scene(&s0, kv0);
			tu_scene(&s1, kv1);
			s0.above = s1.above = (scene_above)rule;
			REQUIRE(scene_geom_init(&g0, &s0, 97, 101, -1, err, sizeof(err)) == 0);
			REQUIRE(scene_geom_init(&g1, &s1, 97, 101, -1, err, sizeof(err)) == 0);
			sky = memfb_new(97, 101, &f, 0);
			REQUIRE(sky);
			tu_coord_fill(&sky->cv);
			r0 = render_new(RENDER_ENGINE_FIXED, &s0, &g0, &sky->cv, err, sizeof(err));
			REQUIRE(r0);
			old = render_sky(r0);
			r1 = render_renew(r0, &s1, &g1, &sky->cv, err, sizeof(err));
			fresh = render_new(RENDER_ENGINE_FIXED, &s1, &g1, &sky->cv, err,
					   sizeof(err));
			REQUIRE(r1 && fresh);
			CHECKF((render_sky(r1) == old) == steps[k].taken,
			       "%s, rule %d: the sky %s", steps[k].to, rule,
			       steps[k].taken ? "was not taken over" : "was taken over");
			a = frame_of(r1, &g1, sky);
			b = frame_of(fresh, &g1, sky);
			CHECKF(!memcmp(a->cv.pixels, b->cv.pixels, a->cv.stride * 101u),
			       "%s, rule %d: the renewed frame differs from a fresh one",
			       steps[k].to, rule);
			memfb_free(a);
			memfb_free(b);
			render_free(fresh);
			render_free(r1);
			render_free(r0);
			memfb_free(sky);
		}
}
