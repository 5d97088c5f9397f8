#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned coord_bits(const canvas *c)
{
	return c->fmt.bpp / 2;
}

void tu_coord_fill(canvas *c)
{
	unsigned b = coord_bits(c);
	uint32_t mask = (1u << b) - 1;

	for (int j = 0; j < c->height; j++)
		for (int i = 0; i < c->width; i++)
			canvas_put_native(c, i, j,
					  ((uint32_t)i & mask) |
						  (((uint32_t)j & mask) << b));
}

void tu_coord_fill_tag(canvas *c, unsigned tag)
{
	uint32_t bit = (uint32_t)(tag & 1) << (coord_bits(c) - 1);

	tu_coord_fill(c);
	for (int j = 0; j < c->height; j++)
		for (int i = 0; i < c->width; i++)
			canvas_put_native(c, i, j,
					  canvas_get_native(c, i, j) | bit);
}

unsigned tu_coord_tag(const canvas *c, uint32_t v)
{
	return (v >> (coord_bits(c) - 1)) & 1;
}

void tu_coord_decode(const canvas *c, uint32_t v, int *i, int *j)
{
	unsigned b = coord_bits(c);
	uint32_t mask = (1u << b) - 1;

	*i = (int)(v & mask);
	*j = (int)((v >> b) & mask);
}

void tu_scene(scene *sc, const char *const *kv)
{
	char err[256];

	scene_defaults(sc);
	for (; kv && *kv; kv++) {
		char key[64];
		const char *eq = strchr(*kv, '=');
		size_t n = eq ? (size_t)(eq - *kv) : 0;

		if (!eq || n >= sizeof(key))
			abort();
		memcpy(key, *kv, n);
		key[n] = '\0';
		if (scene_set(sc, key, eq + 1, err, sizeof(err))) {
			fprintf(stderr, "tu_scene: %s: %s\n", *kv, err);
			abort();
		}
	}
}
