/*
 * kernels_avx2.c - the fixed renderer's AVX2 kernels: the fast geometry
 * and the reflectance, each compiled for AVX2 by a target
 * attribute and run only where the CPU has it.
 */
#include "render/fixed/kernels.h"

#if SIMD_X86
#include <immintrin.h>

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

__attribute__((target("avx2"))) int
rfixed_fast_avx2(const fastrow *f, int n, const int32_t *hx, const int32_t *hy,
	  uint32_t *idx, fastcount *cnt)
{
	return RF_SPECIALISE(fast_avx2_n, f, f, n, hx, hy, idx, cnt);
}
#undef AV_MULS
#undef AV_MAC2

/*
 * The reflectance, fresnel_px of kernels.h, four pixels in 64-bit lanes.
 * Every product is a 32 x 32 -> 64-bit one (vpmuldq, vpmuludq: the bounds
 * of kernels.h keep the operands within 32 bits: |t'|, |h| in Q30 and
 * Q24, aa < 2^32, mm < 2^30, the shifted B < 2^32); the even shift that
 * normalises den is found by five conditional shifts (AVX2 has no 64-bit
 * lzcnt), which give den << z exactly.  The table entries are loaded and
 * the results stored one by one: faster than vpgather here (measured:
 * docs/accuracy.md), and not at the mercy of microcode that slows gathers
 * down.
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

FZ_TARGET_AVX2 int rfixed_fresnel_avx2(const fzrow *f, int n, const int32_t *hx,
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
 * The sphere's fast path (kernels_c.c, sf_pixel and
 * rfixed_sphere_slopes_tail), four pixels per vector as fast_avx2_n: a
 * pixel's (T, U) pair is one 64-bit lane, T in its low half, so vpmuldq
 * takes T and, after a 32-bit shift, U.
 */
#define SF_TARGET __attribute__((target("avx2")))
#define SF_MULS(a, b, k) _mm256_srli_epi64(_mm256_mul_epi32((a), (b)), (k))
#define SF_MAC2(a, b, c, d, k)                                              \
	_mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32((a), (b)),        \
					   _mm256_mul_epi32((c), (d))),       \
			  (k))
#define SF_MAC3(a, b, c, d, e, f, k)                                        \
	_mm256_srli_epi64(                                                   \
		_mm256_add_epi64(_mm256_add_epi64(_mm256_mul_epi32((a), (b)), \
						  _mm256_mul_epi32((c), (d))), \
				 _mm256_mul_epi32((e), (f))),                 \
		(k))

/* Four int32 as the low halves of 64-bit lanes, and back. */
SF_TARGET static inline __m256i sf_load4(const int32_t *p)
{
	return _mm256_cvtepi32_epi64(
		_mm_loadu_si128((const __m128i *)(const void *)p));
}

SF_TARGET static inline void sf_store4(void *p, __m256i v)
{
	const __m256i pack = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);

	_mm_storeu_si128((__m128i *)p,
			 _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(v, pack)));
}

/*
 * The slopes eight pixels a vector: lane order 0 4 1 5 2 6 3 7 (pixel x
 * and x + 4 of a 64-bit lane's halves), so that the 64-bit products take
 * the even and then the odd halves, and one permutation restores the
 * order at the store.
 */
