/* test_sdnotify.c - the readiness datagram reaches a socket, by path and in
 * the abstract namespace; nothing happens outside systemd. */
#include "app/sdnotify.h"
#include "test.h"

#include <errno.h>
#include <poll.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

/* A datagram socket bound to name (a path, or "@..." abstract). */
static int listener(const char *name)
{
	struct sockaddr_un sa;
	size_t n = strlen(name);
	int fd = socket(AF_UNIX, SOCK_DGRAM, 0);

	if (fd < 0)
		return -1;
	memset(&sa, 0, sizeof(sa));
	sa.sun_family = AF_UNIX;
	memcpy(sa.sun_path, name, n);
	if (name[0] == '@')
		sa.sun_path[0] = '\0';
	if (bind(fd, (struct sockaddr *)&sa,
		 (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n +
			     (name[0] == '/'))) < 0) {
		close(fd);
		return -1;
	}
	return fd;
}

static int received(int fd, char *buf, size_t len)
{
	struct pollfd p = {.fd = fd, .events = POLLIN};
	ssize_t n;

	if (poll(&p, 1, 1000) != 1)
		return -1;
	n = recv(fd, buf, len - 1, 0);
	if (n < 0)
		return -1;
	buf[n] = '\0';
	return (int)n;
}

TEST(sdnotify_paths)
{
	char path[64], abstract[64], buf[64];
	int fd;

	snprintf(path, sizeof(path), "/tmp/sdnotify-test-%ld", (long)getpid());
	snprintf(abstract, sizeof(abstract), "@sdnotify-test-%ld", (long)getpid());
	unlink(path);
	for (int k = 0; k < 2; k++) {
		const char *name = k ? abstract : path;

		fd = listener(name);
		REQUIRE(fd >= 0);
		setenv("NOTIFY_SOCKET", name, 1);
		CHECKF(sdnotify_send("READY=1\nSTATUS=drawing") == 1, "%s", name);
		CHECKF(received(fd, buf, sizeof(buf)) > 0 &&
			       !strcmp(buf, "READY=1\nSTATUS=drawing"),
		       "%s: got '%s'", name, buf);
		close(fd);
	}
	unlink(path);
	/* Nobody listening: an error, not a hang or a crash. */
	setenv("NOTIFY_SOCKET", path, 1);
	errno = 0;
	CHECK(sdnotify_send("READY=1") == -1 && errno != 0);
	setenv("NOTIFY_SOCKET", "relative/path", 1);
	CHECK(sdnotify_send("READY=1") == -1 && errno == EINVAL);
	unsetenv("NOTIFY_SOCKET");
	CHECK(sdnotify_send("READY=1") == 0);
	setenv("NOTIFY_SOCKET", "", 1);
	CHECK(sdnotify_send("READY=1") == 0);
	unsetenv("NOTIFY_SOCKET");
}

TEST(sdnotify_watchdog)
{
	static const struct {
		const char *usec, *pid; /* pid "self": this process */
		uint64_t want;
	} cases[] = {
		{NULL, NULL, 0},
		{"30000000", NULL, 30000000},
		{"30000000", "self", 30000000},
		{"30000000", "1", 0},
		{"30000000x", NULL, 0},
		{"", NULL, 0},
		{"-5", NULL, 0},
	};
	char self[32];

	snprintf(self, sizeof(self), "%ld", (long)getpid());
	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		const char *pid = cases[k].pid;

		if (pid && !strcmp(pid, "self"))
			pid = self;
		if (cases[k].usec)
			setenv("WATCHDOG_USEC", cases[k].usec, 1);
		else
			unsetenv("WATCHDOG_USEC");
		if (pid)
			setenv("WATCHDOG_PID", pid, 1);
		else
			unsetenv("WATCHDOG_PID");
		CHECKF(sdnotify_watchdog_usec() == cases[k].want, "case %zu: %llu",
		       k, (unsigned long long)sdnotify_watchdog_usec());
	}
	unsetenv("WATCHDOG_USEC");
	unsetenv("WATCHDOG_PID");
}
