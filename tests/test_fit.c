/*
 * test_fit.c - fitting a picture to a screen of another size: where it
 * goes (every mode, odd sizes, both aspects), and the pixels where they
 * are defined exactly: same size and `none` copy, a flat picture stays
 * flat, bars are black, whole-factor shrinks are block means, and a
 * doubled row is interpolated between pixel centres.
 */
#include "pixels/fit.h"
#include "pixels/memfb.h"
#include "test.h"

#include <stdint.h>
#include <string.h>
#include <sys/resource.h>

static memfb *noise(int w, int h, uint32_t seed)
{
	canvas_format f;
	memfb *fb;

	if (canvas_format_by_name("xrgb8888", &f) < 0)
		return NULL;
	fb = memfb_new(w, h, &f, 0);
	for (int y = 0; fb && y < h; y++)
		for (int x = 0; x < w; x++) {
			seed = seed * 1103515245u + 12345u;
			canvas_put(&fb->cv, x, y, seed >> 8 & 0xffffff);
		}
	return fb;
}

static memfb *flat(int w, int h, canvas_rgb c, const char *format)
{
	canvas_format f;
	memfb *fb;

	if (canvas_format_by_name(format, &f) < 0)
		return NULL;
	fb = memfb_new(w, h, &f, 0);
	for (int y = 0; fb && y < h; y++)
		for (int x = 0; x < w; x++)
			canvas_put(&fb->cv, x, y, c);
	return fb;
}

TEST(fit_rect_every_mode)
{
	static const struct {
		int pw, ph, sw, sh;
		image_fit mode;
		fit_rect want;
	} cases[] = {
		/* the photo on common screens */
		{ 1920, 1280, 800, 480, IMAGE_FIT_COVER, { 0, -26, 800, 533 } },
		{ 1920, 1280, 800, 480, IMAGE_FIT_CONTAIN, { 40, 0, 720, 480 } },
		{ 1920, 1280, 1920, 1080, IMAGE_FIT_COVER, { 0, -100, 1920, 1280 } },
		{ 1920, 1280, 1920, 1080, IMAGE_FIT_CONTAIN, { 150, 0, 1620, 1080 } },
		{ 1920, 1280, 800, 480, IMAGE_FIT_STRETCH, { 0, 0, 800, 480 } },
		{ 1920, 1280, 800, 480, IMAGE_FIT_NONE, { -560, -400, 1920, 1280 } },
		/* odd sizes: the odd pixel goes right or down */
		{ 7, 5, 12, 9, IMAGE_FIT_NONE, { 2, 2, 7, 5 } },
		{ 13, 7, 6, 4, IMAGE_FIT_NONE, { -3, -1, 13, 7 } },
		{ 13, 7, 13, 7, IMAGE_FIT_COVER, { 0, 0, 13, 7 } },
		{ 13, 7, 13, 7, IMAGE_FIT_CONTAIN, { 0, 0, 13, 7 } },
		/* a tall picture on a wide screen, and the other way round */
		{ 5, 11, 17, 6, IMAGE_FIT_COVER, { 0, -15, 17, 37 } },
		{ 5, 11, 17, 6, IMAGE_FIT_CONTAIN, { 7, 0, 3, 6 } },
		{ 11, 5, 6, 17, IMAGE_FIT_COVER, { -15, 0, 37, 17 } },
		{ 11, 5, 6, 17, IMAGE_FIT_CONTAIN, { 0, 7, 6, 3 } },
		/* never less than a pixel */
		{ 1000, 1, 3, 3, IMAGE_FIT_CONTAIN, { 0, 1, 3, 1 } },
		{ 1, 1, 3, 2, IMAGE_FIT_COVER, { 0, 0, 3, 3 } },
	};

	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		fit_rect r = image_fit_rect(cases[i].pw, cases[i].ph, cases[i].sw,
					    cases[i].sh, cases[i].mode);
		const fit_rect *w = &cases[i].want;

		CHECKF(r.x == w->x && r.y == w->y && r.w == w->w && r.h == w->h,
		       "case %zu (%s %dx%d on %dx%d): %d,%d %dx%d, want %d,%d "
		       "%dx%d",
		       i, image_fit_names[cases[i].mode], cases[i].pw,
		       cases[i].ph, cases[i].sw, cases[i].sh, r.x, r.y, r.w,
		       r.h, w->x, w->y, w->w, w->h);
	}
}

