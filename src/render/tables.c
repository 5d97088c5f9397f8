/*
 * tables.c - per-viewpoint tables for the fast renderers.
 *
 * Design note.  docs/model.md §5.3-§5.6 for one water pixel need, besides the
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
 * Projected on the camera frame (f, r, up) of docs/model.md §2.2:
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
 * scene's metres are: t' = t / sigma with sigma = max(|t|, 1) over the row;
 * Dn is divided by lambda, the largest of its own metre-squared terms, Nw
 * by lambda_w, the power of two times lambda at or just above the largest
 * of its terms, and Nu by lambda_u.  The quotients are then in [-1, 1],
 * and each keeps 27 significant bits or more with its own exponent
 * (tables_coef in tables.h), down to 2^-30 of its sum's scale.  The scales
 * cancel in the ratios Nu / Dn and Nw / Dn except for the factor fu = F L
 * lambda_u / lambda, kept per row, and 2^nw_shift = lambda_w / lambda, a
 * shift.  One scale for all of them, as there once was, left a term much
 * smaller than the largest (V dY of a sky at the eye's plane, D ~ 0; V Y
 * and H dY seen from high above a close shore, H << V) a few tens of
 * units where it still decided Dn or Nw: samples a row or two off.
 *
 * Error contributed by the tables: each coefficient is rounded to 2^-28 of
 * itself (relative 4e-9), or to 2^-59 of its sum's scale when it is
 * smaller than 2^-30 of it; docs/model.md §10.4 bounds what that moves.
 * The wave phases are rounded to 2^-32 turns at the row start and per
 * pixel: after 4096 pixels 1e-6 turns.
 *
 * Two more things per rectilinear row serve the slope stage and the fixed
 * engine's fast path:
 *
 * - Slope rotations (row_rot).  Along the row each wave's phase advances
 *   by dph a pixel, so a block of TABLES_BLOCK pixels needs only the
 *   block-start (cos, sin) and, per wave, the int16 pairs
 *   (ak cos(j dph), -ak sin(j dph)) for j < TABLES_BLOCK: nwaves * 128
 *   bytes a row.  Their rounding, half a unit of 2^-(slope_q - 14), is
 *   1e-6 in slope for the breeze preset (slope_q = 33), below the cosine
 *   table's 1.9e-4 A K.  row_rot also bounds |h_x|, |h_y| from the stored
 *   pairs themselves.
 *
 * - The fast path's constants and its admission (row_fast, whose comment
 *   derives them): the row's coefficients divided by its flat-water Dn, so
 *   that Dn / Dn0 = d stays within delta of 1 for every slope within the
 *   bounds, and one to three Newton steps give 1/d without a division.  A
 *   row is admitted only if every intermediate of the fast arithmetic
 *   provably fits its format for all such slopes; the same bounds give the
 *   row's wave_reach (how far any slope can move any of its samples) and
 *   whether a fallback (s_y <= 0) or a dive (s_z < 0) can happen at all.
 *   For the breeze preset at 1920x1080 every row is admitted, with one
 *   Newton step, and no row can fall back.
 */
#include "render/tables.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/pi.h"
#include "render/above.h"
#include "render/tables_sphere.h"

/* ldexp(x, n) without a call: the product with 2^n is exact, or rounded
 * once as ldexp rounds, wherever 2^n is a normal double. */
static double times2(double x, int n)
{
	uint64_t bits = (uint64_t)(n + 1023) << 52;
	double p;

	if (n < -1022 || n > 1023)
		return ldexp(x, n);
	memcpy(&p, &bits, sizeof(p));
	return x * p;
}

int64_t fx_from_double(double x, int frac, int64_t lo, int64_t hi)
{
	double v = times2(x, frac);

	if (!(v > (double)lo))
		return lo;
	if (!(v < (double)hi))
		return hi;
	return (int64_t)llround(v);
}

turn32_t fx_turns(double x)
{
	double f = x - floor(x);

	return (turn32_t)(uint64_t)times2(f, 32);
}

