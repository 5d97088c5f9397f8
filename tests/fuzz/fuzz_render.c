/*
 * fuzz_render.c - every engine on small scenes made from the input bytes.
 *
 * The bytes choose a screen (2 .. 64 pixels a side, a format, a stride
 * padding) and a scene, set through scene_set as a scene file would set
 * it; a scene that scene_set or scene_geom_init refuses is skipped.  The
 * screen holds a coordinate sky (tests/testutil.h) with its water pixels
 * (scene_water_point at the pixel centre) poisoned; scene_first_water_row
 * must name the first of them in each column.  After a frame: the guards
 * and the padding are intact, no sky pixel changed, every water pixel was
 * written (it no longer holds the poison: a second render over a different
 * poison gives the same pixels), and, without a tint, each water pixel
 * shows a sky pixel above the first water row of its column, the one
 * render_samples names.
 */
#include "fuzz.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"
#include "render/render.h"
#include "scene/scene.h"
#include "testutil.h"

#define PAD_BYTE 0xc3

/* The input, read a byte at a time; zeros once it runs out. */
typedef struct bytes {
	const uint8_t *p;
	size_t n;
} bytes;

static unsigned take(bytes *b)
{
	if (!b->n)
		return 0;
	b->n--;
	return *b->p++;
}

static unsigned take16(bytes *b)
{
	unsigned hi = take(b);

	return hi << 8 | take(b);
}

/* 10^(lo + (hi - lo) u / 65535): a value anywhere in a range of decades. */
static double take_log(bytes *b, double lo, double hi)
{
	return pow(10, lo + (hi - lo) * take16(b) / 65535.0);
}

/* One key through scene_set; -1 if refused. */
static int set(scene *sc, const char *key, double v)
{
	char value[64], err[256];

	snprintf(value, sizeof(value), "%.17g", v);
	return scene_set(sc, key, value, err, sizeof(err)) == 0 ? 0 : -1;
}

static int set_str(scene *sc, const char *key, const char *value)
{
	char err[256];

	return scene_set(sc, key, value, err, sizeof(err)) == 0 ? 0 : -1;
}

static int take_waves(scene *sc, bytes *b)
{
	int n = (int)(take(b) % 5);

	if (set_str(sc, "waves", "none") < 0)
		return -1;
	for (int k = 0; k < n; k++) {
		char w[160], err[256];
		double a = take_log(b, -7, 1), l = take_log(b, -5, 6);
		double dir = take(b) * 360.0 / 256, ph = take(b) * 360.0 / 256;

		snprintf(w, sizeof(w), "%.17g,%.17g,%.17g,%.17g", a, l, dir, ph);
		if (scene_set(sc, "wave", w, err, sizeof(err)) != 0)
			return -1;
	}
	return 0;
}

/* The shore: the default, a row, a sky distance or auto (with a blank
 * area of the screen's bottom rows, as if the screen had one). */
static int take_shore(scene *sc, bytes *b, int S, int *sky_end)
{
	unsigned mode = take(b) % 4, v = take16(b);

	*sky_end = -1;
	switch (mode) {
	case 1:
		return set(sc, "shore", (double)(v % (unsigned)(S + 2)));
	case 2: {
		double y = take_log(b, -3, 9);

		return set(sc, "sky-distance", v & 1 ? -y : y);
	}
	case 3:
		*sky_end = (int)(v % (unsigned)S);
		return set_str(sc, "shore", "auto");
	}
	return 0;
}

static int take_colour(scene *sc, bytes *b)
{
	unsigned mode = take(b) % 4, c = take(b) << 16;
	char s[16];

	c |= take(b) << 8;
	c |= take(b);
	if (mode == 0)
		return 0;
	snprintf(s, sizeof(s), "%06x", c);
	if (set_str(sc, "water-colour", s) < 0)
		return -1;
	if (mode == 2)
		return set(sc, "reflectance", take(b) / 255.0);
	if (mode == 3)
		return set_str(sc, "reflectance", "none");
	return 0;
}

