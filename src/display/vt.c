/*
 * vt.c - graphics mode and switch handshakes on a Linux virtual console.
 *
 * The kernel side (drivers/tty/vt/vt_ioctl.c) in short: in VT_PROCESS mode
 * a switch away sends relsig and waits, with no timeout, until the owner
 * answers VT_RELDISP 1; the switch then completes inside that ioctl, so
 * VT_GETSTATE right after it tells the truth.  A switch back completes
 * first and then sends acqsig, answered with VT_RELDISP VT_ACKACQ.  A frame
 * loop that calls vt_poll() once per frame therefore holds a switch up by
 * at most one frame.
 */
#include "display/vt.h"
#include "base/err.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/kd.h>
#include <linux/vt.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

/* Real-time signals, not SIGUSR1/2: those are the user's (main.c takes
 * SIGUSR1 for a snapshot); SIGRTMIN itself is the vsync bound's
 * (fbdev.h). */
#define VT_RELSIG (SIGRTMIN + 1)
#define VT_ACQSIG (SIGRTMIN + 2)
/* Character device major of the VTs (tty0 .. tty63); ttyS* share it at
 * minors 64 and up. */
#define VT_MAJOR 4
#define VT_MAX_MINOR 63

struct vt {
	int fd;
	int num;
	int active;
	int kd_mode; /* KD_TEXT or KD_GRAPHICS, as found */
	struct sigaction old_rel, old_acq;
};

static volatile sig_atomic_t release_pending, acquire_pending;
/* The fd vt_emergency_restore() works on; -1 when no vt is open. */
static volatile sig_atomic_t emergency_fd = -1;
static volatile sig_atomic_t emergency_kd_mode = KD_TEXT;

/* One handler each: SIGRTMIN is a function call, not a constant to
 * compare with in a handler. */
static void on_release(int sig)
{
	(void)sig;
	release_pending = 1;
}

static void on_acquire(int sig)
{
	(void)sig;
	acquire_pending = 1;
}

/* The number of the VT behind fd (1 for tty1), or 0 if it is none.  An fd
 * opened through /dev/tty stats as /dev/tty itself: TIOCGDEV names the
 * terminal behind it. */
static int vt_of(int fd)
{
	unsigned int dev = 0;
	struct stat st;

	if (ioctl(fd, TIOCGDEV, &dev) < 0) {
		if (fstat(fd, &st) < 0 || !S_ISCHR(st.st_mode))
			return 0;
		dev = (unsigned int)st.st_rdev;
	}
	if (major(dev) != VT_MAJOR || minor(dev) < 1 ||
	    minor(dev) > VT_MAX_MINOR)
		return 0;
	return (int)minor(dev);
}

static int open_tty(const char *path)
{
	int fd = open(path, O_RDWR | O_NOCTTY | O_CLOEXEC);

	/* The VTs are crw--w---- root:tty: group tty may only write, and
	 * ioctls do not care how the file was opened. */
	if (fd < 0 && errno == EACCES)
		fd = open(path, O_WRONLY | O_NOCTTY | O_CLOEXEC);
	return fd;
}

/* The VT to manage: the controlling terminal if it is one, else the active
 * VT.  fd, or -1 with errno and err. */
static int find_vt(int *num, char *err, size_t errlen)
{
	struct vt_stat vs;
	char path[32];
	int fd, fd0, e;

	fd = open("/dev/tty", O_RDWR | O_NOCTTY | O_CLOEXEC);
	if (fd >= 0) {
		*num = vt_of(fd);
		if (*num && ioctl(fd, VT_GETSTATE, &vs) == 0)
			return fd;
		close(fd);
	}
	fd0 = open_tty("/dev/tty0");
	if (fd0 < 0) {
		e = errno;
		err_set(err, errlen,
			 "cannot open the console /dev/tty0: %s (run reflect "
			 "on the console or as root, or pass --no-vt)",
			 strerror(e));
		errno = e;
		return -1;
	}
	if (ioctl(fd0, VT_GETSTATE, &vs) < 0) {
		e = errno;
		close(fd0);
		err_set(err, errlen,
			 "/dev/tty0 is not a virtual console (VT_GETSTATE: "
			 "%s): pass --no-vt",
			 strerror(e));
		errno = e;
		return -1;
	}
	close(fd0);
	snprintf(path, sizeof(path), "/dev/tty%u", (unsigned)vs.v_active);
	fd = open_tty(path);
	if (fd < 0) {
		e = errno;
		err_set(err, errlen,
			 "cannot open the active console %s: %s (run reflect "
			 "on the console or as root, or pass --no-vt)",
			 path, strerror(e));
		errno = e;
		return -1;
	}
	*num = vs.v_active;
	return fd;
}

static int shown(const vt *v)
{
	struct vt_stat vs;

	if (ioctl(v->fd, VT_GETSTATE, &vs) < 0)
		return v->active; /* cannot tell: keep what we knew */
	return vs.v_active == (unsigned short)v->num;
}

