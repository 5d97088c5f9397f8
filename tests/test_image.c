/*
 * test_image.c - PNG load (every colour type, depth and interlacing), save
 * round trips in every layout, bad files, and saves that fail cleanly.
 *
 * The bad PNGs are made here at run time, chunk by chunk with real CRCs, so
 * each one is wrong in exactly the way its name says.
 */
#include "pixels/image.h"
#include "test.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <png.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

static const char *const names[] = {"xrgb8888", "xbgr8888", "rgbx8888",
				    "bgrx8888", "rgb888",   "bgr888",
				    "rgb565",   "bgr565"};

/* ---------------------------------------------------------- file helpers */

static char *tdir_new(void)
{
	char tmpl[] = "/tmp/reflect-test-image-XXXXXX";
	char *d = mkdtemp(tmpl);
	return d ? strdup(d) : NULL;
}

/* Entries in dir other than . and .., or -1. */
static int tdir_count(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int n = 0;

	if (!d)
		return -1;
	while ((e = readdir(d)))
		if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
			n++;
	closedir(d);
	return n;
}

static void tdir_rm(char *dir)
{
	DIR *d;
	struct dirent *e;
	char p[512];

	if (!dir)
		return;
	d = opendir(dir);
	if (d) {
		while ((e = readdir(d))) {
			if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
				continue;
			snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
			if (unlink(p) != 0)
				rmdir(p);
		}
		closedir(d);
	}
	rmdir(dir);
	free(dir);
}

static int write_bytes(const char *path, const void *data, size_t n)
{
	FILE *fp = fopen(path, "wb");
	if (!fp)
		return -1;
	size_t put = fwrite(data, 1, n, fp);
	return (fclose(fp) == 0 && put == n) ? 0 : -1;
}

static uint8_t *read_bytes(const char *path, size_t *n)
{
	FILE *fp = fopen(path, "rb");
	uint8_t *buf = NULL;
	long len;

	if (!fp)
		return NULL;
	if (fseek(fp, 0, SEEK_END) == 0 && (len = ftell(fp)) >= 0 &&
	    fseek(fp, 0, SEEK_SET) == 0) {
		buf = malloc((size_t)len + 1);
		if (buf && fread(buf, 1, (size_t)len, fp) != (size_t)len) {
			free(buf);
			buf = NULL;
		}
		*n = (size_t)len;
	}
	fclose(fp);
	return buf;
}

/* ---------------------------------------------- PNGs written by libpng */

struct rawpng {
	int w, h, depth, ctype, interlace;
	const uint8_t *data; /* rows as PNG stores them, packed, big-endian */
	const png_color *pal;
	int npal;
	const uint8_t *trns; /* palette alphas */
	int ntrns;
	const png_color_16 *trns_colour; /* grey or RGB transparent colour */
};

/* png, info and fp are not changed after setjmp, so they are still valid
 * after a longjmp back to it. */
static int write_raw(const char *path, const struct rawpng *r)
{
	size_t rowbytes = ((size_t)r->w * (size_t)r->depth *
				   (size_t)(r->ctype == PNG_COLOR_TYPE_RGB	 ? 3
					    : r->ctype == PNG_COLOR_TYPE_RGBA    ? 4
					    : r->ctype == PNG_COLOR_TYPE_GA ? 2
										 : 1) +
			   7) /
			  8;
	png_bytep *rows = malloc(sizeof(*rows) * (size_t)r->h);
	FILE *fp = fopen(path, "wb");
	png_structp png = NULL;
	png_infop info = NULL;

	if (!rows || !fp)
		goto fail;
	png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
	if (!png)
		goto fail;
	info = png_create_info_struct(png);
	if (!info)
		goto fail;
	for (int y = 0; y < r->h; y++)
		rows[y] = (png_bytep)(uintptr_t)(r->data + rowbytes * (size_t)y);
	if (setjmp(png_jmpbuf(png)))
		goto fail;
	png_init_io(png, fp);
	png_set_IHDR(png, info, (png_uint_32)r->w, (png_uint_32)r->h, r->depth,
		     r->ctype, r->interlace, PNG_COMPRESSION_TYPE_DEFAULT,
		     PNG_FILTER_TYPE_DEFAULT);
	if (r->pal)
		png_set_PLTE(png, info, r->pal, r->npal);
	if (r->trns || r->trns_colour)
		png_set_tRNS(png, info, r->trns, r->ntrns, r->trns_colour);
	png_write_info(png, info);
	png_write_image(png, rows);
	png_write_end(png, info);
	png_destroy_write_struct(&png, &info);
	free(rows);
	return fclose(fp) == 0 ? 0 : -1;
fail:
	png_destroy_write_struct(png ? &png : NULL, info ? &info : NULL);
	if (fp)
		fclose(fp);
	free(rows);
	return -1;
}

/* One image of every colour type and depth libpng writes, and the colours
 * it must load as. */
static const uint8_t g1[] = {0xa0, 0x60};
static const uint8_t g2[] = {0x18, 0xf0};
static const uint8_t g4[] = {0x17, 0xf0, 0x08, 0x30};
static const uint8_t g8[] = {0x00, 0x80, 0xff, 0x12, 0x34, 0x56};
static const uint8_t g16[] = {0x00, 0x00, 0x80, 0x80, 0xff, 0xff,
			      0x12, 0x52, 0x34, 0x34, 0x56, 0x56};
