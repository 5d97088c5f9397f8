/*
 * loop.c - the frame loop of loop.h.
 *
 * What a frame costs is decided here: a frame whose picture cannot have
 * changed (calm water or paused, the viewpoint unchanged, every page
 * already drawn) is not rendered again, only counted; a viewpoint change
 * rebuilds the tables once and redraws every page from the pristine screen.
 * With --follow-sky, a sampled check per frame (display/skywatch.h) of a
 * page's sky; a new sky is taken between two frames, so that each frame
 * is drawn from one sky, and goes into every page before its next frame.
 */
#include "app/loop.h"
#include "base/clock.h"
#include "base/err.h"

#include <errno.h>
#include <poll.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "input/buttons_gpiod.h"
#include "input/keys.h"
#include "input/touch.h"
#include "render/pool.h"
#include "render/render.h"
#include "app/sdnotify.h"
#include "app/snapshot.h"

#define NS CLOCK_NS_PER_S
#define MAX_FDS (BUTTONS_MAX + 3)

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

static int64_t real_now(void *ctx)
{
	(void)ctx;
	return clock_mono_ns();
}

static int real_poll(void *ctx, struct pollfd *fds, nfds_t n, int timeout_ms)
{
	(void)ctx;
	return poll(fds, n, timeout_ms);
}

static void real_sleep_until(void *ctx, int64_t t)
{
	struct timespec ts = { (time_t)(t / NS), (long)(t % NS) };

	(void)ctx;
	clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
}

static const loop_clock real_clock = { real_now, real_poll, real_sleep_until,
				       NULL };

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;

	return x < y ? -1 : x > y;
}

/* One second of figures for --stats. */
typedef struct window {
	int64_t start_wall, start_cpu;
	int64_t times[1024];
	int64_t gaps[1024]; /* between one present's end and the next's */
	int n, rendered, ngaps;
	int64_t dropped;
} window;

typedef struct state {
	display *d;
	view *v;
	const loop_config *cfg;
	const loop_clock *clk;
	loop_inputs *in;
	loop_result *res;
	pool *pl;
	render *rd;
	void *page[2];    /* pixels of the pages seen */
	int dirty[2];     /* page needs the pristine screen copied back */
	int stale[2];     /* page needs the pristine sky copied back */
	skywatch watch;   /* --follow-sky, while `following` */
	int following;
	int seen_next;    /* the display's canvas the next check looks at */
	int64_t settle_at; /* frame to draw the water again at, or 0 */
	int fresh;        /* pages drawn since the picture last changed */
	int quit;
	int snap_wanted;  /* a snapshot action waits */
	const canvas *shown; /* the page shown last; NULL: none yet */
	int active;       /* the console is ours (display_poll) */
	int buttons_lost;
	int touch_moved;       /* the gesture under way changed the view */
	int64_t paused_at, paused_total;
	int64_t shown_at;      /* when the last present returned; 0: none */
	int notified;          /* READY=1 sent to systemd */
	int64_t wd_period, wd_last; /* systemd watchdog: ping each period */
	scene_time t0;         /* the scene's time at the start */
	int64_t start, period; /* deadline k is start + k * period */
	int64_t k;
	window w;
	char err[512];
} state;

static int64_t now_ns(const state *s)
{
	return s->clk->now(s->clk->ctx);
}

static void sleep_until(const state *s, int64_t t)
{
	s->clk->sleep_until(s->clk->ctx, t);
}

static void log_line(const state *s, const char *msg)
{
	if (s->cfg->log && msg[0])
		fprintf(s->cfg->log, "reflect: %s\n", msg);
}

/* The sky of the viewpoint g: in column i, the rows above its water. */
static int watch_new(skywatch *w, const scene_geom *g, const canvas *screen)
{
	int *top = malloc((size_t)g->W * sizeof(*top));
	int rc;

	if (!top)
		return -1;
	for (int i = 0; i < g->W; i++)
		top[i] = scene_first_water_row(g, i);
	rc = skywatch_init(w, top, g->W, g->S, canvas_bytes_pp(&screen->fmt),
			   SKYWATCH_SAMPLES, SKYWATCH_GAP);
	free(top);
	return rc;
}

