/*
 * approx.c - the coarser accuracy settings of the fixed renderer
 * (approx.h; docs/model.md §10.7 derives them and their bounds).
 *
 * Half rate.  The slope stage runs on every second pixel of a chunk: the
 * same kernels (render/slopes.h) on a copy of the row whose phase step is
 * doubled and whose rotation pairs are those of the doubled step, so a
 * chunk of n pixels costs n/2 + 1 slopes; an odd pixel takes the mean of
 * its neighbours' (floored).  The geometry is the row's default one.
 *
 * First order.  The sample position is the flat one plus the derivative
 * of docs/model.md §5.3-§5.6 at flat water times the slopes.  Along a
 * rectilinear row it is u' = t (k + c h_y) + h_x (a + b t^2), w' = w0 +
 * h_x d t + e h_y (§10.7), so a pixel is eight products in single
 * precision and no reciprocal.  A row takes it only where §10.7's
 * remainder bound over every slope the row can have is at most
 * APPROX_FIRST_ORDER_PX, where no such slope can make it fall back or
 * dive, and where the slopes fit Q30 (|h| <= 1/2).
 */
#include "render/fixed/approx.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "base/pi.h"
#include "render/fixed/kernels.h"

/* The bounds on |h_x|, |h_y| the slope stage can give from rotation pairs
 * rot (one row's): each wave adds at most |(C, S)| |pair|, with the Q14
 * table pair |(C, S)| < 16385 (tables.c's row_rot). */
static void rot_bound(const tables *t, const int16_t *rot, double *hx,
		      double *hy)
{
	double b[2] = { 0, 0 };

	for (int k = 0; k < t->nwaves; k++)
		for (int o = 0; o < 2; o++) {
			int32_t big = 0; /* 2 32767^2 < 2^31 */

			for (int j = 0; j < TABLES_BLOCK; j++) {
				const int16_t *p =
					rot + ((k * 2 + o) * TABLES_BLOCK + j) * 2;
				int32_t v = p[0] * p[0] + p[1] * p[1];

				big = v > big ? v : big;
			}
			b[o] += sqrt((double)big) * 16385;
		}
	*hx = ldexp(b[0], -t->slope_q);
	*hy = ldexp(b[1], -t->slope_q);
}

/* The rotations' format: x rounded half away from zero and saturated to
 * int16's symmetric range, as tables.c rounds its pairs. */
static int16_t q16(double x)
{
	if (!(x < 32767))
		return 32767;
	if (!(x > -32767))
		return -32767;
	return (int16_t)(x < 0 ? -(int)(0.5 - x) : (int)(x + 0.5));
}

/* Row r's half-rate copy: phase step 2 dph, and the pairs of that step,
 * as tables.c makes them for dph; the interpolation's slope error per
 * component, sum over the waves of |A K cos a| (1 - cos(2 pi dph)). */
static void half_row(const tables *t, const tables_row *row, int16_t *rot,
		     approx_row *ar)
{
	int f = t->slope_q - 14;

	ar->half = *row;
	ar->half.rot = rot;
	ar->ex = ar->ey = ldexp(1, -(t->slope_q < 30 ? t->slope_q : 30));
	for (int k = 0; k < t->nwaves; k++) {
		double a = ldexp((double)row->dph[k], -32) * 2 * PI;
		double c1 = cos(2 * a), s1 = sin(2 * a), cs[TABLES_BLOCK][2];

		ar->half.dph[k] = row->dph[k] * 2;
		/* cos and sin of 2 j a by rotation, as tables.c's row_rot */
		cs[0][0] = 1;
		cs[0][1] = 0;
		for (int j = 1; j < TABLES_BLOCK; j++) {
			cs[j][0] = cs[j - 1][0] * c1 - cs[j - 1][1] * s1;
			cs[j][1] = cs[j - 1][0] * s1 + cs[j - 1][1] * c1;
		}
		for (int o = 0; o < 2; o++) {
			double ak = (o ? t->wk[k].sin_a : t->wk[k].cos_a) *
				    t->wk[k].K * t->amp[k];

			ak = fmax(-FX_SLOPE_MAX, fmin(FX_SLOPE_MAX, ak));
			*(o ? &ar->ey : &ar->ex) += fabs(ak) * (1 - cos(a));
			for (int j = 0; j < TABLES_BLOCK; j++) {
				int16_t *p = rot + ((k * 2 + o) * TABLES_BLOCK + j) * 2;

				p[0] = q16(ldexp(ak * cs[j][0], f));
				p[1] = q16(ldexp(-ak * cs[j][1], f));
			}
		}
	}
}