static const uint8_t ga8[] = {0xff, 0x80, 0x80, 0xff, 0xff, 0x00,
			      0x40, 0x40, 0xc8, 0xff, 0x10, 0x00};
static const uint8_t rgb8[] = {1, 2,   3,   250, 251, 252, 0x80, 0, 0x7f,
			       9, 8,   7,   0,   0,   0,   255,  255, 255};
static const uint8_t rgb16[] = {
	0x12, 0x34, 0xab, 0x00, 0xff, 0xff, 0x00, 0x00, 0x7f, 0x7f,
	0x01, 0x01, 0x56, 0x78, 0x00, 0x10, 0xfe, 0xf0, 0xff, 0xff,
	0x00, 0x00, 0x80, 0x80, 0x20, 0x20, 0x30, 0x30, 0x40, 0x40,
	0x50, 0x50, 0x60, 0x60, 0x70, 0x70};
static const uint8_t rgba8[] = {
	0xff, 0x80, 0x40, 0x80, 0x12, 0x34, 0x56, 0xff, 0xff, 0xff,
	0xff, 0x00, 0x00, 0x00, 0x00, 0x00, 0x10, 0x20, 0x30, 0xff,
	0xff, 0xff, 0xff, 0x01};
static const uint8_t rgba16[] = {0xff, 0xff, 0x00, 0x00, 0x80, 0x80,
				 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
				 0xff, 0xff, 0x00, 0x00};
static const png_color pal4[] = {
	{0x10, 0x20, 0x30}, {0xff, 0xff, 0xff}, {0xff, 0, 0}, {0, 0xff, 0}};
static const uint8_t p8[] = {0, 1, 2, 3, 2, 1};
static const uint8_t p2[] = {0x18, 0xd0}; /* 0 1 2 / 3 1 0 */
static const uint8_t alphas[] = {0x00, 0x80};
static const png_color_16 grey_key = {0, 0, 0, 0, 0x80};
static const png_color_16 rgb_key = {0, 250, 251, 252, 0};
static const struct colour_case {
	const char *what;
	struct rawpng r;
	canvas_rgb want[6];
} colour_cases[] = {
	{"grey 1-bit",
	 {3, 2, 1, PNG_COLOR_TYPE_GRAY, 0, g1, NULL, 0, NULL, 0, NULL},
	 {0xffffff, 0, 0xffffff, 0, 0xffffff, 0xffffff}},
	{"grey 2-bit",
	 {3, 2, 2, PNG_COLOR_TYPE_GRAY, 0, g2, NULL, 0, NULL, 0, NULL},
	 {0, 0x555555, 0xaaaaaa, 0xffffff, 0xffffff, 0}},
	{"grey 4-bit",
	 {3, 2, 4, PNG_COLOR_TYPE_GRAY, 0, g4, NULL, 0, NULL, 0, NULL},
	 {0x111111, 0x777777, 0xffffff, 0, 0x888888, 0x333333}},
	{"grey 8-bit",
	 {3, 2, 8, PNG_COLOR_TYPE_GRAY, 0, g8, NULL, 0, NULL, 0, NULL},
	 {0, 0x808080, 0xffffff, 0x121212, 0x343434, 0x565656}},
	{"grey 8-bit, tRNS key",
	 {3, 2, 8, PNG_COLOR_TYPE_GRAY, 0, g8, NULL, 0, NULL, 0,
	  &grey_key},
	 {0, 0, 0xffffff, 0x121212, 0x343434, 0x565656}},
	/* 16 -> 8 bits rounds: 0x1252 = 18.25 * 257 -> 0x12 */
	{"grey 16-bit",
	 {3, 2, 16, PNG_COLOR_TYPE_GRAY, 0, g16, NULL, 0, NULL, 0, NULL},
	 {0, 0x808080, 0xffffff, 0x121212, 0x343434, 0x565656}},
	/* composited on black: 0xff * 0x80 / 255 = 0x80,
	 * 0x40 * 0x40 / 255 = 16.06 -> 0x10 */
	{"grey+alpha 8-bit",
	 {3, 2, 8, PNG_COLOR_TYPE_GA, 0, ga8, NULL, 0, NULL, 0, NULL},
	 {0x808080, 0x808080, 0, 0x101010, 0xc8c8c8, 0}},
	{"rgb 8-bit",
	 {3, 2, 8, PNG_COLOR_TYPE_RGB, 0, rgb8, NULL, 0, NULL, 0, NULL},
	 {0x010203, 0xfafbfc, 0x80007f, 0x090807, 0, 0xffffff}},
	{"rgb 8-bit, tRNS key",
	 {3, 2, 8, PNG_COLOR_TYPE_RGB, 0, rgb8, NULL, 0, NULL, 0,
	  &rgb_key},
	 {0x010203, 0, 0x80007f, 0x090807, 0, 0xffffff}},
	/* 0x1234 = 18*257+34 -> 0x12, 0xab00 = 170*257+86 -> 0xaa,
	 * 0x5678 = 86*257+26 -> 0x56, 0xfef0 = 254*257-30 -> 0xfe */
	{"rgb 16-bit",
	 {3, 2, 16, PNG_COLOR_TYPE_RGB, 0, rgb16, NULL, 0, NULL, 0, NULL},
	 {0x12aaff, 0x007f01, 0x5600fe, 0xff0080, 0x203040, 0x506070}},
	/* 0x80 * 0x80 / 255 = 64.25 -> 0x40, 0x40 * 0x80 / 255 = 32.1 */
	{"rgba 8-bit",
	 {3, 2, 8, PNG_COLOR_TYPE_RGBA, 0, rgba8, NULL, 0, NULL, 0, NULL},
	 {0x804020, 0x123456, 0, 0, 0x102030, 0x010101}},
	{"rgba 16-bit",
	 {2, 1, 16, PNG_COLOR_TYPE_RGBA, 0, rgba16, NULL, 0, NULL, 0, NULL},
	 {0xff0080, 0}},
	{"palette 8-bit",
	 {3, 2, 8, PNG_COLOR_TYPE_PALETTE, 0, p8, pal4, 4, NULL, 0, NULL},
	 {0x102030, 0xffffff, 0xff0000, 0x00ff00, 0xff0000, 0xffffff}},
	{"palette 2-bit, tRNS",
	 {3, 2, 2, PNG_COLOR_TYPE_PALETTE, 0, p2, pal4, 4, alphas, 2, NULL},
	 {0, 0x808080, 0xff0000, 0x00ff00, 0x808080, 0}},
};

