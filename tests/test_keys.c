/* test_keys.c - terminal byte sequences and evdev records to actions. */
#define _XOPEN_SOURCE 700	/* posix_openpt and friends, for a test pty */

#include "test.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/filter.h>
#include <linux/input.h>
#include <linux/seccomp.h>
#include <poll.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include "input/keys.h"

#define MS 1000000LL

/* Collects the queue into a string of action indexes, e.g. "1 1 9". */
static void drain(struct actions_queue *q, char *out, size_t size)
{
	size_t len = 0;

	out[0] = '\0';
	for (enum action a; (a = actions_queue_pop(q)) != ACTION_NONE;) {
		const char *name = actions_name(a);
		size_t n = strlen(name);
		if (len + n + 2 >= size)
			break;
		if (len)
			out[len++] = ' ';
		memcpy(out + len, name, n + 1);
		len += n;
	}
}

TEST(keys_tty_sequences)
{
	static const struct { const char *in, *want; } cases[] = {
		{ "\x1b[A", "height-up" }, { "\x1b[B", "height-down" },
		{ "\x1b[C", "narrower" }, { "\x1b[D", "wider" },
		{ "\x1bOA", "height-up" }, { "\x1bOD", "wider" },	/* application mode */
		{ "\x1b[1;5A", "height-up" },				/* Ctrl+Up */
		{ "\x1b[5~", "nearer" }, { "\x1b[6~", "farther" },
		{ "\x1b[5;2~", "nearer" }, { "\x1b[3~", "" },		/* Delete: nothing */
		{ "\x1bOk\x1bOm", "nearer farther" },			/* keypad + - */
		{ "wsadWSAD", "height-up height-down wider narrower height-up height-down wider narrower" },
		{ "kjhl", "height-up height-down wider narrower" },
		{ "+=-_", "nearer nearer farther farther" },
		{ "[]", "calmer rougher" }, { " pPrRqQ", "pause pause pause reset reset quit quit" },
		{ "cC", "snapshot snapshot" },
		{ "xyz019\r\n\t\x7f", "" },
		{ "\x1b[15~\x1b[H", "" },				/* F5, Home */
		{ "\x1bw", "height-up" },				/* Alt+w */
		{ "\x1b\x1b[A", "height-up" },				/* ESC then Up */
		{ "\x1b[A\x1b[B\x1b[A", "height-up height-down height-up" },
		/* Junk CSI longer than any key is skipped to its final byte. */
		{ "\x1b[1;2;3;4;5;6;7;8;9;10;11A w", "pause height-up" },
		{ "\x1b[12\x03w", "height-up" },			/* control byte aborts */
		{ "\x1b[", "" }, { "\x1b", "" },			/* incomplete */
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++) {
		const unsigned char *in = (const unsigned char *)cases[i].in;
		size_t n = strlen(cases[i].in);
		/* Whole, byte by byte, and split at every point: the same. */
		for (size_t split = 0; split <= n + 1; split++) {
			struct keys_parser p;
			struct actions_queue q;
			char got[400];
			keys_parser_init(&p);
			actions_queue_init(&q);
			if (split == n + 1) {
				for (size_t k = 0; k < n; k++)
					keys_parser_feed(&p, in + k, 1, &q);
			} else {
				keys_parser_feed(&p, in, split, &q);
				keys_parser_feed(&p, in + split, n - split, &q);
			}
			drain(&q, got, sizeof(got));
			CHECKF(!strcmp(got, cases[i].want), "case %zu split %zu: '%s', want '%s'",
			       i, split, got, cases[i].want);
		}
	}
}

