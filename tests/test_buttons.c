/* test_buttons.c - action names, --button specs, debounce and repeat,
 * driven by a fake clock (ns) and scripted edge sequences. */
#include "test.h"

#include <errno.h>
#include <string.h>

#include "input/actions.h"
#include "input/buttons.h"
#include "input/buttons_gpiod.h"

#define MS 1000000LL

TEST(actions_names_round_trip)
{
	for (int i = ACTION_NONE + 1; i < ACTION_QUIT; i++) { /* quit: no button's */
		enum action a = ACTION_NONE;
		CHECKF(actions_parse(actions_name((enum action)i), &a) == 0 && a == (enum action)i,
		       "action %d (%s)", i, actions_name((enum action)i));
	}
	static const struct { const char *s; int ok; enum action a; } cases[] = {
		{ "height-up", 1, ACTION_HEIGHT_UP }, { "HEIGHT_DOWN", 1, ACTION_HEIGHT_DOWN },
		{ "nearer", 1, ACTION_NEARER }, { "farther", 1, ACTION_FARTHER },
		{ "wider", 1, ACTION_WIDER }, { "narrower", 1, ACTION_NARROWER },
		{ "calmer", 1, ACTION_CALMER }, { "rougher", 1, ACTION_ROUGHER },
		{ "pause", 1, ACTION_PAUSE }, { "reset", 1, ACTION_RESET },
		{ "snapshot", 1, ACTION_SNAPSHOT },
		{ "none", 0, ACTION_NONE }, { "", 0, ACTION_NONE }, { "height", 0, ACTION_NONE },
		{ "height-upp", 0, ACTION_NONE }, { "pause ", 0, ACTION_NONE }, { "quit", 0, ACTION_NONE },
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		enum action a = ACTION_NONE;
		errno = 0;
		int rc = actions_parse(cases[i].s, &a);
		CHECKF(cases[i].ok ? rc == 0 && a == cases[i].a : rc == -1 && errno == EINVAL,
		       "'%s': rc %d a %d", cases[i].s, rc, (int)a);
	}
	CHECK(actions_parse(NULL, &(enum action){ 0 }) == -1);
	CHECK(!strcmp(actions_name(ACTION_COUNT), "?"));
	CHECK(!strcmp(actions_name((enum action)-1), "?"));
}

TEST(actions_list_truncates_safely)
{
	char buf[200], small[12];
	memset(small, 'x', sizeof(small));
	actions_list(buf, sizeof(buf), ", ");
	CHECK(!strncmp(buf, "height-up, height-down, nearer", 30));
	CHECK(strstr(buf, "reset") != NULL);
	actions_list(small, 10, " ");
	CHECK(!strcmp(small, "height-up"));
	CHECK(small[10] == 'x' && small[11] == 'x');
}

TEST(actions_repeat_policy)
{
	CHECK(actions_repeats(ACTION_HEIGHT_UP) && actions_repeats(ACTION_ROUGHER));
	CHECK(!actions_repeats(ACTION_PAUSE) && !actions_repeats(ACTION_RESET));
	CHECK(!actions_repeats(ACTION_QUIT) && !actions_repeats(ACTION_NONE));
}

TEST(actions_queue_fifo_and_overflow)
{
	struct actions_queue q;
	actions_queue_init(&q);
	CHECK(actions_queue_pop(&q) == ACTION_NONE);
	/* Wrap the ring a few times with an odd stride. */
	for (int round = 0; round < 7; round++) {
		for (int i = 0; i < 23; i++)
			CHECK(actions_queue_push(&q, (enum action)(1 + (round + i) % 10)) == 0);
		for (int i = 0; i < 23; i++)
			CHECK(actions_queue_pop(&q) == (enum action)(1 + (round + i) % 10));
	}
	for (int i = 0; i < ACTIONS_QUEUE_CAP; i++)
		CHECK(actions_queue_push(&q, ACTION_NEARER) == 0);
	CHECK(actions_queue_push(&q, ACTION_RESET) == -1);
	CHECK(q.dropped == 1);
	for (int i = 0; i < ACTIONS_QUEUE_CAP; i++)
		CHECK(actions_queue_pop(&q) == ACTION_NEARER);
	CHECK(actions_queue_pop(&q) == ACTION_NONE);
}

