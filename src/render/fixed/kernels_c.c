/*
 * kernels_c.c - the fixed renderer's portable kernels: the definition of
 * the fast path and of the reflectance, which every SIMD kernel
 * reproduces bit for bit.
 *
 * The fast path (rows that tables.c admits, tables_fast) does everything
 * in int32 lanes, every product a 32 x 32 -> 64-bit one shifted back by at
 * most 32 (AVX2's vpmuldq + vpsrlq in 64-bit lanes, NEON's smull +
 * shrn), so that the C below, AVX2, AVX-512 and NEON give the same bits.
 * Per pixel, T = t'_x (Q30, (tx0 + i dtx) >> 16), U = t'_y, I = 1/sigma
 * (Q30), h from the raw slopes (Q30; |h| <= 1/2 on fast rows):
 *
 *   P2 = (T hx + U hy) >> 30          Q29, 2P       |2P| < 3.8
 *   h2 = (hx^2 + hy^2) >> 31          Q29           h2 < 0.5
 *   M  = 1 + h2                       Q29           M < 1.5
 *   Bn = -(P2 + I)                    Q29, -2(P+I)  |Bn| < 3.9
 *   sx = (M T + Bn hx) >> 30          Q29           |s| < 3.9
 *   sy = (M U + Bn hy) >> 30
 *   sz = ((1 - h2) I >> 30) + P2
 *   s_y <= 0 (fallback): s = (T, U, I) / 2, the flat ray
 *   s_z < 0 (dive): s_z = 0
 *   d  = (al1 sy + al2 sz) >> kd      Q30           |d - 1| <= delta
 *   nw = (be1 sy + be2 sz) >> 32      Q12 px        < 2^17 px
 *   nu = (G sy + ga2 sx) >> 32        Q12 px        < 2^17 px
 *   x  = 2 - d, then newton times x = x (2 - d x)   Q30, ~ 1/d < 2
 *   u' = nu x >> 30, w' = nw x >> 30  Q12 px        < 2^18 px
 *   i' = (u' + 2^11 W) >> 12, j' = (2^11 S - w') >> 12, clamped
 *
 * The bounds in the right column are tables.c's admission conditions
 * (row_fast), so no product exceeds 2^62, no sum 2^63 and no result
 * int32 (2 - d and 2 - d x are below 2^31 although 2 is not: SIMD lanes
 * compute them as uint32 differences from 2^31, C in int64).  d > 0 on
 * an admitted row: v.f <= 0 cannot happen there.
 * Error: x has relative error delta^(2^(newton+1)), newton (1 to 3)
 * chosen so that this moves no position on the screen by more than
 * 2^-10 px (tables.c; x approaches 1/d from below, so delta < 1/2 keeps
 * it under 2); each shift floors (a few units of 2^-29 in s, 2^-12 px
 * in the position), the Q15 coefficients add < 2^-14 px and the Q(kd + 1)
 * ones, al1 and al2, at most 2^-12 px (tables.c admits no row where they
 * could move more): about 1e-3 px in all.
 */
#include "render/fixed/kernels.h"

/* One pixel by the fast path: the normative arithmetic that the SIMD
 * kernels reproduce bit for bit.  hx, hy are Q30 already (the slope stage
 * shifted them, hq30). */
