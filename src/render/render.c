/*
 * render.c - the saved sky and the dispatch to an engine.
 *
 * The fixed and float engines share the per-viewpoint tables; a calm scene
 * (no waves) is one precomputed gather, which the fixed engine builds for
 * both (render_describe says so); a scene without tint never unpacks a
 * pixel (gather.c).
 */
#include "render/render.h"
#include "base/clock.h"
#include "base/err.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/above.h"
#include "render/gather.h"
#include "pixels/memfb.h"
#include "render/reference.h"
#include "render/fixed/approx.h"
#include "render/fixed/fixed.h"
#include "render/float.h"
#include "render/simd.h"
#include "render/tables.h"

/* Per-thread working memory for the bands of rows it renders. */
struct render_scratch {
	uint32_t *idx;  /* one row of gather indices */
	uint16_t *refl; /* one row of Fresnel reflectances, Q8 */
	engine_stats st;
	uint64_t blended;
	uint64_t rows_skipped;
	uint64_t ns_gather; /* with stage timing */
};

/* row_gen values: what a page's row was last written from. */
#define GEN_UNKNOWN 0 /* nothing known: write it */
#define GEN_STILL 1   /* a row that is the same at every time */

struct render {
	render_engine engine;
	simd_set simd; /* the table engines' kernels (REFLECT_KERNEL) */
	char desc[64]; /* render_describe */
	scene sc;
	scene_geom g;
	memfb *sky;     /* the virtual rows above.h adds, then the sky rows */
	int above;      /* how many virtual rows */
	reference *ref; /* reference engine */
	tables *tab;    /* fixed and float engines */
	rfixed_frame fr;
	rfloat_frame ffr;
	render_accuracy accuracy;
	rfixed_approx *approx; /* NULL: the exact default */
	unsigned cos_bits;
	render_scratch *main; /* the calling thread's scratch */
	unsigned engine_flags; /* ENGINE_TIME_STAGES ... for the engines */
	render_stats stats;
	/* Rows not rewritten when unchanged: per page (the canvas memory a
	 * frame goes to), the generation of the inputs each row was last
	 * written from (row_gen_for); 8 bytes per row and page. */
	const void *page[2];
	uint64_t *row_gen[2];
	int cur_page;
	uint64_t gen; /* of the current time; > GEN_STILL */
};

render_scratch *render_scratch_new(const render *rd)
{
	render_scratch *sc = calloc(1, sizeof(*sc));

	if (!sc)
		return NULL;
	sc->idx = malloc((size_t)rd->g.W * sizeof(*sc->idx));
	sc->refl = malloc((size_t)rd->g.W * sizeof(*sc->refl));
	if (!sc->idx || !sc->refl) {
		render_scratch_free(sc);
		return NULL;
	}
	return sc;
}

void render_scratch_free(render_scratch *sc)
{
	if (!sc)
		return;
	free(sc->idx);
	free(sc->refl);
	free(sc);
}

const char *const render_accuracy_names[] = { "exact", "half-rate",
					      "first-order",
					      "first-order-half-rate", NULL };

const char *render_engine_name(render_engine engine)
{
	switch (engine) {
	case RENDER_ENGINE_FIXED:
		return "fixed";
	case RENDER_ENGINE_FLOAT:
		return "float";
	case RENDER_ENGINE_REFERENCE:
		return "reference";
	}
	return "?";
}

/* The engine, its kernels, and whether calm water bypasses both. */
static void describe(render *rd)
{
	const char *k = simd_name(rd->simd);

	if (rd->engine == RENDER_ENGINE_REFERENCE)
		snprintf(rd->desc, sizeof(rd->desc), "reference");
	else if (rd->tab->calm && rd->sc.refl != SCENE_REFL_FRESNEL)
		snprintf(rd->desc, sizeof(rd->desc), "%s (calm water: %s)",
			 render_engine_name(rd->engine),
			 rd->engine == RENDER_ENGINE_FIXED
				 ? "one flat gather"
				 : "the fixed engine's flat gather");
	else if (rd->engine == RENDER_ENGINE_FIXED && rd->accuracy)
		snprintf(rd->desc, sizeof(rd->desc), "fixed, %s kernels, accuracy %s",
			 k, render_accuracy_names[rd->accuracy]);
	else if (rd->engine == RENDER_ENGINE_FIXED)
		snprintf(rd->desc, sizeof(rd->desc), "fixed, %s kernels", k);
	else
		snprintf(rd->desc, sizeof(rd->desc), "float, %s slope kernels", k);
}

