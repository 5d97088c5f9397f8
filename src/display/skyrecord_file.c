/*
 * skyrecord_file.c - the sky record's file: where it lives, written
 * atomically, read back, removed by a crash handler (skyrecord.h).
 */
#include "display/skyrecord.h"
#include "base/err.h"
#include "base/file.h"

#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "pixels/memfb.h"

#define DEFAULT_DIR "/run/reflect"
/* Character device major of the framebuffers (/dev/fbN). */
#define FB_MAJOR 29

/* The runtime directory: the first of systemd's, if absolute. */
static void runtime_dir(char *dir, size_t len)
{
	const char *env = getenv("RUNTIME_DIRECTORY");
	size_t n;

	if (!env || env[0] != '/') {
		snprintf(dir, len, "%s", DEFAULT_DIR);
		return;
	}
	n = strcspn(env, ":");
	snprintf(dir, len, "%.*s", (int)n, env);
}

int skyrec_path(uint64_t rdev, char *path, size_t len)
{
	char name[40];
	unsigned maj = major((dev_t)rdev), min = minor((dev_t)rdev);

	if (maj == FB_MAJOR)
		snprintf(name, sizeof(name), "fb%u", min);
	else
		snprintf(name, sizeof(name), "dev-%u-%u", maj, min);
	return skyrec_path_named(name, path, len);
}

int skyrec_path_named(const char *name, char *path, size_t len)
{
	char dir[PATH_MAX];
	int n;

	if (!name[0] || strchr(name, '/')) {
		errno = EINVAL;
		return -1;
	}
	runtime_dir(dir, sizeof(dir));
	n = snprintf(path, len, "%s/%s.sky", dir, name);
	if (n < 0 || (size_t)n >= len) {
		errno = ENAMETOOLONG;
		return -1;
	}
	return 0;
}

static int write_all(int fd, const void *p, size_t n)
{
	const uint8_t *b = p;

	while (n) {
		ssize_t w = write(fd, b, n);

		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			return -1;
		b += w;
		n -= (size_t)w;
	}
	return 0;
}

/* Header, rows and checksum into fd, flushed to the disk: 0 or -1. */
static int write_record(int fd, const skyrec *r, const canvas *sky)
{
	uint8_t head[SKYREC_HEADER], tail[SKYREC_TRAILER];
	size_t row = (size_t)r->xres * (r->fmt.bpp / 8);
	uint64_t sum;

	skyrec_encode_header(r, head);
	sum = skyrec_sum(SKYREC_SUM_INIT, head, sizeof(head));
	if (write_all(fd, head, sizeof(head)) < 0)
		return -1;
	for (uint32_t j = 0; j < r->yres; j++) {
		const uint8_t *p = canvas_row(sky, (int)j);

		sum = skyrec_sum(sum, p, row);
		if (write_all(fd, p, row) < 0)
			return -1;
	}
	for (int k = 0; k < SKYREC_TRAILER; k++)
		tail[k] = (uint8_t)(sum >> (8 * k));
	if (write_all(fd, tail, sizeof(tail)) < 0)
		return -1;
	return fsync(fd);
}

int skyrec_save(const char *path, const skyrec *r, const canvas *sky,
		char *err, size_t errlen)
{
	char dir[PATH_MAX];
	char *tmp = NULL;
	int fd, e;

	runtime_dir(dir, sizeof(dir));
	/* systemd makes its directory; ours may be missing (a tmpfs /run
	 * after boot). */
	if (!strcmp(dir, DEFAULT_DIR) && mkdir(dir, 0700) < 0 &&
	    errno != EEXIST)
		goto fail;
	file_remove_stale_temps(path);
	fd = file_open_temp(path, 0600, &tmp);
	if (fd < 0)
		goto fail;
	if (write_record(fd, r, sky) < 0) {
		e = errno;
		close(fd);
		errno = e;
		goto remove_temp;
	}
	if (close(fd) < 0 || rename(tmp, path) < 0)
		goto remove_temp;
	file_sync_dir_of(path);
	free(tmp);
	return 0;

remove_temp:
	e = errno;
	unlink(tmp);
	free(tmp);
	errno = e;
fail:
	e = errno;
	err_set(err, errlen, "cannot keep the sky in %s: %s", dir,
		strerror(e));
	errno = e;
	return -1;
}

