/* keys_evdev.c - keyboard actions from an input device: key codes (keys.h). */
#include "input/keys.h"
#include "input/evdev.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/input.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

static const struct {
	unsigned short code;
	enum action action;
} evmap[] = {
	{ KEY_UP, ACTION_HEIGHT_UP }, { KEY_W, ACTION_HEIGHT_UP }, { KEY_K, ACTION_HEIGHT_UP },
	{ KEY_DOWN, ACTION_HEIGHT_DOWN }, { KEY_S, ACTION_HEIGHT_DOWN },
	{ KEY_J, ACTION_HEIGHT_DOWN },
	{ KEY_LEFT, ACTION_WIDER }, { KEY_A, ACTION_WIDER }, { KEY_H, ACTION_WIDER },
	{ KEY_RIGHT, ACTION_NARROWER }, { KEY_D, ACTION_NARROWER }, { KEY_L, ACTION_NARROWER },
	{ KEY_PAGEUP, ACTION_NEARER }, { KEY_EQUAL, ACTION_NEARER },
	{ KEY_KPPLUS, ACTION_NEARER }, { KEY_ZOOMIN, ACTION_NEARER },
	{ KEY_PAGEDOWN, ACTION_FARTHER }, { KEY_MINUS, ACTION_FARTHER },
	{ KEY_KPMINUS, ACTION_FARTHER }, { KEY_ZOOMOUT, ACTION_FARTHER },
	{ KEY_LEFTBRACE, ACTION_CALMER }, { KEY_VOLUMEDOWN, ACTION_CALMER },
	{ KEY_RIGHTBRACE, ACTION_ROUGHER }, { KEY_VOLUMEUP, ACTION_ROUGHER },
	{ KEY_SPACE, ACTION_PAUSE }, { KEY_P, ACTION_PAUSE }, { KEY_PAUSE, ACTION_PAUSE },
	{ KEY_PLAYPAUSE, ACTION_PAUSE }, { KEY_ENTER, ACTION_PAUSE },
	{ KEY_KPENTER, ACTION_PAUSE }, { KEY_SELECT, ACTION_PAUSE }, { KEY_OK, ACTION_PAUSE },
	{ KEY_R, ACTION_RESET }, { KEY_HOME, ACTION_RESET }, { KEY_RESTART, ACTION_RESET },
	{ KEY_C, ACTION_SNAPSHOT }, { KEY_SYSRQ, ACTION_SNAPSHOT }, { KEY_CAMERA, ACTION_SNAPSHOT },
	{ KEY_Q, ACTION_QUIT },
	{ BTN_0, ACTION_HEIGHT_UP }, { BTN_1, ACTION_HEIGHT_DOWN }, { BTN_2, ACTION_NEARER },
	{ BTN_3, ACTION_FARTHER }, { BTN_4, ACTION_WIDER }, { BTN_5, ACTION_NARROWER },
	{ BTN_6, ACTION_CALMER }, { BTN_7, ACTION_ROUGHER }, { BTN_8, ACTION_PAUSE },
	{ BTN_9, ACTION_RESET },
};

enum action keys_evdev_action(unsigned code)
{
	for (size_t i = 0; i < sizeof(evmap) / sizeof(evmap[0]); i++)
		if (evmap[i].code == code)
			return evmap[i].action;
	return ACTION_NONE;
}

#define KEYBITS_BYTES ((KEY_MAX + 1 + 7) / 8)

struct keys_evdev {
	struct evdev_reader rd;	/* fd -1 once the device is gone */
	int dropping;		/* after SYN_DROPPED, until the next SYN_REPORT */
	struct buttons sm;	/* one button per action, index action - 1 */
	unsigned char held[KEYBITS_BYTES];
};

static int bit(const unsigned char *bits, unsigned code)
{
	return (bits[code / 8] >> (code % 8)) & 1;
}

/* 1 if any key mapped to a is held. */
static int action_held(const struct keys_evdev *ke, enum action a)
{
	for (size_t i = 0; i < sizeof(evmap) / sizeof(evmap[0]); i++)
		if (evmap[i].action == a && bit(ke->held, evmap[i].code))
			return 1;
	return 0;
}

/* Reads the device's key state into held; all up if it cannot be asked
 * (a pipe). */
static void query_held(struct keys_evdev *ke)
{
	memset(ke->held, 0, sizeof(ke->held));
	if (ioctl(ke->rd.fd, EVIOCGKEY(sizeof(ke->held)), ke->held) < 0)
		memset(ke->held, 0, sizeof(ke->held));
}

static void resync(struct keys_evdev *ke, int64_t now, struct actions_queue *q)
{
	query_held(ke);
	for (int a = ACTION_NONE + 1; a < ACTION_COUNT; a++)
		buttons_input(&ke->sm, (size_t)(a - 1), action_held(ke, (enum action)a), now, q);
}

