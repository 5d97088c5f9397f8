/*
 * fuzz_png.c - the PNG loader on arbitrary bytes.
 *
 * The input is written to a file in a private temporary directory (the
 * loader reads paths) and loaded in a 32-, a 24- and a 16-bit format.  A
 * load either fails with a message or gives a canvas of the size the file
 * declares; a small image loaded as xrgb8888 is saved and loaded again
 * and must come back pixel for pixel (8-bit RGB survives a save).
 */
#include "fuzz.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pixels/image.h"
#include "pixels/memfb.h"

/* Larger images are loaded once (the first format), not re-encoded: the
 * limits of image.c are what they exercise, and they are slow. */
#define SMALL_PIXELS (256 * 256)

static char dir[256], in_path[300], out_path[300];

static void remove_dir(void)
{
	unlink(in_path);
	unlink(out_path);
	rmdir(dir);
}

static void make_dir(void)
{
	const char *tmp = getenv("TMPDIR");

	snprintf(dir, sizeof(dir), "%s/reflect-fuzz-png-XXXXXX",
		 tmp && *tmp ? tmp : "/tmp");
	if (!mkdtemp(dir)) {
		perror("fuzz_png: mkdtemp");
		abort();
	}
	snprintf(in_path, sizeof(in_path), "%s/in.png", dir);
	snprintf(out_path, sizeof(out_path), "%s/out.png", dir);
	atexit(remove_dir);
}

static void write_input(const uint8_t *data, size_t size)
{
	int fd = open(in_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);

	if (fd < 0 || (size && write(fd, data, size) != (ssize_t)size) ||
	    close(fd) < 0) {
		perror("fuzz_png: writing the input");
		abort();
	}
}

static int same_pixels(const canvas *a, const canvas *b)
{
	if (a->width != b->width || a->height != b->height)
		return 0;
	for (int j = 0; j < a->height; j++)
		for (int i = 0; i < a->width; i++)
			if (canvas_get(a, i, j) != canvas_get(b, i, j))
				return 0;
	return 1;
}

/* Saves what was loaded and loads it back. */
static void check_round_trip(const memfb *img, const canvas_format *f)
{
	memfb *again = NULL;
	char err[512];

	if (image_save_png(&img->cv, out_path, err, sizeof(err)) < 0) {
		fprintf(stderr, "fuzz_png: save failed: %s\n", err);
		abort();
	}
	if (image_load_png(out_path, f, &again, err, sizeof(err)) < 0) {
		fprintf(stderr, "fuzz_png: saved file does not load: %s\n", err);
		abort();
	}
	if (!same_pixels(&img->cv, &again->cv)) {
		fprintf(stderr, "fuzz_png: saved file loads differently\n");
		abort();
	}
	memfb_free(again);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const char *const formats[] = { "xrgb8888", "bgr888", "rgb565" };
	int width = 0, height = 0;

	if (!dir[0])
		make_dir();
	write_input(data, size);
	for (size_t k = 0; k < sizeof(formats) / sizeof(formats[0]); k++) {
		canvas_format f;
		memfb *img = NULL;
		char err[512] = "";

		if (canvas_format_by_name(formats[k], &f) < 0)
			abort();
		if (image_load_png(in_path, &f, &img, err, sizeof(err)) < 0) {
			/* The failure is the same in every format. */
			if (img || !err[0] || k > 0) {
				fprintf(stderr, "fuzz_png: %s: failed as %s only, or "
					"without a message or with an image\n", err,
					formats[k]);
				abort();
			}
			return 0;
		}
		if (!img || !memfb_guard_ok(img) || img->cv.width < 1 ||
		    img->cv.height < 1 ||
		    (k > 0 && (img->cv.width != width || img->cv.height != height))) {
			fprintf(stderr, "fuzz_png: as %s: no image, a bad size or "
				"broken guards\n", formats[k]);
			abort();
		}
		width = img->cv.width;
		height = img->cv.height;
		if (k == 0 && (size_t)width * (size_t)height <= SMALL_PIXELS)
			check_round_trip(img, &f);
		memfb_free(img);
		if ((size_t)width * (size_t)height > SMALL_PIXELS)
			break;
	}
	return 0;
}
