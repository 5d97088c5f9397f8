/*
 * fbdev.c - /dev/fbN: open, mapping, pages by panning, restore on every
 * way out (the checks: fbdev_check.c; the bounded vsync: fbdev_wait.c).
 *
 * What the drivers in the qemu board do (Debian 6.1, board/qemu):
 * vesafb cannot pan on x86-64 (it has the VBE protected-mode interface on
 * 32-bit x86 only: video=vesafb:ypan falls back to redraw), answers
 * FBIOPUT_VSCREENINFO without a check_var by returning its current var
 * unchanged (so the result is read back, never trusted), and has no
 * FBIO_WAITFORVSYNC (ENOTTY).  cirrusfb starts with one page, accepts a
 * doubled virtual height and pans what the screen shows.  The DRM
 * fbdev emulation allocates yres_virtual = yres unless drm_kms_helper's
 * drm_fbdev_overalloc is 200, refuses a larger virtual height (EINVAL),
 * answers FBIO_WAITFORVSYNC at once when the CRTC has no vblank interrupt,
 * and accepts a pan that is never shown: where it draws into a shadow
 * buffer (deferred I/O: bochs, virtio-gpu), it copies to the device only
 * what is written to the rows of the first page, whatever the pan offset
 * (drm_fb_helper_memory_range_to_clip clips to yres), so bochs stays on
 * the first page and virtio-gpu shows the second black.  Nothing the
 * program can read tells the screen's page (fsync succeeds everywhere),
 * so no DRM emulation is panned (fbdev_pan_trusted); --drm flips there.
 */
#include "display/fbdev.h"
#include "base/err.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/kd.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "pixels/memfb.h"
#include "display/fbdev_drm.h"
#include "display/fbdev_lock.h"
#include "display/fbdev_wait.h"
#include "display/skyrecord.h"
#include "display/vt.h"

#define DEFAULT_PATH "/dev/fb0"
#define DEFAULT_VSYNC_TIMEOUT_MS 100

typedef struct fbdev {
	display base; /* first: display * and fbdev * convert */
	int fd;
	const char *path;
	struct fb_var_screeninfo orig; /* as found, restored at close */
	struct fb_var_screeninfo cur;  /* as set up (pages, offsets) */
	struct fb_fix_screeninfo fix;
	fbdev_layout lay;
	uint8_t *map;  /* frames are drawn through this one */
	uint8_t *rmap; /* the same buffer, for restoring only */
	size_t map_len;
	memfb *pristine;
	vt *vt;
	int did_put;   /* the var was changed: FBIOPUT the original back */
	int panned;    /* the pan offset may differ: FBIOPAN it back */
	canvas page[2];
	int front;     /* the page shown, when pages == 2 */
	int vsync_timeout_ms;
	fbdev_vsync vsync;    /* double buffer only */
	char single_why[128]; /* why there is one page */
	char desc[320];
	uint64_t rdev;        /* the device, naming its sky record */
	char sky_path[512];   /* the record this run keeps, or "" */
	int found_kd, found_vt; /* the console a restored record found */
} fbdev;

/* ---- the emergency copy of what close would do ---------------------- */

/*
 * The emergency restore runs in a signal handler on whichever thread took
 * the signal, while the other threads go on: render threads writing water
 * rows into the pages, the opening thread panning and switching.  Copying
 * the sky back while they do loses to them now and then.  So, before
 * anything else, the handler puts anonymous memory in place of the mapping
 * every frame is drawn through (mmap MAP_FIXED: one system call, which
 * returns only once no CPU holds the old translation any more), and
 * copies the sky through a second mapping of the device that nothing else
 * ever writes through.  A store issued after that lands in memory nobody
 * shows, whatever the number of threads or pages; no thread has to be
 * stopped or told.
 *
 * The ioctls that move the screen (pan, mode) come from the opening thread
 * only.  One of those already in the kernel when the handler starts would
 * still win, so they run between em_busy = 1 and em_busy = 0 and look at
 * em_begun first; the handler sets em_begun, then waits for em_busy to
 * drop.  With sequentially consistent atomics one side always sees the
 * other: either the ioctl finishes before the restore begins, or it is
 * never issued (that thread waits for the end of the process instead).
 */

/* How long a restore waits for another thread's ioctl or restore, so that
 * a driver that never returns cannot keep the process alive. */
#define EM_WAIT_STEPS 1000
#define EM_WAIT_STEP_NS 1000000L

static struct {
	atomic_int armed;
	/* Switched to another console: the screen and the var are its. */
	volatile sig_atomic_t away;
	int fd;
	int put; /* the var was changed: FBIOPUT the original back */
	pid_t opener; /* the thread that issues the device's ioctls */
	struct fb_var_screeninfo var;
	void *draw;         /* the mapping frames are drawn through */
	size_t draw_len;
	uint8_t *dst;       /* the original page in the restore mapping */
	size_t dst_stride;
	/* pristine; --follow-sky swaps it for a new sky between frames */
	_Atomic(const uint8_t *) src;
	size_t src_stride, row_bytes;
	int rows;
} em;

static atomic_int em_begun; /* thread id of the restoring thread, or 0 */
static atomic_int em_done;
static atomic_int em_busy;  /* the opener is in a screen ioctl */

