/*
 * image.c - PNG load and atomic save through libpng.
 *
 * libpng reports errors by longjmp.  Every object that must be released
 * after a longjmp lives in a context struct owned by the caller of the
 * function that calls setjmp, so no local of the setjmp frame is read after
 * the jump (C11 7.13.2.1 leaves such locals indeterminate) and no volatile
 * juggling is needed: the inner function just returns -1 and the outer one
 * cleans up whatever the context holds.
 */
#include "pixels/image.h"
#include "base/err.h"
#include "base/file.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <png.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PNG_SIG_LEN 8

/*
 * Limits on what a PNG may cost before it is refused (README.md, "Limits").
 * Pixels: at most IMAGE_MAX_PIXELS, and no more than the file could hold,
 * since deflate never expands data by more than DEFLATE_MAX_RATIO: a few
 * bytes that declare a huge image are refused before the canvas exists.
 * Ancillary chunks: see skip_ancillary.
 */
#define DEFLATE_MAX_RATIO 1032u

/*
 * libpng keeps text, profiles, suggested palettes and the like in memory,
 * allocating what the chunk's header declares (2 GB for a 50-byte file)
 * and only warning when that is over its limit.  The loader uses none of
 * them (samples are taken as stored), so they are skipped unread, without
 * an allocation; only IHDR, PLTE, tRNS, IDAT and IEND are decoded.
 */
static void skip_ancillary(png_structp png)
{
	static const png_byte unused[] = "bKGD\0cHRM\0eXIf\0gAMA\0hIST\0iCCP\0"
					 "iTXt\0oFFs\0pCAL\0pHYs\0sBIT\0sCAL\0"
					 "sPLT\0sRGB\0tEXt\0tIME\0zTXt";

	png_set_keep_unknown_chunks(png, PNG_HANDLE_CHUNK_NEVER, NULL, 0);
	png_set_keep_unknown_chunks(png, PNG_HANDLE_CHUNK_NEVER, unused,
				    (int)(sizeof unused / 5));
}

/* Error state shared by the libpng callbacks of one load or save. */
struct png_msgs {
	const char *path;
	char msg[256];	/* set by our I/O callbacks, or from libpng's error */
	char warn[160]; /* libpng's latest warning: the detail of its error */
	int err_no;	/* errno for the caller */
};