/* Loads c's image, plain and interlaced, through path: 0, or -1 when it
 * could not even be written. */
static int check_colour_case(const struct colour_case *c, const char *path)
{
	char err[256];

	for (int lace = 0; lace < 2; lace++) {
		struct rawpng r = c->r;
		canvas_format f;
		memfb *fb = NULL;

		r.interlace = lace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE;
		if (write_raw(path, &r) != 0 ||
		    canvas_format_by_name("xrgb8888", &f) != 0)
			return -1;
		err[0] = 0;
		CHECKF(image_load_png(path, &f, &fb, err, sizeof err) == 0,
		       "%s: %s", c->what, err);
		if (!fb)
			continue;
		CHECK(fb->cv.width == r.w && fb->cv.height == r.h);
		for (int p = 0; p < r.w * r.h; p++) {
			canvas_rgb got = canvas_get(&fb->cv, p % r.w, p / r.w);
			CHECKF(got == c->want[p],
			       "%s%s pixel %d: %06x, want %06x",
			       c->what, lace ? " interlaced" : "", p,
			       (unsigned)got, (unsigned)c->want[p]);
		}
		CHECK(memfb_guard_ok(fb));
		memfb_free(fb);
	}
	return 0;
}

TEST(image_load_every_colour_type)
{
	char *dir = tdir_new();
	char path[512];

	REQUIRE(dir);
	snprintf(path, sizeof path, "%s/v.png", dir);
	for (size_t i = 0; i < ARRAY_LEN(colour_cases); i++)
		CHECKF(check_colour_case(&colour_cases[i], path) == 0,
		       "%s: cannot write it", colour_cases[i].what);
	tdir_rm(dir);
}

/* Adam7 at sizes where some passes are empty (1x1, 2x3) and odd ones. */
TEST(image_load_interlaced_sizes)
{
	static const int sizes[][2] = {{1, 1}, {2, 3}, {7, 1}, {23, 7}, {9, 9}};
	char *dir = tdir_new();
	char path[512], err[256];
	REQUIRE(dir);
	snprintf(path, sizeof path, "%s/i.png", dir);
	for (size_t i = 0; i < ARRAY_LEN(sizes); i++) {
		int w = sizes[i][0], h = sizes[i][1];
		uint8_t *data = malloc((size_t)(w * h * 3));
		REQUIRE(data);
		uint32_t s = 99u + (uint32_t)i;
		for (int k = 0; k < w * h * 3; k++) {
			s = s * 1664525u + 1013904223u;
			data[k] = (uint8_t)(s >> 24);
		}
		struct rawpng r = {w, h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7,
				   data, NULL, 0, NULL, 0, NULL};
		canvas_format f;
		memfb *fb = NULL;
		REQUIRE(canvas_format_by_name("bgr888", &f) == 0);
		REQUIRE(write_raw(path, &r) == 0);
		CHECKF(image_load_png(path, &f, &fb, err, sizeof err) == 0, "%s", err);
		if (fb) {
			for (int y = 0; y < h; y++)
				for (int x = 0; x < w; x++) {
					const uint8_t *d = data + (y * w + x) * 3;
					canvas_rgb want = (canvas_rgb)(d[0] << 16 | d[1] << 8 | d[2]);
					CHECKF(canvas_get(&fb->cv, x, y) == want,
					       "%dx%d (%d,%d)", w, h, x, y);
				}
			CHECK(memfb_guard_ok(fb));
		}
		memfb_free(fb);
		free(data);
	}
	tdir_rm(dir);
}

