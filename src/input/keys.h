/*
 * keys.h - the viewer's actions from a keyboard: the terminal, or evdev.
 *
 * Key map (both paths; letters in either case):
 *
 *   height-up    Up,    w, k          height-down  Down,      s, j
 *   wider        Left,  a, h          narrower     Right,     d, l
 *   nearer       PgUp,  +, =          farther      PgDn,      -, _
 *   calmer       [                    rougher      ]
 *   pause        Space, p             reset        r
 *   snapshot     c, Print Screen      quit         q
 *
 * Left/Right change the field of view (the picture widens or narrows
 * sideways, as the arrows suggest); +/- move the eye nearer to or farther
 * from the shore, like zooming.  evdev adds the keypad +/-, and the codes a
 * gpio-keys board's device tree is likely to use: KEY_ZOOMIN/ZOOMOUT =
 * nearer/farther, KEY_VOLUMEUP/VOLUMEDOWN = rougher/calmer, KEY_ENTER,
 * KEY_SELECT, KEY_OK, KEY_PAUSE, KEY_PLAYPAUSE = pause, KEY_HOME,
 * KEY_RESTART = reset, KEY_CAMERA = snapshot (Print Screen is KEY_SYSRQ,
 * which only evdev sees), and BTN_0..BTN_9 in the order of enum action
 * (BTN_0 height-up, BTN_1 height-down, BTN_2 nearer, BTN_3 farther, BTN_4
 * wider, BTN_5 narrower, BTN_6 calmer, BTN_7 rougher, BTN_8 pause, BTN_9
 * reset).  KEY_POWER is deliberately not mapped.
 *
 * Repeat while held.  A terminal only sends bytes, no releases: each byte
 * sequence is one action and holding a key repeats at the terminal's rate
 * (the console's typematic settings).  evdev reports presses and releases:
 * the kernel's own autorepeat (value 2) is ignored and repeat comes from
 * buttons.c with the same delay and rate as GPIO buttons, so a gpio-keys
 * board and GPIO buttons behave alike; pause, reset, snapshot and quit
 * never repeat.
 *
 * Do not read the same keyboard both ways: on the framebuffer console the
 * terminal path sees the keyboard already, and each press would count
 * twice.  evdev is for gpio-keys boards and runs without a terminal.
 *
 * keys_tty.c reads the terminal, keys_evdev.c the input devices.
 */
#ifndef KEYS_H
#define KEYS_H

#include <stddef.h>
#include <stdint.h>

#include "input/actions.h"
#include "input/buttons.h"

/* ---- Terminal bytes to actions (pure) ---- */

/* Decodes a byte stream: plain keys, CSI (ESC [ ... final) and SS3 (ESC O
 * x) sequences, which may be split across reads.  Unknown keys and
 * sequences are skipped whole.  Zero-initialised or keys_parser_init(). */
struct keys_parser {
	int state;
	int param;		/* first CSI parameter */
	int param_done;		/* a ';' ended the first parameter */
	int nbytes;		/* bytes since ESC [, to give up on junk */
};

void keys_parser_init(struct keys_parser *p);
void keys_parser_feed(struct keys_parser *p, const unsigned char *buf, size_t n,
		      struct actions_queue *q);

/* ---- The terminal ---- */

struct keys_tty;

/*
 * Opens path (NULL: "/dev/tty", the controlling terminal) and puts it in
 * raw mode: no echo, no line buffering, but Ctrl-C and Ctrl-\ still send
 * SIGINT/SIGQUIT, so main's handler can restore the terminal and exit;
 * Ctrl-Z is off (stopped, reflect would leave the terminal raw).
 * Returns NULL with errno: ENXIO no controlling terminal (started by a
 * service), ENOTTY not a terminal, EPERM not the foreground process group
 * (started with &: it would be stopped by SIGTTIN/SIGTTOU), EBUSY another
 * keys_tty is open.  In every case reflect should carry on without the
 * keyboard (a warning if the user asked for it).
 */
struct keys_tty *keys_tty_open(const char *path);
/* As keys_tty_open() on an fd the keys_tty then owns; a non-terminal
 * (a pipe, for tests) is read as is, without raw mode. */
struct keys_tty *keys_tty_adopt(int fd);
int keys_tty_fd(const struct keys_tty *kt);
/* Reads what is pending (revents from poll(); POLLIN reads) and queues the
 * actions.  Returns 0, or -1 with errno EIO when the terminal hung up or
 * reached end of file: stop polling it (set its pollfd to -1; the fd stays
 * open until keys_tty_close()), carry on. */
int keys_tty_handle(struct keys_tty *kt, short revents, struct actions_queue *q);
/* Restores the terminal mode and closes; NULL is fine. */
void keys_tty_close(struct keys_tty *kt);
/* Async-signal-safe: puts back the terminal mode saved by the open
 * keys_tty, if any (call from SIGTERM/SIGINT handlers and on fatal paths;
 * closing afterwards is still fine). */
void keys_tty_restore_signal_safe(void);

/* ---- evdev: /dev/input/eventN ---- */

/* The action for a Linux input key code (KEY_*, BTN_*), or ACTION_NONE. */
enum action keys_evdev_action(unsigned code);

struct keys_evdev;

/*
 * Opens an input device, non-blocking.  t gives the repeat delay and rate
 * (NULL: the defaults); debounce is not applied (keyboards and gpio-keys
 * debounce already).  grab: take the device for reflect alone (EVIOCGRAB),
 * so the console does not also receive the keys; then Ctrl-C on that
 * keyboard no longer reaches the terminal, q is the way out.  Returns NULL
 * with errno: ENOENT, EACCES (needs the input group), ENOTTY not an input
 * device, EBUSY grabbed by another process.
 */
struct keys_evdev *keys_evdev_open(const char *path, const struct buttons_timing *t,
				   int grab);
/* The same on an fd the keys_evdev then owns, without the device checks
 * (tests feed a pipe with struct input_event records). */
struct keys_evdev *keys_evdev_adopt(int fd, const struct buttons_timing *t);
/* 1 if the device at path has at least one mapped key, 0 if not, -1 with
 * errno if it cannot be opened or asked (ENOTTY: not an input device): to
 * pick devices among /dev/input/event*. */
int keys_evdev_probe(const char *path);
int keys_evdev_fd(const struct keys_evdev *ke);
/* Reads pending events (bounded per call).  Returns 0, or -1 with errno
 * ENODEV once when the device went away (unplugged, driver unbound): warn,
 * carry on; held keys are released first.  The fd is closed then and
 * keys_evdev_fd() returns -1: refresh the pollfd from it (a stale entry
 * makes poll() return at once forever). */
int keys_evdev_handle(struct keys_evdev *ke, short revents, int64_t now,
		      struct actions_queue *q);
/* Emits repeats due by now, after keys_evdev_handle(). */
void keys_evdev_tick(struct keys_evdev *ke, int64_t now, struct actions_queue *q);
int64_t keys_evdev_next_deadline(const struct keys_evdev *ke);
void keys_evdev_close(struct keys_evdev *ke);

#endif
