/*
 * slopes_neon.c - the slope stage in NEON (aarch64, and 32-bit ARM built
 * with NEON): smull + addp on four pixels a vector.
 */
#include "render/slopes.h"

#if SIMD_ARM_NEON
#include <arm_neon.h>

/* aarch64's smull2 and addp on two vectors, and the same in 32-bit NEON:
 * the high halves' products, and (lo0 + lo1, lo2 + lo3, hi0 + hi1,
 * hi2 + hi3). */
#if defined(__aarch64__)
#define MULL_HIGH(a, b) vmull_high_s16((a), (b))
#define PAIR_SUMS(lo, hi) vpaddq_s32((lo), (hi))
#else
#define MULL_HIGH(a, b) vmull_s16(vget_high_s16(a), vget_high_s16(b))
#define PAIR_SUMS(lo, hi)                                              \
	vcombine_s32(vpadd_s32(vget_low_s32(lo), vget_high_s32(lo)), \
		     vpadd_s32(vget_low_s32(hi), vget_high_s32(hi)))
#endif

void slopes_neon(const tables *t, const tables_row *row, turn32_t *ph,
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
				vreinterpretq_s16_u32(vdupq_n_u32(slopes_cos_sin(ph[k], bits)));

			for (int q = 0; q < TABLES_BLOCK / 4; q++) {
				int16x8_t px = vld1q_s16(rx + 8 * q);
				int16x8_t py = vld1q_s16(rx + 2 * TABLES_BLOCK + 8 * q);
				int32x4_t lo, hi;

				lo = vmull_s16(vget_low_s16(px), vget_low_s16(cs));
				hi = MULL_HIGH(px, cs);
				ax[q] = vaddq_s32(ax[q], PAIR_SUMS(lo, hi));
				lo = vmull_s16(vget_low_s16(py), vget_low_s16(cs));
				hi = MULL_HIGH(py, cs);
				ay[q] = vaddq_s32(ay[q], PAIR_SUMS(lo, hi));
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
