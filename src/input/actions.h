/*
 * actions.h - what the viewer's inputs can ask for, and a queue of requests.
 *
 * Buttons (buttons.c, buttons_gpiod.c) and keys (keys_tty.c, keys_evdev.c) turn presses into
 * action events; the frame loop drains them from an actions_queue and applies
 * them to the scene.  An auto-repeating hold yields the same action again at
 * each repeat, so every event means "one step".
 */
#ifndef ACTIONS_H
#define ACTIONS_H

#include <stddef.h>

enum action {
	ACTION_NONE = 0,
	ACTION_HEIGHT_UP,	/* "height-up": eye higher above the water */
	ACTION_HEIGHT_DOWN,	/* "height-down" */
	ACTION_NEARER,		/* "nearer": viewpoint closer to the far shore */
	ACTION_FARTHER,		/* "farther" */
	ACTION_WIDER,		/* "wider": larger field of view */
	ACTION_NARROWER,	/* "narrower" */
	ACTION_CALMER,		/* "calmer": smaller waves */
	ACTION_ROUGHER,		/* "rougher" */
	ACTION_PAUSE,		/* "pause": toggles the animation */
	ACTION_RESET,		/* "reset": back to the start-up viewpoint */
	ACTION_SNAPSHOT,	/* "snapshot": the screen as shown, to a PNG */
	ACTION_QUIT,		/* leave reflect: the keyboard's q only */
	ACTION_COUNT
};

/*
 * Parses a button's action ("height-up", ...); also accepts '_' for '-'
 * and any letter case.  Returns 0, or -1 with errno = EINVAL.  There is no
 * quit button: a kiosk's visitors press the buttons, and a lake that one
 * of them ended (exit 0) would not come back, since the service restarts
 * reflect only after a failure.  Quitting is for whoever has the keyboard (q) or
 * the service (SIGTERM).
 */
int actions_parse(const char *name, enum action *out);

/* The command-line name, or "none" / "?" for ACTION_NONE / out of range. */
const char *actions_name(enum action a);

/* Writes every name actions_parse takes, separated by sep, into buf (for
 * usage and error messages); returns buf. */
char *actions_list(char *buf, size_t size, const char *sep);

/* 1 if holding the input should repeat the action: a toggle (pause), a
 * reset, a snapshot or quit must happen once per press. */
int actions_repeats(enum action a);

/*
 * A bounded FIFO of action events.  When full, a push is dropped and
 * counted: a loop that stopped draining should not grow memory, and the
 * newest press of a flood matters less than the order of the first ones.
 */
#define ACTIONS_QUEUE_CAP 64

struct actions_queue {
	enum action ev[ACTIONS_QUEUE_CAP];
	unsigned head, count;
	unsigned long dropped;
};

void actions_queue_init(struct actions_queue *q);
/* Returns 0, or -1 when full (the event is dropped and counted). */
int actions_queue_push(struct actions_queue *q, enum action a);
/* Returns the oldest event, or ACTION_NONE when empty. */
enum action actions_queue_pop(struct actions_queue *q);

#endif
