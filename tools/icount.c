/*
 * icount.c - reflect-icount: a fixed amount of rendering work, for
 * counting its instructions under qemu-user (tools/icount.sh, with the
 * plugin of tools/icount/).
 *
 *   reflect-icount [--frames N] [--size WxH] [--threads N]
 *                  [--accuracy NAME] [--baseline gather|memcpy]
 *                  [--build fresh|step|shore]
 *                  [--KEY VALUE ...]
 *
 * Renders N frames of the scene (scene keys as reflect's long options,
 * e.g. --preset breeze --reflectance fresnel), the time 1/60 s further
 * each frame, one thread (or --threads N: the render pool of reflect,
 * N threads taking chunks of rows), every row written (as reflect-bench times
 * them: no row is left as it was for being unchanged).  With --baseline,
 * instead of rendering: N plain gathers of the water pixels through a
 * precomputed index, or N memcpys of the water region's bytes, the floors
 * reflect-bench divides by.  With --build, N table builds instead of
 * frames: fresh renderers (render_new, then render_free), or button
 * steps (render_renew from the view before, which is then freed, as the
 * frame loop does) of the eye 1.05 times higher and back by turns, the
 * shore row kept (step) or moved (shore: the sky plane held at y = H,
 * as far beyond the point looked at as the eye is before it).
 * The difference between the counts of two
 * runs, N and N + k, is k frames' work alone (the setup cancels).  Prints
 * "water PIXELS" (W x (S - shore row)).  No clock is read, so the work
 * is the same on every run.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"
#include "render/pool.h"
#include "render/render.h"
#include "scene/scene.h"

typedef struct icount_opts {
	int frames, W, S, threads;
	render_accuracy acc; /* --accuracy, as reflect's */
	const char *baseline; /* NULL: render */
	const char *build;    /* NULL: render frames */
} icount_opts;

static void fill_sky(canvas *c)
{
	for (int j = 0; j < c->height; j++)
		for (int i = 0; i < c->width; i++)
			canvas_put(c, i, j,
				   ((canvas_rgb)(i * 255 / c->width) << 16) |
					   ((canvas_rgb)(j * 255 / c->height) << 8) |
					   0x80);
}

/* Returns 0, or 2 after a message. */
static int parse_args(int argc, char **argv, icount_opts *o, scene *sc)
{
	char err[512];

	for (int a = 1; a < argc; a++) {
		const char *v = a + 1 < argc ? argv[a + 1] : NULL;

		if (strncmp(argv[a], "--", 2) || !v)
			goto usage;
		a++;
		if (!strcmp(argv[a - 1], "--frames"))
			o->frames = atoi(v);
		else if (!strcmp(argv[a - 1], "--threads"))
			o->threads = atoi(v);
		else if (!strcmp(argv[a - 1], "--size")) {
			if (sscanf(v, "%dx%d", &o->W, &o->S) != 2)
				goto usage;
		} else if (!strcmp(argv[a - 1], "--accuracy")) {
			int k = 0;

			while (render_accuracy_names[k] &&
			       strcmp(render_accuracy_names[k], v))
				k++;
			if (!render_accuracy_names[k])
				goto usage;
			o->acc = (render_accuracy)k;
		} else if (!strcmp(argv[a - 1], "--baseline")) {
			if (strcmp(v, "gather") && strcmp(v, "memcpy"))
				goto usage;
			o->baseline = v;
		} else if (!strcmp(argv[a - 1], "--build")) {
			if (strcmp(v, "fresh") && strcmp(v, "step") && strcmp(v, "shore"))
				goto usage;
			o->build = v;
		} else if (scene_set(sc, argv[a - 1] + 2, v, err, sizeof(err))) {
			fprintf(stderr, "reflect-icount: %s\n",
				err[0] ? err : "not a scene key");
			return 2;
		}
	}
	if (o->frames >= 0 && o->W > 0 && o->S > 0 && o->threads >= 1)
		return 0;
usage:
	fprintf(stderr, "usage: reflect-icount [--frames N] [--size WxH] "
			"[--threads N] [--accuracy NAME] [--baseline gather|memcpy] "
			"[--build fresh|step|shore] [--KEY VALUE ...]\n");
	return 2;
}

/* The baselines of reflect-bench, on the same pixels. */
static int baseline(const icount_opts *o, const scene_geom *g, memfb *screen,
		    memfb *copy)
{
	int W = g->W, R = g->shore_row;
	size_t n = 0, bytes = (size_t)(g->S - R) * screen->cv.stride;
	const uint32_t *src = (const uint32_t *)(void *)screen->cv.pixels;
	uint32_t *dst = (uint32_t *)(void *)canvas_row(&copy->cv, R);
	uint32_t *gidx = malloc((size_t)W * (size_t)g->S * sizeof(*gidx));

	if (!gidx)
		return -1;
	for (int j = R; j < g->S; j++)
		for (int i = 0; i < W; i++)
			gidx[n++] = (uint32_t)((2 * R - 1 - j < 0 ? 0 : 2 * R - 1 - j) * W + i);
	for (int f = 0; f < o->frames; f++)
		if (!strcmp(o->baseline, "memcpy"))
			memcpy(dst, canvas_row(&screen->cv, R), bytes);
		else
			for (size_t k = 0; k < n; k++)
				dst[k] = src[gidx[k]];
	free(gidx);
	return 0;
}

