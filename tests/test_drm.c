/*
 * test_drm.c - the DRM display's choices as pure functions (which output,
 * which format, whether a buffer fits, the refresh rate, missed vblanks,
 * the screen its sky record describes), and opening a device that is not
 * there or not DRM (the device cases run on vkms: board/qemu/tests/drm.sh).
 */
#include "display/drm.h"
#include "display/fbdev.h"
#include "test.h"

#include <errno.h>
#include <linux/kd.h>
#include <string.h>
#include <sys/sysmacros.h>

static drm_conn_info conn(uint32_t id, uint32_t enc, int connected,
			  const char *name)
{
	drm_conn_info c;

	memset(&c, 0, sizeof(c));
	c.id = id;
	c.encoder_id = enc;
	c.connected = connected;
	c.nmodes = connected ? 5 : 0;
	snprintf(c.name, sizeof(c.name), "%s", name);
	return c;
}

/* Two CRTCs; the console is on the second, reached from the connector
 * listed second; the first connected connector drives nothing. */
TEST(drm_pick_output_finds_the_console)
{
	drm_conn_info conns[3] = { conn(10, 0, 1, "HDMI-A-1"),
				   conn(11, 21, 1, "HDMI-A-2"),
				   conn(12, 20, 0, "DP-1") };
	drm_enc_info encs[2] = { { 20, 30 }, { 21, 31 } };
	drm_crtc_info crtcs[2] = { { 30, 0, 0 }, { 31, 77, 1 } };
	size_t c = 99, k = 99;
	char why[300];

	REQUIRE(drm_pick_output(conns, 3, encs, 2, crtcs, 2, &c, &k, why,
				sizeof(why)) == 0);
	CHECK(c == 1 && k == 1);
	/* an output with a mode but no framebuffer is off: not the console */
	crtcs[1].fb_id = 0;
	errno = 0;
	CHECK(drm_pick_output(conns, 3, encs, 2, crtcs, 2, &c, &k, why,
			      sizeof(why)) == -1);
	CHECK(errno == ENODEV);
	CHECKF(strstr(why, "HDMI-A-1, HDMI-A-2") != NULL, "%s", why);
	/* and one without a mode neither */
	crtcs[1].fb_id = 77;
	crtcs[1].mode_valid = 0;
	CHECK(drm_pick_output(conns, 3, encs, 2, crtcs, 2, &c, &k, why,
			      sizeof(why)) == -1);
}

TEST(drm_pick_output_says_nothing_is_connected)
{
	drm_conn_info conns[2] = { conn(10, 20, 0, "VGA-1"),
				   conn(11, 21, 0, "DP-1") };
	drm_enc_info encs[2] = { { 20, 30 }, { 21, 30 } };
	drm_crtc_info crtcs[1] = { { 30, 5, 1 } };
	size_t c, k;
	char why[300];

	CHECK(drm_pick_output(conns, 2, encs, 2, crtcs, 1, &c, &k, why,
			      sizeof(why)) == -1);
	CHECK(errno == ENODEV);
	CHECKF(strstr(why, "no connected connector (2 connectors") != NULL,
	       "%s", why);
	/* connected without modes counts as not connected */
	conns[0].connected = 1;
	CHECK(drm_pick_output(conns, 2, encs, 2, crtcs, 1, &c, &k, why,
			      sizeof(why)) == -1);
	CHECKF(strstr(why, "no connected connector") != NULL, "%s", why);
	/* an encoder or CRTC id that is not listed is no output */
	conns[1] = conn(11, 99, 1, "DP-1");
	CHECK(drm_pick_output(conns, 2, encs, 2, crtcs, 1, &c, &k, why,
			      sizeof(why)) == -1);
	CHECK(drm_pick_output(conns, 0, encs, 2, crtcs, 1, &c, &k, why,
			      sizeof(why)) == -1);
}

