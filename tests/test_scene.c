/* Scene parsing, validation, and the derived shore geometry. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scene/scene.h"
#include "test.h"
#include "testutil.h"

#include "base/pi.h"

TEST(scene_set_rejects_bad_values)
{
	static const struct {
		const char *key, *value, *msg;
	} cases[] = {
		{ "height", "0", "bad height" },
		{ "height", "-1", "bad height" },
		{ "height", "abc", "bad height" },
		{ "height", "1.5x", "bad height" },
		{ "height", "nan", "bad height" },
		{ "distance", "inf", "bad distance" },
		{ "fov", "0.5", "bad fov" },
		{ "fov", "171", "bad fov" },
		{ "projection", "fisheye", "bad projection" },
		{ "shore", "-3", "bad shore" },
		{ "shore", "top", "bad shore" },
		{ "wave", "0.1,0,90", "wavelength must be > 0" },
		{ "wave", "0.1,-2,90", "wavelength must be > 0" },
		{ "wave", "0.1,2", "want AMPLITUDE" },
		{ "wave", "0.1,2,3,4,5", "want AMPLITUDE" },
		{ "wave", "-0.1,2,3", "amplitude" },
		{ "waves", "some", "only 'none'" },
		{ "time", "soon", "bad time" },
		{ "reflectance", "1.5", "bad reflectance" },
		{ "water-colour", "blue", "bad water-colour" },
		{ "water-colour", "12345", "bad water-colour" },
	};
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		scene sc;
		char err[256] = "";

		scene_defaults(&sc);
		CHECKF(scene_set(&sc, cases[k].key, cases[k].value, err,
				 sizeof(err)) == -1,
		       "%s=%s accepted", cases[k].key, cases[k].value);
		CHECKF(strstr(err, cases[k].msg) != NULL,
		       "%s=%s: message '%s' lacks '%s'", cases[k].key,
		       cases[k].value, err, cases[k].msg);
	}
}

TEST(scene_set_accepts_good_values)
{
	scene sc;
	char err[256];

	scene_defaults(&sc);
	CHECK(scene_set(&sc, "height", "2.5", err, sizeof(err)) == 0);
	CHECK(sc.V == 2.5);
	CHECK(scene_set(&sc, "waves", "none", err, sizeof(err)) == 0);
	CHECK(sc.nwaves == 0);
	CHECK(scene_set(&sc, "wave", "0.01, 2, 90, 45", err, sizeof(err)) == 0);
	CHECK(sc.nwaves == 1 && sc.waves[0].phase == 45);
	CHECK(scene_set(&sc, "shore", "100", err, sizeof(err)) == 0);
	CHECK(sc.shore_mode == SCENE_SHORE_ROW && sc.shore_row == 100);
	CHECK(scene_set(&sc, "water-colour", "#102030", err, sizeof(err)) == 0);
	CHECK(sc.water_colour == 0x102030 && sc.refl == SCENE_REFL_FRESNEL);
	CHECK(scene_set(&sc, "reflectance", "0.5", err, sizeof(err)) == 0);
	CHECK(sc.refl == SCENE_REFL_CONST && sc.reflectance == 0.5);
	CHECK(scene_set(&sc, "time", "1e9", err, sizeof(err)) == 0);
	CHECK(sc.time.sec == 1000000000 && sc.time.nsec == 0);
	CHECK(scene_set(&sc, "time", "2.25", err, sizeof(err)) == 0);
	CHECK(sc.time.sec == 2 && sc.time.nsec == 250000000);
	CHECK(scene_set(&sc, "bogus", "1", err, sizeof(err)) == 1);
}

TEST(scene_file_loads_and_reports_lines)
{
	char path[] = "/tmp/reflect-scene-XXXXXX", err[512];
	scene sc;
	FILE *fp;
	int fd = mkstemp(path);

	REQUIRE(fd >= 0);
	fp = fdopen(fd, "w");
	REQUIRE(fp);
	fputs("# a test scene\n\nheight = 3   # metres\nfov=45\n"
	      "waves = none\nwave = 0.02,1.5,90\nprojection = sphere\n",
	      fp);
	fclose(fp);
	scene_defaults(&sc);
	CHECK(scene_load_file(&sc, path, NULL, NULL, err, sizeof(err)) == 0);
	CHECK(sc.V == 3 && sc.fov_deg == 45 && sc.nwaves == 1 &&
	      sc.projection == SCENE_SPHERE);

	fp = fopen(path, "w");
	REQUIRE(fp);
	fputs("height = 3\nfov = 500\n", fp);
	fclose(fp);
	CHECK(scene_load_file(&sc, path, NULL, NULL, err, sizeof(err)) == -1);
	CHECKF(strstr(err, ":2: bad fov") != NULL, "got '%s'", err);

	fp = fopen(path, "w");
	REQUIRE(fp);
	fputs("colour blue\n", fp);
	fclose(fp);
	CHECK(scene_load_file(&sc, path, NULL, NULL, err, sizeof(err)) == -1);
	CHECKF(strstr(err, ":1: want 'key = value'") != NULL, "got '%s'", err);

	fp = fopen(path, "w");
	REQUIRE(fp);
	fputs("speed = 3\n", fp);
	fclose(fp);
	CHECK(scene_load_file(&sc, path, NULL, NULL, err, sizeof(err)) == -1);
	CHECKF(strstr(err, "unknown key 'speed'") != NULL, "got '%s'", err);
	unlink(path);

	CHECK(scene_load_file(&sc, "/nonexistent/scene", NULL, NULL, err,
			      sizeof(err)) == -1);
	CHECKF(strstr(err, "No such file") != NULL, "got '%s'", err);
}

TEST(scene_geom_rejects_impossible_views)
{
	static const struct {
		const char *kv[4];
		int W, S, sky_end;
		const char *msg;
	} cases[] = {
		/* the vanishing line of this view is row 240 - F V/H */
		{ { "shore=100", NULL }, 640, 480, -1, "vanishing line" },
		{ { "shore=0", NULL }, 640, 480, -1, "outside the screen" },
		{ { "shore=480", NULL }, 640, 480, -1, "outside the screen" },
		{ { "shore=9999", NULL }, 640, 480, -1, "outside the screen" },
		{ { "shore=auto", NULL }, 640, 480, -1, "no blank area" },
		{ { "sky-distance=-40", NULL }, 640, 480, -1, "must be > -H" },
		{ { "sky-distance=-30", NULL }, 640, 480, -1, "must be > -H" },
		{ { "height=30", "distance=1", "sky-distance=1e8", NULL },
		  640, 480, -1, "above the top" },
		{ { "height=0.001", "distance=0.001", "sky-distance=-0.0009",
		    NULL },
		  640, 480, -1, "below the bottom" },
	};
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		scene sc;
		scene_geom g;
		char err[256] = "";

		tu_scene(&sc, cases[k].kv);
		CHECKF(scene_geom_init(&g, &sc, cases[k].W, cases[k].S,
				       cases[k].sky_end, err, sizeof(err)) == -1,
		       "case %zu accepted", k);
		CHECKF(strstr(err, cases[k].msg) != NULL,
		       "case %zu: '%s' lacks '%s'", k, err, cases[k].msg);
	}
}

