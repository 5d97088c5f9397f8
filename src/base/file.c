#include "base/file.h"
#include "base/err.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int file_open_regular(const char *path, uint64_t *size, char *err,
		      size_t errlen)
{
	struct stat st;
	int fd, e;

	fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
	if (fd < 0) {
		e = errno;
		err_set(err, errlen, "%s: %s", path, strerror(e));
		errno = e;
		return -1;
	}
	if (fstat(fd, &st) != 0) {
		e = errno;
		err_set(err, errlen, "%s: %s", path, strerror(e));
	} else if (S_ISDIR(st.st_mode)) {
		e = EISDIR;
		err_set(err, errlen, "%s: is a directory", path);
	} else if (!S_ISREG(st.st_mode)) {
		e = EINVAL;
		err_set(err, errlen,
			"%s: not a regular file (a FIFO, device or socket)",
			path);
	} else {
		/* reads of a regular file never block: clear it for stdio */
		fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
		*size = (uint64_t)st.st_size;
		return fd;
	}
	close(fd);
	errno = e;
	return -1;
}

/* Temporary names (file.h). */
#define TEMP_PREFIX ".reflect-"
#define TEMP_SUFFIX ".tmp"

/* The PID in a temporary name of this module, or 0 for any other name. */
static long temp_name_pid(const char *name)
{
	const char *p = name + strlen(TEMP_PREFIX);
	char *end;
	long pid;

	if (strncmp(name, TEMP_PREFIX, strlen(TEMP_PREFIX)) ||
	    !isdigit((unsigned char)*p))
		return 0;
	pid = strtol(p, &end, 10);
	if (*end != '-' || !isdigit((unsigned char)end[1]) || pid > INT_MAX)
		return 0;
	(void)strtoul(end + 1, &end, 10);
	return strcmp(end, TEMP_SUFFIX) ? 0 : pid;
}

/* Length of path's directory part, with its slash (0 without one). */
static size_t dir_len(const char *path)
{
	const char *slash = strrchr(path, '/');

	return slash ? (size_t)(slash - path) + 1 : 0;
}

/* Another user's live process answers EPERM and keeps its file.  Once
 * per directory in a row, so that a run writing numbered frames reads the
 * directory once. */
void file_remove_stale_temps(const char *path)
{
	static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
	static char *done;
	size_t n = dir_len(path);
	char *dir = n ? strndup(path, n) : strdup("./");
	char *victim = dir ? malloc(strlen(dir) + 256) : NULL;
	struct dirent *e;
	DIR *d;

	if (!victim)
		goto free_dir;
	pthread_mutex_lock(&mu);
	if (done && !strcmp(done, dir))
		goto unlock;
	free(done);
	done = strdup(dir);
	d = opendir(dir);
	if (!d)
		goto unlock;
	while ((e = readdir(d))) {
		long pid = temp_name_pid(e->d_name);

		if (pid <= 0 || pid == (long)getpid() ||
		    kill((pid_t)pid, 0) == 0 || errno != ESRCH)
			continue;
		snprintf(victim, strlen(dir) + 256, "%s%s", dir, e->d_name);
		unlink(victim);
	}
	closedir(d);
unlock:
	pthread_mutex_unlock(&mu);
free_dir:
	free(victim);
	free(dir);
}

/* O_EXCL makes a clash with another writer (or a leftover) impossible,
 * the counter makes it unlikely. */
int file_open_temp(const char *path, unsigned mode, char **tmp_out)
{
	static atomic_uint counter;
	size_t dn = dir_len(path), n = dn + 48;
	char *tmp = malloc(n);
	int fd = -1;

	if (!tmp)
		return -1;
	for (int tries = 0; tries < 100; tries++) {
		snprintf(tmp, n, "%.*s" TEMP_PREFIX "%ld-%u" TEMP_SUFFIX,
			 (int)dn, path, (long)getpid(),
			 atomic_fetch_add(&counter, 1u));
		fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC,
			  (mode_t)mode);
		if (fd >= 0 || errno != EEXIST)
			break;
	}
	if (fd < 0) {
		int e = errno;
		free(tmp);
		errno = e;
		return -1;
	}
	*tmp_out = tmp;
	return fd;
}

/* A directory that cannot be fsync'ed (some file systems refuse) is no
 * failure of the save. */
void file_sync_dir_of(const char *path)
{
	const char *slash = strrchr(path, '/');
	char *dir;
	int fd;

	if (!slash) {
		dir = strdup(".");
	} else {
		size_t n = slash == path ? 1 : (size_t)(slash - path);
		dir = strndup(path, n);
	}
	if (!dir)
		return;
	fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd >= 0) {
		(void)fsync(fd);
		close(fd);
	}
	free(dir);
}
