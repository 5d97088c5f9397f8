/*
 * scene.c - scene parameters, their validation, and the shared geometry.
 *
 * Everything here is double precision and runs when a scene is set up or
 * the viewpoint changes, never per pixel per frame.
 */
#include "scene/scene.h"
#include "base/err.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/pi.h"
#include "scene/presets.h"

void scene_defaults(scene *sc)
{
	/* Eye 1.6 m above the water, aimed at a point 30 m ahead: a person
	 * on a bank, on a calm day. */
	memset(sc, 0, sizeof(*sc));
	sc->H = 30.0;
	sc->V = 1.6;
	sc->fov_deg = 60.0;
	sc->projection = SCENE_RECTILINEAR;
	sc->shore_mode = SCENE_SHORE_DEFAULT;
	sc->above = SCENE_ABOVE_EXTEND;
	scene_preset_apply(sc, 0);
	sc->refl = SCENE_REFL_NONE;
	sc->reflectance = 1.0;
	sc->water_colour = 0x10303a;
}

/* A whole number from lo to hi. */
static int parse_whole(const char *s, int lo, int hi, int *out)
{
	double v;

	if (setting_parse_double(s, &v) < 0 || !(v >= lo && v <= hi) ||
	    v != floor(v))
		return -1;
	*out = (int)v;
	return 0;
}

/* Decimal seconds (e.g. "1e9", "12.5") as whole seconds and nanoseconds. */
static int parse_time(const char *s, scene_time *t)
{
	double v, whole;

	if (setting_parse_double(s, &v) < 0 || fabs(v) > 9.0e15)
		return -1;
	whole = floor(v);
	t->sec = (int64_t)whole;
	t->nsec = (int32_t)floor((v - whole) * 1e9 + 0.5);
	if (t->nsec >= 1000000000) {
		t->sec++;
		t->nsec -= 1000000000;
	}
	return 0;
}

#define WAVE_WANT "AMPLITUDE,LENGTH,DIRECTION[,PHASE]: m, m, degrees, degrees"

/* Direction and phase: any angle a user means is within a million degrees
 * either way; beyond, degrees to radians and the phase tables would
 * overflow.  They are kept modulo 360 (exact: fmod). */
#define WAVE_MAX_DEG 1e6 /* the message says it */

/* Reads A,L,DIR[,PH] (no field empty): 0, or -1 with the reason in why. */
static int parse_wave(const char *value, scene_wave *w, char *why,
		      size_t whylen)
{
	double v[4] = { 0, 0, 0, 0 };
	char field[256];
	size_t len;
	int n = 0;

	if (strlen(value) >= sizeof(field))
		return err_set(why, whylen, "too long");
	for (;; value += len + 1) {
		len = strcspn(value, ",");
		if (n == 4)
			return -1;
		memcpy(field, value, len);
		field[len] = '\0';
		if (!field[strspn(field, " \t")])
			return err_set(why, whylen, "field %d is empty: %s",
				       n + 1, WAVE_WANT);
		if (setting_parse_double(field, &v[n++]) < 0)
			return -1;
		if (!value[len])
			break;
	}
	if (n < 3)
		return -1;
	if (v[0] < 0 || v[0] > 100)
		return err_set(why, whylen, "amplitude must be 0 .. 100 m");
	if (v[1] <= 0 || v[1] > 1e6)
		return err_set(why, whylen,
			       "wavelength must be > 0 and at most 1e6 m");
	if (v[1] < 1e-5)
		return err_set(why, whylen,
			       "wavelength must be > 0 and at least 1e-5 m "
			       "(ripples shorter than that are not water "
			       "waves)");
	if (fabs(v[2]) > WAVE_MAX_DEG || fabs(v[3]) > WAVE_MAX_DEG)
		return err_set(why, whylen,
			       "direction and phase must be within 1e6 "
			       "degrees either way");
	w->amplitude = v[0];
	w->length = v[1];
	w->direction = fmod(v[2], 360);
	w->phase = fmod(v[3], 360);
	return 0;
}

