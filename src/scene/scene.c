/*
 * scene.c - scene parameters, their validation, and the shared geometry.
 *
 * Everything here is double precision and runs when a scene is set up or
 * the viewpoint changes, never per pixel per frame.
 */
#include "scene/scene.h"
#include "base/err.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/pi.h"

/*
 * Wave presets: a few directions and wavelengths so that the pattern does
 * not look ruled, with slopes (A K) that grow by about 3x from one preset to
 * the next.  On a calm day the far shore's mirror image stays whole and
 * only trembles; in a breeze it breaks up near the shore; choppy water
 * scatters the sky.
 */
typedef struct preset {
	const char *name;
	int n;
	scene_wave w[4];
} preset;

static const preset presets[] = {
	{ "calm", 4,
	  { { 0.0008, 1.90, 82, 0 },
	    { 0.0004, 0.85, 118, 40 },
	    { 0.00015, 0.37, 58, 200 },
	    { 0.00006, 0.15, 100, 90 } } },
	{ "breeze", 4,
	  { { 0.0030, 2.10, 80, 0 },
	    { 0.0016, 1.10, 112, 40 },
	    { 0.0006, 0.50, 60, 200 },
	    { 0.00025, 0.21, 95, 120 } } },
	{ "choppy", 4,
	  { { 0.012, 3.00, 75, 0 },
	    { 0.006, 1.40, 105, 40 },
	    { 0.0025, 0.60, 55, 200 },
	    { 0.0010, 0.25, 90, 120 } } },
};

static const preset *find_preset(const char *name)
{
	for (size_t k = 0; k < sizeof(presets) / sizeof(presets[0]); k++)
		if (!strcmp(presets[k].name, name))
			return &presets[k];
	return NULL;
}

static void apply_preset(scene *sc, const preset *p)
{
	sc->nwaves = p->n;
	memcpy(sc->waves, p->w, (size_t)p->n * sizeof(p->w[0]));
}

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
	apply_preset(sc, &presets[0]);
	sc->refl = SCENE_REFL_NONE;
	sc->reflectance = 1.0;
	sc->water_colour = 0x10303a;
}

