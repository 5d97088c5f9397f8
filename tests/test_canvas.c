/* test_canvas.c - pixel layouts: names, refusals, byte layouts, packing. */
#include "pixels/canvas.h"
#include "pixels/memfb.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

static const char *const names[] = {"xrgb8888", "xbgr8888", "rgbx8888",
				    "bgrx8888", "rgb888",   "bgr888",
				    "rgb565",   "bgr565"};

TEST(canvas_names_resolve_and_check)
{
	for (size_t i = 0; i < ARRAY_LEN(names); i++) {
		canvas_format f;
		char why[256] = "";

		REQUIRE(canvas_format_by_name(names[i], &f) == 0);
		CHECKF(strcmp(canvas_format_name(&f), names[i]) == 0,
		       "%s came back as %s", names[i], canvas_format_name(&f));
		CHECKF(canvas_format_check(&f, why, sizeof why) == 0,
		       "%s refused: %s", names[i], why);
		CHECK(strstr(canvas_format_names(), names[i]) != NULL);
	}
	canvas_format f = {0};
	CHECK(canvas_format_by_name("rgb444", &f) == -1);
	CHECK(canvas_format_by_name("", &f) == -1);
	CHECK(canvas_format_by_name("XRGB8888", &f) == -1);
	CHECK(canvas_format_by_name(NULL, &f) == -1);
}

TEST(canvas_custom_layout_is_named_custom)
{
	/* Legal (8-8-8, byte aligned, disjoint) but in no table. */
	canvas_format f = {32, {8, 8}, {0, 8}, {24, 8}};

	CHECK(canvas_format_check(&f, NULL, 0) == 0);
	CHECK(strcmp(canvas_format_name(&f), "custom") == 0);
	/* 5-6-5 with green at the bottom is still 5-6-5. */
	canvas_format g = {16, {6, 5}, {0, 6}, {11, 5}};
	CHECK(canvas_format_check(&g, NULL, 0) == 0);
	CHECK(strcmp(canvas_format_name(&g), "custom") == 0);
}

TEST(canvas_refusals_name_what_was_found)
{
	static const struct {
		canvas_format f;
		const char *says;
	} cases[] = {
		{{1, {0, 1}, {0, 1}, {0, 1}}, "1 bpp (palette) is not supported"},
		{{8, {0, 8}, {0, 8}, {0, 8}}, "8 bpp (palette) is not supported"},
		{{12, {8, 4}, {4, 4}, {0, 4}}, "12 bpp is not supported"},
		{{0, {0, 0}, {0, 0}, {0, 0}}, "0 bpp is not supported"},
		{{64, {0, 8}, {8, 8}, {16, 8}}, "64 bpp is not supported"},
		{{16, {8, 4}, {4, 4}, {0, 4}},
		 "16 bpp with channels 4-4-4 is not supported"},
		{{16, {10, 5}, {5, 5}, {0, 5}},
		 "16 bpp with channels 5-5-5 is not supported"},
		{{32, {20, 10}, {10, 10}, {0, 10}},
		 "32 bpp with channels 10-10-10 is not supported"},
		{{24, {16, 8}, {8, 8}, {0, 7}},
		 "24 bpp with channels 8-8-7 is not supported"},
		{{32, {20, 8}, {8, 8}, {0, 8}}, "red field at bit 20 is not byte"},
		{{24, {16, 8}, {4, 8}, {0, 8}}, "green field at bit 4 is not byte"},
		{{32, {28, 8}, {8, 8}, {0, 8}},
		 "red field (offset 28, length 8) lies outside a 32 bpp"},
		{{24, {16, 8}, {8, 8}, {24, 8}},
		 "blue field (offset 24, length 8) lies outside a 24 bpp"},
		{{16, {11, 5}, {5, 6}, {12, 5}},
		 "blue field (offset 12, length 5) lies outside a 16 bpp"},
		{{32, {0xfffffff8u, 8}, {8, 8}, {0, 8}}, "lies outside"},
		{{32, {16, 8}, {16, 8}, {0, 8}},
		 "red field (bits 16..23) overlaps green field (bits 16..23)"},
		{{16, {11, 5}, {5, 6}, {6, 5}},
		 "green field (bits 5..10) overlaps blue field (bits 6..10)"},
		{{16, {11, 5}, {5, 6}, {7, 5}},
		 "red field (bits 11..15) overlaps blue field (bits 7..11)"},
		{{16, {0, 5}, {5, 6}, {0, 5}}, "red field (bits 0..4) overlaps blue"},
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		char why[300];

		memset(why, 'x', sizeof why);
		CHECKF(canvas_format_check(&cases[i].f, why, sizeof why) == -1,
		       "case %zu accepted", i);
		CHECKF(strstr(why, cases[i].says) != NULL,
		       "case %zu: \"%s\" does not say \"%s\"", i, why,
		       cases[i].says);
		CHECKF(strstr(why, "supported: xrgb8888") != NULL,
		       "case %zu: \"%s\" lists no alternatives", i, why);
		CHECKF(strchr(why, '\n') == NULL, "case %zu: not one line", i);
		/* No buffer, or a tiny one, is fine and still terminated. */
		CHECK(canvas_format_check(&cases[i].f, NULL, 0) == -1);
		char tiny[6];
		CHECK(canvas_format_check(&cases[i].f, tiny, sizeof tiny) == -1);
		CHECK(strlen(tiny) == sizeof tiny - 1);
	}
}