static int parse_colour(const char *s, canvas_rgb *out)
{
	char *end;
	unsigned long v;

	if (*s == '#')
		s++;
	if (strlen(s) != 6)
		return -1;
	for (const char *p = s; *p; p++)
		if (!isxdigit((unsigned char)*p))
			return -1;
	v = strtoul(s, &end, 16);
	*out = (canvas_rgb)v;
	return 0;
}

/* ---- the scene's settings: one setter per key, then the table ---- */

static int set_distance(void *obj, const setting_value *v, char *why,
			size_t whylen)
{
	(void)why, (void)whylen;
	if (!(v->num > 0))
		return -1;
	((scene *)obj)->H = v->num;
	return 0;
}

static int set_height(void *obj, const setting_value *v, char *why,
		      size_t whylen)
{
	(void)why, (void)whylen;
	if (!(v->num > 0))
		return -1;
	((scene *)obj)->V = v->num;
	((scene *)obj)->given |= SCENE_GIVEN_HEIGHT;
	return 0;
}

static int set_fov(void *obj, const setting_value *v, char *why,
		   size_t whylen)
{
	(void)why, (void)whylen;
	((scene *)obj)->fov_deg = v->num;
	return 0;
}

static const char *const projections[] = { "rectilinear", "sphere", NULL };

static int set_projection(void *obj, const setting_value *v, char *why,
			  size_t whylen)
{
	(void)why, (void)whylen;
	((scene *)obj)->projection =
		v->word ? SCENE_SPHERE : SCENE_RECTILINEAR;
	return 0;
}

/* In the order of scene_above. */
static const char *const above_rules[] = { "clamp", "extend", "mirror", NULL };

static int set_above(void *obj, const setting_value *v, char *why,
		     size_t whylen)
{
	(void)why, (void)whylen;
	((scene *)obj)->above = (scene_above)v->word;
	return 0;
}

static int set_shore(void *obj, const setting_value *v, char *why,
		     size_t whylen)
{
	scene *sc = obj;
	int r;

	(void)why, (void)whylen;
	if (!strcmp(v->text, "auto")) {
		sc->shore_mode = SCENE_SHORE_AUTO;
		return 0;
	}
	if (parse_whole(v->text, 0, 1000000, &r) < 0)
		return -1;
	sc->shore_mode = SCENE_SHORE_ROW;
	sc->shore_row = r;
	return 0;
}

static int set_sky_distance(void *obj, const setting_value *v, char *why,
			    size_t whylen)
{
	scene *sc = obj;

	(void)why, (void)whylen;
	sc->shore_mode = SCENE_SHORE_DISTANCE;
	sc->sky_distance = v->num;
	return 0;
}

static int set_wave(void *obj, const setting_value *v, char *why,
		    size_t whylen)
{
	scene *sc = obj;
	scene_wave w;

	if (parse_wave(v->text, &w, why, whylen) < 0)
		return -1;
	if (sc->nwaves == SCENE_MAX_WAVES)
		return err_set(why, whylen, "at most %d waves",
			       SCENE_MAX_WAVES);
	sc->waves[sc->nwaves++] = w;
	return 0;
}

static void clear_waves(void *obj)
{
	((scene *)obj)->nwaves = 0;
}

static const char *const no_waves[] = { "none", NULL };

static int set_waves(void *obj, const setting_value *v, char *why,
		     size_t whylen)
{
	(void)v, (void)why, (void)whylen;
	clear_waves(obj);
	return 0;
}

static int set_preset(void *obj, const setting_value *v, char *why,
		      size_t whylen)
{
	(void)why, (void)whylen;
	scene_preset_apply(obj, v->word);
	return 0;
}

static int set_time(void *obj, const setting_value *v, char *why,
		    size_t whylen)
{
	(void)why, (void)whylen;
	return parse_time(v->text, &((scene *)obj)->time);
}

