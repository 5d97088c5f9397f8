/*
 * main.c - reflect's entry point: options, the screen, input, the loop.
 *
 * Messages to the user and exit codes live here and nowhere else:
 * 0 success (also after SIGINT, SIGTERM, SIGHUP: the screen is restored
 * first), 1 runtime failure, 2 usage error.
 */
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "input/buttons_gpiod.h"
#include "base/clock.h"
#include "base/err.h"
#include "display/display.h"
#include "display/drm.h"
#include "display/drm_find.h"
#include "display/fbdev.h"
#include "pixels/image.h"
#include "input/keys.h"
#include "input/touch.h"
#include "app/loop.h"
#include "display/memdisplay.h"
#include "pixels/memfb.h"
#include "app/options.h"
#include "app/snapshot.h"
#include "render/render.h"
#include "scene/scene.h"
#include "app/view.h"

#define REFLECT_VERSION "0.2"
#define DEFAULT_FB_NAME "fb0"
#define DEFAULT_FB "/dev/" DEFAULT_FB_NAME
#define DEFAULT_STATE_DIR "/var/lib/reflect"

static volatile sig_atomic_t stop_requested, snapshot_requested;

static void on_snapshot(int sig)
{
	(void)sig;
	snapshot_requested = 1;
}

static void on_stop(int sig)
{
	if (stop_requested) {
		/* a second signal while cleaning up: put the console back
		 * now, the first cleanup may be stuck (a no-op when no
		 * device was opened) */
		fbdev_emergency_restore();
		drm_emergency_restore();
		keys_tty_restore_signal_safe();
		signal(sig, SIG_DFL);
		raise(sig);
	}
	stop_requested = 1;
}

static void on_crash(int sig)
{
	/* only async-signal-safe work: ioctl and memcpy into the mapping;
	 * also while the device is still being opened */
	fbdev_emergency_restore();
	drm_emergency_restore();
	keys_tty_restore_signal_safe();
	signal(sig, SIG_DFL);
	raise(sig);
}

static void install_signals(void)
{
	struct sigaction sa;

	memset(&sa, 0, sizeof(sa));
	sigemptyset(&sa.sa_mask);
	sa.sa_handler = on_stop;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGHUP, &sa, NULL);
	/* the loop takes the snapshot between frames: no system call needs
	 * to see EINTR for it */
	sa.sa_handler = on_snapshot;
	sa.sa_flags = SA_RESTART;
	sigaction(SIGUSR1, &sa, NULL);
	sa.sa_handler = on_crash;
	/* not SA_RESETHAND: that resets the handler for every thread, so a
	 * second thread crashing would end the process mid-restore; on_crash
	 * sets the default itself before it raises */
	sa.sa_flags = 0;
	/* Ctrl-\ on the console (the keys keep ISIG), a wrong SIMD choice
	 * (SIGILL) and every other default-core signal restore too */
	{
		static const int crash[] = { SIGSEGV, SIGBUS, SIGABRT, SIGFPE,
					     SIGQUIT, SIGILL, SIGTRAP, SIGSYS,
					     SIGXCPU, SIGXFSZ };

		for (size_t k = 0; k < sizeof(crash) / sizeof(crash[0]); k++)
			sigaction(crash[k], &sa, NULL);
	}
	signal(SIGPIPE, SIG_IGN);
}

/* --snapshot-dir, else systemd's StateDirectory= (the first, if it names
 * several), else /var/lib/reflect. */
static const char *snapshot_dir(const options *o, char *buf, size_t size)
{
	const char *env = getenv("STATE_DIRECTORY");

	if (o->snapshot_dir)
		return o->snapshot_dir;
	if (!env || !env[0] || env[0] == ':')
		return DEFAULT_STATE_DIR;
	snprintf(buf, size, "%.*s", (int)strcspn(env, ":"), env);
	return buf;
}

static int online_cpus(void)
{
	long n = sysconf(_SC_NPROCESSORS_ONLN);

	return n < 1 ? 1 : n > 64 ? 64 : (int)n;
}

/*
 * The touch panel: --touch's, or the one touchscreen there is; two or
 * more are said once and none is taken.  A panel that cannot be had is a
 * warning: the lake runs without it.  Why this one, in why (for --stats).
 */
