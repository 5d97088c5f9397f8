/*
 * tables.h - everything the fixed-point and float renderers need that
 * depends on the viewpoint, the projection and the screen, but not on time.
 *
 * Built once per viewpoint by tables_build() (double precision, libm
 * allowed), read by the frame loop (integers only).  The design note at the
 * top of tables.c derives every coefficient; render/fixed/fixed.c's design
 * note explains the per-pixel arithmetic that consumes them.
 *
 * Memory, all tables together, for a W x S screen with N water pixels:
 *   rectilinear: sizeof(tables_row) per water row (~0.5 KB) plus the slope
 *     rotations, 128 bytes per wave per row, + 2 bytes per column: 0.5 MB
 *     for four waves at 1920x1080, 0.5 bytes per water pixel.
 *   sphere: the same plus 12 bytes per water pixel (its line of sight,
 *     which is not linear along a row, and its flat-water reciprocal for
 *     the fast path): 12.6 bytes per water pixel.
 *   calm water (either projection) adds the 4-byte gather index of every
 *     water pixel: the frame is one precomputed gather.
 * The constant tables of render/fixed/fx.h are shared by every viewpoint:
 * cosines 32 KB, cosine-sine pairs 64 KB, arctangents 4 KB and 16 KB,
 * reciprocals 8 KB, reciprocal square roots 1.5 KB, Schlick's term 8 KB:
 * 134 KB in all.
 */
#ifndef TABLES_H
#define TABLES_H

#include <stddef.h>
#include <stdint.h>

#include "render/fixed/fx.h"
#include "scene/scene.h"

/*
 * The rectilinear fast path of the fixed engine for one row: coefficients
 * normalised by the row's flat-water Dn (tables.c derives them and the
 * bounds that admit the row), so that d = Dn / Dn0 is within delta of 1
 * for every slope the scene can make.  newton = 0: the row takes the
 * exact path.
 */
typedef struct tables_fast {
	int newton;       /* Newton steps after x0 = 2 - d: 1 to 3; 0 = exact */
	int kd;           /* d = (al1 sy + al2 sz) >> kd, Q30 */
	int32_t al1, al2; /* A1 / Dm and -A2 / Dm, Q(kd + 1) */
	int32_t be1, be2; /* F B1 / Dm, F B2 / Dm, pixels, Q15 */
	int32_t ga2;      /* F L G2 / Dm, pixels, Q15 */
	int64_t g0, dg;   /* G(i) = (g0 + i dg) >> 16: F L G1 T(i) / Dm, Q15 */
	int fallback;     /* 1 if s_y <= 0 can happen on the row */
	int dive;         /* 1 if s_z < 0 can happen on the row */
} tables_fast;

/*
 * The sphere's fast path of the fixed engine for one row (tables_sphere.c
 * derives it and the bounds that admit the row): the exact path's three
 * sums with one int32 scale for the row, Q29 rays in, and each pixel's
 * flat-water Dn divided out by its tables.sr entry, so that d = Dn / Dn0
 * is within delta of 1 for every slope the scene can make.  newton = 0:
 * the row takes the exact path.
 */
typedef struct tables_sfast {
	int newton;            /* Newton steps after x0 = 2 - d: 1 or 2 */
	int32_t a1, a20, a21;  /* Dn  = (sy a1 + sz a20 + qz a21) >> 32 */
	int32_t b1, b20, b21;  /* Nw' = (sy b1 + sz b20 + qz b21) >> 32 */
	int32_t g1, g20, g21;  /* Nu' = (qt g1 + sx g20 + qx g21) >> 32 */
	int kr;                /* d = (Dn r) >> kr, Q30; 0 .. 26 */
	int water;             /* the row's water pixels */
} tables_sfast;

/* Pixels per slope rotation block (the slope stage's unit). */
#define TABLES_BLOCK 16

/* A row whose wave_reach is below this many pixels skips the waves. */
#define TABLES_SKIP_PX 0.5f

/*
 * A row coefficient x, a quotient by its sum's scale (tables.c) in
 * [-1, 1], as x = m 2^-(28 + e): m is Q28, |m| <= 2^28, rounded to
 * nearest; e in 0 .. TABLES_COEF_E is the most extra fraction bits that
 * keep |m| <= 2^28, so m has 27 significant bits or more (relative
 * rounding 2^-28) unless |x| < 2^-TABLES_COEF_E, where the absolute
 * rounding is 2^-(29 + TABLES_COEF_E).  x = 0 is m = e = 0.  A product
 * with a Q24 ray component s (|s| < 2^31) is (s m) >> e, Q52: below 2^59,
 * floored to 2^-52 of the scale.
 */
typedef struct tables_coef {
	q28_t m;
	int e;
} tables_coef;
#define TABLES_COEF_E 30

/*
 * One water row.  Units: the line of sight t = q / V = d / -d_z (so
 * t_z = -1) is stored scaled by the row's sigma = max(|t_x|, |t_y|, 1) over
 * the row: t' = t / sigma, |t'| <= 1.  Coefficients are the design note's
 * quotients of Dn's terms by lambda (m^2), of Nw's by lambda_w = lambda
 * 2^nw_shift (m^2), and of Nu's by lambda_u (m), each in [-1, 1] with its
 * own precision (tables_coef).
 */
