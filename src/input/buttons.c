/* buttons.c - --button specs, debounce and auto-repeat (pure logic). */
#include "input/buttons.h"
#include "base/err.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MS 1000000LL

/* Copies the [s, end) token into buf, NUL-terminated; -1 if it won't fit. */
static int token(char *buf, size_t size, const char *s, const char *end)
{
	size_t n = (size_t)(end - s);

	if (n >= size)
		return -1;
	memcpy(buf, s, n);
	buf[n] = '\0';
	return 0;
}

int buttons_parse_spec(const char *arg, struct buttons_spec *out,
		       char *err, size_t errlen)
{
	struct buttons_spec spec = { .offset = -1, .active_low = 1 };
	char word[32], names[160];
	const char *eq, *line, *line_end, *p;
	int polarity_seen = 0, bias_seen = 0;

	if (!arg || !(eq = strchr(arg, '='))) {
		err_set(err, errlen, "expected ACTION=LINE[,active-low|active-high]");
		goto invalid;
	}
	if (token(word, sizeof(word), arg, eq) || actions_parse(word, &spec.action)) {
		err_set(err, errlen, "unknown action (one of: %s)",
			actions_list(names, sizeof(names), " "));
		goto invalid;
	}
	line = eq + 1;
	line_end = strchr(line, ',');
	if (!line_end)
		line_end = line + strlen(line);
	if (line == line_end) {
		err_set(err, errlen, "missing LINE after '=' (a line offset or name)");
		goto invalid;
	}
	if (token(spec.line, sizeof(spec.line), line, line_end)) {
		err_set(err, errlen, "line name too long (at most %d characters)", BUTTONS_LINE_MAX - 1);
		goto invalid;
	}
	if (strspn(spec.line, "0123456789") == strlen(spec.line)) {
		char *end;
		long v;

		errno = 0;
		v = strtol(spec.line, &end, 10);
		if (errno || v > 65535) {
			err_set(err, errlen, "line offset %s out of range", spec.line);
			goto invalid;
		}
		spec.offset = (int)v;
	}

	for (p = line_end; *p == ','; p = line_end) {
		p++;
		line_end = strchr(p, ',');
		if (!line_end)
			line_end = p + strlen(p);
		if (token(word, sizeof(word), p, line_end))
			word[0] = '\0';
		if (!strcmp(word, "active-low") || !strcmp(word, "active-high")) {
			int low = word[7] == 'l';
			if (polarity_seen && spec.active_low != low) {
				err_set(err, errlen, "both active-low and active-high given");
				goto invalid;
			}
			polarity_seen = 1;
			spec.active_low = low;
		} else if (!strcmp(word, "pull-up") || !strcmp(word, "pull-down") ||
			   !strcmp(word, "no-pull")) {
			enum buttons_bias b = word[0] == 'n' ? BUTTONS_BIAS_DISABLE :
					      word[5] == 'u' ? BUTTONS_BIAS_PULL_UP :
							       BUTTONS_BIAS_PULL_DOWN;
			if (bias_seen && spec.bias != b) {
				err_set(err, errlen, "conflicting pull options");
				goto invalid;
			}
			bias_seen = 1;
			spec.bias = b;
		} else {
			err_set(err, errlen, "unknown option '%s' (active-low, active-high, "
				"pull-up, pull-down, no-pull)", word);
			goto invalid;
		}
	}
	if (!bias_seen)
		spec.bias = spec.active_low ? BUTTONS_BIAS_PULL_UP : BUTTONS_BIAS_PULL_DOWN;
	*out = spec;
	return 0;
invalid:
	errno = EINVAL;
	return -1;
}

void buttons_timing_default(struct buttons_timing *t)
{
	t->debounce_ns = BUTTONS_DEBOUNCE_NS_DEFAULT;
	t->repeat_delay_ns = BUTTONS_REPEAT_DELAY_NS_DEFAULT;
	t->repeat_interval_ns = BUTTONS_REPEAT_INTERVAL_NS_DEFAULT;
}

void buttons_init(struct buttons *bs, const struct buttons_timing *t)
{
	memset(bs, 0, sizeof(*bs));
	if (t)
		bs->timing = *t;
	else
		buttons_timing_default(&bs->timing);
	bs->now = INT64_MIN;
}

static int is_pressed(const struct buttons_button *b, int level)
{
	return b->active_low ? !level : level;
}