/* The line of sight t = d / -d_z of pixel (i, j) (a water pixel). */
static void sight(const scene_geom *g, int i, int j, double *tx, double *ty)
{
	double d[3];

	scene_pixel_dir(g, i + 0.5 - g->W / 2.0, g->S / 2.0 - (j + 0.5), d);
	*tx = d[0] / -d[2];
	*ty = d[1] / -d[2];
}

/* A row's geometry for docs/model.md §10.7: the flat ray s0 = (t_x, t_y,
 * 1) (z mirrored), Dn = A1 s_y - A2 s_z, Nw = B1 s_y + B2 s_z, Nu = V t_x
 * s_y + dY s_x (tables.c's design note), Dn0 its flat value. */
typedef struct fo_geom {
	double tx0, tx1, ty, dY, A1, A2, B1, B2, Dn, FL, F, V, k, w0;
} fo_geom;

/* The row's first-order coefficients (approx.h) in doubles; -1 where it
 * has none (v.f <= 0 on flat water). */
static int fo_derive(const scene_geom *g, int j, fo_geom *q, approx_fo *o)
{
	double H = g->H, V = g->V, D = g->Y + g->H;

	sight(g, 0, j, &q->tx0, &q->ty);
	sight(g, g->W - 1, j, &q->tx1, &q->ty);
	q->F = g->F;
	q->FL = g->F * g->L;
	q->V = V;
	q->dY = D - V * q->ty;
	q->A1 = H * D + V * V;
	q->A2 = V * q->dY;
	q->B1 = V * g->Y;
	q->B2 = H * q->dY;
	q->Dn = q->A1 * q->ty - q->A2;
	if (!(q->Dn > 0))
		return -1;
	q->k = q->FL * D / q->Dn;
	q->w0 = g->F * (q->B1 * q->ty + q->B2) / q->Dn;
	o->tx0 = q->tx0;
	o->dtx = g->W > 1 ? (q->tx1 - q->tx0) / (g->W - 1) : 0;
	o->k = (float)q->k;
	o->w0 = (float)q->w0;
	o->a = (float)(-2 * q->FL * q->dY / q->Dn);
	o->b = (float)(2 * q->k * q->A2 / q->Dn);
	o->c = (float)((-2 * q->FL * V + 2 * q->k * (q->A1 + q->A2 * q->ty)) / q->Dn);
	o->d = (float)(2 * (g->F * q->B2 + q->w0 * q->A2) / q->Dn);
	o->e = (float)((2 * g->F * (q->B2 * q->ty - q->B1) +
			2 * q->w0 * (q->A1 + q->A2 * q->ty)) / q->Dn);
	return 0;
}

/* What the linear terms move a sample by at most, per axis, for slopes up
 * to (hx, hy): |J h| of §10.7 over the row (|t_x| <= Tm). */
static void fo_reach(const approx_fo *o, double Tm, double hx, double hy,
		     double *ju, double *jw)
{
	*ju = (fabs(o->a) + fabs(o->b) * Tm * Tm) * hx + fabs(o->c) * Tm * hy;
	*jw = fabs(o->d) * Tm * hx + fabs(o->e) * hy;
}

/*
 * docs/model.md §10.7's remainder bound over |h_x| <= Hx, |h_y| <= Hy,
 * with the float rounding; -1 where a slope could make the row fall back
 * or dive, or the bound exceeds APPROX_FIRST_ORDER_PX.
 */
