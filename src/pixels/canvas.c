/*
 * canvas.c - pixel layouts: checking, naming, packing and raw access;
 * row copies.
 *
 * Packing and unpacking are written for any (offset, length) field so that
 * they stay defined (no out-of-range shifts) even for a layout nobody has
 * checked; only canvas_format_check() decides what the program accepts.
 */
#include "pixels/canvas.h"
#include "base/err.h"

#include <stdio.h>
#include <string.h>

static const struct named_format {
	const char *name;
	canvas_format f;
} formats[] = {
	{"xrgb8888", {32, {16, 8}, {8, 8}, {0, 8}}},
	{"xbgr8888", {32, {0, 8}, {8, 8}, {16, 8}}},
	{"rgbx8888", {32, {24, 8}, {16, 8}, {8, 8}}},
	{"bgrx8888", {32, {8, 8}, {16, 8}, {24, 8}}},
	{"rgb888", {24, {16, 8}, {8, 8}, {0, 8}}},
	{"bgr888", {24, {0, 8}, {8, 8}, {16, 8}}},
	{"rgb565", {16, {11, 5}, {5, 6}, {0, 5}}},
	{"bgr565", {16, {0, 5}, {5, 6}, {11, 5}}},
};

#define NFORMATS (sizeof(formats) / sizeof(formats[0]))

const char *canvas_format_names(void)
{
	return "xrgb8888 xbgr8888 rgbx8888 bgrx8888 rgb888 bgr888 rgb565 bgr565";
}

int canvas_format_by_name(const char *name, canvas_format *f)
{
	if (!name)
		return -1;
	for (size_t i = 0; i < NFORMATS; i++) {
		if (strcmp(formats[i].name, name) == 0) {
			*f = formats[i].f;
			return 0;
		}
	}
	return -1;
}

static int field_eq(canvas_field a, canvas_field b)
{
	return a.offset == b.offset && a.length == b.length;
}

const char *canvas_format_name(const canvas_format *f)
{
	for (size_t i = 0; i < NFORMATS; i++) {
		const canvas_format *k = &formats[i].f;
		if (k->bpp == f->bpp && field_eq(k->red, f->red) &&
		    field_eq(k->green, f->green) && field_eq(k->blue, f->blue))
			return formats[i].name;
	}
	return "custom";
}

int canvas_format_check(const canvas_format *f, char *why, size_t whylen)
{
	static const char *const cname[3] = {"red", "green", "blue"};
	const canvas_field *ch[3] = {&f->red, &f->green, &f->blue};
	char what[160];

	if (f->bpp == 1 || f->bpp == 2 || f->bpp == 4 || f->bpp == 8) {
		snprintf(what, sizeof what, "%u bpp (palette) is not supported",
			 f->bpp);
		goto refuse;
	}
	if (f->bpp != 16 && f->bpp != 24 && f->bpp != 32) {
		snprintf(what, sizeof what, "%u bpp is not supported", f->bpp);
		goto refuse;
	}
	if (f->bpp == 16 ? !(f->red.length == 5 && f->green.length == 6 &&
			     f->blue.length == 5)
			 : !(f->red.length == 8 && f->green.length == 8 &&
			     f->blue.length == 8)) {
		snprintf(what, sizeof what,
			 "%u bpp with channels %u-%u-%u is not supported",
			 f->bpp, f->red.length, f->green.length,
			 f->blue.length);
		goto refuse;
	}
	for (int i = 0; i < 3; i++) {
		/* offset alone can be huge; compare without adding first */
		if (ch[i]->offset >= f->bpp ||
		    ch[i]->length > f->bpp - ch[i]->offset) {
			snprintf(what, sizeof what,
				 "%s field (offset %u, length %u) lies outside "
				 "a %u bpp pixel",
				 cname[i], ch[i]->offset, ch[i]->length,
				 f->bpp);
			goto refuse;
		}
		if (f->bpp != 16 && ch[i]->offset % 8) {
			snprintf(what, sizeof what,
				 "%s field at bit %u is not byte aligned",
				 cname[i], ch[i]->offset);
			goto refuse;
		}
	}
	for (int i = 0; i < 3; i++) {
		for (int j = i + 1; j < 3; j++) {
			unsigned a0 = ch[i]->offset, a1 = a0 + ch[i]->length;
			unsigned b0 = ch[j]->offset, b1 = b0 + ch[j]->length;
			if (a0 < b1 && b0 < a1) {
				snprintf(what, sizeof what,
					 "%s field (bits %u..%u) overlaps %s "
					 "field (bits %u..%u)",
					 cname[i], a0, a1 - 1, cname[j], b0,
					 b1 - 1);
				goto refuse;
			}
		}
	}
	return 0;
refuse:
	return err_set(why, whylen, "%s; supported: %s", what,
		       canvas_format_names());
}

