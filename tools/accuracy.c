/*
 * accuracy.c - reflect-accuracy: the accuracy claim of docs/model.md §10.4
 * on random scenes, for make check and make report.
 *
 *   reflect-accuracy [--scenes N] [--seed S] [--only K] [--pixels P]
 *
 * Scene k of a run comes from its own generator, seeded by (seed, k), and
 * is one of: any screen from 2x2 to 2000x2000 (sizes log-uniform), either
 * projection, 0 to 8 waves of any steepness, distances and heights from
 * 1 mm to 1e7 m, sky distances up to 1e9 m, any fov and any time.
 * Even-numbered scenes use seed 1, the same every run; odd-numbered ones
 * use --seed, or REFLECT_ACCURACY_SEED, or else a seed new each run, which
 * is printed: `--seed S --only K` (or the printed options, given to
 * reflect) repeats a scene.  Scenes are drawn until N (320) are; a scene
 * the model refuses is counted, and its reason checked.  Each drawn scene
 * is rendered by the fixed and float renderers, and by the fixed one at
 * its coarser settings (each held to its own bound, docs/model.md §10.7),
 * and at most P (20000) pixels of it (a fixed stride through the screen)
 * are held to the claim against the reference by the sample each shows
 * (the saved sky's pixel or virtual row, docs/model.md §5.8).  Scene k
 * takes the rule clamp, extend or mirror by k mod 3.  The figures are
 * Markdown; the last line is "N passed, N failed", one test a scene.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/clock.h"
#include "base/pi.h"
#include "pixels/memfb.h"
#include "render/condition.h"
#include "render/measure.h"
#include "render/reference.h"
#include "render/render.h"
#include "scene/scene.h"

#define NKV 16

/* A scene as the options that make it, for the scene setters and for
 * the line that repeats it. */
typedef struct rscene {
	char kv[NKV][96];
	int nkv, W, S;
	int choose_eye; /* no height given: the program may choose one */
} rscene;

static uint64_t mix(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15ull);

	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

static double uni(uint64_t *s)
{
	return (double)(mix(s) >> 11) * (1.0 / 9007199254740992.0);
}

static double logu(uint64_t *s, double lo, double hi)
{
	return lo * pow(hi / lo, uni(s));
}

static void add(rscene *r, const char *key, const char *value)
{
	snprintf(r->kv[r->nkv++], sizeof(r->kv[0]), "%s=%s", key, value);
}

/* A number with `digits` significant digits. */
static void addn(rscene *r, const char *key, int digits, double v)
{
	snprintf(r->kv[r->nkv++], sizeof(r->kv[0]), "%s=%.*g", key, digits, v);
}

static void gen_waves(rscene *r, uint64_t *s)
{
	int n = (int)(uni(s) * (SCENE_MAX_WAVES + 1));

	add(r, "waves", "none");
	for (int k = 0; k < n; k++) {
		double l = logu(s, 1e-5, 1e6);
		double steep = uni(s) < 0.1 ? logu(s, 0.3, 3) : logu(s, 1e-6, 0.3);
		double a = fmin(100, steep * l / (2 * PI));
		int m = snprintf(r->kv[r->nkv], sizeof(r->kv[0]),
				 "wave=%.6g,%.6g,%.4g,%.4g", a, l, uni(s) * 360,
				 uni(s) * 360);

		if (m > 0)
			r->nkv++;
	}
}

