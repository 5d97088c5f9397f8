/*
 * options.c - command-line parsing, from one table of the program's keys
 * and the scene's (scene_settings).
 *
 * Two passes: the first checks the syntax of every option and takes those
 * that belong to the run (--scene, --image, --help, ...), so that the scene
 * file can be read before anything overrides it; the second applies every
 * other option in order.  A repeatable key's first value on the command
 * line replaces the file's values (waves, buttons).
 */
#include "app/options.h"

#include <string.h>

#include "base/err.h"
#include "pixels/memfb.h"
#include "scene/scenefile.h"

/* The blocks of --help, in order. */
enum { G_SCREEN, G_DEVICE, G_ANIMATION, G_INPUT, G_SCENE, G_END, G_COUNT };

static const char *const group_title[G_COUNT] = {
	[G_SCREEN] = "Screen:",
	[G_DEVICE] = "Device:",
	[G_ANIMATION] = "Animation:",
	[G_INPUT] = "Buttons and keys (also scene-file keys):",
	[G_SCENE] = "Scene (also as 'key = value' lines in a scene file):",
	[G_END] = "",
};

static const char help_head[] =
	"usage: reflect [OPTION]...\n"
	"Turns the sky picture on a framebuffer, or in a PNG or JPEG file, into\n"
	"a lake.\n";

static const char help_tail[] =
	"\n"
	"Exit status: 0 success (also when stopped by SIGINT, SIGTERM or SIGHUP:\n"
	"the screen is restored first), 1 runtime failure (unreadable image,\n"
	"invalid scene, unusable device), 2 usage error (bad option or value).\n";

/* ---- setters: obj is the options ---- */

#define OPTS(obj) ((options *)(obj))
#define UNUSED_WHY (void)why, (void)whylen

/* A setter that stores the value, read by the row's kind, into a field. */
#define SETTER(fn, field, expr)                                          \
	static int fn(void *obj, const setting_value *v, char *why,      \
		      size_t whylen)                                     \
	{                                                                \
		UNUSED_WHY;                                              \
		OPTS(obj)->field = (expr);                               \
		return 0;                                                \
	}

SETTER(set_image, image, v->text)
SETTER(set_out, out, v->text)

static int set_format(void *obj, const setting_value *v, char *why,
		      size_t whylen)
{
	if (canvas_format_by_name(v->text, &OPTS(obj)->format) < 0) {
		err_set(why, whylen, "%s", canvas_format_names());
		return -1;
	}
	return 0;
}

/* WxH, each side 1 .. MEMFB_MAX_SIDE, in decimal digits only. */
static int set_size(void *obj, const setting_value *v, char *why,
		    size_t whylen)
{
	const char *p = v->text;
	long side[2];

	for (int k = 0; k < 2; k++) {
		side[k] = 0;
		if (*p < '0' || *p > '9')
			goto refuse;
		for (; *p >= '0' && *p <= '9'; p++)
			if ((side[k] = side[k] * 10 + (*p - '0')) >
			    MEMFB_MAX_SIDE)
				goto refuse;
		if (side[k] < 1 || *p != (k ? '\0' : 'x'))
			goto refuse;
		p++;
	}
	OPTS(obj)->width = (int)side[0];
	OPTS(obj)->height = (int)side[1];
	return 0;
refuse:
	err_set(why, whylen, "WIDTHxHEIGHT, each 1 .. %d", MEMFB_MAX_SIDE);
	return -1;
}

SETTER(set_fit, fit, (image_fit)v->word)

static const char *const renderers[] = { "fixed", "float", "reference", NULL };

static int set_renderer(void *obj, const setting_value *v, char *why,
			size_t whylen)
{
	static const render_engine engines[] = { RENDER_ENGINE_FIXED,
						 RENDER_ENGINE_FLOAT,
						 RENDER_ENGINE_REFERENCE };

	UNUSED_WHY;
	OPTS(obj)->renderer = engines[v->word];
	return 0;
}

