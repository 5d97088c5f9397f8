/*
 * snapshot.h - the screen as shown, to a PNG on request (SIGUSR1, the
 * snapshot action), without holding up the frame loop.
 *
 * The frame loop copies the page it showed last (a memcpy, nothing else
 * on its path); a worker thread converts and writes the copy, atomically
 * (image.h: a temporary file beside it, fsync, rename), as
 * DIR/reflect-YYYYmmdd-HHMMSS-N.png: the local time of the request, N the
 * first number from 1 not yet taken in DIR for that second.  While one is
 * being written the loop leaves requests pending: however many come, they
 * are one more snapshot, of the frame shown once the write is done.  Each
 * snapshot is one line in the log: the file written, or why it was not.
 */
#ifndef SNAPSHOT_H
#define SNAPSHOT_H

#include <stddef.h>
#include <stdio.h>
#include <time.h>

#include "pixels/canvas.h"

typedef struct snapshot snapshot;

/* What writes a PNG: image_save_png unless a test gives its own. */
typedef int (*snapshot_save_fn)(const canvas *c, const char *path, char *err,
				size_t errlen);

/*
 * Snapshots into dir (which need not exist yet: a write that fails says
 * so), their lines to log (may be NULL).  save: NULL for image_save_png.
 * The worker starts with the first snapshot.  NULL with errno ENOMEM.
 */
snapshot *snapshot_new(const char *dir, FILE *log, snapshot_save_fn save);

/* 1 if no snapshot is being written (snapshot_take may be called). */
int snapshot_idle(snapshot *sn);

/*
 * Copies frame and hands the copy to the worker, to be named after `when`
 * (wall-clock time).  Only when idle.  A copy that cannot be made or a
 * worker that cannot start is said in the log: the request is done with
 * either way.
 */
void snapshot_take(snapshot *sn, const canvas *frame, time_t when);

/* Waits for a snapshot being written, then ends the worker.  NULL is
 * fine. */
void snapshot_free(snapshot *sn);

#endif
