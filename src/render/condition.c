/*
 * condition.c - docs/model.md §10.3: the box of slopes the table engines'
 * rounding allows at a pixel, and how far the reference's sample moves
 * across it.
 */
#include "render/condition.h"

#include <math.h>
#include <stdlib.h>

#include "base/pi.h"
#include "render/fixed/fx.h"
#include "render/tables.h"

/* The phase's rounding, in turns: half a step of the cosine table. */
#define COND_TABLE_TURNS ldexp(1, -(FX_COS_BITS + 1))
/* One unit of the slopes' Q24, waves or not: the exact path reflects in
 * Q24 (render/fixed/exact.c), flat water included. */
#define COND_SLOPE_LSB ldexp(1, -24)

/* The sphere tables scale each row's lines of sight t = d / -d_z by
 * sigma = max(1, |t_x|, |t_y|) over its water pixels (tables.c), and keep
 * t / sigma in Q30. */
static void row_sigmas(const scene_geom *g, double *sigma)
{
	for (int j = 0; j < g->S; j++) {
		double w = g->S / 2.0 - (j + 0.5);

		sigma[j] = 1;
		for (int i = 0; i < g->W; i++) {
			double u = i + 0.5 - g->W / 2.0, d[3];

			if (!scene_water_point(g, u, w, NULL))
				continue;
			scene_pixel_dir(g, u, w, d);
			sigma[j] = fmax(sigma[j], fmax(fabs(d[0] / d[2]),
						       fabs(d[1] / d[2])));
		}
	}
}

int condition_init(condition *c, const scene *sc, const scene_geom *g,
		   const reference *ref)
{
	scene_wave_k wk[SCENE_MAX_WAVES];
	double amp[SCENE_MAX_WAVES];

	c->sigma = NULL;
	if (g->projection == SCENE_SPHERE && sc->nwaves) {
		c->sigma = malloc((size_t)g->S * sizeof(*c->sigma));
		if (!c->sigma)
			return -1;
		row_sigmas(g, c->sigma);
	}
	c->ref = ref;
	c->g = g;
	c->nwaves = sc->nwaves;
	c->saturated = 0;
	for (int k = 0; k < sc->nwaves; k++) {
		scene_wave_derive(&sc->waves[k], &wk[k]);
		amp[k] = sc->waves[k].amplitude;
		c->ak[k] = amp[k] * wk[k].K;
		c->kt[k] = wk[k].K / (2 * PI);
		c->cos_a[k] = wk[k].cos_a;
		c->sin_a[k] = wk[k].sin_a;
		if (fabs(c->ak[k] * wk[k].cos_a) > FX_SLOPE_MAX ||
		    fabs(c->ak[k] * wk[k].sin_a) > FX_SLOPE_MAX)
			c->saturated = 1;
	}
	/* both projections: the rectilinear slope stage's rotation pairs
	 * and the sphere fast path's int16 A K cos a, A K sin a have the
	 * same unit (tables.c, tables_sphere.c) */
	c->pair = ldexp(1, 14 - tables_slope_q(sc->nwaves, amp, wk));
	return 0;
}

void condition_free(condition *c)
{
	if (!c)
		return;
	free(c->sigma);
	c->sigma = NULL;
}

void condition_slope_error(const condition *c, int j, const double q[3],
			   double *ex, double *ey)
{
	const scene_geom *g = c->g;
	/* The phases' own rounding, in metres of the surface point: a few
	 * roundings of a double where tables.c computes them, and in the
	 * sphere projection the line of sight's Q30, 2^-31 of V sigma per
	 * component.  A rectilinear row adds up its per-pixel phase step,
	 * truncated to 2^-32 turn, once a column. */
	double reach = (fabs(q[0]) + fabs(q[1]) + g->H + fabs(q[2])) * ldexp(1, -50);
	double steps = g->W * ldexp(1, -32);

	if (c->sigma) {
		reach += g->V * c->sigma[j] * ldexp(1, -30);
		steps = 0;
	}
	*ex = *ey = COND_SLOPE_LSB;
	for (int k = 0; k < c->nwaves; k++) {
		double turns = COND_TABLE_TURNS + c->kt[k] * reach + steps;
		/* The Q14 cosine and sine entries, 2^-15 each, with room:
		 * 2^-13 of A K. */
		double e = 2 * PI * turns + ldexp(1, -13);

		e = c->ak[k] * (e < 2 ? e : 2);
		/* and the wave's coefficients A K cos a, A K sin a in Q24;
		 * its two rotation pairs in rectilinear rows, half a unit
		 * each, and its int16 coefficients on the sphere's fast
		 * rows, half a unit, whatever the wave's own size */
		*ex += e * fabs(c->cos_a[k]) + COND_SLOPE_LSB + c->pair;
		*ey += e * fabs(c->sin_a[k]) + COND_SLOPE_LSB + c->pair;
	}
}

/*
 * The clamp of docs/model.md §5.7 within reach: a renderer's position
 * within d of the reference's (u', w') may fall in a column i' whose first
 * water row R(i') it is below, and shows row R(i') - 1 there, y - R(i') + 1
 * rows from the reference's y = S/2 - w'.  In the rectilinear projection
 * R is the same for every column and that is below 1; where the shore
 * line is curved (sphere views) it can be tens of rows.  The clamps to
 * the top row and to the edge columns only bring the sample nearer.
 */
static double clamp_reach(const condition *c, double su, double sw, double d)
{
	const scene_geom *g = c->g;
	double x = su + g->W / 2.0, y = g->S / 2.0 - sw, worst = d;
	int lo = (int)fmax(0, floor(x - d)), hi = (int)fmin(g->W - 1, floor(x + d));

	for (int i = lo; i <= hi; i++) {
		double R = fmax(1, reference_first_water_row(c->ref, i));

		if (R <= y + d && y - R + 1 > worst)
			worst = y - R + 1;
	}
	return worst;
}

double condition_at(const condition *c, int i, int j)
{
	return condition_at_widened(c, i, j, 0, 0);
}

double condition_at_widened(const condition *c, int i, int j, double wx,
			    double wy)
{
	double q[3], hx, hy, ex, ey, su, sw, worst = 0;

	if (!reference_slopes_at(c->ref, i, j, q, &hx, &hy))
		return 0;
	if (reference_position_at(c->ref, i, j, hx, hy, &su, &sw) != REF_WATER)
		return INFINITY;
	if (c->saturated)
		return INFINITY;
	condition_slope_error(c, j, q, &ex, &ey);
	ex += wx;
	ey += wy;
	if (fabs(hx) + ex >= FX_SLOPE_MAX || fabs(hy) + ey >= FX_SLOPE_MAX)
		return INFINITY;
	for (int corner = 0; corner < 4; corner++) {
		double u2, w2, d;

		if (reference_position_at(c->ref, i, j,
					  hx + (corner & 1 ? ex : -ex),
					  hy + (corner & 2 ? ey : -ey), &u2,
					  &w2) != REF_WATER)
			return INFINITY;
		d = fmax(fabs(u2 - su), fabs(w2 - sw));
		if (isnan(d))
			return INFINITY;
		if (d > worst)
			worst = d;
	}
	return clamp_reach(c, su, sw, worst);
}