_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "handlers need lock-free atomics");

static int em_open; /* an fbdev display is open (not touched by handlers) */

static pid_t this_thread(void)
{
	return (pid_t)syscall(SYS_gettid);
}

static void em_arm(const fbdev *fb)
{
	atomic_store(&em.armed, 0);
	em.fd = fb->fd;
	em.put = fb->did_put;
	em.opener = this_thread();
	em.var = fb->orig;
	em.var.activate = FB_ACTIVATE_NOW;
	em.draw = fb->map;
	em.draw_len = fb->map_len;
	em.dst = fb->rmap + fb->lay.visible;
	em.dst_stride = fb->lay.stride;
	atomic_store(&em.src, fb->pristine->cv.pixels);
	em.src_stride = fb->pristine->cv.stride;
	em.row_bytes = (size_t)fb->pristine->cv.width *
		       canvas_bytes_pp(&fb->pristine->cv.fmt);
	em.rows = fb->pristine->cv.height;
	em.away = fb->vt && !vt_shown(fb->vt);
	atomic_store(&em.armed, 1);
}

/* The process is ending by another thread's emergency restore: never
 * touch the device again, never exit first. */
static void em_wait_for_the_end(void)
{
	for (;;)
		pause();
}

/* Whether another thread's emergency restore has begun. */
static int em_begun_elsewhere(void)
{
	int b = atomic_load(&em_begun);

	return b && b != this_thread();
}

/* 1 once *flag == value, 0 after the bound (async-signal-safe). */
static int em_wait_until(atomic_int *flag, int value)
{
	struct timespec step = {0, EM_WAIT_STEP_NS};

	for (int k = 0; k < EM_WAIT_STEPS; k++) {
		if (atomic_load(flag) == value)
			return 1;
		nanosleep(&step, NULL);
	}
	return 0;
}

/* From here the restore cannot begin; if it has, this thread waits for
 * the end. */
static void em_disarm(void)
{
	if (!atomic_exchange(&em.armed, 0) && em_begun_elsewhere())
		em_wait_for_the_end();
}

/* Around what the opening thread does that changes what the screen
 * shows (see above). */
static void em_enter(void)
{
	atomic_store(&em_busy, 1);
	if (em_begun_elsewhere())
		em_wait_for_the_end();
}

static void em_leave(void)
{
	atomic_store(&em_busy, 0);
}

static int screen_ioctl(int fd, unsigned long req, void *arg)
{
	int r, e;

	em_enter();
	r = ioctl(fd, req, arg);
	e = errno;
	em_leave();
	errno = e;
	return r;
}

/* The drawing mapping becomes anonymous memory (see above). */
static void em_blind(void)
{
#ifdef SYS_mmap2
	long nr = SYS_mmap2;
#else
	long nr = SYS_mmap;
#endif
	syscall(nr, em.draw, em.draw_len, PROT_READ | PROT_WRITE,
		MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0);
}

void fbdev_emergency_restore(void)
{
	pid_t self = this_thread();

	if (!atomic_exchange(&em.armed, 0)) {
		/* Another thread restores: this one's caller must not end
		 * the process before it is done. */
		if (em_begun_elsewhere())
			em_wait_until(&em_done, 1);
		vt_emergency_restore();
		return;
	}
	atomic_store(&em_begun, self);
	em_blind();
	if (self != em.opener)
		em_wait_until(&em_busy, 0);
	/* The console first, as close does (see there). */
	vt_emergency_restore();
	if (!em.away) {
		struct fb_var_screeninfo now;

		if (em.put)
			ioctl(em.fd, FBIOPUT_VSCREENINFO, &em.var);
		if (ioctl(em.fd, FBIOGET_VSCREENINFO, &now) == 0 &&
		    (now.xoffset != em.var.xoffset ||
		     now.yoffset != em.var.yoffset))
			ioctl(em.fd, FBIOPAN_DISPLAY, &em.var);
		canvas_copy_rows(em.dst, em.dst_stride, atomic_load(&em.src),
				 em.src_stride, em.row_bytes, em.rows);
		fsync(em.fd);
	}
	skyrec_emergency_remove();
	atomic_store(&em_done, 1);
}

/* ---- helpers over an open device ------------------------------------- */

static size_t row_bytes(const fbdev *fb)
{
	return (size_t)fb->pristine->cv.width * canvas_bytes_pp(&fb->lay.fmt);
}

static void page_init(fbdev *fb, canvas *c, size_t offset)
{
	c->width = (int)fb->cur.xres;
	c->height = (int)fb->cur.yres;
	c->stride = fb->lay.stride;
	c->fmt = fb->lay.fmt;
	c->pixels = fb->map + offset;
}

static void pristine_to(const fbdev *fb, canvas *c)
{
	canvas_copy_rows(c->pixels, c->stride, fb->pristine->cv.pixels,
			 fb->pristine->cv.stride, row_bytes(fb), c->height);
}

/* Offset of page p (double buffering) in the mapping. */
static size_t page_offset(const fbdev *fb, int p)
{
	return (size_t)p * fb->cur.yres * fb->lay.stride +
	       (size_t)fb->orig.xoffset * canvas_bytes_pp(&fb->lay.fmt);
}

