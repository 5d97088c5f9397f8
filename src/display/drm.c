/*
 * drm.c - /dev/dri/cardN: master, the console's output, two dumb buffers
 * flipped on vblank, restore on every way out (drm.h).
 *
 * What the qemu board's drivers do (Debian 6.1): vkms (board/qemu/tests/drm.sh) has
 * one CRTC driven by a 60 Hz timer, atomic, dumb buffers with pitch =
 * width * bytes, the fbdev emulation's framebuffer on the CRTC at boot (XR24,
 * or RG16 with video=...-16) and no shadow buffer, flip events carrying
 * the vblank counter.  bochs and virtio-gpu (board/qemu/tests/drm-drivers.sh) are
 * atomic without any vblank interrupt: flip events come at once and
 * CRTC_GET_SEQUENCE fails (missed vblanks are not counted); their fbdev
 * emulations draw into a shadow buffer copied to the device on fsync.
 */
#include "display/drm.h"
#include "base/err.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <linux/kd.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <time.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/clock.h"
#include "display/drm_kms.h"
#include "display/fbdev.h"
#include "display/fbdev_lock.h"
#include "display/skyrecord.h"
#include "display/vt.h"
#include "pixels/memfb.h"

#define DEFAULT_PATH "/dev/dri/card0"
#define DEFAULT_FBDEV "/dev/fb0"
#define DEFAULT_FLIP_TIMEOUT_MS 100

typedef struct drm_buf {
	uint32_t handle, fb_id;
	uint8_t *map;
	size_t len;
	canvas cv;
} drm_buf;

typedef struct drmdisp {
	display base; /* first: display * and drmdisp * convert */
	int fd;
	char *path;    /* a copy: the caller's string may not outlive open */
	char conn_name[32];
	uint32_t conn_id, crtc_id, plane_id, fb_prop;
	unsigned crtc_index;
	int atomic;    /* flips by atomic commit, else legacy page flip */
	int master;    /* DROP_MASTER at close */
	int lit;       /* our buffer is on the CRTC: SETCRTC back at close */
	struct drm_mode_crtc saved; /* the CRTC as found */
	drm_kms_fb console;         /* its framebuffer */
	uint8_t *console_map;       /* mapped when the handle was given */
	size_t console_len;
	int fbfd;                   /* the console's fbdev device, or -1 */
	const char *fbdev_path;
	struct fb_var_screeninfo fbvar; /* as found, when fbfd >= 0 */
	struct fb_fix_screeninfo fbfix;
	uint8_t *fbmap;
	size_t fblen;
	uint8_t *con_pixels;        /* the console's first visible pixel: */
	size_t con_stride;          /* through fbmap, or console_map, or NULL */
	uint8_t *scan_pixels;       /* the same through console_map, where
				     * con_pixels is fbdev's (NULL if not) */
	canvas_format console_fmt;
	uint32_t fourcc;       /* reflect's buffers */
	canvas_format fmt;
	drm_buf buf[2];
	int front;
	int timeout_ms;
	int have_seq;  /* CRTC_GET_SEQUENCE works: missed vblanks counted */
	uint64_t flips, missed;
	memfb *pristine;
	vt *vt;
	int away;      /* switched to another console */
	char legacy_why[96];
	char sky_from[96];     /* where the sky was read, for describe() */
	char *notes;           /* the caller's lines (drm_opts) */
	size_t notes_len;
	skyrec screen;         /* the screen as its sky record says it */
	char sky_path[512];    /* the record this run may keep, or "" */
	int sky_kept;          /* it is this run's: removed at close */
	int found_kd, found_vt; /* the console a restored record found */
	int sky_followed;      /* the console holds the sky (--follow-sky) */
	canvas con_cv;         /* the console, as sky_seen gives it */
	char desc[420];
} drmdisp;

/* ---- the emergency copy of what close would do ---------------------- */

static struct {
	int fd;
	uint32_t conn_id;
	struct drm_mode_crtc crtc;
	int fbfd;           /* fsync'ed after the copy when >= 0 */
	uint8_t *dst;       /* the console's framebuffer, NULL: not mapped */
	size_t dst_stride;
	uint8_t *scan;      /* the framebuffer itself too (put_console) */
	size_t scan_stride;
	const uint8_t *src; /* pristine, in the same format */
	size_t src_stride, row_bytes;
	int rows;
} em;

/*
 * Who owns em: EM_OFF (nobody may restore), EM_ARMED (the fields are
 * complete; the first thread to move it on restores), EM_BUSY (a thread is
 * restoring), EM_DONE.  One atomic state, not a flag, so that of two
 * threads that crash at once, or a crash during close, exactly one
 * restores and the other waits for the end before its caller ends the
 * process; the fields are written only while the state is EM_OFF.
 */
enum { EM_OFF, EM_ARMED, EM_BUSY, EM_DONE };
static atomic_int em_state;
static int em_open;

/* Until another thread's restore is over, at most a second (a stuck
 * ioctl must not keep a crashing process alive); async-signal-safe. */
static void em_wait_for_the_end(void)
{
	struct timespec step = {0, 10 * 1000 * 1000};

	for (int k = 0; k < 100 && atomic_load(&em_state) == EM_BUSY; k++)
		nanosleep(&step, NULL);
}

static void em_arm(const drmdisp *dd)
{
	atomic_store(&em_state, EM_OFF);
	em.fd = dd->fd;
	em.conn_id = dd->conn_id;
	em.crtc = dd->saved;
	em.crtc.set_connectors_ptr = (uintptr_t)&em.conn_id;
	em.crtc.count_connectors = 1;
	em.dst = NULL;
	em.scan = NULL;
	em.fbfd = dd->fbfd;
	if (dd->con_pixels &&
	    !memcmp(&dd->console_fmt, &dd->fmt, sizeof(dd->fmt))) {
		em.dst = dd->con_pixels;
		em.dst_stride = dd->con_stride;
		em.scan = dd->scan_pixels;
		em.scan_stride = dd->console.pitch;
		em.src = dd->pristine->cv.pixels;
		em.src_stride = dd->pristine->cv.stride;
		em.row_bytes = (size_t)dd->pristine->cv.width *
			       canvas_bytes_pp(&dd->fmt);
		em.rows = dd->pristine->cv.height;
	}
	atomic_store(&em_state, EM_ARMED);
}