static int take_scene(scene *sc, bytes *b, int S, int *sky_end)
{
	unsigned t = take16(b);
	double secs = (double)(t >> 1) * take_log(b, -4, 16) / 32767.0;

	scene_defaults(sc);
	if (set(sc, "fov", 1 + 169 * take16(b) / 65535.0) < 0 ||
	    set(sc, "height", take_log(b, -3, 7)) < 0 ||
	    set(sc, "distance", take_log(b, -3, 7)) < 0 ||
	    set_str(sc, "projection", take(b) & 1 ? "sphere" : "rectilinear") < 0 ||
	    take_shore(sc, b, S, sky_end) < 0 || take_waves(sc, b) < 0 ||
	    set(sc, "time", t & 1 ? -secs : secs) < 0)
		return -1;
	/* The checks read coordinates back from the frame: the virtual
	 * rows above the sky of extend and mirror (docs/model.md §5.8) are
	 * none, and tests/test_above.c holds them instead. */
	if (set_str(sc, "above", "clamp") < 0)
		return -1;
	return take_colour(sc, b);
}

static uint32_t poison_value(const canvas *c, unsigned k)
{
	/* Neither decodes to a coordinate inside a 64 x 64 screen. */
	uint32_t v = k ? 0xaaaaaaaau : 0xffffffffu;

	return c->fmt.bpp == 32 ? v : v & ((1u << c->fmt.bpp) - 1);
}

static void poison_water(canvas *c, const uint8_t *water, uint32_t v)
{
	for (int j = 0; j < c->height; j++)
		for (int i = 0; i < c->width; i++)
			if (water[(size_t)j * c->width + i])
				canvas_put_native(c, i, j, v);
}

/* The water pixels, and the first water row of each column, which
 * scene_first_water_row must find. */
static void find_water(const scene_geom *g, uint8_t *water, int *first)
{
	for (int i = 0; i < g->W; i++) {
		first[i] = g->S;
		for (int j = g->S - 1; j >= 0; j--) {
			double u = i + 0.5 - g->W / 2.0, w = g->S / 2.0 - (j + 0.5);

			water[(size_t)j * g->W + i] = (uint8_t)scene_water_point(g, u, w,
										NULL);
			if (water[(size_t)j * g->W + i])
				first[i] = j;
		}
		if (scene_first_water_row(g, i) != first[i]) {
			fprintf(stderr, "fuzz_render: column %d: first water row %d, "
				"scene_first_water_row says %d\n", i, first[i],
				scene_first_water_row(g, i));
			abort();
		}
	}
}

typedef struct screen {
	const scene *sc;
	const scene_geom *g;
	canvas_format fmt;
	size_t pad;
	uint8_t *water;    /* 1 for a water pixel, W x S */
	int *first;        /* scene_first_water_row of each column */
	uint32_t *written; /* the first render's water pixels */
	int32_t *map;      /* render_samples */
} screen;

/* Whether water pixel (i, j) samples a pixel that is water itself: only a
 * column without sky (first water row 0) has no other row 0 to give. */
static int own_water(const screen *s, const canvas *c, int i, int j)
{
	int32_t m = s->map[(size_t)j * c->width + i];

	return m >= 0 && s->water[m] && s->first[m % c->width] == 0;
}

/* Guards, padding and sky after a frame; the water pixels into
 * s->written (first pass) or compared with it. */