/* Only fields inside a 32-bit value can be addressed; others read as 0. */
static int field_usable(canvas_field fl)
{
	return fl.length >= 1 && fl.length <= 32 && fl.offset < 32 &&
	       fl.length <= 32 - fl.offset;
}

static uint32_t field_mask(unsigned length)
{
	return length >= 32 ? 0xffffffffu : (1u << length) - 1u;
}

/* 8-bit v -> length bits, rounded to nearest (for length < 8), widened by
 * replication for length > 8. */
static uint32_t narrow(unsigned v, unsigned length)
{
	uint32_t max = field_mask(length);

	if (length == 8)
		return v;
	if (length < 8)
		return (v * max + 127u) / 255u;
	uint64_t out = 0;
	for (unsigned have = 0; have < length; have += 8)
		out = (out << 8) | v;
	return (uint32_t)(out >> (((length + 7) / 8) * 8 - length)) & max;
}

/* length bits -> 8 bits: replicate the top bits (so 0x1f -> 0xff), or keep
 * the top 8 bits of a wider field. */
static unsigned widen(uint32_t v, unsigned length)
{
	if (length >= 8)
		return (unsigned)(v >> (length - 8)) & 0xffu;
	unsigned out = 0;
	int shift = 8 - (int)length;
	while (shift > 0) {
		out |= v << shift;
		shift -= (int)length;
	}
	out |= v >> -shift;
	return out & 0xffu;
}

static uint32_t pack1(canvas_field fl, unsigned v)
{
	if (!field_usable(fl))
		return 0;
	return narrow(v, fl.length) << fl.offset;
}

static unsigned unpack1(canvas_field fl, uint32_t native)
{
	if (!field_usable(fl))
		return 0;
	return widen((native >> fl.offset) & field_mask(fl.length), fl.length);
}

uint32_t canvas_pack(const canvas_format *f, canvas_rgb c)
{
	return pack1(f->red, (c >> 16) & 0xffu) |
	       pack1(f->green, (c >> 8) & 0xffu) | pack1(f->blue, c & 0xffu);
}

canvas_rgb canvas_unpack(const canvas_format *f, uint32_t native)
{
	return (canvas_rgb)unpack1(f->red, native) << 16 |
	       (canvas_rgb)unpack1(f->green, native) << 8 |
	       (canvas_rgb)unpack1(f->blue, native);
}

uint32_t canvas_get_native(const canvas *c, int x, int y)
{
	unsigned n = canvas_bytes_pp(&c->fmt);
	const uint8_t *p = canvas_row(c, y) + (size_t)x * n;
	uint32_t v = 0;

	for (unsigned i = 0; i < n && i < 4; i++)
		v |= (uint32_t)p[i] << (8 * i);
	return v;
}

void canvas_put_native(canvas *c, int x, int y, uint32_t v)
{
	unsigned n = canvas_bytes_pp(&c->fmt);
	uint8_t *p = canvas_row(c, y) + (size_t)x * n;

	for (unsigned i = 0; i < n && i < 4; i++)
		p[i] = (uint8_t)(v >> (8 * i));
}

void canvas_copy_rows(uint8_t *dst, size_t dst_stride, const uint8_t *src,
		      size_t src_stride, size_t row_bytes, int rows)
{
	for (int j = 0; j < rows; j++)
		memcpy(dst + (size_t)j * dst_stride,
		       src + (size_t)j * src_stride, row_bytes);
}