static inline __attribute__((always_inline)) uint32_t
fast_pixel(const fastrow *f, int x, int32_t hx, int32_t hy, int newton,
	   fastcount *n)
{
	int32_t T = (int32_t)((f->tx + x * f->dtx) >> 16);
	int32_t G = (int32_t)((f->g + x * f->dg) >> 16);
	int32_t P2 = (int32_t)(((int64_t)T * hx + (int64_t)f->U * hy) >> 30);
	int32_t h2 = (int32_t)(((int64_t)hx * hx + (int64_t)hy * hy) >> 31);
	int32_t M = (1 << 29) + h2, Bn = -f->I - P2;
	int32_t sx = (int32_t)(((int64_t)M * T + (int64_t)Bn * hx) >> 30);
	int32_t sy = (int32_t)(((int64_t)M * f->U + (int64_t)Bn * hy) >> 30);
	int32_t sz = (int32_t)(((int64_t)((1 << 30) - M) * f->I) >> 30) + P2;
	int32_t d, nu, nw, xr, u, w, ii, jj, ic, jc;

	if (sy <= 0) {
		sx = T >> 1;
		sy = f->U29;
		sz = f->I29;
		n->fallback++;
	}
	if (sz < 0) {
		sz = 0;
		n->dive++;
	}
	d = (int32_t)(((int64_t)f->al1 * sy + (int64_t)f->al2 * sz) >> f->kd);
	nw = (int32_t)(((int64_t)f->be1 * sy + (int64_t)f->be2 * sz) >> 32);
	nu = (int32_t)(((int64_t)G * sy + (int64_t)f->ga2 * sx) >> 32);
	xr = (int32_t)(((int64_t)1 << 31) - d);
	for (int k = 0; k < newton; k++) {
		int32_t y = (int32_t)(((int64_t)d * xr) >> 30);

		xr = (int32_t)(((int64_t)xr * (((int64_t)1 << 31) - y)) >> 30);
	}
	u = (int32_t)(((int64_t)nu * xr) >> 30);
	w = (int32_t)(((int64_t)nw * xr) >> 30);
	ii = (u + (f->W << 11)) >> 12;
	jj = ((f->S << 11) - w) >> 12;
	ic = ii < 0 ? 0 : ii > f->W - 1 ? f->W - 1 : ii;
	jc = jj < 0 ? 0 : jj > f->R - 1 ? f->R - 1 : jj;
	n->clamped += (uint64_t)(ic != ii || jc != jj);
	return (uint32_t)jc * (uint32_t)f->W + (uint32_t)ic;
}

void rfixed_fast_tail(const fastrow *f, int x0, int n, const int32_t *hx,
		      const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	if (f->newton == 1)
		for (int x = x0; x < n; x++)
			idx[x] = fast_pixel(f, x, hx[x], hy[x], 1, cnt);
	else if (f->newton == 2)
		for (int x = x0; x < n; x++)
			idx[x] = fast_pixel(f, x, hx[x], hy[x], 2, cnt);
	else
		for (int x = x0; x < n; x++)
			idx[x] = fast_pixel(f, x, hx[x], hy[x], 3, cnt);
}

int rfixed_fast_c(const fastrow *f, int n, const int32_t *hx,
		  const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	rfixed_fast_tail(f, 0, n, hx, hy, idx, cnt);
	return n;
}

/* fzrow's conversion in two cases, each equal to its formula: for
 * q >= 24 the first clamp changes at most INT32_MIN, which the second
 * clamp maps to -FZ_LIM either way; for q < 24 the second is a no-op. */
static inline int32_t fz_slope(const fzrow *f, int32_t raw, const int low_q)
{
	int32_t v;

	if (low_q) {
		v = raw < -f->pre ? -f->pre : raw > f->pre ? f->pre : raw;
		return v * (1 << f->ls);
	}
	v = raw >> f->rs;
	return v < -FZ_LIM ? -FZ_LIM : v > FZ_LIM ? FZ_LIM : v;
}

static inline __attribute__((always_inline)) void
fresnel_c_n(const fzrow *f, int x, int n, const int32_t *hx, const int32_t *hy,
	    uint16_t *refl, const int low_q)
{
	int64_t tx = f->tx46 + (int64_t)x * f->dtx;

	for (; x < n; x++, tx += f->dtx)
		refl[x] = fresnel_px((q30_t)(tx >> 16), f->ty, f->is,
				  fz_slope(f, hx[x], low_q),
				  fz_slope(f, hy[x], low_q));
}

