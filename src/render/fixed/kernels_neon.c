/*
 * kernels_neon.c - the fixed renderer's NEON kernels (aarch64, and 32-bit
 * ARM built with NEON): the fast geometry and the reflectance, four pixels
 * a vector.
 */
#include "render/fixed/kernels.h"

#if SIMD_ARM_NEON
#include <arm_neon.h>

/* aarch64's smull2, smlal2 and addv, and the same in 32-bit NEON. */
#if defined(__aarch64__)
#define MULL_HIGH(a, b) vmull_high_s32((a), (b))
#define MLAL_HIGH(s, a, b) vmlal_high_s32((s), (a), (b))
#define SUM_U32(v) vaddvq_u32(v)
#else
#define MULL_HIGH(a, b) vmull_s32(vget_high_s32(a), vget_high_s32(b))
#define MLAL_HIGH(s, a, b) vmlal_s32((s), vget_high_s32(a), vget_high_s32(b))
#define SUM_U32(v) sum_u32(v)
static inline uint64_t sum_u32(uint32x4_t v)
{
	uint64x2_t s = vpaddlq_u32(v);

	return vgetq_lane_u64(s, 0) + vgetq_lane_u64(s, 1);
}
#endif

/*
 * NEON: four int32 lanes; products widen to two int64x2 halves (smull,
 * smlal) and narrow back by the shift (shrn for constant shifts).  The
 * row's constants sit in the lanes of two vectors, c0 = (U, I, al1, al2)
 * and c1 = (be1, be2, ga2, 0), multiplied by lane, so that all of them and
 * the ramps stay in registers (32-bit NEON has sixteen q registers).
 */
#if defined(__aarch64__)
#define MULL_C(a, c, l) vmull_laneq_s32(vget_low_s32(a), (c), (l))
#define MULL_C_HIGH(a, c, l) vmull_high_laneq_s32((a), (c), (l))
#define MLAL_C(s, a, c, l) vmlal_laneq_s32((s), vget_low_s32(a), (c), (l))
#define MLAL_C_HIGH(s, a, c, l) vmlal_high_laneq_s32((s), (a), (c), (l))
#define SHRN_HIGH(lo, hi, k) vshrn_high_n_s64((lo), (hi), (k))
#else
#define C_HALF(c, l) ((l) < 2 ? vget_low_s32(c) : vget_high_s32(c))
#define MULL_C(a, c, l) vmull_lane_s32(vget_low_s32(a), C_HALF(c, l), (l) & 1)
#define MULL_C_HIGH(a, c, l) vmull_lane_s32(vget_high_s32(a), C_HALF(c, l), (l) & 1)
#define MLAL_C(s, a, c, l) vmlal_lane_s32((s), vget_low_s32(a), C_HALF(c, l), (l) & 1)
#define MLAL_C_HIGH(s, a, c, l)                                          \
	vmlal_lane_s32((s), vget_high_s32(a), C_HALF(c, l), (l) & 1)
#define SHRN_HIGH(lo, hi, k) vcombine_s32((lo), vshrn_n_s64((hi), (k)))
#endif

/* (lo, hi) >> k narrowed: k a constant from 1 to 32. */
#define NV_NARROW(lo, hi, k) SHRN_HIGH(vshrn_n_s64((lo), (k)), (hi), (k))

/* (a b + c d) >> k, all four vectors */
#define NV_VV_VV(a, b, c, d, k)                                              \
	NV_NARROW(vmlal_s32(vmull_s32(vget_low_s32(a), vget_low_s32(b)),    \
			    vget_low_s32(c), vget_low_s32(d)),               \
		  MLAL_HIGH(MULL_HIGH(a, b), c, d), (k))
/* (a b + c C[l]) >> k, C[l] lane l of constant vector C */
#define NV_VV_VC(a, b, c, C, l, k)                                           \
	NV_NARROW(MLAL_C(vmull_s32(vget_low_s32(a), vget_low_s32(b)), c, C, l), \
		  MLAL_C_HIGH(MULL_HIGH(a, b), c, C, l), (k))
