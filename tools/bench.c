/*
 * bench.c - reflect-bench: error against run time, for docs/accuracy.md.
 *
 * For each named scene and each renderer/setting: the sample error against
 * the reference (measure.c), the median time per frame, and, measured in
 * the same run on the same buffers, a plain memcpy of the water region and
 * a plain gather of the same pixels through a precomputed index, so that
 * the figures are ratios that hold on any machine.  Table build time per
 * viewpoint is printed against a 60 Hz frame budget.
 *
 *   reflect-bench [--quick] [--builds] [--data FILE]
 *
 * Markdown on stdout; with --data, one line per measurement for gnuplot.
 * --quick uses small screens and few repeats (a smoke test for CI);
 * --builds prints only the table of table builds.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "render/measure.h"
#include "pixels/memfb.h"
#include "render/pool.h"
#include "render/render.h"
#include "scene/scene.h"

typedef struct bscene {
	const char *name;
	const char *kv[8];
	int W, S;
	const char *format;
} bscene;

static const bscene scenes[] = {
	{ "flat", { "waves=none", NULL }, 800, 480, "xrgb8888" },
	{ "gentle", { "preset=breeze", NULL }, 800, 480, "xrgb8888" },
	{ "steep", { "waves=none", "wave=0.015,1.0,80", "wave=0.008,0.5,130",
		     "wave=0.004,0.3,40", NULL },
	  800, 480, "xrgb8888" },
	{ "grazing", { "preset=breeze", "height=0.3", "distance=200", NULL }, 800,
	  480, "xrgb8888" },
	{ "far-shore", { "preset=breeze", "height=2", "sky-distance=20000",
			 NULL },
	  800, 480, "xrgb8888" },
	{ "sphere", { "preset=breeze", "projection=sphere", "fov=120", NULL },
	  800, 480, "xrgb8888" },
	{ "480x320-rgb565", { "preset=breeze", NULL }, 480, 320, "rgb565" },
	{ "800x480", { "preset=breeze", NULL }, 800, 480, "xrgb8888" },
	{ "1920x1080", { "preset=breeze", NULL }, 1920, 1080, "xrgb8888" },
	{ "1920x1080-calm", { "preset=calm", NULL }, 1920, 1080, "xrgb8888" },
	{ "1920x1080-flat", { "waves=none", NULL }, 1920, 1080, "xrgb8888" },
	{ "3840x2160", { "preset=breeze", NULL }, 3840, 2160, "xrgb8888" },
	{ "800x480-tinted", { "preset=breeze", "reflectance=fresnel",
			      "water-colour=203848", NULL },
	  800, 480, "xrgb8888" },
	/* an eye 1 m back: the near water samples the virtual rows above
	 * the sky (docs/model.md §5.8) under extend and mirror */
	{ "near-extend", { "preset=breeze", "distance=1", NULL }, 800, 480,
	  "xrgb8888" },
	{ "near-clamp", { "preset=breeze", "distance=1", "above=clamp", NULL },
	  800, 480, "xrgb8888" },
	{ "near-mirror", { "preset=breeze", "distance=1", "above=mirror", NULL },
	  800, 480, "xrgb8888" },
	{ "1920x1080-clamp", { "preset=breeze", "above=clamp", NULL }, 1920,
	  1080, "xrgb8888" },
	{ "sphere-1920x1080", { "preset=breeze", "projection=sphere", "fov=120",
				NULL },
	  1920, 1080, "xrgb8888" },
};

/* Stiff and extreme cases (tests/test_render.c holds them to the bound
 * where well-conditioned): their figures, and their conditioning. */
