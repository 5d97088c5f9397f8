/*
 * test_view.c - the viewpoint actions held to their limits.
 *
 * What a kiosk visitor can do by leaning on one button: every action of
 * view.h repeated until it is refused (or for a long hold when it never
 * is), on odd and ordinary screens, both projections.  Measured: every
 * state reached is a valid scene whose geometry is the one stored; each
 * applied step is exactly one step (bit-exact: k steps from the start are
 * the start times the step to the k, as the host computes it when it
 * checks a screendump, whatever steps came between); a refused step changes
 * nothing and is said once per run of refusals, and again after another
 * step succeeded; the way back works; reset restores the start; and the
 * renderers build and draw the extreme states with every water pixel
 * taken from the sky.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"
#include "base/pi.h"
#include "render/render.h"
#include "test.h"
#include "testutil.h"
#include "app/view.h"

/* Longest hold tried: at 10 repeats a second, more than half an hour. */
#define HOLD_MAX 20000
/* Refusals in a row after which the limit is taken as reached. */
#define REFUSED_RUN 40

struct screen_case {
	int W, S, sky_end; /* sky_end -1: shore at the centre row */
};

static const struct screen_case screens[] = {
	{ 23, 17, -1 },
	{ 7, 9, 6 },
	{ 320, 200, 120 },
};

static const char *const scene_calm[] = { "waves=none", NULL };
static const char *const scene_breeze[] = { "preset=breeze", NULL };
static const char *const scene_sphere[] = { "projection=sphere", "preset=choppy",
					    "fov=120", NULL };
static const char *const *const scenes[] = { scene_calm, scene_breeze, scene_sphere };

static const enum action moving[] = {
	ACTION_HEIGHT_UP, ACTION_HEIGHT_DOWN, ACTION_NEARER, ACTION_FARTHER,
	ACTION_WIDER, ACTION_NARROWER, ACTION_CALMER, ACTION_ROUGHER,
};

static enum action opposite(enum action a)
{
	switch (a) {
	case ACTION_HEIGHT_UP: return ACTION_HEIGHT_DOWN;
	case ACTION_HEIGHT_DOWN: return ACTION_HEIGHT_UP;
	case ACTION_NEARER: return ACTION_FARTHER;
	case ACTION_FARTHER: return ACTION_NEARER;
	case ACTION_WIDER: return ACTION_NARROWER;
	case ACTION_NARROWER: return ACTION_WIDER;
	case ACTION_CALMER: return ACTION_ROUGHER;
	case ACTION_ROUGHER: return ACTION_CALMER;
	default: return ACTION_NONE;
	}
}

/* Field by field: struct copies need not copy padding, so no memcmp. */
static int scene_same(const scene *a, const scene *b)
{
	if (a->H != b->H || a->V != b->V || a->fov_deg != b->fov_deg ||
	    a->projection != b->projection || a->shore_mode != b->shore_mode ||
	    a->shore_row != b->shore_row || a->sky_distance != b->sky_distance ||
	    a->nwaves != b->nwaves || a->refl != b->refl ||
	    a->reflectance != b->reflectance || a->time.sec != b->time.sec ||
	    a->time.nsec != b->time.nsec)
		return 0;
	for (int k = 0; k < a->nwaves; k++)
		if (a->waves[k].amplitude != b->waves[k].amplitude ||
		    a->waves[k].length != b->waves[k].length ||
		    a->waves[k].direction != b->waves[k].direction ||
		    a->waves[k].phase != b->waves[k].phase)
			return 0;
	return 1;
}

/* x times f to the k (divided by f to the -k for k < 0). */
static double power_step(double x, double f, int k)
{
	return k < 0 ? x / pow(f, -k) : x * pow(f, k);
}

/* v's scene with one step of a applied, computed here independently: the
 * start with each axis at its count of steps (n), a's one more. */