static int pan_to(fbdev *fb, int p)
{
	struct fb_var_screeninfo pv = fb->cur;

	pv.xoffset = fb->orig.xoffset;
	pv.yoffset = (unsigned)p * fb->cur.yres;
	pv.activate = FB_ACTIVATE_NOW;
	if (screen_ioctl(fb->fd, FBIOPAN_DISPLAY, &pv) < 0)
		return -1;
	fb->cur.xoffset = pv.xoffset;
	fb->cur.yoffset = pv.yoffset;
	return 0;
}

/* The var and the pan offset as found (whoever moved the offset: the
 * text console sets its own when it comes back). */
static void put_orig(fbdev *fb)
{
	struct fb_var_screeninfo v = fb->orig, now;

	v.activate = FB_ACTIVATE_NOW;
	if (fb->did_put)
		screen_ioctl(fb->fd, FBIOPUT_VSCREENINFO, &v);
	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &now) == 0 &&
	    (now.xoffset != v.xoffset || now.yoffset != v.yoffset))
		screen_ioctl(fb->fd, FBIOPAN_DISPLAY, &v);
}

/* One page: the visible one, where it was found. */
static void go_single(fbdev *fb, const char *why)
{
	if (fb->did_put || fb->panned)
		put_orig(fb);
	fb->did_put = fb->panned = 0;
	fb->cur = fb->orig;
	fb->base.pages = 1;
	fb->front = 0;
	page_init(fb, &fb->page[0], fb->lay.visible);
	snprintf(fb->single_why, sizeof(fb->single_why), "%s", why);
}

/* Whether the device, as v and fix say now (after a mode change, or
 * another console's), still has the size, pixel layout and line length
 * the pages were set up with; its layout in *lay. */
static int same_layout(const fbdev *fb, const struct fb_var_screeninfo *v,
		       const struct fb_fix_screeninfo *fix, fbdev_layout *lay)
{
	return v->xres == fb->orig.xres && v->yres == fb->orig.yres &&
	       fbdev_check_info(v, fix, lay, NULL, 0) == 0 &&
	       lay->stride == fb->lay.stride &&
	       !memcmp(&lay->fmt, &fb->lay.fmt, sizeof(lay->fmt));
}

/*
 * Two pages at y = 0 and y = yres: enlarge the virtual height if needed
 * (read back: some drivers answer with their var unchanged), copy the
 * pristine screen into both, and pan once to prove panning works.  0, or
 * -1 with the reason in fb->single_why and the device as found.
 */
static int setup_double(fbdev *fb)
{
	char why[160];
	struct fb_var_screeninfo v = fb->orig;
	fbdev_layout lay;

	if (!fbdev_two_pages_fit(&fb->orig, &fb->fix, fb->lay.stride, why,
				 sizeof(why))) {
		go_single(fb, why);
		return -1;
	}
	if (v.yres_virtual < 2 * v.yres) {
		struct fb_fix_screeninfo fix;

		v.yres_virtual = 2 * v.yres;
		v.yoffset = 0;
		v.activate = FB_ACTIVATE_NOW;
		/* Before the change, so that a crash during it or after puts
		 * the original var back (harmless if it never took). */
		fb->did_put = 1;
		em_arm(fb);
		if (screen_ioctl(fb->fd, FBIOPUT_VSCREENINFO, &v) < 0) {
			snprintf(why, sizeof(why),
				 "the driver refused a virtual height of %u: %s",
				 2 * fb->orig.yres, strerror(errno));
			go_single(fb, why);
			return -1;
		}
		if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &v) < 0 ||
		    ioctl(fb->fd, FBIOGET_FSCREENINFO, &fix) < 0 ||
		    v.yres_virtual < 2 * v.yres ||
		    !same_layout(fb, &v, &fix, &lay) ||
		    fix.smem_len != fb->fix.smem_len ||
		    !fbdev_two_pages_fit(&v, &fix, lay.stride, NULL, 0)) {
			go_single(fb, "the driver kept a one-page virtual height");
			return -1;
		}
	}
	fb->cur = v;
	page_init(fb, &fb->page[0], page_offset(fb, 0));
	page_init(fb, &fb->page[1], page_offset(fb, 1));
	pristine_to(fb, &fb->page[0]);
	pristine_to(fb, &fb->page[1]);
	fsync(fb->fd);
	fb->panned = 1;
	if (pan_to(fb, 1) < 0) {
		snprintf(why, sizeof(why), "FBIOPAN_DISPLAY failed: %s",
			 strerror(errno));
		go_single(fb, why);
		return -1;
	}
	fb->front = 1;
	fb->base.pages = 2;
	return 0;
}

/* ---- display ops ----------------------------------------------------- */

static canvas *fb_back(display *d)
{
	fbdev *fb = (fbdev *)d;

	return d->pages == 2 ? &fb->page[!fb->front] : &fb->page[0];
}

static int fb_present(display *d)
{
	fbdev *fb = (fbdev *)d;
	int next;

	/* Deferred I/O: the shadow buffer reaches the screen now. */
	fsync(fb->fd);
	if (d->pages != 2)
		return 0;
	next = !fb->front;
	fbdev_vsync_wait(&fb->vsync);
	if (pan_to(fb, next) < 0)
		return -1;
	fb->front = next;
	return 0;
}

