/*
 * test_fbdev.c - the fbdev backend's checks as pure functions, and the
 * ways opening a device fails that need no framebuffer (the device cases
 * themselves run on real kernels: board/qemu/tests/fbdev.sh).
 */
#include "display/fbdev.h"
#include "test.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "display/fbdev_lock.h"
#include "pixels/memfb.h"

/* A consistent 800x600 screen of the named layout, rows padded by pad
 * bytes, memory for exactly the visible page. */
static void info(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f,
		 const char *name, unsigned w, unsigned h, unsigned pad)
{
	canvas_format fmt;

	memset(v, 0, sizeof(*v));
	memset(f, 0, sizeof(*f));
	if (canvas_format_by_name(name, &fmt) < 0)
		abort();
	v->xres = v->xres_virtual = w;
	v->yres = v->yres_virtual = h;
	v->bits_per_pixel = fmt.bpp;
	v->red.offset = fmt.red.offset;
	v->red.length = fmt.red.length;
	v->green.offset = fmt.green.offset;
	v->green.length = fmt.green.length;
	v->blue.offset = fmt.blue.offset;
	v->blue.length = fmt.blue.length;
	f->type = FB_TYPE_PACKED_PIXELS;
	f->visual = FB_VISUAL_TRUECOLOR;
	f->line_length = w * fmt.bpp / 8 + pad;
	f->smem_len = f->line_length * h;
}

typedef void (*mutator)(struct fb_var_screeninfo *, struct fb_fix_screeninfo *);

static void m_none(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v, (void)f;
}
static void m_pal8(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	v->bits_per_pixel = 8;
	v->red.offset = v->green.offset = v->blue.offset = 0;
	v->red.length = v->green.length = v->blue.length = 8;
	f->visual = FB_VISUAL_PSEUDOCOLOR;
}
static void m_rgb555(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->red.offset = 10;
	v->green.offset = 5;
	v->green.length = 5;
}
static void m_grey(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->grayscale = 1;
}
static void m_fourcc(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	v->grayscale = 0x56595559; /* YUYV */
	f->visual = FB_VISUAL_FOURCC;
}
static void m_msb(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->green.msb_right = 1;
}
static void m_pseudo32(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v;
	f->visual = FB_VISUAL_PSEUDOCOLOR;
}
static void m_planes(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v;
	f->type = FB_TYPE_PLANES;
}
static void m_nonstd(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->nonstd = 1;
}
static void m_direct(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v;
	f->visual = FB_VISUAL_DIRECTCOLOR;
}
static void m_xres0(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->xres = 0;
}
static void m_huge(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->xres = v->xres_virtual = MEMFB_MAX_SIDE + 1;
}
static void m_xout(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->xoffset = 1;
}
static void m_yout(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)f;
	v->yres_virtual = v->yres - 1;
}
static void m_short_line(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v;
	f->line_length -= 1;
}
static void m_small(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v;
	f->smem_len -= 1;
}
static void m_nomem(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v;
	f->smem_len = 0;
}
/* The last row needs its pixels, not its padding. */
static void m_exact(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	f->smem_len = f->line_length * (v->yres - 1) +
		      v->xres * v->bits_per_pixel / 8;
}
/* Panned into a larger virtual screen, memory for all of it. */
static void m_panned(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	v->xres_virtual = v->xres + 16;
	v->yres_virtual = v->yres * 2 + 3;
	v->xoffset = 5;
	v->yoffset = v->yres + 2;
	f->line_length = v->xres_virtual * v->bits_per_pixel / 8 + 12;
	f->smem_len = f->line_length * v->yres_virtual;
}
/* ... and one byte short of its visible page. */
static void m_panned_small(struct fb_var_screeninfo *v,
			   struct fb_fix_screeninfo *f)
{
	m_panned(v, f);
	f->smem_len = (v->yoffset + v->yres - 1) * f->line_length +
		      (v->xoffset + v->xres) * v->bits_per_pixel / 8 - 1;
}
static void m_line0(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	(void)v;
	f->line_length = 0;
}