TEST(keys_tty_pipe_and_eof)
{
	int pfd[2];
	struct actions_queue q;
	char got[100];

	actions_queue_init(&q);
	REQUIRE(pipe(pfd) == 0);
	struct keys_tty *kt = keys_tty_adopt(pfd[0]);
	REQUIRE(kt != NULL);
	CHECK(keys_tty_fd(kt) == pfd[0]);
	/* Nothing to read: not an error, nothing queued. */
	CHECK(keys_tty_handle(kt, POLLIN, &q) == 0 && q.count == 0);
	CHECK(write(pfd[1], "\x1b[", 2) == 2);
	CHECK(keys_tty_handle(kt, POLLIN, &q) == 0 && q.count == 0);
	CHECK(write(pfd[1], "Ar", 2) == 2);
	CHECK(keys_tty_handle(kt, 0, &q) == 0 && q.count == 0);	/* not readable */
	CHECK(keys_tty_handle(kt, POLLIN, &q) == 0);
	drain(&q, got, sizeof(got));
	CHECK(!strcmp(got, "height-up reset"));
	/* A burst larger than one call's reads is left for the next call. */
	char burst[2000];
	memset(burst, 'w', sizeof(burst));
	CHECK(write(pfd[1], burst, sizeof(burst)) == (ssize_t)sizeof(burst));
	CHECK(keys_tty_handle(kt, POLLIN, &q) == 0);
	CHECK(q.count == ACTIONS_QUEUE_CAP && q.dropped > 0);
	actions_queue_init(&q);
	close(pfd[1]);
	errno = 0;
	int rc;
	while ((rc = keys_tty_handle(kt, POLLIN | POLLHUP, &q)) == 0)
		actions_queue_init(&q);
	CHECK(rc == -1 && errno == EIO);
	keys_tty_close(kt);
	keys_tty_close(NULL);
	keys_tty_restore_signal_safe();	/* nothing saved: a no-op */
	CHECK(keys_tty_fd(NULL) == -1);
}

TEST(keys_tty_raw_mode_on_a_pty)
{
	struct termios before, during, after;
	struct actions_queue q;
	char got[100];
	int master, slave;

	master = posix_openpt(O_RDWR | O_NOCTTY);
	REQUIRE(master >= 0);
	REQUIRE(grantpt(master) == 0 && unlockpt(master) == 0);
	slave = open(ptsname(master), O_RDWR | O_NOCTTY);
	REQUIRE(slave >= 0);
	REQUIRE(tcgetattr(slave, &before) == 0);
	CHECK((before.c_lflag & ICANON) && (before.c_lflag & ECHO));

	errno = 0;
	CHECK(keys_tty_open("/dev/null") == NULL && errno == ENOTTY);
	errno = 0;
	CHECK(keys_tty_open("/nonexistent/tty") == NULL && errno == ENOENT);

	int dup_slave = dup(slave);
	struct keys_tty *kt = keys_tty_adopt(dup_slave);
	REQUIRE(kt != NULL);
	REQUIRE(tcgetattr(slave, &during) == 0);
	CHECK(!(during.c_lflag & (ICANON | ECHO)));
	CHECK(during.c_lflag & ISIG);	/* Ctrl-C still a signal */
	CHECK(during.c_cc[VINTR] == before.c_cc[VINTR]);
	CHECK(during.c_cc[VSUSP] == _POSIX_VDISABLE && before.c_cc[VSUSP] != _POSIX_VDISABLE);

	/* Only one terminal in raw mode at a time. */
	errno = 0;
	int other = dup(slave);
	CHECK(keys_tty_adopt(other) == NULL && errno == EBUSY);

	/* Keys typed arrive at once, without Enter, and are not echoed. */
	actions_queue_init(&q);
	CHECK(write(master, "\x1b[Aj ", 5) == 5);
	struct pollfd pf = { .fd = keys_tty_fd(kt), .events = POLLIN };
	CHECK(poll(&pf, 1, 1000) == 1);
	/* the line discipline may pass the bytes on in pieces: read until
	 * the three actions are in, for a second at most */
	for (int tries = 0; tries < 100 && q.count < 3; tries++) {
		if (poll(&pf, 1, 10) == 1)
			CHECK(keys_tty_handle(kt, pf.revents, &q) == 0);
	}
	drain(&q, got, sizeof(got));
	CHECKF(!strcmp(got, "height-up height-down pause"), "got '%s'", got);
	char echo[16];
	int fl = fcntl(master, F_GETFL);
	fcntl(master, F_SETFL, fl | O_NONBLOCK);
	CHECK(read(master, echo, sizeof(echo)) < 0);

	/* The signal-safe restore puts the mode back; close keeps it. */
	keys_tty_restore_signal_safe();
	REQUIRE(tcgetattr(slave, &after) == 0);
	CHECK(after.c_lflag == before.c_lflag);
	keys_tty_close(kt);
	REQUIRE(tcgetattr(slave, &after) == 0);
	CHECK(after.c_lflag == before.c_lflag && after.c_iflag == before.c_iflag);
	CHECK(after.c_cc[VMIN] == before.c_cc[VMIN]);
	CHECK(after.c_cc[VSUSP] == before.c_cc[VSUSP]);
	/* And another one may open now. */
	kt = keys_tty_adopt(dup(slave));
	CHECK(kt != NULL);
	keys_tty_close(kt);
	close(slave);
	close(master);
}

