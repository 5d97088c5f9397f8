/* touch.c - gestures from touch panel records (touch.h), pure logic. */
#include "input/touch.h"

#include <linux/input.h>
#include <math.h>
#include <string.h>

void touch_init(struct touch *t, const struct touch_panel *p)
{
	memset(t, 0, sizeof(*t));
	t->p = *p;
	if (t->p.slots < 1 || !t->p.mt)
		t->p.slots = 1;
	if (t->p.slots > TOUCH_SLOTS)
		t->p.slots = TOUCH_SLOTS;
	for (int k = 0; k < TOUCH_SLOTS; k++)
		t->c[k].id = -1;
	t->state = TOUCH_IDLE;
}

static void emit(struct actions_queue *q, enum action a)
{
	if (q)
		actions_queue_push(q, a);
}

/* A position as fractions of the panel's ranges. */
static double frac(const struct touch_axis *a, int32_t v)
{
	return ((double)v - a->min) / ((double)a->max - a->min);
}

static double u_of(const struct touch *t, int s)
{
	return frac(&t->p.x, t->c[s].x);
}

static double v_of(const struct touch *t, int s)
{
	return frac(&t->p.y, t->c[s].y);
}

/* 1 if slot s still holds the contact id. */
static int holds(const struct touch *t, int s, int32_t id)
{
	return t->c[s].id >= 0 && t->c[s].id == id;
}

/* The first tap of a pair that will not come: it pauses now. */
static void flush_tap(struct touch *t, struct actions_queue *q)
{
	if (t->pending)
		emit(q, ACTION_PAUSE);
	t->pending = t->second = 0;
}

/* Where a drag or pinch ends, and the fingers left wait for the lift. */
static void end_gesture(struct touch *t, int down)
{
	if (t->state == TOUCH_DRAG || t->state == TOUCH_PINCH)
		t->m.ended = 1;
	t->state = down ? TOUCH_SPENT : TOUCH_IDLE;
}

static double spacing(const struct touch *t)
{
	return hypot(u_of(t, t->s1) - u_of(t, t->s0), v_of(t, t->s1) - v_of(t, t->s0));
}

static void start_pinch(struct touch *t, int a, int b, struct actions_queue *q)
{
	flush_tap(t, q);
	if (t->state == TOUCH_DRAG)
		t->m.ended = 1;
	t->state = TOUCH_PINCH;
	t->s0 = a;
	t->id0 = t->c[a].id;
	t->s1 = b;
	t->id1 = t->c[b].id;
	t->spacing = spacing(t);
}

static void start_press(struct touch *t, int64_t time, int s, struct actions_queue *q)
{
	t->state = TOUCH_PRESS;
	t->s0 = s;
	t->id0 = t->c[s].id;
	t->down_t = time;
	t->u0 = t->lu = u_of(t, s);
	t->v0 = t->lv = v_of(t, s);
	if (t->pending) {
		if (time - t->pend_t <= TOUCH_DOUBLE_NS &&
		    fabs(t->u0 - t->pu) <= TOUCH_DOUBLE_MOVE &&
		    fabs(t->v0 - t->pv) <= TOUCH_DOUBLE_MOVE)
			t->second = 1;
		else
			flush_tap(t, q);
	}
}

/* The drag's way from (lu, lv) to where its finger is now. */
static void drag_to(struct touch *t)
{
	double u = u_of(t, t->s0), v = v_of(t, t->s0);

	if (t->vertical)
		t->m.height -= (v - t->lv) * TOUCH_STEPS_PER_PANEL;
	else
		t->m.distance += (u - t->lu) * TOUCH_STEPS_PER_PANEL;
	t->lu = u;
	t->lv = v;
}

/* The press's finger was lifted at time: a tap, the second of a double
 * tap, or neither. */
static void release(struct touch *t, int64_t time, struct actions_queue *q)
{
	if (time - t->down_t > TOUCH_TAP_NS) {
		flush_tap(t, q);
	} else if (t->pending && t->second) {
		emit(q, ACTION_RESET);
		t->pending = t->second = 0;
	} else {
		t->pending = 1;
		t->second = 0;
		t->pend_t = time;
		t->pu = t->u0;
		t->pv = t->v0;
	}
}

static void press(struct touch *t, int64_t time, int n, const int *on,
		  struct actions_queue *q)
{
	if (n >= 2) {
		start_pinch(t, on[0], on[1], q);
	} else if (!holds(t, t->s0, t->id0)) {
		if (n == 0)
			release(t, time, q);
		else
			flush_tap(t, q);
		end_gesture(t, n);
	} else if (fabs(u_of(t, t->s0) - t->u0) > TOUCH_TAP_MOVE ||
		   fabs(v_of(t, t->s0) - t->v0) > TOUCH_TAP_MOVE) {
		flush_tap(t, q);
		t->state = TOUCH_DRAG;
		t->vertical = fabs(v_of(t, t->s0) - t->v0) >=
			      fabs(u_of(t, t->s0) - t->u0);
		drag_to(t);
	}
}

