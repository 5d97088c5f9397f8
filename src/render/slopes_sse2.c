/*
 * slopes_sse2.c - the slope stage in SSE2: pmaddwd on four pixels a vector.
 */
#include "render/slopes.h"

#if SIMD_X86
#include <immintrin.h>

void slopes_sse2(const tables *t, const tables_row *row, turn32_t *ph,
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
			__m128i cs = _mm_set1_epi32(slopes_cs_bits(slopes_cos_sin(ph[k], bits)));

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
#endif
