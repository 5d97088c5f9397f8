/*
 * image_jpeg.c - JPEG load through libjpeg-turbo's TurboJPEG API, turned
 * as its EXIF orientation says (pixels/exif.h).
 *
 * The file is read into memory (TurboJPEG decodes from a buffer), its
 * first JPEG_HEAD bytes first: the limits below refuse a hostile file
 * from its frame header there, before the rest of it, or its pixels,
 * cost memory or time.  Warnings are errors (TJFLAG_STOPONWARNING):
 * libjpeg would otherwise make up grey pixels for a file that ends early
 * or has corrupt data, and a cut file must never look fine.
 */
#include "pixels/image.h"
#include "base/err.h"
#include "base/file.h"
#include "pixels/exif.h"

#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <turbojpeg.h>
#include <unistd.h>

/*
 * Limits on what a JPEG may cost (README.md, "Limits").  Pixels: at most
 * IMAGE_MAX_PIXELS, and at most JPEG_MAX_RATIO a byte of the file.  The
 * Huffman coding every JPEG encoder writes spends at least one bit on each
 * 8x8 block of a scan (a DC code; a sequential scan also an end-of-block
 * code), so no complete Huffman-coded JPEG holds more than 512 pixels a
 * byte; only an arithmetic-coded picture of one flat colour could, and it
 * is refused.  The file: at most JPEG_MAX_FILE bytes, four a pixel of the
 * largest picture, more than a JPEG of its noise at the best quality.
 */
#define JPEG_MAX_RATIO 1024u
#define JPEG_MAX_FILE (4ull * IMAGE_MAX_PIXELS)
/* What is read before the frame header is looked for: an EXIF segment is
 * at most 64 KiB, so a camera's frame header comes within it; a file whose
 * header lies further on (a large ICC profile first) is read whole and
 * checked then. */
#define JPEG_HEAD (128u * 1024u)

/* A load's state: what the cleanup at the end of image_load_jpeg frees. */
struct jload {
	const char *path;
	const canvas_format *f;
	char msg[256];
	int err_no;
	int fd;
	uint8_t *file; /* the file, its first got bytes read */
	size_t size, got;
	tjhandle tj;
	uint8_t *rgb; /* the decoded picture, as stored: 3 bytes a pixel */
	memfb *fb;
};

static int fail(struct jload *L, int err_no, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static int fail(struct jload *L, int err_no, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	err_vset(L->msg, sizeof L->msg, fmt, ap);
	va_end(ap);
	L->err_no = err_no;
	return -1;
}

/* Reads L->file up to byte n. */
static int read_upto(struct jload *L, size_t n)
{
	while (L->got < n) {
		ssize_t k = read(L->fd, L->file + L->got, n - L->got);

		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0) {
			int e = k < 0 ? errno : EIO;
			return fail(L, e, "%s: read error: %s", L->path,
				    strerror(e));
		}
		L->got += (size_t)k;
	}
	return 0;
}

/* Opens the regular file L->path (L->fd) and reads its first bytes. */
static int read_head(struct jload *L)
{
	uint64_t size;

	L->fd = file_open_regular(L->path, &size, L->msg, sizeof L->msg);
	if (L->fd < 0) {
		L->err_no = errno;
		return -1;
	}
	if (size > JPEG_MAX_FILE)
		return fail(L, EFBIG, "%s: file is %llu bytes, too large for "
				      "a JPEG (at most %llu)",
			    L->path, (unsigned long long)size, JPEG_MAX_FILE);
	L->size = (size_t)size;
	L->file = malloc(L->size < JPEG_HEAD ? (L->size ? L->size : 1)
					     : JPEG_HEAD);
	if (!L->file)
		return fail(L, ENOMEM, "%s: out of memory", L->path);
	return read_upto(L, L->size < JPEG_HEAD ? L->size : JPEG_HEAD);
}

/* The rest of the file, after the head (read_head). */
static int read_rest(struct jload *L)
{
	uint8_t *all;

	if (L->got == L->size)
		return 0;
	all = realloc(L->file, L->size);
	if (!all)
		return fail(L, ENOMEM, "%s: out of memory", L->path);
	L->file = all;
	return read_upto(L, L->size);
}

/* Refuses a file that does not start as a JPEG does (SOI, a marker),
 * from its head. */
static int check_signature(struct jload *L)
{
	static const uint8_t sig[3] = { 0xff, 0xd8, 0xff };

	if (L->size == 0)
		return fail(L, EINVAL, "%s: not a JPEG file (it is empty)",
			    L->path);
	if (L->size < sizeof sig && !memcmp(L->file, sig, L->size))
		return fail(L, EINVAL,
			    "%s: truncated JPEG: the file ends inside the "
			    "signature",
			    L->path);
	if (L->size < sizeof sig || memcmp(L->file, sig, sizeof sig))
		return fail(L, EINVAL,
			    "%s: not a JPEG file (no JPEG signature at its "
			    "start)",
			    L->path);
	return 0;
}

/* The message for a cut file: libjpeg's words for it depend on where the
 * cut is (in a table, in the frame header, in a scan), so a file that does
 * not end with the end-of-image marker is called cut whatever they are. */
static int cut_file(struct jload *L)
{
	return L->size < 2 || L->file[L->size - 2] != 0xff ||
	       L->file[L->size - 1] != 0xd9;
}

