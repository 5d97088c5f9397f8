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

/* fx_from_double(x, 30, -INT32_MAX, INT32_MAX) for |x| <= 1, without a
 * libm call: x 2^30 is exact, and rounding half away from zero is the
 * truncation plus one where the fraction, exact below 2^52, is a half or
 * more. */
static q30_t q30_round(double x)
{
	double v = fabs(x) * 0x1p30;
	int64_t r = (int64_t)v;

	r += v - (double)r >= 0.5;
	r = r > INT32_MAX ? INT32_MAX : r;
	return (q30_t)(x < 0 ? -r : r);
}

void tables_sphere_pix(const tables_sphere_line *ln, const double *tx,
		       const double *ty, tables_pix *pix)
{
	for (int i = ln->first; i < ln->last; i++, pix++) {
		if (isnan(tx[i])) {
			pix->tx = TABLES_NOT_WATER;
			continue;
		}
		pix->tx = q30_round(tx[i] / ln->sigma);
		pix->ty = q30_round(ty[i] / ln->sigma);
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

/* The larger magnitude of a + b U over U in [u0, u1] (at an end). */
static double lin_max(double a, double b, double u0, double u1)
{
	return fmax(fabs(a + b * u0), fabs(a + b * u1));
}

/*
 * The row's flat Dn0 (its smallest) and bounds (the note of
 * tables_sphere_fast) for every pixel with |T| <= Tm and U in [u0, u1]:
 * Dn0 and each coefficient of a sum are linear in U, so their extremes are
 * at the ends.  0 if the row stays off the fast path.
 */
static int sf_bounds(const sf_row *c, double Tm, double u0, double u1,
		     double *dn0, double *delta, double *pm)
{
	const double eps = ldexp(1, -24);
	double I = c->I, Um = fmax(fabs(u0), fabs(u1));
	double Pm = Tm * c->Hx + Um * c->Hy + eps;
	double dsx = Tm * c->H2 + 2 * (Pm + I) * c->Hx + eps;
	double dsy = Um * c->H2 + 2 * (Pm + I) * c->Hy + eps;
	double dsz = I * c->H2 + 2 * Pm + eps;
	double a2 = lin_max(c->a20, c->a21, u0, u1),
	       b2 = lin_max(c->b20, c->b21, u0, u1),
	       g2 = lin_max(c->g20, c->g21, u0, u1);
	double nu0, nw0, den, xb, yb;

	if (!(u0 - dsy > 0))
		return 0; /* a fallback could happen */
	*dn0 = fmin(u0 * c->a1 + I * (c->a20 + c->a21 * u0),
		    u1 * c->a1 + I * (c->a20 + c->a21 * u1));
	if (!(*dn0 > 0))
		return 0;
	*delta = (fabs(c->a1) * dsy + a2 * dsz) / *dn0 + eps;
	if (!(*delta < 0.5))
		return 0;
	den = *dn0 * (1 - *delta);
	/* Nu0 = T (U g1 + g2(U)), Nw0 = U b1 + I b2(U) */
	nu0 = Tm * lin_max(c->g20, c->g1 + c->g21, u0, u1);
	nw0 = lin_max(I * c->b20, c->b1 + I * c->b21, u0, u1);
	xb = (nu0 + fabs(c->g1) * Tm * dsy + g2 * dsx) / den;
	yb = (nw0 + fabs(c->b1) * dsy + b2 * dsz) / den;
	*pm = fmax(xb, yb);
	return xb < 7.5 && yb < 7.5 && xb * xb + yb * yb < 63;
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
 * For the row, as row_fast's bounds in tables.c over the row's range of
 * T and U (sf_bounds): no fallback (s_y > 0) for any slope within Hx, Hy
 * (a dive's s_z := 0 moves s_z by less than the bound); the flat Dn0 > 0
 * and |Dn / Dn0 - 1| <= delta < 1/2;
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
	double wsh = ldexp(1, row->nw_shift), dmin, pmax, dl;
	double F = ldexp((double)t->f_q8, -8), unit, rs;
	double tm = 0, u0 = INFINITY, u1 = -INFINITY;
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
	unit = ldexp(1, kc - 1);
	for (int x = 0; x < n; x++) {
		double a = fabs((double)pix[x].tx), u = (double)pix[x].ty;

		if (pix[x].tx == TABLES_NOT_WATER)
			continue;
		tm = a > tm ? a : tm;
		u0 = u < u0 ? u : u0;
		u1 = u > u1 ? u : u1;
	}
	if (!sf_bounds(&c, tm * 0x1p-30, u0 * 0x1p-30, u1 * 0x1p-30, &dmin, &dl,
		       &pmax))
		return;
	dmin *= unit * (1 - dl); /* in units */
	if (!(dmin >= ldexp(1, 20)) ||
	    !(F * (4 + 4 * pmax) / dmin <= ldexp(1, -11)))
		return;
	(void)frexp(dmin, &e); /* the smallest Dn0 is at least 2^(e-1) */
	kr = e - 1 > 26 ? 26 : e - 1;
	rs = ldexp(1, 30 + kr) / unit;
	for (int x = 0; x < n; x++) {
		double U = (double)pix[x].ty * 0x1p-30, r;

		sr[x] = 0;
		if (pix[x].tx == TABLES_NOT_WATER)
			continue;
		f->water++;
		/* 2^(30 + kr) / Dn0 in units, rounded, in [1, 2^30] */
		r = rs / (U * c.a1 + c.I * (c.a20 + c.a21 * U)) + 0.5;
		sr[x] = r < 1 ? 1 : r > 0x1p30 ? (int32_t)1 << 30 : (int32_t)r;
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
