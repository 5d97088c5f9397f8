/*
 * fbdev_wait.h - inside the fbdev display: FBIO_WAITFORVSYNC, probed once
 * and then bounded by a one-shot timer (fbdev.h says why and how).
 */
#ifndef FBDEV_WAIT_H
#define FBDEV_WAIT_H

#include <stdint.h>

#include "display/fbdev.h"

enum fbdev_vsync_state { FBDEV_VSYNC_UNTRIED, FBDEV_VSYNC_ON, FBDEV_VSYNC_OFF };

typedef struct fbdev_vsync {
	int fd;
	int timeout_ms;
	enum fbdev_vsync_state state;
	fbdev_bound bound;
	int have_bound; /* without a timer only the slow-call rule bounds */
	char why[96];   /* why there is no vsync */
} fbdev_vsync;

/* Sets up the bound and times three waits on fd: state ON if they wait,
 * OFF with why if not. */
void fbdev_vsync_start(fbdev_vsync *vs, int fd, int timeout_ms);
/* One bounded wait, if ON: its duration; -1 when there was no wait, or
 * when it failed or ran past the bound (then OFF for good, with why). */
int64_t fbdev_vsync_wait(fbdev_vsync *vs);
/* The timer deleted; a vsync never started, or NULL, is fine. */
void fbdev_vsync_stop(fbdev_vsync *vs);

#endif
