/*
 * testutil.h - shared test helpers: coordinate skies and scenes.
 *
 * A coordinate sky stores in each pixel's native value its own (i, j), so
 * that after a render a test reads back, from the output alone, which sky
 * pixel each water pixel sampled.  Renderers copy native values when the
 * scene has no tint, so this works for every format: 16 bpp holds 8 + 8
 * bits, 24 bpp 12 + 12, 32 bpp 16 + 16.
 */
#ifndef TESTUTIL_H
#define TESTUTIL_H

#include "pixels/canvas.h"
#include "pixels/memfb.h"
#include "scene/scene.h"

void tu_coord_fill(canvas *c);
/* Decodes a native value written by tu_coord_fill. */
void tu_coord_decode(const canvas *c, uint32_t v, int *i, int *j);

/* A coordinate sky with a tag (0 or 1) in the top bit of the i field, to
 * tell two skies apart; widths up to half the field (128 at 16 bpp). */
void tu_coord_fill_tag(canvas *c, unsigned tag);
/* The tag of a native value written by tu_coord_fill_tag. */
unsigned tu_coord_tag(const canvas *c, uint32_t v);

/* A scene from defaults and "key=value" strings, NULL-terminated. */
void tu_scene(scene *sc, const char *const *kv);

#endif