const char *render_describe(const render *rd)
{
	return rd->desc;
}

/* The screen's sky rows into the saved sky, below its virtual rows, and
 * those filled by the scene's rule (above.h).  0, or -1 with errno. */
static int save_sky(render *rd, const canvas *screen)
{
	canvas *sky = &rd->sky->cv;

	for (int j = rd->above; j < sky->height; j++)
		memcpy(canvas_row(sky, j), canvas_row(screen, j - rd->above),
		       (size_t)sky->width * canvas_bytes_pp(&sky->fmt));
	return above_fill(sky, rd->above, rd->sc.above, &rd->g);
}

int render_set_sky(render *rd, const canvas *screen)
{
	render_invalidate(rd);
	return save_sky(rd, screen);
}

/* prev's saved sky is what save_sky would write for rd: the same screen
 * rows below the same virtual rows, filled by the same rule from the same
 * column tops (above.h). */
static int sky_fits(const render *prev, const render *rd, int rows,
		    const canvas *screen)
{
	const canvas *sky = prev->sky ? &prev->sky->cv : NULL;

	return sky && sky->width == rd->g.W && sky->height == rd->above + rows &&
	       !memcmp(&sky->fmt, &screen->fmt, sizeof(sky->fmt)) &&
	       prev->above == rd->above && prev->sc.above == rd->sc.above &&
	       (rd->above == 0 || above_same_tops(&prev->g, &rd->g, rows));
}

/* The setting's tables for rd's view (approx.h): 0, or -1 with errno. */
static int build_accuracy(render *rd, render_accuracy a)
{
	rfixed_approx *ap = NULL;

	if (a != RENDER_ACCURACY_EXACT) {
		ap = rfixed_approx_new(rd->tab, &rd->g,
				       a != RENDER_ACCURACY_FIRST_ORDER,
				       a != RENDER_ACCURACY_HALF_RATE);
		if (!ap)
			return -1;
	}
	rfixed_approx_free(rd->approx);
	rd->approx = ap;
	rd->accuracy = a;
	return 0;
}

static render *create(render_engine engine, const scene *sc, const scene_geom *g,
		      const canvas *screen, render *prev, char *err,
		      size_t errlen)
{
	render *rd;
	int rows, above;

	if (screen->width != g->W || screen->height != g->S) {
		err_set(err, errlen, "screen %dx%d does not match the scene's %dx%d",
			screen->width, screen->height, g->W, g->S);
		return NULL;
	}
	rd = calloc(1, sizeof(*rd));
	if (!rd)
		goto fail_alloc;
	rd->engine = engine;
	if (simd_choose(&rd->simd, err, errlen) < 0) {
		free(rd);
		return NULL;
	}
	rd->sc = *sc;
	rd->g = *g;
	rd->cos_bits = FX_COS_BITS;
	if (engine == RENDER_ENGINE_REFERENCE) {
		rd->ref = reference_new(sc, g);
		if (!rd->ref)
			goto free_rd;
		rows = reference_sky_rows(rd->ref);
		above = reference_above_rows(rd->ref);
	} else {
		rd->tab = tables_build(sc, g);
		if (!rd->tab)
			goto free_rd;
		if (sc->nwaves == 0 && rfixed_build_calm(rd->tab, rd->simd) < 0)
			goto free_engine;
		if (prev && build_accuracy(rd, prev->accuracy) < 0)
			goto free_engine;
		rows = rd->tab->sky_rows;
		above = rd->tab->above;
	}
	rd->main = render_scratch_new(rd);
	if (!rd->main)
		goto free_engine;
	if (rows < 1)
		rows = 1;
	rd->above = above;
	if (prev && sky_fits(prev, rd, rows, screen)) {
		/* a new viewpoint of the same sky: no copy, no fill */
		rd->sky = prev->sky;
		prev->sky = NULL;
	} else {
		/* the saved sky, below the virtual rows of its rule */
		rd->sky = memfb_new(g->W, above + rows, &screen->fmt, 0);
		if (!rd->sky)
			goto free_engine;
		if (save_sky(rd, screen) < 0)
			goto free_sky;
	}
	render_set_time(rd, sc->time);
	describe(rd);
	return rd;

free_sky:
	memfb_free(rd->sky);
free_engine:
	rfixed_approx_free(rd->approx);
	render_scratch_free(rd->main);
	tables_free(rd->tab);
	reference_free(rd->ref);
free_rd:
	free(rd);
fail_alloc:
	err_set(err, errlen, "cannot set up the renderer: %s",
		strerror(errno ? errno : ENOMEM));
	return NULL;
}

