/*
 * render_fixed.c - SCENE.md steps 2-7 in integers, from tables.c's tables.
 *
 * Design note.  A rectilinear row is rendered in chunks of RF_CHUNK pixels,
 * each in two passes over arrays (so that both vectorise and each can be
 * timed, RFIXED_TIME_STAGES):
 *
 * 1. Slopes.  Along a rectilinear row every wave's phase is linear in the
 *    column (phase = ph0 + i dph, turns, exact modulo 2^32), so within a
 *    block of TABLES_BLOCK = 16 pixels starting at phase p
 *      ak cos(p + j dph) = C ak cos(j dph) + S (-ak sin(j dph)),
 *    with (C, S) = (cos p, sin p) looked up once per block and wave (Q14,
 *    nearest entry of a 2^cos_bits table, both in one 32-bit load from
 *    fx_cossin_table) and the bracketed pairs per row and wave from
 *    tables.c (int16, Q(slope_q - 14)).  A block's slopes are then sums of
 *    16 x 16 -> 32-bit products, pairwise: SSE2's pmaddwd, NEON's smull +
 *    addp.  Raw slopes are Q(slope_q), |raw| < 2^29 (every partial sum:
 *    tables.c picks slope_q for it).
 *    Error: the block-start phase is rounded to the table's step, half a
 *    step at most, pi / 2^cos_bits rad, the same for the 16 pixels (so
 *    the cos error is 1.9e-4 of A K at 14 bits, as for a lookup per pixel),
 *    plus the Q14 rounding (3e-5) and the pairs' rounding, half a unit of
 *    2^-(slope_q - 14) per wave and component (tables.c: 1e-6 for the
 *    breeze preset).
 *
 * 2. Geometry: reflection, projection, sample index.  Two paths.
 *
 *    The fast path (rows that tables.c admits, tables_fast): everything in
 *    int32 lanes, every product a 32 x 32 -> 64-bit one shifted back by at
 *    most 32 (AVX2's vpmuldq + vpsrlq in 64-bit lanes, NEON's smull +
 *    shrn), so that the portable C below, AVX2 and NEON give the same bits.
 *    Per pixel, T = t'_x (Q30, (tx0 + i dtx) >> 16), U = t'_y, I = 1/sigma
 *    (Q30), h from the raw slopes (Q30; |h| <= 1/2 on fast rows):
 *
 *      P2 = (T hx + U hy) >> 30          Q29, 2P       |2P| < 3.8
 *      h2 = (hx^2 + hy^2) >> 31          Q29           h2 < 0.5
 *      M  = 1 + h2                       Q29           M < 1.5
 *      Bn = -(P2 + I)                    Q29, -2(P+I)  |Bn| < 3.9
 *      sx = (M T + Bn hx) >> 30          Q29           |s| < 3.9
 *      sy = (M U + Bn hy) >> 30
 *      sz = ((1 - h2) I >> 30) + P2
 *      s_y <= 0 (fallback): s = (T, U, I) / 2, the flat ray
 *      s_z < 0 (dive): s_z = 0
 *      d  = (al1 sy + al2 sz) >> kd      Q30           |d - 1| <= delta
 *      nw = (be1 sy + be2 sz) >> 32      Q12 px        < 2^17 px
 *      nu = (G sy + ga2 sx) >> 32        Q12 px        < 2^17 px
 *      x  = 2 - d, then newton times x = x (2 - d x)   Q30, ~ 1/d < 1.2
 *      u' = nu x >> 30, w' = nw x >> 30  Q12 px        < 2^17.3 px
 *      i' = (u' + 2^11 W) >> 12, j' = (2^11 S - w') >> 12, clamped
 *
 *    The bounds in the right column are tables.c's admission conditions
 *    (row_fast), so no product exceeds 2^62, no sum 2^63 and no result
 *    int32 (2 - d and 2 - d x are below 2^31 although 2 is not: SIMD lanes
 *    compute them as uint32 differences from 2^31, C in int64).  d > 0 on
 *    an admitted row: v.f <= 0 cannot happen there.
 *    Error: x has relative error delta^(2^(newton+1)), newton chosen so
 *    that this moves no position on the screen by more than 2^-10 px
 *    (tables.c); each shift floors (a few units of 2^-29 in s, 2^-12 px
 *    in the position) and the Q15 coefficients add < 2^-14 px: about 1e-3
 *    px in all.
 *
 *    The exact path (other rows, sphere rows, RFIXED_EXACT) follows
 *    SCENE.md per pixel in 64-bit integers with any slope up to
 *    FX_SLOPE_MAX:
 *
 *      reflect  P  = t'_x h_x + t'_y h_y,  B = P + 1/sigma,  h2 = |h|^2
 *               s'_x = (1 + h2) t'_x - 2 B h_x
 *               s'_y = (1 + h2) t'_y - 2 B h_y
 *               s'_z = (1 - h2) / sigma + 2 P                      Q24
 *               which is s = |m|^2 q - 2 (q.m) m divided by V sigma
 *               (tables.c); bounds with |h| <= 4, |t'| <= 1: |s'| <= 105.
 *      project  Dn = s'_y a1 - s'_z a2,  Nw = s'_y b1 + s'_z b2,
 *               Nu = s'_y t'_x g1 + s'_x g2                        Q52
 *               each term below 2^60.  Dn is normalised to [2^23, 2^24)
 *               (the same shift on Nu, Nw keeps the ratios), and 2^47 / Dn
 *               comes from a reciprocal table and one Newton step (relative
 *               error < 2^-23, no division); two products give the ratios
 *               Nu / Dn and Nw / Dn in Q24, saturated at 256 (far off
 *               screen).  u' = fu Nu / Dn, w' = F Nw / Dn, in Q8 pixels.
 *      sample   i' = floor(u' + W/2), j' = floor(S/2 - w'), clamped.
 *
 *    Its error (docs/accuracy.md): the cosine table dominates, ~2 F |A K|
 *    2e-4 px; the ratios keep 23 bits, 1e-4 px at u' = 2000.
 *
 * Rows whose wave_reach (tables.c: a bound on how far any slope of the
 * scene can move any sample of the row) is below half a pixel skip the
 * slope stage and take the flat sample, unless RFIXED_EXACT.
 *
 * Kernels.  The C functions (slopes_c, fast_pixel) define the arithmetic;
 * SSE2 (slopes only), AVX2 and AVX-512F (both stages, chosen at run time)
 * and NEON (aarch64) reproduce it bit for bit: tests/test_fixed.c compares
 * them with RFIXED_PORTABLE, and the NEON and SSE2 kernels were checked
 * the same way under qemu.  Each fast kernel is specialised at compile
 * time on the Newton count and on whether the row can fall back or dive
 * (tables_fast), so rows where tables.c proves a case impossible do not
 * test for it.  Measured on the development machine (x86-64, one core,
 * 1920x1080 breeze, 1.04 M water pixels): slopes 0.4 ms and geometry
 * 1.0 ms a frame with AVX-512 (1.95 ms with AVX2), against 17.7 ms for
 * the per-pixel exact path that was the only one before.
 *
 * A sample differs from the reference only when its exact position lies
 * within the error of a pixel edge, or the problem is ill-conditioned
 * (grazing rays, |s_y| ~ 0).
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* clock_gettime, for the stage timers */
#endif
#include "render/fixed/fixed.h"
#include "base/clock.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define RF_X86 1
#define RF_NEON 0
#elif defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#define RF_X86 0
#define RF_NEON 1
#else
#define RF_X86 0
#define RF_NEON 0
#endif

/* Pixels per pass; a multiple of TABLES_BLOCK.  Two int32 arrays of it
 * live on the stack (4 KB). */
#define RF_CHUNK 512

enum { K_WATER, K_DIVE, K_ABOVE, K_FALLBACK };

void rfixed_frame_init(rfixed_frame *fr, const tables *t, scene_time time,
		       unsigned cos_bits)
{
	for (int k = 0; k < t->nwaves; k++)
		fr->time[k] = scene_wave_time_phase(&t->wk[k], time);
	fr->cos_bits = cos_bits ? cos_bits : FX_COS_BITS;
	if (fr->cos_bits > FX_COS_BITS)
		fr->cos_bits = FX_COS_BITS;
	fr->flags = 0;
}

enum { KERN_C, KERN_SSE2, KERN_AVX2, KERN_NEON, KERN_AVX512 };

static int kernel(const rfixed_frame *fr)
{
	if (fr->flags & RFIXED_PORTABLE)
		return KERN_C;
#if RF_X86
	if (__builtin_cpu_supports("avx512f"))
		return KERN_AVX512;
	return __builtin_cpu_supports("avx2") ? KERN_AVX2 : KERN_SSE2;
#elif RF_NEON
	return KERN_NEON;
#else
	return KERN_C;
#endif
}

const char *rfixed_kernel_name(void)
{
	static const char *const names[] = { "c", "sse2", "avx2", "neon",
					      "avx512" };
	rfixed_frame fr = { { 0 }, FX_COS_BITS, 0 };

	return names[kernel(&fr)];
}

/* ------------------------------------------------------------------ */
/* The exact path.                                                     */

/* The ray's coefficients for one pixel (per row in rectilinear). */
typedef struct coefs {
	int64_t a1, b1, a2, b2, g1, g2;
} coefs;

static inline void pixel_coefs(const tables_row *row, q30_t ty, coefs *c)
{
	c->a1 = row->a1;
	c->b1 = row->b1;
	c->g1 = row->g1;
	c->a2 = row->a2_0 - (((int64_t)row->a2_1 * ty) >> 30);
	c->b2 = row->b2_0 - (((int64_t)row->b2_1 * ty) >> 30);
	c->g2 = row->g2_0 - (((int64_t)row->g2_1 * ty) >> 30);
}

