/* actions.c - action names and the action event queue. */
#include "input/actions.h"

#include <errno.h>
#include <string.h>
#include <strings.h>

static const char *const names[ACTION_COUNT] = {
	[ACTION_NONE] = "none",
	[ACTION_HEIGHT_UP] = "height-up",
	[ACTION_HEIGHT_DOWN] = "height-down",
	[ACTION_NEARER] = "nearer",
	[ACTION_FARTHER] = "farther",
	[ACTION_WIDER] = "wider",
	[ACTION_NARROWER] = "narrower",
	[ACTION_CALMER] = "calmer",
	[ACTION_ROUGHER] = "rougher",
	[ACTION_PAUSE] = "pause",
	[ACTION_RESET] = "reset",
	[ACTION_SNAPSHOT] = "snapshot",
	[ACTION_QUIT] = "quit",
};

/* Compares treating '_' as '-', ignoring case. */
static int same_name(const char *a, const char *b)
{
	for (;; a++, b++) {
		int x = *a == '_' ? '-' : *a, y = *b == '_' ? '-' : *b;
		if (x >= 'A' && x <= 'Z')
			x += 'a' - 'A';
		if (x != y)
			return 0;
		if (!x)
			return 1;
	}
}

/* What a button can do: everything but quit (actions.h). */
static int for_buttons(int i)
{
	return i > ACTION_NONE && i < ACTION_COUNT && i != ACTION_QUIT;
}

int actions_parse(const char *name, enum action *out)
{
	if (name)
		for (int i = ACTION_NONE + 1; i < ACTION_COUNT; i++)
			if (for_buttons(i) && same_name(name, names[i])) {
				*out = (enum action)i;
				return 0;
			}
	errno = EINVAL;
	return -1;
}

const char *actions_name(enum action a)
{
	if ((int)a < 0 || a >= ACTION_COUNT)
		return "?";
	return names[a];
}

char *actions_list(char *buf, size_t size, const char *sep)
{
	size_t len = 0;

	if (!size)
		return buf;
	buf[0] = '\0';
	for (int i = ACTION_NONE + 1; i < ACTION_COUNT; i++) {
		const char *parts[2] = { len ? sep : "", names[i] };

		if (!for_buttons(i))
			continue;
		for (int k = 0; k < 2; k++) {
			size_t n = strlen(parts[k]);
			if (len + n >= size)
				return buf;
			memcpy(buf + len, parts[k], n + 1);
			len += n;
		}
	}
	return buf;
}

int actions_repeats(enum action a)
{
	switch (a) {
	case ACTION_HEIGHT_UP:
	case ACTION_HEIGHT_DOWN:
	case ACTION_NEARER:
	case ACTION_FARTHER:
	case ACTION_WIDER:
	case ACTION_NARROWER:
	case ACTION_CALMER:
	case ACTION_ROUGHER:
		return 1;
	case ACTION_NONE:
	case ACTION_PAUSE:
	case ACTION_RESET:
	case ACTION_SNAPSHOT:
	case ACTION_QUIT:
	case ACTION_COUNT:
		break;
	}
	return 0;
}

void actions_queue_init(struct actions_queue *q)
{
	memset(q, 0, sizeof(*q));
}

int actions_queue_push(struct actions_queue *q, enum action a)
{
	if (q->count == ACTIONS_QUEUE_CAP) {
		q->dropped++;
		return -1;
	}
	q->ev[(q->head + q->count) % ACTIONS_QUEUE_CAP] = a;
	q->count++;
	return 0;
}

enum action actions_queue_pop(struct actions_queue *q)
{
	enum action a;

	if (!q->count)
		return ACTION_NONE;
	a = q->ev[q->head];
	q->head = (q->head + 1) % ACTIONS_QUEUE_CAP;
	q->count--;
	return a;
}