void rfixed_fresnel_tail(const fzrow *f, int x, int n, const int32_t *hx,
			 const int32_t *hy, uint16_t *refl)
{
	if (f->ls)
		fresnel_c_n(f, x, n, hx, hy, refl, 1);
	else
		fresnel_c_n(f, x, n, hx, hy, refl, 0);
}

int rfixed_fresnel_c(const fzrow *f, int n, const int32_t *hx,
		     const int32_t *hy, uint16_t *refl)
{
	rfixed_fresnel_tail(f, 0, n, hx, hy, refl);
	return n;
}

/* ------------------------------------------------------------------ */
/* The sphere's fast path (tables_sphere.c derives the bounds).         */

void rfixed_sphere_slopes_tail(const sfslopes *s, int x0, int n, int32_t *hx,
			       int32_t *hy)
{
	for (int x = x0; x < n; x++) {
		const tables_pix *p = &s->pix[x];
		int32_t rx = 0, ry = 0;

		for (int k = 0; k < s->nwaves; k++) {
			uint32_t ph = s->base[k] +
				      4 * (s->xhi[k] * (uint32_t)p->tx +
					   s->yhi[k] * (uint32_t)p->ty) +
				      (uint32_t)(((int64_t)s->xlo[k] * p->tx +
						  (int64_t)s->ylo[k] * p->ty) >> 30);
			int32_t c = fx_cossin_c(
				fx_cossin_table[fx_cos_index(ph, s->bits)]);

			rx += c * s->akx[k];
			ry += c * s->aky[k];
		}
		hx[x] = rx >> s->hs;
		hy[x] = ry >> s->hs;
	}
}

int rfixed_sphere_slopes_c(const sfslopes *s, int n, int32_t *hx, int32_t *hy)
{
	rfixed_sphere_slopes_tail(s, 0, n, hx, hy);
	return n;
}

/*
 * One sphere pixel by the fast path, the normative arithmetic: the
 * reflection of fast_pixel above (Q29 ray s from Q30 T, U, I, h; a dive,
 * s_z < 0, takes s_z = 0; a fallback cannot happen on an admitted row),
 * then
 *   qz = (s_z U) >> 30, qx = (s_x U) >> 30, qt = (s_y T) >> 30    Q29
 *   Dn  = (s_y a1 + s_z a20 + qz a21) >> 30    units of tables_sfast
 *   Nw' = (s_y b1 + s_z b20 + qz b21) >> 30    (< 2^31: tables_sphere.c)
 *   Nu' = (qt g1 + s_x g20 + qx g21) >> 30
 *   d = (Dn r) >> kr                  Q30, |d - 1| < 1/2
 *   x0 = (Nu' r) >> (kr + 6), y0 = (Nw' r) >> (kr + 6)     Q24, < 12
 *   xr = 2 - d, then newton times xr = xr (2 - d xr)       Q30, ~ 1/d
 *   X = (x0 xr) >> 30, Y = (y0 xr) >> 30   Q24, |X|, |Y| < 7.5 + rounding
 *   s2 = (X^2 + Y^2) >> 24                 Q24, < 63.5
 *   g = atanr(s2), the table interpolated in 2^18 steps   Q30
 *   u = (((X g) >> 30) F) >> 24, w likewise               Q8 px, < 2^31
 *   i' = (u + 128 W) >> 8, j' = (128 S - w) >> 8, clamped as exact.c's
 * Every product is 32 x 32 -> 64 bits, every shift at most 32.
 */
