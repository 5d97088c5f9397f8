/*
 * test_drm_find.c - which display reflect takes by default, on fake sysfs
 * trees (the real one on vkms: board/qemu/tests/drm.sh).
 */
#define _XOPEN_SOURCE 700	/* nftw, to remove a fake tree */
#include "display/drm_find.h"
#include "test.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Makes root/rel (and the directories above it): a file holding text, or
 * a directory when text is NULL. */
static void mk(const char *root, const char *rel, const char *text)
{
	char path[512];
	int fd;

	snprintf(path, sizeof(path), "%s/%s", root, rel);
	for (char *p = path + strlen(root) + 1; *p; p++)
		if (*p == '/') {
			*p = '\0';
			mkdir(path, 0755);
			*p = '/';
		}
	if (!text) {
		mkdir(path, 0755);
		return;
	}
	fd = open(path, O_CREAT | O_WRONLY | O_TRUNC, 0644);
	if (fd < 0 || write(fd, text, strlen(text)) != (ssize_t)strlen(text))
		test_fail(__FILE__, __LINE__, "cannot write %s", path);
	if (fd >= 0)
		close(fd);
}

static int rm_one(const char *path, const struct stat *st, int flag,
		  struct FTW *ftw)
{
	(void)st, (void)flag, (void)ftw;
	return remove(path);
}

static void rm_tree(const char *root)
{
	nftw(root, rm_one, 16, FTW_DEPTH | FTW_PHYS);
}

/* A Pi's vc4 (card1; card0 is v3d, render only) or vkms: fb0 is the
 * emulation, the card behind it has a connected output. */
TEST(drm_find_takes_the_card_behind_the_emulation)
{
	char root[] = "/tmp/drm-find-XXXXXX";
	drm_find f;

	REQUIRE(mkdtemp(root));
	mk(root, "sys/class/graphics/fb0/name", "vc4drmfb\n");
	mk(root, "sys/class/graphics/fb0/device/drm/card1", NULL);
	mk(root, "sys/class/graphics/fb0/device/drm/renderD128", NULL);
	mk(root, "sys/class/drm/card0", NULL);
	mk(root, "sys/class/drm/card1-HDMI-A-1/status", "disconnected\n");
	mk(root, "sys/class/drm/card1-HDMI-A-2/status", "connected\n");
	mk(root, "sys/class/drm/card1-Writeback-1/status", "connected\n");
	drm_find_card(root, "fb0", &f);
	CHECKF(f.verdict == DRM_FIND_CARD, "verdict %d: %s", f.verdict, f.why);
	CHECKF(!strcmp(f.card, "/dev/dri/card1"), "%s", f.card);
	CHECKF(!strcmp(f.driver, "vc4"), "%s", f.driver);
	CHECKF(strstr(f.why, "/dev/fb0 is vc4's DRM fbdev emulation") &&
	       strstr(f.why, "HDMI-A-2 connected"), "%s", f.why);
	rm_tree(root);
}

/* Nothing connected (writeback connectors always say so; other cards'
 * connectors do not count): fbdev, with the card and why. */
TEST(drm_find_falls_back_without_a_connected_connector)
{
	char root[] = "/tmp/drm-find-XXXXXX";
	drm_find f;

	REQUIRE(mkdtemp(root));
	mk(root, "sys/class/graphics/fb0/name", "vkmsdrmfb\n");
	mk(root, "sys/class/graphics/fb0/device/drm/card0", NULL);
	mk(root, "sys/class/drm/card0-Virtual-1/status", "disconnected\n");
	mk(root, "sys/class/drm/card0-Writeback-1/status", "connected\n");
	mk(root, "sys/class/drm/card10-HDMI-A-1/status", "connected\n");
	drm_find_card(root, "fb0", &f);
	CHECKF(f.verdict == DRM_FIND_FALLBACK, "verdict %d: %s", f.verdict,
	       f.why);
	CHECKF(!strcmp(f.why, "/dev/dri/card0: no connected connector "
			      "(Virtual-1 disconnected)"), "%s", f.why);
	/* no connectors at all */
	rm_tree(root);
	REQUIRE(mkdtemp(strcpy(root, "/tmp/drm-find-XXXXXX")));
	mk(root, "sys/class/graphics/fb0/name", "vkmsdrmfb\n");
	mk(root, "sys/class/graphics/fb0/device/drm/card0", NULL);
	drm_find_card(root, "fb0", &f);
	CHECKF(f.verdict == DRM_FIND_FALLBACK &&
	       !strcmp(f.why, "/dev/dri/card0: no connected connector"),
	       "verdict %d: %s", f.verdict, f.why);
	/* an emulation whose device shows no card */
	mk(root, "sys/class/graphics/fb1/name", "bochsdrmfb\n");
	mk(root, "sys/class/graphics/fb1/device/drm/controlD64", NULL);
	drm_find_card(root, "fb1", &f);
	CHECKF(f.verdict == DRM_FIND_FALLBACK && !f.card[0] &&
	       strstr(f.why, "bochs's DRM fbdev emulation, but its device has "
			     "no DRM card"), "verdict %d: %s", f.verdict, f.why);
	rm_tree(root);
}

