/*
 * fixed.c - docs/model.md §5.2-§5.7 in integers, from tables.c's tables: frames,
 * rows, and the choice of a path and of kernels.
 *
 * Design note.  A rectilinear row is rendered in chunks of RF_CHUNK pixels,
 * each in passes over arrays (so that each vectorises and can be timed,
 * ENGINE_TIME_STAGES):
 *
 * 1. Slopes: render/slopes.h, integer slopes by blocks of 16 pixels.
 * 2. Geometry: reflection, projection, sample index, by one of two paths.
 *    The fast path (rows that tables.c admits, tables_fast) is int32
 *    arithmetic that SIMD lanes can reproduce (kernels_c.c derives it and
 *    bounds its error, about 1e-3 px).  The exact path (other rows,
 *    RFIXED_EXACT) follows docs/model.md §5 per pixel in 64-bit integers
 *    with any slope up to FX_SLOPE_MAX (exact.c).  Waves of slopes of a
 *    few tenths, and the water near a close eye, keep their rows on the
 *    fast path by a third Newton step (tables.c, row_fast): what sent
 *    them to the exact path was the spread of d = Dn / Dn0 (delta), not
 *    the slopes' bound, and the step costs two products a pixel in the
 *    same int32 lanes, where the exact path needs 64-bit ones (only
 *    AVX-512 has its kernel: exact.c says why).  Rows whose delta
 *    reaches 1/2 (slopes beyond 1/2, or a Dn that cancels) stay exact.
 *    Sphere rows have a fast path of their own and the exact path for
 *    the others (sphere.c).
 * 3. Reflectance, when the scene asks for Fresnel (fresnel.c).
 *
 * Rows whose wave_reach (tables.c: a bound on how far any slope of the
 * scene can move any sample of the row) is below half a pixel skip the
 * slope stage and take the flat sample, unless RFIXED_EXACT.
 *
 * Kernels.  A frame's kernel set (render/simd.h) indexes one table of
 * kernel pointers (kernel_sets below): the C kernels (kernels_c.c, and
 * slopes_c, and exact.c's loop for the exact path) define the arithmetic;
 * SSE2 (slopes only), AVX2 and AVX-512 (every stage) and NEON (slopes,
 * the fast geometry, Fresnel) reproduce it bit for bit:
 * tests/test_fixed.c and tests/test_gather.c compare every set the machine
 * runs with C, and the NEON and SSE2 kernels were also checked that way
 * under qemu.  Each fast kernel is specialised at compile time on the
 * Newton count and on whether the row can fall back or dive (tables_fast),
 * so rows where tables.c proves a case impossible do not test for it.
 *
 * A sample differs from the reference only when its exact position lies
 * within the error of a pixel edge, or the problem is ill-conditioned
 * (grazing rays, |s_y| ~ 0).
 */
#include "render/fixed/fixed.h"
#include "base/clock.h"
#include "render/fixed/approx.h"
#include "render/fixed/kernels.h"

#include <string.h>

void rfixed_frame_init(rfixed_frame *fr, const tables *t, scene_time time,
		       unsigned cos_bits)
{
	for (int k = 0; k < t->nwaves; k++)
		fr->time[k] = scene_wave_time_phase(&t->wk[k], time);
	fr->cos_bits = cos_bits ? cos_bits : FX_COS_BITS;
	if (fr->cos_bits > FX_COS_BITS)
		fr->cos_bits = FX_COS_BITS;
	fr->flags = 0;
	fr->simd = simd_best();
	fr->approx = NULL;
}

/* The kernel sets this build has; the others stay empty. */
static const rfixed_kernels kernel_sets[SIMD_NSETS] = {
	[SIMD_C] = { slopes_c, rfixed_fast_c, rfixed_fresnel_c, NULL,
		     rfixed_sphere_slopes_c, rfixed_sphere_fast_c },
#if SIMD_X86
	[SIMD_SSE2] = { slopes_sse2, rfixed_fast_c, rfixed_fresnel_c, NULL,
			rfixed_sphere_slopes_c, rfixed_sphere_fast_c },
	[SIMD_AVX2] = { slopes_avx2, rfixed_fast_avx2, rfixed_fresnel_avx2, NULL,
			rfixed_sphere_slopes_avx2, rfixed_sphere_fast_avx2 },
	[SIMD_AVX512] = { slopes_avx2, rfixed_fast_avx512, rfixed_fresnel_avx512,
			  rfixed_exact_avx512, rfixed_sphere_slopes_avx2,
			  rfixed_sphere_fast_avx2 },
#endif
#if SIMD_ARM_NEON
	[SIMD_NEON] = { slopes_neon, rfixed_fast_neon, rfixed_fresnel_neon, NULL,
			rfixed_sphere_slopes_neon, rfixed_sphere_fast_neon },
#endif
};

const rfixed_kernels *rfixed_kernels_for(simd_set s)
{
	return (unsigned)s < SIMD_NSETS && kernel_sets[s].slopes
		       ? &kernel_sets[s]
		       : &kernel_sets[SIMD_C];
}

/* ------------------------------------------------------------------ */
/* Rows.                                                               */

