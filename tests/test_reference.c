/*
 * The reference renderer against expectations computed independently of
 * it: the flat-water mirror image in closed form, left-right symmetry, and
 * the law of reflection checked on its output with a numerically
 * differentiated surface.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"
#include "render/reference.h"
#include "scene/scene.h"
#include "test.h"
#include "testutil.h"

#include "base/pi.h"

static int setup(scene *sc, scene_geom *g, const char *const *kv, int W,
		 int S)
{
	char err[256];

	tu_scene(sc, kv);
	if (scene_geom_init(g, sc, W, S, -1, err, sizeof(err)) < 0) {
		test_fail(__FILE__, __LINE__, "scene: %s", err);
		return -1;
	}
	return 0;
}

/* A position within rounding of a pixel edge (the screen's half-pixel
 * offsets cancel, so edges are at whole or half values of u and w). */
static int near_edge(double x)
{
	double f2 = 2 * x - floor(2 * x);

	return f2 < 1e-9 || f2 > 1 - 1e-9;
}

/*
 * Flat water, centre column of an odd-width screen, in closed form: a ray
 * beta below the horizon meets the sky plane at z = V - D tan(beta)
 * (D = Y + H); flat water shows the mirror point z' = -z, seen beta' below
 * the horizon with tan(beta') = (V - z') / D; its row follows from the
 * projection.
 */
TEST(reference_flat_water_is_the_mirror_image_centre_column)
{
	static const struct {
		const char *kv[6];
		int W, S;
	} cases[] = {
		{ { "waves=none", "projection=rectilinear", NULL }, 641, 480 },
		{ { "waves=none", "projection=sphere", NULL }, 641, 480 },
		{ { "waves=none", "fov=100", "height=4", "shore=300", NULL },
		  801, 600 },
		{ { "waves=none", "projection=sphere", "fov=150", "height=8",
		    "shore=350", NULL },
		  801, 600 },
		{ { "waves=none", "fov=20", "distance=200", "height=2",
		    "shore=40", NULL },
		  23, 60 },
	};
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		scene sc;
		scene_geom g;
		reference *ref;
		int W = cases[k].W, S = cases[k].S, i = W / 2, checked = 0;
		double pitch, D;

		if (setup(&sc, &g, cases[k].kv, W, S) < 0)
			continue;
		ref = reference_new(&sc, &g);
		REQUIRE(ref);
		pitch = atan(sc.V / sc.H);
		D = g.Y + sc.H;
		for (int j = 0; j < S; j++) {
			double w = S / 2.0 - (j + 0.5), beta, zb, bp, wp;
			int sphere = sc.projection == SCENE_SPHERE, ej;
			reference_sample s;

			beta = pitch - (sphere ? w / g.F : atan(w / g.F));
			if (!(beta > 0) || sc.V / tan(beta) >= D) {
				CHECKF(reference_sample_at(ref, i, j, &s) ==
					       REF_SKY,
				       "case %zu (%d,%d) should be sky", k, i, j);
				continue;
			}
			zb = sc.V - D * tan(beta);
			bp = atan((sc.V + zb) / D);
			wp = sphere ? g.F * (pitch - bp) : g.F * tan(pitch - bp);
			ej = (int)floor(S / 2.0 - wp);
			if (ej > g.shore_row - 1)
				ej = g.shore_row - 1;
			if (ej < -reference_above_rows(ref))
				ej = -reference_above_rows(ref);
			REQUIRE(reference_sample_at(ref, i, j, &s) == REF_WATER);
			CHECKF(s.si == i && s.sj == ej,
			       "case %zu (%d,%d): sample (%d,%d), mirror (%d,%d)",
			       k, i, j, s.si, s.sj, i, ej);
			CHECKF(fabs(s.sw - wp) < 1e-6, "case %zu row %d: w' %.9f vs %.9f",
			       k, j, s.sw, wp);
			checked++;
		}
		CHECKF(checked > 0, "case %zu checked no water", k);
		reference_free(ref);
	}
}

/*
 * Flat water, every pixel: the sample is where the mirror image (x, Y, -z)
 * of the point (x, Y, z) that the pixel's line of sight meets on the sky
 * plane projects to.  The pinhole projection is written here from the
 * camera frame of docs/model.md §2.2, not taken from the program.
 */