/* From here no restore begins; one under way is waited for. */
static void em_disarm(void)
{
	int armed = EM_ARMED;

	if (!atomic_compare_exchange_strong(&em_state, &armed, EM_OFF) &&
	    armed == EM_BUSY)
		em_wait_for_the_end();
	atomic_store(&em_state, EM_OFF);
}

void drm_emergency_restore(void)
{
	int armed = EM_ARMED;

	if (!atomic_compare_exchange_strong(&em_state, &armed, EM_BUSY)) {
		if (armed == EM_BUSY)
			em_wait_for_the_end();
		vt_emergency_restore();
		return;
	}
	/* the order of drm_close: the sky after KD_TEXT, which redraws the
	 * console, into fbdev's buffer and the framebuffer itself */
	vt_emergency_restore();
	for (int j = 0; em.dst && j < em.rows; j++)
		memcpy(em.dst + (size_t)j * em.dst_stride,
		       em.src + (size_t)j * em.src_stride, em.row_bytes);
	if (em.fbfd >= 0)
		fsync(em.fbfd);
	for (int j = 0; em.scan && j < em.rows; j++)
		memcpy(em.scan + (size_t)j * em.scan_stride,
		       em.src + (size_t)j * em.src_stride, em.row_bytes);
	ioctl(em.fd, DRM_IOCTL_MODE_SETCRTC, &em.crtc);
	ioctl(em.fd, DRM_IOCTL_DROP_MASTER, 0);
	skyrec_emergency_remove();
	atomic_store(&em_state, EM_DONE);
}

/* ---- pixels ---------------------------------------------------------- */

/* Rows of src into dst, converted when the layouts differ (the console's
 * framebuffer may be XBGR while reflect draws XRGB). */
static void copy_canvas(canvas *dst, const canvas *src)
{
	int w = dst->width < src->width ? dst->width : src->width;
	int h = dst->height < src->height ? dst->height : src->height;

	if (!memcmp(&dst->fmt, &src->fmt, sizeof(dst->fmt))) {
		for (int j = 0; j < h; j++)
			memcpy(canvas_row(dst, j), canvas_row(src, j),
			       (size_t)w * canvas_bytes_pp(&dst->fmt));
		return;
	}
	for (int j = 0; j < h; j++)
		for (int i = 0; i < w; i++)
			canvas_put(dst, i, j, canvas_get(src, i, j));
}

/* What the CRTC shows of the console: the mode's size at the CRTC's
 * position. */
static canvas console_canvas(const drmdisp *dd)
{
	canvas c;

	c.width = dd->saved.mode.hdisplay;
	c.height = dd->saved.mode.vdisplay;
	c.stride = dd->con_stride;
	c.fmt = dd->console_fmt;
	c.pixels = dd->con_pixels;
	return c;
}

/*
 * The console's pixels put back at close: into fbdev's buffer, and where
 * that may be a shadow (which the emulation copies to the framebuffer
 * later, by a worker that fsync only starts) straight into the
 * framebuffer too, so that the text console's redraw is replaced on the
 * screen without waiting for that worker.
 */
static void put_console(drmdisp *dd, const canvas *src)
{
	canvas con = console_canvas(dd);

	copy_canvas(&con, src);
	if (dd->fbfd >= 0)
		fsync(dd->fbfd);
	if (dd->scan_pixels) {
		con.pixels = dd->scan_pixels;
		con.stride = dd->console.pitch;
		copy_canvas(&con, src);
	}
}

/* ---- flips ----------------------------------------------------------- */

static int vblank_now(drmdisp *dd, uint32_t *seq)
{
	struct drm_crtc_get_sequence s;

	memset(&s, 0, sizeof(s));
	s.crtc_id = dd->crtc_id;
	if (!dd->have_seq || drm_kms_ioctl(dd->fd, DRM_IOCTL_CRTC_GET_SEQUENCE, &s) < 0)
		return -1;
	*seq = (uint32_t)s.sequence;
	return 0;
}

static int queue_flip(drmdisp *dd, uint32_t fb_id)
{
	if (dd->atomic) {
		uint32_t objs[1] = { dd->plane_id }, counts[1] = { 1 };
		uint32_t props[1] = { dd->fb_prop };
		uint64_t values[1] = { fb_id };
		struct drm_mode_atomic a;

		memset(&a, 0, sizeof(a));
		a.flags = DRM_MODE_PAGE_FLIP_EVENT | DRM_MODE_ATOMIC_NONBLOCK;
		a.count_objs = 1;
		a.objs_ptr = (uintptr_t)objs;
		a.count_props_ptr = (uintptr_t)counts;
		a.props_ptr = (uintptr_t)props;
		a.prop_values_ptr = (uintptr_t)values;
		return drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_ATOMIC, &a);
	} else {
		struct drm_mode_crtc_page_flip f;

		memset(&f, 0, sizeof(f));
		f.crtc_id = dd->crtc_id;
		f.fb_id = fb_id;
		f.flags = DRM_MODE_PAGE_FLIP_EVENT;
		return drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_PAGE_FLIP, &f);
	}
}

/* Reads events until the flip completes or the bound passes: 0 and the
 * vblank it happened on, or -1 with errno (ETIMEDOUT). */
static int await_flip(drmdisp *dd, uint32_t *seq)
{
	int64_t until = clock_mono_ns() + (int64_t)dd->timeout_ms * 1000000;

	for (;;) {
		struct pollfd p = { .fd = dd->fd, .events = POLLIN };
		int64_t left = until - clock_mono_ns();
		char buf[1024];
		ssize_t n;
		int r;

		if (left <= 0) {
			errno = ETIMEDOUT;
			return -1;
		}
		r = poll(&p, 1, (int)((left + 999999) / 1000000));
		if (r < 0 && errno == EINTR)
			continue;
		if (r < 0)
			return -1;
		if (r == 0)
			continue;
		n = read(dd->fd, buf, sizeof(buf));
		if (n < 0 && (errno == EINTR || errno == EAGAIN))
			continue;
		if (n < 0)
			return -1;
		for (ssize_t at = 0; at + (ssize_t)sizeof(struct drm_event) <= n;) {
			struct drm_event e;
			struct drm_event_vblank v;

			memcpy(&e, buf + at, sizeof(e));
			if (e.length < sizeof(e) || at + (ssize_t)e.length > n)
				break;
			if (e.type == DRM_EVENT_FLIP_COMPLETE && e.length >= sizeof(v)) {
				memcpy(&v, buf + at, sizeof(v));
				*seq = v.sequence;
				return 0;
			}
			at += e.length;
		}
	}
}

