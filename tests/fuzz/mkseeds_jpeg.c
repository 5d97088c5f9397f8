/*
 * mkseeds_jpeg.c - writes the generated seeds of tests/fuzz/corpus/jpeg:
 * small JPEGs of every kind libjpeg-turbo makes (4:4:4, 4:2:2, 4:2:0,
 * grey, progressive, CMYK), some with an EXIF orientation in either byte
 * order, and a few broken ones (cut, a lying EXIF offset, a frame header
 * of a huge size).  Deterministic for one libjpeg-turbo version.
 *
 *   cc tests/fuzz/mkseeds_jpeg.c -o build/mkseeds_jpeg -lturbojpeg
 *   build/mkseeds_jpeg tests/fuzz/corpus/jpeg
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <turbojpeg.h>

static const char *dir;

static void save(const char *name, const uint8_t *d, size_t n)
{
	char path[1024];
	FILE *fp;

	snprintf(path, sizeof path, "%s/%s", dir, name);
	fp = fopen(path, "wb");
	if (!fp || fwrite(d, 1, n, fp) != n || fclose(fp) != 0) {
		perror(path);
		exit(1);
	}
}

/* A smooth w x h picture (small files) with a little texture. */
static uint8_t *picture(int w, int h, int channels)
{
	uint8_t *p = malloc((size_t)w * (size_t)h * (size_t)channels);

	for (int y = 0; p && y < h; y++)
		for (int x = 0; x < w; x++)
			for (int c = 0; c < channels; c++)
				p[(y * w + x) * channels + c] = (uint8_t)(
					x * 255 / w * (c != 1) + y * 255 / h * (c != 0) +
					((x * 7 + y * 13 + c * 5) % 11) * 3);
	return p;
}

static uint8_t *jpeg(int w, int h, int pf, int samp, int flags,
		     unsigned long *n)
{
	int ch = pf == TJPF_CMYK ? 4 : 3;
	uint8_t *px = picture(w, h, ch), *out = NULL, *copy;
	tjhandle tj = tjInitCompress();

	if (!px || !tj ||
	    tjCompress2(tj, px, w, 0, h, pf, &out, n, samp, 75, flags) != 0) {
		fprintf(stderr, "tjCompress2: %s\n", tjGetErrorStr2(tj));
		exit(1);
	}
	copy = malloc(*n);
	memcpy(copy, out, *n);
	tjFree(out);
	tjDestroy(tj);
	free(px);
	return copy;
}

static void put16(uint8_t *p, unsigned v, int big)
{
	p[!big] = (uint8_t)(v >> 8);
	p[big] = (uint8_t)v;
}

/* j with an APP1 Exif segment (orientation o, IFD0 at ifd) after SOI. */
static void with_exif(const char *name, const uint8_t *j, unsigned long n,
		      int o, int big, unsigned ifd)
{
	uint8_t seg[36] = { 0xff, 0xe1, 0, 34, 'E', 'x', 'i', 'f', 0, 0 };
	uint8_t *t = seg + 10, *b = malloc(n + sizeof seg);

	memcpy(t, big ? "MM" : "II", 2);
	put16(t + 2, 42, big);
	put16(t + (big ? 4 : 6), 0, big);
	put16(t + (big ? 6 : 4), ifd, big);
	put16(t + 8, 1, big);
	put16(t + 10, 0x0112, big);
	put16(t + 12, 3, big);
	put16(t + (big ? 14 : 16), 0, big);
	put16(t + (big ? 16 : 14), 1, big);
	put16(t + 18, (unsigned)o, big);
	memcpy(b, j, 2);
	memcpy(b + 2, seg, sizeof seg);
	memcpy(b + 2 + sizeof seg, j + 2, n - 2);
	save(name, b, n + sizeof seg);
	free(b);
}

int main(int argc, char **argv)
{
	static const struct {
		const char *name;
		int w, h, pf, samp, flags;
	} kinds[] = {
		{ "rgb444.jpg", 16, 8, TJPF_RGB, TJSAMP_444, 0 },
		{ "rgb422.jpg", 17, 9, TJPF_RGB, TJSAMP_422, 0 },
		{ "rgb420.jpg", 23, 7, TJPF_RGB, TJSAMP_420, 0 },
		{ "rgb440.jpg", 8, 19, TJPF_RGB, TJSAMP_440, 0 },
		{ "rgb411-1x1.jpg", 1, 1, TJPF_RGB, TJSAMP_411, 0 },
		{ "grey.jpg", 9, 5, TJPF_RGB, TJSAMP_GRAY, 0 },
		{ "progressive420.jpg", 21, 13, TJPF_RGB, TJSAMP_420,
		  TJFLAG_PROGRESSIVE },
		{ "cmyk.jpg", 8, 8, TJPF_CMYK, TJSAMP_444, 0 },
	};
	unsigned long n;
	uint8_t *j;

	if (argc != 2) {
		fprintf(stderr, "usage: mkseeds_jpeg DIR\n");
		return 2;
	}
	dir = argv[1];
	for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
		j = jpeg(kinds[k].w, kinds[k].h, kinds[k].pf, kinds[k].samp,
			 kinds[k].flags, &n);
		save(kinds[k].name, j, n);
		free(j);
	}
	j = jpeg(24, 16, TJPF_RGB, TJSAMP_420, 0, &n);
	with_exif("exif6-ii.jpg", j, n, 6, 0, 8);
	with_exif("exif3-mm.jpg", j, n, 3, 1, 8);
	with_exif("exif5-mm.jpg", j, n, 5, 1, 8);
	with_exif("exif8-ii.jpg", j, n, 8, 0, 8);
	with_exif("bad-exif-offset.jpg", j, n, 6, 0, 0xfff0);
	save("bad-cut-half.jpg", j, n / 2);
	save("bad-cut-eoi.jpg", j, n - 2);
	for (unsigned long i = 2; i + 9 < n; i++)
		if (j[i] == 0xff && j[i + 1] == 0xc0) {
			put16(j + i + 5, 60000, 1);
			put16(j + i + 7, 60000, 1);
			break;
		}
	save("bad-huge-header.jpg", j, n);
	free(j);
	return 0;
}
