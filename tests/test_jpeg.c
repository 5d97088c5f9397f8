/*
 * test_jpeg.c - JPEG load: every EXIF orientation (in both byte orders),
 * the EXIF reader on hostile segments, bad, cut and huge-header files,
 * the format chosen by content, colours and pixel formats, and fitting on
 * load.
 *
 * The JPEGs are made here at run time with libturbojpeg (tjCompress2), and
 * the EXIF segments byte by byte, so each file is wrong in exactly the
 * way its name says.
 */
#include "pixels/exif.h"
#include "pixels/image.h"
#include "test.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <turbojpeg.h>
#include <unistd.h>

struct bytes {
	uint8_t *d;
	size_t n;
};

/* A JPEG of w x h pixels of pf (3 or 4 bytes each), or {NULL, 0}. */
static struct bytes compress(const uint8_t *px, int w, int h, int pf,
			     int samp, int quality, int flags)
{
	struct bytes b = { NULL, 0 };
	tjhandle tj = tjInitCompress();
	unsigned char *out = NULL;
	unsigned long n = 0;

	if (tj && tjCompress2(tj, px, w, 0, h, pf, &out, &n, samp, quality,
			      flags) == 0) {
		b.d = malloc(n);
		if (b.d) {
			memcpy(b.d, out, n);
			b.n = n;
		}
	}
	tjFree(out);
	if (tj)
		tjDestroy(tj);
	return b;
}

/* w x h RGB noise as a JPEG. */
static struct bytes noise_jpeg(int w, int h, uint32_t seed, int samp)
{
	uint8_t *px = malloc((size_t)w * (size_t)h * 3);
	struct bytes b = { NULL, 0 };

	if (!px)
		return b;
	for (size_t i = 0; i < (size_t)w * (size_t)h * 3; i++) {
		seed = seed * 1103515245u + 12345u;
		px[i] = (uint8_t)(seed >> 16);
	}
	b = compress(px, w, h, TJPF_RGB, samp, 90, 0);
	free(px);
	return b;
}

static void put16(uint8_t *p, unsigned v, int big)
{
	p[big ? 0 : 1] = (uint8_t)(v >> 8);
	p[big ? 1 : 0] = (uint8_t)v;
}

static void put32(uint8_t *p, uint32_t v, int big)
{
	put16(p + (big ? 0 : 2), v >> 16, big);
	put16(p + (big ? 2 : 0), v & 0xffff, big);
}

/* An APP1 Exif segment (48 bytes) whose IFD0 has a Make entry, then the
 * orientation o. */
#define APP1_LEN 48
static void exif_segment(uint8_t *s, int o, int big)
{
	uint8_t *t = s + 10; /* the TIFF header */

	memset(s, 0, APP1_LEN);
	s[0] = 0xff;
	s[1] = 0xe1;
	s[2] = 0;
	s[3] = APP1_LEN - 2;
	memcpy(s + 4, "Exif\0\0", 6);
	memcpy(t, big ? "MM" : "II", 2);
	put16(t + 2, 42, big);
	put32(t + 4, 8, big);
	put16(t + 8, 2, big);             /* two entries */
	put16(t + 10, 0x010f, big);       /* Make, ASCII, 4 bytes inline */
	put16(t + 12, 2, big);
	put32(t + 14, 4, big);
	memcpy(t + 18, "Cam", 4);
	put16(t + 22, 0x0112, big);       /* Orientation, SHORT, 1 */
	put16(t + 24, 3, big);
	put32(t + 26, 1, big);
	put16(t + 30, (unsigned)o, big);
	put32(t + 34, 0, big);            /* no next IFD */
}

/* jpeg with seg (len bytes) inserted after its SOI. */
static struct bytes insert_after_soi(struct bytes jpeg, const uint8_t *seg,
				     size_t len)
{
	struct bytes b = { malloc(jpeg.n + len), jpeg.n + len };

	if (!b.d)
		return (struct bytes){ NULL, 0 };
	memcpy(b.d, jpeg.d, 2);
	memcpy(b.d + 2, seg, len);
	memcpy(b.d + 2 + len, jpeg.d + 2, jpeg.n - 2);
	return b;
}

