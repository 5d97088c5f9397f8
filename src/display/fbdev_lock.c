/*
 * fbdev_lock.c - the exclusive lock of fbdev_lock.h and who holds it.
 */
#include "display/fbdev_lock.h"
#include "base/err.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>

/* The pid holding a flock on the file of st, from /proc/locks, or 0.
 * Lines read "1: FLOCK  ADVISORY  WRITE 1234 00:05:321 0 EOF"; waiters'
 * lines carry a "->" and are skipped. */
static long lock_holder(const struct stat *st)
{
	char line[256];
	FILE *f = fopen("/proc/locks", "re");
	long pid = 0;

	if (!f)
		return 0;
	while (fgets(line, sizeof(line), f)) {
		unsigned maj, min;
		unsigned long ino;
		long p;

		if (sscanf(line, "%*d: FLOCK %*s WRITE %ld %x:%x:%lu", &p, &maj,
			   &min, &ino) == 4 &&
		    maj == major(st->st_dev) && min == minor(st->st_dev) &&
		    ino == (unsigned long)st->st_ino) {
			pid = p;
			break;
		}
	}
	fclose(f);
	return pid;
}

/* The command name of pid (/proc/PID/comm), or "" . */
static void command_of(long pid, char *name, size_t len)
{
	char path[48];
	FILE *f;

	name[0] = '\0';
	snprintf(path, sizeof(path), "/proc/%ld/comm", pid);
	f = fopen(path, "re");
	if (!f)
		return;
	if (fgets(name, (int)len, f))
		name[strcspn(name, "\n")] = '\0';
	fclose(f);
}

int fbdev_lock(int fd, const char *path, char *err, size_t errlen)
{
	struct stat st;
	char name[64];
	long pid = 0;
	int e;

	if (flock(fd, LOCK_EX | LOCK_NB) == 0)
		return 0;
	e = errno;
	if (e != EWOULDBLOCK) {
		err_set(err, errlen, "%s: cannot lock it (flock: %s)", path,
			strerror(e));
		errno = e;
		return -1;
	}
	if (fstat(fd, &st) == 0)
		pid = lock_holder(&st);
	if (pid > 0) {
		command_of(pid, name, sizeof(name));
		err_set(err, errlen, "%s: in use by %s (pid %ld)", path,
			name[0] ? name : "another process", pid);
	} else {
		err_set(err, errlen, "%s: in use by another process (it holds "
			"a lock on the device)", path);
	}
	errno = EBUSY;
	return -1;
}
