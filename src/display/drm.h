/*
 * drm.h - a DRM/KMS device (/dev/dri/cardN) as a display: page flips on
 * vblank.
 *
 * Open: the card is opened and this process becomes DRM master (refused
 * with a one-line message when another process is: a compositor, another
 * reflect).  The output is the one showing the console: a connected
 * connector whose encoder drives a CRTC with a mode and a framebuffer
 * (drm_pick_output).  That CRTC's framebuffer id, mode and connector are
 * saved, for close and for the emergency restore.  Two dumb buffers of the
 * mode's size are allocated, XRGB8888, or RGB565 when the console's
 * framebuffer has 16 bits a pixel (drm_pick_format), with whatever pitch
 * the driver chooses (drm_check_dumb), and mapped; both get the sky, and
 * the first is put on the CRTC in the saved mode (SETCRTC).
 *
 * The sky (`pristine`): the caller's copy of the screen, or without one,
 * the console as the CRTC shows it: read through the fbdev device (fbdev,
 * /dev/fb0) when that device shows the CRTC's framebuffer (same size,
 * depth and pitch: the DRM fbdev emulation), since the emulation may keep
 * a shadow buffer that it copies to the framebuffer on fsync; else the
 * CRTC's framebuffer itself (GETFB2, or GETFB on older kernels, mapped as
 * a dumb buffer: needs DRM master or root).  The restore below writes
 * through the same mapping.
 *
 * Present: the back buffer is flipped to at the next vblank, with an
 * atomic commit (FB_ID of the primary plane, nonblocking, flip event)
 * where the driver supports atomic modesetting, else with the legacy page
 * flip; then the flip event is awaited on the device's file descriptor
 * (poll, bounded by flip_timeout_ms: no busy wait, no timer signal).  So
 * present() returns just after the vblank that showed the frame, and the
 * frame loop is paced by the display's vblanks.  At most one flip is ever
 * queued: the buffer drawn next is the one just taken off the screen, so
 * a frame that is late (drawn after its vblank) is shown one vblank late
 * and the loop skips the deadlines it missed; nothing piles up.  Every
 * vblank between the one expected (the first after the commit) and the
 * one the flip happened on is counted as missed (describe()).
 *
 * Close (and a second signal, a crash): the saved framebuffer and mode go
 * back on the CRTC with the saved connector (SETCRTC), exactly as found,
 * master is dropped, the console given back (vt.h, unless no_vt: KD_TEXT
 * makes the text console redraw its framebuffer), and then the sky (or,
 * with keep, the last frame) is copied into the console's framebuffer, so
 * that the screen shows what it showed before, byte for byte.
 *
 * The sky record (skyrecord.h), as fbdev's (fbdev.h): before any water is
 * drawn, the sky, the console's geometry and the console mode as found are
 * kept in the runtime directory, again after drm_paint, and removed by
 * close and by the emergency restore.  The record names the screen, not
 * the card: where the console is read through its fbdev device, it is
 * that device's (fb0.sky), described as an fbdev display describes it
 * (fbdev_sky_screen), so that a DRM run puts back what a killed fbdev run
 * on that screen left and the other way round; without one it is the
 * card's and connector's (card0-Virtual-1.sky, drm_sky_screen).  The lock
 * is DRM master.  A run killed by SIGKILL leaves the console in graphics
 * mode and the record; the kernel puts the console's framebuffer back on
 * the CRTC when the card's last file closes, and where another process
 * keeps the card open it leaves the CRTC dark: an open that finds no lit
 * CRTC but a record of the fbdev device has the fbdev emulation show the
 * console again (a pan to where it is, with master dropped for it), then
 * looks again.  Then, as master, before the console is taken, the open
 * finds the record: its writer gone and the geometry the same, it copies
 * the recorded sky into the console's framebuffer in the page the CRTC
 * shows (no pan: the fbdev emulation refuses one while a master holds the
 * card), draws from that sky and takes the recorded console mode as the
 * one found, so that close leaves the console's framebuffer with the sky
 * on the CRTC and the console in the mode the killed run found; a damaged
 * record, one of another boot or geometry is removed, one whose writer
 * runs left alone, each said in a line of o->notes.
 *
 * One DRM display may be open at a time (the emergency restore is global).
 * While open, the display owns SIGRTMIN+1 and SIGRTMIN+2 (console
 * switches, vt.h).  Switched to another console, the console's framebuffer goes back
 * on the CRTC and master is dropped, so that the other console shows and
 * nothing is drawn (poll() returns 0); switched back, master again, the
 * front buffer on the CRTC and every page redrawn.
 *
 * --follow-sky (display.h: sky_seen, take_sky): the console's framebuffer
 * is watched, where another program painting /dev/fb0 paints while
 * reflect's buffers are shown, when the sky was read or painted there in
 * reflect's format; close and the emergency restore put back the last
 * sky taken (the emergency restore is disarmed for the few stores of the
 * swap).
 *
 * Built from the kernel's uapi headers (<libdrm/drm_mode.h>, in Debian's
 * libdrm-dev) alone: no libdrm library, so the static build needs nothing
 * more.
 */