/* Hand-written bytes, in memory order, for one pixel. */
TEST(canvas_known_byte_layouts)
{
	static const struct {
		const char *fmt;
		canvas_rgb rgb;
		uint8_t bytes[4];
	} cases[] = {
		{"rgb565", 0xff0000, {0x00, 0xf8}},
		{"rgb565", 0x00ff00, {0xe0, 0x07}},
		{"rgb565", 0x0000ff, {0x1f, 0x00}},
		{"rgb565", 0xffffff, {0xff, 0xff}},
		{"rgb565", 0x808080, {0x10, 0x84}},
		{"bgr565", 0xff0000, {0x1f, 0x00}},
		{"bgr565", 0x0000ff, {0x00, 0xf8}},
		{"bgr565", 0x00ff00, {0xe0, 0x07}},
		{"xrgb8888", 0xff0000, {0x00, 0x00, 0xff, 0x00}},
		{"xrgb8888", 0x123456, {0x56, 0x34, 0x12, 0x00}},
		{"xbgr8888", 0xff0000, {0xff, 0x00, 0x00, 0x00}},
		{"xbgr8888", 0x123456, {0x12, 0x34, 0x56, 0x00}},
		{"rgbx8888", 0x123456, {0x00, 0x56, 0x34, 0x12}},
		{"bgrx8888", 0x123456, {0x00, 0x12, 0x34, 0x56}},
		{"rgb888", 0x123456, {0x56, 0x34, 0x12}},
		{"rgb888", 0x0000ff, {0xff, 0x00, 0x00}},
		{"bgr888", 0x123456, {0x12, 0x34, 0x56}},
		{"bgr888", 0x0000ff, {0x00, 0x00, 0xff}},
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		canvas_format f;
		uint8_t mem[16];
		canvas c;

		REQUIRE(canvas_format_by_name(cases[i].fmt, &f) == 0);
		unsigned n = canvas_bytes_pp(&f);
		/* Pixel (1, 0) of a 3-pixel row: its neighbours must not move. */
		memset(mem, 0xa5, sizeof mem);
		c = (canvas){3, 1, 3 * n + 1, f, mem};
		canvas_put(&c, 1, 0, cases[i].rgb);
		for (unsigned b = 0; b < sizeof mem; b++) {
			uint8_t want = (b >= n && b < 2 * n) ? cases[i].bytes[b - n]
							     : 0xa5;
			CHECKF(mem[b] == want,
			       "%s %06x: byte %u is %02x, want %02x",
			       cases[i].fmt, (unsigned)cases[i].rgb, b, mem[b],
			       want);
		}
		CHECKF(canvas_get(&c, 1, 0) == canvas_unpack(&f, canvas_pack(
						       &f, cases[i].rgb)),
		       "%s: get disagrees with unpack", cases[i].fmt);
	}
}

