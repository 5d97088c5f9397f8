/*
 * condition.h - a water pixel's conditioning (docs/model.md §10.3): how far
 * the reference's own sample position moves when each wave's slope is off
 * by as much as the table engines' rounding lets it be.
 *
 * The table engines (render/fixed/, render/float.c) share one slope
 * computation: each wave's A K cos(phase), with the phase rounded to the
 * nearest entry of a 2^FX_COS_BITS cosine table (half a step, 2^-15 turn),
 * Q14 entries, Q24 coefficients, and a phase that carries the rounding of
 * the pixel's line of sight (Q30 in the sphere projection).  The
 * conditioning bounds each slope component's error by the sum of those
 * terms over the waves, and evaluates the reference at the four corners
 * of that box of slopes: the largest per-axis movement of (u', w') there,
 * in pixels.  Flat water gets the box of one unit of Q24, the precision
 * of the exact path's reflected ray.  A renderer that rounds no worse
 * than that misses the reference's sample by at most floor(conditioning)
 * + 1 pixels per axis.
 */
#ifndef RENDER_CONDITION_H
#define RENDER_CONDITION_H

#include "render/reference.h"
#include "scene/scene.h"

typedef struct condition {
	const reference *ref;
	const scene_geom *g;
	int nwaves;
	double ak[SCENE_MAX_WAVES];     /* A K, the wave's largest slope */
	double kt[SCENE_MAX_WAVES];     /* K / 2 pi, turns per metre */
	double cos_a[SCENE_MAX_WAVES], sin_a[SCENE_MAX_WAVES];
	int saturated; /* a wave's A K cos a or A K sin a beyond FX_SLOPE_MAX */
	double *sigma; /* sphere: per row, the tables' scale of t (tables.h) */
	double pair;   /* rectilinear: the slope stage's rotation pairs' unit */
} condition;

/* For scene sc on geometry g with its reference ref (g and ref are kept,
 * not copied: they must outlive c).  0, or -1 with errno ENOMEM. */
int condition_init(condition *c, const scene *sc, const scene_geom *g,
		   const reference *ref);
void condition_free(condition *c);

/* The largest error, per slope component, that the table engines' rounding
 * allows at a water pixel of row j with sight ray q (docs/model.md
 * §10.3). */
void condition_slope_error(const condition *c, int j, const double q[3],
			   double *ex, double *ey);

/*
 * The conditioning of pixel (i, j), in pixels: 0 for sky; INFINITY where the reference itself does not take the ordinary
 * case, or where a corner of the box does (the box reaches a fallback, a
 * dive or the camera's plane), or reaches the slope saturation of
 * docs/model.md §6.6.
 */
double condition_at(const condition *c, int i, int j);
/* The same with the box widened by (wx, wy) per slope component: what a
 * coarser accuracy setting adds (docs/model.md §10.7). */
double condition_at_widened(const condition *c, int i, int j, double wx,
			    double wy);

#endif