/* Real fbdev drivers (an SPI panel's fbtft, vesafb) stay on fbdev; a
 * name cut at fix.id's 15 characters is a DRM driver's only with a card. */
TEST(drm_find_leaves_real_fbdev_alone)
{
	char root[] = "/tmp/drm-find-XXXXXX";
	drm_find f;

	REQUIRE(mkdtemp(root));
	mk(root, "sys/class/graphics/fb0/name", "fb_ili9341\n");
	mk(root, "sys/class/graphics/fb0/device/uevent", "DRIVER=fb_ili9341\n");
	mk(root, "sys/class/drm/card0-HDMI-A-1/status", "connected\n");
	drm_find_card(root, "fb0", &f);
	CHECKF(f.verdict == DRM_FIND_FBDEV && !f.card[0] && !f.driver[0],
	       "verdict %d %s %s", f.verdict, f.card, f.driver);
	CHECKF(!strcmp(f.why, "/dev/fb0 (fb_ili9341) is not a DRM driver's "
			      "fbdev emulation"), "%s", f.why);
	/* fifteen characters without a card: fbdev */
	mk(root, "sys/class/graphics/fb1/name", "panel-mipi-dbid\n");
	drm_find_card(root, "fb1", &f);
	CHECKF(f.verdict == DRM_FIND_FBDEV && !f.driver[0], "verdict %d: %s",
	       f.verdict, f.why);
	/* ... and with one: that card */
	mk(root, "sys/class/graphics/fb1/device/drm/card2", NULL);
	mk(root, "sys/class/drm/card2-SPI-1/status", "connected\n");
	drm_find_card(root, "fb1", &f);
	CHECKF(f.verdict == DRM_FIND_CARD && !strcmp(f.card, "/dev/dri/card2") &&
	       !strcmp(f.driver, "panel-mipi-dbid"), "verdict %d %s %s: %s",
	       f.verdict, f.card, f.driver, f.why);
	rm_tree(root);
}

/* No fbdev device at all: the lowest card with a device node and a
 * connected connector; none, fbdev (whose open then says what is
 * missing). */
TEST(drm_find_without_fbdev_takes_a_connected_card)
{
	char root[] = "/tmp/drm-find-XXXXXX";
	drm_find f;

	REQUIRE(mkdtemp(root));
	drm_find_card(root, "fb0", &f);
	CHECKF(f.verdict == DRM_FIND_FBDEV && !f.card[0], "verdict %d",
	       f.verdict);
	CHECKF(strstr(f.why, "no fbdev device /dev/fb0, and no DRM card"),
	       "%s", f.why);
	mk(root, "sys/class/drm/card0", NULL);
	mk(root, "sys/class/drm/card0-HDMI-A-1/status", "connected\n");
	mk(root, "sys/class/drm/card3", NULL);
	mk(root, "sys/class/drm/card3-DSI-1/status", "connected\n");
	mk(root, "sys/class/drm/card2", NULL);
	mk(root, "sys/class/drm/card2-HDMI-A-1/status", "disconnected\n");
	mk(root, "sys/class/drm/renderD128", NULL);
	mk(root, "dev/dri/card2", "");
	mk(root, "dev/dri/card3", "");
	drm_find_card(root, "fb0", &f);
	CHECKF(f.verdict == DRM_FIND_CARD && !strcmp(f.card, "/dev/dri/card3"),
	       "verdict %d %s: %s", f.verdict, f.card, f.why);
	CHECKF(!strcmp(f.why, "no fbdev device /dev/fb0; card3 has DSI-1 "
			      "connected"), "%s", f.why);
	rm_tree(root);
}
