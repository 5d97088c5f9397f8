/* test_touch.c - touch panel gestures from synthetic evdev records. */
#include "test.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/input.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/loop.h"
#include "app/view.h"
#include "display/memdisplay.h"
#include "input/touch.h"
#include "pixels/memfb.h"
#include "testutil.h"

#define MS TOUCH_MS
#define STEPS TOUCH_STEPS_PER_PANEL

/* An 800 x 480 panel, as the Raspberry Pi's 7-inch display reports. */
static const struct touch_panel mt_panel = { 1, 10, { 0, 799 }, { 0, 479 } };
static const struct touch_panel st_panel = { 0, 1, { 0, 4095 }, { 0, 4095 } };

struct rig {
	struct touch t;
	struct actions_queue q;
	int64_t now;
	int resyncs;
};

static void rig_init(struct rig *r, const struct touch_panel *p)
{
	touch_init(&r->t, p);
	actions_queue_init(&r->q);
	r->now = 1000 * MS;
	r->resyncs = 0;
}

static void ev(struct rig *r, unsigned type, unsigned code, int32_t value)
{
	r->resyncs += touch_event(&r->t, r->now, type, code, value, &r->q);
}

static void syn(struct rig *r)
{
	ev(r, EV_SYN, SYN_REPORT, 0);
}

/* Slot s: contact id (or -1: lifted) at (x, y), one report, at time +dt. */
static void mt(struct rig *r, int64_t dt_ms, int s, int32_t id, int32_t x, int32_t y)
{
	r->now += dt_ms * MS;
	ev(r, EV_ABS, ABS_MT_SLOT, s);
	ev(r, EV_ABS, ABS_MT_TRACKING_ID, id);
	if (id >= 0) {
		ev(r, EV_ABS, ABS_MT_POSITION_X, x);
		ev(r, EV_ABS, ABS_MT_POSITION_Y, y);
	}
	syn(r);
}

/* Slot s moves to (x, y), one report. */
static void mv(struct rig *r, int64_t dt_ms, int s, int32_t x, int32_t y)
{
	r->now += dt_ms * MS;
	ev(r, EV_ABS, ABS_MT_SLOT, s);
	ev(r, EV_ABS, ABS_MT_POSITION_X, x);
	ev(r, EV_ABS, ABS_MT_POSITION_Y, y);
	syn(r);
}

static void drain(struct actions_queue *q, char *out, size_t size)
{
	size_t len = 0;

	out[0] = '\0';
	for (enum action a; (a = actions_queue_pop(q)) != ACTION_NONE;)
		len += (size_t)snprintf(out + len, size - len, "%s%s", len ? " " : "",
					actions_name(a));
}

/* What the queue got after a tick at now + dt_ms. */
static const char *tick(struct rig *r, int64_t dt_ms)
{
	static char got[256];

	r->now += dt_ms * MS;
	touch_tick(&r->t, r->now, &r->q);
	drain(&r->q, got, sizeof(got));
	return got;
}

static int near(double a, double b)
{
	return fabs(a - b) < 1e-9;
}

/* One finger from (x0, y0) to (x1, y1) in 10 reports, then lifted. */
static void drag(struct rig *r, int32_t x0, int32_t y0, int32_t x1, int32_t y1)
{
	mt(r, 0, 0, 7, x0, y0);
	for (int k = 1; k <= 10; k++)
		mv(r, 16, 0, x0 + (x1 - x0) * k / 10, y0 + (y1 - y0) * k / 10);
	mt(r, 16, 0, -1, 0, 0);
}