render *render_new(render_engine engine, const scene *sc, const scene_geom *g,
		   const canvas *screen, char *err, size_t errlen)
{
	return create(engine, sc, g, screen, NULL, err, errlen);
}

render *render_renew(render *prev, const scene *sc, const scene_geom *g,
		     const canvas *screen, char *err, size_t errlen)
{
	return create(prev->engine, sc, g, screen, prev, err, errlen);
}

void render_free(render *rd)
{
	if (!rd)
		return;
	memfb_free(rd->sky);
	reference_free(rd->ref);
	rfixed_approx_free(rd->approx);
	tables_free(rd->tab);
	render_scratch_free(rd->main);
	free(rd->row_gen[0]);
	free(rd->row_gen[1]);
	free(rd);
}

void render_begin_frame(render *rd, const canvas *out)
{
	int slot = -1;

	for (int k = 0; k < 2; k++)
		if (rd->page[k] == out->pixels && rd->row_gen[k])
			slot = k;
	for (int k = 0; slot < 0 && k < 2; k++)
		if (!rd->page[k]) {
			rd->row_gen[k] = calloc((size_t)render_rows(rd) + 1,
						sizeof(uint64_t));
			if (rd->row_gen[k]) {
				rd->page[k] = out->pixels;
				slot = k;
			}
		}
	rd->cur_page = slot; /* -1: a third page, or no memory: no skipping */
}

void render_invalidate(render *rd)
{
	for (int k = 0; k < 2; k++)
		if (rd->row_gen[k])
			memset(rd->row_gen[k], 0,
			       ((size_t)render_rows(rd) + 1) * sizeof(uint64_t));
}

void render_set_stage_timing(render *rd, int on)
{
	if (on)
		rd->engine_flags |= ENGINE_TIME_STAGES;
	else
		rd->engine_flags &= ~ENGINE_TIME_STAGES;
	render_set_time(rd, rd->sc.time);
}

int render_set_accuracy(render *rd, render_accuracy a, char *err,
			size_t errlen)
{
	if (a != RENDER_ACCURACY_EXACT && rd->engine != RENDER_ENGINE_FIXED) {
		errno = EINVAL;
		return err_set(err, errlen,
			       "accuracy %s: a setting of the fixed renderer, not the %s",
			       render_accuracy_names[a],
			       render_engine_name(rd->engine));
	}
	if (rd->tab && build_accuracy(rd, a) < 0)
		return err_set(err, errlen, "cannot set up the renderer: %s",
			       strerror(ENOMEM));
	render_set_time(rd, rd->sc.time);
	describe(rd);
	return 0;
}

render_accuracy render_get_accuracy(const render *rd)
{
	return rd->accuracy;
}

void render_accuracy_bound(const render *rd, int j, double *ex, double *ey,
			   double *pos)
{
	const rfixed_approx *ap = rd->approx;
	int r = rd->tab && rd->tab->nrows ? j - rd->tab->rows[0].j : -1;

	*ex = *ey = *pos = 0;
	if (!ap || r < 0 || r >= ap->nrows || rd->tab->rows[r].skip_waves)
		return;
	if (ap->rows[r].half_on) {
		*ex = ap->rows[r].ex;
		*ey = ap->rows[r].ey;
	}
	if (ap->rows[r].fo.on)
		*pos = ap->rows[r].fo.bound;
}

void render_set_cos_bits(render *rd, unsigned bits)
{
	rd->cos_bits = bits;
	rd->gen++;
	render_set_time(rd, rd->sc.time);
}