static int rebuild(state *s)
{
	render *rd;
	skywatch w;

	/* the watch first: once render_renew succeeds, the old renderer has
	 * given its sky away and cannot be gone back to */
	if (s->following && watch_new(&w, &s->v->g, s->d->pristine) < 0)
		return err_set(s->err, sizeof(s->err),
			       "cannot set up the renderer: %s", strerror(ENOMEM));
	rd = s->rd ? render_renew(s->rd, &s->v->cur, &s->v->g, s->d->pristine,
				  s->err, sizeof(s->err))
		   : render_new(s->cfg->engine, &s->v->cur, &s->v->g,
				s->d->pristine, s->err, sizeof(s->err));
	/* a view render_renew made keeps the accuracy of the one before */
	if (rd && !s->rd && s->cfg->accuracy &&
	    render_set_accuracy(rd, s->cfg->accuracy, s->err, sizeof(s->err)) < 0) {
		render_free(rd);
		rd = NULL;
	}
	if (!rd) {
		if (s->following)
			skywatch_fini(&w);
		return -1;
	}
	if (s->following) {
		skywatch_fini(&s->watch);
		s->watch = w;
	}
	render_free(s->rd);
	s->rd = rd;
	s->dirty[0] = s->dirty[1] = 1;
	s->fresh = 0;
	s->res->rebuilds++;
	return 0;
}

/* The view as it was before a change, to go back to when the renderer
 * cannot be rebuilt for the new one. */
typedef struct view_was {
	scene cur;
	scene_geom g;
	double n[VIEW_AXES];
} view_was;

static void view_save(const view *v, view_was *w)
{
	w->cur = v->cur;
	w->g = v->g;
	memcpy(w->n, v->n, sizeof(w->n));
}

/* Rebuilds for the view's new scene: 0, or -1 (logged) with the view put
 * back as w, since the picture still shows that one. */
static int rebuild_or_restore(state *s, const view_was *w)
{
	if (rebuild(s) == 0)
		return 0;
	s->v->cur = w->cur;
	s->v->g = w->g;
	memcpy(s->v->n, w->n, sizeof(w->n));
	log_line(s, s->err);
	return -1;
}

