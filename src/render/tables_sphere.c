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
#include <string.h>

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

static double coef_d(tables_coef c)
{
	return ldexp((double)c.m, -(28 + c.e));
}

void tables_sphere_waves(tables *t)
{
	int f = t->slope_q - 14;

	for (int k = 0; k < t->nwaves; k++)
		for (int o = 0; o < 2; o++) {
			double ak = t->amp[k] * t->wk[k].K *
				    (o ? t->wk[k].sin_a : t->wk[k].cos_a);

			ak = fmax(-FX_SLOPE_MAX, fmin(FX_SLOPE_MAX, ak));
			t->sak[k][o] = (int16_t)fx_from_double(ak, f, -32767, 32767);
		}
}

/* The largest slope component the per-pixel lookups can make: each wave
 * adds at most |ak| 2^14 (the Q14 cosine), in Q(slope_q). */
static void slope_bounds(const tables *t, double *hx, double *hy)
{
	double bx = 0, by = 0;

	for (int k = 0; k < t->nwaves; k++) {
		bx += fabs((double)t->sak[k][0]) * 16384;
		by += fabs((double)t->sak[k][1]) * 16384;
	}
	*hx = ldexp(bx, -t->slope_q);
	*hy = ldexp(by, -t->slope_q);
}

/* What the admission needs of a row, from its tables. */
typedef struct sf_row {
	double a1, a20, a21, b1, b20, b21, g1, g20, g21; /* the sums' terms */
	double I, Hx, Hy, H2;
} sf_row;

/* One pixel's flat Dn0 and its bounds (the note of tables_sphere_fast);
 * 0 if the pixel keeps the row off the fast path. */
static int sf_pixel(const sf_row *c, double T, double U, double *dn0,
		    double *delta, double *xb, double *yb)
{
	const double eps = ldexp(1, -24);
	double I = c->I, Pm = fabs(T) * c->Hx + fabs(U) * c->Hy + eps;
	double dsx = fabs(T) * c->H2 + 2 * (Pm + I) * c->Hx + eps;
	double dsy = fabs(U) * c->H2 + 2 * (Pm + I) * c->Hy + eps;
	double dsz = I * c->H2 + 2 * Pm + eps;
	double a2 = c->a20 + c->a21 * U, b2 = c->b20 + c->b21 * U,
	       g2 = c->g20 + c->g21 * U;
	double nu0, nw0, den;

	if (!(U - dsy > 0))
		return 0; /* a fallback could happen */
	*dn0 = U * c->a1 + I * a2;
	if (!(*dn0 > 0))
		return 0;
	*delta = (fabs(c->a1) * dsy + fabs(a2) * dsz) / *dn0 + eps;
	if (!(*delta < 0.5))
		return 0;
	den = *dn0 * (1 - *delta);
	nu0 = fabs(U * T * c->g1 + T * g2);
	nw0 = fabs(U * c->b1 + I * b2);
	*xb = (nu0 + fabs(c->g1 * T) * dsy + fabs(g2) * dsx) / den;
	*yb = (nw0 + fabs(c->b1) * dsy + fabs(b2) * dsz) / den;
	return *xb < 7.5 && *yb < 7.5 && *xb * *xb + *yb * *yb < 63;
}

/*
 * The fast path's constants and admission for one sphere row (tables.h,
 * tables_sfast; render/fixed/sphere.c computes with them).  In the exact
 * path's units (Dn in lambda, Nw times 2^nw_shift, Nu times kappa, so
 * that (x, y) = (Nu', Nw') / Dn are the rectilinear coordinates of the
 * sample in units of F: render/fixed/exact.c, sphere_fast), for the ray
 * s (Q29) of a pixel with line of sight (T, U) and the row's I:
 *   Dn  = s_y a1 + s_z (a20 + a21 U)        a20 = -a2_0, a21 = a2_1
 *   Nw' = s_y b1 + s_z (b20 + b21 U)        2^n (b1, b2_0, -b2_1)
 *   Nu' = s_y T g1 + s_x (g20 + g21 U)      kappa (g1, g2_0, -g2_1)
 * The nine terms take one scale 2^kc, the largest with each sum's three
 * coefficients adding to less than 2^30; since |s| < 3.9 on an admitted
 * row (|h| <= 1/2, |t'| <= 1: render/fixed/kernels_c.c), each sum of three
 * 32 x 32-bit products is below 2^61 and, shifted right by 30, below
 * 2^31: one unit of a sum is 2^-(kc - 1).  Each sum is off by at most 4
 * units (its floor, the coefficients' half unit of 2^-kc times |s| for
 * three terms, the floors of s_z U, s_x U and s_y T).
 *
 * Per pixel, as row_fast's bounds in tables.c but with the pixel's own T
 * and U (sf_pixel): no fallback (s_y > 0) for any slope within Hx, Hy (a
 * dive's s_z := 0 moves s_z by less than the bound); the flat Dn0 > 0 and
 * |Dn / Dn0 - 1| <= delta < 1/2;
 * |x|, |y| < 7.5 and x^2 + y^2 < 63, inside the arctangent table's range
 * 64 with room for the roundings.  r = round(2^(30 + kr) / Dn0), Dn0 in
 * units, kr the largest up to 26 that keeps r <= 2^30 over the row.  A
 * position then moves by at most F (4 + 4 max(|x|, |y|)) / Dn for the
 * sums' errors (Dn in units): the row is admitted if that is at most
 * 2^-11 px for the row's bounds on |x|, |y| and its smallest Dn0 (1 -
 * delta), and the Newton steps are chosen as
 * row_fast's for an error of 2^-10 px at rho = 1.46 F (atan(sqrt 63)).
 */