static scene stepped(const view *v, enum action a, const int n[VIEW_AXES])
{
	const view_steps *st = &v->steps;
	scene s = v->cur;

	switch (a) {
	case ACTION_HEIGHT_UP:
	case ACTION_HEIGHT_DOWN:
		s.V = power_step(v->base.V, st->height,
				 n[VIEW_HEIGHT] + (a == ACTION_HEIGHT_UP ? 1 : -1));
		break;
	case ACTION_NEARER:
	case ACTION_FARTHER:
		s.H = power_step(v->base.H, st->distance,
				 n[VIEW_DISTANCE] + (a == ACTION_FARTHER ? 1 : -1));
		break;
	case ACTION_WIDER:
	case ACTION_NARROWER:
		s.fov_deg = v->base.fov_deg +
			    (n[VIEW_FOV] + (a == ACTION_WIDER ? 1 : -1)) * st->fov;
		break;
	case ACTION_CALMER:
	case ACTION_ROUGHER:
		for (int k = 0; k < s.nwaves; k++)
			s.waves[k].amplitude =
				v->base.waves[k].amplitude *
				pow(st->waves, n[VIEW_WAVES] + (a == ACTION_ROUGHER ? 1 : -1));
		break;
	default: break;
	}
	return s;
}

/* The axis a steps and which way (0: none). */
static int axis_of(enum action a, int *axis)
{
	switch (a) {
	case ACTION_HEIGHT_UP: *axis = VIEW_HEIGHT; return 1;
	case ACTION_HEIGHT_DOWN: *axis = VIEW_HEIGHT; return -1;
	case ACTION_FARTHER: *axis = VIEW_DISTANCE; return 1;
	case ACTION_NEARER: *axis = VIEW_DISTANCE; return -1;
	case ACTION_WIDER: *axis = VIEW_FOV; return 1;
	case ACTION_NARROWER: *axis = VIEW_FOV; return -1;
	case ACTION_ROUGHER: *axis = VIEW_WAVES; return 1;
	case ACTION_CALMER: *axis = VIEW_WAVES; return -1;
	default: return 0;
	}
}

static int starts_with(const char *s, const char *p)
{
	return !strncmp(s, p, strlen(p));
}

/* The geometry view.c keeps is the one the scene gives on this screen. */
static int geom_matches(const view *v)
{
	scene_geom g;
	char err[256];

	if (scene_geom_init(&g, &v->cur, v->W, v->S, v->sky_end, err, sizeof(err)) < 0)
		return 0;
	return g.F == v->g.F && g.Y == v->g.Y && g.shore_row == v->g.shore_row &&
	       g.fov == v->g.fov && g.V == v->g.V && g.H == v->g.H;
}

struct hold_result {
	int applied, refused, messages, bad_step, bad_refusal, bad_message, invalid;
	int first_refused; /* step index, -1 if never */
};

/* Holds a for up to HOLD_MAX steps, checking each one. */
static struct hold_result hold(view *v, enum action a, const char *tag)
{
	struct hold_result r;
	char msg[512], want[64];
	int run = 0, counts[VIEW_AXES], axis = 0, dir = axis_of(a, &axis);