SETTER(set_accuracy, accuracy, (render_accuracy)v->word)
SETTER(set_fb, fb, v->text)
SETTER(set_drm, drm, v->text)
SETTER(set_paint, paint, v->text)
SETTER(set_no_vt, no_vt, (int)v->num)
SETTER(set_keep, keep, (int)v->num)
SETTER(set_single_buffer, single_buffer, (int)v->num)
SETTER(set_follow_sky, follow_sky, (int)v->num)
SETTER(set_fps, fps, v->num)
SETTER(set_frames, frames, (int64_t)v->num)
SETTER(set_threads, threads, (int)v->num)
SETTER(set_stats, stats, (int)v->num)
SETTER(set_snapshot_dir, snapshot_dir, v->text)

static int set_button(void *obj, const setting_value *v, char *why,
		      size_t whylen)
{
	options *o = obj;

	if (o->nbuttons == BUTTONS_MAX) {
		err_set(why, whylen, "at most %d buttons", BUTTONS_MAX);
		return -1;
	}
	if (buttons_parse_spec(v->text, &o->buttons[o->nbuttons], why,
			       whylen) < 0)
		return -1;
	o->nbuttons++;
	return 0;
}

static void clear_buttons(void *obj)
{
	OPTS(obj)->nbuttons = 0;
}

SETTER(set_gpio_chip, gpio_chip, v->text)
SETTER(set_buttons_optional, buttons_optional, (int)v->num)

SETTER(set_debounce, timing.debounce_ns, (int64_t)(v->num * 1e6 + 0.5))
SETTER(set_repeat_delay, timing.repeat_delay_ns,
       (int64_t)(v->num * 1e6 + 0.5))

static int set_repeat_rate(void *obj, const setting_value *v, char *why,
			   size_t whylen)
{
	UNUSED_WHY;
	/* the buttons' limit: below 0.01 Hz a repeat would come after
	 * minutes, which no one holds a button for */
	if (v->num > 0 && v->num < 0.01)
		return -1;
	OPTS(obj)->timing.repeat_interval_ns =
		v->num > 0 ? (int64_t)(1e9 / v->num + 0.5) : 0;
	return 0;
}

SETTER(set_keys, keys, v->text)
SETTER(set_touch, touch, v->text)
SETTER(set_step_height, steps.height, v->num)
SETTER(set_step_distance, steps.distance, v->num)
SETTER(set_step_fov, steps.fov, v->num)
SETTER(set_step_waves, steps.waves, v->num)
SETTER(set_scene_file, scene_file, v->text)
SETTER(set_help, help, (int)v->num)
SETTER(set_version, version, (int)v->num)
SETTER(set_list_options, list_options, (int)v->num)

/* ---- the table: the program's keys, in the order of --help ---- */

#define FLAG(name, set, flags, group, help) \
	{ name, SETTING_FLAG, 0, 0, NULL, NULL, set, NULL, flags, group, NULL, help }
#define TEXT(name, want, set, flags, group, arg, help) \
	{ name, SETTING_TEXT, 0, 0, NULL, want, set, NULL, flags, group, arg, help }
#define NUMBER(name, lo, hi, want, set, group, arg, help) \
	{ name, SETTING_NUMBER, lo, hi, NULL, want, set, NULL, 0, group, arg, help }
#define PARSED(name, want, set, group, arg, help) \
	{ name, SETTING_PARSED, 0, 0, NULL, want, set, NULL, 0, group, arg, help }
#define STEP_FACTOR "a factor from 1.0001 to 10"
#define MS_WANT "milliseconds, 0 .. 10000"

