/*
 * fbdev.c - /dev/fbN: checks, mapping, pages by panning, bounded vsync,
 * restore on every way out.
 *
 * What the drivers in the qemu board do (Debian 6.1, board/qemu):
 * vesafb cannot pan unless booted with video=vesafb:ypan and a VBE BIOS
 * with a protected-mode interface, answers FBIOPUT_VSCREENINFO without a
 * check_var by returning its current var unchanged (so the result is read
 * back, never trusted), and has no FBIO_WAITFORVSYNC (ENOTTY).  The DRM
 * fbdev emulation allocates yres_virtual = yres unless drm_kms_helper's
 * drm_fbdev_overalloc is 200, refuses a larger virtual height (EINVAL),
 * pans by an atomic commit, and answers FBIO_WAITFORVSYNC at once when the
 * CRTC has no vblank interrupt (bochs).
 */
#include "display/fbdev.h"
#include "base/clock.h"
#include "base/err.h"

#include <errno.h>
#include <fcntl.h>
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
#include "display/vt.h"

#ifndef FBIO_WAITFORVSYNC
#define FBIO_WAITFORVSYNC _IOW('F', 0x20, __u32)
#endif

#define DEFAULT_PATH "/dev/fb0"
#define DEFAULT_VSYNC_TIMEOUT_MS 100
/* Two calls returning closer together than this did not wait for a
 * vblank: no display refreshes at 2 kHz. */
#define VSYNC_NOWAIT_NS 500000

enum vsync_state { VSYNC_UNTRIED, VSYNC_ON, VSYNC_OFF };

typedef struct fbdev {
	display base; /* first: display * and fbdev * convert */
	int fd;
	const char *path;
	struct fb_var_screeninfo orig; /* as found, restored at close */
	struct fb_var_screeninfo cur;  /* as set up (pages, offsets) */
	struct fb_fix_screeninfo fix;
	fbdev_layout lay;
	uint8_t *map;
	size_t map_len;
	memfb *pristine;
	vt *vt;
	int did_put;   /* the var was changed: FBIOPUT the original back */
	int panned;    /* the pan offset may differ: FBIOPAN it back */
	canvas page[2];
	int front;     /* the page shown, when pages == 2 */
	enum vsync_state vsync;
	int vsync_timeout_ms;
	fbdev_bound bound;
	int have_bound;
	char single_why[128]; /* why there is one page */
	char vsync_why[96];   /* why there is no vsync */
	char desc[320];
} fbdev;

/* ---- the emergency copy of what close would do ---------------------- */

enum { EM_NONE, EM_PAN, EM_PUT };

static struct {
	volatile sig_atomic_t armed;
	/* Switched to another console: the screen and the var are its. */
	volatile sig_atomic_t away;
	int fd;
	int restore; /* EM_* */
	struct fb_var_screeninfo var;
	uint8_t *dst;       /* the original page in the mapping */
	size_t dst_stride;
	const uint8_t *src; /* pristine */
	size_t src_stride, row_bytes;
	int rows;
} em;

static int em_open; /* an fbdev display is open (not touched by handlers) */

static void em_arm(const fbdev *fb)
{
	em.armed = 0;
	atomic_signal_fence(memory_order_seq_cst);
	em.fd = fb->fd;
	em.restore = fb->did_put ? EM_PUT : fb->panned ? EM_PAN : EM_NONE;
	em.var = fb->orig;
	em.var.activate = FB_ACTIVATE_NOW;
	em.dst = fb->map + fb->lay.visible;
	em.dst_stride = fb->lay.stride;
	em.src = fb->pristine->cv.pixels;
	em.src_stride = fb->pristine->cv.stride;
	em.row_bytes = (size_t)fb->pristine->cv.width *
		       canvas_bytes_pp(&fb->pristine->cv.fmt);
	em.rows = fb->pristine->cv.height;
	em.away = fb->vt && !vt_shown(fb->vt);
	atomic_signal_fence(memory_order_seq_cst);
	em.armed = 1;
}

static void em_disarm(void)
{
	em.armed = 0;
	atomic_signal_fence(memory_order_seq_cst);
}