static void open_touch(const options *o, loop_inputs *in, char *why,
		       size_t whylen)
{
	char err[512], first[512], all[1024];
	const char *path = o->touch;
	int n;

	if (path && !strcmp(path, "none"))
		return;
	if (!path) {
		n = touch_evdev_find(NULL, first, sizeof(first), all, sizeof(all));
		if (n > 1)
			fprintf(stderr, "reflect: %d touchscreens (%s): none chosen "
				"by default, give --touch\n", n, all);
		if (n != 1)
			return;
		path = first;
	}
	in->touch = touch_evdev_open(path, err, sizeof(err));
	if (!in->touch)
		fprintf(stderr, "reflect: %s; carrying on without it\n", err);
	else
		snprintf(why, whylen, "touch panel %s%s", path,
			 o->touch ? "" : ", chosen by default");
}

/*
 * Inputs: GPIO buttons, the keyboard and a touch panel.  1 (exit code) on
 * a fatal fault.  An unpaced run (--image) has no viewer to press
 * anything: it opens none, so a kiosk's scene file with its buttons
 * renders anywhere.
 */
static int open_inputs(const options *o, loop_inputs *in, int paced,
		       char *touch_why, size_t whylen)
{
	char err[512];

	memset(in, 0, sizeof(*in));
	if (!paced)
		return 0;
	if (o->nbuttons) {
		int64_t now = clock_mono_ns();

		in->buttons = buttons_gpiod_open(o->gpio_chip, o->buttons,
						 (size_t)o->nbuttons, &o->timing,
						 now, err, sizeof(err));
		if (!in->buttons) {
			/* with --buttons-optional any chip or line that cannot
			 * be had leaves the lake running without buttons */
			if (!o->buttons_optional) {
				fprintf(stderr, "reflect: buttons: %s\n", err);
				return 1;
			}
			fprintf(stderr,
				"reflect: buttons: %s; carrying on without them\n",
				err);
		}
	}
	open_touch(o, in, touch_why, whylen);
	if (o->keys && !strcmp(o->keys, "none"))
		return 0;
	if (o->keys && strcmp(o->keys, "tty")) {
		in->evdev = keys_evdev_open(o->keys, &o->timing, 0);
		if (!in->evdev)
			fprintf(stderr, "reflect: %s: %s; carrying on without it\n",
				o->keys, strerror(errno));
	} else if (o->keys || isatty(STDIN_FILENO)) {
		in->tty = keys_tty_open(NULL);
		if (!in->tty && o->keys)
			fprintf(stderr, "reflect: no terminal for keys: %s\n",
				strerror(errno));
	}
	return 0;
}

static void close_inputs(loop_inputs *in)
{
	buttons_gpiod_close(in->buttons);
	keys_tty_close(in->tty);
	keys_evdev_close(in->evdev);
	touch_evdev_close(in->touch);
}

/* Lines a display open left for the user, one "reflect: " line each. */
static void print_notes(const char *notes)
{
	while (*notes) {
		size_t n = strcspn(notes, "\n");

		fprintf(stderr, "reflect: %.*s\n", (int)n, notes);
		notes += n + (notes[n] == '\n');
	}
}

/* The display of --image; *screen is its picture in memory (fitted to
 * --size if given), to free after the display. */
static display *open_image(const options *o, memfb **screen, int *rc)
{
	char err[512];
	display *d;

	if (!o->out) {
		fprintf(stderr, "reflect: --image needs --out FILE (or "
				"DIR/ for numbered frames)\n");
		*rc = 2;
		return NULL;
	}
	if (image_load_fitted(o->image, &o->format, o->width, o->height, o->fit,
			      screen, err, sizeof(err)) < 0) {
		fprintf(stderr, "reflect: %s\n", err);
		return NULL;
	}
	d = memdisplay_new(*screen, o->out);
	if (!d) {
		memfb_free(*screen);
		*screen = NULL;
		fprintf(stderr, "reflect: out of memory\n");
	}
	return d;
}

/* d with the picture of --paint on it as its sky, fitted to the screen
 * (paint: fbdev_paint or drm_paint); without --paint, d.  NULL, said,
 * when that fails. */