static int fo_bound(const scene_geom *g, const fo_geom *q, double Hx,
		    double Hy, double above, approx_fo *o)
{
	double Tm = fmax(fabs(q->tx0), fabs(q->tx1)), ty = q->ty;
	double Pm = Tm * Hx + fabs(ty) * Hy, H2 = Hx * Hx + Hy * Hy;
	double e1, e2, ju, jw, ru, rw, mag;

	/* |s1| <= (2 Hx, 2 Hy, 2 Pm), |s2| <= (H2 Tm + 2 Pm Hx,
	 * H2 |t_y| + 2 Pm Hy, H2), |s2'| <= 2 (Pm Hx, Pm Hy, H2) */
	e1 = (q->A1 * 2 * Hy + fabs(q->A2) * 2 * Pm) / q->Dn;
	e2 = (q->A1 * (H2 * fabs(ty) + 2 * Pm * Hy) + fabs(q->A2) * H2) / q->Dn;
	if (!(e1 + e2 < 0.5) || !(ty - 2 * Hy - H2 * ty - 2 * Pm * Hy > 0) ||
	    !(1 - 2 * Pm - H2 > 0))
		return -1;
	fo_reach(o, Tm, Hx, Hy, &ju, &jw);
	/* g.s2' with the gradients g_u = (FL dY, t_x (FL V - k A1),
	 * t_x k A2) / Dn and g_w = (0, F B1 - w0 A1, F B2 + w0 A2) / Dn */
	ru = (q->FL * fabs(q->dY) * 2 * Pm * Hx +
	      Tm * fabs(q->FL * q->V - q->k * q->A1) * 2 * Pm * Hy +
	      Tm * fabs(q->k * q->A2) * 2 * H2) / q->Dn;
	rw = (fabs(q->F * q->B1 - q->w0 * q->A1) * 2 * Pm * Hy +
	      fabs(q->F * q->B2 + q->w0 * q->A2) * 2 * H2) / q->Dn;
	ru = (ru + ju * (e1 + e2)) / (1 - e1 - e2);
	rw = (rw + jw * (e1 + e2)) / (1 - e1 - e2);
	/* single precision: 2^-24 of the largest magnitude per operation,
	 * a dozen in a chain, and t's own rounding times its weight */
	mag = fmax(fabs(q->k) * Tm + ju + g->W, fabs(q->w0) + jw + g->S + 2 * above);
	if (!(mag < 1048576))
		return -1;
	o->bound = (float)(fmax(ru, rw) + mag * ldexp(1, -19));
	if (!((double)o->bound <= APPROX_FIRST_ORDER_PX))
		return -1;
	o->on = 1;
	return 0;
}

/* Row r of the setting: the half-rate copy and whether its error is small
 * enough (first order, slopes up to (hx, hy)); the first-order geometry. */
static void approx_setup_row(rfixed_approx *ap, const tables *t,
			     const scene_geom *g, int r, int16_t *rot)
{
	const tables_row *row = &t->rows[r];
	approx_row *ar = &ap->rows[r];
	double hx, hy, hx2 = 0, hy2 = 0, ju, jw;
	fo_geom q;
	int geom;

	rot_bound(t, row->rot, &hx, &hy);
	geom = fo_derive(g, row->j, &q, &ar->fo) == 0;
	if (ap->half_rate && geom) {
		half_row(t, row, rot, ar);
		fo_reach(&ar->fo, fmax(fabs(q.tx0), fabs(q.tx1)), ar->ex, ar->ey,
			 &ju, &jw);
		ar->half_on = fmax(ju, jw) <= APPROX_HALF_RATE_PX;
		if (ar->half_on)
			rot_bound(t, ar->half.rot, &hx2, &hy2);
	}
	hx = fmax(hx, hx2);
	hy = fmax(hy, hy2);
	if (ap->first_order && geom && hx <= 0.5 && hy <= 0.5)
		fo_bound(g, &q, hx, hy, t->above, &ar->fo);
}

