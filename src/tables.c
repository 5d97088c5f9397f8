/*
 * tables.c - per-viewpoint tables for the fast renderers.
 *
 * Design note.  SCENE.md's steps 3-6 for one water pixel need, besides the
 * normal, only the line of sight q and the surface point r, which depend on
 * the viewpoint alone.  Write q = V t with t = d / -d_z (t_z = -1), so that
 * r = (V t_x, V t_y - H, 0) and the distance to the sky plane is
 * dY = Y - r_y = D - V t_y with D = Y + H.
 *
 * For a slope (h_x, h_y) the unnormalised normal is m = (-h_x, -h_y, 1) and
 * s = |m|^2 q - 2 (q.m) m points along the reflected ray (scaling s does not
 * move the sample, so no square root and no normalisation are needed).  The
 * sky point a = r + (dY / s_y) s, seen from the eye, is v = a - p, and
 * multiplying by s_y (> 0) removes the division:
 *
 *     v ~ V' = s_y q + dY s = (s_y q_x + dY s_x,  s_y D,  -V s_y + dY s_z)
 *
 * Projected on the camera frame (f, r, up) of SCENE.md:
 *
 *     L V'.f  = s_y (H D + V^2) - V dY s_z       ("Dn")
 *     L V'.up = s_y V Y         + H dY s_z       ("Nw")
 *     V'.r    = s_y q_x         + dY s_x         ("Nu")
 *
 * and the rectilinear screen position is u' = F L Nu / Dn, w' = F Nw / Dn:
 * one division per pixel, no table lookups.  a_z < 0 (the ray dives) is
 * s_z < 0, handled by s_z := 0; v.f <= 0 is Dn <= 0.  The sphere projection
 * uses the same homogeneous vector through its own angles.
 *
 * Everything is scaled per row so that the integer ranges hold whatever the
 * scene's metres are: t' = t / sigma with sigma = max(|t|, 1) over the row,
 * and Dn, Nw are divided by lambda, the largest of the metre-squared
 * coefficients, Nu by lambda_u.  The quotients are then in [-1, 1] and
 * keep 28 fractional bits (tables.h lists them).  The scales cancel in the
 * ratios Nu / Dn and Nw / Dn except for the factor fu = F L lambda_u /
 * lambda, kept per row.
 *
 * Error contributed by the tables: each coefficient is rounded to 2^-28 of
 * its row's scale, a relative error of 4e-9, which moves no sample by more
 * than 1e-5 px on a 4096-wide screen.  The wave phases are rounded to
 * 2^-32 turns at the row start and per pixel: after 4096 pixels 1e-6 turns.
 */
#include "tables.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

int64_t fx_from_double(double x, int frac, int64_t lo, int64_t hi)
{
	double v = ldexp(x, frac);

	if (!(v > (double)lo))
		return lo;
	if (!(v < (double)hi))
		return hi;
	return (int64_t)llround(v);
}

turn32_t fx_turns(double x)
{
	double f = x - floor(x);

	return (turn32_t)(uint64_t)ldexp(f, 32);
}

/* x * 2^32 modulo 2^64, for a multiplier of turns in modular products. */
static uint64_t turns_mod64(double x)
{
	double v = fmod(x, 4294967296.0);

	if (v < 0)
		v += 4294967296.0;
	return (uint64_t)ldexp(v, 32);
}

static q28_t coef(double x)
{
	return (q28_t)fx_from_double(x, 28, -INT32_MAX, INT32_MAX);
}

static double maxd(double a, double b)
{
	return a > b ? a : b;
}

/* The line of sight t = d / -d_z of pixel (i, j), or 0 if it is not water. */
static int pixel_t(const scene_geom *g, int i, int j, double *tx, double *ty)
{
	double u = i + 0.5 - g->W / 2.0, w = g->S / 2.0 - (j + 0.5), d[3];

	if (!scene_water_point(g, u, w, NULL))
		return 0;
	scene_pixel_dir(g, u, w, d);
	*tx = d[0] / -d[2];
	*ty = d[1] / -d[2];
	return 1;
}

