/*
 * Tinted water (reflectance and water colour): the table engines'
 * reflectance against the reference's Schlick term, the SIMD Fresnel
 * kernels against the portable C, the gather's blend loops against
 * canvas_unpack -> blend -> canvas_pack for every layout, and whole tinted
 * frames against reference_render, in every pixel format, odd widths and
 * padded strides, with guard bytes.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/canvas.h"
#include "render/gather.h"
#include "pixels/memfb.h"
#include "render/reference.h"
#include "render/render.h"
#include "render/simd.h"
#include "render/fixed/fixed.h"
#include "render/float.h"
#include "render/tables.h"
#include "test.h"
#include "testutil.h"

typedef struct tint_case {
	const char *name;
	const char *kv[12];
	int W, S;
} tint_case;

/* Scenes for the reflectance: every path of the engines (fast and exact
 * rectilinear rows, rows whose waves are skipped, sphere rows, fallbacks
 * and dives), grazing and steep views, odd widths for the SIMD tails. */
static const tint_case refl_cases[] = {
	{ "breeze", { "preset=breeze", NULL }, 203, 120 },
	{ "choppy", { "preset=choppy", NULL }, 160, 100 },
	{ "calm", { "preset=calm", NULL }, 97, 60 },
	{ "flat", { "waves=none", NULL }, 97, 60 },
	{ "grazing", { "preset=breeze", "height=0.3", "distance=200", NULL }, 161,
	  100 },
	{ "very-grazing", { "preset=breeze", "height=0.02", "distance=1000", NULL },
	  160, 100 },
	{ "far-shore", { "preset=breeze", "height=2", "sky-distance=20000", NULL },
	  150, 90 },
	{ "steep", { "waves=none", "wave=0.08,1.0,80", "wave=0.04,0.5,130", NULL },
	  160, 100 },
	{ "steep-fallback-dive", { "waves=none", "wave=0.3,1.0,90", "wave=0.2,0.7,30",
				   NULL },
	  120, 80 },
	{ "wide", { "preset=choppy", "fov=160", "height=3", NULL }, 143, 80 },
	{ "down", { "preset=breeze", "distance=0.2", "height=5", "fov=90", NULL }, 120,
	  80 },
	{ "sphere", { "projection=sphere", "fov=120", "preset=breeze", NULL }, 120,
	  80 },
	{ "sphere-grazing", { "projection=sphere", "fov=150", "preset=choppy",
			      "height=0.5", "distance=100", NULL },
	  120, 80 },
	{ "odd", { "preset=breeze", NULL }, 23, 7 },
	{ "seven", { "preset=choppy", "shore=3", NULL }, 7, 5 },
};

#define RGUARD 9
#define RPOISON 0xbeef

/* Every row's reflectances of engine e (0 fixed, 1 float) with kernel set
 * simd, into refl (nrows * (W + RGUARD)); -1 if a row wrote past its
 * span. */
static int engine_refl(const tables *t, const scene *sc, int e, simd_set simd,
		       uint16_t *refl, uint32_t *idx)
{
	size_t stride = (size_t)t->W + RGUARD;

	for (size_t k = 0; k < (size_t)t->nrows * stride; k++)
		refl[k] = RPOISON;
	for (int r = 0; r < t->nrows; r++) {
		const tables_row *row = &t->rows[r];
		uint16_t *out = refl + (size_t)r * stride;
		engine_stats st = { 0 };

		if (e == 0) {
			rfixed_frame fr;

			rfixed_frame_init(&fr, t, sc->time, 0);
			fr.simd = simd;
			rfixed_row(t, &fr, row, idx, out, &st);
		} else {
			rfloat_frame fr;

			rfloat_frame_init(&fr, t, sc->time);
			fr.simd = simd;
			rfloat_row(t, &fr, row, idx, out, &st);
		}
		for (int g = row->last > row->first ? row->last - row->first : 0;
		     g < t->W + RGUARD; g++)
			if (out[g] != RPOISON)
				return -1;
	}
	return 0;
}

/*
 * docs/model.md §8.3's Schlick term per water pixel: each engine's reflectance
 * within 2/256 of the reference's (R0 = 0.02, the cosine of -q and n
 * clamped at 0), on every scene above, at several times.
 */
