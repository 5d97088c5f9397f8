/*
 * gpioprobe - the gpio-sim selftest's guest program (linked -static with
 * libgpiod.a and reflect's buttons modules).
 *
 *   gpioprobe value CHIP OFFSET
 *	prints the line's value as plain libgpiod sees it (input, no bias)
 *   gpioprobe buttons CHIPDEV SIM_DIR CONFIG_DIR
 *	drives buttons_gpiod.c on a live gpio-sim chip of 8 lines (line 3
 *	named "btn-pause"), pressing buttons by writing "pull-down" /
 *	"pull-up" to SIM_DIR/sim_gpioK/pull, and checks the action events,
 *	the fault codes, and finally removal of the chip (CONFIG_DIR/live = 0)
 *	while the lines are held.
 *   gpioprobe evdev
 *	drives keys_evdev.c's reader with a uinput device standing in for a
 *	gpio-keys board: press, repeat, release, keys held at open, a flood
 *	that overflows evdev's buffer (SYN_DROPPED), grab, unplug.
 *
 * One "ok"/"FAIL" line per check; exit 0 if all passed.
 */
#include <errno.h>
#include <fcntl.h>
#include <gpiod.h>
#include <linux/input.h>
#include <linux/uinput.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include "base/clock.h"
#include "input/actions.h"
#include "input/buttons.h"
#include "input/buttons_gpiod.h"
#include "input/keys.h"

static int failures;
static const char *sim_dir;

#define CHECK(cond, ...)                                  \
	do {                                              \
		if (cond) {                               \
			printf("ok   ");              \
		} else {                                  \
			printf("FAIL ");              \
			failures++;                       \
		}                                         \
		printf(__VA_ARGS__);                      \
		putchar('\n');                            \
		fflush(stdout);                           \
	} while (0)

static int write_file(const char *path, const char *text)
{
	int fd = open(path, O_WRONLY);
	ssize_t n;

	if (fd < 0)
		return -1;
	n = write(fd, text, strlen(text));
	close(fd);
	return n == (ssize_t)strlen(text) ? 0 : -1;
}

/* The simulated finger: pull line k down (pressed, for active-low) or up. */
static void pull(int k, int up)
{
	char path[512];
	snprintf(path, sizeof(path), "%s/sim_gpio%d/pull", sim_dir, k);
	if (write_file(path, up ? "pull-up" : "pull-down") < 0) {
		printf("FAIL write %s: %s\n", path, strerror(errno));
		failures++;
	}
}

static int sim_value(int k)
{
	char path[512], buf[8] = "";
	int fd, n;

	snprintf(path, sizeof(path), "%s/sim_gpio%d/value", sim_dir, k);
	fd = open(path, O_RDONLY);
	if (fd < 0)
		return -1;
	n = (int)read(fd, buf, sizeof(buf) - 1);
	close(fd);
	return n > 0 ? buf[0] - '0' : -1;
}

struct counts {
	int n[ACTION_COUNT];
	int total;
	int handle_rc;		/* first nonzero return of handle() */
	int handle_errno;
	int64_t first_ns;	/* when the first event came out */
};

/* The frame loop in miniature: poll until the next deadline or the end,
 * handle readable fds, tick, count the events. */
static void run_for(struct buttons_gpiod *bg, int ms, struct counts *c)
{
	struct pollfd fds[BUTTONS_MAX];
	struct actions_queue q;
	int64_t end = clock_mono_ns() + (int64_t)ms * 1000000;
	size_t n = buttons_gpiod_fds(bg, fds, BUTTONS_MAX);

	memset(c, 0, sizeof(*c));
	actions_queue_init(&q);
	for (int64_t t = clock_mono_ns(); t < end; t = clock_mono_ns()) {
		int64_t d = buttons_gpiod_next_deadline(bg);
		int timeout = buttons_timeout_ms(d < end ? d : end, t);
		n = buttons_gpiod_fds(bg, fds, BUTTONS_MAX);
		if (poll(fds, n, timeout) < 0 && errno != EINTR)
			break;
		t = clock_mono_ns();
		if (buttons_gpiod_handle(bg, fds, n, t, &q) < 0 && !c->handle_rc) {
			c->handle_rc = -1;
			c->handle_errno = errno;
		}
		buttons_gpiod_tick(bg, t, &q);
		for (enum action a; (a = actions_queue_pop(&q)) != ACTION_NONE;) {
			if (!c->total)
				c->first_ns = clock_mono_ns();
			c->n[a]++;
			c->total++;
		}
	}
}