static const setting prog_settings[] = {
	TEXT("image", "a PNG or JPEG file", set_image, SETTING_CLI_ONLY,
	     G_SCREEN, "FILE",
	     "use a PNG or JPEG as the screen instead of a\ndevice"),
	TEXT("out", "a file, or DIR/ for frames", set_out, SETTING_CLI_ONLY,
	     G_SCREEN, "FILE", "write the result there (with --image)"),
	PARSED("format", "a pixel format", set_format, G_SCREEN, "NAME",
	       "pixel format of the in-memory screen: xrgb8888\n"
	       "(default) xbgr8888 rgbx8888 bgrx8888 rgb888\n"
	       "bgr888 rgb565 bgr565"),
	PARSED("size", "WIDTHxHEIGHT", set_size, G_SCREEN, "WxH",
	       "the screen of --image (default: the picture's\n"
	       "size), the picture fitted to it by --fit"),
	{ "fit", SETTING_WORD, 0, 0, image_fit_names,
	  "cover, contain, stretch or none", set_fit, NULL, 0, G_SCREEN,
	  "MODE",
	  "a picture of another size than the screen:\n"
	  "cover (default: filled, overflow cut evenly),\n"
	  "contain (whole, black bars), stretch, none\n"
	  "(centred, unscaled)" },
	{ "renderer", SETTING_WORD, 0, 0, renderers,
	  "fixed, float or reference", set_renderer, NULL, 0, G_SCREEN,
	  "NAME", "fixed (default), float or reference" },
	{ "accuracy", SETTING_WORD, 0, 0, render_accuracy_names,
	  "exact, half-rate, first-order or first-order-half-rate",
	  set_accuracy, NULL, 0, G_SCREEN, "NAME",
	  "the fixed renderer's: exact (default), or for\n"
	  "slower boards half-rate (slopes at every second\n"
	  "pixel), first-order (positions linear in the\n"
	  "slopes) or first-order-half-rate" },

	TEXT("fb", "a path", set_fb, 0, G_DEVICE, "PATH",
	     "the framebuffer (default /dev/fb0); given, fbdev\n"
	     "even where it is a DRM driver's emulation"),
	TEXT("drm", "a path", set_drm, 0, G_DEVICE, "CARD",
	     "present through this DRM/KMS card (e.g.\n"
	     "/dev/dri/card0): page flips on vblank, the sky\n"
	     "from the console's framebuffer.  Default: the\n"
	     "card behind /dev/fb0 if that is a DRM driver's\n"
	     "emulation and the card shows a connected output\n"
	     "(else /dev/fb0; --single-buffer means fbdev\n"
	     "too)"),
	TEXT("paint", "a PNG or JPEG file", set_paint, 0, G_DEVICE, "FILE",
	     "put this picture on the device first, as the\n"
	     "sky (fitted by --fit)"),
	FLAG("no-vt", set_no_vt, 0, G_DEVICE,
	     "leave the console alone (no graphics mode, no\n"
	     "console switching)"),
	FLAG("keep", set_keep, 0, G_DEVICE,
	     "leave the last frame on the screen at exit\n"
	     "(default: restore what was there)"),
	FLAG("single-buffer", set_single_buffer, 0, G_DEVICE,
	     "draw into the visible page (no panning)"),
	FLAG("follow-sky", set_follow_sky, 0, G_DEVICE,
	     "notice a sky another program paints (a slideshow,\n"
	     "a clock) and reflect it from the next frame on;\n"
	     "the restore puts back the last sky"),

	NUMBER("fps", 0.1, 1000, NULL, set_fps, G_ANIMATION, "N",
	       "frames per second (default: the display's\n"
	       "refresh rate if known, else 30)"),
	{ "frames", SETTING_WHOLE, 0, 1e12, NULL, "a whole number >= 0",
	  set_frames, NULL, 0, G_ANIMATION, "N",
	  "stop after N frames (0: run until stopped);\n"
	  "with --image and --out DIR/, N numbered PNGs" },
	{ "threads", SETTING_WHOLE, 1, 256, NULL, NULL, set_threads, NULL, 0,
	  G_ANIMATION, "N", "render threads (default: online CPUs)" },
	FLAG("stats", set_stats, 0, G_ANIMATION,
	     "a line of figures per second on stderr"),
	TEXT("snapshot-dir", "a directory", set_snapshot_dir, 0, G_ANIMATION,
	     "DIR",
	     "where SIGUSR1 or the snapshot action puts a PNG\n"
	     "of the screen (default: $STATE_DIRECTORY, else\n"
	     "/var/lib/reflect)"),

	{ "button", SETTING_PARSED, 0, 0, NULL, "ACTION=LINE[,OPTION]...", set_button,
	  clear_buttons, 0, G_INPUT,
	  "ACTION=LINE[,active-low|active-high][,pull-up|pull-down|no-pull]",
	  "a GPIO button (repeatable); ACTION is one of\n"
	  "height-up height-down nearer farther wider\n"
	  "narrower calmer rougher pause reset snapshot;\n"
	  "LINE an offset or a line name" },
	TEXT("gpio-chip", "a chip's name, path or label", set_gpio_chip, 0,
	     G_INPUT, "NAME", "gpiochip0, /dev/gpiochip0 or a label"),
	FLAG("buttons-optional", set_buttons_optional, 0, G_INPUT,
	     "run without buttons if the chip or a line\n"
	     "cannot be had (default: exit 1)"),
	NUMBER("debounce", 0, 10000, MS_WANT, set_debounce, G_INPUT, "MS",
	       "(default 10)"),
	NUMBER("repeat-delay", 0, 10000, MS_WANT, set_repeat_delay, G_INPUT,
	       "MS", "held button: first repeat after (default 400)"),
	NUMBER("repeat-rate", 0, 1000, "repeats per second, 0 .. 1000",
	       set_repeat_rate, G_INPUT, "HZ",
	       "then this many per second (default 10; 0: off)"),
	TEXT("keys", "tty, none or a device path", set_keys, 0, G_INPUT,
	     "SRC",
	     "tty, none, or /dev/input/eventN (default: tty\n"
	     "if standard input is a terminal)"),
	TEXT("input", "tty, none or a device path", set_keys, 0, G_INPUT,
	     "DEV", "the same as --keys DEV"),
	TEXT("touch", "none or a device path", set_touch, 0, G_INPUT, "DEV",
	     "a touch panel, /dev/input/eventN, or none\n"
	     "(default: the touchscreen, if there is one)"),
	NUMBER("step-height", 1.0001, 10, STEP_FACTOR, set_step_height,
	       G_INPUT, "F", "factor per step (default 1.05)"),
	NUMBER("step-distance", 1.0001, 10, STEP_FACTOR, set_step_distance,
	       G_INPUT, "F", "factor per step (default 1.05)"),
	NUMBER("step-fov", 0.01, 90, "degrees, 0.01 .. 90", set_step_fov,
	       G_INPUT, "DEG", "degrees per step (default 2)"),
	NUMBER("step-waves", 1.0001, 10, STEP_FACTOR, set_step_waves,
	       G_INPUT, "F", "amplitude factor per step (default 1.25)"),

	TEXT("scene", "a file", set_scene_file, SETTING_CLI_ONLY, G_SCENE,
	     "FILE", "read the scene from FILE first"),

	FLAG("help", set_help, SETTING_CLI_ONLY, G_END, "this text"),
	FLAG("version", set_version, SETTING_CLI_ONLY, G_END, "the version"),
	FLAG("list-options", set_list_options,
	     SETTING_CLI_ONLY | SETTING_HIDDEN, G_END,
	     "every key, one a line (for tests)"),
};