#ifndef DISPLAY_DRM_H
#define DISPLAY_DRM_H

#include <stddef.h>
#include <stdint.h>

#include "pixels/canvas.h"
#include "display/display.h"
#include "display/skyrecord.h"

typedef struct drm_opts {
	const char *path;    /* NULL: /dev/dri/card0 (copied) */
	const canvas *sky;   /* the screen as it was, or NULL: read the CRTC's
			      * framebuffer; at least the mode's size */
	const char *fbdev;   /* the console's fbdev device; NULL: /dev/fb0 */
	int no_vt;           /* leave the console alone (no VT there) */
	int legacy;          /* the legacy page flip even where atomic works */
	int flip_timeout_ms; /* bound on one flip; <= 0: 100 */
	char *notes;         /* NULL, or lines for the user (the sky */
	size_t notes_len;    /* record's, see above), '\n'-separated */
} drm_opts;

/*
 * Opens the card.  NULL with errno and a one-line message in err naming
 * the card:
 *   ENOENT        no such device (is a DRM driver loaded?)
 *   EACCES/EPERM  permission denied
 *   ENOTTY        not a DRM device, or one without modesetting
 *   EBUSY         another process is DRM master; or a DRM display is open
 *   ENODEV        no connected connector drives a lit CRTC
 *   ENOTSUP       no dumb buffers, or an unsupported console format
 *   EINVAL        the sky is smaller than the mode
 *   (others)      a failing ioctl or mmap, named in the message
 * Nothing is left changed on failure, except what a killed run's record
 * put back (the sky; the record stays for the next start to put the
 * console back).
 */
display *drm_open(const drm_opts *o, char *err, size_t errlen);

/*
 * Puts img on the screen as the console's picture and makes it the sky
 * (what reflect draws from and what close restores), as fbdev_paint does:
 * top-left aligned, clipped, the rest black, into the sky, both of
 * reflect's buffers and the console's framebuffer, so that a run that is
 * killed leaves it too; the sky record is written again with img (or
 * removed if it cannot be).  img must have the display's format
 * (d->pristine->fmt), any size.  0, or -1 with errno EINVAL (not a DRM
 * display, another format) and err.
 */
int drm_paint(display *d, const canvas *img, char *err, size_t errlen);

/*
 * Async-signal-safe (ioctl and memcpy only): puts the saved framebuffer and
 * mode back on the CRTC, drops master, the console part (vt.h), then the
 * sky into the console's framebuffer (when mapped and of reflect's format),
 * and removes the sky record.  Runs at most once per open; does nothing
 * without an open DRM display except the console part.
 */
void drm_emergency_restore(void);

/* ---- pure parts, exposed for tests ---------------------------------- */

typedef struct drm_conn_info {
	uint32_t id;
	uint32_t encoder_id; /* 0: none bound */
	int connected;       /* DRM's connection == 1 */
	int nmodes;
	char name[32];       /* e.g. "HDMI-A-1" */
} drm_conn_info;

