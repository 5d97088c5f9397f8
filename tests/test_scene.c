/* Scene parsing, validation, and the derived shore geometry. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/view.h"
#include "scene/scene.h"
#include "scene/scenefile.h"
#include "test.h"
#include "testutil.h"

#include "base/pi.h"

/* A value each key must refuse, and what its one-line message says. */
struct reject {
	const char *key, *value, *msg;
};

static void check_rejects(const struct reject *cases, size_t n)
{
	for (size_t k = 0; k < n; k++) {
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

TEST(scene_set_rejects_bad_values)
{
	static const struct reject cases[] = {
		{ "height", "0", "height: bad value '0' (metres, > 0" },
		{ "height", "-1", "height: bad value '-1'" },
		{ "height", "abc", "height: bad value 'abc'" },
		{ "height", "1.5x", "height: bad value '1.5x'" },
		{ "height", "nan", "height: bad value 'nan'" },
		{ "distance", "inf", "distance: bad value 'inf'" },
		{ "fov", "0.5", "fov: bad value '0.5' (1 .. 170)" },
		{ "fov", "171", "fov: bad value '171' (1 .. 170)" },
		{ "projection", "fisheye", "(rectilinear or sphere)" },
		{ "shore", "-3", "shore: bad value '-3' (a row number or auto)" },
		{ "shore", "top", "shore: bad value 'top'" },
		{ "sky-distance", "2e9", "sky-distance: bad value '2e9'" },
		{ "wave", "0.1,0,90", "wave: bad value '0.1,0,90' (wavelength must be > 0" },
		{ "wave", "0.1,-2,90", "wavelength must be > 0" },
		{ "wave", "0.1,2", "(AMPLITUDE,LENGTH,DIRECTION[,PHASE]" },
		{ "wave", "0.1,2,3,4,5", "(AMPLITUDE,LENGTH" },
		{ "wave", "-0.1,2,3", "(amplitude must be 0 .. 100 m)" },
		{ "waves", "some", "waves: bad value 'some' (only 'none'" },
		{ "preset", "stormy", "(calm, breeze or choppy)" },
		{ "time", "soon", "time: bad value 'soon'" },
		{ "reflectance", "1.5", "reflectance: bad value '1.5'" },
		{ "water-colour", "blue", "water-colour: bad value 'blue' (RRGGBB" },
		{ "water-colour", "12345", "water-colour: bad value" },
		{ "water-color", "12345", "water-color: bad value" },
	};
	check_rejects(cases, ARRAY_LEN(cases));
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
	CHECK(scene_set(&sc, "wave", "0.01,3,90", err, sizeof(err)) == 0);
	CHECK(sc.nwaves == 2); /* scene_set adds */
	CHECK(scene_set(&sc, "preset", "choppy", err, sizeof(err)) == 0);
	CHECK(sc.nwaves == 4 && sc.waves[0].amplitude == 0.012);
	CHECK(scene_set(&sc, "projection", "sphere", err, sizeof(err)) == 0);
	CHECK(sc.projection == SCENE_SPHERE);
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

/* Reflectance and water colour give the same scene in either order. */
TEST(scene_reflectance_and_colour_in_any_order)
{
	static const char *const refl[] = { "none", "fresnel", "0.5", "0" };

	for (size_t k = 0; k < ARRAY_LEN(refl); k++) {
		scene a, b;
		char err[256];

		scene_defaults(&a);
		scene_defaults(&b);
		REQUIRE(scene_set(&a, "reflectance", refl[k], err, sizeof(err)) == 0);
		REQUIRE(scene_set(&a, "water-colour", "203040", err, sizeof(err)) == 0);
		REQUIRE(scene_set(&b, "water-colour", "203040", err, sizeof(err)) == 0);
		REQUIRE(scene_set(&b, "reflectance", refl[k], err, sizeof(err)) == 0);
		CHECKF(a.refl == b.refl && a.reflectance == b.reflectance &&
		       a.water_colour == b.water_colour,
		       "reflectance %s: %d/%g vs %d/%g", refl[k], (int)a.refl,
		       a.reflectance, (int)b.refl, b.reflectance);
	}
	{
		scene sc;
		char err[256];

		/* alone, each keeps the default of the other */
		scene_defaults(&sc);
		REQUIRE(scene_set(&sc, "reflectance", "0.5", err, sizeof(err)) == 0);
		CHECK(sc.refl == SCENE_REFL_CONST && sc.water_colour == 0x10303a);
		scene_defaults(&sc);
		REQUIRE(scene_set(&sc, "water-color", "203040", err, sizeof(err)) == 0);
		CHECK(sc.refl == SCENE_REFL_FRESNEL && sc.water_colour == 0x203040);
	}
}

static int scene_line(void *ctx, const char *key, const char *value, char *err,
		      size_t errlen)
{
	int rc = scene_set(ctx, key, value, err, errlen);

	if (rc == 1)
		snprintf(err, errlen, "unknown key '%s'", key);
	return rc ? -1 : 0;
}

static int read_text(scene *sc, const char *text, char *buf, size_t size,
		     char *err, size_t errlen)
{
	char path[] = "/tmp/reflect-scene-XXXXXX";
	int fd = mkstemp(path), rc;

	if (fd < 0 || write(fd, text, strlen(text)) != (ssize_t)strlen(text))
		abort();
	close(fd);
	rc = scenefile_read(path, buf, size, scene_line, sc, err, errlen);
	unlink(path);
	return rc;
}

TEST(scene_file_reads_and_reports_lines)
{
	char buf[256], err[512];
	scene sc;

	scene_defaults(&sc);
	CHECK(read_text(&sc, "# a test scene\n\nheight = 3   # metres\nfov=45\n"
			"waves = none\nwave = 0.02,1.5,90\nprojection = sphere",
			buf, sizeof(buf), err, sizeof(err)) == 0);
	CHECK(sc.V == 3 && sc.fov_deg == 45 && sc.nwaves == 1 &&
	      sc.projection == SCENE_SPHERE);

	CHECK(read_text(&sc, "height = 3\nfov = 500\n", buf, sizeof(buf), err,
			sizeof(err)) == -1);
	CHECKF(strstr(err, ":2: fov: bad value '500' (1 .. 170)") != NULL,
	       "got '%s'", err);
	CHECK(read_text(&sc, "colour blue\n", buf, sizeof(buf), err,
			sizeof(err)) == -1);
	CHECKF(strstr(err, ":1: want 'key = value'") != NULL, "got '%s'", err);
	CHECK(read_text(&sc, "\n\nspeed = 3\n", buf, sizeof(buf), err,
			sizeof(err)) == -1);
	CHECKF(strstr(err, ":3: unknown key 'speed'") != NULL, "got '%s'", err);
	/* a file larger than the buffer is refused, not cut */
	CHECK(read_text(&sc, "height = 3\nfov = 45\n", buf, 12, err,
			sizeof(err)) == -1);
	CHECKF(strstr(err, "too long (at most 11 bytes)") != NULL, "got '%s'",
	       err);
	CHECK(scenefile_read("/nonexistent/scene", buf, sizeof(buf), scene_line,
			     &sc, err, sizeof(err)) == -1);
	CHECKF(strstr(err, "No such file") != NULL, "got '%s'", err);
}

/* A repeatable key's first value from a source replaces the earlier ones;
 * later ones from the same source add up. */
TEST(setting_source_replaces_then_adds)
{
	const setting *wave = setting_find(scene_settings, scene_nsettings, "wave");
	setting_source src = { { NULL }, 0 };
	char err[256];
	scene sc;

	REQUIRE(wave);
	scene_defaults(&sc);
	REQUIRE(sc.nwaves == 4);
	CHECK(setting_apply(wave, &sc, "0.01,2,90", &src, err, sizeof(err)) == 0);
	CHECK(sc.nwaves == 1);
	CHECK(setting_apply(wave, &sc, "0.01,3,90", &src, err, sizeof(err)) == 0);
	CHECK(sc.nwaves == 2);
	/* a new source starts over */
	src.n = 0;
	CHECK(setting_apply(wave, &sc, "0.01,4,90", &src, err, sizeof(err)) == 0);
	CHECK(sc.nwaves == 1 && sc.waves[0].length == 4);
}

TEST(setting_help_columns)
{
	static const setting rows[] = {
		{ "fov", SETTING_NUMBER, 1, 170, NULL, NULL, NULL, NULL, 0, 0,
		  "DEG", "one\ntwo" },
		{ "a-rather-longer-name", SETTING_FLAG, 0, 0, NULL, NULL, NULL,
		  NULL, 0, 0, NULL, "text" },
	};
	char buf[512] = "";
	FILE *fp = fmemopen(buf, sizeof(buf), "w");

	REQUIRE(fp);
	setting_help(&rows[0], fp);
	setting_help(&rows[1], fp);
	fclose(fp);
	CHECKF(!strcmp(buf, "  --fov DEG             one\n"
			    "                        two\n"
			    "  --a-rather-longer-name\n"
			    "                        text\n"),
	       "got '%s'", buf);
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

/* The first water row of every column is the first row that is water, on
 * sphere views whose columns hold water as a band with sky below it (a
 * tall screen at a wide fov reaches past straight down) as on ordinary
 * ones: against a plain scan of every pixel. */
TEST(scene_first_water_row_is_the_first_water_pixel)
{
	static const struct {
		int W, S;
		const char *fov, *projection, *shore;
	} cases[] = {
		{2, 58, "fov=68", "projection=sphere", "shore=29"},
		{100, 220, "fov=170", "projection=sphere", "shore=110"},
		{480, 1920, "fov=170", "projection=sphere", "shore=960"},
		{11, 11, "fov=169", "projection=sphere", "shore=6"},
		{640, 480, "fov=120", "projection=sphere", "shore=300"},
		{640, 480, "fov=60", "projection=rectilinear", "shore=300"},
		{33, 400, "fov=150", "projection=rectilinear", "shore=210"},
	};

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const char *kv[] = {cases[k].fov, cases[k].projection,
				    cases[k].shore, "waves=none", NULL};
		scene sc;
		scene_geom g;
		char err[256];
		int bands = 0;

		tu_scene(&sc, kv);
		CHECKF(scene_geom_init(&g, &sc, cases[k].W, cases[k].S, -1, err,
				       sizeof(err)) == 0,
		       "case %zu: %s", k, err);
		for (int i = 0; i < g.W; i++) {
			int first = g.S, last_state = 0;

			for (int j = 0; j < g.S; j++) {
				double u = i + 0.5 - g.W / 2.0, w = g.S / 2.0 - (j + 0.5);
				int wet = scene_water_point(&g, u, w, NULL);

				if (wet && first == g.S)
					first = j;
				if (last_state && !wet)
					bands++;
				last_state = wet;
			}
			CHECKF(scene_first_water_row(&g, i) == first,
			       "case %zu column %d: %d, the first water pixel is %d",
			       k, i, scene_first_water_row(&g, i), first);
		}
		if (k < 2)
			CHECKF(bands > 0, "case %zu: no column with sky below water "
			       "(the case tests nothing)", k);
	}
}

/* ---- the default eye (docs/model.md §4.7) ---- */

static const int common_screens[][2] = {
	{ 480, 320 },  { 800, 480 },  { 1024, 600 },  { 1280, 720 },
	{ 1280, 800 }, { 1366, 768 }, { 1920, 1080 }, { 3840, 2160 },
};

/* The water's vanishing line on this view, as a row (§4.3). */
static double vanishing_row(const scene_geom *g)
{
	double pitch = atan(g->V / g->H);

	return g->S / 2.0 - (g->projection == SCENE_RECTILINEAR
				     ? g->F * tan(pitch)
				     : g->F * pitch);
}

/*
 * Chooses the eye for sc on W x S and checks the contract: afterwards the
 * scene is valid; a scene valid as it was is left byte for byte; a chosen
 * eye keeps H and puts the vanishing line at least the margin above the
 * shore, and by little more (the rounding to three figures).
 */
static void check_eye(const char *tag, scene *sc, int W, int S, int sky_end)
{
	scene before = *sc;
	scene_geom g;
	char err[256], note[256] = "";
	int was_valid = scene_geom_init(&g, sc, W, S, sky_end, err,
					sizeof(err)) == 0;
	int chose = scene_choose_eye(sc, W, S, sky_end, note, sizeof(note));

	if (!chose)
		CHECKF(!memcmp(&before, sc, sizeof(*sc)), "%s: changed", tag);
	if (scene_geom_init(&g, sc, W, S, sky_end, err, sizeof(err)) < 0) {
		test_fail(__FILE__, __LINE__, "%s %dx%d: %s", tag, W, S, err);
		return;
	}
	if (was_valid) {
		CHECKF(!chose && sc->V == before.V, "%s %dx%d: a valid scene's eye moved",
		       tag, W, S);
		return;
	}
	{
		double margin = fmax(1.0, SCENE_HORIZON_MARGIN * S);
		double v = vanishing_row(&g), want = g.shore_row - margin;

		CHECKF(chose && note[0], "%s %dx%d: no note", tag, W, S);
		CHECKF(sc->H == before.H && sc->V > before.V, "%s: H %g V %g",
		       tag, sc->H, sc->V);
		CHECKF(v <= want + 1e-9 && v >= want - 0.02 * (S / 2.0 - v),
		       "%s %dx%d: vanishing row %.2f, want %.2f (shore %d)", tag,
		       W, S, v, want, g.shore_row);
	}
}

/* The bundled sky (800x480, picture in rows 0 .. 263, flat below) painted
 * or padded onto each screen keeps its shore at row 264; scaled to it, the
 * shore moves with the height; a picture with no blank bottom gets the
 * centre row. */
TEST(scene_choose_eye_common_screens)
{
	for (size_t k = 0; k < ARRAY_LEN(common_screens); k++) {
		int W = common_screens[k][0], S = common_screens[k][1];
		const int ends[] = { 264, (264 * S + 240) / 480, -1 };

		for (int p = 0; p < 2; p++)
			for (size_t e = 0; e < ARRAY_LEN(ends); e++) {
				scene sc;

				scene_defaults(&sc);
				sc.projection = p ? SCENE_SPHERE : SCENE_RECTILINEAR;
				check_eye(p ? "sphere" : "rectilinear", &sc, W, S,
					  ends[e]);
			}
	}
}

/* Any shore row, as a blank bottom or as --shore ROW, every 10th row. */
TEST(scene_choose_eye_any_shore_row)
{
	for (size_t k = 0; k < ARRAY_LEN(common_screens); k++) {
		int W = common_screens[k][0], S = common_screens[k][1];

		for (int R = 1; R <= S - 2; R += 10)
			for (int p = 0; p < 4; p++) {
				scene sc;
				char tag[64], err[256];

				scene_defaults(&sc);
				sc.projection = p & 1 ? SCENE_SPHERE
						      : SCENE_RECTILINEAR;
				snprintf(tag, sizeof(tag), "p%d R=%d", p, R);
				if (p & 2) {
					snprintf(err, sizeof(err), "%d", R);
					REQUIRE(scene_set(&sc, "shore", err, err,
							  sizeof(err)) == 0);
				}
				check_eye(tag, &sc, W, S, p & 2 ? -1 : R);
			}
	}
}

TEST(scene_choose_eye_note_and_given_keys)
{
	scene sc, keep;
	scene_geom g;
	char err[256], note[256] = "";

	/* the bundled sky padded to 1280x800 */
	scene_defaults(&sc);
	CHECK(scene_choose_eye(&sc, 1280, 800, 264, note, sizeof(note)) == 1);
	CHECKF(!strcmp(note, "height 1.6 m cannot show a shore at row 264 on "
			     "this 1280x800 screen; using height 4.12 m"),
	       "note '%s'", note);
	CHECK(sc.V == 4.12 && sc.H == 30);

	/* a height that was given is never changed */
	scene_defaults(&sc);
	REQUIRE(scene_set(&sc, "height", "1.6", err, sizeof(err)) == 0);
	keep = sc;
	CHECK(scene_choose_eye(&sc, 1280, 800, 264, note, sizeof(note)) == 0);
	CHECK(!memcmp(&keep, &sc, sizeof(sc)));
	CHECK(scene_geom_init(&g, &sc, 1280, 800, 264, err, sizeof(err)) < 0);
	CHECKF(strstr(err, "shore row 264 is at or above the vanishing line"),
	       "'%s'", err);

	/* a distance (or fov) given leaves the height to choose, from it */
	scene_defaults(&sc);
	REQUIRE(scene_set(&sc, "distance", "60", err, sizeof(err)) == 0);
	REQUIRE(scene_set(&sc, "fov", "50", err, sizeof(err)) == 0);
	check_eye("distance 60", &sc, 1280, 800, 264);
	CHECK(sc.H == 60 && sc.fov_deg == 50 && sc.V > 1.6);

	/* a sky distance fixes the shore by the eye: nothing to choose */
	scene_defaults(&sc);
	REQUIRE(scene_set(&sc, "sky-distance", "-29", err, sizeof(err)) == 0);
	keep = sc;
	CHECK(scene_choose_eye(&sc, 1280, 800, 264, note, sizeof(note)) == 0);
	CHECK(!memcmp(&keep, &sc, sizeof(sc)));

	/* shore auto on a picture without a blank bottom stays an error */
	scene_defaults(&sc);
	REQUIRE(scene_set(&sc, "shore", "auto", err, sizeof(err)) == 0);
	CHECK(scene_choose_eye(&sc, 1280, 800, -1, note, sizeof(note)) == 0);
	CHECK(scene_geom_init(&g, &sc, 1280, 800, -1, err, sizeof(err)) < 0);
	CHECKF(strstr(err, "no blank area"), "'%s'", err);

	/* the eye it would need is higher than 1e7 m: refused as before */
	scene_defaults(&sc);
	sc.H = 1e6;
	sc.fov_deg = 170;
	keep = sc;
	CHECK(scene_choose_eye(&sc, 100, 2000, 1, note, sizeof(note)) == 0);
	CHECK(!memcmp(&keep, &sc, sizeof(sc)));
}

/* The program fits its scene through view_init: the chosen eye is the one
 * shown and the one a reset returns to. */
TEST(view_init_chooses_the_eye)
{
	view v;
	view_steps st;
	scene sc;
	char err[256], msg[256];

	view_steps_default(&st);
	scene_defaults(&sc);
	REQUIRE(view_init(&v, &sc, &st, 1920, 1080, 264, err, sizeof(err)) == 0);
	CHECKF(strstr(v.note, "using height 5.37 m"), "note '%s'", v.note);
	CHECK(v.base.V == 5.37 && v.cur.V == 5.37 && v.g.V == 5.37);
	CHECK(view_apply(&v, ACTION_HEIGHT_UP, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(view_apply(&v, ACTION_RESET, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(v.cur.V == 5.37);

	/* a scene valid as it is: no note */
	REQUIRE(view_init(&v, &sc, &st, 800, 480, 264, err, sizeof(err)) == 0);
	CHECK(v.note[0] == '\0' && v.cur.V == 1.6);
}

/* ---- the one number reader ---- */

TEST(setting_parse_double_is_decimal_only)
{
	static const struct {
		const char *s;
		double v;
	} good[] = {
		{ "12", 12 },     { "-0.5", -0.5 }, { "+2", 2 },   { ".5", 0.5 },
		{ "5.", 5 },      { "1e9", 1e9 },   { "6E1", 60 }, { "1e-3", 1e-3 },
		{ " 7 ", 7 },     { "\t-1.25e+2\n", -125 },
	};
	static const char *const bad[] = {
		"",      " ",     "0x10", "0X1p3", "1e",     "1e+",  "1.5e", ".",
		"-",     "+",     "e5",   "inf",   "-inf",   "nan",  "NaN",  "infinity",
		"1,5",   "1 2",   "12a",  "a12",   "--1",    "1e999", "-1e999",
		"1e-400", "0x",   "1..2", "1.2.3", "\xc2\xb9",
	};
	for (size_t k = 0; k < ARRAY_LEN(good); k++) {
		double v = -99;

		CHECKF(setting_parse_double(good[k].s, &v) == 0 && v == good[k].v,
		       "'%s' read as %g", good[k].s, v);
	}
	for (size_t k = 0; k < ARRAY_LEN(bad); k++) {
		double v = -99;

		CHECKF(setting_parse_double(bad[k], &v) == -1 && v == -99,
		       "'%s' accepted as %g", bad[k], v);
	}
}

TEST(scene_numbers_are_strict_everywhere)
{
	static const struct reject cases[] = {
		{ "height", "0x10", "height: bad value '0x10' (metres" },
		{ "sky-distance", "0x10", "sky-distance: bad value '0x10'" },
		{ "time", "0x10", "time: bad value '0x10' (seconds" },
		{ "time", "nan", "time: bad value 'nan'" },
		{ "reflectance", "0x0.8", "reflectance: bad value '0x0.8'" },
		{ "shore", "0x10", "shore: bad value '0x10' (a row number" },
		{ "shore", "300.5", "shore: bad value '300.5'" },
		{ "shore", "", "shore: bad value ''" },
		{ "wave", "0.01,1,0x10", "wave: bad value '0.01,1,0x10' (AMPLITUDE" },
		{ "wave", "0.01,1,nan", "wave: bad value '0.01,1,nan'" },
		{ "wave", "0.01,,1,90", "(field 2 is empty: AMPLITUDE" },
		{ "wave", "0.01,1,90,", "(field 4 is empty" },
		{ "wave", ",0.01,1,90", "(field 1 is empty" },
		{ "wave", "0.01, ,1", "(field 2 is empty" },
		{ "wave", "", "(field 1 is empty" },
		{ "wave", "0.01,1,1e308", "(direction and phase must be within 1e6 degrees" },
		{ "wave", "0.01,1,90,6e307", "(direction and phase must be within 1e6" },
		{ "wave", "0.01,1,-1000000.5", "(direction and phase" },
	};
	check_rejects(cases, ARRAY_LEN(cases));
}

/* Directions and phases are kept modulo 360, exactly; within a turn they
 * are kept as given, bit for bit. */
TEST(scene_wave_angles_reduced)
{
	scene sc;
	scene_wave_k k;
	char err[256];

	scene_defaults(&sc);
	REQUIRE(scene_set(&sc, "waves", "none", err, sizeof(err)) == 0);
	REQUIRE(scene_set(&sc, "wave", "0.01,1,1e6,-999999.5", err, sizeof(err)) == 0);
	CHECK(sc.waves[0].direction == fmod(1e6, 360) &&
	      sc.waves[0].phase == fmod(-999999.5, 360));
	CHECK(fabs(sc.waves[0].direction) < 360 && fabs(sc.waves[0].phase) < 360);
	scene_wave_derive(&sc.waves[0], &k);
	CHECK(isfinite(k.cos_a) && isfinite(k.sin_a) && isfinite(k.c));
	REQUIRE(scene_set(&sc, "wave", "0.01,1,359.75,-12.3", err, sizeof(err)) == 0);
	CHECK(sc.waves[1].direction == 359.75 && sc.waves[1].phase == -12.3);
	REQUIRE(scene_set(&sc, "shore", "1e2", err, sizeof(err)) == 0);
	CHECK(sc.shore_row == 100);
}