TEST(canvas_unpack_widens_by_replication)
{
	static const struct {
		const char *fmt;
		uint32_t native;
		canvas_rgb rgb;
	} cases[] = {
		{"rgb565", 0xffff, 0xffffff}, {"rgb565", 0x0000, 0x000000},
		{"rgb565", 0xf800, 0xff0000}, {"rgb565", 0x07e0, 0x00ff00},
		{"rgb565", 0x001f, 0x0000ff}, {"rgb565", 0x8410, 0x848284},
		/* r=1 g=1 b=1: 00001 -> 00001000|00 = 0x08, 000001 -> 0x04 */
		{"rgb565", 0x0821, 0x080408}, {"bgr565", 0x001f, 0xff0000},
		{"xrgb8888", 0xff123456, 0x123456}, /* X bits ignored */
		{"rgbx8888", 0x123456ff, 0x123456},
		{"bgrx8888", 0x563412ff, 0x123456},
		{"bgr888", 0x563412, 0x123456},
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		canvas_format f;

		REQUIRE(canvas_format_by_name(cases[i].fmt, &f) == 0);
		canvas_rgb got = canvas_unpack(&f, cases[i].native);
		CHECKF(got == cases[i].rgb, "%s %#x -> %06x, want %06x",
		       cases[i].fmt, (unsigned)cases[i].native, (unsigned)got,
		       (unsigned)cases[i].rgb);
	}
}

/* Every 16-bit value survives unpack then pack, and pack picks the level
 * nearest to v * (2^L - 1) / 255 for every 8-bit v. */
TEST(canvas_565_exhaustive)
{
	static const char *const f16[] = {"rgb565", "bgr565"};

	for (size_t k = 0; k < ARRAY_LEN(f16); k++) {
		canvas_format f;

		REQUIRE(canvas_format_by_name(f16[k], &f) == 0);
		for (uint32_t n = 0; n < 0x10000; n++) {
			uint32_t back = canvas_pack(&f, canvas_unpack(&f, n));
			CHECKF(back == n, "%s: %#x -> %#x", f16[k], (unsigned)n,
			       (unsigned)back);
		}
	}
	canvas_format f;
	REQUIRE(canvas_format_by_name("rgb565", &f) == 0);
	for (unsigned v = 0; v < 256; v++) {
		uint32_t p = canvas_pack(&f, (canvas_rgb)(v << 16 | v << 8 | v));
		unsigned got[3] = {p >> 11, (p >> 5) & 63, p & 31};
		unsigned max[3] = {31, 63, 31};
		for (int c = 0; c < 3; c++) {
			/* |q*255 - v*max| is 255 times the distance in levels. */
			long best = labs((long)got[c] * 255 - (long)(v * max[c]));
			for (unsigned q = 0; q <= max[c]; q++)
				CHECKF(labs((long)q * 255 - (long)(v * max[c])) >=
					       best,
				       "v=%u channel %d: chose %u, %u is nearer",
				       v, c, got[c], q);
		}
	}
}

/* 8-8-8 layouts are lossless: a sweep over each channel comes back. */
TEST(canvas_888_lossless)
{
	for (size_t k = 0; k < 6; k++) {
		canvas_format f;

		REQUIRE(canvas_format_by_name(names[k], &f) == 0);
		for (unsigned v = 0; v < 256; v++) {
			canvas_rgb c = (canvas_rgb)(v << 16 | (255 - v) << 8 |
						    (v ^ 0x5a));
			uint32_t p = canvas_pack(&f, c);
			CHECKF(canvas_unpack(&f, p) == c, "%s %06x", names[k],
			       (unsigned)c);
			CHECKF((p & ~(0xffu << f.red.offset |
					      0xffu << f.green.offset |
					      0xffu << f.blue.offset)) == 0,
			       "%s: pad bits set in %#x", names[k], (unsigned)p);
		}
	}
}

/* Rows of every format, at odd widths and padded strides: put then get
 * gives back the native value, and nothing outside the row changes. */