vt *vt_open(char *err, size_t errlen)
{
	struct sigaction sa;
	struct vt_mode vm;
	vt *v;
	int e;

	v = calloc(1, sizeof(*v));
	if (!v) {
		err_set(err, errlen, "out of memory");
		errno = ENOMEM;
		return NULL;
	}
	v->fd = find_vt(&v->num, err, errlen);
	if (v->fd < 0)
		goto free_v;
	/* A console someone left in graphics mode stays so: its text would
	 * not be what the screen showed. */
	if (ioctl(v->fd, KDGETMODE, &v->kd_mode) < 0)
		v->kd_mode = KD_TEXT;

	release_pending = acquire_pending = 0;
	memset(&sa, 0, sizeof(sa));
	sigemptyset(&sa.sa_mask);
	/* The flags are read between frames: no system call of the frame
	 * loop needs to see EINTR for them. */
	sa.sa_flags = SA_RESTART;
	sa.sa_handler = on_release;
	sigaction(VT_RELSIG, &sa, &v->old_rel);
	sa.sa_handler = on_acquire;
	sigaction(VT_ACQSIG, &sa, &v->old_acq);

	memset(&vm, 0, sizeof(vm));
	vm.mode = VT_PROCESS;
	vm.relsig = (short)VT_RELSIG;
	vm.acqsig = (short)VT_ACQSIG;
	if (ioctl(v->fd, VT_SETMODE, &vm) < 0) {
		e = errno;
		err_set(err, errlen,
			 "cannot take over the console tty%d (VT_SETMODE: %s): "
			 "this needs root or tty%d as the controlling terminal; "
			 "or pass --no-vt",
			 v->num, strerror(e), v->num);
		goto restore_signals;
	}
	if (ioctl(v->fd, KDSETMODE, KD_GRAPHICS) < 0) {
		e = errno;
		err_set(err, errlen,
			 "cannot put the console tty%d into graphics mode "
			 "(KDSETMODE: %s); or pass --no-vt",
			 v->num, strerror(e));
		goto auto_mode;
	}
	v->active = 1;
	v->active = shown(v);
	emergency_kd_mode = v->kd_mode;
	atomic_signal_fence(memory_order_seq_cst);
	emergency_fd = v->fd;
	return v;

auto_mode:
	memset(&vm, 0, sizeof(vm));
	vm.mode = VT_AUTO;
	ioctl(v->fd, VT_SETMODE, &vm);
restore_signals:
	sigaction(VT_RELSIG, &v->old_rel, NULL);
	sigaction(VT_ACQSIG, &v->old_acq, NULL);
	close(v->fd);
	errno = e;
free_v:
	e = errno;
	free(v);
	errno = e;
	return NULL;
}

int vt_poll(vt *v, int *acquired)
{
	int was = v->active, got_acquire = 0;

	*acquired = 0;
	if (!release_pending && !acquire_pending)
		return v->active;
	if (release_pending) {
		release_pending = 0;
		/* EINVAL: no switch is pending any more (it was cancelled) */
		ioctl(v->fd, VT_RELDISP, 1);
	}
	if (acquire_pending) {
		acquire_pending = 0;
		got_acquire = 1;
		ioctl(v->fd, VT_RELDISP, VT_ACKACQ);
	}
	v->active = shown(v);
	/* Back, or away and back between two polls: either way another VT
	 * drew on the screen meanwhile. */
	*acquired = v->active && (!was || got_acquire);
	return v->active;
}

int vt_shown(vt *v)
{
	return shown(v);
}

int vt_number(const vt *v)
{
	return v->num;
}

int vt_found_mode(const vt *v)
{
	return v->kd_mode;
}

void vt_set_found_mode(vt *v, int kd_mode)
{
	v->kd_mode = kd_mode;
	emergency_kd_mode = kd_mode;
}

void vt_close(vt *v)
{
	struct vt_mode vm;

	if (!v)
		return;
	/* A switch away still waiting for us would be cancelled by
	 * VT_SETMODE; let it happen instead. */
	if (release_pending) {
		release_pending = 0;
		ioctl(v->fd, VT_RELDISP, 1);
	}
	memset(&vm, 0, sizeof(vm));
	vm.mode = VT_AUTO;
	ioctl(v->fd, VT_SETMODE, &vm);
	ioctl(v->fd, KDSETMODE, v->kd_mode);
	/* Only now, with the console back: a second signal that ends the
	 * process in the middle of the two calls above finds them still to
	 * do (doing them twice is harmless), and none can use the fd once it
	 * is closed below. */
	emergency_fd = -1;
	atomic_signal_fence(memory_order_seq_cst);
	sigaction(VT_RELSIG, &v->old_rel, NULL);
	sigaction(VT_ACQSIG, &v->old_acq, NULL);
	close(v->fd);
	free(v);
}

void vt_emergency_restore(void)
{
	int fd = emergency_fd;
	struct vt_mode vm = {.mode = VT_AUTO};

	if (fd < 0)
		return;
	ioctl(fd, VT_SETMODE, &vm);
	ioctl(fd, KDSETMODE, emergency_kd_mode);
}
