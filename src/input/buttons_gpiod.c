/* buttons_gpiod.c - GPIO buttons through libgpiod v1.6, feeding buttons.c. */
#include "input/buttons_gpiod.h"
#include "base/err.h"

#include <errno.h>
#include <fcntl.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CONSUMER "reflect"
#define DEFAULT_CHIP "gpiochip0"
#define BATCH 16	/* the kernel's v1 queue depth */
/* Edge timestamps further than this from the caller's clock are not on
 * CLOCK_MONOTONIC (kernels before 5.7 stamped CLOCK_REALTIME); then the
 * time of reading stands in. */
#define CLOCK_SKEW_MAX_NS (10LL * 1000000000)

struct bline {
	struct gpiod_line *line;	/* NULL once lost */
	struct gpiod_chip *own_chip;	/* found by name on any chip: ours to close */
	int fd;
	int level;			/* last level fed in */
	int resync;			/* edges were lost: read the line */
	size_t spec;
};

struct buttons_gpiod {
	struct gpiod_chip *chip;	/* the chip named by the caller, or NULL */
	int names_anywhere;		/* line names searched on every chip */
	struct buttons sm;
	size_t n;
	int lost_reported;
	struct bline l[BUTTONS_MAX];
};

static int64_t ts_ns(const struct timespec *ts)
{
	return (int64_t)ts->tv_sec * 1000000000 + ts->tv_nsec;
}

static int request_flags(const struct buttons_spec *s)
{
	switch (s->bias) {
	case BUTTONS_BIAS_PULL_UP:
		return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
	case BUTTONS_BIAS_PULL_DOWN:
		return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
	case BUTTONS_BIAS_DISABLE:
		return GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
	}
	return 0;
}

/* Opens the chip the caller named, with errno narrowed to the cases the
 * header documents. */
static struct gpiod_chip *open_chip(const char *name, char *err, size_t errlen)
{
	struct gpiod_chip *chip;

	errno = 0;
	chip = gpiod_chip_open_lookup(name);
	if (chip)
		return chip;
	if (!errno)
		errno = ENOENT;
	switch (errno) {
	case ENOENT:
		err_set(err, errlen, "%s: no such GPIO chip", name);
		break;
	case EACCES:
	case EPERM:
		err_set(err, errlen, "%s: permission denied (needs access to /dev/gpiochip*)", name);
		break;
	case ENOTTY:
	case ENODEV:
	case EINVAL:
		errno = ENOTTY;
		err_set(err, errlen, "%s: not a GPIO chip", name);
		break;
	default:
		err_set(err, errlen, "%s: %s", name, strerror(errno));
	}
	return NULL;
}

/* Finds spec's line: by offset on the chip, or by name on the chip or
 * anywhere.  Sets *own when the line came with its own chip handle. */
static struct gpiod_line *find_line(struct buttons_gpiod *bg, const struct buttons_spec *s,
				    struct gpiod_chip **own, char *err, size_t errlen)
{
	struct gpiod_line *line;

	*own = NULL;
	if (s->offset >= 0) {
		unsigned nlines = gpiod_chip_num_lines(bg->chip);
		if ((unsigned)s->offset >= nlines) {
			errno = ERANGE;
			err_set(err, errlen, "line %d: %s has %u lines (0-%u)", s->offset,
				gpiod_chip_name(bg->chip), nlines, nlines ? nlines - 1 : 0);
			return NULL;
		}
		line = gpiod_chip_get_line(bg->chip, (unsigned)s->offset);
		if (!line)
			err_set(err, errlen, "line %d on %s: %s", s->offset,
				gpiod_chip_name(bg->chip), strerror(errno));
		return line;
	}
	errno = 0;
	if (!bg->names_anywhere) {
		line = gpiod_chip_find_line(bg->chip, s->line);
	} else {
		line = gpiod_line_find(s->line);
		if (line)
			*own = gpiod_line_get_chip(line);
	}
	if (!line) {
		if (!errno)
			errno = ENOENT;
		if (errno == ENOENT)
			err_set(err, errlen, "no GPIO line named '%s' on %s", s->line,
				bg->names_anywhere ? "any chip" : gpiod_chip_name(bg->chip));
		else
			err_set(err, errlen, "looking up line '%s': %s", s->line, strerror(errno));
	}
	return line;
}