static inline __attribute__((always_inline)) uint32_t
sf_pixel(const sfrow *f, int x, int32_t hx, int32_t hy, int newton,
	 fastcount *cnt)
{
	int32_t T = f->pix[x].tx, U = f->pix[x].ty, I = f->I, r = f->r[x];
	int32_t P2, h2, M, Bn, sx, sy, sz, qz, qx, qt, dn, nw, nu, d, x0, y0;
	int32_t xr, X, Y, s2, g, u, w, ii, jj, ic, jc, top;
	uint32_t k;

	if (!r)
		return ENGINE_SKY;
	P2 = (int32_t)(((int64_t)T * hx + (int64_t)U * hy) >> 30);
	h2 = (int32_t)(((int64_t)hx * hx + (int64_t)hy * hy) >> 31);
	M = (1 << 29) + h2;
	Bn = -I - P2;
	sx = (int32_t)(((int64_t)M * T + (int64_t)Bn * hx) >> 30);
	sy = (int32_t)(((int64_t)M * U + (int64_t)Bn * hy) >> 30);
	sz = (int32_t)(((int64_t)((1 << 30) - M) * I) >> 30) + P2;
	if (sz < 0) {
		sz = 0; /* a dive */
		cnt->dive++;
	}
	qz = (int32_t)(((int64_t)sz * U) >> 30);
	qx = (int32_t)(((int64_t)sx * U) >> 30);
	qt = (int32_t)(((int64_t)sy * T) >> 30);
	dn = (int32_t)(((int64_t)sy * f->a1 + (int64_t)sz * f->a20 +
			(int64_t)qz * f->a21) >> 30);
	nw = (int32_t)(((int64_t)sy * f->b1 + (int64_t)sz * f->b20 +
			(int64_t)qz * f->b21) >> 30);
	nu = (int32_t)(((int64_t)qt * f->g1 + (int64_t)sx * f->g20 +
			(int64_t)qx * f->g21) >> 30);
	d = (int32_t)(((int64_t)dn * r) >> f->kr);
	x0 = (int32_t)(((int64_t)nu * r) >> (f->kr + 6));
	y0 = (int32_t)(((int64_t)nw * r) >> (f->kr + 6));
	xr = (int32_t)(((int64_t)1 << 31) - d);
	for (int n = 0; n < newton; n++) {
		int32_t y = (int32_t)(((int64_t)d * xr) >> 30);

		xr = (int32_t)(((int64_t)xr * (((int64_t)1 << 31) - y)) >> 30);
	}
	X = (int32_t)(((int64_t)x0 * xr) >> 30);
	Y = (int32_t)(((int64_t)y0 * xr) >> 30);
	s2 = (int32_t)(((int64_t)X * X + (int64_t)Y * Y) >> 24);
	k = (uint32_t)s2 >> 18;
	g = fx_atanr_table[k] +
	    (int32_t)(((int64_t)(fx_atanr_table[k + 1] - fx_atanr_table[k]) *
		       (s2 & ((1 << 18) - 1))) >> 18);
	u = (int32_t)(((int64_t)(int32_t)(((int64_t)X * g) >> 30) * f->f8) >> 24);
	w = (int32_t)(((int64_t)(int32_t)(((int64_t)Y * g) >> 30) * f->f8) >> 24);
	ii = (u + f->W * 128) >> 8;
	jj = (f->S * 128 - w) >> 8;
	ic = ii < 0 ? 0 : ii > f->W - 1 ? f->W - 1 : ii;
	top = f->top[ic];
	jc = jj < -f->above ? -f->above : jj > top - 1 ? top - 1 : jj;
	cnt->clamped += (uint64_t)(ic != ii || jc != jj);
	return (uint32_t)(jc + f->above) * (uint32_t)f->W + (uint32_t)ic;
}

void rfixed_sphere_fast_tail(const sfrow *f, int x0, int n, const int32_t *hx,
			     const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	if (f->newton == 1)
		for (int x = x0; x < n; x++)
			idx[x] = sf_pixel(f, x, hx[x], hy[x], 1, cnt);
	else
		for (int x = x0; x < n; x++)
			idx[x] = sf_pixel(f, x, hx[x], hy[x], 2, cnt);
}

int rfixed_sphere_fast_c(const sfrow *f, int n, const int32_t *hx,
			 const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	rfixed_sphere_fast_tail(f, 0, n, hx, hy, idx, cnt);
	return n;
}