static int set_reflectance(void *obj, const setting_value *v, char *why,
			   size_t whylen)
{
	scene *sc = obj;
	double r;

	(void)why, (void)whylen;
	if (!strcmp(v->text, "fresnel")) {
		sc->refl = SCENE_REFL_FRESNEL;
	} else if (!strcmp(v->text, "none")) {
		sc->refl = SCENE_REFL_NONE;
	} else {
		if (setting_parse_double(v->text, &r) < 0 || r < 0 || r > 1)
			return -1;
		sc->refl = SCENE_REFL_CONST;
		sc->reflectance = r;
	}
	sc->given |= SCENE_GIVEN_REFLECTANCE;
	return 0;
}

static int set_water_colour(void *obj, const setting_value *v, char *why,
			    size_t whylen)
{
	scene *sc = obj;

	(void)why, (void)whylen;
	if (parse_colour(v->text, &sc->water_colour) < 0)
		return -1;
	/* A colour alone asks for a tint: the physical one.  Whether an
	 * explicit reflectance came before or comes after, it wins. */
	if (!(sc->given & SCENE_GIVEN_REFLECTANCE))
		sc->refl = SCENE_REFL_FRESNEL;
	return 0;
}

#define WATER_COLOUR(name, hidden)                                          \
	{ name, SETTING_PARSED, 0, 0, NULL, "RRGGBB, hex", set_water_colour, \
	  NULL, hidden, 0, "RRGGBB",                                         \
	  "the water's own colour, blended by (1 - R)\n"                     \
	  "(default 10303a)" }

const setting scene_settings[] = {
	{ "distance", SETTING_NUMBER, 0, 1e7, NULL,
	  "metres, > 0 and at most 1e7", set_distance, NULL, 0, 0, "H",
	  "horizontal distance of the eye from the point\n"
	  "it looks at, m (default 30)" },
	{ "height", SETTING_NUMBER, 0, 1e7, NULL,
	  "metres, > 0 and at most 1e7", set_height, NULL, 0, 0, "V",
	  "eye height above the water, m (default 1.6,\n"
	  "or higher if the shore needs it)" },
	{ "fov", SETTING_NUMBER, 1, 170, NULL, NULL, set_fov, NULL, 0, 0,
	  "DEG", "horizontal field of view, 1 .. 170 (default 60)" },
	{ "projection", SETTING_WORD, 0, 0, projections,
	  "rectilinear or sphere", set_projection, NULL, 0, 0, "P",
	  "rectilinear (default, a photograph) or sphere" },
	{ "shore", SETTING_PARSED, 0, 0, NULL, "a row number or auto",
	  set_shore, NULL, 0, 0, "ROW|auto",
	  "first water row of the centre column; auto\n"
	  "finds where a blank area at the bottom starts\n"
	  "(default: auto if the bottom rows are blank,\n"
	  "else the centre row)" },
	{ "sky-distance", SETTING_NUMBER, -1e9, 1e9, NULL,
	  "metres, -1e9 .. 1e9", set_sky_distance, NULL, 0, 0, "Y",
	  "the sky plane y = Y, m (instead of --shore)" },
	{ "above", SETTING_WORD, 0, 0, above_rules, "clamp, extend or mirror",
	  set_above, NULL, 0, 0, "RULE",
	  "what the water shows of the sky above the\n"
	  "picture's top edge: extend (default, its\n"
	  "colours continued), mirror, or clamp (the\n"
	  "top row)" },
	{ "wave", SETTING_PARSED, 0, 0, NULL, WAVE_WANT, set_wave,
	  clear_waves, 0, 0, "A,L,DIR[,PH]",
	  "a wave: amplitude m, wavelength m, direction\n"
	  "and phase in degrees (repeat for more; the\n"
	  "first replaces the default waves)" },
	{ "waves", SETTING_WORD, 0, 0, no_waves, "only 'none': calm water",
	  set_waves, NULL, 0, 0, "none", "calm water (no waves at all)" },
	{ "preset", SETTING_WORD, 0, 0, scene_preset_names,
	  "calm, breeze or choppy", set_preset, NULL, 0, 0, "NAME",
	  "calm (default), breeze or choppy waves" },
	{ "time", SETTING_PARSED, 0, 0, NULL, "seconds, |t| <= 9e15",
	  set_time, NULL, 0, 0, "T", "the moment to render, s (default 0)" },
	{ "reflectance", SETTING_PARSED, 0, 0, NULL,
	  "0 .. 1, fresnel or none", set_reflectance, NULL, 0, 0, "R",
	  "0 .. 1, fresnel, or none (default none: the\n"
	  "water shows the sky's own colour; fresnel\n"
	  "when only --water-colour is given)" },
	WATER_COLOUR("water-colour", 0),
	WATER_COLOUR("water-color", SETTING_HIDDEN),
};