/* Requests line for both edges and returns its current level (0/1). */
static int request_line(struct gpiod_line *line, const struct buttons_spec *s,
			const char *what, char *err, size_t errlen)
{
	struct gpiod_line_request_config cfg = {
		.consumer = CONSUMER,
		.request_type = GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES,
		.flags = request_flags(s),
	};
	const char *chipname = gpiod_chip_name(gpiod_line_get_chip(line));
	int fd, flags, v;

	if (gpiod_line_request(line, &cfg, 0) < 0) {
		int e = errno;
		if (e == EBUSY) {
			const char *who = gpiod_line_consumer(line);
			err_set(err, errlen, "%s on %s: busy, held by '%s' (another process "
				"or a kernel driver)", what, chipname, who && *who ? who : "?");
		} else {
			err_set(err, errlen, "%s on %s: cannot request it: %s", what, chipname,
				strerror(e));
		}
		errno = e;
		return -1;
	}
	/* Non-blocking, so handle() can drain the queue and stop at empty. */
	fd = gpiod_line_event_get_fd(line);
	flags = fd < 0 ? -1 : fcntl(fd, F_GETFL);
	if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
		int e = errno ? errno : EIO;
		err_set(err, errlen, "%s on %s: event fd: %s", what, chipname, strerror(e));
		gpiod_line_release(line);
		errno = e;
		return -1;
	}
	v = gpiod_line_get_value(line);
	if (v < 0) {
		int e = errno;
		err_set(err, errlen, "%s on %s: reading it: %s", what, chipname, strerror(e));
		gpiod_line_release(line);
		errno = e;
		return -1;
	}
	return v;
}

static int same_line(struct gpiod_line *a, struct gpiod_line *b)
{
	return gpiod_line_offset(a) == gpiod_line_offset(b) &&
	       !strcmp(gpiod_chip_name(gpiod_line_get_chip(a)),
		       gpiod_chip_name(gpiod_line_get_chip(b)));
}

struct buttons_gpiod *buttons_gpiod_open(const char *chip, const struct buttons_spec *specs,
					 size_t n, const struct buttons_timing *t, int64_t now,
					 char *err, size_t errlen)
{
	struct buttons_gpiod *bg;
	int e;

	if (n > BUTTONS_MAX) {
		err_set(err, errlen, "%zu buttons given, at most %d", n, BUTTONS_MAX);
		errno = ENOSPC;
		return NULL;
	}
	bg = calloc(1, sizeof(*bg));
	if (!bg) {
		err_set(err, errlen, "out of memory");
		return NULL;
	}
	buttons_init(&bg->sm, t);
	if (!n)
		return bg;

	/* Without a chip, numbers mean gpiochip0 and names any chip. */
	bg->names_anywhere = !chip;
	for (size_t i = 0; i < n && !chip; i++)
		if (specs[i].offset >= 0)
			chip = DEFAULT_CHIP;
	if (chip && !(bg->chip = open_chip(chip, err, errlen)))
		goto close_bg;

	for (size_t i = 0; i < n; i++) {
		const struct buttons_spec *s = &specs[i];
		struct bline *bl = &bg->l[bg->n];
		char what[BUTTONS_LINE_MAX + 48];
		int level;

		snprintf(what, sizeof(what), "line %s (%s)", s->line, actions_name(s->action));
		bl->line = find_line(bg, s, &bl->own_chip, err, errlen);
		if (!bl->line)
			goto close_bg;
		for (size_t k = 0; k < bg->n; k++)
			if (same_line(bg->l[k].line, bl->line)) {
				err_set(err, errlen, "%s: the same line as for %s", what,
					actions_name(specs[bg->l[k].spec].action));
				if (bl->own_chip)
					gpiod_chip_close(bl->own_chip);
				errno = EINVAL;
				goto close_bg;
			}
		level = request_line(bl->line, s, what, err, errlen);
		if (level < 0) {
			e = errno;
			if (bl->own_chip)
				gpiod_chip_close(bl->own_chip);
			errno = e;
			goto close_bg;
		}
		bl->fd = gpiod_line_event_get_fd(bl->line);
		bl->level = level;
		bl->spec = i;
		buttons_add(&bg->sm, s->action, s->active_low, level, now);
		bg->n++;
	}
	return bg;
close_bg:
	e = errno;
	buttons_gpiod_close(bg);
	errno = e;
	return NULL;
}

size_t buttons_gpiod_fds(const struct buttons_gpiod *bg, struct pollfd *fds, size_t max)
{
	if (!bg)
		return 0;
	for (size_t i = 0; i < bg->n && i < max; i++) {
		fds[i].fd = bg->l[i].line ? bg->l[i].fd : -1;
		fds[i].events = POLLIN;
		fds[i].revents = 0;
	}
	return bg->n;
}

