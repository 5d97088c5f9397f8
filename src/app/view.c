/*
 * view.c - actions on the viewpoint, validated before they are applied.
 */
#include "app/view.h"
#include "base/pi.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void view_steps_default(view_steps *s)
{
	s->height = 1.05;
	s->distance = 1.05;
	s->fov = 2;
	s->waves = 1.25;
}

int view_init(view *v, const scene *sc, const view_steps *steps, int W,
	      int S, int sky_end, char *err, size_t errlen)
{
	memset(v, 0, sizeof(*v));
	v->base = *sc;
	scene_choose_eye(&v->base, W, S, sky_end, v->note, sizeof(v->note));
	v->cur = v->base;
	v->steps = *steps;
	v->W = W;
	v->S = S;
	v->sky_end = sky_end;
	v->refused = ACTION_NONE;
	return scene_geom_init(&v->g, &v->base, W, S, sky_end, err, errlen);
}

/* Heights and distances a step may reach: at most what a scene file
 * accepts (scene_set: 1e7 m), at least a millimetre.  Measured: held
 * height-down or farther stays a valid geometry down to V = 5e-323 m or up
 * to H = 1.7e308 m, but the tables cannot be built below V of about 1e-13
 * m (render_new fails), so the lake would stop following the buttons.  A
 * start outside the range may still step back into it. */
#define VIEW_MIN_M 1e-3
#define VIEW_MAX_M 1e7

static int leaves_range(double next, double cur)
{
	return (next < VIEW_MIN_M && next < cur) || (next > VIEW_MAX_M && next > cur);
}

static void scale_waves(scene *sc, double f)
{
	for (int k = 0; k < sc->nwaves; k++)
		sc->waves[k].amplitude *= f;
}

/* The steepest wave's slope A K, and the largest amplitude. */
static double max_slope(const scene *sc, double *max_amp)
{
	double m = 0;

	*max_amp = 0;
	for (int k = 0; k < sc->nwaves; k++) {
		double ak = sc->waves[k].amplitude * 2 * PI /
			    sc->waves[k].length;

		if (ak > m)
			m = ak;
		if (sc->waves[k].amplitude > *max_amp)
			*max_amp = sc->waves[k].amplitude;
	}
	return m;
}

/* Waves steeper than this (45 degrees) are no longer water; waves whose
 * every amplitude is below VIEW_MIN_WAVE_M move no sample on any screen
 * and would take as many 'rougher' steps to come back. */
#define VIEW_MAX_SLOPE 1.0
#define VIEW_MIN_WAVE_M 1e-5

/* Why next, one step a from v->cur, goes past a limit; "" if it does not.
 * A reset may land anywhere a start may. */
static void at_limit(const view *v, const scene *next, enum action a,
		     char *why, size_t whylen)
{
	why[0] = '\0';
	if (a == ACTION_ROUGHER || a == ACTION_CALMER) {
		double amp, slope = max_slope(next, &amp);

		if (a == ACTION_ROUGHER && (slope > VIEW_MAX_SLOPE || amp > 100))
			snprintf(why, whylen,
				 "waves at their limit (slope %.2f)", slope);
		else if (a == ACTION_CALMER && amp < VIEW_MIN_WAVE_M)
			snprintf(why, whylen, "waves at their limit (%g m)",
				 VIEW_MIN_WAVE_M);
	}
	if (why[0] || a == ACTION_RESET)
		return;
	if (leaves_range(next->V, v->cur.V))
		snprintf(why, whylen, "height at its limit (%g .. %g m)",
			 VIEW_MIN_M, VIEW_MAX_M);
	else if (leaves_range(next->H, v->cur.H))
		snprintf(why, whylen, "distance at its limit (%g .. %g m)",
			 VIEW_MIN_M, VIEW_MAX_M);
}

/* x times f to the n, by dividing for n < 0: one step is x * f or x / f
 * exactly. */
static double times_power(double x, double f, double n)
{
	return n < 0 ? x / pow(f, -n) : x * pow(f, n);
}