/* Same size in every mode, and `none` at any size, copy pixels. */
TEST(fit_same_size_and_none_copy)
{
	static const int sizes[][4] = {
		{ 13, 7, 13, 7 }, { 1, 1, 1, 1 }, { 13, 7, 6, 4 },
		{ 7, 5, 12, 9 },  { 5, 11, 17, 6 }, { 31, 2, 3, 19 },
	};
	canvas_format f;

	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	for (size_t i = 0; i < ARRAY_LEN(sizes); i++)
		for (int mode = 0; mode <= IMAGE_FIT_NONE; mode++) {
			int pw = sizes[i][0], ph = sizes[i][1];
			int sw = sizes[i][2], sh = sizes[i][3];
			int bad = 0;

			if ((pw != sw || ph != sh) && mode != IMAGE_FIT_NONE)
				continue;
			memfb *src = noise(pw, ph, (uint32_t)i + 1);
			memfb *dst = memfb_new(sw, sh, &f, 0);
			REQUIRE(src && dst);
			memfb_poison(dst, 0x5a);
			CHECK(image_fit_draw(&src->cv, &dst->cv, mode) == 0);
			fit_rect r = image_fit_rect(pw, ph, sw, sh, mode);
			for (int y = 0; y < sh; y++)
				for (int x = 0; x < sw; x++) {
					int sx = x - r.x, sy = y - r.y;
					canvas_rgb want = 0;

					if (sx >= 0 && sx < pw && sy >= 0 && sy < ph)
						want = canvas_get(&src->cv, sx, sy);
					bad += canvas_get(&dst->cv, x, y) != want;
				}
			CHECKF(!bad, "%dx%d on %dx%d, %s: %d pixels differ", pw,
			       ph, sw, sh, image_fit_names[mode], bad);
			CHECK(memfb_guard_ok(dst));
			memfb_free(src);
			memfb_free(dst);
		}
}

/* A flat picture stays exactly flat wherever it lands, in any format; the
 * rest (contain's and none's bars) is black. */
TEST(fit_flat_stays_flat_bars_black)
{
	static const int sizes[][4] = {
		{ 13, 7, 6, 4 },  { 6, 4, 13, 7 }, { 5, 11, 17, 6 },
		{ 17, 6, 5, 11 }, { 3, 1, 29, 23 }, { 101, 63, 7, 5 },
		{ 1, 1, 9, 4 },
	};
	static const char *const formats[] = { "xrgb8888", "rgb565" };
	const canvas_rgb c = 0xc08040;

	for (size_t i = 0; i < ARRAY_LEN(sizes); i++)
		for (int mode = 0; mode <= IMAGE_FIT_NONE; mode++)
			for (size_t k = 0; k < ARRAY_LEN(formats); k++) {
				canvas_format f;
				int pw = sizes[i][0], ph = sizes[i][1];
				int sw = sizes[i][2], sh = sizes[i][3], bad = 0;

				REQUIRE(canvas_format_by_name(formats[k], &f) == 0);
				memfb *src = flat(pw, ph, c, "xrgb8888");
				memfb *dst = memfb_new(sw, sh, &f, 0);
				REQUIRE(src && dst);
				CHECK(image_fit_draw(&src->cv, &dst->cv, mode) == 0);
				fit_rect r = image_fit_rect(pw, ph, sw, sh, mode);
				canvas_rgb in = canvas_unpack(&f, canvas_pack(&f, c));
				for (int y = 0; y < sh; y++)
					for (int x = 0; x < sw; x++) {
						int inside = x >= r.x && x < r.x + r.w &&
							     y >= r.y && y < r.y + r.h;

						bad += canvas_get(&dst->cv, x, y) !=
						       (inside ? in : 0);
					}
				CHECKF(!bad, "%dx%d on %dx%d, %s, %s: %d pixels wrong",
				       pw, ph, sw, sh, image_fit_names[mode],
				       formats[k], bad);
				memfb_free(src);
				memfb_free(dst);
			}
}

/* Halving each side: each output pixel is its 2x2 block's mean, rounded
 * half up; a third of a 9-pixel row: each triple's mean. */
