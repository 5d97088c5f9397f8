/*
 * kernels_avx512.c - the fixed renderer's AVX-512 kernels: the fast
 * geometry (AVX-512F) and the reflectance (AVX-512F and CD), eight pixels a
 * vector; the slope stage is AVX2's.
 */
#include "render/fixed/kernels.h"

#if SIMD_X86
#include <immintrin.h>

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

RF_AVX512 int rfixed_fast_avx512(const fastrow *f, int n, const int32_t *hx,
				 const int32_t *hy, uint32_t *idx,
				 fastcount *cnt)
{
	return RF_SPECIALISE(fast_avx512_n, f, f, n, hx, hy, idx, cnt);
}
#undef AZ_MULS
#undef AZ_MAC2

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

FZ_TARGET_AVX512 int rfixed_fresnel_avx512(const fzrow *f, int n,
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

/*
 * AVX-512F with CD: exact.c's rectilinear pixel in eight 64-bit lanes,
 * every step the C one (kernels.h, exrow): the products are 32 x 32-bit
 * ones (vpmuldq; the ray, the slopes and the coefficients fit int32 by
 * exact.c's bounds), the normalisations vplzcntq, the shifts per lane
 * vpsravq / vpsllvq (which, like shr_any, give the sign from 64 on), the
 * reciprocal a gather.  Two products have a 33-bit factor: r (e >> 23),
 * r < 2^32 unsigned, takes the unsigned product less r 2^32 where e < 0;
 * ru fu (|ru| <= 2^32, fu >= 0) is lo fu + (hi fu) 2^32.  A lane whose
 * ray falls back (s_y <= 0) or whose ratio saturates (shl_sat, or |Nu|,
 * |Nw| reaching 2^31 after the shift) goes to redo for C.
 */
#define RX_AVX512 __attribute__((target("avx512f,avx512cd")))

RX_AVX512 static inline __attribute__((always_inline)) __m512i
rx_mac(__m512i a, __m512i m, __m128i e)
{
	return _mm512_sra_epi64(_mm512_mul_epi32(a, m), e);
}

/* x fu >> sh for |x| <= 2^32 and 0 <= fu < 2^31. */
RX_AVX512 static inline __attribute__((always_inline)) __m512i
rx_mul33(__m512i x, __m512i fu, __m128i sh)
{
	__m512i hi = _mm512_mul_epi32(_mm512_srai_epi64(x, 32), fu);

	return _mm512_sra_epi64(
		_mm512_add_epi64(_mm512_mul_epu32(x, fu), _mm512_slli_epi64(hi, 32)),
		sh);
}

/* The C slope conversion: raw >> rs saturated to +-FX_SLOPE_MAX. */
RX_AVX512 static inline __attribute__((always_inline)) __m512i
rx_slope(const int32_t *raw, __m128i rs)
{
	const __m512i lim = _mm512_set1_epi64(FX_SLOPE_MAX * FX_ONE24);
	__m512i v = _mm512_cvtepi32_epi64(
		_mm256_loadu_si256((const __m256i *)(const void *)raw));

	v = _mm512_sra_epi64(v, rs);
	return _mm512_max_epi64(_mm512_min_epi64(v, lim), _mm512_sub_epi64(_mm512_setzero_si512(), lim));
}

RX_AVX512 int rfixed_exact_avx512(const exrow *e, int n, const int32_t *hx,
				  const int32_t *hy, uint32_t *idx,
				  exactcount *cnt, uint16_t *redo, int *nredo)
{
	const __m512i zero = _mm512_setzero_si512(),
		      one24 = _mm512_set1_epi64(FX_ONE24),
		      b31 = _mm512_set1_epi64((int64_t)1 << 31),
		      two55 = _mm512_set1_epi64((int64_t)1 << 55),
		      rmask = _mm512_set1_epi64(FX_RECIP_SIZE - 1);
	const __m512i ty = _mm512_set1_epi64(e->ty), is = _mm512_set1_epi64(e->is);
	uint32_t aty = e->ty < 0 ? -(uint32_t)e->ty : (uint32_t)e->ty;
	const __m512i mrow = _mm512_set1_epi64(
		aty > (uint32_t)e->is ? aty : (uint32_t)e->is);
	const __m512i a1 = _mm512_set1_epi64(e->a1), a2 = _mm512_set1_epi64(e->a2),
		      b1 = _mm512_set1_epi64(e->b1), b2 = _mm512_set1_epi64(e->b2),
		      g1 = _mm512_set1_epi64(e->g1), g2 = _mm512_set1_epi64(e->g2);
	const __m128i ea1 = _mm_cvtsi32_si128(e->ea1), ea2 = _mm_cvtsi32_si128(e->ea2),
		      eb1 = _mm_cvtsi32_si128(e->eb1), eb2 = _mm_cvtsi32_si128(e->eb2),
		      eg1 = _mm_cvtsi32_si128(e->eg1), eg2 = _mm_cvtsi32_si128(e->eg2),
		      rs = _mm_cvtsi32_si128(e->rs), fus = _mm_cvtsi32_si128(e->fus),
		      fqs = _mm_cvtsi32_si128(e->fqs);
	const __m512i ws = _mm512_set1_epi64(e->ws), c34 = _mm512_set1_epi64(34),
		      c40 = _mm512_set1_epi64(40);
	const __m512i fu = _mm512_set1_epi64(e->fu), fq = _mm512_set1_epi64(e->fq),
		      offw = _mm512_set1_epi64((int64_t)e->W * 128),
		      offs = _mm512_set1_epi64((int64_t)e->S * 128),
		      wmax = _mm512_set1_epi64(e->W - 1),
		      jlo = _mm512_set1_epi64(-e->above),
		      jhi = _mm512_set1_epi64(e->top - 1),
		      jadd = _mm512_set1_epi64(e->above), wv = _mm512_set1_epi64(e->W);
	const __m512i lane = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
	__m512i t46 = _mm512_add_epi64(
		_mm512_set1_epi64(e->tx),
		_mm512_setr_epi64(0, e->dtx, 2 * e->dtx, 3 * e->dtx, 4 * e->dtx,
				  5 * e->dtx, 6 * e->dtx, 7 * e->dtx));
	__m512i col = _mm512_add_epi64(_mm512_set1_epi64(e->i0), lane);
	const __m512i d8 = _mm512_set1_epi64(8 * e->dtx), c8 = _mm512_set1_epi64(8);
	int x;

	for (x = 0; x + 8 <= n; x += 8) {
		/* t'_x: (tx >> 16) as int32 */
		__m512i tx = _mm512_srai_epi64(_mm512_slli_epi64(t46, 16), 32);
		__m512i hxv = rx_slope(hx + x, rs), hyv = rx_slope(hy + x, rs);
		__m512i m = _mm512_max_epu64(_mm512_abs_epi64(tx), mrow);
		__m512i k = _mm512_maskz_mov_epi64(
			_mm512_test_epi64_mask(m, m),
			_mm512_max_epi64(_mm512_sub_epi64(_mm512_lzcnt_epi64(m), c34),
					 zero));
		__m512i txk = _mm512_sllv_epi64(tx, k), tyk = _mm512_sllv_epi64(ty, k),
			isk = _mm512_sllv_epi64(is, k);
		__m512i h2 = _mm512_srai_epi64(
			_mm512_add_epi64(_mm512_mul_epi32(hxv, hxv),
					 _mm512_mul_epi32(hyv, hyv)),
			24);
		__m512i P = _mm512_srai_epi64(
			_mm512_add_epi64(_mm512_mul_epi32(txk, hxv),
					 _mm512_mul_epi32(tyk, hyv)),
			30);
		__m512i B = _mm512_add_epi64(P, _mm512_srai_epi64(isk, 6));
		__m512i M2 = _mm512_add_epi64(one24, h2);
		__m512i sx = _mm512_sub_epi64(
			_mm512_srai_epi64(_mm512_mul_epi32(M2, txk), 30),
			_mm512_slli_epi64(_mm512_srai_epi64(_mm512_mul_epi32(B, hxv), 24), 1));
		__m512i sy = _mm512_sub_epi64(
			_mm512_srai_epi64(_mm512_mul_epi32(M2, tyk), 30),
			_mm512_slli_epi64(_mm512_srai_epi64(_mm512_mul_epi32(B, hyv), 24), 1));
		__m512i sz = _mm512_add_epi64(
			_mm512_srai_epi64(_mm512_mul_epi32(_mm512_sub_epi64(one24, h2), isk),
					  30),
			_mm512_slli_epi64(P, 1));
		__mmask8 exc = _mm512_cmple_epi64_mask(sy, zero);
		__mmask8 dv = _mm512_cmplt_epi64_mask(sz, zero), ab, cl, pos, posw;
		__m512i dn, nw, nu, ee, sw, r, s, inv, ru, rw, ii, jj, id;

		sz = _mm512_max_epi64(sz, zero);
		dn = _mm512_sub_epi64(rx_mac(sy, a1, ea1), rx_mac(sz, a2, ea2));
		nw = _mm512_add_epi64(rx_mac(sy, b1, eb1), rx_mac(sz, b2, eb2));
		nu = _mm512_add_epi64(
			rx_mac(sy, _mm512_srai_epi64(_mm512_mul_epi32(tx, g1), 30), eg1),
			rx_mac(sx, g2, eg2));
		ab = _mm512_cmple_epi64_mask(dn, zero);
		/* ratios: dn to [2^23, 2^24) by e = 40 - clz */
		ee = _mm512_sub_epi64(c40, _mm512_lzcnt_epi64(dn));
		pos = _mm512_cmpge_epi64_mask(ee, zero);
		sw = _mm512_sub_epi64(ee, ws);
		posw = _mm512_cmpge_epi64_mask(sw, zero);
		exc |= (__mmask8)~ab &
		       (_mm512_mask_cmpge_epu64_mask(
				(__mmask8)~pos, _mm512_abs_epi64(nu),
				_mm512_srlv_epi64(b31, _mm512_sub_epi64(zero, ee))) |
			_mm512_mask_cmpge_epu64_mask(
				(__mmask8)~posw & _mm512_test_epi64_mask(nw, nw),
				_mm512_abs_epi64(nw),
				_mm512_srlv_epi64(b31, _mm512_sub_epi64(zero, sw))));
		dn = _mm512_mask_blend_epi64(pos, _mm512_sllv_epi64(dn, _mm512_sub_epi64(zero, ee)),
					     _mm512_srav_epi64(dn, ee));
		nu = _mm512_mask_blend_epi64(pos, _mm512_sllv_epi64(nu, _mm512_sub_epi64(zero, ee)),
					     _mm512_srav_epi64(nu, ee));
		nw = _mm512_mask_blend_epi64(posw, _mm512_sllv_epi64(nw, _mm512_sub_epi64(zero, sw)),
					     _mm512_srav_epi64(nw, sw));
		exc |= (__mmask8)~ab &
		       (_mm512_cmpge_epu64_mask(_mm512_abs_epi64(nu), b31) |
			_mm512_cmpge_epu64_mask(_mm512_abs_epi64(nw), b31));
		/* recip47 */
		r = _mm512_cvtepu32_epi64(_mm512_i64gather_epi32(
			_mm512_and_si512(_mm512_srli_epi64(dn, 23 - FX_RECIP_BITS), rmask),
			(const void *)fx_recip_table, 4));
		s = _mm512_srai_epi64(_mm512_sub_epi64(two55, _mm512_mul_epu32(dn, r)), 23);
		{
			__m512i p = _mm512_mul_epu32(r, s);

			p = _mm512_mask_sub_epi64(p, _mm512_cmplt_epi64_mask(s, zero), p,
						  _mm512_slli_epi64(r, 32));
			inv = _mm512_srai_epi64(_mm512_add_epi64(r, _mm512_srai_epi64(p, 32)),
						8);
		}
		ru = _mm512_srai_epi64(_mm512_mul_epi32(nu, inv), 23);
		rw = _mm512_srai_epi64(_mm512_mul_epi32(nw, inv), 23);
		ii = _mm512_srai_epi64(_mm512_add_epi64(rx_mul33(ru, fu, fus), offw), 8);
		jj = _mm512_srai_epi64(_mm512_sub_epi64(offs, rx_mul33(rw, fq, fqs)), 8);
		cl = _mm512_cmplt_epi64_mask(ii, zero) | _mm512_cmpgt_epi64_mask(ii, wmax) |
		     _mm512_cmplt_epi64_mask(jj, jlo) | _mm512_cmpgt_epi64_mask(jj, jhi);
		ii = _mm512_min_epi64(_mm512_max_epi64(ii, zero), wmax);
		jj = _mm512_min_epi64(_mm512_max_epi64(jj, jlo), jhi);
		id = _mm512_add_epi64(_mm512_mul_epu32(_mm512_add_epi64(jj, jadd), wv), ii);
		id = _mm512_mask_blend_epi64(ab, id, col);
		_mm256_storeu_si256((__m256i *)(void *)(idx + x), _mm512_cvtepi64_epi32(id));
		cnt->dive += (uint64_t)__builtin_popcount((unsigned)(dv & ~ab & ~exc));
		cnt->above += (uint64_t)__builtin_popcount((unsigned)(ab & ~exc));
		cnt->clamped += (uint64_t)__builtin_popcount((unsigned)(cl & ~ab & ~exc));
		for (unsigned q = exc; q; q &= q - 1)
			redo[(*nredo)++] = (uint16_t)(x + __builtin_ctz(q));
		t46 = _mm512_add_epi64(t46, d8);
		col = _mm512_add_epi64(col, c8);
	}
	return x;
}
#endif