TEST(buttons_spec_good)
{
	static const struct {
		const char *arg;
		enum action a;
		const char *line;
		int offset, low;
		enum buttons_bias bias;
	} cases[] = {
		{ "height-up=17", ACTION_HEIGHT_UP, "17", 17, 1, BUTTONS_BIAS_PULL_UP },
		{ "pause=0", ACTION_PAUSE, "0", 0, 1, BUTTONS_BIAS_PULL_UP },
		{ "reset=GPIO5", ACTION_RESET, "GPIO5", -1, 1, BUTTONS_BIAS_PULL_UP },
		{ "nearer=4,active-high", ACTION_NEARER, "4", 4, 0, BUTTONS_BIAS_PULL_DOWN },
		{ "farther=4,active-low", ACTION_FARTHER, "4", 4, 1, BUTTONS_BIAS_PULL_UP },
		{ "wider=btn-a,active-high,no-pull", ACTION_WIDER, "btn-a", -1, 0, BUTTONS_BIAS_DISABLE },
		{ "narrower=9,pull-down", ACTION_NARROWER, "9", 9, 1, BUTTONS_BIAS_PULL_DOWN },
		{ "calmer=9,pull-up,active-high", ACTION_CALMER, "9", 9, 0, BUTTONS_BIAS_PULL_UP },
		{ "ROUGHER=65535", ACTION_ROUGHER, "65535", 65535, 1, BUTTONS_BIAS_PULL_UP },
		{ "reset=a=b", ACTION_RESET, "a=b", -1, 1, BUTTONS_BIAS_PULL_UP },
		{ "pause=1,active-low,active-low", ACTION_PAUSE, "1", 1, 1, BUTTONS_BIAS_PULL_UP },
		{ "pause=a123456789012345678901234567890", ACTION_PAUSE,
		  "a123456789012345678901234567890", -1, 1, BUTTONS_BIAS_PULL_UP },
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		struct buttons_spec s;
		char err[128] = "";
		memset(&s, 0xa5, sizeof(s));
		int rc = buttons_parse_spec(cases[i].arg, &s, err, sizeof(err));
		CHECKF(rc == 0, "'%s': %s", cases[i].arg, err);
		if (rc)
			continue;
		CHECKF(s.action == cases[i].a, "'%s' action %d", cases[i].arg, (int)s.action);
		CHECKF(!strcmp(s.line, cases[i].line), "'%s' line '%s'", cases[i].arg, s.line);
		CHECKF(s.offset == cases[i].offset, "'%s' offset %d", cases[i].arg, s.offset);
		CHECKF(s.active_low == cases[i].low, "'%s' low %d", cases[i].arg, s.active_low);
		CHECKF(s.bias == cases[i].bias, "'%s' bias %d", cases[i].arg, (int)s.bias);
	}
}

