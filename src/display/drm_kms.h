/*
 * drm_kms.h - the DRM display's view of the kernel's modesetting objects:
 * thin wrappers of the uapi ioctls (<libdrm/drm_mode.h>, no libdrm
 * library), private to drm.c.
 *
 * Every function returns 0, or -1 with errno from the failing ioctl (or
 * ENOMEM, E2BIG when the card has more objects than DRM_KMS_MAX).
 */
#ifndef DISPLAY_DRM_KMS_H
#define DISPLAY_DRM_KMS_H

#include <libdrm/drm.h>
#include <libdrm/drm_mode.h>
#include <stddef.h>
#include <stdint.h>

#include "display/drm.h"

/* More than any real card has of each (a KMS device has a few). */
#define DRM_KMS_MAX 32

/* ioctl, again after EINTR and EAGAIN (as libdrm's drmIoctl). */
int drm_kms_ioctl(int fd, unsigned long req, void *arg);

/* What drm_pick_output needs, for every connector, encoder and CRTC. */
typedef struct drm_kms_objects {
	drm_conn_info conns[DRM_KMS_MAX];
	drm_enc_info encs[DRM_KMS_MAX];
	drm_crtc_info crtcs[DRM_KMS_MAX];
	size_t nconns, nencs, ncrtcs;
} drm_kms_objects;

int drm_kms_objects_get(int fd, drm_kms_objects *o);

/* The CRTC's state (fb, position, mode). */
int drm_kms_crtc_get(int fd, uint32_t crtc_id, struct drm_mode_crtc *c);

/*
 * The framebuffer fb_id: size, pitch, its bits a pixel and fourcc (from
 * GETFB2; from GETFB and the depth on kernels without it), and a GEM
 * handle of its buffer (0 unless master or root; close with
 * drm_kms_gem_close).
 */
typedef struct drm_kms_fb {
	uint32_t width, height, pitch, offset, bpp, fourcc, handle;
} drm_kms_fb;

int drm_kms_fb_get(int fd, uint32_t fb_id, drm_kms_fb *f);

/* Maps a GEM buffer of len bytes (MAP_DUMB, mmap); *map NULL on failure. */
int drm_kms_map(int fd, uint32_t handle, size_t len, uint8_t **map);
void drm_kms_gem_close(int fd, uint32_t handle);

/*
 * The primary plane of the CRTC with index crtc_index and the id of its
 * FB_ID property (an atomic client only: planes are listed to universal
 * plane clients).
 */
int drm_kms_primary_plane(int fd, unsigned crtc_index, uint32_t *plane,
			  uint32_t *fb_prop);

#endif