static void key_event(struct keys_evdev *ke, const struct input_event *ev, int64_t now,
		      struct actions_queue *q)
{
	enum action a;

	if (ev->type == EV_SYN) {
		if (ev->code == SYN_DROPPED) {
			ke->dropping = 1;
		} else if (ev->code == SYN_REPORT && ke->dropping) {
			ke->dropping = 0;
			resync(ke, now, q);
		}
		return;
	}
	/* Value 2 is the kernel's autorepeat: buttons.c repeats instead. */
	if (ke->dropping || ev->type != EV_KEY || ev->code > KEY_MAX || ev->value == 2)
		return;
	a = keys_evdev_action(ev->code);
	if (a == ACTION_NONE)
		return;
	if (ev->value)
		ke->held[ev->code / 8] |= (unsigned char)(1u << (ev->code % 8));
	else
		ke->held[ev->code / 8] &= (unsigned char)~(1u << (ev->code % 8));
	buttons_input(&ke->sm, (size_t)(a - 1), action_held(ke, a), now, q);
}

struct keys_evdev *keys_evdev_adopt(int fd, const struct buttons_timing *t)
{
	struct buttons_timing tm;
	struct keys_evdev *ke;
	int fl, e;

	ke = calloc(1, sizeof(*ke));
	if (!ke)
		goto close_fd;
	fl = fcntl(fd, F_GETFL);
	if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0)
		goto free_ke;
	ke->rd.fd = fd;
	if (t)
		tm = *t;
	else
		buttons_timing_default(&tm);
	tm.debounce_ns = 0;
	buttons_init(&ke->sm, &tm);
	/* Keys held already count only once pressed again. */
	query_held(ke);
	for (int a = ACTION_NONE + 1; a < ACTION_COUNT; a++)
		buttons_add(&ke->sm, (enum action)a, 0, action_held(ke, (enum action)a), 0);
	return ke;
free_ke:
	free(ke);
close_fd:
	e = errno;
	close(fd);
	errno = e;
	return NULL;
}

struct keys_evdev *keys_evdev_open(const char *path, const struct buttons_timing *t, int grab)
{
	int fd = evdev_open(path, grab);

	return fd < 0 ? NULL : keys_evdev_adopt(fd, t);
}

int keys_evdev_probe(const char *path)
{
	unsigned char bits[KEYBITS_BYTES];
	int fd, found = 0, e;

	fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0)
		return -1;
	memset(bits, 0, sizeof(bits));
	if (ioctl(fd, EVIOCGBIT(EV_KEY, sizeof(bits)), bits) < 0) {
		e = evdev_not_input_errno(errno);
		close(fd);
		errno = e;
		return -1;
	}
	close(fd);
	for (size_t i = 0; i < sizeof(evmap) / sizeof(evmap[0]) && !found; i++)
		found = bit(bits, evmap[i].code);
	return found;
}

int keys_evdev_fd(const struct keys_evdev *ke)
{
	return ke ? ke->rd.fd : -1;
}

static int lose_device(struct keys_evdev *ke, int64_t now)
{
	for (size_t i = 0; i < ke->sm.n; i++)
		buttons_release(&ke->sm, i, now);
	memset(ke->held, 0, sizeof(ke->held));
	close(ke->rd.fd);
	ke->rd.fd = -1;
	errno = ENODEV;
	return -1;
}

struct key_batch {
	struct keys_evdev *ke;
	int64_t now;
	struct actions_queue *q;
};

static void key_record(void *ctx, const struct input_event *ev)
{
	struct key_batch *b = ctx;

	key_event(b->ke, ev, b->now, b->q);
}

int keys_evdev_handle(struct keys_evdev *ke, short revents, int64_t now,
		      struct actions_queue *q)
{
	struct key_batch b = { ke, now, q };

	if (!ke || ke->rd.fd < 0 || !(revents & (POLLIN | POLLHUP | POLLERR | POLLNVAL)))
		return 0;
	if (evdev_read(&ke->rd, revents, key_record, &b) < 0)
		return lose_device(ke, now);
	return 0;
}

void keys_evdev_tick(struct keys_evdev *ke, int64_t now, struct actions_queue *q)
{
	if (ke)
		buttons_tick(&ke->sm, now, q);
}

int64_t keys_evdev_next_deadline(const struct keys_evdev *ke)
{
	return ke ? buttons_next_deadline(&ke->sm) : BUTTONS_NO_DEADLINE;
}

void keys_evdev_close(struct keys_evdev *ke)
{
	if (!ke)
		return;
	if (ke->rd.fd >= 0)
		close(ke->rd.fd);
	free(ke);
}