/* The shore row R derived into Y must come back as the first water row of
 * the centre column, and the ray to the top edge of row R must meet the
 * water exactly at y = Y. */
TEST(scene_shore_row_round_trip)
{
	static const struct {
		const char *kv[4];
		int W, S;
	} cases[] = {
		{ { "projection=rectilinear", NULL }, 641, 480 },
		{ { "projection=sphere", NULL }, 641, 480 },
		{ { "projection=rectilinear", "fov=120", NULL }, 23, 7 },
		{ { "projection=sphere", "fov=150", "height=5", NULL }, 801, 600 },
		{ { "distance=0.5", "height=50", "fov=90", NULL }, 1921, 1080 },
	};
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		scene sc;
		scene_geom g;
		char err[256];
		double pitch;

		tu_scene(&sc, cases[k].kv);
		pitch = atan(sc.V / sc.H);
		for (int R = 1; R < cases[k].S; R++) {
			double ws = cases[k].S / 2.0 - R, th, beta;

			sc.shore_mode = SCENE_SHORE_ROW;
			sc.shore_row = R;
			if (scene_geom_init(&g, &sc, cases[k].W, cases[k].S, -1,
					    err, sizeof(err)) < 0)
				continue; /* above the vanishing line */
			CHECKF(scene_first_water_row(&g, cases[k].W / 2) == R,
			       "case %zu R=%d: first water row %d", k, R,
			       scene_first_water_row(&g, cases[k].W / 2));
			th = sc.projection == SCENE_SPHERE ? ws / g.F
							   : atan(ws / g.F);
			beta = pitch - th;
			CHECKF(fabs(sc.V / tan(beta) - (g.Y + sc.H)) <=
				       1e-9 * (g.Y + sc.H),
			       "case %zu R=%d", k, R);
		}
	}
}