/* Random scene k of seed `seed`. */
static void gen_scene(uint64_t seed, int k, rscene *r)
{
	uint64_t s = seed * 0x2545f4914f6cdd1dull + (uint64_t)k;
	double x, H;

	mix(&s);
	memset(r, 0, sizeof(*r));
	r->W = (int)lround(logu(&s, 2, 2000));
	r->S = (int)lround(logu(&s, 2, 2000));
	add(r, "projection", uni(&s) < 0.5 ? "sphere" : "rectilinear");
	x = uni(&s);
	addn(r, "fov", 6,
	     x < 0.15 ? 1 + 9 * uni(&s) : x < 0.3 ? 160 + 10 * uni(&s) : 1 + 169 * uni(&s));
	H = logu(&s, 1e-3, 1e7);
	addn(r, "distance", 6, H);
	if (uni(&s) < 0.15)
		r->choose_eye = 1;
	else
		addn(r, "height", 6, logu(&s, 1e-3, 1e7));
	x = uni(&s);
	if (x < 0.3)
		addn(r, "shore", 10, floor(1 + uni(&s) * (r->S - 1)));
	else if (x < 0.55)
		addn(r, "sky-distance", 17,
		     fmin(1e9, -H + logu(&s, 1e-6, 1e3) * H));
	gen_waves(r, &s);
	x = uni(&s);
	addn(r, "time", 17,
	     x < 0.3 ? 0 : x < 0.6 ? 1000 * uni(&s)
			: (uni(&s) < 0.5 ? -1 : 1) * logu(&s, 1e-3, 9e15));
	/* by the scene's number, so that the draw above is what it was */
	add(r, "above", k % 3 == 0 ? "clamp" : k % 3 == 1 ? "extend" : "mirror");
}

static void print_scene(const rscene *r, int k, FILE *f)
{
	fprintf(f, "scene %d: %dx%d", k, r->W, r->S);
	for (int n = 0; n < r->nkv; n++) {
		const char *eq = strchr(r->kv[n], '=');

		fprintf(f, " --%.*s %s", (int)(eq - r->kv[n]), r->kv[n], eq + 1);
	}
	fputc('\n', f);
}

/* The scene, or -1 if a setter refuses a value (a generator bug). */
static int make_scene(const rscene *r, scene *sc, char *err, size_t errlen)
{
	scene_defaults(sc);
	for (int n = 0; n < r->nkv; n++) {
		char key[64];
		const char *eq = strchr(r->kv[n], '=');

		snprintf(key, sizeof(key), "%.*s", (int)(eq - r->kv[n]), r->kv[n]);
		if (scene_set(sc, key, eq + 1, err, errlen))
			return -1;
	}
	if (r->choose_eye) {
		char note[256];

		scene_choose_eye(sc, r->W, r->S, -1, note, sizeof(note));
	}
	return 0;
}

/*
 * Whether a refusal's reason is true of the scene: one line, not a
 * failure to allocate, and for the shore row's refusals (the ones random
 * scenes meet), the row and window of docs/model.md §4 computed here
 * apart from scene.c.
 */
static int refusal_true(const scene *sc, int W, int S, const char *why)
{
	double F, ws, ts, pitch = atan2(sc->V, sc->H), fov = sc->fov_deg * PI / 180;
	int R = sc->shore_mode == SCENE_SHORE_ROW ? sc->shore_row : S / 2;

	if (!*why || strchr(why, '\n') || strstr(why, "memory"))
		return 0;
	F = sc->projection == SCENE_SPHERE ? W / 2.0 / (fov / 2)
					   : W / 2.0 / tan(fov / 2);
	ws = S / 2.0 - R;
	ts = sc->projection == SCENE_SPHERE ? ws / F : atan(ws / F);
	if (strstr(why, "is outside the screen"))
		return R < 1 || R > S - 1;
	if (strstr(why, "at or above the vanishing line"))
		return !(pitch - ts > 0);
	if (strstr(why, "below the point straight under the eye"))
		return !(pitch - ts < PI / 2);
	if (strstr(why, "too close to the vanishing line"))
		return pitch - ts > 0 && !(sc->V / tan(pitch - ts) - sc->H <= 1e12);
	if (strstr(why, "(the sky must be in front of the eye)"))
		return sc->shore_mode == SCENE_SHORE_DISTANCE &&
		       !(sc->sky_distance > -sc->H);
	if (strstr(why, "too close to the eye's"))
		return sc->shore_mode != SCENE_SHORE_DISTANCE ||
		       !(sc->sky_distance + sc->H > 1e-9 * sc->H);
	if (strstr(why, "puts the shore above the top") ||
	    strstr(why, "puts the shore below the bottom"))
		return sc->shore_mode == SCENE_SHORE_DISTANCE;
	return 0; /* a refusal random scenes should not meet */
}