/*
 * Back from another console, which may have set its own var (fbcon sets
 * its virtual height and pan offset on every switch): our pages and offset
 * again, or one page where the device now is.
 */
static void reinstate(fbdev *fb)
{
	struct fb_var_screeninfo v;
	fbdev_layout lay;

	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &v) < 0)
		return;
	if (fb->base.pages == 2) {
		if (v.yres_virtual < 2 * v.yres) {
			struct fb_var_screeninfo want = fb->cur;

			want.activate = FB_ACTIVATE_NOW;
			if (screen_ioctl(fb->fd, FBIOPUT_VSCREENINFO, &want) < 0 ||
			    ioctl(fb->fd, FBIOGET_VSCREENINFO, &v) < 0 ||
			    v.yres_virtual < 2 * v.yres) {
				go_single(fb, "lost the second page after a "
					      "console switch");
				return;
			}
		}
		if (pan_to(fb, fb->front) < 0)
			go_single(fb, "panning failed after a console switch");
		return;
	}
	if (v.xoffset == fb->cur.xoffset && v.yoffset == fb->cur.yoffset)
		return;
	v.xoffset = fb->cur.xoffset;
	v.yoffset = fb->cur.yoffset;
	v.activate = FB_ACTIVATE_NOW;
	if (screen_ioctl(fb->fd, FBIOPAN_DISPLAY, &v) == 0)
		return;
	/* It stays where the other console put it: draw there. */
	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &v) == 0) {
		struct fb_fix_screeninfo fix;

		if (ioctl(fb->fd, FBIOGET_FSCREENINFO, &fix) == 0 &&
		    fix.smem_len <= fb->map_len &&
		    same_layout(fb, &v, &fix, &lay)) {
			fb->cur = v;
			page_init(fb, &fb->page[0], lay.visible);
		}
	}
}

static int fb_poll(display *d, int *repaint)
{
	fbdev *fb = (fbdev *)d;
	int acquired, active;

	*repaint = 0;
	if (!fb->vt)
		return 1;
	/* A switch acknowledged here gives the screen away. */
	em_enter();
	active = vt_poll(fb->vt, &acquired);
	em_leave();
	em.away = !active;
	if (acquired) {
		reinstate(fb);
		*repaint = 1;
	}
	return active;
}

static const char *fb_describe(display *d)
{
	fbdev *fb = (fbdev *)d;
	char console[48];
	char buffers[300];

	if (fb->vt)
		snprintf(console, sizeof(console), "console tty%d",
			 vt_number(fb->vt));
	else
		snprintf(console, sizeof(console), "console untouched (--no-vt)");
	if (d->pages == 2 && fb->vsync.state == FBDEV_VSYNC_ON)
		snprintf(buffers, sizeof(buffers),
			 "double buffer (pan) + vsync");
	else if (d->pages == 2)
		snprintf(buffers, sizeof(buffers),
			 "double buffer (pan), no vsync (%s)", fb->vsync.why);
	else
		snprintf(buffers, sizeof(buffers), "single buffer (%s)",
			 fb->single_why);
	err_set(fb->desc, sizeof(fb->desc), "fbdev %s %dx%d %s, %s, %s",
		 fb->path, fb->pristine->cv.width, fb->pristine->cv.height,
		 canvas_format_name(&fb->lay.fmt), buffers, console);
	return fb->desc;
}

static void fb_close(display *d, int keep)
{
	fbdev *fb = (fbdev *)d;
	memfb *last = NULL;
	const canvas *put;

	if (!fb)
		return;
	if (em_begun_elsewhere())
		em_wait_for_the_end();
	/* Switched away, the screen shows another console: leave it be
	 * (that console redraws its own, and ours is text mode again). */
	if (fb->vt && !vt_shown(fb->vt))
		em.away = 1;
	if (fb->map && fb->pristine && !em.away) {
		/* The text console is about to redraw the screen: save the
		 * last frame first (one read of device memory). */
		if (keep) {
			const canvas *shown =
				d->pages == 2 ? &fb->page[fb->front] : &fb->page[0];

			last = memfb_new(shown->width, shown->height,
					 &shown->fmt, 0);
			if (last)
				canvas_copy_rows(last->cv.pixels,
						 last->cv.stride, shown->pixels,
						 shown->stride, row_bytes(fb),
						 shown->height);
		}
		/* The console before the var: back in text mode the text
		 * console redraws and pans to its own offset, and both the
		 * offset as found and the screen go on top of that. */
		vt_close(fb->vt);
		fb->vt = NULL;
		put_orig(fb);
		put = last ? &last->cv : &fb->pristine->cv;
		canvas_copy_rows(fb->map + fb->lay.visible, fb->lay.stride,
				 put->pixels, put->stride, row_bytes(fb),
				 put->height);
		fsync(fb->fd);
	}
	vt_close(fb->vt);
	/* A clean end: the next run finds the screen as this one found it
	 * (or the last frame, with keep), nothing to put back. */
	skyrec_emergency_arm(NULL);
	if (fb->sky_path[0])
		unlink(fb->sky_path);
	em_disarm();
	em_open = 0;
	fbdev_vsync_stop(&fb->vsync);
	if (fb->map)
		munmap(fb->map, fb->map_len);
	if (fb->rmap)
		munmap(fb->rmap, fb->map_len);
	if (fb->fd >= 0)
		close(fb->fd);
	memfb_free(last);
	memfb_free(fb->pristine);
	free(fb);
}