	/* the counts as the hold starts; from then on kept here */
	for (int x = 0; x < VIEW_AXES; x++)
		counts[x] = (int)v->n[x];
	memset(&r, 0, sizeof(r));
	r.first_refused = -1;
	for (int k = 0; k < HOLD_MAX && run < REFUSED_RUN; k++) {
		scene before = v->cur, next = stepped(v, a, counts);
		enum action was_refused = v->refused;
		view_result res = view_apply(v, a, msg, sizeof(msg));

		if (res == VIEW_CHANGED) {
			run = 0;
			r.applied++;
			counts[axis] += dir;
			snprintf(want, sizeof(want), "%s: height ", actions_name(a));
			if (!scene_same(&v->cur, &next) && !r.bad_step++)
				test_fail(__FILE__, __LINE__, "%s: step %d of %s is not one step",
					  tag, k, actions_name(a));
			if (!starts_with(msg, want) && !r.bad_message++)
				test_fail(__FILE__, __LINE__, "%s: step %d: message '%s'", tag,
					  k, msg);
			if (!geom_matches(v) && !r.invalid++)
				test_fail(__FILE__, __LINE__, "%s: step %d of %s: invalid or "
					  "stale geometry (V %g H %g fov %g)", tag, k,
					  actions_name(a), v->cur.V, v->cur.H, v->cur.fov_deg);
		} else if (res == VIEW_REFUSED) {
			run++;
			r.refused++;
			if (r.first_refused < 0)
				r.first_refused = k;
			snprintf(want, sizeof(want), "%s refused: ", actions_name(a));
			if (msg[0])
				r.messages++;
			/* said when the run starts, silent after */
			if ((was_refused == a ? msg[0] != '\0' : !starts_with(msg, want)) &&
			    !r.bad_message++)
				test_fail(__FILE__, __LINE__, "%s: refusal %d of %s: message '%s'",
					  tag, r.refused, actions_name(a), msg);
			if ((!scene_same(&v->cur, &before) || !geom_matches(v)) &&
			    !r.bad_refusal++)
				test_fail(__FILE__, __LINE__, "%s: a refused %s changed the view",
					  tag, actions_name(a));
		} else {
			test_fail(__FILE__, __LINE__, "%s: %s gave result %d", tag,
				  actions_name(a), (int)res);
			break;
		}
	}
	return r;
}

/* Both table engines build the state and draw it; every water pixel
 * holds the sky pixel its sample names, inside the saved sky. */
static void check_renders(const view *v, const char *tag)
{
	static const render_engine engines[] = { RENDER_ENGINE_FIXED, RENDER_ENGINE_FLOAT };
	canvas_format f;
	char err[256];

	canvas_format_by_name("xrgb8888", &f);
	for (size_t e = 0; e < ARRAY_LEN(engines); e++) {
		memfb *screen = memfb_new(v->W, v->S, &f, 8);
		int32_t *map = malloc(sizeof(*map) * (size_t)v->W * (size_t)v->S);
		render *rd = NULL;
		int bad = 0, water = 0;

		if (!screen || !map) {
			CHECK(!"out of memory");
			goto next;
		}
		tu_coord_fill(&screen->cv);
		rd = render_new(engines[e], &v->cur, &v->g, &screen->cv, err, sizeof(err));
		if (!rd) {
			test_fail(__FILE__, __LINE__, "%s, %s: render_new: %s (V %g H %g "
				  "fov %g)", tag, render_engine_name(engines[e]), err,
				  v->cur.V, v->cur.H, v->cur.fov_deg);
			goto next;
		}
		render_set_time(rd, (scene_time){ 3, 250000000 });
		render_frame(rd, &screen->cv);
		if (render_samples(rd, map) < 0) {
			test_fail(__FILE__, __LINE__, "%s: render_samples failed", tag);
			goto next;
		}
		for (int j = 0; j < v->S; j++)
			for (int i = 0; i < v->W; i++) {
				int32_t s = map[(size_t)j * (size_t)v->W + (size_t)i];
				int si, sj;

				if (s < 0)
					continue;
				water++;
				/* The float engine's frame and sample map may round
				 * a sample a pixel apart (measured at fov 170): only
				 * the fixed engine's must agree exactly.  The saved
				 * sky's virtual rows (docs/model.md §5.8) are no
				 * coordinates: the frame is held to the saved sky. */
				si = s % v->W;
				sj = s / v->W;
				if (sj >= render_sky(rd)->height ||
				    (engines[e] == RENDER_ENGINE_FIXED &&
				     canvas_get_native(&screen->cv, i, j) !=
					     canvas_get_native(render_sky(rd), si, sj)))
					bad++;
			}
		CHECKF(bad == 0, "%s, %s: %d of %d water pixels not from their sample "
		       "in the sky (V %g H %g fov %g)", tag, render_engine_name(engines[e]),
		       bad, water, v->cur.V, v->cur.H, v->cur.fov_deg);
	next:
		render_free(rd);
		free(map);
		memfb_free(screen);
	}
}

