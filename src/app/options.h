/*
 * options.h - the command line: program options and scene overrides.
 *
 * Every key is one row of a table (scene/setting.h): the program's own
 * here, the scene's in scene/scene.c.  Keys are the same on the command
 * line (--key value or --key=value) and in a scene file (key = value),
 * except those that belong to one run (image, out, scene, help, version);
 * the scene file is read first and the command line overrides it.
 */
#ifndef OPTIONS_H
#define OPTIONS_H

#include <stddef.h>
#include <stdio.h>

#include "input/buttons.h"
#include "pixels/canvas.h"
#include "pixels/fit.h"
#include "scene/scene.h"
#include "app/view.h"
#include "render/render.h"

typedef struct options {
	const char *image;  /* --image: a PNG or JPEG as the screen */
	const char *out;    /* --out: the result PNG (or DIR/ for frames) */
	const char *scene_file;
	canvas_format format; /* --format, for --image */
	int width, height;  /* --size, for --image; 0: the picture's */
	image_fit fit;      /* --fit: a picture of another size on a screen */
	render_engine renderer;
	render_accuracy accuracy; /* --accuracy, the fixed renderer's */
	int help, version;
	int list_options;   /* --list-options (hidden): every key, for tests */
	/* the device */
	const char *fb;     /* --fb, default /dev/fb0 */
	const char *drm;    /* --drm: a DRM card instead of fbdev */
	const char *paint;  /* --paint: a picture put on the device first */
	int no_vt, keep, single_buffer;
	int follow_sky;     /* --follow-sky: take a sky another program paints */
	/* the frame loop */
	double fps;         /* --fps; 0: the display's rate, else 30 */
	int64_t frames;     /* --frames; 0 = until stopped (-1: not given) */
	int stats;
	int threads;        /* --threads; 0: online CPUs */
	const char *snapshot_dir; /* --snapshot-dir; NULL: the state directory */
	/* input */
	struct buttons_spec buttons[BUTTONS_MAX];
	int nbuttons;
	const char *gpio_chip;
	int buttons_optional;
	struct buttons_timing timing;
	const char *keys;   /* --keys tty|none|/dev/input/eventN; NULL: tty
			     * when standard input is a terminal */
	const char *touch;  /* --touch none|/dev/input/eventN; NULL: the one
			     * touchscreen, if there is exactly one */
	view_steps steps;
	scene sc;
	/* The scene file's text: its string values (fb, paint, gpio-chip,
	 * keys) point into it. */
	char file_text[32768];
} options;

/* Exit codes: 0 success, 1 runtime failure, 2 usage error. */
enum { OPT_EXIT_OK = 0, OPT_EXIT_FAIL = 1, OPT_EXIT_USAGE = 2 };

/*
 * Parses argv into opts (scene defaults, then the scene file, then the
 * options).  Returns 0; OPT_EXIT_USAGE with a one-line message naming the
 * option and value; OPT_EXIT_FAIL when the scene file cannot be used.
 */
int options_parse(options *opts, int argc, char **argv, char *err,
		  size_t errlen);

/* Writes the --help text. */
void options_help(FILE *fp);

/* Writes every key, one a line: "NAME flag|value file|cli[ hidden]" (may
 * a scene file set it; is it left out of --help). */
void options_list(FILE *fp);

#endif