/* The builds of --build: o->frames of them after one render_new. */
static int builds(const icount_opts *o, scene *sc, const scene_geom *g,
		  memfb *screen)
{
	char err[512];
	scene view[2] = { *sc, *sc };
	scene_geom vg[2];
	render *rd;

	if (!strcmp(o->build, "shore")) {
		for (int k = 0; k < 2; k++) {
			view[k].shore_mode = SCENE_SHORE_DISTANCE;
			view[k].sky_distance = sc->H;
		}
	}
	view[1].V *= 1.05;
	for (int k = 0; k < 2; k++)
		if (scene_geom_init(&vg[k], &view[k], g->W, g->S, -1, err,
				    sizeof(err)) < 0) {
			fprintf(stderr, "reflect-icount: %s\n", err);
			return -1;
		}
	rd = render_new(RENDER_ENGINE_FIXED, &view[0], &vg[0], &screen->cv, err,
			sizeof(err));
	if (!rd)
		goto fail;
	for (int b = 0; b < o->frames; b++) {
		int k = (b + 1) % 2;
		render *next = strcmp(o->build, "fresh")
				       ? render_renew(rd, &view[k], &vg[k],
						      &screen->cv, err, sizeof(err))
				       : render_new(RENDER_ENGINE_FIXED, &view[k],
						    &vg[k], &screen->cv, err,
						    sizeof(err));

		if (!next) {
			render_free(rd);
			goto fail;
		}
		render_free(rd);
		rd = next;
	}
	fprintf(stderr, "shore rows %d and %d\n", vg[0].shore_row,
		vg[1].shore_row);
	render_free(rd);
	return 0;
fail:
	fprintf(stderr, "reflect-icount: %s\n", err);
	return -1;
}

static int frames(const icount_opts *o, scene *sc, const scene_geom *g,
		  memfb *screen, memfb *copy)
{
	char err[512];
	render *rd = render_new(RENDER_ENGINE_FIXED, sc, g, &screen->cv, err,
				sizeof(err));
	pool *pl = NULL;
	int rc = -1;

	if (!rd || render_set_accuracy(rd, o->acc, err, sizeof(err)) < 0) {
		fprintf(stderr, "reflect-icount: %s\n", err);
		render_free(rd);
		return -1;
	}
	/* the threads start before the first frame, so their start is setup */
	if (o->threads > 1 && !(pl = pool_new(o->threads))) {
		perror("reflect-icount: cannot start render threads");
		goto free_render;
	}
	for (int f = 0; f < o->frames; f++) {
		sc->time.nsec += 16666667;
		if (sc->time.nsec >= 1000000000) {
			sc->time.nsec -= 1000000000;
			sc->time.sec++;
		}
		render_set_time(rd, sc->time);
		render_invalidate(rd);
		if (!pl)
			render_frame(rd, &copy->cv);
		else if (pool_frame(pl, rd, &copy->cv) < 0) {
			perror("reflect-icount: a frame");
			goto free_pool;
		}
	}
	fprintf(stderr, "%s\n", render_describe(rd));
	rc = 0;
free_pool:
	pool_free(pl);
free_render:
	render_free(rd);
	return rc;
}

int main(int argc, char **argv)
{
	char err[512];
	icount_opts o = { 1, 800, 480, 1, RENDER_ACCURACY_EXACT, NULL, NULL };
	canvas_format fmt;
	scene sc;
	scene_geom g;
	memfb *screen = NULL, *copy = NULL;
	int rc = 1;

	scene_defaults(&sc);
	sc.time.sec = 12345;
	if (parse_args(argc, argv, &o, &sc))
		return 2;
	if (scene_geom_init(&g, &sc, o.W, o.S, -1, err, sizeof(err)) < 0) {
		fprintf(stderr, "reflect-icount: %s\n", err);
		return 1;
	}
	canvas_format_by_name("xrgb8888", &fmt);
	screen = memfb_new(o.W, o.S, &fmt, 0);
	copy = memfb_new(o.W, o.S, &fmt, 0);
	if (!screen || !copy) {
		fprintf(stderr, "reflect-icount: out of memory\n");
		goto free_screens;
	}
	fill_sky(&screen->cv);
	if (o.baseline ? baseline(&o, &g, screen, copy)
	    : o.build  ? builds(&o, &sc, &g, screen)
		       : frames(&o, &sc, &g, screen, copy))
		goto free_screens;
	printf("water %lld\n", (long long)o.W * (o.S - g.shore_row));
	rc = 0;
free_screens:
	memfb_free(screen);
	memfb_free(copy);
	return rc;
}