const size_t scene_nsettings = sizeof(scene_settings) / sizeof(scene_settings[0]);

int scene_set(scene *sc, const char *key, const char *value, char *err,
	      size_t errlen)
{
	const setting *s = setting_find(scene_settings, scene_nsettings, key);

	if (!s)
		return 1;
	return setting_apply(s, sc, value, NULL, err, errlen);
}

static double dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void scene_pixel_dir(const scene_geom *g, double u, double w, double d[3])
{
	double a, b, c;

	if (g->projection == SCENE_RECTILINEAR) {
		/* rho = F tan(theta): d = F f + u r + w up. */
		a = g->F;
		b = u;
		c = w;
	} else {
		/* rho = F theta: unit d at angle theta from f, at phi about f
		 * with (sin phi, cos phi) = (u, w) / rho. */
		double rho = sqrt(u * u + w * w), th = rho / g->F;

		a = cos(th);
		b = rho > 0 ? sin(th) * u / rho : 0;
		c = rho > 0 ? sin(th) * w / rho : 0;
	}
	for (int k = 0; k < 3; k++)
		d[k] = a * g->f[k] + c * g->up[k];
	d[0] += b; /* r = (1, 0, 0) */
}

int scene_project(const scene_geom *g, const double v[3], double *u,
		  double *w)
{
	double vf = dot3(v, g->f), vr = v[0], vu = dot3(v, g->up);

	if (g->projection == SCENE_RECTILINEAR) {
		if (vf <= 0)
			return -1;
		*u = g->F * vr / vf;
		*w = g->F * vu / vf;
	} else {
		double e = sqrt(vr * vr + vu * vu);
		double rho = g->F * atan2(e, vf);

		*u = e > 0 ? rho * vr / e : 0;
		*w = e > 0 ? rho * vu / e : 0;
	}
	return 0;
}

int scene_water_dir(const scene_geom *g, const double d[3], double r[3])
{
	double k, ry;

	if (!(d[2] < 0))
		return 0;
	k = g->V / -d[2];
	ry = -g->H + k * d[1];
	if (!(ry < g->Y))
		return 0;
	if (r) {
		r[0] = k * d[0];
		r[1] = ry;
		r[2] = 0;
	}
	return 1;
}

int scene_water_point(const scene_geom *g, double u, double w, double r[3])
{
	double d[3];

	scene_pixel_dir(g, u, w, d);
	return scene_water_dir(g, d, r);
}

static int is_water(const scene_geom *g, int i, int j)
{
	double u = i + 0.5 - g->W / 2.0, w = g->S / 2.0 - (j + 0.5);

	return scene_water_point(g, u, w, NULL);
}

/*
 * The sphere's first water row, by a scan that never steps over water.
 * A pixel is water when both d_z and (Y + H) d_z + V d_y, the latter
 * divided by the length of (0, V, Y + H), are negative (docs/model.md
 * §5): two linear functions of the unit direction d, each changing by at
 * most 1/F from one row to the next, since d moves by at most 1/F radians
 * a pixel in the equidistant projection.  So from a row where the larger
 * of the two is v > 0, the next floor(v F) - 1 rows are sky.  Down a
 * column of a wide sphere view, water can be a band with sky below it
 * (directions past straight down turn up behind the eye), so a bisection
 * would be wrong there; this scan takes a few steps per column.
 */
