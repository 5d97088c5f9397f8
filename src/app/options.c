/*
 * options.c - command-line parsing.
 *
 * Two passes: the first finds --scene (so the file can be read before
 * anything overrides it) and --help; the second applies every option in
 * order.  Waves given on the command line replace the file's waves.
 */
#include "app/options.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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
	"Device:\n"
	"  --fb PATH             the framebuffer (default /dev/fb0)\n"
	"  --paint FILE          put this PNG on the device first, as the sky\n"
	"  --no-vt               leave the console alone (no graphics mode, no\n"
	"                        console switching)\n"
	"  --keep                leave the last frame on the screen at exit\n"
	"                        (default: restore what was there)\n"
	"  --single-buffer       draw into the visible page (no panning)\n"
	"\n"
	"Animation:\n"
	"  --fps N               frames per second (default: the display's\n"
	"                        refresh rate if known, else 30)\n"
	"  --frames N            stop after N frames (0: run until stopped);\n"
	"                        with --image and --out DIR/, N numbered PNGs\n"
	"  --threads N           render threads (default: online CPUs)\n"
	"  --stats               a line of figures per second on stderr\n"
	"\n"
	"Buttons and keys (also scene-file keys):\n"
	"  --button ACTION=LINE[,active-low|active-high][,pull-up|pull-down|no-pull]\n"
	"                        a GPIO button (repeatable); ACTION is one of\n"
	"                        height-up height-down nearer farther wider\n"
	"                        narrower calmer rougher pause reset; LINE an\n"
	"                        offset or a line name\n"
	"  --gpio-chip NAME      gpiochip0, /dev/gpiochip0 or a label\n"
	"  --buttons-optional    run without buttons if the chip or a line\n"
	"                        cannot be had (default: exit 1)\n"
	"  --debounce MS         (default 10)\n"
	"  --repeat-delay MS     held button: first repeat after (default 400)\n"
	"  --repeat-rate HZ      then this many per second (default 10; 0: off)\n"
	"  --keys SRC            tty, none, or /dev/input/eventN (default: tty\n"
	"                        if standard input is a terminal)\n"
	"  --input DEV           the same as --keys DEV\n"
	"  --step-height F       factor per step (default 1.05)\n"
	"  --step-distance F     factor per step (default 1.05)\n"
	"  --step-fov DEG        degrees per step (default 2)\n"
	"  --step-waves F        amplitude factor per step (default 1.25)\n"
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
	"Exit status: 0 success (also when stopped by SIGINT, SIGTERM or SIGHUP:\n"
	"the screen is restored first), 1 runtime failure (unreadable image,\n"
	"invalid scene, unusable device), 2 usage error (bad option or value).\n";

const char *options_help(void)
{
	return help_text;
}

/* Options that take a value and are not scene keys. */
static const char *const prog_keys[] = {
	"image", "out", "format", "renderer", "scene", "fb", "paint", "fps",
	"frames", "threads", "button", "gpio-chip", "debounce", "repeat-delay",
	"repeat-rate", "keys", "input", "step-height", "step-distance",
	"step-fov", "step-waves"
};
/* Options without a value. */
static const char *const flag_keys[] = { "help", "version", "no-vt", "keep",
					 "single-buffer", "stats",
					 "buttons-optional" };
/* Scene keys (scene_set knows them). */
static const char *const scene_keys[] = {
	"distance", "height", "fov", "projection", "shore", "sky-distance",
	"wave", "waves", "preset", "time", "reflectance", "water-colour",
	"water-color"
};

#define NKEYS(a) (sizeof(a) / sizeof((a)[0]))

static int in_list(const char *key, const char *const *list, size_t n)
{
	for (size_t k = 0; k < n; k++)
		if (!strcmp(key, list[k]))
			return 1;
	return 0;
}