TEST(tint_reflectance_matches_reference)
{
	for (size_t k = 0; k < ARRAY_LEN(refl_cases); k++) {
		const tint_case *c = &refl_cases[k];
		scene sc;
		scene_geom g;
		char err[256];
		tables *t;
		reference *ref;
		uint16_t *refl;
		uint32_t *idx;
		size_t stride;

		tu_scene(&sc, c->kv);
		REQUIRE(scene_set(&sc, "reflectance", "fresnel", err, sizeof(err)) == 0);
		REQUIRE(scene_geom_init(&g, &sc, c->W, c->S, -1, err, sizeof(err)) == 0);
		t = tables_build(&sc, &g);
		ref = reference_new(&sc, &g);
		REQUIRE(t && ref);
		stride = (size_t)t->W + RGUARD;
		refl = malloc((size_t)t->nrows * stride * sizeof(*refl));
		idx = malloc((size_t)t->W * sizeof(*idx));
		REQUIRE(refl && idx);
		for (int step = 0; step < 3; step++) {
			sc.time.sec = 1 + 7 * step;
			sc.time.nsec = 250000000 * step;
			reference_set_time(ref, sc.time);
			for (int e = 0; e < 2; e++) {
				double worst = 0;
				size_t n = 0;
				int wi = -1, wj = -1;

				CHECKF(engine_refl(t, &sc, e, simd_best(), refl, idx) == 0,
				       "%s: %s wrote past a row", c->name,
				       e ? "float" : "fixed");
				for (int r = 0; r < t->nrows; r++) {
					const tables_row *row = &t->rows[r];

					for (int i = row->first; i < row->last; i++) {
						reference_sample s;
						double d;

						if (reference_sample_at(ref, i, row->j, &s) ==
						    REF_SKY)
							continue;
						d = fabs(refl[(size_t)r * stride +
							      (size_t)(i - row->first)] /
								 256.0 -
							 s.reflectance);
						if (d > worst) {
							worst = d;
							wi = i;
							wj = row->j;
						}
						n++;
					}
				}
				CHECKF(n > 0 && worst <= 2 / 256.0,
				       "%s t=%lld: %s reflectance off by %.2f/256 at (%d, %d)",
				       c->name, (long long)sc.time.sec,
				       e ? "float" : "fixed", worst * 256, wi, wj);
				if (getenv("TINT_VERBOSE"))
					printf("%s %s worst %.3f/256 over %zu\n", c->name,
					       e ? "float" : "fixed", worst * 256, n);
			}
		}
		free(idx);
		free(refl);
		reference_free(ref);
		tables_free(t);
	}
}

/* Eight waves each as steep along x as the slopes saturate (|A K cos| >= 4):
 * raw slopes in Q23, the one format below Q24, where the Fresnel stage
 * shifts the slopes left instead of right (fzrow's two cases). */
static const tint_case low_q_case = {
	"eight-steep",
	{ "waves=none", "wave=0.5,0.5,0", "wave=0.5,0.5,5", "wave=0.5,0.5,10",
	  "wave=0.5,0.5,15", "wave=0.5,0.5,20", "wave=0.5,0.5,25",
	  "wave=0.5,0.5,30", "wave=0.5,0.5,35", NULL },
	61, 40
};

/* One scene's reflectances by every kernel set against C's. */
static void fresnel_kernels_case(const tint_case *c, int low_q)
{
	scene sc;
	scene_geom g;
	char err[256];
	tables *t;
	uint16_t *a, *b;
	uint32_t *idx;
	size_t n;

	tu_scene(&sc, c->kv);
	REQUIRE(scene_set(&sc, "reflectance", "fresnel", err, sizeof(err)) == 0);
	REQUIRE(scene_geom_init(&g, &sc, c->W, c->S, -1, err, sizeof(err)) == 0);
	t = tables_build(&sc, &g);
	REQUIRE(t);
	CHECKF((t->slope_q < 24) == low_q, "%s: slopes in Q%d", c->name, t->slope_q);
	n = (size_t)t->nrows * ((size_t)t->W + RGUARD);
	a = malloc(n * sizeof(*a));
	b = malloc(n * sizeof(*b));
	idx = malloc((size_t)t->W * sizeof(*idx));
	REQUIRE(a && b && idx);
	for (int e = 0; e < 2; e++)
		for (simd_set s = SIMD_C + 1; s < SIMD_NSETS; s++) {
			size_t diff = 0;

			if (!simd_available(s))
				continue;
			for (int step = 0; step < 4; step++) {
				sc.time.sec = 3 * step;
				sc.time.nsec = 123456789;
				CHECK(engine_refl(t, &sc, e, s, a, idx) == 0);
				CHECK(engine_refl(t, &sc, e, SIMD_C, b, idx) == 0);
				for (size_t q = 0; q < n; q++)
					diff += a[q] != b[q];
			}
			CHECKF(diff == 0, "%s: %zu %s reflectances differ (%s vs c)",
			       c->name, diff, e ? "float" : "fixed", simd_name(s));
		}
	free(idx);
	free(a);
	free(b);
	tables_free(t);
}