TEST(touch_drags_each_way)
{
	static const struct {
		int32_t x0, y0, x1, y1;
		double height, distance;
	} cases[] = {
		/* up: higher; down: lower; right: farther; left: nearer */
		{ 400, 400, 400, 160, 240.0 / 479 * STEPS, 0 },
		{ 400, 100, 400, 340, -240.0 / 479 * STEPS, 0 },
		{ 100, 240, 500, 240, 0, 400.0 / 799 * STEPS },
		{ 700, 240, 100, 240, 0, -600.0 / 799 * STEPS },
		/* mostly vertical: the wobble across does not count */
		{ 400, 479, 430, 0, 479.0 / 479 * STEPS, 0 },
	};

	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		struct rig r;
		struct touch_motion m;

		rig_init(&r, &mt_panel);
		drag(&r, cases[i].x0, cases[i].y0, cases[i].x1, cases[i].y1);
		touch_take(&r.t, &m);
		CHECKF(near(m.height, cases[i].height) && near(m.distance, cases[i].distance) &&
		       m.fov == 0 && m.ended,
		       "drag %zu: height %g distance %g fov %g ended %d", i, m.height,
		       m.distance, m.fov, m.ended);
		CHECKF(!strcmp(tick(&r, 1000), ""), "drag %zu: an action", i);
		touch_take(&r.t, &m);
		CHECK(m.height == 0 && m.distance == 0 && !m.ended);
	}
}

/* Taken at every frame, the parts add up to the whole drag. */
TEST(touch_drag_taken_in_parts)
{
	struct rig r;
	struct touch_motion m;
	double sum = 0;

	rig_init(&r, &mt_panel);
	mt(&r, 0, 0, 3, 400, 400);
	touch_take(&r.t, &m);
	CHECK(m.height == 0);	/* not moved yet: maybe a tap */
	for (int k = 1; k <= 24; k++) {
		mv(&r, 16, 0, 400, 400 - 10 * k);
		touch_take(&r.t, &m);
		CHECK(!m.ended);
		sum += m.height;
	}
	mt(&r, 16, 0, -1, 0, 0);
	touch_take(&r.t, &m);
	CHECK(m.ended && m.height == 0);
	CHECKF(near(sum, 240.0 / 479 * STEPS), "sum %g", sum);
}

TEST(touch_pinch_out_and_in)
{
	struct rig r;
	struct touch_motion m;

	rig_init(&r, &mt_panel);
	/* both fingers in one report */
	r.now += MS;
	ev(&r, EV_ABS, ABS_MT_SLOT, 0);
	ev(&r, EV_ABS, ABS_MT_TRACKING_ID, 1);
	ev(&r, EV_ABS, ABS_MT_POSITION_X, 300);
	ev(&r, EV_ABS, ABS_MT_POSITION_Y, 240);
	ev(&r, EV_ABS, ABS_MT_SLOT, 1);
	ev(&r, EV_ABS, ABS_MT_TRACKING_ID, 2);
	ev(&r, EV_ABS, ABS_MT_POSITION_X, 500);
	ev(&r, EV_ABS, ABS_MT_POSITION_Y, 240);
	syn(&r);
	for (int k = 1; k <= 10; k++) {
		mv(&r, 16, 0, 300 - 10 * k, 240);
		mv(&r, 0, 1, 500 + 10 * k, 240);
	}
	touch_take(&r.t, &m);
	/* spread by 200 of 799: narrower */
	CHECKF(near(m.fov, -200.0 / 799 * STEPS) && m.height == 0 && m.distance == 0 &&
	       !m.ended, "pinch out: fov %g height %g distance %g", m.fov, m.height,
	       m.distance);
	/* back in, past the start: wider */
	for (int k = 1; k <= 15; k++) {
		mv(&r, 16, 0, 200 + 10 * k, 240);
		mv(&r, 0, 1, 600 - 10 * k, 240);
	}
	mt(&r, 16, 1, -1, 0, 0);
	touch_take(&r.t, &m);
	CHECKF(near(m.fov, 300.0 / 799 * STEPS) && m.ended, "pinch in: fov %g", m.fov);
	/* the finger left moves nothing, until it is lifted too */
	mv(&r, 16, 0, 100, 100);
	mv(&r, 16, 0, 100, 400);
	touch_take(&r.t, &m);
	CHECK(m.height == 0 && m.distance == 0 && m.fov == 0 && !m.ended);
	mt(&r, 16, 0, -1, 0, 0);
	CHECK(!strcmp(tick(&r, 1000), ""));
	/* a drag that gets a second finger becomes a pinch */
	drag(&r, 400, 400, 400, 300);
	touch_take(&r.t, &m);
	mt(&r, 0, 0, 9, 400, 400);
	mv(&r, 16, 0, 400, 300);
	mt(&r, 16, 1, 10, 400, 100);
	mv(&r, 16, 1, 400, 200);
	touch_take(&r.t, &m);
	CHECKF(near(m.height, 100.0 / 479 * STEPS) && near(m.fov, 100.0 / 479 * STEPS) &&
	       m.ended, "drag then pinch: height %g fov %g", m.height, m.fov);
}