/* ---- display ops ----------------------------------------------------- */

static canvas *drm_back(display *d)
{
	drmdisp *dd = (drmdisp *)d;

	return &dd->buf[!dd->front].cv;
}

static int drm_present(display *d)
{
	drmdisp *dd = (drmdisp *)d;
	int next = !dd->front;
	uint32_t before = 0, seq = 0;
	int counted;

	if (dd->away)
		return 0;
	counted = vblank_now(dd, &before) == 0;
	if (queue_flip(dd, dd->buf[next].fb_id) < 0)
		return -1;
	if (await_flip(dd, &seq) < 0)
		return -1;
	dd->front = next;
	dd->flips++;
	if (counted)
		dd->missed += drm_missed(before + 1, seq);
	return 0;
}

static int set_crtc(drmdisp *dd, uint32_t fb_id)
{
	struct drm_mode_crtc c = dd->saved;

	c.fb_id = fb_id;
	c.x = c.y = 0;
	c.set_connectors_ptr = (uintptr_t)&dd->conn_id;
	c.count_connectors = 1;
	return drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_SETCRTC, &c);
}

static void put_saved(drmdisp *dd)
{
	struct drm_mode_crtc c = dd->saved;

	c.set_connectors_ptr = (uintptr_t)&dd->conn_id;
	c.count_connectors = 1;
	drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_SETCRTC, &c);
}

/*
 * Console switches: away, the console's framebuffer goes back on the CRTC
 * and master is dropped so the other console's fbdev can draw; back,
 * master again and our front buffer on the CRTC.
 */
static int drm_poll(display *d, int *repaint)
{
	drmdisp *dd = (drmdisp *)d;
	int acquired, active;

	*repaint = 0;
	if (!dd->vt)
		return 1;
	active = vt_poll(dd->vt, &acquired);
	if (!active && !dd->away) {
		em_disarm();
		put_saved(dd);
		drm_kms_ioctl(dd->fd, DRM_IOCTL_DROP_MASTER, NULL);
		dd->lit = dd->master = 0;
		dd->away = 1;
	}
	if (active && dd->away &&
	    drm_kms_ioctl(dd->fd, DRM_IOCTL_SET_MASTER, NULL) == 0) {
		dd->master = 1;
		dd->away = 0;
		em_arm(dd);
		dd->lit = set_crtc(dd, dd->buf[dd->front].fb_id) == 0;
		*repaint = 1;
	}
	return active && !dd->away;
}

static const char *drm_describe(display *d)
{
	drmdisp *dd = (drmdisp *)d;
	char console[48], flips[140];

	if (dd->vt)
		snprintf(console, sizeof(console), "console tty%d",
			 vt_number(dd->vt));
	else
		snprintf(console, sizeof(console), "console untouched (--no-vt)");
	if (dd->atomic)
		snprintf(flips, sizeof(flips), "atomic page flip");
	else
		snprintf(flips, sizeof(flips), "legacy page flip (%s)",
			 dd->legacy_why);
	err_set(dd->desc, sizeof(dd->desc),
		"drm %s %s %dx%d@%.2f %s, double buffer (%s), %llu flips, "
		"%llu missed vblanks%s, %s, sky %s",
		dd->path, dd->conn_name, dd->pristine->cv.width,
		dd->pristine->cv.height, d->refresh_hz,
		canvas_format_name(&dd->pristine->cv.fmt), flips,
		(unsigned long long)dd->flips, (unsigned long long)dd->missed,
		dd->have_seq ? "" : " (not counted)", console, dd->sky_from);
	return dd->desc;
}

static void free_buf(drmdisp *dd, drm_buf *b)
{
	if (b->map)
		munmap(b->map, b->len);
	if (b->fb_id)
		drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_RMFB, &b->fb_id);
	if (b->handle) {
		struct drm_mode_destroy_dumb x = { .handle = b->handle };

		drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_DESTROY_DUMB, &x);
	}
	memset(b, 0, sizeof(*b));
}

static void drm_close(display *d, int keep)
{
	drmdisp *dd = (drmdisp *)d;

	if (!dd)
		return;
	/* The emergency restore stays armed until the screen is back, for a
	 * second signal while this is stuck. */
	/* KD_TEXT makes the kernel's fbdev emulation show its framebuffer
	 * again, master or not, and the text console redraw it: the sky (or
	 * the last frame) goes on top of it at once (unless the screen
	 * belongs to another console now), then the CRTC is set back to
	 * exactly what it showed. */
	vt_close(dd->vt);
	if (dd->con_pixels && dd->pristine && !dd->away)
		put_console(dd, keep && dd->lit ? &dd->buf[dd->front].cv
						: &dd->pristine->cv);
	/* before the buffers go: removing the framebuffer a CRTC shows
	 * turns the CRTC off */
	if (dd->lit)
		put_saved(dd);
	if (dd->master)
		drm_kms_ioctl(dd->fd, DRM_IOCTL_DROP_MASTER, NULL);
	/* A clean end, or an open that failed before any water: the next
	 * run finds the screen as this one found it.  A killed run's record
	 * that this one did not replace stays, for its console. */
	if (dd->sky_kept) {
		skyrec_emergency_arm(NULL);
		unlink(dd->sky_path);
	}
	em_disarm();
	em_open = 0;
	for (int k = 0; k < 2; k++)
		free_buf(dd, &dd->buf[k]);
	if (dd->console_map)
		munmap(dd->console_map, dd->console_len);
	if (dd->fbmap)
		munmap(dd->fbmap, dd->fblen);
	if (dd->fbfd >= 0)
		close(dd->fbfd);
	drm_kms_gem_close(dd->fd, dd->console.handle);
	if (dd->fd >= 0)
		close(dd->fd);
	memfb_free(dd->pristine);
	free(dd->path);
	free(dd);
}

static void sky_rekeep(drmdisp *dd);