TEST(fbdev_check_info_table)
{
	static const struct {
		const char *what, *fmt;
		unsigned w, h, pad;
		mutator mut;
		int err; /* 0: accepted */
		const char *says[3];
	} cases[] = {
		{"xrgb8888", "xrgb8888", 800, 600, 0, m_none, 0, {0}},
		{"rgb565 odd, padded", "rgb565", 23, 7, 6, m_none, 0, {0}},
		{"bgr565", "bgr565", 7, 3, 0, m_none, 0, {0}},
		{"rgb888 24 bpp", "rgb888", 7, 5, 3, m_none, 0, {0}},
		{"bgrx8888", "bgrx8888", 23, 7, 0, m_none, 0, {0}},
		{"direct colour", "xrgb8888", 23, 7, 0, m_direct, 0, {0}},
		{"exact memory", "rgb565", 23, 7, 10, m_exact, 0, {0}},
		{"panned", "xbgr8888", 23, 7, 0, m_panned, 0, {0}},
		{"line_length 0", "xrgb8888", 23, 7, 0, m_line0, 0, {0}},
		{"palette", "xrgb8888", 23, 7, 0, m_pal8, ENOTSUP,
		 {"8 bpp (palette) is not supported", "supported: xrgb8888"}},
		{"rgb555", "rgb565", 23, 7, 0, m_rgb555, ENOTSUP,
		 {"5-5-5", "found 16 bpp, red 10/5, green 5/5, blue 0/5",
		  "rgb565"}},
		{"greyscale", "xrgb8888", 23, 7, 0, m_grey, ENOTSUP,
		 {"greyscale", "supported: "}},
		{"fourcc", "xrgb8888", 23, 7, 0, m_fourcc, ENOTSUP,
		 {"fourcc 0x56595559"}},
		{"msb_right", "xrgb8888", 23, 7, 0, m_msb, ENOTSUP,
		 {"msb_right", "xrgb8888"}},
		{"pseudocolour 32", "xrgb8888", 23, 7, 0, m_pseudo32, ENOTSUP,
		 {"palette (pseudocolour) visual"}},
		{"planes", "xrgb8888", 23, 7, 0, m_planes, ENOTSUP,
		 {"not packed pixels"}},
		{"nonstd", "xrgb8888", 23, 7, 0, m_nonstd, ENOTSUP,
		 {"non-standard"}},
		{"xres 0", "xrgb8888", 23, 7, 0, m_xres0, EINVAL, {"0x7"}},
		{"too wide", "rgb565", 23, 7, 0, m_huge, EINVAL, {"out of range"}},
		{"x outside", "xrgb8888", 23, 7, 0, m_xout, EINVAL,
		 {"outside the virtual 23x7"}},
		{"y outside", "xrgb8888", 23, 7, 0, m_yout, EINVAL,
		 {"outside the virtual 23x6"}},
		{"short line", "rgb565", 23, 7, 0, m_short_line, EINVAL,
		 {"line_length 45 is shorter", "23 pixels of 2 bytes"}},
		{"small", "rgb888", 23, 7, 0, m_small, EINVAL,
		 {"too small for its own geometry", "smem_len 482 bytes",
		  "needs 483"}},
		{"no memory", "xrgb8888", 23, 7, 0, m_nomem, EINVAL,
		 {"too small", "smem_len 0 bytes"}},
		{"panned small", "xrgb8888", 23, 7, 0, m_panned_small, EINVAL,
		 {"at offset (5, 9)", "too small"}},
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		struct fb_var_screeninfo v;
		struct fb_fix_screeninfo f;
		fbdev_layout lay;
		char why[400] = "poison";
		int rc;

		info(&v, &f, cases[k].fmt, cases[k].w, cases[k].h, cases[k].pad);
		cases[k].mut(&v, &f);
		memset(&lay, 0xa5, sizeof(lay));
		errno = 0;
		rc = fbdev_check_info(&v, &f, &lay, why, sizeof(why));
		if (!cases[k].err) {
			size_t bpp = v.bits_per_pixel / 8;
			size_t stride = f.line_length ? f.line_length
						      : v.xres_virtual * bpp;

			CHECKF(rc == 0, "%s: refused: %s", cases[k].what, why);
			if (rc)
				continue;
			CHECKF(lay.stride == stride, "%s: stride %zu",
			       cases[k].what, lay.stride);
			CHECKF(lay.visible == v.yoffset * stride + v.xoffset * bpp,
			       "%s: visible at %zu", cases[k].what, lay.visible);
			CHECKF(lay.fmt.bpp == v.bits_per_pixel &&
				       lay.fmt.red.offset == v.red.offset &&
				       lay.fmt.green.length == v.green.length &&
				       lay.fmt.blue.offset == v.blue.offset,
			       "%s: format", cases[k].what);
			CHECKF(canvas_format_check(&lay.fmt, NULL, 0) == 0,
			       "%s: layout not usable", cases[k].what);
			continue;
		}
		CHECKF(rc == -1 && errno == cases[k].err,
		       "%s: rc %d errno %d (%s)", cases[k].what, rc, errno, why);
		for (size_t s = 0; s < ARRAY_LEN(cases[k].says); s++)
			if (cases[k].says[s])
				CHECKF(strstr(why, cases[k].says[s]),
				       "%s: \"%s\" lacks \"%s\"", cases[k].what,
				       why, cases[k].says[s]);
	}
}