TEST(buttons_spec_bad)
{
	static const struct { const char *arg, *msg; } cases[] = {
		{ "", "expected ACTION=LINE" },
		{ "height-up", "expected ACTION=LINE" },
		{ "=17", "unknown action" },
		{ "up=17", "unknown action (one of: height-up height-down" },
		{ "none=17", "unknown action" },
		{ "height-up=", "missing LINE" },
		{ "height-up=,active-low", "missing LINE" },
		{ "height-up=65536", "out of range" },
		{ "height-up=99999999999999999999", "out of range" },
		{ "pause=a1234567890123456789012345678901", "too long" },
		{ "pause=4,", "unknown option ''" },
		{ "pause=4,active", "unknown option 'active'" },
		{ "pause=4,ACTIVE-LOW", "unknown option" },
		{ "pause=4,active-low,active-high", "both active-low and active-high" },
		{ "pause=4,pull-up,no-pull", "conflicting pull" },
		{ "pause=4,this-option-is-much-longer-than-the-buffer", "unknown option ''" },
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		struct buttons_spec s, before;
		char err[160];
		memset(&s, 0x5a, sizeof(s));
		before = s;
		memset(err, 0, sizeof(err));
		errno = 0;
		int rc = buttons_parse_spec(cases[i].arg, &s, err, sizeof(err));
		CHECKF(rc == -1 && errno == EINVAL, "'%s' rc %d", cases[i].arg, rc);
		CHECKF(strstr(err, cases[i].msg) != NULL, "'%s': message '%s', want '%s'",
		       cases[i].arg, err, cases[i].msg);
		CHECKF(!memcmp(&s, &before, sizeof(s)), "'%s' wrote the output", cases[i].arg);
	}
	/* A NULL or tiny error buffer is fine. */
	struct buttons_spec s;
	char tiny[4] = "xyz";
	CHECK(buttons_parse_spec(NULL, &s, NULL, 0) == -1);
	CHECK(buttons_parse_spec("x", &s, tiny, 3) == -1 && strlen(tiny) == 2);
}

/* A scripted wire: at time t_ms (relative to T0) the level becomes level. */
struct edge {
	double t_ms;
	int level;
};

/* Far from zero so nothing relies on time starting at 0. */
#define T0 (123456789LL * 1000)

static int64_t at_ms(double ms)
{
	return T0 + (int64_t)(ms * 1e6);
}

/* Feeds edges to button 0, ticking every tick_ms in between (0: only at
 * the end), until end_ms; records when each event came out. */
static int run_script(struct buttons *bs, const struct edge *e, size_t n, double tick_ms,
		      double end_ms, double *times, enum action *acts, int max)
{
	struct actions_queue q;
	int got = 0;
	size_t k = 0;
	double t = 0;

	actions_queue_init(&q);
	for (;;) {
		double next_tick = tick_ms > 0 ? t + tick_ms : end_ms;
		double next = k < n && e[k].t_ms < next_tick ? e[k].t_ms : next_tick;
		if (next > end_ms)
			next = end_ms;
		t = next;
		if (k < n && e[k].t_ms == t)
			buttons_input(bs, 0, e[k++].level, at_ms(t), &q);
		else
			buttons_tick(bs, at_ms(t), &q);
		for (enum action a; (a = actions_queue_pop(&q)) != ACTION_NONE;) {
			if (got < max) {
				times[got] = t;
				acts[got] = a;
			}
			got++;
		}
		if (t >= end_ms && k >= n)
			break;
	}
	return got;
}

static void setup(struct buttons *bs, enum action a, int active_low, int64_t debounce,
		  int64_t delay, int64_t interval)
{
	struct buttons_timing t = { debounce, delay, interval };
	buttons_init(bs, &t);
	REQUIRE(buttons_add(bs, a, active_low, active_low ? 1 : 0, at_ms(0)) == 0);
}

