/*
 * presets.c - wave presets: a few directions and wavelengths so that the
 * pattern does not look ruled, with slopes (A K) that grow by about 3x from
 * one preset to the next.  On a calm day the far shore's mirror image
 * stays whole and only trembles; in a breeze it breaks up near the shore;
 * choppy water scatters the sky.
 */
#include "scene/presets.h"

#include <string.h>

#define PRESET_WAVES 4

const char *const scene_preset_names[] = { "calm", "breeze", "choppy", NULL };

/* amplitude m, wavelength m, direction and phase in degrees */
static const scene_wave presets[][PRESET_WAVES] = {
	{ { 0.0008, 1.90, 82, 0 },
	  { 0.0004, 0.85, 118, 40 },
	  { 0.00015, 0.37, 58, 200 },
	  { 0.00006, 0.15, 100, 90 } },
	{ { 0.0030, 2.10, 80, 0 },
	  { 0.0016, 1.10, 112, 40 },
	  { 0.0006, 0.50, 60, 200 },
	  { 0.00025, 0.21, 95, 120 } },
	{ { 0.012, 3.00, 75, 0 },
	  { 0.006, 1.40, 105, 40 },
	  { 0.0025, 0.60, 55, 200 },
	  { 0.0010, 0.25, 90, 120 } },
};

_Static_assert(sizeof(presets) / sizeof(presets[0]) ==
		       sizeof(scene_preset_names) / sizeof(scene_preset_names[0]) - 1,
	       "a name for every preset");

void scene_preset_apply(scene *sc, int k)
{
	sc->nwaves = PRESET_WAVES;
	memcpy(sc->waves, presets[k], sizeof(presets[k]));
}
