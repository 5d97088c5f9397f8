/*
 * fbprobe - the qemu board's own framebuffer probe, independent of reflect.
 *
 * It proves that a guest kernel's /dev/fb0 behaves as the board claims
 * (geometry, pixel layout, readable and writable memory) before reflect is
 * ever run there, so that a failing board test can be blamed on the right
 * side.  Built static; runs as a plain command in the guest.
 *
 *   fbprobe [-d DEV] info            fields of FBIOGET_VSCREENINFO/FSCREENINFO
 *   fbprobe [-d DEV] expect W H BPP R G B
 *                                    exit 1 unless the screen is W x H at BPP
 *                                    bits with R,G,B bits per channel
 *   fbprobe [-d DEV] paint PATTERN   PATTERN: xy or inv (see pattern_channel)
 *   fbprobe [-d DEV] check PATTERN   exit 1 unless the screen shows PATTERN
 *   fbprobe [-d DEV] save FILE       the first page's pixels, row by row, raw
 *   fbprobe [-d DEV] shown FILE      the same from the pan offset: the page
 *                                    the screen shows where pans are shown
 *   fbprobe [-d DEV] load FILE       the inverse of save
 *   fbprobe [-d DEV] show FILE.ppm   an 8-bit P6 image at the top-left corner
 *                                    (clipped), each channel cut to its top
 *                                    native bits: a "sky" for reflect tests
 *
 * The patterns are defined on the native channel values, so every bit of
 * every channel varies across the screen and a host-side checker can
 * predict the screendump exactly (host: ppmcheck.py, same definition).
 */
#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

struct fb {
	int fd;
	struct fb_var_screeninfo var;
	struct fb_fix_screeninfo fix;
	uint8_t *mem;     /* first visible pixel (pan offsets applied) */
	uint8_t *map;
	size_t map_len;
	unsigned bytes_pp;
};

enum { PAT_XY, PAT_INV };

static int fb_open(struct fb *fb, const char *dev, int writable)
{
	size_t off;

	memset(fb, 0, sizeof *fb);
	fb->fd = open(dev, writable ? O_RDWR : O_RDONLY);
	if (fb->fd < 0)
		goto fail;
	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &fb->var) < 0 ||
	    ioctl(fb->fd, FBIOGET_FSCREENINFO, &fb->fix) < 0)
		goto close_fd;
	if (fb->var.bits_per_pixel != 16 && fb->var.bits_per_pixel != 32) {
		errno = ENOTSUP;
		goto close_fd;
	}
	fb->bytes_pp = fb->var.bits_per_pixel / 8;
	off = (size_t)fb->var.yoffset * fb->fix.line_length +
	      (size_t)fb->var.xoffset * fb->bytes_pp;
	if (off + (size_t)(fb->var.yres - 1) * fb->fix.line_length +
	    (size_t)fb->var.xres * fb->bytes_pp > fb->fix.smem_len) {
		errno = ERANGE;
		goto close_fd;
	}
	fb->map_len = fb->fix.smem_len;
	fb->map = mmap(NULL, fb->map_len, PROT_READ | (writable ? PROT_WRITE : 0),
		       MAP_SHARED, fb->fd, 0);
	if (fb->map == MAP_FAILED)
		goto close_fd;
	fb->mem = fb->map + off;
	return 0;

close_fd:
	{
		int e = errno;
		close(fb->fd);
		errno = e;
	}
fail:
	return -1;
}

static void fb_close(struct fb *fb)
{
	if (fb == NULL || fb->fd < 0)
		return;
	/* Deferred-I/O drivers (DRM fbdev emulation) copy the shadow buffer
	 * to the device on fsync instead of up to 50 ms later. */
	fsync(fb->fd);
	munmap(fb->map, fb->map_len);
	close(fb->fd);
	fb->fd = -1;
}

/*
 * Native value of one channel of the pattern at (x, y); len is the
 * channel's bit count.  xy: red counts x, green counts y, blue mixes the
 * high parts of both so a shift by 2^len in either direction still shows.
 * inv: the bitwise complement of xy, to tell a painted screen from a
 * restored one.
 */