static display *painted(const options *o, display *d,
			int (*paint)(display *, const canvas *, char *, size_t))
{
	char err[512];
	memfb *img = NULL;

	if (!d || !o->paint)
		return d;
	if (image_load_fitted(o->paint, &d->pristine->fmt, d->pristine->width,
			      d->pristine->height, o->fit, &img, err,
			      sizeof(err)) < 0 ||
	    paint(d, &img->cv, err, sizeof(err)) < 0) {
		fprintf(stderr, "reflect: --paint: %s\n", err);
		memfb_free(img);
		display_close(d, 0);
		return NULL;
	}
	memfb_free(img);
	return d;
}

static display *open_drm(const options *o, const char *card, char *err,
			 size_t errlen)
{
	char notes[1024] = "";
	drm_opts dro;
	display *d;

	memset(&dro, 0, sizeof(dro));
	dro.path = card;
	dro.no_vt = o->no_vt;
	dro.notes = notes;
	dro.notes_len = sizeof(notes);
	d = drm_open(&dro, err, errlen);
	print_notes(notes);
	return d;
}

static display *open_fbdev(const options *o)
{
	char err[512], notes[1024] = "";
	fbdev_opts fo;
	display *d;

	memset(&fo, 0, sizeof(fo));
	fo.path = o->fb ? o->fb : DEFAULT_FB;
	fo.no_vt = o->no_vt;
	fo.force_single = o->single_buffer;
	fo.vsync_timeout_ms = 100;
	fo.notes = notes;
	fo.notes_len = sizeof(notes);
	d = fbdev_open(&fo, err, sizeof(err));
	print_notes(notes);
	if (!d)
		fprintf(stderr, "reflect: %s\n", err);
	return painted(o, d, fbdev_paint);
}

/*
 * The display reflect takes when none is named: the DRM card behind
 * /dev/fb0 when that is a DRM driver's fbdev emulation (which can only be
 * drawn single-buffered, and tears), else fbdev; a card that cannot be
 * used leaves fbdev, with a warning (drm_find.h).  Why, in why.
 */
static display *open_default(const options *o, char *why, size_t whylen)
{
	char err[512], named[600];
	const char *reason;
	drm_find f;
	display *d;

	drm_find_card("", DEFAULT_FB_NAME, &f);
	reason = f.why;
	if (f.verdict == DRM_FIND_CARD) {
		d = open_drm(o, f.card, err, sizeof(err));
		if (d) {
			err_set(why, whylen, "display chosen by default: %s", reason);
			return painted(o, d, drm_paint);
		}
		/* the warning names the card, also for the console's errors */
		reason = err;
		if (strncmp(err, f.card, strlen(f.card))) {
			err_set(named, sizeof(named), "%s: %s", f.card, err);
			reason = named;
		}
	}
	if (f.verdict == DRM_FIND_FBDEV) {
		err_set(why, whylen, "display chosen by default: %s", reason);
	} else {
		fprintf(stderr, "reflect: %s; using fbdev %s instead\n", reason,
			DEFAULT_FB);
		err_set(why, whylen, "fbdev as a fallback: %s", reason);
	}
	return open_fbdev(o);
}

/* The display: a PNG in memory, a DRM card or a framebuffer device, and
 * why that one (for --stats). */
static display *open_display(const options *o, memfb **screen, char *why,
			     size_t whylen, int *rc)
{
	char err[512];
	display *d;

	*rc = 1;
	*screen = NULL;
	if (o->image) {
		snprintf(why, whylen, "display chosen by --image");
		return open_image(o, screen, rc);
	}
	if (o->drm) {
		if (o->single_buffer) {
			fprintf(stderr, "reflect: --drm flips between two "
					"buffers: no --single-buffer\n");
			*rc = 2;
			return NULL;
		}
		snprintf(why, whylen, "display chosen by --drm");
		d = open_drm(o, o->drm, err, sizeof(err));
		if (!d)
			fprintf(stderr, "reflect: %s\n", err);
		return painted(o, d, drm_paint);
	}
	/* fbdev's own options choose it */
	if (o->fb || o->single_buffer) {
		snprintf(why, whylen, "display chosen by %s",
			 o->fb ? "--fb" : "--single-buffer");
		return open_fbdev(o);
	}
	return open_default(o, why, whylen);
}