rfixed_approx *rfixed_approx_new(const tables *t, const scene_geom *g,
				 int half_rate, int first_order)
{
	rfixed_approx *ap = calloc(1, sizeof(*ap));
	size_t per_row = (size_t)t->nwaves * 2 * TABLES_BLOCK * 2;
	int rect = t->projection == SCENE_RECTILINEAR && t->nwaves > 0;

	if (!ap)
		return NULL;
	ap->half_rate = half_rate && rect;
	ap->first_order = first_order && rect && t->first_const;
	ap->nrows = t->nrows;
	ap->rows = calloc((size_t)t->nrows, sizeof(*ap->rows));
	if (ap->half_rate)
		ap->rot = malloc((size_t)t->nrows * per_row * sizeof(*ap->rot));
	if (!ap->rows || (ap->half_rate && !ap->rot)) {
		rfixed_approx_free(ap);
		errno = ENOMEM;
		return NULL;
	}
	for (int r = 0; rect && r < t->nrows; r++)
		approx_setup_row(ap, t, g, r,
				 ap->rot ? ap->rot + (size_t)r * per_row : NULL);
	return ap;
}

void rfixed_approx_free(rfixed_approx *ap)
{
	if (!ap)
		return;
	free(ap->rows);
	free(ap->rot);
	free(ap);
}

/* ------------------------------------------------------------------ */
/* Frames.                                                             */

/* Slopes of pixels [0, n) of a chunk, and on to the next multiple of
 * TABLES_BLOCK, from every second pixel: ph, the phases at the chunk's
 * first pixel, is advanced. */
static void half_slopes(const rfixed_kernels *ks, const tables *t,
			const approx_row *ar, turn32_t *ph, unsigned bits, int n,
			int hs, int32_t *hx, int32_t *hy)
{
	int32_t ex[RF_CHUNK / 2 + TABLES_BLOCK], ey[RF_CHUNK / 2 + TABLES_BLOCK];
	int nb = (n + TABLES_BLOCK - 1) / TABLES_BLOCK;

	/* pixels 0, 2, .. 16 nb: 8 nb + 1 slopes */
	ks->slopes(t, &ar->half, ph, bits, nb / 2 + 1, hs, ex, ey);
	for (int b = 0; b < nb; b++) {
		const int32_t *px = ex + b * TABLES_BLOCK / 2,
			      *py = ey + b * TABLES_BLOCK / 2;
		int32_t *ox = hx + b * TABLES_BLOCK, *oy = hy + b * TABLES_BLOCK;

		for (int j = 0; j < TABLES_BLOCK / 2; j++) {
			ox[2 * j] = px[j];
			oy[2 * j] = py[j];
			ox[2 * j + 1] = (px[j] + px[j + 1]) >> 1;
			oy[2 * j + 1] = (py[j] + py[j + 1]) >> 1;
		}
	}
}

/* floor(x) for |x| < 2^31: the conversion truncates, toward zero. */
static inline int32_t floor_small(float x)
{
	int32_t i = (int32_t)x;

	return i - ((float)i > x);
}

/* Pixels [x0, x0 + n) of a row by its first-order coefficients, from Q30
 * slopes (defined on to the next multiple of TABLES_BLOCK): approx.h's
 * formulas, then docs/model.md §5.7's floor and clamps (as the fast
 * path's: j' + E with E rows above, R + E).  A block of TABLES_BLOCK
 * pixels a pass, into local arrays, so that the compiler vectorises it
 * (x86-64, aarch64; |u'|, |w'| < 2^21 by fo_bound, so every conversion
 * is defined). */