static uint32_t pattern_channel(int pat, int ch, unsigned x, unsigned y,
				const struct fb_var_screeninfo *v)
{
	unsigned lr = v->red.length, lg = v->green.length;
	unsigned len = ch == 0 ? lr : ch == 1 ? lg : v->blue.length;
	uint32_t mask = len >= 32 ? 0xffffffffu : (1u << len) - 1;
	uint32_t val;

	if (ch == 0)
		val = x;
	else if (ch == 1)
		val = y;
	else
		val = (x >> lr) * 5 + (y >> lg) * 11 + (x ^ y);
	val &= mask;
	return pat == PAT_INV ? ~val & mask : val;
}

static uint32_t pattern_pixel(int pat, unsigned x, unsigned y,
			      const struct fb_var_screeninfo *v)
{
	return pattern_channel(pat, 0, x, y, v) << v->red.offset |
	       pattern_channel(pat, 1, x, y, v) << v->green.offset |
	       pattern_channel(pat, 2, x, y, v) << v->blue.offset;
}

static uint32_t fb_get(const struct fb *fb, unsigned x, unsigned y)
{
	const uint8_t *p = fb->mem + (size_t)y * fb->fix.line_length +
			   (size_t)x * fb->bytes_pp;
	if (fb->bytes_pp == 2)
		return *(const uint16_t *)(const void *)p;
	return *(const uint32_t *)(const void *)p;
}

static void fb_put(struct fb *fb, unsigned x, unsigned y, uint32_t px)
{
	uint8_t *p = fb->mem + (size_t)y * fb->fix.line_length +
		     (size_t)x * fb->bytes_pp;
	if (fb->bytes_pp == 2)
		*(uint16_t *)(void *)p = (uint16_t)px;
	else
		*(uint32_t *)(void *)p = px;
}

/* Bits that carry colour: transp/padding bits are excluded from checks. */
static uint32_t colour_mask(const struct fb_var_screeninfo *v)
{
	const struct fb_bitfield *f[3] = { &v->red, &v->green, &v->blue };
	uint32_t m = 0;
	int i;

	for (i = 0; i < 3; i++)
		m |= (f[i]->length >= 32 ? 0xffffffffu : (1u << f[i]->length) - 1)
		     << f[i]->offset;
	return m;
}

static int parse_pattern(const char *s)
{
	if (strcmp(s, "xy") == 0)
		return PAT_XY;
	if (strcmp(s, "inv") == 0)
		return PAT_INV;
	return -1;
}

static void print_field(const char *name, const struct fb_bitfield *f)
{
	printf("%s=%u/%u\n", name, f->offset, f->length);
}

static int cmd_info(const struct fb *fb)
{
	const struct fb_var_screeninfo *v = &fb->var;
	char id[sizeof fb->fix.id + 1];

	memcpy(id, fb->fix.id, sizeof fb->fix.id);
	id[sizeof fb->fix.id] = '\0';
	printf("id=%s\n", id);
	printf("xres=%u\nyres=%u\n", v->xres, v->yres);
	printf("xres_virtual=%u\nyres_virtual=%u\n", v->xres_virtual, v->yres_virtual);
	printf("xoffset=%u\nyoffset=%u\n", v->xoffset, v->yoffset);
	printf("bits_per_pixel=%u\n", v->bits_per_pixel);
	print_field("red", &v->red);
	print_field("green", &v->green);
	print_field("blue", &v->blue);
	print_field("transp", &v->transp);
	printf("line_length=%u\nsmem_len=%u\n", fb->fix.line_length, fb->fix.smem_len);
	printf("type=%u\nvisual=%u\n", fb->fix.type, fb->fix.visual);
	return 0;
}