/* Every kernel set this machine runs against the portable C, bit for
 * bit, with no write past a row: the fixed engine's Fresnel kernels (the
 * AVX2 one too where AVX-512 would be chosen; NEON's on ARM) and the
 * float engine's, whose slopes come from the set.  Both slope formats of
 * the Fresnel stage (above and below Q24), odd widths for the tails. */
TEST(tint_fresnel_kernels_agree_bit_for_bit)
{
	for (size_t k = 0; k < ARRAY_LEN(refl_cases); k++)
		fresnel_kernels_case(&refl_cases[k], 0);
	fresnel_kernels_case(&low_q_case, 1);
}

/* ------------------------------------------------------------------ */
/* The gather's blend.                                                 */

typedef struct tint_fmt {
	const char *name;
	canvas_format f;
} tint_fmt;

/* The named layouts and three that only canvas_format_check accepts. */
static const tint_fmt tint_fmts[] = {
	{ "xrgb8888", { 0 } },
	{ "xbgr8888", { 0 } },
	{ "rgbx8888", { 0 } },
	{ "bgrx8888", { 0 } },
	{ "rgb888", { 0 } },
	{ "bgr888", { 0 } },
	{ "rgb565", { 0 } },
	{ "bgr565", { 0 } },
	{ "custom32", { 32, { 0, 8 }, { 24, 8 }, { 8, 8 } } },
	{ "custom24", { 24, { 8, 8 }, { 16, 8 }, { 0, 8 } } },
	{ "custom16", { 16, { 0, 5 }, { 10, 6 }, { 5, 5 } } },
};

static canvas_format tint_format(const tint_fmt *t)
{
	canvas_format f = t->f;

	if (t->f.bpp == 0 && canvas_format_by_name(t->name, &f) < 0)
		abort();
	return f;
}

static uint64_t tint_rng(uint64_t *s)
{
	*s = *s * 6364136223846793005ull + 1442695040888963407ull;
	return *s >> 33;
}

/* docs/model.md §8.4's blend as the generic path computes it:
 * unpack, per 8-bit channel (R s + (256 - R) c + 128) >> 8, pack. */
static uint32_t tint_expect(const canvas_format *f, uint32_t native, unsigned r,
			    canvas_rgb c)
{
	canvas_rgb s = canvas_unpack(f, native), o = 0;

	for (int sh = 0; sh <= 16; sh += 8)
		o |= ((((s >> sh) & 0xff) * r + ((c >> sh) & 0xff) * (256 - r) + 128) >>
		      8)
		     << sh;
	return canvas_pack(f, o);
}

#define TINT_POISON 0x5a

/*
 * gather_row_blend (and gather_row) on random sky pixels (every byte random, so the bytes
 * that are no channel must come out cleared), random indices with skipped
 * ones, per-pixel and constant R including 0 and 256, into rows of odd
 * widths and odd stride paddings (misaligned rows take the bytewise
 * stores): the generic path's bits exactly, nothing written outside the
 * span, over the padding or past the guards.
 */
#define SKY_W 37
#define SKY_H 11

/* One row of width W (stride padding pad) blended with per-pixel R (r < 0)
 * or the constant r, or gathered without a blend (r > 256): the number of pixels that differ from the generic
 * blend or from the poison they should have kept; -1 if memory ran out or
 * something was written outside the pixels. */