TEST(scene_sky_distance_gives_shore_row)
{
	scene sc;
	scene_geom g;
	char err[256];
	const char *kv[] = { "sky-distance=40", NULL };

	tu_scene(&sc, kv);
	REQUIRE(scene_geom_init(&g, &sc, 641, 480, -1, err, sizeof(err)) == 0);
	/* Hand computation: the shore is V / (Y + H) = 1.6 / 70 below the
	 * horizon, the camera axis atan(1.6 / 30) below; F = 320.5 / tan 30.
	 */
	{
		double F = 320.5 / tan(30 * PI / 180);
		double w = F * tan(atan(1.6 / 30) - atan(1.6 / 70));
		int R = (int)ceil(240 - w - 0.5);

		CHECKF(g.shore_row == R, "shore row %d, hand %d", g.shore_row, R);
	}
}

TEST(scene_find_sky_end_cases)
{
	canvas_format f;
	memfb *fb;

	canvas_format_by_name("xrgb8888", &f);
	fb = memfb_new(7, 5, &f, 12);
	REQUIRE(fb);
	/* all one colour: no sky */
	CHECK(scene_find_sky_end(&fb->cv) == -1);
	canvas_put(&fb->cv, 3, 1, 0x123456);
	CHECK(scene_find_sky_end(&fb->cv) == 2);
	canvas_put(&fb->cv, 6, 4, 0x123456);
	CHECK(scene_find_sky_end(&fb->cv) == -1);
	memfb_free(fb);
}

TEST(scene_time_phase_wraps_exactly)
{
	scene_wave w = { 0.01, 1.0, 90, 0 };
	scene_wave_k k;
	double period;

	scene_wave_derive(&w, &k);
	period = 2 * PI / k.omega;
	/* At t = 1e9 s the phase matches an independent long-double value
	 * to within 1e-6 turns. */
	{
		scene_time t = { 1000000000, 0 };
		long double turns = (long double)k.omega * 1e9L /
				    (2 * 3.14159265358979323846264338L);
		long double frac = turns - floorl(turns);
		double got = ldexp(scene_wave_time_phase(&k, t), -32);
		double diff = fabs(got - (double)frac);

		CHECKF(diff < 1e-6 || diff > 1 - 1e-6, "got %.9f want %.9Lf", got,
		       frac);
	}
	/* Phase advances by the same amount per frame at any uptime. */
	{
		static const int64_t uptimes[] = { 1, 30 * 86400, 400 * 86400 };
		uint32_t step0 = 0;

		for (size_t u = 0; u < ARRAY_LEN(uptimes); u++) {
			scene_time a = { uptimes[u], 0 }, b = { uptimes[u], 16666667 };
			uint32_t step = scene_wave_time_phase(&k, b) -
					scene_wave_time_phase(&k, a);

			if (u == 0)
				step0 = step;
			CHECKF(abs((int32_t)(step - step0)) < 64,
			       "uptime %lld: step %u vs %u", (long long)uptimes[u],
			       step, step0);
		}
	}
	(void)period;
}
