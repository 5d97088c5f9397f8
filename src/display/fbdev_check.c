/*
 * fbdev_check.c - the pure part of fbdev.h: what a driver's screeninfo
 * says about the pixel layout, the geometry, the second page and the
 * refresh rate, checked without a device (the tests feed it tables).
 */
#include "display/fbdev.h"
#include "base/err.h"

#include <errno.h>
#include <stdint.h>
#include <string.h>

#include "pixels/memfb.h"

static const char *visual_name(unsigned visual)
{
	switch (visual) {
	case FB_VISUAL_MONO01:
	case FB_VISUAL_MONO10:
		return "monochrome";
	case FB_VISUAL_PSEUDOCOLOR:
	case FB_VISUAL_STATIC_PSEUDOCOLOR:
		return "palette (pseudocolour)";
	case FB_VISUAL_FOURCC:
		return "fourcc";
	default:
		return "unknown";
	}
}

static void layout_format(const struct fb_var_screeninfo *v,
			  canvas_format *fmt)
{
	memset(fmt, 0, sizeof(*fmt));
	fmt->bpp = v->bits_per_pixel;
	fmt->red.offset = v->red.offset;
	fmt->red.length = v->red.length;
	fmt->green.offset = v->green.offset;
	fmt->green.length = v->green.length;
	fmt->blue.offset = v->blue.offset;
	fmt->blue.length = v->blue.length;
}

/* The memory and pixel layout: 0, or -1 and why. */
static int check_pixels(const struct fb_var_screeninfo *v,
			const struct fb_fix_screeninfo *f,
			const canvas_format *fmt, char *why, size_t whylen)
{
	char reason[200];

	if (f->type != FB_TYPE_PACKED_PIXELS)
		return err_set(why, whylen,
		    "unsupported memory layout (type %u, not packed pixels); "
		    "supported: packed pixels as %s",
		    f->type, canvas_format_names());
	if (v->grayscale == 1)
		return err_set(why, whylen,
		    "unsupported pixel layout: greyscale %u bpp; supported: %s",
		    v->bits_per_pixel, canvas_format_names());
	if (v->grayscale > 1 || f->visual == FB_VISUAL_FOURCC)
		return err_set(why, whylen,
		    "unsupported pixel layout: fourcc 0x%08x; supported: %s",
		    v->grayscale, canvas_format_names());
	if (v->nonstd)
		return err_set(why, whylen,
		    "unsupported pixel layout: non-standard format %u; "
		    "supported: %s",
		    v->nonstd, canvas_format_names());
	if (canvas_format_check(fmt, reason, sizeof(reason)) < 0) {
		/* reason ends with the supported layouts */
		return err_set(why, whylen,
		    "unsupported pixel layout (found %u bpp, red %u/%u, "
		    "green %u/%u, blue %u/%u as offset/length): %s",
		    v->bits_per_pixel, v->red.offset, v->red.length,
		    v->green.offset, v->green.length, v->blue.offset,
		    v->blue.length, reason);
	}
	if (v->red.msb_right || v->green.msb_right || v->blue.msb_right)
		return err_set(why, whylen,
		    "unsupported pixel layout: %s with bit-reversed channels "
		    "(msb_right); supported: %s",
		    canvas_format_name(fmt), canvas_format_names());
	if (f->visual != FB_VISUAL_TRUECOLOR &&
	    f->visual != FB_VISUAL_DIRECTCOLOR)
		return err_set(why, whylen,
		    "unsupported pixel layout: %s visual (%u) at %u bpp; "
		    "supported: true colour %s",
		    visual_name(f->visual), f->visual, v->bits_per_pixel,
		    canvas_format_names());
	return 0;
}

/* The visible page inside the virtual screen and inside the buffer:
 * 0 and *stride, or -1 and why. */
static int check_geometry(const struct fb_var_screeninfo *v,
			  const struct fb_fix_screeninfo *f, uint64_t bpp,
			  uint64_t *stride, char *why, size_t whylen)
{
	uint64_t need;

	if (v->xres < 1 || v->yres < 1 || v->xres > MEMFB_MAX_SIDE ||
	    v->yres > MEMFB_MAX_SIDE)
		return err_set(why, whylen,
		    "visible size %ux%u is out of range (1..%d)",
		    v->xres, v->yres, MEMFB_MAX_SIDE);
	if (v->xres_virtual < v->xres || v->yres_virtual < v->yres ||
	    v->xoffset > v->xres_virtual - v->xres ||
	    v->yoffset > v->yres_virtual - v->yres)
		return err_set(why, whylen,
		    "the visible %ux%u area at offset (%u, %u) lies outside "
		    "the virtual %ux%u screen",
		    v->xres, v->yres, v->xoffset, v->yoffset, v->xres_virtual,
		    v->yres_virtual);
	*stride = f->line_length ? f->line_length : v->xres_virtual * bpp;
	if (*stride < v->xres_virtual * bpp)
		return err_set(why, whylen,
		    "line_length %u is shorter than the virtual width, %u "
		    "pixels of %u bytes",
		    f->line_length, v->xres_virtual, (unsigned)bpp);
	need = ((uint64_t)v->yoffset + v->yres - 1) * *stride +
	       ((uint64_t)v->xoffset + v->xres) * bpp;
	if (need > f->smem_len)
		return err_set(why, whylen,
		    "the buffer is too small for its own geometry: smem_len "
		    "%u bytes, but the visible %ux%u page at offset (%u, %u) "
		    "with line_length %llu needs %llu",
		    f->smem_len, v->xres, v->yres, v->xoffset, v->yoffset,
		    (unsigned long long)*stride, (unsigned long long)need);
	return 0;
}