static inline int64_t sat_slope(int64_t h)
{
	return fx_clamp64(h, -FX_SLOPE_MAX * FX_ONE24, FX_SLOPE_MAX * FX_ONE24);
}

/* x << l, or +-2^31 when that would leave |x| < 2^31 (l < 64). */
static inline int64_t shl_sat(int64_t x, int l)
{
	int64_t lim = (int64_t)1 << (31 - (l > 31 ? 31 : l));

	if (l > 31 || x >= lim || x <= -lim)
		return x > 0 ? ((int64_t)1 << 31) : x < 0 ? -((int64_t)1 << 31)
							 : 0;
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
 * Nu / Dn and Nw / Dn in Q24 for Dn > 0, saturated to +-2^32 (256).
 * Returns 1 if either saturated.
 */
static inline __attribute__((always_inline)) int
ratios(int64_t dn, int64_t nu, int64_t nw, int64_t *ru, int64_t *rw)
{
	const int64_t lim = (int64_t)1 << 31;
	int e = norm24((uint64_t)dn), sat = 0;
	int64_t inv;

	if (e >= 0) {
		dn >>= e;
		nu >>= e;
		nw >>= e;
	} else {
		dn <<= -e;
		nu = shl_sat(nu, -e);
		nw = shl_sat(nw, -e);
	}
	if (nu >= lim || nu <= -lim) {
		nu = nu > 0 ? lim : -lim;
		sat = 1;
	}
	if (nw >= lim || nw <= -lim) {
		nw = nw > 0 ? lim : -lim;
		sat = 1;
	}
	/* dn in [2^23, 2^24): inv in (2^23, 2^24], products below 2^56 */
	inv = recip47(dn);
	*ru = (nu * inv) >> 23;
	*rw = (nw * inv) >> 23;
	return sat;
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
 * The sphere's angles for the homogeneous direction (kappa Nu, Dn, Nw),
 * any Dn: theta = atan2(e, Dn), e = |(kappa Nu, Nw)|, rho = F theta.  The
 * slow path: an integer square root and reciprocals.
 */
static void sphere_slow(const tables *t, int64_t kappa, int64_t dn,
			int64_t nu, int64_t nw, int64_t *u, int64_t *w)
{
	int64_t vr, rho, cu, cw;
	uint64_t e;
	turn32_t th;
	int sh;

	/* Common shifts keep the direction: first below 2^31 so that kappa
	 * (< 2^30, Q16) can multiply Nu, then all three below 2^30 so that
	 * the squares add without overflow. */
	sh = bits_over(iabs64(dn) | iabs64(nu) | iabs64(nw), 31);
	dn >>= sh;
	nu >>= sh;
	nw >>= sh;
	vr = (nu * kappa) >> 16;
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
static inline int sphere_fast(const tables *t, int64_t kappa, int64_t ru,
			      int64_t rw, int64_t *u, int64_t *w)
{
	const int64_t lim = (int64_t)8 << 24;
	int64_t x = (ru * kappa) >> 16, s2, g, frac;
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
	rfixed_stats *st)
{
	int64_t dn, nu, nw, ru, rw, u, w, ii, jj, top;

	kd->kind = K_WATER;
	if (sz < 0) {
		sz = 0;
		kd->kind = K_DIVE;
	}
	dn = sy * c->a1 - sz * c->a2;
	nw = sy * c->b1 + sz * c->b2;
	nu = ((sy * tx) >> 30) * c->g1 + sx * c->g2;
	if (t->projection == SCENE_RECTILINEAR) {
		if (dn <= 0) {
			kd->kind = K_ABOVE;
			return (uint32_t)i; /* row 0, own column */
		}
		ratios(dn, nu, nw, &ru, &rw);
		u = (ru * row->fu) >> 24;
		w = (rw * t->f_q8) >> 24;
	} else if (dn <= 0 || ratios(dn, nu, nw, &ru, &rw) ||
		   sphere_fast(t, row->kappa, ru, rw, &u, &w) < 0) {
		st->slow++;
		sphere_slow(t, row->kappa, dn, nu, nw, &u, &w);
	}
	ii = (u + (int64_t)t->W * 128) >> 8;
	jj = ((int64_t)t->S * 128 - w) >> 8;
	if (ii < 0 || ii > t->W - 1) {
		kd->clamped = 1;
		ii = fx_clamp64(ii, 0, t->W - 1);
	}
	top = t->first_row[ii];
	if (jj < 0 || jj >= top) {
		kd->clamped = 1;
		jj = fx_clamp64(jj, 0, top - 1);
	}
	return (uint32_t)(jj * t->W + ii);
}

/* Steps 3-7 for slopes (hx, hy), Q24; the flat-water fallback for
 * s_y <= 0. */
static inline __attribute__((always_inline)) uint32_t
pixel(const tables *t, const tables_row *row, const coefs *c, int i,
      q30_t tx, q30_t ty, int64_t hx, int64_t hy, kinds *kd,
      rfixed_stats *st)
{
	int64_t is24 = row->inv_sigma >> 6;
	int64_t h2 = (hx * hx + hy * hy) >> 24;
	int64_t P = ((int64_t)tx * hx + (int64_t)ty * hy) >> 30;
	int64_t B = P + is24, M2 = FX_ONE24 + h2;
	int64_t sx = ((M2 * tx) >> 30) - 2 * ((B * hx) >> 24);
	int64_t sy = ((M2 * ty) >> 30) - 2 * ((B * hy) >> 24);
	int64_t sz = (((FX_ONE24 - h2) * row->inv_sigma) >> 30) + 2 * P;
	uint32_t idx;

	kd->clamped = 0;
	if (sy > 0)
		return project(t, row, c, i, tx, sx, sy, sz, kd, st);
	if (ty <= 0) {
		/* flat water reflects away from the sky too: top row */
		kd->kind = K_FALLBACK;
		return (uint32_t)i;
	}
	idx = project(t, row, c, i, tx, (int64_t)tx >> 6, (int64_t)ty >> 6,
		      is24, kd, st);
	kd->kind = K_FALLBACK;
	return idx;
}

static inline void count(rfixed_stats *st, const kinds *kd)
{
	st->dive += kd->kind == K_DIVE;
	st->above += kd->kind == K_ABOVE;
	st->fallback += kd->kind == K_FALLBACK;
	st->clamped += (uint64_t)kd->clamped;
}

/* Slopes of all waves at phases ph, one lookup per wave (sphere rows),
 * Q24. */
static inline void slopes(const tables *t, const turn32_t *ph, unsigned bits,
			  int64_t *hx, int64_t *hy)
{
	int64_t ax = 0, ay = 0;

	for (int k = 0; k < t->nwaves; k++) {
		int64_t cv = fx_cos_table[fx_cos_index(ph[k], bits)];

		ax += t->akc[k] * cv;
		ay += t->aks[k] * cv;
	}
	*hx = sat_slope(ax >> 14);
	*hy = sat_slope(ay >> 14);
}

/* A raw slope of the slope stage, Q(slope_q), as Q24 saturated to
 * +-FX_SLOPE_MAX. */
static inline int64_t raw_to_q24(int32_t raw, int slope_q)
{
	if (slope_q >= 24)
		return sat_slope((int64_t)raw >> (slope_q - 24));
	return sat_slope((int64_t)raw) * ((int64_t)1 << (24 - slope_q));
}

/* ------------------------------------------------------------------ */
/* Fresnel reflectance.                                                */

/*
 * Schlick's reflectance in Q8 for the angle between -q and n, from the
 * line of sight a = (t'_x, t'_y, 1/sigma) (-q up to the sign of z and a
 * positive factor, Q30, |a| components <= 1) and the slopes h (Q24,
 * saturated to +-FX_SLOPE_MAX): with m = (h_x, h_y, 1) (n up to the sign
 * of x, y and a factor), cos = B / (|a| |m|), B = t'_x h_x + t'_y h_y +
 * 1/sigma.
 *
 * No division, no square root, no libm:
 *   B   exact, Q54, |B| < 2^58
 *   aa  |a|^2, Q30 (floor, then | 1 so that den >= 2^24), < 3 2^30
 *   mm  |m|^2, Q24 (floor), < 33 2^24
 *   den aa mm, Q54, in [2^24, 2^62)
 *   den is brought to [2^60, 2^62) by an even left shift 2k (k = z / 2);
 *   its top bits index fx_rsqrt_table, y = 2^16 / sqrt(den 2^(2k) / 2^60)
 *   (fixed.h: relative error 2^-10, so 0.1/256 of R), and
 *   cos = B 2^k y 2^-60 in Q30 = ((8 B) >> (30 - k)) y >> 16,
 *   clamped to 1; its top 12 bits index fx_schlick_table (0.65/256).
 * The floors lose under 2^-24 of den; since B^2 <= |a|^2 |m|^2 and aa >= 1
 * the shifted B is below 2^31.5 (so 32-bit lanes can multiply it) and the
 * cosine below 1.42.  A normal facing away from the eye (B <= 0) has cos
 * 0, R = 1, as in the reference: B is clamped at 0 and the table's entry 0
 * is 256.  Within 0.75/256 of Schlick's R for these inputs; the SIMD
 * kernels below compute exactly this.
 */
static inline __attribute__((always_inline)) uint16_t
fresnel(q30_t tx, q30_t ty, q30_t inv_sigma, int64_t hx, int64_t hy)
{
	int64_t B = (int64_t)tx * hx + (int64_t)ty * hy +
		    (int64_t)inv_sigma * FX_ONE24;
	uint64_t aa = (((uint64_t)((int64_t)tx * tx) +
			(uint64_t)((int64_t)ty * ty +
				   (int64_t)inv_sigma * inv_sigma)) >> 30) | 1;
	uint64_t mm = ((uint64_t)(hx * hx + hy * hy) >> 24) + FX_ONE24;
	uint64_t den = aa * mm;
	int z = (__builtin_clzll(den) & ~1) - 2;
	uint64_t y = fx_rsqrt_table[((den << z) >> (60 - FX_RSQRT_BITS)) -
				    (1u << FX_RSQRT_BITS)]; /* Q16 */
	uint64_t c = ((((uint64_t)(B > 0 ? B : 0) * 8) >> (30 - z / 2)) * y) >> 16;

	return fx_schlick_table[(c < FX_ONE30 ? c : FX_ONE30) >>
				(30 - FX_SCHLICK_BITS)];
}

/*
 * A rectilinear chunk for the Fresnel kernels: t'_x of pixel x is
 * (tx46 + x dtx) >> 16, the geometry's ramp; the slopes come raw from the
 * slope stage, Q(q), and are taken to Q24 saturated at +-FX_SLOPE_MAX as
 * h = clamp(clamp(raw, +-pre) >> rs << ls, +-FX_SLOPE_MAX), which is exact
 * for q >= 24 (rs = q - 24) and for q < 24 (pre = FX_SLOPE_MAX 2^q,
 * ls = 24 - q).
 */
typedef struct fzrow {
	int64_t tx46, dtx;
	q30_t ty, is;
	int64_t kk; /* t'_y^2 + (1/sigma)^2, Q60 */
	int32_t pre;
	int rs, ls;
} fzrow;

#define FZ_LIM (FX_SLOPE_MAX * (1 << 24))

static void fz_setup(const tables_row *row, int x0, int q, fzrow *f)
{
	f->tx46 = row->tx0 + (int64_t)(row->first + x0) * row->dtx;
	f->dtx = row->dtx;
	f->ty = row->ty;
	f->is = row->inv_sigma;
	f->kk = (int64_t)row->ty * row->ty +
		(int64_t)row->inv_sigma * row->inv_sigma;
	f->rs = q >= 24 ? q - 24 : 0;
	f->ls = q < 24 ? 24 - q : 0;
	f->pre = q < 24 ? FX_SLOPE_MAX * (1 << q) : INT32_MAX;
}

/* The conversion in two cases, each equal to the formula above: for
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
		refl[x] = fresnel((q30_t)(tx >> 16), f->ty, f->is,
				  fz_slope(f, hx[x], low_q),
				  fz_slope(f, hy[x], low_q));
}

/* Pixels [x, n) of the chunk, the plain C definition (not inlined into
 * rect_row, whose registers would spill in this loop). */
__attribute__((noinline)) static void
fresnel_c(const fzrow *f, int x, int n, const int32_t *hx, const int32_t *hy,
	  uint16_t *refl)
{
	if (f->ls)
		fresnel_c_n(f, x, n, hx, hy, refl, 1);
	else
		fresnel_c_n(f, x, n, hx, hy, refl, 0);
}

#if RF_X86
/*
 * AVX2: four pixels in 64-bit lanes.  Every product is a 32 x 32 -> 64-bit one (vpmuldq, vpmuludq:
 * the bounds above keep the operands within 32 bits: |t'|, |h| in Q30 and
 * Q24, aa < 2^32, mm < 2^30, the shifted B < 2^32); the even shift that
 * normalises den is found by five conditional shifts (AVX2 has no 64-bit
 * lzcnt), which give den << z exactly.  The table entries are loaded
 * and the results stored one by one: faster than vpgather here (Zen 4:
 * 0.49 against 0.60 ms), and not at the mercy of microcode that slows
 * gathers down.
 *
 * Measured on the development machine (800x480 breeze, 192000 water
 * pixels a frame): 0.29 ms with AVX-512, 0.49 ms with AVX2, 1.2 ms in C,
 * against 10.1 ms when each pixel took a 64-bit division and a 32-step
 * square root.
 */
#define FZ_TARGET_AVX2 __attribute__((target("avx2")))

FZ_TARGET_AVX2 static inline __attribute__((always_inline)) __m256i
fz_slopes4_avx2(const int32_t *raw, __m128i pre, __m128i npre, __m128i rs,
		__m128i ls)
{
	const __m128i lim = _mm_set1_epi32(FZ_LIM), nlim = _mm_set1_epi32(-FZ_LIM);
	__m128i v = _mm_loadu_si128((const __m128i *)(const void *)raw);

	v = _mm_sll_epi32(_mm_sra_epi32(_mm_max_epi32(_mm_min_epi32(v, pre), npre),
					rs),
			  ls);
	return _mm256_cvtepi32_epi64(_mm_max_epi32(_mm_min_epi32(v, lim), nlim));
}

/* Four reflectances, into refl[0 .. 3]. */
FZ_TARGET_AVX2 static inline __attribute__((always_inline)) void
fz_quad_avx2(__m256i t46, __m256i hx, __m256i hy, __m256i ty, __m256i isb,
	     __m256i kk, uint16_t *refl)
{
	const __m256i one24 = _mm256_set1_epi64x(FX_ONE24),
		      one30 = _mm256_set1_epi64x(FX_ONE30),
		      one = _mm256_set1_epi64x(1), zero = _mm256_setzero_si256();
	__m256i tx = _mm256_srli_epi64(t46, 16); /* low 32 bits: t'_x */
	__m256i B = _mm256_add_epi64(_mm256_add_epi64(_mm256_mul_epi32(tx, hx),
						      _mm256_mul_epi32(ty, hy)),
				     isb);
	__m256i aa = _mm256_or_si256(
		_mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(tx, tx), kk), 30),
		one);
	__m256i mm = _mm256_add_epi64(
		_mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(hx, hx),
						   _mm256_mul_epi32(hy, hy)),
				  24),
		one24);
	__m256i den = _mm256_mul_epu32(aa, mm), z = _mm256_setzero_si256();
	__m256i sh, pos, y, c, e;
	int64_t ix[4];

	/* den in [2^24, 2^62): shift toward [2^60, 2^62) (signed compares
	 * stay valid below 2^63), z the sum of the shifts */