static int takes_value(const char *key)
{
	return in_list(key, prog_keys, NKEYS(prog_keys)) ||
	       in_list(key, scene_keys, NKEYS(scene_keys));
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
		if (!in_list(key, flag_keys, NKEYS(flag_keys))) {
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

static int bad(char *err, size_t errlen, const char *key, const char *value,
	       const char *want)
{
	snprintf(err, errlen, "bad --%s '%s': want %s", key, value, want);
	return OPT_EXIT_USAGE;
}

static int parse_num(const char *s, double lo, double hi, double *out)
{
	char *end;
	double v;

	errno = 0;
	v = strtod(s, &end);
	if (end == s || *end || errno || !(v >= lo && v <= hi))
		return -1;
	*out = v;
	return 0;
}

/* Program options (not scene keys); also the scene file's other keys.
 * Returns 0, 1 for an unknown key, or OPT_EXIT_USAGE with a message. */
static int set_prog(options *o, const char *key, const char *value, char *err,
		    size_t errlen)
{
	double v;

	if (!strcmp(key, "image")) {
		o->image = value;
	} else if (!strcmp(key, "out")) {
		o->out = value;
	} else if (!strcmp(key, "scene")) {
		o->scene_file = value;
	} else if (!strcmp(key, "fb")) {
		o->fb = value;
	} else if (!strcmp(key, "paint")) {
		o->paint = value;
	} else if (!strcmp(key, "gpio-chip")) {
		o->gpio_chip = value;
	} else if (!strcmp(key, "keys") || !strcmp(key, "input")) {
		o->keys = value;
	} else if (!strcmp(key, "format")) {
		if (canvas_format_by_name(value, &o->format) < 0)
			return bad(err, errlen, key, value, canvas_format_names());
	} else if (!strcmp(key, "renderer")) {
		if (!strcmp(value, "fixed"))
			o->renderer = RENDER_ENGINE_FIXED;
		else if (!strcmp(value, "float"))
			o->renderer = RENDER_ENGINE_FLOAT;
		else if (!strcmp(value, "reference"))
			o->renderer = RENDER_ENGINE_REFERENCE;
		else
			return bad(err, errlen, key, value,
				   "fixed, float or reference");
	} else if (!strcmp(key, "fps")) {
		if (parse_num(value, 0.1, 1000, &v) < 0)
			return bad(err, errlen, key, value, "0.1 .. 1000");
		o->fps = v;
	} else if (!strcmp(key, "frames")) {
		if (parse_num(value, 0, 1e12, &v) < 0 || v != floor(v))
			return bad(err, errlen, key, value,
				   "a whole number >= 0");
		o->frames = (int64_t)v;
	} else if (!strcmp(key, "threads")) {
		if (parse_num(value, 1, 256, &v) < 0 || v != (int)v)
			return bad(err, errlen, key, value, "1 .. 256");
		o->threads = (int)v;
	} else if (!strcmp(key, "button")) {
		char msg[256];

		if (o->nbuttons == BUTTONS_MAX) {
			snprintf(err, errlen, "too many --button (at most %d)",
				 BUTTONS_MAX);
			return OPT_EXIT_USAGE;
		}
		if (buttons_parse_spec(value, &o->buttons[o->nbuttons], msg,
				       sizeof(msg)) < 0) {
			snprintf(err, errlen, "bad --button '%s': %s", value, msg);
			return OPT_EXIT_USAGE;
		}
		o->nbuttons++;
	} else if (!strcmp(key, "debounce") || !strcmp(key, "repeat-delay")) {
		int64_t ns;

		if (buttons_parse_ms(value, &ns) < 0)
			return bad(err, errlen, key, value,
				   "milliseconds, 0 .. 10000");
		if (key[0] == 'd')
			o->timing.debounce_ns = ns;
		else
			o->timing.repeat_delay_ns = ns;
	} else if (!strcmp(key, "repeat-rate")) {
		if (buttons_parse_rate(value, &o->timing.repeat_interval_ns) < 0)
			return bad(err, errlen, key, value,
				   "repeats per second, 0 .. 1000");
	} else if (!strcmp(key, "step-height") || !strcmp(key, "step-distance") ||
		   !strcmp(key, "step-waves")) {
		if (parse_num(value, 1.0001, 10, &v) < 0)
			return bad(err, errlen, key, value,
				   "a factor from 1.0001 to 10");
		if (!strcmp(key, "step-height"))
			o->steps.height = v;
		else if (!strcmp(key, "step-distance"))
			o->steps.distance = v;
		else
			o->steps.waves = v;
	} else if (!strcmp(key, "step-fov")) {
		if (parse_num(value, 0.01, 90, &v) < 0)
			return bad(err, errlen, key, value, "degrees, 0.01 .. 90");
		o->steps.fov = v;
	} else {
		return 1;
	}
	return 0;
}

static int set_flag(options *o, const char *key)
{
	if (!strcmp(key, "help"))
		o->help = 1;
	else if (!strcmp(key, "version"))
		o->version = 1;
	else if (!strcmp(key, "no-vt"))
		o->no_vt = 1;
	else if (!strcmp(key, "keep"))
		o->keep = 1;
	else if (!strcmp(key, "single-buffer"))
		o->single_buffer = 1;
	else if (!strcmp(key, "stats"))
		o->stats = 1;
	else if (!strcmp(key, "buttons-optional"))
		o->buttons_optional = 1;
	return 0;
}

/* The scene file's keys beyond the scene's: program options, and flags
 * written as `key = yes|no`. */
static int file_key(void *ctx, const char *key, const char *value, char *err,
		    size_t errlen)
{
	options *o = ctx;
	int rc;

	if (in_list(key, flag_keys, NKEYS(flag_keys)) && strcmp(key, "help") &&
	    strcmp(key, "version")) {
		if (!strcmp(value, "yes") || !strcmp(value, "1"))
			return set_flag(o, key);
		if (!strcmp(value, "no") || !strcmp(value, "0"))
			return 0;
		snprintf(err, errlen, "bad %s '%s': want yes or no", key, value);
		return -1;
	}
	if (!strcmp(key, "scene")) {
		snprintf(err, errlen, "a scene file cannot name another");
		return -1;
	}
	/* what to read and where to write belong to one run, not a scene */
	if (!strcmp(key, "image") || !strcmp(key, "out"))
		return 1;
	/* set_prog keeps string values by pointer, and value lives in the
	 * loader's line buffer: give those keys a copy that lasts */
	{
		static const char *const str_keys[] = { "fb", "paint", "gpio-chip",
							"keys", "input" };
		size_t k;

		for (k = 0; k < NKEYS(str_keys); k++)
			if (!strcmp(key, str_keys[k]))
				break;
		if (k < NKEYS(str_keys)) {
			char *copy = o->file_strings[k < 4 ? k : 3];

			snprintf(copy, sizeof(o->file_strings[0]), "%s", value);
			value = copy;
		}
	}
	rc = set_prog(o, key, value, err, errlen);
	return rc == OPT_EXIT_USAGE ? -1 : rc;
}

int options_parse(options *o, int argc, char **argv, char *err, size_t errlen)
{
	char key[64], msg[512];
	const char *value;
	int rc, cli_waves = 0, cli_buttons = 0;

	memset(o, 0, sizeof(*o));
	scene_defaults(&o->sc);
	canvas_format_by_name("xrgb8888", &o->format);
	o->renderer = RENDER_ENGINE_FIXED;
	o->frames = -1;
	buttons_timing_default(&o->timing);
	view_steps_default(&o->steps);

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
	    scene_load_file(&o->sc, o->scene_file, file_key, o, err, errlen) < 0)
		return OPT_EXIT_FAIL;

	/* Pass 2: everything, in order. */
	for (int i = 1; i < argc; i++) {
		next_option(argc, argv, &i, key, sizeof(key), &value, err,
			    errlen);
		if (!value) {
			set_flag(o, key);
			continue;
		}
		if (!strcmp(key, "button") && !cli_buttons++)
			o->nbuttons = 0; /* the command line's buttons replace
					  * the file's */
		if (!strcmp(key, "wave") && !cli_waves++)
			o->sc.nwaves = 0;
		rc = scene_set(&o->sc, key, value, msg, sizeof(msg));
		if (rc < 0) {
			snprintf(err, errlen, "--%s: %s", key, msg);
			return OPT_EXIT_USAGE;
		}
		if (rc == 1) {
			rc = set_prog(o, key, value, err, errlen);
			if (rc == 1) {
				snprintf(err, errlen, "unknown option '--%s'", key);
				return OPT_EXIT_USAGE;
			}
			if (rc)
				return rc;
		}
	}
	return 0;
}
