/*
 * Snapshots from the frame loop (snapshot.h): a fake clock drives
 * loop_run over an in-memory screen that writes every frame it shows as
 * a PNG; a request made after frame k-1 must give a PNG equal to frame k
 * (the next one shown), the loop must keep its deadlines while a write
 * hangs, requests during a write must come to one more snapshot, and a
 * directory that cannot be written must cost one line per snapshot and
 * nothing else.
 */
#include <dirent.h>
#include <errno.h>
#include <linux/input.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "app/loop.h"
#include "app/snapshot.h"
#include "display/memdisplay.h"
#include "pixels/image.h"
#include "pixels/memfb.h"
#include "test.h"
#include "testutil.h"
#include "app/view.h"
#include "input/keys.h"

#define NS 1000000000LL
#define FPS 10
#define START (1000 * NS)

/* A save that waits for the test's gate (at most 20 s) when gated. */
static sem_t gate;
static int gated;
static atomic_int gate_timed_out;

static int gated_save(const canvas *c, const char *path, char *err,
		      size_t errlen)
{
	if (gated) {
		struct timespec ts;

		clock_gettime(CLOCK_REALTIME, &ts);
		ts.tv_sec += 20;
		while (sem_timedwait(&gate, &ts) < 0)
			if (errno != EINTR) {
				atomic_store(&gate_timed_out, 1);
				break;
			}
	}
	return image_save_png(c, path, err, errlen);
}

/* The fake clock, and what happens at the loop's waits: one wait after
 * each frame but the last, so wait c comes after frame c-1 is shown. */
typedef struct world {
	int64_t t;
	int waits;
	int ask[4];          /* at these waits, a request (as SIGUSR1 does) */
	int idle_at;         /* at this wait, the gate opens and the write
			      * is waited for (0: never) */
	volatile sig_atomic_t req;
	snapshot *sn;
	struct keys_evdev *keys; /* NULL: none */
	int key_w, key_at;       /* at wait key_at, the key c on key_w */
} world;

static void wait_idle(snapshot *sn)
{
	struct timespec ms = { 0, 1000000 };

	for (int k = 0; k < 20000 && !snapshot_idle(sn); k++)
		nanosleep(&ms, NULL);
}

static int64_t fake_now(void *ctx)
{
	return ((world *)ctx)->t;
}

static void fake_sleep_until(void *ctx, int64_t t)
{
	world *w = ctx;

	if (t > w->t)
		w->t = t;
	w->waits++;
	for (size_t k = 0; k < ARRAY_LEN(w->ask); k++)
		if (w->ask[k] == w->waits)
			w->req = 1;
	if (w->idle_at == w->waits) {
		if (gated)
			sem_post(&gate);
		wait_idle(w->sn);
	}
}

static int fake_poll(void *ctx, struct pollfd *fds, nfds_t n, int timeout_ms)
{
	world *w = ctx;

	for (nfds_t k = 0; k < n; k++)
		fds[k].revents = 0;
	if (timeout_ms > 0)
		fake_sleep_until(ctx, w->t + timeout_ms * 1000000LL);
	if (!w->key_at || w->waits != w->key_at)
		return 0;
	for (int value = 1; value >= 0; value--) {
		struct input_event ev[2];

		memset(ev, 0, sizeof(ev));
		ev[0].type = EV_KEY;
		ev[0].code = KEY_C;
		ev[0].value = value;
		ev[1].type = EV_SYN;
		ev[1].code = SYN_REPORT;
		if (write(w->key_w, ev, sizeof(ev)) != (ssize_t)sizeof(ev))
			return 0;
	}
	w->key_at = 0;
	for (nfds_t k = 0; k < n; k++)
		fds[k].revents = POLLIN;
	return (int)n;
}

/* frames of waves at FPS, each frame to frames_dir (ending in '/', or
 * NULL), snapshots to w->sn. */