static void apply(state *s, enum action a, int64_t now)
{
	view_was was;
	char msg[512];

	if (a == ACTION_SNAPSHOT) {
		s->snap_wanted = 1;
		return;
	}
	view_save(s->v, &was);
	switch (view_apply(s->v, a, msg, sizeof(msg))) {
	case VIEW_CHANGED:
		if (rebuild_or_restore(s, &was) < 0)
			return;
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

/* The touch panel's motion since the last frame, applied as one change
 * of the view (one rebuild); a refusal is logged as a button's is, and
 * the view once when the gesture ends. */
static void apply_touch(state *s)
{
	struct touch_motion m;
	const struct {
		double steps;
		enum action up, down;
	} axes[3] = {
		{ 0, ACTION_HEIGHT_UP, ACTION_HEIGHT_DOWN },
		{ 0, ACTION_FARTHER, ACTION_NEARER },
		{ 0, ACTION_WIDER, ACTION_NARROWER },
	};
	double steps[3];
	view_was was;
	char msg[512];
	int changed = 0;

	if (!s->in->touch)
		return;
	touch_evdev_take(s->in->touch, &m);
	steps[0] = m.height;
	steps[1] = m.distance;
	steps[2] = m.fov;
	view_save(s->v, &was);
	for (int k = 0; k < 3; k++) {
		enum action a = steps[k] > 0 ? axes[k].up : axes[k].down;
		view_result r = view_move(s->v, a, steps[k] > 0 ? steps[k] : -steps[k],
					  msg, sizeof(msg));

		if (r == VIEW_CHANGED)
			changed = 1;
		else if (r == VIEW_REFUSED)
			log_line(s, msg);
	}
	if (changed && rebuild_or_restore(s, &was) == 0)
		s->touch_moved = 1;
	if (m.ended && s->touch_moved) {
		snprintf(msg, sizeof(msg), "touch: height %.3g m, distance %.3g m, "
			 "fov %.3g deg", s->v->cur.V, s->v->cur.H, s->v->cur.fov_deg);
		log_line(s, msg);
		s->touch_moved = 0;
	}
}

/* The pollfds of the inputs that are open, and where each sits. */
typedef struct input_fds {
	struct pollfd fds[MAX_FDS];
	size_t nb, n; /* buttons' fds first, then the keyboards' */
	int tty_at, ev_at, touch_at;
} input_fds;

/* Fills f; returns the time to wake at: deadline, or a repeat due
 * earlier. */
static int64_t input_fds_fill(const state *s, input_fds *f, int64_t deadline)
{
	loop_inputs *in = s->in;
	int64_t next = deadline;

	f->nb = f->n = 0;
	f->tty_at = f->ev_at = f->touch_at = -1;
	if (in->buttons) {
		f->nb = buttons_gpiod_fds(in->buttons, f->fds, BUTTONS_MAX);
		f->n = f->nb;
		if (buttons_gpiod_next_deadline(in->buttons) < next)
			next = buttons_gpiod_next_deadline(in->buttons);
	}
	if (in->tty) {
		f->tty_at = (int)f->n;
		f->fds[f->n].fd = keys_tty_fd(in->tty);
		f->fds[f->n++].events = POLLIN;
	}
	if (in->evdev) {
		f->ev_at = (int)f->n;
		f->fds[f->n].fd = keys_evdev_fd(in->evdev);
		f->fds[f->n++].events = POLLIN;
		if (keys_evdev_next_deadline(in->evdev) < next)
			next = keys_evdev_next_deadline(in->evdev);
	}
	if (in->touch) {
		f->touch_at = (int)f->n;
		f->fds[f->n].fd = touch_evdev_fd(in->touch);
		f->fds[f->n++].events = POLLIN;
		if (touch_evdev_next_deadline(in->touch) < next)
			next = touch_evdev_next_deadline(in->touch);
	}
	return next;
}

/* Reads what poll() found ready into q; an input that is gone is closed
 * (the buttons say so once) and the loop carries on without it. */
static void input_read(state *s, const input_fds *f, int64_t now,
		       struct actions_queue *q)
{
	loop_inputs *in = s->in;

	if (in->buttons) {
		if (buttons_gpiod_handle(in->buttons, f->fds, f->nb, now, q) < 0 &&
		    !s->buttons_lost) {
			err_set(s->err, sizeof(s->err),
				"buttons lost (%s): carrying on without them",
				strerror(errno));
			log_line(s, s->err);
			s->buttons_lost = 1;
		}
		buttons_gpiod_tick(in->buttons, now, q);
	}
	if (f->tty_at >= 0 && f->fds[f->tty_at].revents &&
	    keys_tty_handle(in->tty, f->fds[f->tty_at].revents, q) < 0) {
		keys_tty_close(in->tty);
		in->tty = NULL;
	}
	if (f->ev_at >= 0) {
		if (f->fds[f->ev_at].revents &&
		    keys_evdev_handle(in->evdev, f->fds[f->ev_at].revents, now,
				      q) < 0) {
			log_line(s, "keyboard lost: carrying on without it");
			keys_evdev_close(in->evdev);
			in->evdev = NULL;
		} else {
			keys_evdev_tick(in->evdev, now, q);
		}
	}
	if (f->touch_at >= 0) {
		if (f->fds[f->touch_at].revents &&
		    touch_evdev_handle(in->touch, f->fds[f->touch_at].revents,
				       now, q) < 0) {
			/* what it moved before it went stays */
			apply_touch(s);
			log_line(s, "touch panel lost: carrying on without it");
			touch_evdev_close(in->touch);
			in->touch = NULL;
		} else {
			touch_evdev_tick(in->touch, now, q);
		}
	}
}

/* Reads whatever input is ready, then waits until deadline (paced). */
static void wait_input(state *s, int64_t deadline, volatile sig_atomic_t *stop)
{
	for (;;) {
		input_fds f;
		int timeout = 0;
		int64_t now = now_ns(s);
		int64_t next = input_fds_fill(s, &f, deadline);
		struct actions_queue q;

		if (s->cfg->paced && next > now)
			/* rounded up: waking early would spin until the
			 * deadline */
			timeout = (int)((next - now + 999999) / 1000000);
		if (f.n)
			s->clk->poll(s->clk->ctx, f.fds, (nfds_t)f.n, timeout);
		else if (s->cfg->paced && next > now)
			sleep_until(s, next);
		now = now_ns(s);
		actions_queue_init(&q);
		input_read(s, &f, now, &q);
		for (enum action a; (a = actions_queue_pop(&q)) != ACTION_NONE;)
			apply(s, a, now);
		if (!s->cfg->paced || *stop || s->quit || now >= deadline)
			return;
		if (deadline - now < 1000000 && !f.n) {
			sleep_until(s, deadline);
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

static void print_stats(state *s, int64_t now)
{
	window *w = &s->w;
	double wall = (double)(now - w->start_wall) / 1e9;
	double cpu = (double)(cpu_ns() - w->start_cpu) / 1e9;
	const render_stats *rs = render_get_stats(s->rd);
	double med = 0, max = 0, gmed = 0, gmax = 0;

	if (w->n) {
		qsort(w->times, (size_t)w->n, sizeof(w->times[0]), cmp_i64);
		med = (double)w->times[w->n / 2] / 1e6;
		max = (double)w->times[w->n - 1] / 1e6;
	}
	if (w->ngaps) {
		qsort(w->gaps, (size_t)w->ngaps, sizeof(w->gaps[0]), cmp_i64);
		gmed = (double)w->gaps[w->ngaps / 2] / 1e6;
		gmax = (double)w->gaps[w->ngaps - 1] / 1e6;
	}
	fprintf(s->cfg->log,
		"stats: %.1f fps, %d frames (%d rendered), frame ms median %.2f "
		"max %.2f, shown every ms median %.2f max %.2f, cpu %.0f%%, "
		"dropped %lld; %s, %s x%d; fallbacks %llu\n",
		wall > 0 ? (double)w->n / wall : 0, w->n, w->rendered, med, max,
		gmed, gmax, wall > 0 ? 100 * cpu / wall : 0, (long long)w->dropped,
		display_describe(s->d), render_describe(s->rd),
		pool_threads(s->pl), (unsigned long long)rs->fallback);
	fflush(s->cfg->log);
	w->start_wall = now;
	w->start_cpu = cpu_ns();
	w->n = w->rendered = w->ngaps = 0;
	w->dropped = 0;
}

/* The render threads, the tables and the clocks: 0, or -1 with s->err
 * (the threads: with err). */
static int loop_start(state *s, char *err, size_t errlen)
{
	if (s->cfg->follow_sky && !display_can_follow(s->d))
		log_line(s, "--follow-sky: this display cannot follow its sky "
			    "(a DRM card: see README): the sky stays as found");
	s->following = s->cfg->follow_sky && display_can_follow(s->d);
	s->pl = pool_new(s->cfg->threads);
	if (!s->pl)
		return err_set(err, errlen, "cannot start render threads: %s",
			       strerror(errno));
	if (rebuild(s) < 0)
		return err_set(err, errlen, "%s", s->err);
	s->dirty[0] = s->dirty[1] = 0; /* the pages hold the pristine screen */
	s->res->rebuilds = 0;
	s->t0 = s->v->cur.time;
	s->period = (int64_t)((double)NS / s->cfg->fps);
	if (s->period < 1)
		s->period = 1;
	s->start = now_ns(s);
	s->wd_period = (int64_t)sdnotify_watchdog_usec() * 1000 / 2;
	s->wd_last = s->start;
	s->w.start_wall = s->start;
	s->w.start_cpu = cpu_ns();
	return 0;
}

/* Draws the water for scene time t into the back page and shows it:
 * 0, or -1 with s->err. */
static int draw(state *s, scene_time t)
{
	canvas *back = display_back(s->d);
	int slot = page_slot(s, back);
	int64_t now;

	if (s->dirty[slot]) {
		canvas_copy_rows(back->pixels, back->stride,
				 s->d->pristine->pixels, s->d->pristine->stride,
				 (size_t)back->width * canvas_bytes_pp(&back->fmt),
				 back->height);
		render_invalidate(s->rd);
		s->dirty[slot] = 0;
		s->stale[slot] = 0;
	}
	if (s->stale[slot]) {
		skywatch_copy(&s->watch, back, s->d->pristine);
		s->stale[slot] = 0;
	}
	render_set_time(s->rd, t);
	if (pool_frame(s->pl, s->rd, back) < 0)
		return err_set(s->err, sizeof(s->err), "out of memory");
	if (display_present(s->d) < 0)
		return err_set(s->err, sizeof(s->err),
			       "cannot show the frame: %s", strerror(errno));
	s->shown = back;
	now = clock_mono_ns();
	if (s->shown_at && s->w.ngaps < (int)(sizeof(s->w.gaps) /
					      sizeof(s->w.gaps[0])))
		s->w.gaps[s->w.ngaps++] = now - s->shown_at;
	s->shown_at = now;
	if (!s->notified) {
		/* the first frame is up: ready (a no-op outside a
		 * Type=notify service) */
		sdnotify_send("READY=1");
		s->notified = 1;
	}
	s->res->normals += render_get_stats(s->rd)->normals;
	s->res->shown = t;
	s->res->rendered++;
	s->w.rendered++;
	s->fresh++;
	return 0;
}

/*
 * --follow-sky, between two frames: one sampled check of one of the
 * display's canvases, in turn; when it finds the sky repainted, the
 * display takes the new sky (one full read, at most one per SKYWATCH_GAP
 * frames) and every page gets it before its next frame.
 */
static void follow(state *s)
{
	const display_ops *ops = s->d->ops;
	int64_t frame = s->res->frames;
	const canvas *seen;
	int k = s->seen_next, r;

	if (!s->following)
		return;
	if (s->settle_at && frame >= s->settle_at) {
		/* A program that paints the whole screen may have been
		 * writing the water rows still when the sky was taken: the
		 * water is drawn once more, whole. */
		s->settle_at = 0;
		render_invalidate(s->rd);
		s->fresh = 0;
	}
	if (!skywatch_due(&s->watch, frame))
		return;
	seen = ops->sky_seen(s->d, k);
	if (!seen) {
		k = 0;
		seen = ops->sky_seen(s->d, 0);
	}
	s->seen_next = k + 1 < SKYWATCH_SOURCES ? k + 1 : 0;
	/* A page still to be written from the pristine screen shows an old
	 * sky of ours, or another console's pixels: nothing to take. */
	for (int q = 0; seen && q < 2; q++)
		if (s->page[q] == seen->pixels && (s->stale[q] || s->dirty[q]))
			return;
	if (!seen || !skywatch_sample(&s->watch, k, seen, s->d->pristine))
		return;
	skywatch_taken(&s->watch, frame);
	s->res->sky_reads++;
	r = ops->take_sky(s->d, k, &s->watch);
	if (r < 0) {
		err_set(s->err, sizeof(s->err), "--follow-sky: cannot read "
			"the new sky: %s", strerror(errno));
		log_line(s, s->err);
	}
	if (r <= 0)
		return;
	if (render_set_sky(s->rd, s->d->pristine) < 0) {
		err_set(s->err, sizeof(s->err), "--follow-sky: the sky above "
			"the new sky's top edge stays the old one's: %s",
			strerror(errno));
		log_line(s, s->err);
	}
	s->stale[0] = s->stale[1] = 1;
	s->fresh = 0;
	s->settle_at = frame + SKYWATCH_GAP;
	s->res->skies++;
}

/* Frame k: drawn if its picture can differ from what the pages show,
 * counted either way, while the console is ours.  0, or -1 with s->err. */
static int frame(state *s)
{
	const loop_config *cfg = s->cfg;
	view *v = s->v;
	int repaint = 0, active = display_poll(s->d, &repaint);
	int64_t now = now_ns(s), elapsed, t1;
	int animated = v->cur.nwaves > 0 && !v->paused;

	if (repaint) {
		s->dirty[0] = s->dirty[1] = 1;
		s->fresh = 0;
	}
	/* An endless run shows real time; a bounded one (--frames N) shows
	 * frame k at t0 + k / fps, as --image does, so the two can be
	 * compared pixel for pixel. */
	if (cfg->paced && !cfg->frames)
		elapsed = (v->paused ? s->paused_at : now) - s->start -
			  s->paused_total;
	else
		elapsed = s->k * s->period;
	s->active = active;
	if (!active)
		return 0;
	t1 = now_ns(s);
	follow(s);
	/* an image run writes every frame, changed or not */
	if ((animated || s->fresh < s->d->pages || !cfg->paced) &&
	    draw(s, add_ns(s->t0, elapsed)) < 0)
		return -1;
	if (s->w.n < (int)(sizeof(s->w.times) / sizeof(s->w.times[0])))
		s->w.times[s->w.n++] = now_ns(s) - t1;
	s->res->frames++;
	return 0;
}

/* A snapshot asked for, of the page shown, once the last one is written:
 * only the copy is made here (snapshot.h). */
static void snap(state *s)
{
	volatile sig_atomic_t *req = s->cfg->snapshot_request;

	if (!s->snap_wanted && !(req && *req))
		return;
	/* switched away, the pages may show another console: later */
	if (!s->cfg->snapshot || !s->shown || !s->active ||
	    !snapshot_idle(s->cfg->snapshot))
		return;
	snapshot_take(s->cfg->snapshot, s->shown, time(NULL));
	s->snap_wanted = 0;
	if (req)
		*req = 0;
}

/* The next deadline; one already past is skipped (dropped, counted)
 * rather than queued.  *now: the time it was decided at. */
static int64_t pace(state *s, int64_t *now)
{
	int64_t deadline;

	s->k++;
	deadline = s->start + s->k * s->period;
	*now = now_ns(s);
	if (s->cfg->paced && *now > deadline) {
		int64_t missed = (*now - deadline) / s->period;

		s->k += missed;
		s->res->dropped += missed;
		s->w.dropped += missed;
		deadline = s->start + s->k * s->period;
	}
	return deadline;
}

/* Once a second the --stats line; once a watchdog period the ping. */
static void report(state *s, int64_t now)
{
	if (s->cfg->stats && now - s->w.start_wall >= NS)
		print_stats(s, now);
	if (s->wd_period && now - s->wd_last >= s->wd_period) {
		/* the loop is alive, whether or not it drew */
		sdnotify_send("WATCHDOG=1");
		s->wd_last = now;
	}
}

int loop_run(display *d, view *v, const loop_config *cfg, loop_inputs *in,
	     volatile sig_atomic_t *stop, loop_result *res, char *err,
	     size_t errlen)
{
	state s;
	int rc = -1;

	memset(&s, 0, sizeof(s));
	memset(res, 0, sizeof(*res));
	s.d = d;
	s.v = v;
	s.cfg = cfg;
	s.clk = cfg->clock ? cfg->clock : &real_clock;
	s.in = in;
	s.res = res;
	if (loop_start(&s, err, errlen) < 0)
		goto free_render;
	while (!*stop && !s.quit && (cfg->frames == 0 || res->frames < cfg->frames)) {
		int64_t now, deadline;

		apply_touch(&s);
		if (frame(&s) < 0) {
			err_set(err, errlen, "%s", s.err);
			goto free_render;
		}
		snap(&s);
		deadline = pace(&s, &now);
		report(&s, now);
		if (cfg->frames && res->frames >= cfg->frames)
			break;
		wait_input(&s, deadline, stop);
	}
	if (cfg->stats && s.w.n)
		print_stats(&s, now_ns(&s));
	rc = 0;
free_render:
	skywatch_fini(&s.watch);
	render_free(s.rd);
	pool_free(s.pl);
	return rc;
}