TEST(actions_limits_held_buttons_keep_the_view_valid)
{
	view_steps st;

	view_steps_default(&st);
	for (size_t sc_i = 0; sc_i < ARRAY_LEN(scenes); sc_i++)
		for (size_t s_i = 0; s_i < ARRAY_LEN(screens); s_i++)
			for (size_t a_i = 0; a_i < ARRAY_LEN(moving); a_i++) {
				const struct screen_case *s = &screens[s_i];
				enum action a = moving[a_i], back = opposite(a);
				char tag[128], err[256], msg[512];
				struct hold_result r;
				scene sc;
				view v;

				snprintf(tag, sizeof(tag), "scene %zu, %dx%d sky_end %d, %s",
					 sc_i, s->W, s->S, s->sky_end, actions_name(a));
				tu_scene(&sc, scenes[sc_i]);
				sc.time = (scene_time){ 7, 5 };
				if (view_init(&v, &sc, &st, s->W, s->S, s->sky_end, err,
					      sizeof(err)) < 0) {
					test_fail(__FILE__, __LINE__, "%s: view_init: %s", tag, err);
					continue;
				}
				if ((a == ACTION_CALMER || a == ACTION_ROUGHER) &&
				    !sc.nwaves) {
					/* calm water: nothing to scale, said once,
					 * nothing rebuilt */
					CHECKF(view_apply(&v, a, msg, sizeof(msg)) ==
							       VIEW_REFUSED &&
						       strstr(msg, "no waves"),
					       "%s: '%s'", tag, msg);
					CHECKF(view_apply(&v, a, msg, sizeof(msg)) ==
							       VIEW_REFUSED &&
						       !msg[0],
					       "%s: said twice", tag);
					continue;
				}
				r = hold(&v, a, tag);
				CHECKF(r.applied > 0, "%s: not even one step", tag);
				CHECKF(r.refused == 0 || r.messages == 1,
				       "%s: %d refusals said %d times", tag, r.refused, r.messages);
				check_renders(&v, tag);
				if (r.refused) {
					/* The way back from the limit, then the same limit
					 * again: refused and said again. */
					CHECKF(view_apply(&v, back, msg, sizeof(msg)) == VIEW_CHANGED,
					       "%s: cannot step back (%s)", tag, msg);
					CHECKF(view_apply(&v, a, msg, sizeof(msg)) == VIEW_CHANGED,
					       "%s: the step back was not undone (%s)", tag, msg);
					CHECKF(view_apply(&v, a, msg, sizeof(msg)) == VIEW_REFUSED &&
					       msg[0] != '\0',
					       "%s: the limit moved or was not said again ('%s')",
					       tag, msg);
				}
				/* reset: the start-up viewpoint, the clock kept */
				v.cur.time = (scene_time){ 99, 1 };
				CHECKF(view_apply(&v, ACTION_RESET, msg, sizeof(msg)) ==
					       VIEW_CHANGED, "%s: reset (%s)", tag, msg);
				sc.time = (scene_time){ 99, 1 };
				CHECKF(scene_same(&v.cur, &sc) && geom_matches(&v) &&
				       v.refused == ACTION_NONE, "%s: reset did not restore", tag);
			}
}

/* The documented limits are where they are: fov 1 .. 170 with any step,
 * waves refused past a slope of 1, and a step exactly onto a limit
 * is allowed. */