#define EBINS 4097

/* Per renderer, over every scene. */
typedef struct tally {
	size_t checked, excluded, ill, unbounded;
	size_t virt;            /* checked pixels whose sample is a virtual row */
	size_t by_err[5];       /* per-axis error 0, 1, 2, 3 .. 9, 10 or more */
	size_t hist[EBINS];     /* per-axis error in px, the last bin beyond */
	size_t bad_a, bad_b;    /* pixels breaking (a), (b) */
	double max_well, max_excess, max_err;
	char worst[320];        /* the pixel of max_err */
} tally;

/* Log-spaced bins of the conditioning, 1e-9 .. 1e6 px, then infinity. */
#define CBINS 152
static size_t cond_hist[CBINS];

static int cond_bin(double c)
{
	if (isinf(c))
		return CBINS - 1;
	if (c < 1e-9)
		return 0;
	if (c >= 1e6)
		return CBINS - 2;
	return 1 + (int)(10 * log10(c / 1e-9));
}

static double bin_edge(int b)
{
	return b == CBINS - 1 ? HUGE_VAL : b == 0 ? 1e-9 : 1e-9 * pow(10, b / 10.0);
}

/* The renderers held to the claim: the two engines, and the fixed
 * engine's coarser settings to theirs (docs/model.md §10.7). */
typedef struct held {
	const char *name;
	render_engine engine;
	render_accuracy acc;
} held;

static const held engines[] = {
	{ "fixed", RENDER_ENGINE_FIXED, RENDER_ACCURACY_EXACT },
	{ "float", RENDER_ENGINE_FLOAT, RENDER_ACCURACY_EXACT },
	{ "fixed-half-rate", RENDER_ENGINE_FIXED, RENDER_ACCURACY_HALF_RATE },
	{ "fixed-first-order", RENDER_ENGINE_FIXED, RENDER_ACCURACY_FIRST_ORDER },
	{ "fixed-first-order-half-rate", RENDER_ENGINE_FIXED,
	  RENDER_ACCURACY_FIRST_ORDER_HALF_RATE },
};
#define NENG ((int)(sizeof(engines) / sizeof(engines[0])))

/* A setting's bound at one screen row (render_accuracy_bound). */
typedef struct row_bound {
	double ex, ey, pos;
} row_bound;

/*
 * Renderer e's samples of sc: the saved sky's pixel (j' + E) W + i' that
 * each water pixel shows, as the frame draws it (render_samples), -1 for
 * sky; E is the virtual rows above the sky (docs/model.md §5.8).  The
 * index, not the colour: a virtual row of extend is no sky pixel, and
 * two of its rows may have one colour.  With each row's bound of its
 * setting in rb.  0, or -1 with a message.
 */
static int draw(const held *e, const scene *sc, const scene_geom *g,
		int32_t *out, int *above, row_bound *rb, char *err,
		size_t errlen)
{
	canvas_format fmt;
	memfb *fb;
	render *rd;

	canvas_format_by_name("xrgb8888", &fmt);
	fb = memfb_new(g->W, g->S, &fmt, 0);
	if (!fb) {
		snprintf(err, errlen, "out of memory");
		return -1;
	}
	rd = render_new(e->engine, sc, g, &fb->cv, err, errlen);
	if (!rd || render_set_accuracy(rd, e->acc, err, errlen) < 0) {
		render_free(rd);
		memfb_free(fb);
		return -1;
	}
	render_samples(rd, out);
	for (int j = 0; j < g->S; j++)
		render_accuracy_bound(rd, j, &rb[j].ex, &rb[j].ey, &rb[j].pos);
	*above = render_above_rows(rd);
	render_free(rd);
	memfb_free(fb);
	return 0;
}

