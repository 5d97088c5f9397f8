/*
 * sdnotify.c - one datagram to $NOTIFY_SOCKET (the protocol of
 * sd_notify(3), written from its description).
 */
#include "app/sdnotify.h"

#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

int sdnotify_send(const char *state)
{
	const char *path = getenv("NOTIFY_SOCKET");
	struct sockaddr_un sa;
	socklen_t len;
	size_t n;
	ssize_t sent;
	int fd, e;

	if (!path || !path[0])
		return 0;
	n = strlen(path);
	if ((path[0] != '/' && path[0] != '@') || n >= sizeof(sa.sun_path)) {
		errno = EINVAL;
		return -1;
	}
	memset(&sa, 0, sizeof(sa));
	sa.sun_family = AF_UNIX;
	memcpy(sa.sun_path, path, n);
	/* "@name": the abstract namespace, a leading NUL and no terminator
	 * counted in the length. */
	if (path[0] == '@')
		sa.sun_path[0] = '\0';
	len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n +
			  (path[0] == '/'));
	fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	if (fd < 0)
		return -1;
	sent = sendto(fd, state, strlen(state), MSG_NOSIGNAL,
		      (const struct sockaddr *)&sa, len);
	e = errno;
	close(fd);
	if (sent < 0) {
		errno = e;
		return -1;
	}
	return 1;
}

uint64_t sdnotify_watchdog_usec(void)
{
	const char *us = getenv("WATCHDOG_USEC"), *pid = getenv("WATCHDOG_PID");
	unsigned long long v;
	char *end;

	/* strtoull would take "-5" as a huge number */
	if (!us || us[0] < '0' || us[0] > '9')
		return 0;
	if (pid && pid[0]) {
		unsigned long p = strtoul(pid, &end, 10);

		if (*end || p != (unsigned long)getpid())
			return 0;
	}
	errno = 0;
	v = strtoull(us, &end, 10);
	if (errno || *end || end == us)
		return 0;
	/* more than a day is no watchdog worth pinging (and keeps callers'
	 * nanosecond arithmetic far from overflow) */
	return v > 86400000000ull ? 86400000000ull : (uint64_t)v;
}