TEST(canvas_rows_round_trip)
{
	static const int widths[] = {1, 7, 23};
	static const size_t pads[] = {0, 1, 3, 64};

	for (size_t k = 0; k < ARRAY_LEN(names); k++) {
		canvas_format f;
		REQUIRE(canvas_format_by_name(names[k], &f) == 0);
		for (size_t wi = 0; wi < ARRAY_LEN(widths); wi++) {
			for (size_t pi = 0; pi < ARRAY_LEN(pads); pi++) {
				memfb *fb = memfb_new(widths[wi], 5, &f, pads[pi]);
				REQUIRE(fb);
				memfb_poison(fb, 0xc3);
				uint32_t seed = 12345u + (uint32_t)(k * 97 + wi * 7 + pi);
				for (int y = 0; y < 5; y++)
					for (int x = 0; x < widths[wi]; x++) {
						seed = seed * 1103515245u + 12345u;
						canvas_put(&fb->cv, x, y, seed >> 8);
					}
				seed = 12345u + (uint32_t)(k * 97 + wi * 7 + pi);
				for (int y = 0; y < 5; y++)
					for (int x = 0; x < widths[wi]; x++) {
						seed = seed * 1103515245u + 12345u;
						canvas_rgb c = seed >> 8 & 0xffffff;
						uint32_t n = canvas_pack(&f, c);
						CHECKF(canvas_get_native(&fb->cv, x, y) == n,
						       "%s w=%d pad=%zu (%d,%d)",
						       names[k], widths[wi], pads[pi], x, y);
						CHECK(canvas_get(&fb->cv, x, y) ==
						      canvas_unpack(&f, n));
						canvas_put_native(&fb->cv, x, y, n);
						CHECK(canvas_get_native(&fb->cv, x, y) == n);
					}
				CHECKF(memfb_padding_ok(fb, 0xc3),
				       "%s w=%d pad=%zu: padding written",
				       names[k], widths[wi], pads[pi]);
				CHECKF(memfb_guard_ok(fb), "%s w=%d pad=%zu: guard",
				       names[k], widths[wi], pads[pi]);
				memfb_free(fb);
			}
		}
	}
}

/* Layouts nobody checked still pack and unpack without undefined shifts
 * (the sanitized build would stop here). */
TEST(canvas_unchecked_layouts_are_defined)
{
	static const canvas_format odd[] = {
		{32, {0, 32}, {0, 0}, {31, 1}},
		{32, {40, 8}, {30, 8}, {0xffffffffu, 8}},
		{32, {20, 10}, {10, 10}, {0, 10}},
		{16, {8, 4}, {4, 4}, {0, 4}},
	};
	for (size_t i = 0; i < ARRAY_LEN(odd); i++) {
		uint32_t p = canvas_pack(&odd[i], 0xffffff);
		(void)canvas_unpack(&odd[i], p);
		(void)canvas_unpack(&odd[i], 0xffffffffu);
	}
	/* 10-bit fields widen from the top bits and pack by replication. */
	CHECK(canvas_pack(&odd[2], 0xffffff) == 0x3fffffffu);
	CHECK(canvas_unpack(&odd[2], 0x3fffffffu) == 0xffffff);
	CHECK(canvas_unpack(&odd[3], 0x0f00) == 0xff0000);
	CHECK(canvas_unpack(&odd[3], 0x0800) == 0x880000);
}

/* A row copy between strides writes the rows' bytes and nothing else:
 * neither the destination's padding nor its guard zones. */
TEST(canvas_copy_rows_between_strides)
{
	canvas_format f;

	REQUIRE(canvas_format_by_name("rgb888", &f) == 0);
	memfb *src = memfb_new(9, 4, &f, 5);
	memfb *dst = memfb_new(9, 4, &f, 17);
	REQUIRE(src && dst);
	for (size_t i = 0; i < src->body; i++)
		src->cv.pixels[i] = (uint8_t)(i * 31u + 7u);
	memfb_poison(dst, 0x5a);
	canvas_copy_rows(dst->cv.pixels, dst->cv.stride, src->cv.pixels,
			 src->cv.stride, 9 * 3, 3);
	for (int y = 0; y < 4; y++)
		for (int x = 0; x < 9; x++)
			CHECKF(canvas_get_native(&dst->cv, x, y) ==
				       (y < 3 ? canvas_get_native(&src->cv, x, y)
					      : 0x5a5a5au),
			       "(%d,%d)", x, y);
	CHECK(memfb_padding_ok(dst, 0x5a));
	CHECK(memfb_guard_ok(dst));
	canvas_copy_rows(dst->cv.pixels, dst->cv.stride, src->cv.pixels,
			 src->cv.stride, 9 * 3, 0);
	CHECK(memfb_guard_ok(dst));
	memfb_free(src);
	memfb_free(dst);
}
