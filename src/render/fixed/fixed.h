/*
 * render_fixed.h - the fixed-point renderer: integers only per frame.
 *
 * Per water pixel: the wave slopes (one cosine lookup per wave per 16
 * pixels and a rotation), the reflected ray, and the sky point's screen
 * position by a reciprocal without division; in SIMD lanes where the
 * machine has them, with the same result as the plain C (see
 * render_fixed.c).  The output of a row is a list of gather indices into
 * the saved sky (j' W + i'), which gather.c turns into pixels.  Rows may
 * be rendered by several threads at once: nothing here writes shared
 * state.
 */
#ifndef RENDER_FIXED_H
#define RENDER_FIXED_H

#include <stdint.h>

#include "render/fixed/fx.h"
#include "render/simd.h"
#include "render/tables.h"

/* What happened to the pixels, counted (SCENE.md's cases), and which
 * stages ran. */
typedef struct rfixed_stats {
	uint64_t water;    /* pixels computed */
	uint64_t fallback; /* s_y <= 0: the flat-water sample */
	uint64_t dive;     /* a_z < 0: on the shore line */
	uint64_t above;    /* v.f <= 0: top row of its own column */
	uint64_t clamped;  /* sample position outside the saved sky */
	uint64_t slow;     /* sphere, > 82.9 degrees off axis: atan2 path */
	uint64_t normals;  /* pixels whose normal was computed */
	uint64_t fast;     /* pixels of the rectilinear fast path */
	uint64_t skipped;  /* pixels of rows whose waves could not move a
			    * sample by half a pixel: the flat sample */
	/* With RFIXED_TIME_STAGES: nanoseconds in each stage (CLOCK_MONOTONIC
	 * around each stage of each chunk of a row). */
	uint64_t ns_slopes;   /* wave slopes */
	uint64_t ns_geometry; /* reflection, projection, sample index */
	uint64_t ns_fresnel;  /* reflectance, when asked for */
} rfixed_stats;

/* rfixed_frame.flags */
#define RFIXED_TIME_STAGES 1u /* fill the ns_ counters */
#define RFIXED_EXACT 2u       /* no fast path, no skipped rows: the exact
				 * per-pixel path everywhere (tests, report) */

/* One frame's time: each wave's omega t, in turns. */
typedef struct rfixed_frame {
	turn32_t time[SCENE_MAX_WAVES];
	unsigned cos_bits; /* table entries used: 2^cos_bits */
	unsigned flags;    /* RFIXED_*, 0 after rfixed_frame_init */
	simd_set simd;     /* the kernel set; rfixed_frame_init sets the
			    * best one (simd_best), and any available set
			    * gives the same result, bit for bit */
} rfixed_frame;

void rfixed_frame_init(rfixed_frame *fr, const tables *t, scene_time time,
		       unsigned cos_bits);

/*
 * Gather indices for pixels [row->first, row->last) of one water row into
 * idx (RFIXED_SKY for a sky pixel inside that span).  If refl is not NULL
 * it receives each pixel's Fresnel reflectance in Q8 (0 .. 256).
 */
#define RFIXED_SKY UINT32_MAX
void rfixed_row(const tables *t, const rfixed_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		rfixed_stats *st);

/*
 * The slope stage alone, shared with render_float.c: the raw slopes
 * (Q(t->slope_q), |raw| < 2^29) of pixels [x0, x0 + n) of rectilinear row
 * `row` at wave times `time` (rfixed_frame.time), from 2^cos_bits cosine
 * entries.  x0 must be a multiple of TABLES_BLOCK; hx and hy must hold n
 * rounded up to a multiple of TABLES_BLOCK; simd: the kernel set.
 */
void rfixed_slopes(const tables *t, const tables_row *row,
		   const turn32_t *time, unsigned cos_bits, simd_set simd,
		   int x0, int n, int32_t *hx, int32_t *hy);

/* Fills t->calm with the flat-water gather of every water pixel (for a
 * calm scene, the whole frame), computed by kernel set simd.  -1 with
 * errno ENOMEM. */
int rfixed_build_calm(tables *t, simd_set simd);

#endif