static void row_coefficients(tables_row *row, const scene_geom *g,
			     double sigma, double dy_max, int sphere)
{
	double H = g->H, V = g->V, D = g->Y + g->H, lam, lamu;

	lam = maxd(H * D + V * V, maxd(V, H) * maxd(D, dy_max));
	lam = maxd(lam, fabs(V * g->Y));
	lamu = maxd(V * sigma, dy_max);
	if (sphere) {
		lam = maxd(lam, maxd(V, H) * V * sigma);
		lamu = maxd(lamu, D);
	}
	row->inv_sigma = (q30_t)fx_from_double(1 / sigma, 30, 0, INT32_MAX);
	row->a1 = coef((H * D + V * V) / lam);
	row->b1 = coef(V * g->Y / lam);
	row->g1 = coef(V * sigma / lamu);
	if (sphere) {
		/* dY = D - V sigma t'_y, per pixel */
		row->a2_0 = coef(V * D / lam);
		row->a2_1 = coef(V * V * sigma / lam);
		row->b2_0 = coef(H * D / lam);
		row->b2_1 = coef(H * V * sigma / lam);
		row->g2_0 = coef(D / lamu);
		row->g2_1 = coef(V * sigma / lamu);
	} else {
		double dY = dy_max; /* one value for the whole row */

		row->a2_0 = coef(V * dY / lam);
		row->b2_0 = coef(H * dY / lam);
		row->g2_0 = coef(dY / lamu);
		row->a2_1 = row->b2_1 = row->g2_1 = 0;
	}
	row->fu = fx_from_double(g->F * g->L * lamu / lam, 8, 0,
				 (int64_t)1 << 30);
	row->kappa = fx_from_double(g->L * lamu / lam, 16, 0, (int64_t)1 << 30);
}

static void row_waves(tables_row *row, const tables *t, const scene_geom *g,
		      double sigma, double tx0, double dtx, double ty)
{
	double V = g->V, H = g->H;

	for (int k = 0; k < t->nwaves; k++) {
		const scene_wave_k *w = &t->wk[k];
		double c = w->c / (2 * PI), kt = w->K / (2 * PI);

		if (t->projection == SCENE_RECTILINEAR) {
			/* r_x = V t_x, r_y = V t_y - H; t_x linear in i */
			row->ph0[k] = fx_turns(kt * (V * tx0 * w->cos_a +
						     (V * ty - H) * w->sin_a) +
					       c);
			row->dph[k] = fx_turns(kt * V * dtx * w->cos_a);
		} else {
			/* r = (V sigma t'_x, V sigma t'_y - H) */
			row->ph0[k] = fx_turns(-kt * H * w->sin_a + c);
			row->phx[k] = turns_mod64(kt * V * sigma * w->cos_a);
			row->phy[k] = turns_mod64(kt * V * sigma * w->sin_a);
		}
	}
}

static int build_rect_rows(tables *t, const scene_geom *g)
{
	int R = t->shore_row;

	t->nrows = g->S - R;
	t->rows = calloc((size_t)t->nrows, sizeof(*t->rows));
	if (!t->rows)
		return -1;
	for (int j = R; j < g->S; j++) {
		tables_row *row = &t->rows[j - R];
		double tx0, tx1, ty, sigma, ndz, dtx;

		if (!pixel_t(g, 0, j, &tx0, &ty) ||
		    !pixel_t(g, g->W - 1, j, &tx1, &ty))
			return -1; /* cannot happen: rows below R are water */
		ndz = (g->W > 1) ? (tx1 - tx0) / (g->W - 1) : 1;
		dtx = ndz;
		sigma = maxd(1, maxd(fabs(ty), maxd(fabs(tx0), fabs(tx1))));
		row->j = j;
		row->first = 0;
		row->last = g->W;
		row->ty = (q30_t)fx_from_double(ty / sigma, 30, -INT32_MAX,
						INT32_MAX);
		row->tx0 = fx_from_double(tx0 / sigma, 46, -INT64_MAX, INT64_MAX);
		row->dtx = fx_from_double(dtx / sigma, 46, -INT64_MAX, INT64_MAX);
		row_coefficients(row, g, sigma, g->Y + g->H - g->V * ty, 0);
		row_waves(row, t, g, sigma, tx0, dtx, ty);
		t->nwater += (size_t)g->W;
	}
	return 0;
}