TEST(keys_evdev_map)
{
	static const struct { unsigned code; enum action a; } cases[] = {
		{ KEY_UP, ACTION_HEIGHT_UP }, { KEY_DOWN, ACTION_HEIGHT_DOWN },
		{ KEY_LEFT, ACTION_WIDER }, { KEY_RIGHT, ACTION_NARROWER },
		{ KEY_W, ACTION_HEIGHT_UP }, { KEY_J, ACTION_HEIGHT_DOWN },
		{ KEY_EQUAL, ACTION_NEARER }, { KEY_KPMINUS, ACTION_FARTHER },
		{ KEY_PAGEUP, ACTION_NEARER }, { KEY_ZOOMOUT, ACTION_FARTHER },
		{ KEY_LEFTBRACE, ACTION_CALMER }, { KEY_VOLUMEUP, ACTION_ROUGHER },
		{ KEY_SPACE, ACTION_PAUSE }, { KEY_ENTER, ACTION_PAUSE }, { KEY_R, ACTION_RESET },
		{ KEY_C, ACTION_SNAPSHOT }, { KEY_SYSRQ, ACTION_SNAPSHOT },
		{ KEY_Q, ACTION_QUIT }, { KEY_POWER, ACTION_NONE }, { KEY_ESC, ACTION_NONE },
		{ KEY_X, ACTION_NONE }, { 0, ACTION_NONE }, { 0xffff, ACTION_NONE },
	};
	for (size_t i = 0; i < ARRAY_LEN(cases); i++)
		CHECKF(keys_evdev_action(cases[i].code) == cases[i].a, "code %u", cases[i].code);
	/* BTN_0.. follow enum action's order, for device trees. */
	for (unsigned k = 0; k < 10; k++)
		CHECK(keys_evdev_action(BTN_0 + k) == (enum action)(ACTION_HEIGHT_UP + (int)k));
}

struct evpipe {
	int fd[2];
	struct keys_evdev *ke;
	struct actions_queue q;
	char got[400];
};

static void ev_send(struct evpipe *p, unsigned short type, unsigned short code, int value)
{
	struct input_event ev;
	memset(&ev, 0, sizeof(ev));
	ev.type = type;
	ev.code = code;
	ev.value = value;
	CHECK(write(p->fd[1], &ev, sizeof(ev)) == (ssize_t)sizeof(ev));
}

static void ev_key(struct evpipe *p, unsigned short code, int value)
{
	ev_send(p, EV_KEY, code, value);
	ev_send(p, EV_SYN, SYN_REPORT, 0);
}

/* Handles what is in the pipe at now (ms), then ticks; returns the
 * actions as a string. */
static const char *ev_step(struct evpipe *p, double now_ms)
{
	int64_t now = (int64_t)(now_ms * 1e6);
	CHECK(keys_evdev_handle(p->ke, POLLIN, now, &p->q) == 0);
	keys_evdev_tick(p->ke, now, &p->q);
	drain(&p->q, p->got, sizeof(p->got));
	return p->got;
}

static int ev_open(struct evpipe *p)
{
	struct buttons_timing t = { 10 * MS, 300 * MS, 50 * MS };	/* debounce ignored */
	memset(p, 0, sizeof(*p));
	actions_queue_init(&p->q);
	if (pipe(p->fd))
		return -1;
	p->ke = keys_evdev_adopt(p->fd[0], &t);
	return p->ke ? 0 : -1;
}

static void ev_close(struct evpipe *p)
{
	keys_evdev_close(p->ke);
	close(p->fd[1]);
}

