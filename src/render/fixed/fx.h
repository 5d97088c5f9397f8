/*
 * fx.h - the fixed-point formats and the constant tables (cosine,
 * arctangent, reciprocals, Fresnel) of the table engines: tables.c builds
 * with them, the slope stage, the fixed engine and the float engine's
 * rarer paths read them.
 *
 * Every value in the per-pixel code has one of these types; the name says
 * the format.  Overflow policy: none of the arithmetic below may overflow
 * for inputs in the stated ranges (the ranges are enforced where values
 * enter: slopes saturate, ratios are bounded before they are divided), and
 * UBSan checks that in the tests.  Right shifts of negative values are
 * arithmetic (floor), as GCC and Clang define them; the static assertions
 * below stop a compiler that does otherwise.
 *
 *   turn32_t  angle in turns, Q0.32, unsigned: 2^32 is one full turn, and
 *             arithmetic wraps modulo a turn by C's unsigned rules.  Wave
 *             phases live here, so time never loses precision.
 *   q30_t     Q1.30 in int32: [-2, 2), step 2^-30 = 9.3e-10.  Unit-bounded
 *             directions (the line of sight scaled to |t'| <= 1).
 *   q24_t     Q7.24 in int32: [-128, 128), step 6.0e-8.  Surface slopes
 *             (saturated to +-FX_SLOPE_MAX) and the reflected ray (bounded
 *             by 105 when the slopes are; see render/fixed/exact.c).
 *   q28_t     Q3.28 in int32: [-8, 8), step 3.7e-9.  The mantissas of the
 *             per-row coefficients, in [-1, 1] (tables_coef in
 *             render/tables.h: each with its own exponent).
 *   q52w_t    Q11.52 in int64: products of a q24_t and a coefficient,
 *             summed two at a time (|x| < 2^61).
 *   q8w_t     Q55.8 in int64: screen positions in pixels, step 1/256.
 *   q14c_t    Q1.14 in int16: cosine table entries, [-1, 1].
 */
#ifndef FIXED_H
#define FIXED_H

#include <stdint.h>

typedef uint32_t turn32_t;
typedef int32_t q30_t;
typedef int32_t q24_t;
typedef int32_t q28_t;
typedef int64_t q52w_t;
typedef int64_t q8w_t;
typedef int16_t q14c_t;

_Static_assert((-5 >> 1) == -3 && ((int64_t)-5 >> 1) == -3,
	       "right shifts of negative values must floor");

#define FX_ONE24 ((int64_t)1 << 24)
#define FX_ONE28 ((int64_t)1 << 28)
#define FX_ONE30 ((int64_t)1 << 30)

/* Slopes dh/dx, dh/dy saturate here: a 76 degree tilt.  Steeper water
 * reflects away from the sky almost everywhere (the fallback), and the
 * bound keeps every product of the reflection below 2^61. */
#define FX_SLOPE_MAX 4

/*
 * The cosine table: fx_cos_table[k] = round(cos(2 pi k / FX_COS_SIZE)
 * * 2^14), made by tools/gen_tables.c.  Index by the phase rounded to
 * FX_COS_BITS bits (fx_cos_index): the nearest entry, without
 * interpolation, is off by at most half a step times the largest slope of
 * cos, pi / FX_COS_SIZE = 1.9e-4, plus 3.1e-5 of Q14 rounding; sin(p) is
 * the entry a quarter turn earlier.  A slope error e moves a sample by
 * about 2 F e pixels (F the focal length), so a wave of steepness A K =
 * 0.05 on a 1920-wide screen costs at most ~0.03 px.  Coarser tables for
 * the accuracy report take every 2^n-th entry (fx_cos_index).
 */
#define FX_COS_BITS 14
#define FX_COS_SIZE (1 << FX_COS_BITS)
#define FX_COS_MASK (FX_COS_SIZE - 1)
extern const q14c_t fx_cos_table[FX_COS_SIZE];

/*
 * The same entries paired for the slope stage, one load a lookup:
 * fx_cossin_table[k] holds fx_cos_table[k] in its low 16 bits and
 * round(sin(2 pi k / FX_COS_SIZE) * 2^14) in its high 16 bits (two's
 * complement), so that a 32-bit broadcast is pmaddwd's (C, S) pair.
 */
extern const uint32_t fx_cossin_table[FX_COS_SIZE];

static inline int32_t fx_cossin_c(uint32_t v)
{
	return (int32_t)(v & 0x7fff) - (int32_t)(v & 0x8000);
}

static inline int32_t fx_cossin_s(uint32_t v)
{
	return fx_cossin_c(v >> 16);
}

/*
 * The arctangent table, for the sphere projection's angles:
 * fx_atan_table[k] = round(atan(k / FX_ATAN_SIZE) / 2 pi * 2^32), turns,
 * k = 0 .. FX_ATAN_SIZE (one extra entry so that interpolation needs no
 * test).  Linear interpolation: worst error max|atan''| h^2 / 8 = 4.8e-8
 * rad for h = 2^-10, plus half a unit of Q0.32.
 */
