/*
 * gather.h - writes one row of water from the saved sky by gather indices.
 *
 * The renderers compute, per water pixel, which saved sky pixel it shows
 * (index j' W + i'); the gather copies native pixel values, so without a
 * tint no channel is ever unpacked.  With a tint the colour is blended as
 * out = R sky + (1 - R) c, R in Q8 (256 = 1).
 */
#ifndef GATHER_H
#define GATHER_H

#include <stdint.h>

#include "pixels/canvas.h"

#define GATHER_SKIP UINT32_MAX /* an index that is not water */

/* Pixels [first, first + n) of row j of out. */
void gather_row(const canvas *sky, canvas *out, int j, int first, int n,
		const uint32_t *idx);

/* The same with a blend toward water colour c: reflectance R per pixel
 * (refl, Q8), or one constant R if refl is NULL. */
void gather_row_blend(const canvas *sky, canvas *out, int j, int first, int n,
		      const uint32_t *idx, const uint16_t *refl,
		      unsigned const_r, canvas_rgb c);

#endif
