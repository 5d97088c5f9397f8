/*
 * image.h - PNG and JPEG files to canvases, canvases to PNG files.
 *
 * image_load reads either, chosen by the file's first bytes (not by its
 * name), and image_load_fitted fits what it read to a screen (fit.h).
 *
 * Loading accepts any PNG libpng reads: grey, grey+alpha, palette (with or
 * without tRNS), RGB, RGBA, 1/2/4/8/16 bits, interlaced or not.  16-bit
 * samples are scaled (rounded) to 8 bits.  Alpha is composited on black:
 * out = colour * alpha / 255, rounded, so a transparent pixel loads as black
 * whatever colour it stores.  No gamma or colour-profile conversion is
 * done: samples are used as stored (gAMA, cHRM, iCCP, sRGB are ignored), as
 * a framebuffer shows them.
 *
 * Saving writes 8-bit RGB, never interlaced, atomically: the data goes to a
 * temporary file in the target's directory, is fsync'ed and renamed over the
 * target, and the temporary file is removed on any failure, so a failed or
 * interrupted save leaves the old file (or no file) and nothing else.
 *
 * JPEG loading (image_jpeg.c) accepts baseline, extended and progressive
 * JPEGs in grey, YCbCr or RGB, any chroma subsampling, through
 * libjpeg-turbo; CMYK is refused.  The picture is turned and mirrored as
 * its EXIF orientation says (exif.h), so its size is the shown one.
 * Samples are used as stored here too (an embedded ICC profile is ignored).
 */
#ifndef IMAGE_H
#define IMAGE_H

#include "pixels/canvas.h"
#include "pixels/fit.h"
#include "pixels/memfb.h"

#include <stddef.h>

/* The most pixels a loaded image may have: a 16384x4096 or 8192x8192. */
#define IMAGE_MAX_PIXELS (8192ul * 8192ul)

/*
 * Load the PNG at path into a new memfb of format f (no stride padding).
 * Only a regular file is read (opened without blocking, so a FIFO or a
 * device is refused at once); the limits of image.c (chunk sizes, pixel
 * count, the pixels a file of its size can hold) refuse a hostile file
 * before it costs memory or time.
 * 0 and *out on success; -1 with a one-line message in err (which names
 * path), errno set (from the system call that failed, EINVAL for a file
 * that is not a valid PNG, not a regular file or an unsupported format,
 * EFBIG for an image wider or taller than MEMFB_MAX_SIDE or of more than
 * IMAGE_MAX_PIXELS, ENOMEM), and *out = NULL.
 * err may be NULL.
 */
int image_load_png(const char *path, const canvas_format *f, memfb **out,
		   char *err, size_t errlen);

/*
 * Load the JPEG at path, as image_load_png does a PNG: the same contract,
 * errors and limits (and those of image_jpeg.c: the file's size, the
 * pixels a file of its size can hold).
 */
int image_load_jpeg(const char *path, const canvas_format *f, memfb **out,
		    char *err, size_t errlen);

/* Load the PNG or JPEG at path, by its signature; anything else is
 * refused (EINVAL) as neither. */
int image_load(const char *path, const canvas_format *f, memfb **out,
	       char *err, size_t errlen);

/*
 * Load the PNG or JPEG at path onto a new w x h memfb of format f, fitted
 * by mode (fit.h); w and h 0: the picture's own size (as image_load).
 */
int image_load_fitted(const char *path, const canvas_format *f, int w,
		      int h, image_fit mode, memfb **out, char *err,
		      size_t errlen);

/*
 * Save the canvas as an 8-bit RGB PNG at path (atomically, see above).
 * 0 on success; -1 with a message in err and errno set.
 */
int image_save_png(const canvas *c, const char *path, char *err,
		   size_t errlen);

#endif
