/*
 * image_load.c - a picture file of either format, by its first byte, and
 * fitted to a screen.
 */
#include "pixels/image.h"
#include "base/err.h"
#include "base/file.h"

#include <errno.h>
#include <stdint.h>
#include <string.h>
#include <unistd.h>

/* The first byte of each signature: PNG's 0x89 'P' 'N' 'G' ..., JPEG's
 * start-of-image marker 0xff 0xd8.  Each loader checks the rest. */
#define PNG_FIRST 0x89
#define JPEG_FIRST 0xff

int image_load(const char *path, const canvas_format *f, memfb **out,
	       char *err, size_t errlen)
{
	uint8_t first;
	uint64_t size;
	ssize_t got;
	int fd, e;

	if (out)
		*out = NULL;
	if (!path || !path[0] || !f || !out) {
		errno = EINVAL;
		return err_set(err, errlen, "image_load: missing argument");
	}
	fd = file_open_regular(path, &size, err, errlen);
	if (fd < 0)
		return -1;
	do
		got = read(fd, &first, 1);
	while (got < 0 && errno == EINTR);
	e = errno;
	close(fd);
	if (got < 0) {
		errno = e;
		return err_set(err, errlen, "%s: read error: %s", path,
			       strerror(e));
	}
	if (got == 1 && first == PNG_FIRST)
		return image_load_png(path, f, out, err, errlen);
	if (got == 1 && first == JPEG_FIRST)
		return image_load_jpeg(path, f, out, err, errlen);
	errno = EINVAL;
	if (got == 0)
		return err_set(err, errlen,
			       "%s: not a PNG or JPEG file (it is empty)", path);
	return err_set(err, errlen,
		       "%s: not a PNG or JPEG file (neither signature at its "
		       "start)",
		       path);
}

int image_load_fitted(const char *path, const canvas_format *f, int w,
		      int h, image_fit mode, memfb **out, char *err,
		      size_t errlen)
{
	canvas_format rgb;
	char why[200];
	memfb *pic, *fb;
	int e;

	if (w <= 0 || h <= 0)
		return image_load(path, f, out, err, errlen);
	if (out)
		*out = NULL;
	if (!path || !f || !out) {
		errno = EINVAL;
		return err_set(err, errlen, "image_load_fitted: missing "
					    "argument");
	}
	if (canvas_format_check(f, why, sizeof why) != 0) {
		errno = EINVAL;
		return err_set(err, errlen, "%s: %s", path, why);
	}
	/* fitted in 8 bits a channel, whatever the screen's format */
	canvas_format_by_name("xrgb8888", &rgb);
	if (image_load(path, &rgb, &pic, err, errlen) < 0)
		return -1;
	fb = memfb_new(w, h, f, 0);
	if (!fb || image_fit_draw(&pic->cv, &fb->cv, mode) < 0) {
		e = errno;
		err_set(err, errlen, "%s: cannot fit it to %dx%d: %s", path, w,
			h, strerror(e));
		goto free_fb;
	}
	memfb_free(pic);
	*out = fb;
	return 0;
free_fb:
	memfb_free(fb);
	memfb_free(pic);
	errno = e;
	return -1;
}