void fbdev_emergency_restore(void)
{
	if (!em.armed) {
		vt_emergency_restore();
		return;
	}
	em.armed = 0;
	atomic_signal_fence(memory_order_seq_cst);
	if (em.away) {
		vt_emergency_restore();
		return;
	}
	if (em.restore == EM_PUT)
		ioctl(em.fd, FBIOPUT_VSCREENINFO, &em.var);
	else if (em.restore == EM_PAN)
		ioctl(em.fd, FBIOPAN_DISPLAY, &em.var);
	/* KD_TEXT makes the text console redraw the screen: the pristine
	 * screen goes on top of it, afterwards. */
	vt_emergency_restore();
	for (int j = 0; j < em.rows; j++)
		memcpy(em.dst + (size_t)j * em.dst_stride,
		       em.src + (size_t)j * em.src_stride, em.row_bytes);
	fsync(em.fd);
}

/* ---- pure checks ----------------------------------------------------- */

static const char *visual_name(unsigned visual)
{
	switch (visual) {
	case FB_VISUAL_MONO01:
	case FB_VISUAL_MONO10:
		return "monochrome";
	case FB_VISUAL_PSEUDOCOLOR:
	case FB_VISUAL_STATIC_PSEUDOCOLOR:
		return "palette (pseudocolour)";
	case FB_VISUAL_FOURCC:
		return "fourcc";
	default:
		return "unknown";
	}
}

int fbdev_check_info(const struct fb_var_screeninfo *v,
		     const struct fb_fix_screeninfo *f, fbdev_layout *out,
		     char *why, size_t whylen)
{
	char reason[200];
	canvas_format fmt;
	uint64_t bpp, stride, need;

	memset(&fmt, 0, sizeof(fmt));
	fmt.bpp = v->bits_per_pixel;
	fmt.red.offset = v->red.offset;
	fmt.red.length = v->red.length;
	fmt.green.offset = v->green.offset;
	fmt.green.length = v->green.length;
	fmt.blue.offset = v->blue.offset;
	fmt.blue.length = v->blue.length;

	if (f->type != FB_TYPE_PACKED_PIXELS) {
		err_set(why, whylen,
		    "unsupported memory layout (type %u, not packed pixels); "
		    "supported: packed pixels as %s",
		    f->type, canvas_format_names());
		goto unsupported;
	}
	if (v->grayscale == 1) {
		err_set(why, whylen,
		    "unsupported pixel layout: greyscale %u bpp; supported: %s",
		    v->bits_per_pixel, canvas_format_names());
		goto unsupported;
	}
	if (v->grayscale > 1 || f->visual == FB_VISUAL_FOURCC) {
		err_set(why, whylen,
		    "unsupported pixel layout: fourcc 0x%08x; supported: %s",
		    v->grayscale, canvas_format_names());
		goto unsupported;
	}
	if (v->nonstd) {
		err_set(why, whylen,
		    "unsupported pixel layout: non-standard format %u; "
		    "supported: %s",
		    v->nonstd, canvas_format_names());
		goto unsupported;
	}
	if (canvas_format_check(&fmt, reason, sizeof(reason)) < 0) {
		/* reason ends with the supported layouts */
		err_set(why, whylen,
		    "unsupported pixel layout (found %u bpp, red %u/%u, "
		    "green %u/%u, blue %u/%u as offset/length): %s",
		    v->bits_per_pixel, v->red.offset, v->red.length,
		    v->green.offset, v->green.length, v->blue.offset,
		    v->blue.length, reason);
		goto unsupported;
	}
	if (v->red.msb_right || v->green.msb_right || v->blue.msb_right) {
		err_set(why, whylen,
		    "unsupported pixel layout: %s with bit-reversed channels "
		    "(msb_right); supported: %s",
		    canvas_format_name(&fmt), canvas_format_names());
		goto unsupported;
	}
	if (f->visual != FB_VISUAL_TRUECOLOR &&
	    f->visual != FB_VISUAL_DIRECTCOLOR) {
		err_set(why, whylen,
		    "unsupported pixel layout: %s visual (%u) at %u bpp; "
		    "supported: true colour %s",
		    visual_name(f->visual), f->visual, v->bits_per_pixel,
		    canvas_format_names());
		goto unsupported;
	}

	bpp = fmt.bpp / 8;
	if (v->xres < 1 || v->yres < 1 || v->xres > MEMFB_MAX_SIDE ||
	    v->yres > MEMFB_MAX_SIDE) {
		err_set(why, whylen, "visible size %ux%u is out of range (1..%d)",
		    v->xres, v->yres, MEMFB_MAX_SIDE);
		goto inconsistent;
	}
	if (v->xres_virtual < v->xres || v->yres_virtual < v->yres ||
	    v->xoffset > v->xres_virtual - v->xres ||
	    v->yoffset > v->yres_virtual - v->yres) {
		err_set(why, whylen,
		    "the visible %ux%u area at offset (%u, %u) lies outside "
		    "the virtual %ux%u screen",
		    v->xres, v->yres, v->xoffset, v->yoffset, v->xres_virtual,
		    v->yres_virtual);
		goto inconsistent;
	}
	stride = f->line_length ? f->line_length : v->xres_virtual * bpp;
	if (stride < v->xres_virtual * bpp) {
		err_set(why, whylen,
		    "line_length %u is shorter than the virtual width, %u "
		    "pixels of %u bytes",
		    f->line_length, v->xres_virtual, (unsigned)bpp);
		goto inconsistent;
	}
	need = ((uint64_t)v->yoffset + v->yres - 1) * stride +
	       ((uint64_t)v->xoffset + v->xres) * bpp;
	if (need > f->smem_len) {
		err_set(why, whylen,
		    "the buffer is too small for its own geometry: smem_len "
		    "%u bytes, but the visible %ux%u page at offset (%u, %u) "
		    "with line_length %llu needs %llu",
		    f->smem_len, v->xres, v->yres, v->xoffset, v->yoffset,
		    (unsigned long long)stride, (unsigned long long)need);
		goto inconsistent;
	}
	if (out) {
		out->fmt = fmt;
		out->stride = (size_t)stride;
		out->visible = (size_t)(v->yoffset * stride + v->xoffset * bpp);
	}
	return 0;

unsupported:
	errno = ENOTSUP;
	return -1;
inconsistent:
	errno = EINVAL;
	return -1;
}

