/*
 * render.h - one interface over the renderers (reference, fixed, float).
 *
 * A render object is built for one scene on one screen: it saves the sky
 * (rows 0 .. sky_rows-1 of the screen as it is now: saved once, before
 * anything is written, so no renderer ever reads its own output) and
 * builds whatever tables its engine needs.  render_frame() then writes the
 * water pixels of any canvas of the same size and format, for the time set
 * last.  A new viewpoint is a new render object.
 */
#ifndef RENDER_H
#define RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "pixels/canvas.h"
#include "scene/scene.h"

/* The renderers, chosen per run (--renderer). */
typedef enum render_engine {
	RENDER_ENGINE_FIXED,
	RENDER_ENGINE_FLOAT,
	RENDER_ENGINE_REFERENCE
} render_engine;

typedef struct render render;

/*
 * The fixed renderer's accuracy settings (--accuracy; docs/model.md
 * §10.7): the exact default, slopes at every second pixel, positions of
 * first order in the slopes, or both.  In the order of
 * render_accuracy_names.
 */
typedef enum render_accuracy {
	RENDER_ACCURACY_EXACT,
	RENDER_ACCURACY_HALF_RATE,
	RENDER_ACCURACY_FIRST_ORDER,
	RENDER_ACCURACY_FIRST_ORDER_HALF_RATE
} render_accuracy;
/* "exact", "half-rate", "first-order", "first-order-half-rate", NULL. */
extern const char *const render_accuracy_names[];

/* NULL with a message in err (ENOMEM, a scene the engine cannot do,
 * EINVAL for a REFLECT_KERNEL this machine cannot run). */
render *render_new(render_engine engine, const scene *sc, const scene_geom *g,
		   const canvas *screen, char *err, size_t errlen);
/*
 * The same for a new view of prev's sky (a button step), with prev's
 * engine: where the view leaves the saved sky as it was (the same sky
 * rows and column tops, render/above.h), the new renderer takes it over
 * from prev instead of filling its own, and prev is then only good for
 * render_free.  On failure prev is unchanged.
 */
render *render_renew(render *prev, const scene *sc, const scene_geom *g,
		     const canvas *screen, char *err, size_t errlen);
void render_free(render *rd);

void render_set_time(render *rd, scene_time t);
void render_frame(render *rd, canvas *out);

/*
 * Threads: a frame is render_rows() rows (water rows of the tables); each
 * thread clears its own scratch's counts (render_scratch_clear), renders
 * any number of disjoint bands [r0, r1) with it, each adding its counts,
 * then the caller adds the scratches' counts (render_add_stats, first = 1
 * for the first).  The result is byte-identical for any split.  The
 * reference engine renders whole frames only (the band from row 0 does
 * all).
 */
typedef struct render_scratch render_scratch;
/*
 * Before the bands of a frame: which page `out` is.  A row this page
 * already shows as the frame would draw it (the same time, or a row the
 * waves cannot move) is neither computed nor rewritten (writes to
 * framebuffer memory are the dear part on small boards); render_frame does
 * this itself.  render_invalidate() forgets what the pages show (call it
 * after writing them from elsewhere, e.g. restoring the pristine screen).
 */
void render_begin_frame(render *rd, const canvas *out);
void render_invalidate(render *rd);
render_scratch *render_scratch_new(const render *rd);
void render_scratch_free(render_scratch *sc);
int render_rows(const render *rd);
void render_scratch_clear(render_scratch *sc);
void render_band(const render *rd, canvas *out, int r0, int r1,
		 render_scratch *sc);
void render_add_stats(render *rd, const render_scratch *sc, int first);

/* Counts from the last frame (table engines). */
typedef struct render_stats {
	uint64_t water, fallback, dive, above, clamped, normals;
	uint64_t blended; /* pixels that went through the colour blend */
	uint64_t rows_skipped; /* rows left as they were: nothing changed */
	uint64_t fast;          /* pixels on the fixed renderer's fast path */
	uint64_t exact_lanes;   /* of its exact path, in SIMD lanes */
	uint64_t skipped_waves; /* pixels whose row's waves cannot move a
				 * sample by half a pixel: no normals */
	/* With render_set_stage_timing(): nanoseconds per stage, all bands. */
	uint64_t ns_slopes, ns_geometry, ns_fresnel, ns_gather;
} render_stats;

/* Times each stage of the table engines (slopes, geometry, Fresnel,
 * gather) into render_stats: two clock reads a stage per row chunk. */
void render_set_stage_timing(render *rd, int on);
const render_stats *render_get_stats(const render *rd);

/*
 * The sample map of the current time: map[j W + i] = (j' + E) W + i' for
 * every water pixel, the pixel of the saved sky it shows (E virtual rows
 * first: render/above.h), -1 for sky (W * S entries).  For tests and the accuracy
 * report: the same computation as render_frame without the pixels.
 */
int render_samples(render *rd, int32_t *map);

/*
 * The fixed renderer's accuracy setting, for this view and the views
 * render_renew makes from it.  0; -1 with a message (EINVAL: another
 * engine; ENOMEM).
 */
int render_set_accuracy(render *rd, render_accuracy a, char *err,
			size_t errlen);
render_accuracy render_get_accuracy(const render *rd);
/*
 * What the setting adds at the water pixels of screen row j (docs/model.md
 * §10.7): a slope error per component (ex, ey), which widens the box of
 * §10.3, and a position error in px (pos).  All 0 for the default.
 */
void render_accuracy_bound(const render *rd, int j, double *ex, double *ey,
			   double *pos);

/* Accuracy knob of the table engines (report): 2^bits cosine entries. */
void render_set_cos_bits(render *rd, unsigned bits);
/* Memory of the per-viewpoint tables, bytes. */
size_t render_table_bytes(const render *rd);

/* The saved sky (height = the number of rows any sample may come from):
 * E virtual rows above the screen's rows (render/above.h). */
const canvas *render_sky(const render *rd);
int render_above_rows(const render *rd);

/*
 * The sky changed (--follow-sky: another program repainted it): its rows
 * are saved again from screen (the same size and format as at
 * render_new), whatever was derived from the sky is redone, and every
 * page is rewritten at its next frame (render_invalidate).  Between
 * frames only, so that no frame mixes two skies.  0, or -1 with errno
 * when the virtual rows above the sky cannot be filled (they keep the
 * old sky's).
 */
int render_set_sky(render *rd, const canvas *screen);

const char *render_engine_name(render_engine engine);

/*
 * What renders: the engine, its kernel set (REFLECT_KERNEL, render/simd.h)
 * and whether calm water bypasses both, e.g. "fixed, avx512 kernels",
 * "float, neon slope kernels", "reference".  Calm water without Fresnel
 * is one gather computed when rd was made, by the fixed engine's flat
 * arithmetic whichever table engine was asked for (so fixed and float
 * give the same calm frame): "float (calm water: the fixed engine's flat
 * gather)".
 */
const char *render_describe(const render *rd);

#endif
