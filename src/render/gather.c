/*
 * gather.c - native-pixel gathers per pixel size.
 *
 * The saved sky has no stride padding (stride = W * bytes per pixel), so a
 * gather index is also a pixel offset.  One loop per pixel size lets the
 * compiler keep each to a load and a store.
 */
#include "render/gather.h"

#include <string.h>

/* Any stride: a row that is not aligned for its pixel size (possible with
 * odd padding) is written bytewise, since a misaligned wide store is
 * undefined in C and faults on some ARM framebuffer mappings. */
static void gather_bytes(const canvas *sky, uint8_t *row, int first, int n,
			 const uint32_t *idx, size_t bpp)
{
	uint8_t *dst = row + (size_t)first * bpp;

	for (int x = 0; x < n; x++)
		if (idx[x] != GATHER_SKIP)
			memcpy(dst + bpp * (size_t)x,
			       sky->pixels + bpp * (size_t)idx[x], bpp);
}

/*
 * dst[x] = src[idx[x]] for the water pixels of [0, n) of 2- or 4-byte
 * pixels: four a step with one test of the four indices (no water row but
 * a sphere's has skipped pixels), so that a pixel costs little more than
 * its load and store.
 */
#define GATHER_LOOP(T)                                                       \
	do {                                                                 \
		const T *src = (const T *)(const void *)sky->pixels;         \
		T *dst = (T *)(void *)row + first;                           \
		const uint32_t *ix = idx, *end4 = idx + (n & ~3);            \
                                                                             \
		for (; ix < end4; ix += 4, dst += 4) {                       \
			uint32_t a = ix[0], b = ix[1], c = ix[2], d = ix[3]; \
                                                                             \
			if (a != GATHER_SKIP && b != GATHER_SKIP &&          \
			    c != GATHER_SKIP && d != GATHER_SKIP) {          \
				dst[0] = src[a];                             \
				dst[1] = src[b];                             \
				dst[2] = src[c];                             \
				dst[3] = src[d];                             \
				continue;                                    \
			}                                                    \
			for (int k = 0; k < 4; k++)                          \
				if (ix[k] != GATHER_SKIP)                    \
					dst[k] = src[ix[k]];                 \
		}                                                            \
		for (int k = 0; k < (n & 3); k++)                            \
			if (ix[k] != GATHER_SKIP)                            \
				dst[k] = src[ix[k]];                         \
	} while (0)

void gather_row(const canvas *sky, canvas *out, int j, int first, int n,
		const uint32_t *idx)
{
	uint8_t *row = canvas_row(out, j);
	size_t bpp = out->fmt.bpp / 8;

	if ((uintptr_t)row % bpp) {
		gather_bytes(sky, row, first, n, idx, bpp);
		return;
	}
	switch (out->fmt.bpp) {
	case 32:
		GATHER_LOOP(uint32_t);
		break;
	case 16:
		GATHER_LOOP(uint16_t);
		break;
	default: {
		const uint8_t *src = sky->pixels;
		uint8_t *dst = row + (size_t)first * 3;

		for (int x = 0; x < n; x++)
			if (idx[x] != GATHER_SKIP)
				memcpy(dst + 3 * x, src + 3 * (size_t)idx[x], 3);
		break;
	}
	}
}
#undef GATHER_LOOP

/*
 * The blend, out = (R sky + (256 - R) c + 128) >> 8 per 8-bit channel
 * (R in Q8), is what canvas_unpack -> blend -> canvas_pack gives; the
 * loops below reach the same bits without leaving native pixels:
 *
 * 32 and 24 bpp with 8-bit channels at byte offsets: the native value's
 * bytes are the channels, so the blend runs on the native value in two
 * 16-bit-lane halves (bytes 0 and 2, bytes 1 and 3; a lane holds at most
 * 255 256 + 128 < 2^16, so no lane carries into the next) against the
 * packed water colour, and the bytes that are no channel are cleared, as
 * canvas_pack leaves them.
 *
 * 16 bpp 5-6-5 at any offsets: each field is widened as canvas_unpack does
 * (v << 3 | v >> 2 = 33 v >> 2; v << 2 | v >> 4 = 65 v >> 4), blended, and
 * narrowed as canvas_pack does ((b 31 + 127) / 255 = (249 b + 1014) >> 11
 * and (b 63 + 127) / 255 = (253 b + 505) >> 10, both checked for every
 * b by tests/test_gather.c through the generic path).
 *
 * Aligned rows go four pixels a step in vectors (blend_vec); misaligned
 * rows pixel by pixel with bytewise stores, as gather_row.
 */

