/* evdev.c - opening and reading input devices (evdev.h). */
#include "input/evdev.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

#define EV_BATCH 64

int evdev_open(const char *path, int grab)
{
	int fd, version, e;

	fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0)
		return -1;
	if (ioctl(fd, EVIOCGVERSION, &version) < 0) {
		errno = ENOTTY;
		goto close_fd;
	}
	if (grab && ioctl(fd, EVIOCGRAB, 1) < 0)
		goto close_fd;
	return fd;
close_fd:
	e = errno;
	close(fd);
	errno = e;
	return -1;
}

int evdev_not_input_errno(int e)
{
	return e == EINVAL || e == ENOSYS ? ENOTTY : e;
}

int evdev_read(struct evdev_reader *r, short revents, evdev_record_fn fn,
	       void *ctx)
{
	const size_t rec = sizeof(struct input_event);
	unsigned char buf[EV_BATCH * sizeof(struct input_event)];

	for (int k = 0; k < 4; k++) {
		ssize_t n;
		size_t total, whole;

		memcpy(buf, r->pbuf, r->partial);
		n = read(r->fd, buf + r->partial, sizeof(buf) - r->partial);
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
			break;
		if (n <= 0)	/* ENODEV when unplugged; end of file on a pipe */
			return -1;
		total = r->partial + (size_t)n;
		whole = total / rec;
		for (size_t i = 0; i < whole; i++) {
			struct input_event ev;
			memcpy(&ev, buf + i * rec, rec);
			fn(ctx, &ev);
		}
		r->partial = total - whole * rec;
		memcpy(r->pbuf, buf + whole * rec, r->partial);
		if (total < sizeof(buf))
			break;
	}
	return revents & (POLLERR | POLLNVAL) ? -1 : 0;
}