static int write_file(const char *path, const void *d, size_t n)
{
	FILE *fp = fopen(path, "wb");
	int ok = fp && fwrite(d, 1, n, fp) == n;

	return fp && fclose(fp) == 0 && ok ? 0 : -1;
}

static char *tmp_dir(void)
{
	char tmpl[] = "/tmp/reflect-test-jpeg-XXXXXX";
	char *d = mkdtemp(tmpl);

	return d ? strdup(d) : NULL;
}

/* Removes dir and what is in it. */
static void rm_dir(char *dir)
{
	char cmd[600];

	if (!dir)
		return;
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "could not remove %s\n", dir);
	free(dir);
}

/* Where shown pixel (x, y) comes from in the stored w x h picture: the
 * EXIF definitions, written from the shown side (exif.c goes the other
 * way). */
static void stored_of(int o, int w, int h, int x, int y, int *sx, int *sy)
{
	static const int map[9][6] = {
		/* sx = a + b x + c y, sy = d + e x + f y; W = w - 1, H = h - 1 */
		[1] = { 0, 1, 0, 0, 0, 1 },  [2] = { 'W', -1, 0, 0, 0, 1 },
		[3] = { 'W', -1, 0, 'H', 0, -1 }, [4] = { 0, 1, 0, 'H', 0, -1 },
		[5] = { 0, 0, 1, 0, 1, 0 },  [6] = { 0, 0, 1, 'H', -1, 0 },
		[7] = { 'W', 0, -1, 'H', -1, 0 }, [8] = { 'W', 0, -1, 0, 1, 0 },
	};
	const int *m = map[o];

	*sx = (m[0] ? w - 1 : 0) + m[1] * x + m[2] * y;
	*sy = (m[3] ? h - 1 : 0) + m[4] * x + m[5] * y;
}

TEST(jpeg_every_exif_orientation)
{
	const int w = 13, h = 7;
	char *dir = tmp_dir();
	char plain_path[512], path[512], err[256];
	canvas_format f;
	memfb *plain = NULL;
	struct bytes j = noise_jpeg(w, h, 3, TJSAMP_444);

	REQUIRE(dir && j.d);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	snprintf(plain_path, sizeof plain_path, "%s/plain.jpg", dir);
	REQUIRE(write_file(plain_path, j.d, j.n) == 0);
	REQUIRE(image_load(plain_path, &f, &plain, err, sizeof err) == 0);
	CHECK(plain->cv.width == w && plain->cv.height == h);
	for (int big = 0; big < 2; big++)
		for (int o = 1; o <= 8; o++) {
			uint8_t seg[APP1_LEN];
			memfb *fb = NULL;
			int bad = 0, sw = o >= 5 ? h : w, sh = o >= 5 ? w : h;

			exif_segment(seg, o, big);
			struct bytes e = insert_after_soi(j, seg, sizeof seg);
			REQUIRE(e.d);
			CHECK(exif_orientation(e.d, e.n) == o);
			snprintf(path, sizeof path, "%s/o%d%s.jpg", dir, o,
				 big ? "mm" : "ii");
			REQUIRE(write_file(path, e.d, e.n) == 0);
			free(e.d);
			if (image_load(path, &f, &fb, err, sizeof err) < 0) {
				CHECKF(0, "orientation %d: %s", o, err);
				continue;
			}
			CHECKF(fb->cv.width == sw && fb->cv.height == sh,
			       "orientation %d: %dx%d", o, fb->cv.width,
			       fb->cv.height);
			for (int y = 0; y < sh && fb->cv.width == sw; y++)
				for (int x = 0; x < sw; x++) {
					int sx, sy;

					stored_of(o, w, h, x, y, &sx, &sy);
					bad += canvas_get(&fb->cv, x, y) !=
					       canvas_get(&plain->cv, sx, sy);
				}
			CHECKF(!bad, "orientation %d (%s): %d pixels misplaced",
			       o, big ? "MM" : "II", bad);
			memfb_free(fb);
		}
	memfb_free(plain);
	free(j.d);
	rm_dir(dir);
}