/*
 * --follow-sky: while reflect's buffers are on the CRTC, another program
 * that paints the console (/dev/fb0, the emulation's buffer) paints where
 * the sky was read from, unseen.  Followed where that holds the sky as
 * reflect draws it (read or painted there, in reflect's format); a sky
 * given by the caller is not the console's.
 */
static const canvas *drm_sky_seen(display *d, int k)
{
	drmdisp *dd = (drmdisp *)d;

	if (k != 0 || dd->away || !dd->con_pixels || !dd->sky_followed)
		return NULL;
	dd->con_cv = console_canvas(dd);
	return &dd->con_cv;
}

/* The new sky is read beside the old one; the emergency restore is
 * disarmed for the swap (a crash within those few stores puts back the
 * console and mode, not the sky). */
static int drm_take_sky(display *d, int k, const skywatch *w)
{
	drmdisp *dd = (drmdisp *)d;
	const canvas *seen = drm_sky_seen(d, k);
	memfb *old = dd->pristine, *sky;

	if (!seen)
		return 0;
	sky = skywatch_read(w, old, seen);
	if (!sky)
		return errno ? -1 : 0;
	em_disarm();
	dd->pristine = sky;
	dd->base.pristine = &sky->cv;
	em_arm(dd);
	memfb_free(old);
	sky_rekeep(dd);
	return 1;
}

static const display_ops drm_ops = {
	.back = drm_back,
	.present = drm_present,
	.poll = drm_poll,
	.close = drm_close,
	.describe = drm_describe,
	.sky_seen = drm_sky_seen,
	.take_sky = drm_take_sky,
};

/* ---- the sky record (skyrecord.h) ------------------------------------ */