static int cmd_expect(const struct fb *fb, char **a)
{
	const struct fb_var_screeninfo *v = &fb->var;
	unsigned long want[6];
	unsigned long have[6] = { v->xres, v->yres, v->bits_per_pixel,
				  v->red.length, v->green.length, v->blue.length };
	int i, ok = 1;

	for (i = 0; i < 6; i++) {
		want[i] = strtoul(a[i], NULL, 10);
		ok &= want[i] == have[i];
	}
	if (!ok) {
		fprintf(stderr, "fbprobe: screen is %lux%lu %lu bpp rgb %lu/%lu/%lu, "
			"expected %lux%lu %lu bpp rgb %lu/%lu/%lu\n",
			have[0], have[1], have[2], have[3], have[4], have[5],
			want[0], want[1], want[2], want[3], want[4], want[5]);
		return 1;
	}
	return 0;
}

static int cmd_paint(struct fb *fb, int pat)
{
	unsigned x, y;

	for (y = 0; y < fb->var.yres; y++)
		for (x = 0; x < fb->var.xres; x++)
			fb_put(fb, x, y, pattern_pixel(pat, x, y, &fb->var));
	return 0;
}

static int cmd_check(const struct fb *fb, int pat)
{
	uint32_t m = colour_mask(&fb->var);
	unsigned long bad = 0;
	unsigned x, y;

	for (y = 0; y < fb->var.yres; y++)
		for (x = 0; x < fb->var.xres; x++) {
			uint32_t want = pattern_pixel(pat, x, y, &fb->var);
			uint32_t have = fb_get(fb, x, y) & m;
			if (have != want && bad++ == 0)
				fprintf(stderr, "fbprobe: first mismatch at %u,%u: "
					"0x%08x, expected 0x%08x\n", x, y,
					(unsigned)have, (unsigned)want);
		}
	if (bad) {
		fprintf(stderr, "fbprobe: %lu pixels differ\n", bad);
		return 1;
	}
	return 0;
}

/* The screen's rows from line `first`, column `left`. */
static int cmd_save(const struct fb *fb, const char *path, unsigned first,
		    unsigned left)
{
	size_t row = (size_t)fb->var.xres * fb->bytes_pp;
	const unsigned char *base = fb->mem + (size_t)first * fb->fix.line_length +
				    (size_t)left * fb->bytes_pp;
	FILE *f = fopen(path, "wb");
	unsigned y;

	if (f == NULL)
		goto fail;
	if (((size_t)first + fb->var.yres) * fb->fix.line_length > fb->fix.smem_len) {
		fprintf(stderr, "fbprobe: line %u is past the buffer\n", first);
		fclose(f);
		return 1;
	}
	for (y = 0; y < fb->var.yres; y++)
		if (fwrite(base + (size_t)y * fb->fix.line_length, 1, row, f) != row)
			goto close_file;
	if (fclose(f) != 0)
		goto fail;
	return 0;

close_file:
	fclose(f);
fail:
	perror(path);
	return 1;
}

static int cmd_load(struct fb *fb, const char *path)
{
	size_t row = (size_t)fb->var.xres * fb->bytes_pp;
	FILE *f = fopen(path, "rb");
	unsigned y;

	if (f == NULL)
		goto fail;
	for (y = 0; y < fb->var.yres; y++)
		if (fread(fb->mem + (size_t)y * fb->fix.line_length, 1, row, f) != row)
			goto close_file;
	fclose(f);
	return 0;

close_file:
	fclose(f);
	fprintf(stderr, "fbprobe: %s: short file\n", path);
	return 1;
fail:
	perror(path);
	return 1;
}

/* One header field of a P6 file: a decimal number after blanks/comments. */
static int ppm_field(FILE *f, unsigned long *v)
{
	int c;

	for (;;) {
		c = getc(f);
		if (c == '#')
			while (c != '\n' && c != EOF)
				c = getc(f);
		else if (c != ' ' && c != '\t' && c != '\n' && c != '\r')
			break;
	}
	if (c < '0' || c > '9')
		return -1;
	*v = 0;
	while (c >= '0' && c <= '9') {
		if (*v > 100000)
			return -1;
		*v = *v * 10 + (unsigned long)(c - '0');
		c = getc(f);
	}
	/* Exactly one blank ends the header's last field. */
	return c == EOF ? -1 : 0;
}

