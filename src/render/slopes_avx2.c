/*
 * slopes_avx2.c - the slope stage in AVX2: vpmaddwd on eight pixels a vector,
 * compiled for AVX2 by a target attribute and run only where the CPU has
 * it.
 */
#include "render/slopes.h"

#if SIMD_X86
#include <immintrin.h>

#define RF_V8 (TABLES_BLOCK / 8) /* AVX2 vectors of eight slopes a block */

__attribute__((target("avx2"))) void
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
			__m256i cs = _mm256_set1_epi32(slopes_cs_bits(slopes_cos_sin(ph[k], bits)));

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
