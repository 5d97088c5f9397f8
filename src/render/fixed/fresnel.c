/*
 * fresnel.c - the fixed renderer's reflectance stage for rectilinear
 * chunks: kernels.h defines the arithmetic (fresnel_px), the kernels run it.
 */
#include "render/fixed/kernels.h"

static void fz_setup(const tables_row *row, int x0, int q, fzrow *f)
{
	f->tx46 = row->tx0 + (int64_t)(row->first + x0) * row->dtx;
	f->dtx = row->dtx;
	f->ty = row->ty;
	f->is = row->inv_sigma;
	f->kk = (int64_t)row->ty * row->ty +
		(int64_t)row->inv_sigma * row->inv_sigma;
	f->rs = q >= 24 ? q - 24 : 0;
	f->ls = q < 24 ? 24 - q : 0;
	f->pre = q < 24 ? FX_SLOPE_MAX * (1 << q) : INT32_MAX;
}

void rfixed_fresnel_chunk(const rfixed_kernels *k, const tables_row *row,
			  int x0, int n, int q, const int32_t *hx,
			  const int32_t *hy, uint16_t *refl)
{
	fzrow f;

	fz_setup(row, x0, q, &f);
	rfixed_fresnel_tail(&f, k->fresnel(&f, n, hx, hy, refl), n, hx, hy, refl);
}