TEST(touch_tap_pauses_double_tap_resets)
{
	struct rig r;
	int64_t up;

	rig_init(&r, &mt_panel);
	CHECK(touch_next_deadline(&r.t) == TOUCH_NO_DEADLINE);
	mt(&r, 0, 0, 1, 400, 240);
	mv(&r, 30, 0, 405, 244);	/* less than TOUCH_TAP_MOVE */
	mt(&r, 50, 0, -1, 0, 0);
	up = r.now;
	/* a single tap waits to see whether a second one comes */
	CHECK(touch_next_deadline(&r.t) == up + TOUCH_DOUBLE_NS + 1);
	CHECK(!strcmp(tick(&r, 0), ""));
	CHECK(!strcmp(tick(&r, TOUCH_DOUBLE_NS / MS), ""));
	r.now += 1;
	touch_tick(&r.t, r.now, &r.q);
	CHECK(!strcmp(tick(&r, 0), "pause"));
	CHECK(touch_next_deadline(&r.t) == TOUCH_NO_DEADLINE);

	/* two taps: reset, and no pause */
	mt(&r, 1000, 0, 2, 400, 240);
	mt(&r, 60, 0, -1, 0, 0);
	mt(&r, 150, 0, 3, 420, 250);
	CHECK(!strcmp(tick(&r, 0), ""));
	mt(&r, 60, 0, -1, 0, 0);
	CHECK(!strcmp(tick(&r, 0), "reset"));
	CHECK(!strcmp(tick(&r, 5000), ""));

	/* a second tap too late, or too far away, is another single tap */
	mt(&r, 0, 0, 4, 400, 240);
	mt(&r, 60, 0, -1, 0, 0);
	mt(&r, TOUCH_DOUBLE_NS / MS + 1, 0, 5, 400, 240);
	CHECK(!strcmp(tick(&r, 0), "pause"));
	mt(&r, 60, 0, -1, 0, 0);
	mt(&r, 100, 0, 6, 100, 240);
	CHECK(!strcmp(tick(&r, 0), "pause"));
	mt(&r, 60, 0, -1, 0, 0);
	CHECK(!strcmp(tick(&r, 1000), "pause"));
}

TEST(touch_long_or_moving_touch_is_not_a_tap)
{
	struct rig r;
	struct touch_motion m;

	rig_init(&r, &mt_panel);
	/* held too long */
	mt(&r, 0, 0, 1, 400, 240);
	mt(&r, TOUCH_TAP_NS / MS + 1, 0, -1, 0, 0);
	CHECK(!strcmp(tick(&r, 1000), ""));
	/* held just long enough is still a tap */
	mt(&r, 0, 0, 2, 400, 240);
	mt(&r, TOUCH_TAP_NS / MS, 0, -1, 0, 0);
	CHECK(!strcmp(tick(&r, 1000), "pause"));
	/* moved away and back: a drag, worth nothing in all */
	mt(&r, 0, 0, 3, 400, 240);
	mv(&r, 20, 0, 400, 270);	/* 30 of 479: more than TOUCH_TAP_MOVE */
	mv(&r, 20, 0, 400, 240);
	mt(&r, 20, 0, -1, 0, 0);
	touch_take(&r.t, &m);
	CHECK(near(m.height, 0) && m.ended);
	CHECK(!strcmp(tick(&r, 1000), ""));
	/* a tap, then a second touch held too long: the first one pauses
	 * once the second can no longer be a tap, the second nothing */
	mt(&r, 0, 0, 4, 400, 240);
	mt(&r, 50, 0, -1, 0, 0);
	mt(&r, 100, 0, 5, 400, 240);
	CHECK(touch_next_deadline(&r.t) == r.now + TOUCH_TAP_NS + 1);
	CHECK(!strcmp(tick(&r, TOUCH_TAP_NS / MS + 1), "pause"));
	mt(&r, 100, 0, -1, 0, 0);
	CHECK(!strcmp(tick(&r, 1000), ""));
}

