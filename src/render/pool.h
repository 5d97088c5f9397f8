/*
 * pool.h - worker threads that render row bands of one frame.
 *
 * Threads are created once (never per frame); each frame is handed to them
 * under a mutex and the caller renders the first band itself, then waits
 * for the others.  Bands are contiguous row ranges, so the result is the
 * same for any thread count (render_band writes each pixel from the same
 * inputs).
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
 * the sum over the bands.  -1 with errno ENOMEM if scratch memory for a
 * new renderer cannot be had. */
int pool_frame(pool *p, render *rd, canvas *out);

#endif
