/*
 * memfb.h - a canvas over malloc'd memory, for tests and for images.
 *
 * The pixel rows sit between two guard zones filled with a known pattern, so
 * a test can tell whether code wrote before row 0 or after the last row
 * (memfb_guard_ok).  Rows may carry stride padding; memfb_poison() fills
 * pixels and padding with one byte, and memfb_padding_ok() tells whether
 * anything wrote into the padding since.
 */
#ifndef MEMFB_H
#define MEMFB_H

#include "pixels/canvas.h"

#include <stddef.h>
#include <stdint.h>

/* Each side is at most this many pixels: more than any framebuffer, and
 * small enough that width * height * 4 fits easily in size_t and int. */
#define MEMFB_MAX_SIDE 16384
/* Bytes of guard pattern before row 0 and after the last row. */
#define MEMFB_GUARD 64

typedef struct memfb {
	canvas cv; /* cv.pixels points into mem, past the leading guard */
	/* private: */
	uint8_t *mem;
	size_t body; /* cv.stride * cv.height */
} memfb;

/*
 * A width x height canvas of format f, each row padded by stride_pad_bytes.
 * The pixels start zeroed; the padding is filled with 0 too.  NULL with
 * errno EINVAL (side <= 0 or > MEMFB_MAX_SIDE, format refused by
 * canvas_format_check), EOVERFLOW (byte count does not fit size_t), ENOMEM.
 */
memfb *memfb_new(int width, int height, const canvas_format *f,
		 size_t stride_pad_bytes);
void memfb_free(memfb *fb);

/* 1 if both guard zones still hold their pattern, else 0. */
int memfb_guard_ok(const memfb *fb);
/* Fill every pixel byte and the stride padding with byte. */
void memfb_poison(memfb *fb, uint8_t byte);
/* 1 if every padding byte of every row is still byte, else 0 (1 when the
 * rows have no padding). */
int memfb_padding_ok(const memfb *fb, uint8_t byte);

#endif
