/*
 * float.c - the fixed renderer's design note (render/fixed/fixed.c), in
 * float.
 *
 * The coefficients are the fixed tables' values converted once per row;
 * per pixel there is one float division and no libm call (the sphere's
 * rare wide-angle path interpolates the same arctangent table).
 *
 * Rectilinear rows run in the fixed renderer's stages per chunk: the
 * shared integer slope stage (render/slopes.h: the same slopes as the
 * fixed renderer, bit for bit, by the frame's kernel set), then the
 * geometry in float, in blocks of TABLES_BLOCK pixels without a branch
 * (docs/model.md §5's fallback, dive and above cases are selects),
 * which the compiler vectorises: 4 lanes with SSE2 or NEON, 8 with AVX2
 * where the machine has it (a clone chosen at load time, whatever the
 * kernel set).
 * Float keeps 24 bits: a position of 1000 px is good to 6e-5 px.
 */
#include "render/float.h"
#include "base/clock.h"
#include "render/fixed/fx.h"
#include "render/slopes.h"

#include <math.h>
#include <string.h>

#define Q(x, n) ((float)(x) * (1.0f / (float)(1ull << (n))))

enum { K_WATER, K_DIVE, K_ABOVE, K_FALLBACK };

void rfloat_frame_init(rfloat_frame *fr, const tables *t, scene_time time)
{
	for (int k = 0; k < t->nwaves; k++)
		fr->time[k] = scene_wave_time_phase(&t->wk[k], time);
	fr->flags = 0;
	fr->simd = simd_best();
}

typedef struct frow {
	float a1, b1, a2, b2, g1, g2, inv_sigma, fu, kappa;
} frow;

/* A coefficient's value times 2^n (tables_coef): Nw's in lambda's unit
 * with n = nw_shift, from 2^-118 to 2^60, normal floats. */
static float coef_f(tables_coef c, int n)
{
	return ldexpf((float)c.m, n - 28 - c.e);
}

static void row_coefs(const tables_row *row, float ty, frow *c)
{
	int n = row->nw_shift;

	c->a1 = coef_f(row->a1, 0);
	c->b1 = coef_f(row->b1, n);
	c->g1 = coef_f(row->g1, 0);
	c->a2 = coef_f(row->a2_0, 0) - coef_f(row->a2_1, 0) * ty;
	c->b2 = coef_f(row->b2_0, n) - coef_f(row->b2_1, n) * ty;
	c->g2 = coef_f(row->g2_0, 0) - coef_f(row->g2_1, 0) * ty;
	c->inv_sigma = Q(row->inv_sigma, 30);
	c->fu = (float)row->fu_f;
	c->kappa = ldexpf((float)row->kappa, -row->kappa_bits);
}

/* atan(n / d) in turns for 0 <= n <= d, from the shared table. */
static float atan_turns(float n, float d)
{
	float x = d > 0 ? n / d * (float)FX_ATAN_SIZE : 0, f;
	int k = (int)x;

	if (k >= FX_ATAN_SIZE)
		return Q(fx_atan_table[FX_ATAN_SIZE], 32);
	f = x - (float)k;
	return Q(fx_atan_table[k], 32) +
	       f * (Q(fx_atan_table[k + 1], 32) - Q(fx_atan_table[k], 32));
}

static float atan2_turns(float y, float x)
{
	float ax = fabsf(x), a;

	a = y <= ax ? atan_turns(y, ax) : 0.25f - atan_turns(ax, y);
	return x < 0 ? 0.5f - a : a;
}