int fbdev_two_pages_fit(const struct fb_var_screeninfo *v,
			const struct fb_fix_screeninfo *f, size_t stride,
			char *why, size_t whylen)
{
	uint64_t bpp = v->bits_per_pixel / 8;
	uint64_t need = (2 * (uint64_t)v->yres - 1) * stride +
			((uint64_t)v->xoffset + v->xres) * bpp;
	unsigned step = f->ypanstep;

	if (need > f->smem_len) {
		err_set(why, whylen,
		    "the buffer holds one page only: %u bytes, two need %llu",
		    f->smem_len, (unsigned long long)need);
		return 0;
	}
	if ((v->vmode & FB_VMODE_YWRAP) && f->ywrapstep)
		step = f->ywrapstep;
	if (!step) {
		err_set(why, whylen, "the driver cannot pan: ypanstep is 0");
		return 0;
	}
	if (v->yres % step) {
		err_set(why, whylen,
		    "the pan step %u does not divide the height %u", step,
		    v->yres);
		return 0;
	}
	return 1;
}

double fbdev_refresh_hz(const struct fb_var_screeninfo *v)
{
	double htotal, vtotal, hz;

	if (!v->pixclock)
		return 0;
	htotal = (double)v->left_margin + v->xres + v->right_margin +
		 v->hsync_len;
	vtotal = (double)v->upper_margin + v->yres + v->lower_margin +
		 v->vsync_len;
	/* Without any margins these are not timings: a driver that fills in
	 * a pixclock alone knows nothing about the refresh. */
	if (htotal == v->xres || vtotal == v->yres)
		return 0;
	if (v->vmode & FB_VMODE_INTERLACED)
		vtotal /= 2;
	if (v->vmode & FB_VMODE_DOUBLE)
		vtotal *= 2;
	hz = 1e12 / ((double)v->pixclock * htotal * vtotal);
	return hz;
}

/* ---- helpers over an open device ------------------------------------- */

static size_t row_bytes(const fbdev *fb)
{
	return (size_t)fb->pristine->cv.width * canvas_bytes_pp(&fb->lay.fmt);
}