/* ----------------------------------------------------------- round trip */

static void fill_pattern(canvas *c, uint32_t seed)
{
	for (int y = 0; y < c->height; y++)
		for (int x = 0; x < c->width; x++) {
			seed = seed * 1103515245u + 12345u;
			canvas_put(c, x, y, seed >> 8 & 0xffffff);
		}
}

static uint32_t be32(const uint8_t *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

TEST(image_save_load_round_trip)
{
	static const int widths[] = {1, 7, 23};
	static const size_t pads[] = {0, 5};
	char *dir = tdir_new();
	char path[512], err[256];
	canvas_format xrgb;
	REQUIRE(dir);
	REQUIRE(canvas_format_by_name("xrgb8888", &xrgb) == 0);
	snprintf(path, sizeof path, "%s/rt.png", dir);

	for (size_t k = 0; k < ARRAY_LEN(names); k++) {
		canvas_format f;
		REQUIRE(canvas_format_by_name(names[k], &f) == 0);
		for (size_t wi = 0; wi < ARRAY_LEN(widths); wi++) {
			for (size_t pi = 0; pi < ARRAY_LEN(pads); pi++) {
				int w = widths[wi], h = 3;
				memfb *src = memfb_new(w, h, &f, pads[pi]);
				memfb *same = NULL, *wide = NULL;
				REQUIRE(src);
				memfb_poison(src, 0xee);
				fill_pattern(&src->cv, (uint32_t)(k * 31 + wi * 5 + pi));
				err[0] = 0;
				CHECKF(image_save_png(&src->cv, path, err, sizeof err) == 0,
				       "%s: %s", names[k], err);
				CHECK(memfb_padding_ok(src, 0xee));
				CHECK(tdir_count(dir) == 1);

				/* The file is 8-bit RGB, not interlaced. */
				size_t n = 0;
				uint8_t *bytes = read_bytes(path, &n);
				REQUIRE(bytes && n > 33);
				CHECK(memcmp(bytes + 12, "IHDR", 4) == 0);
				CHECK(be32(bytes + 16) == (uint32_t)w);
				CHECK(be32(bytes + 20) == (uint32_t)h);
				CHECK(bytes[24] == 8 && bytes[25] == 2 && bytes[28] == 0);
				free(bytes);

				CHECKF(image_load_png(path, &f, &same, err, sizeof err) == 0,
				       "%s: %s", names[k], err);
				CHECKF(image_load_png(path, &xrgb, &wide, err, sizeof err) == 0,
				       "%s: %s", names[k], err);
				for (int y = 0; same && wide && y < h; y++)
					for (int x = 0; x < w; x++) {
						CHECKF(canvas_get_native(&same->cv, x, y) ==
							       canvas_get_native(&src->cv, x, y),
						       "%s w=%d pad=%zu (%d,%d)", names[k], w,
						       pads[pi], x, y);
						CHECK(canvas_get(&wide->cv, x, y) ==
						      canvas_get(&src->cv, x, y));
					}
				CHECK(same && memfb_guard_ok(same));
				CHECK(wide && memfb_guard_ok(wide));
				memfb_free(same);
				memfb_free(wide);
				memfb_free(src);
			}
		}
	}
	tdir_rm(dir);
}

TEST(image_save_replaces_with_normal_mode)
{
	char *dir = tdir_new();
	char path[512], err[256];
	canvas_format f;
	struct stat st;
	REQUIRE(dir);
	snprintf(path, sizeof path, "%s/out.png", dir);
	REQUIRE(write_bytes(path, "old", 3) == 0);
	REQUIRE(canvas_format_by_name("rgb565", &f) == 0);
	memfb *fb = memfb_new(7, 7, &f, 0);
	REQUIRE(fb);
	fill_pattern(&fb->cv, 7);
	mode_t mask = umask(022);
	CHECKF(image_save_png(&fb->cv, path, err, sizeof err) == 0, "%s", err);
	umask(mask);
	CHECK(tdir_count(dir) == 1);
	CHECK(stat(path, &st) == 0 && (st.st_mode & 0777) == 0644);
	memfb *back = NULL;
	CHECK(image_load_png(path, &f, &back, NULL, 0) == 0);
	CHECK(back && canvas_get_native(&back->cv, 3, 3) ==
			      canvas_get_native(&fb->cv, 3, 3));
	memfb_free(back);
	memfb_free(fb);
	tdir_rm(dir);
}

/* ------------------------------------------------------------ bad files */

struct buf {
	uint8_t d[512];
	size_t n;
};

static void put(struct buf *b, const void *p, size_t n)
{
	if (n && b->n + n <= sizeof b->d) {
		memcpy(b->d + b->n, p, n);
		b->n += n;
	}
}

static void put32(struct buf *b, uint32_t v)
{
	uint8_t q[4] = {(uint8_t)(v >> 24), (uint8_t)(v >> 16), (uint8_t)(v >> 8),
			(uint8_t)v};
	put(b, q, 4);
}

/* A chunk with a correct CRC, unless crc_xor says otherwise. */
static void chunk(struct buf *b, const char *type, const void *data,
		  size_t n, uint32_t crc_xor)
{
	uLong crc = crc32(0L, Z_NULL, 0);
	crc = crc32(crc, (const Bytef *)type, 4);
	if (n)
		crc = crc32(crc, data, (uInt)n);
	put32(b, (uint32_t)n);
	put(b, type, 4);
	put(b, data, n);
	put32(b, (uint32_t)crc ^ crc_xor);
}

static void ihdr(struct buf *b, uint32_t w, uint32_t h, uint32_t crc_xor)
{
	static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
	struct buf d = {{0}, 0};
	uint8_t rest[5] = {8, 2, 0, 0, 0};

	put(b, sig, sizeof sig);
	put32(&d, w);
	put32(&d, h);
	put(&d, rest, 5);
	chunk(b, "IHDR", d.d, d.n, crc_xor);
}

enum bad {
	BAD_MISSING, BAD_DIR, BAD_EMPTY, BAD_TEXT, BAD_SIG5, BAD_SIG8,
	BAD_CUT20, BAD_CUT_HALF, BAD_CUT_IEND, BAD_CUT1, BAD_ZERO_W,
	BAD_ZERO_H, BAD_WIDE, BAD_TALL, BAD_CRC, BAD_ZLIB, BAD_NO_IDAT,
	BAD_FORMAT
};

/* Makes the file for case k at path; good is a valid PNG's bytes. */
static int make_bad(enum bad k, const char *path, const uint8_t *good,
		    size_t ngood)
{
	struct buf b = {{0}, 0};

	switch (k) {
	case BAD_MISSING:
		return 0;
	case BAD_DIR:
		return mkdir(path, 0755);
	case BAD_EMPTY:
		return write_bytes(path, "", 0);
	case BAD_TEXT:
		return write_bytes(path, "hello, this is not a picture\n", 29);
	case BAD_SIG5:
		return write_bytes(path, good, 5);
	case BAD_SIG8:
		return write_bytes(path, good, 8);
	case BAD_CUT20:
		return write_bytes(path, good, 20);
	case BAD_CUT_HALF:
		return write_bytes(path, good, ngood / 2);
	case BAD_CUT_IEND:
		return write_bytes(path, good, ngood - 12);
	case BAD_CUT1:
		return write_bytes(path, good, ngood - 1);
	case BAD_FORMAT:
		return write_bytes(path, good, ngood);
	case BAD_ZERO_W:
		ihdr(&b, 0, 10, 0);
		break;
	case BAD_ZERO_H:
		ihdr(&b, 10, 0, 0);
		break;
	/* libpng reads every chunk before the first IDAT before it says
	 * what the size is, so these need one (never decoded). */
	case BAD_WIDE:
		ihdr(&b, 20000, 10, 0);
		chunk(&b, "IDAT", "x", 1, 0);
		break;
	case BAD_TALL:
		ihdr(&b, 10, MEMFB_MAX_SIDE + 1, 0);
		chunk(&b, "IDAT", "x", 1, 0);
		break;
	case BAD_CRC:
		ihdr(&b, 10, 10, 1);
		break;
	case BAD_ZLIB:
		ihdr(&b, 1, 1, 0);
		chunk(&b, "IDAT", "garbage!", 8, 0);
		break;
	case BAD_NO_IDAT:
		ihdr(&b, 1, 1, 0);
		break;
	}
	chunk(&b, "IEND", NULL, 0, 0);
	return write_bytes(path, b.d, b.n);
}

TEST(image_load_bad_files)
{
	static const struct {
		enum bad k;
		const char *what;
		const char *says;
		int err;
	} cases[] = {
		{BAD_MISSING, "missing", "No such file or directory", ENOENT},
		{BAD_DIR, "directory", "is a directory", EISDIR},
		{BAD_EMPTY, "empty", "not a PNG file (it is empty)", EINVAL},
		{BAD_TEXT, "text", "not a PNG file (no PNG signature", EINVAL},
		{BAD_SIG5, "5 bytes", "truncated PNG", EINVAL},
		{BAD_SIG8, "signature only", "truncated PNG", EINVAL},
		{BAD_CUT20, "cut in IHDR", "truncated PNG", EINVAL},
		{BAD_CUT_HALF, "cut in IDAT", "truncated PNG", EINVAL},
		{BAD_CUT_IEND, "no IEND", "truncated PNG", EINVAL},
		{BAD_CUT1, "cut by one byte", "truncated PNG", EINVAL},
		{BAD_ZERO_W, "zero width", "width is zero", EINVAL},
		{BAD_ZERO_H, "zero height", "height is zero", EINVAL},
		{BAD_WIDE, "too wide", "image is 20000x10 pixels, too large", EFBIG},
		{BAD_TALL, "too tall", "too large", EFBIG},
		{BAD_CRC, "IHDR CRC", "CRC error", EINVAL},
		{BAD_ZLIB, "IDAT not zlib", "invalid PNG", EINVAL},
		{BAD_NO_IDAT, "no IDAT", "invalid PNG", EINVAL},
		{BAD_FORMAT, "8 bpp target", "8 bpp (palette) is not supported",
		 EINVAL},
	};
	char *dir = tdir_new();
	char good_path[512], path[512];
	canvas_format f, pal = {8, {0, 8}, {0, 8}, {0, 8}};
	REQUIRE(dir);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);

	/* A good 23x7 noise picture big enough to span several reads. */
	snprintf(good_path, sizeof good_path, "%s/good.png", dir);
	memfb *g = memfb_new(23, 7, &f, 0);
	REQUIRE(g);
	fill_pattern(&g->cv, 5);
	REQUIRE(image_save_png(&g->cv, good_path, NULL, 0) == 0);
	memfb_free(g);
	size_t ngood = 0;
	uint8_t *good = read_bytes(good_path, &ngood);
	REQUIRE(good && ngood > 60);

	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		static memfb dummy;
		char err[256];
		memfb *fb = &dummy; /* must be reset to NULL */
		const canvas_format *want = cases[i].k == BAD_FORMAT ? &pal : &f;

		snprintf(path, sizeof path, "%s/case%zu.png", dir, i);
		CHECKF(make_bad(cases[i].k, path, good, ngood) == 0, "%s: setup",
		       cases[i].what);
		memset(err, 0, sizeof err);
		errno = 0;
		int rc = image_load_png(path, want, &fb, err, sizeof err);
		int e = errno;
		CHECKF(rc == -1, "%s: loaded", cases[i].what);
		CHECKF(fb == NULL, "%s: *out not cleared", cases[i].what);
		CHECKF(strstr(err, cases[i].says) != NULL,
		       "%s: \"%s\" does not say \"%s\"", cases[i].what, err,
		       cases[i].says);
		CHECKF(strstr(err, path) == err, "%s: \"%s\" does not start with path",
		       cases[i].what, err);
		CHECKF(strchr(err, '\n') == NULL, "%s: not one line", cases[i].what);
		CHECKF(e == cases[i].err, "%s: errno %d (%s), want %d",
		       cases[i].what, e, strerror(e), cases[i].err);
		/* No message buffer is fine too. */
		fb = &dummy;
		CHECK(image_load_png(path, want, &fb, NULL, 0) == -1 && !fb);
	}
	free(good);
	tdir_rm(dir);
}