/* Appends a line to the caller's notes (drm_opts; none without). */
static void note(drmdisp *dd, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
static void note(drmdisp *dd, const char *fmt, ...)
{
	size_t used;
	va_list ap;

	if (!dd->notes || !dd->notes_len)
		return;
	used = strlen(dd->notes);
	if (used && used + 1 < dd->notes_len)
		dd->notes[used++] = '\n';
	va_start(ap, fmt);
	err_vset(dd->notes + used, dd->notes_len - used, fmt, ap);
	va_end(ap);
}

/*
 * The screen as its record describes it and the record's path: the fbdev
 * device's (fbdev_sky_screen) when the console is read through it, so
 * that an fbdev run on the same screen finds this run's record and this
 * run an fbdev run's; else the card's and connector's (drm_sky_screen).
 * 0, or -1 when no record can be named.
 */
static int sky_screen(drmdisp *dd)
{
	char name[64];
	struct stat st;
	fbdev_layout lay;
	drm_screen s;

	if (dd->fbfd >= 0 && fstat(dd->fbfd, &st) == 0 &&
	    fbdev_check_info(&dd->fbvar, &dd->fbfix, &lay, NULL, 0) == 0) {
		fbdev_sky_screen(&dd->fbvar, &lay, (uint64_t)st.st_rdev,
				 &dd->screen);
		if (skyrec_path((uint64_t)st.st_rdev, dd->sky_path,
				sizeof(dd->sky_path)) < 0)
			return -1;
	} else {
		memset(&s, 0, sizeof(s));
		s.card_rdev = fstat(dd->fd, &st) == 0 ? (uint64_t)st.st_rdev : 0;
		s.conn = dd->conn_name;
		s.x = dd->saved.x;
		s.y = dd->saved.y;
		s.w = dd->saved.mode.hdisplay;
		s.h = dd->saved.mode.vdisplay;
		s.fb_w = dd->console.width;
		s.fb_h = dd->console.height;
		s.pitch = (unsigned)dd->con_stride;
		s.fmt = dd->console_fmt;
		if (drm_sky_screen(&s, &dd->screen, name, sizeof(name)) < 0 ||
		    skyrec_path_named(name, dd->sky_path,
				      sizeof(dd->sky_path)) < 0)
			return -1;
	}
	dd->screen.pid = (int64_t)getpid();
	skyrec_boot_id(dd->screen.boot_id);
	return 0;
}

/* Removes the record at dd->sky_path that does not count, saying why. */
static void sky_remove(drmdisp *dd, const char *why)
{
	if (unlink(dd->sky_path) == 0 || errno == ENOENT)
		note(dd, "%s: ignored and removed: %s", dd->sky_path, why);
	else
		note(dd, "%s: ignored: %s (cannot remove it: %s)", dd->sky_path,
		     why, strerror(errno));
}

/*
 * A record a killed run (DRM or fbdev) left on this screen: judged
 * (skyrec_judge) and, when that run is gone and the record fits, its sky
 * put into the console's framebuffer, in the page the CRTC shows (a DRM
 * master cannot pan the fbdev emulation back: it refuses a pan while a
 * master holds the card).  Called as master (the lock), before the
 * console is taken.  1 with *found and *pixels (inside *buf, to free)
 * when restored; 0 otherwise (a record that does not count is removed,
 * with a note).
 */
static int sky_recover(drmdisp *dd, skyrec *found, uint8_t **buf,
		       const uint8_t **pixels)
{
	char why[256];
	int r;

	*buf = NULL;
	*pixels = NULL;
	if (!dd->con_pixels || sky_screen(dd) < 0) {
		dd->sky_path[0] = '\0';
		return 0;
	}
	r = skyrec_load(dd->sky_path, found, buf, pixels, why, sizeof(why));
	/* Another user's directory: saving there fails too, and says so. */
	if (r == 0 || (r < 0 && (errno == EACCES || errno == EPERM)))
		return 0;
	if (r < 0 && errno != EINVAL) {
		note(dd, "%s: ignored: %s", dd->sky_path, why);
		return 0;
	}
	if (r < 0) {
		sky_remove(dd, why);
		return 0;
	}
	switch (skyrec_judge(found, &dd->screen, dd->screen.boot_id,
			     skyrec_pid_alive, NULL, why, sizeof(why))) {
	case SKYREC_LIVE:
		note(dd, "%s: left alone, and no record of this run: %s",
		     dd->sky_path, why);
		dd->sky_path[0] = '\0';
		break;
	case SKYREC_STALE:
		sky_remove(dd, why);
		break;
	case SKYREC_RESTORE: {
		size_t row = (size_t)found->xres * canvas_bytes_pp(&found->fmt);

		canvas_copy_rows(dd->con_pixels, dd->con_stride, *pixels, row,
				 row, (int)found->yres);
		if (dd->fbfd >= 0)
			fsync(dd->fbfd);
		dd->found_kd = found->kd_mode;
		dd->found_vt = found->vt;
		return 1;
	}
	}
	free(*buf);
	*buf = NULL;
	*pixels = NULL;
	return 0;
}

/* After a restore, with the console taken (or not, no_vt): the console
 * mode the killed run found is the one to put back; says so. */
static void sky_adopt_console(drmdisp *dd, const skyrec *found)
{
	char console[96] = "";

	if (found->kd_mode != SKYREC_NO_CONSOLE) {
		const char *mode = found->kd_mode == KD_TEXT ? "text"
							      : "graphics";

		if (dd->vt && vt_number(dd->vt) == found->vt) {
			vt_set_found_mode(dd->vt, found->kd_mode);
			snprintf(console, sizeof(console), "; tty%d goes back "
				 "to %s mode at exit", found->vt, mode);
		} else {
			snprintf(console, sizeof(console), "; tty%d stays as it "
				 "is (it was in %s mode)", found->vt, mode);
		}
	}
	note(dd, "%s: put back the sky that reflect (pid %lld) left under its "
	     "water when it was killed%s", dd->path, (long long)found->pid,
	     console);
}

/* This run's record of what close puts back: the sky in the screen's
 * format (before any water is drawn, and again after drm_paint).  0, or
 * -1 with a note. */
static int sky_keep(drmdisp *dd)
{
	char why[600];
	skyrec r = dd->screen;
	const canvas *sky = &dd->pristine->cv;
	memfb *conv = NULL;
	int rc;

	if (!dd->sky_path[0])
		return 0;
	if (dd->vt) {
		r.kd_mode = vt_found_mode(dd->vt);
		r.vt = vt_number(dd->vt);
	} else {
		/* A console a killed run left is still to put back. */
		r.kd_mode = dd->found_kd;
		r.vt = dd->found_vt;
	}
	if (memcmp(&r.fmt, &sky->fmt, sizeof(r.fmt))) {
		conv = memfb_new((int)r.xres, (int)r.yres, &r.fmt, 0);
		if (!conv) {
			note(dd, "%s: out of memory for its sky record",
			     dd->path);
			return -1;
		}
		copy_canvas(&conv->cv, sky);
		sky = &conv->cv;
	}
	rc = skyrec_save(dd->sky_path, &r, sky, why, sizeof(why));
	memfb_free(conv);
	if (rc < 0) {
		note(dd, "%s: %s (a run killed by SIGKILL would leave its water "
		     "on the screen)", dd->path, why);
		return -1;
	}
	dd->sky_kept = 1;
	skyrec_emergency_arm(dd->sky_path);
	return 0;
}

/* A new sky (painted, or taken with --follow-sky): the record follows, as
 * fbdev's does (fbdev.h); one that cannot is removed, never left stale. */
static void sky_rekeep(drmdisp *dd)
{
	if (sky_keep(dd) < 0 && dd->sky_kept) {
		skyrec_emergency_arm(NULL);
		unlink(dd->sky_path);
		dd->sky_kept = 0;
	}
}

int drm_paint(display *d, const canvas *img, char *err, size_t errlen)
{
	drmdisp *dd = (drmdisp *)d;
	canvas *p, con;
	size_t w, row;
	int rows;

	if (!d || d->ops != &drm_ops) {
		errno = EINVAL;
		return err_set(err, errlen, "not a DRM display");
	}
	p = &dd->pristine->cv;
	if (memcmp(&img->fmt, &p->fmt, sizeof(p->fmt))) {
		errno = EINVAL;
		return err_set(err, errlen,
			       "the image is in format %s, the display in %s",
			       canvas_format_name(&img->fmt),
			       canvas_format_name(&p->fmt));
	}
	row = (size_t)p->width * canvas_bytes_pp(&p->fmt);
	w = (size_t)(img->width < p->width ? img->width : p->width) *
	    canvas_bytes_pp(&p->fmt);
	rows = img->height < p->height ? img->height : p->height;
	/* Native 0 is black in both of reflect's formats. */
	for (int j = 0; j < p->height; j++) {
		uint8_t *r = canvas_row(p, j);

		if (j < rows) {
			memcpy(r, canvas_row(img, j), w);
			memset(r + w, 0, row - w);
		} else {
			memset(r, 0, row);
		}
	}
	for (int k = 0; k < 2; k++)
		copy_canvas(&dd->buf[k].cv, p);
	if (dd->con_pixels) {
		con = console_canvas(dd);
		copy_canvas(&con, p);
		if (dd->fbfd >= 0)
			fsync(dd->fbfd);
	}
	snprintf(dd->sky_from, sizeof(dd->sky_from), "painted");
	sky_rekeep(dd);
	dd->sky_followed = dd->con_pixels &&
			   !memcmp(&dd->console_fmt, &dd->fmt, sizeof(dd->fmt));
	return 0;
}

/* ---- open ------------------------------------------------------------ */

static int say_open_error(const char *path, int e, char *err, size_t errlen)
{
	struct stat st;

	errno = e;
	switch (e) {
	case ENOENT:
		return err_set(err, errlen,
			       "%s: no such device (is a DRM driver loaded? see "
			       "ls /dev/dri)",
			       path);
	case EACCES:
	case EPERM:
		if (stat(path, &st) == 0)
			return err_set(err, errlen,
				       "%s: permission denied (mode %04o, group "
				       "%u: join the device's group, usually "
				       "'video', or run as root)",
				       path, (unsigned)(st.st_mode & 07777),
				       (unsigned)st.st_gid);
		return err_set(err, errlen, "%s: permission denied", path);
	default:
		return err_set(err, errlen, "%s: cannot open: %s", path,
			       strerror(e));
	}
}

/* The card, master, and what it can do.  0, or -1 with errno and err. */
static int open_card(drmdisp *dd, int legacy, char *err, size_t errlen)
{
	struct drm_get_cap cap = { .capability = DRM_CAP_DUMB_BUFFER };
	struct drm_set_client_cap cc = { .capability = DRM_CLIENT_CAP_ATOMIC,
					 .value = 1 };
	int e;

	dd->fd = open(dd->path, O_RDWR | O_CLOEXEC | O_NONBLOCK);
	if (dd->fd < 0)
		return say_open_error(dd->path, errno, err, errlen);
	if (drm_kms_ioctl(dd->fd, DRM_IOCTL_GET_CAP, &cap) < 0) {
		e = errno;
		err_set(err, errlen, "%s: not a DRM device (DRM_IOCTL_GET_CAP: %s)",
			dd->path, strerror(e));
		errno = ENOTTY;
		return -1;
	}
	if (!cap.value) {
		errno = ENOTSUP;
		return err_set(err, errlen,
			       "%s: the driver has no dumb buffers (a render-only "
			       "device?)",
			       dd->path);
	}
	if (drm_kms_ioctl(dd->fd, DRM_IOCTL_SET_MASTER, NULL) < 0) {
		e = errno;
		if (e == EBUSY || e == EINVAL)
			err_set(err, errlen,
				"%s: another process is DRM master (a "
				"compositor?)",
				dd->path);
		else
			err_set(err, errlen,
				"%s: cannot become DRM master: %s (another "
				"process holds the card, or run as root)",
				dd->path, strerror(e));
		errno = e == EINVAL ? EBUSY : e;
		return -1;
	}
	dd->master = 1;
	if (legacy)
		snprintf(dd->legacy_why, sizeof(dd->legacy_why), "asked for");
	else if (drm_kms_ioctl(dd->fd, DRM_IOCTL_SET_CLIENT_CAP, &cc) < 0)
		snprintf(dd->legacy_why, sizeof(dd->legacy_why),
			 "no atomic modesetting: %s", strerror(errno));
	else
		dd->atomic = 1;
	return 0;
}

/*
 * After a run killed by SIGKILL while another process kept the card open,
 * the CRTC is dark: removing that run's framebuffers turned it off, and
 * the kernel puts the console back only when the card's last file closes.
 * Where such a run left a record of the fbdev device (skyrecord.h), its
 * fbdev emulation is asked to show the console again: a pan to where it
 * is, on which the DRM fbdev helper commits its whole configuration, and
 * only while no process is master; so master is dropped for it and taken
 * again.  1 when asked, 0 when there was nothing to ask; -1 with errno
 * EBUSY and err when another process took master meanwhile.
 */
static int relight(drmdisp *dd, const char *fbdev, char *err, size_t errlen)
{
	char path[512];
	struct fb_var_screeninfo v;
	struct stat st;
	int fd, asked;

	fd = open(fbdev ? fbdev : DEFAULT_FBDEV, O_RDWR | O_CLOEXEC);
	if (fd < 0)
		return 0;
	asked = fstat(fd, &st) == 0 && S_ISCHR(st.st_mode) &&
		skyrec_path((uint64_t)st.st_rdev, path, sizeof(path)) == 0 &&
		access(path, F_OK) == 0 &&
		ioctl(fd, FBIOGET_VSCREENINFO, &v) == 0 &&
		drm_kms_ioctl(dd->fd, DRM_IOCTL_DROP_MASTER, NULL) == 0;
	if (asked) {
		ioctl(fd, FBIOPAN_DISPLAY, &v);
		if (drm_kms_ioctl(dd->fd, DRM_IOCTL_SET_MASTER, NULL) < 0) {
			dd->master = 0;
			close(fd);
			errno = EBUSY;
			return err_set(err, errlen,
				       "%s: another process became DRM master "
				       "while the console was put back on the "
				       "CRTC", dd->path);
		}
	}
	close(fd);
	return asked;
}

/* The output showing the console, its CRTC as found, its framebuffer
 * (mapped when possible) and reflect's format.  0, or -1 with errno. */
static int find_output(drmdisp *dd, char *err, size_t errlen)
{
	drm_kms_objects *o = calloc(1, sizeof(*o));
	char why[300];
	size_t ci, ki;
	int e;

	if (!o) {
		errno = ENOMEM;
		return err_set(err, errlen, "out of memory");
	}
	if (drm_kms_objects_get(dd->fd, o) < 0) {
		e = errno;
		err_set(err, errlen, "%s: no modesetting (GETRESOURCES: %s)",
			dd->path, strerror(e));
		goto fail;
	}
	if (drm_pick_output(o->conns, o->nconns, o->encs, o->nencs, o->crtcs,
			    o->ncrtcs, &ci, &ki, why, sizeof(why)) < 0) {
		e = errno;
		err_set(err, errlen, "%s: %s", dd->path, why);
		goto fail;
	}
	dd->conn_id = o->conns[ci].id;
	snprintf(dd->conn_name, sizeof(dd->conn_name), "%s", o->conns[ci].name);
	dd->crtc_id = o->crtcs[ki].id;
	dd->crtc_index = (unsigned)ki;
	free(o);
	o = NULL;
	if (drm_kms_crtc_get(dd->fd, dd->crtc_id, &dd->saved) < 0 ||
	    drm_kms_fb_get(dd->fd, dd->saved.fb_id, &dd->console) < 0) {
		e = errno;
		err_set(err, errlen, "%s: cannot read the console's framebuffer: %s",
			dd->path, strerror(e));
		goto fail;
	}
	if (drm_pick_format(dd->console.bpp, &dd->fourcc, &dd->fmt, why,
			    sizeof(why)) < 0) {
		e = errno;
		err_set(err, errlen, "%s: %s", dd->path, why);
		goto fail;
	}
	return 0;
fail:
	free(o);
	errno = e;
	return -1;
}

/*
 * The console's pixels, for the sky and the restore: through its fbdev
 * device when that shows this framebuffer (same size, depth and pitch), as
 * drivers whose fbdev emulation keeps a shadow buffer copy that to the
 * framebuffer on fsync, and would copy the text console over anything
 * written to the framebuffer itself; else the framebuffer mapped as a dumb
 * buffer (needs a handle: master or root).  The fbdev device, when used,
 * is locked as fbdev locks it (fbdev_lock.h), so that an fbdev run and a
 * DRM run never draw on one screen at once.  0, or -1 with errno and err.
 */
static int map_console(drmdisp *dd, const char *fbdev, char *err,
		       size_t errlen)
{
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo f;
	unsigned bpp = dd->console.bpp / 8;
	uint64_t len = (uint64_t)dd->console.offset +
		       (uint64_t)dd->console.pitch * dd->console.height;

	if (drm_fourcc_format(dd->console.fourcc, &dd->console_fmt, NULL, 0) < 0)
		goto unmappable;
	dd->fbdev_path = fbdev ? fbdev : DEFAULT_FBDEV;
	dd->fbfd = open(dd->fbdev_path, O_RDWR | O_CLOEXEC);
	if (dd->fbfd >= 0 && ioctl(dd->fbfd, FBIOGET_VSCREENINFO, &v) == 0 &&
	    ioctl(dd->fbfd, FBIOGET_FSCREENINFO, &f) == 0 &&
	    v.xres == dd->saved.mode.hdisplay && v.yres == dd->saved.mode.vdisplay &&
	    v.bits_per_pixel == dd->console.bpp && f.line_length == dd->console.pitch &&
	    (uint64_t)(v.yoffset + v.yres) * f.line_length <= f.smem_len) {
		dd->fbmap = mmap(NULL, f.smem_len, PROT_READ | PROT_WRITE,
				 MAP_SHARED, dd->fbfd, 0);
		if (dd->fbmap != MAP_FAILED) {
			dd->fblen = f.smem_len;
			if (fbdev_lock(dd->fbfd, dd->fbdev_path, err, errlen) < 0)
				return -1;
			dd->fbvar = v;
			dd->fbfix = f;
			dd->con_stride = f.line_length;
			dd->con_pixels = dd->fbmap + (size_t)v.yoffset * f.line_length +
					 (size_t)v.xoffset * bpp;
			if (dd->console.handle &&
			    drm_kms_map(dd->fd, dd->console.handle, (size_t)len,
					&dd->console_map) == 0) {
				dd->console_len = (size_t)len;
				dd->scan_pixels = dd->console_map + dd->console.offset +
						  (size_t)dd->saved.y * dd->console.pitch +
						  (size_t)dd->saved.x * bpp;
			}
			return 0;
		}
		dd->fbmap = NULL;
	}
	if (dd->fbfd >= 0)
		close(dd->fbfd);
	dd->fbfd = -1;
	if (!dd->console.handle) {
		errno = EACCES;
		goto unmappable;
	}
	dd->console_len = (size_t)len;
	if (drm_kms_map(dd->fd, dd->console.handle, dd->console_len,
			&dd->console_map) < 0)
		goto unmappable;
	dd->con_stride = dd->console.pitch;
	dd->con_pixels = dd->console_map + dd->console.offset +
			 (size_t)dd->saved.y * dd->console.pitch +
			 (size_t)dd->saved.x * bpp;
	return 0;
unmappable:
	return err_set(err, errlen,
		       "%s: cannot map the console's framebuffer %u: %s",
		       dd->path, dd->saved.fb_id, strerror(errno));
}

/* The sky: the caller's, or a killed run's record (found, its pixels),
 * or the console's framebuffer.  0, or -1. */
static int read_sky(drmdisp *dd, const canvas *sky, const skyrec *found,
		    uint8_t *found_px, char *err, size_t errlen)
{
	int w = dd->saved.mode.hdisplay, h = dd->saved.mode.vdisplay;
	canvas con, rec;

	if (sky && (sky->width < w || sky->height < h)) {
		errno = EINVAL;
		return err_set(err, errlen,
			       "%s: the screen given (%dx%d) is smaller than the "
			       "mode %dx%d",
			       dd->path, sky->width, sky->height, w, h);
	}
	if (!sky && !dd->con_pixels) {
		int e = errno;

		err_set(err, errlen,
			"%s: cannot read the console's framebuffer %u: %s",
			dd->path, dd->saved.fb_id, strerror(e));
		errno = e;
		return -1;
	}
	if (!sky && (dd->console.width < dd->saved.x + (unsigned)w ||
		     dd->console.height < dd->saved.y + (unsigned)h)) {
		errno = EINVAL;
		return err_set(err, errlen,
			       "%s: the console's framebuffer (%ux%u) is smaller "
			       "than the mode %dx%d",
			       dd->path, dd->console.width, dd->console.height,
			       w, h);
	}
	dd->pristine = memfb_new(w, h, &dd->fmt, 0);
	if (!dd->pristine)
		return err_set(err, errlen, "out of memory for a copy of the screen");
	if (sky) {
		snprintf(dd->sky_from, sizeof(dd->sky_from), "given");
	} else if (found_px) {
		/* the bytes just put on the console, without reading them
		 * back from the device */
		rec.width = (int)found->xres;
		rec.height = (int)found->yres;
		rec.stride = (size_t)found->xres * canvas_bytes_pp(&found->fmt);
		rec.fmt = found->fmt;
		rec.pixels = found_px;
		sky = &rec;
		snprintf(dd->sky_from, sizeof(dd->sky_from),
			 "from the record of reflect (pid %lld)",
			 (long long)found->pid);
	} else {
		con = console_canvas(dd);
		sky = &con;
		if (dd->fbfd >= 0)
			snprintf(dd->sky_from, sizeof(dd->sky_from),
				 "through %s", dd->fbdev_path);
		else
			snprintf(dd->sky_from, sizeof(dd->sky_from),
				 "from the CRTC's framebuffer %u", dd->saved.fb_id);
	}
	copy_canvas(&dd->pristine->cv, sky);
	dd->sky_followed = sky == &con &&
			   !memcmp(&dd->console_fmt, &dd->fmt, sizeof(dd->fmt));
	return 0;
}

static int make_buf(drmdisp *dd, drm_buf *b, char *err, size_t errlen)
{
	unsigned w = dd->saved.mode.hdisplay, h = dd->saved.mode.vdisplay;
	struct drm_mode_create_dumb c;
	struct drm_mode_fb_cmd2 f;
	char why[200];
	int e;

	memset(&c, 0, sizeof(c));
	c.width = w;
	c.height = h;
	c.bpp = dd->fmt.bpp;
	if (drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_CREATE_DUMB, &c) < 0) {
		e = errno;
		err_set(err, errlen, "%s: cannot allocate a %ux%u buffer: %s",
			dd->path, w, h, strerror(e));
		errno = e;
		return -1;
	}
	b->handle = c.handle;
	if (drm_check_dumb(w, h, dd->fmt.bpp, c.pitch, c.size, why,
			   sizeof(why)) < 0)
		return err_set(err, errlen, "%s: %s", dd->path, why);
	memset(&f, 0, sizeof(f));
	f.width = w;
	f.height = h;
	f.pixel_format = dd->fourcc;
	f.handles[0] = c.handle;
	f.pitches[0] = c.pitch;
	if (drm_kms_ioctl(dd->fd, DRM_IOCTL_MODE_ADDFB2, &f) < 0 ||
	    drm_kms_map(dd->fd, c.handle, (size_t)c.size, &b->map) < 0) {
		e = errno;
		err_set(err, errlen, "%s: cannot set up a %ux%u %s buffer: %s",
			dd->path, w, h, canvas_format_name(&dd->fmt),
			strerror(e));
		b->fb_id = f.fb_id;
		errno = e;
		return -1;
	}
	b->fb_id = f.fb_id;
	b->len = (size_t)c.size;
	b->cv.width = (int)w;
	b->cv.height = (int)h;
	b->cv.stride = c.pitch;
	b->cv.fmt = dd->fmt;
	b->cv.pixels = b->map;
	copy_canvas(&b->cv, &dd->pristine->cv);
	return 0;
}

