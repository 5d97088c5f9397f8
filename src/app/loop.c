/*
 * loop.c - the frame loop of loop.h.
 *
 * What a frame costs is decided here: a frame whose picture cannot have
 * changed (calm water or paused, the viewpoint unchanged, every page
 * already drawn) is not rendered again, only counted; a viewpoint change
 * rebuilds the tables once and redraws every page from the pristine screen.
 */
#include "app/loop.h"
#include "base/clock.h"

#include <errno.h>
#include <poll.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "input/buttons_gpiod.h"
#include "input/keys.h"
#include "render/pool.h"
#include "render/render.h"
#include "app/sdnotify.h"

#define NS 1000000000LL
#define MAX_FDS (BUTTONS_MAX + 2)

static int64_t cpu_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (int64_t)ts.tv_sec * NS + ts.tv_nsec;
}

static scene_time add_ns(scene_time t, int64_t ns)
{
	int64_t n = t.nsec + ns % NS;

	t.sec += ns / NS + n / NS;
	t.nsec = (int32_t)(n % NS);
	if (t.nsec < 0) {
		t.nsec += (int32_t)NS;
		t.sec--;
	}
	return t;
}

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;

	return x < y ? -1 : x > y;
}

/* One second of figures for --stats. */
typedef struct window {
	int64_t start_wall, start_cpu;
	int64_t times[1024];
	int n, rendered;
	int64_t dropped;
} window;

typedef struct state {
	display *d;
	view *v;
	const loop_config *cfg;
	loop_inputs *in;
	loop_result *res;
	pool *pl;
	render *rd;
	void *page[2];    /* pixels of the pages seen */
	int dirty[2];     /* page needs the pristine screen copied back */
	int fresh;        /* pages drawn since the picture last changed */
	int quit;
	int buttons_lost;
	int64_t paused_at, paused_total;
	int notified;          /* READY=1 sent to systemd */
	int64_t wd_period, wd_last; /* systemd watchdog: ping each period */
	char err[512];
} state;

static void log_line(const state *s, const char *msg)
{
	if (s->cfg->log && msg[0])
		fprintf(s->cfg->log, "reflect: %s\n", msg);
}

static int rebuild(state *s)
{
	render *rd = render_new(s->cfg->engine, &s->v->cur, &s->v->g,
				s->d->pristine, s->err, sizeof(s->err));

	if (!rd)
		return -1;
	render_free(s->rd);
	s->rd = rd;
	s->dirty[0] = s->dirty[1] = 1;
	s->fresh = 0;
	s->res->rebuilds++;
	return 0;
}

static void apply(state *s, enum action a, int64_t now)
{
	scene was = s->v->cur;
	scene_geom was_g = s->v->g;
	char msg[512];

	switch (view_apply(s->v, a, msg, sizeof(msg))) {
	case VIEW_CHANGED:
		if (rebuild(s) < 0) {
			/* the picture still shows the old view: keep it */
			s->v->cur = was;
			s->v->g = was_g;
			log_line(s, s->err);
			return;
		}
		break;
	case VIEW_PAUSE:
		if (s->v->paused)
			s->paused_at = now;
		else
			s->paused_total += now - s->paused_at;
		s->fresh = 0;
		break;
	case VIEW_QUIT:
		s->quit = 1;
		break;
	default:
		break;
	}
	log_line(s, msg);
}