static void set_msg(struct png_msgs *m, int err_no, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void set_msg(struct png_msgs *m, int err_no, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	err_vset(m->msg, sizeof m->msg, fmt, ap);
	va_end(ap);
	m->err_no = err_no;
}

static void on_png_error(png_structp png, png_const_charp what)
{
	struct png_msgs *m = png_get_error_ptr(png);

	/* An I/O callback has already said what happened, in plain words. */
	if (!m->msg[0]) {
		if (strstr(what, "memory"))
			set_msg(m, ENOMEM, "%s: out of memory (libpng: %s)",
				m->path, what);
		else if (m->warn[0])
			set_msg(m, EINVAL, "%s: invalid PNG: %s (%s)",
				m->path, what, m->warn);
		else
			set_msg(m, EINVAL, "%s: invalid PNG: %s", m->path,
				what);
	}
	png_longjmp(png, 1);
}

static void on_png_warning(png_structp png, png_const_charp what)
{
	struct png_msgs *m = png_get_error_ptr(png);

	snprintf(m->warn, sizeof m->warn, "%s", what);
}

/* The message for a failed read or write; errno is read once, first. */
static void set_io_msg(struct png_msgs *m, const char *doing)
{
	int e = errno ? errno : EIO;

	set_msg(m, e, "%s: %s error: %s", m->path, doing, strerror(e));
}

/* ------------------------------------------------------------------ load */

struct load {
	struct png_msgs m;
	const canvas_format *f;
	FILE *fp;
	png_structp png;
	png_infop info;
	uint8_t *buf;	 /* decoded 8-bit RGB or RGBA: one row or all rows */
	png_bytep *rows; /* row pointers into buf, interlaced images only */
	memfb *fb;
	uint64_t file_size;
};

static void load_read(png_structp png, png_bytep data, size_t len)
{
	struct load *L = png_get_io_ptr(png);

	if (fread(data, 1, len, L->fp) == len)
		return;
	if (ferror(L->fp))
		set_io_msg(&L->m, "read");
	else
		set_msg(&L->m, EINVAL,
			"%s: truncated PNG: the file ends before the image "
			"is complete",
			L->m.path);
	png_error(png, "read failed");
}

/* One decoded row (3 or 4 bytes a pixel) into row y of the canvas. */
static void load_row(struct load *L, const uint8_t *src, int channels, int y)
{
	canvas *cv = &L->fb->cv;

	for (int x = 0; x < cv->width; x++, src += channels) {
		unsigned r = src[0], g = src[1], b = src[2];
		if (channels == 4) {
			unsigned a = src[3];
			r = (r * a + 127u) / 255u;
			g = (g * a + 127u) / 255u;
			b = (b * a + 127u) / 255u;
		}
		canvas_put(cv, x, y, (canvas_rgb)(r << 16 | g << 8 | b));
	}
}

/*
 * Refuses an image of more than IMAGE_MAX_PIXELS, or one whose filtered rows
 * (one filter byte a row, and a row per Adam7 pass at most twice the rows)
 * could not come out of a file this small.  Called after png_read_info,
 * before any transform, so the row size is the file's own.
 */
static int check_size(struct load *L, png_uint_32 w, png_uint_32 h)
{
	uint64_t raw = (uint64_t)h * (png_get_rowbytes(L->png, L->info) + 2);

	if ((uint64_t)w * h > IMAGE_MAX_PIXELS) {
		set_msg(&L->m, EFBIG,
			"%s: image is %lux%lu pixels, too large (at most %lu "
			"pixels)",
			L->m.path, (unsigned long)w, (unsigned long)h,
			(unsigned long)IMAGE_MAX_PIXELS);
		return -1;
	}
	if (raw > L->file_size * DEFLATE_MAX_RATIO) {
		set_msg(&L->m, EINVAL,
			"%s: truncated PNG: %lux%lu pixels cannot be stored in "
			"%llu bytes",
			L->m.path, (unsigned long)w, (unsigned long)h,
			(unsigned long long)L->file_size);
		return -1;
	}
	return 0;
}

static int load_inner(struct load *L)
{
	png_uint_32 w, h;
	int depth, ctype, passes, channels;
	size_t rowbytes;

	if (setjmp(png_jmpbuf(L->png)))
		return -1;
	png_set_read_fn(L->png, L, load_read);
	png_set_sig_bytes(L->png, PNG_SIG_LEN);
	png_read_info(L->png, L->info);
	png_get_IHDR(L->png, L->info, &w, &h, &depth, &ctype, NULL, NULL,
		     NULL);
	if (w > MEMFB_MAX_SIDE || h > MEMFB_MAX_SIDE) {
		set_msg(&L->m, EFBIG,
			"%s: image is %lux%lu pixels, too large (at most "
			"%dx%d)",
			L->m.path, (unsigned long)w, (unsigned long)h,
			MEMFB_MAX_SIDE, MEMFB_MAX_SIDE);
		return -1;
	}
	if (check_size(L, w, h) != 0)
		return -1;

	/* Everything becomes 8-bit RGB, plus alpha if the file has any. */
	if (ctype == PNG_COLOR_TYPE_PALETTE)
		png_set_palette_to_rgb(L->png);
	if (ctype == PNG_COLOR_TYPE_GRAY && depth < 8)
		png_set_expand_gray_1_2_4_to_8(L->png);
	if (png_get_valid(L->png, L->info, PNG_INFO_tRNS))
		png_set_tRNS_to_alpha(L->png);
	if (depth == 16)
		png_set_scale_16(L->png);
	if (ctype == PNG_COLOR_TYPE_GRAY || ctype == PNG_COLOR_TYPE_GRAY_ALPHA)
		png_set_gray_to_rgb(L->png);
	passes = png_set_interlace_handling(L->png);
	png_read_update_info(L->png, L->info);
	channels = png_get_channels(L->png, L->info);
	rowbytes = png_get_rowbytes(L->png, L->info);
	if ((channels != 3 && channels != 4) ||
	    rowbytes != (size_t)w * (size_t)channels) {
		set_msg(&L->m, EINVAL,
			"%s: PNG decodes to %d channels, %zu bytes a row; "
			"expected 8-bit RGB or RGBA",
			L->m.path, channels, rowbytes);
		return -1;
	}

	L->fb = memfb_new((int)w, (int)h, L->f, 0);
	if (!L->fb) {
		set_msg(&L->m, errno, "%s: cannot make a %lux%lu canvas: %s",
			L->m.path, (unsigned long)w, (unsigned long)h,
			strerror(errno));
		return -1;
	}
	if (passes > 1) {
		/* Interlaced passes revisit rows: decode the whole image. */
		L->buf = malloc(rowbytes * h);
		L->rows = malloc(sizeof(*L->rows) * h);
		if (!L->buf || !L->rows) {
			set_msg(&L->m, ENOMEM, "%s: out of memory", L->m.path);
			return -1;
		}
		for (png_uint_32 y = 0; y < h; y++)
			L->rows[y] = L->buf + rowbytes * y;
		png_read_image(L->png, L->rows);
		for (png_uint_32 y = 0; y < h; y++)
			load_row(L, L->rows[y], channels, (int)y);
	} else {
		L->buf = malloc(rowbytes);
		if (!L->buf) {
			set_msg(&L->m, ENOMEM, "%s: out of memory", L->m.path);
			return -1;
		}
		for (png_uint_32 y = 0; y < h; y++) {
			png_read_row(L->png, L->buf, NULL);
			load_row(L, L->buf, channels, (int)y);
		}
	}
	/* Also checks the CRCs up to IEND, so a cut file is never "fine". */
	png_read_end(L->png, NULL);
	return 0;
}

/*
 * Opens L->m.path for reading into L->fp, a regular file whose first bytes
 * are a PNG signature, and notes its size.  Returns 0, or -1 with the
 * message set and nothing left open.
 */
static int open_png(struct load *L)
{
	const char *path = L->m.path;
	uint8_t sig[PNG_SIG_LEN];
	size_t got;
	int fd;

	fd = file_open_regular(path, &L->file_size, L->m.msg, sizeof L->m.msg);
	if (fd < 0) {
		L->m.err_no = errno;
		return -1;
	}
	L->fp = fdopen(fd, "rb");
	if (!L->fp) {
		set_msg(&L->m, errno, "%s: %s", path, strerror(errno));
		goto close_fd;
	}
	got = fread(sig, 1, sizeof sig, L->fp);
	if (got < sizeof sig && ferror(L->fp))
		set_io_msg(&L->m, "read");
	else if (got == 0)
		set_msg(&L->m, EINVAL, "%s: not a PNG file (it is empty)", path);
	else if (got < sizeof sig && png_sig_cmp(sig, 0, got) == 0)
		set_msg(&L->m, EINVAL,
			"%s: truncated PNG: the file ends inside the signature",
			path);
	else if (got < sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0)
		set_msg(&L->m, EINVAL,
			"%s: not a PNG file (no PNG signature at its start)",
			path);
	else
		return 0;
	fclose(L->fp);
	L->fp = NULL;
	return -1;
close_fd:
	close(fd);
	return -1;
}

int image_load_png(const char *path, const canvas_format *f, memfb **out,
		   char *err, size_t errlen)
{
	struct load L;
	char why[200];
	int rc = -1;

	memset(&L, 0, sizeof L);
	L.m.path = path;
	L.f = f;
	if (out)
		*out = NULL;
	if (!path || !path[0] || !f || !out) {
		set_msg(&L.m, EINVAL, "image_load_png: missing argument");
		goto fail;
	}
	if (canvas_format_check(f, why, sizeof why) != 0) {
		set_msg(&L.m, EINVAL, "%s: %s", path, why);
		goto fail;
	}
	if (open_png(&L) != 0)
		goto fail;

	L.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &L.m,
				       on_png_error, on_png_warning);
	if (!L.png) {
		set_msg(&L.m, ENOMEM, "%s: out of memory", path);
		goto close_file;
	}
	L.info = png_create_info_struct(L.png);
	if (!L.info) {
		set_msg(&L.m, ENOMEM, "%s: out of memory", path);
		goto destroy_png;
	}
	skip_ancillary(L.png);
	if (load_inner(&L) != 0)
		goto destroy_png;
	*out = L.fb;
	L.fb = NULL;
	rc = 0;
destroy_png:
	free(L.rows);
	free(L.buf);
	memfb_free(L.fb);
	png_destroy_read_struct(&L.png, L.info ? &L.info : NULL, NULL);
close_file:
	fclose(L.fp);
fail:
	if (rc != 0) {
		err_set(err, errlen, "%s", L.m.msg);
		errno = L.m.err_no ? L.m.err_no : EINVAL;
	}
	return rc;
}

