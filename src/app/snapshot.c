/*
 * snapshot.c - the snapshot worker of snapshot.h.
 *
 * One copy of the frame, owned by the loop while idle and by the worker
 * while busy: the loop never takes a snapshot while one is written, so the
 * copy needs no lock, only the hand-over does.
 */
#include "app/snapshot.h"
#include "base/err.h"

#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pixels/image.h"
#include "pixels/memfb.h"

/* Names taken in one second before giving up on a free one. */
#define SNAPSHOT_MAX_PER_SECOND 10000

struct snapshot {
	const char *dir;
	FILE *log;
	snapshot_save_fn save;
	memfb *copy;      /* the frame to write */
	time_t when;      /* and when it was asked for */
	atomic_int busy;  /* from the hand-over until the write is done */
	int started;      /* the worker runs */
	int job, quit;    /* under mu */
	pthread_t th;
	pthread_mutex_t mu;
	pthread_cond_t cv;
};

static void say(const snapshot *sn, const char *msg)
{
	if (sn->log) {
		fprintf(sn->log, "reflect: snapshot: %s\n", msg);
		fflush(sn->log);
	}
}

/* DIR/reflect-YYYYmmdd-HHMMSS-N.png with the first N not taken: 0, or
 * -1 with err. */
static int name(const snapshot *sn, char *path, size_t size, char *err,
		size_t errlen)
{
	size_t dn = strlen(sn->dir);
	const char *sep = dn && sn->dir[dn - 1] == '/' ? "" : "/";
	char stamp[32];
	struct tm tm;

	if (!localtime_r(&sn->when, &tm) ||
	    !strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &tm))
		return err_set(err, errlen, "%s: no local time", sn->dir);
	for (int n = 1; n <= SNAPSHOT_MAX_PER_SECOND; n++) {
		int len = snprintf(path, size, "%s%sreflect-%s-%d.png", sn->dir,
				   sep, stamp, n);

		if (len < 0 || (size_t)len >= size)
			return err_set(err, errlen, "%s: %s", sn->dir,
				       strerror(ENAMETOOLONG));
		/* a directory that is missing or unreadable: the save
		 * says why */
		if (access(path, F_OK) != 0)
			return 0;
	}
	return err_set(err, errlen, "%s: no free name for %s", sn->dir, stamp);
}

static void write_one(snapshot *sn)
{
	char path[PATH_MAX], err[PATH_MAX + 256];

	if (name(sn, path, sizeof(path), err, sizeof(err)) == 0 &&
	    sn->save(&sn->copy->cv, path, err, sizeof(err)) == 0)
		say(sn, path);
	else
		say(sn, err);
}

static void *worker_main(void *arg)
{
	snapshot *sn = arg;
	sigset_t user;

	/* the stop and snapshot signals are for the frame loop's wait */
	sigemptyset(&user);
	sigaddset(&user, SIGINT);
	sigaddset(&user, SIGTERM);
	sigaddset(&user, SIGHUP);
	sigaddset(&user, SIGUSR1);
	sigaddset(&user, SIGUSR2);
	pthread_sigmask(SIG_BLOCK, &user, NULL);
	pthread_mutex_lock(&sn->mu);
	for (;;) {
		while (!sn->job && !sn->quit)
			pthread_cond_wait(&sn->cv, &sn->mu);
		if (!sn->job)
			break;
		pthread_mutex_unlock(&sn->mu);
		write_one(sn);
		pthread_mutex_lock(&sn->mu);
		sn->job = 0;
		atomic_store(&sn->busy, 0);
	}
	pthread_mutex_unlock(&sn->mu);
	return NULL;
}

snapshot *snapshot_new(const char *dir, FILE *log, snapshot_save_fn save)
{
	snapshot *sn = calloc(1, sizeof(*sn));

	if (!sn) {
		errno = ENOMEM;
		return NULL;
	}
	sn->dir = dir;
	sn->log = log;
	sn->save = save ? save : image_save_png;
	atomic_init(&sn->busy, 0);
	pthread_mutex_init(&sn->mu, NULL);
	pthread_cond_init(&sn->cv, NULL);
	return sn;
}

int snapshot_idle(snapshot *sn)
{
	return !atomic_load(&sn->busy);
}

/* The copy, of frame's size and format: 0, or -1 with errno. */
static int fit_copy(snapshot *sn, const canvas *frame)
{
	const canvas *c = sn->copy ? &sn->copy->cv : NULL;

	if (c && c->width == frame->width && c->height == frame->height &&
	    !memcmp(&c->fmt, &frame->fmt, sizeof(c->fmt)))
		return 0;
	memfb_free(sn->copy);
	sn->copy = memfb_new(frame->width, frame->height, &frame->fmt, 0);
	return sn->copy ? 0 : -1;
}

void snapshot_take(snapshot *sn, const canvas *frame, time_t when)
{
	char err[256];
	canvas *c;

	if (fit_copy(sn, frame) < 0) {
		err_set(err, sizeof(err), "no copy of the frame: %s",
			strerror(errno));
		say(sn, err);
		return;
	}
	c = &sn->copy->cv;
	canvas_copy_rows(c->pixels, c->stride, frame->pixels, frame->stride,
			 (size_t)c->width * canvas_bytes_pp(&c->fmt), c->height);
	if (!sn->started) {
		int e = pthread_create(&sn->th, NULL, worker_main, sn);

		if (e) {
			err_set(err, sizeof(err), "cannot start a thread: %s",
				strerror(e));
			say(sn, err);
			return;
		}
		sn->started = 1;
	}
	sn->when = when;
	atomic_store(&sn->busy, 1);
	pthread_mutex_lock(&sn->mu);
	sn->job = 1;
	pthread_cond_signal(&sn->cv);
	pthread_mutex_unlock(&sn->mu);
}

void snapshot_free(snapshot *sn)
{
	if (!sn)
		return;
	if (sn->started) {
		pthread_mutex_lock(&sn->mu);
		sn->quit = 1;
		pthread_cond_signal(&sn->cv);
		pthread_mutex_unlock(&sn->mu);
		pthread_join(sn->th, NULL);
	}
	pthread_cond_destroy(&sn->cv);
	pthread_mutex_destroy(&sn->mu);
	memfb_free(sn->copy);
	free(sn);
}