/* Reads whatever input is ready, then waits until deadline (paced). */
static void wait_input(state *s, int64_t deadline, volatile sig_atomic_t *stop)
{
	loop_inputs *in = s->in;

	for (;;) {
		struct pollfd fds[MAX_FDS];
		size_t nb = 0, n = 0;
		int tty_at = -1, ev_at = -1, timeout = 0;
		int64_t now = clock_mono_ns(), next = deadline;
		struct actions_queue q;

		if (in->buttons) {
			nb = buttons_gpiod_fds(in->buttons, fds, BUTTONS_MAX);
			n = nb;
			if (buttons_gpiod_next_deadline(in->buttons) < next)
				next = buttons_gpiod_next_deadline(in->buttons);
		}
		if (in->tty) {
			tty_at = (int)n;
			fds[n].fd = keys_tty_fd(in->tty);
			fds[n++].events = POLLIN;
		}
		if (in->evdev) {
			ev_at = (int)n;
			fds[n].fd = keys_evdev_fd(in->evdev);
			fds[n++].events = POLLIN;
			if (keys_evdev_next_deadline(in->evdev) < next)
				next = keys_evdev_next_deadline(in->evdev);
		}
		if (s->cfg->paced && next > now)
			/* rounded up: waking early would spin until the
			 * deadline */
			timeout = (int)((next - now + 999999) / 1000000);
		if (n)
			poll(fds, (nfds_t)n, timeout);
		else if (s->cfg->paced && next > now) {
			struct timespec ts = { (time_t)(next / NS),
					       (long)(next % NS) };

			clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
		}
		now = clock_mono_ns();
		actions_queue_init(&q);
		if (in->buttons) {
			if (buttons_gpiod_handle(in->buttons, fds, nb, now, &q) < 0 &&
			    !s->buttons_lost) {
				snprintf(s->err, sizeof(s->err),
					 "buttons lost (%s): carrying on without "
					 "them",
					 strerror(errno));
				log_line(s, s->err);
				s->buttons_lost = 1;
			}
			buttons_gpiod_tick(in->buttons, now, &q);
		}
		if (tty_at >= 0 && fds[tty_at].revents &&
		    keys_tty_handle(in->tty, fds[tty_at].revents, &q) < 0) {
			keys_tty_close(in->tty);
			in->tty = NULL;
		}
		if (ev_at >= 0) {
			if (fds[ev_at].revents &&
			    keys_evdev_handle(in->evdev, fds[ev_at].revents, now,
					      &q) < 0) {
				log_line(s, "keyboard lost: carrying on without it");
				keys_evdev_close(in->evdev);
				in->evdev = NULL;
			} else {
				keys_evdev_tick(in->evdev, now, &q);
			}
		}
		for (enum action a; (a = actions_queue_pop(&q)) != ACTION_NONE;)
			apply(s, a, now);
		if (!s->cfg->paced || *stop || s->quit || now >= deadline)
			return;
		if (deadline - now < 1000000 && !n) {
			struct timespec ts = { (time_t)(deadline / NS),
					       (long)(deadline % NS) };

			clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
			return;
		}
	}
}

static int page_slot(state *s, const canvas *c)
{
	for (int k = 0; k < 2; k++)
		if (s->page[k] == c->pixels)
			return k;
	for (int k = 0; k < 2; k++)
		if (!s->page[k]) {
			s->page[k] = c->pixels;
			return k;
		}
	return 0;
}

static void restore_page(const canvas *pristine, canvas *c)
{
	for (int j = 0; j < c->height; j++)
		memcpy(canvas_row(c, j), canvas_row(pristine, j),
		       (size_t)c->width * canvas_bytes_pp(&c->fmt));
}

static void print_stats(state *s, window *w, int64_t now)
{
	double wall = (double)(now - w->start_wall) / 1e9;
	double cpu = (double)(cpu_ns() - w->start_cpu) / 1e9;
	const render_stats *rs = render_get_stats(s->rd);
	double med = 0, max = 0;

	if (w->n) {
		qsort(w->times, (size_t)w->n, sizeof(w->times[0]), cmp_i64);
		med = (double)w->times[w->n / 2] / 1e6;
		max = (double)w->times[w->n - 1] / 1e6;
	}
	fprintf(s->cfg->log,
		"stats: %.1f fps, %d frames (%d rendered), frame ms median %.2f "
		"max %.2f, cpu %.0f%%, dropped %lld; %s, %s x%d; fallbacks %llu\n",
		wall > 0 ? (double)w->n / wall : 0, w->n, w->rendered, med, max,
		wall > 0 ? 100 * cpu / wall : 0, (long long)w->dropped,
		display_describe(s->d), render_describe(s->rd),
		pool_threads(s->pl), (unsigned long long)rs->fallback);
	fflush(s->cfg->log);
	w->start_wall = now;
	w->start_cpu = cpu_ns();
	w->n = w->rendered = 0;
	w->dropped = 0;
}

