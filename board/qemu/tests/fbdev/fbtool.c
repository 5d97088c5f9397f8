/*
 * fbtool - small guest-side helpers for the fbdev board tests (static).
 *
 *   fbtool vtmode                  prints the active VT's modes, e.g.
 *                                  "tty1 text auto" or "tty1 graphics process"
 *   fbtool kdmode text|graphics    sets the active VT's mode
 *   fbtool pan Y                   pans /dev/fb0 to line Y
 *   fbtool virtual H               sets /dev/fb0's virtual height to H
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
#include <linux/fb.h>
#include <linux/kd.h>
#include <linux/vt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

/* The active VT, open; its number in *num. */
static int active_vt(unsigned *num)
{
	struct vt_stat vs;
	char path[32];
	int fd0, fd;

	fd0 = open("/dev/tty0", O_RDWR | O_NOCTTY);
	if (fd0 < 0 || ioctl(fd0, VT_GETSTATE, &vs) < 0) {
		perror("fbtool: /dev/tty0");
		return -1;
	}
	close(fd0);
	snprintf(path, sizeof(path), "/dev/tty%u", (unsigned)vs.v_active);
	fd = open(path, O_RDWR | O_NOCTTY);
	if (fd < 0)
		perror(path);
	*num = vs.v_active;
	return fd;
}

static int vtmode(void)
{
	struct vt_mode vm;
	unsigned num;
	int fd, kd = -1;

	fd = active_vt(&num);
	if (fd < 0)
		return 1;
	if (ioctl(fd, KDGETMODE, &kd) < 0 || ioctl(fd, VT_GETMODE, &vm) < 0) {
		perror("fbtool: KDGETMODE");
		return 1;
	}
	printf("tty%u %s %s\n", num,
	       kd == KD_TEXT ? "text" : kd == KD_GRAPHICS ? "graphics" : "other",
	       vm.mode == VT_AUTO ? "auto" : vm.mode == VT_PROCESS ? "process"
							    : "other");
	return 0;
}

static int kdmode(const char *mode)
{
	unsigned num;
	int fd = active_vt(&num);

	if (fd < 0)
		return 1;
	if (ioctl(fd, KDSETMODE, strcmp(mode, "text") ? KD_GRAPHICS : KD_TEXT) < 0) {
		perror("fbtool: KDSETMODE");
		return 1;
	}
	return 0;
}

static int pan(const char *y)
{
	struct fb_var_screeninfo v;
	int fd = open("/dev/fb0", O_RDWR);

	if (fd < 0 || ioctl(fd, FBIOGET_VSCREENINFO, &v) < 0) {
		perror("fbtool: /dev/fb0");
		return 1;
	}
	v.yoffset = (unsigned)strtoul(y, NULL, 10);
	if (ioctl(fd, FBIOPAN_DISPLAY, &v) < 0) {
		perror("fbtool: FBIOPAN_DISPLAY");
		return 1;
	}
	return 0;
}

/* A console panned to a second page needs a virtual screen that has one
 * (cirrusfb starts with one page); the height set is checked by reading
 * it back. */
static int virtual_height(const char *h)
{
	struct fb_var_screeninfo v;
	unsigned want = (unsigned)strtoul(h, NULL, 10);
	int fd = open("/dev/fb0", O_RDWR);

	if (fd < 0 || ioctl(fd, FBIOGET_VSCREENINFO, &v) < 0) {
		perror("fbtool: /dev/fb0");
		return 1;
	}
	v.yres_virtual = want;
	v.activate = FB_ACTIVATE_NOW;
	if (ioctl(fd, FBIOPUT_VSCREENINFO, &v) < 0 ||
	    ioctl(fd, FBIOGET_VSCREENINFO, &v) < 0) {
		perror("fbtool: FBIOPUT_VSCREENINFO");
		return 1;
	}
	if (v.yres_virtual != want) {
		fprintf(stderr, "fbtool: virtual height %u, not %u\n",
			v.yres_virtual, want);
		return 1;
	}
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
	if (argc == 3 && !strcmp(argv[1], "kdmode"))
		return kdmode(argv[2]);
	if (argc == 3 && !strcmp(argv[1], "pan"))
		return pan(argv[2]);
	if (argc == 3 && !strcmp(argv[1], "virtual"))
		return virtual_height(argv[2]);
	if (argc >= 2 && !strcmp(argv[1], "asuser"))
		return asuser(argc - 1, argv + 1);
	fprintf(stderr, "usage: fbtool vtmode | kdmode text|graphics | pan Y | "
			"virtual H | asuser UID GID[,GID]... -- CMD...\n");
	return 2;
}