/* (a C[l] + c C[m]) >> k */
#define NV_VC_VC(a, C, l, c, m, k)                                           \
	NV_NARROW(MLAL_C(MULL_C(a, C, l), c, C, m),                         \
		  MLAL_C_HIGH(MULL_C_HIGH(a, C, l), c, C, m), (k))

#define NV_MULS(a, b, k)                                                     \
	NV_NARROW(vmull_s32(vget_low_s32(a), vget_low_s32(b)), MULL_HIGH((a), (b)), (k))

/* (a b + c d) >> -negsh, lane by lane: the sphere kernel's sums, whose
 * shift is the row's (a vector, not a constant) */
static inline int32x4_t nv_mac2(int32x4_t a, int32x4_t b, int32x4_t c,
				int32x4_t d, int64x2_t negsh)
{
	int64x2_t lo = vmlal_s32(vmull_s32(vget_low_s32(a), vget_low_s32(b)),
				 vget_low_s32(c), vget_low_s32(d));
	int64x2_t hi = MLAL_HIGH(MULL_HIGH(a, b), c, d);

	return vcombine_s32(vmovn_s64(vshlq_s64(lo, negsh)),
			    vmovn_s64(vshlq_s64(hi, negsh)));
}

/* (al1 sy + al2 sz) >> kd, the one variable shift */
static inline int32x4_t nv_d(int32x4_t sy, int32x4_t sz, int32x4_t c0,
			     int64x2_t nkd)
{
	int64x2_t lo = MLAL_C(MULL_C(sy, c0, 2), sz, c0, 3);
	int64x2_t hi = MLAL_C_HIGH(MULL_C_HIGH(sy, c0, 2), sz, c0, 3);

	return vcombine_s32(vmovn_s64(vshlq_s64(lo, nkd)),
			    vmovn_s64(vshlq_s64(hi, nkd)));
}

static inline __attribute__((always_inline)) int
fast_neon_n(const fastrow *f, int n, const int32_t *hx, const int32_t *hy,
	    uint32_t *idx, fastcount *cnt, const int newton, const int fbp,
	    const int dvp)
{
	const int64x2_t nkd = vdupq_n_s64(-f->kd);
	const int32_t cl0[4] = { f->U, f->I, f->al1, f->al2 },
		      cl1[4] = { f->be1, f->be2, f->ga2, 0 };
	const int32x4_t c0 = vld1q_s32(cl0), c1 = vld1q_s32(cl1);
	const int32x4_t nI = vdupq_n_s32(-f->I);
	const int32x4_t U29 = vdupq_n_s32(f->U29), I29 = vdupq_n_s32(f->I29);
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
		int32x4_t P2 = NV_VV_VC(T, Hx, Hy, c0, 0, 30);
		int32x4_t h2 = NV_VV_VV(Hx, Hx, Hy, Hy, 31);
		int32x4_t M = vaddq_s32(one29, h2);
		int32x4_t Bn = vsubq_s32(nI, P2);
		int32x4_t sx = NV_VV_VV(M, T, Bn, Hx, 30);
		int32x4_t sy = NV_VV_VC(Bn, Hy, M, c0, 0, 30);
		int32x4_t sz = vsubq_s32(one30, M);
		uint32x4_t fb, dv, ok;
		int32x4_t d, nu, nw, xr, u, w, ii, jj, ic, jc;
		uint32x4_t id;

		sz = vaddq_s32(NV_NARROW(MULL_C(sz, c0, 1), MULL_C_HIGH(sz, c0, 1), 30),
			       P2);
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
		d = nv_d(sy, sz, c0, nkd);
		nw = NV_VC_VC(sy, c1, 0, sz, 1, 32);
		nu = NV_VV_VC(G, sy, sx, c1, 2, 32);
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
	cnt->fallback += SUM_U32(cfb);
	cnt->dive += SUM_U32(cdv);
	cnt->clamped += (uint64_t)x - SUM_U32(cok);
	return x;
}