static int sphere_first_water_row(const scene_geom *g, int i)
{
	double u = i + 0.5 - g->W / 2.0;
	double n = sqrt((g->Y + g->H) * (g->Y + g->H) + g->V * g->V);

	for (int j = 0; j < g->S;) {
		double d[3], v, w = g->S / 2.0 - (j + 0.5);

		if (is_water(g, i, j))
			return j;
		scene_pixel_dir(g, u, w, d);
		v = fmax(d[2], ((g->Y + g->H) * d[2] + g->V * d[1]) / n);
		j += v * g->F >= 2 ? (int)fmin(v * g->F, g->S) : 1;
	}
	return g->S;
}

int scene_first_water_row(const scene_geom *g, int i)
{
	int lo = 0, hi = g->S;

	if (g->projection == SCENE_SPHERE)
		return sphere_first_water_row(g, i);
	/* Down a column of a rectilinear view the line of sight moves along
	 * a straight line of the image plane, so water is one run at the
	 * bottom: bisect for its first row. */
	while (lo < hi) {
		int mid = lo + (hi - lo) / 2;

		if (is_water(g, i, mid))
			hi = mid;
		else
			lo = mid + 1;
	}
	return lo;
}

int scene_find_sky_end(const canvas *c)
{
	uint32_t colour;
	int row;

	if (c->width < 1 || c->height < 1)
		return -1;
	colour = canvas_get_native(c, 0, c->height - 1);
	for (row = c->height - 1; row >= 0; row--) {
		int x;

		for (x = 0; x < c->width; x++)
			if (canvas_get_native(c, x, row) != colour)
				break;
		if (x < c->width)
			break;
	}
	if (row == c->height - 1 || row < 0)
		return -1;
	return row + 1;
}

static double shore_theta(const scene_geom *g, int R)
{
	double ws = g->S / 2.0 - R;

	return g->projection == SCENE_RECTILINEAR ? atan(ws / g->F) : ws / g->F;
}

/* The scene's own conditions, before any screen: 0, or -1 with a message. */
static int check_scene(const scene *sc, char *err, size_t errlen)
{
	if (!(sc->H > 0) || !isfinite(sc->H))
		return err_set(err, errlen, "distance H must be > 0 (got %g)",
			    sc->H);
	if (!(sc->V > 0) || !isfinite(sc->V))
		return err_set(err, errlen, "height V must be > 0 (got %g)",
			    sc->V);
	if (!(sc->fov_deg >= 1 && sc->fov_deg <= 170))
		return err_set(err, errlen,
			    "fov must be 1 .. 170 degrees (got %g)",
			    sc->fov_deg);
	for (int k = 0; k < sc->nwaves; k++)
		if (!(sc->waves[k].length > 0) ||
		    !(sc->waves[k].amplitude >= 0))
			return err_set(err, errlen,
				    "wave %d: wavelength must be > 0 and "
				    "amplitude >= 0",
				    k + 1);
	if (sc->refl == SCENE_REFL_CONST &&
	    !(sc->reflectance >= 0 && sc->reflectance <= 1))
		return err_set(err, errlen, "reflectance must be 0 .. 1");
	return 0;
}

/* The camera: the frame f, up and the focal length F. */
static void set_camera(scene_geom *g, const scene *sc, int W, int S)
{
	double half;

	g->W = W;
	g->S = S;
	g->projection = sc->projection;
	g->H = sc->H;
	g->V = sc->V;
	g->L = sqrt(sc->H * sc->H + sc->V * sc->V);
	g->fov = sc->fov_deg * PI / 180.0;
	half = g->fov / 2;
	g->F = sc->projection == SCENE_RECTILINEAR ? (W / 2.0) / tan(half)
						   : (W / 2.0) / half;
	g->f[0] = 0;
	g->f[1] = sc->H / g->L;
	g->f[2] = -sc->V / g->L;
	g->up[0] = 0;
	g->up[1] = sc->V / g->L;
	g->up[2] = sc->H / g->L;
}