TEST(buttons_bouncing_press_counts_once)
{
	/* Active-low, button to ground: pressing pulls the line to 0 and the
	 * contact chatters for 3 ms; release chatters too. */
	static const struct edge e[] = {
		{ 5, 0 }, { 5.2, 1 }, { 5.9, 0 }, { 6.5, 1 }, { 7.1, 0 }, { 8, 0 },
		{ 60, 1 }, { 60.4, 0 }, { 61, 1 }, { 61.3, 0 }, { 62, 1 },
	};
	static const double ticks[] = { 0, 0.25, 1, 3, 16.7 };
	for (size_t i = 0; i < ARRAY_LEN(ticks); i++) {
		struct buttons bs;
		double times[8];
		enum action acts[8];
		setup(&bs, ACTION_PAUSE, 1, 10 * MS, 400 * MS, 100 * MS);
		int n = run_script(&bs, e, ARRAY_LEN(e), ticks[i], 1000, times, acts, 8);
		CHECKF(n == 1, "tick %g: %d events", ticks[i], n);
		CHECK(acts[0] == ACTION_PAUSE);
		/* Recognised 10 ms after the last bounce, as soon as a tick or
		 * edge lets it be seen. */
		if (ticks[i] > 0)
			CHECKF(times[0] >= 17.1 && times[0] < 17.1 + ticks[i] + 1e-9,
			       "tick %g: at %g ms", ticks[i], times[0]);
		CHECK(!buttons_pressed(&bs, 0));
	}
}

TEST(buttons_glitches_ignored)
{
	/* Pulses shorter than the debounce time, in both directions. */
	static const struct edge e[] = {
		{ 10, 0 }, { 19.9, 1 }, { 30, 0 }, { 30.001, 1 }, { 50, 0 }, { 52, 1 },
	};
	struct buttons bs;
	double times[4];
	enum action acts[4];
	setup(&bs, ACTION_HEIGHT_UP, 1, 10 * MS, 400 * MS, 100 * MS);
	CHECK(run_script(&bs, e, ARRAY_LEN(e), 1, 500, times, acts, 4) == 0);
	/* Exactly the debounce time counts. */
	static const struct edge e2[] = { { 10, 0 }, { 20, 1 } };
	setup(&bs, ACTION_HEIGHT_UP, 1, 10 * MS, 400 * MS, 100 * MS);
	CHECK(run_script(&bs, e2, ARRAY_LEN(e2), 0, 500, times, acts, 4) == 1);
	/* A release glitch while held neither re-fires nor stops repeat. */
	static const struct edge e3[] = { { 0, 0 }, { 200, 1 }, { 201, 0 }, { 1000, 1 } };
	setup(&bs, ACTION_NEARER, 1, 10 * MS, 400 * MS, 100 * MS);
	int n = run_script(&bs, e3, ARRAY_LEN(e3), 1, 1500, times, acts, 4);
	/* Press at 10; repeats at 410..910 (6); the release settles at 1010,
	 * the time of the next repeat, and wins the tie. */
	CHECKF(n == 1 + 6, "%d events", n);
}

TEST(buttons_hold_repeats_at_delay_and_rate)
{
	static const struct {
		int64_t debounce, delay, interval;
		double tick;
	} cases[] = {
		{ 10 * MS, 400 * MS, 100 * MS, 1 },
		{ 10 * MS, 400 * MS, 100 * MS, 16.7 },
		{ 10 * MS, 400 * MS, 100 * MS, 0.5 },
		{ 0, 250 * MS, 33 * MS, 1 },
		{ 25 * MS, 0, 50 * MS, 7 },
		{ 5 * MS, 300 * MS, 0, 1 },	/* repeat off */
	};
	for (size_t c = 0; c < ARRAY_LEN(cases); c++) {
		const double press = 100, release = 2100;
		const struct edge e[] = { { press, 0 }, { release, 1 } };
		double times[64];
		enum action acts[64];
		struct buttons bs;
		double db = (double)cases[c].debounce / 1e6, dl = (double)cases[c].delay / 1e6,
		       iv = (double)cases[c].interval / 1e6;
		setup(&bs, ACTION_WIDER, 1, cases[c].debounce, cases[c].delay, cases[c].interval);
		int n = run_script(&bs, e, ARRAY_LEN(e), cases[c].tick, 4000, times, acts, 64);
		/* Expected: the press at press+db, then repeats on the grid
		 * press+db+dl+k*iv before the release is recognised. */
		int want = 1;
		if (iv > 0)
			for (double t = press + db + dl; t < release + db - 1e-9; t += iv)
				want++;
		CHECKF(n == want, "case %zu: %d events, want %d", c, n, want);
		for (int i = 0; i < n && i < 64; i++) {
			double ideal = press + db + (i ? dl + (i - 1) * iv : 0);
			CHECKF(acts[i] == ACTION_WIDER, "case %zu ev %d", c, i);
			/* Each one no earlier than its grid time and within one
			 * tick of it: the grid doesn't drift with late ticks. */
			CHECKF(times[i] >= ideal - 1e-6 && times[i] <= ideal + cases[c].tick + 1e-6,
			       "case %zu ev %d at %g, ideal %g", c, i, times[i], ideal);
		}
	}
}

