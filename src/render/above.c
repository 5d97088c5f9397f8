/*
 * above.c - the virtual rows above the saved sky (docs/model.md §5.8).
 *
 * extend: per column, the least-squares line c(j) = a + b j through the
 * colours of its top ABOVE_FIT_ROWS sky rows, pooled with the
 * ABOVE_FIT_COLS columns either side (so that one noisy column does not
 * draw a streak), continued upward with the slope tapered off:
 *
 *   c(-e) = a - b T e / (e + T),   T = ABOVE_FIT_ROWS,  e = 1 .. E
 *
 * rounded half up and clamped to 0 .. 255 per channel, which changes by
 * at most as much again as the line does across its fit and never runs
 * off to black or white.  Sums of whole numbers and plain double
 * arithmetic (no contraction in ISO C mode), so the same bits on every
 * machine.
 */
#include "render/above.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"

int above_rows(scene_above rule, int sky_rows)
{
	int e = sky_rows < ABOVE_MAX_ROWS ? sky_rows : ABOVE_MAX_ROWS;

	if (e > MEMFB_MAX_SIDE - sky_rows)
		e = MEMFB_MAX_SIDE - sky_rows;
	return rule == SCENE_ABOVE_CLAMP || e < 0 ? 0 : e;
}

/* Column i's sky rows, at least one: R(i) clamped to the saved rows. */
static int column_top(const scene_geom *g, int i, int rows)
{
	int r = scene_first_water_row(g, i);

	return r < 1 ? 1 : r > rows ? rows : r;
}

int above_same_tops(const scene_geom *a, const scene_geom *b, int rows)
{
	for (int i = 0; i < a->W; i++)
		if (column_top(a, i, rows) != column_top(b, i, rows))
			return 0;
	return 1;
}

/* Per column, the fit's sums: n, sum j, sum j^2, and per channel sum c
 * and sum j c. */
typedef struct fit_sums {
	double n, sj, sjj, sc[3], sjc[3];
} fit_sums;

static void column_sums(const canvas *sky, int E, int i, int top,
			fit_sums *f)
{
	int k = top < ABOVE_FIT_ROWS ? top : ABOVE_FIT_ROWS;

	memset(f, 0, sizeof(*f));
	for (int j = 0; j < k; j++) {
		canvas_rgb c = canvas_get(sky, i, E + j);

		f->n += 1;
		f->sj += j;
		f->sjj += (double)j * j;
		for (int ch = 0; ch < 3; ch++) {
			double v = (c >> (16 - 8 * ch)) & 0xff;

			f->sc[ch] += v;
			f->sjc[ch] += j * v;
		}
	}
}

/* One channel's value: round(v) within 0 .. 255. */
static inline canvas_rgb channel(double v)
{
	return v <= 0 ? 0 : v >= 255 ? 255 : (canvas_rgb)(v + 0.5);
}

/* Column i's line, from its sums pooled with the columns either side,
 * and the colour it last packed with that colour's native value. */
typedef struct fit_line {
	double a[3], b[3];
	canvas_rgb last;
	uint32_t native;
} fit_line;

/* Column i's line from the sums of every column. */
static void fit_column(const fit_sums *col, int W, int i, fit_line *line)
{
	fit_sums s = { 0, 0, 0, { 0, 0, 0 }, { 0, 0, 0 } };
	double den;

	for (int x = i - ABOVE_FIT_COLS; x <= i + ABOVE_FIT_COLS; x++) {
		if (x < 0 || x >= W)
			continue;
		s.n += col[x].n;
		s.sj += col[x].sj;
		s.sjj += col[x].sjj;
		for (int ch = 0; ch < 3; ch++) {
			s.sc[ch] += col[x].sc[ch];
			s.sjc[ch] += col[x].sjc[ch];
		}
	}
	den = s.n * s.sjj - s.sj * s.sj;
	for (int ch = 0; ch < 3; ch++) {
		line->b[ch] = den > 0 ? (s.n * s.sjc[ch] - s.sj * s.sc[ch]) / den : 0;
		line->a[ch] = (s.sc[ch] - line->b[ch] * s.sj) / s.n;
	}
	line->last = UINT32_MAX; /* no colour is all ones */
}

/* Row by row, so that the writes are sequential; neighbouring rows of a
 * column mostly share a colour, packed once.  The taper T e / (e + T) is
 * the same for every column. */
static void fill_extend(canvas *sky, int E, fit_line *line)
{
	unsigned bpp = canvas_bytes_pp(&sky->fmt);

	for (int e = 1; e <= E; e++) {
		double f = ABOVE_FIT_ROWS * (double)e / (e + ABOVE_FIT_ROWS);
		uint8_t *row = canvas_row(sky, E - e);

		for (int i = 0; i < sky->width; i++) {
			fit_line *l = &line[i];
			canvas_rgb c = channel(l->a[0] - l->b[0] * f) << 16 |
				       channel(l->a[1] - l->b[1] * f) << 8 |
				       channel(l->a[2] - l->b[2] * f);

			if (c != l->last) {
				l->native = canvas_pack(&sky->fmt, c);
				l->last = c;
			}
			/* canvas_put_native's byte order, without a call */
			for (unsigned k = 0; k < bpp; k++)
				row[(size_t)i * bpp + k] = (uint8_t)(l->native >> (8 * k));
		}
	}
}

/*
 * mirror: row -e shows row e - 1 (its column's last sky row beyond
 * that); clamp: row 0.  Row by row, so that the writes are sequential.
 */
static int fill_copy(canvas *sky, int E, scene_above rule, const scene_geom *g)
{
	int rows = sky->height - E, W = sky->width;
	size_t bpp = canvas_bytes_pp(&sky->fmt);
	int *top = malloc((size_t)W * sizeof(*top));

	if (!top) {
		errno = ENOMEM;
		return -1;
	}
	for (int i = 0; i < W; i++)
		top[i] = column_top(g, i, rows);
	for (int e = 1; e <= E; e++) {
		uint8_t *dst = canvas_row(sky, E - e);
		int j = rule == SCENE_ABOVE_MIRROR ? e - 1 : 0;

		for (int i = 0; i < W; i++)
			memcpy(dst + (size_t)i * bpp,
			       canvas_row(sky, E + (j < top[i] ? j : top[i] - 1)) +
				       (size_t)i * bpp,
			       bpp);
	}
	free(top);
	return 0;
}

int above_fill(canvas *sky, int E, scene_above rule, const scene_geom *g)
{
	int rows = sky->height - E, W = sky->width;
	fit_sums *col;
	fit_line *line;

	if (E <= 0)
		return 0;
	if (rule != SCENE_ABOVE_EXTEND)
		return fill_copy(sky, E, rule, g);
	col = malloc((size_t)W * sizeof(*col));
	line = malloc((size_t)W * sizeof(*line));
	if (!col || !line) {
		free(col);
		free(line);
		errno = ENOMEM;
		return -1;
	}
	for (int i = 0; i < W; i++)
		column_sums(sky, E, i, column_top(g, i, rows), &col[i]);
	for (int i = 0; i < W; i++)
		fit_column(col, W, i, &line[i]);
	fill_extend(sky, E, line);
	free(col);
	free(line);
	return 0;
}
