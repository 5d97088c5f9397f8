/*
 * options.c - command-line parsing.
 *
 * Two passes: the first finds --scene (so the file can be read before
 * anything overrides it) and --help; the second applies every option in
 * order.  Waves given on the command line replace the file's waves.
 */
#include "options.h"

#include <stdio.h>
#include <string.h>

static const char help_text[] =
	"usage: reflect [OPTION]...\n"
	"Turns the sky picture on a framebuffer, or in a PNG, into a lake.\n"
	"\n"
	"Screen:\n"
	"  --image FILE          use a PNG as the screen instead of a device\n"
	"  --out FILE            write the result there (with --image)\n"
	"  --format NAME         pixel format of the in-memory screen: xrgb8888\n"
	"                        (default) xbgr8888 rgbx8888 bgrx8888 rgb888\n"
	"                        bgr888 rgb565 bgr565\n"
	"  --renderer NAME       fixed (default), float or reference\n"
	"\n"
	"Scene (also as 'key = value' lines in a scene file):\n"
	"  --scene FILE          read the scene from FILE first\n"
	"  --distance H          horizontal distance of the eye from the point\n"
	"                        it looks at, m (default 30)\n"
	"  --height V            eye height above the water, m (default 1.6)\n"
	"  --fov DEG             horizontal field of view, 1 .. 170 (default 60)\n"
	"  --projection P        rectilinear (default, a photograph) or sphere\n"
	"  --shore ROW|auto      first water row of the centre column; auto\n"
	"                        finds where a blank area at the bottom starts\n"
	"                        (default: auto if the bottom rows are blank,\n"
	"                        else the centre row)\n"
	"  --sky-distance Y      the sky plane y = Y, m (instead of --shore)\n"
	"  --wave A,L,DIR[,PH]   a wave: amplitude m, wavelength m, direction\n"
	"                        and phase in degrees (repeat for more; the\n"
	"                        first replaces the default waves)\n"
	"  --waves none          calm water (no waves at all)\n"
	"  --preset NAME         calm (default), breeze or choppy waves\n"
	"  --time T              the moment to render, s (default 0)\n"
	"  --reflectance R       0 .. 1, fresnel, or none (default none: the\n"
	"                        water shows the sky's own colour)\n"
	"  --water-colour RRGGBB the water's own colour, blended by (1 - R)\n"
	"\n"
	"  --help                this text\n"
	"  --version             the version\n"
	"\n"
	"Exit status: 0 success, 1 runtime failure (unreadable image, invalid\n"
	"scene), 2 usage error (bad option or value).\n";

const char *options_help(void)
{
	return help_text;
}

/* Options that take a value and are not scene keys. */
static const char *const prog_keys[] = { "image", "out", "format",
					 "renderer", "scene" };
/* Scene keys (scene_set knows them). */
static const char *const scene_keys[] = {
	"distance", "height", "fov", "projection", "shore", "sky-distance",
	"wave", "waves", "preset", "time", "reflectance", "water-colour", "water-color"
};

static int in_list(const char *key, const char *const *list, size_t n)
{
	for (size_t k = 0; k < n; k++)
		if (!strcmp(key, list[k]))
			return 1;
	return 0;
}

static int takes_value(const char *key)
{
	return in_list(key, prog_keys, sizeof(prog_keys) / sizeof(*prog_keys)) ||
	       in_list(key, scene_keys,
		       sizeof(scene_keys) / sizeof(*scene_keys));
}