static const bscene extremes[] = {
	{ "grazing", { "height=0.01", "distance=1000", "preset=breeze", NULL },
	  320, 240, "xrgb8888" },
	{ "straight-down", { "height=10", "distance=0.001", "fov=90",
			     "preset=breeze", NULL },
	  320, 240, "xrgb8888" },
	{ "shore-1px-below-vanishing", { "shore=183", "preset=calm", NULL }, 320,
	  240, "xrgb8888" },
	{ "shore-at-bottom", { "shore=239", "preset=breeze", NULL }, 320, 240,
	  "xrgb8888" },
	{ "Y-near-minus-H", { "fov=170", "sky-distance=-29.8", "preset=calm",
			      NULL },
	  320, 240, "xrgb8888" },
	{ "steep-fallback-dive", { "waves=none", "wave=0.3,1.0,90",
				   "wave=0.2,0.7,30", NULL },
	  320, 240, "xrgb8888" },
	{ "tiny-wavelength", { "waves=none", "wave=0.00002,0.001,70", NULL }, 320,
	  240, "xrgb8888" },
	{ "huge-wavelength", { "waves=none", "wave=50,100000,80", NULL }, 320, 240,
	  "xrgb8888" },
	{ "fov-1", { "fov=1", "distance=3000", "height=2", "shore=140",
		     "preset=calm", NULL },
	  320, 240, "xrgb8888" },
	{ "fov-170", { "fov=170", "preset=breeze", NULL }, 320, 240, "xrgb8888" },
	{ "sphere-fov-170", { "fov=170", "projection=sphere", "preset=breeze",
			      NULL },
	  320, 240, "xrgb8888" },
	{ "7x5", { "preset=breeze", "shore=3", NULL }, 7, 5, "xrgb8888" },
	{ "huge-H-small-V", { "distance=1e6", "height=0.001", "preset=calm",
			      NULL },
	  320, 240, "xrgb8888" },
	{ "small-H-huge-V", { "distance=0.001", "height=1e6", "fov=100",
			      "preset=calm", NULL },
	  320, 240, "xrgb8888" },
	{ "huge-Y", { "sky-distance=1e9", "height=2", "preset=calm", NULL }, 320,
	  240, "xrgb8888" },
	{ "time-1e9", { "preset=choppy", "time=1e9", NULL }, 320, 240,
	  "xrgb8888" },
};

static int set_scene(scene *sc, const bscene *bs, char *err, size_t errlen)
{
	scene_defaults(sc);
	for (int k = 0; bs->kv[k]; k++) {
		char key[64];
		const char *eq = strchr(bs->kv[k], '=');

		snprintf(key, sizeof(key), "%.*s", (int)(eq - bs->kv[k]),
			 bs->kv[k]);
		if (scene_set(sc, key, eq + 1, err, errlen)) {
			fprintf(stderr, "%s: %s\n", bs->name, err);
			return -1;
		}
	}
	return 0;
}

static double now_s(void);
static void fill_sky(canvas *c);

/* Which stages ran per scene and what each cost (fixed renderer, stage
 * timers on): a scene pays only for the stages it uses. */