static void sphere_pos(const tables *t, const frow *c, float dn, float nu,
		       float nw, float *u, float *w, engine_stats *st)
{
	float vr = c->kappa * nu, F = Q(t->f_q8, 8);

	if (dn > 0) {
		float x = vr / dn, y = nw / dn, s2 = x * x + y * y;

		if (s2 < (float)FX_ATANR_RANGE) {
			float p = s2 * (float)(FX_ATANR_SIZE / FX_ATANR_RANGE);
			int k = (int)p;
			float f = p - (float)k;
			float g = Q(fx_atanr_table[k], 30) +
				  f * (Q(fx_atanr_table[k + 1], 30) -
				       Q(fx_atanr_table[k], 30));

			*u = F * x * g;
			*w = F * y * g;
			return;
		}
	}
	st->slow++;
	{
		float e = sqrtf(vr * vr + nw * nw);
		float rho = Q(t->fturn_q8, 8) * atan2_turns(e, dn);

		*u = e > 0 ? rho * vr / e : 0;
		*w = e > 0 ? rho * nw / e : 0;
	}
}

static uint32_t project(const tables *t, const frow *c, int i, float tx,
			float sx, float sy, float sz, int *kind,
			engine_stats *st)
{
	float dn, nu, nw, u, w, fi, fj;
	int ii, jj;

	*kind = K_WATER;
	if (sz < 0) {
		sz = 0;
		*kind = K_DIVE;
	}
	dn = sy * c->a1 - sz * c->a2;
	nw = sy * c->b1 + sz * c->b2;
	nu = sy * tx * c->g1 + sx * c->g2;
	if (t->projection == SCENE_RECTILINEAR) {
		float inv;

		if (dn <= 0) {
			*kind = K_ABOVE;
			return (uint32_t)i;
		}
		inv = 1.0f / dn;
		u = c->fu * nu * inv;
		w = (float)t->f * nw * inv;
	} else {
		sphere_pos(t, c, dn, nu, nw, &u, &w, st);
	}
	fi = u + (float)t->W * 0.5f;
	fj = (float)t->S * 0.5f - w;
	/* clamp in float first: a huge or NaN float has no int value; jj is
	 * j' + E, the row of the saved sky (render/above.h) */
	ii = fi >= 0 ? (fi < (float)t->W ? (int)fi : t->W - 1) : 0;
	if (!(fj >= (float)-t->above)) {
		jj = 0;
		st->clamped++;
	} else if (fj >= (float)t->first_row[ii]) {
		jj = t->first_row[ii] + t->above - 1;
		st->clamped++;
	} else {
		jj = (int)floorf(fj) + t->above;
	}
	return (uint32_t)jj * (uint32_t)t->W + (uint32_t)ii;
}

static uint32_t pixel(const tables *t, const frow *c, int i, float tx,
		      float ty, float hx, float hy, int *kind,
		      engine_stats *st)
{
	float h2 = hx * hx + hy * hy, P = tx * hx + ty * hy;
	float B = P + c->inv_sigma, M2 = 1 + h2;
	float sx = M2 * tx - 2 * B * hx, sy = M2 * ty - 2 * B * hy;
	float sz = (1 - h2) * c->inv_sigma + 2 * P;
	uint32_t idx;

	if (sy > 0)
		return project(t, c, i, tx, sx, sy, sz, kind, st);
	st->fallback++;
	if (ty <= 0) {
		*kind = K_FALLBACK;
		return (uint32_t)i;
	}
	idx = project(t, c, i, tx, tx, ty, c->inv_sigma, kind, st);
	*kind = K_FALLBACK;
	return idx;
}

static inline void slopes(const tables *t, const turn32_t *ph, float *hx,
			  float *hy)
{
	float ax = 0, ay = 0;

	for (int k = 0; k < t->nwaves; k++) {
		float cv = (float)fx_cos_table[fx_cos_index(ph[k], FX_COS_BITS)];

		ax += (float)t->akc[k] * cv;
		ay += (float)t->aks[k] * cv;
	}
	/* Q24 * Q14 */
	ax *= 1.0f / (float)(1ull << 38);
	ay *= 1.0f / (float)(1ull << 38);
	*hx = ax > FX_SLOPE_MAX ? FX_SLOPE_MAX : ax < -FX_SLOPE_MAX ? -FX_SLOPE_MAX : ax;
	*hy = ay > FX_SLOPE_MAX ? FX_SLOPE_MAX : ay < -FX_SLOPE_MAX ? -FX_SLOPE_MAX : ay;
}