TEST(buttons_release_stops_repeat_and_deadlines)
{
	struct buttons bs;
	struct actions_queue q;
	actions_queue_init(&q);
	setup(&bs, ACTION_FARTHER, 1, 10 * MS, 400 * MS, 100 * MS);
	CHECK(buttons_next_deadline(&bs) == BUTTONS_NO_DEADLINE);
	buttons_input(&bs, 0, 0, at_ms(0), &q);
	CHECK(buttons_next_deadline(&bs) == at_ms(10));
	buttons_tick(&bs, at_ms(9.999), &q);
	CHECK(q.count == 0);
	buttons_tick(&bs, at_ms(10), &q);
	CHECK(q.count == 1);
	CHECK(buttons_pressed(&bs, 0));
	CHECK(buttons_next_deadline(&bs) == at_ms(410));
	buttons_tick(&bs, at_ms(410), &q);
	CHECK(q.count == 2);
	CHECK(buttons_next_deadline(&bs) == at_ms(510));
	buttons_input(&bs, 0, 1, at_ms(450), &q);
	/* The pending release is the earlier deadline. */
	CHECK(buttons_next_deadline(&bs) == at_ms(460));
	buttons_tick(&bs, at_ms(460), &q);
	CHECK(!buttons_pressed(&bs, 0));
	CHECK(buttons_next_deadline(&bs) == BUTTONS_NO_DEADLINE);
	buttons_tick(&bs, at_ms(5000), &q);
	CHECK(q.count == 2);
}

TEST(buttons_stall_catches_up_a_few)
{
	struct buttons bs;
	struct actions_queue q;
	actions_queue_init(&q);
	setup(&bs, ACTION_ROUGHER, 1, 10 * MS, 400 * MS, 100 * MS);
	buttons_input(&bs, 0, 0, at_ms(0), &q);
	buttons_tick(&bs, at_ms(10), &q);
	CHECK(q.count == 1);
	/* An hour-long stall: a few repeats, not 36000, and the grid holds. */
	buttons_tick(&bs, at_ms(3600e3 + 15), &q);
	CHECK(q.count == 1 + BUTTONS_CATCHUP_MAX);
	CHECK(buttons_next_deadline(&bs) == at_ms(3600e3 + 110));
}

TEST(buttons_polarity)
{
	static const struct { int low, idle, pressed; } cases[] = { { 1, 1, 0 }, { 0, 0, 1 } };
	for (size_t c = 0; c < ARRAY_LEN(cases); c++) {
		struct buttons bs;
		struct actions_queue q;
		actions_queue_init(&q);
		setup(&bs, ACTION_CALMER, cases[c].low, 10 * MS, 400 * MS, 100 * MS);
		/* The idle level is no press however long it lasts. */
		buttons_input(&bs, 0, cases[c].idle, at_ms(1), &q);
		buttons_tick(&bs, at_ms(100), &q);
		CHECKF(q.count == 0, "active-%s idle fired", cases[c].low ? "low" : "high");
		buttons_input(&bs, 0, cases[c].pressed, at_ms(100), &q);
		buttons_tick(&bs, at_ms(120), &q);
		CHECKF(q.count == 1 && buttons_pressed(&bs, 0), "active-%s press",
		       cases[c].low ? "low" : "high");
		buttons_input(&bs, 0, cases[c].idle, at_ms(150), &q);
		buttons_tick(&bs, at_ms(200), &q);
		CHECK(!buttons_pressed(&bs, 0));
		CHECK(q.count == 1);
	}
}