/* A camera turned a quarter clockwise (6): the stored top left pixel is
 * shown at the top right. */
TEST(jpeg_orientation_6_is_a_clockwise_quarter)
{
	int dx, dy;

	exif_place(6, 13, 7, 0, 0, &dx, &dy);
	CHECK(dx == 6 && dy == 0);
	exif_place(8, 13, 7, 0, 0, &dx, &dy);
	CHECK(dx == 0 && dy == 12);
	CHECK(exif_swaps_sides(5) && exif_swaps_sides(8));
	CHECK(!exif_swaps_sides(1) && !exif_swaps_sides(4));
}

enum mangle {
	M_NONE, M_IFD_FAR, M_COUNT_HUGE, M_SEG_PAST_END, M_SEG_SHORT,
	M_TYPE_LONG, M_VALUE_0, M_VALUE_9, M_NOT_42, M_ORDER_IM,
	M_COUNT_2, M_AFTER_SOS, M_OTHER_APP1_FIRST, M_FILL_BYTES,
	M_ENTRY_PAST_END, M_NOT_SOI
};

/* A minimal stream for exif_orientation: SOI, [segments], EOI. */
static size_t exif_stream(uint8_t *b, enum mangle m, int big)
{
	static const uint8_t xmp[] = { 0xff, 0xe1, 0, 8, 'h', 't', 't', 'p',
				       ':', '/' };
	static const uint8_t sos[] = { 0xff, 0xda, 0, 2 };
	uint8_t *t, *s;
	size_t n = 2;

	b[0] = 0xff;
	b[1] = 0xd8;
	if (m == M_NOT_SOI)
		b[1] = 0xd9;
	if (m == M_OTHER_APP1_FIRST) {
		memcpy(b + n, xmp, sizeof xmp);
		n += sizeof xmp;
	}
	if (m == M_AFTER_SOS) {
		memcpy(b + n, sos, sizeof sos);
		n += sizeof sos;
	}
	if (m == M_FILL_BYTES) {
		b[n++] = 0xff;
		b[n++] = 0xff;
	}
	s = b + n;
	exif_segment(s, 6, big);
	t = s + 10;
	n += APP1_LEN;
	switch (m) {
	case M_IFD_FAR: put32(t + 4, 0xfffffff0u, big); break;
	case M_COUNT_HUGE: put16(t + 8, 0xffff, big); put16(t + 22, 0x0110, big); break;
	case M_SEG_PAST_END: s[2] = 0x7f; break;
	case M_SEG_SHORT: s[3] = 9; n = (size_t)(s - b) + 11; break;
	case M_TYPE_LONG: put16(t + 24, 4, big); break;
	case M_VALUE_0: put16(t + 30, 0, big); break;
	case M_VALUE_9: put16(t + 30, 9, big); break;
	case M_NOT_42: put16(t + 2, 43, big); break;
	case M_ORDER_IM: t[1] = 'M'; t[0] = 'I'; break;
	case M_COUNT_2: put32(t + 26, 2, big); break;
	case M_ENTRY_PAST_END: put32(t + 4, APP1_LEN - 10 - 6 - 14, big); put16(t + 22, 0x0110, big); break;
	default: break;
	}
	b[n++] = 0xff;
	b[n++] = 0xd9;
	return n;
}