/*
 * Schlick's reflectance in Q8 for the angle between -q and n, as
 * the fixed renderer's fresnel_px: cos = B / (|a| |m|) with a = (t'_x, t'_y,
 * 1/sigma), m = (h_x, h_y, 1), B = a.m, the slopes saturated as the
 * geometry's; B <= 0 gives cos 0, R = 1.  Per pixel for the sphere and
 * the slow rectilinear rows; fresnel_chunk below is the same in vectors
 * (sqrtf is an instruction: -fno-math-errno).
 */
static inline uint16_t fresnel(float tx, float ty, float is, float hx, float hy)
{
	float B, den, c, x, x2;

	hx = hx < FX_SLOPE_MAX ? hx : FX_SLOPE_MAX;
	hx = hx > -FX_SLOPE_MAX ? hx : -FX_SLOPE_MAX;
	hy = hy < FX_SLOPE_MAX ? hy : FX_SLOPE_MAX;
	hy = hy > -FX_SLOPE_MAX ? hy : -FX_SLOPE_MAX;
	B = tx * hx + ty * hy + is;
	den = (tx * tx + ty * ty + is * is) * (1 + hx * hx + hy * hy);
	c = B / sqrtf(den);
	c = B > 0 ? (c < 1 ? c : 1) : 0; /* also when den is 0: NaN, inf */
	x = 1 - c;
	x2 = x * x;
	return (uint16_t)(int32_t)((0.02f + 0.98f * (x2 * x2 * x)) * 256 + 0.5f);
}

static inline void count(engine_stats *st, int kind)
{
	st->dive += kind == K_DIVE;
	st->above += kind == K_ABOVE;
}

/* What the geometry pass needs, per chunk of a rectilinear row. */
typedef struct frect {
	float tx0, dtx;  /* t'_x(x) = tx0 + x dtx for chunk pixel x */
	float ty, is, a1, b1, a2, b2, g1, g2, fu, F;
	float hscale;    /* raw slope to float: 2^-slope_q */
	float W2, S2, Wf, Rf, Wm, Rm; /* W/2, S/2, W, R, W - 1, R - 1 */
	float Em;        /* -E, the top virtual row (render/above.h) */
	int32_t E;
	uint32_t W, i0;  /* i0: column of chunk pixel 0 */
	int top;         /* t'_y <= 0: a fallback samples the top row */
} frect;

typedef struct fcount {
	uint32_t fallback, dive, above, clamped;
} fcount;

/*
 * One block of TABLES_BLOCK pixels from chunk pixel x0, of which the first
 * m are counted, in GCC's generic vectors of 8 lanes (two SSE2 or NEON
 * registers; one AVX2 register in the avx2 clone).  The cases of
 * docs/model.md §5 are masks: comparisons give -1 in a true lane.
 */