TEST(drm_formats)
{
	canvas_format f, want;
	uint32_t cc = 0;
	char why[200];

	REQUIRE(drm_pick_format(32, &cc, &f, why, sizeof(why)) == 0);
	CHECK(cc == DRM_FOURCC_XRGB8888);
	CHECK(canvas_format_by_name("xrgb8888", &want) == 0);
	CHECK(!memcmp(&f, &want, sizeof(f)));
	REQUIRE(drm_pick_format(24, &cc, &f, why, sizeof(why)) == 0);
	CHECK(cc == DRM_FOURCC_XRGB8888);
	REQUIRE(drm_pick_format(16, &cc, &f, why, sizeof(why)) == 0);
	CHECK(cc == DRM_FOURCC_RGB565);
	CHECK(canvas_format_by_name("rgb565", &want) == 0);
	CHECK(!memcmp(&f, &want, sizeof(f)));
	errno = 0;
	CHECK(drm_pick_format(8, &cc, &f, why, sizeof(why)) == -1);
	CHECK(errno == ENOTSUP);
	CHECKF(strstr(why, "8 bits a pixel") != NULL, "%s", why);

	/* the console's own layouts, by fourcc */
	CHECK(drm_fourcc_format(DRM_FOURCC_OF('X', 'B', '2', '4'), &f, why,
				sizeof(why)) == 0);
	CHECK(canvas_format_by_name("xbgr8888", &want) == 0);
	CHECK(!memcmp(&f, &want, sizeof(f)));
	CHECK(drm_fourcc_format(DRM_FOURCC_OF('A', 'R', '2', '4'), &f, why,
				sizeof(why)) == 0);
	CHECK(canvas_format_by_name("xrgb8888", &want) == 0);
	CHECK(!memcmp(&f, &want, sizeof(f)));
	CHECK(drm_fourcc_format(DRM_FOURCC_OF('N', 'V', '1', '2'), &f, why,
				sizeof(why)) == -1);
	CHECK(errno == ENOTSUP);
	CHECKF(strstr(why, "NV12") != NULL, "%s", why);
}

TEST(drm_check_dumb_any_pitch)
{
	char why[200];

	CHECK(drm_check_dumb(640, 480, 32, 2560, 2560 * 480, why, sizeof(why)) == 0);
	/* padded rows (a driver aligning the pitch to 64 or 256 bytes) */
	CHECK(drm_check_dumb(1366, 768, 32, 5504, 5504ull * 768, why,
			     sizeof(why)) == 0);
	CHECK(drm_check_dumb(1366, 768, 16, 2752, 2752ull * 768 + 4096, why,
			     sizeof(why)) == 0);
	errno = 0;
	CHECK(drm_check_dumb(640, 480, 32, 2556, 2556 * 480, why, sizeof(why)) == -1);
	CHECK(errno == EINVAL);
	CHECKF(strstr(why, "pitch 2556") != NULL, "%s", why);
	CHECK(drm_check_dumb(640, 480, 32, 2560, 2560 * 479, why, sizeof(why)) == -1);
	CHECK(errno == EINVAL);
	CHECK(drm_check_dumb(0, 480, 32, 2560, 2560 * 480, why, sizeof(why)) == -1);
	CHECK(drm_check_dumb(640, 480, 12, 2560, 2560 * 480, why, sizeof(why)) == -1);
}

TEST(drm_mode_hz_and_missed_vblanks)
{
	/* CEA 640x480: 25.175 MHz over 800 x 525 */
	double hz = drm_mode_hz(25175, 800, 525, 0, 0);

	CHECKF(hz > 59.93 && hz < 59.95, "%f", hz);
	CHECKF(drm_mode_hz(74250, 2200, 1125, 1, 0) > 59.9, "interlaced 1080i");
	CHECK(drm_mode_hz(65000, 1344, 806, 0, 1) < 31);
	CHECK(drm_mode_hz(0, 800, 525, 0, 0) == 0);
	CHECK(drm_mode_hz(25175, 0, 525, 0, 0) == 0);

	CHECK(drm_missed(100, 100) == 0);
	CHECK(drm_missed(100, 103) == 3);
	CHECK(drm_missed(100, 99) == 0); /* earlier than expected: none */
	CHECK(drm_missed(0xfffffffeu, 1) == 3); /* across the wrap */
}

TEST(drm_open_refuses_what_is_not_a_card)
{
	drm_opts o;
	char err[512];

	memset(&o, 0, sizeof(o));
	o.no_vt = 1;
	o.path = "/nonexistent/card0";
	errno = 0;
	CHECK(drm_open(&o, err, sizeof(err)) == NULL);
	CHECK(errno == ENOENT);
	CHECKF(strstr(err, "/nonexistent/card0: no such device") != NULL, "%s", err);
	o.path = "/dev/null";
	CHECK(drm_open(&o, err, sizeof(err)) == NULL);
	CHECK(errno == ENOTTY);
	CHECKF(strstr(err, "/dev/null: not a DRM device") != NULL, "%s", err);
	/* nothing was armed: the emergency restore has nothing to do */
	drm_emergency_restore();
}

static canvas *no_back(display *d)
{
	(void)d;
	return NULL;
}

/* drm_paint paints DRM displays only (the painting itself: drm.sh). */
TEST(drm_paint_refuses_others)
{
	static const display_ops ops = {.back = no_back};
	display other = {.ops = &ops};
	uint8_t px[16] = {0};
	canvas img = {.width = 2, .height = 2, .stride = 8,
		      .fmt = {32, {16, 8}, {8, 8}, {0, 8}}, .pixels = px};
	char err[200] = "";

	errno = 0;
	CHECK(drm_paint(&other, &img, err, sizeof(err)) == -1 &&
	      errno == EINVAL && strstr(err, "not a DRM display"));
	CHECK(drm_paint(NULL, &img, err, sizeof(err)) == -1);
}

