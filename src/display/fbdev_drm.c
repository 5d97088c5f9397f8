/*
 * fbdev_drm.c - a framebuffer's DRM card from sysfs (fbdev_drm.h).
 *
 * The DRM fbdev emulation registers its framebuffer on the DRM device's
 * parent (the PCI or platform device), and the DRM core puts the card's
 * minors under that same device: fbN/device/drm/cardM.  A plain fbdev
 * driver's device has no drm directory.
 */
#include "display/fbdev_drm.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/sysmacros.h>

#define FB_CHAR_MAJOR 29

int fbdev_drm_fb_index(dev_t rdev)
{
	if (major(rdev) != FB_CHAR_MAJOR || minor(rdev) > 0x7fffffffu)
		return -1;
	return (int)minor(rdev);
}

int fbdev_drm_numbered(const char *name, const char *prefix)
{
	size_t len = strlen(prefix);
	char *end;
	long m;

	if (strncmp(name, prefix, len) || name[len] < '0' || name[len] > '9')
		return -1;
	m = strtol(name + len, &end, 10);
	return *end || m > 9999 ? -1 : (int)m;
}

int fbdev_drm_card_number(const char *name)
{
	return fbdev_drm_numbered(name, "card");
}

int fbdev_drm_card(const char *sysfs, int fb, char *card, size_t cardlen)
{
	char dir[512];
	DIR *d;
	struct dirent *e;
	int best = -1;

	if (card && cardlen)
		card[0] = '\0';
	if (fb < 0)
		return 0;
	snprintf(dir, sizeof(dir), "%s/class/graphics/fb%d/device/drm",
		 sysfs ? sysfs : "/sys", fb);
	d = opendir(dir);
	if (!d)
		return 0;
	while ((e = readdir(d)) != NULL) {
		int m = fbdev_drm_card_number(e->d_name);

		if (m >= 0 && (best < 0 || m < best))
			best = m;
	}
	closedir(d);
	if (best < 0)
		return 0;
	if (card && cardlen)
		snprintf(card, cardlen, "card%d", best);
	return 1;
}