/* x * 2^32 modulo 2^64, for a multiplier of turns in modular products. */
static uint64_t turns_mod64(double x)
{
	double v = fmod(x, 4294967296.0);

	if (v < 0)
		v += 4294967296.0;
	/* -1e-16 + 2^32 rounds to 2^32: its product would not fit */
	if (v >= 4294967296.0)
		v -= 4294967296.0;
	return (uint64_t)times2(v, 32);
}

/* x in [-1, 1] as a tables_coef (tables.h): e from x's binary exponent. */
static tables_coef coef(double x)
{
	tables_coef c = { 0, 0 };
	int k;

	if (!(x != 0))
		return c;
	(void)frexp(x, &k); /* |x| in [2^(k-1), 2^k) */
	c.e = -k < 0 ? 0 : -k > TABLES_COEF_E ? TABLES_COEF_E : -k;
	c.m = (q28_t)fx_from_double(x, 28 + c.e, -(INT64_C(1) << 28),
				    INT64_C(1) << 28);
	return c;
}

/* The fraction bits for a factor x >= 0 (F, fu, kappa): as many as keep
 * x below 2^30, from lo to hi. */
static int factor_bits(double x, int lo, int hi)
{
	int b = hi;

	while (b > lo && !(times2(x, b) < 1073741824.0))
		b--;
	return b;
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
	double H = g->H, V = g->V, D = g->Y + g->H, lam, lamw, lamu;
	int n;

	/* Dn's and Nw's terms each scaled by their own largest (Nw's up to a
	 * power of two): where one sum's terms are all much smaller than the
	 * other's (a sky at the eye's plane, D ~ 0; H much smaller than V),
	 * its coefficients keep their bits. */
	lam = maxd(H * D + V * V, V * maxd(D, fabs(dy_max)));
	lamw = maxd(fabs(V * g->Y), H * maxd(D, fabs(dy_max)));
	lamu = maxd(V * sigma, fabs(dy_max));
	if (sphere) {
		lam = maxd(lam, V * V * sigma);
		lamw = maxd(lamw, H * V * sigma);
		lamu = maxd(lamu, D);
	}
	n = lamw > 0 ? (int)ceil(log2(lamw / lam)) : 0;
	if (times2(lam, n) < lamw) /* log2's rounding */
		n++;
	n = n < -60 ? -60 : n > 60 ? 60 : n;
	lamw = times2(lam, n);
	row->nw_shift = n;
	row->inv_sigma = (q30_t)fx_from_double(1 / sigma, 30, 0, INT32_MAX);
	row->a1 = coef((H * D + V * V) / lam);
	row->b1 = coef(V * g->Y / lamw);
	row->g1 = coef(V * sigma / lamu);
	if (sphere) {
		/* dY = D - V sigma t'_y, per pixel */
		row->a2_0 = coef(V * D / lam);
		row->a2_1 = coef(V * V * sigma / lam);
		row->b2_0 = coef(H * D / lamw);
		row->b2_1 = coef(H * V * sigma / lamw);
		row->g2_0 = coef(D / lamu);
		row->g2_1 = coef(V * sigma / lamu);
	} else {
		double dY = dy_max; /* one value for the whole row */

		row->a2_0 = coef(V * dY / lam);
		row->b2_0 = coef(H * dY / lamw);
		row->g2_0 = coef(dY / lamu);
		row->a2_1 = row->b2_1 = row->g2_1 = coef(0);
	}
	row->fu_f = g->F * g->L * lamu / lam;
	row->fu_bits = factor_bits(row->fu_f, 8, 24);
	row->fu = fx_from_double(row->fu_f, row->fu_bits, 0, (int64_t)1 << 30);
	row->kappa_bits = factor_bits(g->L * lamu / lam, 16, 46);
	row->kappa = fx_from_double(g->L * lamu / lam, row->kappa_bits, 0,
				    (int64_t)1 << 30);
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

/* x rounded half away from zero (as llround) and saturated to int16's
 * symmetric range: the rotations' format (~30 per row and wave, so no
 * libm call). */
static int16_t q16(double x)
{
	if (!(x < 32767))
		return 32767;
	if (!(x > -32767))
		return -32767;
	return (int16_t)(x < 0 ? -(int)(0.5 - x) : (int)(x + 0.5));
}

/*
 * The slope stage's rotations for one rectilinear row: for wave k, output
 * o (0: h_x, 1: h_y) and pixel j of a block, the pair
 *   ( round(ak_o cos(2 pi j dph) 2^f), round(-ak_o sin(2 pi j dph) 2^f) )
 * with ak_0 = A K cos a, ak_1 = A K sin a (each saturated to
 * +-FX_SLOPE_MAX like akc, aks) and f = slope_q - 14.  Returns the bounds
 * on |h_x|, |h_y| that the slope stage can produce from them: by
 * Cauchy-Schwarz each wave adds at most |(C, S)| |pair| with the Q14 table
 * pair |(C, S)| < 16385.
 */
static void row_rot(tables_row *row, tables *t, int16_t *rot, double *hx,
		    double *hy)
{
	double bound[2] = { 0, 0 };
	int f = t->slope_q - 14;

	row->rot = rot;
	for (int k = 0; k < t->nwaves; k++) {
		/* cos and sin of j dph (turns, modulo 1 as the phases are),
		 * by rotation: 16 steps of complex products lose < 1e-15 */
		double a = times2((double)row->dph[k], -32) * 2 * PI;
		double c1 = cos(a), s1 = sin(a), cs[TABLES_BLOCK][2];

		cs[0][0] = 1;
		cs[0][1] = 0;
		for (int j = 1; j < TABLES_BLOCK; j++) {
			cs[j][0] = cs[j - 1][0] * c1 - cs[j - 1][1] * s1;
			cs[j][1] = cs[j - 1][0] * s1 + cs[j - 1][1] * c1;
		}
		for (int o = 0; o < 2; o++) {
			double ak = o ? t->wk[k].sin_a : t->wk[k].cos_a, big = 0;

			ak *= t->wk[k].K * t->amp[k];
			if (ak > FX_SLOPE_MAX)
				ak = FX_SLOPE_MAX;
			if (ak < -FX_SLOPE_MAX)
				ak = -FX_SLOPE_MAX;
			ak = times2(ak, f);
			for (int j = 0; j < TABLES_BLOCK; j++) {
				int16_t *p = rot + ((k * 2 + o) * TABLES_BLOCK + j) * 2;

				p[0] = q16(ak * cs[j][0]);
				p[1] = q16(-ak * cs[j][1]);
				big = maxd(big, (double)p[0] * p[0] + (double)p[1] * p[1]);
			}
			bound[o] += sqrt(big) * 16385;
		}
	}
	*hx = times2(bound[0], -t->slope_q);
	*hy = times2(bound[1], -t->slope_q);
}

/*
 * The fast path's constants and admission for one rectilinear row, from
 * the exact (double) geometry and the slope bounds Hx, Hy of row_rot.
 * Metres, unnormalised: A1 = H D + V^2, A2 = V dY, B1 = V Y, B2 = H dY,
 * G1 = V sigma, G2 = dY, and the flat-water Dm = A1 U - A2 I (U = t'_y,
 * I = 1 / sigma).  Then Dn / Dn0 = d = al1 s_y - al2 s_z, and the screen
 * position is (nu, nw) / d with nu = G s_y + ga2 s_x, nw = be1 s_y + be2
 * s_z (pixels): the coefficients of tables_fast, scaled by 1 / Dm.
 *
 * Bounds, for every |h_x| <= Hx, |h_y| <= Hy and |T| <= Tm on the row
 * (triangle inequality on the fast path's formulas, s = s0 + ds with the
 * flat ray s0 = (T, U, I)):
 *   |P| <= Pm = Tm Hx + U Hy,  h2 <= H2 = Hx^2 + Hy^2
 *   |ds_x| <= Tm H2 + 2 (Pm + I) Hx
 *   |ds_y| <= U H2 + 2 (Pm + I) Hy
 *   |ds_z| <= I H2 + 2 Pm       (a dive's s_z := 0 moves it by less)
 *   |d - 1| <= delta = |al1| |ds_y| + |al2| |ds_z|
 * A fallback pixel (s_y <= 0) takes s0 itself: ds = 0.  The reach (how far
 * waves can move a sample), the smaller of two bounds per coordinate:
 * with nu0, nw0 the flat position,
 *   |nu / d - nu0| <= (|dnu| + |nu0| delta) / (1 - delta)
 * and the same for nw; and, since the position depends only on r = s_x /
 * s_y and z = s_z / s_y (for s_y >= U - |ds_y| > 0),
 *   u' = (G + ga2 r) / (al1 - al2 z),  w' = (be1 + be2 z) / (al1 - al2 z)
 *   |dr| <= (|ds_x| U + Tm |ds_y|) / ((U - |ds_y|) U), |dz| likewise,
 * and the mean value theorem with the partial derivatives bounded over
 * that box (al1 - al2 z0 = 1 / U).  The second bound is the tight one
 * near the shore, where al2, be2 and ga2 (all proportional to dY) vanish.
 * wave_reach is the length of the (u', w') bound.
 * Each bound carries an absolute slack of 2^-24 for the fixed-point
 * floors (every format keeps at least 29 bits, a pixel 12).
 */
/* The bounds of the note above that the reach takes. */
typedef struct reach_bounds {
	double U, I, Tm, dsx, dsy, dsz, al1, al2, be1, be2, ga2, Gm, delta;
} reach_bounds;

/* The reach of a row (the note above), for delta < 1. */
static double reach(const reach_bounds *b)
{
	double U = b->U, I = b->I, Tm = b->Tm, Gm = b->Gm, delta = b->delta;
	double dsx = b->dsx, dsy = b->dsy, dsz = b->dsz;
	double al1 = b->al1, al2 = b->al2, be1 = b->be1, be2 = b->be2,
	       ga2 = b->ga2;
	double nu0 = Gm * U + fabs(ga2) * Tm, nw0 = fabs(be1 * U + be2 * I);
	double du = (Gm * dsy + fabs(ga2) * dsx + nu0 * delta) / (1 - delta);
	double dw = (fabs(be1) * dsy + fabs(be2) * dsz + nw0 * delta) /
		    (1 - delta);

	if (U > dsy) {
		/* scale-free: the position depends on r = s_x / s_y and
		 * z = s_z / s_y only */
		double sym = (U - dsy) * U, dr, dz, den;

		dr = (dsx * U + Tm * dsy) / sym;
		dz = (dsz * U + I * dsy) / sym;
		den = 1 / U - fabs(al2) * dz;
		if (den > 0) {
			du = fmin(du, fabs(ga2) * dr / den +
					      (Gm + fabs(ga2) * (Tm / U + dr)) *
						      fabs(al2) * dz / (den * den));
			dw = fmin(dw, fabs(be2 * al1 + al2 * be1) * dz /
					      (den * den));
		}
	}
	return sqrt(du * du + dw * dw);
}

static void row_fast(tables_row *row, const tables *t, const scene_geom *g,
		     double sigma, double T0, double T1, double U, double I,
		     double Hx, double Hy)
{
	const double eps = times2(1, -24), lim = 65535;
	double H = g->H, V = g->V, D = g->Y + g->H, dY = D - V * U * sigma;
	double A1 = H * D + V * V, A2 = V * dY, B1 = V * g->Y, B2 = H * dY;
	double FL = g->F * g->L, Dm = A1 * U - A2 * I;
	double Tm, Pm, H2, dsx, dsy, dsz, al1, al2, delta, be1, be2, ga2;
	double Ga, Gb, Gm, m;
	tables_fast *f = &row->fast;
	int e;

	memset(f, 0, sizeof(*f));
	row->wave_reach = t->nwaves ? INFINITY : 0;
	if (!(U > 0) || !(Dm > 0))
		return;
	Hx = Hx < FX_SLOPE_MAX ? Hx : FX_SLOPE_MAX;
	Hy = Hy < FX_SLOPE_MAX ? Hy : FX_SLOPE_MAX;
	Tm = maxd(fabs(T0), fabs(T1)) + eps;
	Pm = Tm * Hx + U * Hy + eps;
	H2 = Hx * Hx + Hy * Hy + eps;
	dsx = Tm * H2 + 2 * (Pm + I) * Hx + eps;
	dsy = U * H2 + 2 * (Pm + I) * Hy + eps;
	dsz = I * H2 + 2 * Pm + eps;
	al1 = A1 / Dm;
	al2 = A2 / Dm;
	be1 = g->F * B1 / Dm;
	be2 = g->F * B2 / Dm;
	ga2 = FL * dY / Dm;
	Ga = FL * V * sigma * T0 / Dm;
	Gb = FL * V * sigma * T1 / Dm;
	Gm = maxd(fabs(Ga), fabs(Gb));
	delta = fabs(al1) * dsy + fabs(al2) * dsz + eps;
	if (t->nwaves && delta < 1) {
		const reach_bounds rb = { U,   I,   Tm,  dsx, dsy, dsz, al1,
					  al2, be1, be2, ga2, Gm,  delta };

		row->wave_reach = (float)reach(&rb);
		row->skip_waves = row->wave_reach < TABLES_SKIP_PX;
	}

	/* Admission: every Q29 quantity below 3.9 (fixed/kernels_c.c), the
	 * pixel-scaled ones in Q15 and the positions below 2^17 px. */
	if (!t->first_const || Hx > 0.5 || Hy > 0.5 || 1 + H2 > 3.9 ||
	    2 * (Pm + I) > 3.9 || Tm + dsx > 3.9 || U + dsy > 3.9 ||
	    I + dsz > 3.9)
		return;
	if (fabs(be1) > lim || fabs(be2) > lim || fabs(ga2) > lim || Gm > lim)
		return;
	if (Gm * (U + dsy) + fabs(ga2) * (Tm + dsx) > 131072 ||
	    fabs(be1) * (U + dsy) + fabs(be2) * (I + dsz) > 131072)
		return;
	m = maxd(fabs(al1), fabs(al2));
	e = (int)floor(log2(2147483000.0 / m));
	if (e > 33)
		e = 33;
	if (e < 1)
		return;
	/* The rounding of al1, al2 (half a unit of Q(e)) times |s| < 4
	 * moves d by 2^(2-e) and a position p by p 2^(2-e) / (1 - delta):
	 * where the row's d cancels (al1 or al2 much larger than 1) that is
	 * no longer below 2^-12 px, and the exact path, whose coefficients
	 * each keep their own bits, takes the row. */
	delta += times2(4, -e);
	if (!(delta < 0.5) ||
	    maxd(Gm * (U + dsy) + fabs(ga2) * (Tm + dsx),
		 fabs(be1) * (U + dsy) + fabs(be2) * (I + dsz)) *
			    times2(8, -e) > times2(1, -12))
		return;
	/* Newton steps for a relative error (delta^(2^(n+1))) of 2^-10 px
	 * at the screen's edge (half its larger side, the virtual rows
	 * above it included); a position farther out stays off the screen
	 * by more than the error.  A third step admits a delta up to about
	 * 0.45 (two reach 0.2 at 800 px): waves of a few tenths of slope,
	 * or a near shore, whose rows the exact path would take at many
	 * times the cost. */
	m = times2(1, -10) / (maxd(g->W, g->S + 2.0 * t->above) / 2 + 2);
	f->newton = pow(delta, 4) <= m ? 1 : pow(delta, 8) <= m ? 2 :
		    pow(delta, 16) <= m ? 3 : 0;
	/* s_y >= U - |ds_y| and s_z >= I - |ds_z| */
	f->fallback = !(U - dsy > 0);
	f->dive = !(I - dsz > 0);
	f->kd = e - 1;
	f->al1 = (int32_t)fx_from_double(al1, e, -INT32_MAX, INT32_MAX);
	f->al2 = (int32_t)fx_from_double(-al2, e, -INT32_MAX, INT32_MAX);
	f->be1 = (int32_t)fx_from_double(be1, 15, -INT32_MAX, INT32_MAX);
	f->be2 = (int32_t)fx_from_double(be2, 15, -INT32_MAX, INT32_MAX);
	f->ga2 = (int32_t)fx_from_double(ga2, 15, -INT32_MAX, INT32_MAX);
	f->g0 = fx_from_double(Ga, 31, -INT64_MAX, INT64_MAX);
	f->dg = fx_from_double(g->W > 1 ? (Gb - Ga) / (g->W - 1) : 0, 31,
			       -INT64_MAX, INT64_MAX);
}

/*
 * The raw slopes' format: sums over the waves of (Q14 cosine) x (int16
 * rotation), Q(f + 14), with the largest f that keeps every rotation
 * entry within int16 (|ak| 2^f <= 32767 for the sum of |A K| of either
 * component).  Every partial sum of the stage is then below 2^29.
 */
int tables_slope_q(int nwaves, const double *amp, const scene_wave_k *wk)
{
	double sx = 0, sy = 0, m;
	int f;

	for (int k = 0; k < nwaves; k++) {
		double ak = amp[k] * wk[k].K;

		sx += fmin(fabs(ak * wk[k].cos_a), FX_SLOPE_MAX);
		sy += fmin(fabs(ak * wk[k].sin_a), FX_SLOPE_MAX);
	}
	m = maxd(sx, sy);
	f = m > 0 ? (int)floor(log2(32767 / m)) : 30;
	return (f < 0 ? 0 : f > 30 ? 30 : f) + 14;
}

static int build_rect_rows(tables *t, const scene_geom *g)
{
	int R = t->shore_row;
	size_t per_row = (size_t)t->nwaves * 2 * TABLES_BLOCK * 2;

	t->nrows = g->S - R;
	t->rows = calloc((size_t)t->nrows, sizeof(*t->rows));
	if (!t->rows)
		return -1;
	if (per_row) {
		t->rot = malloc((size_t)t->nrows * per_row * sizeof(*t->rot));
		if (!t->rot)
			return -1;
	}
	for (int j = R; j < g->S; j++) {
		tables_row *row = &t->rows[j - R];
		double tx0, tx1, ty, sigma, ndz, dtx, hx, hy;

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
		hx = hy = 0;
		if (per_row)
			row_rot(row, t, t->rot + (size_t)(j - R) * per_row, &hx,
				&hy);
		row_fast(row, t, g, sigma, tx0 / sigma, tx1 / sigma, ty / sigma,
			 1 / sigma, hx, hy);
	}
	return 0;
}

static int build_sphere_rows(tables *t, const scene_geom *g)
{
	tables_sphere_line ln;
	double *tx = malloc(2 * (size_t)g->W * sizeof(*tx)), *ty = tx + g->W;
	int jmin = g->S, rc = -1;
	size_t n = 0;

	if (!tx)
		return -1;
	/* first_row[] is clamped to >= 1 for sampling; rows need the true
	 * minimum, 0 where row 0 has water */
	for (int i = 0; i < g->W; i++)
		if (t->first_row[i] < jmin)
			jmin = t->first_row[i];
	if (jmin == 1) {
		tables_sphere_scan(g, 0, tx, ty, &ln);
		jmin = ln.last > ln.first ? 0 : 1;
	}
	t->nrows = g->S - jmin;
	if (t->nrows <= 0)
		goto free_scratch;
	t->rows = calloc((size_t)t->nrows, sizeof(*t->rows));
	t->pix = calloc((size_t)t->nrows * (size_t)g->W, sizeof(*t->pix));
	t->sr = calloc((size_t)t->nrows * (size_t)g->W, sizeof(*t->sr));
	if (!t->rows || !t->pix || !t->sr)
		goto free_scratch;
	tables_sphere_waves(t);
	for (int j = jmin; j < g->S; j++) {
		tables_row *row = &t->rows[j - jmin];

		tables_sphere_scan(g, j, tx, ty, &ln);
		row->j = j;
		row->pix = n;
		row->first = ln.first;
		row->last = ln.last;
		if (ln.last <= ln.first)
			continue;
		tables_sphere_pix(&ln, tx, ty, t->pix + n);
		row_coefficients(row, g, ln.sigma, ln.dy_max, 1);
		row_waves(row, t, g, ln.sigma, 0, 0, 0);
		row->wave_reach = t->nwaves ? INFINITY : 0;
		tables_sphere_fast(t, row, t->pix + n, t->sr + n);
		n += (size_t)(ln.last - ln.first);
	}
	t->npix = n;
	rc = 0;
free_scratch:
	free(tx);
	return rc;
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
	for (int i = 0, r = 0; i < g->W; i++) {
		if (!i || !above_tops_shared(g))
			r = scene_first_water_row(g, i);
		if (r > t->sky_rows)
			t->sky_rows = r;
		t->first_row[i] = (int16_t)(r < 1 ? 1 : r);
	}
	if (t->sky_rows < 1)
		t->sky_rows = 1;
	t->above = above_rows(sc->above, t->sky_rows);
	t->f_q8 = fx_from_double(g->F, 8, 0, (int64_t)1 << 40);
	t->f = g->F;
	t->f_bits = factor_bits(g->F, 8, 24);
	t->f_q = fx_from_double(g->F, t->f_bits, 0, (int64_t)1 << 30);
	t->fturn_q8 = fx_from_double(g->F * 2 * PI, 8, 0, (int64_t)1 << 40);

	t->first_const = t->first_row[0];
	for (int i = 1; i < g->W; i++)
		if (t->first_row[i] != t->first_const)
			t->first_const = 0;

	t->nwaves = sc->nwaves;
	for (int k = 0; k < sc->nwaves; k++) {
		double ak = sc->waves[k].amplitude;

		scene_wave_derive(&sc->waves[k], &t->wk[k]);
		t->amp[k] = ak;
		ak *= t->wk[k].K;
		t->akc[k] = (q24_t)fx_from_double(ak * t->wk[k].cos_a, 24,
						  -FX_SLOPE_MAX * FX_ONE24,
						  FX_SLOPE_MAX * FX_ONE24);
		t->aks[k] = (q24_t)fx_from_double(ak * t->wk[k].sin_a, 24,
						  -FX_SLOPE_MAX * FX_ONE24,
						  FX_SLOPE_MAX * FX_ONE24);
	}

	t->slope_q = tables_slope_q(t->nwaves, t->amp, t->wk);
	if ((g->projection == SCENE_RECTILINEAR ? build_rect_rows(t, g)
						: build_sphere_rows(t, g)) < 0)
		goto free_tables;
	t->bytes = sizeof(*t) + (size_t)t->nrows * sizeof(*t->rows) +
		   (t->rot ? (size_t)t->nrows * (size_t)t->nwaves * 2 *
				     TABLES_BLOCK * 2 * sizeof(*t->rot)
			   : 0) +
		   t->npix * (sizeof(*t->pix) + (t->sr ? sizeof(*t->sr) : 0)) +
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
	free(t->rot);
	free(t->pix);
	free(t->sr);
	free(t->calm);
	free(t->calm_off);
	free(t);
}
