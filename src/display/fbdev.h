/*
 * fbdev.h - a Linux framebuffer device (/dev/fbN) as a display.
 *
 * Open: FBIOGET_VSCREENINFO and FBIOGET_FSCREENINFO, checked for
 * consistency (fbdev_check_info), the whole buffer mapped, the console put
 * into graphics mode (vt.h, unless no_vt), then the visible page read once
 * into memory as `pristine` (reads of framebuffer memory are slow on ARM
 * boards; the sky is never read from the device again).
 *
 * Pages: if the buffer can hold two pages and the driver can pan
 * (yres_virtual >= 2 * yres, or a FBIOPUT_VSCREENINFO that makes it so, and
 * a test FBIOPAN_DISPLAY that succeeds), frames are drawn into the hidden
 * page and shown by panning, after FBIO_WAITFORVSYNC where that works.
 * Not on a DRM driver's fbdev emulation (fbdev_pan_trusted: its fix.id
 * or, in sysfs, a DRM card of its device, fbdev_drm.h): a pan there can
 * succeed and not be shown.  Otherwise (or with force_single) there is one
 * page, the visible one, written band by band as the renderer goes; the
 * describe() line says which, and why.  Before every flip or frame the
 * file is fsync'ed: deferred-I/O drivers (DRM fbdev emulation, e.g. bochs,
 * and SPI panels) copy their shadow buffer to the screen then instead of
 * up to 50 ms later, so a frame is shown whole as soon as it is drawn.
 *
 * Vsync, bounded (double buffer only: a single page gains nothing from
 * it): at open, three FBIO_WAITFORVSYNC calls are timed.  An
 * error (ENOTTY: vesafb and most simple drivers) means no vsync; calls that
 * return at once (the DRM emulation on a CRTC without vblank interrupts
 * answers 0 without waiting) mean no vsync either.  Every later call runs
 * under a one-shot timer (fbdev_bound: SIGRTMIN to the presenting thread,
 * no SA_RESTART) of vsync_timeout_ms; a
 * call that fails or takes longer than that switches vsync off for good,
 * so a driver that never signals vblank costs at most one timeout.  A
 * driver that waits uninterruptibly and forever cannot be bounded by any
 * user program; none is known (DRM's wait has a 100 ms timeout).
 *
 * Close restores, in this order: the console (VT_AUTO and the mode as
 * found; back in KD_TEXT the text console redraws the whole screen and
 * sets its own var), the original var screeninfo (virtual height, then
 * the pan offset as found), then the pristine screen (or, with keep, the
 * last frame shown) into the original page, so that what the screen
 * showed before reflect is what it shows after, byte for byte.
 * Switched to another console at that moment, it leaves the screen and the
 * var alone (they are that console's now) and only restores the VT.
 *
 * The sky record (skyrecord.h): before any water is drawn, the pristine
 * screen, the var and the console mode as found are kept in the runtime
 * directory (e.g. /run/reflect/fb0.sky), again after fbdev_paint, and
 * removed by close and by the emergency restore; a DRM display that reads
 * the console through this device keeps the same record (drm.h), so the
 * next run of either kind puts back what the other left.  A run that dies
 * without either (SIGKILL) leaves it; the next open, holding the lock,
 * finds it:
 * its writer gone and the geometry the same, it puts back the virtual
 * size and pan offset, shows the recorded sky, reads the pristine screen
 * from it (not the water on the screen) and takes the recorded console
 * mode as the one found; a record that is damaged, of another boot or of
 * another geometry is removed; one whose writer runs is left alone.  Each
 * says so in a line of o->notes.  A record that cannot be written costs
 * only that line.
 *
 * --follow-sky (display.h: sky_seen, take_sky): both pages are watched
 * (another program may paint the one shown, or the first, which it takes
 * for the screen).  A new sky replaces the pristine screen by one atomic
 * store (the emergency restore copies whichever whole sky it finds), and
 * the sky record is written again with it (removed if it cannot be), so
 * that close, a crash and the start after a SIGKILL put back the last sky.
 *
 * One fbdev display may be open at a time (the emergency restore is
 * global).  present() and back() must be called from the thread that
 * opened the display (the vsync timer's signal goes to that thread).  While
 * open, the display owns SIGRTMIN+1 and SIGRTMIN+2 (console switches,
 * vt.h) and SIGRTMIN (the vsync bound).  A console switch waits for the next poll():
 * at most one frame period.
 *
 * Exit status convention (main.c): 0 after the end of --frames and after
 * SIGINT, SIGTERM or SIGHUP once the screen is restored; 128 + signal when
 * a second signal arrives during cleanup or on a crash (the handler calls
 * fbdev_emergency_restore(), then re-raises with the default action).
 */
#ifndef FBDEV_H
#define FBDEV_H

#include <linux/fb.h>
#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>

#include "pixels/canvas.h"
#include "display/display.h"
#include "display/skyrecord.h"

typedef struct fbdev_opts {
	const char *path;     /* NULL: /dev/fb0 */
	int no_vt;            /* leave the console alone (no VT there) */
	int force_single;     /* one page even if the driver could pan */
	int vsync_timeout_ms; /* bound on one vsync wait; <= 0: 100 */
	char *notes;          /* NULL, or lines for the user (the sky */
	size_t notes_len;     /* record's, see above), '\n'-separated */
} fbdev_opts;

