/*
 * The fast renderers against the reference: the accuracy bound of issue 3
 * on the report's scenes, the constant tables against libm, and the
 * stiff and extreme cases (no overflow, no sample outside the saved sky, no
 * write outside the water).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixed.h"
#include "measure.h"
#include "memfb.h"
#include "reference.h"
#include "render.h"
#include "test.h"
#include "testutil.h"

#define PI 3.14159265358979323846

TEST(fixed_tables_match_libm)
{
	double worst = 0;

	for (int k = 0; k < FX_COS_SIZE; k++) {
		double want = cos(2 * PI * k / FX_COS_SIZE) * 16384;

		CHECKF(fabs(fx_cos_table[k] - want) <= 0.5 + 1e-9, "cos %d", k);
	}
	for (int k = 0; k <= FX_ATAN_SIZE; k++) {
		double want = atan((double)k / FX_ATAN_SIZE) / (2 * PI) * 4294967296.0;

		CHECKF(fabs((double)fx_atan_table[k] - want) <= 0.5 + 1e-6,
		       "atan %d", k);
	}
	for (int k = 1; k <= FX_ATANR_SIZE; k++) {
		double s = (double)k * FX_ATANR_RANGE / FX_ATANR_SIZE;
		double want = atan(sqrt(s)) / sqrt(s) * (1 << 30);

		if (fabs(fx_atanr_table[k] - want) > worst)
			worst = fabs(fx_atanr_table[k] - want);
	}
	CHECKF(worst <= 0.5 + 1e-6, "atanr worst %g", worst);
}

typedef struct acc_case {
	const char *name;
	const char *kv[8];
	int W, S;
} acc_case;

/* The report's scenes, smaller where the reference would be slow. */
static const acc_case acc_cases[] = {
	{ "calm", { "waves=none", NULL }, 320, 200 },
	{ "gentle", { NULL }, 320, 200 },
	{ "steep", { "waves=none", "wave=0.08,1.0,80", "wave=0.04,0.5,130", NULL },
	  320, 200 },
	{ "grazing", { "height=0.3", "distance=200", NULL }, 320, 200 },
	{ "far-shore", { "height=2", "distance=30", "sky-distance=20000", NULL },
	  320, 200 },
	{ "sphere", { "projection=sphere", "fov=120", NULL }, 320, 200 },
	{ "wide", { "fov=160", "height=3", NULL }, 320, 200 },
	{ "narrow", { "fov=5", "distance=300", "height=2", "shore=120", NULL },
	  320, 200 },
	{ "down", { "distance=0.2", "height=5", "fov=90", NULL }, 320, 200 },
	{ "odd", { NULL }, 23, 7 },
};

static void check_accuracy(opt_renderer engine)
{
	for (size_t k = 0; k < ARRAY_LEN(acc_cases); k++) {
		const acc_case *c = &acc_cases[k];
		measure_result m;
		scene sc;
		char err[256];

		tu_scene(&sc, c->kv);
		sc.time.sec = 7;
		if (measure_compare(engine, &sc, c->W, c->S, -1, 0, &m, err,
				    sizeof(err)) < 0) {
			test_fail(__FILE__, __LINE__, "%s: %s", c->name, err);
			continue;
		}
		/* issue 3: <= 1 px on 99.5 % of the water, <= 2 px outside
		 * fallbacks and clamps */
		CHECKF((double)m.within1 >= 0.995 * (double)m.water,
		       "%s %s: only %zu of %zu within 1 px", render_engine_name(engine),
		       c->name, m.within1, m.water);
		CHECKF(m.max <= 2, "%s %s: max error %.2f px (mean %.4f p99 %.2f)",
		       render_engine_name(engine), c->name, m.max, m.mean, m.p99);
	}
}

TEST(fixed_accuracy_against_reference)
{
	check_accuracy(OPT_RENDER_FIXED);
}

TEST(float_accuracy_against_reference)
{
	check_accuracy(OPT_RENDER_FLOAT);
}