/* A report: the contacts are complete; the gesture moves on. */
static void report(struct touch *t, int64_t time, struct actions_queue *q)
{
	int on[TOUCH_SLOTS], n = 0;

	for (int k = 0; k < t->p.slots; k++)
		if (t->c[k].id >= 0)
			on[n++] = k;
	switch (t->state) {
	case TOUCH_IDLE:
		if (n >= 2)
			start_pinch(t, on[0], on[1], q);
		else if (n == 1)
			start_press(t, time, on[0], q);
		break;
	case TOUCH_PRESS:
		press(t, time, n, on, q);
		break;
	case TOUCH_DRAG:
		if (n >= 2)
			start_pinch(t, on[0], on[1], q);
		else if (n == 1 && holds(t, t->s0, t->id0))
			drag_to(t);
		else
			end_gesture(t, n);
		break;
	case TOUCH_PINCH:
		if (holds(t, t->s0, t->id0) && holds(t, t->s1, t->id1)) {
			double s = spacing(t);

			t->m.fov -= (s - t->spacing) * TOUCH_STEPS_PER_PANEL;
			t->spacing = s;
		} else {
			end_gesture(t, n);
		}
		break;
	case TOUCH_SPENT:
		if (!n)
			t->state = TOUCH_IDLE;
		break;
	}
}

/* A multitouch record (protocol B). */
static void mt_event(struct touch *t, unsigned type, unsigned code, int32_t value)
{
	struct touch_contact *c;

	if (type != EV_ABS)
		return;
	if (code == ABS_MT_SLOT) {
		t->slot = value >= 0 && value < t->p.slots ? value : -1;
		return;
	}
	if (t->slot < 0)
		return;
	c = &t->c[t->slot];
	if (code == ABS_MT_TRACKING_ID)
		c->id = value < 0 ? -1 : value;
	else if (code == ABS_MT_POSITION_X)
		c->x = value;
	else if (code == ABS_MT_POSITION_Y)
		c->y = value;
}

/* A single touch's record: BTN_TOUCH and ABS_X/ABS_Y. */
static void st_event(struct touch *t, unsigned type, unsigned code, int32_t value)
{
	struct touch_contact *c = &t->c[0];

	if (type == EV_KEY && code == BTN_TOUCH) {
		if (value && c->id < 0)
			c->id = t->next_id++ & 0x7fffffff;
		else if (!value)
			c->id = -1;
	} else if (type == EV_ABS && code == ABS_X) {
		c->x = value;
	} else if (type == EV_ABS && code == ABS_Y) {
		c->y = value;
	}
}

int touch_event(struct touch *t, int64_t time, unsigned type, unsigned code,
		int32_t value, struct actions_queue *q)
{
	if (type == EV_SYN) {
		if (code == SYN_DROPPED) {
			t->dropping = 1;
		} else if (code == SYN_REPORT && t->dropping) {
			t->dropping = 0;
			return 1;
		} else if (code == SYN_REPORT) {
			report(t, time, q);
		}
		return 0;
	}
	if (t->dropping)
		return 0;
	if (t->p.mt)
		mt_event(t, type, code, value);
	else
		st_event(t, type, code, value);
	return 0;
}

void touch_resync(struct touch *t, const struct touch_contact *c, int slot)
{
	int n = 0;

	for (int k = 0; k < t->p.slots; k++) {
		t->c[k] = c[k];
		if (t->c[k].id < 0)
			t->c[k].id = -1;
		else if (!t->p.mt)
			t->c[k].id = t->next_id++ & 0x7fffffff;
		n += t->c[k].id >= 0;
	}
	t->slot = slot >= 0 && slot < t->p.slots ? slot : -1;
	/* what happened while events were lost is unknown: no tap from it */
	t->pending = t->second = 0;
	end_gesture(t, n);
}

void touch_tick(struct touch *t, int64_t now, struct actions_queue *q)
{
	if (t->pending && !t->second && now - t->pend_t > TOUCH_DOUBLE_NS)
		flush_tap(t, q);
	/* a second press held too long to be a tap */
	if (t->pending && t->second && now - t->down_t > TOUCH_TAP_NS)
		flush_tap(t, q);
}

int64_t touch_next_deadline(const struct touch *t)
{
	if (!t->pending)
		return TOUCH_NO_DEADLINE;
	return t->second ? t->down_t + TOUCH_TAP_NS + 1 : t->pend_t + TOUCH_DOUBLE_NS + 1;
}

void touch_take(struct touch *t, struct touch_motion *m)
{
	*m = t->m;
	memset(&t->m, 0, sizeof(t->m));
}
