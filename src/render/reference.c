/*
 * reference.c - docs/model.md §5, step by step, in double precision.
 *
 * The variable names are those of docs/model.md §5: p the eye,
 * q the line of sight to the surface point r, n the unit normal, s the
 * reflected ray, k the distance along s to the sky point a, v = a - p.
 * Nothing here is fast, and nothing is meant to be.
 */
#include "render/reference.h"

#include <math.h>
#include <stdlib.h>

#include "base/pi.h"
#include "render/above.h"

struct reference {
	scene_geom g;
	int nwaves;
	scene_wave_k wk[SCENE_MAX_WAVES];
	double amp[SCENE_MAX_WAVES];
	double time_phase[SCENE_MAX_WAVES]; /* omega t mod 2 pi, radians */
	scene_refl_mode refl;
	double reflectance;
	canvas_rgb water;
	int sky_rows;
	int above;      /* E, the virtual rows above row 0 (§5.8) */
	int *first_row; /* R(i) */
};

static double dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

reference *reference_new(const scene *sc, const scene_geom *g)
{
	reference *ref = calloc(1, sizeof(*ref));

	if (!ref)
		return NULL;
	ref->first_row = malloc((size_t)g->W * sizeof(int));
	if (!ref->first_row) {
		free(ref);
		return NULL;
	}
	ref->g = *g;
	ref->nwaves = sc->nwaves;
	for (int k = 0; k < sc->nwaves; k++) {
		scene_wave_derive(&sc->waves[k], &ref->wk[k]);
		ref->amp[k] = sc->waves[k].amplitude;
	}
	ref->refl = sc->refl;
	ref->reflectance = sc->refl == SCENE_REFL_CONST ? sc->reflectance : 1;
	ref->water = sc->water_colour;
	for (int i = 0; i < g->W; i++) {
		ref->first_row[i] = scene_first_water_row(g, i);
		if (ref->first_row[i] > ref->sky_rows)
			ref->sky_rows = ref->first_row[i];
	}
	ref->above = above_rows(sc->above,
				ref->sky_rows > 1 ? ref->sky_rows : 1);
	reference_set_time(ref, sc->time);
	return ref;
}

void reference_free(reference *ref)
{
	if (!ref)
		return;
	free(ref->first_row);
	free(ref);
}

void reference_set_time(reference *ref, scene_time t)
{
	for (int k = 0; k < ref->nwaves; k++)
		ref->time_phase[k] =
			ldexp((double)scene_wave_time_phase(&ref->wk[k], t),
			      -32) * 2 * PI;
}

int reference_first_water_row(const reference *ref, int i)
{
	return ref->first_row[i];
}

int reference_sky_rows(const reference *ref)
{
	return ref->sky_rows;
}

int reference_above_rows(const reference *ref)
{
	return ref->above;
}

/* §6.4: the slopes dh/dx, dh/dy of the sum of travelling waves
 * h = sum A sin(K (x cos a + y sin a) - w t + c). */
static void slopes_at(const reference *ref, double x, double y, double *hx,
		      double *hy)
{
	*hx = *hy = 0;
	for (int k = 0; k < ref->nwaves; k++) {
		const scene_wave_k *w = &ref->wk[k];
		double arg = w->K * (x * w->cos_a + y * w->sin_a) -
			     ref->time_phase[k] + w->c;
		double slope = ref->amp[k] * w->K * cos(arg);

		*hx += slope * w->cos_a;
		*hy += slope * w->sin_a;
	}
}

/* §5.2: n = (-dh/dx, -dh/dy, 1) / |...|. */
static void normal_of(double hx, double hy, double n[3])
{
	double len = sqrt(hx * hx + hy * hy + 1);

	n[0] = -hx / len;
	n[1] = -hy / len;
	n[2] = 1 / len;
}

/*
 * §5.3 to §5.6 for a surface point r seen along q with normal n: the sky
 * point's screen position.  Returns the kind (WATER, FALLBACK when s_y <= 0,
 * DIVE, ABOVE).
 */
static reference_kind reflect_ray(const reference *ref, const double r[3],
				  const double q[3], const double n[3],
				  double *su, double *sw)
{
	const scene_geom *g = &ref->g;
	const double p[3] = { 0, -g->H, g->V };
	double s[3], a[3], v[3], qn = dot(q, n), slen, k;
	reference_kind kind = REF_WATER;

	/* s = q - 2 (q.n) n */
	for (int c = 0; c < 3; c++)
		s[c] = q[c] - 2 * qn * n[c];
	if (!(s[1] > 0))
		return REF_FALLBACK;
	/* k = (Y - r_y) |s| / s_y, a = r + k s / |s| */
	slen = sqrt(dot(s, s));
	k = (g->Y - r[1]) * slen / s[1];
	for (int c = 0; c < 3; c++)
		a[c] = r[c] + k * s[c] / slen;
	if (a[2] < 0) {
		a[2] = 0;
		kind = REF_DIVE;
	}
	for (int c = 0; c < 3; c++)
		v[c] = a[c] - p[c];
	if (scene_project(g, v, su, sw) < 0)
		return REF_ABOVE;
	return kind;
}

