/*
 * fbtool - small guest-side helpers for the fbdev board tests (static).
 *
 *   fbtool vtmode                  prints the active VT's modes, e.g.
 *                                  "tty1 text auto" or "tty1 graphics process"
 *   fbtool asuser UID GID[,GID]... -- CMD [ARG]...
 *                                  runs CMD with those ids (first GID is the
 *                                  primary group), no capabilities left
 *
 * busybox's su needs a passwd database and a shell; this is all the
 * permission tests need.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <linux/kd.h>
#include <linux/vt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

static int vtmode(void)
{
	struct vt_stat vs;
	struct vt_mode vm;
	char path[32];
	int fd0, fd, kd = -1;

	fd0 = open("/dev/tty0", O_RDWR | O_NOCTTY);
	if (fd0 < 0 || ioctl(fd0, VT_GETSTATE, &vs) < 0) {
		perror("fbtool: /dev/tty0");
		return 1;
	}
	snprintf(path, sizeof(path), "/dev/tty%u", (unsigned)vs.v_active);
	fd = open(path, O_RDWR | O_NOCTTY);
	if (fd < 0 || ioctl(fd, KDGETMODE, &kd) < 0 ||
	    ioctl(fd, VT_GETMODE, &vm) < 0) {
		perror(path);
		return 1;
	}
	printf("tty%u %s %s\n", (unsigned)vs.v_active,
	       kd == KD_TEXT ? "text" : kd == KD_GRAPHICS ? "graphics" : "other",
	       vm.mode == VT_AUTO ? "auto" : vm.mode == VT_PROCESS ? "process"
							    : "other");
	return 0;
}

static int asuser(int argc, char **argv)
{
	gid_t groups[16];
	size_t n = 0;
	char *s, *end;
	uid_t uid;

	if (argc < 5 || strcmp(argv[3], "--")) {
		fprintf(stderr, "usage: fbtool asuser UID GID[,GID]... -- CMD...\n");
		return 2;
	}
	uid = (uid_t)strtoul(argv[1], &end, 10);
	if (*end)
		return 2;
	for (s = argv[2]; *s && n < 16; s = *end ? end + 1 : end)
		groups[n++] = (gid_t)strtoul(s, &end, 10);
	if (!n || setgroups(n, groups) < 0 || setgid(groups[0]) < 0 ||
	    setuid(uid) < 0) {
		perror("fbtool: dropping privileges");
		return 1;
	}
	execvp(argv[4], argv + 4);
	fprintf(stderr, "fbtool: %s: %s\n", argv[4], strerror(errno));
	return 127;
}

int main(int argc, char **argv)
{
	if (argc == 2 && !strcmp(argv[1], "vtmode"))
		return vtmode();
	if (argc >= 2 && !strcmp(argv[1], "asuser"))
		return asuser(argc - 1, argv + 1);
	fprintf(stderr, "usage: fbtool vtmode | asuser UID GID[,GID]... -- CMD...\n");
	return 2;
}
