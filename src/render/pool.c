/*
 * pool.c - a fixed set of render threads with a per-frame handshake.
 */
#include "render/pool.h"

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>

typedef struct worker {
	pool *p;
	pthread_t th;
	int index;
	render_scratch *sc;
	const render *sc_for; /* the renderer sc was made for */
} worker;

struct pool {
	int n;
	worker *w;
	pthread_mutex_t mu;
	pthread_cond_t go, done;
	unsigned long generation;
	int pending;
	int quit;
	render *rd;
	canvas *out;
	int nrows;
	int bands; /* bands that pay: at most one per POOL_MIN_ROWS rows */
};

/* Fewer rows than this per band cost more in handshakes than they save. */
#define POOL_MIN_ROWS 16

static void band(const pool *p, int k, int *r0, int *r1)
{
	if (k >= p->bands) {
		*r0 = *r1 = 0;
		return;
	}
	*r0 = (int)((long)p->nrows * k / p->bands);
	*r1 = (int)((long)p->nrows * (k + 1) / p->bands);
}

static void *worker_main(void *arg)
{
	worker *w = arg;
	pool *p = w->p;
	unsigned long seen = 0;

	pthread_mutex_lock(&p->mu);
	for (;;) {
		int r0, r1;

		while (!p->quit && p->generation == seen)
			pthread_cond_wait(&p->go, &p->mu);
		if (p->quit)
			break;
		seen = p->generation;
		band(p, w->index, &r0, &r1);
		pthread_mutex_unlock(&p->mu);
		render_band(p->rd, p->out, r0, r1, w->sc);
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
	pthread_mutex_init(&p->mu, NULL);
	pthread_cond_init(&p->go, NULL);
	pthread_cond_init(&p->done, NULL);
	for (int k = 0; k < p->n; k++) {
		p->w[k].p = p;
		p->w[k].index = k;
	}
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

int pool_frame(pool *p, render *rd, canvas *out)
{
	int r0, r1;

	/* scratch belongs to one renderer's width: renew on a new renderer */
	for (int k = 0; k < p->n; k++)
		if (p->w[k].sc_for != rd) {
			render_scratch_free(p->w[k].sc);
			p->w[k].sc = render_scratch_new(rd);
			p->w[k].sc_for = rd;
			if (!p->w[k].sc) {
				p->w[k].sc_for = NULL;
				errno = ENOMEM;
				return -1;
			}
		}
	p->rd = rd;
	p->out = out;
	p->nrows = render_rows(rd);
	p->bands = p->nrows / POOL_MIN_ROWS;
	if (p->bands > p->n)
		p->bands = p->n;
	if (p->bands < 1)
		p->bands = 1;
	render_begin_frame(rd, out);
	if (p->bands > 1) {
		pthread_mutex_lock(&p->mu);
		p->pending = p->n - 1;
		p->generation++;
		pthread_cond_broadcast(&p->go);
		pthread_mutex_unlock(&p->mu);
	}
	band(p, 0, &r0, &r1);
	render_band(rd, out, r0, r1, p->w[0].sc);
	if (p->bands > 1) {
		pthread_mutex_lock(&p->mu);
		while (p->pending)
			pthread_cond_wait(&p->done, &p->mu);
		pthread_mutex_unlock(&p->mu);
	}
	for (int k = 0; k < (p->bands > 1 ? p->n : 1); k++)
		render_add_stats(rd, p->w[k].sc, k == 0);
	return 0;
}