typedef struct tables_row {
	int j;            /* screen row */
	int first, last;  /* pixels [first, last) may be water */
	size_t pix;       /* sphere: index of pixel `first` in tables.pix */
	q30_t ty;         /* rectilinear: t'_y, the same for the whole row */
	int64_t tx0, dtx; /* rectilinear: t'_x(i) = (tx0 + i dtx) >> 16 */
	q30_t inv_sigma;  /* 1 / sigma */
	tables_coef a1;   /* (H D + V^2) / lambda */
	tables_coef a2_0, a2_1; /* V dY / lambda = a2_0 - a2_1 t'_y */
	tables_coef b1;   /* V Y / lambda_w */
	tables_coef b2_0, b2_1; /* H dY / lambda_w = b2_0 - b2_1 t'_y */
	tables_coef g1;   /* V sigma / lambda_u */
	tables_coef g2_0, g2_1; /* dY / lambda_u = g2_0 - g2_1 t'_y */
	int nw_shift;     /* lambda_w / lambda = 2^nw_shift, -60 .. 60: Nw
			   * times 2^nw_shift is in lambda's unit */
	int64_t fu;       /* rectilinear: u' = fu * Nu / Dn, F L lambda_u / lambda,
			   * Q(fu_bits) */
	int fu_bits;      /* 8 .. 24, the most that keep fu below 2^30 */
	double fu_f;      /* fu itself, for the float engine */
	int64_t kappa;    /* sphere: x = kappa Nu / Dn, L lambda_u / lambda,
			   * Q(kappa_bits) */
	int kappa_bits;   /* 16 .. 46, the most that keep kappa below 2^30 */
	/* Waves: the spatial part of each wave's phase, in turns.
	 * rectilinear: phase(i) = ph0 + i dph; sphere: phase = ph0 +
	 * ((phx t'_x + phy t'_y) >> 30), products modulo 2^64. */
	turn32_t ph0[SCENE_MAX_WAVES];
	turn32_t dph[SCENE_MAX_WAVES];
	uint64_t phx[SCENE_MAX_WAVES], phy[SCENE_MAX_WAVES];
	/* Largest sample displacement, in pixels, that waves of the scene
	 * can cause anywhere in this row (an upper bound; see tables.c);
	 * INFINITY where no bound was derived. */
	float wave_reach;
	/* 1 if wave_reach is below half a pixel: the row takes the flat
	 * sample unless the frame asks for the exact path. */
	int skip_waves;
	/* Rectilinear: the slope stage's rotations for this row (see
	 * tables.c), nwaves * 2 * TABLES_BLOCK pairs of int16. */
	const int16_t *rot;
	tables_fast fast;
	tables_sfast sfast; /* sphere */
} tables_row;

/* Sphere: one water pixel's line of sight; tx = TABLES_NOT_WATER marks a
 * sky pixel inside [first, last). */
typedef struct tables_pix {
	q30_t tx, ty;
} tables_pix;
#define TABLES_NOT_WATER INT32_MIN

typedef struct tables {
	int W, S;
	scene_projection projection;
	int shore_row;       /* R of the centre column */
	int sky_rows;        /* rows 0 .. sky_rows-1 may be sampled */
	int above;           /* and the virtual rows -above .. -1 (above.h):
			      * a sample (i', j') is index (j' + above) W + i' */
	int16_t *first_row;  /* R(i) per column, clamped to >= 1 */
	q8w_t f_q8;          /* F, Q8 (sphere positions) */
	int64_t f_q;         /* F in Q(f_bits): w' = F Nw / Dn (rectilinear) */
	int f_bits;          /* 8 .. 24, the most that keep f_q below 2^30 (a
			      * Q8 F below a pixel or two is off by a share of
			      * a percent, pixels at a ratio of hundreds) */
	double f;            /* F itself, for the float engine */
	q8w_t fturn_q8;      /* sphere: F * 2 pi, pixels per turn, Q8 */
	int nrows;
	tables_row *rows;
	tables_pix *pix;     /* sphere only */
	size_t npix;
	/* Waves: slope coefficients A K cos a and A K sin a, Q24, saturated
	 * to +-FX_SLOPE_MAX; the time part of the phase comes per frame. */
	int nwaves;
	q24_t akc[SCENE_MAX_WAVES], aks[SCENE_MAX_WAVES];
	scene_wave_k wk[SCENE_MAX_WAVES];
	double amp[SCENE_MAX_WAVES]; /* A_k, m */
	/* Rectilinear slope stage: raw slopes are sums of int16 products in
	 * Q(slope_q); rot holds every row's rotations (tables.c). */
	int slope_q;
	int16_t *rot;
	/* Rectilinear: R(i) is the same for every column (rows are then
	 * clamped to [0, first_const - 1] without a lookup); 0 if not. */
	int first_const;
	/* Calm water: the gather index (j' W + i') of every water pixel, in
	 * row order, and nothing else is needed per frame. */
	uint32_t *calm;
	size_t *calm_off; /* where each row's indices start in calm */
	size_t bytes; /* memory of everything above */
	/* Sphere fast path: per water pixel (as pix) r = 2^(30 + kr) / Dn0,
	 * its row's flat-water Dn in the row's int unit, 0 for a sky pixel
	 * (tables_sfast); per wave A K cos a and A K sin a as int16,
	 * Q(slope_q - 14), saturated like akc and aks. */
	int32_t *sr;
	int16_t sak[SCENE_MAX_WAVES][2];
} tables;

/* The rectilinear slope stage's format for these waves (amplitudes and
 * derived constants): raw slopes are Q(slope_q), the rotation pairs
 * Q(slope_q - 14). */
int tables_slope_q(int nwaves, const double *amp, const scene_wave_k *wk);

/* NULL with errno (ENOMEM). */
tables *tables_build(const scene *sc, const scene_geom *g);
void tables_free(tables *t);

#endif