static int run(world *w, const char *frames_dir, int64_t frames,
	       loop_result *res, FILE *log)
{
	static const char *const kv[] = { "preset=breeze", NULL };
	loop_clock fake = { fake_now, fake_poll, fake_sleep_until, w };
	loop_config cfg = { .fps = FPS, .threads = 1, .paced = 1,
			    .engine = RENDER_ENGINE_FIXED };
	loop_inputs in = { .evdev = w->keys };
	volatile sig_atomic_t stop = 0;
	canvas_format f;
	memfb *screen;
	display *d;
	view v;
	view_steps steps;
	scene sc;
	char err[256];
	int rc = -1;

	canvas_format_by_name("xrgb8888", &f);
	screen = memfb_new(64, 48, &f, 0);
	if (!screen)
		return -1;
	tu_coord_fill(&screen->cv);
	d = memdisplay_new(screen, frames_dir);
	tu_scene(&sc, kv);
	view_steps_default(&steps);
	if (!d || view_init(&v, &sc, &steps, 64, 48, -1, err, sizeof(err)) < 0)
		goto free_screen;
	w->t = START;
	cfg.frames = frames;
	cfg.clock = &fake;
	cfg.log = log;
	cfg.snapshot = w->sn;
	cfg.snapshot_request = &w->req;
	rc = loop_run(d, &v, &cfg, &in, &stop, res, err, sizeof(err));
	if (rc < 0)
		fprintf(stderr, "loop: %s\n", err);
free_screen:
	display_close(d, 0);
	memfb_free(screen);
	return rc;
}

/* The names in dir, sorted, into names[max]; how many there are. */
static int list(const char *dir, char names[][64], int max)
{
	DIR *dp = opendir(dir);
	struct dirent *e;
	int n = 0;

	if (!dp)
		return -1;
	while ((e = readdir(dp)))
		if (e->d_name[0] != '.' || strncmp(e->d_name, ".reflect-", 9) == 0) {
			if (n < max)
				snprintf(names[n], 64, "%.63s", e->d_name);
			n++;
		}
	closedir(dp);
	if (n <= max)
		qsort(names, (size_t)n, 64,
		      (int (*)(const void *, const void *))strcmp);
	return n;
}

/* 1 if the PNGs a and b decode to the same pixels. */
static int same_png(const char *a, const char *b)
{
	canvas_format f;
	memfb *x = NULL, *y = NULL;
	int same = 0;

	canvas_format_by_name("xrgb8888", &f);
	if (image_load_png(a, &f, &x, NULL, 0) == 0 &&
	    image_load_png(b, &f, &y, NULL, 0) == 0 &&
	    x->cv.width == y->cv.width && x->cv.height == y->cv.height) {
		same = 1;
		for (int r = 0; r < x->cv.height; r++)
			same &= !memcmp(canvas_row(&x->cv, r), canvas_row(&y->cv, r),
					(size_t)x->cv.width * 4);
	}
	memfb_free(x);
	memfb_free(y);
	return same;
}

/* 1 if the snapshot dir/name is frame k of frames/ and not frame k-1. */
static int is_frame(const char *dir, const char *name, const char *frames,
		    int k)
{
	char snap[512], fk[512], fprev[512];

	snprintf(snap, sizeof(snap), "%s/%s", dir, name);
	snprintf(fk, sizeof(fk), "%sframe-%05d.png", frames, k);
	snprintf(fprev, sizeof(fprev), "%sframe-%05d.png", frames, k - 1);
	return same_png(snap, fk) && !same_png(snap, fprev);
}

static void rm_tree(const char *dir)
{
	char names[64][64], path[300];
	int n = list(dir, names, 64);

	for (int k = 0; k < n && k < 64; k++) {
		snprintf(path, sizeof(path), "%.200s/%.63s", dir, names[k]);
		unlink(path);
	}
	rmdir(dir);
}

typedef struct dirs {
	char root[64], snaps[96], frames[96];
} dirs;

