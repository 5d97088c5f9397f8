/*
 * exact.c - the fixed renderer's exact path, for the rows that the fast
 * paths do not admit (rectilinear and sphere), and everywhere under
 * RFIXED_EXACT: docs/model.md §5 per pixel in 64-bit integers with any slope up
 * to FX_SLOPE_MAX.
 *
 *   reflect  P  = t'_x h_x + t'_y h_y,  B = P + 1/sigma,  h2 = |h|^2
 *            s'_x = (1 + h2) t'_x - 2 B h_x
 *            s'_y = (1 + h2) t'_y - 2 B h_y
 *            s'_z = (1 - h2) / sigma + 2 P                      Q24
 *            which is s = |m|^2 q - 2 (q.m) m divided by V sigma
 *            (tables.c); bounds with |h| <= 4, |t'| <= 1: |s'| <= 105.
 *   project  Dn = s'_y a1 - s'_z a2,  Nw = s'_y b1 + s'_z b2,
 *            Nu = s'_y t'_x g1 + s'_x g2                        Q52
 *            each term (s m) >> e (tables_coef) below 2^60, floored
 *            to 2^-52 of its sum's scale, so a coefficient much smaller
 *            than its sum's largest still weighs with 27 bits; Nw is in
 *            lambda_w = lambda 2^nw_shift.  Dn is normalised to
 *            [2^23, 2^24), the same shift on Nu and that less nw_shift
 *            on Nw keep the ratios in lambda's unit, and 2^47 / Dn
 *            comes from a reciprocal table and one Newton step (relative
 *            error < 2^-23, no division); two products give the ratios
 *            Nu / Dn and Nw / Dn in Q24, saturated at 256 (far off
 *            screen).  u' = fu Nu / Dn, w' = F Nw / Dn, in Q8 pixels,
 *            fu and F with 8 to 24 fraction bits (tables.h).
 *   sample   i' = floor(u' + W/2), j' = floor(S/2 - w'), clamped.
 *
 * Its error (docs/accuracy.md): the cosine table dominates, ~2 F |A K|
 * 2e-4 px; the ratios keep 23 bits, 1e-4 px at u' = 2000.
 *
 * Rectilinear chunks.  The C loop below (exact_range) is the definition;
 * a kernel set's exact kernel (kernels.h, exrow) reproduces it bit for
 * bit in 64-bit lanes, and leaves to it the pixels whose ray falls back
 * or whose ratio saturates (under one in a hundred on the rows below a
 * close eye, whose Dn cancels; most pixels where slopes saturate).
 * Only AVX-512 has one, whose lanes have the 64-bit arithmetic shifts,
 * leading-zero counts, min, max and unsigned compares that the C takes
 * for granted: AVX2 builds each from a few instructions, which leaves
 * four lanes nothing over the scalar loop, and NEON has two 64-bit lanes
 * without a leading-zero count or a gather (on armhf without 64-bit
 * compares either), against a scalar loop in 64-bit registers on
 * aarch64.  The rows that waves of slopes of a few tenths sent here take
 * the fast path instead (a third Newton step, tables.c), on every
 * instruction set.
 */
#include "render/fixed/kernels.h"

enum { K_WATER, K_DIVE, K_ABOVE, K_FALLBACK };

/* The ray's coefficients for one pixel (per row in rectilinear), each
 * m 2^-(28 + e) as in tables_coef with |m| <= 2^29. */
typedef struct coefs {
	int64_t a1, b1, a2, b2, g1, g2;
	int ea1, eb1, ea2, eb2, eg1, eg2;
} coefs;

/* c0 - c1 t'_y at the exponent of the larger of c0 and c1: |m| <= 2^29,
 * floored to 2^-27 of the larger, the size of t'_y's own rounding
 * (2^-31) times the larger's factor in it, give or take 16. */
static inline int64_t coef_line(tables_coef c0, tables_coef c1, q30_t ty,
				int *e)
{
	int64_t p = ((int64_t)c1.m * ty) >> 30;

	if (!c1.m) {
		*e = c0.e;
		return c0.m;
	}
	if (!c0.m) {
		*e = c1.e;
		return -p;
	}
	*e = c0.e < c1.e ? c0.e : c1.e;
	return ((int64_t)c0.m >> (c0.e - *e)) - (p >> (c1.e - *e));
}

