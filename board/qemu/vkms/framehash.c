/*
 * framehash - the host half of drmprobe capture: the hash of PNG images as
 * drmprobe computes it for a screen (64-bit FNV-1a over every pixel as a
 * 0x00RRGGBB word, rows top down), one line "HASH FILE" each.
 *
 *   framehash FILE.png...
 *
 * The PNGs are what reflect --image writes (8-bit RGB); they are read
 * with the program's own loader (src/pixels/image.c).  Exit 1 when a file
 * cannot be read.
 */
#include <stdio.h>
#include <stdint.h>

#include "pixels/canvas.h"
#include "pixels/image.h"
#include "pixels/memfb.h"

int main(int argc, char **argv)
{
	canvas_format xrgb;
	int rc = 0;

	if (canvas_format_by_name("xrgb8888", &xrgb) < 0)
		return 2;
	for (int a = 1; a < argc; a++) {
		char err[512];
		memfb *img = NULL;
		uint64_t hash = 0xcbf29ce484222325u;

		if (image_load_png(argv[a], &xrgb, &img, err, sizeof(err)) < 0) {
			fprintf(stderr, "framehash: %s\n", err);
			rc = 1;
			continue;
		}
		for (int y = 0; y < img->cv.height; y++)
			for (int x = 0; x < img->cv.width; x++)
				hash = (hash ^ canvas_get(&img->cv, x, y)) *
				       0x100000001b3u;
		printf("%016llx %s\n", (unsigned long long)hash, argv[a]);
		memfb_free(img);
	}
	return rc;
}
