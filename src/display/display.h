/*
 * display.h - where frames go: a framebuffer device, or a screen in memory.
 *
 * The frame loop draws into display_back() and calls display_present();
 * it never knows whether the memory is /dev/fb0's mapping (double-buffered
 * by panning or not) or a malloc'd canvas behind a PNG.  At open, a display
 * captures the screen as it was (`pristine`): the sky is read from that copy
 * (never from framebuffer memory per frame), and close restores it.  With
 * --follow-sky the loop watches where another program may repaint the sky
 * (sky_seen) and, when it has, makes that the pristine sky (take_sky).
 */
#ifndef DISPLAY_H
#define DISPLAY_H

#include "pixels/canvas.h"
#include "display/skywatch.h"

typedef struct display display;

typedef struct display_ops {
	/* The canvas the next frame is drawn into.  Its sky rows already
	 * hold the pristine screen; only water pixels need writing. */
	canvas *(*back)(display *d);
	/* Shows the back canvas (pan + bounded vsync wait, or nothing).
	 * 0, or -1 with errno. */
	int (*present)(display *d);
	/* Called once per loop iteration: handles console switches.  Returns
	 * 1 if drawing is allowed now, 0 while switched away.  *repaint is
	 * set when every page must be redrawn (switched back). */
	int (*poll)(display *d, int *repaint);
	/* Restores the screen to `pristine` (or leaves the last frame with
	 * keep), the pan offset and the console mode, and frees everything.
	 * NULL is fine.  Must tolerate being called after a partial open. */
	void (*close)(display *d, int keep);
	/* A line for --stats: e.g. "fbdev 800x600 xrgb8888, double buffer
	 * (pan), vsync". */
	const char *(*describe)(display *d);
	/* --follow-sky; both NULL where the display cannot follow.  The
	 * k-th canvas (k = 0 .. SKYWATCH_SOURCES-1) another program may
	 * repaint the sky on (the screen's pages), NULL past the last. */
	const canvas *(*sky_seen)(display *d, int k);
	/* Between frames: the sky pixels of w (never a water pixel) of
	 * sky_seen(d, k) replace those of `pristine`, and so what close, the
	 * emergency restore and the sky record put back.  1 if that changed
	 * the sky, 0 if not; -1 with errno (ENOMEM: the old sky stays). */
	int (*take_sky)(display *d, int k, const skywatch *w);
} display_ops;

struct display {
	const display_ops *ops;
	const canvas *pristine; /* the screen as it was at open */
	int pages;              /* 1 or 2: how many back canvases rotate */
	double refresh_hz;      /* from the device, 0 if unknown */
};

static inline canvas *display_back(display *d)
{
	return d->ops->back(d);
}
static inline int display_present(display *d)
{
	return d->ops->present(d);
}
static inline int display_poll(display *d, int *repaint)
{
	return d->ops->poll(d, repaint);
}
static inline void display_close(display *d, int keep)
{
	if (d)
		d->ops->close(d, keep);
}
static inline const char *display_describe(display *d)
{
	return d->ops->describe(d);
}
static inline int display_can_follow(const display *d)
{
	return d->ops->sky_seen && d->ops->take_sky;
}

#endif