TEST(touch_slots_and_tracking_ids)
{
	struct rig r;
	struct touch_motion m;

	rig_init(&r, &mt_panel);
	/* a finger in slot 3 alone drags as well as one in slot 0 */
	mt(&r, 0, 3, 40, 100, 240);
	mv(&r, 16, 3, 300, 240);
	touch_take(&r.t, &m);
	CHECK(near(m.distance, 200.0 / 799 * STEPS));
	/* a slot beyond the panel's is ignored, with its records */
	mt(&r, 16, 12, 41, 100, 100);
	mv(&r, 16, 12, 500, 400);
	mv(&r, 16, 3, 400, 240);
	touch_take(&r.t, &m);
	CHECKF(near(m.distance, 100.0 / 799 * STEPS) && m.fov == 0,
	       "distance %g fov %g", m.distance, m.fov);
	/* id -1 lifts the contact: the drag ends */
	mt(&r, 16, 3, -1, 0, 0);
	touch_take(&r.t, &m);
	CHECK(m.ended);
	/* a new contact in the same slot (new id) is a new touch: a tap */
	mt(&r, 16, 3, 42, 400, 240);
	mt(&r, 16, 3, -1, 0, 0);
	CHECK(!strcmp(tick(&r, 1000), "pause"));
	/* a contact replaced in one report (lift and touch merged) is not
	 * the same finger: no jump, no tap */
	mt(&r, 0, 0, 50, 400, 240);
	mt(&r, 16, 0, 51, 100, 100);
	mv(&r, 16, 0, 100, 400);
	mt(&r, 16, 0, -1, 0, 0);
	touch_take(&r.t, &m);
	CHECK(m.height == 0 && m.distance == 0);
	CHECK(!strcmp(tick(&r, 1000), ""));
}

TEST(touch_single_touch_protocol)
{
	struct rig r;
	struct touch_motion m;

	rig_init(&r, &st_panel);
	ev(&r, EV_ABS, ABS_X, 1000);
	ev(&r, EV_ABS, ABS_Y, 2000);
	ev(&r, EV_KEY, BTN_TOUCH, 1);
	syn(&r);
	for (int k = 1; k <= 8; k++) {
		r.now += 16 * MS;
		ev(&r, EV_ABS, ABS_X, 1000 + 256 * k);
		/* multitouch records on a single-touch panel mean nothing */
		ev(&r, EV_ABS, ABS_MT_POSITION_Y, 0);
		syn(&r);
	}
	r.now += 16 * MS;
	ev(&r, EV_KEY, BTN_TOUCH, 0);
	syn(&r);
	touch_take(&r.t, &m);
	CHECKF(near(m.distance, 2048.0 / 4095 * STEPS) && m.height == 0 && m.ended,
	       "distance %g height %g", m.distance, m.height);
	/* a tap */
	r.now += 100 * MS;
	ev(&r, EV_KEY, BTN_TOUCH, 1);
	syn(&r);
	r.now += 50 * MS;
	ev(&r, EV_KEY, BTN_TOUCH, 0);
	syn(&r);
	CHECK(!strcmp(tick(&r, 1000), "pause"));
}

