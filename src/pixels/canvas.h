/*
 * canvas.h - a backend-neutral screen: memory, geometry and pixel layout.
 *
 * The renderer draws into a canvas and never knows whether its memory is a
 * mapped /dev/fb0, a test buffer with guard bytes, or a PNG loaded into
 * memory (psplash's canvas struct is the pattern).  The pixel layout is
 * described exactly as struct fb_var_screeninfo gives it: bits per pixel and
 * an (offset, length) bit field per channel inside the little-endian pixel
 * value.
 *
 * Supported: 16 bpp with 5-6-5 channels (RGB565, BGR565), 24 bpp and 32 bpp
 * with 8-8-8 channels at any byte-aligned, non-overlapping offsets (RGB888,
 * BGR888, XRGB8888, XBGR8888, RGBX8888, ...).  Everything else (palettes,
 * 1 bpp, 4-4-4, 10-10-10) is refused by canvas_format_check().
 */
#ifndef CANVAS_H
#define CANVAS_H

#include <stddef.h>
#include <stdint.h>

typedef struct canvas_field {
	unsigned offset, length; /* as struct fb_bitfield */
} canvas_field;

typedef struct canvas_format {
	unsigned bpp; /* bits per pixel: 16, 24 or 32 */
	canvas_field red, green, blue;
} canvas_format;

typedef struct canvas {
	int width, height;
	size_t stride; /* bytes from one row to the next, >= width * bpp/8 */
	canvas_format fmt;
	uint8_t *pixels; /* first byte of row 0; not owned by the canvas */
} canvas;

/* 0x00RRGGBB, 8 bits a channel: the format-neutral colour. */
typedef uint32_t canvas_rgb;

/*
 * 0 if the layout is supported; else -1 with a one-line reason in why
 * (e.g. "8 bpp (palette) is not supported; supported: ...").
 */
int canvas_format_check(const canvas_format *f, char *why, size_t whylen);

/* By name: xrgb8888 xbgr8888 rgbx8888 bgrx8888 rgb888 bgr888 rgb565
 * bgr565.  0 on success, -1 for an unknown name. */
int canvas_format_by_name(const char *name, canvas_format *f);
/* The name of a known layout, or "custom". */
const char *canvas_format_name(const canvas_format *f);
/* Space-separated list of the names, for messages. */
const char *canvas_format_names(void);

static inline unsigned canvas_bytes_pp(const canvas_format *f)
{
	return f->bpp / 8;
}

/* Native pixel value <-> colour.  Channels narrower than 8 bits are widened
 * by bit replication (so 0x1f -> 0xff), and narrowed by rounding to
 * nearest. */
uint32_t canvas_pack(const canvas_format *f, canvas_rgb c);
canvas_rgb canvas_unpack(const canvas_format *f, uint32_t native);

/* Raw native pixel value at (x, y); no bounds check (callers own that). */
uint32_t canvas_get_native(const canvas *c, int x, int y);
void canvas_put_native(canvas *c, int x, int y, uint32_t v);

static inline canvas_rgb canvas_get(const canvas *c, int x, int y)
{
	return canvas_unpack(&c->fmt, canvas_get_native(c, x, y));
}
static inline void canvas_put(canvas *c, int x, int y, canvas_rgb rgb)
{
	canvas_put_native(c, x, y, canvas_pack(&c->fmt, rgb));
}

static inline uint8_t *canvas_row(const canvas *c, int y)
{
	return c->pixels + (size_t)y * c->stride;
}

/*
 * Copies rows rows of row_bytes bytes from src to dst, each with its own
 * stride (a page of the mapping, a canvas in memory).  Only memcpy: safe
 * in a signal handler (the fbdev emergency restore uses it).
 */
void canvas_copy_rows(uint8_t *dst, size_t dst_stride, const uint8_t *src,
		      size_t src_stride, size_t row_bytes, int rows);

#endif