/* The reason fits any buffer, and none at all is fine. */
TEST(fbdev_check_info_small_buffers)
{
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo f;
	char why[9];

	info(&v, &f, "xrgb8888", 23, 7, 0);
	m_pal8(&v, &f);
	memset(why, 'x', sizeof(why));
	CHECK(fbdev_check_info(&v, &f, NULL, why, 5) == -1);
	CHECK(why[4] == '\0' && why[5] == 'x');
	CHECK(fbdev_check_info(&v, &f, NULL, NULL, 0) == -1 && errno == ENOTSUP);
	info(&v, &f, "xrgb8888", 23, 7, 0);
	CHECK(fbdev_check_info(&v, &f, NULL, NULL, 0) == 0);
}

TEST(fbdev_two_pages_table)
{
	static const struct {
		const char *what;
		unsigned pages_of_memory, ypanstep, ywrapstep, ywrap;
		unsigned yres;
		int fits;
		const char *says;
	} cases[] = {
		{"two pages", 2, 1, 0, 0, 7, 1, NULL},
		{"more memory", 3, 1, 0, 0, 7, 1, NULL},
		{"step divides", 2, 7, 0, 0, 7, 1, NULL},
		{"one page", 1, 1, 0, 0, 7, 0, "holds one page only"},
		{"no pan", 2, 0, 0, 0, 7, 0, "cannot pan"},
		{"step 2 of 7", 2, 2, 0, 0, 7, 0, "does not divide"},
		{"ywrap", 2, 0, 1, 1, 7, 1, NULL},
		{"ywrap without step", 2, 0, 0, 1, 7, 0, "cannot pan"},
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		struct fb_var_screeninfo v;
		struct fb_fix_screeninfo f;
		char why[200] = "";
		int fits;

		info(&v, &f, "rgb565", 23, cases[k].yres, 4);
		f.smem_len = f.line_length * cases[k].yres *
			     cases[k].pages_of_memory;
		f.ypanstep = (unsigned short)cases[k].ypanstep;
		f.ywrapstep = (unsigned short)cases[k].ywrapstep;
		if (cases[k].ywrap)
			v.vmode |= FB_VMODE_YWRAP;
		fits = fbdev_two_pages_fit(&v, &f, f.line_length, why,
					   sizeof(why));
		CHECKF(fits == cases[k].fits, "%s: %d (%s)", cases[k].what,
		       fits, why);
		if (cases[k].says)
			CHECKF(strstr(why, cases[k].says), "%s: \"%s\"",
			       cases[k].what, why);
	}
}

/* Two pages need the second page's last pixel, not its row padding. */
TEST(fbdev_two_pages_exact_memory)
{
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo f;

	info(&v, &f, "xrgb8888", 23, 7, 8);
	f.ypanstep = 1;
	f.smem_len = f.line_length * 13 + 23 * 4;
	CHECK(fbdev_two_pages_fit(&v, &f, f.line_length, NULL, 0) == 1);
	f.smem_len--;
	CHECK(fbdev_two_pages_fit(&v, &f, f.line_length, NULL, 0) == 0);
}

/* The smaps lines of a mapping of /dev/fb0, as 6.1 kernels write them
 * (vesafb's, then a DRM fbdev emulation's shadow buffer). */
