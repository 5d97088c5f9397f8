/* keys_tty.c - keyboard actions from a terminal: byte sequences (keys.h). */
#include "input/keys.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

/* ---- Terminal bytes ---- */

enum { GROUND, ESCAPE, CSI, CSI_SKIP, SS3 };

/* Longer CSI sequences than this are junk (or a paste), not a key. */
#define CSI_MAX_BYTES 16

static enum action plain_key(unsigned char c)
{
	if (c >= 'A' && c <= 'Z')
		c = (unsigned char)(c - 'A' + 'a');
	switch (c) {
	case 'w': case 'k': return ACTION_HEIGHT_UP;
	case 's': case 'j': return ACTION_HEIGHT_DOWN;
	case 'a': case 'h': return ACTION_WIDER;
	case 'd': case 'l': return ACTION_NARROWER;
	case '+': case '=': return ACTION_NEARER;
	case '-': case '_': return ACTION_FARTHER;
	case '[': return ACTION_CALMER;
	case ']': return ACTION_ROUGHER;
	case ' ': case 'p': return ACTION_PAUSE;
	case 'r': return ACTION_RESET;
	case 'c': return ACTION_SNAPSHOT;
	case 'q': return ACTION_QUIT;
	default: return ACTION_NONE;
	}
}

static enum action cursor_key(unsigned char final)
{
	switch (final) {
	case 'A': return ACTION_HEIGHT_UP;
	case 'B': return ACTION_HEIGHT_DOWN;
	case 'C': return ACTION_NARROWER;
	case 'D': return ACTION_WIDER;
	default: return ACTION_NONE;
	}
}

static enum action csi_key(unsigned char final, int param)
{
	if (final == '~')
		return param == 5 ? ACTION_NEARER : param == 6 ? ACTION_FARTHER : ACTION_NONE;
	return cursor_key(final);
}

static enum action ss3_key(unsigned char c)
{
	/* The keypad in application mode sends ESC O k / ESC O m for +/-. */
	if (c == 'k')
		return ACTION_NEARER;
	if (c == 'm')
		return ACTION_FARTHER;
	return cursor_key(c);
}

static void queue(struct actions_queue *q, enum action a)
{
	if (a != ACTION_NONE)
		actions_queue_push(q, a);
}

void keys_parser_init(struct keys_parser *p)
{
	memset(p, 0, sizeof(*p));
}

void keys_parser_feed(struct keys_parser *p, const unsigned char *buf, size_t n,
		      struct actions_queue *q)
{
	for (size_t i = 0; i < n; i++) {
		unsigned char c = buf[i];

		/* ESC starts a new sequence from any state. */
		if (c == 0x1b) {
			p->state = ESCAPE;
			continue;
		}
		switch (p->state) {
		case ESCAPE:
			if (c == '[') {
				p->state = CSI;
				p->param = 0;
				p->param_done = 0;
				p->nbytes = 0;
			} else if (c == 'O') {
				p->state = SS3;
			} else {
				/* Alt+key arrives as ESC key: take the key. */
				p->state = GROUND;
				queue(q, plain_key(c));
			}
			break;
		case CSI:
		case CSI_SKIP:
			if (c >= 0x40 && c <= 0x7e) {
				if (p->state == CSI)
					queue(q, csi_key(c, p->param));
				p->state = GROUND;
			} else if (c >= 0x20 && c <= 0x3f) {
				if (c >= '0' && c <= '9' && !p->param_done && p->param < 1000)
					p->param = p->param * 10 + (c - '0');
				else if (c == ';')
					p->param_done = 1;
				if (++p->nbytes > CSI_MAX_BYTES)
					p->state = CSI_SKIP;
			} else {
				/* A control byte cuts the sequence short. */
				p->state = GROUND;
				queue(q, plain_key(c));
			}
			break;
		case SS3:
			p->state = GROUND;
			if (c >= 0x40 && c <= 0x7e)
				queue(q, ss3_key(c));
			else
				queue(q, plain_key(c));
			break;
		default:
			queue(q, plain_key(c));
			break;
		}
	}
}

/* ---- The terminal ---- */

struct keys_tty {
	int fd;
	int raw;		/* the mode was changed: restore it on close */
	int old_flags;		/* file status flags before O_NONBLOCK */
	struct keys_parser parser;
};

/* The mode to put back, readable from a signal handler: the fd is
 * published after the termios is complete. */
static struct termios tty_saved;
static volatile sig_atomic_t tty_saved_fd = -1;

