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
#endif