int rfixed_fast_neon(const fastrow *f, int n, const int32_t *hx,
		     const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	return RF_SPECIALISE(fast_neon_n, f, f, n, hx, hy, idx, cnt);
}
#undef NV_MULS
#undef NV_VC_VC
#undef NV_VV_VC
#undef NV_VV_VV
#undef NV_NARROW

/*
 * The reflectance, fresnel_px of kernels.h, four pixels a pass: the
 * int32 lanes widen into two int64x2 halves for B and for the products
 * (smull, umull: kernels.h's bounds keep every operand within 32 bits:
 * |t'|, |h| in Q30 and Q24, aa < 2^32, mm < 2^30, the shifted B < 2^32).
 * NEON has no 64-bit clz: the leading zeros of den come from the clz of
 * its two 32-bit words (den >= 2^24, so the low word is nonzero when the
 * high one is zero).  No 64-bit compare either (32-bit ARM lacks it): B's
 * clamp at 0 masks by its sign, and c < 2^31.5 is clamped as a uint32.
 * The tables are read one entry at a time, as in the AVX2 kernel.
 */
static inline int32x4_t fz_slopes4_neon(const int32_t *raw, int32x4_t pre,
					int32x4_t npre, int32x4_t nrs,
					int32x4_t ls)
{
	const int32x4_t lim = vdupq_n_s32(FZ_LIM), nlim = vdupq_n_s32(-FZ_LIM);
	int32x4_t v = vmaxq_s32(vminq_s32(vld1q_s32(raw), pre), npre);

	v = vshlq_s32(vshlq_s32(v, nrs), ls);
	return vmaxq_s32(vminq_s32(v, lim), nlim);
}

