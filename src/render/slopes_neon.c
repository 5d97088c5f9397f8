/*
 * slopes_neon.c - the slope stage in NEON (aarch64): smull + addp on four
 * pixels a vector.
 */
#include "render/slopes.h"

#if SIMD_ARM_NEON
#include <arm_neon.h>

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
