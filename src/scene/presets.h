/* presets.h - named sets of waves (--preset calm, breeze, choppy). */
#ifndef PRESETS_H
#define PRESETS_H

#include "scene/scene.h"

/* The preset names, NULL-ended, in the order of calm to rough; the
 * first is the default. */
extern const char *const scene_preset_names[];

/* Sets sc's waves to preset k (an index into scene_preset_names). */
void scene_preset_apply(scene *sc, int k);

#endif
