/*
 * touch.h - a touch panel's gestures: the viewpoint under the fingers.
 *
 *   one finger dragged up / down      the eye higher / lower
 *   one finger dragged right / left   the eye farther / nearer
 *   two fingers spread / pinched      a narrower / wider field of view
 *   a tap                             pause (toggles)
 *   a double tap                      reset
 *
 * Drags and pinches move the view continuously: the recogniser adds up
 * how far the fingers went, in steps of the buttons' actions (a
 * fraction of one, or many), and the frame loop takes the sum at each
 * frame (touch_take()) and moves the view by it.  Positions count in
 * fractions of the panel's axis ranges (EVIOCGABS), so that a drag across
 * the whole panel is TOUCH_STEPS_PER_PANEL steps on any panel: top to
 * bottom is that many height-down steps, left to right that many farther
 * steps, and the two fingers' distance growing by a panel's width (in
 * those fractions, x and y alike) that many narrower steps.
 *
 * A touch is a tap if it is lifted within TOUCH_TAP_NS without moving
 * more than TOUCH_TAP_MOVE of the panel along either axis; once it moves
 * farther it is a drag, locked to the axis it moved most along, and the
 * whole way from where it touched down counts.  A second tap that touches
 * down within TOUCH_DOUBLE_NS of the first's release, within
 * TOUCH_DOUBLE_MOVE of it, makes a double tap; so a single tap pauses
 * only once TOUCH_DOUBLE_NS has passed without a second one
 * (touch_tick()).  A second finger makes a pinch, whatever the first one
 * did; a gesture ends when a finger it uses is lifted, and the fingers
 * still down do nothing until all are lifted.
 *
 * The recogniser below is pure: it reads evdev records (time, type, code,
 * value) of either protocol, multitouch slots (protocol B: ABS_MT_SLOT,
 * ABS_MT_TRACKING_ID, ABS_MT_POSITION_X/Y; -1 lifts a slot's contact) or
 * a single touch (ABS_X, ABS_Y, BTN_TOUCH), and acts at each SYN_REPORT.
 * After SYN_DROPPED it ignores everything up to the next SYN_REPORT and
 * asks for the device's state to be read back (touch_resync()); the
 * gesture under way then ends.  touch_evdev.c feeds it from a device.
 */
#ifndef TOUCH_H
#define TOUCH_H

#include <stddef.h>
#include <stdint.h>

#include "input/actions.h"

#define TOUCH_MS 1000000LL
#define TOUCH_TAP_NS (250 * TOUCH_MS)
#define TOUCH_TAP_MOVE 0.03
#define TOUCH_DOUBLE_NS (400 * TOUCH_MS)
#define TOUCH_DOUBLE_MOVE 0.1
#define TOUCH_STEPS_PER_PANEL 20.0
#define TOUCH_SLOTS 10
#define TOUCH_NO_DEADLINE INT64_MAX

struct touch_axis {
	int32_t min, max;	/* max > min */
};

struct touch_panel {
	int mt;			/* 1: multitouch slots; 0: a single touch */
	int slots;		/* 1 .. TOUCH_SLOTS (1 for a single touch) */
	struct touch_axis x, y;
};

/* One slot's contact: id -1 when nothing touches it. */
struct touch_contact {
	int32_t id;
	int32_t x, y;
};

/* What the fingers asked for since the last touch_take(), in steps of the
 * buttons' actions: height > 0 up, distance > 0 farther, fov > 0 wider. */
struct touch_motion {
	double height, distance, fov;
	int ended;		/* a drag or pinch ended */
};

enum touch_state { TOUCH_IDLE, TOUCH_PRESS, TOUCH_DRAG, TOUCH_PINCH, TOUCH_SPENT };

struct touch {
	struct touch_panel p;
	struct touch_contact c[TOUCH_SLOTS];
	int slot;		/* the slot events go to; -1: one beyond ours */
	int dropping;		/* after SYN_DROPPED, until SYN_REPORT */
	int32_t next_id;	/* a single touch's ids */
	enum touch_state state;
	int s0, s1;		/* the gesture's slots, and their ids */
	int32_t id0, id1;
	int64_t down_t;		/* when the press touched down */
	double u0, v0;		/* where (fractions of the panel) */
	double lu, lv;		/* where it was at the last report */
	double spacing;		/* the pinch's last spacing */
	int vertical;		/* the drag's axis */
	int pending;		/* a tap waiting to be single or double */
	int second;		/* ... and a press that may be its second */
	int64_t pend_t;		/* that tap's release */
	double pu, pv;
	struct touch_motion m;
};

void touch_init(struct touch *t, const struct touch_panel *p);
/* One evdev record at time t (ns, CLOCK_MONOTONIC); taps go into q.
 * Returns 1 when the device's state must be read back and given to
 * touch_resync() (a SYN_REPORT ended a dropped stretch), else 0. */
int touch_event(struct touch *t, int64_t time, unsigned type, unsigned code,
		int32_t value, struct actions_queue *q);
/* The device's state after a drop: p.slots contacts (a single touch: one,
 * id >= 0 if touching) and the current slot. */
void touch_resync(struct touch *t, const struct touch_contact *c, int slot);
/* A single tap whose double-tap time ran out by now pauses. */
void touch_tick(struct touch *t, int64_t now, struct actions_queue *q);
/* When touch_tick() would next do something, or TOUCH_NO_DEADLINE. */
int64_t touch_next_deadline(const struct touch *t);
/* The motion since the last call, then zero. */
void touch_take(struct touch *t, struct touch_motion *m);

/* ---- evdev: /dev/input/eventN ---- */

struct touch_evdev;

/*
 * Opens a touch panel, non-blocking, not grabbed (the console does not
 * read touches), its timestamps on CLOCK_MONOTONIC.  NULL with errno and
 * a message naming path in err: ENOENT, EACCES (needs the input group),
 * ENOTTY not an input device, ENODEV no absolute X and Y (not a touch
 * panel), EINVAL an axis with an empty range.
 */
struct touch_evdev *touch_evdev_open(const char *path, char *err, size_t errlen);
/* The same on an fd the touch_evdev then owns, without the device checks
 * (tests feed a pipe with struct input_event records, timed by now). */
struct touch_evdev *touch_evdev_adopt(int fd, const struct touch_panel *p);
/* 1 if the device at path is a touchscreen (INPUT_PROP_DIRECT with
 * ABS_MT_POSITION_X or ABS_X), 0 if not, -1 with errno if it cannot be
 * opened or asked (ENOTTY: not an input device). */
int touch_evdev_probe(const char *path);
/* Scans dir (NULL: /dev/input) for event* touchscreens: returns how many,
 * the first's path in first, every path (space-separated, in name order)
 * in all; -1 with errno if dir cannot be read. */
int touch_evdev_find(const char *dir, char *first, size_t firstlen,
		     char *all, size_t alllen);
int touch_evdev_fd(const struct touch_evdev *te);
/* Reads pending events (bounded per call).  Returns 0, or -1 with errno
 * ENODEV once when the device went away: warn, carry on.  The fd is
 * closed then and touch_evdev_fd() returns -1, as keys_evdev_handle(). */
int touch_evdev_handle(struct touch_evdev *te, short revents, int64_t now,
		       struct actions_queue *q);
void touch_evdev_tick(struct touch_evdev *te, int64_t now, struct actions_queue *q);
int64_t touch_evdev_next_deadline(const struct touch_evdev *te);
/* touch_take() of the device's recogniser; all zero for NULL. */
void touch_evdev_take(struct touch_evdev *te, struct touch_motion *m);
void touch_evdev_close(struct touch_evdev *te);

#endif
