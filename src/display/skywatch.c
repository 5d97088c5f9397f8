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
	w->samples = samples < 1 ? 1 : samples;
	w->gap = gap < 1 ? 1 : gap;
	w->top = malloc((size_t)(width > 0 ? width : 1) * sizeof(*w->top));
	w->first = malloc((size_t)(width + 1) * sizeof(*w->first));
	if (!w->top || !w->first) {
		skywatch_fini(w);
		errno = ENOMEM;
		return -1;
	}
	w->first[0] = 0;
	for (int i = 0; i < width; i++) {
		int t = top[i] < 0 ? 0 : top[i] > height ? height : top[i];

		w->top[i] = t;
		if (t > w->max_top)
			w->max_top = t;
		w->first[i + 1] = w->first[i] + (uint64_t)t;
	}
	w->total = w->first[width];
	/* One check's samples a whole sky apart from end to end. */
	w->step = w->total / (uint64_t)w->samples;
	if (w->step < 1)
		w->step = 1;
	while (w->total > 1 && gcd(w->step, w->total) != 1)
		w->step++;
	return 0;
}

void skywatch_fini(skywatch *w)
{
	free(w->top);
	free(w->first);
	w->top = NULL;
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
	uint64_t s = (uint64_t)w->samples;

	return w->total ? (w->total + s - 1) / s : 0;
}

/* The column holding sky index n (first[i] <= n < first[i + 1]). */
static int column_of(const skywatch *w, uint64_t n)
{
	int lo = 0, hi = w->width - 1;

	while (lo < hi) {
		int mid = lo + (hi - lo + 1) / 2;

		if (w->first[mid] <= n)
			lo = mid;
		else
			hi = mid - 1;
	}
	return lo;
}

int skywatch_sample(skywatch *w, int k, const canvas *seen,
		    const canvas *known)
{
	uint64_t m, n, count;
	int differs = 0;

	if (!w->total || k < 0 || k >= SKYWATCH_SOURCES)
		return 0;
	m = w->pos[k];
	count = (uint64_t)w->samples < w->total ? (uint64_t)w->samples
						 : w->total;
	/* n = m * step mod total, m < total: below 2^64 for any screen */
	n = m * w->step % w->total;
	for (uint64_t s = 0; s < count; s++) {
		int i = column_of(w, n);
		int j = (int)(n - w->first[i]);
		size_t at = (size_t)i * w->bpp;

		if (memcmp(canvas_row(seen, j) + at, canvas_row(known, j) + at,
			   w->bpp))
			differs = 1;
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