static inline void pixel_coefs(const tables_row *row, q30_t ty, coefs *c)
{
	c->a1 = row->a1.m;
	c->ea1 = row->a1.e;
	c->b1 = row->b1.m;
	c->eb1 = row->b1.e;
	c->g1 = row->g1.m;
	c->eg1 = row->g1.e;
	c->a2 = coef_line(row->a2_0, row->a2_1, ty, &c->ea2);
	c->b2 = coef_line(row->b2_0, row->b2_1, ty, &c->eb2);
	c->g2 = coef_line(row->g2_0, row->g2_1, ty, &c->eg2);
}

/* A Q24 ray component times a coefficient, Q52 of its sum's scale. */
static inline int64_t cmul(int64_t s, int64_t m, int e)
{
	return (s * m) >> e;
}

/* x >> n for any n >= 0 (0 or -1 from 64 on). */
static inline int64_t shr_any(int64_t x, int n)
{
	return x >> (n < 63 ? n : 63);
}

static inline int64_t sat_slope(int64_t h)
{
	return fx_clamp64(h, -FX_SLOPE_MAX * FX_ONE24, FX_SLOPE_MAX * FX_ONE24);
}

/* x << l, or +-2^b when that would leave |x| < 2^b (l < 64, b < 63). */
static inline int64_t shl_sat(int64_t x, int l, int b)
{
	int64_t lim = (int64_t)1 << (b - (l > b ? b : l));

	if (l > b || x >= lim || x <= -lim)
		return x > 0 ? ((int64_t)1 << b) : x < 0 ? -((int64_t)1 << b) : 0;
	return x * ((int64_t)1 << l);
}

/*
 * 2^47 / x for x in [2^23, 2^24), without a division: the table's
 * reciprocal of the interval's midpoint (relative error below 2^-12), and
 * one Newton step r (1 + e) with e = 1 - x r (error e^2 < 2^-24, plus the
 * floors, below 2^-23 in all).  The result is in (2^23, 2^24].
 */
static inline int64_t recip47(int64_t x)
{
	int64_t r = fx_recip_table[(x >> (23 - FX_RECIP_BITS)) &
				   (FX_RECIP_SIZE - 1)]; /* ~2^55 / x, Q32 */
	int64_t e = ((int64_t)1 << 55) - x * r;        /* |e| < 2^44 */

	r += (r * (e >> 23)) >> 32;
	return r >> 8;
}

/* The shift that brings x > 0 to [2^23, 2^24) (right if positive). */
static inline int norm24(uint64_t x)
{
	return 63 - __builtin_clzll(x) - 23;
}

/*
 * Nu / Dn and Nw 2^ws / Dn in Q24 for Dn > 0, saturated to about
 * +-2^(b - 23) (b = 31: 256, at least 128; b = 42: 2^19, at least 2^18,
 * with 4 bits fewer of the reciprocal).  Returns 1 if either saturated.
 */
static inline __attribute__((always_inline)) int
ratios_b(int64_t dn, int64_t nu, int64_t nw, int ws, int64_t *ru,
	 int64_t *rw, int b)
{
	const int64_t lim = (int64_t)1 << b;
	int e = norm24((uint64_t)dn), sat = 0, k;
	int64_t inv;

	if (e >= 0) {
		dn >>= e;
		nu >>= e;
	} else {
		dn <<= -e;
		nu = shl_sat(nu, -e, b);
	}
	if (e - ws >= 0)
		nw = shr_any(nw, e - ws);
	else
		nw = shl_sat(nw, ws - e, b);
	if (nu >= lim || nu <= -lim) {
		nu = nu > 0 ? lim : -lim;
		sat = 1;
	}
	if (nw >= lim || nw <= -lim) {
		nw = nw > 0 ? lim : -lim;
		sat = 1;
	}
	/* dn in [2^23, 2^24): inv in (2^23, 2^24], shifted so that the
	 * products stay below 2^62 */
	k = b > 38 ? b - 38 : 0;
	inv = recip47(dn) >> k;
	*ru = (nu * inv) >> (23 - k);
	*rw = (nw * inv) >> (23 - k);
	return sat;
}

static inline __attribute__((always_inline)) int
ratios(int64_t dn, int64_t nu, int64_t nw, int ws, int64_t *ru, int64_t *rw)
{
	return ratios_b(dn, nu, nw, ws, ru, rw, 31);
}