static void first_order_chunk(const tables *t, const tables_row *row,
			      const approx_fo *f, int x0, int n,
			      const int32_t *hx, const int32_t *hy,
			      uint32_t *idx, engine_stats *st)
{
	const float k = f->k, c = f->c, a = f->a, b = f->b, w0 = f->w0,
		    d = f->d, e = f->e, dt = (float)f->dtx, q30 = 0x1p-30f;
	const float cu = (float)t->W / 2, cw = (float)(t->S + 2 * t->above) / 2;
	const int32_t W = t->W, R = t->first_const + t->above;
	uint64_t clamped = 0;

	for (int x = 0; x < n; x += TABLES_BLOCK) {
		const float t0 = (float)(f->tx0 + (row->first + x0 + x) * f->dtx);
		uint32_t out[TABLES_BLOCK];
		int32_t moved[TABLES_BLOCK];
		int m = n - x < TABLES_BLOCK ? n - x : TABLES_BLOCK;

		for (int j = 0; j < TABLES_BLOCK; j++) {
			float T = t0 + (float)j * dt;
			float sx = (float)hx[x + j] * q30, sy = (float)hy[x + j] * q30;
			float u = T * (k + c * sy) + sx * (a + b * (T * T)) + cu;
			float w = cw - (w0 + (d * T) * sx + e * sy);
			int32_t ii = floor_small(u), jj = floor_small(w);
			int32_t ic = ii < 0 ? 0 : ii, jc = jj < 0 ? 0 : jj;

			ic = ic > W - 1 ? W - 1 : ic;
			jc = jc > R - 1 ? R - 1 : jc;
			moved[j] = (ic - ii) | (jc - jj);
			out[j] = (uint32_t)(jc * W + ic);
		}
		memcpy(idx + x, out, (size_t)m * sizeof(*out));
		for (int j = 0; j < m; j++)
			clamped += moved[j] != 0;
	}
	st->clamped += clamped;
}

int rfixed_approx_row(const tables *t, const rfixed_frame *fr,
		      const tables_row *row, uint32_t *idx, uint16_t *refl,
		      engine_stats *st)
{
	const rfixed_approx *ap = fr->approx;
	const approx_row *ar = &ap->rows[row - t->rows];
	const rfixed_kernels *ks = rfixed_kernels_for(fr->simd);
	int32_t hx[RF_CHUNK], hy[RF_CHUNK];
	turn32_t ph[SCENE_MAX_WAVES];
	int n = row->last - row->first, fo = ar->fo.on;
	int fast = fo || row->fast.newton > 0, hs = fast ? t->slope_q - 30 : 0;
	int timing = (fr->flags & ENGINE_TIME_STAGES) != 0;

	if ((!fo && !ar->half_on) || t->nwaves == 0 || row->skip_waves ||
	    (fr->flags & RFIXED_EXACT))
		return 0;
	for (int x0 = 0; x0 < n; x0 += RF_CHUNK) {
		int cn = n - x0 < RF_CHUNK ? n - x0 : RF_CHUNK;
		uint64_t t0 = timing ? (uint64_t)clock_mono_ns() : 0, t1, t2;

		slopes_row_phases(t, row, fr->time, row->first + x0, ph);
		if (ar->half_on)
			half_slopes(ks, t, ar, ph, fr->cos_bits, cn, hs, hx, hy);
		else
			ks->slopes(t, row, ph, fr->cos_bits,
				   (cn + TABLES_BLOCK - 1) / TABLES_BLOCK, hs, hx, hy);
		t1 = timing ? (uint64_t)clock_mono_ns() : 0;
		if (fo)
			first_order_chunk(t, row, &ar->fo, x0, cn, hx, hy, idx + x0, st);
		else if (fast)
			rfixed_geometry_fast(ks, t, row, x0, cn, hx, hy, idx + x0, st);
		else
			rfixed_exact_chunk(ks, t, row, x0, cn, hx, hy, 1, idx + x0,
					   st);
		t2 = timing ? (uint64_t)clock_mono_ns() : 0;
		if (refl)
			rfixed_fresnel_chunk(ks, row, x0, cn, fast ? 30 : t->slope_q,
					     hx, hy, refl + x0);
		if (timing)
			engine_stage_times(st, t0, t1, t2, refl != NULL);
	}
	st->water += (uint64_t)n;
	st->normals += (uint64_t)n;
	return 1;
}
