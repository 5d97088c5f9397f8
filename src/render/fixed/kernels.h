/*
 * kernels.h - inside the fixed-point renderer: its stages and its kernels.
 *
 * Private to render/fixed/.  fixed.c runs a row in chunks through the
 * stages: the slopes (render/slopes.h), the geometry (the fast path of the
 * kernels below, or the exact path of exact.c) and the reflectance
 * (fresnel.c).  A kernel is the inner loop of a stage over a chunk;
 * kernels_c.c holds the portable C ones, which define the arithmetic, and
 * kernels_avx2.c, kernels_avx512.c and kernels_neon.c reproduce them bit
 * for bit in SIMD lanes (tests/test_fixed.c and tests/test_gather.c compare
 * every kernel set the machine runs with C).  A SIMD kernel does the
 * leading pixels of a chunk, a multiple of its width, and returns how
 * many; the C kernel's tail function finishes the chunk.  A kernel set is
 * one entry of the table at the end (struct rfixed_kernels).
 */
#ifndef RENDER_FIXED_KERNELS_H
#define RENDER_FIXED_KERNELS_H

#include <stdint.h>

#include "render/fixed/fixed.h"
#include "render/simd.h"
#include "render/slopes.h"

/* Pixels per pass; a multiple of TABLES_BLOCK.  Two int32 arrays of it
 * live on the stack (4 KB). */
#define RF_CHUNK 512

/* A kernel set (the end of this file). */
typedef struct rfixed_kernels rfixed_kernels;

/* ------------------------------------------------------------------ */
/* The geometry's fast path.                                           */

/* What a fast pass needs, per row. */
typedef struct fastrow {
	int64_t tx, dtx;   /* T(x) = (tx + x dtx) >> 16 for chunk pixel x */
	int64_t g, dg;     /* G(x) = (g + x dg) >> 16 */
	int32_t U, I, U29, I29;
	int32_t al1, al2, be1, be2, ga2;
	int kd, newton;
	int fallback, dive; /* whether the row can have them (tables_fast) */
	int32_t W, S, R; /* S + 2E and R + E: j' + E is the row of the
			  * saved sky (render/above.h) */
} fastrow;

typedef struct fastcount {
	uint64_t fallback, dive, clamped;
} fastcount;

/* One specialisation per Newton count (1 to 3) and per possible case. */
#define RF_SPECIALISE_N(fn, f, nt, ...)                                     \
	((f)->fallback ? ((f)->dive ? fn(__VA_ARGS__, nt, 1, 1)             \
				    : fn(__VA_ARGS__, nt, 1, 0))            \
		       : ((f)->dive ? fn(__VA_ARGS__, nt, 0, 1)             \
				    : fn(__VA_ARGS__, nt, 0, 0)))
#define RF_SPECIALISE(fn, f, ...)                                           \
	((f)->newton == 1   ? RF_SPECIALISE_N(fn, f, 1, __VA_ARGS__)        \
	 : (f)->newton == 2 ? RF_SPECIALISE_N(fn, f, 2, __VA_ARGS__)        \
			    : RF_SPECIALISE_N(fn, f, 3, __VA_ARGS__))

/* Pixels [x0, n) of a chunk (kernels_c.c): a SIMD kernel's tail. */
void rfixed_fast_tail(const fastrow *f, int x0, int n, const int32_t *hx,
		      const int32_t *hy, uint32_t *idx, fastcount *cnt);
/* The leading pixels of [0, n); returns how many (C: all). */
int rfixed_fast_c(const fastrow *f, int n, const int32_t *hx,
		  const int32_t *hy, uint32_t *idx, fastcount *cnt);
int rfixed_fast_avx2(const fastrow *f, int n, const int32_t *hx,
		     const int32_t *hy, uint32_t *idx, fastcount *cnt);
int rfixed_fast_avx512(const fastrow *f, int n, const int32_t *hx,
		       const int32_t *hy, uint32_t *idx, fastcount *cnt);
int rfixed_fast_neon(const fastrow *f, int n, const int32_t *hx,
		     const int32_t *hy, uint32_t *idx, fastcount *cnt);

/* Pixels [x0, x0 + n) of a rectilinear row by the fast path (fixed.c),
 * from Q30 slopes. */
void rfixed_geometry_fast(const rfixed_kernels *k, const tables *t,
			  const tables_row *row, int x0, int n,
			  const int32_t *hx, const int32_t *hy, uint32_t *idx,
			  engine_stats *st);

