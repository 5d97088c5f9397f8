/*
 * drm_kms.c - the modesetting objects of a DRM card, read through the
 * uapi ioctls (drm_kms.h).
 */
#include "display/drm_kms.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>

/* The "type" property's value of a primary plane (the kernel's enum
 * drm_plane_type, not in the uapi headers). */
#define PLANE_TYPE_PRIMARY 1

static const char *const connector_types[] = {
	"Unknown", "VGA",       "DVI-I", "DVI-D",   "DVI-A", "Composite",
	"SVIDEO",  "LVDS",      "Component", "DIN", "DP",    "HDMI-A",
	"HDMI-B",  "TV",        "eDP",   "Virtual", "DSI",   "DPI",
	"Writeback", "SPI",     "USB",
};

int drm_kms_ioctl(int fd, unsigned long req, void *arg)
{
	int r;

	do
		r = ioctl(fd, req, arg);
	while (r < 0 && (errno == EINTR || errno == EAGAIN));
	return r;
}

static void conn_name(const struct drm_mode_get_connector *k, char *buf,
		      size_t len)
{
	const char *t = "Unknown";

	if (k->connector_type <
	    sizeof(connector_types) / sizeof(connector_types[0]))
		t = connector_types[k->connector_type];
	snprintf(buf, len, "%s-%u", t, k->connector_type_id);
}

/* Connector state without probing (count_modes 0 on input would make the
 * kernel probe the outputs, which can take seconds on real hardware; the
 * console's output has its modes already). */
static int conn_get(int fd, uint32_t id, drm_conn_info *c)
{
	struct drm_mode_get_connector k;
	struct drm_mode_modeinfo mode;

	memset(&k, 0, sizeof(k));
	k.connector_id = id;
	k.count_modes = 1;
	k.modes_ptr = (uintptr_t)&mode;
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETCONNECTOR, &k) < 0)
		return -1;
	c->id = id;
	c->encoder_id = k.encoder_id;
	c->connected = k.connection == 1;
	c->nmodes = (int)k.count_modes;
	conn_name(&k, c->name, sizeof(c->name));
	return 0;
}

int drm_kms_objects_get(int fd, drm_kms_objects *o)
{
	uint32_t crtcs[DRM_KMS_MAX], conns[DRM_KMS_MAX], encs[DRM_KMS_MAX];
	struct drm_mode_card_res r;

	memset(o, 0, sizeof(*o));
	memset(&r, 0, sizeof(r));
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETRESOURCES, &r) < 0)
		return -1;
	if (r.count_crtcs > DRM_KMS_MAX || r.count_connectors > DRM_KMS_MAX ||
	    r.count_encoders > DRM_KMS_MAX) {
		errno = E2BIG;
		return -1;
	}
	r.count_fbs = 0;
	r.crtc_id_ptr = (uintptr_t)crtcs;
	r.connector_id_ptr = (uintptr_t)conns;
	r.encoder_id_ptr = (uintptr_t)encs;
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETRESOURCES, &r) < 0)
		return -1;
	for (uint32_t i = 0; i < r.count_connectors && i < DRM_KMS_MAX; i++)
		if (conn_get(fd, conns[i], &o->conns[o->nconns]) == 0)
			o->nconns++;
	for (uint32_t i = 0; i < r.count_encoders && i < DRM_KMS_MAX; i++) {
		struct drm_mode_get_encoder e;

		memset(&e, 0, sizeof(e));
		e.encoder_id = encs[i];
		if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETENCODER, &e) < 0)
			continue;
		o->encs[o->nencs].id = e.encoder_id;
		o->encs[o->nencs++].crtc_id = e.crtc_id;
	}
	for (uint32_t i = 0; i < r.count_crtcs && i < DRM_KMS_MAX; i++) {
		struct drm_mode_crtc c;

		if (drm_kms_crtc_get(fd, crtcs[i], &c) < 0)
			return -1;
		/* the CRTC's index is its position: possible_crtcs bits */
		o->crtcs[o->ncrtcs].id = c.crtc_id;
		o->crtcs[o->ncrtcs].fb_id = c.fb_id;
		o->crtcs[o->ncrtcs++].mode_valid = (int)c.mode_valid;
	}
	return 0;
}

int drm_kms_crtc_get(int fd, uint32_t crtc_id, struct drm_mode_crtc *c)
{
	memset(c, 0, sizeof(*c));
	c->crtc_id = crtc_id;
	return drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETCRTC, c);
}

static unsigned depth_bpp(uint32_t fourcc)
{
	return fourcc == DRM_FOURCC_RGB565 ||
			       fourcc == DRM_FOURCC_OF('B', 'G', '1', '6')
		       ? 16
		       : 32;
}