/* The generic path: any layout the canvas code can pack. */
static void blend_generic(const canvas *sky, canvas *out, int j, int first,
			  int n, const uint32_t *idx, const uint16_t *refl,
			  unsigned const_r, canvas_rgb c)
{
	for (int x = 0; x < n; x++) {
		unsigned r = refl ? refl[x] : const_r, q = 256 - r;
		canvas_rgb s, o = 0;

		if (idx[x] == GATHER_SKIP)
			continue;
		s = canvas_get(sky, (int)(idx[x] % (uint32_t)sky->width),
			       (int)(idx[x] / (uint32_t)sky->width));
		for (int sh = 0; sh <= 16; sh += 8)
			o |= (((((s >> sh) & 0xff) * r + ((c >> sh) & 0xff) * q) +
			       128) >> 8) << sh;
		canvas_put(out, first + x, j, o);
	}
}

/* What the loops need of the layout and the water colour. */
typedef struct blend {
	/* 8-8-8 at byte offsets: the packed colour's even and odd bytes,
	 * and the bytes that are channels */
	uint32_t ce, co, keep;
	/* 5-6-5: field offsets, the colour's 8-bit channels */
	unsigned ro, go, bo, cr, cg, cb;
} blend;

enum { BL_32 = 4, BL_24 = 3, BL_16 = 2 }; /* bytes a pixel */

static inline uint32_t blend_px(const blend *b, int kind, uint32_t s,
				unsigned r)
{
	unsigned q = 256 - r;

	if (kind != BL_16) {
		uint32_t e = (((s & 0x00ff00ffu) * r + b->ce * q + 0x00800080u) >> 8) &
			     0x00ff00ffu;
		uint32_t o = (((s >> 8) & 0x00ff00ffu) * r + b->co * q + 0x00800080u) &
			     0xff00ff00u;

		return (e | o) & b->keep;
	} else {
		unsigned vr = (((s >> b->ro) & 31) * 33) >> 2;
		unsigned vg = (((s >> b->go) & 63) * 65) >> 4;
		unsigned vb = (((s >> b->bo) & 31) * 33) >> 2;

		vr = (vr * r + b->cr * q + 128) >> 8;
		vg = (vg * r + b->cg * q + 128) >> 8;
		vb = (vb * r + b->cb * q + 128) >> 8;
		return ((vr * 249 + 1014) >> 11) << b->ro |
		       ((vg * 253 + 505) >> 10) << b->go |
		       ((vb * 249 + 1014) >> 11) << b->bo;
	}
}

static inline uint32_t load_px(const uint8_t *sky, int kind, uint32_t i)
{
	const uint8_t *p = sky + (size_t)kind * i;

	if (kind == BL_32)
		return ((const uint32_t *)(const void *)sky)[i];
	if (kind == BL_16)
		return ((const uint16_t *)(const void *)sky)[i];
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16;
}

/* Pixel x of a row: one store of the pixel's size when the row is
 * aligned for it, else byte by byte (24 bpp always). */
static inline void store_px(uint8_t *dst, int kind, int x, uint32_t v,
			    int aligned)
{
	uint8_t *p = dst + (size_t)kind * (size_t)x;

	if (aligned && kind == BL_32) {
		((uint32_t *)(void *)dst)[x] = v;
	} else if (aligned && kind == BL_16) {
		((uint16_t *)(void *)dst)[x] = (uint16_t)v;
	} else {
		for (int k = 0; k < kind; k++)
			p[k] = (uint8_t)(v >> (8 * k));
	}
}

/* Pixel by pixel; kept apart per case (layout, constant or per-pixel R,
 * aligned or not) by constant arguments, so that each loop is a straight
 * one. */
static inline __attribute__((always_inline)) void
blend_loop(const blend *bp, const int kind, const uint8_t *sky, uint8_t *dst,
	   int x, int n, const uint32_t *idx, const uint16_t *refl,
	   unsigned const_r, const int per_pixel, const int aligned)
{
	const blend b = *bp;

	for (; x < n; x++)
		if (idx[x] != GATHER_SKIP)
			store_px(dst, kind, x,
				 blend_px(&b, kind, load_px(sky, kind, idx[x]),
					  per_pixel ? refl[x] : const_r),
				 aligned);
}

/*
 * Aligned rows, four pixels a step in 32-bit lanes (GCC vectors: SSE2 or
 * an AVX2 clone, NEON), the same arithmetic as blend_px.  The vector
 * stores start once the row reaches their own size's alignment (16 or 8
 * bytes), so that no store crosses it even where the mapping faults on
 * that; 24 bpp stores four pixels as three 4-byte-aligned words.  A group
 * with a skipped pixel goes pixel by pixel, since a masked store would
 * read the framebuffer.
 */