TEST(keys_evdev_press_repeat_release)
{
	struct evpipe p;
	REQUIRE(ev_open(&p) == 0);
	CHECK(!strcmp(ev_step(&p, 1), ""));
	CHECK(keys_evdev_next_deadline(p.ke) == BUTTONS_NO_DEADLINE);
	ev_key(&p, KEY_UP, 1);
	/* No debounce on keys: the press counts at once. */
	CHECK(!strcmp(ev_step(&p, 100), "height-up"));
	CHECK(keys_evdev_next_deadline(p.ke) == 400 * MS);
	/* The kernel's own repeats are ignored... */
	ev_key(&p, KEY_UP, 2);
	ev_key(&p, KEY_UP, 2);
	CHECK(!strcmp(ev_step(&p, 399), ""));
	/* ...ours come at the configured delay, then rate. */
	CHECK(!strcmp(ev_step(&p, 400), "height-up"));
	CHECK(!strcmp(ev_step(&p, 449), ""));
	CHECK(!strcmp(ev_step(&p, 450), "height-up"));
	CHECK(!strcmp(ev_step(&p, 560), "height-up height-up"));
	ev_key(&p, KEY_UP, 0);
	CHECK(!strcmp(ev_step(&p, 561), ""));
	CHECK(!strcmp(ev_step(&p, 5000), ""));
	CHECK(keys_evdev_next_deadline(p.ke) == BUTTONS_NO_DEADLINE);
	/* Pause does not repeat; a gpio-keys BTN_8 is pause too. */
	ev_key(&p, KEY_SPACE, 1);
	CHECK(!strcmp(ev_step(&p, 6000), "pause"));
	CHECK(!strcmp(ev_step(&p, 9000), ""));
	ev_key(&p, KEY_SPACE, 0);
	ev_key(&p, BTN_8, 1);
	ev_key(&p, BTN_8, 0);
	ev_key(&p, KEY_X, 1);	/* unmapped */
	ev_send(&p, EV_MSC, MSC_SCAN, 0x1e);
	CHECK(!strcmp(ev_step(&p, 9001), "pause"));
	ev_close(&p);
}

TEST(keys_evdev_two_keys_one_action)
{
	struct evpipe p;
	REQUIRE(ev_open(&p) == 0);
	/* Up and w both held: releasing one keeps the repeat going. */
	ev_key(&p, KEY_UP, 1);
	CHECK(!strcmp(ev_step(&p, 0), "height-up"));
	ev_key(&p, KEY_W, 1);
	CHECK(!strcmp(ev_step(&p, 100), ""));
	ev_key(&p, KEY_UP, 0);
	CHECK(!strcmp(ev_step(&p, 200), ""));
	CHECK(!strcmp(ev_step(&p, 300), "height-up"));
	ev_key(&p, KEY_W, 0);
	CHECK(!strcmp(ev_step(&p, 301), ""));
	CHECK(!strcmp(ev_step(&p, 1000), ""));
	/* Different actions at once each fire. */
	ev_key(&p, KEY_LEFTBRACE, 1);
	ev_key(&p, KEY_MINUS, 1);
	CHECK(!strcmp(ev_step(&p, 2000), "calmer farther"));
	/* Repeats come in enum action order. */
	CHECK(!strcmp(ev_step(&p, 2300), "farther calmer"));
	ev_close(&p);
}

TEST(keys_evdev_dropped_events_resync)
{
	struct evpipe p;
	REQUIRE(ev_open(&p) == 0);
	ev_key(&p, KEY_RIGHT, 1);
	CHECK(!strcmp(ev_step(&p, 0), "narrower"));
	/* The kernel's buffer overflowed: events until SYN_REPORT are
	 * stale; the state is asked again (a pipe says: all up). */
	ev_send(&p, EV_SYN, SYN_DROPPED, 0);
	ev_send(&p, EV_KEY, KEY_LEFT, 1);
	ev_send(&p, EV_SYN, SYN_REPORT, 0);
	CHECK(!strcmp(ev_step(&p, 10), ""));
	CHECK(!strcmp(ev_step(&p, 2000), ""));	/* released: no repeat */
	ev_key(&p, KEY_LEFT, 1);
	CHECK(!strcmp(ev_step(&p, 2001), "wider"));
	ev_close(&p);
}

