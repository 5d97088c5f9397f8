/*
 * evdev.h - what the keyboard and the touch panel share of reading an
 * input device: opening it, and reading its records, whole, until it goes
 * away.
 */
#ifndef EVDEV_H
#define EVDEV_H

#include <linux/input.h>
#include <stddef.h>

/*
 * Opens path non-blocking and checks that it is an input device (grab:
 * EVIOCGRAB too).  Returns the fd, or -1 with errno: ENOENT, EACCES,
 * ENOTTY not an input device, EBUSY grabbed by another process.
 */
int evdev_open(const char *path, int grab);

/* An ioctl refused by what is not an input device: drivers answer
 * ENOTTY or EINVAL, a kernel or emulator without the call ENOSYS; all
 * mean "not an input device": ENOTTY for those, e for the others. */
int evdev_not_input_errno(int e);

/* The records read from one fd; a pipe (tests) may cut them anywhere. */
struct evdev_reader {
	int fd;
	size_t partial;		/* bytes of an incomplete record */
	unsigned char pbuf[sizeof(struct input_event)];
};

typedef void (*evdev_record_fn)(void *ctx, const struct input_event *ev);

/* Reads what is pending (a bounded batch; revents from poll()) and calls
 * fn on each whole record.  Returns 0, or -1 when the device went away
 * (unplugged, driver unbound, end of file on a pipe): the caller closes
 * the fd. */
int evdev_read(struct evdev_reader *r, short revents, evdev_record_fn fn,
	       void *ctx);

#endif
