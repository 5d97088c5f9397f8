/* test_memfb.c - memfb geometry, refusals, guard and padding detection. */
#include "pixels/memfb.h"
#include "test.h"

#include <errno.h>
#include <stdint.h>
#include <string.h>

static const char *const names[] = {"xrgb8888", "xbgr8888", "rgbx8888",
				    "bgrx8888", "rgb888",   "bgr888",
				    "rgb565",   "bgr565"};

TEST(memfb_geometry)
{
	static const int widths[] = {1, 7, 23};
	static const size_t pads[] = {0, 1, 5, 64};

	for (size_t k = 0; k < ARRAY_LEN(names); k++) {
		canvas_format f;
		REQUIRE(canvas_format_by_name(names[k], &f) == 0);
		for (size_t wi = 0; wi < ARRAY_LEN(widths); wi++) {
			for (size_t pi = 0; pi < ARRAY_LEN(pads); pi++) {
				int w = widths[wi], h = 3;
				memfb *fb = memfb_new(w, h, &f, pads[pi]);
				REQUIRE(fb);
				CHECK(fb->cv.width == w && fb->cv.height == h);
				CHECK(fb->cv.stride ==
				      (size_t)w * canvas_bytes_pp(&f) + pads[pi]);
				CHECK(strcmp(canvas_format_name(&fb->cv.fmt),
					     names[k]) == 0);
				for (size_t i = 0; i < fb->cv.stride * (size_t)h; i++)
					CHECK(fb->cv.pixels[i] == 0);
				CHECK(memfb_guard_ok(fb));
				CHECK(memfb_padding_ok(fb, 0));
				memfb_free(fb);
			}
		}
	}
}

TEST(memfb_refusals)
{
	canvas_format ok, pal = {8, {0, 8}, {0, 8}, {0, 8}};
	REQUIRE(canvas_format_by_name("xrgb8888", &ok) == 0);
	static const struct {
		int w, h;
		int bad_format;
		size_t pad;
		int err;
	} cases[] = {
		{0, 1, 0, 0, EINVAL},
		{1, 0, 0, 0, EINVAL},
		{-1, 5, 0, 0, EINVAL},
		{5, -1, 0, 0, EINVAL},
		{MEMFB_MAX_SIDE + 1, 1, 0, 0, EINVAL},
		{1, MEMFB_MAX_SIDE + 1, 0, 0, EINVAL},
		{4, 4, 1, 0, EINVAL},
		{4, 4, 2, 0, EINVAL},
		/* width * 4 + pad wraps */
		{1, 1, 0, SIZE_MAX, EOVERFLOW},
		{1, 1, 0, SIZE_MAX - 3, EOVERFLOW},
		/* stride * height wraps */
		{MEMFB_MAX_SIDE, MEMFB_MAX_SIDE, 0, SIZE_MAX / 16384, EOVERFLOW},
		{1, 2, 0, SIZE_MAX / 2, EOVERFLOW},
		/* the pixels fit, the guard zones do not */
		{1, 1, 0, SIZE_MAX - 4 - 10, EOVERFLOW},
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		const canvas_format *f = cases[i].bad_format == 1   ? &pal
					 : cases[i].bad_format == 2 ? NULL
								    : &ok;
		errno = 0;
		memfb *fb = memfb_new(cases[i].w, cases[i].h, f, cases[i].pad);
		CHECKF(fb == NULL, "case %zu accepted", i);
		CHECKF(errno == cases[i].err, "case %zu: errno %d, want %d", i,
		       errno, cases[i].err);
		memfb_free(fb);
	}
	memfb_free(NULL);
}

/* Every guard byte, before row 0 and after the last row, is watched. */
TEST(memfb_guard_detects_each_byte)
{
	static const struct {
		const char *fmt;
		int w, h;
		size_t pad;
	} cases[] = {{"rgb565", 7, 3, 0}, {"rgb888", 23, 2, 3}, {"xrgb8888", 1, 1, 0}};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		canvas_format f;
		REQUIRE(canvas_format_by_name(cases[k].fmt, &f) == 0);
		memfb *fb = memfb_new(cases[k].w, cases[k].h, &f, cases[k].pad);
		REQUIRE(fb);
		uint8_t *first = fb->cv.pixels;
		uint8_t *end = fb->cv.pixels + fb->cv.stride * (size_t)fb->cv.height;

		/* Writing every pixel and padding byte is not a guard hit. */
		memfb_poison(fb, 0xff);
		CHECK(memfb_guard_ok(fb));
		memfb_poison(fb, 0x00);
		for (int i = 1; i <= MEMFB_GUARD; i++) {
			uint8_t *p[2] = {first - i, end + i - 1};
			for (int s = 0; s < 2; s++) {
				uint8_t keep = *p[s];
				*p[s] ^= 0x01;
				CHECKF(!memfb_guard_ok(fb), "%s: byte %s%d missed",
				       cases[k].fmt, s ? "end+" : "first-",
				       s ? i - 1 : i);
				*p[s] = keep;
				CHECK(memfb_guard_ok(fb));
			}
		}
		memfb_free(fb);
	}
}

TEST(memfb_padding_and_poison)
{
	static const size_t pads[] = {0, 1, 6};

	for (size_t pi = 0; pi < ARRAY_LEN(pads); pi++) {
		canvas_format f;
		REQUIRE(canvas_format_by_name("bgr888", &f) == 0);
		memfb *fb = memfb_new(7, 4, &f, pads[pi]);
		REQUIRE(fb);
		memfb_poison(fb, 0x5a);
		for (size_t i = 0; i < fb->cv.stride * 4; i++)
			CHECK(fb->cv.pixels[i] == 0x5a);
		CHECK(memfb_guard_ok(fb));
		CHECK(memfb_padding_ok(fb, 0x5a));
		/* Writing pixels, even the last byte of a row, is allowed. */
		for (int y = 0; y < 4; y++)
			for (int x = 0; x < 7; x++)
				canvas_put(&fb->cv, x, y, 0xffffff);
		CHECK(memfb_padding_ok(fb, 0x5a));
		if (pads[pi] == 0) {
			CHECK(memfb_padding_ok(fb, 0x11)); /* nothing to check */
		} else {
			CHECK(!memfb_padding_ok(fb, 0x11));
			for (int y = 0; y < 4; y++) {
				for (size_t b = 0; b < pads[pi]; b++) {
					uint8_t *p = canvas_row(&fb->cv, y) + 21 + b;
					*p = 0;
					CHECKF(!memfb_padding_ok(fb, 0x5a),
					       "row %d pad byte %zu missed", y, b);
					*p = 0x5a;
				}
			}
			CHECK(memfb_padding_ok(fb, 0x5a));
		}
		memfb_free(fb);
	}
}
