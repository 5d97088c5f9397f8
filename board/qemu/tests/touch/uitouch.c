/*
 * uitouch.c - a touchscreen made with uinput, for the touch test's guest.
 *
 *   uitouch DIR
 *
 * Creates an 800 x 480 multitouch panel (INPUT_PROP_DIRECT, 10 slots,
 * ABS_MT_POSITION_X 0..799, ABS_MT_POSITION_Y 0..479), as the Raspberry
 * Pi's 7-inch display reports, and says so by creating DIR/ready.  Then,
 * for each of these files as it appears in DIR (every wait bounded):
 *
 *   drag    one finger from the bottom edge (y 479) to the top edge
 *           (y 0) in 10 reports, then lifted; then DIR/dragged
 *   tap     a touch lifted at once, in place; then DIR/tapped
 *   unplug  the panel destroyed; exit 0 (also when it comes first)
 *
 * Exit 1 with a message on stderr when something fails or a wait runs
 * out.
 */
#include <errno.h>
#include <fcntl.h>
#include <linux/input.h>
#include <linux/uinput.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#define WAIT_S 300

static const char *dir;

static void die(const char *what)
{
	fprintf(stderr, "uitouch: %s: %s\n", what, strerror(errno));
	exit(1);
}

static void put(int fd, unsigned type, unsigned code, int value)
{
	struct input_event e;

	memset(&e, 0, sizeof(e));
	e.type = (unsigned short)type;
	e.code = (unsigned short)code;
	e.value = value;
	if (write(fd, &e, sizeof(e)) != (ssize_t)sizeof(e))
		die("write");
}

static void abs_axis(int fd, unsigned code, int max)
{
	struct uinput_abs_setup a;

	memset(&a, 0, sizeof(a));
	a.code = (unsigned short)code;
	a.absinfo.minimum = 0;
	a.absinfo.maximum = max;
	if (ioctl(fd, UI_SET_ABSBIT, code) < 0 || ioctl(fd, UI_ABS_SETUP, &a) < 0)
		die("UI_ABS_SETUP");
}

static int make_panel(void)
{
	struct uinput_setup us;
	int fd = open("/dev/uinput", O_WRONLY | O_NONBLOCK);

	if (fd < 0)
		die("/dev/uinput");
	if (ioctl(fd, UI_SET_EVBIT, EV_KEY) < 0 || ioctl(fd, UI_SET_KEYBIT, BTN_TOUCH) < 0 ||
	    ioctl(fd, UI_SET_EVBIT, EV_ABS) < 0 ||
	    ioctl(fd, UI_SET_PROPBIT, INPUT_PROP_DIRECT) < 0)
		die("UI_SET_*");
	abs_axis(fd, ABS_X, 799);
	abs_axis(fd, ABS_Y, 479);
	abs_axis(fd, ABS_MT_SLOT, 9);
	abs_axis(fd, ABS_MT_TRACKING_ID, 65535);
	abs_axis(fd, ABS_MT_POSITION_X, 799);
	abs_axis(fd, ABS_MT_POSITION_Y, 479);
	memset(&us, 0, sizeof(us));
	us.id.bustype = BUS_VIRTUAL;
	snprintf(us.name, sizeof(us.name), "uitouch panel");
	if (ioctl(fd, UI_DEV_SETUP, &us) < 0 || ioctl(fd, UI_DEV_CREATE) < 0)
		die("UI_DEV_CREATE");
	return fd;
}

static void mark(const char *name)
{
	char path[512];
	FILE *f;

	snprintf(path, sizeof(path), "%s/%s", dir, name);
	f = fopen(path, "w");
	if (!f || fclose(f))
		die(path);
}

static int exists(const char *name)
{
	char path[512];

	snprintf(path, sizeof(path), "%s/%s", dir, name);
	return access(path, F_OK) == 0;
}

/* Waits for DIR/name; 0 when it is there, 1 when DIR/unplug came. */
static int wait_for(const char *name)
{
	struct timespec ts = { 0, 50 * 1000000L };

	for (int k = 0; k < WAIT_S * 20; k++) {
		if (exists(name))
			return 0;
		if (exists("unplug"))
			return 1;
		nanosleep(&ts, NULL);
	}
	errno = ETIMEDOUT;
	die(name);
	return 1;
}

/* One report of slot 0: a contact (id >= 0) at x, y, or lifted. */
static void contact(int fd, int id, int x, int y, int first)
{
	put(fd, EV_ABS, ABS_MT_SLOT, 0);
	if (first || id < 0)
		put(fd, EV_ABS, ABS_MT_TRACKING_ID, id);
	if (id >= 0) {
		put(fd, EV_ABS, ABS_MT_POSITION_X, x);
		put(fd, EV_ABS, ABS_MT_POSITION_Y, y);
		put(fd, EV_ABS, ABS_X, x);
		put(fd, EV_ABS, ABS_Y, y);
	}
	if (first || id < 0)
		put(fd, EV_KEY, BTN_TOUCH, id >= 0);
	put(fd, EV_SYN, SYN_REPORT, 0);
}

int main(int argc, char **argv)
{
	int fd;

	if (argc != 2) {
		fprintf(stderr, "usage: uitouch DIR\n");
		return 2;
	}
	dir = argv[1];
	fd = make_panel();
	mark("ready");
	if (wait_for("drag") == 0) {
		contact(fd, 1, 400, 479, 1);
		for (int k = 1; k <= 10; k++)
			contact(fd, 1, 400, 479 - 479 * k / 10, 0);
		contact(fd, -1, 0, 0, 0);
		mark("dragged");
		if (wait_for("tap") == 0) {
			contact(fd, 2, 400, 240, 1);
			contact(fd, -1, 0, 0, 0);
			mark("tapped");
			wait_for("unplug");
		}
	}
	if (ioctl(fd, UI_DEV_DESTROY) < 0)
		die("UI_DEV_DESTROY");
	close(fd);
	return 0;
}