/* The scene n steps from the base, at the time shown now. */
static scene stepped(const view *v, const double n[VIEW_AXES])
{
	scene sc = v->base;

	sc.time = v->cur.time;
	sc.V = times_power(sc.V, v->steps.height, n[VIEW_HEIGHT]);
	sc.H = times_power(sc.H, v->steps.distance, n[VIEW_DISTANCE]);
	sc.fov_deg += n[VIEW_FOV] * v->steps.fov;
	if (n[VIEW_WAVES])
		scale_waves(&sc, pow(v->steps.waves, n[VIEW_WAVES]));
	return sc;
}

/* The axis an action steps and which way; 0 for an action that steps
 * none. */
static int step_of(enum action a, int *axis)
{
	static const struct {
		enum action a;
		int axis, dir;
	} map[] = {
		{ ACTION_HEIGHT_UP, VIEW_HEIGHT, 1 },
		{ ACTION_HEIGHT_DOWN, VIEW_HEIGHT, -1 },
		{ ACTION_FARTHER, VIEW_DISTANCE, 1 },
		{ ACTION_NEARER, VIEW_DISTANCE, -1 },
		{ ACTION_WIDER, VIEW_FOV, 1 },
		{ ACTION_NARROWER, VIEW_FOV, -1 },
		{ ACTION_ROUGHER, VIEW_WAVES, 1 },
		{ ACTION_CALMER, VIEW_WAVES, -1 },
	};

	for (size_t k = 0; k < sizeof(map) / sizeof(map[0]); k++)
		if (map[k].a == a) {
			*axis = map[k].axis;
			return map[k].dir;
		}
	return 0;
}

/* Shows the scene n steps from the base, if it is within the limits and
 * valid on this screen; a is what asked for it (for the messages). */
static view_result try_steps(view *v, enum action a,
			     const double n[VIEW_AXES], char *msg,
			     size_t msglen)
{
	scene next = stepped(v, n);
	scene_geom g;
	char why[256];

	at_limit(v, &next, a, why, sizeof(why));
	if (why[0] || scene_geom_init(&g, &next, v->W, v->S, v->sky_end, why,
				      sizeof(why)) < 0) {
		if (v->refused != a)
			snprintf(msg, msglen, "%s refused: %s", actions_name(a), why);
		v->refused = a;
		return VIEW_REFUSED;
	}
	v->refused = ACTION_NONE;
	memcpy(v->n, n, sizeof(v->n));
	v->cur = next;
	v->g = g;
	snprintf(msg, msglen, "%s: height %.3g m, distance %.3g m, fov %.3g deg",
		 actions_name(a), next.V, next.H, next.fov_deg);
	return VIEW_CHANGED;
}

view_result view_move(view *v, enum action a, double steps, char *msg,
		      size_t msglen)
{
	double n[VIEW_AXES];
	int axis = 0, dir = step_of(a, &axis);

	if (msglen)
		msg[0] = '\0';
	if (!dir || !(steps > 0))
		return VIEW_SAME;
	if (axis == VIEW_WAVES && !v->cur.nwaves) {
		/* calm water has nothing to scale: no rebuild */
		if (v->refused != a)
			snprintf(msg, msglen, "%s: the water has no waves",
				 actions_name(a));
		v->refused = a;
		return VIEW_REFUSED;
	}
	memcpy(n, v->n, sizeof(n));
	n[axis] += dir * steps;
	return try_steps(v, a, n, msg, msglen);
}

view_result view_apply(view *v, enum action a, char *msg, size_t msglen)
{
	double n[VIEW_AXES];

	if (msglen)
		msg[0] = '\0';
	switch (a) {
	case ACTION_HEIGHT_UP:
	case ACTION_HEIGHT_DOWN:
	case ACTION_NEARER:
	case ACTION_FARTHER:
	case ACTION_WIDER:
	case ACTION_NARROWER:
	case ACTION_CALMER:
	case ACTION_ROUGHER:
		return view_move(v, a, 1, msg, msglen);
	case ACTION_PAUSE:
		v->paused = !v->paused;
		snprintf(msg, msglen, "%s", v->paused ? "paused" : "resumed");
		return VIEW_PAUSE;
	case ACTION_RESET:
		memset(n, 0, sizeof(n));
		return try_steps(v, a, n, msg, msglen);
	case ACTION_QUIT:
		return VIEW_QUIT;
	default:
		return VIEW_SAME;
	}
}