TEST(touch_dropped_events_resync)
{
	struct rig r;
	struct touch_motion m;
	struct touch_contact c[TOUCH_SLOTS];

	rig_init(&r, &mt_panel);
	mt(&r, 0, 0, 1, 400, 400);
	mv(&r, 16, 0, 400, 300);
	/* the kernel's buffer overflowed: records up to SYN_REPORT are
	 * stale, and the device's state is to be read back */
	ev(&r, EV_SYN, SYN_DROPPED, 0);
	ev(&r, EV_ABS, ABS_MT_POSITION_Y, 0);
	CHECK(r.resyncs == 0);
	syn(&r);
	CHECK(r.resyncs == 1);
	touch_take(&r.t, &m);
	CHECKF(near(m.height, 100.0 / 479 * STEPS), "before the drop: %g", m.height);
	/* the finger is still down, elsewhere: the drag ends there */
	for (int k = 0; k < TOUCH_SLOTS; k++)
		c[k].id = -1;
	c[0] = (struct touch_contact){ 1, 400, 100 };
	touch_resync(&r.t, c, 0);
	mv(&r, 16, 0, 400, 50);
	touch_take(&r.t, &m);
	CHECK(m.ended && m.height == 0);
	mt(&r, 16, 0, -1, 0, 0);
	/* and the next touch works as ever */
	drag(&r, 400, 100, 400, 200);
	touch_take(&r.t, &m);
	CHECK(near(m.height, -100.0 / 479 * STEPS));
	/* a tap waiting for its second is forgotten with the drop */
	mt(&r, 0, 0, 2, 400, 240);
	mt(&r, 50, 0, -1, 0, 0);
	ev(&r, EV_SYN, SYN_DROPPED, 0);
	syn(&r);
	c[0].id = -1;
	touch_resync(&r.t, c, 0);
	CHECK(!strcmp(tick(&r, 1000), ""));
}

static view make_view(void)
{
	view v;
	view_steps steps;
	scene sc;
	char err[256];

	scene_defaults(&sc);
	view_steps_default(&steps);
	if (view_init(&v, &sc, &steps, 320, 200, -1, err, sizeof(err)) < 0)
		memset(&v, 0, sizeof(v));
	return v;
}