/*
 * Opens the device and locks it (one reflect per display, fbdev_lock.h).
 * NULL with errno and a one-line message in err naming the device:
 *   ENOENT        no such device (is the driver loaded?)
 *   EACCES/EPERM  permission denied (says which group to join: the
 *                 device's, usually 'video')
 *   ENOTTY        not a framebuffer (the screeninfo ioctls are refused)
 *   ENOTSUP       unsupported pixel layout (says which one was found and
 *                 which are supported)
 *   EINVAL        inconsistent geometry, or a buffer too small for it
 *   (mmap's)      the mapping was refused
 *   EBUSY         an fbdev display is open already, or another process
 *                 holds the device ("in use by reflect (pid 1234)")
 *   (vt_open's)   the console cannot be taken over (see vt.h; --no-vt)
 * Nothing is left changed on failure, except what a killed run's record
 * put back (the sky, the pan offset; the record stays for the next start
 * to put the console back).
 */
display *fbdev_open(const fbdev_opts *o, char *err, size_t errlen);

/*
 * Puts img on the screen and makes it the pristine screen (what the sky is
 * read from and what close restores): top-left aligned, clipped, the rest
 * black.  img must have the device's format (d->pristine->fmt), any size.
 * For a kiosk that starts on a blank console: reflect --paint sky.png.
 * The sky record is written again with img (or removed if it cannot be).
 * 0, or -1 with errno EINVAL (not an fbdev display, another format) and
 * err.
 */
int fbdev_paint(display *d, const canvas *img, char *err, size_t errlen);

/*
 * Async-signal-safe (raw system calls, memcpy only): puts back the
 * original var screeninfo, the console (vt_emergency_restore) and the
 * pristine screen, for a crash handler or a second signal during cleanup,
 * from any thread.  First the mapping frames are drawn through is replaced
 * by anonymous memory, so no render thread can write to the screen any
 * more; the copy goes through a second mapping.  The display is dead
 * afterwards: the caller ends the process (the opening thread, should it
 * touch the device again meanwhile, waits for that).  Runs at most once
 * per open; a second caller on another thread waits (bounded) for the
 * first to finish; does nothing without an open fbdev display except the
 * console part.
 */
void fbdev_emergency_restore(void);

/* ---- pure parts, exposed for tests ---------------------------------- */

typedef struct fbdev_layout {
	canvas_format fmt;
	size_t stride;  /* line_length (or xres_virtual * bytes when 0) */
	size_t visible; /* byte offset of the visible page's first pixel */
} fbdev_layout;

/*
 * Checks what the driver reports: pixel layout (packed pixels, true or
 * direct colour, channels canvas_format_check accepts), visible area inside
 * the virtual one, line_length at least the virtual width, smem_len
 * covering the visible page at its offset.  0 and *out; or -1 with errno
 * ENOTSUP (layout) or EINVAL (geometry) and a reason in why.
 */
int fbdev_check_info(const struct fb_var_screeninfo *v,
		     const struct fb_fix_screeninfo *f, fbdev_layout *out,
		     char *why, size_t whylen);

/*
 * Whether two pages, at y = 0 and y = yres (x at v->xoffset), fit the
 * buffer of f with stride bytes a line and the driver advertises panning
 * in steps that reach y = yres.  1 if so; 0 with a reason in why.  The
 * virtual height itself is not checked (it may still be enlarged).
 */
int fbdev_two_pages_fit(const struct fb_var_screeninfo *v,
			const struct fb_fix_screeninfo *f, size_t stride,
			char *why, size_t whylen);

/*
 * Whether a pan may be trusted to show the page it selects, as far as the
 * kind of driver tells: not on a DRM driver's fbdev emulation, known by
 * its fix.id (the DRM driver's name and "drmfb", as the DRM fbdev helper
 * names it) or by a DRM card of its device (card from fbdev_drm_card, ""
 * or NULL for none).  1 if so; 0 with the reason in why, naming the
 * emulation and its card.
 */
int fbdev_pan_trusted(const struct fb_fix_screeninfo *f, const char *card,
		      char *why, size_t whylen);

/*
 * The screen as its sky record describes it (skyrecord.h): the device
 * rdev, v's visible and virtual size and pan offset, lay's stride and
 * format; no console, PID or boot ID (the caller's).  A DRM display that
 * reads the console through the fbdev device describes it so too (drm.h),
 * so that either finds the other's record.
 */
void fbdev_sky_screen(const struct fb_var_screeninfo *v,
		      const fbdev_layout *lay, uint64_t rdev, skyrec *r);

/* Frames per second from pixclock and the margins; 0 when unknown. */
double fbdev_refresh_hz(const struct fb_var_screeninfo *v);

/*
 * The bound on a vsync wait: a one-shot CLOCK_MONOTONIC timer whose signal
 * (SIGRTMIN, handler without SA_RESTART) goes to the thread that called
 * fbdev_bound_init, so that a blocking call of that thread returns with
 * EINTR at the timeout.  init: 0, or -1 with errno (then b is unusable).
 * call: runs fn(arg) with the timer armed for timeout_ms (b NULL: no
 * timer), returns fn's result with its errno, and its duration in
 * *took_ns.  fini: the timer deleted, the old SIGRTMIN action back (NULL
 * is fine).
 */
typedef struct fbdev_bound {
	timer_t timer;
	struct sigaction old;
} fbdev_bound;

int fbdev_bound_init(fbdev_bound *b);
int fbdev_bound_call(fbdev_bound *b, int (*fn)(void *), void *arg,
		     int timeout_ms, int64_t *took_ns);
void fbdev_bound_fini(fbdev_bound *b);

#endif