/* n / d in Q24 for 0 <= n <= d, d > 0, by the reciprocal. */
static inline int64_t ratio_q24(uint64_t n, uint64_t d)
{
	int e = norm24(d);

	if (e >= 0) {
		d >>= e;
		n >>= e;
	} else {
		d <<= -e;
		n <<= -e;
	}
	/* n <= d < 2^24 and 2^47 / d <= 2^24: the product is below 2^48 */
	return (int64_t)(n * (uint64_t)recip47((int64_t)d)) >> 23;
}

static inline turn32_t atan_ratio(uint64_t n, uint64_t d)
{
	/* 0 <= n <= d, d > 0: atan(n / d) in turns, interpolated */
	int64_t tq, frac;
	uint32_t idx;

	if (!d)
		return 0;
	tq = ratio_q24(n, d); /* Q24, <= 2^24 (plus rounding) */
	idx = (uint32_t)(tq >> (24 - FX_ATAN_BITS));
	frac = tq & ((1 << (24 - FX_ATAN_BITS)) - 1);
	if (idx >= FX_ATAN_SIZE)
		return fx_atan_table[FX_ATAN_SIZE];
	return fx_atan_table[idx] +
	       (turn32_t)(((int64_t)(fx_atan_table[idx + 1] -
				     fx_atan_table[idx]) *
			   frac) >>
			  (24 - FX_ATAN_BITS));
}

/* atan2(y, x) in turns for y >= 0: [0, 1/2]. */
static turn32_t fx_atan2(uint64_t y, int64_t x)
{
	uint64_t ax = x < 0 ? (uint64_t)-x : (uint64_t)x;
	turn32_t a;

	if (!y && !ax)
		return 0;
	if (y <= ax)
		a = atan_ratio(y, ax);
	else
		a = ((turn32_t)1 << 30) - atan_ratio(ax, y);
	return x < 0 ? ((turn32_t)1 << 31) - a : a;
}

static uint64_t fx_isqrt64(uint64_t x)
{
	uint64_t r = 0, b = (uint64_t)1 << 62;

	while (b > x)
		b >>= 2;
	while (b) {
		if (x >= r + b) {
			x -= r + b;
			r = (r >> 1) + b;
		} else {
			r >>= 1;
		}
		b >>= 2;
	}
	return r;
}

static inline int64_t iabs64(int64_t x)
{
	return x < 0 ? -x : x;
}

/* How far x (>= 0) must shift right to be below 2^bits. */
static inline int bits_over(int64_t x, int bits)
{
	int n = x ? 64 - __builtin_clzll((unsigned long long)x) : 0;

	return n > bits ? n - bits : 0;
}

/*
 * The sphere's angles for the homogeneous direction (kappa Nu, Dn,
 * Nw 2^nw_shift), any Dn: theta = atan2(e, Dn), e = |(kappa Nu, Nw)|,
 * rho = F theta.  The slow path: an integer square root and reciprocals.
 */
static void sphere_slow(const tables *t, const tables_row *row, int64_t dn,
			int64_t nu, int64_t nw, int64_t *u, int64_t *w)
{
	int64_t vr, rho, cu, cw;
	uint64_t e;
	turn32_t th;
	int sh;

	/* Nw to lambda's unit, by shifting right whichever is smaller; the
	 * larger keeps its bits, and the direction is all that counts. */
	if (row->nw_shift > 0) {
		dn = shr_any(dn, row->nw_shift);
		nu = shr_any(nu, row->nw_shift);
	} else {
		nw = shr_any(nw, -row->nw_shift);
	}
	/* Common shifts keep the direction: first below 2^31 so that kappa
	 * (< 2^30) can multiply Nu, then all three below 2^30 so that the
	 * squares add without overflow. */
	sh = bits_over(iabs64(dn) | iabs64(nu) | iabs64(nw), 31);
	dn >>= sh;
	nu >>= sh;
	nw >>= sh;
	vr = (nu * row->kappa) >> row->kappa_bits;
	sh = bits_over(iabs64(dn) | iabs64(vr) | iabs64(nw), 30);
	dn >>= sh;
	vr >>= sh;
	nw >>= sh;
	e = fx_isqrt64((uint64_t)(vr * vr) + (uint64_t)(nw * nw));
	if (!e) {
		*u = *w = 0;
		return;
	}
	th = fx_atan2(e, dn);
	rho = (int64_t)(((uint64_t)th * (uint64_t)t->fturn_q8) >> 32); /* Q8 */
	/* the direction (vr, nw) / e, Q24: |vr|, |nw| <= e up to the
	 * square root's floor, so clamp to 1 */
	cu = ratio_q24(vr < 0 ? (uint64_t)-vr : (uint64_t)vr, e);
	cw = ratio_q24(nw < 0 ? (uint64_t)-nw : (uint64_t)nw, e);
	cu = cu > FX_ONE24 ? FX_ONE24 : cu;
	cw = cw > FX_ONE24 ? FX_ONE24 : cw;
	*u = (rho * (vr < 0 ? -cu : cu)) >> 24;
	*w = (rho * (nw < 0 ? -cw : cw)) >> 24;
}