static int sky_keep(fbdev *fb, const fbdev_opts *o);

/* Another program may paint either page: the one shown, or the first,
 * which it takes for the screen. */
static const canvas *fb_sky_seen(display *d, int k)
{
	fbdev *fb = (fbdev *)d;

	return k >= 0 && k < d->pages ? &fb->page[k] : NULL;
}

/*
 * The new sky is read beside the old one and swapped in with one atomic
 * store, while the emergency restore cannot begin (em_enter): a handler on
 * another thread waits for the swap, one on this thread copies whichever
 * sky is whole.  The sky record follows (or goes, as after fbdev_paint).
 */
static int fb_take_sky(display *d, int k, const skywatch *w)
{
	fbdev *fb = (fbdev *)d;
	const canvas *seen = fb_sky_seen(d, k);
	memfb *old = fb->pristine, *sky;

	if (!seen)
		return 0;
	sky = skywatch_read(w, old, seen);
	if (!sky)
		return errno ? -1 : 0;
	em_enter();
	fb->pristine = sky;
	fb->base.pristine = &sky->cv;
	atomic_store(&em.src, sky->cv.pixels);
	em_leave();
	memfb_free(old);
	if (sky_keep(fb, NULL) < 0) {
		skyrec_emergency_arm(NULL);
		unlink(fb->sky_path);
	}
	return 1;
}

static const display_ops fbdev_ops = {
	.back = fb_back,
	.present = fb_present,
	.poll = fb_poll,
	.close = fb_close,
	.describe = fb_describe,
	.sky_seen = fb_sky_seen,
	.take_sky = fb_take_sky,
};

/* ---- open ------------------------------------------------------------ */

/* The name of group gid from /etc/group, or "" (no NSS: the binary may
 * be static). */
static void group_name(gid_t gid, char *name, size_t len)
{
	char line[512];
	FILE *f = fopen("/etc/group", "re");

	name[0] = '\0';
	if (!f)
		return;
	while (fgets(line, sizeof(line), f)) {
		char *c1 = strchr(line, ':'), *c2, *end;
		unsigned long g;

		if (!c1 || !(c2 = strchr(c1 + 1, ':')))
			continue;
		g = strtoul(c2 + 1, &end, 10);
		if (end != c2 + 1 && *end == ':' && g == (unsigned long)gid) {
			size_t n = (size_t)(c1 - line);

			if (n >= len)
				n = len - 1;
			memcpy(name, line, n);
			name[n] = '\0';
			break;
		}
	}
	fclose(f);
}

static void say_open_error(const char *path, int e, char *err, size_t errlen)
{
	struct stat st;
	char group[64];

	switch (e) {
	case ENOENT:
		err_set(err, errlen,
			"%s: no such device (is a framebuffer driver loaded? "
			"see ls /dev/fb*)",
			path);
		break;
	case EACCES:
	case EPERM:
		if (stat(path, &st) == 0 && !(st.st_mode & S_IWGRP)) {
			err_set(err, errlen,
				"%s: permission denied (mode %04o: only its "
				"owner may write it; run as root or give the "
				"group write access)",
				path, (unsigned)(st.st_mode & 07777));
		} else if (stat(path, &st) == 0) {
			group_name(st.st_gid, group, sizeof(group));
			if (group[0])
				err_set(err, errlen,
					"%s: permission denied (join the "
					"'%s' group, the device's group, or "
					"run as root)",
					path, group);
			else
				err_set(err, errlen,
					"%s: permission denied (join the "
					"group with gid %u, the device's "
					"group, usually 'video', or run as "
					"root)",
					path, (unsigned)st.st_gid);
		} else {
			err_set(err, errlen,
				"%s: permission denied (join the 'video' "
				"group, or run as root)",
				path);
		}
		break;
	case ENXIO:
	case ENODEV:
		err_set(err, errlen,
			"%s: no framebuffer behind this device node (%s)",
			path, strerror(e));
		break;
	case EISDIR:
		err_set(err, errlen, "%s: a directory, not a framebuffer",
			path);
		break;
	default:
		err_set(err, errlen, "%s: cannot open: %s", path, strerror(e));
		break;
	}
}

/* The screeninfo, checked: 0, or -1 with errno and err. */
static int read_screen_info(fbdev *fb, char *err, size_t errlen)
{
	char why[400];
	int e;

	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &fb->orig) < 0 ||
	    ioctl(fb->fd, FBIOGET_FSCREENINFO, &fb->fix) < 0) {
		e = errno;
		if (e == ENOTTY || e == EINVAL) {
			err_set(err, errlen,
				"%s: not a framebuffer device "
				"(FBIOGET_VSCREENINFO: %s)",
				fb->path, strerror(e));
			e = ENOTTY;
		} else {
			err_set(err, errlen, "%s: cannot read the screen "
				"geometry: %s", fb->path, strerror(e));
		}
		errno = e;
		return -1;
	}
	if (fbdev_check_info(&fb->orig, &fb->fix, &fb->lay, why,
			     sizeof(why)) < 0) {
		e = errno;
		err_set(err, errlen, "%s: %s", fb->path, why);
		errno = e;
		return -1;
	}
	fb->cur = fb->orig;
	return 0;
}