/* ---------------------------------------------------------- failed saves */

TEST(image_save_failures_leave_nothing)
{
	char *dir = tdir_new();
	char path[512], err[256];
	canvas_format f;
	REQUIRE(dir);
	REQUIRE(canvas_format_by_name("rgb888", &f) == 0);
	memfb *fb = memfb_new(7, 3, &f, 0);
	REQUIRE(fb);
	fill_pattern(&fb->cv, 3);

	/* No such directory. */
	snprintf(path, sizeof path, "%s/nodir/x.png", dir);
	errno = 0;
	CHECK(image_save_png(&fb->cv, path, err, sizeof err) == -1);
	CHECK(errno == ENOENT);
	CHECKF(strstr(err, path) == err && strstr(err, "No such file"), "%s", err);
	CHECK(tdir_count(dir) == 0);

	/* The target is a directory: the rename fails after the data was
	 * written, and the temporary file goes. */
	snprintf(path, sizeof path, "%s/x.png", dir);
	REQUIRE(mkdir(path, 0755) == 0);
	errno = 0;
	CHECK(image_save_png(&fb->cv, path, err, sizeof err) == -1);
	CHECKF(errno == EISDIR, "errno %d", errno);
	CHECKF(strstr(err, "Is a directory") != NULL, "%s", err);
	CHECK(tdir_count(dir) == 1);
	rmdir(path);

	/* Canvases that cannot be saved. */
	canvas bad = fb->cv;
	bad.fmt.bpp = 8;
	CHECK(image_save_png(&bad, path, err, sizeof err) == -1);
	CHECKF(strstr(err, "8 bpp (palette) is not supported") != NULL, "%s", err);
	bad = fb->cv;
	bad.width = 0;
	CHECK(image_save_png(&bad, path, err, sizeof err) == -1);
	CHECKF(strstr(err, "cannot save a 0x3 image") != NULL, "%s", err);
	CHECK(image_save_png(NULL, path, err, sizeof err) == -1);
	CHECK(image_save_png(&fb->cv, "", err, sizeof err) == -1);
	CHECK(image_save_png(&fb->cv, NULL, err, sizeof err) == -1);
	memfb *none = NULL;
	CHECK(image_load_png("", &f, &none, err, sizeof err) == -1 && !none);
	CHECK(image_load_png(NULL, &f, &none, err, sizeof err) == -1 && !none);
	CHECK(image_load_png(path, NULL, &none, err, sizeof err) == -1 && !none);
	CHECK(tdir_count(dir) == 0);

	memfb_free(fb);
	tdir_rm(dir);
}

