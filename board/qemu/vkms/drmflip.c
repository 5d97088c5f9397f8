/*
 * drmflip - the DRM display's flips alone, without reflect's renderer
 * (built from src/display/drm*.c): how its present() is paced on a real
 * driver, through the atomic and the legacy page flip.
 *
 *   drmflip [-d DEV] atomic|legacy N [LATE]
 *   drmflip [-d DEV] sky FILE [FBDEV]
 *
 * Opens the display (no console handling), then N times fills the back
 * buffer with one grey level and presents it; every LATE-th frame (0:
 * none) first sleeps 1.5 frame periods, a frame that misses its vblank.
 * Prints the rate of the flips, the longest present() and the display's
 * own line (flips, missed vblanks).  Exit 1 when the rate is not within
 * 10% of the mode's refresh, or more than one present() in 20 took longer
 * than two periods (a late frame must be shown at the next vblank, not
 * queued behind another; the margin is for an emulator whose host is
 * busy, which stalls the guest's clock now and then), or the display is
 * not using the flip asked for.
 *
 * sky: opens the display and writes the sky it read (its rows of pixels,
 * no padding) into FILE, then closes it; with FBDEV, that device is the
 * console's fbdev device (a missing one: the sky from the CRTC's
 * framebuffer itself).  Prints the display's line.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "base/clock.h"
#include "display/drm.h"

static int sky(const char *dev, const char *file, const char *fbdev)
{
	drm_opts o;
	display *d;
	char err[512];
	FILE *f;
	int y, rc = 0;

	memset(&o, 0, sizeof(o));
	o.path = dev;
	o.no_vt = 1;
	o.fbdev = fbdev;
	d = drm_open(&o, err, sizeof(err));
	if (!d) {
		fprintf(stderr, "drmflip: %s\n", err);
		return 1;
	}
	f = fopen(file, "wb");
	for (y = 0; f && y < d->pristine->height; y++)
		if (fwrite(canvas_row(d->pristine, y), canvas_bytes_pp(&d->pristine->fmt),
			   (size_t)d->pristine->width, f) != (size_t)d->pristine->width)
			break;
	if (!f || fclose(f) != 0 || y < d->pristine->height) {
		perror(file);
		rc = 1;
	}
	printf("drmflip: sky: %s\n", display_describe(d));
	display_close(d, 0);
	return rc;
}

int main(int argc, char **argv)
{
	const char *dev = "/dev/dri/card0";
	drm_opts o;
	display *d;
	char err[512];
	int a = 1, n, late, slow = 0, rc = 0;
	int64_t t0, longest = 0, period;
	double hz;

	if (argc > 2 && !strcmp(argv[1], "-d")) {
		dev = argv[2];
		a = 3;
	}
	if (argc - a >= 2 && !strcmp(argv[a], "sky"))
		return sky(dev, argv[a + 1], argc - a > 2 ? argv[a + 2] : NULL);
	if (argc - a < 2 || (strcmp(argv[a], "atomic") && strcmp(argv[a], "legacy"))) {
		fprintf(stderr, "usage: drmflip [-d DEV] atomic|legacy N [LATE]\n"
				"       drmflip [-d DEV] sky FILE [FBDEV]\n");
		return 2;
	}
	n = atoi(argv[a + 1]);
	late = argc - a > 2 ? atoi(argv[a + 2]) : 0;
	memset(&o, 0, sizeof(o));
	o.path = dev;
	o.no_vt = 1;
	o.legacy = !strcmp(argv[a], "legacy");
	d = drm_open(&o, err, sizeof(err));
	if (!d) {
		fprintf(stderr, "drmflip: %s\n", err);
		return 1;
	}
	period = (int64_t)(1e9 / d->refresh_hz);
	t0 = clock_mono_ns();
	for (int k = 0; k < n; k++) {
		canvas *c = display_back(d);
		int64_t s;

		for (int y = 0; y < c->height; y++)
			memset(canvas_row(c, y), (k * 8) & 0xff,
			       (size_t)c->width * canvas_bytes_pp(&c->fmt));
		if (late && k % late == late - 1) {
			struct timespec ts = { 0, (long)(period * 3 / 2) };

			nanosleep(&ts, NULL);
		}
		s = clock_mono_ns();
		if (display_present(d) < 0) {
			perror("drmflip: present");
			rc = 1;
			break;
		}
		s = clock_mono_ns() - s;
		if (s > longest)
			longest = s;
		if (s > 2 * period)
			slow++;
	}
	hz = n / ((double)(clock_mono_ns() - t0) / 1e9);
	printf("drmflip: %s: %d frames at %.2f Hz (mode %.2f Hz), longest present "
	       "%.1f ms, %d over two periods; %s\n",
	       argv[a], n, hz, d->refresh_hz, (double)longest / 1e6, slow,
	       display_describe(d));
	if (!late && (hz < d->refresh_hz * 0.9 || hz > d->refresh_hz * 1.1)) {
		printf("drmflip: FAIL: flips at %.2f Hz, not the mode's %.2f\n", hz,
		       d->refresh_hz);
		rc = 1;
	}
	if (slow > n / 20) {
		printf("drmflip: FAIL: %d of %d present() calls took over two "
		       "periods\n", slow, n);
		rc = 1;
	}
	if (!strstr(display_describe(d), o.legacy ? "legacy page flip" : "atomic page flip")) {
		printf("drmflip: FAIL: not the %s flip\n", argv[a]);
		rc = 1;
	}
	display_close(d, 0);
	return rc;
}
