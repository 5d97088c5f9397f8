/*
 * pool.c - a fixed set of render threads with a per-frame handshake.
 *
 * A frame's rows are cut into chunks of a few rows each, and every thread,
 * the caller's too, takes the next chunk from one atomic counter until
 * none is left.  Rows cost differently (lengths, the exact path, calm rows,
 * rows the row hash leaves as they were, a thread the system runs late),
 * so fixed bands would leave the frame waiting for the dearest; chunks
 * taken as threads come free end within about one chunk of each other.
 */
#include "render/pool.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>

typedef struct worker {
	pool *p;
	pthread_t th;
	render_scratch *sc;
	int sc_width; /* the row width sc was made for; 0: none */
} worker;

struct pool {
	int n;
	worker *w;
	pthread_mutex_t mu;
	pthread_cond_t go, done;
	unsigned long generation;
	int pending;
	int quit;
	/* the frame: set by pool_frame before the handshake that starts it */
	render *rd;
	canvas *out;
	int nrows, chunk;
	atomic_int next; /* the first row of the next chunk to take */
};

/* Fewer rows than this for each thread cost more in handshakes than
 * they save. */
#define POOL_MIN_ROWS 16
/* Chunks per thread: the threads end within one chunk of each other, and
 * each chunk costs one atomic add. */
#define POOL_CHUNKS 16

/* Takes chunks of the frame's rows until none is left; the counts go to
 * sc.  Not inlined, so that an instruction count by function
 * (tools/icount.sh) sees what taking chunks costs. */
static __attribute__((noinline)) void pool_rows(pool *p, render_scratch *sc)
{
	const int nrows = p->nrows, chunk = p->chunk;

	render_scratch_clear(sc);
	for (;;) {
		int r0 = atomic_fetch_add_explicit(&p->next, chunk,
						   memory_order_relaxed);

		if (r0 >= nrows)
			break;
		render_band(p->rd, p->out, r0, r0 + chunk < nrows ? r0 + chunk : nrows,
			    sc);
	}
}

static void *worker_main(void *arg)
{
	worker *w = arg;
	pool *p = w->p;
	unsigned long seen = 0;

	pthread_mutex_lock(&p->mu);
	for (;;) {
		while (!p->quit && p->generation == seen)
			pthread_cond_wait(&p->go, &p->mu);
		if (p->quit)
			break;
		seen = p->generation;
		pthread_mutex_unlock(&p->mu);
		pool_rows(p, w->sc);
		pthread_mutex_lock(&p->mu);
		if (--p->pending == 0)
			pthread_cond_signal(&p->done);
	}
	pthread_mutex_unlock(&p->mu);
	return NULL;
}

pool *pool_new(int nthreads)
{
	pool *p = calloc(1, sizeof(*p));

	if (!p)
		return NULL;
	p->n = nthreads < 1 ? 1 : nthreads;
	p->w = calloc((size_t)p->n, sizeof(*p->w));
	if (!p->w) {
		free(p);
		return NULL;
	}
	atomic_init(&p->next, 0);
	pthread_mutex_init(&p->mu, NULL);
	pthread_cond_init(&p->go, NULL);
	pthread_cond_init(&p->done, NULL);
	for (int k = 0; k < p->n; k++)
		p->w[k].p = p;
	for (int k = 1; k < p->n; k++)
		if (pthread_create(&p->w[k].th, NULL, worker_main, &p->w[k])) {
			p->n = k; /* run with the threads we have */
			break;
		}
	return p;
}

void pool_free(pool *p)
{
	if (!p)
		return;
	pthread_mutex_lock(&p->mu);
	p->quit = 1;
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->mu);
	for (int k = 1; k < p->n; k++)
		pthread_join(p->w[k].th, NULL);
	for (int k = 0; k < p->n; k++)
		render_scratch_free(p->w[k].sc);
	pthread_mutex_destroy(&p->mu);
	pthread_cond_destroy(&p->go);
	pthread_cond_destroy(&p->done);
	free(p->w);
	free(p);
}

int pool_threads(const pool *p)
{
	return p->n;
}

/* Scratch holds a row of the renderer's width: made anew for another
 * width (a renderer's address says nothing, as a new one may be where a
 * freed one was).  0, or -1 with errno ENOMEM. */
static int fit_scratch(pool *p, const render *rd)
{
	int width = render_sky(rd)->width;

	for (int k = 0; k < p->n; k++)
		if (p->w[k].sc_width != width) {
			render_scratch_free(p->w[k].sc);
			p->w[k].sc = render_scratch_new(rd);
			p->w[k].sc_width = p->w[k].sc ? width : 0;
			if (!p->w[k].sc) {
				errno = ENOMEM;
				return -1;
			}
		}
	return 0;
}

int pool_frame(pool *p, render *rd, canvas *out)
{
	int split;

	if (fit_scratch(p, rd) < 0)
		return -1;
	p->rd = rd;
	p->out = out;
	p->nrows = render_rows(rd);
	split = p->n > 1 && p->nrows >= 2 * POOL_MIN_ROWS;
	p->chunk = split ? p->nrows / (p->n * POOL_CHUNKS) : p->nrows;
	if (p->chunk < 1)
		p->chunk = 1;
	atomic_store_explicit(&p->next, 0, memory_order_relaxed);
	render_begin_frame(rd, out);
	if (split) {
		pthread_mutex_lock(&p->mu);
		p->pending = p->n - 1;
		p->generation++;
		pthread_cond_broadcast(&p->go);
		pthread_mutex_unlock(&p->mu);
	}
	pool_rows(p, p->w[0].sc);
	if (split) {
		pthread_mutex_lock(&p->mu);
		while (p->pending)
			pthread_cond_wait(&p->done, &p->mu);
		pthread_mutex_unlock(&p->mu);
	}
	for (int k = 0; k < (split ? p->n : 1); k++)
		render_add_stats(rd, p->w[k].sc, k == 0);
	return 0;
}