#define FZ_STEP(bits, k)                                                      \
	sh = _mm256_and_si256(                                                 \
		_mm256_cmpgt_epi64(_mm256_set1_epi64x((int64_t)1 << (bits)), den), \
		_mm256_set1_epi64x(k));                                        \
	den = _mm256_sllv_epi64(den, sh);                                      \
	z = _mm256_add_epi64(z, sh);
	FZ_STEP(30, 32)
	FZ_STEP(46, 16)
	FZ_STEP(54, 8)
	FZ_STEP(58, 4)
	FZ_STEP(60, 2)
#undef FZ_STEP
	e = _mm256_sub_epi64(_mm256_set1_epi64x(30), _mm256_srli_epi64(z, 1));
	_mm256_storeu_si256((__m256i *)(void *)ix,
			    _mm256_sub_epi64(_mm256_srli_epi64(den, 60 - FX_RSQRT_BITS),
					     _mm256_set1_epi64x(1 << FX_RSQRT_BITS)));
	y = _mm256_setr_epi64x(fx_rsqrt_table[ix[0]], fx_rsqrt_table[ix[1]],
			       fx_rsqrt_table[ix[2]], fx_rsqrt_table[ix[3]]);
	pos = _mm256_cmpgt_epi64(B, zero);
	c = _mm256_srlv_epi64(_mm256_slli_epi64(_mm256_and_si256(B, pos), 3), e);
	c = _mm256_srli_epi64(_mm256_mul_epu32(c, y), 16);
	c = _mm256_blendv_epi8(c, one30, _mm256_cmpgt_epi64(c, one30));
	_mm256_storeu_si256((__m256i *)(void *)ix,
			    _mm256_srli_epi64(c, 30 - FX_SCHLICK_BITS));
	for (int k = 0; k < 4; k++)
		refl[k] = fx_schlick_table[ix[k]];
}

FZ_TARGET_AVX2 static int fresnel_avx2(const fzrow *f, int n, const int32_t *hx,
				       const int32_t *hy, uint16_t *refl)
{
	const __m256i ty = _mm256_set1_epi64x(f->ty),
		      isb = _mm256_set1_epi64x((int64_t)f->is * FX_ONE24),
		      kk = _mm256_set1_epi64x(f->kk),
		      d4 = _mm256_set1_epi64x(4 * f->dtx);
	const __m128i pre = _mm_set1_epi32(f->pre), npre = _mm_set1_epi32(-f->pre),
		      rs = _mm_cvtsi32_si128(f->rs), ls = _mm_cvtsi32_si128(f->ls);
	__m256i t46 = _mm256_setr_epi64x(f->tx46, f->tx46 + f->dtx,
					 f->tx46 + 2 * f->dtx, f->tx46 + 3 * f->dtx);
	int x;

	for (x = 0; x + 4 <= n; x += 4) {
		fz_quad_avx2(t46, fz_slopes4_avx2(hx + x, pre, npre, rs, ls),
			     fz_slopes4_avx2(hy + x, pre, npre, rs, ls), ty, isb, kk,
			     refl + x);
		t46 = _mm256_add_epi64(t46, d4);
	}
	return x;
}

/*
 * AVX-512F with CD: the same in eight lanes, den's shift by vplzcntq.
 */
