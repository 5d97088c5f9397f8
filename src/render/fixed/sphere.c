/*
 * sphere.c - the fixed renderer's sphere rows: per pixel, the line of
 * sight from the tables and one cosine lookup per wave for the slopes;
 * then, on the rows that tables_sphere.c admits, the fast path of the
 * kernels (kernels_c.c defines it: int32 lanes, the pixel's flat-water Dn
 * divided out by a table and Newton steps, the sphere's angle from the
 * arctangent table), by chunks of RF_CHUNK pixels in passes as the
 * rectilinear rows (fixed.c); on the others, and under RFIXED_EXACT, the
 * exact path's reflection and projection (exact.c), pixel by pixel.
 */
#include "render/fixed/kernels.h"
#include "base/clock.h"

#include <string.h>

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

/* The exact path for a whole row. */
static void exact_row(const tables *t, const rfixed_frame *fr,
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

/* The bits of x as an int32. */
static int32_t as_int32(uint32_t x)
{
	return x >> 31 ? (int32_t)(x & 0x7fffffff) - INT32_MAX - 1 : (int32_t)x;
}

static void fast_setup(const tables *t, const rfixed_frame *fr,
		       const tables_row *row, sfslopes *sl, sfrow *f)
{
	const tables_sfast *tf = &row->sfast;

	sl->nwaves = t->nwaves;
	for (int k = 0; k < t->nwaves; k++) {
		uint32_t xl = (uint32_t)row->phx[k], yl = (uint32_t)row->phy[k];

		sl->base[k] = row->ph0[k] - fr->time[k];
		sl->xhi[k] = (uint32_t)(row->phx[k] >> 32) + (xl >> 31);
		sl->yhi[k] = (uint32_t)(row->phy[k] >> 32) + (yl >> 31);
		sl->xlo[k] = as_int32(xl);
		sl->ylo[k] = as_int32(yl);
		sl->akx[k] = t->sak[k][0];
		sl->aky[k] = t->sak[k][1];
	}
	sl->bits = fr->cos_bits;
	sl->hs = t->slope_q - 30;
	f->top = t->first_row;
	f->I = row->inv_sigma;
	f->a1 = tf->a1;
	f->a20 = tf->a20;
	f->a21 = tf->a21;
	f->b1 = tf->b1;
	f->b20 = tf->b20;
	f->b21 = tf->b21;
	f->g1 = tf->g1;
	f->g20 = tf->g20;
	f->g21 = tf->g21;
	f->kr = tf->kr;
	f->newton = tf->newton;
	f->f8 = (int32_t)t->f_q8;
	f->W = t->W;
	f->S = t->S;
	f->above = t->above;
}

/* The fast path for a whole row (row->sfast admitted). */
static void fast_row(const tables *t, const rfixed_frame *fr,
		     const tables_row *row, uint32_t *idx, uint16_t *refl,
		     engine_stats *st)
{
	int32_t hx[RF_CHUNK], hy[RF_CHUNK];
	const rfixed_kernels *ks = rfixed_kernels_for(fr->simd);
	int n = row->last - row->first;
	int timing = (fr->flags & ENGINE_TIME_STAGES) != 0;
	uint64_t water = (uint64_t)row->sfast.water;
	sfslopes sl;
	sfrow f;

	fast_setup(t, fr, row, &sl, &f);
	for (int x0 = 0; x0 < n; x0 += RF_CHUNK) {
		int cn = n - x0 < RF_CHUNK ? n - x0 : RF_CHUNK;
		uint64_t t0 = timing ? (uint64_t)clock_mono_ns() : 0, t1, t2;
		fastcount cnt = { 0, 0, 0 };

		sl.pix = f.pix = &t->pix[row->pix + (size_t)x0];
		f.r = &t->sr[row->pix + (size_t)x0];
		if (t->nwaves)
			rfixed_sphere_slopes_tail(&sl, ks->sphere_slopes(&sl, cn, hx, hy),
						  cn, hx, hy);
		else
			memset(hx, 0, sizeof(hx)), memset(hy, 0, sizeof(hy));
		t1 = timing ? (uint64_t)clock_mono_ns() : 0;
		rfixed_sphere_fast_tail(&f, ks->sphere_fast(&f, cn, hx, hy, idx + x0,
							    &cnt),
					cn, hx, hy, idx + x0, &cnt);
		st->clamped += cnt.clamped;
		st->dive += cnt.dive;
		t2 = timing ? (uint64_t)clock_mono_ns() : 0;
		for (int x = 0; refl && x < cn; x++)
			if (f.r[x])
				refl[x0 + x] = fresnel_px(f.pix[x].tx, f.pix[x].ty,
							  row->inv_sigma, hx[x] >> 6,
							  hy[x] >> 6);
		if (timing)
			engine_stage_times(st, t0, t1, t2, refl != NULL);
	}
	st->water += water;
	st->fast += water;
	st->normals += t->nwaves ? water : 0;
}

void rfixed_sphere_row(const tables *t, const rfixed_frame *fr,
		       const tables_row *row, uint32_t *idx, uint16_t *refl,
		       engine_stats *st)
{
	if (!(fr->flags & RFIXED_EXACT) && row->sfast.newton > 0)
		fast_row(t, fr, row, idx, refl, st);
	else
		exact_row(t, fr, row, idx, refl, st);
}