/* A temporary file left by a killed run (its PID is gone) goes at the next
 * save into its directory; a live process's, and any other name, stay. */
TEST(image_save_removes_stale_temporaries)
{
	char *dir = tdir_new();
	char path[512], err[256] = "";
	canvas_format f;
	pid_t dead;
	int fd;
	REQUIRE(dir);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	memfb *fb = memfb_new(5, 4, &f, 0);
	REQUIRE(fb);
	fill_pattern(&fb->cv, 1);
	dead = fork();
	REQUIRE(dead >= 0);
	if (dead == 0)
		_exit(0);
	REQUIRE(waitpid(dead, NULL, 0) == dead);
	/* names: before, the PID, after */
	const struct {
		const char *before;
		long pid;
		const char *after;
		int stays;
	} files[] = {
		{".reflect-", dead, "-3.tmp", 0},
		{".reflect-", dead, "-12.tmp", 0},
		{".reflect-", 1, "-3.tmp", 1},     /* init: alive */
		{".reflect-", dead, "-3.tmpx", 1}, /* not the pattern */
		{".reflect-", dead, ".tmp", 1},
		{"frame.png.tmp-", dead, "-0", 1},
		{"reflect-", dead, "-3.tmp", 1},
	};
	for (size_t k = 0; k < ARRAY_LEN(files); k++) {
		char name[64];

		snprintf(name, sizeof name, "%s%ld%s", files[k].before,
			 files[k].pid, files[k].after);
		snprintf(path, sizeof path, "%s/%s", dir, name);
		fd = open(path, O_CREAT | O_WRONLY, 0644);
		REQUIRE(fd >= 0);
		close(fd);
	}
	snprintf(path, sizeof path, "%s/out.png", dir);
	CHECKF(image_save_png(&fb->cv, path, err, sizeof err) == 0, "%s", err);
	for (size_t k = 0; k < ARRAY_LEN(files); k++) {
		char name[64];

		snprintf(name, sizeof name, "%s%ld%s", files[k].before,
			 files[k].pid, files[k].after);
		snprintf(path, sizeof path, "%s/%s", dir, name);
		CHECKF((access(path, F_OK) == 0) == files[k].stays, "%s %s",
		       name, files[k].stays ? "removed" : "left");
	}
	CHECK(tdir_count(dir) == 6);
	memfb_free(fb);
	tdir_rm(dir);
}