#define FZ_TARGET_AVX512 __attribute__((target("avx512f,avx512cd")))

FZ_TARGET_AVX512 static inline __attribute__((always_inline)) __m512i
fz_slopes8_avx512(const int32_t *raw, __m256i pre, __m256i npre, __m128i rs,
		  __m128i ls)
{
	const __m256i lim = _mm256_set1_epi32(FZ_LIM),
		      nlim = _mm256_set1_epi32(-FZ_LIM);
	__m256i v = _mm256_loadu_si256((const __m256i *)(const void *)raw);

	v = _mm256_sll_epi32(
		_mm256_sra_epi32(_mm256_max_epi32(_mm256_min_epi32(v, pre), npre), rs),
		ls);
	return _mm512_cvtepi32_epi64(
		_mm256_max_epi32(_mm256_min_epi32(v, lim), nlim));
}

FZ_TARGET_AVX512 static int fresnel_avx512(const fzrow *f, int n,
					   const int32_t *hx, const int32_t *hy,
					   uint16_t *refl)
{
	const __m512i ty = _mm512_set1_epi64(f->ty),
		      isb = _mm512_set1_epi64((int64_t)f->is * FX_ONE24),
		      kk = _mm512_set1_epi64(f->kk), d8 = _mm512_set1_epi64(8 * f->dtx);
	const __m512i one24 = _mm512_set1_epi64(FX_ONE24),
		      one30 = _mm512_set1_epi64(FX_ONE30),
		      one = _mm512_set1_epi64(1), two = _mm512_set1_epi64(2),
		      zero = _mm512_setzero_si512(), thirty = _mm512_set1_epi64(30),
		      base = _mm512_set1_epi64(1 << FX_RSQRT_BITS);
	const __m256i pre = _mm256_set1_epi32(f->pre),
		      npre = _mm256_set1_epi32(-f->pre);
	const __m128i rs = _mm_cvtsi32_si128(f->rs), ls = _mm_cvtsi32_si128(f->ls);
	__m512i t46 = _mm512_add_epi64(
		_mm512_set1_epi64(f->tx46),
		_mm512_setr_epi64(0, f->dtx, 2 * f->dtx, 3 * f->dtx, 4 * f->dtx,
				  5 * f->dtx, 6 * f->dtx, 7 * f->dtx));
	int x;

	for (x = 0; x + 8 <= n; x += 8) {
		__m512i hxv = fz_slopes8_avx512(hx + x, pre, npre, rs, ls);
		__m512i hyv = fz_slopes8_avx512(hy + x, pre, npre, rs, ls);
		__m512i tx = _mm512_srli_epi64(t46, 16);
		__m512i B = _mm512_add_epi64(
			_mm512_add_epi64(_mm512_mul_epi32(tx, hxv),
					 _mm512_mul_epi32(ty, hyv)),
			isb);
		__m512i aa = _mm512_or_si512(
			_mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(tx, tx), kk),
					  30),
			one);
		__m512i mm = _mm512_add_epi64(
			_mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(hxv, hxv),
							   _mm512_mul_epi32(hyv, hyv)),
					  24),
			one24);
		__m512i den = _mm512_mul_epu32(aa, mm);
		__m512i z = _mm512_sub_epi64(
			_mm512_andnot_si512(one, _mm512_lzcnt_epi64(den)), two);
		__m512i y, c;
		int64_t ix[8];

		den = _mm512_sllv_epi64(den, z);
		_mm512_storeu_si512((void *)ix,
				    _mm512_sub_epi64(_mm512_srli_epi64(den, 60 - FX_RSQRT_BITS),
						     base));
		y = _mm512_setr_epi64(fx_rsqrt_table[ix[0]], fx_rsqrt_table[ix[1]],
				      fx_rsqrt_table[ix[2]], fx_rsqrt_table[ix[3]],
				      fx_rsqrt_table[ix[4]], fx_rsqrt_table[ix[5]],
				      fx_rsqrt_table[ix[6]], fx_rsqrt_table[ix[7]]);
		c = _mm512_srlv_epi64(_mm512_slli_epi64(_mm512_max_epi64(B, zero), 3),
				      _mm512_sub_epi64(thirty, _mm512_srli_epi64(z, 1)));
		c = _mm512_min_epu64(_mm512_srli_epi64(_mm512_mul_epu32(c, y), 16),
				     one30);
		_mm512_storeu_si512((void *)ix, _mm512_srli_epi64(c, 30 - FX_SCHLICK_BITS));
		for (int k = 0; k < 8; k++)
			refl[x + k] = fx_schlick_table[ix[k]];
		t46 = _mm512_add_epi64(t46, d8);
	}
	return x;
}
#endif

/* Reflectances of pixels [0, n) of a rectilinear chunk from x0, from the
 * raw slopes of the slope stage (Q(q); zeros for calm rows). */
static void fresnel_chunk(int kern, const tables_row *row, int x0, int n,
			  int q, const int32_t *hx, const int32_t *hy,
			  uint16_t *refl)
{
	fzrow f;
	int done = 0;

	fz_setup(row, x0, q, &f);
#if RF_X86
	if (kern == KERN_AVX512 && __builtin_cpu_supports("avx512cd"))
		done = fresnel_avx512(&f, n, hx, hy, refl);
	else if (kern == KERN_AVX512 || kern == KERN_AVX2)
		done = fresnel_avx2(&f, n, hx, hy, refl);
#else
	(void)kern;
#endif
	fresnel_c(&f, done, n, hx, hy, refl);
}

/* ------------------------------------------------------------------ */
/* Stage 1: slopes of a rectilinear row, by blocks.                    */

/* A raw slope shifted by hs (right; left if negative): to Q30 for the fast
 * path, where |h| <= 1/2 keeps it in range. */
static inline int32_t hq30(int32_t raw, int hs)
{
	return hs >= 0 ? raw >> hs : raw * (int32_t)(1 << -hs);
}

/* The block-start lookup: the (C, S) pair of phase p, nearest of 2^bits
 * entries, as fx_cossin_table packs it. */
static inline uint32_t cos_sin(turn32_t p, unsigned bits)
{
	return fx_cossin_table[fx_cos_index(p, bits)];
}

/* The pair's bits as an int32, for a SIMD broadcast. */
static inline int32_t cs_bits(uint32_t v)
{
	int32_t x;

	memcpy(&x, &v, sizeof(x));
	return x;
}

/*
 * Raw slopes of nb blocks: hx[16 b + j], hy[16 b + j] (Q(slope_q)) from the
 * block-start phases ph[k], which advance by one block each.
 */
static void slopes_c(const tables *t, const tables_row *row, turn32_t *ph,
		     unsigned bits, int nb, int hs, int32_t *hx, int32_t *hy)
{
	for (int b = 0; b < nb; b++, hx += TABLES_BLOCK, hy += TABLES_BLOCK) {
		for (int j = 0; j < TABLES_BLOCK; j++)
			hx[j] = hy[j] = 0;
		for (int k = 0; k < t->nwaves; k++) {
			const int16_t *rx = row->rot + k * 4 * TABLES_BLOCK;
			const int16_t *ry = rx + 2 * TABLES_BLOCK;
			uint32_t v = cos_sin(ph[k], bits);
			int32_t c = fx_cossin_c(v), s = fx_cossin_s(v);

			for (int j = 0; j < TABLES_BLOCK; j++) {
				hx[j] += c * rx[2 * j] + s * rx[2 * j + 1];
				hy[j] += c * ry[2 * j] + s * ry[2 * j + 1];
			}
			ph[k] += row->dph[k] * TABLES_BLOCK;
		}
		for (int j = 0; j < TABLES_BLOCK; j++) {
			hx[j] = hq30(hx[j], hs);
			hy[j] = hq30(hy[j], hs);
		}
	}
}

#if RF_X86

static void slopes_sse2(const tables *t, const tables_row *row, turn32_t *ph,
			unsigned bits, int nb, int hs, int32_t *hx, int32_t *hy)
{
	const __m128i r = _mm_cvtsi32_si128(hs > 0 ? hs : 0),
		      l = _mm_cvtsi32_si128(hs < 0 ? -hs : 0);

	for (int b = 0; b < nb; b++, hx += TABLES_BLOCK, hy += TABLES_BLOCK) {
		__m128i ax[TABLES_BLOCK / 4], ay[TABLES_BLOCK / 4];

		for (int q = 0; q < TABLES_BLOCK / 4; q++)
			ax[q] = ay[q] = _mm_setzero_si128();
		for (int k = 0; k < t->nwaves; k++) {
			const __m128i *rx =
				(const __m128i *)(const void *)(row->rot +
								k * 4 * TABLES_BLOCK);
			__m128i cs = _mm_set1_epi32(cs_bits(cos_sin(ph[k], bits)));

			for (int q = 0; q < TABLES_BLOCK / 4; q++) {
				ax[q] = _mm_add_epi32(
					ax[q], _mm_madd_epi16(_mm_loadu_si128(rx + q), cs));
				ay[q] = _mm_add_epi32(
					ay[q],
					_mm_madd_epi16(_mm_loadu_si128(rx + TABLES_BLOCK / 4 + q), cs));
			}
			ph[k] += row->dph[k] * TABLES_BLOCK;
		}
		for (int q = 0; q < TABLES_BLOCK / 4; q++) {
			_mm_storeu_si128((__m128i *)(void *)(hx + 4 * q),
					 _mm_sll_epi32(_mm_sra_epi32(ax[q], r), l));
			_mm_storeu_si128((__m128i *)(void *)(hy + 4 * q),
					 _mm_sll_epi32(_mm_sra_epi32(ay[q], r), l));
		}
	}
}