static void fast_setup(const tables *t, const tables_row *row, int x0,
		       fastrow *f)
{
	const tables_fast *tf = &row->fast;
	int i0 = row->first + x0;

	f->tx = row->tx0 + (int64_t)i0 * row->dtx;
	f->dtx = row->dtx;
	f->g = tf->g0 + (int64_t)i0 * tf->dg;
	f->dg = tf->dg;
	f->U = row->ty;
	f->I = row->inv_sigma;
	f->U29 = row->ty >> 1;
	f->I29 = row->inv_sigma >> 1;
	f->al1 = tf->al1;
	f->al2 = tf->al2;
	f->be1 = tf->be1;
	f->be2 = tf->be2;
	f->ga2 = tf->ga2;
	f->kd = tf->kd;
	f->newton = tf->newton;
	f->fallback = tf->fallback;
	f->dive = tf->dive;
	f->W = t->W;
	/* j' + E from the same arithmetic: the screen as if E rows
	 * taller at the top and the bottom (render/above.h) */
	f->S = t->S + 2 * t->above;
	f->R = t->first_const + t->above;
}

static void geometry_fast(const rfixed_kernels *k, const tables *t,
			  const tables_row *row, int x0, int n,
			  const int32_t *hx, const int32_t *hy, uint32_t *idx,
			  engine_stats *st)
{
	fastrow f;
	fastcount cnt = { 0, 0, 0 };

	fast_setup(t, row, x0, &f);
	rfixed_fast_tail(&f, k->fast(&f, n, hx, hy, idx, &cnt), n, hx, hy, idx,
			 &cnt);
	st->fallback += cnt.fallback;
	st->dive += cnt.dive;
	st->clamped += cnt.clamped;
	st->fast += (uint64_t)n;
}

void rfixed_geometry_fast(const rfixed_kernels *k, const tables *t,
			  const tables_row *row, int x0, int n,
			  const int32_t *hx, const int32_t *hy, uint32_t *idx,
			  engine_stats *st)
{
	geometry_fast(k, t, row, x0, n, hx, hy, idx, st);
}

static void rect_row(const tables *t, const rfixed_frame *fr,
		     const tables_row *row, uint32_t *idx, uint16_t *refl,
		     engine_stats *st)
{
	int32_t hx[RF_CHUNK], hy[RF_CHUNK];
	turn32_t ph[SCENE_MAX_WAVES];
	const rfixed_kernels *ks = rfixed_kernels_for(fr->simd);
	int n = row->last - row->first;
	int exact = (fr->flags & RFIXED_EXACT) != 0;
	int waves = t->nwaves > 0 && (exact || !row->skip_waves);
	int fast = !exact && row->fast.newton > 0;
	int timing = (fr->flags & ENGINE_TIME_STAGES) != 0;

	slopes_row_phases(t, row, fr->time, row->first, ph);
	for (int x0 = 0; x0 < n; x0 += RF_CHUNK) {
		int cn = n - x0 < RF_CHUNK ? n - x0 : RF_CHUNK;
		uint64_t t0 = timing ? (uint64_t)clock_mono_ns() : 0, t1, t2;

		if (waves)
			ks->slopes(t, row, ph, fr->cos_bits,
				   (cn + TABLES_BLOCK - 1) / TABLES_BLOCK,
				   fast ? t->slope_q - 30 : 0, hx, hy);
		else
			memset(hx, 0, sizeof(hx)), memset(hy, 0, sizeof(hy));
		t1 = timing ? (uint64_t)clock_mono_ns() : 0;
		if (fast)
			geometry_fast(ks, t, row, x0, cn, hx, hy, idx + x0, st);
		else
			rfixed_exact_chunk(ks, t, row, x0, cn, hx, hy, waves,
					   idx + x0, st);
		t2 = timing ? (uint64_t)clock_mono_ns() : 0;
		if (refl) {
			/* The reflectance needs the normals even where the
			 * waves cannot move a sample by half a pixel (a Q8
			 * step of R is a slope of ~1e-3): the slope stage
			 * for it alone, after the flat geometry. */
			if (t->nwaves > 0 && !waves)
				ks->slopes(t, row, ph, fr->cos_bits,
					   (cn + TABLES_BLOCK - 1) / TABLES_BLOCK,
					   fast ? t->slope_q - 30 : 0, hx, hy);
			/* the slope stage's format: Q30 on fast rows */
			rfixed_fresnel_chunk(ks, row, x0, cn, fast ? 30 : t->slope_q,
					     hx, hy, refl + x0);
		}
		if (timing)
			engine_stage_times(st, t0, t1, t2, refl != NULL);
	}
	st->water += (uint64_t)n;
	st->normals += waves ? (uint64_t)n : 0;
	st->skipped += t->nwaves > 0 && !waves ? (uint64_t)n : 0;
}

int rfixed_row_moves(const tables *t, const rfixed_frame *fr,
		     const tables_row *row, int refl)
{
	/* rect_row's choice: without the slope stage nothing reads the
	 * frame's time */
	return t->nwaves > 0 &&
	       (t->projection != SCENE_RECTILINEAR || refl ||
		(fr->flags & RFIXED_EXACT) || !row->skip_waves);
}

void rfixed_row(const tables *t, const rfixed_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		engine_stats *st)
{
	if (row->last <= row->first)
		return;
	if (fr->approx && rfixed_approx_row(t, fr, row, idx, refl, st))
		return;
	if (t->projection == SCENE_RECTILINEAR)
		rect_row(t, fr, row, idx, refl, st);
	else
		rfixed_sphere_row(t, fr, row, idx, refl, st);
}