/* The message for a failed TurboJPEG call: libjpeg's own words. */
static int tj_fail(struct jload *L)
{
	const char *why = tjGetErrorStr2(L->tj);

	if (strstr(why, "Premature end") || cut_file(L))
		return fail(L, EINVAL,
			    "%s: truncated JPEG: the file ends before the "
			    "image is complete",
			    L->path);
	return fail(L, EINVAL, "%s: invalid JPEG: %s", L->path, why);
}

/* Refuses a picture over the limits above. */
static int check_size(struct jload *L, int w, int h)
{
	uint64_t px = (uint64_t)w * (uint64_t)h;

	if (w > MEMFB_MAX_SIDE || h > MEMFB_MAX_SIDE)
		return fail(L, EFBIG,
			    "%s: image is %dx%d pixels, too large (at most "
			    "%dx%d)",
			    L->path, w, h, MEMFB_MAX_SIDE, MEMFB_MAX_SIDE);
	if (px > IMAGE_MAX_PIXELS)
		return fail(L, EFBIG,
			    "%s: image is %dx%d pixels, too large (at most "
			    "%lu pixels)",
			    L->path, w, h, (unsigned long)IMAGE_MAX_PIXELS);
	if (px > (uint64_t)L->size * JPEG_MAX_RATIO)
		return fail(L, EINVAL,
			    "%s: truncated JPEG: %dx%d pixels cannot be stored "
			    "in %zu bytes",
			    L->path, w, h, L->size);
	return 0;
}

/* A frame header within the head over the limits is refused before the
 * rest is read; one not found there is looked for again in decode. */
static int check_head(struct jload *L)
{
	int w = 0, h = 0, subsamp, space;

	L->tj = tjInitDecompress();
	if (!L->tj)
		return fail(L, ENOMEM, "%s: out of memory", L->path);
	if (L->got < L->size &&
	    tjDecompressHeader3(L->tj, L->file, (unsigned long)L->got, &w, &h,
				&subsamp, &space) == 0 &&
	    w >= 1 && h >= 1)
		return check_size(L, w, h);
	return 0;
}

/* Decodes L->file and puts its pixels, turned, into a new L->fb. */
static int decode(struct jload *L)
{
	int w = 0, h = 0, subsamp, space, o;
	const uint8_t *p;

	/* A file of tables only succeeds and leaves the size unset. */
	if (tjDecompressHeader3(L->tj, L->file, (unsigned long)L->size, &w, &h,
				&subsamp, &space) < 0)
		return tj_fail(L);
	if ((w < 1 || h < 1) && cut_file(L))
		return fail(L, EINVAL,
			    "%s: truncated JPEG: the file ends before the "
			    "image is complete",
			    L->path);
	if (w < 1 || h < 1)
		return fail(L, EINVAL,
			    "%s: invalid JPEG: no frame header before the end",
			    L->path);
	if (check_size(L, w, h) < 0)
		return -1;
	if (space == TJCS_CMYK || space == TJCS_YCCK)
		return fail(L, EINVAL,
			    "%s: CMYK JPEG is not supported (RGB, YCbCr or "
			    "grey only)",
			    L->path);
	L->rgb = malloc((size_t)w * (size_t)h * 3);
	if (!L->rgb)
		return fail(L, ENOMEM, "%s: out of memory", L->path);
	if (tjDecompress2(L->tj, L->file, (unsigned long)L->size, L->rgb, w,
			  0, h, TJPF_RGB,
			  TJFLAG_STOPONWARNING | TJFLAG_LIMITSCANS) < 0)
		return tj_fail(L);

	o = exif_orientation(L->file, L->size);
	L->fb = exif_swaps_sides(o) ? memfb_new(h, w, L->f, 0)
				    : memfb_new(w, h, L->f, 0);
	if (!L->fb)
		return fail(L, errno, "%s: cannot make a %dx%d canvas: %s",
			    L->path, w, h, strerror(errno));
	p = L->rgb;
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++, p += 3) {
			int dx, dy;

			exif_place(o, w, h, x, y, &dx, &dy);
			canvas_put(&L->fb->cv, dx, dy,
				   (canvas_rgb)(p[0] << 16 | p[1] << 8 | p[2]));
		}
	return 0;
}

int image_load_jpeg(const char *path, const canvas_format *f, memfb **out,
		    char *err, size_t errlen)
{
	struct jload L;
	char why[200];
	int rc = -1;

	memset(&L, 0, sizeof L);
	L.path = path;
	L.f = f;
	if (out)
		*out = NULL;
	if (!path || !path[0] || !f || !out) {
		fail(&L, EINVAL, "image_load_jpeg: missing argument");
		goto fail;
	}
	if (canvas_format_check(f, why, sizeof why) != 0) {
		fail(&L, EINVAL, "%s: %s", path, why);
		goto fail;
	}
	L.fd = -1;
	if (read_head(&L) != 0 || check_signature(&L) != 0 ||
	    check_head(&L) != 0 || read_rest(&L) != 0)
		goto free_decoded;
	close(L.fd);
	L.fd = -1;
	if (decode(&L) != 0)
		goto free_decoded;
	*out = L.fb;
	L.fb = NULL;
	rc = 0;
free_decoded:
	memfb_free(L.fb);
	free(L.rgb);
	if (L.tj)
		tjDestroy(L.tj);
	if (L.fd >= 0)
		close(L.fd);
	free(L.file);
fail:
	if (rc != 0) {
		err_set(err, errlen, "%s", L.msg);
		errno = L.err_no ? L.err_no : EINVAL;
	}
	return rc;
}