int fbdev_check_info(const struct fb_var_screeninfo *v,
		     const struct fb_fix_screeninfo *f, fbdev_layout *out,
		     char *why, size_t whylen)
{
	canvas_format fmt;
	uint64_t bpp, stride = 0;

	layout_format(v, &fmt);
	if (check_pixels(v, f, &fmt, why, whylen) < 0) {
		errno = ENOTSUP;
		return -1;
	}
	bpp = fmt.bpp / 8;
	if (check_geometry(v, f, bpp, &stride, why, whylen) < 0) {
		errno = EINVAL;
		return -1;
	}
	if (out) {
		out->fmt = fmt;
		out->stride = (size_t)stride;
		out->visible = (size_t)(v->yoffset * stride + v->xoffset * bpp);
	}
	return 0;
}

int fbdev_two_pages_fit(const struct fb_var_screeninfo *v,
			const struct fb_fix_screeninfo *f, size_t stride,
			char *why, size_t whylen)
{
	uint64_t bpp = v->bits_per_pixel / 8;
	uint64_t need = (2 * (uint64_t)v->yres - 1) * stride +
			((uint64_t)v->xoffset + v->xres) * bpp;
	unsigned step = f->ypanstep;

	if (need > f->smem_len) {
		err_set(why, whylen,
		    "the buffer holds one page only: %u bytes, two need %llu",
		    f->smem_len, (unsigned long long)need);
		return 0;
	}
	if ((v->vmode & FB_VMODE_YWRAP) && f->ywrapstep)
		step = f->ywrapstep;
	if (!step) {
		err_set(why, whylen, "the driver cannot pan: ypanstep is 0");
		return 0;
	}
	if (v->yres % step) {
		err_set(why, whylen,
		    "the pan step %u does not divide the height %u", step,
		    v->yres);
		return 0;
	}
	return 1;
}

/*
 * The DRM fbdev emulation answers FBIOPAN_DISPLAY with an atomic commit of
 * the new source offset, and succeeds, but what reaches the screen is up
 * to the DRM driver and the helper's copy of its shadow buffer: on the
 * 6.1 kernel of the qemu board, bochs with drm_fbdev_overalloc=200 keeps
 * showing the first page whatever the offset (board/qemu/README.md).  A
 * program cannot read back what is scanned out, so no test pan can prove
 * one shows; the single page drawn in place always does.  Page flips on
 * these drivers are what --drm is for.
 */
int fbdev_pan_trusted(const struct fb_fix_screeninfo *f, const char *card,
		      char *why, size_t whylen)
{
	static const char suffix[] = "drmfb";
	size_t n = strnlen(f->id, sizeof(f->id)), k = sizeof(suffix) - 1;
	int named = n >= k && !memcmp(f->id + n - k, suffix, k);
	int carded = card && card[0];
	char name[sizeof(f->id) + 1] = "the driver";

	if (!named && !carded)
		return 1;
	if (n) {
		memcpy(name, f->id, n);
		name[n] = '\0';
	}
	err_set(why, whylen,
		"%s is a DRM fbdev emulation%s%s: a pan it accepts may not "
		"be shown",
		name, carded ? " of " : "", carded ? card : "");
	return 0;
}

double fbdev_refresh_hz(const struct fb_var_screeninfo *v)
{
	double htotal, vtotal, hz;

	if (!v->pixclock)
		return 0;
	htotal = (double)v->left_margin + v->xres + v->right_margin +
		 v->hsync_len;
	vtotal = (double)v->upper_margin + v->yres + v->lower_margin +
		 v->vsync_len;
	/* Without any margins these are not timings: a driver that fills in
	 * a pixclock alone knows nothing about the refresh. */
	if (htotal == v->xres || vtotal == v->yres)
		return 0;
	if (v->vmode & FB_VMODE_INTERLACED)
		vtotal /= 2;
	if (v->vmode & FB_VMODE_DOUBLE)
		vtotal *= 2;
	hz = 1e12 / ((double)v->pixclock * htotal * vtotal);
	return hz;
}

void fbdev_sky_screen(const struct fb_var_screeninfo *v,
		      const fbdev_layout *lay, uint64_t rdev, skyrec *r)
{
	memset(r, 0, sizeof(*r));
	r->rdev = rdev;
	r->xres = v->xres;
	r->yres = v->yres;
	r->xres_virtual = v->xres_virtual;
	r->yres_virtual = v->yres_virtual;
	r->xoffset = v->xoffset;
	r->yoffset = v->yoffset;
	r->stride = (uint32_t)lay->stride;
	r->fmt = lay->fmt;
	r->kd_mode = SKYREC_NO_CONSOLE;
}
