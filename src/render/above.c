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
 *
 * The work is fixed per column, not per virtual pixel: the pooled sums
 * slide along the row, and since each channel is monotone in e it takes
 * at most 256 values up a column (a few, for a sky's gentle slopes), so
 * the rows are written upward as copies of the row below with only the
 * columns that change there computed.  The values are those of the
 * formula at every pixel, bit for bit (tests/test_above.c).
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

int above_tops_shared(const scene_geom *g)
{
	return g->projection == SCENE_RECTILINEAR;
}

/* Each column's sky rows, at least one: R(i) clamped to the saved rows. */
static void column_tops(const scene_geom *g, int rows, int *top)
{
	for (int i = 0; i < g->W; i++) {
		int r = i && above_tops_shared(g) ? top[0]
						  : scene_first_water_row(g, i);

		top[i] = r < 1 ? 1 : r > rows ? rows : r;
	}
}

int above_same_tops(const scene_geom *a, const scene_geom *b, int rows)
{
	int n = above_tops_shared(a) && above_tops_shared(b) ? 1 : a->W;

	for (int i = 0; i < n; i++) {
		int ra = scene_first_water_row(a, i), rb = scene_first_water_row(b, i);

		ra = ra < 1 ? 1 : ra > rows ? rows : ra;
		rb = rb < 1 ? 1 : rb > rows ? rows : rb;
		if (ra != rb)
			return 0;
	}
	return 1;
}

/* Per column, the fit's sums: n, sum j, sum j^2, and per channel sum c
 * and sum j c. */
typedef struct fit_sums {
	double n, sj, sjj, sc[3], sjc[3];
} fit_sums;

/* A pixel's native value, in canvas_get_native's byte order. */
static inline uint32_t native_at(const uint8_t *row, int i, unsigned bpp)
{
	const uint8_t *p = row + (size_t)i * bpp;

	if (bpp == 4)
		return (uint32_t)p[0] | (uint32_t)p[1] << 8 |
		       (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
	return bpp == 3 ? (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16
			: (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

/*
 * Every column's sums, row by row, a pixel unpacked only where it differs
 * from the one before it.  Per channel sum c and sum j c in integers
 * (below 16 x 255 and 120 x 255), and n, sum j and sum j^2 from the
 * number of rows k = min(16, T(i)): the same whole numbers as added one
 * by one in doubles.  0, or -1 with errno ENOMEM.
 */
static int column_sums(const canvas *sky, int E, const int *top, fit_sums *col)
{
	unsigned bpp = canvas_bytes_pp(&sky->fmt);
	int W = sky->width, rows = sky->height - E;
	int n = rows < ABOVE_FIT_ROWS ? rows : ABOVE_FIT_ROWS;
	uint32_t last = 0, *acc = calloc((size_t)W * 6, sizeof(*acc));
	canvas_rgb c = canvas_unpack(&sky->fmt, 0);

	if (!acc) {
		errno = ENOMEM;
		return -1;
	}
	for (int j = 0; j < n; j++) {
		const uint8_t *row = canvas_row(sky, E + j);

		for (int i = 0; i < W; i++) {
			uint32_t v, *a = acc + (size_t)i * 6;

			if (j >= top[i])
				continue;
			v = native_at(row, i, bpp);
			if (v != last) {
				c = canvas_unpack(&sky->fmt, v);
				last = v;
			}
			for (int ch = 0; ch < 3; ch++) {
				uint32_t x = (c >> (16 - 8 * ch)) & 0xff;

				a[ch] += x;
				a[3 + ch] += (uint32_t)j * x;
			}
		}
	}
	for (int i = 0; i < W; i++) {
		int k = top[i] < n ? top[i] : n;
		fit_sums *f = &col[i];

		f->n = k;
		f->sj = k * (k - 1) / 2;
		f->sjj = (k - 1) * k * (2 * k - 1) / 6;
		for (int ch = 0; ch < 3; ch++) {
			f->sc[ch] = acc[(size_t)i * 6 + ch];
			f->sjc[ch] = acc[(size_t)i * 6 + 3 + ch];
		}
	}
	free(acc);
	return 0;
}

/* s += sign x, field by field. */
static void sums_add(fit_sums *s, const fit_sums *x, int sign)
{
	s->n += sign * x->n;
	s->sj += sign * x->sj;
	s->sjj += sign * x->sjj;
	for (int ch = 0; ch < 3; ch++) {
		s->sc[ch] += sign * x->sc[ch];
		s->sjc[ch] += sign * x->sjc[ch];
	}
}

/* One channel's value: round(v) within 0 .. 255. */
static inline canvas_rgb channel(double v)
{
	return v <= 0 ? 0 : v >= 255 ? 255 : (canvas_rgb)(v + 0.5);
}

/* Column i's line, from its sums pooled with the columns either side. */
typedef struct fit_line {
	double a[3], b[3];
} fit_line;

/* The lines of every column: the pooled sums slide along the row, one
 * column in and one out (whole numbers below 2^53: exact, so the same
 * sums as added afresh). */
static void fit_columns(const fit_sums *col, int W, fit_line *line)
{
	fit_sums s = { 0, 0, 0, { 0, 0, 0 }, { 0, 0, 0 } };

	for (int x = 0; x < ABOVE_FIT_COLS && x < W; x++)
		sums_add(&s, &col[x], 1);
	for (int i = 0; i < W; i++) {
		double den;

		if (i + ABOVE_FIT_COLS < W)
			sums_add(&s, &col[i + ABOVE_FIT_COLS], 1);
		if (i - ABOVE_FIT_COLS - 1 >= 0)
			sums_add(&s, &col[i - ABOVE_FIT_COLS - 1], -1);
		den = s.n * s.sjj - s.sj * s.sj;
		for (int ch = 0; ch < 3; ch++) {
			fit_line *l = &line[i];

			l->b[ch] = den > 0 ? (s.n * s.sjc[ch] - s.sj * s.sc[ch]) / den : 0;
			l->a[ch] = (s.sc[ch] - l->b[ch] * s.sj) / s.n;
		}
	}
}

/* Row -e's taper T e / (e + T): correctly rounded, so it never decreases
 * as e grows. */
static inline double taper(int e)
{
	return ABOVE_FIT_ROWS * (double)e / (e + ABOVE_FIT_ROWS);
}

/* Channel ch of row -e of line l (docs/model.md §5.8), before packing. */
static inline canvas_rgb line_channel(const fit_line *l, int ch, int e)
{
	return channel(l->a[ch] - l->b[ch] * taper(e));
}

static canvas_rgb line_colour(const fit_line *l, int e)
{
	return line_channel(l, 0, e) << 16 | line_channel(l, 1, e) << 8 |
	       line_channel(l, 2, e);
}

/*
 * The first row above -e whose colour differs from row -e's, E + 1 if
 * none does.  Each channel is monotone in e (the taper never decreases,
 * and a product, a difference and channel() keep order), so it changes
 * where its line crosses the next rounding edge, v - 0.5 or v + 0.5:
 * the taper's inverse e = T f / (T - f) guesses the row, and the exact
 * values step the guess to the first row that differs.
 */
static int next_change(const fit_line *l, int e, int E)
{
	int first = E + 1;

	for (int ch = 0; ch < 3; ch++) {
		canvas_rgb v = line_channel(l, ch, e);
		double b = l->b[ch], f, g;
		int k;

		if (b == 0 || (b > 0 && v == 0) || (b < 0 && v == 255))
			continue; /* constant from here on */
		f = (l->a[ch] - (b > 0 ? v - 0.5 : v + 0.5)) / b;
		g = f < ABOVE_FIT_ROWS ? ABOVE_FIT_ROWS * f / (ABOVE_FIT_ROWS - f)
				       : first;
		k = !(g > e + 1) ? e + 1 : g >= first ? first : (int)g + ((int)g < g);
		while (k > e + 1 && line_channel(l, ch, k - 1) != v)
			k--;
		while (k < first && line_channel(l, ch, k) == v)
			k++;
		first = k;
	}
	return first;
}

/* Pixel i of a row, in canvas_put_native's byte order, without a call. */
static inline void put(uint8_t *row, int i, unsigned bpp, uint32_t native)
{
	for (unsigned k = 0; k < bpp; k++)
		row[(size_t)i * bpp + k] = (uint8_t)(native >> (8 * k));
}

/*
 * Row by row, upward, each a copy of the one below it with only the
 * columns whose colour changes there written anew: far above the edge
 * the taper levels off and whole rows are copies.  Each column waits in
 * the list of the row where it next changes (next_change).  0, or -1
 * with errno ENOMEM.
 */
static int fill_extend(canvas *sky, int E, const fit_line *line)
{
	int W = sky->width;
	unsigned bpp = canvas_bytes_pp(&sky->fmt);
	int *head = malloc(((size_t)E + 2) * sizeof(*head));
	int *next = malloc((size_t)W * sizeof(*next));

	if (!head || !next) {
		free(head);
		free(next);
		errno = ENOMEM;
		return -1;
	}
	for (int e = 0; e <= E + 1; e++)
		head[e] = -1;
	for (int i = W - 1; i >= 0; i--) {
		next[i] = head[1];
		head[1] = i;
	}
	for (int e = 1; e <= E; e++) {
		uint8_t *row = canvas_row(sky, E - e);

		if (e > 1)
			memcpy(row, canvas_row(sky, E - e + 1), (size_t)W * bpp);
		for (int i = head[e], n; i >= 0; i = n) {
			int k = next_change(&line[i], e, E);

			n = next[i];
			put(row, i, bpp, canvas_pack(&sky->fmt, line_colour(&line[i], e)));
			next[i] = head[k];
			head[k] = i;
		}
	}
	free(head);
	free(next);
	return 0;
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
	column_tops(g, rows, top);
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
	int *top, rc;

	if (E <= 0)
		return 0;
	if (rule != SCENE_ABOVE_EXTEND)
		return fill_copy(sky, E, rule, g);
	col = malloc((size_t)W * sizeof(*col));
	line = malloc((size_t)W * sizeof(*line));
	top = malloc((size_t)W * sizeof(*top));
	if (!col || !line || !top) {
		rc = -1;
		errno = ENOMEM;
		goto free_all;
	}
	column_tops(g, rows, top);
	rc = column_sums(sky, E, top, col);
	if (rc == 0) {
		fit_columns(col, W, line);
		rc = fill_extend(sky, E, line);
	}
free_all:
	free(col);
	free(line);
	free(top);
	return rc;
}
