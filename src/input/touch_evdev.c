/* touch_evdev.c - a touch panel's records into the recogniser (touch.h). */
#include "input/touch.h"
#include "input/evdev.h"
#include "base/err.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/input.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#define ABSBITS_BYTES ((ABS_MAX + 1 + 7) / 8)
#define PROPBITS_BYTES ((INPUT_PROP_MAX + 1 + 7) / 8)
#define KEYBITS_BYTES ((KEY_MAX + 1 + 7) / 8)

struct touch_evdev {
	struct evdev_reader rd;	/* fd -1 once the device is gone */
	int own_time;		/* the records' timestamps are CLOCK_MONOTONIC */
	struct touch t;
};

static int bit(const unsigned char *bits, unsigned code)
{
	return (bits[code / 8] >> (code % 8)) & 1;
}

/* The slots' state as the device has it now (after a drop); all lifted
 * if it cannot be asked (a pipe). */
static void read_state(struct touch_evdev *te, struct touch_contact *c, int *slot)
{
	struct {
		uint32_t code;
		int32_t v[TOUCH_SLOTS];
	} s;
	static const unsigned codes[3] = { ABS_MT_TRACKING_ID, ABS_MT_POSITION_X,
					   ABS_MT_POSITION_Y };
	struct input_absinfo ai;
	unsigned char keys[KEYBITS_BYTES];
	int fd = te->rd.fd;

	for (int k = 0; k < TOUCH_SLOTS; k++)
		c[k].id = -1;
	*slot = 0;
	if (!te->t.p.mt) {
		memset(keys, 0, sizeof(keys));
		if (ioctl(fd, EVIOCGKEY(sizeof(keys)), keys) < 0 || !bit(keys, BTN_TOUCH))
			return;
		c[0].id = 0;
		c[0].x = ioctl(fd, EVIOCGABS(ABS_X), &ai) < 0 ? 0 : ai.value;
		c[0].y = ioctl(fd, EVIOCGABS(ABS_Y), &ai) < 0 ? 0 : ai.value;
		return;
	}
	for (int i = 0; i < 3; i++) {
		s.code = codes[i];
		if (ioctl(fd, EVIOCGMTSLOTS(sizeof(s)), &s) < 0) {
			for (int k = 0; k < TOUCH_SLOTS; k++)
				c[k].id = -1;
			return;
		}
		for (int k = 0; k < te->t.p.slots; k++)
			*(i == 0 ? &c[k].id : i == 1 ? &c[k].x : &c[k].y) = s.v[k];
	}
	if (ioctl(fd, EVIOCGABS(ABS_MT_SLOT), &ai) == 0)
		*slot = ai.value;
}

static void resync(struct touch_evdev *te)
{
	struct touch_contact c[TOUCH_SLOTS];
	int slot;

	read_state(te, c, &slot);
	touch_resync(&te->t, c, slot);
}

struct touch_evdev *touch_evdev_adopt(int fd, const struct touch_panel *p)
{
	struct touch_evdev *te;
	int fl, e;

	te = calloc(1, sizeof(*te));
	if (!te)
		goto close_fd;
	fl = fcntl(fd, F_GETFL);
	if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0)
		goto free_te;
	te->rd.fd = fd;
	{
		int clk = CLOCK_MONOTONIC;

		te->own_time = ioctl(fd, EVIOCSCLOCKID, &clk) == 0;
	}
	touch_init(&te->t, p);
	/* fingers already down make no gesture until lifted */
	resync(te);
	return te;
free_te:
	free(te);
close_fd:
	e = errno;
	close(fd);
	errno = e;
	return NULL;
}

/* The range of axis code into a, or -1 with a message. */
static int axis_range(int fd, const char *path, unsigned code, const char *name,
		      struct touch_axis *a, char *err, size_t errlen)
{
	struct input_absinfo ai;

	if (ioctl(fd, EVIOCGABS(code), &ai) < 0) {
		int e = evdev_not_input_errno(errno);

		err_set(err, errlen, "%s: cannot read the %s axis: %s", path, name,
			strerror(e));
		errno = e;
		return -1;
	}
	if (ai.maximum <= ai.minimum) {
		err_set(err, errlen, "%s: the %s axis has no range (%d .. %d)", path,
			name, ai.minimum, ai.maximum);
		errno = EINVAL;
		return -1;
	}
	a->min = ai.minimum;
	a->max = ai.maximum;
	return 0;
}

/* Which protocol the device speaks, and its axes: 0, or -1 with a
 * message. */
static int panel_of(int fd, const char *path, struct touch_panel *p, char *err,
		    size_t errlen)
{
	unsigned char abs[ABSBITS_BYTES];
	struct input_absinfo ai;

	memset(p, 0, sizeof(*p));
	memset(abs, 0, sizeof(abs));
	if (ioctl(fd, EVIOCGBIT(EV_ABS, sizeof(abs)), abs) < 0)
		memset(abs, 0, sizeof(abs));
	p->mt = bit(abs, ABS_MT_SLOT) && bit(abs, ABS_MT_POSITION_X) &&
		bit(abs, ABS_MT_POSITION_Y) && bit(abs, ABS_MT_TRACKING_ID);
	if (p->mt) {
		p->slots = TOUCH_SLOTS;
		if (ioctl(fd, EVIOCGABS(ABS_MT_SLOT), &ai) == 0 && ai.maximum >= 0 &&
		    ai.maximum < TOUCH_SLOTS)
			p->slots = ai.maximum + 1;
		return axis_range(fd, path, ABS_MT_POSITION_X, "x", &p->x, err, errlen) ||
		       axis_range(fd, path, ABS_MT_POSITION_Y, "y", &p->y, err, errlen)
			       ? -1 : 0;
	}
	if (!bit(abs, ABS_X) || !bit(abs, ABS_Y)) {
		errno = ENODEV;
		return err_set(err, errlen, "%s: not a touch panel (no absolute x "
			       "and y axes, or multitouch without slots)", path);
	}
	p->slots = 1;
	return axis_range(fd, path, ABS_X, "x", &p->x, err, errlen) ||
	       axis_range(fd, path, ABS_Y, "y", &p->y, err, errlen) ? -1 : 0;
}

