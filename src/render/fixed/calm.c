/*
 * calm.c - calm water: the flat-water gather of every water pixel, built
 * once per viewpoint, so that a calm frame is one gather.
 */
#include "render/fixed/fixed.h"

#include <errno.h>
#include <stdlib.h>

int rfixed_build_calm(tables *t, simd_set simd)
{
	tables calm = *t;
	rfixed_frame fr = { { 0 }, FX_COS_BITS, 0, simd, NULL };
	engine_stats st = { 0 };
	size_t n = 0;

	for (int r = 0; r < t->nrows; r++)
		n += (size_t)(t->rows[r].last - t->rows[r].first);
	free(t->calm);
	free(t->calm_off);
	t->calm = malloc((n ? n : 1) * sizeof(*t->calm));
	t->calm_off = malloc(((size_t)t->nrows + 1) * sizeof(*t->calm_off));
	if (!t->calm || !t->calm_off) {
		errno = ENOMEM;
		return -1;
	}
	calm.nwaves = 0;
	n = 0;
	for (int r = 0; r < t->nrows; r++) {
		t->calm_off[r] = n;
		rfixed_row(&calm, &fr, &t->rows[r], t->calm + n, NULL, &st);
		n += (size_t)(t->rows[r].last - t->rows[r].first);
	}
	t->bytes += n * sizeof(*t->calm) + (size_t)t->nrows * sizeof(size_t);
	return 0;
}