#define SMAPS_HEAD "55d0c0000000-55d0c0021000 r--p 00000000 fe:01 42 /usr/bin/x\n" \
	"Size:                132 kB\n" \
	"VmFlags: rd mr mw me dw sd \n"
#define SMAPS_FB(a, flags) a "-7f7633b7d000 rw-s 00000000 00:05 96 /dev/fb0\n" \
	"Size:               3752 kB\n" \
	"KernelPageSize:        4 kB\n" \
	"VmFlags: " flags "\n"

static int smaps_pfnmap(const char *text, uintptr_t addr)
{
	FILE *f = fmemopen((void *)(uintptr_t)text, strlen(text), "r");
	int r;

	if (!f)
		return -2;
	r = fbdev_smaps_pfnmap(f, (const void *)addr);
	fclose(f);
	return r;
}

/* Deferred I/O is told from a mapping of the device's memory by the pf
 * flag of that one mapping, not of its neighbours. */
TEST(fbdev_smaps_table)
{
	/* a path longer than a line buffer, with what looks like a mapping
	 * line where fgets cuts it */
	static char longpath[1200];
	static const struct {
		const char *what, *text;
		uintptr_t addr;
		int want;
	} cases[] = {
		{ "vesafb", SMAPS_HEAD SMAPS_FB("7f76337d3000",
		  "rd wr sh mr mw me ms pf io de ar dd sd "), 0x7f76337d3000, 1 },
		{ "pf last, no space", SMAPS_FB("7f76337d3000", "rd wr sh pf"),
		  0x7f76337d3000, 1 },
		{ "shadow buffer", SMAPS_HEAD SMAPS_FB("ffffb52c9000",
		  "rd wr sh mr mw me ms de dd "), 0xffffb52c9000, 0 },
		{ "another mapping's pf", SMAPS_FB("7f0000000000",
		  "rd wr sh pf io ") SMAPS_FB("7f1000000000", "rd wr sh de dd "),
		  0x7f1000000000, 0 },
		{ "a flag that starts with pf", SMAPS_FB("7f76337d3000",
		  "rd wr pfx "), 0x7f76337d3000, 0 },
		{ "not mapped", SMAPS_HEAD, 0x7f76337d3000, -1 },
		{ "no VmFlags line", "7f76337d3000-7f7633b7d000 rw-s 0 00:05 96 /dev/fb0\n",
		  0x7f76337d3000, -1 },
		{ "empty", "", 0x1000, -1 },
	};
	char text[2048];
	size_t n;

	for (size_t k = 0; k < ARRAY_LEN(cases); k++)
		CHECKF(smaps_pfnmap(cases[k].text, cases[k].addr) ==
			       cases[k].want,
		       "%s: %d", cases[k].what,
		       smaps_pfnmap(cases[k].text, cases[k].addr));

	memset(longpath, 'a', sizeof(longpath) - 1);
	memcpy(longpath + 511 - 5, "7f76337d3000-", 13);
	n = (size_t)snprintf(text, sizeof(text),
			     "7f0000000000-7f0000001000 r--p 0 00:05 7 /%s\n"
			     "VmFlags: rd mr \n"
			     SMAPS_FB("7f76337d4000", "rd wr sh de dd "),
			     longpath);
	CHECK(n < sizeof(text));
	CHECK(smaps_pfnmap(text, 0x7f76337d3000) == -1);
	CHECK(smaps_pfnmap(text, 0x7f76337d4000) == 0);
}

TEST(fbdev_refresh_table)
{
	/* 640x480 at 25.175 MHz (VESA DMT): 800 x 525 -> 59.94 Hz. */
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo f;

	info(&v, &f, "rgb565", 640, 480, 0);
	v.pixclock = 39722;
	v.left_margin = 48;
	v.right_margin = 16;
	v.hsync_len = 96;
	v.upper_margin = 33;
	v.lower_margin = 10;
	v.vsync_len = 2;
	CHECKF(fabs(fbdev_refresh_hz(&v) - 59.94) < 0.01, "%g",
	       fbdev_refresh_hz(&v));
	v.vmode = FB_VMODE_INTERLACED;
	CHECKF(fabs(fbdev_refresh_hz(&v) - 119.88) < 0.02, "%g",
	       fbdev_refresh_hz(&v));
	v.vmode = FB_VMODE_DOUBLE;
	CHECKF(fabs(fbdev_refresh_hz(&v) - 29.97) < 0.01, "%g",
	       fbdev_refresh_hz(&v));
	v.pixclock = 0;
	CHECK(fbdev_refresh_hz(&v) == 0);
	/* A pixclock without margins is not a timing. */
	info(&v, &f, "rgb565", 640, 480, 0);
	v.pixclock = 39722;
	CHECK(fbdev_refresh_hz(&v) == 0);
}

