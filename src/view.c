/*
 * view.c - actions on the viewpoint, validated before they are applied.
 */
#include "view.h"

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
	v->cur = *sc;
	v->steps = *steps;
	v->W = W;
	v->S = S;
	v->sky_end = sky_end;
	v->refused = ACTION_NONE;
	return scene_geom_init(&v->g, sc, W, S, sky_end, err, errlen);
}

static void scale_waves(scene *sc, double f)
{
	for (int k = 0; k < sc->nwaves; k++)
		sc->waves[k].amplitude *= f;
}

view_result view_apply(view *v, enum action a, char *msg, size_t msglen)
{
	scene next = v->cur;
	scene_geom g;
	char why[256];

	if (msglen)
		msg[0] = '\0';
	switch (a) {
	case ACTION_HEIGHT_UP:
		next.V *= v->steps.height;
		break;
	case ACTION_HEIGHT_DOWN:
		next.V /= v->steps.height;
		break;
	case ACTION_NEARER:
		next.H /= v->steps.distance;
		break;
	case ACTION_FARTHER:
		next.H *= v->steps.distance;
		break;
	case ACTION_WIDER:
		next.fov_deg += v->steps.fov;
		break;
	case ACTION_NARROWER:
		next.fov_deg -= v->steps.fov;
		break;
	case ACTION_CALMER:
		scale_waves(&next, 1 / v->steps.waves);
		break;
	case ACTION_ROUGHER:
		scale_waves(&next, v->steps.waves);
		break;
	case ACTION_PAUSE:
		v->paused = !v->paused;
		snprintf(msg, msglen, "%s", v->paused ? "paused" : "resumed");
		return VIEW_PAUSE;
	case ACTION_RESET:
		next = v->base;
		next.time = v->cur.time;
		break;
	case ACTION_QUIT:
		return VIEW_QUIT;
	default:
		return VIEW_SAME;
	}
	if (scene_geom_init(&g, &next, v->W, v->S, v->sky_end, why,
			    sizeof(why)) < 0 ||
	    (a == ACTION_ROUGHER && next.nwaves &&
	     next.waves[0].amplitude > 100)) {
		if (v->refused != a)
			snprintf(msg, msglen, "%s refused: %s", actions_name(a),
				 a == ACTION_ROUGHER ? "waves at their limit" : why);
		v->refused = a;
		return VIEW_REFUSED;
	}
	v->refused = ACTION_NONE;
	v->cur = next;
	v->g = g;
	snprintf(msg, msglen, "%s: height %.3g m, distance %.3g m, fov %.3g deg",
		 actions_name(a), next.V, next.H, next.fov_deg);
	return VIEW_CHANGED;
}
