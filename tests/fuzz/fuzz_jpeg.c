/*
 * fuzz_jpeg.c - the JPEG loader, its EXIF reader and fitting on arbitrary
 * bytes.
 *
 * exif_orientation reads the bytes themselves and must give 1 .. 8.  The
 * bytes, written to a file in a private temporary directory (the loader
 * reads paths), are loaded in a 32- and a 16-bit format: both fail with
 * a message naming the file or both give the same size, guards intact.
 * A small picture is then fitted to an odd screen in every mode, which
 * must write no byte outside it.
 */
#include "fuzz.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pixels/exif.h"
#include "pixels/fit.h"
#include "pixels/image.h"
#include "pixels/memfb.h"

/* Larger pictures are loaded once, not fitted: the limits of
 * image_jpeg.c are what they exercise. */
#define SMALL_PIXELS (256 * 256)

static char dir[256], in_path[300];

static void remove_dir(void)
{
	unlink(in_path);
	rmdir(dir);
}

static void make_dir(void)
{
	const char *tmp = getenv("TMPDIR");

	snprintf(dir, sizeof(dir), "%s/reflect-fuzz-jpeg-XXXXXX",
		 tmp && *tmp ? tmp : "/tmp");
	if (!mkdtemp(dir)) {
		perror("fuzz_jpeg: mkdtemp");
		abort();
	}
	snprintf(in_path, sizeof(in_path), "%s/in.jpg", dir);
	atexit(remove_dir);
}

static void write_input(const uint8_t *data, size_t size)
{
	int fd = open(in_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);

	if (fd < 0 || (size && write(fd, data, size) != (ssize_t)size) ||
	    close(fd) < 0) {
		perror("fuzz_jpeg: writing the input");
		abort();
	}
}

static void die(const char *what)
{
	fprintf(stderr, "fuzz_jpeg: %s\n", what);
	abort();
}

/* The picture on a 17x11 screen in every mode. */
static void check_fits(const memfb *img)
{
	canvas_format f;
	memfb *screen;

	if (canvas_format_by_name("bgr888", &f) < 0)
		abort();
	screen = memfb_new(17, 11, &f, 3);
	if (!screen)
		die("out of memory");
	for (int mode = 0; mode <= IMAGE_FIT_NONE; mode++) {
		memfb_poison(screen, 0xa5);
		if (image_fit_draw(&img->cv, &screen->cv, mode) < 0)
			die("fit failed");
		if (!memfb_guard_ok(screen) || !memfb_padding_ok(screen, 0xa5))
			die("fit wrote outside the screen");
	}
	memfb_free(screen);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const char *const formats[] = { "xrgb8888", "rgb565" };
	int o = exif_orientation(data, size), width = 0, height = 0;

	if (o < 1 || o > 8)
		die("orientation out of range");
	if (!dir[0])
		make_dir();
	write_input(data, size);
	for (size_t k = 0; k < sizeof(formats) / sizeof(formats[0]); k++) {
		canvas_format f;
		memfb *img = NULL;
		char err[512] = "";

		if (canvas_format_by_name(formats[k], &f) < 0)
			abort();
		if (image_load_jpeg(in_path, &f, &img, err, sizeof(err)) < 0) {
			if (img || !err[0] || k > 0 || !strstr(err, in_path))
				die("failed in one format only, or without "
				    "a message naming the file, or with an "
				    "image");
			return 0;
		}
		if (!img || !memfb_guard_ok(img) || img->cv.width < 1 ||
		    img->cv.height < 1 ||
		    (k > 0 && (img->cv.width != width ||
			       img->cv.height != height)))
			die("no image, a bad size or broken guards");
		width = img->cv.width;
		height = img->cv.height;
		if ((size_t)width * (size_t)height <= SMALL_PIXELS && k == 0)
			check_fits(img);
		memfb_free(img);
		if ((size_t)width * (size_t)height > SMALL_PIXELS)
			break;
	}
	return 0;
}