/* Open failures that ordinary files show; each leaves errno and a message
 * naming the path. */
TEST(fbdev_open_bad_files)
{
	char dir[] = "/tmp/fbdev-test-XXXXXX";
	char missing[64], plain[64], err[512];
	fbdev_opts o;
	int fd;

	REQUIRE(mkdtemp(dir));
	snprintf(missing, sizeof(missing), "%s/fb9", dir);
	snprintf(plain, sizeof(plain), "%s/plain", dir);
	fd = open(plain, O_CREAT | O_WRONLY, 0666);
	REQUIRE(fd >= 0);
	CHECK(write(fd, "0123456789abcdef", 16) == 16);
	close(fd);

	static const struct {
		int which; /* 0 missing, 1 plain file, 2 /dev/null, 3 dir */
		int err;
		const char *says;
	} cases[] = {
		{0, ENOENT, "no such device"},
		{1, ENOTTY, "not a framebuffer device"},
		{2, ENOTTY, "not a framebuffer device"},
		{3, EISDIR, "a directory, not a framebuffer"},
	};
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const char *path = cases[k].which == 0   ? missing
				   : cases[k].which == 1 ? plain
				   : cases[k].which == 2 ? "/dev/null"
							 : dir;
		display *d;

		memset(&o, 0, sizeof(o));
		o.path = path;
		o.no_vt = 1;
		strcpy(err, "poison");
		errno = 0;
		d = fbdev_open(&o, err, sizeof(err));
		CHECKF(!d && errno == cases[k].err, "%s: errno %d", path, errno);
		CHECKF(strstr(err, path) && strstr(err, cases[k].says),
		       "%s: \"%s\"", path, err);
		display_close(d, 0);
	}
	/* Without write permission (root is never refused: skipped). */
	if (geteuid() != 0) {
		display *d;

		REQUIRE(chmod(plain, 0444) == 0);
		memset(&o, 0, sizeof(o));
		o.path = plain;
		o.no_vt = 1;
		d = fbdev_open(&o, err, sizeof(err));
		CHECKF(!d && errno == EACCES, "errno %d", errno);
		CHECKF(strstr(err, "permission denied"), "\"%s\"", err);
		display_close(d, 0);
	}
	unlink(plain);
	rmdir(dir);
}

/* A second open of a locked device is refused, naming the holder; the
 * lock goes with the holder's file. */
TEST(fbdev_lock_names_the_holder)
{
	char path[] = "/tmp/fbdev-lock-XXXXXX";
	char err[200] = "", want[64];
	int a = mkstemp(path), b, c;

	REQUIRE(a >= 0);
	b = open(path, O_RDWR);
	REQUIRE(b >= 0);
	CHECK(fbdev_lock(a, path, err, sizeof(err)) == 0);
	errno = 0;
	CHECK(fbdev_lock(b, path, err, sizeof(err)) == -1 && errno == EBUSY);
	snprintf(want, sizeof(want), " (pid %ld)", (long)getpid());
	CHECKF(!strncmp(err, path, strlen(path)) && strstr(err, ": in use by ") &&
	       strstr(err, want) && !strchr(err, '\n'),
	       "\"%s\"", err);
	close(a);
	CHECK(fbdev_lock(b, path, err, sizeof(err)) == 0);
	c = open(path, O_RDWR);
	REQUIRE(c >= 0);
	CHECK(fbdev_lock(c, path, err, sizeof(err)) == -1 && errno == EBUSY);
	close(c);
	close(b);
	unlink(path);
}

static canvas *no_back(display *d)
{
	(void)d;
	return NULL;
}