/* One pixel against the claim: per-axis error d with conditioning c. */
static int hold(tally *t, double d, double c, const char *where)
{
	int bad = 0;

	t->by_err[d == 0 ? 0 : d == 1 ? 1 : d == 2 ? 2 : d < 10 ? 3 : 4]++;
	t->hist[d < EBINS - 1 ? (int)d : EBINS - 1]++;
	if (c < 1) {
		if (d > t->max_well)
			t->max_well = d;
		bad |= d > 1;
		t->bad_a += d > 1;
	}
	if (d - c > t->max_excess)
		t->max_excess = d - c;
	bad |= d > c + 1;
	t->bad_b += d > c + 1;
	if (d > t->max_err) {
		t->max_err = d;
		snprintf(t->worst, sizeof(t->worst), "%s, conditioning %.3g px",
			 where, c);
	}
	return bad;
}

/* Scene k on its screen: the pixels of a stride through it.  Returns the
 * number of pixels breaking the claim, or -1 with a message in err. */
static int check_scene(const rscene *r, int k, const scene *sc,
		       const scene_geom *g, size_t pixels, tally *t,
		       char *err, size_t errlen)
{
	size_t n = (size_t)g->W * (size_t)g->S, stride = (n + pixels - 1) / pixels;
	int32_t *map[NENG];
	row_bound *rb[NENG];
	int above[NENG], nomem = 0;
	reference *ref = reference_new(sc, g);
	condition cd;
	int bad = 0, rc = -1;

	for (int e = 0; e < NENG; e++) {
		map[e] = malloc(n * sizeof(int32_t));
		rb[e] = malloc((size_t)g->S * sizeof(row_bound));
		nomem |= !map[e] || !rb[e];
	}
	if (stride > 1 && stride % (size_t)g->W == 0)
		stride++; /* not the same columns on every row */
	if (nomem || !ref) {
		snprintf(err, errlen, "out of memory");
		goto free_all;
	}
	for (int e = 0; e < NENG; e++)
		if (draw(&engines[e], sc, g, map[e], &above[e], rb[e], err,
			 errlen) < 0)
			goto free_all;
	if (condition_init(&cd, sc, g, ref) < 0) {
		snprintf(err, errlen, "out of memory");
		goto free_all;
	}
	for (size_t p = (size_t)k % stride; p < n; p += stride) {
		int i = (int)(p % (size_t)g->W), j = (int)(p / (size_t)g->W);
		reference_sample s;
		double c0, c, wx = 0, wy = 0, cw = 0;

		if (reference_sample_at(ref, i, j, &s) == REF_SKY)
			continue;
		if (measure_excluded(ref, g, &s)) {
			for (int e = 0; e < NENG; e++)
				t[e].excluded++;
			continue;
		}
		c0 = condition_at(&cd, i, j);
		cond_hist[cond_bin(c0)]++;
		for (int e = 0; e < NENG; e++) {
			int32_t v = map[e][p];
			int si = v < 0 ? 0 : v % g->W,
			    sj = v < 0 ? 0 : v / g->W - above[e];
			/* a column without sky (R = 0) has its row 0 as its
			 * clamped sample, as in the reference (§5.7) */
			int top = reference_first_water_row(ref, si);
			double d = v < 0 || sj >= (top > 1 ? top : 1) ||
					   above[e] != reference_above_rows(ref)
					   ? HUGE_VAL
					   : fmax(abs(si - s.si), abs(sj - s.sj));
			char where[200];

			/* the setting's own bound (docs/model.md §10.7): the box
			 * widened by its slope error, plus its position error */
			c = c0;
			if (rb[e][j].ex > 0 || rb[e][j].ey > 0) {
				if (rb[e][j].ex != wx || rb[e][j].ey != wy) {
					wx = rb[e][j].ex;
					wy = rb[e][j].ey;
					cw = condition_at_widened(&cd, i, j, wx, wy);
				}
				c = cw;
			}
			c += rb[e][j].pos;
			snprintf(where, sizeof(where),
				 "scene %d pixel (%d, %d): (%d, %d) for (%d, %d)",
				 k, i, j, si, sj, s.si, s.sj);
			t[e].checked++;
			t[e].virt += s.sj < 0;
			t[e].ill += c >= 1;
			t[e].unbounded += isinf(c);
			if (hold(&t[e], d, c, where)) {
				if (!bad)
					print_scene(r, k, stdout);
				if (bad < 6)
					printf("FAIL %s %s, conditioning %.3g px\n",
					       engines[e].name, where, c);
				bad++;
			}
		}
	}
	rc = bad;
	condition_free(&cd);
free_all:
	reference_free(ref);
	for (int e = 0; e < NENG; e++) {
		free(map[e]);
		free(rb[e]);
	}
	return rc;
}