int buttons_add(struct buttons *bs, enum action action, int active_low,
		int level, int64_t now)
{
	struct buttons_button *b;

	if (bs->n == BUTTONS_MAX) {
		errno = ENOSPC;
		return -1;
	}
	if (now > bs->now)
		bs->now = now;
	b = &bs->b[bs->n];
	b->action = action;
	b->active_low = !!active_low;
	b->raw = b->stable = !!level;
	b->raw_since = bs->now;
	b->next_repeat = BUTTONS_NO_DEADLINE;
	return (int)bs->n++;
}

static void emit(struct actions_queue *q, enum action a)
{
	if (q)
		actions_queue_push(q, a);
}

/* Emits the repeats due on the grid up to and including time limit; a
 * stalled loop gets a few, not all. */
static void repeat_until(const struct buttons_timing *tm, struct buttons_button *b,
			 int64_t limit, struct actions_queue *q)
{
	int64_t due;

	if (b->next_repeat == BUTTONS_NO_DEADLINE || b->next_repeat > limit)
		return;
	due = (limit - b->next_repeat) / tm->repeat_interval_ns + 1;
	for (int64_t k = 0; k < due && k < BUTTONS_CATCHUP_MAX; k++)
		emit(q, b->action);
	b->next_repeat += due * tm->repeat_interval_ns;
}

/* Brings button b up to time t, its wire unchanged since raw_since.  A
 * level that settled at some time before t is applied at that time, so
 * late ticks neither lose repeats due before a release nor add any after;
 * a repeat due at the very time a release settles is not emitted. */
static void settle(const struct buttons_timing *tm, struct buttons_button *b,
		   int64_t t, struct actions_queue *q)
{
	if (b->raw != b->stable && t - b->raw_since >= tm->debounce_ns) {
		int64_t at = b->raw_since + tm->debounce_ns;

		repeat_until(tm, b, at - 1, q);
		b->stable = b->raw;
		b->next_repeat = BUTTONS_NO_DEADLINE;
		if (is_pressed(b, b->stable)) {
			emit(q, b->action);
			if (actions_repeats(b->action) && tm->repeat_interval_ns > 0)
				b->next_repeat = at + tm->repeat_delay_ns;
		}
	}
	repeat_until(tm, b, t, q);
}

static int64_t clamp_time(struct buttons *bs, int64_t t)
{
	if (t < bs->now)
		return bs->now;
	bs->now = t;
	return t;
}

void buttons_input(struct buttons *bs, size_t i, int level, int64_t t,
		   struct actions_queue *q)
{
	struct buttons_button *b;

	if (i >= bs->n)
		return;
	b = &bs->b[i];
	t = clamp_time(bs, t);
	settle(&bs->timing, b, t, q);
	level = !!level;
	if (level != b->raw) {
		b->raw = level;
		b->raw_since = t;
	}
	/* With debounce 0 the new level counts at once. */
	settle(&bs->timing, b, t, q);
}

void buttons_tick(struct buttons *bs, int64_t now, struct actions_queue *q)
{
	now = clamp_time(bs, now);
	for (size_t i = 0; i < bs->n; i++)
		settle(&bs->timing, &bs->b[i], now, q);
}

void buttons_release(struct buttons *bs, size_t i, int64_t t)
{
	struct buttons_button *b;

	if (i >= bs->n)
		return;
	b = &bs->b[i];
	t = clamp_time(bs, t);
	b->raw = b->stable = b->active_low ? 1 : 0;
	b->raw_since = t;
	b->next_repeat = BUTTONS_NO_DEADLINE;
}

int buttons_pressed(const struct buttons *bs, size_t i)
{
	return i < bs->n && is_pressed(&bs->b[i], bs->b[i].stable);
}

int64_t buttons_next_deadline(const struct buttons *bs)
{
	int64_t d = BUTTONS_NO_DEADLINE;

	for (size_t i = 0; i < bs->n; i++) {
		const struct buttons_button *b = &bs->b[i];
		if (b->raw != b->stable && b->raw_since + bs->timing.debounce_ns < d)
			d = b->raw_since + bs->timing.debounce_ns;
		if (b->next_repeat < d)
			d = b->next_repeat;
	}
	return d;
}

int buttons_timeout_ms(int64_t deadline, int64_t now)
{
	int64_t ms;

	if (deadline == BUTTONS_NO_DEADLINE)
		return -1;
	if (deadline <= now)
		return 0;
	ms = (deadline - now) / MS;
	if ((deadline - now) % MS)
		ms++;
	return ms > INT_MAX ? INT_MAX : (int)ms;
}
