/*
 * buttons_gpiod.h - buttons on GPIO lines through libgpiod (v1.6 API).
 *
 * Requests one line per --button spec for both-edge events, with the pull
 * the spec asks for, and feeds the edges into a buttons state machine
 * (buttons.h: debounce, auto-repeat).  The lines are requested as wired
 * (no ACTIVE_LOW flag): polarity is applied once, in buttons.c, where the
 * tests can see it; the pull resistor is requested per spec.  Consumer
 * name "reflect" (gpioinfo shows it).
 *
 * Frame-loop use:
 *
 *	bg = buttons_gpiod_open(chip, specs, n, &timing, now, err, sizeof err);
 *	loop:
 *		k = buttons_gpiod_fds(bg, fds + used, max - used);
 *		poll(fds, nfds, min(frame, buttons_timeout_ms(
 *			buttons_gpiod_next_deadline(bg), now)));
  *		now = clock_mono_ns();
 *		if (buttons_gpiod_handle(bg, fds + used, k, now, &q) < 0)
 *			warn once: buttons gone (strerror(errno)), carry on;
 *		buttons_gpiod_tick(bg, now, &q);	// after handle
 *		drain q;
 *
 * Refill the pollfds each iteration (cheap), or at least after handle()
 * returned -1: a lost line's fd is closed then, and a stale entry would
 * make poll() return POLLNVAL at once forever (a busy loop).
 *
 * Faults, with errno, the message buttons_gpiod_open() writes, and what
 * reflect should do (the caller prints; this module never exits):
 *
 *   ENOENT  the chip does not exist ("gpiochip9: no such GPIO chip"), or no
 *           line has the given name.  At start: error, exit 1, unless
 *           --buttons-optional, then warn and run without buttons.
 *   ENOTTY  the path is not a GPIO chip (e.g. /dev/null).  As ENOENT.
 *   EACCES  no permission on /dev/gpiochipN.  As ENOENT (the message says
 *           which device; the fix is a udev rule or the gpio group).
 *   ERANGE  offset past the chip's last line ("line 40: gpiochip0 has 32
 *           lines (0-31)").  Always an error, exit 1: a typo in the
 *           command line, not a board that may lack buttons.
 *   EBUSY   another process (or the kernel: a gpio-keys overlay, a LED)
 *           holds the line; the message names its consumer.  At start: as
 *           ENOENT (exit 1 unless --buttons-optional).
 *   EINVAL  the same line given for two actions, or a bad spec.  Exit 1.
 *   ENOSPC  more than BUTTONS_MAX buttons.  Exit 1.
 *   ENODEV from buttons_gpiod_handle(): the chip went away while running
 *           (unbound, module removed, USB GPIO unplugged: the kernel reports
 *           POLLHUP/POLLERR or read errors).  Warn once and carry on showing
 *           the lake; the lost lines' fds become -1 (poll ignores them) and
 *           their buttons are released, so nothing keeps repeating.
 *
 * The kernel's v1 event queue holds 16 edges and drops newer ones silently
 * when full; a lost edge shows as two edges of the same direction, or a
 * full queue.  Then the line's current value is read and fed in, so the
 * button ends in the right state whatever was lost.
 */
#ifndef BUTTONS_GPIOD_H
#define BUTTONS_GPIOD_H

#include <poll.h>
#include <stddef.h>
#include <stdint.h>

#include "input/actions.h"
#include "input/buttons.h"

/* Edges read per line per buttons_gpiod_handle() call at most, so a line
 * that chatters at MHz rates cannot wedge the frame loop. */
#define BUTTONS_GPIOD_MAX_EVENTS_PER_CALL 64

struct buttons_gpiod;

/*
 * Opens the chip and requests every spec's line.  chip: a name
 * ("gpiochip0"), a path ("/dev/gpiochip0"), a number ("0") or a label
 * ("pinctrl-bcm2711"), as gpiod_chip_open_lookup() takes; NULL means
 * "gpiochip0" for numeric lines, and line names are then looked up on every
 * chip.  With a chip given, names are looked up on that chip only.  t may be
 * NULL for the defaults; now is CLOCK_MONOTONIC ns.  Returns NULL with errno
 * as listed above and a one-line message in err.  n may be 0 (an empty set
 * with no fds).
 */
struct buttons_gpiod *buttons_gpiod_open(const char *chip, const struct buttons_spec *specs,
					 size_t n, const struct buttons_timing *t, int64_t now,
					 char *err, size_t errlen);

/* Writes one pollfd per button (events POLLIN; fd -1 once its line is
 * lost) into fds, at most max; returns how many it has in all (call with
 * max 0 to size the array). */
size_t buttons_gpiod_fds(const struct buttons_gpiod *bg, struct pollfd *fds, size_t max);

/*
 * After poll(): reads the pending edges of the lines whose fds (as written
 * by buttons_gpiod_fds(), with revents filled) are readable, and feeds them
 * to the state machine; events go to q.  Returns 0, or -1 with errno (ENODEV
 * for a chip that went away) the first time a line is lost; later calls
 * return 0 and the lost lines stay silent.
 */
int buttons_gpiod_handle(struct buttons_gpiod *bg, const struct pollfd *fds, size_t nfds,
			 int64_t now, struct actions_queue *q);

/* Settles debounces and emits repeats due by now; call at each frame,
 * after buttons_gpiod_handle(). */
void buttons_gpiod_tick(struct buttons_gpiod *bg, int64_t now, struct actions_queue *q);

/* When buttons_gpiod_tick() has something to do, or BUTTONS_NO_DEADLINE. */
int64_t buttons_gpiod_next_deadline(const struct buttons_gpiod *bg);

/* Number of buttons whose lines are still there. */
size_t buttons_gpiod_alive(const struct buttons_gpiod *bg);

/* Releases the lines and closes the chips; NULL is fine. */
void buttons_gpiod_close(struct buttons_gpiod *bg);

#endif