void render_set_time(render *rd, scene_time t)
{
	turn32_t was[SCENE_MAX_WAVES];

	rd->sc.time = t;
	if (rd->ref)
		reference_set_time(rd->ref, t);
	if (rd->gen <= GEN_STILL)
		rd->gen = GEN_STILL + 1;
	if (rd->tab) {
		/* both engines read the time only as these phases */
		memcpy(was, rd->fr.time, sizeof(was));
		rfixed_frame_init(&rd->fr, rd->tab, t, rd->cos_bits);
		if (memcmp(was, rd->fr.time,
			   (size_t)rd->tab->nwaves * sizeof(was[0])))
			rd->gen++;
		rfloat_frame_init(&rd->ffr, rd->tab, t);
		rd->fr.flags = rd->engine_flags;
		rd->fr.simd = rd->simd;
		rd->fr.approx = rd->approx;
		rd->ffr.flags = rd->engine_flags;
		rd->ffr.simd = rd->simd;
	}
}

/* One row's gather indices (and reflectances) from the table engines. */
static void engine_row(const render *rd, const tables_row *row,
		       render_scratch *sc, uint16_t *refl)
{
	if (rd->engine == RENDER_ENGINE_FIXED)
		rfixed_row(rd->tab, &rd->fr, row, sc->idx, refl, &sc->st);
	else
		rfloat_row(rd->tab, &rd->ffr, row, sc->idx, refl, &sc->st);
}

static unsigned const_r_q8(const render *rd)
{
	return (unsigned)lround(rd->sc.reflectance * 256);
}

int render_rows(const render *rd)
{
	return rd->tab ? rd->tab->nrows : rd->g.S;
}

/*
 * What row r of a frame is computed from, as a generation: GEN_STILL for a
 * row that the engine gives the same pixels at every time (calm water's
 * precomputed gather; a row whose waves it skips, rfixed_row_moves), else
 * the current time's.  The rest of a row's inputs (the scene, the
 * viewpoint's tables, the saved sky, the kernel set) are fixed for the
 * life of rd but for the sky, and render_set_sky forgets every page.  So
 * a page's row whose stored generation equals this one already shows
 * exactly the pixels this frame would write: it is neither computed nor
 * written.  A new time bumps the generation only if some wave's phase
 * changed (render_set_time), a new cosine table size always.  Not
 * inlined, so that an instruction count by function (tools/icount.sh)
 * sees what the check costs.
 */
static __attribute__((noinline)) uint64_t
row_gen_for(const render *rd, const tables_row *row, int calm, int refl)
{
	int moves = !calm && (rd->engine == RENDER_ENGINE_FIXED
				      ? rfixed_row_moves(rd->tab, &rd->fr, row, refl)
				      : rfloat_row_moves(rd->tab, row, refl));

	return moves ? rd->gen : GEN_STILL;
}

/*
 * The precomputed indices of table row r when calm water bypasses the
 * engines (the same for both, see render_describe), else NULL.  Frames and
 * sample maps both choose here, so that what is measured is what is drawn.
 */
static const uint32_t *calm_row(const render *rd, int r)
{
	const tables *t = rd->tab;

	if (!t->calm || rd->sc.refl == SCENE_REFL_FRESNEL)
		return NULL;
	return t->calm + t->calm_off[r];
}

void render_scratch_clear(render_scratch *sc)
{
	memset(&sc->st, 0, sizeof(sc->st));
	sc->blended = 0;
	sc->rows_skipped = 0;
	sc->ns_gather = 0;
}

