/*
 * drmprobe - the qemu board's own DRM/KMS probe, independent of reflect.
 *
 * It proves that the guest's DRM device (vkms) is what the board claims
 * before reflect's DRM display is run on it, so that a failing test can be
 * blamed on the right side; later it captures what the CRTC shows.  Built
 * static from the kernel's uapi headers alone (no libdrm: the guest has no
 * shared libraries); runs as a plain command in the guest.
 *
 *   drmprobe [-d DEV] info     capabilities, connectors and their modes,
 *                              encoders, CRTCs with their mode and
 *                              framebuffer, one line each
 *   drmprobe [-d DEV] check    exit 1 unless a connected connector drives
 *                              a CRTC that shows a framebuffer in a mode
 *   drmprobe [-d DEV] save FILE   the bytes of the framebuffer the first
 *                              CRTC shows (pitch * height) into FILE; on
 *                              stdout its id, size, format, the mode
 *   drmprobe [-d DEV] capture N SECS
 *                              after every vblank, if the CRTC shows
 *                              another framebuffer than before: a hash of
 *                              its visible pixels (hash_rgb), one line
 *                              "frame I vblank S fb F hash H"; until N
 *                              frames, SECS seconds, or
 *                              the first framebuffer seen is back after
 *                              others (the console restored)
 *   drmprobe [-d DEV] hold SECS   DRM master for SECS seconds ("holding"
 *                              once it is)
 *
 * A copy is only kept when the CRTC still shows the same framebuffer
 * after it and at most one vblank passed: a client drawing double-buffered
 * never writes the buffer on screen, and it cannot have been replaced and
 * put back within one vblank (one flip per vblank), so a kept frame is
 * never a mixture of two.  Only XRGB8888 and RGB565 framebuffers are
 * hashed.
 *
 * DEV defaults to /dev/dri/card0.
 */
#include <errno.h>
#include <fcntl.h>
#include <libdrm/drm.h>
#include <libdrm/drm_mode.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#define MAXOBJ 32
#define FOURCC_XRGB8888 0x34325258u /* 'XR24' */
#define FOURCC_RGB565 0x36314752u   /* 'RG16' */

static const char *const connector_names[] = {
	"Unknown", "VGA", "DVI-I", "DVI-D", "DVI-A", "Composite", "SVIDEO",
	"LVDS", "Component", "DIN", "DP", "HDMI-A", "HDMI-B", "TV", "eDP",
	"Virtual", "DSI", "DPI", "Writeback", "SPI", "USB",
};

static int xioctl(int fd, unsigned long req, void *arg)
{
	int r;

	do
		r = ioctl(fd, req, arg);
	while (r < 0 && (errno == EINTR || errno == EAGAIN));
	return r;
}

struct card {
	int fd;
	uint32_t crtcs[MAXOBJ], connectors[MAXOBJ], encoders[MAXOBJ];
	struct drm_mode_card_res res;
	int atomic, writeback; /* client capabilities granted */
};

static int set_client_cap(int fd, uint64_t which)
{
	struct drm_set_client_cap s = { .capability = which, .value = 1 };

	return xioctl(fd, DRM_IOCTL_SET_CLIENT_CAP, &s);
}

static int card_open(struct card *c, const char *dev)
{
	memset(c, 0, sizeof *c);
	c->fd = open(dev, O_RDWR | O_CLOEXEC);
	if (c->fd < 0) {
		fprintf(stderr, "drmprobe: %s: %s\n", dev, strerror(errno));
		return -1;
	}
	/* Writeback connectors are listed only to atomic clients that ask. */
	c->atomic = set_client_cap(c->fd, DRM_CLIENT_CAP_ATOMIC) == 0;
	c->writeback = c->atomic &&
		       set_client_cap(c->fd, DRM_CLIENT_CAP_WRITEBACK_CONNECTORS) == 0;
	if (xioctl(c->fd, DRM_IOCTL_MODE_GETRESOURCES, &c->res) < 0) {
		fprintf(stderr, "drmprobe: %s: GETRESOURCES: %s\n", dev, strerror(errno));
		return -1;
	}
	if (c->res.count_crtcs > MAXOBJ || c->res.count_connectors > MAXOBJ ||
	    c->res.count_encoders > MAXOBJ) {
		fprintf(stderr, "drmprobe: %s: more than %d objects\n", dev, MAXOBJ);
		return -1;
	}
	c->res.count_fbs = 0;
	c->res.crtc_id_ptr = (uintptr_t)c->crtcs;
	c->res.connector_id_ptr = (uintptr_t)c->connectors;
	c->res.encoder_id_ptr = (uintptr_t)c->encoders;
	if (xioctl(c->fd, DRM_IOCTL_MODE_GETRESOURCES, &c->res) < 0) {
		fprintf(stderr, "drmprobe: %s: GETRESOURCES: %s\n", dev, strerror(errno));
		return -1;
	}
	return 0;
}