/* Any name the file system takes can be saved to: the temporary name does
 * not grow with it (255 characters, NAME_MAX on Linux). */
TEST(image_save_longest_name)
{
	char *dir = tdir_new();
	char path[600], name[256], err[256] = "";
	canvas_format f;
	memfb *back = NULL;
	REQUIRE(dir);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	memfb *fb = memfb_new(6, 3, &f, 0);
	REQUIRE(fb);
	fill_pattern(&fb->cv, 2);
	for (size_t len = 240; len <= 255; len++) {
		memset(name, 'a', len - 4);
		memcpy(name + len - 4, ".png", 5);
		snprintf(path, sizeof path, "%s/%s", dir, name);
		CHECKF(image_save_png(&fb->cv, path, err, sizeof err) == 0,
		       "%zu characters: %s", len, err);
		REQUIRE(image_load_png(path, &f, &back, err, sizeof err) == 0);
		for (int y = 0; y < 3; y++)
			CHECK(!memcmp(canvas_row(&back->cv, y),
				      canvas_row(&fb->cv, y), 6 * 4));
		memfb_free(back);
		back = NULL;
	}
	CHECK(tdir_count(dir) == 16);
	memfb_free(fb);
	tdir_rm(dir);
}

/* A write that fails halfway (the file size limit stands in for a full
 * disk) leaves the old file as it was, and no temporary file. */
TEST(image_save_interrupted_keeps_old_file)
{
	char *dir = tdir_new();
	char path[512], err[256] = "";
	canvas_format f;
	struct rlimit old, small;
	REQUIRE(dir);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	snprintf(path, sizeof path, "%s/keep.png", dir);
	memfb *a = memfb_new(7, 7, &f, 0), *b = memfb_new(200, 200, &f, 0);
	REQUIRE(a && b);
	fill_pattern(&a->cv, 1);
	fill_pattern(&b->cv, 2); /* noise: compresses to far over the limit */
	REQUIRE(image_save_png(&a->cv, path, NULL, 0) == 0);
	size_t na = 0;
	uint8_t *before = read_bytes(path, &na);
	REQUIRE(before);

	/* Nothing may print while the limit holds: stdout may be a file. */
	REQUIRE(getrlimit(RLIMIT_FSIZE, &old) == 0);
	small = old;
	small.rlim_cur = 4096;
	void (*was)(int) = signal(SIGXFSZ, SIG_IGN);
	int set = setrlimit(RLIMIT_FSIZE, &small);
	int rc = image_save_png(&b->cv, path, err, sizeof err);
	int e = errno;
	setrlimit(RLIMIT_FSIZE, &old);
	signal(SIGXFSZ, was);

	REQUIRE(set == 0);
	CHECK(rc == -1);
	CHECKF(e == EFBIG, "errno %d", e);
	CHECKF(strstr(err, "write error: File too large") != NULL, "%s", err);
	CHECK(tdir_count(dir) == 1);
	size_t nafter = 0;
	uint8_t *after = read_bytes(path, &nafter);
	CHECK(after && nafter == na && memcmp(before, after, na) == 0);
	free(after);
	free(before);
	memfb_free(a);
	memfb_free(b);
	tdir_rm(dir);
}