/* The whole buffer mapped twice (drawing, restoring): 0, or -1 with
 * errno and err. */
static int map_buffer(fbdev *fb, char *err, size_t errlen)
{
	int e;

	fb->map_len = fb->fix.smem_len;
	fb->map = mmap(NULL, fb->map_len, PROT_READ | PROT_WRITE, MAP_SHARED,
		       fb->fd, 0);
	if (fb->map != MAP_FAILED) {
		fb->rmap = mmap(NULL, fb->map_len, PROT_READ | PROT_WRITE,
				MAP_SHARED, fb->fd, 0);
		if (fb->rmap != MAP_FAILED)
			return 0;
		e = errno;
		munmap(fb->map, fb->map_len);
		errno = e;
	}
	e = errno;
	fb->map = fb->rmap = NULL;
	err_set(err, errlen, "%s: cannot map its %zu-byte buffer (mmap: %s)",
		fb->path, fb->map_len, strerror(e));
	errno = e;
	return -1;
}

/* Whether a pan may show what it selects (fbdev_pan_trusted): 1, or 0
 * with why. */
static int pan_trusted(const fbdev *fb, char *why, size_t whylen)
{
	struct stat st;
	char card[32] = "";

	if (fstat(fb->fd, &st) == 0 && S_ISCHR(st.st_mode))
		fbdev_drm_card(NULL, fbdev_drm_fb_index(st.st_rdev), card,
			       sizeof(card));
	return fbdev_pan_trusted(&fb->fix, card, why, whylen);
}

/* ---- the sky record (skyrecord.h) ------------------------------------ */

/* Appends a line to the caller's notes (o->notes; none without). */
static void note(const fbdev_opts *o, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
static void note(const fbdev_opts *o, const char *fmt, ...)
{
	size_t used;
	va_list ap;

	if (!o || !o->notes || !o->notes_len)
		return;
	used = strlen(o->notes);
	if (used && used + 1 < o->notes_len)
		o->notes[used++] = '\n';
	va_start(ap, fmt);
	err_vset(o->notes + used, o->notes_len - used, fmt, ap);
	va_end(ap);
}

/* The device as found now, as a record of this run. */
static void sky_describe(const fbdev *fb, skyrec *r)
{
	fbdev_sky_screen(&fb->orig, &fb->lay, fb->rdev, r);
	r->pid = (int64_t)getpid();
	skyrec_boot_id(r->boot_id);
}

/* The virtual size and pan offset record r found, put back as put_orig
 * would have; the screen info read again.  0, or -1 with err when it
 * cannot be read; 1 when the device no longer has r's layout. */
static int put_found(fbdev *fb, const skyrec *r, char *err, size_t errlen)
{
	struct fb_var_screeninfo v = fb->orig, now;
	fbdev_layout was = fb->lay;
	uint32_t smem = fb->fix.smem_len;

	v.activate = FB_ACTIVATE_NOW;
	v.xoffset = r->xoffset;
	v.yoffset = r->yoffset;
	if (v.xres_virtual != r->xres_virtual ||
	    v.yres_virtual != r->yres_virtual) {
		v.xres_virtual = r->xres_virtual;
		v.yres_virtual = r->yres_virtual;
		ioctl(fb->fd, FBIOPUT_VSCREENINFO, &v);
	}
	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &now) == 0 &&
	    (now.xoffset != v.xoffset || now.yoffset != v.yoffset))
		ioctl(fb->fd, FBIOPAN_DISPLAY, &v);
	if (read_screen_info(fb, err, errlen) < 0)
		return -1;
	return fb->fix.smem_len != smem || fb->orig.xres != r->xres ||
	       fb->orig.yres != r->yres || fb->lay.stride != was.stride ||
	       memcmp(&fb->lay.fmt, &was.fmt, sizeof(was.fmt));
}

/*
 * A record a killed run left: judged (skyrec_judge), and when that run is
 * gone and the record fits the device, the virtual size and pan offset it
 * found put back and its sky shown.  Called with the lock held, before
 * the console is taken.  1 with *found and *pixels (inside *buf, to free)
 * when restored; 0 otherwise (a record that does not count is removed,
 * with a note); -1 with errno and err when the device cannot be read any
 * more.
 */