#define RF_V8 (TABLES_BLOCK / 8) /* AVX2 vectors of eight slopes a block */

__attribute__((target("avx2"))) static void
slopes_avx2(const tables *t, const tables_row *row, turn32_t *ph,
	    unsigned bits, int nb, int hs, int32_t *hx, int32_t *hy)
{
	const __m128i r = _mm_cvtsi32_si128(hs > 0 ? hs : 0),
		      l = _mm_cvtsi32_si128(hs < 0 ? -hs : 0);

	for (int b = 0; b < nb; b++, hx += TABLES_BLOCK, hy += TABLES_BLOCK) {
		__m256i ax[RF_V8], ay[RF_V8];

		for (int q = 0; q < RF_V8; q++)
			ax[q] = ay[q] = _mm256_setzero_si256();
		for (int k = 0; k < t->nwaves; k++) {
			const __m256i *rx =
				(const __m256i *)(const void *)(row->rot +
								k * 4 * TABLES_BLOCK);
			__m256i cs = _mm256_set1_epi32(cs_bits(cos_sin(ph[k], bits)));

			for (int q = 0; q < RF_V8; q++) {
				ax[q] = _mm256_add_epi32(
					ax[q],
					_mm256_madd_epi16(_mm256_loadu_si256(rx + q), cs));
				ay[q] = _mm256_add_epi32(
					ay[q], _mm256_madd_epi16(
						       _mm256_loadu_si256(rx + RF_V8 + q), cs));
			}
			ph[k] += row->dph[k] * TABLES_BLOCK;
		}
		for (int q = 0; q < RF_V8; q++) {
			_mm256_storeu_si256((__m256i *)(void *)(hx + 8 * q),
					    _mm256_sll_epi32(_mm256_sra_epi32(ax[q], r), l));
			_mm256_storeu_si256((__m256i *)(void *)(hy + 8 * q),
					    _mm256_sll_epi32(_mm256_sra_epi32(ay[q], r), l));
		}
	}
}
#endif

#if RF_NEON
static void slopes_neon(const tables *t, const tables_row *row, turn32_t *ph,
			unsigned bits, int nb, int hs, int32_t *hx, int32_t *hy)
{
	const int32x4_t r = vdupq_n_s32(hs > 0 ? -hs : 0),
			l = vdupq_n_s32(hs < 0 ? -hs : 0);

	for (int b = 0; b < nb; b++, hx += TABLES_BLOCK, hy += TABLES_BLOCK) {
		int32x4_t ax[TABLES_BLOCK / 4], ay[TABLES_BLOCK / 4];

		for (int q = 0; q < TABLES_BLOCK / 4; q++)
			ax[q] = ay[q] = vdupq_n_s32(0);
		for (int k = 0; k < t->nwaves; k++) {
			const int16_t *rx = row->rot + k * 4 * TABLES_BLOCK;
			int16x8_t cs =
				vreinterpretq_s16_u32(vdupq_n_u32(cos_sin(ph[k], bits)));

			for (int q = 0; q < TABLES_BLOCK / 4; q++) {
				int16x8_t px = vld1q_s16(rx + 8 * q);
				int16x8_t py = vld1q_s16(rx + 2 * TABLES_BLOCK + 8 * q);
				int32x4_t lo, hi;

				lo = vmull_s16(vget_low_s16(px), vget_low_s16(cs));
				hi = vmull_high_s16(px, cs);
				ax[q] = vaddq_s32(ax[q], vpaddq_s32(lo, hi));
				lo = vmull_s16(vget_low_s16(py), vget_low_s16(cs));
				hi = vmull_high_s16(py, cs);
				ay[q] = vaddq_s32(ay[q], vpaddq_s32(lo, hi));
			}
			ph[k] += row->dph[k] * TABLES_BLOCK;
		}
		for (int q = 0; q < TABLES_BLOCK / 4; q++) {
			vst1q_s32(hx + 4 * q, vshlq_s32(vshlq_s32(ax[q], r), l));
			vst1q_s32(hy + 4 * q, vshlq_s32(vshlq_s32(ay[q], r), l));
		}
	}
}
#endif

/* hs: the right shift (left if negative) applied to the raw sums. */
static void slopes_stage(int kern, const tables *t, const tables_row *row,
			 turn32_t *ph, unsigned bits, int nb, int hs,
			 int32_t *hx, int32_t *hy)
{
	switch (kern) {
#if RF_X86
	case KERN_AVX512:
	case KERN_AVX2:
		slopes_avx2(t, row, ph, bits, nb, hs, hx, hy);
		return;
	case KERN_SSE2:
		slopes_sse2(t, row, ph, bits, nb, hs, hx, hy);
		return;
#endif
#if RF_NEON
	case KERN_NEON:
		slopes_neon(t, row, ph, bits, nb, hs, hx, hy);
		return;
#endif
	default:
		slopes_c(t, row, ph, bits, nb, hs, hx, hy);
	}
}

void rfixed_slopes(const tables *t, const tables_row *row,
		   const turn32_t *time, unsigned cos_bits, unsigned flags,
		   int x0, int n, int32_t *hx, int32_t *hy)
{
	rfixed_frame fr = { { 0 }, cos_bits, flags };
	turn32_t ph[SCENE_MAX_WAVES];

	for (int k = 0; k < t->nwaves; k++)
		ph[k] = row->ph0[k] - time[k] +
			row->dph[k] * (turn32_t)(row->first + x0);
	slopes_stage(kernel(&fr), t, row, ph,
		     cos_bits ? (cos_bits > FX_COS_BITS ? FX_COS_BITS : cos_bits)
			      : FX_COS_BITS,
		     (n + TABLES_BLOCK - 1) / TABLES_BLOCK, 0, hx, hy);
}

/* ------------------------------------------------------------------ */
/* Stage 2, the fast path.                                             */

/* What a fast pass needs, per row. */
typedef struct fastrow {
	int64_t tx, dtx;   /* T(x) = (tx + x dtx) >> 16 for chunk pixel x */
	int64_t g, dg;     /* G(x) = (g + x dg) >> 16 */
	int32_t U, I, U29, I29;
	int32_t al1, al2, be1, be2, ga2;
	int kd, newton;
	int fallback, dive; /* whether the row can have them (tables_fast) */
	int32_t W, S, R, i0; /* i0: column of chunk pixel 0 */
} fastrow;

typedef struct fastcount {
	uint64_t fallback, dive, clamped;
} fastcount;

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

static void fast_c(const fastrow *f, int x0, int n, const int32_t *hx,
		   const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	if (f->newton == 1)
		for (int x = x0; x < n; x++)
			idx[x] = fast_pixel(f, x, hx[x], hy[x], 1, cnt);
	else
		for (int x = x0; x < n; x++)
			idx[x] = fast_pixel(f, x, hx[x], hy[x], 2, cnt);
}

/* One specialisation per Newton count and per possible case. */
#define RF_SPECIALISE(fn, f, ...)                                           \
	((f)->newton == 1                                                   \
		 ? ((f)->fallback                                           \
			    ? ((f)->dive ? fn(__VA_ARGS__, 1, 1, 1)         \
					 : fn(__VA_ARGS__, 1, 1, 0))        \
			    : ((f)->dive ? fn(__VA_ARGS__, 1, 0, 1)         \
					 : fn(__VA_ARGS__, 1, 0, 0)))       \
		 : ((f)->fallback                                           \
			    ? ((f)->dive ? fn(__VA_ARGS__, 2, 1, 1)         \
					 : fn(__VA_ARGS__, 2, 1, 0))        \
			    : ((f)->dive ? fn(__VA_ARGS__, 2, 0, 1)         \
					 : fn(__VA_ARGS__, 2, 0, 0))))

#if RF_X86
/*
 * AVX2: four pixels per vector, each an int32 in the low half of a 64-bit
 * lane (high halves are don't-care), so that vpmuldq multiplies all four
 * to 64 bits and vpsrlq by at most 32 leaves the floor of the shifted
 * product in the low half, exactly fast_pixel's arithmetic.
 */
#define AV_MULS(a, b, k) _mm256_srli_epi64(_mm256_mul_epi32((a), (b)), (k))
#define AV_MAC2(a, b, c, d, sh)                                              \
	_mm256_srl_epi64(_mm256_add_epi64(_mm256_mul_epi32((a), (b)),        \
					  _mm256_mul_epi32((c), (d))),       \
			 (sh))

