/*
 * fit.h - a picture fitted to a screen of another size.
 *
 *   cover    scaled (the same factor both ways) to fill the screen, the
 *            overflow cut off evenly on both sides (the default)
 *   contain  scaled to fit inside the screen whole; the bars beside or
 *            above and below it are black
 *   stretch  scaled to the screen's width and height separately
 *   none     not scaled: centred, cut off or with black bars
 *
 * Centring puts the odd pixel that is left over (a bar's or an overflow's)
 * on the right or at the bottom.  Each axis is resampled on its own: a
 * shrunk one by area averaging (every source pixel counts by how much of
 * the output pixel it covers), an enlarged one by linear interpolation
 * between the two nearest source pixels' centres, one of the same length
 * not at all, so a picture of the screen's size is copied unchanged.
 * Weights are fixed-point and sum exactly to one, so a flat picture stays
 * flat.
 */
#ifndef FIT_H
#define FIT_H

#include "pixels/canvas.h"

typedef enum image_fit {
	IMAGE_FIT_COVER,
	IMAGE_FIT_CONTAIN,
	IMAGE_FIT_STRETCH,
	IMAGE_FIT_NONE
} image_fit;

/* The names, in the order of image_fit, NULL-ended: for option tables. */
extern const char *const image_fit_names[];

/* A placed picture: its scaled size and where its top left corner lands
 * on the screen (negative where cover or none cut it off). */
typedef struct fit_rect {
	int x, y, w, h;
} fit_rect;

/* Where a pw x ph picture goes on an sw x sh screen (all sides >= 1). */
fit_rect image_fit_rect(int pw, int ph, int sw, int sh, image_fit mode);

/*
 * Draws src fitted to all of dst (each in its own format).  0, or -1 with
 * errno ENOMEM (the weight tables) or EINVAL (an empty canvas).
 */
int image_fit_draw(const canvas *src, canvas *dst, image_fit mode);

#endif