/* The conditioning below which a share q of the checked pixels lies (the
 * upper edge of its bin). */
static double cond_quantile(double q)
{
	size_t total = 0, run = 0;

	for (int b = 0; b < CBINS; b++)
		total += cond_hist[b];
	for (int b = 0; b < CBINS; b++) {
		run += cond_hist[b];
		if ((double)run >= q * (double)total)
			return bin_edge(b + 1 < CBINS ? b + 1 : b);
	}
	return 0;
}

/* The error per axis below which a share q of the checked pixels lies
 * ("more" past the histogram). */
static void err_quantile(const tally *t, double q, char *out, size_t len)
{
	size_t run = 0;

	for (int b = 0; b < EBINS; b++) {
		run += t->hist[b];
		if ((double)run >= q * (double)t->checked) {
			if (b == EBINS - 1)
				snprintf(out, len, "more");
			else
				snprintf(out, len, "%d", b);
			return;
		}
	}
	snprintf(out, len, "-");
}

/* One row of the summary: a label, then per renderer a field. */
#define ROW(label, fmt, expr)                                            \
	do {                                                             \
		printf("| %s |", label);                                 \
		for (int e = 0; e < NENG; e++)                           \
			printf(" " fmt " |", expr);                      \
		printf("\n");                                            \
	} while (0)

static void summary(const tally *t, int checked, int refused)
{
	static const double qs[4] = { 0.99, 0.999, 0.9999, 0.99999 };
	static const char *const err_names[5] = { "0 px", "1 px", "2 px",
						  "3 .. 9 px", "10 px or more" };
	char label[96];

	printf("\n| random scenes: %d drawn, %d refused |", checked, refused);
	for (int e = 0; e < NENG; e++)
		printf(" %s |", engines[e].name);
	printf("\n|---|");
	for (int e = 0; e < NENG; e++)
		printf("---|");
	printf("\n");
	ROW("pixels held to the claim", "%zu", t[e].checked);
	ROW("of which the reference samples a row above the top (§5.8)", "%zu",
	    t[e].virt);
	ROW("excluded (docs/model.md §10.2)", "%zu", t[e].excluded);
	for (int b = 0; b < 5; b++) {
		snprintf(label, sizeof(label), "error per axis %s", err_names[b]);
		ROW(label, "%.4f%%",
		    100.0 * (double)t[e].by_err[b] /
			    (double)(t[e].checked + !t[e].checked));
	}
	for (int k = 0; k < 4; k++) {
		printf("| error per axis, %g %% of pixels within |", 100 * qs[k]);
		for (int e = 0; e < NENG; e++) {
			char a[16];

			err_quantile(&t[e], qs[k], a, sizeof(a));
			printf(" %s px |", a);
		}
		printf("\n");
	}
	ROW("conditioning >= 1 px (with a setting: its bound, docs/model.md §10.7)",
	    "%zu", t[e].ill);
	ROW("of which unbounded (a case or a saturation within reach)", "%zu",
	    t[e].unbounded);
	ROW("largest error where conditioning < 1 px", "%.0f px", t[e].max_well);
	ROW("largest error less conditioning", "%.3f px", t[e].max_excess);
	ROW("pixels breaking (a): error > 1 px, conditioning < 1 px", "%zu",
	    t[e].bad_a);
	ROW("pixels breaking (b): error > conditioning + 1 px", "%zu", t[e].bad_b);
	printf("\nConditioning of the checked pixels, px (upper edges of "
	       "tenth-of-a-decade bins): p50 %.3g, p90 %.3g, p99 %.3g, "
	       "p99.9 %.3g, p99.99 %.3g.\n",
	       cond_quantile(0.5), cond_quantile(0.9), cond_quantile(0.99),
	       cond_quantile(0.999), cond_quantile(0.9999));
	for (int e = 0; e < NENG; e++)
		if (t[e].max_err > 0)
			printf("Largest error, %s: %.0f px, %s.\n", engines[e].name,
			       t[e].max_err, t[e].worst);
}