static int cmd_value(const char *chipname, const char *offset)
{
	struct gpiod_line *line = gpiod_line_get(chipname, (unsigned)atoi(offset));
	int v;

	if (!line || gpiod_line_request_input(line, "gpioprobe") < 0) {
		fprintf(stderr, "gpioprobe: %s %s: %s\n", chipname, offset, strerror(errno));
		return 1;
	}
	v = gpiod_line_get_value(line);
	gpiod_line_release(line);
	gpiod_line_close_chip(line);
	if (v < 0)
		return 1;
	printf("%d\n", v);
	return 0;
}

/* How the kernel queues a burst of edges on a line nobody reads: prints
 * the number of edges queued after n toggles, whether two neighbours have
 * the same direction (edges lost between them) and whether the last one
 * matches the final level.  Returns the count, -1 on error. */
static int raw_burst(struct gpiod_chip *chip, int k, int n)
{
	struct gpiod_line *line = gpiod_chip_get_line(chip, (unsigned)k);
	struct gpiod_line_event ev[64];
	int got = 0, same = 0, last = -1, fl;

	if (!line || gpiod_line_request_both_edges_events(line, "gpioprobe") < 0)
		return -1;
	fl = fcntl(gpiod_line_event_get_fd(line), F_GETFL);
	fcntl(gpiod_line_event_get_fd(line), F_SETFL, fl | O_NONBLOCK);
	for (int i = 0; i < n; i++)
		pull(k, i % 2);		/* ends down when n is odd */
	usleep(200000);
	for (;;) {
		int r = gpiod_line_event_read_multiple(line, ev + got, 64 - got);
		if (r <= 0)
			break;
		for (int i = got; i < got + r; i++) {
			int level = ev[i].event_type == GPIOD_LINE_EVENT_RISING_EDGE;
			same += level == last;
			last = level;
		}
		got += r;
		if (got == 64)
			break;
	}
	printf("info raw burst of %d toggles: %d edges queued, %d same-direction "
	       "neighbours, last edge to %d, line now %d\n", n, got, same, last,
	       gpiod_line_get_value(line));
	/* With the queue full the last edge kept is not the last edge made:
	 * only reading the line (the resync) gives the truth. */
	CHECK(got < 16 || last != gpiod_line_get_value(line),
	      "after an overflow the queued edges end at the wrong level");
	gpiod_line_release(line);
	return got;
}

static int open_specs(const char *chip, const char *const *args, size_t n,
		      struct buttons_gpiod **out, char *err, size_t errlen)
{
	struct buttons_spec specs[8];

	for (size_t i = 0; i < n; i++)
		if (buttons_parse_spec(args[i], &specs[i], err, errlen) < 0)
			return -1;
	errno = 0;
	*out = buttons_gpiod_open(chip, specs, n, NULL, clock_mono_ns(), err, errlen);
	return *out ? 0 : -1;
}