static uint64_t cap(int fd, uint64_t which)
{
	struct drm_get_cap g = { .capability = which };

	return xioctl(fd, DRM_IOCTL_GET_CAP, &g) < 0 ? 0 : g.value;
}

/* The connector with its modes (malloc'd into *modes, count in the struct). */
static int get_connector(int fd, uint32_t id, struct drm_mode_get_connector *k,
			 struct drm_mode_modeinfo **modes)
{
	for (;;) {
		uint32_t n;

		memset(k, 0, sizeof *k);
		k->connector_id = id;
		if (xioctl(fd, DRM_IOCTL_MODE_GETCONNECTOR, k) < 0)
			return -1;
		n = k->count_modes;
		*modes = calloc(n ? n : 1, sizeof **modes);
		if (!*modes)
			return -1;
		memset(k, 0, sizeof *k);
		k->connector_id = id;
		k->count_modes = n;
		k->modes_ptr = (uintptr_t)*modes;
		if (xioctl(fd, DRM_IOCTL_MODE_GETCONNECTOR, k) < 0) {
			free(*modes);
			return -1;
		}
		if (k->count_modes <= n)
			return 0;
		free(*modes); /* the list grew between the calls */
	}
}

static const char *conn_name(const struct drm_mode_get_connector *k, char *buf,
			     size_t len)
{
	const char *t = k->connector_type < sizeof connector_names / sizeof connector_names[0]
				? connector_names[k->connector_type]
				: "Unknown";

	snprintf(buf, len, "%s-%u", t, k->connector_type_id);
	return buf;
}

static int info(struct card *c)
{
	printf("caps: dumb %llu, vblank-high-crtc %llu, timestamp-monotonic %llu, "
	       "async-page-flip %llu, prefer-depth %llu\n",
	       (unsigned long long)cap(c->fd, DRM_CAP_DUMB_BUFFER),
	       (unsigned long long)cap(c->fd, DRM_CAP_VBLANK_HIGH_CRTC),
	       (unsigned long long)cap(c->fd, DRM_CAP_TIMESTAMP_MONOTONIC),
	       (unsigned long long)cap(c->fd, DRM_CAP_ASYNC_PAGE_FLIP),
	       (unsigned long long)cap(c->fd, DRM_CAP_DUMB_PREFERRED_DEPTH));
	printf("client caps: atomic %d, writeback connectors %d\n", c->atomic,
	       c->writeback);
	printf("resources: %u crtcs, %u connectors, %u encoders, %ux%u .. %ux%u\n",
	       c->res.count_crtcs, c->res.count_connectors, c->res.count_encoders,
	       c->res.min_width, c->res.min_height, c->res.max_width, c->res.max_height);
	for (uint32_t i = 0; i < c->res.count_connectors; i++) {
		struct drm_mode_get_connector k;
		struct drm_mode_modeinfo *modes;
		char name[32];

		if (get_connector(c->fd, c->connectors[i], &k, &modes) < 0) {
			printf("connector %u: %s\n", c->connectors[i], strerror(errno));
			continue;
		}
		printf("connector %u %s: %s, encoder %u, %u modes", k.connector_id,
		       conn_name(&k, name, sizeof name),
		       k.connection == 1 ? "connected" : k.connection == 2 ? "disconnected" : "unknown",
		       k.encoder_id, k.count_modes);
		for (uint32_t m = 0; m < k.count_modes && m < 4; m++)
			printf("%s %s@%u%s", m ? "," : ":", modes[m].name, modes[m].vrefresh,
			       modes[m].type & DRM_MODE_TYPE_PREFERRED ? " (preferred)" : "");
		printf("%s\n", k.count_modes > 4 ? ", ..." : "");
		free(modes);
	}
	for (uint32_t i = 0; i < c->res.count_encoders; i++) {
		struct drm_mode_get_encoder e = { .encoder_id = c->encoders[i] };

		if (xioctl(c->fd, DRM_IOCTL_MODE_GETENCODER, &e) < 0)
			continue;
		printf("encoder %u: type %u, crtc %u, possible crtcs 0x%x\n", e.encoder_id,
		       e.encoder_type, e.crtc_id, e.possible_crtcs);
	}
	for (uint32_t i = 0; i < c->res.count_crtcs; i++) {
		struct drm_mode_crtc r = { .crtc_id = c->crtcs[i] };

		if (xioctl(c->fd, DRM_IOCTL_MODE_GETCRTC, &r) < 0)
			continue;
		printf("crtc %u: fb %u, %s %ux%u@%u, at %u,%u\n", r.crtc_id, r.fb_id,
		       r.mode_valid ? "mode" : "no mode", r.mode.hdisplay, r.mode.vdisplay,
		       r.mode.vrefresh, r.x, r.y);
	}
	return 0;
}