__attribute__((target("avx2"))) static inline __attribute__((always_inline)) int
fast_avx2_n(const fastrow *f, int n, const int32_t *hx, const int32_t *hy,
	    uint32_t *idx, fastcount *cnt, const int newton, const int fbp,
	    const int dvp)
{
	const __m128i s30 = _mm_cvtsi32_si128(30), s31 = _mm_cvtsi32_si128(31),
		      s32 = _mm_cvtsi32_si128(32), skd = _mm_cvtsi32_si128(f->kd);
	const __m256i U = _mm256_set1_epi32(f->U), I = _mm256_set1_epi32(f->I),
		      nI = _mm256_set1_epi32(-f->I);
	const __m256i U29 = _mm256_set1_epi32(f->U29),
		      I29 = _mm256_set1_epi32(f->I29);
	const __m256i al1 = _mm256_set1_epi32(f->al1),
		      al2 = _mm256_set1_epi32(f->al2);
	const __m256i be1 = _mm256_set1_epi32(f->be1),
		      be2 = _mm256_set1_epi32(f->be2),
		      ga2 = _mm256_set1_epi32(f->ga2);
	const __m256i one29 = _mm256_set1_epi32(1 << 29),
		      one30 = _mm256_set1_epi32(1 << 30),
		      two30 = _mm256_set1_epi32(INT32_MIN); /* 2^31, wrapping */
	const __m256i zero = _mm256_setzero_si256(), one = _mm256_set1_epi32(1);
	const __m256i offw = _mm256_set1_epi32(f->W << 11),
		      offs = _mm256_set1_epi32(f->S << 11);
	const __m256i wmax = _mm256_set1_epi32(f->W - 1),
		      rmax = _mm256_set1_epi32(f->R - 1),
		      wv = _mm256_set1_epi32(f->W);
	const __m256i pack = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
	const __m256i dtx4 = _mm256_set1_epi64x(4 * f->dtx),
		      dg4 = _mm256_set1_epi64x(4 * f->dg);
	/* ramps: lane l holds tx + l dtx (64-bit adds are exact) */
	__m256i tx = _mm256_add_epi64(_mm256_set1_epi64x(f->tx),
				      _mm256_setr_epi64x(0, f->dtx, 2 * f->dtx,
							 3 * f->dtx));
	__m256i g = _mm256_add_epi64(_mm256_set1_epi64x(f->g),
				     _mm256_setr_epi64x(0, f->dg, 2 * f->dg,
							3 * f->dg));
	__m256i cfb = zero, cdv = zero, cok = zero;
	int x;

	for (x = 0; x + 4 <= n; x += 4) {
		__m256i T = _mm256_srli_epi64(tx, 16), G = _mm256_srli_epi64(g, 16);
		__m256i Hx = _mm256_cvtepi32_epi64(
			_mm_loadu_si128((const __m128i *)(const void *)(hx + x)));
		__m256i Hy = _mm256_cvtepi32_epi64(
			_mm_loadu_si128((const __m128i *)(const void *)(hy + x)));
		__m256i P2, h2, M, Bn, sx, sy, sz, fb, dv, d, nu, nw, xr;
		__m256i u, w, ii, jj, ic, jc, ok, id;

		(void)fb;
		(void)dv;

		P2 = AV_MAC2(T, Hx, U, Hy, s30);
		h2 = AV_MAC2(Hx, Hx, Hy, Hy, s31);
		M = _mm256_add_epi32(one29, h2);
		Bn = _mm256_sub_epi32(nI, P2);
		sx = AV_MAC2(M, T, Bn, Hx, s30);
		sy = AV_MAC2(M, U, Bn, Hy, s30);
		sz = _mm256_add_epi32(AV_MULS(_mm256_sub_epi32(one30, M), I, 30), P2);
		if (fbp) {
			fb = _mm256_cmpgt_epi32(one, sy); /* sy <= 0 */
			sx = _mm256_blendv_epi8(sx, _mm256_srai_epi32(T, 1), fb);
			sy = _mm256_blendv_epi8(sy, U29, fb);
			sz = _mm256_blendv_epi8(sz, I29, fb);
			cfb = _mm256_sub_epi32(cfb, fb);
		}
		if (dvp) {
			dv = _mm256_cmpgt_epi32(zero, sz);
			sz = _mm256_max_epi32(sz, zero);
			cdv = _mm256_sub_epi32(cdv, dv);
		}
		d = AV_MAC2(al1, sy, al2, sz, skd);
		nw = AV_MAC2(be1, sy, be2, sz, s32);
		nu = AV_MAC2(G, sy, ga2, sx, s32);
		xr = _mm256_sub_epi32(two30, d);
		for (int k = 0; k < newton; k++)
			xr = AV_MULS(xr, _mm256_sub_epi32(two30, AV_MULS(d, xr, 30)),
				     30);
		u = AV_MULS(nu, xr, 30);
		w = AV_MULS(nw, xr, 30);
		ii = _mm256_srai_epi32(_mm256_add_epi32(u, offw), 12);
		jj = _mm256_srai_epi32(_mm256_sub_epi32(offs, w), 12);
		ic = _mm256_min_epi32(_mm256_max_epi32(ii, zero), wmax);
		jc = _mm256_min_epi32(_mm256_max_epi32(jj, zero), rmax);
		ok = _mm256_and_si256(_mm256_cmpeq_epi32(ic, ii),
				      _mm256_cmpeq_epi32(jc, jj));
		id = _mm256_add_epi32(_mm256_mul_epu32(jc, wv), ic);
		id = _mm256_permutevar8x32_epi32(id, pack);
		_mm_storeu_si128((__m128i *)(void *)(idx + x),
				 _mm256_castsi256_si128(id));
		cok = _mm256_sub_epi32(cok, ok);
		tx = _mm256_add_epi64(tx, dtx4);
		g = _mm256_add_epi64(g, dg4);
	}
	{
		/* the counts are in the low halves */
		const __m256i lo = _mm256_set1_epi64x(0xffffffff);
		int64_t v[4];

		_mm256_storeu_si256((__m256i *)(void *)v, _mm256_and_si256(cfb, lo));
		cnt->fallback += (uint64_t)(v[0] + v[1] + v[2] + v[3]);
		_mm256_storeu_si256((__m256i *)(void *)v, _mm256_and_si256(cdv, lo));
		cnt->dive += (uint64_t)(v[0] + v[1] + v[2] + v[3]);
		_mm256_storeu_si256((__m256i *)(void *)v, _mm256_and_si256(cok, lo));
		cnt->clamped += (uint64_t)(x - (v[0] + v[1] + v[2] + v[3]));
	}
	return x;
}

__attribute__((target("avx2"))) static int
fast_avx2(const fastrow *f, int n, const int32_t *hx, const int32_t *hy,
	  uint32_t *idx, fastcount *cnt)
{
	return RF_SPECIALISE(fast_avx2_n, f, f, n, hx, hy, idx, cnt);
}
#undef AV_MULS
#undef AV_MAC2

/*
 * AVX-512F: fast_avx2's arithmetic with eight pixels a vector (the same
 * 64-bit lane layout, twice as wide); compares give masks, of which the
 * even bits are the lanes' low halves.
 */
#define RF_AVX512 __attribute__((target("avx512f")))
#define AZ_MULS(a, b, k) _mm512_srli_epi64(_mm512_mul_epi32((a), (b)), (k))
#define AZ_MAC2(a, b, c, d, sh)                                              \
	_mm512_srl_epi64(_mm512_add_epi64(_mm512_mul_epi32((a), (b)),        \
					  _mm512_mul_epi32((c), (d))),       \
			 (sh))

RF_AVX512 static inline __attribute__((always_inline)) int
fast_avx512_n(const fastrow *f, int n, const int32_t *hx, const int32_t *hy,
	      uint32_t *idx, fastcount *cnt, const int newton, const int fbp,
	      const int dvp)
{
	const __m128i s30 = _mm_cvtsi32_si128(30), s31 = _mm_cvtsi32_si128(31),
		      s32 = _mm_cvtsi32_si128(32), skd = _mm_cvtsi32_si128(f->kd);
	const __m512i U = _mm512_set1_epi32(f->U), I = _mm512_set1_epi32(f->I),
		      nI = _mm512_set1_epi32(-f->I);
	const __m512i U29 = _mm512_set1_epi32(f->U29),
		      I29 = _mm512_set1_epi32(f->I29);
	const __m512i al1 = _mm512_set1_epi32(f->al1),
		      al2 = _mm512_set1_epi32(f->al2);
	const __m512i be1 = _mm512_set1_epi32(f->be1),
		      be2 = _mm512_set1_epi32(f->be2),
		      ga2 = _mm512_set1_epi32(f->ga2);
	const __m512i one29 = _mm512_set1_epi32(1 << 29),
		      one30 = _mm512_set1_epi32(1 << 30),
		      two30 = _mm512_set1_epi32(INT32_MIN); /* 2^31, wrapping */
	const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi32(1);
	const __m512i offw = _mm512_set1_epi32(f->W << 11),
		      offs = _mm512_set1_epi32(f->S << 11);
	const __m512i wmax = _mm512_set1_epi32(f->W - 1),
		      rmax = _mm512_set1_epi32(f->R - 1),
		      wv = _mm512_set1_epi32(f->W);
	const __m512i dtx8 = _mm512_set1_epi64(8 * f->dtx),
		      dg8 = _mm512_set1_epi64(8 * f->dg);
	const __m512i lane = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
	/* ramps: lane l holds tx + l dtx (64-bit adds are exact) */
	__m512i tx = _mm512_add_epi64(
		_mm512_set1_epi64(f->tx),
		_mm512_mullox_epi64(lane, _mm512_set1_epi64(f->dtx)));
	__m512i g = _mm512_add_epi64(
		_mm512_set1_epi64(f->g),
		_mm512_mullox_epi64(lane, _mm512_set1_epi64(f->dg)));
	uint64_t nfb = 0, ndv = 0, nok = 0;
	int x;

	for (x = 0; x + 8 <= n; x += 8) {
		__m512i T = _mm512_srli_epi64(tx, 16), G = _mm512_srli_epi64(g, 16);
		__m512i Hx = _mm512_cvtepi32_epi64(
			_mm256_loadu_si256((const __m256i *)(const void *)(hx + x)));
		__m512i Hy = _mm512_cvtepi32_epi64(
			_mm256_loadu_si256((const __m256i *)(const void *)(hy + x)));
		__m512i P2, h2, M, Bn, sx, sy, sz, d, nu, nw, xr;
		__m512i u, w, ii, jj, ic, jc, id;
		__mmask16 ok;

		P2 = AZ_MAC2(T, Hx, U, Hy, s30);
		h2 = AZ_MAC2(Hx, Hx, Hy, Hy, s31);
		M = _mm512_add_epi32(one29, h2);
		Bn = _mm512_sub_epi32(nI, P2);
		sx = AZ_MAC2(M, T, Bn, Hx, s30);
		sy = AZ_MAC2(M, U, Bn, Hy, s30);
		sz = _mm512_add_epi32(AZ_MULS(_mm512_sub_epi32(one30, M), I, 30), P2);
		if (fbp) {
			__mmask16 fb = _mm512_cmpgt_epi32_mask(one, sy); /* sy <= 0 */

			sx = _mm512_mask_blend_epi32(fb, sx, _mm512_srai_epi32(T, 1));
			sy = _mm512_mask_blend_epi32(fb, sy, U29);
			sz = _mm512_mask_blend_epi32(fb, sz, I29);
			nfb += (uint64_t)__builtin_popcount(fb & 0x5555u);
		}
		if (dvp) {
			__mmask16 dv = _mm512_cmpgt_epi32_mask(zero, sz);

			sz = _mm512_max_epi32(sz, zero);
			ndv += (uint64_t)__builtin_popcount(dv & 0x5555u);
		}
		d = AZ_MAC2(al1, sy, al2, sz, skd);
		nw = AZ_MAC2(be1, sy, be2, sz, s32);
		nu = AZ_MAC2(G, sy, ga2, sx, s32);
		xr = _mm512_sub_epi32(two30, d);
		for (int k = 0; k < newton; k++)
			xr = AZ_MULS(xr, _mm512_sub_epi32(two30, AZ_MULS(d, xr, 30)),
				     30);
		u = AZ_MULS(nu, xr, 30);
		w = AZ_MULS(nw, xr, 30);
		ii = _mm512_srai_epi32(_mm512_add_epi32(u, offw), 12);
		jj = _mm512_srai_epi32(_mm512_sub_epi32(offs, w), 12);
		ic = _mm512_min_epi32(_mm512_max_epi32(ii, zero), wmax);
		jc = _mm512_min_epi32(_mm512_max_epi32(jj, zero), rmax);
		ok = _mm512_cmpeq_epi32_mask(ic, ii) & _mm512_cmpeq_epi32_mask(jc, jj);
		nok += (uint64_t)__builtin_popcount(ok & 0x5555u);
		id = _mm512_add_epi32(_mm512_mul_epu32(jc, wv), ic);
		_mm256_storeu_si256((__m256i *)(void *)(idx + x),
				    _mm512_cvtepi64_epi32(id));
		tx = _mm512_add_epi64(tx, dtx8);
		g = _mm512_add_epi64(g, dg8);
	}
	cnt->fallback += nfb;
	cnt->dive += ndv;
	cnt->clamped += (uint64_t)x - nok;
	return x;
}