static int cmd_buttons(const char *chipdev, const char *config_dir)
{
	static const char *const specs[] = { "height-up=0", "pause=btn-pause",
					     "nearer=5,active-high" };
	struct buttons_gpiod *bg, *other;
	struct counts c;
	char err[256] = "", path[512];
	int64_t t0;

	if (open_specs(chipdev, specs, 3, &bg, err, sizeof(err)) < 0) {
		CHECK(0, "open %s: %s", chipdev, err);
		return 1;
	}
	CHECK(buttons_gpiod_alive(bg) == 3, "three buttons requested");
	/* The request's bias is the idle level: up for active-low. */
	CHECK(sim_value(0) == 1 && sim_value(3) == 1 && sim_value(5) == 0,
	      "request set the pulls (values %d %d %d)", sim_value(0), sim_value(3),
	      sim_value(5));
	run_for(bg, 100, &c);
	CHECK(c.total == 0, "idle: %d events", c.total);

	t0 = clock_mono_ns();
	pull(0, 0);
	run_for(bg, 150, &c);
	CHECK(c.total == 1 && c.n[ACTION_HEIGHT_UP] == 1, "press: %d events", c.total);
	CHECK(c.total && c.first_ns - t0 >= BUTTONS_DEBOUNCE_NS_DEFAULT,
	      "press seen after the debounce time (%.1f ms)", (double)(c.first_ns - t0) / 1e6);
	run_for(bg, 700, &c);
	/* Held 850 ms: repeats due at 410, 510, 610, 710, 810 ms. */
	CHECK(c.n[ACTION_HEIGHT_UP] >= 4 && c.n[ACTION_HEIGHT_UP] <= 6,
	      "hold repeats: %d", c.n[ACTION_HEIGHT_UP]);
	pull(0, 1);
	run_for(bg, 300, &c);
	CHECK(c.total <= 1, "release stops repeat: %d after", c.total);

	/* A chattering press and release: one pause. */
	for (int i = 0; i < 5; i++)
		pull(3, i % 2);
	run_for(bg, 200, &c);
	CHECK(c.total == 1 && c.n[ACTION_PAUSE] == 1, "bouncing press counts once: %d",
	      c.total);
	for (int i = 0; i < 5; i++)
		pull(3, !(i % 2));
	run_for(bg, 1000, &c);
	CHECK(c.total == 0, "bouncing release, and pause does not repeat: %d", c.total);

	pull(5, 1);
	run_for(bg, 150, &c);
	CHECK(c.total == 1 && c.n[ACTION_NEARER] == 1, "active-high press: %d", c.total);
	pull(5, 0);
	run_for(bg, 100, &c);

	/* A burst far beyond the kernel's 16-edge queue, ending pressed:
	 * the last edges are lost, the resync must find the press. */
	for (int i = 0; i < 401; i++)
		pull(0, i % 2);
	run_for(bg, 300, &c);
	CHECK(c.n[ACTION_HEIGHT_UP] >= 1 && c.n[ACTION_HEIGHT_UP] <= 2,
	      "burst ending pressed: %d events", c.n[ACTION_HEIGHT_UP]);
	/* From pressed, 401 writes starting with up end released. */
	for (int i = 0; i < 401; i++)
		pull(0, !(i % 2));
	run_for(bg, 200, &c);
	run_for(bg, 800, &c);
	CHECK(c.total == 0, "burst ending released: no repeats after (%d)", c.total);

	/* The kernel side of such bursts, on a line of its own. */
	{
		struct gpiod_chip *chip = gpiod_chip_open_lookup(chipdev);
		int got = chip ? raw_burst(chip, 6, 102) : -1;
		CHECK(got == 16, "the kernel queue overflows at 16 edges (%d)", got);
		if (chip)
			gpiod_chip_close(chip);
	}

	/* Faults. */
	static const char *const busy[] = { "reset=btn-pause" };
	other = NULL;
	CHECK(open_specs(NULL, busy, 1, &other, err, sizeof(err)) < 0 && errno == EBUSY &&
	      strstr(err, "'reflect'"), "busy line: errno %d, '%s'", errno, err);
	buttons_gpiod_close(other);
	static const char *const range[] = { "reset=8" };
	CHECK(open_specs(chipdev, range, 1, &other, err, sizeof(err)) < 0 && errno == ERANGE &&
	      strstr(err, "has 8 lines"), "out of range: errno %d, '%s'", errno, err);
	CHECK(open_specs("gpiochip99", range, 1, &other, err, sizeof(err)) < 0 &&
	      errno == ENOENT, "missing chip: errno %d, '%s'", errno, err);
	static const char *const twice[] = { "reset=1", "pause=1" };
	CHECK(open_specs(chipdev, twice, 2, &other, err, sizeof(err)) < 0 && errno == EINVAL,
	      "same line twice: errno %d, '%s'", errno, err);
	static const char *const named[] = { "reset=no-such-line" };
	CHECK(open_specs(chipdev, named, 1, &other, err, sizeof(err)) < 0 && errno == ENOENT,
	      "unknown line name: errno %d, '%s'", errno, err);
	static const char *const free_line[] = { "reset=1" };
	CHECK(open_specs(chipdev, free_line, 1, &other, err, sizeof(err)) == 0,
	      "another line of the same chip: '%s'", other ? "opened" : err);
	buttons_gpiod_close(other);

	/* Chip removed while running, a button held and repeating. */
	pull(0, 0);
	run_for(bg, 500, &c);
	snprintf(path, sizeof(path), "%s/live", config_dir);
	errno = 0;
	CHECK(write_file(path, "0") == 0, "chip set not live%s%s",
	      errno ? ": " : "", errno ? strerror(errno) : "");
	run_for(bg, 1500, &c);
	CHECK(c.handle_rc == -1 && buttons_gpiod_alive(bg) == 0,
	      "removal reported: rc %d errno %d (%s), %zu lines left", c.handle_rc,
	      c.handle_errno, strerror(c.handle_errno), buttons_gpiod_alive(bg));
	CHECK(c.total <= 2, "no repeats after removal: %d", c.total);
	run_for(bg, 200, &c);
	CHECK(c.handle_rc == 0 && c.total == 0, "reported once, then quiet");
	buttons_gpiod_close(bg);
	printf("%s: %d failed\n", failures ? "FAILED" : "passed", failures);
	return failures ? 1 : 0;
}