void keys_tty_restore_signal_safe(void)
{
	int e = errno;
	int fd = tty_saved_fd;
	sigset_t ttou, old;

	if (fd >= 0) {
		/* From a background process group tcsetattr() would raise
		 * SIGTTOU and stop reflect on its way out; blocked, the mode
		 * is put back regardless. */
		sigemptyset(&ttou);
		sigaddset(&ttou, SIGTTOU);
		pthread_sigmask(SIG_BLOCK, &ttou, &old);
		tcsetattr(fd, TCSANOW, &tty_saved);
		pthread_sigmask(SIG_SETMASK, &old, NULL);
	}
	errno = e;
}

static int make_raw(int fd)
{
	struct termios saved, raw;
	pid_t fg;

	if (tty_saved_fd >= 0) {
		errno = EBUSY;
		return -1;
	}
	/* A background job changing the mode or reading would be stopped
	 * by SIGTTOU/SIGTTIN.  A terminal that is not ours (a test's pty)
	 * has no foreground group for us and is fine. */
	fg = tcgetpgrp(fd);
	if (fg >= 0 && fg != getpgrp()) {
		errno = EPERM;
		return -1;
	}
	if (tcgetattr(fd, &saved) < 0)
		return -1;
	raw = saved;
	raw.c_lflag &= ~(tcflag_t)(ICANON | ECHO | ECHONL | IEXTEN);
	raw.c_iflag &= ~(tcflag_t)(ICRNL | INLCR | IGNCR | IXON);
	raw.c_cc[VMIN] = 1;
	raw.c_cc[VTIME] = 0;
	/* Ctrl-Z would stop reflect with the terminal left raw; Ctrl-C and
	 * Ctrl-\ stay signals. */
	raw.c_cc[VSUSP] = _POSIX_VDISABLE;
	tty_saved = saved;
	tty_saved_fd = fd;
	if (tcsetattr(fd, TCSANOW, &raw) < 0) {
		int e = errno;
		tty_saved_fd = -1;
		errno = e;
		return -1;
	}
	return 0;
}

struct keys_tty *keys_tty_adopt(int fd)
{
	struct keys_tty *kt;
	int e;

	kt = calloc(1, sizeof(*kt));
	if (!kt)
		goto close_fd;
	kt->fd = fd;
	kt->old_flags = fcntl(fd, F_GETFL);
	if (kt->old_flags < 0)
		goto free_kt;
	if (isatty(fd)) {
		if (make_raw(fd) < 0)
			goto free_kt;
		kt->raw = 1;
	}
	if (fcntl(fd, F_SETFL, kt->old_flags | O_NONBLOCK) < 0)
		goto restore_mode;
	return kt;
restore_mode:
	e = errno;
	keys_tty_restore_signal_safe();
	tty_saved_fd = -1;
	errno = e;
free_kt:
	free(kt);
close_fd:
	e = errno;
	close(fd);
	errno = e;
	return NULL;
}

struct keys_tty *keys_tty_open(const char *path)
{
	int fd = open(path ? path : "/dev/tty", O_RDWR | O_NOCTTY | O_CLOEXEC);

	if (fd < 0)
		return NULL;
	if (!isatty(fd)) {
		close(fd);
		errno = ENOTTY;
		return NULL;
	}
	return keys_tty_adopt(fd);
}

int keys_tty_fd(const struct keys_tty *kt)
{
	return kt ? kt->fd : -1;
}

int keys_tty_handle(struct keys_tty *kt, short revents, struct actions_queue *q)
{
	unsigned char buf[256];

	if (!kt || !(revents & (POLLIN | POLLHUP | POLLERR | POLLNVAL)))
		return 0;
	/* A few reads at most: a paste must not hold up a frame. */
	for (int k = 0; k < 4; k++) {
		ssize_t n = read(kt->fd, buf, sizeof(buf));
		if (n > 0) {
			keys_parser_feed(&kt->parser, buf, (size_t)n, q);
			if ((size_t)n < sizeof(buf))
				return 0;
			continue;
		}
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
			break;
		errno = EIO;	/* end of file, hang-up or a read error */
		return -1;
	}
	if (revents & (POLLERR | POLLNVAL)) {
		errno = EIO;
		return -1;
	}
	return 0;
}

void keys_tty_close(struct keys_tty *kt)
{
	if (!kt)
		return;
	if (kt->raw) {
		keys_tty_restore_signal_safe();
		tty_saved_fd = -1;
	}
	fcntl(kt->fd, F_SETFL, kt->old_flags);
	close(kt->fd);
	free(kt);
}