/* The card, master, and the output showing the console, put back on its
 * CRTC first where a killed run left it dark (relight).  0, or -1 with
 * errno and err. */
static int open_output(drmdisp *dd, const drm_opts *o, char *err,
		       size_t errlen)
{
	int e, r;

	if (open_card(dd, o && o->legacy, err, errlen) < 0)
		return -1;
	if (find_output(dd, err, errlen) == 0)
		return 0;
	e = errno;
	if (e != ENODEV)
		return -1;
	r = relight(dd, o ? o->fbdev : NULL, err, errlen);
	if (r <= 0) {
		if (r == 0)
			errno = e;
		return -1;
	}
	return find_output(dd, err, errlen);
}

/* Atomic flips need the primary plane and its FB_ID property. */
static void setup_flips(drmdisp *dd)
{
	struct drm_crtc_get_sequence s;

	if (dd->atomic && drm_kms_primary_plane(dd->fd, dd->crtc_index,
						&dd->plane_id, &dd->fb_prop) < 0) {
		snprintf(dd->legacy_why, sizeof(dd->legacy_why),
			 "no primary plane for the CRTC: %s", strerror(errno));
		dd->atomic = 0;
	}
	memset(&s, 0, sizeof(s));
	s.crtc_id = dd->crtc_id;
	dd->have_seq = drm_kms_ioctl(dd->fd, DRM_IOCTL_CRTC_GET_SEQUENCE, &s) == 0;
}