typedef uint32_t v4u __attribute__((vector_size(16)));
typedef uint16_t v4h __attribute__((vector_size(8)));

static inline __attribute__((always_inline)) void
blend_vec(const blend *bp, const int kind, const uint8_t *sky, uint8_t *dst,
	  int n, const uint32_t *idx, const uint16_t *refl, unsigned const_r,
	  const int per_pixel)
{
	const blend b = *bp;
	const size_t vbytes = kind == BL_24 ? 4 : 4 * (size_t)kind;
	const v4u m = { 0x00ff00ffu, 0x00ff00ffu, 0x00ff00ffu, 0x00ff00ffu };
	const v4u zero = { 0, 0, 0, 0 };
	const v4u ce = zero + b.ce, co = zero + b.co, keep = zero + b.keep;
	const v4u cr = zero + b.cr, cg = zero + b.cg, cb = zero + b.cb;
	int x = 0;

	while (x < n && (uintptr_t)(dst + (size_t)kind * (size_t)x) % vbytes)
		x++;
	blend_loop(&b, kind, sky, dst, 0, x < n ? x : n, idx, refl, const_r,
		   per_pixel, 1);
	for (; x + 4 <= n; x += 4) {
		v4u s, r, q, v;

		if ((idx[x] == GATHER_SKIP) | (idx[x + 1] == GATHER_SKIP) |
		    (idx[x + 2] == GATHER_SKIP) | (idx[x + 3] == GATHER_SKIP)) {
			blend_loop(&b, kind, sky, dst, x, x + 4, idx, refl, const_r,
				   per_pixel, 1);
			continue;
		}
		s = (v4u){ load_px(sky, kind, idx[x]), load_px(sky, kind, idx[x + 1]),
			   load_px(sky, kind, idx[x + 2]),
			   load_px(sky, kind, idx[x + 3]) };
		r = per_pixel ? (v4u){ refl[x], refl[x + 1], refl[x + 2], refl[x + 3] }
			      : zero + const_r;
		q = 256 - r;
		if (kind != BL_16) {
			v = (((s & m) * r + ce * q + 0x00800080u) >> 8) & m;
			v |= (((s >> 8) & m) * r + co * q + 0x00800080u) & ~m;
			v &= keep;
		}
		if (kind == BL_32) {
			memcpy(dst + 4 * (size_t)x, &v, sizeof(v));
		} else if (kind == BL_24) {
			/* four 3-byte pixels as three aligned words */
			uint32_t *w = (uint32_t *)(void *)(dst + 3 * (size_t)x);

			w[0] = v[0] | v[1] << 24;
			w[1] = v[1] >> 8 | v[2] << 16;
			w[2] = v[2] >> 16 | v[3] << 8;
		} else {
			v4u vr = (((s >> b.ro) & 31) * 33) >> 2;
			v4u vg = (((s >> b.go) & 63) * 65) >> 4;
			v4u vb = (((s >> b.bo) & 31) * 33) >> 2;
			v4h h;

			vr = (vr * r + cr * q + 128) >> 8;
			vg = (vg * r + cg * q + 128) >> 8;
			vb = (vb * r + cb * q + 128) >> 8;
			v = ((vr * 249 + 1014) >> 11) << b.ro |
			    ((vg * 253 + 505) >> 10) << b.go |
			    ((vb * 249 + 1014) >> 11) << b.bo;
			h = __builtin_convertvector(v, v4h);
			memcpy(dst + 2 * (size_t)x, &h, sizeof(h));
		}
	}
	blend_loop(&b, kind, sky, dst, x, n, idx, refl, const_r, per_pixel, 1);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BLEND_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BLEND_CLONES
#endif

BLEND_CLONES static void blend_vec32(const blend *b, const uint8_t *sky,
				     uint8_t *dst, int n, const uint32_t *idx,
				     const uint16_t *refl, unsigned const_r)
{
	if (refl)
		blend_vec(b, BL_32, sky, dst, n, idx, refl, 0, 1);
	else
		blend_vec(b, BL_32, sky, dst, n, idx, NULL, const_r, 0);
}

BLEND_CLONES static void blend_vec24(const blend *b, const uint8_t *sky,
				     uint8_t *dst, int n, const uint32_t *idx,
				     const uint16_t *refl, unsigned const_r)
{
	if (refl)
		blend_vec(b, BL_24, sky, dst, n, idx, refl, 0, 1);
	else
		blend_vec(b, BL_24, sky, dst, n, idx, NULL, const_r, 0);
}

BLEND_CLONES static void blend_vec16(const blend *b, const uint8_t *sky,
				     uint8_t *dst, int n, const uint32_t *idx,
				     const uint16_t *refl, unsigned const_r)
{
	if (refl)
		blend_vec(b, BL_16, sky, dst, n, idx, refl, 0, 1);
	else
		blend_vec(b, BL_16, sky, dst, n, idx, NULL, const_r, 0);
}

/* Misaligned rows (24 bpp: rows not 4-byte aligned): bytewise stores. */
static void blend_bytewise(const blend *b, int kind, const uint8_t *sky,
			   uint8_t *dst, int n, const uint32_t *idx,
			   const uint16_t *refl, unsigned const_r)
{
	switch (kind * 2 + !refl) {
	case BL_32 * 2:
		blend_loop(b, BL_32, sky, dst, 0, n, idx, refl, 0, 1, 0);
		break;
	case BL_32 * 2 + 1:
		blend_loop(b, BL_32, sky, dst, 0, n, idx, NULL, const_r, 0, 0);
		break;
	case BL_24 * 2:
		blend_loop(b, BL_24, sky, dst, 0, n, idx, refl, 0, 1, 0);
		break;
	case BL_24 * 2 + 1:
		blend_loop(b, BL_24, sky, dst, 0, n, idx, NULL, const_r, 0, 0);
		break;
	case BL_16 * 2:
		blend_loop(b, BL_16, sky, dst, 0, n, idx, refl, 0, 1, 0);
		break;
	default:
		blend_loop(b, BL_16, sky, dst, 0, n, idx, NULL, const_r, 0, 0);
		break;
	}
}

static int bytes_888(const canvas_format *f)
{
	const canvas_field *ch[3] = { &f->red, &f->green, &f->blue };

	for (int k = 0; k < 3; k++)
		if (ch[k]->length != 8 || ch[k]->offset % 8 ||
		    ch[k]->offset + 8 > f->bpp)
			return 0;
	return 1;
}

static int fields_565(const canvas_format *f)
{
	return f->bpp == 16 && f->red.length == 5 && f->green.length == 6 &&
	       f->blue.length == 5 && f->red.offset <= 11 &&
	       f->green.offset <= 10 && f->blue.offset <= 11;
}

static int same_format(const canvas_format *a, const canvas_format *b)
{
	return a->bpp == b->bpp && a->red.offset == b->red.offset &&
	       a->red.length == b->red.length &&
	       a->green.offset == b->green.offset &&
	       a->green.length == b->green.length &&
	       a->blue.offset == b->blue.offset &&
	       a->blue.length == b->blue.length;
}

void gather_row_blend(const canvas *sky, canvas *out, int j, int first, int n,
		      const uint32_t *idx, const uint16_t *refl,
		      unsigned const_r, canvas_rgb c)
{
	const canvas_format *f = &out->fmt;
	uint8_t *row = canvas_row(out, j);
	size_t bpp = f->bpp / 8;
	uint8_t *dst = row + (size_t)first * bpp;
	/* 24 bpp: words of 4 pixels need the row 4-byte aligned */
	int aligned = (uintptr_t)row % (bpp == 3 ? 4 : bpp) == 0;
	blend b = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
	int kind;

	if (same_format(&sky->fmt, f) && (f->bpp == 32 || f->bpp == 24) &&
	    bytes_888(f)) {
		uint32_t cn = canvas_pack(f, c);

		b.ce = cn & 0x00ff00ffu;
		b.co = (cn >> 8) & 0x00ff00ffu;
		b.keep = 0xffu << f->red.offset | 0xffu << f->green.offset |
			 0xffu << f->blue.offset;
		kind = f->bpp == 32 ? BL_32 : BL_24;
	} else if (same_format(&sky->fmt, f) && fields_565(f)) {
		b.ro = f->red.offset;
		b.go = f->green.offset;
		b.bo = f->blue.offset;
		b.cr = (c >> 16) & 0xff;
		b.cg = (c >> 8) & 0xff;
		b.cb = c & 0xff;
		kind = BL_16;
	} else {
		blend_generic(sky, out, j, first, n, idx, refl, const_r, c);
		return;
	}
	if (aligned && kind == BL_32)
		blend_vec32(&b, sky->pixels, dst, n, idx, refl, const_r);
	else if (aligned && kind == BL_24)
		blend_vec24(&b, sky->pixels, dst, n, idx, refl, const_r);
	else if (aligned && kind == BL_16)
		blend_vec16(&b, sky->pixels, dst, n, idx, refl, const_r);
	else
		blend_bytewise(&b, kind, sky->pixels, dst, n, idx, refl, const_r);
}