static uint32_t native_channel(unsigned v8, const struct fb_bitfield *f)
{
	if (f->length >= 8)
		return (uint32_t)v8 << (f->length - 8) << f->offset;
	return (uint32_t)(v8 >> (8 - f->length)) << f->offset;
}

static int cmd_show(struct fb *fb, const char *path)
{
	const struct fb_var_screeninfo *v = &fb->var;
	unsigned long w, h, maxval, x, y;
	unsigned char px[3];
	FILE *f = fopen(path, "rb");

	if (f == NULL)
		goto fail;
	if (getc(f) != 'P' || getc(f) != '6' || ppm_field(f, &w) < 0 ||
	    ppm_field(f, &h) < 0 || ppm_field(f, &maxval) < 0 || maxval != 255)
		goto bad_file;
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			if (fread(px, 1, 3, f) != 3)
				goto bad_file;
			if (x < v->xres && y < v->yres)
				fb_put(fb, (unsigned)x, (unsigned)y,
				       native_channel(px[0], &v->red) |
				       native_channel(px[1], &v->green) |
				       native_channel(px[2], &v->blue));
		}
	fclose(f);
	return 0;

bad_file:
	fclose(f);
	fprintf(stderr, "fbprobe: %s: not an 8-bit P6 PPM, or short\n", path);
	return 1;
fail:
	perror(path);
	return 1;
}

static int usage(void)
{
	fprintf(stderr, "usage: fbprobe [-d DEV] info | expect W H BPP R G B | "
		"paint xy|inv | check xy|inv | save FILE | shown FILE | load FILE | "
		"show FILE.ppm\n");
	return 2;
}

int main(int argc, char **argv)
{
	const char *dev = "/dev/fb0";
	struct fb fb;
	const char *cmd;
	int argi = 1, rc, pat = -1, writable;

	if (argc > 2 && strcmp(argv[1], "-d") == 0) {
		dev = argv[2];
		argi = 3;
	}
	if (argi >= argc)
		return usage();
	cmd = argv[argi++];
	if (strcmp(cmd, "paint") == 0 || strcmp(cmd, "check") == 0) {
		if (argi + 1 != argc || (pat = parse_pattern(argv[argi])) < 0)
			return usage();
	} else if (strcmp(cmd, "save") == 0 || strcmp(cmd, "load") == 0 ||
		   strcmp(cmd, "show") == 0 || strcmp(cmd, "shown") == 0) {
		if (argi + 1 != argc)
			return usage();
	} else if (strcmp(cmd, "expect") == 0) {
		if (argi + 6 != argc)
			return usage();
	} else if (strcmp(cmd, "info") != 0 || argi != argc) {
		return usage();
	}
	writable = strcmp(cmd, "paint") == 0 || strcmp(cmd, "load") == 0 ||
		   strcmp(cmd, "show") == 0;
	if (fb_open(&fb, dev, writable) < 0) {
		fprintf(stderr, "fbprobe: %s: %s\n", dev, strerror(errno));
		return 1;
	}
	if (strcmp(cmd, "info") == 0)
		rc = cmd_info(&fb);
	else if (strcmp(cmd, "expect") == 0)
		rc = cmd_expect(&fb, argv + argi);
	else if (strcmp(cmd, "paint") == 0)
		rc = cmd_paint(&fb, pat);
	else if (strcmp(cmd, "check") == 0)
		rc = cmd_check(&fb, pat);
	else if (strcmp(cmd, "save") == 0)
		rc = cmd_save(&fb, argv[argi], 0, 0);
	else if (strcmp(cmd, "shown") == 0)
		rc = cmd_save(&fb, argv[argi], fb.var.yoffset, fb.var.xoffset);
	else if (strcmp(cmd, "show") == 0)
		rc = cmd_show(&fb, argv[argi]);
	else
		rc = cmd_load(&fb, argv[argi]);
	fb_close(&fb);
	return rc;
}
