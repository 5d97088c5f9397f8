/*
 * exif.h - the orientation a JPEG's EXIF block asks for, and what it does.
 *
 * A camera stores the sensor's rows as they came and says in EXIF tag
 * 0x0112 how to turn them for display: 1 as stored, 2 mirrored left-right,
 * 3 turned half a turn, 4 mirrored top-bottom, 5 mirrored along the main
 * diagonal (transposed), 6 turned a quarter turn clockwise, 7 mirrored along
 * the other diagonal, 8 turned a quarter turn anticlockwise.
 */
#ifndef EXIF_H
#define EXIF_H

#include <stddef.h>
#include <stdint.h>

/*
 * The orientation (1 .. 8) of the JPEG in data[0 .. n): from IFD0 of the
 * first APP1 "Exif" segment before the first scan.  Hostile input is
 * expected: every length and offset is checked against the segment, and
 * anything missing, out of bounds or out of range gives 1 (as stored).
 */
int exif_orientation(const uint8_t *data, size_t n);

/* 1 if orientation o (1 .. 8) swaps width and height (5 .. 8). */
static inline int exif_swaps_sides(int o)
{
	return o >= 5 && o <= 8;
}

/*
 * Where the stored pixel (x, y) of a w x h picture goes when shown with
 * orientation o: (*dx, *dy) in the shown picture, which is h x w when
 * exif_swaps_sides(o).
 */
static inline void exif_place(int o, int w, int h, int x, int y, int *dx,
			      int *dy)
{
	switch (o) {
	case 2: *dx = w - 1 - x; *dy = y; break;
	case 3: *dx = w - 1 - x; *dy = h - 1 - y; break;
	case 4: *dx = x; *dy = h - 1 - y; break;
	case 5: *dx = y; *dy = x; break;
	case 6: *dx = h - 1 - y; *dy = x; break;
	case 7: *dx = h - 1 - y; *dy = w - 1 - x; break;
	case 8: *dx = y; *dy = w - 1 - x; break;
	default: *dx = x; *dy = y; break;
	}
}

#endif