TEST(buttons_pause_reset_do_not_repeat)
{
	static const enum action once[] = { ACTION_PAUSE, ACTION_RESET, ACTION_SNAPSHOT,
					    ACTION_QUIT };
	for (size_t c = 0; c < ARRAY_LEN(once); c++) {
		struct buttons bs;
		struct actions_queue q;
		actions_queue_init(&q);
		setup(&bs, once[c], 1, 10 * MS, 400 * MS, 100 * MS);
		buttons_input(&bs, 0, 0, at_ms(0), &q);
		for (double t = 1; t < 3000; t += 13)
			buttons_tick(&bs, at_ms(t), &q);
		CHECKF(q.count == 1, "%s: %u events", actions_name(once[c]), q.count);
		CHECK(buttons_next_deadline(&bs) == BUTTONS_NO_DEADLINE);
	}
}

TEST(buttons_held_at_start_and_several_buttons)
{
	struct buttons bs;
	struct actions_queue q;
	actions_queue_init(&q);
	buttons_init(&bs, NULL);
	CHECK(bs.timing.debounce_ns == 10 * MS && bs.timing.repeat_interval_ns == 100 * MS);
	/* Button 0 already held (low) when added: silent until pressed again. */
	CHECK(buttons_add(&bs, ACTION_HEIGHT_UP, 1, 0, at_ms(0)) == 0);
	CHECK(buttons_add(&bs, ACTION_HEIGHT_DOWN, 0, 0, at_ms(0)) == 1);
	buttons_tick(&bs, at_ms(1000), &q);
	CHECK(q.count == 0);
	buttons_input(&bs, 0, 1, at_ms(1000), &q);
	buttons_input(&bs, 1, 1, at_ms(1005), &q);
	buttons_input(&bs, 0, 0, at_ms(1020), &q);
	CHECK(buttons_next_deadline(&bs) == at_ms(1015));
	buttons_tick(&bs, at_ms(1031), &q);
	CHECK(actions_queue_pop(&q) == ACTION_HEIGHT_UP);
	CHECK(actions_queue_pop(&q) == ACTION_HEIGHT_DOWN);
	CHECK(actions_queue_pop(&q) == ACTION_NONE);
	/* Out-of-range index and old timestamps are harmless. */
	buttons_input(&bs, 7, 0, at_ms(0), &q);
	buttons_input(&bs, 1, 0, at_ms(0), &q);	/* taken as at 1031 */
	CHECK(buttons_next_deadline(&bs) == at_ms(1041));
	buttons_release(&bs, 0, at_ms(1032));
	CHECK(!buttons_pressed(&bs, 0));
	CHECK(!buttons_pressed(&bs, 99));
	for (int i = 2; i < BUTTONS_MAX; i++)
		CHECK(buttons_add(&bs, ACTION_RESET, 1, 1, at_ms(2000)) == i);
	errno = 0;
	CHECK(buttons_add(&bs, ACTION_RESET, 1, 1, at_ms(2000)) == -1 && errno == ENOSPC);
}

TEST(buttons_timeout_ms_rounds_up)
{
	CHECK(buttons_timeout_ms(BUTTONS_NO_DEADLINE, 0) == -1);
	CHECK(buttons_timeout_ms(100, 100) == 0);
	CHECK(buttons_timeout_ms(99, 100) == 0);
	CHECK(buttons_timeout_ms(101, 100) == 1);
	CHECK(buttons_timeout_ms(100 + MS, 100) == 1);
	CHECK(buttons_timeout_ms(101 + MS, 100) == 2);
	CHECK(buttons_timeout_ms(INT64_MAX - 1, 0) == 2147483647);
}

