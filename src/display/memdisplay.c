/*
 * memdisplay.c - PNG frames from an in-memory screen.
 */
#include "display/memdisplay.h"
#include "base/err.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/image.h"

typedef struct memdisplay {
	display d;
	memfb *screen;
	memfb *pristine;
	const char *out;
	int dir;
	unsigned long frame;
	char err[512];
	char desc[128];
} memdisplay;

static canvas *md_back(display *d)
{
	return &((memdisplay *)(void *)d)->screen->cv;
}

static int md_present(display *d)
{
	memdisplay *md = (memdisplay *)(void *)d;
	char path[PATH_MAX], name[32] = "";
	int n;

	if (!md->out)
		return 0;
	if (md->dir)
		snprintf(name, sizeof(name), "frame-%05lu.png", md->frame);
	n = snprintf(path, sizeof(path), "%s%s", md->out, name);
	md->frame++;
	if (n < 0 || (size_t)n >= sizeof(path)) {
		/* cut, it would name another file */
		errno = ENAMETOOLONG;
		return err_set(md->err, sizeof(md->err), "%s%s: %s", md->out,
			       name, strerror(ENAMETOOLONG));
	}
	return image_save_png(&md->screen->cv, path, md->err, sizeof(md->err));
}

static int md_poll(display *d, int *repaint)
{
	(void)d;
	*repaint = 0;
	return 1;
}

static void md_close(display *d, int keep)
{
	memdisplay *md = (memdisplay *)(void *)d;

	if (!md)
		return;
	if (!keep) {
		canvas *c = &md->screen->cv;

		canvas_copy_rows(c->pixels, c->stride, md->pristine->cv.pixels,
				 md->pristine->cv.stride,
				 (size_t)c->width * canvas_bytes_pp(&c->fmt),
				 c->height);
	}
	memfb_free(md->pristine);
	free(md);
}

static const char *md_describe(display *d)
{
	memdisplay *md = (memdisplay *)(void *)d;

	snprintf(md->desc, sizeof(md->desc), "image %dx%d %s, frames to %s",
		 md->screen->cv.width, md->screen->cv.height,
		 canvas_format_name(&md->screen->cv.fmt),
		 md->out ? md->out : "nowhere");
	return md->desc;
}

static const canvas *md_sky_seen(display *d, int k)
{
	return k == 0 ? &((memdisplay *)(void *)d)->screen->cv : NULL;
}

/* The new sky is built beside the old one and swapped in, as on a
 * device (fbdev.c), so that a failure leaves the old one whole. */
static int md_take_sky(display *d, int k, const skywatch *w)
{
	memdisplay *md = (memdisplay *)(void *)d;
	memfb *sky;

	if (k != 0)
		return 0;
	sky = skywatch_read(w, md->pristine, &md->screen->cv);
	if (!sky)
		return errno ? -1 : 0;
	memfb_free(md->pristine);
	md->pristine = sky;
	md->d.pristine = &sky->cv;
	return 1;
}

static const display_ops md_ops = { md_back,	 md_present,  md_poll,
				    md_close,	 md_describe, md_sky_seen,
				    md_take_sky };

display *memdisplay_new(memfb *screen, const char *out)
{
	memdisplay *md = calloc(1, sizeof(*md));
	const canvas *c = &screen->cv;

	if (!md)
		return NULL;
	md->pristine = memfb_new(c->width, c->height, &c->fmt, 0);
	if (!md->pristine) {
		free(md);
		errno = ENOMEM;
		return NULL;
	}
	canvas_copy_rows(md->pristine->cv.pixels, md->pristine->cv.stride,
			 c->pixels, c->stride,
			 (size_t)c->width * canvas_bytes_pp(&c->fmt), c->height);
	md->screen = screen;
	md->out = out;
	md->dir = out && *out && out[strlen(out) - 1] == '/';
	md->d.ops = &md_ops;
	md->d.pristine = &md->pristine->cv;
	md->d.pages = 1;
	md->d.refresh_hz = 0;
	return &md->d;
}

const char *memdisplay_error(const display *d)
{
	return ((const memdisplay *)(const void *)d)->err;
}
