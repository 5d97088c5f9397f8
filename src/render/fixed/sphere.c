/*
 * sphere.c - the fixed renderer's sphere rows: per pixel, the line of
 * sight from the tables, one cosine lookup per wave for the slopes, and
 * the exact path's reflection and projection (exact.c).
 */
#include "render/fixed/kernels.h"
#include "base/clock.h"

static inline int64_t sat_slope(int64_t h)
{
	return fx_clamp64(h, -FX_SLOPE_MAX * FX_ONE24, FX_SLOPE_MAX * FX_ONE24);
}

/* Slopes of all waves at phases ph, one lookup per wave (sphere rows),
 * Q24. */
static inline void slopes(const tables *t, const turn32_t *ph, unsigned bits,
			  int64_t *hx, int64_t *hy)
{
	int64_t ax = 0, ay = 0;

	for (int k = 0; k < t->nwaves; k++) {
		int64_t cv = fx_cos_table[fx_cos_index(ph[k], bits)];

		ax += t->akc[k] * cv;
		ay += t->aks[k] * cv;
	}
	*hx = sat_slope(ax >> 14);
	*hy = sat_slope(ay >> 14);
}

void rfixed_sphere_row(const tables *t, const rfixed_frame *fr,
		       const tables_row *row, uint32_t *idx, uint16_t *refl,
		       engine_stats *st)
{
	turn32_t ph[SCENE_MAX_WAVES];
	unsigned bits = fr->cos_bits;
	int n = row->last - row->first;
	int timing = (fr->flags & ENGINE_TIME_STAGES) != 0;
	uint64_t t0 = timing ? (uint64_t)clock_mono_ns() : 0;

	for (int x = 0; x < n; x++) {
		const tables_pix *px = &t->pix[row->pix + (size_t)x];
		int64_t hx = 0, hy = 0;

		if (px->tx == TABLES_NOT_WATER) {
			idx[x] = ENGINE_SKY;
			continue;
		}
		if (t->nwaves) {
			slopes_pixel_phases(t, row, fr->time, px->tx, px->ty, ph);
			slopes(t, ph, bits, &hx, &hy);
			st->normals++;
		}
		idx[x] = rfixed_exact_sphere_pixel(t, row, row->first + x, px->tx,
						   px->ty, hx, hy, st);
		if (refl)
			refl[x] = fresnel_px(px->tx, px->ty, row->inv_sigma, hx, hy);
		st->water++;
	}
	if (timing)
		st->ns_geometry += (uint64_t)clock_mono_ns() - t0; /* one stage: all of it */
}
