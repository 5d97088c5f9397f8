/*
 * gather.c - native-pixel gathers per pixel size.
 *
 * The saved sky has no stride padding (stride = W * bytes per pixel), so a
 * gather index is also a pixel offset.  One loop per pixel size lets the
 * compiler keep each to a load and a store.
 */
#include "gather.h"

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
	case 32: {
		const uint32_t *src = (const uint32_t *)(const void *)sky->pixels;
		uint32_t *dst = (uint32_t *)(void *)row + first;

		for (int x = 0; x < n; x++)
			if (idx[x] != GATHER_SKIP)
				dst[x] = src[idx[x]];
		break;
	}
	case 16: {
		const uint16_t *src = (const uint16_t *)(const void *)sky->pixels;
		uint16_t *dst = (uint16_t *)(void *)row + first;

		for (int x = 0; x < n; x++)
			if (idx[x] != GATHER_SKIP)
				dst[x] = src[idx[x]];
		break;
	}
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

void gather_row_blend(const canvas *sky, canvas *out, int j, int first, int n,
		      const uint32_t *idx, const uint16_t *refl,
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
