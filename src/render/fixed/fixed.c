/*
 * fixed.c - SCENE.md steps 2-7 in integers, from tables.c's tables.
 *
 * Design note.  A rectilinear row is rendered in chunks of RF_CHUNK pixels,
 * each in two passes over arrays (so that both vectorise and each can be
 * timed, ENGINE_TIME_STAGES):
 *
 * 1. Slopes.  Along a rectilinear row every wave's phase is linear in the
 *    column (phase = ph0 + i dph, turns, exact modulo 2^32), so within a
 *    block of TABLES_BLOCK = 16 pixels starting at phase p
 *      ak cos(p + j dph) = C ak cos(j dph) + S (-ak sin(j dph)),
 *    with (C, S) = (cos p, sin p) looked up once per block and wave (Q14,
 *    nearest entry of a 2^cos_bits table, both in one 32-bit load from
 *    fx_cossin_table) and the bracketed pairs per row and wave from
 *    tables.c (int16, Q(slope_q - 14)).  A block's slopes are then sums of
 *    16 x 16 -> 32-bit products, pairwise: SSE2's pmaddwd, NEON's smull +
 *    addp.  Raw slopes are Q(slope_q), |raw| < 2^29 (every partial sum:
 *    tables.c picks slope_q for it).
 *    Error: the block-start phase is rounded to the table's step, half a
 *    step at most, pi / 2^cos_bits rad, the same for the 16 pixels (so
 *    the cos error is 1.9e-4 of A K at 14 bits, as for a lookup per pixel),
 *    plus the Q14 rounding (3e-5) and the pairs' rounding, half a unit of
 *    2^-(slope_q - 14) per wave and component (tables.c: 1e-6 for the
 *    breeze preset).
 *
 * 2. Geometry: reflection, projection, sample index.  Two paths.
 *
 *    The fast path (rows that tables.c admits, tables_fast): everything in
 *    int32 lanes, every product a 32 x 32 -> 64-bit one shifted back by at
 *    most 32 (AVX2's vpmuldq + vpsrlq in 64-bit lanes, NEON's smull +
 *    shrn), so that the portable C below, AVX2 and NEON give the same bits.
 *    Per pixel, T = t'_x (Q30, (tx0 + i dtx) >> 16), U = t'_y, I = 1/sigma
 *    (Q30), h from the raw slopes (Q30; |h| <= 1/2 on fast rows):
 *
 *      P2 = (T hx + U hy) >> 30          Q29, 2P       |2P| < 3.8
 *      h2 = (hx^2 + hy^2) >> 31          Q29           h2 < 0.5
 *      M  = 1 + h2                       Q29           M < 1.5
 *      Bn = -(P2 + I)                    Q29, -2(P+I)  |Bn| < 3.9
 *      sx = (M T + Bn hx) >> 30          Q29           |s| < 3.9
 *      sy = (M U + Bn hy) >> 30
 *      sz = ((1 - h2) I >> 30) + P2
 *      s_y <= 0 (fallback): s = (T, U, I) / 2, the flat ray
 *      s_z < 0 (dive): s_z = 0
 *      d  = (al1 sy + al2 sz) >> kd      Q30           |d - 1| <= delta
 *      nw = (be1 sy + be2 sz) >> 32      Q12 px        < 2^17 px
 *      nu = (G sy + ga2 sx) >> 32        Q12 px        < 2^17 px
 *      x  = 2 - d, then newton times x = x (2 - d x)   Q30, ~ 1/d < 1.2
 *      u' = nu x >> 30, w' = nw x >> 30  Q12 px        < 2^17.3 px
 *      i' = (u' + 2^11 W) >> 12, j' = (2^11 S - w') >> 12, clamped
 *
 *    The bounds in the right column are tables.c's admission conditions
 *    (row_fast), so no product exceeds 2^62, no sum 2^63 and no result
 *    int32 (2 - d and 2 - d x are below 2^31 although 2 is not: SIMD lanes
 *    compute them as uint32 differences from 2^31, C in int64).  d > 0 on
 *    an admitted row: v.f <= 0 cannot happen there.
 *    Error: x has relative error delta^(2^(newton+1)), newton chosen so
 *    that this moves no position on the screen by more than 2^-10 px
 *    (tables.c); each shift floors (a few units of 2^-29 in s, 2^-12 px
 *    in the position) and the Q15 coefficients add < 2^-14 px: about 1e-3
 *    px in all.
 *
 *    The exact path (other rows, sphere rows, RFIXED_EXACT) follows
 *    SCENE.md per pixel in 64-bit integers with any slope up to
 *    FX_SLOPE_MAX:
 *
 *      reflect  P  = t'_x h_x + t'_y h_y,  B = P + 1/sigma,  h2 = |h|^2
 *               s'_x = (1 + h2) t'_x - 2 B h_x
 *               s'_y = (1 + h2) t'_y - 2 B h_y
 *               s'_z = (1 - h2) / sigma + 2 P                      Q24
 *               which is s = |m|^2 q - 2 (q.m) m divided by V sigma
 *               (tables.c); bounds with |h| <= 4, |t'| <= 1: |s'| <= 105.
 *      project  Dn = s'_y a1 - s'_z a2,  Nw = s'_y b1 + s'_z b2,
 *               Nu = s'_y t'_x g1 + s'_x g2                        Q52
 *               each term below 2^60.  Dn is normalised to [2^23, 2^24)
 *               (the same shift on Nu, Nw keeps the ratios), and 2^47 / Dn
 *               comes from a reciprocal table and one Newton step (relative
 *               error < 2^-23, no division); two products give the ratios
 *               Nu / Dn and Nw / Dn in Q24, saturated at 256 (far off
 *               screen).  u' = fu Nu / Dn, w' = F Nw / Dn, in Q8 pixels.
 *      sample   i' = floor(u' + W/2), j' = floor(S/2 - w'), clamped.
 *
 *    Its error (docs/accuracy.md): the cosine table dominates, ~2 F |A K|
 *    2e-4 px; the ratios keep 23 bits, 1e-4 px at u' = 2000.
 *
 * Rows whose wave_reach (tables.c: a bound on how far any slope of the
 * scene can move any sample of the row) is below half a pixel skip the
 * slope stage and take the flat sample, unless RFIXED_EXACT.
 *
 * Kernels.  The C functions (slopes_c, fast_pixel) define the arithmetic;
 * SSE2 (slopes only), AVX2 and AVX-512F (both stages, chosen at run time)
 * and NEON (aarch64) reproduce it bit for bit: tests/test_fixed.c compares
 * them with RFIXED_PORTABLE, and the NEON and SSE2 kernels were checked
 * the same way under qemu.  Each fast kernel is specialised at compile
 * time on the Newton count and on whether the row can fall back or dive
 * (tables_fast), so rows where tables.c proves a case impossible do not
 * test for it.  Measured on the development machine (x86-64, one core,
 * 1920x1080 breeze, 1.04 M water pixels): slopes 0.4 ms and geometry
 * 1.0 ms a frame with AVX-512 (1.95 ms with AVX2), against 17.7 ms for
 * the per-pixel exact path that was the only one before.
 *
 * A sample differs from the reference only when its exact position lies
 * within the error of a pixel edge, or the problem is ill-conditioned
 * (grazing rays, |s_y| ~ 0).
 */