TEST(buttons_late_tick_keeps_repeats_before_release)
{
	struct buttons bs;
	struct actions_queue q;
	actions_queue_init(&q);
	setup(&bs, ACTION_HEIGHT_DOWN, 1, 10 * MS, 400 * MS, 100 * MS);
	buttons_input(&bs, 0, 0, at_ms(0), &q);
	buttons_tick(&bs, at_ms(10), &q);
	buttons_input(&bs, 0, 1, at_ms(405), &q);
	CHECK(q.count == 1);
	/* The release settled at 415, after the repeat due at 410. */
	buttons_tick(&bs, at_ms(1000), &q);
	CHECK(q.count == 2);
	CHECK(!buttons_pressed(&bs, 0));
}

/* What buttons_gpiod reports without GPIO hardware; the qemu board's
 * gpio-sim selftest covers real lines (busy, out of range, removal). */
TEST(buttons_gpiod_open_faults_without_hardware)
{
	static const struct { const char *chip, *spec; int err; const char *msg; } cases[] = {
		{ "reflect-no-such-chip", "pause=1", ENOENT, "reflect-no-such-chip: no such GPIO chip" },
		{ "/dev/reflect-no-such-chip", "pause=1", ENOENT, "no such GPIO chip" },
		{ "/dev/null", "pause=1", ENOTTY, "/dev/null: not a GPIO chip" },
		{ NULL, "pause=reflect-no-such-line", ENOENT,
		  "no GPIO line named 'reflect-no-such-line' on any chip" },
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		struct buttons_spec s;
		char err[200] = "";
		REQUIRE(buttons_parse_spec(cases[i].spec, &s, NULL, 0) == 0);
		errno = 0;
		struct buttons_gpiod *bg = buttons_gpiod_open(cases[i].chip, &s, 1, NULL, 0, err,
							      sizeof(err));
		CHECKF(!bg && errno == cases[i].err, "%s %s: errno %d", cases[i].chip,
		       cases[i].spec, errno);
		CHECKF(strstr(err, cases[i].msg) != NULL, "message '%s'", err);
		buttons_gpiod_close(bg);
	}
}

TEST(buttons_gpiod_empty_set_and_null)
{
	struct pollfd fds[2] = { { .fd = 99 }, { .fd = 98 } };
	struct actions_queue q;
	struct buttons_spec many[BUTTONS_MAX + 1];
	char err[100];

	actions_queue_init(&q);
	struct buttons_gpiod *bg = buttons_gpiod_open("reflect-no-such-chip", NULL, 0, NULL, 0,
						      err, sizeof(err));
	REQUIRE(bg != NULL);
	CHECK(buttons_gpiod_fds(bg, fds, 2) == 0);
	CHECK(fds[0].fd == 99);
	CHECK(buttons_gpiod_handle(bg, fds, 0, 0, &q) == 0);
	buttons_gpiod_tick(bg, 1000, &q);
	CHECK(buttons_gpiod_next_deadline(bg) == BUTTONS_NO_DEADLINE);
	CHECK(buttons_gpiod_alive(bg) == 0);
	buttons_gpiod_close(bg);
	buttons_gpiod_close(NULL);
	CHECK(buttons_gpiod_fds(NULL, fds, 2) == 0);
	CHECK(buttons_gpiod_handle(NULL, fds, 2, 0, &q) == 0);
	CHECK(buttons_gpiod_next_deadline(NULL) == BUTTONS_NO_DEADLINE);
	memset(many, 0, sizeof(many));
	errno = 0;
	CHECK(!buttons_gpiod_open(NULL, many, BUTTONS_MAX + 1, NULL, 0, err, sizeof(err)));
	CHECK(errno == ENOSPC && strstr(err, "at most") != NULL);
	CHECK(q.count == 0);
}