int main(int argc, char **argv)
{
	char err[512], why[400], touch_why[600] = "", state_dir[PATH_MAX];
	options o;
	display *d;
	memfb *screen;
	loop_inputs in;
	loop_config cfg;
	loop_result res;
	snapshot *snap;
	view v;
	int rc;

	rc = options_parse(&o, argc, argv, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "reflect: %s\n", err);
		return rc;
	}
	if (o.help || o.list_options || o.version) {
		if (o.help)
			options_help(stdout);
		else if (o.list_options)
			options_list(stdout);
		else
			printf("reflect %s\n", REFLECT_VERSION);
		/* a text nobody got is a failure, not a success */
		if (fflush(stdout) || ferror(stdout)) {
			fprintf(stderr, "reflect: standard output: write error: %s\n",
				strerror(errno));
			return 1;
		}
		return 0;
	}
	if (o.accuracy != RENDER_ACCURACY_EXACT && o.renderer != RENDER_ENGINE_FIXED) {
		fprintf(stderr, "reflect: --accuracy %s is a setting of the fixed "
				"renderer, not of --renderer %s\n",
			render_accuracy_names[o.accuracy],
			render_engine_name(o.renderer));
		return 2;
	}
	if (o.image && o.frames == 0) {
		fprintf(stderr, "reflect: --frames 0 (until stopped) needs a "
				"display; with --image give N >= 1\n");
		return 2;
	}
	install_signals();
	d = open_display(&o, &screen, why, sizeof(why), &rc);
	if (!d)
		return rc;
	rc = 1;
	if (view_init(&v, &o.sc, &o.steps, d->pristine->width,
		      d->pristine->height, scene_find_sky_end(d->pristine), err,
		      sizeof(err)) < 0) {
		fprintf(stderr, "reflect: invalid scene: %s\n", err);
		goto close_display;
	}
	if (v.note[0])
		fprintf(stderr, "reflect: %s\n", v.note);
	memset(&cfg, 0, sizeof(cfg));
	cfg.paced = !o.image;
	/* a bogus pixclock can claim any rate: trust 1 .. 240 Hz only */
	cfg.fps = o.fps > 0 ? o.fps
			    : d->refresh_hz >= 1 && d->refresh_hz <= 240 ? d->refresh_hz
									 : 30;
	cfg.frames = o.frames >= 0 ? o.frames : o.image ? 1 : 0;
	cfg.stats = o.stats;
	cfg.follow_sky = o.follow_sky;
	cfg.threads = o.threads ? o.threads : online_cpus();
	cfg.engine = o.renderer;
	cfg.accuracy = o.accuracy;
	cfg.log = stderr;
	snap = snapshot_new(snapshot_dir(&o, state_dir, sizeof(state_dir)),
			    stderr, NULL);
	if (!snap) {
		fprintf(stderr, "reflect: out of memory\n");
		goto close_display;
	}
	cfg.snapshot = snap;
	cfg.snapshot_request = &snapshot_requested;
	if (open_inputs(&o, &in, cfg.paced, touch_why, sizeof(touch_why)))
		goto free_snapshot;
	if (o.stats)
		fprintf(stderr,
			"reflect: %s, %s renderer (accuracy %s), %d thread(s), "
			"%.3g fps; %s\n",
			display_describe(d), render_engine_name(o.renderer),
			render_accuracy_names[o.accuracy],
			cfg.threads, cfg.fps, why);
	if (o.stats && touch_why[0])
		fprintf(stderr, "reflect: %s\n", touch_why);
	if (loop_run(d, &v, &cfg, &in, &stop_requested, &res, err,
		     sizeof(err)) < 0) {
		if (o.image && memdisplay_error(d)[0])
			fprintf(stderr, "reflect: %s\n", memdisplay_error(d));
		else
			fprintf(stderr, "reflect: %s\n", err);
		goto close_inputs;
	}
	rc = 0;
close_inputs:
	close_inputs(&in);
free_snapshot:
	/* a snapshot being written is finished first */
	snapshot_free(snap);
close_display:
	display_close(d, o.keep);
	memfb_free(screen);
	return rc;
}