static int parse_args(int argc, char **argv, int *nscenes, uint64_t *seed,
		      int *only, size_t *pixels)
{
	const char *env = getenv("REFLECT_ACCURACY_SEED");

	*seed = env && *env ? strtoull(env, NULL, 10)
			    : (clock_mono_ns() ^ ((uint64_t)getpid() << 32)) % 1000000000;
	for (int a = 1; a + 1 < argc; a += 2) {
		if (!strcmp(argv[a], "--scenes"))
			*nscenes = atoi(argv[a + 1]);
		else if (!strcmp(argv[a], "--seed"))
			*seed = strtoull(argv[a + 1], NULL, 10);
		else if (!strcmp(argv[a], "--only"))
			*only = atoi(argv[a + 1]);
		else if (!strcmp(argv[a], "--pixels"))
			*pixels = (size_t)atol(argv[a + 1]);
		else
			return -1;
	}
	if (argc % 2 == 0 || *nscenes < 2 || *pixels < 1)
		return -1;
	return 0;
}

int main(int argc, char **argv)
{
	int nscenes = 320, only = -1, checked = 0, refused = 0, passed = 0,
	    failed = 0;
	size_t pixels = 20000;
	uint64_t seed;
	tally t[NENG];

	if (parse_args(argc, argv, &nscenes, &seed, &only, &pixels) < 0) {
		fprintf(stderr, "usage: reflect-accuracy [--scenes N] [--seed S] "
				"[--only K] [--pixels P]\n");
		return 2;
	}
	memset(t, 0, sizeof(t));
	printf("Scenes until %d are drawn: even-numbered ones from seed 1, "
	       "odd-numbered ones from seed %llu (REFLECT_ACCURACY_SEED=%llu "
	       "repeats them).\n",
	       nscenes, (unsigned long long)seed, (unsigned long long)seed);
	for (int k = 0; checked < nscenes && k < 10 * nscenes; k++) {
		rscene r;
		scene sc;
		scene_geom g;
		char err[512];
		int bad;

		if (only >= 0 && k != only)
			continue;
		gen_scene(k % 2 ? seed : 1, k, &r);
		if (only >= 0)
			print_scene(&r, k, stdout);
		if (make_scene(&r, &sc, err, sizeof(err)) < 0) {
			print_scene(&r, k, stdout);
			printf("FAIL a setter refused it: %s\n", err);
			failed++;
			continue;
		}
		if (scene_geom_init(&g, &sc, r.W, r.S, -1, err, sizeof(err)) < 0) {
			refused++;
			if (refusal_true(&sc, r.W, r.S, err)) {
				passed++;
				continue;
			}
			print_scene(&r, k, stdout);
			printf("FAIL refused with a reason not true of it: %s\n", err);
			failed++;
			continue;
		}
		checked++;
		bad = check_scene(&r, k, &sc, &g, pixels, t, err, sizeof(err));
		if (bad < 0) {
			print_scene(&r, k, stdout);
			printf("FAIL %s\n", err);
		}
		if (bad) {
			failed++;
			printf("not ok scene %d: %d pixels break the claim\n", k, bad);
		} else {
			passed++;
		}
		fflush(stdout);
	}
	summary(t, checked, refused);
	if (only < 0 && checked < nscenes) {
		printf("FAIL only %d scenes drawn (%d asked)\n", checked, nscenes);
		failed++;
	}
	printf("%d passed, %d failed\n", passed, failed);
	return failed ? 1 : 0;
}
