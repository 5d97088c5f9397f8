/*
 * float.h - the same algorithm as the fixed renderer in single-precision
 * float, for boards with a good FPU: the same tables, the same integer wave
 * phases (time stays exact) and, on rectilinear rows, the same integer
 * slope stage; float arithmetic and a float division per pixel in 8-lane
 * vectors instead of the integer reciprocal.  docs/accuracy.md compares
 * both.
 */
#ifndef RENDER_FLOAT_H
#define RENDER_FLOAT_H

#include <stdint.h>

#include "render/engine.h"
#include "render/simd.h"
#include "render/tables.h"

typedef struct rfloat_frame {
	turn32_t time[SCENE_MAX_WAVES];
	unsigned flags; /* ENGINE_TIME_STAGES; 0 after init */
	simd_set simd;  /* the slope stage's kernels; init: simd_best() */
} rfloat_frame;

void rfloat_frame_init(rfloat_frame *fr, const tables *t, scene_time time);

/* As rfixed_row (render/fixed/fixed.h). */
void rfloat_row(const tables *t, const rfloat_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		engine_stats *st);

/* As rfixed_row_moves (render/fixed/fixed.h), for rfloat_row. */
int rfloat_row_moves(const tables *t, const tables_row *row, int refl);

#endif
