/*
 * pool.h - worker threads that render the rows of one frame.
 *
 * Threads are created once (never per frame); each frame is handed to them
 * under a mutex, and they and the caller take chunks of rows from a shared
 * counter until none is left, then the caller waits for the others.  Which
 * thread renders a row changes nothing in it (render_band writes each pixel
 * from the same inputs), so the result is the same for any thread count.
 */
#ifndef POOL_H
#define POOL_H

#include "render/render.h"

typedef struct pool pool;

/* nthreads >= 1 (1: no extra thread).  NULL with errno. */
pool *pool_new(int nthreads);
void pool_free(pool *p);
int pool_threads(const pool *p);

/* Renders a whole frame of rd into out with all threads; stats of rd are
 * the sum over the threads.  -1 with errno ENOMEM if scratch memory for a
 * renderer of a new width cannot be had. */
int pool_frame(pool *p, render *rd, canvas *out);

#endif