TEST(keys_evdev_split_records_and_unplug)
{
	/* The record is 24 bytes on 64-bit kernels, 16 on 32-bit ARM: the
	 * cuts are placed by its size, the records built field by field. */
	const size_t rec = sizeof(struct input_event);
	struct input_event ev;
	unsigned char b[2 * sizeof(struct input_event)];
	struct evpipe p;

	REQUIRE(ev_open(&p) == 0);
	memset(&ev, 0, sizeof(ev));
	ev.type = EV_KEY;
	ev.code = KEY_R;
	ev.value = 1;
	memcpy(b, &ev, rec);
	memset(&ev, 0, sizeof(ev));
	ev.type = EV_SYN;
	ev.code = SYN_REPORT;
	memcpy(b + rec, &ev, rec);
	/* Odd pieces across reads (a pipe may do that; a device never). */
	size_t cuts[] = { 7, rec - 1, rec + 1, 2 * rec };
	size_t at = 0;
	for (size_t i = 0; i < ARRAY_LEN(cuts); i++) {
		CHECK(write(p.fd[1], b + at, cuts[i] - at) == (ssize_t)(cuts[i] - at));
		at = cuts[i];
		ev_step(&p, (double)i);
		CHECKF(!strcmp(p.got, i == 2 ? "reset" : ""), "piece %zu: '%s'",
		       i, p.got);
	}
	/* Held reset: no repeat.  Then the device goes away. */
	CHECK(!strcmp(ev_step(&p, 3000), ""));
	close(p.fd[1]);
	p.fd[1] = -1;
	errno = 0;
	CHECK(keys_evdev_handle(p.ke, POLLIN | POLLHUP, 3001 * MS, &p.q) == -1);
	CHECK(errno == ENODEV);
	CHECK(keys_evdev_fd(p.ke) == -1);
	CHECK(keys_evdev_handle(p.ke, POLLIN, 3002 * MS, &p.q) == 0);
	CHECK(keys_evdev_next_deadline(p.ke) == BUTTONS_NO_DEADLINE);
	keys_evdev_close(p.ke);
}

TEST(keys_evdev_open_faults)
{
	errno = 0;
	CHECK(keys_evdev_open("/nonexistent/event0", NULL, 0) == NULL && errno == ENOENT);
	errno = 0;
	CHECK(keys_evdev_open("/dev/null", NULL, 0) == NULL && errno == ENOTTY);
	errno = 0;
	CHECK(keys_evdev_probe("/dev/null") == -1 && errno == ENOTTY);
	CHECK(keys_evdev_probe("/nonexistent/event0") == -1);
	keys_evdev_close(NULL);
	CHECK(keys_evdev_fd(NULL) == -1);
	CHECK(keys_evdev_next_deadline(NULL) == BUTTONS_NO_DEADLINE);
}

/* A kernel or an emulator (qemu-user) without the ioctl answers ENOSYS:
 * still "not an input device".  The fault is injected in a child whose
 * every ioctl a seccomp filter answers with ENOSYS; where filters cannot
 * be installed (an old kernel, a sandbox), nothing is checked. */
TEST(keys_evdev_enosys_is_not_an_input_device)
{
	struct sock_filter f[] = {
		BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(struct seccomp_data, nr)),
		BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, __NR_ioctl, 0, 1),
		BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | ENOSYS),
		BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
	};
	struct sock_fprog prog = { (unsigned short)ARRAY_LEN(f), f };
	int status = 0, n;
	pid_t pid;

	fflush(NULL);
	pid = fork();
	REQUIRE(pid >= 0);
	if (pid == 0) {
		int bad = 0;

		if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) < 0 ||
		    prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &prog) < 0)
			_exit(77);
		if (ioctl(0, FIONREAD, &n) == 0 || errno != ENOSYS)
			_exit(78);
		errno = 0;
		if (keys_evdev_probe("/dev/null") != -1 || errno != ENOTTY)
			bad |= 1;
		errno = 0;
		if (keys_evdev_open("/dev/null", NULL, 0) != NULL || errno != ENOTTY)
			bad |= 2;
		_exit(bad);
	}
	REQUIRE(waitpid(pid, &status, 0) == pid);
	REQUIRE(WIFEXITED(status));
	CHECKF(WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 77,
	       "child: %d (1: probe, 2: open, 78: filter not applied)",
	       WEXITSTATUS(status));
}