/* Y given: the shore row follows, and must leave sky and water. */
static int shore_from_distance(scene_geom *g, const scene *sc, char *err,
			       size_t errlen)
{
	if (!(sc->sky_distance > -sc->H))
		return err_set(err, errlen,
			    "sky distance Y = %g m must be > -H = %g m "
			    "(the sky must be in front of the eye)",
			    sc->sky_distance, -sc->H);
	g->Y = sc->sky_distance;
	g->shore_row = scene_first_water_row(g, g->W / 2);
	if (g->shore_row == 0)
		return err_set(err, errlen,
			    "sky distance Y = %g m puts the shore above "
			    "the top of the screen: no sky to reflect",
			    g->Y);
	if (g->shore_row >= g->S)
		return err_set(err, errlen,
			    "sky distance Y = %g m puts the shore below "
			    "the bottom of the screen: no water",
			    g->Y);
	return 0;
}

/* The shore row: given, found on the screen, or the centre row. */
static int pick_shore_row(const scene *sc, int S, int sky_end, int *R,
			  char *err, size_t errlen)
{
	if (sc->shore_mode == SCENE_SHORE_ROW)
		*R = sc->shore_row;
	else if (sky_end >= 1)
		*R = sky_end;
	else if (sc->shore_mode == SCENE_SHORE_AUTO)
		return err_set(err, errlen,
			    "shore auto: the screen has no blank area "
			    "at the bottom (give --shore ROW)");
	else
		*R = S / 2;
	if (*R < 1 || *R > S - 1)
		return err_set(err, errlen,
			    "shore row %d is outside the screen (rows "
			    "1 .. %d of %d leave sky above and water "
			    "below)",
			    *R, S - 1, S);
	return 0;
}

/* A shore row: Y follows, if the row is below the water's vanishing line. */
static int shore_from_row(scene_geom *g, const scene *sc, int sky_end,
			  char *err, size_t errlen)
{
	double pitch = atan(sc->V / sc->H), beta;
	int R = 0, S = g->S;

	if (pick_shore_row(sc, S, sky_end, &R, err, errlen) < 0)
		return -1;
	beta = pitch - shore_theta(g, R); /* the shore's angle below the horizon */
	if (!(beta > 0))
		return err_set(err, errlen,
			    "shore row %d is at or above the vanishing "
			    "line of the water (row %.1f for this view):"
			    " no finite sky distance",
			    R,
			    S / 2.0 - (g->projection == SCENE_RECTILINEAR
					       ? g->F * tan(pitch)
					       : g->F * pitch));
	if (!(beta < PI / 2))
		return err_set(err, errlen,
			    "shore row %d is below the point straight "
			    "under the eye",
			    R);
	g->Y = sc->V / tan(beta) - sc->H;
	if (!isfinite(g->Y) || g->Y > 1e12)
		return err_set(err, errlen,
			    "shore row %d is too close to the vanishing "
			    "line: the sky would be %g m away",
			    R, g->Y);
	g->shore_row = R;
	return 0;
}

/*
 * The sky plane stands in front of the eye (docs/model.md §1.5) by a gap
 * the arithmetic resolves.  Where a line of sight meets the water,
 * y = -H + (V / -d_z) d_y carries the rounding of H (2e-16 H); a sky plane
 * within a few of those of the eye, as a height of 1e-13 m gives, puts
 * pixels of one row on either side of the shore at random, and Y = -H
 * itself (a height of 1e-30 m) is no sky in front at all.  A gap of 1e-9 H
 * leaves the rounding seven orders of magnitude below it.
 */
static int check_sky_gap(const scene_geom *g, char *err, size_t errlen)
{
	if (g->Y + g->H > SCENE_MIN_SKY_GAP * g->H)
		return 0;
	return err_set(err, errlen,
		    "the sky plane y = %.17g m is too close to the eye's "
		    "y = %g m to compute (at least %g H in front): raise "
		    "the height or move the shore down",
		    g->Y, -g->H, SCENE_MIN_SKY_GAP);
}

