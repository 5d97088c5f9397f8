/*
 * main.c - reflect's entry point: options, the screen, the renderer.
 *
 * Messages to the user and exit codes live here and nowhere else.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image.h"
#include "memfb.h"
#include "options.h"
#include "render.h"
#include "scene.h"

#define REFLECT_VERSION "0.1"

static int run_image(const options *o)
{
	char err[512];
	memfb *screen = NULL;
	render *rd = NULL;
	scene_geom g;
	int rc = OPT_EXIT_FAIL;

	if (!o->out) {
		fprintf(stderr, "reflect: --image needs --out FILE\n");
		return OPT_EXIT_USAGE;
	}
	if (image_load_png(o->image, &o->format, &screen, err, sizeof(err)) < 0) {
		fprintf(stderr, "reflect: %s\n", err);
		return OPT_EXIT_FAIL;
	}
	if (scene_geom_init(&g, &o->sc, screen->cv.width, screen->cv.height,
			    scene_find_sky_end(&screen->cv), err,
			    sizeof(err)) < 0) {
		fprintf(stderr, "reflect: invalid scene: %s\n", err);
		goto free_screen;
	}
	rd = render_new(o->renderer, &o->sc, &g, &screen->cv, err, sizeof(err));
	if (!rd) {
		fprintf(stderr, "reflect: %s\n", err);
		goto free_screen;
	}
	render_set_time(rd, o->sc.time);
	render_frame(rd, &screen->cv);
	if (image_save_png(&screen->cv, o->out, err, sizeof(err)) < 0) {
		fprintf(stderr, "reflect: %s\n", err);
		goto free_render;
	}
	rc = OPT_EXIT_OK;
free_render:
	render_free(rd);
free_screen:
	memfb_free(screen);
	return rc;
}

int main(int argc, char **argv)
{
	char err[512];
	options o;
	int rc;

	rc = options_parse(&o, argc, argv, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "reflect: %s\n", err);
		return rc;
	}
	if (o.help) {
		fputs(options_help(), stdout);
		return OPT_EXIT_OK;
	}
	if (o.version) {
		printf("reflect %s\n", REFLECT_VERSION);
		return OPT_EXIT_OK;
	}
	if (o.image)
		return run_image(&o);
	fprintf(stderr, "reflect: no --image given, and the framebuffer "
			"backend is not built yet\n");
	return OPT_EXIT_FAIL;
}