/* The sphere's fast path: the rectilinear coordinates (x, y) = (kappa Nu,
 * Nw) / Dn and rho = F atan(r) = F r fx_atanr(r^2). */
static inline int sphere_fast(const tables *t, const tables_row *row,
			      int64_t ru, int64_t rw, int64_t *u, int64_t *w)
{
	const int64_t lim = (int64_t)8 << 24;
	int64_t x = (ru * row->kappa) >> row->kappa_bits, s2, g, frac;
	uint32_t idx;

	if (x >= lim || x <= -lim || rw >= lim || rw <= -lim)
		return -1;
	s2 = (x * x + rw * rw) >> 24; /* Q24, < 128 */
	if (s2 >= (int64_t)FX_ATANR_RANGE << 24)
		return -1;
	/* index = s2 / (64 / 4096) = s2_q24 >> 18 */
	idx = (uint32_t)(s2 >> 18);
	frac = s2 & ((1 << 18) - 1);
	g = fx_atanr_table[idx] +
	    (((int64_t)(fx_atanr_table[idx + 1] - fx_atanr_table[idx]) * frac) >>
	     18);
	/* F_sphere = fturn / 2 pi; fturn_q8 carries it: u = F x g */
	*u = (((x * g) >> 30) * (t->f_q8)) >> 24;
	*w = (((rw * g) >> 30) * (t->f_q8)) >> 24;
	return 0;
}

/* Counts of one exact-path pixel. */
typedef struct kinds {
	int kind;
	int clamped;
} kinds;

/*
 * Steps 5-7 for the scaled ray s' from a pixel with line of sight t' (in
 * column i): the gather index, and the kind.
 */
static inline __attribute__((always_inline)) uint32_t
project(const tables *t, const tables_row *row, const coefs *c, int i,
	q30_t tx, int64_t sx, int64_t sy, int64_t sz, kinds *kd,
	engine_stats *st)
{
	int64_t dn, nu, nw, ru, rw, u, w, ii, jj, top;

	kd->kind = K_WATER;
	if (sz < 0) {
		sz = 0;
		kd->kind = K_DIVE;
	}
	dn = cmul(sy, c->a1, c->ea1) - cmul(sz, c->a2, c->ea2);
	nw = cmul(sy, c->b1, c->eb1) + cmul(sz, c->b2, c->eb2);
	/* t'_x g1 first: s'_y t'_x rounded to Q24 keeps only a few units
	 * where both are small (a view straight down), and the sample moved
	 * by pixels. */
	nu = cmul(sy, (tx * c->g1) >> 30, c->eg1) + cmul(sx, c->g2, c->eg2);
	if (t->projection == SCENE_RECTILINEAR) {
		if (dn <= 0) {
			kd->kind = K_ABOVE;
			return (uint32_t)i; /* row -E, own column */
		}
		if (!ratios(dn, nu, nw, row->nw_shift, &ru, &rw)) {
			u = (ru * row->fu) >> (16 + row->fu_bits);
			w = (rw * t->f_q) >> (16 + t->f_bits);
		} else {
			/* A ratio beyond 128 is still on the screen where F
			 * is below a pixel or two (a few columns at fov 165):
			 * take it to 2^18 or more (off any screen then), and
			 * to Q12 for the products. */
			ratios_b(dn, nu, nw, row->nw_shift, &ru, &rw, 42);
			u = ((ru >> 12) * row->fu) >> (4 + row->fu_bits);
			w = ((rw >> 12) * t->f_q) >> (4 + t->f_bits);
		}
	} else if (dn <= 0 || ratios(dn, nu, nw, row->nw_shift, &ru, &rw) ||
		   sphere_fast(t, row, ru, rw, &u, &w) < 0) {
		st->slow++;
		sphere_slow(t, row, dn, nu, nw, &u, &w);
	}
	ii = (u + (int64_t)t->W * 128) >> 8;
	jj = ((int64_t)t->S * 128 - w) >> 8;
	if (ii < 0 || ii > t->W - 1) {
		kd->clamped = 1;
		ii = fx_clamp64(ii, 0, t->W - 1);
	}
	top = t->first_row[ii];
	if (jj < -t->above || jj >= top) {
		kd->clamped = 1;
		jj = fx_clamp64(jj, -t->above, top - 1);
	}
	return (uint32_t)((jj + t->above) * t->W + ii);
}