static void stage_table(int quick)
{
	char err[512];

	printf("\n| scene (fixed renderer) | frame ms | slopes ms | geometry ms | "
	       "Fresnel ms | gather/blend ms | normals computed | fast path | "
	       "exact path in SIMD lanes | blend | rows left as they were, same "
	       "frame again |\n");
	printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < sizeof(scenes) / sizeof(scenes[0]); i++) {
		const bscene *bs = &scenes[i];
		int W = quick ? bs->W / 8 : bs->W, S = quick ? bs->S / 8 : bs->S;
		canvas_format fmt;
		scene sc;
		scene_geom g;
		memfb *screen;
		render *rd;
		render_stats sum;
		const render_stats *st;
		double frame = 0;
		int n = quick ? 2 : 20;

		if (W * S > 3000000)
			continue;
		if (set_scene(&sc, bs, err, sizeof(err)) < 0)
			continue;
		canvas_format_by_name(bs->format, &fmt);
		if (scene_geom_init(&g, &sc, W, S, -1, err, sizeof(err)) < 0)
			continue;
		screen = memfb_new(W, S, &fmt, 0);
		if (!screen)
			continue;
		fill_sky(&screen->cv);
		rd = render_new(RENDER_ENGINE_FIXED, &sc, &g, &screen->cv, err,
				sizeof(err));
		if (!rd) {
			memfb_free(screen);
			continue;
		}
		render_set_stage_timing(rd, 1);
		memset(&sum, 0, sizeof(sum));
		for (int k = 0; k < n; k++) {
			double t0;

			sc.time.nsec = (int32_t)(k * 16666667);
			render_set_time(rd, sc.time);
			render_invalidate(rd);
			t0 = now_s();
			render_frame(rd, &screen->cv);
			frame += now_s() - t0;
			st = render_get_stats(rd);
			sum.ns_slopes += st->ns_slopes;
			sum.ns_geometry += st->ns_geometry;
			sum.ns_fresnel += st->ns_fresnel;
			sum.ns_gather += st->ns_gather;
		}
		st = render_get_stats(rd);
		sum.water = st->water;
		sum.normals = st->normals;
		sum.fast = st->fast;
		sum.exact_lanes = st->exact_lanes;
		sum.blended = st->blended;
		render_frame(rd, &screen->cv); /* the same frame again */
		st = render_get_stats(rd);
		printf("| %s %dx%d | %.3f | %.3f | %.3f | %.3f | %.3f | %s | %.0f%% | "
		       "%.0f%% | %s | %llu of %d |\n",
		       bs->name, W, S, frame / n * 1e3,
		       (double)sum.ns_slopes / n * 1e-6,
		       (double)sum.ns_geometry / n * 1e-6,
		       (double)sum.ns_fresnel / n * 1e-6,
		       (double)sum.ns_gather / n * 1e-6,
		       sum.normals ? "yes" : "no (calm: one gather)",
		       sum.water ? 100.0 * (double)sum.fast / (double)sum.water : 0,
		       sum.water ? 100.0 * (double)sum.exact_lanes / (double)sum.water : 0,
		       sum.blended ? "yes" : "no",
		       (unsigned long long)st->rows_skipped, render_rows(rd));
		fflush(stdout);
		render_free(rd);
		memfb_free(screen);
	}
}

static void extreme_table(void)
{
	char err[512];

	printf("\n| extreme case | renderer | mean px | p99 px | max px | "
	       "within 1 px | excluded (fallback/clamp) | conditioning p99, px "
	       "(docs/model.md §10.3) |\n");
	printf("|---|---|---|---|---|---|---|---|\n");
	for (size_t s = 0; s < sizeof(extremes) / sizeof(extremes[0]); s++) {
		const bscene *bs = &extremes[s];
		scene sc;

		if (set_scene(&sc, bs, err, sizeof(err)) < 0)
			continue;
		for (int e = 0; e < 2; e++) {
			measure_result m;
			render_engine eng = e ? RENDER_ENGINE_FLOAT : RENDER_ENGINE_FIXED;

			if (measure_compare(eng, &sc, bs->W, bs->S, -1, 0, &m, err,
					    sizeof(err)) < 0) {
				printf("| %s | %s | %s |||||\n", bs->name,
				       render_engine_name(eng), err);
				continue;
			}
			printf("| %s %dx%d | %s | %.4f | %.2f | %.2f | %.3f%% | "
			       "%.2f%% | %.2f |\n",
			       bs->name, bs->W, bs->S, render_engine_name(eng),
			       m.mean, m.p99, m.max,
			       100.0 * (double)m.within1 / (double)m.water,
			       100.0 * (double)m.excluded / (double)m.water,
			       m.cond_p99);
			fflush(stdout);
		}
	}
}

typedef struct engine_setting {
	const char *name;
	render_engine engine;
	unsigned cos_bits;
	render_accuracy acc; /* --accuracy (docs/model.md §10.7) */
} engine_setting;

static const engine_setting settings[] = {
	{ "reference", RENDER_ENGINE_REFERENCE, 0, RENDER_ACCURACY_EXACT },
	{ "fixed", RENDER_ENGINE_FIXED, 14, RENDER_ACCURACY_EXACT },
	{ "fixed-cos12", RENDER_ENGINE_FIXED, 12, RENDER_ACCURACY_EXACT },
	{ "fixed-cos10", RENDER_ENGINE_FIXED, 10, RENDER_ACCURACY_EXACT },
	{ "fixed-cos8", RENDER_ENGINE_FIXED, 8, RENDER_ACCURACY_EXACT },
	{ "fixed-half-rate", RENDER_ENGINE_FIXED, 14, RENDER_ACCURACY_HALF_RATE },
	{ "fixed-first-order", RENDER_ENGINE_FIXED, 14,
	  RENDER_ACCURACY_FIRST_ORDER },
	{ "fixed-first-order-half-rate", RENDER_ENGINE_FIXED, 14,
	  RENDER_ACCURACY_FIRST_ORDER_HALF_RATE },
	{ "float", RENDER_ENGINE_FLOAT, 0, RENDER_ACCURACY_EXACT },
};

