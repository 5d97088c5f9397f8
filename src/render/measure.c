/*
 * measure.c - the error figures of docs/accuracy.md and the tests.
 */
#include "render/measure.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pixels/memfb.h"
#include "render/condition.h"
#include "render/reference.h"
#include "render/render.h"

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

/* Excluded: a fallback or a clamp decided it (docs/model.md §10.2); the
 * virtual rows above the sky (§5.8) are positions like any other. */
int measure_excluded(const reference *ref, const scene_geom *g,
		     const reference_sample *s)
{
	double fi, fj;

	if (s->kind != REF_WATER)
		return 1;
	fi = floor(s->su + g->W / 2.0);
	fj = floor(g->S / 2.0 - s->sw);
	return fi < 0 || fi > g->W - 1 || fj < -reference_above_rows(ref) ||
	       fj > reference_first_water_row(ref, s->si) - 1;
}

int measure_compare(render_engine engine, const scene *sc, int W, int S,
		    int sky_end, unsigned cos_bits, measure_result *out,
		    char *err, size_t errlen)
{
	return measure_compare_setting(engine, RENDER_ACCURACY_EXACT, sc, W, S,
				       sky_end, cos_bits, out, err, errlen);
}

int measure_compare_setting(render_engine engine, render_accuracy acc,
			    const scene *sc, int W, int S, int sky_end,
			    unsigned cos_bits, measure_result *out, char *err,
			    size_t errlen)
{
	canvas_format fmt;
	scene_geom g;
	condition cd;
	memfb *screen = NULL;
	render *rd = NULL;
	reference *ref = NULL;
	int32_t *map = NULL;
	double *errs = NULL, *cond = NULL;
	size_t n = 0, k = 0;
	int rc = -1;

	memset(out, 0, sizeof(*out));
	if (scene_geom_init(&g, sc, W, S, sky_end, err, errlen) < 0)
		return -1;
	canvas_format_by_name("xrgb8888", &fmt);
	screen = memfb_new(W, S, &fmt, 0);
	ref = reference_new(sc, &g);
	map = malloc((size_t)W * (size_t)S * sizeof(*map));
	errs = malloc((size_t)W * (size_t)S * sizeof(*errs));
	cond = malloc((size_t)W * (size_t)S * sizeof(*cond));
	if (!screen || !ref || !map || !errs || !cond) {
		snprintf(err, errlen, "out of memory");
		goto free_all;
	}
	rd = render_new(engine, sc, &g, &screen->cv, err, errlen);
	if (!rd)
		goto free_all;
	if (cos_bits)
		render_set_cos_bits(rd, cos_bits);
	if (acc && render_set_accuracy(rd, acc, err, errlen) < 0)
		goto free_all;
	render_samples(rd, map);
	if (condition_init(&cd, sc, &g, ref) < 0) {
		snprintf(err, errlen, "out of memory");
		goto free_all;
	}
	for (int j = 0; j < S; j++)
		for (int i = 0; i < W; i++) {
			reference_sample s;
			int32_t m = map[(size_t)j * W + i];
			double e;

			if (reference_sample_at(ref, i, j, &s) == REF_SKY)
				continue;
			out->water++;
			if (m < 0) {
				e = INFINITY; /* the renderer missed a water pixel */
			} else {
				double di = m % W - s.si,
				       dj = m / W - render_above_rows(rd) - s.sj;

				e = sqrt(di * di + dj * dj);
			}
			out->differ += e > 0;
			out->within1 += e <= 1;
			if (e > out->max_all)
				out->max_all = e;
			if (measure_excluded(ref, &g, &s)) {
				out->excluded++;
				continue;
			}
			cond[n] = condition_at(&cd, i, j);
			errs[n++] = e;
		}
	qsort(errs, n, sizeof(*errs), cmp_double);
	for (k = 0; k < n; k++)
		out->mean += errs[k];
	if (n) {
		out->mean /= (double)n;
		out->p99 = errs[(size_t)((double)(n - 1) * 0.99)];
		out->max = errs[n - 1];
		qsort(cond, n, sizeof(*cond), cmp_double);
		out->cond_p99 = cond[(size_t)((double)(n - 1) * 0.99)];
	}
	rc = 0;
	condition_free(&cd);
free_all:
	render_free(rd);
	reference_free(ref);
	memfb_free(screen);
	free(map);
	free(errs);
	free(cond);
	return rc;
}