TEST(actions_limits_documented_bounds)
{
	static const struct {
		double fov0, step;
		enum action a;
		double last; /* the fov of the last applied step */
	} cases[] = {
		{ 60, 2, ACTION_WIDER, 170 },    { 60, 2, ACTION_NARROWER, 2 },
		{ 60, 10, ACTION_WIDER, 170 },   { 60, 10, ACTION_NARROWER, 10 },
		{ 61, 20, ACTION_NARROWER, 1 },  { 150, 20, ACTION_WIDER, 170 },
		{ 60, 7, ACTION_WIDER, 165 },    { 60, 7, ACTION_NARROWER, 4 },
		{ 60, 0.5, ACTION_WIDER, 170 },
	};
	char err[256], msg[512];

	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		view_steps st;
		scene sc;
		view v;
		int n = 0;

		view_steps_default(&st);
		st.fov = cases[i].step;
		scene_defaults(&sc);
		sc.fov_deg = cases[i].fov0;
		/* the shore at the centre row: only the fov bounds apply */
		REQUIRE(view_init(&v, &sc, &st, 320, 200, -1, err, sizeof(err)) == 0);
		while (view_apply(&v, cases[i].a, msg, sizeof(msg)) == VIEW_CHANGED && n < 1000)
			n++;
		CHECKF(v.cur.fov_deg == cases[i].last && strstr(msg, "refused") &&
		       strstr(msg, "170"),
		       "case %zu: fov %g by %g stops at %g, want %g ('%s')", i, cases[i].fov0,
		       cases[i].step, v.cur.fov_deg, cases[i].last, msg);
	}

	/* rougher: the steepest wave's slope A K stays <= 1 (45 degrees) */
	{
		view_steps st;
		scene sc;
		view v;
		int n = 0;

		view_steps_default(&st);
		tu_scene(&sc, scene_breeze);
		REQUIRE(sc.nwaves > 0);
		REQUIRE(view_init(&v, &sc, &st, 320, 200, -1, err, sizeof(err)) == 0);
		while (view_apply(&v, ACTION_ROUGHER, msg, sizeof(msg)) == VIEW_CHANGED &&
		       n < 1000)
			n++;
		{
			double m = 0;

			for (int k = 0; k < v.cur.nwaves; k++) {
				double ak = v.cur.waves[k].amplitude * 2 *
					    PI /
					    v.cur.waves[k].length;

				m = ak > m ? ak : m;
			}
			CHECKF(m <= 1 && m * st.waves > 1 &&
				       starts_with(msg,
						   "rougher refused: waves at their limit"),
			       "rougher stops at slope %g ('%s')", m, msg);
		}
	}
}

/* Height and distance stay within 1 mm .. 1e7 m whatever the geometry
 * would allow; a start outside may step back in, and reset returns to it. */
