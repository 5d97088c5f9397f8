/*
 * measure.h - a fast renderer's sample error against the reference.
 *
 * For every water pixel, the distance in pixels between the sky pixel the
 * renderer sampled and the one the reference sampled.  Pixels where the
 * reference itself took a fallback or a clamp (s_y <= 0, a dive to the
 * shore, above the screen, a position outside the saved sky) are counted
 * apart: there the model has no well-conditioned answer to be close to.
 */
#ifndef MEASURE_H
#define MEASURE_H

#include <stddef.h>
#include <stdint.h>

#include "render/reference.h"
#include "render/render.h"
#include "scene/scene.h"

typedef struct measure_result {
	size_t water;       /* water pixels */
	size_t excluded;    /* reference fallbacks and clamps */
	size_t differ;      /* samples not identical (all pixels) */
	size_t within1;     /* error <= 1 px (all pixels) */
	double mean, p99, max; /* px, over pixels not excluded */
	double max_all;        /* px, over all water pixels */
	double cond_p99;       /* conditioning, px (docs/model.md §10.3) */
} measure_result;

/*
 * Compares `engine` with the reference on scene sc over a W x S screen
 * (cos_bits: accuracy knob).  0, or -1 with a message in err.
 */
int measure_compare(render_engine engine, const scene *sc, int W, int S,
		    int sky_end, unsigned cos_bits, measure_result *out,
		    char *err, size_t errlen);
/* The same for the fixed renderer's accuracy setting acc
 * (render_set_accuracy). */
int measure_compare_setting(render_engine engine, render_accuracy acc,
			    const scene *sc, int W, int S, int sky_end,
			    unsigned cos_bits, measure_result *out, char *err,
			    size_t errlen);

/* Whether docs/model.md §10.2 excludes a water pixel of the reference:
 * a fallback or a clamp decided its sample. */
int measure_excluded(const reference *ref, const scene_geom *g,
		     const reference_sample *s);

#endif