int loop_run(display *d, view *v, const loop_config *cfg, loop_inputs *in,
	     volatile sig_atomic_t *stop, loop_result *res, char *err,
	     size_t errlen)
{
	state s;
	window w;
	int64_t start, period;
	scene_time t0 = v->cur.time;
	int64_t k = 0;
	int rc = -1;

	memset(&s, 0, sizeof(s));
	memset(res, 0, sizeof(*res));
	s.d = d;
	s.v = v;
	s.cfg = cfg;
	s.in = in;
	s.res = res;
	s.pl = pool_new(cfg->threads);
	if (!s.pl) {
		snprintf(err, errlen, "cannot start render threads: %s",
			 strerror(errno));
		return -1;
	}
	if (rebuild(&s) < 0)
		goto fail;
	s.dirty[0] = s.dirty[1] = 0; /* the pages hold the pristine screen */
	res->rebuilds = 0;
	period = (int64_t)((double)NS / cfg->fps);
	if (period < 1)
		period = 1;
	start = clock_mono_ns();
	s.wd_period = (int64_t)sdnotify_watchdog_usec() * 1000 / 2;
	s.wd_last = start;
	memset(&w, 0, sizeof(w));
	w.start_wall = start;
	w.start_cpu = cpu_ns();

	while (!*stop && !s.quit && (cfg->frames == 0 || res->frames < cfg->frames)) {
		int repaint = 0, active = display_poll(d, &repaint);
		int64_t now = clock_mono_ns(), elapsed, deadline;
		int animated = v->cur.nwaves > 0 && !v->paused;

		if (repaint) {
			s.dirty[0] = s.dirty[1] = 1;
			s.fresh = 0;
		}
		/* An endless run shows real time; a bounded one (--frames N)
		 * shows frame k at t0 + k / fps, as --image does, so the two
		 * can be compared pixel for pixel. */
		if (cfg->paced && !cfg->frames)
			elapsed = (v->paused ? s.paused_at : now) - start -
				  s.paused_total;
		else
			elapsed = k * period;
		if (active) {
			int64_t t1 = clock_mono_ns();

			/* an image run writes every frame, changed or not */
			if (animated || s.fresh < d->pages || !cfg->paced) {
				canvas *back = display_back(d);
				int slot = page_slot(&s, back);

				if (s.dirty[slot]) {
					restore_page(d->pristine, back);
					render_invalidate(s.rd);
					s.dirty[slot] = 0;
				}
				render_set_time(s.rd, add_ns(t0, elapsed));
				if (pool_frame(s.pl, s.rd, back) < 0) {
					snprintf(s.err, sizeof(s.err), "out of memory");
					goto fail_msg;
				}
				if (display_present(d) < 0) {
					snprintf(s.err, sizeof(s.err),
						 "cannot show the frame: %s",
						 strerror(errno));
					goto fail_msg;
				}
				if (!s.notified) {
					/* the first frame is up: ready (a no-op
					 * outside a Type=notify service) */
					sdnotify_send("READY=1");
					s.notified = 1;
				}
				res->normals += render_get_stats(s.rd)->normals;
				res->rendered++;
				w.rendered++;
				s.fresh++;
			}
			if (w.n < (int)(sizeof(w.times) / sizeof(w.times[0])))
				w.times[w.n++] = clock_mono_ns() - t1;
			res->frames++;
		}
		k++;
		deadline = start + k * period;
		now = clock_mono_ns();
		if (cfg->paced && now > deadline) {
			int64_t missed = (now - deadline) / period;

			/* late: skip the deadlines already past */
			k += missed;
			res->dropped += missed;
			w.dropped += missed;
			deadline = start + k * period;
		}
		if (cfg->stats && now - w.start_wall >= NS)
			print_stats(&s, &w, now);
		if (s.wd_period && now - s.wd_last >= s.wd_period) {
			/* the loop is alive, whether or not it drew */
			sdnotify_send("WATCHDOG=1");
			s.wd_last = now;
		}
		if (cfg->frames && res->frames >= cfg->frames)
			break;
		wait_input(&s, deadline, stop);
	}
	if (cfg->stats && w.n)
		print_stats(&s, &w, clock_mono_ns());
	rc = 0;
	goto done;
fail_msg:
fail:
	snprintf(err, errlen, "%s", s.err);
done:
	render_free(s.rd);
	pool_free(s.pl);
	return rc;
}