static int make_dirs(dirs *ds)
{
	strcpy(ds->root, "/tmp/reflect-snap-XXXXXX");
	if (!mkdtemp(ds->root))
		return -1;
	snprintf(ds->snaps, sizeof(ds->snaps), "%s/snaps", ds->root);
	snprintf(ds->frames, sizeof(ds->frames), "%s/frames/", ds->root);
	return mkdir(ds->snaps, 0755) || mkdir(ds->frames, 0755) ? -1 : 0;
}

static void remove_dirs(dirs *ds)
{
	ds->frames[strlen(ds->frames) - 1] = '\0';
	rm_tree(ds->frames);
	rm_tree(ds->snaps);
	rmdir(ds->root);
}

/* One request: one PNG, of the frame shown next, named as snapshot.h
 * says, no temporary file left; the loop kept every deadline. */
TEST(snapshot_a_request_writes_the_frame_shown)
{
	world w = { .ask = { 3 } };
	char names[4][64];
	loop_result res;
	dirs ds;
	int n;

	REQUIRE(make_dirs(&ds) == 0);
	gated = 0;
	w.sn = snapshot_new(ds.snaps, NULL, gated_save);
	REQUIRE(w.sn);
	REQUIRE(run(&w, ds.frames, 10, &res, NULL) == 0);
	snapshot_free(w.sn);
	CHECK(res.frames == 10 && res.dropped == 0);
	CHECK(w.t == START + 9 * (NS / FPS));
	CHECK(w.req == 0);
	n = list(ds.snaps, names, 4);
	CHECKF(n == 1, "%d files in the snapshot directory", n);
	if (n == 1) {
		int y, mo, d, h, mi, s, k;
		char end[8] = "";

		CHECKF(sscanf(names[0], "reflect-%4d%2d%2d-%2d%2d%2d-%d%7s", &y,
			      &mo, &d, &h, &mi, &s, &k, end) == 8 &&
			       k == 1 && !strcmp(end, ".png"),
		       "named %s", names[0]);
		CHECKF(is_frame(ds.snaps, names[0], ds.frames, 3),
		       "%s is not frame 3", names[0]);
	}
	remove_dirs(&ds);
}

/* The snapshot action (here the key c) does what the signal does. */
TEST(snapshot_the_action_writes_the_frame_shown)
{
	world w = { .key_at = 4 };
	char names[4][64];
	loop_result res;
	dirs ds;
	int pipefd[2], n;

	REQUIRE(make_dirs(&ds) == 0);
	REQUIRE(pipe(pipefd) == 0);
	w.key_w = pipefd[1];
	w.keys = keys_evdev_adopt(pipefd[0], NULL);
	REQUIRE(w.keys);
	gated = 0;
	w.sn = snapshot_new(ds.snaps, NULL, NULL);
	REQUIRE(w.sn);
	REQUIRE(run(&w, ds.frames, 10, &res, NULL) == 0);
	snapshot_free(w.sn);
	keys_evdev_close(w.keys);
	close(pipefd[1]);
	CHECK(res.frames == 10 && res.dropped == 0 && w.key_at == 0);
	n = list(ds.snaps, names, 4);
	CHECKF(n == 1, "%d files in the snapshot directory", n);
	if (n == 1)
		CHECKF(is_frame(ds.snaps, names[0], ds.frames, 4),
		       "%s is not frame 4", names[0]);
	remove_dirs(&ds);
}

/* A write that hangs holds up nothing: every frame is shown on time and
 * the loop ends while the write still waits. */