static void copy_rows(uint8_t *dst, size_t dst_stride, const uint8_t *src,
		      size_t src_stride, size_t bytes, int rows)
{
	for (int j = 0; j < rows; j++)
		memcpy(dst + (size_t)j * dst_stride,
		       src + (size_t)j * src_stride, bytes);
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
	copy_rows(c->pixels, c->stride, fb->pristine->cv.pixels,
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
	if (ioctl(fb->fd, FBIOPAN_DISPLAY, &pv) < 0)
		return -1;
	fb->cur.xoffset = pv.xoffset;
	fb->cur.yoffset = pv.yoffset;
	return 0;
}

static void put_orig(fbdev *fb)
{
	struct fb_var_screeninfo v = fb->orig;

	v.activate = FB_ACTIVATE_NOW;
	if (fb->did_put)
		ioctl(fb->fd, FBIOPUT_VSCREENINFO, &v);
	else if (fb->panned)
		ioctl(fb->fd, FBIOPAN_DISPLAY, &v);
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
		if (ioctl(fb->fd, FBIOPUT_VSCREENINFO, &v) < 0) {
			snprintf(why, sizeof(why),
				 "the driver refused a virtual height of %u: %s",
				 2 * fb->orig.yres, strerror(errno));
			go_single(fb, why);
			return -1;
		}
		fb->did_put = 1;
		if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &v) < 0 ||
		    ioctl(fb->fd, FBIOGET_FSCREENINFO, &fix) < 0 ||
		    v.yres_virtual < 2 * v.yres || v.xres != fb->orig.xres ||
		    v.yres != fb->orig.yres ||
		    fbdev_check_info(&v, &fix, &lay, NULL, 0) < 0 ||
		    memcmp(&lay.fmt, &fb->lay.fmt, sizeof(lay.fmt)) ||
		    lay.stride != fb->lay.stride || fix.smem_len != fb->fix.smem_len ||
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

static void on_bound_timer(int sig)
{
	(void)sig;
}

int fbdev_bound_init(fbdev_bound *b)
{
	struct sigevent sev;
	struct sigaction sa;

	memset(b, 0, sizeof(*b));
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_bound_timer;
	sigemptyset(&sa.sa_mask);
	sa.sa_flags = 0; /* no SA_RESTART: the call must see EINTR */
	if (sigaction(SIGRTMIN, &sa, &b->old) < 0)
		return -1;
	/* To this thread, not to the process: another thread (a renderer)
	 * could otherwise take the signal and the call would go on. */
	memset(&sev, 0, sizeof(sev));
	sev.sigev_notify = SIGEV_THREAD_ID;
	sev.sigev_signo = SIGRTMIN;
#ifdef sigev_notify_thread_id
	sev.sigev_notify_thread_id = (pid_t)syscall(SYS_gettid);
#else
	sev._sigev_un._tid = (pid_t)syscall(SYS_gettid);
#endif
	if (timer_create(CLOCK_MONOTONIC, &sev, &b->timer) < 0) {
		int e = errno;

		sigaction(SIGRTMIN, &b->old, NULL);
		errno = e;
		return -1;
	}
	return 0;
}

static void bound_arm(fbdev_bound *b, int64_t ns)
{
	struct itimerspec it;

	memset(&it, 0, sizeof(it));
	it.it_value.tv_sec = (time_t)(ns / 1000000000);
	it.it_value.tv_nsec = (long)(ns % 1000000000);
	timer_settime(b->timer, 0, &it, NULL);
}

int fbdev_bound_call(fbdev_bound *b, int (*fn)(void *), void *arg,
		     int timeout_ms, int64_t *took_ns)
{
	int64_t t0 = clock_mono_ns();
	int r, e;

	if (b)
		bound_arm(b, (int64_t)timeout_ms * 1000000);
	r = fn(arg);
	e = errno;
	if (b)
		bound_arm(b, 0);
	*took_ns = clock_mono_ns() - t0;
	errno = e;
	return r;
}

void fbdev_bound_fini(fbdev_bound *b)
{
	timer_delete(b->timer);
	sigaction(SIGRTMIN, &b->old, NULL);
}

static int wait_for_vsync(void *fbp)
{
	const fbdev *fb = fbp;
	__u32 crtc = 0;

	return ioctl(fb->fd, FBIO_WAITFORVSYNC, &crtc);
}

/* One bounded wait.  Returns its duration, or -1 (and vsync off) when it
 * failed or ran past the bound. */
static int64_t vsync_wait(fbdev *fb)
{
	int64_t bound = (int64_t)fb->vsync_timeout_ms * 1000000, dt;
	int r, e;

	r = fbdev_bound_call(fb->have_bound ? &fb->bound : NULL,
			     wait_for_vsync, fb, fb->vsync_timeout_ms, &dt);
	e = errno;
	if (dt >= bound) {
		snprintf(fb->vsync_why, sizeof(fb->vsync_why),
			 "a wait took %lld ms, over the %d ms bound",
			 (long long)(dt / 1000000), fb->vsync_timeout_ms);
		fb->vsync = VSYNC_OFF;
		return -1;
	}
	/* EINTR before the bound: another signal (a console switch, a
	 * stop request); this frame just goes out without the wait. */
	if (r < 0 && e != EINTR) {
		snprintf(fb->vsync_why, sizeof(fb->vsync_why),
			 "FBIO_WAITFORVSYNC: %s", strerror(e));
		fb->vsync = VSYNC_OFF;
		return -1;
	}
	return dt;
}

static void vsync_probe(fbdev *fb)
{
	int64_t a, b;

	fb->vsync = VSYNC_ON;
	if (vsync_wait(fb) < 0)
		return;
	a = vsync_wait(fb);
	if (a < 0)
		return;
	b = vsync_wait(fb);
	if (b < 0)
		return;
	if (a < VSYNC_NOWAIT_NS && b < VSYNC_NOWAIT_NS) {
		snprintf(fb->vsync_why, sizeof(fb->vsync_why),
			 "the driver returns without waiting");
		fb->vsync = VSYNC_OFF;
	}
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
	if (fb->vsync == VSYNC_ON)
		vsync_wait(fb);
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
			if (ioctl(fb->fd, FBIOPUT_VSCREENINFO, &want) < 0 ||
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
	if (ioctl(fb->fd, FBIOPAN_DISPLAY, &v) == 0)
		return;
	/* It stays where the other console put it: draw there. */
	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &v) == 0) {
		struct fb_fix_screeninfo fix;

		if (ioctl(fb->fd, FBIOGET_FSCREENINFO, &fix) == 0 &&
		    v.xres == fb->cur.xres && v.yres == fb->cur.yres &&
		    fix.smem_len <= fb->map_len &&
		    fbdev_check_info(&v, &fix, &lay, NULL, 0) == 0 &&
		    lay.stride == fb->lay.stride &&
		    !memcmp(&lay.fmt, &fb->lay.fmt, sizeof(lay.fmt))) {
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
	active = vt_poll(fb->vt, &acquired);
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
	if (d->pages == 2 && fb->vsync == VSYNC_ON)
		snprintf(buffers, sizeof(buffers),
			 "double buffer (pan) + vsync");
	else if (d->pages == 2)
		snprintf(buffers, sizeof(buffers),
			 "double buffer (pan), no vsync (%s)", fb->vsync_why);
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
				copy_rows(last->cv.pixels, last->cv.stride,
					  shown->pixels, shown->stride,
					  row_bytes(fb), shown->height);
		}
		put_orig(fb);
		vt_close(fb->vt);
		fb->vt = NULL;
		put = last ? &last->cv : &fb->pristine->cv;
		copy_rows(fb->map + fb->lay.visible, fb->lay.stride,
			  put->pixels, put->stride, row_bytes(fb), put->height);
		fsync(fb->fd);
	}
	vt_close(fb->vt);
	em_disarm();
	em_open = 0;
	if (fb->have_bound)
		fbdev_bound_fini(&fb->bound);
	if (fb->map)
		munmap(fb->map, fb->map_len);
	if (fb->fd >= 0)
		close(fb->fd);
	memfb_free(last);
	memfb_free(fb->pristine);
	free(fb);
}

