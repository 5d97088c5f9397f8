/*
 * skywatch.h - noticing that another program has repainted the sky
 * (--follow-sky): a slideshow, a clock, drawing into the same screen.
 *
 * The sky of column i is its rows 0 .. top[i]-1 (scene_first_water_row):
 * the pixels reflect never writes and the renderer samples.  Reading all
 * of them every frame would cost as much as a frame where framebuffer
 * memory is slow to read, so each check compares about `samples` of them
 * with the sky in use, and only a check that finds a difference leads to
 * a full read (skywatch_copy).  A sample is a run: the sky pixels of one
 * row in a block of SKYWATCH_RUN columns, adjacent in memory, so that a
 * check costs a few cache lines (or bus bursts) a run instead of one a
 * pixel.  The runs of one check are spread over the whole sky (run
 * n*step mod total, numbered block by block down each block's rows, step
 * coprime with total), and each check takes the next values of n, so a
 * repaint of most of the sky is seen by the next check and any change at
 * all that stays within skywatch_cycle() checks of the canvas it is on.
 *
 * Bounded work: after a full read, no check is made for `gap` frames, so
 * a sky that changes every frame is read once every gap frames and the
 * loop goes on drawing.  Pure: canvases and a frame counter in, a verdict
 * out; the display reads the device (display.h, take_sky).
 */
#ifndef SKYWATCH_H
#define SKYWATCH_H

#include <stddef.h>
#include <stdint.h>

#include "pixels/canvas.h"
#include "pixels/memfb.h"

/* The loop's settings (docs/accuracy.md has what they cost). */
#define SKYWATCH_SAMPLES 1024
#define SKYWATCH_GAP 8
#define SKYWATCH_RUN 16
/* Canvases watched apart (the pages of a double buffer). */
#define SKYWATCH_SOURCES 2

typedef struct skywatch {
	int width;
	size_t bpp;
	int *top;        /* per column: rows 0 .. top[i]-1 are sky */
	int max_top;
	int nblocks;     /* of SKYWATCH_RUN columns, the last one narrower */
	int *block_min;  /* per block: its rows all sky in every column */
	uint64_t *first; /* nblocks + 1: the number of block b's row 0 */
	uint64_t total, step; /* runs */
	uint64_t pos[SKYWATCH_SOURCES]; /* each canvas's next n */
	int runs, gap;   /* runs a check */
	int64_t taken;   /* frame of the last full read */
	int read_once;   /* a full read has been made */
} skywatch;

/*
 * For a screen `width` columns wide of bpp bytes a pixel whose column i
 * has top[i] rows of sky (clipped to 0 .. height).  0, or -1 with errno
 * ENOMEM (then fini is still fine).
 */
int skywatch_init(skywatch *w, const int *top, int width, int height,
		  size_t bpp, int samples, int gap);
void skywatch_fini(skywatch *w);

/* Whether frame may be checked: gap frames after the last full read. */
int skywatch_due(const skywatch *w, int64_t frame);

/* The next samples of canvas k (0 .. SKYWATCH_SOURCES-1) of seen against
 * known (same size and format): 1 if one differs, else 0. */
int skywatch_sample(skywatch *w, int k, const canvas *seen,
		    const canvas *known);

/* Copies the sky pixels (only those) of src into dst. */
void skywatch_copy(const skywatch *w, canvas *dst, const canvas *src);

/*
 * The new sky, read beside the old one: a copy of old with the sky pixels
 * of seen (skywatch_copy), for the caller to swap in between frames.
 * NULL with errno 0 when no pixel differs from old (nothing to take), or
 * with ENOMEM.
 */
memfb *skywatch_read(const skywatch *w, const memfb *old, const canvas *seen);

/* A full read was made at frame: the next check waits gap frames. */
void skywatch_taken(skywatch *w, int64_t frame);

/* Checks of one canvas that see every sky pixel at least once (the runs
 * over the runs a check). */
uint64_t skywatch_cycle(const skywatch *w);

#endif