typedef float v8f __attribute__((vector_size(32)));
typedef int32_t v8i __attribute__((vector_size(32)));
#define V8SEL(m, a, b) ((v8f)(((v8i)(a) & (m)) | ((v8i)(b) & ~(m))))

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void geometry_block(const frect *c, int x0, int m, const int32_t *rx,
			   const int32_t *ry, uint32_t *idx, fcount *cnt)
{
	const v8i lane = { 0, 1, 2, 3, 4, 5, 6, 7 };
	const v8f zero = { 0 }, one = zero + 1, lo = zero - FX_SLOPE_MAX,
		  hi = zero + FX_SLOPE_MAX;
	const v8i top = (v8i){ 0 } - (c->top ? 1 : 0);
	v8i nfb = { 0 }, ndv = { 0 }, nab = { 0 }, ncl = { 0 };

	for (int q = 0; q < TABLES_BLOCK; q += 8) {
		v8i xi = lane + (x0 + q), r, t, fb, dv, ab, cl, sel, in, id, own, ji;
		v8f tx = c->tx0 + __builtin_convertvector(xi, v8f) * c->dtx;
		v8f hx, hy, h2, P, B, M, sx, sy, sz, dn, nw, nu, inv, fi, fj;

		memcpy(&r, rx + q, sizeof(r));
		memcpy(&t, ry + q, sizeof(t));
		hx = __builtin_convertvector(r, v8f) * c->hscale;
		hy = __builtin_convertvector(t, v8f) * c->hscale;
		hx = V8SEL(hx < hi, hx, hi);
		hx = V8SEL(hx > lo, hx, lo);
		hy = V8SEL(hy < hi, hy, hi);
		hy = V8SEL(hy > lo, hy, lo);
		h2 = hx * hx + hy * hy;
		P = tx * hx + c->ty * hy;
		B = P + c->is;
		M = 1 + h2;
		sx = M * tx - 2 * B * hx;
		sy = M * c->ty - 2 * B * hy;
		sz = (1 - h2) * c->is + 2 * P;
		fb = sy <= zero;
		sx = V8SEL(fb, tx, sx);
		sy = V8SEL(fb, zero + c->ty, sy);
		sz = V8SEL(fb, zero + c->is, sz);
		dv = sz < zero;
		sz = V8SEL(dv, zero, sz);
		dn = sy * c->a1 - sz * c->a2;
		nw = sy * c->b1 + sz * c->b2;
		nu = sy * tx * c->g1 + sx * c->g2;
		ab = ~(dn > zero);
		inv = one / V8SEL(ab, one, dn);
		fi = c->W2 + c->fu * nu * inv;
		fj = c->S2 - c->F * nw * inv;
		cl = (fi < zero) | (fi >= c->Wf) | (fj < c->Em) | (fj >= c->Rf);
		/* clamp in float first: a huge or NaN float has no int value */
		fi = V8SEL(fi >= zero, fi, zero);
		fi = V8SEL(fi <= c->Wm, fi, zero + c->Wm);
		fj = V8SEL(fj >= c->Em, fj, zero + c->Em);
		fj = V8SEL(fj <= c->Rm, fj, zero + c->Rm);
		/* floor: the conversion truncates, and rows above the top are
		 * negative; then j' + E, the row of the saved sky */
		ji = __builtin_convertvector(fj, v8i);
		ji += __builtin_convertvector(ji, v8f) > fj;
		id = (ji + c->E) * (int32_t)c->W + __builtin_convertvector(fi, v8i);
		own = xi + (int32_t)c->i0; /* row -E, own column */
		sel = ab | (fb & top);
		id = (own & sel) | (id & ~sel);
		memcpy(idx + q, &id, sizeof(id));
		in = xi < x0 + m;
		nfb -= fb & in;
		ndv -= dv & ~ab & in;
		nab -= ab & ~fb & in;
		ncl -= cl & ~sel & in;
	}
	for (int l = 0; l < 8; l++) {
		cnt->fallback += (uint32_t)nfb[l];
		cnt->dive += (uint32_t)ndv[l];
		cnt->above += (uint32_t)nab[l];
		cnt->clamped += (uint32_t)ncl[l];
	}
}

#define RF_CHUNK 512