#define NPROG (sizeof(prog_settings) / sizeof(prog_settings[0]))

void options_help(FILE *fp)
{
	fputs(help_head, fp);
	for (int grp = 0; grp < G_COUNT; grp++) {
		fprintf(fp, "\n%s%s", group_title[grp],
			group_title[grp][0] ? "\n" : "");
		for (size_t k = 0; k < NPROG; k++)
			if (prog_settings[k].group == grp &&
			    !(prog_settings[k].flags & SETTING_HIDDEN))
				setting_help(&prog_settings[k], fp);
		for (size_t k = 0; grp == G_SCENE && k < scene_nsettings; k++)
			if (!(scene_settings[k].flags & SETTING_HIDDEN))
				setting_help(&scene_settings[k], fp);
	}
	fputs(help_tail, fp);
}

static void list_rows(const setting *rows, size_t n, FILE *fp)
{
	for (size_t k = 0; k < n; k++)
		fprintf(fp, "%s %s %s%s\n", rows[k].name,
			rows[k].kind == SETTING_FLAG ? "flag" : "value",
			rows[k].flags & SETTING_CLI_ONLY ? "cli" : "file",
			rows[k].flags & SETTING_HIDDEN ? " hidden" : "");
}

void options_list(FILE *fp)
{
	list_rows(prog_settings, NPROG, fp);
	list_rows(scene_settings, scene_nsettings, fp);
}