void render_band(const render *rd, canvas *out, int r0, int r1,
		 render_scratch *sc)
{
	const tables *t = rd->tab;
	const canvas *sky = &rd->sky->cv;
	scene_refl_mode mode = rd->sc.refl;

	if (rd->ref) {
		/* the reference renders whole frames only */
		if (r0 == 0)
			reference_render(rd->ref, sky, out);
		return;
	}
	for (int r = r0; r < r1; r++) {
		const tables_row *row = &t->rows[r];
		int n = row->last - row->first;
		const uint32_t *idx = sc->idx, *calm = calm_row(rd, r);
		uint16_t *refl = mode == SCENE_REFL_FRESNEL ? sc->refl : NULL;

		if (n <= 0)
			continue;
		if (rd->cur_page >= 0) {
			/* what this page shows of the row is what this frame
			 * would write: nothing to compute, nothing to write */
			uint64_t *slot = &rd->row_gen[rd->cur_page][r];
			uint64_t gen = row_gen_for(rd, row, calm != NULL,
						   refl != NULL);

			if (*slot == gen) {
				sc->rows_skipped++;
				continue;
			}
			*slot = gen;
		}
		if (calm)
			idx = calm;
		else
			engine_row(rd, row, sc, refl);
		if (rd->engine_flags & ENGINE_TIME_STAGES) {
			uint64_t t0 = (uint64_t)clock_mono_ns();

			if (mode == SCENE_REFL_NONE)
				gather_row(sky, out, row->j, row->first, n, idx);
			else
				gather_row_blend(sky, out, row->j, row->first, n,
						 idx, refl, const_r_q8(rd),
						 rd->sc.water_colour);
			sc->blended += mode == SCENE_REFL_NONE ? 0 : (uint64_t)n;
			sc->ns_gather += (uint64_t)clock_mono_ns() - t0;
		} else if (mode == SCENE_REFL_NONE)
			gather_row(sky, out, row->j, row->first, n, idx);
		else {
			gather_row_blend(sky, out, row->j, row->first, n, idx,
					 refl, const_r_q8(rd),
					 rd->sc.water_colour);
			sc->blended += (uint64_t)n;
		}
	}
}

void render_add_stats(render *rd, const render_scratch *sc, int first)
{
	if (first)
		memset(&rd->stats, 0, sizeof(rd->stats));
	rd->stats.water += sc->st.water;
	rd->stats.fallback += sc->st.fallback;
	rd->stats.dive += sc->st.dive;
	rd->stats.above += sc->st.above;
	rd->stats.clamped += sc->st.clamped;
	rd->stats.normals += sc->st.normals;
	rd->stats.blended += sc->blended;
	rd->stats.rows_skipped += sc->rows_skipped;
	rd->stats.fast += sc->st.fast;
	rd->stats.exact_lanes += sc->st.exact_lanes;
	rd->stats.skipped_waves += sc->st.skipped;
	rd->stats.ns_slopes += sc->st.ns_slopes;
	rd->stats.ns_geometry += sc->st.ns_geometry;
	rd->stats.ns_fresnel += sc->st.ns_fresnel;
	rd->stats.ns_gather += sc->ns_gather;
}

void render_frame(render *rd, canvas *out)
{
	render_begin_frame(rd, out);
	render_scratch_clear(rd->main);
	render_band(rd, out, 0, render_rows(rd), rd->main);
	render_add_stats(rd, rd->main, 1);
}

int render_samples(render *rd, int32_t *map)
{
	const int W = rd->g.W, S = rd->g.S;

	for (size_t k = 0; k < (size_t)W * (size_t)S; k++)
		map[k] = -1;
	if (rd->ref) {
		for (int j = 0; j < S; j++)
			for (int i = 0; i < W; i++) {
				reference_sample s;

				if (reference_sample_at(rd->ref, i, j, &s) != REF_SKY)
					map[(size_t)j * W + i] =
						(s.sj + render_above_rows(rd)) * W +
						s.si;
			}
		return 0;
	}
	for (int r = 0; r < rd->tab->nrows; r++) {
		const tables_row *row = &rd->tab->rows[r];

		const uint32_t *idx = calm_row(rd, r);

		if (row->last <= row->first)
			continue;
		if (!idx) {
			engine_row(rd, row, rd->main, NULL);
			idx = rd->main->idx;
		}
		for (int x = 0; x < row->last - row->first; x++)
			if (idx[x] != GATHER_SKIP)
				map[(size_t)row->j * W + row->first + x] =
					(int32_t)idx[x];
	}
	return 0;
}

const render_stats *render_get_stats(const render *rd)
{
	return &rd->stats;
}

size_t render_table_bytes(const render *rd)
{
	return rd->tab ? rd->tab->bytes : 0;
}

int render_above_rows(const render *rd)
{
	return rd->ref ? reference_above_rows(rd->ref) : rd->tab->above;
}

const canvas *render_sky(const render *rd)
{
	return &rd->sky->cv;
}
