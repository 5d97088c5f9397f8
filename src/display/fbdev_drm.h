/*
 * fbdev_drm.h - whether a framebuffer device is a DRM driver's fbdev
 * emulation, and of which DRM card, as sysfs says (pure but for reading
 * the tree at the root it is given, so tests can hand it a fake one).
 */
#ifndef FBDEV_DRM_H
#define FBDEV_DRM_H

#include <stddef.h>
#include <sys/types.h>

/* N for the device number of /dev/fbN (character major 29), else -1. */
int fbdev_drm_fb_index(dev_t rdev);

/* N for a name PREFIX followed by digits alone (at most 9999), else -1:
 * "fb0" with "fb", "card1" with "card". */
int fbdev_drm_numbered(const char *name, const char *prefix);

/* M for a DRM card's name "cardM" (digits only: not "cardM-CONNECTOR",
 * not "renderD128"), else -1. */
int fbdev_drm_card_number(const char *name);

/*
 * 1 when SYSFS/class/graphics/fbN/device/drm holds a DRM card (an entry
 * cardM): fbN belongs to a device a DRM driver drives, so it is that
 * driver's fbdev emulation; the card's name ("card0", the lowest M if
 * there are several) in card, cut to cardlen.  0 when not: no such
 * directory (vesafb, efifb and other fbdev drivers), no card in it, or
 * fb < 0.  sysfs NULL: "/sys".
 */
int fbdev_drm_card(const char *sysfs, int fb, char *card, size_t cardlen);

#endif