/* ------------------------------------------------------------------ */
/* The exact path (exact.c).                                           */

/* Pixels [x0, x0 + n) of a rectilinear row from the slope stage's raw
 * slopes (Q(slope_q); unused if !waves), with kernel set k's exact
 * kernel where the row allows it (exact.c, rfixed_exact_chunk). */
void rfixed_exact_chunk(const rfixed_kernels *k, const tables *t,
			const tables_row *row, int x0, int n, const int32_t *hx,
			const int32_t *hy, int waves, uint32_t *idx,
			engine_stats *st);

/*
 * What an exact kernel needs of a rectilinear chunk: exact.c's per-pixel
 * arithmetic (its C loop is the definition) on a row whose every column
 * has the same first water row (top), whose coefficients fit int32 and
 * whose fu and F are not negative, with slopes from the slope stage in
 * Q(24 + rs), rs >= 0.  t'_x of pixel x is (tx + x dtx) >> 16 and its
 * column i0 + x.
 */
typedef struct exrow {
	int64_t tx, dtx;
	int64_t fu, fq; /* u' = ru fu >> fus, w' = rw fq >> fqs */
	int32_t ty, is;
	int32_t a1, a2, b1, b2, g1, g2; /* the row's coefs (exact.c) */
	int ea1, ea2, eb1, eb2, eg1, eg2;
	int ws; /* nw_shift */
	int fus, fqs, rs;
	int i0, W, S, above, top;
} exrow;

typedef struct exactcount {
	uint64_t dive, above, clamped;
} exactcount;

/* The leading pixels of [0, n) of such a chunk; returns how many.  The
 * pixels among them that the kernel leaves to C (a fallback, a ratio
 * saturated beyond 128) are listed in redo (*nredo of them), their
 * indices and counts not written. */
int rfixed_exact_avx512(const exrow *e, int n, const int32_t *hx,
			const int32_t *hy, uint32_t *idx, exactcount *cnt,
			uint16_t *redo, int *nredo);

/* One pixel (column i) of a sphere row with line of sight (tx, ty) and
 * slopes (hx, hy), Q24: its gather index, its kind counted in st. */
uint32_t rfixed_exact_sphere_pixel(const tables *t, const tables_row *row, int i,
				   q30_t tx, q30_t ty, int64_t hx, int64_t hy,
				   engine_stats *st);

/* ------------------------------------------------------------------ */
/* Sphere rows (sphere.c).                                             */

/* A whole sphere row, pixel by pixel, with its reflectances if refl. */
void rfixed_sphere_row(const tables *t, const rfixed_frame *fr,
		       const tables_row *row, uint32_t *idx, uint16_t *refl,
		       engine_stats *st);

/* ------------------------------------------------------------------ */
/* Fresnel reflectance.                                                */

/*
 * Schlick's reflectance in Q8 for the angle between -q and n, from the
 * line of sight a = (t'_x, t'_y, 1/sigma) (-q up to the sign of z and a
 * positive factor, Q30, |a| components <= 1) and the slopes h (Q24,
 * saturated to +-FX_SLOPE_MAX): with m = (h_x, h_y, 1) (n up to the sign
 * of x, y and a factor), cos = B / (|a| |m|), B = t'_x h_x + t'_y h_y +
 * 1/sigma.
 *
 * No division, no square root, no libm:
 *   B   exact, Q54, |B| < 2^58
 *   aa  |a|^2, Q30 (floor, then | 1 so that den >= 2^24), < 3 2^30
 *   mm  |m|^2, Q24 (floor), < 33 2^24
 *   den aa mm, Q54, in [2^24, 2^62)
 *   den is brought to [2^60, 2^62) by an even left shift 2k (k = z / 2);
 *   its top bits index fx_rsqrt_table, y = 2^16 / sqrt(den 2^(2k) / 2^60)
 *   (fx.h: relative error 2^-10, so 0.1/256 of R), and
 *   cos = B 2^k y 2^-60 in Q30 = ((8 B) >> (30 - k)) y >> 16,
 *   clamped to 1; its top 12 bits index fx_schlick_table (0.65/256).
 * The floors lose under 2^-24 of den; since B^2 <= |a|^2 |m|^2 and aa >= 1
 * the shifted B is below 2^31.5 (so 32-bit lanes can multiply it) and the
 * cosine below 1.42.  A normal facing away from the eye (B <= 0) has cos
 * 0, R = 1, as in the reference: B is clamped at 0 and the table's entry 0
 * is 256.  Within 0.75/256 of Schlick's R for these inputs; the SIMD
 * kernels compute exactly this.
 */