static const display_ops fbdev_ops = {
	.back = fb_back,
	.present = fb_present,
	.poll = fb_poll,
	.close = fb_close,
	.describe = fb_describe,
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
		snprintf(err, errlen,
			 "%s: no such device (is a framebuffer driver loaded? "
			 "see ls /dev/fb*)",
			 path);
		break;
	case EACCES:
	case EPERM:
		if (stat(path, &st) == 0 && !(st.st_mode & S_IWGRP)) {
			snprintf(err, errlen,
				 "%s: permission denied (mode %04o: only its "
				 "owner may write it; run as root or give the "
				 "group write access)",
				 path, (unsigned)(st.st_mode & 07777));
		} else if (stat(path, &st) == 0) {
			group_name(st.st_gid, group, sizeof(group));
			if (group[0])
				snprintf(err, errlen,
					 "%s: permission denied (join the "
					 "'%s' group, the device's group, or "
					 "run as root)",
					 path, group);
			else
				snprintf(err, errlen,
					 "%s: permission denied (join the "
					 "group with gid %u, the device's "
					 "group, usually 'video', or run as "
					 "root)",
					 path, (unsigned)st.st_gid);
		} else {
			snprintf(err, errlen,
				 "%s: permission denied (join the 'video' "
				 "group, or run as root)",
				 path);
		}
		break;
	case ENXIO:
	case ENODEV:
		snprintf(err, errlen,
			 "%s: no framebuffer behind this device node (%s)",
			 path, strerror(e));
		break;
	case EISDIR:
		snprintf(err, errlen, "%s: a directory, not a framebuffer",
			 path);
		break;
	default:
		snprintf(err, errlen, "%s: cannot open: %s", path, strerror(e));
		break;
	}
}