TEST(reference_flat_water_is_the_mirror_image_everywhere)
{
	const char *kv[] = { "waves=none", "fov=90", "height=3", "shore=260",
			     NULL };
	int W = 97, S = 480;
	scene sc;
	scene_geom g;
	reference *ref;
	double L, f[3], up[3];

	if (setup(&sc, &g, kv, W, S) < 0)
		return;
	ref = reference_new(&sc, &g);
	REQUIRE(ref);
	L = hypot(sc.H, sc.V);
	f[0] = 0, f[1] = sc.H / L, f[2] = -sc.V / L;
	up[0] = 0, up[1] = sc.V / L, up[2] = sc.H / L;
	for (int j = 0; j < S; j++)
		for (int i = 0; i < W; i++) {
			double u = i + 0.5 - W / 2.0, w = S / 2.0 - (j + 0.5);
			double d[3], t, b[3], m[3], mf, mu, up_, wp;
			reference_sample s;
			int ei, ej;

			for (int c = 0; c < 3; c++)
				d[c] = g.F * f[c] + w * up[c];
			d[0] += u;
			if (reference_sample_at(ref, i, j, &s) == REF_SKY)
				continue;
			/* the point on the sky plane behind the water */
			t = (g.Y + sc.H) / d[1];
			b[0] = t * d[0];
			b[1] = g.Y;
			b[2] = sc.V + t * d[2];
			CHECK(b[2] < 0);
			m[0] = b[0];
			m[1] = g.Y + sc.H;
			m[2] = -b[2] - sc.V; /* mirror point minus the eye */
			mf = m[1] * f[1] + m[2] * f[2];
			mu = m[1] * up[1] + m[2] * up[2];
			up_ = g.F * m[0] / mf;
			wp = g.F * mu / mf;
			ei = (int)floor(up_ + W / 2.0);
			ej = (int)floor(S / 2.0 - wp);
			ei = ei < 0 ? 0 : ei > W - 1 ? W - 1 : ei;
			ej = ej < -reference_above_rows(ref) ? -reference_above_rows(ref)
			     : ej > g.shore_row - 1		 ? g.shore_row - 1
								 : ej;
			/* Positions agree to rounding; indices may differ only
			 * where the position lies on a pixel edge (a tie). */
			CHECKF(s.kind == REF_WATER && fabs(s.su - up_) < 1e-6 &&
				       fabs(s.sw - wp) < 1e-6,
			       "(%d,%d): got (%.9f,%.9f) want (%.9f,%.9f)", i, j,
			       s.su, s.sw, up_, wp);
			CHECKF((s.si == ei || near_edge(up_)) &&
				       (s.sj == ej || near_edge(wp)),
			       "(%d,%d): got (%d,%d) want (%d,%d)", i, j, s.si, s.sj,
			       ei, ej);
		}
	reference_free(ref);
}

/* A scene mirrored left-right (waves' directions a -> 180 - a) gives the
 * mirrored result. */
TEST(reference_left_right_symmetry)
{
	static const char *const projections[] = { "projection=rectilinear",
						   "projection=sphere" };
	for (size_t p = 0; p < ARRAY_LEN(projections); p++) {
		const char *kv[] = { projections[p], "waves=none",
				     "wave=0.02,1.3,70,10", "wave=0.01,0.5,20,100",
				     "time=3.7", NULL };
		const char *mkv[] = { projections[p], "waves=none",
				      "wave=0.02,1.3,110,10",
				      "wave=0.01,0.5,160,100", "time=3.7", NULL };
		int W = 64, S = 48, bad = 0;
		scene sc, msc;
		scene_geom g, mg;
		reference *ref, *mref;

		if (setup(&sc, &g, kv, W, S) < 0 || setup(&msc, &mg, mkv, W, S) < 0)
			return;
		ref = reference_new(&sc, &g);
		mref = reference_new(&msc, &mg);
		REQUIRE(ref && mref);
		for (int j = 0; j < S; j++)
			for (int i = 0; i < W; i++) {
				reference_sample a, b;
				reference_kind ka = reference_sample_at(ref, i, j, &a);
				reference_kind kb =
					reference_sample_at(mref, W - 1 - i, j, &b);

				CHECK(ka == kb);
				if (ka == REF_SKY)
					continue;
				if (fabs(a.su + b.su) > 1e-6 * (1 + fabs(a.su)) ||
				    fabs(a.sw - b.sw) > 1e-6 * (1 + fabs(a.sw)))
					bad++;
			}
		CHECKF(bad == 0, "%s: %d pixels not mirrored", projections[p], bad);
		reference_free(ref);
		reference_free(mref);
	}
}