/* Four reflectances, into refl[0 .. 3]; t01, t23 the ramp's lanes. */
static inline __attribute__((always_inline)) void
fz_quad_neon(int64x2_t t01, int64x2_t t23, int32x4_t hx, int32x4_t hy,
	     int32x2_t ty, int64x2_t isb, int64x2_t kk, uint16_t *refl)
{
	const uint32x4_t one = vdupq_n_u32(1), one24 = vdupq_n_u32(FX_ONE24),
			 one30 = vdupq_n_u32(FX_ONE30), two = vdupq_n_u32(2);
	int32x2_t txl = vshrn_n_s64(t01, 16), txh = vshrn_n_s64(t23, 16);
	int32x2_t hxl = vget_low_s32(hx), hxh = vget_high_s32(hx);
	int32x2_t hyl = vget_low_s32(hy), hyh = vget_high_s32(hy);
	int64x2_t bl = vmlal_s32(vmlal_s32(isb, txl, hxl), ty, hyl);
	int64x2_t bh = vmlal_s32(vmlal_s32(isb, txh, hxh), ty, hyh);
	uint32x4_t aa = vorrq_u32(
		vcombine_u32(vshrn_n_u64(vreinterpretq_u64_s64(
						 vmlal_s32(kk, txl, txl)), 30),
			     vshrn_n_u64(vreinterpretq_u64_s64(
						 vmlal_s32(kk, txh, txh)), 30)),
		one);
	uint32x4_t mm = vaddq_u32(
		vcombine_u32(vshrn_n_u64(vreinterpretq_u64_s64(vmlal_s32(
						 vmull_s32(hxl, hxl), hyl, hyl)), 24),
			     vshrn_n_u64(vreinterpretq_u64_s64(vmlal_s32(
						 vmull_s32(hxh, hxh), hyh, hyh)), 24)),
		one24);
	uint64x2_t dl = vmull_u32(vget_low_u32(aa), vget_low_u32(mm));
	uint64x2_t dh = vmull_u32(vget_high_u32(aa), vget_high_u32(mm));
	uint32x4x2_t w = vuzpq_u32(vreinterpretq_u32_u64(dl),
				   vreinterpretq_u32_u64(dh));
	/* clz of den: the high word's, plus the low word's if it is 0 */
	uint32x4_t lz = vaddq_u32(vclzq_u32(w.val[1]),
				  vandq_u32(vceqq_u32(w.val[1], vdupq_n_u32(0)),
					    vclzq_u32(w.val[0])));
	int32x4_t z = vreinterpretq_s32_u32(
		vsubq_u32(vbicq_u32(lz, one), two)); /* even, 0 .. 36 */
	int32x4_t ne = vsubq_s32(vshrq_n_s32(z, 1), vdupq_n_s32(30));
	uint32x4_t ix, y, c;

	dl = vshlq_u64(dl, vmovl_s32(vget_low_s32(z)));
	dh = vshlq_u64(dh, vmovl_s32(vget_high_s32(z)));
	ix = vsubq_u32(vshrq_n_u32(vcombine_u32(vshrn_n_u64(dl, 32),
						vshrn_n_u64(dh, 32)),
				   60 - FX_RSQRT_BITS - 32),
		       vdupq_n_u32(1u << FX_RSQRT_BITS));
	y = vsetq_lane_u32(fx_rsqrt_table[vgetq_lane_u32(ix, 0)], vdupq_n_u32(0), 0);
	y = vsetq_lane_u32(fx_rsqrt_table[vgetq_lane_u32(ix, 1)], y, 1);
	y = vsetq_lane_u32(fx_rsqrt_table[vgetq_lane_u32(ix, 2)], y, 2);
	y = vsetq_lane_u32(fx_rsqrt_table[vgetq_lane_u32(ix, 3)], y, 3);
	/* max(B, 0) by B's sign, times 8, shifted right by 30 - z / 2 */
	bl = vshlq_n_s64(vbicq_s64(bl, vshrq_n_s64(bl, 63)), 3);
	bh = vshlq_n_s64(vbicq_s64(bh, vshrq_n_s64(bh, 63)), 3);
	bl = vshlq_s64(bl, vmovl_s32(vget_low_s32(ne)));
	bh = vshlq_s64(bh, vmovl_s32(vget_high_s32(ne)));
	c = vcombine_u32(vmovn_u64(vreinterpretq_u64_s64(bl)),
			 vmovn_u64(vreinterpretq_u64_s64(bh)));
	c = vcombine_u32(vshrn_n_u64(vmull_u32(vget_low_u32(c), vget_low_u32(y)), 16),
			 vshrn_n_u64(vmull_u32(vget_high_u32(c), vget_high_u32(y)), 16));
	c = vshrq_n_u32(vminq_u32(c, one30), 30 - FX_SCHLICK_BITS);
	refl[0] = fx_schlick_table[vgetq_lane_u32(c, 0)];
	refl[1] = fx_schlick_table[vgetq_lane_u32(c, 1)];
	refl[2] = fx_schlick_table[vgetq_lane_u32(c, 2)];
	refl[3] = fx_schlick_table[vgetq_lane_u32(c, 3)];
}

int rfixed_fresnel_neon(const fzrow *f, int n, const int32_t *hx,
			const int32_t *hy, uint16_t *refl)
{
	const int32x2_t ty = vdup_n_s32(f->ty);
	const int64x2_t isb = vdupq_n_s64((int64_t)f->is * FX_ONE24),
			kk = vdupq_n_s64(f->kk), d4 = vdupq_n_s64(4 * f->dtx);
	const int32x4_t pre = vdupq_n_s32(f->pre), npre = vdupq_n_s32(-f->pre),
			nrs = vdupq_n_s32(-f->rs), ls = vdupq_n_s32(f->ls);
	const int64_t tl[4] = { f->tx46, f->tx46 + f->dtx, f->tx46 + 2 * f->dtx,
				f->tx46 + 3 * f->dtx };
	int64x2_t t01 = vld1q_s64(tl), t23 = vld1q_s64(tl + 2);
	int x;

	for (x = 0; x + 4 <= n; x += 4) {
		fz_quad_neon(t01, t23, fz_slopes4_neon(hx + x, pre, npre, nrs, ls),
			     fz_slopes4_neon(hy + x, pre, npre, nrs, ls), ty, isb,
			     kk, refl + x);
		t01 = vaddq_s64(t01, d4);
		t23 = vaddq_s64(t23, d4);
	}
	return x;
}
/*
 * The sphere's fast path (kernels_c.c, sf_pixel and
 * rfixed_sphere_slopes_tail), four pixels a vector; the table look-ups
 * lane by lane.
 */