RF_AVX512 static int fast_avx512(const fastrow *f, int n, const int32_t *hx,
				 const int32_t *hy, uint32_t *idx,
				 fastcount *cnt)
{
	return RF_SPECIALISE(fast_avx512_n, f, f, n, hx, hy, idx, cnt);
}
#undef AZ_MULS
#undef AZ_MAC2
#endif

#if RF_NEON
/* NEON: four int32 lanes; products widen to two int64x2 halves (smull,
 * smlal) and narrow back by the shift (shrn for constant shifts). */
static inline int32x4_t nv_mac2(int32x4_t a, int32x4_t b, int32x4_t c,
				int32x4_t d, int64x2_t negsh)
{
	int64x2_t lo = vmlal_s32(vmull_s32(vget_low_s32(a), vget_low_s32(b)),
				 vget_low_s32(c), vget_low_s32(d));
	int64x2_t hi = vmlal_high_s32(vmull_high_s32(a, b), c, d);

	return vcombine_s32(vmovn_s64(vshlq_s64(lo, negsh)),
			    vmovn_s64(vshlq_s64(hi, negsh)));
}

#define NV_MULS(a, b, k)                                                     \
	vcombine_s32(vshrn_n_s64(vmull_s32(vget_low_s32(a), vget_low_s32(b)), \
				 (k)),                                       \
		     vshrn_n_s64(vmull_high_s32((a), (b)), (k)))

static inline __attribute__((always_inline)) int
fast_neon_n(const fastrow *f, int n, const int32_t *hx, const int32_t *hy,
	    uint32_t *idx, fastcount *cnt, const int newton, const int fbp,
	    const int dvp)
{
	const int64x2_t n30 = vdupq_n_s64(-30), n31 = vdupq_n_s64(-31),
			n32 = vdupq_n_s64(-32), nkd = vdupq_n_s64(-f->kd);
	const int32x4_t U = vdupq_n_s32(f->U), I = vdupq_n_s32(f->I),
			nI = vdupq_n_s32(-f->I);
	const int32x4_t U29 = vdupq_n_s32(f->U29), I29 = vdupq_n_s32(f->I29);
	const int32x4_t al1 = vdupq_n_s32(f->al1), al2 = vdupq_n_s32(f->al2);
	const int32x4_t be1 = vdupq_n_s32(f->be1), be2 = vdupq_n_s32(f->be2);
	const int32x4_t ga2 = vdupq_n_s32(f->ga2);
	const int32x4_t one29 = vdupq_n_s32(1 << 29), one30 = vdupq_n_s32(1 << 30);
	const uint32x4_t two30 = vdupq_n_u32(0x80000000u); /* 2^31, wrapping */
	const int32x4_t zero = vdupq_n_s32(0);
	const int32x4_t offw = vdupq_n_s32(f->W << 11),
			offs = vdupq_n_s32(f->S << 11);
	const int32x4_t wmax = vdupq_n_s32(f->W - 1), rmax = vdupq_n_s32(f->R - 1);
	/* ramps: lanes hold tx + l dtx, l = 0 .. 3 (64-bit adds are exact) */
	const int64_t tl[4] = { f->tx, f->tx + f->dtx, f->tx + 2 * f->dtx,
				f->tx + 3 * f->dtx };
	const int64_t gl[4] = { f->g, f->g + f->dg, f->g + 2 * f->dg,
				f->g + 3 * f->dg };
	int64x2_t t01 = vld1q_s64(tl), t23 = vld1q_s64(tl + 2);
	int64x2_t g01 = vld1q_s64(gl), g23 = vld1q_s64(gl + 2);
	const int64x2_t dt4 = vdupq_n_s64(4 * f->dtx), dg4 = vdupq_n_s64(4 * f->dg);
	uint32x4_t cfb = vdupq_n_u32(0), cdv = cfb, cok = cfb;
	int x;

	for (x = 0; x + 4 <= n; x += 4) {
		int32x4_t T = vcombine_s32(vshrn_n_s64(t01, 16), vshrn_n_s64(t23, 16));
		int32x4_t G = vcombine_s32(vshrn_n_s64(g01, 16), vshrn_n_s64(g23, 16));
		int32x4_t Hx = vld1q_s32(hx + x), Hy = vld1q_s32(hy + x);
		int32x4_t P2 = nv_mac2(T, Hx, U, Hy, n30);
		int32x4_t h2 = nv_mac2(Hx, Hx, Hy, Hy, n31);
		int32x4_t M = vaddq_s32(one29, h2);
		int32x4_t Bn = vsubq_s32(nI, P2);
		int32x4_t sx = nv_mac2(M, T, Bn, Hx, n30);
		int32x4_t sy = nv_mac2(M, U, Bn, Hy, n30);
		int32x4_t sz = vaddq_s32(NV_MULS(vsubq_s32(one30, M), I, 30), P2);
		uint32x4_t fb, dv, ok;
		int32x4_t d, nu, nw, xr, u, w, ii, jj, ic, jc;
		uint32x4_t id;

		if (fbp) {
			fb = vcleq_s32(sy, zero);
			sx = vbslq_s32(fb, vshrq_n_s32(T, 1), sx);
			sy = vbslq_s32(fb, U29, sy);
			sz = vbslq_s32(fb, I29, sz);
			cfb = vsubq_u32(cfb, fb);
		}
		if (dvp) {
			dv = vcltq_s32(sz, zero);
			sz = vmaxq_s32(sz, zero);
			cdv = vsubq_u32(cdv, dv);
		}
		d = nv_mac2(al1, sy, al2, sz, nkd);
		nw = nv_mac2(be1, sy, be2, sz, n32);
		nu = nv_mac2(G, sy, ga2, sx, n32);
		xr = vreinterpretq_s32_u32(vsubq_u32(two30, vreinterpretq_u32_s32(d)));
		for (int k = 0; k < newton; k++) {
			int32x4_t y = NV_MULS(d, xr, 30);

			y = vreinterpretq_s32_u32(
				vsubq_u32(two30, vreinterpretq_u32_s32(y)));
			xr = NV_MULS(xr, y, 30);
		}
		u = NV_MULS(nu, xr, 30);
		w = NV_MULS(nw, xr, 30);
		ii = vshrq_n_s32(vaddq_s32(u, offw), 12);
		jj = vshrq_n_s32(vsubq_s32(offs, w), 12);
		ic = vminq_s32(vmaxq_s32(ii, zero), wmax);
		jc = vminq_s32(vmaxq_s32(jj, zero), rmax);
		ok = vandq_u32(vceqq_s32(ic, ii), vceqq_s32(jc, jj));
		id = vmlaq_n_u32(vreinterpretq_u32_s32(ic),
				 vreinterpretq_u32_s32(jc), (uint32_t)f->W);
		vst1q_u32(idx + x, id);
		cok = vsubq_u32(cok, ok);
		t01 = vaddq_s64(t01, dt4);
		t23 = vaddq_s64(t23, dt4);
		g01 = vaddq_s64(g01, dg4);
		g23 = vaddq_s64(g23, dg4);
	}
	cnt->fallback += vaddvq_u32(cfb);
	cnt->dive += vaddvq_u32(cdv);
	cnt->clamped += (uint64_t)x - vaddvq_u32(cok);
	return x;
}