int scene_geom_init(scene_geom *g, const scene *sc, int W, int S,
		    int sky_end, char *err, size_t errlen)
{
	memset(g, 0, sizeof(*g));
	if (W < 1 || S < 2)
		return err_set(err, errlen,
			    "screen %dx%d is too small (at least 1x2)", W, S);
	if (check_scene(sc, err, errlen) < 0)
		return -1;
	set_camera(g, sc, W, S);
	if ((sc->shore_mode == SCENE_SHORE_DISTANCE
		     ? shore_from_distance(g, sc, err, errlen)
		     : shore_from_row(g, sc, sky_end, err, errlen)) < 0)
		return -1;
	return check_sky_gap(g, err, errlen);
}

/* x rounded up to three significant figures, exactly as "%.3g" prints
 * it: a user who gives the height the note names gets this very scene. */
static double up_to_3_figures(double x)
{
	double step = pow(10, floor(log10(x)) - 2);
	char buf[32];

	snprintf(buf, sizeof(buf), "%.3g", ceil(x / step) * step);
	return setting_parse_double(buf, &x) < 0 ? HUGE_VAL : x;
}

int scene_choose_eye(scene *sc, int W, int S, int sky_end, char *note,
		     size_t notelen)
{
	scene next = *sc;
	scene_geom g;
	char err[256];
	double wv, pitch;
	int R;

	if ((sc->given & SCENE_GIVEN_HEIGHT) ||
	    sc->shore_mode == SCENE_SHORE_DISTANCE ||
	    scene_geom_init(&g, sc, W, S, sky_end, err, sizeof(err)) == 0 ||
	    W < 1 || S < 2 || check_scene(sc, err, sizeof(err)) < 0 ||
	    pick_shore_row(sc, S, sky_end, &R, err, sizeof(err)) < 0)
		return 0;
	set_camera(&g, sc, W, S);
	/* The vanishing line's w: the shore line's, plus the margin. */
	wv = S / 2.0 - R + fmax(1.0, SCENE_HORIZON_MARGIN * S);
	pitch = sc->projection == SCENE_RECTILINEAR ? atan(wv / g.F)
						    : wv / g.F;
	/* Only a shore too high for this eye is helped by a higher one. */
	if (!(pitch > atan(sc->V / sc->H)) || !(pitch < PI / 2))
		return 0;
	next.V = up_to_3_figures(sc->H * tan(pitch));
	if (!(next.V <= 1e7) ||
	    scene_geom_init(&g, &next, W, S, sky_end, err, sizeof(err)) < 0)
		return 0;
	snprintf(note, notelen,
		 "height %g m cannot show a shore at row %d on this %dx%d "
		 "screen; using height %g m",
		 sc->V, R, W, S, next.V);
	sc->V = next.V;
	return 1;
}

void scene_wave_derive(const scene_wave *w, scene_wave_k *k)
{
	double a = w->direction * PI / 180.0, freq, whole, frac;

	k->K = 2 * PI / w->length;
	k->omega = sqrt(SCENE_G * k->K);
	k->cos_a = cos(a);
	k->sin_a = sin(a);
	k->c = w->phase * PI / 180.0;
	freq = k->omega / (2 * PI);
	whole = floor(freq);
	frac = ldexp(freq - whole, 64);
	k->freq_int = whole < 1e18 ? (uint64_t)whole : (uint64_t)1e18;
	k->freq_frac = frac >= 18446744073709551615.0 ? UINT64_MAX
						       : (uint64_t)frac;
}

uint32_t scene_wave_time_phase(const scene_wave_k *k, scene_time t)
{
	/* Whole seconds: frac(f * sec) = frac(freq_frac * sec / 2^64), exact
	 * in wrapping 64-bit arithmetic (the integer part of f adds whole
	 * turns).  The fraction of a second adds under 1e3 turns, where a
	 * double keeps ~1e-13 turns. */
	uint64_t p = k->freq_frac * (uint64_t)t.sec;
	double freq = (double)k->freq_int + ldexp((double)k->freq_frac, -64);
	double x = freq * ((double)t.nsec * 1e-9);

	p += (uint64_t)ldexp(x - floor(x), 64);
	return (uint32_t)(p >> 32);
}