TEST(jpeg_exif_reader_on_hostile_segments)
{
	static const struct {
		enum mangle m;
		const char *what;
		int want;
	} cases[] = {
		{ M_NONE, "good", 6 },
		{ M_IFD_FAR, "IFD offset past the segment", 1 },
		{ M_COUNT_HUGE, "65535 entries, no orientation", 1 },
		{ M_SEG_PAST_END, "segment longer than the file", 1 },
		{ M_SEG_SHORT, "segment too short for a TIFF header", 1 },
		{ M_TYPE_LONG, "orientation as a LONG", 1 },
		{ M_VALUE_0, "orientation 0", 1 },
		{ M_VALUE_9, "orientation 9", 1 },
		{ M_NOT_42, "TIFF magic 43", 1 },
		{ M_ORDER_IM, "byte order IM", 1 },
		{ M_COUNT_2, "orientation count 2", 1 },
		{ M_AFTER_SOS, "EXIF after the first scan", 1 },
		{ M_OTHER_APP1_FIRST, "an XMP APP1 first", 6 },
		{ M_FILL_BYTES, "fill bytes before the marker", 6 },
		{ M_ENTRY_PAST_END, "an entry cut by the segment's end", 1 },
		{ M_NOT_SOI, "no SOI", 1 },
	};
	uint8_t b[256];

	for (size_t i = 0; i < ARRAY_LEN(cases); i++)
		for (int big = 0; big < 2; big++) {
			size_t n = exif_stream(b, cases[i].m, big);
			int o = exif_orientation(b, n);

			CHECKF(o == cases[i].want, "%s (%s): %d, want %d",
			       cases[i].what, big ? "MM" : "II", o,
			       cases[i].want);
			/* every cut of it: in range, no read past the cut (the
			 * copy ends at it, for the sanitizers) */
			for (size_t k = 0; k < n; k++) {
				uint8_t *cut = malloc(k ? k : 1);
				REQUIRE(cut);
				memcpy(cut, b, k);
				o = exif_orientation(cut, k);
				CHECKF(o >= 1 && o <= 8, "%s cut at %zu: %d",
				       cases[i].what, k, o);
				free(cut);
			}
		}
}

/* The frame header's size fields, patched. */
static void set_sof_size(struct bytes b, unsigned w, unsigned h)
{
	for (size_t i = 2; i + 9 < b.n; i++)
		if (b.d[i] == 0xff && b.d[i + 1] == 0xc0) {
			put16(b.d + i + 5, h, 1);
			put16(b.d + i + 7, w, 1);
			return;
		}
}

enum bad {
	B_MISSING, B_DIR, B_EMPTY, B_TEXT, B_ONE, B_TWO, B_THREE, B_CUT20,
	B_CUT_HALF, B_CUT1, B_CUT2, B_GARBAGE, B_ZERO_W, B_WIDE, B_PIXELS,
	B_LYING, B_BIG, B_CMYK, B_FORMAT
};

/* B_BIG's file: B_WIDE's followed by this much of zeros, which a refusal
 * from the frame header must not read (the peak resident size check). */
#define BIG_TAIL (48u << 20)

static int make_bad(enum bad k, const char *path, struct bytes good)
{
	struct bytes c = { malloc(good.n), good.n };
	int rc = -1;

	if (!c.d)
		return -1;
	memcpy(c.d, good.d, good.n);
	switch (k) {
	case B_MISSING: rc = 0; break;
	case B_DIR: rc = mkdir(path, 0700); break;
	case B_EMPTY: rc = write_file(path, "", 0); break;
	case B_TEXT: rc = write_file(path, "hello, world\n", 13); break;
	case B_ONE: rc = write_file(path, c.d, 1); break;
	case B_TWO: rc = write_file(path, c.d, 2); break;
	case B_THREE: rc = write_file(path, c.d, 3); break;
	case B_CUT20: rc = write_file(path, c.d, 20); break;
	case B_CUT_HALF: rc = write_file(path, c.d, c.n / 2); break;
	case B_CUT1: rc = write_file(path, c.d, c.n - 1); break;
	case B_CUT2: rc = write_file(path, c.d, c.n - 2); break;
	case B_GARBAGE:
		/* a Huffman table's counts, made impossible */
		for (size_t i = 2; i + 21 < c.n; i++)
			if (c.d[i] == 0xff && c.d[i + 1] == 0xc4) {
				memset(c.d + i + 5, 0xff, 16);
				break;
			}
		rc = write_file(path, c.d, c.n);
		break;
	case B_ZERO_W: set_sof_size(c, 0, 7); rc = write_file(path, c.d, c.n); break;
	case B_WIDE: set_sof_size(c, 60000, 7); rc = write_file(path, c.d, c.n); break;
	case B_PIXELS: set_sof_size(c, 16384, 8192); rc = write_file(path, c.d, c.n); break;
	case B_LYING: set_sof_size(c, 8000, 8000); rc = write_file(path, c.d, c.n); break;
	case B_BIG:
		/* the zeros by truncate: making them costs no memory */
		set_sof_size(c, 60000, 7);
		rc = write_file(path, c.d, c.n) ||
		     truncate(path, (off_t)(c.n + BIG_TAIL));
		break;
	case B_CMYK: {
		uint8_t px[8 * 8 * 4];
		for (size_t i = 0; i < sizeof px; i++)
			px[i] = (uint8_t)(i * 7);
		struct bytes y = compress(px, 8, 8, TJPF_CMYK, TJSAMP_444, 90, 0);
		rc = y.d ? write_file(path, y.d, y.n) : -1;
		free(y.d);
		break;
	}
	case B_FORMAT: rc = write_file(path, c.d, c.n); break;
	}
	free(c.d);
	return rc;
}