static int clampi(double x, int lo, int hi)
{
	if (!(x >= lo)) /* also NaN */
		return lo;
	if (x > hi)
		return hi;
	return (int)x;
}

reference_kind reference_sample_at(const reference *ref, int i, int j,
				   reference_sample *out)
{
	const scene_geom *g = &ref->g;
	double u = i + 0.5 - g->W / 2.0, w = g->S / 2.0 - (j + 0.5);
	double r[3], q[3], n[3] = { 0, 0, 1 }, su = 0, sw = 0;
	const double flat[3] = { 0, 0, 1 };
	reference_kind kind;
	int si, sj;

	/* §5.1: q = (V / -d_z) d, r = p + q on z = 0, with r_y < Y. */
	if (!scene_water_point(g, u, w, r)) {
		out->kind = REF_SKY;
		return REF_SKY;
	}
	q[0] = r[0];
	q[1] = r[1] + g->H;
	q[2] = -g->V;
	if (ref->nwaves) {
		double hx, hy;

		slopes_at(ref, r[0], r[1], &hx, &hy);
		normal_of(hx, hy, n);
	}
	kind = reflect_ray(ref, r, q, n, &su, &sw);
	if (kind == REF_FALLBACK) {
		/* §5.4: the sample flat water would give.  If even flat
		 * water reflects away from the sky (q_y <= 0: looking back
		 * under the eye) the ray goes over the viewer's head: take
		 * the top row, as for a ray above the screen. */
		if (reflect_ray(ref, r, q, flat, &su, &sw) == REF_ABOVE ||
		    !(q[1] > 0)) {
			su = u;
			sw = g->S / 2.0 + ref->above;
		}
	}
	if (kind == REF_ABOVE) {
		/* §5.6: above the top of the screen: the top row of its
		 * own column (§5.8: the top virtual row). */
		su = u;
		sw = g->S / 2.0 + ref->above - 0.5;
	}
	/* §5.7, §5.8: nearest sample, clamped into the saved sky and the
	 * virtual rows above it. */
	si = clampi(floor(su + g->W / 2.0), 0, g->W - 1);
	sj = ref->first_row[si] - 1;
	sj = clampi(floor(g->S / 2.0 - sw), -ref->above, sj > 0 ? sj : 0);

	out->kind = kind;
	out->si = si;
	out->sj = sj;
	out->su = su;
	out->sw = sw;
	for (int c = 0; c < 3; c++)
		out->n[c] = n[c];
	out->reflectance = ref->reflectance;
	if (ref->refl == SCENE_REFL_FRESNEL) {
		/* Schlick: R = R0 + (1 - R0) (1 - cos)^5, cos the angle
		 * between -q and n. */
		double c = -dot(q, n) / sqrt(dot(q, q));

		if (c < 0)
			c = 0;
		out->reflectance = SCENE_FRESNEL_R0 +
				   (1 - SCENE_FRESNEL_R0) * pow(1 - c, 5);
	}
	return kind;
}

/* §5.1 for pixel (i, j): its surface point r and sight ray q; 0 for sky. */
static int pixel_ray(const reference *ref, int i, int j, double r[3],
		     double q[3])
{
	const scene_geom *g = &ref->g;
	double u = i + 0.5 - g->W / 2.0, w = g->S / 2.0 - (j + 0.5);

	if (!scene_water_point(g, u, w, r))
		return 0;
	q[0] = r[0];
	q[1] = r[1] + g->H;
	q[2] = -g->V;
	return 1;
}

int reference_slopes_at(const reference *ref, int i, int j, double q[3],
			double *hx, double *hy)
{
	double r[3];

	if (!pixel_ray(ref, i, j, r, q))
		return 0;
	slopes_at(ref, r[0], r[1], hx, hy);
	return 1;
}

reference_kind reference_position_at(const reference *ref, int i, int j,
				     double hx, double hy, double *su,
				     double *sw)
{
	double r[3], q[3], n[3];

	if (!pixel_ray(ref, i, j, r, q))
		return REF_SKY;
	normal_of(hx, hy, n);
	return reflect_ray(ref, r, q, n, su, sw);
}

static canvas_rgb blend(canvas_rgb sky, canvas_rgb water, double R)
{
	canvas_rgb out = 0;

	for (int sh = 0; sh <= 16; sh += 8) {
		double a = (sky >> sh) & 0xff, b = (water >> sh) & 0xff;
		long v = lround(R * a + (1 - R) * b);

		out |= (canvas_rgb)(v < 0 ? 0 : v > 255 ? 255 : v) << sh;
	}
	return out;
}

void reference_render(const reference *ref, const canvas *sky, canvas *out)
{
	const scene_geom *g = &ref->g;

	for (int j = 0; j < g->S; j++)
		for (int i = 0; i < g->W; i++) {
			reference_sample s;
			uint32_t px;

			if (reference_sample_at(ref, i, j, &s) == REF_SKY)
				continue;
			px = canvas_get_native(sky, s.si, s.sj + ref->above);
			if (ref->refl != SCENE_REFL_NONE)
				px = canvas_pack(
					&out->fmt,
					blend(canvas_unpack(&sky->fmt, px),
					      ref->water, s.reflectance));
			canvas_put_native(out, i, j, px);
		}
}