static int never_alive(int64_t pid, void *ctx)
{
	(void)pid;
	(void)ctx;
	return 0;
}

/* vkms's fbdev emulation at boot, 640x480 XR24, as FBIOGET_*SCREENINFO
 * report it. */
static void emulation(struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	memset(v, 0, sizeof(*v));
	memset(f, 0, sizeof(*f));
	v->xres = v->xres_virtual = 640;
	v->yres = v->yres_virtual = 480;
	v->bits_per_pixel = 32;
	v->red = (struct fb_bitfield){16, 8, 0};
	v->green = (struct fb_bitfield){8, 8, 0};
	v->blue = (struct fb_bitfield){0, 8, 0};
	f->type = FB_TYPE_PACKED_PIXELS;
	f->visual = FB_VISUAL_TRUECOLOR;
	f->line_length = 2560;
	f->smem_len = 2560 * 480;
}

/* Read through the fbdev emulation, the DRM display describes the screen
 * as the fbdev display does (fbdev_sky_screen): so a record either
 * leaves is the other's to put back; a record of the card, by the same
 * reasoning, is not the fbdev device's. */
TEST(drm_sky_record_is_the_screens)
{
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo f;
	fbdev_layout lay;
	skyrec byfb, bycard, killed;
	drm_screen s;
	char name[64], why[200];

	emulation(&v, &f);
	REQUIRE(fbdev_check_info(&v, &f, &lay, why, sizeof(why)) == 0);
	fbdev_sky_screen(&v, &lay, makedev(29, 0), &byfb);
	CHECK(byfb.rdev == makedev(29, 0) && byfb.xres == 640 &&
	      byfb.yres == 480 && byfb.stride == 2560 &&
	      byfb.kd_mode == SKYREC_NO_CONSOLE);
	CHECK(!strcmp(canvas_format_name(&byfb.fmt), "xrgb8888"));

	/* The card's: the mode at the CRTC's position in the console's
	 * framebuffer. */
	memset(&s, 0, sizeof(s));
	s.card_rdev = makedev(226, 0);
	s.conn = "Virtual-1";
	s.x = 0;
	s.y = 0;
	s.w = 640;
	s.h = 480;
	s.fb_w = 640;
	s.fb_h = 480;
	s.pitch = 2560;
	REQUIRE(drm_fourcc_format(DRM_FOURCC_XRGB8888, &s.fmt, NULL, 0) == 0);
	CHECK(drm_sky_screen(&s, &bycard, name, sizeof(name)) == 0);
	CHECKF(!strcmp(name, "card0-Virtual-1"), "%s", name);
	CHECK(bycard.rdev == makedev(226, 0) && bycard.xres == 640 &&
	      bycard.yres == 480 && bycard.xres_virtual == 640 &&
	      bycard.yres_virtual == 480 && bycard.stride == 2560 &&
	      !memcmp(&bycard.fmt, &byfb.fmt, sizeof(byfb.fmt)));
	s.card_rdev = makedev(226, 1);
	s.conn = "HDMI-A-1";
	s.x = 100;
	s.y = 20;
	s.fb_w = 1024;
	s.fb_h = 768;
	s.pitch = 4096;
	CHECK(drm_sky_screen(&s, &bycard, name, sizeof(name)) == 0);
	CHECKF(!strcmp(name, "card1-HDMI-A-1"), "%s", name);
	CHECK(bycard.xoffset == 100 && bycard.yoffset == 20 &&
	      bycard.xres_virtual == 1024 && bycard.yres_virtual == 768 &&
	      bycard.stride == 4096);
	errno = 0;
	CHECK(drm_sky_screen(&s, &bycard, name, 8) < 0 &&
	      errno == ENAMETOOLONG);

	/* A killed run's record of /dev/fb0, DRM or fbdev, on that screen:
	 * put back; the card's record on the fbdev device: not its own. */
	killed = byfb;
	killed.kd_mode = KD_TEXT;
	killed.vt = 1;
	killed.pid = 1;
	CHECK(skyrec_judge(&killed, &byfb, "", never_alive, NULL, why,
			   sizeof(why)) == SKYREC_RESTORE);
	killed = bycard;
	killed.pid = 1;
	CHECK(skyrec_judge(&killed, &byfb, "", never_alive, NULL, why,
			   sizeof(why)) == SKYREC_STALE);
	CHECKF(!strcmp(why, "written for another device"), "%s", why);
}
