/*
 * skywatch.c - the sampled check of skywatch.h.
 */
#include "display/skywatch.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static uint64_t gcd(uint64_t a, uint64_t b)
{
	while (b) {
		uint64_t t = a % b;

		a = b;
		b = t;
	}
	return a;
}

int skywatch_init(skywatch *w, const int *top, int width, int height,
		  size_t bpp, int samples, int gap)
{
	memset(w, 0, sizeof(*w));
	w->width = width;
	w->bpp = bpp;
	w->runs = samples / SKYWATCH_RUN < 1 ? 1 : samples / SKYWATCH_RUN;
	w->gap = gap < 1 ? 1 : gap;
	w->nblocks = (width + SKYWATCH_RUN - 1) / SKYWATCH_RUN;
	w->top = malloc((size_t)(width > 0 ? width : 1) * sizeof(*w->top));
	w->block_min = malloc((size_t)(w->nblocks + 1) * sizeof(*w->block_min));
	w->first = malloc((size_t)(w->nblocks + 1) * sizeof(*w->first));
	if (!w->top || !w->block_min || !w->first) {
		skywatch_fini(w);
		errno = ENOMEM;
		return -1;
	}
	w->first[0] = 0;
	for (int b = 0; b < w->nblocks; b++) {
		int lo = height, hi = 0;

		for (int i = b * SKYWATCH_RUN;
		     i < width && i < (b + 1) * SKYWATCH_RUN; i++) {
			int t = top[i] < 0 ? 0 : top[i] > height ? height : top[i];

			w->top[i] = t;
			lo = t < lo ? t : lo;
			hi = t > hi ? t : hi;
		}
		w->block_min[b] = lo;
		w->max_top = hi > w->max_top ? hi : w->max_top;
		w->first[b + 1] = w->first[b] + (uint64_t)hi;
	}
	w->total = w->first[w->nblocks];
	/* One check's runs a whole sky apart from end to end. */
	w->step = w->total / (uint64_t)w->runs;
	if (w->step < 1)
		w->step = 1;
	while (w->total > 1 && gcd(w->step, w->total) != 1)
		w->step++;
	return 0;
}

void skywatch_fini(skywatch *w)
{
	free(w->top);
	free(w->block_min);
	free(w->first);
	w->top = NULL;
	w->block_min = NULL;
	w->first = NULL;
}

int skywatch_due(const skywatch *w, int64_t frame)
{
	return !w->read_once || frame - w->taken >= w->gap;
}

void skywatch_taken(skywatch *w, int64_t frame)
{
	w->taken = frame;
	w->read_once = 1;
}

uint64_t skywatch_cycle(const skywatch *w)
{
	uint64_t s = (uint64_t)w->runs;

	return w->total ? (w->total + s - 1) / s : 0;
}

/* The block holding run n (first[b] <= n < first[b + 1]). */
static int block_of(const skywatch *w, uint64_t n)
{
	int lo = 0, hi = w->nblocks - 1;

	while (lo < hi) {
		int mid = lo + (hi - lo + 1) / 2;

		if (w->first[mid] <= n)
			lo = mid;
		else
			hi = mid - 1;
	}
	return lo;
}

/* Whether the sky pixels of block b's row j differ between a and b. */
static int run_differs(const skywatch *w, int b, int j, const uint8_t *a,
		       const uint8_t *c)
{
	int i0 = b * SKYWATCH_RUN;
	int i1 = i0 + SKYWATCH_RUN < w->width ? i0 + SKYWATCH_RUN : w->width;

	if (j < w->block_min[b])
		return memcmp(a + (size_t)i0 * w->bpp, c + (size_t)i0 * w->bpp,
			      (size_t)(i1 - i0) * w->bpp) != 0;
	for (int i = i0; i < i1; i++)
		if (j < w->top[i] && memcmp(a + (size_t)i * w->bpp,
					    c + (size_t)i * w->bpp, w->bpp))
			return 1;
	return 0;
}

int skywatch_sample(skywatch *w, int k, const canvas *seen,
		    const canvas *known)
{
	uint64_t m, n, count;
	int differs = 0;

	if (!w->total || k < 0 || k >= SKYWATCH_SOURCES)
		return 0;
	m = w->pos[k];
	count = (uint64_t)w->runs < w->total ? (uint64_t)w->runs : w->total;
	/* n = m * step mod total, m < total: below 2^64 for any screen */
	n = m * w->step % w->total;
	for (uint64_t s = 0; s < count; s++) {
		int b = block_of(w, n);
		int j = (int)(n - w->first[b]);

		differs |= run_differs(w, b, j, canvas_row(seen, j),
				       canvas_row(known, j));
		n += w->step;
		if (n >= w->total)
			n -= w->total;
	}
	w->pos[k] = (m + count) % w->total;
	return differs;
}

void skywatch_copy(const skywatch *w, canvas *dst, const canvas *src)
{
	for (int j = 0; j < w->max_top; j++) {
		uint8_t *d = canvas_row(dst, j);
		const uint8_t *s = canvas_row(src, j);

		for (int i = 0; i < w->width;) {
			int e;

			if (w->top[i] <= j) {
				i++;
				continue;
			}
			for (e = i + 1; e < w->width && w->top[e] > j; e++)
				;
			memcpy(d + (size_t)i * w->bpp, s + (size_t)i * w->bpp,
			       (size_t)(e - i) * w->bpp);
			i = e;
		}
	}
}

memfb *skywatch_read(const skywatch *w, const memfb *old, const canvas *seen)
{
	size_t body = old->cv.stride * (size_t)old->cv.height;
	memfb *sky = memfb_new(old->cv.width, old->cv.height, &old->cv.fmt, 0);

	if (!sky) {
		errno = ENOMEM;
		return NULL;
	}
	memcpy(sky->cv.pixels, old->cv.pixels, body);
	skywatch_copy(w, &sky->cv, seen);
	if (!memcmp(sky->cv.pixels, old->cv.pixels, body)) {
		memfb_free(sky);
		errno = 0;
		return NULL;
	}
	return sky;
}
