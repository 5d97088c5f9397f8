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

/* Reflectances of pixels [0, n) of a rectilinear chunk from x0, from the
 * raw slopes of the slope stage (Q(q); zeros for calm rows). */
void rfixed_fresnel_chunk(int kern, const tables_row *row, int x0, int n,
			  int q, const int32_t *hx, const int32_t *hy,
			  uint16_t *refl)
{
	fzrow f;
	int done = 0;

	fz_setup(row, x0, q, &f);
#if RF_X86
	if (kern == KERN_AVX512 && __builtin_cpu_supports("avx512cd"))
		done = rfixed_fresnel_avx512(&f, n, hx, hy, refl);
	else if (kern == KERN_AVX512 || kern == KERN_AVX2)
		done = rfixed_fresnel_avx2(&f, n, hx, hy, refl);
#else
	(void)kern;
#endif
	rfixed_fresnel_c(&f, done, n, hx, hy, refl);
}