/* ------------------------------------------------------------------ save */

struct save {
	struct png_msgs m;
	const canvas *c;
	FILE *fp;
	png_structp png;
	png_infop info;
	uint8_t *row;
};

static void save_write(png_structp png, png_bytep data, size_t len)
{
	struct save *S = png_get_io_ptr(png);

	if (fwrite(data, 1, len, S->fp) == len)
		return;
	set_io_msg(&S->m, "write");
	png_error(png, "write failed");
}

static void save_flush(png_structp png)
{
	struct save *S = png_get_io_ptr(png);

	if (fflush(S->fp) == 0)
		return;
	set_io_msg(&S->m, "write");
	png_error(png, "flush failed");
}

static int save_inner(struct save *S)
{
	const canvas *c = S->c;

	if (setjmp(png_jmpbuf(S->png)))
		return -1;
	png_set_write_fn(S->png, S, save_write, save_flush);
	png_set_IHDR(S->png, S->info, (png_uint_32)c->width,
		     (png_uint_32)c->height, 8, PNG_COLOR_TYPE_RGB,
		     PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
		     PNG_FILTER_TYPE_DEFAULT);
	png_write_info(S->png, S->info);
	for (int y = 0; y < c->height; y++) {
		uint8_t *d = S->row;
		for (int x = 0; x < c->width; x++) {
			canvas_rgb rgb = canvas_get(c, x, y);
			*d++ = (uint8_t)(rgb >> 16);
			*d++ = (uint8_t)(rgb >> 8);
			*d++ = (uint8_t)rgb;
		}
		png_write_row(S->png, S->row);
	}
	png_write_end(S->png, S->info);
	return 0;
}

