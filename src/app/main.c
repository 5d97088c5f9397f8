/*
 * main.c - reflect's entry point: options, the screen, input, the loop.
 *
 * Messages to the user and exit codes live here and nowhere else:
 * 0 success (also after SIGINT, SIGTERM, SIGHUP: the screen is restored
 * first), 1 runtime failure, 2 usage error.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "input/buttons_gpiod.h"
#include "base/clock.h"
#include "display/display.h"
#include "display/drm.h"
#include "display/fbdev.h"
#include "pixels/image.h"
#include "input/keys.h"
#include "app/loop.h"
#include "display/memdisplay.h"
#include "pixels/memfb.h"
#include "app/options.h"
#include "render/render.h"
#include "scene/scene.h"
#include "app/view.h"

#define REFLECT_VERSION "0.2"

static volatile sig_atomic_t stop_requested;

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

static int online_cpus(void)
{
	long n = sysconf(_SC_NPROCESSORS_ONLN);

	return n < 1 ? 1 : n > 64 ? 64 : (int)n;
}

/*
 * Inputs: GPIO buttons and the keyboard.  1 (exit code) on a fatal fault.
 * An unpaced run (--image) has no viewer to press anything: it opens
 * neither, so a kiosk's scene file with its buttons renders anywhere.
 */
static int open_inputs(const options *o, loop_inputs *in, int paced)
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
}

/* The display: a PNG in memory (*screen, to free after the display), or
 * the framebuffer device. */
static display *open_display(const options *o, memfb **screen, int *rc)
{
	char err[512];
	display *d;

	*rc = 1;
	*screen = NULL;
	if (o->image) {
		if (!o->out) {
			fprintf(stderr, "reflect: --image needs --out FILE (or "
					"DIR/ for numbered frames)\n");
			*rc = 2;
			return NULL;
		}
		if (image_load_png(o->image, &o->format, screen, err,
				   sizeof(err)) < 0) {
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
	} else if (o->drm) {
		drm_opts dro;

		if (o->paint || o->single_buffer) {
			fprintf(stderr, "reflect: --drm takes the sky from the "
					"console's framebuffer: no --paint or "
					"--single-buffer\n");
			*rc = 2;
			return NULL;
		}
		memset(&dro, 0, sizeof(dro));
		dro.path = o->drm;
		dro.no_vt = o->no_vt;
		d = drm_open(&dro, err, sizeof(err));
		if (!d)
			fprintf(stderr, "reflect: %s\n", err);
		return d;
	} else {
		fbdev_opts fo;

		memset(&fo, 0, sizeof(fo));
		fo.path = o->fb ? o->fb : "/dev/fb0";
		fo.no_vt = o->no_vt;
		fo.force_single = o->single_buffer;
		fo.vsync_timeout_ms = 100;
		d = fbdev_open(&fo, err, sizeof(err));
		if (!d) {
			fprintf(stderr, "reflect: %s\n", err);
			return NULL;
		}
		if (o->paint) {
			memfb *img = NULL;

			if (image_load_png(o->paint, &d->pristine->fmt, &img, err,
					   sizeof(err)) < 0 ||
			    fbdev_paint(d, &img->cv, err, sizeof(err)) < 0) {
				fprintf(stderr, "reflect: --paint: %s\n", err);
				memfb_free(img);
				display_close(d, 0);
				return NULL;
			}
			memfb_free(img);
		}
		return d;
	}
}

int main(int argc, char **argv)
{
	char err[512];
	options o;
	display *d;
	memfb *screen;
	loop_inputs in;
	loop_config cfg;
	loop_result res;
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
	if (o.image && o.frames == 0) {
		fprintf(stderr, "reflect: --frames 0 (until stopped) needs a "
				"display; with --image give N >= 1\n");
		return 2;
	}
	install_signals();
	d = open_display(&o, &screen, &rc);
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
	cfg.threads = o.threads ? o.threads : online_cpus();
	cfg.engine = o.renderer;
	cfg.log = stderr;
	if (open_inputs(&o, &in, cfg.paced))
		goto close_display;
	if (o.stats)
		fprintf(stderr, "reflect: %s, %s renderer, %d thread(s), %.3g fps\n",
			display_describe(d), render_engine_name(o.renderer),
			cfg.threads, cfg.fps);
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
close_display:
	display_close(d, o.keep);
	memfb_free(screen);
	return rc;
}