/* The row of a key and what its setter writes into; NULL if unknown. */
static const setting *lookup(options *o, const char *key, void **obj)
{
	const setting *s = setting_find(prog_settings, NPROG, key);

	*obj = o;
	if (!s) {
		s = setting_find(scene_settings, scene_nsettings, key);
		*obj = &o->sc;
	}
	return s;
}

/* Splits argv[*i] into its row and value; advances *i past a separate
 * value.  A flag's value is NULL. */
static int next_option(options *o, int argc, char **argv, int *i,
		       const setting **row, void **obj, const char **value,
		       char *err, size_t errlen)
{
	const char *arg = argv[*i], *eq;
	char key[64];
	size_t n;

	if (strncmp(arg, "--", 2) || !arg[2]) {
		err_set(err, errlen, "unexpected argument '%s' (see --help)",
			 arg);
		return OPT_EXIT_USAGE;
	}
	arg += 2;
	eq = strchr(arg, '=');
	n = eq ? (size_t)(eq - arg) : strlen(arg);
	if (n >= sizeof(key)) {
		err_set(err, errlen, "unknown option '--%s'", arg);
		return OPT_EXIT_USAGE;
	}
	memcpy(key, arg, n);
	key[n] = '\0';
	*value = NULL;
	*row = lookup(o, key, obj);
	if (!*row) {
		err_set(err, errlen, "unknown option '--%s' (see --help)", key);
		return OPT_EXIT_USAGE;
	}
	if ((*row)->kind == SETTING_FLAG) {
		if (eq) {
			err_set(err, errlen, "option '--%s' takes no value", key);
			return OPT_EXIT_USAGE;
		}
		return 0;
	}
	if (eq) {
		*value = eq + 1;
	} else if (*i + 1 < argc) {
		*value = argv[++*i];
	} else {
		err_set(err, errlen, "option '--%s' needs a value", key);
		return OPT_EXIT_USAGE;
	}
	return 0;
}

struct file_ctx {
	options *o;
	setting_source src;
};

/* One `key = value` of the scene file. */
static int file_key(void *ctx, const char *key, const char *value, char *err,
		    size_t errlen)
{
	struct file_ctx *fc = ctx;
	void *obj;
	const setting *s = lookup(fc->o, key, &obj);

	if (!s)
		return err_set(err, errlen, "unknown key '%s'", key);
	if (s->flags & SETTING_CLI_ONLY)
		return err_set(err, errlen, "%s: only on the command line", key);
	return setting_apply(s, obj, value, &fc->src, err, errlen);
}

static void set_defaults(options *o)
{
	memset(o, 0, sizeof(*o));
	scene_defaults(&o->sc);
	canvas_format_by_name("xrgb8888", &o->format);
	o->renderer = RENDER_ENGINE_FIXED;
	o->frames = -1;
	buttons_timing_default(&o->timing);
	view_steps_default(&o->steps);
}

/* Applies argv's options of one pass: those that belong to the run
 * (cli_only) or all the others. */
static int apply_argv(options *o, int argc, char **argv, int cli_only,
		      char *err, size_t errlen)
{
	setting_source src = { { NULL }, 0 };
	const setting *s;
	const char *value;
	void *obj;
	int rc;

	for (int i = 1; i < argc; i++) {
		rc = next_option(o, argc, argv, &i, &s, &obj, &value, err,
				 errlen);
		if (rc)
			return rc;
		if (!(s->flags & SETTING_CLI_ONLY) != !cli_only)
			continue;
		if (setting_apply(s, obj, value, &src, err, errlen) < 0)
			return OPT_EXIT_USAGE;
	}
	return 0;
}

int options_parse(options *o, int argc, char **argv, char *err, size_t errlen)
{
	struct file_ctx fc = { o, { { NULL }, 0 } };
	int rc;

	set_defaults(o);
	rc = apply_argv(o, argc, argv, 1, err, errlen);
	if (rc || o->help || o->version || o->list_options)
		return rc;
	if (o->scene_file &&
	    scenefile_read(o->scene_file, o->file_text, sizeof(o->file_text),
			   file_key, &fc, err, errlen) < 0)
		return OPT_EXIT_FAIL;
	return apply_argv(o, argc, argv, 0, err, errlen);
}