TEST(jpeg_load_bad_files)
{
	static const struct {
		enum bad k;
		const char *what, *says;
		int err;
	} cases[] = {
		{ B_MISSING, "missing", "No such file or directory", ENOENT },
		{ B_DIR, "directory", "is a directory", EISDIR },
		{ B_EMPTY, "empty", "not a PNG or JPEG file (it is empty)", EINVAL },
		{ B_TEXT, "text", "not a PNG or JPEG file (neither", EINVAL },
		{ B_ONE, "1 byte", "truncated JPEG: the file ends inside the signature", EINVAL },
		{ B_TWO, "SOI only", "truncated JPEG: the file ends inside the signature", EINVAL },
		{ B_THREE, "3 bytes", "truncated JPEG", EINVAL },
		{ B_CUT20, "cut in a header", "truncated JPEG", EINVAL },
		{ B_CUT_HALF, "cut in the scan", "truncated JPEG", EINVAL },
		{ B_CUT1, "cut by one byte", "truncated JPEG", EINVAL },
		{ B_CUT2, "no EOI", "truncated JPEG", EINVAL },
		{ B_GARBAGE, "bad Huffman table", "invalid JPEG", EINVAL },
		{ B_ZERO_W, "zero width", "invalid JPEG", EINVAL },
		{ B_WIDE, "60000 wide", "image is 60000x7 pixels, too large (at most 16384x16384)", EFBIG },
		{ B_PIXELS, "over the pixel limit", "too large (at most 67108864 pixels)", EFBIG },
		{ B_LYING, "8000x8000 in a few KB", "8000x8000 pixels cannot be stored in", EINVAL },
		{ B_BIG, "60000 wide, 48 MB", "image is 60000x7 pixels, too large", EFBIG },
		{ B_CMYK, "CMYK", "CMYK JPEG is not supported", EINVAL },
		{ B_FORMAT, "8 bpp target", "8 bpp (palette) is not supported", EINVAL },
	};
	char *dir = tmp_dir();
	canvas_format f, pal = { 8, { 0, 8 }, { 0, 8 }, { 0, 8 } };
	struct bytes good = noise_jpeg(61, 37, 9, TJSAMP_420);

	REQUIRE(dir && good.d && good.n > 1000);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		static memfb dummy;
		char path[512], err[256] = "";
		memfb *fb = &dummy; /* must be reset to NULL */
		struct rusage before, after;

		snprintf(path, sizeof path, "%s/case%zu.jpg", dir, i);
		CHECKF(make_bad(cases[i].k, path, good) == 0, "%s: setup",
		       cases[i].what);
		REQUIRE(getrusage(RUSAGE_SELF, &before) == 0);
		errno = 0;
		int rc = image_load(path, cases[i].k == B_FORMAT ? &pal : &f,
				    &fb, err, sizeof err);
		int e = errno;
		REQUIRE(getrusage(RUSAGE_SELF, &after) == 0);
		CHECKF(rc == -1 && fb == NULL, "%s: loaded", cases[i].what);
		CHECKF(strstr(err, cases[i].says) != NULL,
		       "%s: \"%s\" does not say \"%s\"", cases[i].what, err,
		       cases[i].says);
		CHECKF(strstr(err, path) == err, "%s: \"%s\" does not start "
		       "with the path", cases[i].what, err);
		CHECKF(!strchr(err, '\n'), "%s: not one line", cases[i].what);
		CHECKF(e == cases[i].err, "%s: errno %d (%s), want %d",
		       cases[i].what, e, strerror(e), cases[i].err);
		/* refused before the pixels cost memory */
		CHECKF(after.ru_maxrss - before.ru_maxrss < 16 * 1024,
		       "%s: peak resident size grew by %ld KB", cases[i].what,
		       after.ru_maxrss - before.ru_maxrss);
		fb = &dummy;
		CHECK(image_load(path, cases[i].k == B_FORMAT ? &pal : &f, &fb,
				 NULL, 0) == -1 && !fb);
	}
	free(good.d);
	rm_dir(dir);
}

