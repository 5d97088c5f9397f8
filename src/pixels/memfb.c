/*
 * memfb.c - canvases in malloc'd memory with guard zones.
 */
#include "pixels/memfb.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Position-dependent, so that a shifted or copied run of guard bytes does
 * not look intact; never a value a poison fill typically uses everywhere. */
static uint8_t guard_byte(size_t i)
{
	return (uint8_t)(0xa5u ^ (i * 37u));
}

memfb *memfb_new(int width, int height, const canvas_format *f,
		 size_t stride_pad_bytes)
{
	size_t bpp, row, stride, body, total;
	memfb *fb;

	if (width <= 0 || height <= 0 || width > MEMFB_MAX_SIDE ||
	    height > MEMFB_MAX_SIDE || !f ||
	    canvas_format_check(f, NULL, 0) != 0) {
		errno = EINVAL;
		return NULL;
	}
	bpp = canvas_bytes_pp(f);
	row = (size_t)width * bpp; /* cannot overflow: both are small */
	if (stride_pad_bytes > SIZE_MAX - row)
		goto overflow;
	stride = row + stride_pad_bytes;
	if (stride > SIZE_MAX / (size_t)height)
		goto overflow;
	body = stride * (size_t)height;
	if (body > SIZE_MAX - 2 * MEMFB_GUARD)
		goto overflow;
	total = body + 2 * MEMFB_GUARD;

	fb = calloc(1, sizeof *fb);
	if (!fb)
		return NULL;
	fb->mem = calloc(1, total);
	if (!fb->mem) {
		free(fb);
		errno = ENOMEM;
		return NULL;
	}
	for (size_t i = 0; i < MEMFB_GUARD; i++) {
		fb->mem[i] = guard_byte(i);
		fb->mem[MEMFB_GUARD + body + i] = guard_byte(MEMFB_GUARD + i);
	}
	fb->body = body;
	fb->cv.width = width;
	fb->cv.height = height;
	fb->cv.stride = stride;
	fb->cv.fmt = *f;
	fb->cv.pixels = fb->mem + MEMFB_GUARD;
	return fb;
overflow:
	errno = EOVERFLOW;
	return NULL;
}

void memfb_free(memfb *fb)
{
	if (!fb)
		return;
	free(fb->mem);
	free(fb);
}

int memfb_guard_ok(const memfb *fb)
{
	for (size_t i = 0; i < MEMFB_GUARD; i++) {
		if (fb->mem[i] != guard_byte(i) ||
		    fb->mem[MEMFB_GUARD + fb->body + i] !=
			    guard_byte(MEMFB_GUARD + i))
			return 0;
	}
	return 1;
}

void memfb_poison(memfb *fb, uint8_t byte)
{
	memset(fb->cv.pixels, byte, fb->body);
}

int memfb_padding_ok(const memfb *fb, uint8_t byte)
{
	size_t row = (size_t)fb->cv.width * canvas_bytes_pp(&fb->cv.fmt);

	for (int y = 0; y < fb->cv.height; y++) {
		const uint8_t *p = canvas_row(&fb->cv, y);
		for (size_t i = row; i < fb->cv.stride; i++)
			if (p[i] != byte)
				return 0;
	}
	return 1;
}