static int build_sphere_rows(tables *t, const scene_geom *g)
{
	int jmin = g->S;
	size_t n = 0;

	/* first_row[] is clamped to >= 1 for sampling; rows need the true
	 * minimum */
	for (int i = 0; i < g->W; i++) {
		int r = scene_first_water_row(g, i);

		if (r < jmin)
			jmin = r;
	}
	t->nrows = g->S - jmin;
	if (t->nrows <= 0)
		return -1;
	t->rows = calloc((size_t)t->nrows, sizeof(*t->rows));
	t->pix = calloc((size_t)t->nrows * (size_t)g->W, sizeof(*t->pix));
	if (!t->rows || !t->pix)
		return -1;
	for (int j = jmin; j < g->S; j++) {
		tables_row *row = &t->rows[j - jmin];
		double sigma = 1, dy_max = 0, D = g->Y + g->H;
		int first = -1, last = -1;

		for (int i = 0; i < g->W; i++) {
			double tx, ty;

			if (!pixel_t(g, i, j, &tx, &ty))
				continue;
			if (first < 0)
				first = i;
			last = i + 1;
			sigma = maxd(sigma, maxd(fabs(tx), fabs(ty)));
			dy_max = maxd(dy_max, fabs(D - g->V * ty));
		}
		row->j = j;
		row->pix = n;
		if (first < 0) {
			row->first = row->last = 0;
			continue;
		}
		row->first = first;
		row->last = last;
		for (int i = first; i < last; i++) {
			tables_pix *px = &t->pix[n++];
			double tx, ty;

			if (!pixel_t(g, i, j, &tx, &ty)) {
				px->tx = TABLES_NOT_WATER;
				continue;
			}
			px->tx = (q30_t)fx_from_double(tx / sigma, 30, -INT32_MAX,
						       INT32_MAX);
			px->ty = (q30_t)fx_from_double(ty / sigma, 30, -INT32_MAX,
						       INT32_MAX);
			t->nwater++;
		}
		row_coefficients(row, g, sigma, dy_max, 1);
		row_waves(row, t, g, sigma, 0, 0, 0);
	}
	t->npix = n;
	return 0;
}

tables *tables_build(const scene *sc, const scene_geom *g)
{
	tables *t = calloc(1, sizeof(*t));

	if (!t)
		return NULL;
	t->W = g->W;
	t->S = g->S;
	t->projection = g->projection;
	t->shore_row = g->shore_row;
	t->first_row = malloc((size_t)g->W * sizeof(*t->first_row));
	if (!t->first_row)
		goto free_tables;
	for (int i = 0; i < g->W; i++) {
		int r = scene_first_water_row(g, i);

		if (r > t->sky_rows)
			t->sky_rows = r;
		t->first_row[i] = (int16_t)(r < 1 ? 1 : r);
	}
	if (t->sky_rows < 1)
		t->sky_rows = 1;
	t->f_q8 = fx_from_double(g->F, 8, 0, (int64_t)1 << 40);
	t->fturn_q8 = fx_from_double(g->F * 2 * PI, 8, 0, (int64_t)1 << 40);

	t->nwaves = sc->nwaves;
	for (int k = 0; k < sc->nwaves; k++) {
		double ak = sc->waves[k].amplitude;

		scene_wave_derive(&sc->waves[k], &t->wk[k]);
		ak *= t->wk[k].K;
		t->max_slope += ak;
		t->akc[k] = (q24_t)fx_from_double(ak * t->wk[k].cos_a, 24,
						  -FX_SLOPE_MAX * FX_ONE24,
						  FX_SLOPE_MAX * FX_ONE24);
		t->aks[k] = (q24_t)fx_from_double(ak * t->wk[k].sin_a, 24,
						  -FX_SLOPE_MAX * FX_ONE24,
						  FX_SLOPE_MAX * FX_ONE24);
	}

	if ((g->projection == SCENE_RECTILINEAR ? build_rect_rows(t, g)
						: build_sphere_rows(t, g)) < 0)
		goto free_tables;
	t->bytes = sizeof(*t) + (size_t)t->nrows * sizeof(*t->rows) +
		   t->npix * sizeof(*t->pix) +
		   (size_t)g->W * sizeof(*t->first_row);
	return t;

free_tables:
	tables_free(t);
	errno = ENOMEM;
	return NULL;
}

void tables_free(tables *t)
{
	if (!t)
		return;
	free(t->first_row);
	free(t->rows);
	free(t->pix);
	free(t->calm);
	free(t->calm_off);
	free(t);
}