/* ---- evdev through uinput ---- */

static int uinput_create(char *devpath, size_t size)
{
	static const int keys[] = { KEY_UP, KEY_SPACE, BTN_0, KEY_X };
	struct uinput_setup setup;
	char sysname[64], dir[256];
	int fd = open("/dev/uinput", O_WRONLY | O_NONBLOCK);

	if (fd < 0)
		return -1;
	ioctl(fd, UI_SET_EVBIT, EV_KEY);
	/* The kernel's soft autorepeat (250 ms, then every 33 ms) sends value
	 * 2 events, which keys_evdev.c must ignore. */
	ioctl(fd, UI_SET_EVBIT, EV_REP);
	for (size_t i = 0; i < sizeof(keys) / sizeof(keys[0]); i++)
		ioctl(fd, UI_SET_KEYBIT, keys[i]);
	memset(&setup, 0, sizeof(setup));
	setup.id.bustype = BUS_VIRTUAL;
	snprintf(setup.name, sizeof(setup.name), "reflect-test-keys");
	if (ioctl(fd, UI_DEV_SETUP, &setup) < 0 || ioctl(fd, UI_DEV_CREATE) < 0 ||
	    ioctl(fd, UI_GET_SYSNAME(sizeof(sysname)), sysname) < 0) {
		close(fd);
		return -1;
	}
	/* /sys/devices/virtual/input/inputN/eventM names the node. */
	snprintf(dir, sizeof(dir), "/sys/devices/virtual/input/%s", sysname);
	devpath[0] = '\0';
	for (int tries = 0; tries < 200 && !devpath[0]; tries++) {
		for (int m = 0; m < 32; m++) {
			char p[300];
			snprintf(p, sizeof(p), "%s/event%d", dir, m);
			if (access(p, F_OK) == 0) {
				snprintf(devpath, size, "/dev/input/event%d", m);
				break;
			}
		}
		if (!devpath[0] || access(devpath, R_OK) != 0) {
			devpath[0] = '\0';
			usleep(10000);
		}
	}
	return devpath[0] ? fd : -1;
}

static void emit(int fd, int type, int code, int value)
{
	struct input_event ev;

	memset(&ev, 0, sizeof(ev));
	ev.type = (unsigned short)type;
	ev.code = (unsigned short)code;
	ev.value = value;
	if (write(fd, &ev, sizeof(ev)) != (ssize_t)sizeof(ev)) {
		printf("FAIL uinput write: %s\n", strerror(errno));
		failures++;
	}
}

static void key(int fd, int code, int value)
{
	emit(fd, EV_KEY, code, value);
	emit(fd, EV_SYN, SYN_REPORT, 0);
}

static void keys_run_for(struct keys_evdev *ke, int ms, struct counts *c)
{
	struct actions_queue q;
	int64_t end = clock_mono_ns() + (int64_t)ms * 1000000;

	memset(c, 0, sizeof(*c));
	actions_queue_init(&q);
	for (int64_t t = clock_mono_ns(); t < end; t = clock_mono_ns()) {
		int64_t d = keys_evdev_next_deadline(ke);
		struct pollfd pf = { .fd = keys_evdev_fd(ke), .events = POLLIN };
		if (poll(&pf, 1, buttons_timeout_ms(d < end ? d : end, t)) < 0 && errno != EINTR)
			break;
		t = clock_mono_ns();
		if (keys_evdev_handle(ke, pf.revents, t, &q) < 0 && !c->handle_rc) {
			c->handle_rc = -1;
			c->handle_errno = errno;
		}
		keys_evdev_tick(ke, t, &q);
		for (enum action a; (a = actions_queue_pop(&q)) != ACTION_NONE;) {
			c->n[a]++;
			c->total++;
		}
	}
}