SF_TARGET int rfixed_sphere_slopes_avx2(const sfslopes *s, int n, int32_t *hx,
					int32_t *hy)
{
	const __m128i sb = _mm_cvtsi32_si128(32 - (int)s->bits),
		      sl = _mm_cvtsi32_si128(FX_COS_BITS - (int)s->bits),
		      hs = _mm_cvtsi32_si128(s->hs);
	const __m256i half = _mm256_set1_epi32((int32_t)(1u << (31 - s->bits))),
		      order = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
	int x;

	for (x = 0; x + 8 <= n; x += 8) {
		__m256i v0 = _mm256_loadu_si256(
			(const __m256i *)(const void *)&s->pix[x]);
		__m256i v1 = _mm256_loadu_si256(
			(const __m256i *)(const void *)&s->pix[x + 4]);
		__m256i T = _mm256_blend_epi32(v0, _mm256_slli_epi64(v1, 32), 0xaa);
		__m256i U = _mm256_blend_epi32(_mm256_srli_epi64(v0, 32), v1, 0xaa);
		__m256i To = _mm256_srli_epi64(T, 32), Uo = _mm256_srli_epi64(U, 32);
		__m256i rx = _mm256_setzero_si256(), ry = rx;

		for (int k = 0; k < s->nwaves; k++) {
			__m256i xl = _mm256_set1_epi32(s->xlo[k]),
				yl = _mm256_set1_epi32(s->ylo[k]);
			__m256i a = _mm256_add_epi32(
				_mm256_mullo_epi32(T, _mm256_set1_epi32((int32_t)s->xhi[k])),
				_mm256_mullo_epi32(U, _mm256_set1_epi32((int32_t)s->yhi[k])));
			__m256i be = SF_MAC2(T, xl, U, yl, 30),
				bo = SF_MAC2(To, xl, Uo, yl, 30);
			__m256i b = _mm256_blend_epi32(be, _mm256_slli_epi64(bo, 32), 0xaa);
			__m256i ph = _mm256_add_epi32(
				_mm256_add_epi32(_mm256_set1_epi32((int32_t)s->base[k]),
						 _mm256_slli_epi32(a, 2)),
				b);
			__m256i ix = _mm256_sll_epi32(
				_mm256_srl_epi32(_mm256_add_epi32(ph, half), sb), sl);
			__m256i v = _mm256_i32gather_epi32(
				(const int *)(const void *)fx_cossin_table, ix, 4);
			__m256i c = _mm256_srai_epi32(_mm256_slli_epi32(v, 16), 16);

			rx = _mm256_add_epi32(rx, _mm256_mullo_epi32(
							  c, _mm256_set1_epi32(s->akx[k])));
			ry = _mm256_add_epi32(ry, _mm256_mullo_epi32(
							  c, _mm256_set1_epi32(s->aky[k])));
		}
		_mm256_storeu_si256((__m256i *)(void *)(hx + x),
				    _mm256_permutevar8x32_epi32(
					    _mm256_sra_epi32(rx, hs), order));
		_mm256_storeu_si256((__m256i *)(void *)(hy + x),
				    _mm256_permutevar8x32_epi32(
					    _mm256_sra_epi32(ry, hs), order));
	}
	return x;
}