/* The signature decides, not the name; a FIFO is refused at once. */
TEST(jpeg_format_by_content)
{
	char *dir = tmp_dir();
	char jpg_as_png[512], png_as_jpg[512], fifo[512], err[256];
	canvas_format f;
	memfb *a = NULL, *b = NULL;
	struct bytes j = noise_jpeg(9, 5, 4, TJSAMP_422);

	REQUIRE(dir && j.d);
	REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
	snprintf(jpg_as_png, sizeof jpg_as_png, "%s/photo.png", dir);
	snprintf(png_as_jpg, sizeof png_as_jpg, "%s/sky.jpg", dir);
	snprintf(fifo, sizeof fifo, "%s/fifo.jpg", dir);
	REQUIRE(write_file(jpg_as_png, j.d, j.n) == 0);
	REQUIRE(image_load(jpg_as_png, &f, &a, err, sizeof err) == 0);
	CHECK(a->cv.width == 9 && a->cv.height == 5);
	REQUIRE(image_save_png(&a->cv, png_as_jpg, err, sizeof err) == 0);
	REQUIRE(image_load(png_as_jpg, &f, &b, err, sizeof err) == 0);
	for (int y = 0; y < 5; y++)
		for (int x = 0; x < 9; x++)
			CHECK(canvas_get(&a->cv, x, y) == canvas_get(&b->cv, x, y));
	memfb_free(a);
	memfb_free(b);
	REQUIRE(mkfifo(fifo, 0600) == 0);
	CHECK(image_load(fifo, &f, &a, err, sizeof err) == -1 && !a);
	CHECK(strstr(err, "not a regular file") != NULL);
	free(j.d);
	rm_dir(dir);
}

/* Colours come out as they went in (no channel swapped), in every
 * format as its own packing of the same pixels; grey and progressive
 * files load too. */