TEST(snapshot_the_loop_does_not_wait_for_the_write)
{
	world w = { .ask = { 2 } };
	char names[4][64];
	loop_result res;
	dirs ds;
	int n;

	REQUIRE(make_dirs(&ds) == 0);
	REQUIRE(sem_init(&gate, 0, 0) == 0);
	gated = 1;
	atomic_store(&gate_timed_out, 0);
	w.sn = snapshot_new(ds.snaps, NULL, gated_save);
	REQUIRE(w.sn);
	REQUIRE(run(&w, ds.frames, 30, &res, NULL) == 0);
	CHECK(!snapshot_idle(w.sn));
	CHECK(res.frames == 30 && res.dropped == 0);
	CHECK(w.t == START + 29 * (NS / FPS));
	sem_post(&gate);
	snapshot_free(w.sn);
	CHECK(!atomic_load(&gate_timed_out));
	n = list(ds.snaps, names, 4);
	CHECKF(n == 1, "%d files in the snapshot directory", n);
	if (n == 1)
		CHECKF(is_frame(ds.snaps, names[0], ds.frames, 2),
		       "%s is not frame 2", names[0]);
	gated = 0;
	sem_destroy(&gate);
	remove_dirs(&ds);
}

/* Requests while one is written are one more snapshot, of the frame
 * shown once the write is done. */
TEST(snapshot_requests_during_a_write_coalesce)
{
	world w = { .ask = { 2, 4, 6, 8 }, .idle_at = 10 };
	char names[4][64];
	loop_result res;
	dirs ds;
	int n;

	REQUIRE(make_dirs(&ds) == 0);
	REQUIRE(sem_init(&gate, 0, 0) == 0);
	gated = 1;
	atomic_store(&gate_timed_out, 0);
	w.sn = snapshot_new(ds.snaps, NULL, gated_save);
	REQUIRE(w.sn);
	REQUIRE(run(&w, ds.frames, 16, &res, NULL) == 0);
	sem_post(&gate); /* the second write, should it wait */
	snapshot_free(w.sn);
	CHECK(!atomic_load(&gate_timed_out));
	CHECK(res.frames == 16 && res.dropped == 0);
	n = list(ds.snaps, names, 4);
	CHECKF(n == 2, "%d files in the snapshot directory", n);
	if (n == 2) {
		CHECKF(is_frame(ds.snaps, names[0], ds.frames, 2),
		       "%s is not frame 2", names[0]);
		CHECKF(is_frame(ds.snaps, names[1], ds.frames, 10),
		       "%s is not frame 10", names[1]);
	}
	gated = 0;
	sem_destroy(&gate);
	remove_dirs(&ds);
}

/* A directory that is missing, or a file where it should be: one line
 * per snapshot, every frame still shown, nothing created. */
TEST(snapshot_a_failed_write_is_one_line)
{
	static const char *const where[] = { "missing", "file/below" };
	dirs ds;

	REQUIRE(make_dirs(&ds) == 0);
	for (size_t c = 0; c < ARRAY_LEN(where); c++) {
		world w = { .ask = { 2, 6 }, .idle_at = 4 };
		char dir[160], path[160], names[4][64], line[512];
		FILE *log = tmpfile(), *f;
		loop_result res;
		int lines = 0, n;

		REQUIRE(log);
		snprintf(path, sizeof(path), "%s/file", ds.root);
		f = fopen(path, "w");
		REQUIRE(f && fclose(f) == 0);
		snprintf(dir, sizeof(dir), "%s/%s", ds.root, where[c]);
		w.sn = snapshot_new(dir, log, NULL);
		REQUIRE(w.sn);
		REQUIRE(run(&w, NULL, 12, &res, log) == 0);
		snapshot_free(w.sn);
		CHECK(res.frames == 12 && res.dropped == 0);
		rewind(log);
		while (fgets(line, sizeof(line), log)) {
			lines++;
			CHECKF(!strncmp(line, "reflect: snapshot: ", 19) &&
				       strstr(line, dir) &&
				       strstr(line, "cannot create a temporary file"),
			       "%s: %s", where[c], line);
		}
		CHECKF(lines == 2, "%s: %d lines for 2 snapshots", where[c], lines);
		fclose(log);
		n = list(ds.root, names, 4);
		CHECKF(n == 3, "%s: %d entries where 3 were", where[c], n);
		unlink(path);
	}
	remove_dirs(&ds);
}