/*
 * The shift that brings the largest of |t'_x|, |t'_y| and 1/sigma (Q30)
 * to [2^29, 2^30].  s' is linear in (t', 1/sigma) for given slopes, and
 * scaling it does not move the sample (tables.c), so the reflection may
 * take all three scaled by 2^k: where the row's sigma is large and the
 * pixel's own t' small (a sphere row reaching the eye's horizon), s' in
 * Q24 would keep only hundreds of units and move the sample by pixels.
 */
static inline int ray_shift(q30_t tx, q30_t ty, q30_t is)
{
	uint32_t m = (uint32_t)is, ax = tx < 0 ? -(uint32_t)tx : (uint32_t)tx,
		 ay = ty < 0 ? -(uint32_t)ty : (uint32_t)ty;

	m = ax > m ? ax : m;
	m = ay > m ? ay : m;
	if (m == 0)
		return 0;
	return m >= (1u << 29) ? 0 : __builtin_clz(m) - 2;
}

/* Steps 3-7 for slopes (hx, hy), Q24; the flat-water fallback for
 * s_y <= 0.  The ray s' is taken scaled by 2^ray_shift. */
static inline __attribute__((always_inline)) uint32_t
pixel(const tables *t, const tables_row *row, const coefs *c, int i,
      q30_t tx, q30_t ty, int64_t hx, int64_t hy, kinds *kd,
      engine_stats *st)
{
	int k = ray_shift(tx, ty, row->inv_sigma);
	int64_t txk = (int64_t)tx * ((int64_t)1 << k),
		tyk = (int64_t)ty * ((int64_t)1 << k),
		isk = (int64_t)row->inv_sigma * ((int64_t)1 << k);
	int64_t is24 = isk >> 6;
	int64_t h2 = (hx * hx + hy * hy) >> 24;
	int64_t P = (txk * hx + tyk * hy) >> 30;
	int64_t B = P + is24, M2 = FX_ONE24 + h2;
	int64_t sx = ((M2 * txk) >> 30) - 2 * ((B * hx) >> 24);
	int64_t sy = ((M2 * tyk) >> 30) - 2 * ((B * hy) >> 24);
	int64_t sz = (((FX_ONE24 - h2) * isk) >> 30) + 2 * P;
	uint32_t idx;

	kd->clamped = 0;
	if (sy > 0)
		return project(t, row, c, i, tx, sx, sy, sz, kd, st);
	if (ty <= 0) {
		/* flat water reflects away from the sky too: top row */
		kd->kind = K_FALLBACK;
		return (uint32_t)i;
	}
	idx = project(t, row, c, i, tx, txk >> 6, tyk >> 6, is24, kd, st);
	kd->kind = K_FALLBACK;
	return idx;
}

static inline void count(engine_stats *st, const kinds *kd)
{
	st->dive += kd->kind == K_DIVE;
	st->above += kd->kind == K_ABOVE;
	st->fallback += kd->kind == K_FALLBACK;
	st->clamped += (uint64_t)kd->clamped;
}

/* A raw slope of the slope stage, Q(slope_q), as Q24 saturated to
 * +-FX_SLOPE_MAX. */
static inline int64_t raw_to_q24(int32_t raw, int slope_q)
{
	if (slope_q >= 24)
		return sat_slope((int64_t)raw >> (slope_q - 24));
	return sat_slope((int64_t)raw) * ((int64_t)1 << (24 - slope_q));
}

/* The exact path for pixels [xa, xb) of a rectilinear chunk from x0: the
 * definition that an exact kernel reproduces. */