/* A connected connector whose encoder drives a CRTC showing a framebuffer. */
static int check(struct card *c)
{
	for (uint32_t i = 0; i < c->res.count_connectors; i++) {
		struct drm_mode_get_connector k;
		struct drm_mode_modeinfo *modes;
		struct drm_mode_get_encoder e;
		struct drm_mode_crtc r;
		char name[32];

		if (get_connector(c->fd, c->connectors[i], &k, &modes) < 0)
			continue;
		free(modes);
		if (k.connection != 1 || !k.encoder_id || !k.count_modes)
			continue;
		memset(&e, 0, sizeof e);
		e.encoder_id = k.encoder_id;
		if (xioctl(c->fd, DRM_IOCTL_MODE_GETENCODER, &e) < 0 || !e.crtc_id)
			continue;
		memset(&r, 0, sizeof r);
		r.crtc_id = e.crtc_id;
		if (xioctl(c->fd, DRM_IOCTL_MODE_GETCRTC, &r) < 0 || !r.mode_valid || !r.fb_id)
			continue;
		printf("check: %s drives crtc %u showing fb %u at %ux%u@%u\n",
		       conn_name(&k, name, sizeof name), r.crtc_id, r.fb_id,
		       r.mode.hdisplay, r.mode.vdisplay, r.mode.vrefresh);
		return 0;
	}
	fprintf(stderr, "drmprobe: no connected connector drives a CRTC with a framebuffer\n");
	return 1;
}

/* ---- reading what the CRTC shows ------------------------------------ */

struct shown {
	uint32_t fb_id, width, height, pitch, offset, format;
	uint8_t *map;
	size_t len;
};

static uint32_t crtc_fb(struct card *c, struct drm_mode_crtc *r)
{
	memset(r, 0, sizeof *r);
	r->crtc_id = c->crtcs[0];
	return xioctl(c->fd, DRM_IOCTL_MODE_GETCRTC, r) < 0 ? 0 : r->fb_id;
}

/* Maps framebuffer fb_id (GETFB2 gives root a handle of it). */
static int map_fb(struct card *c, uint32_t fb_id, struct shown *s)
{
	struct drm_mode_fb_cmd2 f = { .fb_id = fb_id };
	struct drm_mode_map_dumb m;
	struct drm_gem_close g;
	void *p;

	memset(s, 0, sizeof *s);
	if (xioctl(c->fd, DRM_IOCTL_MODE_GETFB2, &f) < 0 || !f.handles[0])
		return -1;
	memset(&m, 0, sizeof m);
	m.handle = f.handles[0];
	s->len = (size_t)f.offsets[0] + (size_t)f.pitches[0] * f.height;
	p = xioctl(c->fd, DRM_IOCTL_MODE_MAP_DUMB, &m) < 0
		    ? MAP_FAILED
		    : mmap(NULL, s->len, PROT_READ, MAP_SHARED, c->fd, (off_t)m.offset);
	memset(&g, 0, sizeof g);
	g.handle = f.handles[0];
	xioctl(c->fd, DRM_IOCTL_GEM_CLOSE, &g); /* the mapping keeps it */
	if (p == MAP_FAILED)
		return -1;
	s->map = p;
	s->fb_id = fb_id;
	s->width = f.width;
	s->height = f.height;
	s->pitch = f.pitches[0];
	s->offset = f.offsets[0];
	s->format = f.pixel_format;
	return 0;
}

/* FNV-1a, 64 bits, over the visible w x h pixels as 0x00RRGGBB words,
 * rows top down (framehash.c computes the same from a PNG); RGB565 is
 * widened by bit replication, as reflect's PNGs and canvas_unpack do. */
static uint64_t hash_rgb(const struct shown *s, uint32_t w, uint32_t h)
{
	uint64_t hash = 0xcbf29ce484222325u;

	for (uint32_t y = 0; y < h; y++) {
		const uint8_t *row = s->map + s->offset + (size_t)y * s->pitch;

		for (uint32_t x = 0; x < w; x++) {
			uint32_t v;

			if (s->format == FOURCC_RGB565) {
				uint32_t p = (uint32_t)row[2 * x] | (uint32_t)row[2 * x + 1] << 8;
				uint32_t r = p >> 11, g = p >> 5 & 63, b = p & 31;

				v = (r << 3 | r >> 2) << 16 | (g << 2 | g >> 4) << 8 |
				    (b << 3 | b >> 2);
			} else {
				memcpy(&v, row + 4 * x, 4);
				v &= 0xffffffu;
			}
			hash = (hash ^ v) * 0x100000001b3u;
		}
	}
	return hash;
}