static int fast_neon(const fastrow *f, int n, const int32_t *hx,
		     const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	return RF_SPECIALISE(fast_neon_n, f, f, n, hx, hy, idx, cnt);
}
#undef NV_MULS
#endif

/* ------------------------------------------------------------------ */
/* Rows.                                                               */

static void fast_setup(const tables *t, const tables_row *row, int x0,
		       fastrow *f)
{
	const tables_fast *tf = &row->fast;
	int i0 = row->first + x0;

	f->tx = row->tx0 + (int64_t)i0 * row->dtx;
	f->dtx = row->dtx;
	f->g = tf->g0 + (int64_t)i0 * tf->dg;
	f->dg = tf->dg;
	f->U = row->ty;
	f->I = row->inv_sigma;
	f->U29 = row->ty >> 1;
	f->I29 = row->inv_sigma >> 1;
	f->al1 = tf->al1;
	f->al2 = tf->al2;
	f->be1 = tf->be1;
	f->be2 = tf->be2;
	f->ga2 = tf->ga2;
	f->kd = tf->kd;
	f->newton = tf->newton;
	f->fallback = tf->fallback;
	f->dive = tf->dive;
	f->W = t->W;
	f->S = t->S;
	f->R = t->first_const;
	f->i0 = i0;
}

static void geometry_fast(int kern, const tables *t, const tables_row *row,
			  int x0, int n, const int32_t *hx, const int32_t *hy,
			  uint32_t *idx, rfixed_stats *st)
{
	fastrow f;
	fastcount cnt = { 0, 0, 0 };
	int done = 0;

	fast_setup(t, row, x0, &f);
	switch (kern) {
#if RF_X86
	case KERN_AVX512:
		done = fast_avx512(&f, n, hx, hy, idx, &cnt);
		break;
	case KERN_AVX2:
		done = fast_avx2(&f, n, hx, hy, idx, &cnt);
		break;
#endif
#if RF_NEON
	case KERN_NEON:
		done = fast_neon(&f, n, hx, hy, idx, &cnt);
		break;
#endif
	default:
		break;
	}
	fast_c(&f, done, n, hx, hy, idx, &cnt);
	st->fallback += cnt.fallback;
	st->dive += cnt.dive;
	st->clamped += cnt.clamped;
	st->fast += (uint64_t)n;
}

/* The exact path for pixels [x0, x0 + n) of a rectilinear row. */
static void geometry_exact(const tables *t, const tables_row *row, int x0,
			   int n, const int32_t *hx, const int32_t *hy,
			   int waves, uint32_t *idx, rfixed_stats *st)
{
	int64_t tx = row->tx0 + (int64_t)(row->first + x0) * row->dtx;
	coefs c;

	pixel_coefs(row, row->ty, &c);
	for (int x = 0; x < n; x++, tx += row->dtx) {
		int64_t sx = waves ? raw_to_q24(hx[x], t->slope_q) : 0;
		int64_t sy = waves ? raw_to_q24(hy[x], t->slope_q) : 0;
		kinds kd;

		idx[x] = pixel(t, row, &c, row->first + x0 + x, (q30_t)(tx >> 16),
			       row->ty, sx, sy, &kd, st);
		count(st, &kd);
	}
}

static void rect_row(const tables *t, const rfixed_frame *fr,
		     const tables_row *row, uint32_t *idx, uint16_t *refl,
		     rfixed_stats *st)
{
	int32_t hx[RF_CHUNK], hy[RF_CHUNK];
	turn32_t ph[SCENE_MAX_WAVES];
	int n = row->last - row->first, kern = kernel(fr);
	int exact = (fr->flags & RFIXED_EXACT) != 0;
	int waves = t->nwaves > 0 && (exact || !row->skip_waves);
	int fast = !exact && row->fast.newton > 0;
	int timing = (fr->flags & RFIXED_TIME_STAGES) != 0;

	for (int k = 0; k < t->nwaves; k++)
		ph[k] = row->ph0[k] - fr->time[k] +
			row->dph[k] * (turn32_t)row->first;
	for (int x0 = 0; x0 < n; x0 += RF_CHUNK) {
		int cn = n - x0 < RF_CHUNK ? n - x0 : RF_CHUNK;
		uint64_t t0 = timing ? (uint64_t)clock_mono_ns() : 0, t1, t2;

		if (waves)
			slopes_stage(kern, t, row, ph, fr->cos_bits,
				     (cn + TABLES_BLOCK - 1) / TABLES_BLOCK,
				     fast ? t->slope_q - 30 : 0, hx, hy);
		else
			memset(hx, 0, sizeof(hx)), memset(hy, 0, sizeof(hy));
		t1 = timing ? (uint64_t)clock_mono_ns() : 0;
		if (fast)
			geometry_fast(kern, t, row, x0, cn, hx, hy, idx + x0, st);
		else
			geometry_exact(t, row, x0, cn, hx, hy, waves, idx + x0, st);
		t2 = timing ? (uint64_t)clock_mono_ns() : 0;
		if (refl) {
			/* The reflectance needs the normals even where the
			 * waves cannot move a sample by half a pixel (a Q8
			 * step of R is a slope of ~1e-3): the slope stage
			 * for it alone, after the flat geometry. */
			if (t->nwaves > 0 && !waves)
				slopes_stage(kern, t, row, ph, fr->cos_bits,
					     (cn + TABLES_BLOCK - 1) / TABLES_BLOCK,
					     fast ? t->slope_q - 30 : 0, hx, hy);
			/* the slope stage's format: Q30 on fast rows */
			fresnel_chunk(kern, row, x0, cn, fast ? 30 : t->slope_q,
				      hx, hy, refl + x0);
		}
		if (timing) {
			uint64_t t3 = (uint64_t)clock_mono_ns();

			st->ns_slopes += t1 - t0;
			st->ns_geometry += t2 - t1;
			if (refl) /* a stage that did not run costs nothing */
				st->ns_fresnel += t3 - t2;
		}
	}
	st->water += (uint64_t)n;
	st->normals += waves ? (uint64_t)n : 0;
	st->skipped += t->nwaves > 0 && !waves ? (uint64_t)n : 0;
}

static void sphere_row(const tables *t, const rfixed_frame *fr,
		       const tables_row *row, uint32_t *idx, uint16_t *refl,
		       rfixed_stats *st)
{
	turn32_t ph[SCENE_MAX_WAVES];
	unsigned bits = fr->cos_bits;
	int n = row->last - row->first;
	int timing = (fr->flags & RFIXED_TIME_STAGES) != 0;
	uint64_t t0 = timing ? (uint64_t)clock_mono_ns() : 0;
	coefs c;

	for (int x = 0; x < n; x++) {
		const tables_pix *px = &t->pix[row->pix + (size_t)x];
		int64_t hx = 0, hy = 0;
		kinds kd;

		if (px->tx == TABLES_NOT_WATER) {
			idx[x] = RFIXED_SKY;
			continue;
		}
		pixel_coefs(row, px->ty, &c);
		if (t->nwaves) {
			for (int k = 0; k < t->nwaves; k++)
				ph[k] = row->ph0[k] - fr->time[k] +
					(turn32_t)((row->phx[k] *
							    (uint64_t)(int64_t)px->tx +
						    row->phy[k] *
							    (uint64_t)(int64_t)px->ty) >>
						   30);
			slopes(t, ph, bits, &hx, &hy);
			st->normals++;
		}
		idx[x] = pixel(t, row, &c, row->first + x, px->tx, px->ty, hx, hy,
			       &kd, st);
		count(st, &kd);
		if (refl)
			refl[x] = fresnel(px->tx, px->ty, row->inv_sigma, hx, hy);
		st->water++;
	}
	if (timing)
		st->ns_geometry += (uint64_t)clock_mono_ns() - t0; /* one stage: all of it */
}

void rfixed_row(const tables *t, const rfixed_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		rfixed_stats *st)
{
	if (row->last <= row->first)
		return;
	if (t->projection == SCENE_RECTILINEAR)
		rect_row(t, fr, row, idx, refl, st);
	else
		sphere_row(t, fr, row, idx, refl, st);
}

int rfixed_build_calm(tables *t)
{
	tables calm = *t;
	rfixed_frame fr = { { 0 }, FX_COS_BITS, 0 };
	rfixed_stats st = { 0 };
	size_t n = 0;

	for (int r = 0; r < t->nrows; r++)
		n += (size_t)(t->rows[r].last - t->rows[r].first);
	free(t->calm);
	free(t->calm_off);
	t->calm = malloc((n ? n : 1) * sizeof(*t->calm));
	t->calm_off = malloc(((size_t)t->nrows + 1) * sizeof(*t->calm_off));
	if (!t->calm || !t->calm_off) {
		errno = ENOMEM;
		return -1;
	}
	calm.nwaves = 0;
	n = 0;
	for (int r = 0; r < t->nrows; r++) {
		t->calm_off[r] = n;
		rfixed_row(&calm, &fr, &t->rows[r], t->calm + n, NULL, &st);
		n += (size_t)(t->rows[r].last - t->rows[r].first);
	}
	t->ncalm = n;
	t->bytes += n * sizeof(*t->calm) + (size_t)t->nrows * sizeof(size_t);
	return 0;
}