#define FX_ATAN_BITS 10
#define FX_ATAN_SIZE (1 << FX_ATAN_BITS)
extern const turn32_t fx_atan_table[FX_ATAN_SIZE + 1];

/*
 * atan(r) / r as a function of s = r^2, for the equidistant (sphere)
 * projection of a direction given by its rectilinear coordinates:
 * rho_sphere = F_s * atan(r) = F_s * r * fx_atanr(s).  The function is
 * smooth in s (1 - s/3 + s^2/5 ...), so a uniform table in s with linear
 * interpolation serves: fx_atanr_table[k] = round(atan(sqrt(s)) / sqrt(s)
 * * 2^30), s = k * FX_ATANR_RANGE / FX_ATANR_SIZE, k = 0 .. FX_ATANR_SIZE.
 * Worst interpolation error max|g''| h^2 / 8 = 2.0e-6 (relative to g <=
 * 1) for h = 1/64, i.e. 0.002 px at rho = 1000 px.  Directions beyond
 * s = 64 (82.9 degrees off axis) take the slow path of render/fixed/exact.c.
 */
#define FX_ATANR_BITS 12
#define FX_ATANR_SIZE (1 << FX_ATANR_BITS)
#define FX_ATANR_RANGE 64
extern const q30_t fx_atanr_table[FX_ATANR_SIZE + 1];

/*
 * Reciprocals, for the divisions of the exact path: fx_recip_table[k] =
 * round(2^32 / (1 + (k + 1/2) / FX_RECIP_SIZE)), the reciprocal of the
 * midpoint of the k-th of FX_RECIP_SIZE intervals of [1, 2), Q32 (in
 * (2^31, 2^32)).  Its relative error over the interval is below 2^-12;
 * one Newton step squares it (render/fixed/exact.c, recip47).
 */
#define FX_RECIP_BITS 11
#define FX_RECIP_SIZE (1 << FX_RECIP_BITS)
extern const uint32_t fx_recip_table[FX_RECIP_SIZE];

/*
 * Reciprocal square roots, for the Fresnel cosine (fresnel_px of
 * render/fixed/kernels.h): fx_rsqrt_table[k] =
 * round(2^16 / sqrt(1 + (k + 1/2) / 2^8)), the value at the midpoint of
 * the k-th of 3 * 2^8 intervals of [1, 4),
 * Q16 in (2^15, 2^16).  An argument brought to [1, 4) by an even shift
 * indexes it by its top bits.  Worst relative error over each interval,
 * endpoints and rounding included: 2^-10 (at 1; 2^-12 near 4), measured by
 * tests/test_fixed.c.  Schlick's R moves by at most 0.41 times the cosine's
 * relative error (max 4.9 c (1 - c)^4 over c), so the table costs at most
 * 4e-4 = 0.1/256 of R, and the reflectance needs no Newton step.  1.5 KB.
 */
#define FX_RSQRT_BITS 8
#define FX_RSQRT_SIZE (3 << FX_RSQRT_BITS)
extern const uint16_t fx_rsqrt_table[FX_RSQRT_SIZE];

/*
 * Schlick's reflectance R(c) = 0.02 + 0.98 (1 - c)^5 as a function of the
 * cosine c, in Q8 (the blend's format): fx_schlick_table[k] =
 * round(256 R((k + 1/2) / 2^12)) for k < 2^12, the value at the middle of
 * the k-th of 2^12 steps of [0, 1]; entry 2^12 is R(1) (c = 1 exactly).
 * Indexed by c in Q30 shifted right by 18.  Worst error against 256 R(c) over each
 * step, endpoints included: 0.65 (half a Q8 step of rounding, and half a
 * step of c times the largest slope 4.9 of R: 0.15), measured by
 * tests/test_fixed.c.  Entry 0 is 256 (R = 1), so a pixel whose normal
 * faces away from the eye (cos clamped to 0) needs no branch.  8 KB.
 */
#define FX_SCHLICK_BITS 12
#define FX_SCHLICK_SIZE (1 << FX_SCHLICK_BITS)
extern const uint16_t fx_schlick_table[FX_SCHLICK_SIZE + 1];

/* Index of phase p, rounded to the nearest of 2^bits entries, as an index
 * into the full table (bits <= FX_COS_BITS; the sum wraps a full turn). */
static inline uint32_t fx_cos_index(turn32_t p, unsigned bits)
{
	return ((p + ((turn32_t)1 << (31 - bits))) >> (32 - bits))
	       << (FX_COS_BITS - bits);
}

static inline int64_t fx_clamp64(int64_t x, int64_t lo, int64_t hi)
{
	return x < lo ? lo : x > hi ? hi : x;
}

/* A double to fixed point with 2^frac per unit, rounded, saturated to
 * [lo, hi] (table building only; never in the frame loop). */
int64_t fx_from_double(double x, int frac, int64_t lo, int64_t hi);

/* frac(x) as a turn32_t, for x in turns of any size (table building). */
turn32_t fx_turns(double x);

#endif
