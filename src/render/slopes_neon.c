/*
 * slopes_neon.c - the slope stage in NEON (aarch64, and 32-bit ARM built
 * with NEON): a block's sixteen slopes per component in four int32x4
 * accumulators held in registers, each wave adding its (C, S) pair's
 * products by multiply-accumulate by lane (smlal), the rotation pairs
 * split into their C and S halves as they load (ld2).  Sums of the same
 * products as slopes_c's, in another order: integer sums, so the same
 * bits (every partial sum is below 2^29, slopes.h).
 */
#include "render/slopes.h"

#if SIMD_ARM_NEON
#include <arm_neon.h>

/* a += the products of the high four lanes of b with lane l of v, and the
 * same in 32-bit NEON */
#if defined(__aarch64__)
#define MLAL_HIGH_LANE(a, b, v, l) vmlal_high_lane_s16((a), (b), (v), (l))
#define MULL_HIGH_LANE(b, v, l) vmull_high_lane_s16((b), (v), (l))
#else
#define MLAL_HIGH_LANE(a, b, v, l) vmlal_lane_s16((a), vget_high_s16(b), (v), (l))
#define MULL_HIGH_LANE(b, v, l) vmull_lane_s16(vget_high_s16(b), (v), (l))
#endif

/* One component's 16 products of a wave: r holds the 16 (C, S)
 * coefficient pairs, cs the pair (C in lane 0, S in lane 1). */
static inline __attribute__((always_inline)) void
wave_acc(int32x4_t a[4], const int16_t *r, int16x4_t cs, const int first)
{
	int16x8x2_t p = vld2q_s16(r), q = vld2q_s16(r + 16);

	if (first) {
		a[0] = vmull_lane_s16(vget_low_s16(p.val[0]), cs, 0);
		a[1] = MULL_HIGH_LANE(p.val[0], cs, 0);
		a[2] = vmull_lane_s16(vget_low_s16(q.val[0]), cs, 0);
		a[3] = MULL_HIGH_LANE(q.val[0], cs, 0);
	} else {
		a[0] = vmlal_lane_s16(a[0], vget_low_s16(p.val[0]), cs, 0);
		a[1] = MLAL_HIGH_LANE(a[1], p.val[0], cs, 0);
		a[2] = vmlal_lane_s16(a[2], vget_low_s16(q.val[0]), cs, 0);
		a[3] = MLAL_HIGH_LANE(a[3], q.val[0], cs, 0);
	}
	a[0] = vmlal_lane_s16(a[0], vget_low_s16(p.val[1]), cs, 1);
	a[1] = MLAL_HIGH_LANE(a[1], p.val[1], cs, 1);
	a[2] = vmlal_lane_s16(a[2], vget_low_s16(q.val[1]), cs, 1);
	a[3] = MLAL_HIGH_LANE(a[3], q.val[1], cs, 1);
}

/* The block-start pair of wave k, its phase then advanced a block. */
static inline int16x4_t wave_cs(const tables_row *row, turn32_t *ph, int k,
				unsigned bits)
{
	int16x4_t cs = vreinterpret_s16_u32(vdup_n_u32(slopes_cos_sin(ph[k], bits)));

	ph[k] += row->dph[k] * TABLES_BLOCK;
	return cs;
}

/* A component's sixteen slopes, shifted (vshl: right by hs, left if hs
 * is negative, as hq30 of slopes.c). */
static inline __attribute__((always_inline)) void
store16(int32_t *h, int32x4_t a0, int32x4_t a1, int32x4_t a2, int32x4_t a3,
	int32x4_t sh)
{
	vst1q_s32(h, vshlq_s32(a0, sh));
	vst1q_s32(h + 4, vshlq_s32(a1, sh));
	vst1q_s32(h + 8, vshlq_s32(a2, sh));
	vst1q_s32(h + 12, vshlq_s32(a3, sh));
}

void slopes_neon(const tables *t, const tables_row *row, turn32_t *ph,
		 unsigned bits, int nb, int hs, int32_t *hx, int32_t *hy)
{
	const int32x4_t sh = vdupq_n_s32(-hs);
	const int nw = t->nwaves;

	if (nw == 0) {
		memset(hx, 0, (size_t)nb * TABLES_BLOCK * sizeof(*hx));
		memset(hy, 0, (size_t)nb * TABLES_BLOCK * sizeof(*hy));
		return;
	}
	for (int b = 0; b < nb; b++, hx += TABLES_BLOCK, hy += TABLES_BLOCK) {
		int32x4_t ax[4], ay[4];
		int16x4_t cs = wave_cs(row, ph, 0, bits);

		wave_acc(ax, row->rot, cs, 1);
		wave_acc(ay, row->rot + 2 * TABLES_BLOCK, cs, 1);
		for (int k = 1; k < nw; k++) {
			const int16_t *rx = row->rot + k * 4 * TABLES_BLOCK;

			cs = wave_cs(row, ph, k, bits);
			wave_acc(ax, rx, cs, 0);
			wave_acc(ay, rx + 2 * TABLES_BLOCK, cs, 0);
		}
		store16(hx, ax[0], ax[1], ax[2], ax[3], sh);
		store16(hy, ay[0], ay[1], ay[2], ay[3], sh);
	}
}
#endif