static long blend_row_errors(const canvas_format *f, const memfb *sky, int W,
			     size_t pad, int r, canvas_rgb c, uint64_t *seed)
{
	unsigned bpp = canvas_bytes_pp(f);
	uint32_t poison = TINT_POISON * 0x01010101u &
			  (bpp == 4 ? 0xffffffffu : (1u << (8 * bpp)) - 1);
	int first = W / 3, n = W - first - (W > 8);
	memfb *out = memfb_new(W, 3, f, pad);
	uint32_t idx[64];
	uint16_t refl[64];
	long bad = 0;

	if (!out)
		return -1;
	memfb_poison(out, TINT_POISON);
	for (int x = 0; x < n; x++) {
		idx[x] = tint_rng(seed) % 10 == 0
				 ? GATHER_SKIP
				 : (uint32_t)(tint_rng(seed) % (SKY_W * SKY_H));
		refl[x] = (uint16_t)(x == 0 ? 0 : x == 1 ? 256 : tint_rng(seed) % 257);
	}
	if (r > 256)
		gather_row(&sky->cv, &out->cv, 1, first, n, idx);
	else
		gather_row_blend(&sky->cv, &out->cv, 1, first, n, idx,
				 r < 0 ? refl : NULL, r < 0 ? 0 : (unsigned)r, c);
	for (int j = 0; j < 3; j++)
		for (int i = 0; i < W; i++) {
			int x = i - first;
			uint32_t want = poison;

			if (j == 1 && x >= 0 && x < n && idx[x] != GATHER_SKIP &&
			    r > 256)
				want = canvas_get_native(&sky->cv, (int)(idx[x] % SKY_W),
							 (int)(idx[x] / SKY_W));
			else if (j == 1 && x >= 0 && x < n && idx[x] != GATHER_SKIP)
				want = tint_expect(
					f,
					canvas_get_native(&sky->cv, (int)(idx[x] % SKY_W),
							  (int)(idx[x] / SKY_W)),
					r < 0 ? refl[x] : (unsigned)r, c);
			bad += canvas_get_native(&out->cv, i, j) != want;
		}
	if (!memfb_guard_ok(out) || !memfb_padding_ok(out, TINT_POISON))
		bad = -1;
	memfb_free(out);
	return bad;
}

TEST(tint_blend_matches_generic)
{
	static const int widths[] = { 1, 7, 23, 64 };
	static const size_t pads[] = { 0, 1, 2, 3, 5 };
	/* -1: per pixel; 257: gather_row, no blend */
	static const int rs[] = { -1, 0, 1, 77, 128, 255, 256, 257 };
	uint64_t seed = 12345;

	for (size_t fi = 0; fi < ARRAY_LEN(tint_fmts); fi++) {
		canvas_format f = tint_format(&tint_fmts[fi]);
		memfb *sky = memfb_new(SKY_W, SKY_H, &f, 0);

		REQUIRE(sky);
		for (size_t k = 0; k < SKY_W * SKY_H * (size_t)canvas_bytes_pp(&f); k++)
			sky->cv.pixels[k] = (uint8_t)tint_rng(&seed);
		for (size_t wi = 0; wi < ARRAY_LEN(widths); wi++)
			for (size_t pi = 0; pi < ARRAY_LEN(pads); pi++)
				for (size_t ri = 0; ri < ARRAY_LEN(rs); ri++) {
					canvas_rgb c = ri == 2 ? 0xffffff
							       : (canvas_rgb)tint_rng(&seed) &
									 0xffffff;
					long bad = blend_row_errors(&f, sky, widths[wi],
								    pads[pi], rs[ri], c,
								    &seed);

					CHECKF(bad == 0,
					       "%s W=%d pad=%zu R=%d: %ld pixels wrong "
					       "(-1: wrote outside the pixels)",
					       tint_fmts[fi].name, widths[wi], pads[pi],
					       rs[ri], bad);
				}
		memfb_free(sky);
	}
}

/*
 * Every 16-bit native value (so every 5-6-5 field value) and every 8-bit
 * channel value of the byte layouts, against the generic blend, at every R
 * from 0 to 256 (the 5-6-5 loop's narrowing formulas are exact only if
 * they agree with canvas_pack for every blended byte).
 */