int image_save_png(const canvas *c, const char *path, char *err,
		   size_t errlen)
{
	struct save S;
	char why[200];
	char *tmp = NULL;
	int fd, rc = -1;

	memset(&S, 0, sizeof S);
	S.m.path = path;
	S.c = c;
	if (!c || !path || !path[0]) {
		set_msg(&S.m, EINVAL, "image_save_png: missing argument");
		goto fail;
	}
	if (c->width <= 0 || c->height <= 0 || !c->pixels) {
		set_msg(&S.m, EINVAL, "%s: cannot save a %dx%d image", path,
			c->width, c->height);
		goto fail;
	}
	if (canvas_format_check(&c->fmt, why, sizeof why) != 0) {
		set_msg(&S.m, EINVAL, "%s: %s", path, why);
		goto fail;
	}
	S.row = malloc((size_t)c->width * 3);
	if (!S.row) {
		set_msg(&S.m, ENOMEM, "%s: out of memory", path);
		goto fail;
	}
	file_remove_stale_temps(path);
	fd = file_open_temp(path, 0666, &tmp);
	if (fd < 0) {
		set_msg(&S.m, errno, "%s: cannot create a temporary file: %s",
			path, strerror(errno));
		goto free_row;
	}
	S.fp = fdopen(fd, "wb");
	if (!S.fp) {
		set_msg(&S.m, errno, "%s: %s", path, strerror(errno));
		close(fd);
		goto remove_temp;
	}
	S.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &S.m,
					on_png_error, on_png_warning);
	if (!S.png) {
		set_msg(&S.m, ENOMEM, "%s: out of memory", path);
		goto close_file;
	}
	S.info = png_create_info_struct(S.png);
	if (!S.info) {
		set_msg(&S.m, ENOMEM, "%s: out of memory", path);
		goto destroy_png;
	}
	if (save_inner(&S) != 0)
		goto destroy_png;
	png_destroy_write_struct(&S.png, &S.info);
	if (fflush(S.fp) != 0 || ferror(S.fp) || fsync(fileno(S.fp)) != 0) {
		set_io_msg(&S.m, "write");
		goto close_file;
	}
	if (fclose(S.fp) != 0) {
		S.fp = NULL;
		set_io_msg(&S.m, "write");
		goto remove_temp;
	}
	S.fp = NULL;
	if (rename(tmp, path) != 0) {
		set_msg(&S.m, errno, "%s: cannot replace it: %s", path,
			strerror(errno));
		goto remove_temp;
	}
	file_sync_dir_of(path);
	rc = 0;
	goto free_tmp;
destroy_png:
	png_destroy_write_struct(&S.png, S.info ? &S.info : NULL);
close_file:
	fclose(S.fp);
remove_temp:
	unlink(tmp);
free_tmp:
	free(tmp);
free_row:
	free(S.row);
fail:
	if (rc != 0) {
		err_set(err, errlen, "%s", S.m.msg);
		errno = S.m.err_no ? S.m.err_no : EIO;
	}
	return rc;
}