void tables_sphere_fast(tables *t, tables_row *row, const tables_pix *pix,
			int32_t *sr)
{
	int n = row->last - row->first, kc, kr, e;
	double kap = ldexp((double)row->kappa, -row->kappa_bits), m;
	double wsh = ldexp(1, row->nw_shift), dmin = INFINITY, pmax = 0;
	double dl = 0, F = ldexp((double)t->f_q8, -8);
	tables_sfast *f = &row->sfast;
	sf_row c;

	memset(f, 0, sizeof(*f));
	c.a1 = coef_d(row->a1);
	c.a20 = -coef_d(row->a2_0);
	c.a21 = coef_d(row->a2_1);
	c.b1 = wsh * coef_d(row->b1);
	c.b20 = wsh * coef_d(row->b2_0);
	c.b21 = -wsh * coef_d(row->b2_1);
	c.g1 = kap * coef_d(row->g1);
	c.g20 = kap * coef_d(row->g2_0);
	c.g21 = -kap * coef_d(row->g2_1);
	c.I = ldexp((double)row->inv_sigma, -30);
	slope_bounds(t, &c.Hx, &c.Hy);
	c.H2 = c.Hx * c.Hx + c.Hy * c.Hy;
	m = fmax(fabs(c.a1) + fabs(c.a20) + fabs(c.a21),
		 fmax(fabs(c.b1) + fabs(c.b20) + fabs(c.b21),
		      fabs(c.g1) + fabs(c.g20) + fabs(c.g21)));
	if (t->slope_q < 30 || c.Hx > 0.5 || c.Hy > 0.5 || !(m > 0) ||
	    !isfinite(m) || t->f_q8 >= ((int64_t)1 << 28))
		return;
	(void)frexp(m, &e); /* m in [2^(e-1), 2^e) */
	kc = 30 - e;
	for (int x = 0; x < n; x++) {
		double T, U, dn0, delta, xb, yb;

		if (pix[x].tx == TABLES_NOT_WATER)
			continue;
		T = ldexp((double)pix[x].tx, -30);
		U = ldexp((double)pix[x].ty, -30);
		if (!sf_pixel(&c, T, U, &dn0, &delta, &xb, &yb))
			return;
		dn0 = ldexp(dn0, kc - 1); /* in units */
		dmin = fmin(dmin, dn0 * (1 - delta));
		pmax = fmax(pmax, fmax(xb, yb));
		dl = fmax(dl, delta);
	}
	if (!(dmin >= ldexp(1, 20)) ||
	    !(F * (4 + 4 * pmax) / dmin <= ldexp(1, -11)))
		return;
	(void)frexp(dmin, &e); /* the smallest Dn0 is at least 2^(e-1) */
	kr = e - 1 > 26 ? 26 : e - 1;
	for (int x = 0; x < n; x++) {
		double dn0;

		sr[x] = 0;
		if (pix[x].tx == TABLES_NOT_WATER)
			continue;
		f->water++;
		dn0 = (ldexp((double)pix[x].ty, -30) * c.a1 +
		       c.I * (c.a20 + c.a21 * ldexp((double)pix[x].ty, -30)));
		sr[x] = (int32_t)fx_from_double(1 / ldexp(dn0, kc - 1), 30 + kr,
						1, (int64_t)1 << 30);
	}
	m = ldexp(1, -10) / (1.46 * F + 2);
	f->newton = pow(dl, 4) <= m ? 1 : pow(dl, 8) <= m ? 2 : 0;
	if (!f->newton)
		return;
	f->kr = kr;
#define SF_Q(v) (int32_t)fx_from_double((v), kc, -INT32_MAX, INT32_MAX)
	f->a1 = SF_Q(c.a1);
	f->a20 = SF_Q(c.a20);
	f->a21 = SF_Q(c.a21);
	f->b1 = SF_Q(c.b1);
	f->b20 = SF_Q(c.b20);
	f->b21 = SF_Q(c.b21);
	f->g1 = SF_Q(c.g1);
	f->g20 = SF_Q(c.g20);
	f->g21 = SF_Q(c.g21);
#undef SF_Q
}