struct touch_evdev *touch_evdev_open(const char *path, char *err, size_t errlen)
{
	struct touch_panel p;
	int fd = evdev_open(path, 0), e;

	if (fd < 0) {
		err_set(err, errlen, "%s: %s", path, strerror(errno));
		return NULL;
	}
	if (panel_of(fd, path, &p, err, errlen) < 0) {
		e = errno;
		close(fd);
		errno = e;
		return NULL;
	}
	return touch_evdev_adopt(fd, &p);
}

int touch_evdev_probe(const char *path)
{
	unsigned char abs[ABSBITS_BYTES], prop[PROPBITS_BYTES];
	int fd, e;

	fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0)
		return -1;
	memset(abs, 0, sizeof(abs));
	memset(prop, 0, sizeof(prop));
	if (ioctl(fd, EVIOCGBIT(EV_ABS, sizeof(abs)), abs) < 0 ||
	    ioctl(fd, EVIOCGPROP(sizeof(prop)), prop) < 0) {
		e = evdev_not_input_errno(errno);
		close(fd);
		errno = e;
		return -1;
	}
	close(fd);
	return bit(prop, INPUT_PROP_DIRECT) &&
	       (bit(abs, ABS_MT_POSITION_X) || bit(abs, ABS_X));
}

static int by_name(const struct dirent **a, const struct dirent **b)
{
	return strcmp((*a)->d_name, (*b)->d_name);
}

static int is_event(const struct dirent *d)
{
	return !strncmp(d->d_name, "event", 5);
}

int touch_evdev_find(const char *dir, char *first, size_t firstlen, char *all,
		     size_t alllen)
{
	struct dirent **names;
	char path[512];
	size_t used = 0;
	int n, found = 0;

	if (!dir)
		dir = "/dev/input";
	if (firstlen)
		first[0] = '\0';
	if (alllen)
		all[0] = '\0';
	n = scandir(dir, &names, is_event, by_name);
	if (n < 0)
		return -1;
	for (int k = 0; k < n; k++) {
		snprintf(path, sizeof(path), "%s/%s", dir, names[k]->d_name);
		free(names[k]);
		if (touch_evdev_probe(path) != 1)
			continue;
		if (!found++)
			snprintf(first, firstlen, "%s", path);
		if (used < alllen) {
			int w = snprintf(all + used, alllen - used, "%s%s", used ? " " : "", path);
			used += w > 0 ? (size_t)w : 0;
		}
	}
	free(names);
	return found;
}

int touch_evdev_fd(const struct touch_evdev *te)
{
	return te ? te->rd.fd : -1;
}

struct touch_batch {
	struct touch_evdev *te;
	int64_t now;
	struct actions_queue *q;
};

static void touch_record(void *ctx, const struct input_event *ev)
{
	struct touch_batch *b = ctx;
	int64_t t = b->now;

	if (b->te->own_time)
		t = (int64_t)ev->input_event_sec * 1000000000LL +
		    (int64_t)ev->input_event_usec * 1000;
	if (touch_event(&b->te->t, t, ev->type, ev->code, ev->value, b->q))
		resync(b->te);
}

int touch_evdev_handle(struct touch_evdev *te, short revents, int64_t now,
		       struct actions_queue *q)
{
	struct touch_batch b = { te, now, q };
	struct touch_contact none[TOUCH_SLOTS];

	if (!te || te->rd.fd < 0 || !(revents & (POLLIN | POLLHUP | POLLERR | POLLNVAL)))
		return 0;
	if (evdev_read(&te->rd, revents, touch_record, &b) == 0)
		return 0;
	/* the fingers are gone with the device: a drag under way ends */
	for (int k = 0; k < TOUCH_SLOTS; k++)
		none[k].id = -1;
	touch_resync(&te->t, none, 0);
	close(te->rd.fd);
	te->rd.fd = -1;
	errno = ENODEV;
	return -1;
}

void touch_evdev_tick(struct touch_evdev *te, int64_t now, struct actions_queue *q)
{
	if (te)
		touch_tick(&te->t, now, q);
}

int64_t touch_evdev_next_deadline(const struct touch_evdev *te)
{
	return te ? touch_next_deadline(&te->t) : TOUCH_NO_DEADLINE;
}

void touch_evdev_take(struct touch_evdev *te, struct touch_motion *m)
{
	if (te)
		touch_take(&te->t, m);
	else
		memset(m, 0, sizeof(*m));
}

void touch_evdev_close(struct touch_evdev *te)
{
	if (!te)
		return;
	if (te->rd.fd >= 0)
		close(te->rd.fd);
	free(te);
}