#define SF_MULS(a, b, k)                                                     \
	vcombine_s32(vshrn_n_s64(vmull_s32(vget_low_s32(a), vget_low_s32(b)), \
				 (k)),                                       \
		     vshrn_n_s64(MULL_HIGH((a), (b)), (k)))

static inline int32x4_t nv_mac3(int32x4_t a, int32x4_t b, int32x4_t c,
				int32x4_t d, int32x4_t e, int32x4_t f,
				int64x2_t negsh)
{
	int64x2_t lo = vmlal_s32(vmlal_s32(vmull_s32(vget_low_s32(a),
						     vget_low_s32(b)),
					   vget_low_s32(c), vget_low_s32(d)),
				 vget_low_s32(e), vget_low_s32(f));
	int64x2_t hi = MLAL_HIGH(MLAL_HIGH(MULL_HIGH(a, b), c, d), e, f);

	return vcombine_s32(vmovn_s64(vshlq_s64(lo, negsh)),
			    vmovn_s64(vshlq_s64(hi, negsh)));
}

/* (a b) >> k for a shift k in a register (negsh = -k). */
static inline int32x4_t nv_muls_v(int32x4_t a, int32x4_t b, int64x2_t negsh)
{
	return vcombine_s32(
		vmovn_s64(vshlq_s64(vmull_s32(vget_low_s32(a), vget_low_s32(b)),
				    negsh)),
		vmovn_s64(vshlq_s64(MULL_HIGH(a, b), negsh)));
}

int rfixed_sphere_slopes_neon(const sfslopes *s, int n, int32_t *hx,
			      int32_t *hy)
{
	const int32x4_t sb = vdupq_n_s32(-(32 - (int)s->bits)),
			sl = vdupq_n_s32(FX_COS_BITS - (int)s->bits),
			hs = vdupq_n_s32(-s->hs);
	const int64x2_t n30 = vdupq_n_s64(-30);
	const uint32x4_t half = vdupq_n_u32(1u << (31 - s->bits));
	int x;

	for (x = 0; x + 4 <= n; x += 4) {
		int32x4x2_t P = vld2q_s32((const int32_t *)(const void *)&s->pix[x]);
		int32x4_t T = P.val[0], U = P.val[1];
		int32x4_t rx = vdupq_n_s32(0), ry = rx;

		for (int k = 0; k < s->nwaves; k++) {
			uint32x4_t a = vmlaq_n_u32(
				vmulq_n_u32(vreinterpretq_u32_s32(T), s->xhi[k]),
				vreinterpretq_u32_s32(U), s->yhi[k]);
			int32x4_t b = nv_mac2(T, vdupq_n_s32(s->xlo[k]), U,
					      vdupq_n_s32(s->ylo[k]), n30);
			uint32x4_t ph = vaddq_u32(
				vaddq_u32(vdupq_n_u32(s->base[k]), vshlq_n_u32(a, 2)),
				vreinterpretq_u32_s32(b));
			uint32x4_t ix = vshlq_u32(vshlq_u32(vaddq_u32(ph, half), sb), sl);
			int32_t cv[4];
			int32x4_t c;

			cv[0] = fx_cossin_c(fx_cossin_table[vgetq_lane_u32(ix, 0)]);
			cv[1] = fx_cossin_c(fx_cossin_table[vgetq_lane_u32(ix, 1)]);
			cv[2] = fx_cossin_c(fx_cossin_table[vgetq_lane_u32(ix, 2)]);
			cv[3] = fx_cossin_c(fx_cossin_table[vgetq_lane_u32(ix, 3)]);
			c = vld1q_s32(cv);
			rx = vmlaq_n_s32(rx, c, s->akx[k]);
			ry = vmlaq_n_s32(ry, c, s->aky[k]);
		}
		vst1q_s32(hx + x, vshlq_s32(rx, hs));
		vst1q_s32(hy + x, vshlq_s32(ry, hs));
	}
	return x;
}