#include "render/fixed/fixed.h"
#include "base/clock.h"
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
}

/* The kernel sets this build has; the others stay empty. */
static const rfixed_kernels kernel_sets[SIMD_NSETS] = {
	[SIMD_C] = { slopes_c, rfixed_fast_c, rfixed_fresnel_c },
#if SIMD_X86
	[SIMD_SSE2] = { slopes_sse2, rfixed_fast_c, rfixed_fresnel_c },
	[SIMD_AVX2] = { slopes_avx2, rfixed_fast_avx2, rfixed_fresnel_avx2 },
	[SIMD_AVX512] = { slopes_avx2, rfixed_fast_avx512, rfixed_fresnel_avx512 },
#endif
#if SIMD_ARM_NEON
	[SIMD_NEON] = { slopes_neon, rfixed_fast_neon, rfixed_fresnel_c },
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
	f->S = t->S;
	f->R = t->first_const;
	f->i0 = i0;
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
			rfixed_exact_chunk(t, row, x0, cn, hx, hy, waves, idx + x0,
					   st);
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
		if (timing) {
			uint64_t t3 = (uint64_t)clock_mono_ns();

			st->ns_slopes += t1 - t0;
			st->ns_geometry += t2 - t1;
			if (refl) /* a stage that did not run costs nothing */
				st->ns_fresnel += t3 - t2;
		}
	}
	st->water += (uint64_t)n;
	st->normals += waves ? (uint64_t)n : 0;
	st->skipped += t->nwaves > 0 && !waves ? (uint64_t)n : 0;
}

void rfixed_row(const tables *t, const rfixed_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		engine_stats *st)
{
	if (row->last <= row->first)
		return;
	if (t->projection == SCENE_RECTILINEAR)
		rect_row(t, fr, row, idx, refl, st);
	else
		rfixed_sphere_row(t, fr, row, idx, refl, st);
}
