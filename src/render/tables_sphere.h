/*
 * tables_sphere.h - the lines of sight of a sphere view's rows, for
 * tables.c (tables_sphere.c).
 */
#ifndef TABLES_SPHERE_H
#define TABLES_SPHERE_H

#include "render/tables.h"

/* What a row's tables need of its water pixels. */
typedef struct tables_sphere_line {
	int first, last; /* the water lies in [first, last); 0, 0: none */
	double sigma;    /* max(1, |t_x|, |t_y|) over the water */
	double dy_max;   /* max |Y + H - V t_y| over the water (0: none) */
} tables_sphere_line;

/*
 * Row j: the line of sight t = d / -d_z of every column into tx[i], ty[i]
 * (NAN for a sky pixel), and the summary.  The same values, bit for bit,
 * as scene_water_point and scene_pixel_dir give pixel by pixel.
 */
void tables_sphere_scan(const scene_geom *g, int j, double *tx, double *ty,
			tables_sphere_line *ln);

/* The row's Q30 lines of sight t / sigma, pixels first .. last-1, into
 * pix (TABLES_NOT_WATER for a sky pixel among them). */
void tables_sphere_pix(const tables_sphere_line *ln, const double *tx,
		       const double *ty, tables_pix *pix);

/* t->sak from the waves (t->slope_q set). */
void tables_sphere_waves(tables *t);

/* The row's fast path (row->sfast) and its pixels' r (sr, as pix), once
 * its coefficients are set; row->sfast.newton = 0 if it is not admitted. */
void tables_sphere_fast(tables *t, tables_row *row, const tables_pix *pix,
			int32_t *sr);

#endif