static uint32_t vblank_wait(struct card *c, unsigned n)
{
	union drm_wait_vblank v;

	memset(&v, 0, sizeof v);
	v.request.type = _DRM_VBLANK_RELATIVE;
	v.request.sequence = n;
	return xioctl(c->fd, DRM_IOCTL_WAIT_VBLANK, &v) < 0 ? 0 : v.reply.sequence;
}

static int save(struct card *c, const char *path)
{
	struct drm_mode_crtc r;
	struct shown s;
	FILE *f;
	int bad;

	if (!crtc_fb(c, &r) || map_fb(c, r.fb_id, &s) < 0) {
		fprintf(stderr, "drmprobe: cannot map the CRTC's framebuffer: %s\n",
			strerror(errno));
		return 1;
	}
	f = fopen(path, "wb");
	bad = !f || fwrite(s.map, 1, s.len, f) != s.len;
	if (f && fclose(f))
		bad = 1;
	if (bad) {
		fprintf(stderr, "drmprobe: %s: %s\n", path, strerror(errno));
		return 1;
	}
	printf("fb %u %ux%u pitch %u format %.4s mode %s %ux%u@%u at %u,%u\n", s.fb_id,
	       s.width, s.height, s.pitch, (const char *)&s.format, r.mode.name,
	       r.mode.hdisplay, r.mode.vdisplay, r.mode.vrefresh, r.x, r.y);
	return 0;
}

#define NSHOWN 8

static int capture(struct card *c, long want, long secs)
{
	struct shown cache[NSHOWN];
	struct drm_mode_crtc r;
	uint32_t first = 0, last = 0, seq;
	long frames = 0, torn = 0, others = 0;
	size_t ncache = 0;
	time_t until = time(NULL) + secs;

	while (frames < want && time(NULL) < until) {
		struct shown *s = NULL;
		uint32_t fb, after;
		uint64_t hash;

		seq = vblank_wait(c, 1);
		fb = crtc_fb(c, &r);
		if (!fb || fb == last)
			continue;
		for (size_t k = 0; k < ncache; k++)
			if (cache[k].fb_id == fb)
				s = &cache[k];
		if (!s && ncache < NSHOWN && map_fb(c, fb, &cache[ncache]) == 0)
			s = &cache[ncache++];
		if (!s || (s->format != FOURCC_XRGB8888 && s->format != FOURCC_RGB565)) {
			fprintf(stderr, "drmprobe: fb %u cannot be read\n", fb);
			return 1;
		}
		hash = hash_rgb(s, r.mode.hdisplay, r.mode.vdisplay);
		after = vblank_wait(c, 0);
		if (crtc_fb(c, &r) != fb || after - seq > 1) {
			torn++;
			continue;
		}
		printf("frame %ld vblank %u fb %u hash %016llx\n", frames++, seq, fb,
		       (unsigned long long)hash);
		last = fb;
		if (!first)
			first = fb;
		else if (fb != first)
			others++;
		else if (others)
			break;
	}
	printf("capture: %ld frames, %ld copies dropped (the screen changed during "
	       "them)%s\n", frames, torn, others && last == first ? ", restored" : "");
	fflush(stdout);
	return 0;
}

static int hold(struct card *c, long secs)
{
	if (xioctl(c->fd, DRM_IOCTL_SET_MASTER, NULL) < 0) {
		fprintf(stderr, "drmprobe: SET_MASTER: %s\n", strerror(errno));
		return 1;
	}
	printf("holding\n");
	fflush(stdout);
	sleep((unsigned)secs);
	return 0;
}

int main(int argc, char **argv)
{
	const char *dev = "/dev/dri/card0";
	struct card c;
	int a = 1;

	if (argc > 2 && !strcmp(argv[1], "-d")) {
		dev = argv[2];
		a = 3;
	}
	if (a >= argc) {
		fprintf(stderr, "usage: drmprobe [-d DEV] info|check|save FILE|"
				"capture N SECS|hold SECS\n");
		return 2;
	}
	if (card_open(&c, dev) < 0)
		return 1;
	/* The first to open a card becomes its master: only hold may stay. */
	if (strcmp(argv[a], "hold"))
		xioctl(c.fd, DRM_IOCTL_DROP_MASTER, NULL);
	if (!strcmp(argv[a], "save") && a + 1 < argc)
		return save(&c, argv[a + 1]);
	if (!strcmp(argv[a], "capture") && a + 2 < argc)
		return capture(&c, atol(argv[a + 1]), atol(argv[a + 2]));
	if (!strcmp(argv[a], "hold") && a + 1 < argc)
		return hold(&c, atol(argv[a + 1]));
	if (!strcmp(argv[a], "info"))
		return info(&c);
	if (!strcmp(argv[a], "check"))
		return check(&c);
	fprintf(stderr, "drmprobe: unknown command %s\n", argv[a]);
	return 2;
}