TEST(jpeg_colours_formats_and_kinds)
{
	static const char *const names[] = { "xrgb8888", "xbgr8888", "rgbx8888",
					     "bgrx8888", "rgb888", "bgr888",
					     "rgb565", "bgr565" };
	static const uint8_t quad[4][3] = { { 220, 20, 30 }, { 10, 200, 40 },
					    { 30, 40, 210 }, { 250, 250, 250 } };
	static const struct { int samp, flags; const char *what; } kinds[] = {
		{ TJSAMP_444, 0, "4:4:4" }, { TJSAMP_420, TJFLAG_PROGRESSIVE,
					      "progressive 4:2:0" },
		{ TJSAMP_GRAY, 0, "grey" },
	};
	uint8_t px[32 * 16 * 3];
	char *dir = tmp_dir();
	char path[512], err[256];
	canvas_format f;

	REQUIRE(dir);
	for (int y = 0; y < 16; y++)
		for (int x = 0; x < 32; x++)
			memcpy(px + (y * 32 + x) * 3, quad[x / 16 + 2 * (y / 8 % 2)], 3);
	for (size_t k = 0; k < ARRAY_LEN(kinds); k++) {
		struct bytes j = compress(px, 32, 16, TJPF_RGB, kinds[k].samp, 100,
					  kinds[k].flags);
		memfb *ref = NULL;

		REQUIRE(j.d);
		snprintf(path, sizeof path, "%s/k%zu.jpg", dir, k);
		REQUIRE(write_file(path, j.d, j.n) == 0);
		free(j.d);
		REQUIRE(canvas_format_by_name("xrgb8888", &f) == 0);
		REQUIRE(image_load(path, &f, &ref, err, sizeof err) == 0);
		for (int q = 0; q < 4; q++) {
			canvas_rgb c = canvas_get(&ref->cv, 16 * (q % 2) + 8,
						  8 * (q / 2) + 4);
			int r = (int)(c >> 16), g = (int)(c >> 8 & 0xff), b = (int)(c & 0xff);
			int grey = kinds[k].samp == TJSAMP_GRAY;
			int wr = quad[q][0], wg = quad[q][1], wb = quad[q][2];

			if (grey) /* BT.601 luma, as libjpeg makes it */
				wr = wg = wb = (299 * wr + 587 * wg + 114 * wb + 500) / 1000;
			CHECKF(abs(r - wr) <= 4 && abs(g - wg) <= 4 &&
			       abs(b - wb) <= 4,
			       "%s quadrant %d: %d %d %d, want %d %d %d",
			       kinds[k].what, q, r, g, b, wr, wg, wb);
		}
		for (size_t n = 1; n < ARRAY_LEN(names); n++) {
			memfb *fb = NULL;
			int bad = 0;

			REQUIRE(canvas_format_by_name(names[n], &f) == 0);
			REQUIRE(image_load(path, &f, &fb, err, sizeof err) == 0);
			for (int y = 0; y < 16; y++)
				for (int x = 0; x < 32; x++)
					bad += canvas_get_native(&fb->cv, x, y) !=
					       canvas_pack(&f, canvas_get(&ref->cv, x, y));
			CHECKF(!bad, "%s as %s: %d pixels differ", kinds[k].what,
			       names[n], bad);
			CHECK(memfb_guard_ok(fb));
			memfb_free(fb);
		}
		memfb_free(ref);
	}
	rm_dir(dir);
}

/* image_load_fitted: no size is image_load's picture; a size gets the
 * picture fitted, turned first (a 13x7 picture shown 7x13 covers a 7x13
 * screen exactly: a copy). */
TEST(jpeg_load_fitted_turns_then_fits)
{
	char *dir = tmp_dir();
	char path[512], err[256];
	canvas_format f;
	uint8_t seg[APP1_LEN];
	memfb *own = NULL, *fit = NULL, *wide = NULL;
	struct bytes j = noise_jpeg(13, 7, 11, TJSAMP_444);

	REQUIRE(dir && j.d);
	REQUIRE(canvas_format_by_name("rgb565", &f) == 0);
	exif_segment(seg, 8, 0);
	struct bytes e = insert_after_soi(j, seg, sizeof seg);
	REQUIRE(e.d);
	snprintf(path, sizeof path, "%s/turned.jpg", dir);
	REQUIRE(write_file(path, e.d, e.n) == 0);
	REQUIRE(image_load_fitted(path, &f, 0, 0, IMAGE_FIT_STRETCH, &own, err,
				  sizeof err) == 0);
	CHECK(own->cv.width == 7 && own->cv.height == 13);
	REQUIRE(image_load_fitted(path, &f, 7, 13, IMAGE_FIT_COVER, &fit, err,
				  sizeof err) == 0);
	for (int y = 0; y < 13; y++)
		for (int x = 0; x < 7; x++)
			CHECK(canvas_get_native(&fit->cv, x, y) ==
			      canvas_get_native(&own->cv, x, y));
	REQUIRE(image_load_fitted(path, &f, 31, 9, IMAGE_FIT_CONTAIN, &wide,
				  err, sizeof err) == 0);
	CHECK(wide->cv.width == 31 && wide->cv.height == 9);
	CHECK(canvas_get(&wide->cv, 0, 4) == 0 && canvas_get(&wide->cv, 30, 4) == 0);
	memfb_free(wide);
	CHECK(image_load_fitted(dir, &f, 31, 9, IMAGE_FIT_CONTAIN, &wide, err,
				sizeof err) == -1 && !wide);
	memfb_free(own);
	memfb_free(fit);
	free(e.d);
	free(j.d);
	rm_dir(dir);
}
