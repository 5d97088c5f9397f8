/*
 * slopes.h - the slope stage of rectilinear rows, shared by both table
 * engines: integer wave slopes by blocks of TABLES_BLOCK pixels.
 *
 * Along a rectilinear row every wave's phase is linear in the column
 * (phase = ph0 + i dph, turns, exact modulo 2^32), so within a block of
 * TABLES_BLOCK = 16 pixels starting at phase p
 *   ak cos(p + j dph) = C ak cos(j dph) + S (-ak sin(j dph)),
 * with (C, S) = (cos p, sin p) looked up once per block and wave (Q14,
 * nearest entry of a 2^cos_bits table, both in one 32-bit load from
 * fx_cossin_table) and the bracketed pairs per row and wave from tables.c
 * (int16, Q(slope_q - 14)).  A block's slopes are then sums of
 * 16 x 16 -> 32-bit products, pairwise: SSE2's pmaddwd, NEON's smull +
 * addp.  Raw slopes are Q(slope_q), |raw| < 2^29 (every partial sum:
 * tables.c picks slope_q for it).
 *
 * Error: the block-start phase is rounded to the table's step, half a step
 * at most, pi / 2^cos_bits rad, the same for the 16 pixels (so the cos
 * error is 1.9e-4 of A K at 14 bits, as for a lookup per pixel), plus the
 * Q14 rounding (3e-5) and the pairs' rounding, half a unit of
 * 2^-(slope_q - 14) per wave and component (tables.c: 1e-6 for the breeze
 * preset).
 *
 * slopes_c defines the arithmetic; slopes_sse2.c, slopes_avx2.c and
 * slopes_neon.c reproduce it bit for bit (tests/test_fixed.c).
 */
#ifndef RENDER_SLOPES_H
#define RENDER_SLOPES_H

#include <stdint.h>
#include <string.h>

#include "render/fixed/fx.h"
#include "render/simd.h"
#include "render/tables.h"

/*
 * A slope kernel: the raw slopes of nb blocks, hx[16 b + j] and
 * hy[16 b + j] (Q(slope_q), then shifted right by hs, left if hs is
 * negative) from the block-start phases ph[k], which it advances by the
 * nb blocks, from 2^bits cosine entries.
 */
typedef void slopes_kernel(const tables *t, const tables_row *row,
			   turn32_t *ph, unsigned bits, int nb, int hs,
			   int32_t *hx, int32_t *hy);

slopes_kernel slopes_c, slopes_sse2, slopes_avx2, slopes_neon;

/* The set's slope kernel (AVX-512 has AVX2's; a set this build lacks, C's). */
slopes_kernel *slopes_for(simd_set s);

/* The phases of rectilinear row `row` at its column i, at wave times
 * `time` (omega t per wave, turns). */
static inline void slopes_row_phases(const tables *t, const tables_row *row,
				     const turn32_t *time, int i, turn32_t *ph)
{
	for (int k = 0; k < t->nwaves; k++)
		ph[k] = row->ph0[k] - time[k] + row->dph[k] * (turn32_t)i;
}

/* The phases of a sphere pixel with line of sight (tx, ty) of row `row`. */
static inline void slopes_pixel_phases(const tables *t, const tables_row *row,
				       const turn32_t *time, q30_t tx, q30_t ty,
				       turn32_t *ph)
{
	for (int k = 0; k < t->nwaves; k++)
		ph[k] = row->ph0[k] - time[k] +
			(turn32_t)((row->phx[k] * (uint64_t)(int64_t)tx +
				    row->phy[k] * (uint64_t)(int64_t)ty) >>
				   30);
}

/*
 * The raw slopes (Q(t->slope_q), |raw| < 2^29) of pixels [x0, x0 + n) of
 * rectilinear row `row` at wave times `time`, from 2^cos_bits cosine
 * entries (0: all), by kernel set simd.  x0 must be a multiple of
 * TABLES_BLOCK; hx and hy must hold n rounded up to a multiple of
 * TABLES_BLOCK.
 */
void slopes_chunk(const tables *t, const tables_row *row,
		  const turn32_t *time, unsigned cos_bits, simd_set simd,
		  int x0, int n, int32_t *hx, int32_t *hy);

/* For the kernels: the block-start lookup, the (C, S) pair of phase p,
 * nearest of 2^bits entries, as fx_cossin_table packs it. */
static inline uint32_t slopes_cos_sin(turn32_t p, unsigned bits)
{
	return fx_cossin_table[fx_cos_index(p, bits)];
}

/* The pair's bits as an int32, for a SIMD broadcast. */
static inline int32_t slopes_cs_bits(uint32_t v)
{
	int32_t x;

	memcpy(&x, &v, sizeof(x));
	return x;
}

#endif