/*
 * Reflectances of chunk pixels [0, n) from the raw slopes (which the
 * slope stage fills up to a whole block): fresnel in 8-lane vectors, as
 * geometry_block, one block of TABLES_BLOCK at a time; the last block goes
 * through a buffer so that nothing past n is written.  A lane whose den
 * is 0 gets a NaN or an infinity, which the selects drop.
 */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void fresnel_chunk(const frect *c, int n, const int32_t *rx,
			  const int32_t *ry, uint16_t *refl)
{
	const v8i lane = { 0, 1, 2, 3, 4, 5, 6, 7 };
	const v8f zero = { 0 }, one = zero + 1, hi = zero + FX_SLOPE_MAX,
		  lo = zero - FX_SLOPE_MAX;
	uint16_t tail[TABLES_BLOCK];

	for (int x0 = 0; x0 < n; x0 += TABLES_BLOCK) {
		uint16_t *out = x0 + TABLES_BLOCK <= n ? refl + x0 : tail;

		for (int q = 0; q < TABLES_BLOCK; q += 8) {
			v8f tx = c->tx0 + __builtin_convertvector(lane + (x0 + q), v8f) *
						  c->dtx;
			v8f hx, hy, B, den, sq, cs, x, x2;
			v8i r, t, o;

			memcpy(&r, rx + x0 + q, sizeof(r));
			memcpy(&t, ry + x0 + q, sizeof(t));
			hx = __builtin_convertvector(r, v8f) * c->hscale;
			hy = __builtin_convertvector(t, v8f) * c->hscale;
			hx = V8SEL(hx < hi, hx, hi);
			hx = V8SEL(hx > lo, hx, lo);
			hy = V8SEL(hy < hi, hy, hi);
			hy = V8SEL(hy > lo, hy, lo);
			B = tx * hx + c->ty * hy + c->is;
			den = (tx * tx + c->ty * c->ty + c->is * c->is) *
			      (1 + hx * hx + hy * hy);
			for (int l = 0; l < 8; l++)
				sq[l] = sqrtf(den[l]);
			cs = B / sq;
			cs = V8SEL(cs < one, cs, one);
			cs = V8SEL(B > zero, cs, zero);
			x = 1 - cs;
			x2 = x * x;
			o = __builtin_convertvector(
				(0.02f + 0.98f * (x2 * x2 * x)) * 256 + 0.5f, v8i);
			for (int l = 0; l < 8; l++)
				out[q + l] = (uint16_t)o[l];
		}
		if (out == tail)
			memcpy(refl + x0, tail, (size_t)(n - x0) * sizeof(*refl));
	}
}
#undef V8SEL

static void rect_row(const tables *t, const rfloat_frame *fr,
		     const tables_row *row, uint32_t *idx, uint16_t *refl,
		     engine_stats *st)
{
	int32_t rx[RF_CHUNK], ry[RF_CHUNK];
	uint32_t tail[TABLES_BLOCK];
	int n = row->last - row->first;
	int waves = t->nwaves > 0 && !row->skip_waves;
	int timing = (fr->flags & ENGINE_TIME_STAGES) != 0;
	fcount cnt = { 0, 0, 0, 0 };
	frow co;
	frect c;

	row_coefs(row, Q(row->ty, 30), &co);
	c.ty = Q(row->ty, 30);
	c.is = co.inv_sigma;
	c.a1 = co.a1;
	c.b1 = co.b1;
	c.a2 = co.a2;
	c.b2 = co.b2;
	c.g1 = co.g1;
	c.g2 = co.g2;
	c.fu = co.fu;
	c.F = (float)t->f;
	c.hscale = 1.0f / (float)(1ull << t->slope_q);
	c.W2 = (float)t->W * 0.5f;
	c.S2 = (float)t->S * 0.5f;
	c.Wf = (float)t->W;
	c.Rf = (float)t->first_const;
	c.Wm = (float)(t->W - 1);
	c.Rm = (float)(t->first_const - 1);
	c.Em = (float)-t->above;
	c.E = t->above;
	c.W = (uint32_t)t->W;
	c.top = row->ty <= 0;
	c.dtx = Q(row->dtx, 46);
	for (int x0 = 0; x0 < n; x0 += RF_CHUNK) {
		int cn = n - x0 < RF_CHUNK ? n - x0 : RF_CHUNK;
		int x = 0;
		uint64_t t0 = timing ? (uint64_t)clock_mono_ns() : 0, t1, t2;

		if (waves)
			slopes_chunk(t, row, fr->time, FX_COS_BITS, fr->simd, x0,
				     cn, rx, ry);
		else
			memset(rx, 0, sizeof(rx)), memset(ry, 0, sizeof(ry));
		t1 = timing ? (uint64_t)clock_mono_ns() : 0;
		c.i0 = (uint32_t)(row->first + x0);
		c.tx0 = Q(row->tx0 + (int64_t)(row->first + x0) * row->dtx, 46);
		for (; x + TABLES_BLOCK <= cn; x += TABLES_BLOCK)
			geometry_block(&c, x, TABLES_BLOCK, rx + x, ry + x,
				       idx + x0 + x, &cnt);
		if (x < cn) {
			geometry_block(&c, x, cn - x, rx + x, ry + x, tail, &cnt);
			memcpy(idx + x0 + x, tail, (size_t)(cn - x) * sizeof(*idx));
		}
		t2 = timing ? (uint64_t)clock_mono_ns() : 0;
		if (refl) {
			/* as the fixed renderer: the reflectance needs the
			 * normals of rows whose samples skip them */
			if (t->nwaves > 0 && !waves)
				slopes_chunk(t, row, fr->time, FX_COS_BITS, fr->simd,
					     x0, cn, rx, ry);
			fresnel_chunk(&c, cn, rx, ry, refl + x0);
		}
		if (timing)
			engine_stage_times(st, t0, t1, t2, refl != NULL);
	}
	st->fallback += cnt.fallback;
	st->dive += cnt.dive;
	st->above += cnt.above;
	st->clamped += cnt.clamped;
	st->water += (uint64_t)n;
	st->normals += waves ? (uint64_t)n : 0;
	st->skipped += t->nwaves > 0 && !waves ? (uint64_t)n : 0;
}