typedef struct drm_enc_info {
	uint32_t id;
	uint32_t crtc_id; /* 0: none bound */
} drm_enc_info;

typedef struct drm_crtc_info {
	uint32_t id;
	uint32_t fb_id;  /* 0: no framebuffer shown */
	int mode_valid;
} drm_crtc_info;

/*
 * The output showing the console: the first connected connector (with
 * modes) whose encoder drives a CRTC that has a mode and shows a
 * framebuffer.  0 with the indexes into conns and crtcs; -1 with errno
 * ENODEV and why (no connector connected, or which connected connectors
 * there are and that none drives a lit CRTC).
 */
int drm_pick_output(const drm_conn_info *conns, size_t nconns,
		    const drm_enc_info *encs, size_t nencs,
		    const drm_crtc_info *crtcs, size_t ncrtcs, size_t *conn,
		    size_t *crtc, char *why, size_t whylen);

/* The console as the CRTC shows it, for its sky record. */
typedef struct drm_screen {
	uint64_t card_rdev;
	const char *conn;           /* the connector's name */
	unsigned x, y, w, h;        /* the CRTC's position and mode size */
	unsigned fb_w, fb_h, pitch; /* the console's framebuffer */
	canvas_format fmt;          /* its pixels */
} drm_screen;

/*
 * The screen as its sky record describes it (skyrecord.h) where no fbdev
 * device shows the console (where one does, it is that device's:
 * fbdev_sky_screen): the card, the mode's size as the visible one, the
 * console's framebuffer's as the virtual one, the CRTC's position in it
 * as the pan offset, its pitch and format; no console, PID or boot ID;
 * and the record's name, "cardM-CONNECTOR" (M the card's minor), as
 * sysfs names the output.  0, or -1 with errno ENAMETOOLONG.
 */
int drm_sky_screen(const drm_screen *s, skyrec *r, char *name,
		   size_t namelen);

/* fourcc codes as the kernel's drm_fourcc.h defines them */
#define DRM_FOURCC_OF(a, b, c, d)                                          \
	((uint32_t)(a) | ((uint32_t)(b) << 8) | ((uint32_t)(c) << 16) |    \
	 ((uint32_t)(d) << 24))
#define DRM_FOURCC_XRGB8888 DRM_FOURCC_OF('X', 'R', '2', '4')
#define DRM_FOURCC_RGB565 DRM_FOURCC_OF('R', 'G', '1', '6')

/*
 * The layout of a framebuffer's pixels by fourcc (XR24, AR24, XB24, AB24,
 * RG16, BG16; alpha is ignored).  0, or -1 with errno ENOTSUP and why.
 */
int drm_fourcc_format(uint32_t fourcc, canvas_format *fmt, char *why,
		      size_t whylen);

/*
 * The format of reflect's buffers for a console framebuffer of bpp bits a
 * pixel: RGB565 for 16, else XRGB8888 (*fourcc and *fmt).  0, or -1 with
 * errno ENOTSUP and why for anything but 16, 24 and 32.
 */
int drm_pick_format(unsigned bpp, uint32_t *fourcc, canvas_format *fmt,
		    char *why, size_t whylen);

/*
 * Whether a dumb buffer the driver made is usable for width x height at
 * bpp: pitch holds a row, size holds pitch * height.  Any pitch (padding)
 * is fine.  0, or -1 with errno EINVAL and why.
 */
int drm_check_dumb(unsigned width, unsigned height, unsigned bpp,
		   uint32_t pitch, uint64_t size, char *why, size_t whylen);

/* Frames per second of a mode: clock (kHz) / (htotal * vtotal), halved
 * for interlace, doubled scan halves it again; 0 when unknown. */
double drm_mode_hz(uint32_t clock_khz, unsigned htotal, unsigned vtotal,
		   int interlace, int dblscan);

/* Vblanks missed by a flip expected on vblank `expected` that happened
 * on `got` (32-bit counters that wrap): got - expected when later, else
 * 0. */
uint32_t drm_missed(uint32_t expected, uint32_t got);

#endif