/* Splits argv[*i] into key and value; advances *i past a separate value. */
static int next_option(int argc, char **argv, int *i, char *key,
		       size_t keylen, const char **value, char *err,
		       size_t errlen)
{
	const char *arg = argv[*i], *eq;
	size_t n;

	if (strncmp(arg, "--", 2) || !arg[2]) {
		snprintf(err, errlen, "unexpected argument '%s' (see --help)",
			 arg);
		return OPT_EXIT_USAGE;
	}
	arg += 2;
	eq = strchr(arg, '=');
	n = eq ? (size_t)(eq - arg) : strlen(arg);
	if (n >= keylen) {
		snprintf(err, errlen, "unknown option '--%s'", arg);
		return OPT_EXIT_USAGE;
	}
	memcpy(key, arg, n);
	key[n] = '\0';
	*value = NULL;
	if (!takes_value(key)) {
		if (strcmp(key, "help") && strcmp(key, "version")) {
			snprintf(err, errlen, "unknown option '--%s' (see --help)",
				 key);
			return OPT_EXIT_USAGE;
		}
		if (eq) {
			snprintf(err, errlen, "option '--%s' takes no value", key);
			return OPT_EXIT_USAGE;
		}
		return 0;
	}
	if (eq) {
		*value = eq + 1;
	} else if (*i + 1 < argc) {
		*value = argv[++*i];
	} else {
		snprintf(err, errlen, "option '--%s' needs a value", key);
		return OPT_EXIT_USAGE;
	}
	return 0;
}

static int set_prog(options *o, const char *key, const char *value, char *err,
		    size_t errlen)
{
	if (!strcmp(key, "image")) {
		o->image = value;
	} else if (!strcmp(key, "out")) {
		o->out = value;
	} else if (!strcmp(key, "scene")) {
		o->scene_file = value;
	} else if (!strcmp(key, "format")) {
		if (canvas_format_by_name(value, &o->format) < 0) {
			snprintf(err, errlen, "bad --format '%s': want one of %s",
				 value, canvas_format_names());
			return OPT_EXIT_USAGE;
		}
	} else if (!strcmp(key, "renderer")) {
		if (!strcmp(value, "fixed"))
			o->renderer = OPT_RENDER_FIXED;
		else if (!strcmp(value, "float"))
			o->renderer = OPT_RENDER_FLOAT;
		else if (!strcmp(value, "reference"))
			o->renderer = OPT_RENDER_REFERENCE;
		else {
			snprintf(err, errlen,
				 "bad --renderer '%s': want fixed, float or "
				 "reference",
				 value);
			return OPT_EXIT_USAGE;
		}
	}
	return 0;
}

int options_parse(options *o, int argc, char **argv, char *err, size_t errlen)
{
	char key[64], msg[512];
	const char *value;
	int rc, cli_waves = 0;

	memset(o, 0, sizeof(*o));
	scene_defaults(&o->sc);
	canvas_format_by_name("xrgb8888", &o->format);
	o->renderer = OPT_RENDER_FIXED;

	/* Pass 1: usage errors, --help, and where the scene file is. */
	for (int i = 1; i < argc; i++) {
		rc = next_option(argc, argv, &i, key, sizeof(key), &value, err,
				 errlen);
		if (rc)
			return rc;
		if (!strcmp(key, "help"))
			o->help = 1;
		else if (!strcmp(key, "version"))
			o->version = 1;
		else if (!strcmp(key, "scene"))
			o->scene_file = value;
	}
	if (o->help || o->version)
		return 0;
	if (o->scene_file &&
	    scene_load_file(&o->sc, o->scene_file, NULL, NULL, err, errlen) < 0)
		return OPT_EXIT_FAIL;

	/* Pass 2: everything, in order. */
	for (int i = 1; i < argc; i++) {
		next_option(argc, argv, &i, key, sizeof(key), &value, err,
			    errlen);
		if (!value)
			continue;
		if (!strcmp(key, "wave") && !cli_waves++)
			o->sc.nwaves = 0;
		rc = scene_set(&o->sc, key, value, msg, sizeof(msg));
		if (rc < 0) {
			snprintf(err, errlen, "--%s: %s", key, msg);
			return OPT_EXIT_USAGE;
		}
		if (rc == 1) {
			rc = set_prog(o, key, value, err, errlen);
			if (rc)
				return rc;
		}
	}
	return 0;
}