/* A finite number and nothing after it. */
static int parse_double(const char *s, double *out)
{
	char *end;
	double v;

	while (isspace((unsigned char)*s))
		s++;
	if (!*s)
		return -1;
	errno = 0;
	v = strtod(s, &end);
	while (isspace((unsigned char)*end))
		end++;
	if (*end || errno == ERANGE || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

static int parse_int(const char *s, int *out)
{
	char *end;
	long v;

	while (isspace((unsigned char)*s))
		s++;
	if (!*s)
		return -1;
	errno = 0;
	v = strtol(s, &end, 10);
	while (isspace((unsigned char)*end))
		end++;
	if (*end || errno == ERANGE || v < -1000000 || v > 1000000)
		return -1;
	*out = (int)v;
	return 0;
}

int scene_parse_time(const char *s, scene_time *t)
{
	double v, whole;

	if (parse_double(s, &v) < 0 || fabs(v) > 9.0e15)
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

double scene_time_seconds(scene_time t)
{
	return (double)t.sec + (double)t.nsec * 1e-9;
}

static int parse_wave(const char *value, scene_wave *w, char *err,
		      size_t errlen)
{
	double v[4] = { 0, 0, 0, 0 };
	char buf[256];
	char *save = NULL, *tok;
	int n = 0;

	if (strlen(value) >= sizeof(buf))
		return err_set(err, errlen, "wave '%s' is too long", value);
	strcpy(buf, value);
	for (tok = strtok_r(buf, ",", &save); tok;
	     tok = strtok_r(NULL, ",", &save)) {
		if (n == 4 || parse_double(tok, &v[n]) < 0)
			return err_set(err, errlen,
				    "bad wave '%s': want AMPLITUDE,LENGTH,"
				    "DIRECTION[,PHASE] (m, m, degrees, degrees)",
				    value);
		n++;
	}
	if (n < 3)
		return err_set(err, errlen,
			    "bad wave '%s': want AMPLITUDE,LENGTH,DIRECTION"
			    "[,PHASE] (m, m, degrees, degrees)",
			    value);
	if (v[0] < 0 || v[0] > 100)
		return err_set(err, errlen,
			    "bad wave '%s': amplitude must be 0 .. 100 m",
			    value);
	if (v[1] <= 0 || v[1] > 1e6)
		return err_set(err, errlen,
			    "bad wave '%s': wavelength must be > 0 and at most "
			    "1e6 m",
			    value);
	if (v[1] < 1e-5)
		return err_set(err, errlen,
			    "bad wave '%s': wavelength must be > 0 and at least "
			    "1e-5 m (ripples shorter than that are not water "
			    "waves)",
			    value);
	w->amplitude = v[0];
	w->length = v[1];
	w->direction = v[2];
	w->phase = v[3];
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

int scene_set(scene *sc, const char *key, const char *value, char *err,
	      size_t errlen)
{
	double v;

	if (!strcmp(key, "distance") || !strcmp(key, "height")) {
		if (parse_double(value, &v) < 0 || v <= 0 || v > 1e7)
			return err_set(err, errlen,
				    "bad %s '%s': want a number of metres > 0 "
				    "and at most 1e7",
				    key, value);
		if (key[0] == 'd')
			sc->H = v;
		else
			sc->V = v;
		return 0;
	}
	if (!strcmp(key, "fov")) {
		if (parse_double(value, &v) < 0 || v < 1 || v > 170)
			return err_set(err, errlen,
				    "bad fov '%s': want degrees from 1 to 170",
				    value);
		sc->fov_deg = v;
		return 0;
	}
	if (!strcmp(key, "projection")) {
		if (!strcmp(value, "rectilinear"))
			sc->projection = SCENE_RECTILINEAR;
		else if (!strcmp(value, "sphere"))
			sc->projection = SCENE_SPHERE;
		else
			return err_set(err, errlen,
				    "bad projection '%s': want rectilinear or "
				    "sphere",
				    value);
		return 0;
	}
	if (!strcmp(key, "shore")) {
		int r;

		if (!strcmp(value, "auto")) {
			sc->shore_mode = SCENE_SHORE_AUTO;
			return 0;
		}
		if (parse_int(value, &r) < 0 || r < 0)
			return err_set(err, errlen,
				    "bad shore '%s': want a row number or auto",
				    value);
		sc->shore_mode = SCENE_SHORE_ROW;
		sc->shore_row = r;
		return 0;
	}
	if (!strcmp(key, "sky-distance")) {
		if (parse_double(value, &v) < 0 || fabs(v) > 1e9)
			return err_set(err, errlen,
				    "bad sky-distance '%s': want metres",
				    value);
		sc->shore_mode = SCENE_SHORE_DISTANCE;
		sc->sky_distance = v;
		return 0;
	}
	if (!strcmp(key, "wave")) {
		scene_wave w;

		if (parse_wave(value, &w, err, errlen) < 0)
			return -1;
		if (sc->nwaves == SCENE_MAX_WAVES)
			return err_set(err, errlen, "too many waves (at most %d)",
				    SCENE_MAX_WAVES);
		sc->waves[sc->nwaves++] = w;
		return 0;
	}
	if (!strcmp(key, "preset")) {
		const preset *p = find_preset(value);

		if (!p)
			return err_set(err, errlen,
				    "bad preset '%s': want calm, breeze or choppy",
				    value);
		apply_preset(sc, p);
		return 0;
	}
	if (!strcmp(key, "waves")) {
		if (strcmp(value, "none"))
			return err_set(err, errlen,
				    "bad waves '%s': only 'none' (calm water)",
				    value);
		sc->nwaves = 0;
		return 0;
	}
	if (!strcmp(key, "time")) {
		if (scene_parse_time(value, &sc->time) < 0)
			return err_set(err, errlen,
				    "bad time '%s': want seconds, |t| < 9e15",
				    value);
		return 0;
	}
	if (!strcmp(key, "reflectance")) {
		if (!strcmp(value, "fresnel")) {
			sc->refl = SCENE_REFL_FRESNEL;
			return 0;
		}
		if (!strcmp(value, "none")) {
			sc->refl = SCENE_REFL_NONE;
			return 0;
		}
		if (parse_double(value, &v) < 0 || v < 0 || v > 1)
			return err_set(err, errlen,
				    "bad reflectance '%s': want 0 .. 1, fresnel "
				    "or none",
				    value);
		sc->refl = SCENE_REFL_CONST;
		sc->reflectance = v;
		return 0;
	}
	if (!strcmp(key, "water-colour") || !strcmp(key, "water-color")) {
		if (parse_colour(value, &sc->water_colour) < 0)
			return err_set(err, errlen,
				    "bad water-colour '%s': want RRGGBB (hex)",
				    value);
		/* A colour alone asks for a tint: the physical one. */
		if (sc->refl == SCENE_REFL_NONE)
			sc->refl = SCENE_REFL_FRESNEL;
		return 0;
	}
	return 1;
}

static char *trim(char *s)
{
	char *e;

	while (isspace((unsigned char)*s))
		s++;
	e = s + strlen(s);
	while (e > s && isspace((unsigned char)e[-1]))
		*--e = '\0';
	return s;
}

int scene_load_file(scene *sc, const char *path, scene_other_key other,
		    void *ctx, char *err, size_t errlen)
{
	char line[1024], msg[512];
	FILE *fp;
	int lineno = 0, rc = -1, file_waves = 0;

	fp = fopen(path, "r");
	if (!fp)
		return err_set(err, errlen, "%s: %s", path, strerror(errno));
	while (fgets(line, sizeof(line), fp)) {
		char *key, *value, *eq, *hash;
		int r;

		lineno++;
		if (!strchr(line, '\n') && !feof(fp)) {
			err_set(err, errlen, "%s:%d: line too long", path, lineno);
			goto close_file;
		}
		hash = strchr(line, '#');
		if (hash)
			*hash = '\0';
		key = trim(line);
		if (!*key)
			continue;
		eq = strchr(key, '=');
		if (!eq) {
			err_set(err, errlen, "%s:%d: want 'key = value'", path,
			     lineno);
			goto close_file;
		}
		*eq = '\0';
		value = trim(eq + 1);
		key = trim(key);
		/* the file's waves replace the defaults, as on the command line */
		if (!strcmp(key, "wave") && !file_waves++)
			sc->nwaves = 0;
		r = scene_set(sc, key, value, msg, sizeof(msg));
		if (r == 1 && other)
			r = other(ctx, key, value, msg, sizeof(msg));
		if (r == 1)
			snprintf(msg, sizeof(msg), "unknown key '%s'", key);
		if (r != 0) {
			err_set(err, errlen, "%s:%d: %s", path, lineno, msg);
			goto close_file;
		}
	}
	if (ferror(fp)) {
		err_set(err, errlen, "%s: read error", path);
		goto close_file;
	}
	rc = 0;
close_file:
	fclose(fp);
	return rc;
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

int scene_water_point(const scene_geom *g, double u, double w, double r[3])
{
	double d[3], k, ry;

	scene_pixel_dir(g, u, w, d);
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

static int is_water(const scene_geom *g, int i, int j)
{
	double u = i + 0.5 - g->W / 2.0, w = g->S / 2.0 - (j + 0.5);

	return scene_water_point(g, u, w, NULL);
}

int scene_first_water_row(const scene_geom *g, int i)
{
	int lo = 0, hi = g->S;

	/* Down a column the line of sight turns monotonically toward the
	 * water (both projections, fov <= 170), so water is one run at the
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

int scene_geom_init(scene_geom *g, const scene *sc, int W, int S,
		    int sky_end, char *err, size_t errlen)
{
	double half;

	memset(g, 0, sizeof(*g));
	if (W < 1 || S < 2)
		return err_set(err, errlen,
			    "screen %dx%d is too small (at least 1x2)", W, S);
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

	if (sc->shore_mode == SCENE_SHORE_DISTANCE) {
		if (!(sc->sky_distance > -sc->H))
			return err_set(err, errlen,
				    "sky distance Y = %g m must be > -H = %g m "
				    "(the sky must be in front of the eye)",
				    sc->sky_distance, -sc->H);
		g->Y = sc->sky_distance;
		g->shore_row = scene_first_water_row(g, W / 2);
		if (g->shore_row == 0)
			return err_set(err, errlen,
				    "sky distance Y = %g m puts the shore above "
				    "the top of the screen: no sky to reflect",
				    g->Y);
		if (g->shore_row >= S)
			return err_set(err, errlen,
				    "sky distance Y = %g m puts the shore below "
				    "the bottom of the screen: no water",
				    g->Y);
	} else {
		int R;
		double ts, pitch = atan(sc->V / sc->H), beta;

		if (sc->shore_mode == SCENE_SHORE_ROW) {
			R = sc->shore_row;
		} else if (sky_end >= 1) {
			R = sky_end;
		} else if (sc->shore_mode == SCENE_SHORE_AUTO) {
			return err_set(err, errlen,
				    "shore auto: the screen has no blank area "
				    "at the bottom (give --shore ROW)");
		} else {
			R = S / 2;
		}
		if (R < 1 || R > S - 1)
			return err_set(err, errlen,
				    "shore row %d is outside the screen (rows "
				    "1 .. %d of %d leave sky above and water "
				    "below)",
				    R, S - 1, S);
		ts = shore_theta(g, R);
		beta = pitch - ts; /* the shore's angle below the horizon */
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
	}
	return 0;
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