static inline __attribute__((always_inline)) uint16_t
fresnel_px(q30_t tx, q30_t ty, q30_t inv_sigma, int64_t hx, int64_t hy)
{
	int64_t B = (int64_t)tx * hx + (int64_t)ty * hy +
		    (int64_t)inv_sigma * FX_ONE24;
	uint64_t aa = (((uint64_t)((int64_t)tx * tx) +
			(uint64_t)((int64_t)ty * ty +
				   (int64_t)inv_sigma * inv_sigma)) >> 30) | 1;
	uint64_t mm = ((uint64_t)(hx * hx + hy * hy) >> 24) + FX_ONE24;
	uint64_t den = aa * mm;
	int z = (__builtin_clzll(den) & ~1) - 2;
	uint64_t y = fx_rsqrt_table[((den << z) >> (60 - FX_RSQRT_BITS)) -
				    (1u << FX_RSQRT_BITS)]; /* Q16 */
	uint64_t c = ((((uint64_t)(B > 0 ? B : 0) * 8) >> (30 - z / 2)) * y) >> 16;

	return fx_schlick_table[(c < FX_ONE30 ? c : FX_ONE30) >>
				(30 - FX_SCHLICK_BITS)];
}

/*
 * A rectilinear chunk for the Fresnel kernels: t'_x of pixel x is
 * (tx46 + x dtx) >> 16, the geometry's ramp; the slopes come raw from the
 * slope stage, Q(q), and are taken to Q24 saturated at +-FX_SLOPE_MAX as
 * h = clamp(clamp(raw, +-pre) >> rs << ls, +-FX_SLOPE_MAX), which is exact
 * for q >= 24 (rs = q - 24) and for q < 24 (pre = FX_SLOPE_MAX 2^q,
 * ls = 24 - q).
 */
typedef struct fzrow {
	int64_t tx46, dtx;
	q30_t ty, is;
	int64_t kk; /* t'_y^2 + (1/sigma)^2, Q60 */
	int32_t pre;
	int rs, ls;
} fzrow;

#define FZ_LIM (FX_SLOPE_MAX * (1 << 24))

/* Reflectances of pixels [0, n) of a rectilinear chunk from x0, from the
 * raw slopes of the slope stage (Q(q); zeros for calm rows) (fresnel.c). */
void rfixed_fresnel_chunk(const rfixed_kernels *k, const tables_row *row,
			  int x0, int n, int q, const int32_t *hx,
			  const int32_t *hy, uint16_t *refl);
/* Pixels [x, n) (kernels_c.c): a SIMD kernel's tail. */
void rfixed_fresnel_tail(const fzrow *f, int x, int n, const int32_t *hx,
			 const int32_t *hy, uint16_t *refl);
/* The leading pixels of [0, n); returns how many (C: all). */
int rfixed_fresnel_c(const fzrow *f, int n, const int32_t *hx,
		     const int32_t *hy, uint16_t *refl);
int rfixed_fresnel_avx2(const fzrow *f, int n, const int32_t *hx,
			const int32_t *hy, uint16_t *refl);
int rfixed_fresnel_avx512(const fzrow *f, int n, const int32_t *hx,
			  const int32_t *hy, uint16_t *refl);
int rfixed_fresnel_neon(const fzrow *f, int n, const int32_t *hx,
			const int32_t *hy, uint16_t *refl);

/* ------------------------------------------------------------------ */
/* The sphere's fast path (sphere.c drives it, kernels_c.c defines it).  */

/*
 * The slopes of a sphere chunk, one cosine lookup per wave and pixel:
 * wave k's phase at line of sight (T, U) (Q30) is base + ((phx T + phy U)
 * >> 30) modulo 2^32 (render/slopes.h, slopes_pixel_phases), taken in
 * 32-bit pieces: with phx = xhi 2^32 + xlo (xlo read as int32, xhi
 * carrying its sign bit), (phx T) >> 30 = 4 xhi T + ((xlo T) >> 30)
 * modulo 2^32, so the phase is base + 4 (xhi T + yhi U) + ((xlo T + ylo U)
 * >> 30), the last sum in 64 bits, bit for bit the 64-bit product's.
 * Raw slopes sum_k C_k ak_k (Q14 cosine, int16 ak of tables.sak,
 * Q(slope_q), |raw| < 2^29), shifted right by hs = slope_q - 30 to Q30.
 */