display *fbdev_open(const fbdev_opts *o, char *err, size_t errlen)
{
	char why[400];
	fbdev *fb;
	const char *path = o && o->path ? o->path : DEFAULT_PATH;
	int e;

	if (em_open) {
		snprintf(err, errlen, "%s: a framebuffer is open already", path);
		errno = EBUSY;
		return NULL;
	}
	fb = calloc(1, sizeof(*fb));
	if (!fb) {
		snprintf(err, errlen, "out of memory");
		errno = ENOMEM;
		return NULL;
	}
	fb->base.ops = &fbdev_ops;
	fb->path = path;
	fb->vsync_timeout_ms = o && o->vsync_timeout_ms > 0
				       ? o->vsync_timeout_ms
				       : DEFAULT_VSYNC_TIMEOUT_MS;
	fb->fd = open(path, O_RDWR | O_CLOEXEC);
	if (fb->fd < 0) {
		e = errno;
		say_open_error(path, e, err, errlen);
		goto free_fb;
	}
	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &fb->orig) < 0 ||
	    ioctl(fb->fd, FBIOGET_FSCREENINFO, &fb->fix) < 0) {
		e = errno;
		if (e == ENOTTY || e == EINVAL) {
			snprintf(err, errlen,
				 "%s: not a framebuffer device "
				 "(FBIOGET_VSCREENINFO: %s)",
				 path, strerror(e));
			e = ENOTTY;
		} else {
			snprintf(err, errlen, "%s: cannot read the screen "
				 "geometry: %s", path, strerror(e));
		}
		goto close_fd;
	}
	if (fbdev_check_info(&fb->orig, &fb->fix, &fb->lay, why,
			     sizeof(why)) < 0) {
		e = errno;
		snprintf(err, errlen, "%s: %s", path, why);
		goto close_fd;
	}
	fb->cur = fb->orig;
	fb->map_len = fb->fix.smem_len;
	fb->map = mmap(NULL, fb->map_len, PROT_READ | PROT_WRITE, MAP_SHARED,
		       fb->fd, 0);
	if (fb->map == MAP_FAILED) {
		e = errno;
		fb->map = NULL;
		snprintf(err, errlen,
			 "%s: cannot map its %zu-byte buffer (mmap: %s)",
			 path, fb->map_len, strerror(e));
		goto close_fd;
	}
	/* Graphics mode before the screen is read: a blinking text cursor
	 * could otherwise be in the copy. */
	if (!(o && o->no_vt)) {
		fb->vt = vt_open(why, sizeof(why));
		if (!fb->vt) {
			e = errno;
			snprintf(err, errlen, "%s", why);
			goto unmap;
		}
	}
	fb->pristine = memfb_new((int)fb->orig.xres, (int)fb->orig.yres,
				 &fb->lay.fmt, 0);
	if (!fb->pristine) {
		e = errno;
		snprintf(err, errlen, "out of memory for a copy of the screen");
		goto close_vt;
	}
	copy_rows(fb->pristine->cv.pixels, fb->pristine->cv.stride,
		  fb->map + fb->lay.visible, fb->lay.stride, row_bytes(fb),
		  fb->pristine->cv.height);
	fb->base.pristine = &fb->pristine->cv;
	fb->base.refresh_hz = fbdev_refresh_hz(&fb->orig);
	/* From here a crash or a second signal can put the screen back;
	 * armed again below once the page setup is known. */
	em_arm(fb);

	fb->vsync_why[0] = '\0';
	if (o && o->force_single) {
		go_single(fb, "--single-buffer");
	} else if (setup_double(fb) == 0) {
		/* Without a timer only the slow-call rule bounds the waits. */
		fb->have_bound = fbdev_bound_init(&fb->bound) == 0;
		vsync_probe(fb);
	} else {
		/* A refused or undone mode change may have cleared it. */
		pristine_to(fb, &fb->page[0]);
		fsync(fb->fd);
	}
	em_arm(fb);
	em_open = 1;
	return &fb->base;

close_vt:
	vt_close(fb->vt);
unmap:
	munmap(fb->map, fb->map_len);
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
		snprintf(err, errlen, "not a framebuffer display");
		errno = EINVAL;
		return -1;
	}
	p = &fb->pristine->cv;
	if (memcmp(&img->fmt, &p->fmt, sizeof(p->fmt))) {
		snprintf(err, errlen,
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
	return 0;
}