TEST(actions_limits_height_and_distance_range)
{
	static const struct {
		const char *start; /* a scene key=value */
		enum action a;
		const char *why;   /* NULL: the geometry refuses first */
		double lo, hi;     /* where the last applied step must be */
	} cases[] = {
		{ "height=1.6", ACTION_HEIGHT_DOWN, "height at its limit", 1e-3, 1.05e-3 },
		{ "height=1.6", ACTION_HEIGHT_UP, NULL, 1.6, 1e7 },
		{ "distance=30", ACTION_FARTHER, NULL, 30, 1e7 },
		{ "distance=30", ACTION_NEARER, NULL, 1e-3, 30 },
		{ "height=2e-5", ACTION_HEIGHT_DOWN, "height at its limit", 2e-5, 2e-5 },
		{ "distance=9e6", ACTION_FARTHER, "distance at its limit",
		  9e6 * 1.1025, 9e6 * 1.1025 },
	};
	char err[256], msg[512];

	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		const char *const kv[] = { "waves=none", cases[i].start, NULL };
		view_steps st;
		scene sc;
		view v;
		double x;
		int n = 0;
		view_result r;

		view_steps_default(&st);
		tu_scene(&sc, kv);
		/* shore at the centre row: the geometry allows the widest range */
		REQUIRE(view_init(&v, &sc, &st, 320, 200, -1, err, sizeof(err)) == 0);
		while ((r = view_apply(&v, cases[i].a, msg, sizeof(msg))) == VIEW_CHANGED &&
		       n < HOLD_MAX)
			n++;
		x = cases[i].a == ACTION_HEIGHT_UP || cases[i].a == ACTION_HEIGHT_DOWN
			    ? v.cur.V : v.cur.H;
		CHECKF(r == VIEW_REFUSED && x >= cases[i].lo && x <= cases[i].hi &&
		       (!cases[i].why || strstr(msg, cases[i].why)),
		       "case %zu: %s held from %s: stops at %g after %d steps ('%s')", i,
		       actions_name(cases[i].a), cases[i].start, x, n, msg);
	}

	/* Below the range at the start: down refused, up allowed, reset back
	 * to the start even though it is outside. */
	{
		const char *const kv[] = { "waves=none", "height=2e-5", NULL };
		view_steps st;
		scene sc;
		view v;

		view_steps_default(&st);
		tu_scene(&sc, kv);
		REQUIRE(view_init(&v, &sc, &st, 320, 200, -1, err, sizeof(err)) == 0);
		CHECK(view_apply(&v, ACTION_HEIGHT_DOWN, msg, sizeof(msg)) == VIEW_REFUSED);
		CHECK(view_apply(&v, ACTION_HEIGHT_UP, msg, sizeof(msg)) == VIEW_CHANGED &&
		      v.cur.V == 2e-5 * 1.05);
		CHECK(view_apply(&v, ACTION_RESET, msg, sizeof(msg)) == VIEW_CHANGED &&
		      v.cur.V == 2e-5);
	}
}

/* Configured steps are used as given, k steps are the start times the
 * step to the k, and the log line shows the new viewpoint (%.3g). */
TEST(actions_limits_configured_steps)
{
	view_steps st = { .height = 1.5, .distance = 1.25, .fov = 7, .waves = 2 };
	char err[256], msg[512];
	double V, H;
	scene sc;
	view v;

	tu_scene(&sc, scene_breeze);
	REQUIRE(view_init(&v, &sc, &st, 320, 200, 120, err, sizeof(err)) == 0);
	for (int k = 0; k < 3; k++) {
		CHECK(view_apply(&v, ACTION_HEIGHT_UP, msg, sizeof(msg)) == VIEW_CHANGED);
		V = sc.V * pow(1.5, k + 1);
		CHECKF(v.cur.V == V, "height step %d: %.17g, want %.17g", k, v.cur.V, V);
	}
	CHECKF(!strcmp(msg, "height-up: height 5.4 m, distance 30 m, fov 60 deg"),
	       "'%s'", msg);
	H = sc.H;
	CHECK(view_apply(&v, ACTION_NEARER, msg, sizeof(msg)) == VIEW_CHANGED);
	H /= 1.25;
	CHECK(v.cur.H == H);
	CHECK(view_apply(&v, ACTION_WIDER, msg, sizeof(msg)) == VIEW_CHANGED &&
	      v.cur.fov_deg == 67);
	CHECKF(!strcmp(msg, "wider: height 5.4 m, distance 24 m, fov 67 deg"), "'%s'", msg);
	CHECK(view_apply(&v, ACTION_ROUGHER, msg, sizeof(msg)) == VIEW_CHANGED);
	for (int k = 0; k < sc.nwaves; k++)
		CHECK(v.cur.waves[k].amplitude == sc.waves[k].amplitude * 2);
	/* actions that are not steps leave the scene alone */
	{
		scene before = v.cur;

		CHECK(view_apply(&v, ACTION_PAUSE, msg, sizeof(msg)) == VIEW_PAUSE);
		CHECK(view_apply(&v, ACTION_NONE, msg, sizeof(msg)) == VIEW_SAME);
		CHECK(view_apply(&v, ACTION_QUIT, msg, sizeof(msg)) == VIEW_QUIT);
		CHECK(scene_same(&v.cur, &before));
	}
}