/* A touch's move is a button's step, in parts; its limits the same. */
TEST(touch_moves_share_the_buttons_limits)
{
	view a = make_view(), b = make_view();
	char msg[256], msg2[256];

	REQUIRE(a.W == 320 && b.W == 320);
	CHECK(view_move(&a, ACTION_HEIGHT_UP, 1, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(view_apply(&b, ACTION_HEIGHT_UP, msg2, sizeof(msg2)) == VIEW_CHANGED);
	CHECK(a.cur.V == b.cur.V && !strcmp(msg, msg2));
	CHECK(view_move(&a, ACTION_HEIGHT_UP, 0.25, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(view_move(&a, ACTION_HEIGHT_UP, 0.75, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(view_apply(&b, ACTION_HEIGHT_UP, msg2, sizeof(msg2)) == VIEW_CHANGED);
	CHECKF(fabs(a.cur.V / b.cur.V - 1) < 1e-12, "%.17g %.17g", a.cur.V, b.cur.V);
	/* below a millimetre: refused as the button is, said once */
	CHECK(view_move(&a, ACTION_HEIGHT_DOWN, 1000, msg, sizeof(msg)) == VIEW_REFUSED);
	CHECKF(!strcmp(msg, "height-down refused: height at its limit (0.001 .. 1e+07 m)"),
	       "'%s'", msg);
	CHECK(view_move(&a, ACTION_HEIGHT_DOWN, 500, msg, sizeof(msg)) == VIEW_REFUSED &&
	      !msg[0]);
	CHECK(fabs(a.cur.V / b.cur.V - 1) < 1e-12);
	/* the field of view's limit, from the scene's own check */
	CHECK(view_move(&a, ACTION_WIDER, 100, msg, sizeof(msg)) == VIEW_REFUSED);
	CHECKF(!strncmp(msg, "wider refused: ", 15), "'%s'", msg);
	CHECK(view_move(&a, ACTION_NARROWER, 0.5, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(a.cur.fov_deg == b.cur.fov_deg - 1);
	/* nothing to move: no change, no message */
	CHECK(view_move(&a, ACTION_HEIGHT_UP, 0, msg, sizeof(msg)) == VIEW_SAME && !msg[0]);
	CHECK(view_move(&a, ACTION_PAUSE, 1, msg, sizeof(msg)) == VIEW_SAME && !msg[0]);
	/* reset goes back to whole steps */
	CHECK(view_apply(&a, ACTION_RESET, msg, sizeof(msg)) == VIEW_CHANGED);
	CHECK(a.n[VIEW_HEIGHT] == 0 && a.n[VIEW_FOV] == 0 && a.cur.V == a.base.V);
}

/* A pipe of struct input_event records, through touch_evdev. */
static void put(int fd, unsigned type, unsigned code, int32_t value)
{
	struct input_event e;

	memset(&e, 0, sizeof(e));
	e.type = (unsigned short)type;
	e.code = (unsigned short)code;
	e.value = value;
	if (write(fd, &e, sizeof(e)) != (ssize_t)sizeof(e))
		test_fail(__FILE__, __LINE__, "write: %s", strerror(errno));
}

static void put_touch(int fd, int32_t id, int32_t x, int32_t y)
{
	put(fd, EV_ABS, ABS_MT_SLOT, 0);
	put(fd, EV_ABS, ABS_MT_TRACKING_ID, id);
	put(fd, EV_ABS, ABS_MT_POSITION_X, x);
	put(fd, EV_ABS, ABS_MT_POSITION_Y, y);
	put(fd, EV_SYN, SYN_REPORT, 0);
}

TEST(touch_evdev_pipe_and_unplug)
{
	struct touch_evdev *te;
	struct actions_queue q;
	struct touch_motion m;
	int fd[2];
	char got[64];

	REQUIRE(pipe(fd) == 0);
	te = touch_evdev_adopt(fd[0], &mt_panel);
	REQUIRE(te);
	actions_queue_init(&q);
	put_touch(fd[1], 1, 400, 400);
	put_touch(fd[1], 1, 400, 160);
	CHECK(touch_evdev_handle(te, POLLIN, 10 * MS, &q) == 0);
	touch_evdev_take(te, &m);
	CHECK(near(m.height, 240.0 / 479 * STEPS));
	/* a tap, timed by the reads (a pipe has no clock of its own) */
	put_touch(fd[1], -1, 0, 0);
	put_touch(fd[1], 2, 400, 240);
	CHECK(touch_evdev_handle(te, POLLIN, 20 * MS, &q) == 0);
	put_touch(fd[1], -1, 0, 0);
	CHECK(touch_evdev_handle(te, POLLIN, 50 * MS, &q) == 0);
	CHECK(touch_evdev_next_deadline(te) == 50 * MS + TOUCH_DOUBLE_NS + 1);
	touch_evdev_tick(te, 50 * MS + TOUCH_DOUBLE_NS + 1, &q);
	drain(&q, got, sizeof(got));
	CHECK(!strcmp(got, "pause"));
	/* unplugged in the middle of a drag: what it moved stays, it ends */
	put_touch(fd[1], 3, 400, 100);
	put_touch(fd[1], 3, 400, 200);
	close(fd[1]);
	CHECK(touch_evdev_handle(te, POLLIN | POLLHUP, 900 * MS, &q) == 0);
	errno = 0;
	CHECK(touch_evdev_handle(te, POLLIN | POLLHUP, 900 * MS, &q) == -1 && errno == ENODEV);
	CHECK(touch_evdev_fd(te) == -1);
	touch_evdev_take(te, &m);
	CHECK(near(m.height, -100.0 / 479 * STEPS) && m.ended);
	CHECK(touch_evdev_handle(te, POLLIN, 901 * MS, &q) == 0);
	touch_evdev_close(te);
}

TEST(touch_evdev_open_faults)
{
	char err[256], first[64], all[256], dir[] = "/tmp/reflect-touch-XXXXXX", path[128];
	struct touch_motion m;
	int fd;

	errno = 0;
	CHECK(!touch_evdev_open("/nonexistent/event0", err, sizeof(err)) && errno == ENOENT);
	CHECKF(!strncmp(err, "/nonexistent/event0: ", 21), "'%s'", err);
	errno = 0;
	CHECK(!touch_evdev_open("/dev/null", err, sizeof(err)) && errno == ENOTTY);
	CHECKF(strstr(err, "/dev/null") != NULL, "'%s'", err);
	errno = 0;
	CHECK(touch_evdev_probe("/dev/null") == -1 && errno == ENOTTY);
	CHECK(touch_evdev_probe("/nonexistent/event0") == -1 && errno == ENOENT);
	/* a directory of event files none of which is an input device */
	REQUIRE(mkdtemp(dir));
	snprintf(path, sizeof(path), "%s/event0", dir);
	fd = open(path, O_WRONLY | O_CREAT, 0600);
	REQUIRE(fd >= 0);
	close(fd);
	snprintf(path, sizeof(path), "%s/mouse0", dir);
	fd = open(path, O_WRONLY | O_CREAT, 0600);
	REQUIRE(fd >= 0);
	close(fd);
	CHECK(touch_evdev_find(dir, first, sizeof(first), all, sizeof(all)) == 0 &&
	      !first[0] && !all[0]);
	unlink(path);
	snprintf(path, sizeof(path), "%s/event0", dir);
	unlink(path);
	rmdir(dir);
	CHECK(touch_evdev_find("/nonexistent", first, sizeof(first), all, sizeof(all)) == -1);
	/* NULL is no panel */
	touch_evdev_close(NULL);
	CHECK(touch_evdev_fd(NULL) == -1);
	CHECK(touch_evdev_next_deadline(NULL) == TOUCH_NO_DEADLINE);
	touch_evdev_take(NULL, &m);
	CHECK(m.height == 0 && !m.ended);
	CHECK(touch_evdev_handle(NULL, POLLIN, 0, NULL) == 0);
}

/* The frame loop moves the view by a drag, once a frame, and says where
 * it ended; a drag past a limit is refused once, as a button is. */
TEST(touch_moves_the_running_view)
{
	static const char *const calm[] = { "waves=none", NULL };
	canvas_format f;
	memfb *screen;
	display *d;
	view v;
	view_steps steps;
	scene sc;
	loop_config cfg = { 0 };
	loop_inputs in = { 0 };
	loop_result res;
	volatile sig_atomic_t stop = 0;
	char err[256], log[4096] = "";
	FILE *lf = tmpfile();
	int fd[2];
	size_t n;

	REQUIRE(lf && pipe(fd) == 0);
	canvas_format_by_name("xrgb8888", &f);
	screen = memfb_new(80, 60, &f, 0);
	REQUIRE(screen);
	tu_coord_fill(&screen->cv);
	d = memdisplay_new(screen, NULL);
	tu_scene(&sc, calm);
	view_steps_default(&steps);
	REQUIRE(d && view_init(&v, &sc, &steps, 80, 60, -1, err, sizeof(err)) == 0);
	in.touch = touch_evdev_adopt(fd[0], &mt_panel);
	REQUIRE(in.touch);
	cfg.fps = 200;
	cfg.frames = 3;
	cfg.threads = 1;
	cfg.paced = 1;
	cfg.engine = RENDER_ENGINE_FIXED;
	cfg.log = lf;
	/* up the whole panel: 20 height-up steps */
	put_touch(fd[1], 1, 400, 479);
	put_touch(fd[1], 1, 400, 0);
	put_touch(fd[1], -1, 0, 0);
	CHECK(loop_run(d, &v, &cfg, &in, &stop, &res, err, sizeof(err)) == 0);
	CHECK(v.n[VIEW_HEIGHT] == 20 && res.rebuilds == 1);
	/* then 200 steps down, far past the millimetre: refused; then the
	 * panel goes away */
	for (int k = 0; k < 10; k++) {
		put_touch(fd[1], 2, 400, 0);
		put_touch(fd[1], 2, 400, 479);
		put_touch(fd[1], -1, 0, 0);
	}
	close(fd[1]);
	cfg.frames = 4;
	CHECK(loop_run(d, &v, &cfg, &in, &stop, &res, err, sizeof(err)) == 0);
	rewind(lf);
	n = fread(log, 1, sizeof(log) - 1, lf);
	log[n] = '\0';
	fclose(lf);
	CHECKF(!strcmp(log, "reflect: touch: height 4.25 m, distance 30 m, fov 60 deg\n"
			    "reflect: height-down refused: height at its limit "
			    "(0.001 .. 1e+07 m)\n"
			    "reflect: touch panel lost: carrying on without it\n"),
	       "log: %s", log);
	CHECK(v.n[VIEW_HEIGHT] == 20);
	CHECK(!in.touch);
	display_close(d, 0);
	memfb_free(screen);
}
