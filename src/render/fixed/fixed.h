/*
 * fixed.h - the fixed-point renderer: integers only per frame (but for the
 * first-order accuracy setting, render/fixed/approx.h).
 *
 * Per water pixel: the wave slopes (one cosine lookup per wave per 16
 * pixels and a rotation, render/slopes.h), the reflected ray, and the sky
 * point's screen position by a reciprocal without division (fixed.c's
 * design note).  Its kernels come in sets (render/simd.h: portable C,
 * SSE2, AVX2, AVX-512, NEON), every set giving the C set's result bit for
 * bit; a frame names the set it runs.  The output of a row is a list of
 * gather indices into the saved sky (j' W + i'), which gather.c turns into
 * pixels.  Rows may be rendered by several threads at once: nothing here
 * writes shared state.
 */
#ifndef RENDER_FIXED_H
#define RENDER_FIXED_H

#include <stdint.h>

#include "render/fixed/fx.h"
#include "render/engine.h"
#include "render/simd.h"
#include "render/tables.h"

/* rfixed_frame.flags: ENGINE_TIME_STAGES (render/engine.h), and */
#define RFIXED_EXACT 2u /* no fast path, no skipped rows: the exact
			 * per-pixel path everywhere (tests, report) */

struct rfixed_approx;

/* One frame's time: each wave's omega t, in turns. */
typedef struct rfixed_frame {
	turn32_t time[SCENE_MAX_WAVES];
	unsigned cos_bits; /* table entries used: 2^cos_bits */
	unsigned flags;    /* the flags above, 0 after rfixed_frame_init */
	simd_set simd;     /* the kernel set; rfixed_frame_init sets the
			    * best one (simd_best), and any available set
			    * gives the same result, bit for bit */
	/* a coarser accuracy setting (render/fixed/approx.h); NULL after
	 * rfixed_frame_init: the default */
	const struct rfixed_approx *approx;
} rfixed_frame;

void rfixed_frame_init(rfixed_frame *fr, const tables *t, scene_time time,
		       unsigned cos_bits);

/*
 * Gather indices for pixels [row->first, row->last) of one water row into
 * idx (ENGINE_SKY for a sky pixel inside that span).  If refl is not NULL
 * it receives each pixel's Fresnel reflectance in Q8 (0 .. 256).
 */
void rfixed_row(const tables *t, const rfixed_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		engine_stats *st);

/*
 * 0 if rfixed_row gives row the same pixels (and reflectances, if refl) at
 * every time: a row whose waves cannot move a sample by half a pixel
 * (tables_row.skip_waves) takes the flat sample without the slope stage,
 * unless it needs the normals for its reflectance or the frame asks for
 * RFIXED_EXACT.  1 if its pixels depend on the waves' phases.
 */
int rfixed_row_moves(const tables *t, const rfixed_frame *fr,
		     const tables_row *row, int refl);

/* Fills t->calm with the flat-water gather of every water pixel (for a
 * calm scene, the whole frame), computed by kernel set simd.  -1 with
 * errno ENOMEM. */
int rfixed_build_calm(tables *t, simd_set simd);

#endif