static int sky_recover(fbdev *fb, const fbdev_opts *o, skyrec *found,
		       uint8_t **buf, const uint8_t **pixels, char *err,
		       size_t errlen)
{
	char why[256];
	skyrec now;
	size_t row;
	int r;

	*buf = NULL;
	*pixels = NULL;
	if (skyrec_path(fb->rdev, fb->sky_path, sizeof(fb->sky_path)) < 0) {
		note(o, "%s: no sky record: the runtime directory's name is "
		     "too long", fb->path);
		fb->sky_path[0] = '\0';
		return 0;
	}
	r = skyrec_load(fb->sky_path, found, buf, pixels, why, sizeof(why));
	/* Another user's directory: saving there fails too, and says so. */
	if (r == 0 || (r < 0 && (errno == EACCES || errno == EPERM)))
		return 0;
	if (r < 0 && errno != EINVAL) {
		note(o, "%s: ignored: %s", fb->sky_path, why);
		return 0;
	}
	if (r < 0)
		goto remove;
	sky_describe(fb, &now);
	switch (skyrec_judge(found, &now, now.boot_id, skyrec_pid_alive, NULL,
			     why, sizeof(why))) {
	case SKYREC_LIVE:
		note(o, "%s: left alone, and no record of this run: %s",
		     fb->sky_path, why);
		/* Not this run's: neither replaced nor removed. */
		fb->sky_path[0] = '\0';
		goto free_buf;
	case SKYREC_STALE:
		goto remove;
	case SKYREC_RESTORE:
		break;
	}
	r = put_found(fb, found, err, errlen);
	if (r < 0) {
		free(*buf);
		*buf = NULL;
		*pixels = NULL;
		return -1;
	}
	if (r > 0) {
		err_set(why, sizeof(why), "the device changed its layout when "
			"its pan offset was put back");
		goto remove;
	}
	row = (size_t)found->xres * canvas_bytes_pp(&found->fmt);
	canvas_copy_rows(fb->map + fb->lay.visible, fb->lay.stride, *pixels,
			 row, row, (int)found->yres);
	fsync(fb->fd);
	fb->found_kd = found->kd_mode;
	fb->found_vt = found->vt;
	return 1;

remove:
	if (unlink(fb->sky_path) == 0 || errno == ENOENT)
		note(o, "%s: ignored and removed: %s", fb->sky_path, why);
	else
		note(o, "%s: ignored: %s (cannot remove it: %s)", fb->sky_path,
		     why, strerror(errno));
free_buf:
	free(*buf);
	*buf = NULL;
	*pixels = NULL;
	return 0;
}

/* After a restore, with the console taken (or not, no_vt): the console
 * mode the killed run found is the one to put back; says so. */
static void sky_adopt_console(fbdev *fb, const fbdev_opts *o,
			      const skyrec *found)
{
	char console[96] = "";

	if (found->kd_mode != SKYREC_NO_CONSOLE) {
		const char *mode = found->kd_mode == KD_TEXT ? "text"
							      : "graphics";

		if (fb->vt && vt_number(fb->vt) == found->vt) {
			vt_set_found_mode(fb->vt, found->kd_mode);
			snprintf(console, sizeof(console), "; tty%d goes back "
				 "to %s mode at exit", found->vt, mode);
		} else {
			snprintf(console, sizeof(console), "; tty%d stays as it "
				 "is (it was in %s mode)", found->vt, mode);
		}
	}
	note(o, "%s: put back the sky that reflect (pid %lld) left under its "
	     "water when it was killed%s", fb->path, (long long)found->pid,
	     console);
}

/* This run's record of what close puts back (before any water is drawn,
 * and again after --paint).  0, or -1 with a note. */
static int sky_keep(fbdev *fb, const fbdev_opts *o)
{
	char why[600];
	skyrec r;

	if (!fb->sky_path[0])
		return 0;
	sky_describe(fb, &r);
	if (fb->vt) {
		r.kd_mode = vt_found_mode(fb->vt);
		r.vt = vt_number(fb->vt);
	} else {
		/* A console a killed run left is still to put back. */
		r.kd_mode = fb->found_kd;
		r.vt = fb->found_vt;
	}
	if (skyrec_save(fb->sky_path, &r, &fb->pristine->cv, why,
			sizeof(why)) < 0) {
		note(o, "%s: %s (a run killed by SIGKILL would leave its water "
		     "on the screen)", fb->path, why);
		return -1;
	}
	skyrec_emergency_arm(fb->sky_path);
	return 0;
}

/* The pristine screen: the sky a restore showed, from its record (the
 * screen's copy could only be the same bytes, read slowly), else what the
 * screen shows.  0, or -1 with errno. */
static int read_pristine(fbdev *fb, const uint8_t *found_sky)
{
	fb->pristine = memfb_new((int)fb->orig.xres, (int)fb->orig.yres,
				 &fb->lay.fmt, 0);
	if (!fb->pristine)
		return -1;
	if (found_sky)
		canvas_copy_rows(fb->pristine->cv.pixels,
				 fb->pristine->cv.stride, found_sky,
				 row_bytes(fb), row_bytes(fb),
				 fb->pristine->cv.height);
	else
		canvas_copy_rows(fb->pristine->cv.pixels,
				 fb->pristine->cv.stride,
				 fb->map + fb->lay.visible, fb->lay.stride,
				 row_bytes(fb), fb->pristine->cv.height);
	fb->base.pristine = &fb->pristine->cv;
	return 0;
}

/* Two pages and a vsync if the driver can, else the one page where it
 * was found. */