static int cmd_evdev(void)
{
	struct keys_evdev *ke, *other;
	struct counts c;
	char path[64];
	int ui = uinput_create(path, sizeof(path));

	CHECK(ui >= 0, "uinput device created: %s", ui >= 0 ? path : strerror(errno));
	if (ui < 0)
		return 1;
	CHECK(keys_evdev_probe(path) == 1, "probe finds mapped keys on %s", path);
	CHECK(keys_evdev_probe("/dev/uinput") == -1, "probe refuses /dev/uinput");

	/* Held before opening: silent until pressed again. */
	key(ui, BTN_0, 1);
	usleep(20000);
	ke = keys_evdev_open(path, NULL, 0);
	CHECK(ke != NULL, "open %s: %s", path, ke ? "ok" : strerror(errno));
	if (!ke)
		return 1;
	keys_run_for(ke, 600, &c);
	CHECK(c.total == 0, "key held at open: %d events", c.total);
	key(ui, BTN_0, 0);
	key(ui, BTN_0, 1);
	keys_run_for(ke, 50, &c);
	CHECK(c.total == 1 && c.n[ACTION_HEIGHT_UP] == 1, "BTN_0 pressed again: %d", c.total);
	key(ui, BTN_0, 0);
	keys_evdev_close(ke);

	ke = keys_evdev_open(path, NULL, 1);
	CHECK(ke != NULL, "open with grab");
	if (!ke)
		return 1;
	errno = 0;
	other = keys_evdev_open(path, NULL, 1);
	CHECK(!other && errno == EBUSY, "second grab: errno %d", errno);
	keys_evdev_close(other);

	key(ui, KEY_UP, 1);
	keys_run_for(ke, 50, &c);
	CHECK(c.total == 1 && c.n[ACTION_HEIGHT_UP] == 1, "press: %d", c.total);
	keys_run_for(ke, 700, &c);
	/* Due at 400, 500, 600, 700 ms after the press. */
	CHECK(c.n[ACTION_HEIGHT_UP] >= 3 && c.n[ACTION_HEIGHT_UP] <= 5,
	      "our repeat, not the kernel's: %d", c.n[ACTION_HEIGHT_UP]);
	key(ui, KEY_UP, 0);
	keys_run_for(ke, 500, &c);
	CHECK(c.total == 0, "release stops repeat: %d", c.total);

	key(ui, KEY_SPACE, 1);
	keys_run_for(ke, 800, &c);
	CHECK(c.total == 1 && c.n[ACTION_PAUSE] == 1, "pause once: %d", c.total);
	key(ui, KEY_SPACE, 0);
	keys_run_for(ke, 50, &c);

	/* A flood larger than evdev's client buffer, ending with Up held:
	 * the kernel inserts SYN_DROPPED and the state is asked again. */
	for (int i = 0; i < 2000; i++)
		key(ui, i % 2 ? KEY_X : KEY_UP, 1), key(ui, i % 2 ? KEY_X : KEY_UP, 0);
	key(ui, KEY_UP, 1);
	keys_run_for(ke, 900, &c);
	CHECK(c.n[ACTION_HEIGHT_UP] >= 2, "flood ending held: %d height-up (press + repeats)",
	      c.n[ACTION_HEIGHT_UP]);
	key(ui, KEY_UP, 0);
	keys_run_for(ke, 300, &c);
	keys_run_for(ke, 500, &c);
	CHECK(c.total == 0, "then released: %d", c.total);

	/* Unplug while a key is held. */
	key(ui, KEY_UP, 1);
	keys_run_for(ke, 50, &c);
	ioctl(ui, UI_DEV_DESTROY);
	close(ui);
	keys_run_for(ke, 800, &c);
	CHECK(c.handle_rc == -1 && c.handle_errno == ENODEV && keys_evdev_fd(ke) == -1,
	      "unplug reported: rc %d errno %d", c.handle_rc, c.handle_errno);
	CHECK(c.total <= 1, "no repeats after unplug: %d", c.total);
	keys_evdev_close(ke);
	printf("%s: %d failed\n", failures ? "FAILED" : "passed", failures);
	return failures ? 1 : 0;
}

int main(int argc, char **argv)
{
	if (argc == 2 && !strcmp(argv[1], "evdev"))
		return cmd_evdev();
	if (argc == 4 && !strcmp(argv[1], "value"))
		return cmd_value(argv[2], argv[3]);
	if (argc == 5 && !strcmp(argv[1], "buttons")) {
		sim_dir = argv[3];
		return cmd_buttons(argv[2], argv[4]);
	}
	fprintf(stderr, "usage: gpioprobe value CHIP OFFSET | "
		"gpioprobe buttons CHIPDEV SIM_DIR CONFIG_DIR | gpioprobe evdev\n");
	return 2;
}