static double now_s(void)
{
	return (double)clock_mono_ns() * 1e-9;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
	qsort(v, (size_t)n, sizeof(*v), cmp_double);
	return v[n / 2];
}

/* Repeats until `budget` seconds or `maxn` runs (at least 3). */
#define TIME_MEDIAN(result, budget, maxn, body)                               \
	do {                                                                  \
		double t_[64], start_ = now_s();                              \
		int n_ = 0;                                                   \
		while (n_ < 3 || (n_ < (maxn) && now_s() - start_ < (budget))) { \
			double t0_ = now_s();                                 \
			body;                                                 \
			t_[n_++] = now_s() - t0_;                             \
		}                                                             \
		(result) = median(t_, n_);                                    \
	} while (0)

static void fill_sky(canvas *c)
{
	for (int j = 0; j < c->height; j++)
		for (int i = 0; i < c->width; i++)
			canvas_put(c, i, j,
				   ((canvas_rgb)(i * 255 / c->width) << 16) |
					   ((canvas_rgb)(j * 255 / c->height) << 8) |
					   0x80);
}

/* A view's geometry, or -1 after a message. */
static int view_geom(const scene *sc, const bscene *bs, int W, int S,
		     scene_geom *g)
{
	char err[512];

	if (scene_geom_init(g, sc, W, S, -1, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s: %s\n", bs->name, err);
		return -1;
	}
	return 0;
}

/* The median time of n button steps between views a and b by turns
 * (render_renew, then render_free of the view before, as the frame
 * loop does), s; *rd is the renderer of the last view.  -1 on failure. */
static double time_steps(render **rd, const scene view[2],
			 const scene_geom vg[2], const canvas *screen, int n)
{
	char err[512];
	double t[16];

	for (int k = 0; k < n; k++) {
		double t0 = now_s();
		render *next = render_renew(*rd, &view[(k + 1) % 2],
					    &vg[(k + 1) % 2], screen, err,
					    sizeof(err));

		if (!next) {
			fprintf(stderr, "%s\n", err);
			return -1;
		}
		render_free(*rd);
		t[k] = now_s() - t0;
		*rd = next;
	}
	return median(t, n);
}

/*
 * Per scene, the fixed renderer's table build against a 60 Hz frame
 * (16.7 ms): a fresh one (render_new), a button step that keeps the
 * shore row (the eye 1.05 times higher and back, render_renew: the
 * saved sky and its virtual rows are taken over), and one that moves it
 * (the same steps with the sky plane held at y = H, as far beyond the
 * point looked at as the eye is before it: the sky is saved and its
 * virtual rows filled again).
 */
static void build_table(int quick)
{
	const double budget = 1.0 / 60;

	printf("\n| table build (fixed renderer) | fresh ms | of a 60 Hz frame | "
	       "step ms | of a 60 Hz frame | shore-moving step ms | "
	       "of a 60 Hz frame | virtual rows |\n");
	printf("|---|---|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < sizeof(scenes) / sizeof(scenes[0]); i++) {
		const bscene *bs = &scenes[i];
		int W = quick ? bs->W / 8 : bs->W, S = quick ? bs->S / 8 : bs->S;
		int n = quick ? 3 : 9;
		canvas_format fmt;
		scene view[2], shore[2];
		scene_geom vg[2], sg[2];
		memfb *screen;
		render *rd;
		double fresh[16], step, moved;
		int E = 0, moving;
		char err[512];

		if (set_scene(&view[0], bs, err, sizeof(err)) < 0)
			continue;
		view[1] = view[0];
		view[1].V *= 1.05;
		shore[0] = view[0];
		shore[1] = view[1];
		for (int k = 0; k < 2; k++) {
			shore[k].shore_mode = SCENE_SHORE_DISTANCE;
			shore[k].sky_distance = view[0].H;
		}
		if (view_geom(&view[0], bs, W, S, &vg[0]) < 0 ||
		    view_geom(&view[1], bs, W, S, &vg[1]) < 0)
			continue;
		/* no such view (a sky plane behind the eye's shore), or one
		 * whose steps keep its shore row: no figure */
		moving = scene_geom_init(&sg[0], &shore[0], W, S, -1, err,
					 sizeof(err)) == 0 &&
			 scene_geom_init(&sg[1], &shore[1], W, S, -1, err,
					 sizeof(err)) == 0 &&
			 sg[0].shore_row != sg[1].shore_row;
		canvas_format_by_name(bs->format, &fmt);
		screen = memfb_new(W, S, &fmt, 0);
		if (!screen)
			continue;
		fill_sky(&screen->cv);
		rd = NULL;
		for (int k = 0; k < n; k++) {
			double t0 = now_s();
			render *next = render_new(RENDER_ENGINE_FIXED, &view[0],
						  &vg[0], &screen->cv, err,
						  sizeof(err));

			fresh[k] = now_s() - t0;
			render_free(rd);
			rd = next;
			if (!rd)
				break;
		}
		E = rd ? render_above_rows(rd) : 0;
		step = rd ? time_steps(&rd, view, vg, &screen->cv, n) : -1;
		render_free(rd);
		rd = moving ? render_new(RENDER_ENGINE_FIXED, &shore[0], &sg[0],
					 &screen->cv, err, sizeof(err))
			    : NULL;
		moved = rd ? time_steps(&rd, shore, sg, &screen->cv, n) : -1;
		if (step >= 0)
			printf("| %s %dx%d | %.2f | %.0f%% | %.2f | %.0f%% | ",
			       bs->name, W, S, median(fresh, n) * 1e3,
			       100 * median(fresh, n) / budget, step * 1e3,
			       100 * step / budget);
		if (step >= 0 && moved >= 0)
			printf("%.2f | %.0f%% | %d |\n", moved * 1e3,
			       100 * moved / budget, E);
		else if (step >= 0)
			printf("- | - | %d |\n", E);
		fflush(stdout);
		render_free(rd);
		memfb_free(screen);
	}
}

static volatile uint32_t sink;
static char summary[8][400];
static int nsummary;

/* Two render threads against one (the render pool of reflect, as the
 * frame loop drives it): frames of the two taken in turn, each of a pair
 * at the same time, so that both medians see the same machine; and
 * whether the two wrote the same bytes.  Returns 0, or -1 out of memory. */
static int thread_scene(const bscene *bs, int W, int S, int quick, pool *pl[2])
{
	char err[512];
	canvas_format fmt;
	scene sc;
	scene_geom g;
	memfb *screen, *out[2];
	render *rd = NULL;
	double t[2][64], start;
	int n = 0, rc = -1, same;

	canvas_format_by_name(bs->format, &fmt);
	screen = memfb_new(W, S, &fmt, 0);
	out[0] = memfb_new(W, S, &fmt, 0);
	out[1] = memfb_new(W, S, &fmt, 0);
	if (!screen || !out[0] || !out[1])
		goto free_screens;
	rc = 0;
	if (set_scene(&sc, bs, err, sizeof(err)) < 0 ||
	    scene_geom_init(&g, &sc, W, S, -1, err, sizeof(err)) < 0)
		goto free_screens;
	fill_sky(&screen->cv);
	rd = render_new(RENDER_ENGINE_FIXED, &sc, &g, &screen->cv, err, sizeof(err));
	if (!rd)
		goto free_screens;
	start = now_s();
	while (n < 3 || (n < (quick ? 3 : 41) && now_s() - start < 0.6)) {
		sc.time.nsec = (int32_t)(n * 16666667);
		render_set_time(rd, sc.time);
		for (int k = 0; k < 2; k++) {
			int c = (n + k) & 1; /* which goes first alternates */
			double t0;

			render_invalidate(rd); /* every row written */
			t0 = now_s();
			if (pool_frame(pl[c], rd, &out[c]->cv) < 0) {
				rc = -1;
				goto free_render;
			}
			t[c][n] = now_s() - t0;
		}
		n++;
	}
	same = !memcmp(out[0]->cv.pixels, out[1]->cv.pixels,
		       (size_t)S * out[0]->cv.stride);
	{
		double m1 = median(t[0], n), m2 = median(t[1], n);

		printf("| %s %dx%d | %.3f | %.3f | %.2f | %s |\n", bs->name, W, S,
		       m1 * 1e3, m2 * 1e3, m1 / m2, same ? "yes" : "NO");
	}
	fflush(stdout);
free_render:
	render_free(rd);
free_screens:
	memfb_free(screen);
	memfb_free(out[0]);
	memfb_free(out[1]);
	return rc;
}

static void thread_table(int quick)
{
	pool *pl[2] = { pool_new(1), pool_new(2) };

	printf("\n| scene (2 threads over 1, fixed renderer) | 1 thread ms | "
	       "2 threads ms | speed-up | same bytes |\n");
	printf("|---|---|---|---|---|\n");
	for (size_t i = 0; pl[0] && pl[1] && i < sizeof(scenes) / sizeof(scenes[0]); i++) {
		const bscene *bs = &scenes[i];

		if (thread_scene(bs, quick ? bs->W / 8 : bs->W,
				 quick ? bs->S / 8 : bs->S, quick, pl) < 0) {
			fprintf(stderr, "%s: 2 threads against 1: %s\n", bs->name,
				strerror(errno));
			break;
		}
	}
	pool_free(pl[0]);
	pool_free(pl[1]);
}

typedef struct bench_opts {
	int quick;
	int builds; /* --builds: only the table builds */
	const char *only, *only_setting; /* --scene, --renderer, or NULL */
	FILE *data;			 /* --data, or NULL */
} bench_opts;

/* One scene's screens and the two baselines every setting is divided by. */
typedef struct bench_run {
	const bscene *bs;
	int W, S;
	scene sc;
	scene_geom g;
	memfb *screen, *copy;
	double t_memcpy, t_gather, t_ref;
} bench_run;

/* Returns 0, or 2 after the usage line. */
static int parse_args(int argc, char **argv, bench_opts *o, const char **data_path)
{
	for (int a = 1; a < argc; a++) {
		if (!strcmp(argv[a], "--quick"))
			o->quick = 1;
		else if (!strcmp(argv[a], "--builds"))
			o->builds = 1;
		else if (!strcmp(argv[a], "--data") && a + 1 < argc)
			*data_path = argv[++a];
		else if (!strcmp(argv[a], "--scene") && a + 1 < argc)
			o->only = argv[++a];
		else if (!strcmp(argv[a], "--renderer") && a + 1 < argc)
			o->only_setting = argv[++a];
		else {
			fprintf(stderr, "usage: reflect-bench [--quick] [--builds] [--data FILE] [--scene NAME] [--renderer NAME]\n");
			return 2;
		}
	}
	return 0;
}

/* Baselines: the water region's bytes copied, and gathered through a
 * precomputed index (the mirror image: the floor of any renderer that
 * writes these pixels one by one).  Returns 0, or -1 out of memory. */
static int time_baselines(bench_run *r)
{
	int W = r->W, S = r->S, R = r->g.shore_row;
	memfb *screen = r->screen, *copy = r->copy;
	size_t nwater = 0, water_bytes = (size_t)(S - R) * screen->cv.stride;
	uint32_t *gidx = malloc((size_t)W * (size_t)S * sizeof(*gidx));

	if (!gidx)
		return -1;
	for (int j = R; j < S; j++)
		for (int i = 0; i < W; i++)
			gidx[nwater++] = (uint32_t)((2 * R - 1 - j < 0 ? 0 : 2 * R - 1 - j) * W + i);
	TIME_MEDIAN(r->t_memcpy, 0.3, 50,
		    memcpy(canvas_row(&copy->cv, R), canvas_row(&screen->cv, R),
			   water_bytes));
	TIME_MEDIAN(r->t_gather, 0.3, 50, {
		size_t k = 0;

		if (screen->cv.fmt.bpp == 32) {
			const uint32_t *src = (const uint32_t *)(void *)screen->cv.pixels;
			uint32_t *dst = (uint32_t *)(void *)canvas_row(&copy->cv, R);

			for (k = 0; k < nwater; k++)
				dst[k] = src[gidx[k]];
		} else {
			const uint16_t *src = (const uint16_t *)(void *)screen->cv.pixels;
			uint16_t *dst = (uint16_t *)(void *)canvas_row(&copy->cv, R);

			for (k = 0; k < nwater; k++)
				dst[k] = src[gidx[k]];
		}
	});
	sink += copy->cv.pixels[W];
	free(gidx);
	return 0;
}

static void print_row(const bench_opts *o, const bench_run *r, const engine_setting *st,
		      const measure_result *m, double t_frame, double t_build,
		      size_t table_bytes)
{
	const bscene *bs = r->bs;

	printf("| %s %dx%d %s | %s | %.4f | %.2f | %.2f | %.3f%% | "
	       "%.3f%% | %.2f%% | %.2f | %.3f | %.1f | %.1f | %.1f | "
	       "%.2f | %.2f |\n",
	       bs->name, r->W, r->S, bs->format, st->name, m->mean, m->p99,
	       m->max, 100.0 * (double)m->within1 / (double)m->water,
	       100.0 * (double)m->differ / (double)m->water,
	       100.0 * (double)m->excluded / (double)m->water, m->cond_p99,
	       t_frame * 1e3, t_frame / r->t_memcpy, t_frame / r->t_gather,
	       r->t_ref > 0 ? r->t_ref / t_frame : 0, t_build * 1e3,
	       (double)table_bytes / (double)m->water);
	if (o->data)
		fprintf(o->data, "%s %s %.6f %.4f %.4f %.5f %.3f %.3f\n", bs->name,
			st->name, m->mean, m->p99, m->max, t_frame * 1e3,
			t_frame / r->t_memcpy, t_frame / r->t_gather);
	fflush(stdout);
	if (!strncmp(bs->name, "1920x1080", 9) && st->engine == RENDER_ENGINE_FIXED &&
	    st->cos_bits == 14 && !st->acc && nsummary < 8) {
		snprintf(summary[nsummary++], sizeof(summary[0]),
			 "- %s, fixed renderer, one core: %.2f ms a frame "
			 "= %.0f frames/s; %.1f x a memcpy and %.2f x a "
			 "plain gather of the water region; %.1f x faster "
			 "than the reference; table rebuild %.2f ms = "
			 "%.0f%% of a 60 Hz frame (16.7 ms)",
			 bs->name, t_frame * 1e3, 1 / t_frame, t_frame / r->t_memcpy,
			 t_frame / r->t_gather, r->t_ref > 0 ? r->t_ref / t_frame : 0,
			 t_build * 1e3, 100 * t_build / (1.0 / 60));
	}
}

/* One renderer or setting on one scene: its error, then its table build and
 * frame times.  Returns 0, or -1 after a message. */
static int bench_setting(const bench_opts *o, bench_run *r, const engine_setting *st)
{
	char err[512];
	measure_result m;
	double t_frame, t_build;
	render *rd = NULL;
	scene_time t0 = r->sc.time;

	if (measure_compare_setting(st->engine, st->acc, &r->sc, r->W, r->S, -1,
				    st->cos_bits, &m, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s/%s: %s\n", r->bs->name, st->name, err);
		return -1;
	}
	TIME_MEDIAN(t_build, 0.2, 9, {
		render_free(rd);
		rd = render_new(st->engine, &r->sc, &r->g, &r->screen->cv, err,
				sizeof(err));
		if (!rd || (st->acc && render_set_accuracy(rd, st->acc, err,
							  sizeof(err)) < 0)) {
			fprintf(stderr, "%s\n", err);
			render_free(rd);
			return -1;
		}
	});
	if (st->cos_bits)
		render_set_cos_bits(rd, st->cos_bits);
	TIME_MEDIAN(t_frame, o->quick ? 0.05 : 0.5,
		    st->engine == RENDER_ENGINE_REFERENCE ? 3 : 60, {
			    r->sc.time.nsec += 16666667;
			    if (r->sc.time.nsec >= 1000000000) {
				    r->sc.time.nsec -= 1000000000;
				    r->sc.time.sec++;
			    }
			    render_set_time(rd, r->sc.time);
			    /* time the full write: no row skipped for
			     * being unchanged */
			    render_invalidate(rd);
			    render_frame(rd, &r->copy->cv);
		    });
	r->sc.time = t0;
	if (st->engine == RENDER_ENGINE_REFERENCE)
		r->t_ref = t_frame;
	print_row(o, r, st, &m, t_frame, t_build, render_table_bytes(rd));
	render_free(rd);
	return 0;
}

/* Every setting on one scene.  Returns 0, or -1 after a message. */
static int bench_scene(const bench_opts *o, const bscene *bs)
{
	char err[512];
	canvas_format fmt;
	bench_run r = { .bs = bs };
	int rc = -1;

	r.W = o->quick ? bs->W / 8 : bs->W;
	r.S = o->quick ? bs->S / 8 : bs->S;
	if (set_scene(&r.sc, bs, err, sizeof(err)) < 0)
		return -1;
	r.sc.time.sec = 12345;
	canvas_format_by_name(bs->format, &fmt);
	if (scene_geom_init(&r.g, &r.sc, r.W, r.S, -1, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s: %s\n", bs->name, err);
		return -1;
	}
	r.screen = memfb_new(r.W, r.S, &fmt, 0);
	r.copy = memfb_new(r.W, r.S, &fmt, 0);
	if (!r.screen || !r.copy)
		goto free_screens;
	fill_sky(&r.screen->cv);
	if (time_baselines(&r) < 0)
		goto free_screens;
	for (size_t e = 0; e < sizeof(settings) / sizeof(settings[0]); e++) {
		const engine_setting *st = &settings[e];

		if (o->only_setting && strcmp(o->only_setting, st->name))
			continue;
		if (st->engine == RENDER_ENGINE_FIXED && st->cos_bits < 14 &&
		    r.W * r.S > 1000000)
			continue; /* settings are compared on the small screens */
		if (st->acc && r.W * r.S > 3000000)
			continue; /* and the accuracy settings up to 1920x1080 */
		if (bench_setting(o, &r, st) < 0)
			goto free_screens;
	}
	rc = 0;
free_screens:
	memfb_free(r.screen);
	memfb_free(r.copy);
	return rc;
}

int main(int argc, char **argv)
{
	bench_opts o = { 0 };
	const char *data_path = NULL;

	if (parse_args(argc, argv, &o, &data_path))
		return 2;
	if (data_path && !(o.data = fopen(data_path, "w"))) {
		perror(data_path);
		return 1;
	}
	if (o.builds) {
		build_table(o.quick);
		return 0;
	}
	if (o.data)
		fprintf(o.data, "# scene setting mean_px p99_px max_px frame_ms "
				"x_memcpy x_gather\n");

	printf("| scene | renderer | mean px | p99 px | max px | within 1 px | "
	       "differ | excl. | cond. p99 | frame ms | x memcpy | x gather | "
	       "x reference | build ms | table bytes per water px |\n");
	printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
	for (size_t s = 0; s < sizeof(scenes) / sizeof(scenes[0]); s++) {
		if (o.only && strcmp(o.only, scenes[s].name))
			continue;
		if (bench_scene(&o, &scenes[s]) < 0)
			return 1;
	}
	if (nsummary) {
		printf("\n");
		for (int k = 0; k < nsummary; k++)
			printf("%s\n", summary[k]);
	}
	if (!o.only && !o.only_setting) {
		build_table(o.quick);
		stage_table(o.quick);
		thread_table(o.quick);
		extreme_table();
	}
	if (o.data)
		fclose(o.data);
	return 0;
}