static void exact_range(const tables *t, const tables_row *row, int x0,
			int xa, int xb, const int32_t *hx, const int32_t *hy,
			int waves, uint32_t *idx, engine_stats *st)
{
	int64_t tx = row->tx0 + (int64_t)(row->first + x0 + xa) * row->dtx;
	coefs c;

	pixel_coefs(row, row->ty, &c);
	for (int x = xa; x < xb; x++, tx += row->dtx) {
		int64_t sx = waves ? raw_to_q24(hx[x], t->slope_q) : 0;
		int64_t sy = waves ? raw_to_q24(hy[x], t->slope_q) : 0;
		kinds kd;

		idx[x] = pixel(t, row, &c, row->first + x0 + x, (q30_t)(tx >> 16),
			       row->ty, sx, sy, &kd, st);
		count(st, &kd);
	}
}

static inline int fits32(int64_t v)
{
	return v >= INT32_MIN && v <= INT32_MAX;
}

/* exrow for a chunk from x0; 0 if the row is not one an exact kernel
 * takes (kernels.h). */
static int exact_setup(const tables *t, const tables_row *row, int x0,
		       exrow *e)
{
	coefs c;

	pixel_coefs(row, row->ty, &c);
	if (t->slope_q < 24 || !t->first_const || row->fu < 0 || t->f_q < 0 ||
	    !fits32(c.a1) || !fits32(c.a2) || !fits32(c.b1) || !fits32(c.b2) ||
	    !fits32(c.g1) || !fits32(c.g2))
		return 0;
	e->tx = row->tx0 + (int64_t)(row->first + x0) * row->dtx;
	e->dtx = row->dtx;
	e->fu = row->fu;
	e->fq = t->f_q;
	e->ty = row->ty;
	e->is = row->inv_sigma;
	e->a1 = (int32_t)c.a1;
	e->a2 = (int32_t)c.a2;
	e->b1 = (int32_t)c.b1;
	e->b2 = (int32_t)c.b2;
	e->g1 = (int32_t)c.g1;
	e->g2 = (int32_t)c.g2;
	e->ea1 = c.ea1;
	e->ea2 = c.ea2;
	e->eb1 = c.eb1;
	e->eb2 = c.eb2;
	e->eg1 = c.eg1;
	e->eg2 = c.eg2;
	e->ws = row->nw_shift;
	e->fus = 16 + row->fu_bits;
	e->fqs = 16 + t->f_bits;
	e->rs = t->slope_q - 24;
	e->i0 = row->first + x0;
	e->W = t->W;
	e->S = t->S;
	e->above = t->above;
	e->top = t->first_const;
	return 1;
}

/* The exact path for pixels [x0, x0 + n) of a rectilinear row: the kernel
 * set's exact kernel where it has one and the row allows it, then C for
 * the pixels it left and the tail. */
void rfixed_exact_chunk(const rfixed_kernels *k, const tables *t,
			const tables_row *row, int x0, int n, const int32_t *hx,
			const int32_t *hy, int waves, uint32_t *idx,
			engine_stats *st)
{
	uint16_t redo[RF_CHUNK];
	exactcount cnt = { 0, 0, 0 };
	exrow e;
	int done = 0, nredo = 0;

	if (k->exact && waves && n <= RF_CHUNK && exact_setup(t, row, x0, &e)) {
		done = k->exact(&e, n, hx, hy, idx, &cnt, redo, &nredo);
		st->dive += cnt.dive;
		st->above += cnt.above;
		st->clamped += cnt.clamped;
		st->exact_lanes += (uint64_t)(done - nredo);
		for (int r = 0; r < nredo; r++)
			exact_range(t, row, x0, redo[r], redo[r] + 1, hx, hy, waves,
				    idx, st);
	}
	exact_range(t, row, x0, done, n, hx, hy, waves, idx, st);
}

/* One pixel of a sphere row, its coefficients from its own t'_y. */
uint32_t rfixed_exact_sphere_pixel(const tables *t, const tables_row *row, int i,
				   q30_t tx, q30_t ty, int64_t hx, int64_t hy,
				   engine_stats *st)
{
	coefs c;
	kinds kd;
	uint32_t idx;

	pixel_coefs(row, ty, &c);
	idx = pixel(t, row, &c, i, tx, ty, hx, hy, &kd, st);
	count(st, &kd);
	return idx;
}