TEST(tint_blend_exhaustive)
{
	static const canvas_rgb colours[] = { 0x000000, 0xffffff, 0x203848, 0xa5c3e1 };

	for (size_t fi = 0; fi < ARRAY_LEN(tint_fmts); fi++) {
		canvas_format f = tint_format(&tint_fmts[fi]);
		int W = f.bpp == 16 ? 256 : 16, S = f.bpp == 16 ? 256 : 16;
		memfb *sky = memfb_new(W, S, &f, 0);
		memfb *out = memfb_new(W, S, &f, 1); /* misaligned rows too */
		uint32_t *idx = malloc((size_t)W * (size_t)S * sizeof(*idx));
		uint16_t *refl = malloc((size_t)W * (size_t)S * sizeof(*refl));
		size_t bad = 0;

		REQUIRE(sky && out && idx && refl);
		for (int k = 0; k < W * S; k++) {
			/* 16 bpp: every native value; else the byte k in
			 * every channel, and its mirror images */
			uint32_t v = f.bpp == 16 ? (uint32_t)k
						 : (uint32_t)k | (uint32_t)(255 - k) << 8 |
							   (uint32_t)(k ^ 0x5a) << 16 |
							   (uint32_t)(k * 7 & 0xff) << 24;

			canvas_put_native(&sky->cv, k % W, k / W, v);
			idx[k] = (uint32_t)k;
		}
		for (size_t ci = 0; ci < ARRAY_LEN(colours); ci++)
			for (unsigned r = 0; r <= 256; r += f.bpp == 16 ? 3 : 1) {
				for (int k = 0; k < W * S; k++)
					refl[k] = (uint16_t)((r + (unsigned)k) % 257);
				for (int j = 0; j < S; j++)
					gather_row_blend(&sky->cv, &out->cv, j, 0, W,
							 idx + j * W,
							 ci % 2 ? refl + j * W : NULL, r,
							 colours[ci]);
				for (int k = 0; k < W * S; k++)
					bad += canvas_get_native(&out->cv, k % W, k / W) !=
					       tint_expect(&f,
							   canvas_get_native(&sky->cv, k % W,
									     k / W),
							   ci % 2 ? refl[k] : r, colours[ci]);
			}
		CHECKF(bad == 0, "%s: %zu pixels differ from the generic blend",
		       tint_fmts[fi].name, bad);
		CHECK(memfb_guard_ok(out));
		free(refl);
		free(idx);
		memfb_free(out);
		memfb_free(sky);
	}
}

/* ------------------------------------------------------------------ */
/* Whole tinted frames.                                                */

static const tint_case frame_cases[] = {
	{ "breeze-fresnel", { "preset=breeze", "reflectance=fresnel",
			      "water-colour=203848", NULL },
	  61, 40 },
	{ "choppy-const", { "preset=choppy", "reflectance=0.6",
			    "water-colour=e0a010", NULL },
	  23, 17 },
	{ "grazing-fresnel", { "preset=breeze", "height=0.3", "distance=200",
			       "reflectance=fresnel", "water-colour=ffffff", NULL },
	  61, 40 },
	{ "calm-fresnel", { "preset=calm", "reflectance=fresnel",
			    "water-colour=000000", NULL },
	  23, 17 },
	{ "flat-const", { "waves=none", "reflectance=0.3", "water-colour=4080c0",
			  NULL },
	  23, 17 },
	{ "sphere-fresnel", { "projection=sphere", "fov=120", "preset=breeze",
			      "reflectance=fresnel", "water-colour=102030", NULL },
	  61, 40 },
	{ "seven-fresnel", { "preset=choppy", "shore=3", "reflectance=fresnel",
			     "water-colour=c0c0c0", NULL },
	  7, 5 },
};

/* A picture of hashed noise: neighbouring pixels differ by a lot, so a
 * blend that used the wrong sky pixel or the wrong R shows. */
static void tint_picture(canvas *cv)
{
	for (int j = 0; j < cv->height; j++)
		for (int i = 0; i < cv->width; i++) {
			uint32_t h = (uint32_t)i * 73856093u ^ (uint32_t)j * 19349663u;

			h *= 0x9e3779b1u;
			canvas_put(cv, i, j, (h >> 8) & 0xffffff);
		}
}

/* Largest channel difference of two native values: in 8-bit units for
 * byte channels, in field steps for 5-6-5. */
static unsigned tint_channel_diff(const canvas_format *f, uint32_t a, uint32_t b)
{
	const canvas_field *ch[3] = { &f->red, &f->green, &f->blue };
	unsigned worst = 0;

	for (int k = 0; k < 3; k++) {
		uint32_t m = (1u << ch[k]->length) - 1;
		int va = (int)((a >> ch[k]->offset) & m), vb = (int)((b >> ch[k]->offset) & m);
		unsigned d = (unsigned)abs(va - vb);

		worst = d > worst ? d : worst;
	}
	return worst;
}

/*
 * Each engine's tinted frame against reference_render's, pixel by pixel,
 * in every layout, with and without odd stride padding: where both took
 * the same sky pixel (render_samples says which) every channel within 2
 * (8-bit channels) or one field step (5-6-5: a rounding boundary can fall
 * between two reflectances 1/256 apart); where they took different ones
 * (samples within the geometry's error of a pixel edge) at most 5% of the
 * water; pixels that are not water untouched, nothing written over the
 * padding or the guards.
 */
