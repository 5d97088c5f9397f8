/*
 * view.h - the viewpoint as the user moves it: actions applied to a scene.
 *
 * The scene from the scene file and command line, with the eye view_init
 * chose if it chose one, is the reset target.
 * Every step is tried on a copy and applied only if the copy is a valid
 * scene on this screen (scene_geom_init) with the height and distance
 * within 1 mm .. 1e7 m, so a held button can never push the view into an
 * impossible one; a refused step is reported once until some other step
 * succeeds.  The view keeps how many steps each axis is from the reset
 * target and computes the scene from those counts, so that any presses
 * with the same net steps, over a year or a second, give the same scene,
 * bit for bit, rather than one off by the rounding of every step.
 */
#ifndef VIEW_H
#define VIEW_H

#include <stddef.h>

#include "input/actions.h"
#include "scene/scene.h"

typedef struct view_steps {
	double height;   /* factor per step, > 1 (default 1.05) */
	double distance; /* factor per step, > 1 (default 1.05) */
	double fov;      /* degrees per step (default 2) */
	double waves;    /* amplitude factor per step, > 1 (default 1.25) */
} view_steps;

void view_steps_default(view_steps *s);

enum { VIEW_HEIGHT, VIEW_DISTANCE, VIEW_FOV, VIEW_WAVES, VIEW_AXES };

typedef struct view {
	scene base;    /* reset target */
	scene cur;     /* what is shown: base, n[] steps away */
	double n[VIEW_AXES]; /* steps up (or down, < 0) from base, per axis:
			      * whole for the buttons, any for a touch panel */
	scene_geom g;  /* cur on this screen */
	view_steps steps;
	int W, S, sky_end;
	int paused;
	enum action refused; /* last refused action, reported once */
	char note[256];      /* how view_init chose the eye, or "" */
} view;

/*
 * Fits the scene to the screen: the eye is the scene's, or the one
 * scene_choose_eye picks when the height was not given (note says so).
 * 0, or -1 with a message if the base scene is invalid on this screen.
 */
int view_init(view *v, const scene *sc, const view_steps *steps, int W,
	      int S, int sky_end, char *err, size_t errlen);

typedef enum view_result {
	VIEW_SAME,     /* nothing to redo */
	VIEW_CHANGED,  /* the scene changed: rebuild the renderer */
	VIEW_PAUSE,    /* pause toggled (v->paused) */
	VIEW_REFUSED,  /* refused: msg says why (first time only) */
	VIEW_QUIT
} view_result;

/* Applies one action; msg (may be empty) is a line for the log. */
view_result view_apply(view *v, enum action a, char *msg, size_t msglen);

/* The same for a part of a step or several: `steps` (> 0) of a stepping
 * action's (height-up .. rougher) at once, for a touch panel's drag; the
 * same limits and the same refusal, reported once.  VIEW_SAME for any
 * other action or steps <= 0. */
view_result view_move(view *v, enum action a, double steps, char *msg,
		      size_t msglen);

#endif