static int read_all(int fd, uint8_t *b, size_t n)
{
	while (n) {
		ssize_t got = read(fd, b, n);

		if (got < 0 && errno == EINTR)
			continue;
		if (got == 0)
			errno = 0; /* it shrank */
		if (got <= 0)
			return -1;
		b += got;
		n -= (size_t)got;
	}
	return 0;
}

int skyrec_load(const char *path, skyrec *out, uint8_t **buf,
		const uint8_t **pixels, char *why, size_t whylen)
{
	const uint64_t most = SKYREC_HEADER + SKYREC_TRAILER +
			      (uint64_t)MEMFB_MAX_SIDE * MEMFB_MAX_SIDE * 4;
	uint64_t size;
	uint8_t *b;
	int fd, e;

	*buf = NULL;
	fd = file_open_regular(path, &size, NULL, 0);
	if (fd < 0 && errno == ENOENT)
		return 0;
	if (fd < 0) {
		e = errno;
		err_set(why, whylen, "cannot read it: %s",
			e == EINVAL ? "not a regular file" : strerror(e));
		errno = e;
		return -1;
	}
	if (size > most) {
		close(fd);
		err_set(why, whylen, "%llu bytes, more than any screen",
			(unsigned long long)size);
		goto bad;
	}
	b = malloc(size ? (size_t)size : 1);
	if (!b) {
		close(fd);
		err_set(why, whylen, "out of memory");
		errno = ENOMEM;
		return -1;
	}
	if (read_all(fd, b, (size_t)size) < 0) {
		e = errno;
		close(fd);
		free(b);
		err_set(why, whylen, "cannot read it: %s",
			e ? strerror(e) : "it shrank");
		errno = e ? e : EINVAL;
		return -1;
	}
	close(fd);
	if (skyrec_decode(b, (size_t)size, out, pixels, why, whylen) < 0) {
		free(b);
		goto bad;
	}
	*buf = b;
	return 1;

bad:
	errno = EINVAL;
	return -1;
}

void skyrec_boot_id(char out[SKYREC_BOOT_ID])
{
	FILE *f = fopen("/proc/sys/kernel/random/boot_id", "re");

	out[0] = '\0';
	if (!f)
		return;
	if (!fgets(out, SKYREC_BOOT_ID, f))
		out[0] = '\0';
	out[strcspn(out, "\n")] = '\0';
	fclose(f);
}

int skyrec_pid_alive(int64_t pid, void *ctx)
{
	char path[48], name[32];
	FILE *f;
	int ours = 1;

	(void)ctx;
	if (pid <= 0 || pid > INT_MAX || pid == (int64_t)getpid())
		return 0;
	if (kill((pid_t)pid, 0) < 0 && errno == ESRCH)
		return 0;
	/* A reused PID: some other program now. */
	snprintf(path, sizeof(path), "/proc/%lld/comm", (long long)pid);
	f = fopen(path, "re");
	if (!f)
		return 1;
	if (fgets(name, sizeof(name), f))
		ours = !strncmp(name, "reflect", 7);
	fclose(f);
	return ours;
}

static char em_path[PATH_MAX];
static atomic_int em_armed;

void skyrec_emergency_arm(const char *path)
{
	atomic_store(&em_armed, 0);
	if (!path || strlen(path) >= sizeof(em_path))
		return;
	memcpy(em_path, path, strlen(path) + 1);
	atomic_store(&em_armed, 1);
}

void skyrec_emergency_remove(void)
{
	if (atomic_exchange(&em_armed, 0))
		unlink(em_path);
}