int rfloat_row_moves(const tables *t, const tables_row *row, int refl)
{
	/* rfloat_row's choice: only rect_row skips the slopes */
	return t->nwaves > 0 &&
	       (t->projection != SCENE_RECTILINEAR || t->first_const <= 0 ||
		refl || !row->skip_waves);
}

void rfloat_row(const tables *t, const rfloat_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		engine_stats *st)
{
	turn32_t ph[SCENE_MAX_WAVES];
	int n = row->last - row->first, kind;
	frow c;

	if (n <= 0)
		return;
	if (t->projection == SCENE_RECTILINEAR && t->first_const > 0) {
		rect_row(t, fr, row, idx, refl, st);
		return;
	}
	if (t->projection == SCENE_RECTILINEAR) {
		float ty = Q(row->ty, 30), dtx = Q(row->dtx, 46);
		float tx0 = Q(row->tx0, 46);

		row_coefs(row, ty, &c);
		slopes_row_phases(t, row, fr->time, row->first, ph);
		for (int x = 0; x < n; x++) {
			float tx = tx0 + (float)(row->first + x) * dtx;
			float hx = 0, hy = 0;

			if (t->nwaves) {
				slopes(t, ph, &hx, &hy);
				for (int k = 0; k < t->nwaves; k++)
					ph[k] += row->dph[k];
			}
			idx[x] = pixel(t, &c, row->first + x, tx, ty, hx, hy, &kind,
				       st);
			count(st, kind);
			if (refl)
				refl[x] = fresnel(tx, ty, c.inv_sigma, hx, hy);
		}
		st->water += (uint64_t)n;
		st->normals += t->nwaves ? (uint64_t)n : 0;
		return;
	}
	for (int x = 0; x < n; x++) {
		const tables_pix *px = &t->pix[row->pix + (size_t)x];
		float tx, ty, hx = 0, hy = 0;

		if (px->tx == TABLES_NOT_WATER) {
			idx[x] = ENGINE_SKY;
			continue;
		}
		tx = Q(px->tx, 30);
		ty = Q(px->ty, 30);
		row_coefs(row, ty, &c);
		if (t->nwaves) {
			slopes_pixel_phases(t, row, fr->time, px->tx, px->ty, ph);
			slopes(t, ph, &hx, &hy);
			st->normals++;
		}
		idx[x] = pixel(t, &c, row->first + x, tx, ty, hx, hy, &kind, st);
		count(st, kind);
		if (refl)
			refl[x] = fresnel(tx, ty, c.inv_sigma, hx, hy);
		st->water++;
	}
}
