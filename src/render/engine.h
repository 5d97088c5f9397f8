/*
 * engine.h - what the table engines (render/fixed/, float.c) give back
 * for a row besides its gather indices: counts of what happened to the
 * pixels, and the stage timers.
 */
#ifndef RENDER_ENGINE_H
#define RENDER_ENGINE_H

#include <stdint.h>

#include "base/clock.h"

/* A gather index for a sky pixel inside a row's water span. */
#define ENGINE_SKY UINT32_MAX

/* Frame flag of both engines: fill the ns_ counters. */
#define ENGINE_TIME_STAGES 1u

/* What happened to the pixels, counted (docs/model.md §5's cases), and which
 * stages ran. */
typedef struct engine_stats {
	uint64_t water;    /* pixels computed */
	uint64_t fallback; /* s_y <= 0: the flat-water sample */
	uint64_t dive;     /* a_z < 0: on the shore line */
	uint64_t above;    /* v.f <= 0: top row of its own column */
	uint64_t clamped;  /* sample position outside the saved sky */
	uint64_t slow;     /* sphere, > 82.9 degrees off axis: atan2 path */
	uint64_t normals;  /* pixels whose normal was computed */
	uint64_t fast;     /* pixels of the fixed engine's fast path */
	uint64_t exact_lanes; /* of its exact path, in an exact kernel's
			       * lanes (not left to C) */
	uint64_t skipped;  /* pixels of rows whose waves could not move a
			    * sample by half a pixel: the flat sample */
	/* With ENGINE_TIME_STAGES: nanoseconds in each stage (the monotonic
	 * clock around each stage of each chunk of a row). */
	uint64_t ns_slopes;   /* wave slopes */
	uint64_t ns_geometry; /* reflection, projection, sample index */
	uint64_t ns_fresnel;  /* reflectance, when asked for */
} engine_stats;

/* A chunk's stage times into st, from the clock read before its slopes
 * (t0), its geometry (t1) and its reflectance (t2), and now; a stage that
 * did not run (no refl) costs nothing. */
static inline void engine_stage_times(engine_stats *st, uint64_t t0,
				      uint64_t t1, uint64_t t2, int refl)
{
	uint64_t t3 = (uint64_t)clock_mono_ns();

	st->ns_slopes += t1 - t0;
	st->ns_geometry += t2 - t1;
	if (refl)
		st->ns_fresnel += t3 - t2;
}

#endif