/* The bundled sky keeps the shape the rest of the program and its tests
 * rely on: 800x480, a picture in rows 0..263 whose bottom row is tree line
 * in every column, and rows 264..479 one flat colour. */
TEST(image_bundled_sky_shape)
{
	const char *path = "data/sky.png";
	char err[256];
	canvas_format f;
	memfb *fb = NULL;

	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	CHECKF(image_load_png(path, &f, &fb, err, sizeof err) == 0,
	       "%s (run the tests from the repository root)", err);
	REQUIRE(fb);
	CHECK(fb->cv.width == 800 && fb->cv.height == 480);
	canvas_rgb flat = canvas_get(&fb->cv, 0, 479);
	for (int y = 264; y < fb->cv.height; y++)
		for (int x = 0; x < fb->cv.width; x++)
			CHECKF(canvas_get(&fb->cv, x, y) == flat, "(%d,%d) not flat",
			       x, y);
	for (int x = 0; x < fb->cv.width; x++)
		CHECKF(canvas_get(&fb->cv, x, 263) != flat,
		       "column %d: row 263 is already the flat colour", x);
	for (int y = 0; y < 264; y++)
		CHECKF(canvas_get(&fb->cv, 400, y) != flat, "(400,%d) is flat", y);
	/* Blue at the zenith, brighter than the tree line near the shore. */
	canvas_rgb top = canvas_get(&fb->cv, 400, 0);
	CHECK((top & 0xff) > (top >> 16 & 0xff));
	memfb_free(fb);
}

/* ------------------------------------------------------ hostile inputs */

/* Writes a PNG whose IHDR says w x h (8-bit RGB), then one chunk of type
 * `type` whose header declares `declared` bytes but holds only `held`. */
static int write_lying(const char *path, uint32_t w, uint32_t h,
		       const char *type, uint32_t declared, size_t held)
{
	static const uint8_t filler[64];
	struct buf b = {{0}, 0};

	ihdr(&b, w, h, 0);
	put32(&b, declared);
	put(&b, type, 4);
	put(&b, filler, held < sizeof filler ? held : sizeof filler);
	return write_bytes(path, b.d, b.n);
}

/* A few bytes cost a few bytes: chunks that declare 2 GB, an image too
 * big to come out of its file, one over the pixel limit, and a FIFO with
 * no writer are all refused without their memory (the process's peak
 * resident size grows by less than 64 MB) and without blocking. */
TEST(image_load_hostile_costs_little)
{
	static const struct {
		const char *what, *type;
		uint32_t w, h, declared;
		int fifo;
		const char *says;
		int err;
	} cases[] = {
		{"2 GB tEXt", "tEXt", 10, 10, 0x7fffffffu, 0, "truncated PNG", EINVAL},
		{"2 GB zTXt", "zTXt", 10, 10, 0x7fffffffu, 0, "truncated PNG", EINVAL},
		{"2 GB iTXt", "iTXt", 10, 10, 0x7fffffffu, 0, "truncated PNG", EINVAL},
		{"2 GB sPLT", "sPLT", 10, 10, 0x7fffffffu, 0, "truncated PNG", EINVAL},
		{"2 GB iCCP", "iCCP", 10, 10, 0x7fffffffu, 0, "truncated PNG", EINVAL},
		{"2 GB unknown", "zzZz", 10, 10, 0x7fffffffu, 0, "truncated PNG", EINVAL},
		{"16000x4000 in 60 bytes", "IDAT", 16000, 4000, 1, 0,
		 "16000x4000 pixels cannot be stored in", EINVAL},
		{"over the pixel limit", "IDAT", 16384, 8192, 1, 0,
		 "too large (at most 67108864 pixels)", EFBIG},
		{"FIFO", NULL, 0, 0, 0, 1, "not a regular file", EINVAL},
	};
	char *dir = tdir_new();
	canvas_format f;
	REQUIRE(dir);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);

	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		char path[512], err[256] = "";
		memfb *fb = NULL;
		struct rusage before, after;

		snprintf(path, sizeof path, "%s/h%zu.png", dir, i);
		if (cases[i].fifo)
			REQUIRE(mkfifo(path, 0600) == 0);
		else
			REQUIRE(write_lying(path, cases[i].w, cases[i].h,
					    cases[i].type, cases[i].declared,
					    8) == 0);
		REQUIRE(getrusage(RUSAGE_SELF, &before) == 0);
		errno = 0;
		int rc = image_load_png(path, &f, &fb, err, sizeof err);
		int e = errno;
		REQUIRE(getrusage(RUSAGE_SELF, &after) == 0);
		CHECKF(rc == -1 && !fb, "%s: loaded", cases[i].what);
		CHECKF(strstr(err, cases[i].says) != NULL,
		       "%s: \"%s\" does not say \"%s\"", cases[i].what, err,
		       cases[i].says);
		CHECKF(e == cases[i].err, "%s: errno %d, want %d", cases[i].what,
		       e, cases[i].err);
		CHECKF(after.ru_maxrss - before.ru_maxrss < 64 * 1024,
		       "%s: peak resident size grew by %ld KB", cases[i].what,
		       after.ru_maxrss - before.ru_maxrss);
		unlink(path);
	}
	tdir_rm(dir);
}
