/*
 * fit.c - resampling a picture to a screen's size (fit.h).
 *
 * Separable: each screen row is first a weighted sum of source rows (the
 * vertical taps), kept in 32-bit channel sums, then each screen pixel a
 * weighted sum of those sums (the horizontal taps).  Weights are in units
 * of 1/FIT_ONE and each output's sum to FIT_ONE exactly, so the result is
 * the weighted mean rounded to nearest: 255 * FIT_ONE fits 32 bits and
 * 255 * FIT_ONE * FIT_ONE 64 bits.
 */
#include "pixels/fit.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>

#define FIT_SHIFT 14
#define FIT_ONE (1 << FIT_SHIFT)

const char *const image_fit_names[] = { "cover", "contain", "stretch",
					"none", NULL };

/* a * b / c rounded to nearest, for a, b, c >= 0 and c > 0. */
static int64_t muldiv(int64_t a, int64_t b, int64_t c)
{
	return (2 * a * b + c) / (2 * c);
}

fit_rect image_fit_rect(int pw, int ph, int sw, int sh, image_fit mode)
{
	/* the screen is relatively wider than the picture */
	int wider = (int64_t)sw * ph >= (int64_t)sh * pw;
	fit_rect r = { 0, 0, pw, ph };

	if (mode == IMAGE_FIT_STRETCH) {
		r.w = sw;
		r.h = sh;
	} else if (mode != IMAGE_FIT_NONE &&
		   (wider == (mode == IMAGE_FIT_COVER))) {
		r.w = sw;
		r.h = (int)muldiv(ph, sw, pw);
	} else if (mode != IMAGE_FIT_NONE) {
		r.h = sh;
		r.w = (int)muldiv(pw, sh, ph);
	}
	r.w = r.w < 1 ? 1 : r.w;
	r.h = r.h < 1 ? 1 : r.h;
	/* truncation toward zero: the odd pixel to the right or bottom */
	r.x = (sw - r.w) / 2;
	r.y = (sh - r.h) / 2;
	return r;
}

/*
 * The taps of one axis: for each screen position i (0 .. len-1), count[i]
 * source pixels from first[i] with weights wt[(i - lo) * max ..]; count 0
 * where the position is a bar or cut off.  Weights are kept only for the
 * positions lo .. hi-1 the picture covers: at most m of them, so their
 * n + m weights at most.
 */
struct axis {
	int lo, hi, max;
	int *first, *count;
	int32_t *wt;
};

/* Area weights of output j when n source pixels shrink to m: output j
 * covers [j n, (j+1) n) and source k [k m, (k+1) m), in units of 1/m. */
static void shrink_taps(struct axis *a, int i, int64_t j, int64_t n,
			int64_t m)
{
	int64_t lo = j * n, hi = lo + n;
	int32_t *w = a->wt + (size_t)(i - a->lo) * (size_t)a->max, sum = 0;
	int first = (int)(lo / m), big = 0;

	a->first[i] = first;
	a->count[i] = (int)((hi - 1) / m) - first + 1;
	for (int t = 0; t < a->count[i]; t++) {
		int64_t k = first + t;
		int64_t s = lo > k * m ? lo : k * m;
		int64_t e = hi < (k + 1) * m ? hi : (k + 1) * m;

		w[t] = (int32_t)muldiv(e - s, FIT_ONE, n);
		sum += w[t];
		big = w[t] > w[big] ? t : big;
	}
	w[big] += FIT_ONE - sum;
}

/* Linear weights of output j when n source pixels grow to m: its centre
 * (j + 1/2) n / m - 1/2 in source pixels, in units of 1 / (2 m). */
static void grow_taps(struct axis *a, int i, int64_t j, int64_t n, int64_t m)
{
	int64_t num = (2 * j + 1) * n - m, den = 2 * m;
	int64_t k = num >= 0 ? num / den : -((-num + den - 1) / den);
	int32_t *w = a->wt + (size_t)(i - a->lo) * (size_t)a->max;

	if (k < 0 || k >= n - 1) {
		a->first[i] = k < 0 ? 0 : (int)n - 1;
		a->count[i] = 1;
		w[0] = FIT_ONE;
		return;
	}
	a->first[i] = (int)k;
	a->count[i] = 2;
	w[1] = (int32_t)muldiv(num - k * den, FIT_ONE, den);
	w[0] = FIT_ONE - w[1];
}

/* The taps of a screen axis of len pixels where n source pixels become m
 * starting at off. */
static int axis_init(struct axis *a, int len, int n, int m, int off)
{
	a->lo = off > 0 ? off : 0;
	a->hi = off + m < len ? off + m : len;
	a->max = m >= n ? 2 : (n + m - 1) / m + 1;
	a->first = calloc((size_t)len, sizeof(*a->first));
	a->count = calloc((size_t)len, sizeof(*a->count));
	/* the picture overlaps the screen: hi > lo */
	a->wt = calloc((size_t)(a->hi - a->lo) * (size_t)a->max,
		       sizeof(*a->wt));
	if (!a->first || !a->count || !a->wt)
		return -1;
	for (int i = a->lo; i < a->hi; i++) {
		int j = i - off;

		if (m == n) {
			a->first[i] = j;
			a->count[i] = 1;
			a->wt[(size_t)(i - a->lo) * (size_t)a->max] = FIT_ONE;
		} else if (m < n) {
			shrink_taps(a, i, j, n, m);
		} else {
			grow_taps(a, i, j, n, m);
		}
	}
	return 0;
}

