/*
 * render_float.c - render_fixed.c's design note, in float.
 *
 * The coefficients are the fixed tables' values converted once per row;
 * per pixel there is one float division and no libm call (the sphere's
 * rare wide-angle path interpolates the same arctangent table).
 */
#include "render_float.h"

#include <math.h>

#define Q(x, n) ((float)(x) * (1.0f / (float)(1ull << (n))))

enum { K_WATER, K_DIVE, K_ABOVE, K_FALLBACK };

void rfloat_frame_init(rfloat_frame *fr, const tables *t, scene_time time)
{
	for (int k = 0; k < t->nwaves; k++)
		fr->time[k] = scene_wave_time_phase(&t->wk[k], time);
}

typedef struct frow {
	float a1, b1, a2, b2, g1, g2, inv_sigma, fu, kappa;
} frow;

static void row_coefs(const tables_row *row, float ty, frow *c)
{
	c->a1 = Q(row->a1, 28);
	c->b1 = Q(row->b1, 28);
	c->g1 = Q(row->g1, 28);
	c->a2 = Q(row->a2_0, 28) - Q(row->a2_1, 28) * ty;
	c->b2 = Q(row->b2_0, 28) - Q(row->b2_1, 28) * ty;
	c->g2 = Q(row->g2_0, 28) - Q(row->g2_1, 28) * ty;
	c->inv_sigma = Q(row->inv_sigma, 30);
	c->fu = Q(row->fu, 8);
	c->kappa = Q(row->kappa, 16);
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
		       float nw, float *u, float *w, rfixed_stats *st)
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
			rfixed_stats *st)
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
		w = Q(t->f_q8, 8) * nw * inv;
	} else {
		sphere_pos(t, c, dn, nu, nw, &u, &w, st);
	}
	fi = u + (float)t->W * 0.5f;
	fj = (float)t->S * 0.5f - w;
	/* clamp in float first: a huge or NaN float has no int value */
	ii = fi >= 0 ? (fi < (float)t->W ? (int)fi : t->W - 1) : 0;
	if (!(fj >= 0)) {
		jj = 0;
		st->clamped++;
	} else if (fj >= (float)t->first_row[ii]) {
		jj = t->first_row[ii] - 1;
		st->clamped++;
	} else {
		jj = (int)fj;
	}
	return (uint32_t)jj * (uint32_t)t->W + (uint32_t)ii;
}

static uint32_t pixel(const tables *t, const frow *c, int i, float tx,
		      float ty, float hx, float hy, int *kind,
		      rfixed_stats *st)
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
		float cv = (float)fx_cos_table[ph[k] >> (32 - FX_COS_BITS)];

		ax += (float)t->akc[k] * cv;
		ay += (float)t->aks[k] * cv;
	}
	/* Q24 * Q14 */
	ax *= 1.0f / (float)(1ull << 38);
	ay *= 1.0f / (float)(1ull << 38);
	*hx = ax > FX_SLOPE_MAX ? FX_SLOPE_MAX : ax < -FX_SLOPE_MAX ? -FX_SLOPE_MAX : ax;
	*hy = ay > FX_SLOPE_MAX ? FX_SLOPE_MAX : ay < -FX_SLOPE_MAX ? -FX_SLOPE_MAX : ay;
}

static uint16_t fresnel(float tx, float ty, float is, float hx, float hy)
{
	float B = tx * hx + ty * hy + is;
	float den = (tx * tx + ty * ty + is * is) * (1 + hx * hx + hy * hy);
	float c, x, r;

	if (!(B > 0) || !(den > 0))
		return 256;
	c = B / sqrtf(den);
	if (c > 1)
		c = 1;
	x = 1 - c;
	r = 0.02f + 0.98f * x * x * x * x * x;
	return (uint16_t)(r * 256 + 0.5f);
}

static inline void count(rfixed_stats *st, int kind)
{
	st->dive += kind == K_DIVE;
	st->above += kind == K_ABOVE;
}

void rfloat_row(const tables *t, const rfloat_frame *fr,
		const tables_row *row, uint32_t *idx, uint16_t *refl,
		rfixed_stats *st)
{
	turn32_t ph[SCENE_MAX_WAVES];
	int n = row->last - row->first, kind;
	frow c;

	if (t->projection == SCENE_RECTILINEAR) {
		float ty = Q(row->ty, 30), dtx = Q(row->dtx, 46);
		float tx0 = Q(row->tx0, 46);

		row_coefs(row, ty, &c);
		for (int k = 0; k < t->nwaves; k++)
			ph[k] = row->ph0[k] - fr->time[k] +
				row->dph[k] * (turn32_t)row->first;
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
			idx[x] = RFIXED_SKY;
			continue;
		}
		tx = Q(px->tx, 30);
		ty = Q(px->ty, 30);
		row_coefs(row, ty, &c);
		if (t->nwaves) {
			for (int k = 0; k < t->nwaves; k++)
				ph[k] = row->ph0[k] - fr->time[k] +
					(turn32_t)((row->phx[k] *
							    (uint64_t)(int64_t)px->tx +
						    row->phy[k] *
							    (uint64_t)(int64_t)px->ty) >>
						   30);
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
