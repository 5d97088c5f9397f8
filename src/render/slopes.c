/*
 * slopes.c - the slope stage: the portable kernel, which defines it, and
 * the choice of a kernel set's (slopes.h).
 */
#include "render/slopes.h"

/* A raw slope shifted by hs (right; left if negative): to Q30 for the fixed
 * engine's fast path, where |h| <= 1/2 keeps it in range. */
static inline int32_t hq30(int32_t raw, int hs)
{
	return hs >= 0 ? raw >> hs : raw * (int32_t)(1 << -hs);
}

void slopes_c(const tables *t, const tables_row *row, turn32_t *ph,
	      unsigned bits, int nb, int hs, int32_t *hx, int32_t *hy)
{
	for (int b = 0; b < nb; b++, hx += TABLES_BLOCK, hy += TABLES_BLOCK) {
		for (int j = 0; j < TABLES_BLOCK; j++)
			hx[j] = hy[j] = 0;
		for (int k = 0; k < t->nwaves; k++) {
			const int16_t *rx = row->rot + k * 4 * TABLES_BLOCK;
			const int16_t *ry = rx + 2 * TABLES_BLOCK;
			uint32_t v = slopes_cos_sin(ph[k], bits);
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

slopes_kernel *slopes_for(simd_set s)
{
	switch (s) {
#if SIMD_X86
	case SIMD_SSE2:
		return slopes_sse2;
	case SIMD_AVX2:
	case SIMD_AVX512:
		return slopes_avx2;
#endif
#if SIMD_ARM_NEON
	case SIMD_NEON:
		return slopes_neon;
#endif
	default:
		return slopes_c;
	}
}

void slopes_chunk(const tables *t, const tables_row *row,
		  const turn32_t *time, unsigned cos_bits, simd_set simd,
		  int x0, int n, int32_t *hx, int32_t *hy)
{
	turn32_t ph[SCENE_MAX_WAVES];

	slopes_row_phases(t, row, time, row->first + x0, ph);
	slopes_for(simd)(t, row, ph,
			 cos_bits ? (cos_bits > FX_COS_BITS ? FX_COS_BITS : cos_bits)
				  : FX_COS_BITS,
			 (n + TABLES_BLOCK - 1) / TABLES_BLOCK, 0, hx, hy);
}