display *drm_open(const drm_opts *o, char *err, size_t errlen)
{
	const struct drm_mode_modeinfo *m;
	drmdisp *dd;
	skyrec found;
	uint8_t *found_buf = NULL;
	const uint8_t *found_sky = NULL;
	int e, restored;

	if (em_open) {
		errno = EBUSY;
		err_set(err, errlen, "%s: a DRM display is open already",
			o && o->path ? o->path : DEFAULT_PATH);
		return NULL;
	}
	dd = calloc(1, sizeof(*dd));
	if (!dd) {
		errno = ENOMEM;
		err_set(err, errlen, "out of memory");
		return NULL;
	}
	dd->base.ops = &drm_ops;
	dd->base.pages = 2;
	dd->fd = -1;
	dd->fbfd = -1;
	dd->found_kd = SKYREC_NO_CONSOLE;
	dd->notes = o ? o->notes : NULL;
	dd->notes_len = o ? o->notes_len : 0;
	dd->path = strdup(o && o->path ? o->path : DEFAULT_PATH);
	if (!dd->path) {
		free(dd);
		errno = ENOMEM;
		err_set(err, errlen, "out of memory");
		return NULL;
	}
	dd->timeout_ms = o && o->flip_timeout_ms > 0 ? o->flip_timeout_ms
						     : DEFAULT_FLIP_TIMEOUT_MS;
	if (open_output(dd, o, err, errlen) < 0)
		goto fail;
	/* a caller's sky needs no console pixels, but a screen in use
	 * by another run is refused whatever the sky */
	if (map_console(dd, o ? o->fbdev : NULL, err, errlen) < 0 &&
	    (errno == EBUSY || !(o && o->sky)))
		goto fail;
	restored = sky_recover(dd, &found, &found_buf, &found_sky);
	/* Graphics mode before the screen is read: a blinking text cursor
	 * could otherwise be in the copy. */
	if (!(o && o->no_vt)) {
		char why[300];

		dd->vt = vt_open(why, sizeof(why));
		if (!dd->vt) {
			e = errno;
			err_set(err, errlen, "%s", why);
			errno = e;
			goto fail;
		}
	}
	if (restored)
		sky_adopt_console(dd, &found);
	/* the record's pixels, inside found_buf */
	if (read_sky(dd, o ? o->sky : NULL, &found,
		     found_sky ? found_buf + (found_sky - found_buf) : NULL,
		     err, errlen) < 0 ||
	    make_buf(dd, &dd->buf[0], err, errlen) < 0 ||
	    make_buf(dd, &dd->buf[1], err, errlen) < 0)
		goto fail;
	free(found_buf);
	found_buf = NULL;
	dd->base.pristine = &dd->pristine->cv;
	m = &dd->saved.mode;
	dd->base.refresh_hz = drm_mode_hz(m->clock, m->htotal, m->vtotal,
					  !!(m->flags & DRM_MODE_FLAG_INTERLACE),
					  !!(m->flags & DRM_MODE_FLAG_DBLSCAN));
	setup_flips(dd);
	/* Before any water: a run killed from here on leaves a record. */
	sky_keep(dd);
	em_arm(dd);
	em_open = 1;
	if (set_crtc(dd, dd->buf[0].fb_id) < 0) {
		e = errno;
		err_set(err, errlen, "%s: cannot show a buffer on CRTC %u: %s",
			dd->path, dd->crtc_id, strerror(e));
		errno = e;
		goto fail;
	}
	dd->lit = 1;
	dd->front = 0;
	/* the caller's lines are for open only (drm_paint has none) */
	dd->notes = NULL;
	return &dd->base;
fail:
	e = errno;
	free(found_buf);
	drm_close(&dd->base, 0);
	errno = e;
	return NULL;
}