/* The wave height of docs/model.md §6.1, written out here on its own. */
static double height_at(const scene *sc, double x, double y, double t)
{
	double h = 0;

	for (int k = 0; k < sc->nwaves; k++) {
		const scene_wave *w = &sc->waves[k];
		double K = 2 * PI / w->length, om = sqrt(9.81 * K);
		double a = w->direction * PI / 180;

		h += w->amplitude * sin(K * (x * cos(a) + y * sin(a)) - om * t +
					w->phase * PI / 180);
	}
	return h;
}

/*
 * With waves, check the law of reflection on the output: unproject the
 * sample's screen position back onto the sky plane, and require that the
 * rays to the eye and to that sky point make equal angles with a normal
 * found by finite differences of the height, in one plane with it.
 */
/* A screen position's line of sight by the projection's definition
 * (docs/model.md §3.3), written here apart from the program. */
static void screen_dir(int sphere, double F, const double f[3],
		       const double up[3], double u, double w, double d[3])
{
	double a = F, b = u, c = w;

	if (sphere) {
		double rho = sqrt(u * u + w * w), th = rho / F;

		a = cos(th);
		b = rho > 0 ? sin(th) * u / rho : 0;
		c = rho > 0 ? sin(th) * w / rho : 0;
	}
	for (int k = 0; k < 3; k++)
		d[k] = a * f[k] + c * up[k];
	d[0] += b;
}

static void law_of_reflection(int sphere)
{
	const char *kv[] = { "waves=none", "wave=0.03,2.0,80,0",
			     "wave=0.01,0.7,130,50", "time=2.5", "height=2",
			     "shore=250", sphere ? "projection=sphere" : NULL,
			     NULL };
	int W = 161, S = 480, checked = 0;
	scene sc;
	scene_geom g;
	reference *ref;
	double L, f[3], up[3], p[3];

	if (setup(&sc, &g, kv, W, S) < 0)
		return;
	ref = reference_new(&sc, &g);
	REQUIRE(ref);
	L = hypot(sc.H, sc.V);
	f[0] = 0, f[1] = sc.H / L, f[2] = -sc.V / L;
	up[0] = 0, up[1] = sc.V / L, up[2] = sc.H / L;
	p[0] = 0, p[1] = -sc.H, p[2] = sc.V;
	for (int j = g.shore_row; j < S; j += 7)
		for (int i = 0; i < W; i += 5) {
			double u = i + 0.5 - W / 2.0, w = S / 2.0 - (j + 0.5);
			double d[3], r[3], t, n[3], e = 1e-6, hx, hy, len, v[3];
			double a[3], toeye[3], tosky[3], c1, c2, trip, le, ls;
			reference_sample s;

			screen_dir(sphere, g.F, f, up, u, w, d);
			if (reference_sample_at(ref, i, j, &s) != REF_WATER)
				continue;
			t = sc.V / -d[2];
			for (int c = 0; c < 3; c++)
				r[c] = p[c] + t * d[c];
			hx = (height_at(&sc, r[0] + e, r[1], 2.5) -
			      height_at(&sc, r[0] - e, r[1], 2.5)) / (2 * e);
			hy = (height_at(&sc, r[0], r[1] + e, 2.5) -
			      height_at(&sc, r[0], r[1] - e, 2.5)) / (2 * e);
			len = sqrt(hx * hx + hy * hy + 1);
			n[0] = -hx / len, n[1] = -hy / len, n[2] = 1 / len;
			/* the sky point that the sample position shows */
			screen_dir(sphere, g.F, f, up, s.su, s.sw, v);
			t = (g.Y + sc.H) / v[1];
			for (int c = 0; c < 3; c++) {
				a[c] = p[c] + t * v[c];
				toeye[c] = p[c] - r[c];
				tosky[c] = a[c] - r[c];
			}
			le = sqrt(toeye[0] * toeye[0] + toeye[1] * toeye[1] +
				  toeye[2] * toeye[2]);
			ls = sqrt(tosky[0] * tosky[0] + tosky[1] * tosky[1] +
				  tosky[2] * tosky[2]);
			c1 = (toeye[0] * n[0] + toeye[1] * n[1] + toeye[2] * n[2]) / le;
			c2 = (tosky[0] * n[0] + tosky[1] * n[1] + tosky[2] * n[2]) / ls;
			trip = (toeye[1] * tosky[2] - toeye[2] * tosky[1]) * n[0] +
			       (toeye[2] * tosky[0] - toeye[0] * tosky[2]) * n[1] +
			       (toeye[0] * tosky[1] - toeye[1] * tosky[0]) * n[2];
			CHECKF(fabs(c1 - c2) < 1e-6, "%s (%d,%d): cos %.9f vs %.9f",
			       sphere ? "sphere" : "rectilinear", i, j, c1, c2);
			CHECKF(fabs(trip) / (le * ls) < 1e-6,
			       "%s (%d,%d): not coplanar",
			       sphere ? "sphere" : "rectilinear", i, j);
			checked++;
		}
	CHECKF(checked > 100, "only %d pixels checked", checked);
	reference_free(ref);
}