static void axis_free(struct axis *a)
{
	free(a->first);
	free(a->count);
	free(a->wt);
}

/* 1 if f is xrgb8888: its pixels are read and written as words. */
static int is_xrgb(const canvas_format *f)
{
	return f->bpp == 32 && f->red.offset == 16 && f->green.offset == 8 &&
	       f->blue.offset == 0 && f->red.length == 8 &&
	       f->green.length == 8 && f->blue.length == 8;
}

/* Source row y as 8-bit R, G, B in rgb: straight from the words when the
 * picture is xrgb8888 (as image_load_fitted makes it), else by pixel. */
static void source_row(const canvas *src, int y, uint8_t *rgb)
{
	if (is_xrgb(&src->fmt)) {
		const uint8_t *p = canvas_row(src, y);

		/* little-endian words 0x00RRGGBB: bytes B, G, R, X */
		for (int x = 0; x < src->width; x++, p += 4, rgb += 3) {
			rgb[0] = p[2];
			rgb[1] = p[1];
			rgb[2] = p[0];
		}
		return;
	}
	for (int x = 0; x < src->width; x++, rgb += 3) {
		canvas_rgb c = canvas_get(src, x, y);

		rgb[0] = (uint8_t)(c >> 16);
		rgb[1] = (uint8_t)(c >> 8);
		rgb[2] = (uint8_t)c;
	}
}

/* Screen pixel (x, y) from the row sums in acc, by x's taps. */
static void draw_pixel(canvas *dst, const struct axis *ax, int x, int y,
		       const uint32_t *acc, int xrgb)
{
	const int32_t *wx = ax->wt + (size_t)(x - ax->lo) * (size_t)ax->max;
	const uint32_t *p = acc + 3 * ax->first[x];
	const uint64_t half = 1ull << (2 * FIT_SHIFT - 1);
	uint64_t r = 0, g = 0, b = 0;

	for (int t = 0; t < ax->count[x]; t++, p += 3) {
		r += (uint64_t)p[0] * (uint64_t)wx[t];
		g += (uint64_t)p[1] * (uint64_t)wx[t];
		b += (uint64_t)p[2] * (uint64_t)wx[t];
	}
	r = (r + half) >> 2 * FIT_SHIFT;
	g = (g + half) >> 2 * FIT_SHIFT;
	b = (b + half) >> 2 * FIT_SHIFT;
	if (xrgb) { /* little-endian 0x00RRGGBB, as canvas_pack makes it */
		uint8_t *q = canvas_row(dst, y) + 4 * (size_t)x;

		q[0] = (uint8_t)b;
		q[1] = (uint8_t)g;
		q[2] = (uint8_t)r;
		q[3] = 0;
	} else {
		canvas_put(dst, x, y, (canvas_rgb)(r << 16 | g << 8 | b));
	}
}

/* Screen row y from the source rows of its vertical taps; acc holds three
 * sums a source column, line one source row. */
static void draw_row(const canvas *src, canvas *dst, const struct axis *ax,
		     const struct axis *ay, int y, uint32_t *acc,
		     uint8_t *line)
{
	int n = src->width * 3, xrgb = is_xrgb(&dst->fmt);

	if (!ay->count[y]) { /* a bar, or cut off */
		for (int x = 0; x < dst->width; x++)
			canvas_put(dst, x, y, 0);
		return;
	}
	for (int x = 0; x < n; x++)
		acc[x] = 0;
	for (int t = 0; t < ay->count[y]; t++) {
		uint32_t w = (uint32_t)ay->wt[(size_t)(y - ay->lo) *
						  (size_t)ay->max + (size_t)t];

		source_row(src, ay->first[y] + t, line);
		for (int x = 0; x < n; x++)
			acc[x] += line[x] * w;
	}
	for (int x = 0; x < dst->width; x++) {
		if (ax->count[x])
			draw_pixel(dst, ax, x, y, acc, xrgb);
		else
			canvas_put(dst, x, y, 0);
	}
}

int image_fit_draw(const canvas *src, canvas *dst, image_fit mode)
{
	struct axis ax = { 0 }, ay = { 0 };
	uint32_t *acc = NULL;
	uint8_t *line = NULL;
	fit_rect r;
	int rc = -1;

	if (src->width < 1 || src->height < 1 || dst->width < 1 ||
	    dst->height < 1) {
		errno = EINVAL;
		return -1;
	}
	r = image_fit_rect(src->width, src->height, dst->width, dst->height,
			   mode);
	acc = malloc((size_t)src->width * 3 * sizeof(*acc));
	line = malloc((size_t)src->width * 3);
	if (!acc || !line || axis_init(&ax, dst->width, src->width, r.w, r.x) < 0 ||
	    axis_init(&ay, dst->height, src->height, r.h, r.y) < 0) {
		errno = ENOMEM;
		goto free_axes;
	}
	for (int y = 0; y < dst->height; y++)
		draw_row(src, dst, &ax, &ay, y, acc, line);
	rc = 0;
free_axes:
	axis_free(&ax);
	axis_free(&ay);
	free(line);
	free(acc);
	return rc;
}
