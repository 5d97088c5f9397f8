/*
 * approx.h - the fixed renderer's coarser accuracy settings
 * (docs/model.md §10.7): slopes at half rate, and a geometry of first
 * order in the slopes, for boards too slow for the exact default.
 *
 * Both change rectilinear rows with waves only (the others, and rows whose
 * waves cannot move a sample by half a pixel, take the default path).
 * A setting is built once per viewpoint from the tables and the geometry;
 * frames then read it through rfixed_frame.approx.
 */
#ifndef RENDER_FIXED_APPROX_H
#define RENDER_FIXED_APPROX_H

#include <stdint.h>

#include "render/engine.h"
#include "render/fixed/fixed.h"
#include "render/tables.h"
#include "scene/scene.h"

/* The largest position error, px, that the first-order geometry may add
 * on a row (its remainder bound, docs/model.md §10.7); rows above it take
 * the default geometry. */
#define APPROX_FIRST_ORDER_PX 4.0
/* Half rate: the most the interpolation's slope error may move a sample
 * of the row at first order, px; rows above it take every pixel's slope. */
#define APPROX_HALF_RATE_PX 0.25

/*
 * One row's first-order geometry (docs/model.md §10.7), in IEEE single
 * precision (the same bits on every machine: C11 contracts no products),
 * from t = t_x (t0 + x dt at chunk pixel x from column first + x0) and
 * the slopes h (Q30, as floats):
 *   u' = t (k + c h_y) + h_x (a + b t^2)
 *   w' = w0 + h_x d t + e h_y
 */
typedef struct approx_fo {
	int on;          /* 0: the row takes the default geometry */
	double tx0, dtx; /* t_x(i) = tx0 + i dtx */
	float k, c, a, b, w0, d, e;
	float bound; /* the row's remainder bound and rounding, px */
} approx_fo;

typedef struct approx_row {
	tables_row half; /* the row with its phase step doubled and its
			  * rotations for that step (half rate) */
	int half_on;     /* the row takes its slopes at half rate */
	approx_fo fo;
	double ex, ey; /* half rate: the interpolation's slope error */
} approx_row;

typedef struct rfixed_approx {
	int half_rate, first_order;
	int nrows;
	approx_row *rows; /* per table row */
	int16_t *rot;     /* the half-rate rotations of every row */
} rfixed_approx;

/* The setting for t's rows; NULL with errno ENOMEM.  Sphere tables and
 * calm water get an empty one (every row on the default path). */
rfixed_approx *rfixed_approx_new(const tables *t, const scene_geom *g,
				 int half_rate, int first_order);
void rfixed_approx_free(rfixed_approx *ap);

/*
 * Row `row` by the setting of fr->approx: 1 when done, 0 when the row
 * takes the default path (rfixed_row's).
 */
int rfixed_approx_row(const tables *t, const rfixed_frame *fr,
		      const tables_row *row, uint32_t *idx, uint16_t *refl,
		      engine_stats *st);

#endif