TEST(reference_waves_obey_the_law_of_reflection)
{
	law_of_reflection(0);
	law_of_reflection(1);
}

/* The fallback: waves so steep that some reflected rays point away from
 * the sky take the flat-water sample; rays that dive land on the shore. */
TEST(reference_steep_waves_fall_back)
{
	const char *kv[] = { "waves=none", "wave=0.3,1.0,90,0", "height=1",
			     "distance=40", NULL };
	const char *flat_kv[] = { "waves=none", "height=1", "distance=40", NULL };
	int W = 64, S = 200, fallbacks = 0, dives = 0;
	scene sc, fsc;
	scene_geom g, fg;
	reference *ref, *flat;

	if (setup(&sc, &g, kv, W, S) < 0 || setup(&fsc, &fg, flat_kv, W, S) < 0)
		return;
	ref = reference_new(&sc, &g);
	flat = reference_new(&fsc, &fg);
	REQUIRE(ref && flat);
	for (int j = 0; j < S; j++)
		for (int i = 0; i < W; i++) {
			reference_sample s, fs;
			reference_kind kind = reference_sample_at(ref, i, j, &s);

			if (kind == REF_FALLBACK) {
				reference_sample_at(flat, i, j, &fs);
				CHECK(s.si == fs.si && s.sj == fs.sj);
				fallbacks++;
			} else if (kind == REF_DIVE) {
				CHECK(s.sj == g.shore_row - 1);
				dives++;
			}
			if (kind != REF_SKY)
				CHECK(s.si >= 0 && s.si < W &&
				      s.sj >= -reference_above_rows(ref) &&
				      s.sj < g.shore_row);
		}
	CHECKF(fallbacks > 0 && dives > 0, "fallbacks %d dives %d", fallbacks,
	       dives);
	reference_free(ref);
	reference_free(flat);
}

/* Rendering through every format: a coordinate sky read back. */
TEST(reference_render_every_format)
{
	static const char *const formats[] = { "xrgb8888", "xbgr8888",
					       "rgbx8888", "bgrx8888", "rgb888",
					       "bgr888",   "rgb565",   "bgr565" };
	static const int widths[] = { 7, 23, 64 };
	const char *kv[] = { "wave=0.02,1.0,60", "shore=24", "fov=80", NULL };

	for (size_t fi = 0; fi < ARRAY_LEN(formats); fi++)
		for (size_t wi = 0; wi < ARRAY_LEN(widths); wi++) {
			canvas_format fmt;
			memfb *fb, *sky;
			scene sc;
			scene_geom g;
			reference *ref;
			int W = widths[wi], S = 41;

			REQUIRE(canvas_format_by_name(formats[fi], &fmt) == 0);
			if (setup(&sc, &g, kv, W, S) < 0)
				return;
			/* the sky given is a copy of the screen, without the
			 * virtual rows of docs/model.md §5.8 */
			sc.above = SCENE_ABOVE_CLAMP;
			fb = memfb_new(W, S, &fmt, 13);
			sky = memfb_new(W, S, &fmt, 0);
			REQUIRE(fb && sky);
			memfb_poison(fb, 0xa5);
			tu_coord_fill(&fb->cv);
			memcpy(sky->mem, fb->mem, 0); /* keep the guard intact */
			for (int j = 0; j < S; j++)
				memcpy(canvas_row(&sky->cv, j), canvas_row(&fb->cv, j),
				       (size_t)W * fmt.bpp / 8);
			ref = reference_new(&sc, &g);
			REQUIRE(ref);
			reference_render(ref, &sky->cv, &fb->cv);
			for (int j = 0; j < S; j++)
				for (int i = 0; i < W; i++) {
					reference_sample s;
					int si, sj;

					tu_coord_decode(&fb->cv,
							canvas_get_native(&fb->cv, i, j),
							&si, &sj);
					if (reference_sample_at(ref, i, j, &s) ==
					    REF_SKY) {
						CHECK(si == i && sj == j);
						continue;
					}
					CHECKF(si == s.si && sj == s.sj,
					       "%s W=%d (%d,%d)", formats[fi], W, i,
					       j);
				}
			CHECK(memfb_guard_ok(fb));
			CHECK(memfb_padding_ok(fb, 0xa5));
			reference_free(ref);
			memfb_free(fb);
			memfb_free(sky);
		}
}