static void check_frame(const tint_case *c, const tint_fmt *tf, size_t pad,
			render_engine engine)
{
	canvas_format f = tint_format(tf);
	unsigned tol = f.bpp == 16 ? 1 : 2, worst = 0;
	size_t np = (size_t)c->W * (size_t)c->S, water = 0, differ = 0,
	       bad_water = 0, touched = 0, off = 0;
	memfb *scr = memfb_new(c->W, c->S, &f, pad);
	memfb *ref = memfb_new(c->W, c->S, &f, 0);
	memfb *pic = memfb_new(c->W, c->S, &f, 0);
	int32_t *ma = malloc(np * sizeof(*ma)), *mb = malloc(np * sizeof(*mb));
	render *ra = NULL, *rb = NULL;
	const char *en = render_engine_name(engine);
	scene sc;
	scene_geom g;
	char err[256];

	tu_scene(&sc, c->kv);
	sc.time.sec = 5;
	if (!scr || !ref || !pic || !ma || !mb ||
	    scene_geom_init(&g, &sc, c->W, c->S, -1, err, sizeof(err)) < 0) {
		test_fail(__FILE__, __LINE__, "%s: no memory or no scene", c->name);
		goto free_all;
	}
	memfb_poison(scr, TINT_POISON);
	tint_picture(&scr->cv);
	tint_picture(&ref->cv);
	tint_picture(&pic->cv);
	ra = render_new(engine, &sc, &g, &scr->cv, err, sizeof(err));
	rb = render_new(RENDER_ENGINE_REFERENCE, &sc, &g, &ref->cv, err, sizeof(err));
	if (!ra || !rb) {
		test_fail(__FILE__, __LINE__, "%s: %s", c->name, err);
		goto free_all;
	}
	render_frame(ra, &scr->cv);
	render_frame(rb, &ref->cv);
	render_samples(ra, ma);
	render_samples(rb, mb);
	for (int j = 0; j < c->S; j++)
		for (int i = 0; i < c->W; i++) {
			size_t q = (size_t)j * (size_t)c->W + (size_t)i;
			uint32_t va = canvas_get_native(&scr->cv, i, j);
			unsigned d;

			if ((ma[q] < 0) != (mb[q] < 0)) {
				bad_water++;
			} else if (ma[q] < 0) {
				touched += va != canvas_get_native(&pic->cv, i, j);
			} else if (ma[q] != mb[q]) {
				water++;
				differ++;
			} else {
				water++;
				d = tint_channel_diff(&f, va,
						      canvas_get_native(&ref->cv, i, j));
				worst = d > worst ? d : worst;
				off += d > tol;
			}
		}
	CHECKF(bad_water == 0 && touched == 0 && water > 0,
	       "%s %s %s: %zu pixels water in one engine only, %zu sky pixels "
	       "written, %zu water",
	       c->name, tf->name, en, bad_water, touched, water);
	CHECKF(off == 0, "%s %s pad %zu %s: %zu pixels off by more than %u (worst %u)",
	       c->name, tf->name, pad, en, off, tol, worst);
	CHECKF(differ * 20 <= water, "%s %s %s: %zu of %zu samples differ", c->name,
	       tf->name, en, differ, water);
	CHECKF(memfb_guard_ok(scr) && memfb_padding_ok(scr, TINT_POISON),
	       "%s %s pad %zu %s: wrote outside the pixels", c->name, tf->name, pad,
	       en);
	if (getenv("TINT_VERBOSE"))
		printf("%s %s pad %zu %s: worst %u, %zu of %zu samples differ\n",
		       c->name, tf->name, pad, en, worst, differ, water);
free_all:
	render_free(ra);
	render_free(rb);
	free(ma);
	free(mb);
	memfb_free(pic);
	memfb_free(ref);
	memfb_free(scr);
}

TEST(tint_frames_match_reference)
{
	static const size_t pads[] = { 0, 3 };
	static const render_engine engines[] = { RENDER_ENGINE_FIXED, RENDER_ENGINE_FLOAT };

	for (size_t k = 0; k < ARRAY_LEN(frame_cases); k++)
		for (size_t fi = 0; fi < ARRAY_LEN(tint_fmts); fi++)
			for (size_t pi = 0; pi < ARRAY_LEN(pads); pi++)
				for (size_t ei = 0; ei < ARRAY_LEN(engines); ei++)
					check_frame(&frame_cases[k], &tint_fmts[fi],
						    pads[pi], engines[ei]);
}