static void setup_pages(fbdev *fb, const fbdev_opts *o)
{
	char why[sizeof(fb->single_why)];

	if (o && o->force_single) {
		go_single(fb, "--single-buffer");
	} else if (!pan_trusted(fb, why, sizeof(why))) {
		/* Nothing changed yet: the page as found. */
		go_single(fb, why);
	} else if (setup_double(fb) == 0) {
		fbdev_vsync_start(&fb->vsync, fb->fd, fb->vsync_timeout_ms);
	} else {
		/* A refused or undone mode change may have cleared it. */
		pristine_to(fb, &fb->page[0]);
		fsync(fb->fd);
	}
}

display *fbdev_open(const fbdev_opts *o, char *err, size_t errlen)
{
	char why[400];
	fbdev *fb;
	const char *path = o && o->path ? o->path : DEFAULT_PATH;
	struct stat st;
	skyrec found;
	uint8_t *found_buf = NULL;
	const uint8_t *found_sky = NULL;
	int e, restored;

	if (em_open) {
		err_set(err, errlen, "%s: a framebuffer is open already", path);
		errno = EBUSY;
		return NULL;
	}
	fb = calloc(1, sizeof(*fb));
	if (!fb) {
		err_set(err, errlen, "out of memory");
		errno = ENOMEM;
		return NULL;
	}
	fb->base.ops = &fbdev_ops;
	fb->path = path;
	fb->found_kd = SKYREC_NO_CONSOLE;
	fb->vsync_timeout_ms = o && o->vsync_timeout_ms > 0
				       ? o->vsync_timeout_ms
				       : DEFAULT_VSYNC_TIMEOUT_MS;
	fb->fd = open(path, O_RDWR | O_CLOEXEC);
	if (fb->fd < 0) {
		e = errno;
		say_open_error(path, e, err, errlen);
		goto free_fb;
	}
	/* Locked once it is known to be a framebuffer: two programs
	 * probing /dev/null at once are no conflict. */
	if (read_screen_info(fb, err, errlen) < 0 ||
	    fbdev_lock(fb->fd, path, err, errlen) < 0 ||
	    map_buffer(fb, err, errlen) < 0) {
		e = errno;
		goto close_fd;
	}
	fb->rdev = fstat(fb->fd, &st) == 0 ? (uint64_t)st.st_rdev : 0;
	restored = sky_recover(fb, o, &found, &found_buf, &found_sky, err,
			       errlen);
	if (restored < 0) {
		e = errno;
		goto unmap;
	}
	/* Graphics mode before the screen is read: a blinking text cursor
	 * could otherwise be in the copy. */
	if (!(o && o->no_vt)) {
		fb->vt = vt_open(why, sizeof(why));
		if (!fb->vt) {
			e = errno;
			err_set(err, errlen, "%s", why);
			goto unmap;
		}
	}
	if (restored)
		sky_adopt_console(fb, o, &found);
	if (read_pristine(fb, found_sky) < 0) {
		e = errno;
		err_set(err, errlen, "out of memory for a copy of the screen");
		goto close_vt;
	}
	free(found_buf);
	found_buf = NULL;
	fb->base.refresh_hz = fbdev_refresh_hz(&fb->orig);
	/* Before any water: a run killed from here on leaves a record. */
	sky_keep(fb, o);
	/* From here a crash or a second signal can put the screen back;
	 * armed again below once the page setup is known. */
	em_arm(fb);
	setup_pages(fb, o);
	em_arm(fb);
	em_open = 1;
	return &fb->base;

close_vt:
	vt_close(fb->vt);
unmap:
	free(found_buf);
	munmap(fb->map, fb->map_len);
	munmap(fb->rmap, fb->map_len);
close_fd:
	close(fb->fd);
free_fb:
	free(fb);
	errno = e;
	return NULL;
}

int fbdev_paint(display *d, const canvas *img, char *err, size_t errlen)
{
	fbdev *fb = (fbdev *)d;
	canvas *p;
	size_t bpp, w;
	int rows;

	if (!d || d->ops != &fbdev_ops) {
		err_set(err, errlen, "not a framebuffer display");
		errno = EINVAL;
		return -1;
	}
	p = &fb->pristine->cv;
	if (memcmp(&img->fmt, &p->fmt, sizeof(p->fmt))) {
		err_set(err, errlen,
			"the image is in format %s, the device in %s",
			canvas_format_name(&img->fmt),
			canvas_format_name(&p->fmt));
		errno = EINVAL;
		return -1;
	}
	bpp = canvas_bytes_pp(&p->fmt);
	w = (size_t)(img->width < p->width ? img->width : p->width) * bpp;
	rows = img->height < p->height ? img->height : p->height;
	/* Native 0 is black in every supported layout. */
	for (int j = 0; j < p->height; j++) {
		uint8_t *row = canvas_row(p, j);

		if (j < rows) {
			memcpy(row, canvas_row(img, j), w);
			memset(row + w, 0, row_bytes(fb) - w);
		} else {
			memset(row, 0, row_bytes(fb));
		}
	}
	for (int k = 0; k < d->pages; k++)
		pristine_to(fb, &fb->page[k]);
	fsync(fb->fd);
	/* The record follows: a run killed now should bring back img.  The
	 * record of the old sky would be wrong, so it goes if no new one
	 * can be had. */
	if (sky_keep(fb, NULL) < 0) {
		skyrec_emergency_arm(NULL);
		unlink(fb->sky_path);
	}
	return 0;
}