TEST(fit_whole_factor_shrink_is_block_mean)
{
	canvas_format f;

	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	memfb *src = noise(14, 6, 7);
	memfb *dst = memfb_new(7, 3, &f, 0);
	REQUIRE(src && dst);
	CHECK(image_fit_draw(&src->cv, &dst->cv, IMAGE_FIT_STRETCH) == 0);
	for (int y = 0; y < 3; y++)
		for (int x = 0; x < 7; x++)
			for (int sh = 0; sh < 24; sh += 8) {
				unsigned sum = 0;

				for (int k = 0; k < 4; k++)
					sum += canvas_get(&src->cv, 2 * x + (k & 1),
							  2 * y + k / 2) >> sh & 0xff;
				CHECKF((canvas_get(&dst->cv, x, y) >> sh & 0xff) ==
					       (sum + 2) / 4,
				       "(%d, %d) bits %d: %u, want %u", x, y, sh,
				       canvas_get(&dst->cv, x, y) >> sh & 0xff,
				       (sum + 2) / 4);
			}
	memfb_free(src);
	memfb_free(dst);

	memfb *row = flat(9, 1, 0, "xrgb8888");
	memfb *third = memfb_new(3, 1, &f, 0);
	REQUIRE(row && third);
	for (int x = 0; x < 9; x++)
		canvas_put(&row->cv, x, 0, (canvas_rgb)(x * 30));
	CHECK(image_fit_draw(&row->cv, &third->cv, IMAGE_FIT_STRETCH) == 0);
	for (int x = 0; x < 3; x++)
		CHECKF(canvas_get(&third->cv, x, 0) == (canvas_rgb)(90 * x + 30),
		       "third %d: %u", x, canvas_get(&third->cv, x, 0));
	memfb_free(row);
	memfb_free(third);
}

/* Doubling [0, 100]: centres at -1/4, 1/4, 3/4, 5/4 source pixels, the
 * ends held: 0, 25, 75, 100; each row alike. */
TEST(fit_enlarge_interpolates_between_centres)
{
	static const canvas_rgb want[] = { 0, 25, 75, 100 };
	canvas_format f;

	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	memfb *src = flat(2, 3, 0, "xrgb8888");
	memfb *dst = memfb_new(4, 5, &f, 0);
	REQUIRE(src && dst);
	for (int y = 0; y < 3; y++)
		canvas_put(&src->cv, 1, y, 100u << 16 | 100u << 8 | 100u);
	CHECK(image_fit_draw(&src->cv, &dst->cv, IMAGE_FIT_STRETCH) == 0);
	for (int y = 0; y < 5; y++)
		for (int x = 0; x < 4; x++) {
			canvas_rgb w = want[x] << 16 | want[x] << 8 | want[x];

			CHECKF(canvas_get(&dst->cv, x, y) == w,
			       "(%d, %d): %06x, want %06x", x, y,
			       canvas_get(&dst->cv, x, y), w);
		}
	memfb_free(src);
	memfb_free(dst);
}

TEST(fit_names_match_modes)
{
	CHECK(!strcmp(image_fit_names[IMAGE_FIT_COVER], "cover"));
	CHECK(!strcmp(image_fit_names[IMAGE_FIT_CONTAIN], "contain"));
	CHECK(!strcmp(image_fit_names[IMAGE_FIT_STRETCH], "stretch"));
	CHECK(!strcmp(image_fit_names[IMAGE_FIT_NONE], "none"));
	CHECK(image_fit_names[IMAGE_FIT_NONE + 1] == NULL);
}

/* A tall picture shrunk to one pixel of a wide screen keeps weights only
 * where the picture lands (not the screen's width times the taps: 130 MB
 * here), and its pixel, left of the centre (the odd pixel to the right),
 * is the whole picture's mean. */
TEST(fit_weights_only_where_the_picture_lands)
{
	struct rusage before, after;
	canvas_format f;

	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	memfb *src = flat(2000, 2000, 0x204060, "xrgb8888");
	memfb *dst = memfb_new(16384, 1, &f, 0);
	REQUIRE(src && dst);
	REQUIRE(getrusage(RUSAGE_SELF, &before) == 0);
	CHECK(image_fit_draw(&src->cv, &dst->cv, IMAGE_FIT_CONTAIN) == 0);
	REQUIRE(getrusage(RUSAGE_SELF, &after) == 0);
	CHECKF(after.ru_maxrss - before.ru_maxrss < 32 * 1024,
	       "peak resident size grew by %ld KB",
	       after.ru_maxrss - before.ru_maxrss);
	CHECK(canvas_get(&dst->cv, 8190, 0) == 0 &&
	      canvas_get(&dst->cv, 8191, 0) == 0x204060 &&
	      canvas_get(&dst->cv, 8192, 0) == 0);
	memfb_free(src);
	memfb_free(dst);
}