static inline __attribute__((always_inline)) int
sphere_fast_neon_n(const sfrow *f, int n, const int32_t *hx, const int32_t *hy,
		   uint32_t *idx, fastcount *cnt, const int newton)
{
	const int64x2_t n18 = vdupq_n_s64(-18), n24 = vdupq_n_s64(-24),
			n30 = vdupq_n_s64(-30), n31 = vdupq_n_s64(-31),
			nkr = vdupq_n_s64(-f->kr), nkr6 = vdupq_n_s64(-(f->kr + 6));
	const int32x4_t I = vdupq_n_s32(f->I), nI = vdupq_n_s32(-f->I);
	const int32x4_t a1 = vdupq_n_s32(f->a1), a20 = vdupq_n_s32(f->a20),
			a21 = vdupq_n_s32(f->a21), b1 = vdupq_n_s32(f->b1),
			b20 = vdupq_n_s32(f->b20), b21 = vdupq_n_s32(f->b21),
			g1 = vdupq_n_s32(f->g1), g20 = vdupq_n_s32(f->g20),
			g21 = vdupq_n_s32(f->g21), f8 = vdupq_n_s32(f->f8);
	const int32x4_t one29 = vdupq_n_s32(1 << 29), one30 = vdupq_n_s32(1 << 30);
	const uint32x4_t two30 = vdupq_n_u32(0x80000000u); /* 2^31, wrapping */
	const int32x4_t zero = vdupq_n_s32(0), fmask = vdupq_n_s32((1 << 18) - 1);
	const int32x4_t offw = vdupq_n_s32(f->W * 128),
			offs = vdupq_n_s32(f->S * 128),
			wmax = vdupq_n_s32(f->W - 1), nab = vdupq_n_s32(-f->above),
			ab = vdupq_n_s32(f->above), m1 = vdupq_n_s32(-1);
	uint32x4_t cbad = vdupq_n_u32(0), cdv = cbad;
	int x;

	for (x = 0; x + 4 <= n; x += 4) {
		int32x4x2_t P = vld2q_s32((const int32_t *)(const void *)&f->pix[x]);
		int32x4_t T = P.val[0], U = P.val[1], R = vld1q_s32(f->r + x);
		int32x4_t Hx = vld1q_s32(hx + x), Hy = vld1q_s32(hy + x);
		int32x4_t P2 = nv_mac2(T, Hx, U, Hy, n30);
		int32x4_t h2 = nv_mac2(Hx, Hx, Hy, Hy, n31);
		int32x4_t M = vaddq_s32(one29, h2);
		int32x4_t Bn = vsubq_s32(nI, P2);
		int32x4_t sx = nv_mac2(M, T, Bn, Hx, n30);
		int32x4_t sy = nv_mac2(M, U, Bn, Hy, n30);
		int32x4_t sz0 = vaddq_s32(SF_MULS(vsubq_s32(one30, M), I, 30), P2);
		uint32x4_t water = vcgtq_s32(R, zero);
		int32x4_t sz = vmaxq_s32(sz0, zero);
		int32x4_t qz = SF_MULS(sz, U, 30), qx = SF_MULS(sx, U, 30),
			  qt = SF_MULS(sy, T, 30);
		int32x4_t dn = nv_mac3(sy, a1, sz, a20, qz, a21, n30);
		int32x4_t nw = nv_mac3(sy, b1, sz, b20, qz, b21, n30);
		int32x4_t nu = nv_mac3(qt, g1, sx, g20, qx, g21, n30);
		int32x4_t d = nv_muls_v(dn, R, nkr), x0 = nv_muls_v(nu, R, nkr6),
			  y0 = nv_muls_v(nw, R, nkr6);
		int32x4_t xr, X, Y, s2, g0, gd, g, u, w, ii, jj, ic, jc, top;
		uint32x4_t ok, k, id;
		int32_t t0[4], t1[4], tp[4];

		xr = vreinterpretq_s32_u32(vsubq_u32(two30, vreinterpretq_u32_s32(d)));
		for (int j = 0; j < newton; j++) {
			int32x4_t y = SF_MULS(d, xr, 30);

			y = vreinterpretq_s32_u32(
				vsubq_u32(two30, vreinterpretq_u32_s32(y)));
			xr = SF_MULS(xr, y, 30);
		}
		X = SF_MULS(x0, xr, 30);
		Y = SF_MULS(y0, xr, 30);
		s2 = nv_mac2(X, X, Y, Y, n24);
		/* r = 0 (a sky pixel): any lane value, index 0 for the table */
		k = vandq_u32(vshrq_n_u32(vreinterpretq_u32_s32(s2), 18), water);
		t0[0] = fx_atanr_table[vgetq_lane_u32(k, 0)];
		t1[0] = fx_atanr_table[vgetq_lane_u32(k, 0) + 1];
		t0[1] = fx_atanr_table[vgetq_lane_u32(k, 1)];
		t1[1] = fx_atanr_table[vgetq_lane_u32(k, 1) + 1];
		t0[2] = fx_atanr_table[vgetq_lane_u32(k, 2)];
		t1[2] = fx_atanr_table[vgetq_lane_u32(k, 2) + 1];
		t0[3] = fx_atanr_table[vgetq_lane_u32(k, 3)];
		t1[3] = fx_atanr_table[vgetq_lane_u32(k, 3) + 1];
		g0 = vld1q_s32(t0);
		gd = vsubq_s32(vld1q_s32(t1), g0);
		g = vaddq_s32(g0, nv_muls_v(gd, vandq_s32(s2, fmask), n18));
		u = nv_muls_v(SF_MULS(X, g, 30), f8, n24);
		w = nv_muls_v(SF_MULS(Y, g, 30), f8, n24);
		ii = vshrq_n_s32(vaddq_s32(u, offw), 8);
		jj = vshrq_n_s32(vsubq_s32(offs, w), 8);
		ic = vminq_s32(vmaxq_s32(ii, zero), wmax);
		tp[0] = f->top[vgetq_lane_s32(ic, 0)];
		tp[1] = f->top[vgetq_lane_s32(ic, 1)];
		tp[2] = f->top[vgetq_lane_s32(ic, 2)];
		tp[3] = f->top[vgetq_lane_s32(ic, 3)];
		top = vld1q_s32(tp);
		jc = vminq_s32(vmaxq_s32(jj, nab), vaddq_s32(top, m1));
		ok = vandq_u32(vceqq_s32(ic, ii), vceqq_s32(jc, jj));
		id = vmlaq_n_u32(vreinterpretq_u32_s32(ic),
				 vreinterpretq_u32_s32(vaddq_s32(jc, ab)),
				 (uint32_t)f->W);
		id = vbslq_u32(water, id, vdupq_n_u32(UINT32_MAX));
		vst1q_u32(idx + x, id);
		cbad = vsubq_u32(cbad, vbicq_u32(water, ok));
		cdv = vsubq_u32(cdv, vandq_u32(vcltq_s32(sz0, zero), water));
	}
	cnt->clamped += SUM_U32(cbad);
	cnt->dive += SUM_U32(cdv);
	return x;
}

int rfixed_sphere_fast_neon(const sfrow *f, int n, const int32_t *hx,
			    const int32_t *hy, uint32_t *idx, fastcount *cnt)
{
	return f->newton == 1
		       ? sphere_fast_neon_n(f, n, hx, hy, idx, cnt, 1)
		       : sphere_fast_neon_n(f, n, hx, hy, idx, cnt, 2);
}

#undef SF_MULS

#endif
