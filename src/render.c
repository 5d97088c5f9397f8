/*
 * render.c - the saved sky and the dispatch to an engine.
 */
#include "render.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "memfb.h"
#include "reference.h"

struct render {
	opt_renderer engine;
	memfb *sky;
	reference *ref;
};

const char *render_engine_name(opt_renderer engine)
{
	switch (engine) {
	case OPT_RENDER_FIXED:
		return "fixed";
	case OPT_RENDER_FLOAT:
		return "float";
	case OPT_RENDER_REFERENCE:
		return "reference";
	}
	return "?";
}

render *render_new(opt_renderer engine, const scene *sc, const scene_geom *g,
		   const canvas *screen, char *err, size_t errlen)
{
	render *rd;
	int rows;

	if (screen->width != g->W || screen->height != g->S) {
		snprintf(err, errlen, "screen %dx%d does not match the scene's %dx%d",
			 screen->width, screen->height, g->W, g->S);
		return NULL;
	}
	rd = calloc(1, sizeof(*rd));
	if (!rd)
		goto fail_alloc;
	rd->engine = engine;
	rd->ref = reference_new(sc, g);
	if (!rd->ref)
		goto free_rd;
	rows = reference_sky_rows(rd->ref);
	if (rows < 1)
		rows = 1;
	rd->sky = memfb_new(g->W, rows, &screen->fmt, 0);
	if (!rd->sky)
		goto free_ref;
	for (int j = 0; j < rows; j++)
		memcpy(canvas_row(&rd->sky->cv, j), canvas_row(screen, j),
		       (size_t)g->W * canvas_bytes_pp(&screen->fmt));
	return rd;

free_ref:
	reference_free(rd->ref);
free_rd:
	free(rd);
fail_alloc:
	snprintf(err, errlen, "cannot set up the renderer: %s",
		 strerror(errno ? errno : ENOMEM));
	return NULL;
}

void render_free(render *rd)
{
	if (!rd)
		return;
	memfb_free(rd->sky);
	reference_free(rd->ref);
	free(rd);
}

void render_set_time(render *rd, scene_time t)
{
	reference_set_time(rd->ref, t);
}

void render_frame(render *rd, canvas *out)
{
	reference_render(rd->ref, &rd->sky->cv, out);
}

const canvas *render_sky(const render *rd)
{
	return &rd->sky->cv;
}