int drm_kms_fb_get(int fd, uint32_t fb_id, drm_kms_fb *f)
{
	struct drm_mode_fb_cmd2 f2;
	struct drm_mode_fb_cmd f1;

	memset(f, 0, sizeof(*f));
	memset(&f2, 0, sizeof(f2));
	f2.fb_id = fb_id;
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETFB2, &f2) == 0) {
		f->width = f2.width;
		f->height = f2.height;
		f->pitch = f2.pitches[0];
		f->offset = f2.offsets[0];
		f->fourcc = f2.pixel_format;
		f->bpp = depth_bpp(f2.pixel_format);
		f->handle = f2.handles[0];
		/* the other planes' handles are the same buffer or none */
		return 0;
	}
	memset(&f1, 0, sizeof(f1));
	f1.fb_id = fb_id;
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETFB, &f1) < 0)
		return -1;
	f->width = f1.width;
	f->height = f1.height;
	f->pitch = f1.pitch;
	f->bpp = f1.bpp;
	f->handle = f1.handle;
	f->fourcc = f1.bpp == 16 ? DRM_FOURCC_RGB565 : DRM_FOURCC_XRGB8888;
	return 0;
}

int drm_kms_map(int fd, uint32_t handle, size_t len, uint8_t **map)
{
	struct drm_mode_map_dumb m;
	void *p;

	*map = NULL;
	memset(&m, 0, sizeof(m));
	m.handle = handle;
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_MAP_DUMB, &m) < 0)
		return -1;
	p = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
		 (off_t)m.offset);
	if (p == MAP_FAILED)
		return -1;
	*map = p;
	return 0;
}

void drm_kms_gem_close(int fd, uint32_t handle)
{
	struct drm_gem_close c;

	if (!handle)
		return;
	memset(&c, 0, sizeof(c));
	c.handle = handle;
	drm_kms_ioctl(fd, DRM_IOCTL_GEM_CLOSE, &c);
}

/* The value of the property called name of an object, and its id. */
static int prop_find(int fd, uint32_t obj, uint32_t type, const char *name,
		     uint32_t *id, uint64_t *value)
{
	uint32_t ids[64];
	uint64_t values[64];
	struct drm_mode_obj_get_properties g;

	memset(&g, 0, sizeof(g));
	g.obj_id = obj;
	g.obj_type = type;
	g.count_props = 64;
	g.props_ptr = (uintptr_t)ids;
	g.prop_values_ptr = (uintptr_t)values;
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_OBJ_GETPROPERTIES, &g) < 0)
		return -1;
	for (uint32_t k = 0; k < g.count_props && k < 64; k++) {
		struct drm_mode_get_property p;

		memset(&p, 0, sizeof(p));
		p.prop_id = ids[k];
		if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETPROPERTY, &p) < 0)
			continue;
		if (!strncmp(p.name, name, sizeof(p.name))) {
			*id = ids[k];
			*value = values[k];
			return 0;
		}
	}
	errno = ENOENT;
	return -1;
}

int drm_kms_primary_plane(int fd, unsigned crtc_index, uint32_t *plane,
			  uint32_t *fb_prop)
{
	uint32_t ids[DRM_KMS_MAX];
	struct drm_mode_get_plane_res r;

	memset(&r, 0, sizeof(r));
	r.count_planes = DRM_KMS_MAX;
	r.plane_id_ptr = (uintptr_t)ids;
	if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETPLANERESOURCES, &r) < 0)
		return -1;
	for (uint32_t k = 0; k < r.count_planes && k < DRM_KMS_MAX; k++) {
		struct drm_mode_get_plane p;
		uint32_t type_id, fb_id;
		uint64_t type, fb;

		memset(&p, 0, sizeof(p));
		p.plane_id = ids[k];
		if (drm_kms_ioctl(fd, DRM_IOCTL_MODE_GETPLANE, &p) < 0 ||
		    crtc_index >= 32 || !(p.possible_crtcs & (1u << crtc_index)))
			continue;
		if (prop_find(fd, ids[k], DRM_MODE_OBJECT_PLANE, "type",
			      &type_id, &type) < 0 ||
		    type != PLANE_TYPE_PRIMARY ||
		    prop_find(fd, ids[k], DRM_MODE_OBJECT_PLANE, "FB_ID", &fb_id,
			      &fb) < 0)
			continue;
		*plane = ids[k];
		*fb_prop = fb_id;
		return 0;
	}
	errno = ENOENT;
	return -1;
}
