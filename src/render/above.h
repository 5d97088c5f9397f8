/*
 * above.h - the sky above the top edge of the saved sky (docs/model.md
 * §5.8): E virtual rows -E .. -1 above the screen's row 0, filled once
 * per sky by the scene's rule, so that every renderer still takes one
 * gather per pixel and only moves its row clamp from 0 to -E.
 *
 * The saved sky is a canvas of E + rows rows: its row E + j is the
 * screen's row j, its rows 0 .. E-1 the virtual rows -E .. -1, and a
 * sample (i', j') is its pixel (j' + E) W + i'.
 */
#ifndef RENDER_ABOVE_H
#define RENDER_ABOVE_H

#include "pixels/canvas.h"
#include "scene/scene.h"

/* The extend rule's fit: the top rows of each column, and the columns
 * either side that share them. */
#define ABOVE_FIT_ROWS 16
#define ABOVE_FIT_COLS 8

/* The most virtual rows: a ray farther above the top takes the top one. */
#define ABOVE_MAX_ROWS 2048

/* E for a saved sky of sky_rows rows: 0 with clamp, else sky_rows, at
 * most ABOVE_MAX_ROWS and MEMFB_MAX_SIDE - sky_rows (the saved sky is
 * one canvas). */
int above_rows(scene_above rule, int sky_rows);

/*
 * Writes the virtual rows 0 .. E-1 of `sky` from its rows E .. by the
 * rule, column i reading only its rows above R(i) of g (at least row 0).
 * Only the sky's own pixels decide them: after the real rows change, a
 * second call recomputes them.  0, or -1 with errno ENOMEM.
 */
int above_fill(canvas *sky, int E, scene_above rule, const scene_geom *g);

/*
 * 1 when every column of g has the first water row of column 0: a
 * rectilinear view, whose water test (scene_water_point) reads only d_y
 * and d_z of the line of sight, which scene_pixel_dir computes without
 * the column's u (it adds u to d_x alone).  Callers then ask
 * scene_first_water_row once instead of once a column.
 */
int above_tops_shared(const scene_geom *g);

/* 1 when above_fill reads the same rows of every column under a and b
 * (a saved sky of rows rows; a and b of the same width), else 0. */
int above_same_tops(const scene_geom *a, const scene_geom *b, int rows);

#endif