typedef struct sfslopes {
	const tables_pix *pix; /* the chunk's pixels */
	int nwaves;
	uint32_t base[SCENE_MAX_WAVES], xhi[SCENE_MAX_WAVES],
		yhi[SCENE_MAX_WAVES];
	int32_t xlo[SCENE_MAX_WAVES], ylo[SCENE_MAX_WAVES];
	int32_t akx[SCENE_MAX_WAVES], aky[SCENE_MAX_WAVES];
	unsigned bits; /* cosine entries used: 2^bits */
	int hs;
} sfslopes;

/* What a sphere geometry pass needs (tables.h, tables_sfast). */
typedef struct sfrow {
	const tables_pix *pix; /* the chunk's pixels */
	const int32_t *r;      /* their r, 0 for a sky pixel */
	const int16_t *top;    /* R(i) per column (tables.first_row) */
	int32_t I;
	int32_t a1, a20, a21, b1, b20, b21, g1, g20, g21;
	int kr, newton;
	int32_t f8;            /* F, Q8, below 2^28 */
	int32_t W, S, above;
} sfrow;

/* Slopes of pixels [x0, n) of a chunk (kernels_c.c): a SIMD kernel's tail. */
void rfixed_sphere_slopes_tail(const sfslopes *s, int x0, int n, int32_t *hx,
			       int32_t *hy);
/* The leading pixels of [0, n); returns how many (C: all). */
int rfixed_sphere_slopes_c(const sfslopes *s, int n, int32_t *hx, int32_t *hy);
int rfixed_sphere_slopes_avx2(const sfslopes *s, int n, int32_t *hx,
			      int32_t *hy);
int rfixed_sphere_slopes_neon(const sfslopes *s, int n, int32_t *hx,
			      int32_t *hy);

/* Gather indices of pixels [x0, n) of a chunk from their Q30 slopes
 * (ENGINE_SKY where r = 0), dives and clamped samples counted
 * (kernels_c.c). */
void rfixed_sphere_fast_tail(const sfrow *f, int x0, int n, const int32_t *hx,
			     const int32_t *hy, uint32_t *idx, fastcount *cnt);
/* The leading pixels of [0, n); returns how many (C: all). */
int rfixed_sphere_fast_c(const sfrow *f, int n, const int32_t *hx,
			 const int32_t *hy, uint32_t *idx, fastcount *cnt);
int rfixed_sphere_fast_avx2(const sfrow *f, int n, const int32_t *hx,
			    const int32_t *hy, uint32_t *idx, fastcount *cnt);
int rfixed_sphere_fast_neon(const sfrow *f, int n, const int32_t *hx,
			    const int32_t *hy, uint32_t *idx, fastcount *cnt);

/* ------------------------------------------------------------------ */
/* The table.                                                          */

/*
 * One kernel set: a kernel per stage.  Sets without a SIMD kernel for a
 * stage hold the C one (SSE2 has no Fresnel kernel and no fast geometry,
 * AVX-512 takes AVX2's slope stage); exact is NULL where exact.c's own
 * loop does every pixel (all sets but AVX-512).
 */
struct rfixed_kernels {
	slopes_kernel *slopes;
	int (*fast)(const fastrow *f, int n, const int32_t *hx,
		    const int32_t *hy, uint32_t *idx, fastcount *cnt);
	int (*fresnel)(const fzrow *f, int n, const int32_t *hx,
		       const int32_t *hy, uint16_t *refl);
	int (*exact)(const exrow *e, int n, const int32_t *hx,
		     const int32_t *hy, uint32_t *idx, exactcount *cnt,
		     uint16_t *redo, int *nredo);
	int (*sphere_slopes)(const sfslopes *s, int n, int32_t *hx,
			     int32_t *hy);
	int (*sphere_fast)(const sfrow *f, int n, const int32_t *hx,
			   const int32_t *hy, uint32_t *idx, fastcount *cnt);
};

/* The set s, which must be available (simd_available). */
const rfixed_kernels *rfixed_kernels_for(simd_set s);

#endif