static void check_frame(const screen *s, const memfb *fb, render_engine e,
			int pass)
{
	const canvas *c = &fb->cv;

	if (!memfb_guard_ok(fb) || !memfb_padding_ok(fb, PAD_BYTE)) {
		fprintf(stderr, "fuzz_render: %s, pass %d: wrote outside the "
			"pixels\n", render_engine_name(e), pass);
		abort();
	}
	for (int i = 0; i < c->width; i++)
		for (int j = 0; j < c->height; j++) {
			uint32_t v = canvas_get_native(c, i, j);
			int si, sj;

			tu_coord_decode(c, v, &si, &sj);
			if (s->water[(size_t)j * c->width + i] && own_water(s, c, i, j)) {
				/* A column with no sky samples its row 0
				 * (docs/model.md §5.7), here a poisoned water
				 * pixel of the saved screen. */
				/* the render object of pass 2 saved pass 1's */
				unsigned saved = pass == 2 ? 1u : (unsigned)pass;

				if (s->sc->refl == SCENE_REFL_NONE &&
				    v != poison_value(c, saved)) {
					fprintf(stderr, "fuzz_render: %s, pass %d: water "
						"pixel (%d, %d) does not show the saved "
						"screen's row 0\n",
						render_engine_name(e), pass, i, j);
					abort();
				}
				continue;
			}
			if (!s->water[(size_t)j * c->width + i]) {
				if (si != i || sj != j) {
					fprintf(stderr, "fuzz_render: %s, pass %d: sky "
						"pixel (%d, %d) written\n",
						render_engine_name(e), pass, i, j);
					abort();
				}
				continue;
			}
			if (pass == 0)
				s->written[(size_t)j * c->width + i] = v;
			else if (s->written[(size_t)j * c->width + i] != v) {
				fprintf(stderr, "fuzz_render: %s, pass %d: water "
					"pixel (%d, %d) not written, or from poison\n",
					render_engine_name(e), pass, i, j);
				abort();
			}
			if (s->sc->refl != SCENE_REFL_NONE)
				continue;
			if (si >= c->width || sj >= s->first[si] ||
			    s->map[(size_t)j * c->width + i] != sj * c->width + si) {
				fprintf(stderr, "fuzz_render: %s, pass %d: water "
					"pixel (%d, %d) shows (%d, %d), not a sky pixel "
					"or not its sample %d\n",
					render_engine_name(e), pass, i, j, si, sj,
					(int)s->map[(size_t)j * c->width + i]);
				abort();
			}
		}
}

/* One engine: two render objects over two poisons, and a frame after
 * render_invalidate over the first poison again. */
static void run_engine(const screen *s, render_engine e)
{
	memfb *fb = memfb_new(s->g->W, s->g->S, &s->fmt, s->pad);
	render *rd[2] = { NULL, NULL };
	char err[256];

	if (!fb)
		abort();
	memfb_poison(fb, PAD_BYTE);
	for (int pass = 0; pass < 3; pass++) {
		int k = pass == 2 ? 1 : pass;

		tu_coord_fill(&fb->cv);
		poison_water(&fb->cv, s->water, poison_value(&fb->cv, pass & 1));
		if (pass < 2) {
			rd[k] = render_new(e, s->sc, s->g, &fb->cv, err, sizeof(err));
			if (!rd[k]) {
				fprintf(stderr, "fuzz_render: %s refused a valid scene: "
					"%s\n", render_engine_name(e), err);
				abort();
			}
		} else {
			render_invalidate(rd[k]);
		}
		if (pass == 0 && render_samples(rd[0], s->map) < 0)
			abort();
		render_frame(rd[k], &fb->cv);
		check_frame(s, fb, e, pass);
	}
	render_free(rd[0]);
	render_free(rd[1]);
	memfb_free(fb);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const char *const formats[] = { "xrgb8888", "rgb565", "bgr888",
					       "rgbx8888" };
	static const render_engine engines[] = { RENDER_ENGINE_FIXED,
						 RENDER_ENGINE_FLOAT,
						 RENDER_ENGINE_REFERENCE };
	bytes b = { data, size };
	int W = 2 + (int)(take(&b) % 63), S = 2 + (int)(take(&b) % 63);
	unsigned layout = take(&b);
	int sky_end;
	scene sc;
	scene_geom g;
	screen s = { &sc, &g, { 0 }, layout >> 2 & 15, NULL, NULL, NULL, NULL };
	char err[256];

	if (canvas_format_by_name(formats[layout & 3], &s.fmt) < 0)
		abort();
	if (take_scene(&sc, &b, S, &sky_end) < 0 ||
	    scene_geom_init(&g, &sc, W, S, sky_end, err, sizeof(err)) < 0)
		return 0;
	s.water = malloc((size_t)W * S);
	s.first = malloc((size_t)W * sizeof(*s.first));
	s.written = malloc((size_t)W * S * sizeof(*s.written));
	s.map = malloc((size_t)W * S * sizeof(*s.map));
	if (!s.water || !s.first || !s.written || !s.map)
		abort();
	find_water(&g, s.water, s.first);
	for (size_t e = 0; e < sizeof(engines) / sizeof(engines[0]); e++)
		run_engine(&s, engines[e]);
	free(s.water);
	free(s.first);
	free(s.written);
	free(s.map);
	return 0;
}
