/*
 * drm_find.h - which display reflect takes when none is named: the DRM
 * card behind the console's fbdev device, from sysfs alone.
 *
 * A DRM driver's fbdev emulation (the kernel's fbdev helpers name it
 * "<driver>drmfb": vc4drmfb, vkmsdrmfb) is one page of memory that the
 * driver copies to, or scans out from, a framebuffer of its own: fbdev can
 * only draw into the visible page there, and tears.  The card it belongs
 * to is the DRM device of the same parent device
 * (SYSFS/class/graphics/fbN/device/drm/cardM), and that card flips on
 * vblank.  A real fbdev driver (fbtft's SPI panels, vesafb, efifb) has no
 * such card: fbdev is the only way there.  Without any fbdev device (the
 * emulation disabled), the first card with a connected connector.
 *
 * Reads files under a root directory given by the caller ("" for the real
 * /sys and /dev), so that tests build a fake tree.
 */
#ifndef DISPLAY_DRM_FIND_H
#define DISPLAY_DRM_FIND_H

#include <stddef.h>

typedef enum drm_find_verdict {
	DRM_FIND_FBDEV,    /* not an emulation: fbdev, nothing to say */
	DRM_FIND_CARD,     /* present through card */
	DRM_FIND_FALLBACK, /* an emulation whose card cannot be used: fbdev,
			    * and why in a warning */
} drm_find_verdict;

typedef struct drm_find {
	drm_find_verdict verdict;
	char card[64];    /* "/dev/dri/card0" (not under root); "" if none */
	char driver[32];  /* the emulation's DRM driver ("vkms"); "" if none */
	char why[256];    /* one line: why this verdict */
} drm_find;

/*
 * The verdict for fbdev device fb (its name in sysfs, "fb0") under root:
 *   DRM_FIND_CARD      fb's fix.id (SYSFS/class/graphics/FB/name) names a
 *                      DRM driver, its device has a DRM card, and a
 *                      connector of that card other than a writeback one
 *                      is connected (SYSFS/class/drm/cardM-NAME/status); or
 *                      there is no fb at all and a card with a device node
 *                      (ROOT/dev/dri/cardM) has such a connector
 *   DRM_FIND_FALLBACK  the emulation's card has no connected connector,
 *                      or its device has no card
 *   DRM_FIND_FBDEV     anything else
 * Never fails: what cannot be read counts as absent.
 */
void drm_find_card(const char *root, const char *fb, drm_find *f);

#endif