/* Two limits alternating: each refusal run is said once, and switching to
 * another refused action says the new one. */
TEST(actions_limits_refusals_said_once_per_run)
{
	view_steps st;
	char err[256], msg[512];
	int said = 0;
	scene sc;
	view v;

	view_steps_default(&st);
	st.fov = 55;
	scene_defaults(&sc);
	sc.fov_deg = 170;
	REQUIRE(view_init(&v, &sc, &st, 320, 200, -1, err, sizeof(err)) == 0);
	for (int k = 0; k < 5; k++) {
		CHECK(view_apply(&v, ACTION_WIDER, msg, sizeof(msg)) == VIEW_REFUSED);
		said += msg[0] != '\0';
	}
	CHECK(said == 1);
	tu_scene(&sc, scene_breeze);
	sc.fov_deg = 170;
	for (int k = 0; k < sc.nwaves; k++)
		sc.waves[k].amplitude = 90;
	REQUIRE(view_init(&v, &sc, &st, 320, 200, -1, err, sizeof(err)) == 0);
	said = 0;
	for (int k = 0; k < 6; k++) {
		/* wider, rougher, wider, ...: a different refusal each time */
		enum action a = k % 2 ? ACTION_ROUGHER : ACTION_WIDER;

		CHECK(view_apply(&v, a, msg, sizeof(msg)) == VIEW_REFUSED);
		CHECKF(starts_with(msg, actions_name(a)), "k %d: '%s'", k, msg);
		said += msg[0] != '\0';
	}
	CHECK(said == 6);
}

/* Steps up and down in any order end where their net steps from a fresh
 * start do, bit for bit: a viewpoint that has been walked about for a
 * year carries no rounding of every step taken. */
TEST(actions_limits_net_steps_not_the_path)
{
	static const enum action up[VIEW_AXES] = { ACTION_HEIGHT_UP, ACTION_FARTHER,
						   ACTION_WIDER, ACTION_ROUGHER };
	static const enum action down[VIEW_AXES] = { ACTION_HEIGHT_DOWN, ACTION_NEARER,
						     ACTION_NARROWER, ACTION_CALMER };
	char err[256], msg[512];
	int net[VIEW_AXES] = { 0 };
	uint32_t r = 12345;
	view_steps st;
	scene sc;
	view v, fresh;

	view_steps_default(&st);
	tu_scene(&sc, scene_breeze);
	REQUIRE(view_init(&v, &sc, &st, 320, 200, 120, err, sizeof(err)) == 0);
	REQUIRE(view_init(&fresh, &sc, &st, 320, 200, 120, err, sizeof(err)) == 0);
	for (int k = 0; k < 4000; k++) {
		int axis, dir;

		r = r * 1103515245u + 12345u;
		axis = (int)(r >> 16) % VIEW_AXES;
		dir = (r >> 28) & 1 ? 1 : -1;
		/* a walk that stays near the start, away from the limits */
		if (net[axis] * dir >= 3)
			dir = -dir;
		if (view_apply(&v, dir > 0 ? up[axis] : down[axis], msg,
			       sizeof(msg)) == VIEW_CHANGED)
			net[axis] += dir;
	}
	for (int axis = 0; axis < VIEW_AXES; axis++)
		for (int k = 0; k < abs(net[axis]); k++)
			CHECK(view_apply(&fresh, net[axis] > 0 ? up[axis] : down[axis],
					 msg, sizeof(msg)) == VIEW_CHANGED);
	CHECKF(scene_same(&v.cur, &fresh.cur),
	       "after 4000 steps (net %d %d %d %d): V %.17g H %.17g amplitude "
	       "%.17g; fresh: V %.17g H %.17g amplitude %.17g", net[0], net[1],
	       net[2], net[3], v.cur.V, v.cur.H, v.cur.waves[0].amplitude,
	       fresh.cur.V, fresh.cur.H, fresh.cur.waves[0].amplitude);
}