static void lose_line(struct buttons_gpiod *bg, size_t i, int64_t now)
{
	struct bline *bl = &bg->l[i];

	/* Releasing a line whose chip is gone only closes our fd. */
	gpiod_line_release(bl->line);
	bl->line = NULL;
	buttons_release(&bg->sm, i, now);
}

/* Reads line i's pending edges into the state machine.  Returns 0, or -1
 * with errno when the line is gone. */
static int drain(struct buttons_gpiod *bg, size_t i, int64_t now, struct actions_queue *q)
{
	struct bline *bl = &bg->l[i];
	struct gpiod_line_event ev[BATCH];
	int total = 0;

	while (total < BUTTONS_GPIOD_MAX_EVENTS_PER_CALL) {
		int got = gpiod_line_event_read_multiple(bl->line, ev, BATCH);
		if (got < 0) {
			if (errno == EAGAIN || errno == EWOULDBLOCK)
				break;
			if (errno == EINTR)
				continue;
			return -1;
		}
		if (got == 0)
			break;
		for (int k = 0; k < got; k++) {
			int level = ev[k].event_type == GPIOD_LINE_EVENT_RISING_EDGE;
			int64_t t = ts_ns(&ev[k].ts);
			if (t > now + CLOCK_SKEW_MAX_NS || t < now - CLOCK_SKEW_MAX_NS)
				t = now;
			/* An edge to the level we already have means one
			 * between was dropped. */
			if (level == bl->level)
				bl->resync = 1;
			bl->level = level;
			buttons_input(&bg->sm, i, level, t, q);
		}
		total += got;
		/* A full queue may have dropped edges after these. */
		if (got == BATCH)
			bl->resync = 1;
		if (got < BATCH)
			break;
	}
	/* Only once the queue is drained: the value read is then newer than
	 * every edge read, and a bounded call that stopped early resyncs on
	 * a later call. */
	if (bl->resync && total < BUTTONS_GPIOD_MAX_EVENTS_PER_CALL) {
		int v = gpiod_line_get_value(bl->line);
		if (v < 0)
			return -1;
		bl->resync = 0;
		bl->level = v;
		buttons_input(&bg->sm, i, v, now, q);
	}
	return 0;
}

int buttons_gpiod_handle(struct buttons_gpiod *bg, const struct pollfd *fds, size_t nfds,
			 int64_t now, struct actions_queue *q)
{
	int lost = 0, lost_errno = 0;

	if (!bg)
		return 0;
	for (size_t i = 0; i < bg->n && i < nfds; i++) {
		struct bline *bl = &bg->l[i];
		short re = fds[i].revents;

		if (!bl->line || fds[i].fd != bl->fd || !re)
			continue;
		/* Readable edges first: they happened before any hang-up. */
		if ((re & POLLIN) && drain(bg, i, now, q) < 0) {
			lost_errno = errno == EAGAIN ? ENODEV : errno;
			lose_line(bg, i, now);
			lost = 1;
			continue;
		}
		if (re & (POLLHUP | POLLERR | POLLNVAL)) {
			lost_errno = ENODEV;
			lose_line(bg, i, now);
			lost = 1;
		}
	}
	if (lost && !bg->lost_reported) {
		bg->lost_reported = 1;
		errno = lost_errno ? lost_errno : ENODEV;
		return -1;
	}
	return 0;
}

void buttons_gpiod_tick(struct buttons_gpiod *bg, int64_t now, struct actions_queue *q)
{
	if (bg)
		buttons_tick(&bg->sm, now, q);
}

int64_t buttons_gpiod_next_deadline(const struct buttons_gpiod *bg)
{
	return bg ? buttons_next_deadline(&bg->sm) : BUTTONS_NO_DEADLINE;
}

size_t buttons_gpiod_alive(const struct buttons_gpiod *bg)
{
	size_t k = 0;

	if (bg)
		for (size_t i = 0; i < bg->n; i++)
			k += bg->l[i].line != NULL;
	return k;
}

void buttons_gpiod_close(struct buttons_gpiod *bg)
{
	if (!bg)
		return;
	for (size_t i = 0; i < bg->n; i++) {
		if (bg->l[i].line)
			gpiod_line_release(bg->l[i].line);
		if (bg->l[i].own_chip)
			gpiod_chip_close(bg->l[i].own_chip);
	}
	if (bg->chip)
		gpiod_chip_close(bg->chip);
	free(bg);
}