/* fbdev_paint only paints fbdev displays; the emergency restore without
 * anything open does nothing. */
TEST(fbdev_paint_refuses_others)
{
	static const display_ops ops = {.back = no_back};
	display other = {.ops = &ops};
	memfb *img = memfb_new(7, 3, &(canvas_format){32, {16, 8}, {8, 8}, {0, 8}}, 0);
	char err[200] = "";

	REQUIRE(img);
	errno = 0;
	CHECK(fbdev_paint(&other, &img->cv, err, sizeof(err)) == -1 &&
	      errno == EINVAL && strstr(err, "not a framebuffer"));
	CHECK(fbdev_paint(NULL, &img->cv, err, sizeof(err)) == -1);
	fbdev_emergency_restore();
	fbdev_emergency_restore();
	memfb_free(img);
}

/* ---- the vsync bound: a blocking call of this thread is interrupted ---- */

static int read_pipe(void *fdp)
{
	char c;

	return (int)read(*(int *)fdp, &c, 1);
}

static int answer(void *arg)
{
	(void)arg;
	errno = EDOM;
	return 42;
}

#define MS 1000000LL

TEST(fbdev_bound_interrupts_a_blocked_call)
{
	fbdev_bound b;
	int64_t took;
	int p[2], r;
	struct pollfd pf;

	REQUIRE(pipe(p) == 0);
	REQUIRE(fbdev_bound_init(&b) == 0);
	/* Nothing will ever be written: the read blocks until the timer. */
	errno = 0;
	r = fbdev_bound_call(&b, read_pipe, &p[0], 50, &took);
	CHECKF(r == -1 && errno == EINTR, "r %d errno %d", r, errno);
	CHECKF(took >= 50 * MS && took < 450 * MS, "took %lld ns",
	       (long long)took);
	/* A quick call: its result and errno, and the timer disarmed after
	 * it (a wait right after is not interrupted). */
	r = fbdev_bound_call(&b, answer, NULL, 50, &took);
	CHECKF(r == 42 && errno == EDOM && took < 200 * MS, "r %d took %lld",
	       r, (long long)took);
	pf.fd = p[0];
	pf.events = POLLIN;
	errno = 0;
	CHECKF(poll(&pf, 1, 120) == 0, "poll: errno %d", errno);
	/* Without a timer the call just runs. */
	r = fbdev_bound_call(NULL, answer, NULL, 50, &took);
	CHECK(r == 42);
	fbdev_bound_fini(&b);
	fbdev_bound_fini(NULL);
	close(p[0]);
	close(p[1]);
}

struct bound_thread {
	int fd, r, err;
	int64_t took;
	atomic_int done;
};

static void *bounded_in_thread(void *arg)
{
	struct bound_thread *t = arg;
	fbdev_bound b;

	if (fbdev_bound_init(&b) < 0) {
		t->err = errno;
		t->r = -2;
		return NULL;
	}
	t->r = fbdev_bound_call(&b, read_pipe, &t->fd, 40, &t->took);
	t->err = errno;
	fbdev_bound_fini(&b);
	atomic_store(&t->done, 1);
	return NULL;
}

/* The signal goes to the thread that waits, not to the process (whose
 * main thread would take it and leave the wait blocked). */
TEST(fbdev_bound_aims_at_its_thread)
{
	struct bound_thread t = {0};
	pthread_t th;
	int p[2];

	REQUIRE(pipe(p) == 0);
	t.fd = p[0];
	REQUIRE(pthread_create(&th, NULL, bounded_in_thread, &t) == 0);
	/* Should the signal go astray, the read is freed by a byte after
	 * 2 s (and the checks below fail) instead of hanging the tests. */
	for (int i = 0; i < 200 && !atomic_load(&t.done); i++)
		usleep(10000);
	if (!atomic_load(&t.done))
		CHECK(write(p[1], "x", 1) == 1);
	pthread_join(th, NULL);
	CHECKF(t.r == -1 && t.err == EINTR, "r %d errno %d", t.r, t.err);
	CHECKF(t.took >= 40 * MS && t.took < 440 * MS, "took %lld ns",
	       (long long)t.took);
	close(p[0]);
	close(p[1]);
}
