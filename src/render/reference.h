/*
 * reference.h - the double-precision reference renderer.
 *
 * The steps of docs/model.md §5, a pixel at a time, with libm: the ground truth
 * that every fast path is measured against.  Slow by design; used by tests,
 * by the accuracy report and by `--renderer reference`.
 */
#ifndef REFERENCE_H
#define REFERENCE_H

#include "pixels/canvas.h"
#include "scene/scene.h"

/* What happened to a pixel, as docs/model.md §5 names the cases. */
typedef enum reference_kind {
	REF_SKY = 0,   /* not water: never written */
	REF_WATER,     /* the ordinary case */
	REF_FALLBACK,  /* s_y <= 0: took the flat-water sample (§5.4) */
	REF_DIVE,      /* a_z < 0: clamped to the shore line (§5.5) */
	REF_ABOVE      /* rectilinear, v.f <= 0: top row of its column */
} reference_kind;

typedef struct reference_sample {
	reference_kind kind;
	int si, sj;         /* the saved sky pixel sampled; sj < 0: a
			     * virtual row above it (§5.8) */
	double su, sw;      /* its unclamped screen position (u', w') */
	double reflectance; /* R of the colour blend (1 without a tint) */
	double n[3];        /* the unit normal used */
} reference_sample;

typedef struct reference reference;

/* NULL with errno ENOMEM.  The geometry must come from scene_geom_init. */
reference *reference_new(const scene *sc, const scene_geom *g);
void reference_free(reference *ref);
void reference_set_time(reference *ref, scene_time t);

/* R(i), the first water row of column i, and the largest of them: rows
 * 0 .. reference_sky_rows()-1 are all a renderer may sample. */
int reference_first_water_row(const reference *ref, int i);
int reference_sky_rows(const reference *ref);
/* E, the virtual rows -E .. -1 above row 0 that the scene's rule adds
 * (render/above.h): samples are in rows -E .. R(i) - 1. */
int reference_above_rows(const reference *ref);

/* One pixel, (i, j) of the screen. */
reference_kind reference_sample_at(const reference *ref, int i, int j,
				   reference_sample *out);

/*
 * For the conditioning (render/condition.h): the slopes (h_x, h_y) of the
 * waves at pixel (i, j) and its sight ray q (docs/model.md §5.1, §6.4), 0
 * for sky; and the pixel's kind and unclamped position (u', w') when its
 * surface has the slopes (hx, hy) instead (§5.3 to §5.6: REF_WATER, DIVE,
 * ABOVE or FALLBACK, the last without the flat sample; REF_SKY for sky).
 */
int reference_slopes_at(const reference *ref, int i, int j, double q[3],
			double *hx, double *hy);
reference_kind reference_position_at(const reference *ref, int i, int j,
				     double hx, double hy, double *su,
				     double *sw);

/*
 * Writes every water pixel of `out` from `sky`, the saved sky of
 * render/above.h: E virtual rows, then a copy of the screen taken before
 * anything was written (same width and format; only its rows
 * 0 .. E + reference_sky_rows()-1 are read).  Sky pixels of `out` are not
 * touched.
 */
void reference_render(const reference *ref, const canvas *sky, canvas *out);

#endif
