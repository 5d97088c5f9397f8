/*
 * drm_pick.c - the DRM display's choices, as pure functions (drm.h): which
 * output, which format, whether a buffer fits, the refresh rate, the
 * screen a sky record of the card describes.
 */
#include "display/drm.h"
#include "base/err.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/sysmacros.h>
#include <sys/types.h>

static const drm_enc_info *find_enc(const drm_enc_info *encs, size_t n,
				    uint32_t id)
{
	for (size_t k = 0; k < n && id; k++)
		if (encs[k].id == id)
			return &encs[k];
	return NULL;
}

static int find_crtc(const drm_crtc_info *crtcs, size_t n, uint32_t id)
{
	for (size_t k = 0; k < n && id; k++)
		if (crtcs[k].id == id)
			return (int)k;
	return -1;
}

int drm_pick_output(const drm_conn_info *conns, size_t nconns,
		    const drm_enc_info *encs, size_t nencs,
		    const drm_crtc_info *crtcs, size_t ncrtcs, size_t *conn,
		    size_t *crtc, char *why, size_t whylen)
{
	char names[160] = "";
	size_t used = 0;

	for (size_t i = 0; i < nconns; i++) {
		const drm_enc_info *e;
		int k;

		if (!conns[i].connected || conns[i].nmodes < 1)
			continue;
		if (used < sizeof(names))
			used += (size_t)snprintf(names + used, sizeof(names) - used,
						 "%s%s", used ? ", " : "",
						 conns[i].name);
		e = find_enc(encs, nencs, conns[i].encoder_id);
		k = e ? find_crtc(crtcs, ncrtcs, e->crtc_id) : -1;
		if (k < 0 || !crtcs[k].mode_valid || !crtcs[k].fb_id)
			continue;
		*conn = i;
		*crtc = (size_t)k;
		return 0;
	}
	errno = ENODEV;
	if (!used)
		return err_set(why, whylen,
			       "no connected connector (%zu connector%s, none "
			       "connected with modes)",
			       nconns, nconns == 1 ? "" : "s");
	return err_set(why, whylen,
		       "no CRTC shows a picture on the connected connector(s) "
		       "%s: the console is not on this card, or the output is "
		       "off",
		       names);
}

int drm_fourcc_format(uint32_t fourcc, canvas_format *fmt, char *why,
		      size_t whylen)
{
	static const struct {
		uint32_t fourcc;
		const char *name;
	} known[] = {
		{ DRM_FOURCC_XRGB8888, "xrgb8888" },
		{ DRM_FOURCC_OF('A', 'R', '2', '4'), "xrgb8888" },
		{ DRM_FOURCC_OF('X', 'B', '2', '4'), "xbgr8888" },
		{ DRM_FOURCC_OF('A', 'B', '2', '4'), "xbgr8888" },
		{ DRM_FOURCC_RGB565, "rgb565" },
		{ DRM_FOURCC_OF('B', 'G', '1', '6'), "bgr565" },
	};

	for (size_t k = 0; k < sizeof(known) / sizeof(known[0]); k++)
		if (known[k].fourcc == fourcc)
			return canvas_format_by_name(known[k].name, fmt);
	errno = ENOTSUP;
	return err_set(why, whylen,
		       "unsupported framebuffer format %c%c%c%c (0x%08x); "
		       "supported: XR24 AR24 XB24 AB24 RG16 BG16",
		       (int)(fourcc & 0x7f) >= ' ' ? (int)(fourcc & 0x7f) : '?',
		       (int)(fourcc >> 8 & 0x7f) >= ' ' ? (int)(fourcc >> 8 & 0x7f) : '?',
		       (int)(fourcc >> 16 & 0x7f) >= ' ' ? (int)(fourcc >> 16 & 0x7f) : '?',
		       (int)(fourcc >> 24 & 0x7f) >= ' ' ? (int)(fourcc >> 24 & 0x7f) : '?',
		       fourcc);
}

int drm_pick_format(unsigned bpp, uint32_t *fourcc, canvas_format *fmt,
		    char *why, size_t whylen)
{
	if (bpp == 16) {
		*fourcc = DRM_FOURCC_RGB565;
		return canvas_format_by_name("rgb565", fmt);
	}
	if (bpp == 24 || bpp == 32) {
		*fourcc = DRM_FOURCC_XRGB8888;
		return canvas_format_by_name("xrgb8888", fmt);
	}
	errno = ENOTSUP;
	return err_set(why, whylen,
		       "the console's framebuffer has %u bits a pixel; "
		       "supported: 16 (rgb565), 24 and 32 (xrgb8888)",
		       bpp);
}

int drm_check_dumb(unsigned width, unsigned height, unsigned bpp,
		   uint32_t pitch, uint64_t size, char *why, size_t whylen)
{
	uint64_t row = (uint64_t)width * (bpp / 8);

	errno = EINVAL;
	if (!width || !height || bpp % 8)
		return err_set(why, whylen, "a %ux%u buffer at %u bpp", width,
			       height, bpp);
	if (pitch < row)
		return err_set(why, whylen,
			       "the driver's pitch %u is shorter than a row "
			       "of %ux%u bytes",
			       pitch, width, bpp / 8);
	if (size < (uint64_t)pitch * height)
		return err_set(why, whylen,
			       "the driver's buffer of %llu bytes is smaller "
			       "than %u rows of %u bytes",
			       (unsigned long long)size, height, pitch);
	errno = 0;
	return 0;
}

double drm_mode_hz(uint32_t clock_khz, unsigned htotal, unsigned vtotal,
		   int interlace, int dblscan)
{
	double frame = (double)htotal * vtotal;

	if (!clock_khz || !htotal || !vtotal)
		return 0;
	if (interlace)
		frame /= 2;
	if (dblscan)
		frame *= 2;
	return (double)clock_khz * 1000.0 / frame;
}

uint32_t drm_missed(uint32_t expected, uint32_t got)
{
	uint32_t d = got - expected;

	return d < 0x80000000u ? d : 0;
}

int drm_sky_screen(const drm_screen *s, skyrec *r, char *name,
		   size_t namelen)
{
	int n;

	memset(r, 0, sizeof(*r));
	r->rdev = s->card_rdev;
	r->xres = s->w;
	r->yres = s->h;
	r->xres_virtual = s->fb_w;
	r->yres_virtual = s->fb_h;
	r->xoffset = s->x;
	r->yoffset = s->y;
	r->stride = s->pitch;
	r->fmt = s->fmt;
	r->kd_mode = SKYREC_NO_CONSOLE;
	n = snprintf(name, namelen, "card%u-%s",
		     minor((dev_t)s->card_rdev), s->conn);
	if (n < 0 || (size_t)n >= namelen) {
		errno = ENAMETOOLONG;
		return -1;
	}
	return 0;
}