SF_TARGET static inline __attribute__((always_inline)) int
sphere_fast_avx2_n(const sfrow *f, int n, const int32_t *hx, const int32_t *hy,
		   uint32_t *idx, fastcount *cnt, const int newton)
{
	const __m128i skr = _mm_cvtsi32_si128(f->kr),
		      skr6 = _mm_cvtsi32_si128(f->kr + 6);
	const __m256i I = _mm256_set1_epi32(f->I), nI = _mm256_set1_epi32(-f->I);
	const __m256i a1 = _mm256_set1_epi32(f->a1), a20 = _mm256_set1_epi32(f->a20),
		      a21 = _mm256_set1_epi32(f->a21), b1 = _mm256_set1_epi32(f->b1),
		      b20 = _mm256_set1_epi32(f->b20), b21 = _mm256_set1_epi32(f->b21),
		      g1 = _mm256_set1_epi32(f->g1), g20 = _mm256_set1_epi32(f->g20),
		      g21 = _mm256_set1_epi32(f->g21), f8 = _mm256_set1_epi32(f->f8);
	const __m256i one29 = _mm256_set1_epi32(1 << 29),
		      one30 = _mm256_set1_epi32(1 << 30),
		      two30 = _mm256_set1_epi32(INT32_MIN); /* 2^31, wrapping */
	const __m256i zero = _mm256_setzero_si256(),
		      lo = _mm256_set1_epi64x(0xffffffff),
		      fmask = _mm256_set1_epi32((1 << 18) - 1);
	const __m256i offw = _mm256_set1_epi32(f->W * 128),
		      offs = _mm256_set1_epi32(f->S * 128),
		      wmax = _mm256_set1_epi32(f->W - 1),
		      nab = _mm256_set1_epi32(-f->above),
		      ab = _mm256_set1_epi32(f->above), wv = _mm256_set1_epi32(f->W),
		      sky = _mm256_set1_epi32(-1);
	__m256i cbad = zero, cdv = zero;
	int x;

	for (x = 0; x + 4 <= n; x += 4) {
		__m256i P = _mm256_loadu_si256(
			(const __m256i *)(const void *)&f->pix[x]);
		__m256i T = P, U = _mm256_srli_epi64(P, 32), R = sf_load4(f->r + x);
		__m256i Hx = sf_load4(hx + x), Hy = sf_load4(hy + x);
		__m256i P2, h2, M, Bn, sx, sy, sz, qz, qx, qt, dn, nw, nu, d, x0, y0;
		__m256i xr, X, Y, s2, k, g0, g1v, g, u, w, ii, jj, ic, jc, top, ok,
			id, water;
		int32_t c4[8];

		P2 = SF_MAC2(T, Hx, U, Hy, 30);
		h2 = SF_MAC2(Hx, Hx, Hy, Hy, 31);
		M = _mm256_add_epi32(one29, h2);
		Bn = _mm256_sub_epi32(nI, P2);
		sx = SF_MAC2(M, T, Bn, Hx, 30);
		sy = SF_MAC2(M, U, Bn, Hy, 30);
		sz = _mm256_add_epi32(SF_MULS(_mm256_sub_epi32(one30, M), I, 30), P2);
		water = _mm256_cmpgt_epi32(R, zero);
		cdv = _mm256_sub_epi32(cdv, _mm256_and_si256(_mm256_cmpgt_epi32(zero, sz),
							     water));
		sz = _mm256_max_epi32(sz, zero);
		qz = SF_MULS(sz, U, 30);
		qx = SF_MULS(sx, U, 30);
		qt = SF_MULS(sy, T, 30);
		dn = SF_MAC3(sy, a1, sz, a20, qz, a21, 30);
		nw = SF_MAC3(sy, b1, sz, b20, qz, b21, 30);
		nu = SF_MAC3(qt, g1, sx, g20, qx, g21, 30);
		d = _mm256_srl_epi64(_mm256_mul_epi32(dn, R), skr);
		x0 = _mm256_srl_epi64(_mm256_mul_epi32(nu, R), skr6);
		y0 = _mm256_srl_epi64(_mm256_mul_epi32(nw, R), skr6);
		xr = _mm256_sub_epi32(two30, d);
		for (int j = 0; j < newton; j++)
			xr = SF_MULS(xr, _mm256_sub_epi32(two30, SF_MULS(d, xr, 30)),
				     30);
		X = SF_MULS(x0, xr, 30);
		Y = SF_MULS(y0, xr, 30);
		s2 = SF_MAC2(X, X, Y, Y, 24);
		/* r = 0 (a sky pixel): any lane value, index 0 for the table */
		k = _mm256_and_si256(_mm256_and_si256(_mm256_srli_epi32(s2, 18), lo),
				     water);
		g0 = _mm256_cvtepi32_epi64(_mm256_i64gather_epi32(fx_atanr_table, k, 4));
		g1v = _mm256_cvtepi32_epi64(
			_mm256_i64gather_epi32(fx_atanr_table + 1, k, 4));
		g = _mm256_add_epi32(g0, SF_MULS(_mm256_sub_epi32(g1v, g0),
						 _mm256_and_si256(s2, fmask), 18));
		u = SF_MULS(SF_MULS(X, g, 30), f8, 24);
		w = SF_MULS(SF_MULS(Y, g, 30), f8, 24);
		ii = _mm256_srai_epi32(_mm256_add_epi32(u, offw), 8);
		jj = _mm256_srai_epi32(_mm256_sub_epi32(offs, w), 8);
		ic = _mm256_min_epi32(_mm256_max_epi32(ii, zero), wmax);
		_mm256_storeu_si256((__m256i *)(void *)c4, ic);
		top = _mm256_setr_epi32(f->top[c4[0]], 0, f->top[c4[2]], 0,
					f->top[c4[4]], 0, f->top[c4[6]], 0);
		jc = _mm256_min_epi32(_mm256_max_epi32(jj, nab),
				      _mm256_add_epi32(top, sky));
		ok = _mm256_and_si256(_mm256_cmpeq_epi32(ic, ii),
				      _mm256_cmpeq_epi32(jc, jj));
		id = _mm256_add_epi32(_mm256_mul_epu32(_mm256_add_epi32(jc, ab), wv),
				      ic);
		id = _mm256_blendv_epi8(sky, id, water);
		sf_store4(idx + x, id);
		cbad = _mm256_sub_epi32(cbad, _mm256_andnot_si256(ok, water));
	}
	{
		int64_t v[4];

		_mm256_storeu_si256((__m256i *)(void *)v, _mm256_and_si256(cbad, lo));
		cnt->clamped += (uint64_t)(v[0] + v[1] + v[2] + v[3]);
		_mm256_storeu_si256((__m256i *)(void *)v, _mm256_and_si256(cdv, lo));
		cnt->dive += (uint64_t)(v[0] + v[1] + v[2] + v[3]);
	}
	return x;
}

SF_TARGET int rfixed_sphere_fast_avx2(const sfrow *f, int n, const int32_t *hx,
				      const int32_t *hy, uint32_t *idx,
				      fastcount *cnt)
{
	return f->newton == 1
		       ? sphere_fast_avx2_n(f, n, hx, hy, idx, cnt, 1)
		       : sphere_fast_avx2_n(f, n, hx, hy, idx, cnt, 2);
}
#undef SF_MULS
#undef SF_MAC2
#undef SF_MAC3
#undef SF_TARGET

#endif
