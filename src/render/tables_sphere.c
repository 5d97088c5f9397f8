/*
 * tables_sphere.c - the lines of sight of a sphere view's rows.
 *
 * The equidistant projection is symmetric about the centre column, bit
 * for bit: pixel W-1-i has u = -u_i exactly (half-integers), the same rho
 * and theta, and u enters the direction only through d_x = sin(theta) u /
 * rho, since f and up have no x component (docs/model.md §2.2, §3.3).  So
 * column W-1-i has t_x negated and the same t_y, and the same water test,
 * which reads d_y and d_z only.  A row evaluates the direction of half of
 * its pixels, once each (the middle one of an odd width too), and mirrors
 * the other half.
 */
#include "render/tables_sphere.h"

#include <math.h>

static double maxd(double a, double b)
{
	return a > b ? a : b;
}

void tables_sphere_scan(const scene_geom *g, int j, double *tx, double *ty,
			tables_sphere_line *ln)
{
	double w = g->S / 2.0 - (j + 0.5), D = g->Y + g->H;
	int W = g->W;

	ln->first = ln->last = 0;
	ln->sigma = 1;
	ln->dy_max = 0;
	for (int i = 0; i < (W + 1) / 2; i++) {
		double u = i + 0.5 - W / 2.0, d[3];
		int m = W - 1 - i;

		scene_pixel_dir(g, u, w, d);
		if (!scene_water_dir(g, d, NULL)) {
			tx[i] = ty[i] = tx[m] = ty[m] = NAN;
			continue;
		}
		tx[i] = d[0] / -d[2];
		ty[i] = ty[m] = d[1] / -d[2];
		tx[m] = -tx[i];
		if (ln->last == 0) {
			/* the first water pixel from the left, and its
			 * mirror the last */
			ln->first = i;
			ln->last = m + 1;
		}
		ln->sigma = maxd(ln->sigma, maxd(fabs(tx[i]), fabs(ty[i])));
		ln->dy_max = maxd(ln->dy_max, fabs(D - g->V * ty[i]));
	}
}

void tables_sphere_pix(const tables_sphere_line *ln, const double *tx,
		       const double *ty, tables_pix *pix)
{
	for (int i = ln->first; i < ln->last; i++, pix++) {
		if (isnan(tx[i])) {
			pix->tx = TABLES_NOT_WATER;
			continue;
		}
		pix->tx = (q30_t)fx_from_double(tx[i] / ln->sigma, 30, -INT32_MAX,
						INT32_MAX);
		pix->ty = (q30_t)fx_from_double(ty[i] / ln->sigma, 30, -INT32_MAX,
						INT32_MAX);
	}
}
