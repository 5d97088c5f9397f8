/*
 * fbdev_wait.c - the bounded blocking call of fbdev.h: a one-shot timer
 * whose signal interrupts the call, and the vsync wait it bounds.
 */
#include "display/fbdev_wait.h"
#include "base/clock.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#ifndef FBIO_WAITFORVSYNC
#define FBIO_WAITFORVSYNC _IOW('F', 0x20, __u32)
#endif

/* Two calls returning closer together than this did not wait for a
 * vblank: no display refreshes at 2 kHz. */
#define VSYNC_NOWAIT_NS 500000

static void on_bound_timer(int sig)
{
	(void)sig;
}

int fbdev_bound_init(fbdev_bound *b)
{
	struct sigevent sev;
	struct sigaction sa;

	memset(b, 0, sizeof(*b));
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_bound_timer;
	sigemptyset(&sa.sa_mask);
	sa.sa_flags = 0; /* no SA_RESTART: the call must see EINTR */
	if (sigaction(SIGRTMIN, &sa, &b->old) < 0)
		return -1;
	/* To this thread, not to the process: another thread (a renderer)
	 * could otherwise take the signal and the call would go on. */
	memset(&sev, 0, sizeof(sev));
	sev.sigev_notify = SIGEV_THREAD_ID;
	sev.sigev_signo = SIGRTMIN;
#ifdef sigev_notify_thread_id
	sev.sigev_notify_thread_id = (pid_t)syscall(SYS_gettid);
#else
	sev._sigev_un._tid = (pid_t)syscall(SYS_gettid);
#endif
	if (timer_create(CLOCK_MONOTONIC, &sev, &b->timer) < 0) {
		int e = errno;

		sigaction(SIGRTMIN, &b->old, NULL);
		errno = e;
		return -1;
	}
	return 0;
}

static void bound_arm(fbdev_bound *b, int64_t ns)
{
	struct itimerspec it;

	memset(&it, 0, sizeof(it));
	it.it_value.tv_sec = (time_t)(ns / 1000000000);
	it.it_value.tv_nsec = (long)(ns % 1000000000);
	timer_settime(b->timer, 0, &it, NULL);
}

int fbdev_bound_call(fbdev_bound *b, int (*fn)(void *), void *arg,
		     int timeout_ms, int64_t *took_ns)
{
	int64_t t0 = clock_mono_ns();
	int r, e;

	if (b)
		bound_arm(b, (int64_t)timeout_ms * 1000000);
	r = fn(arg);
	e = errno;
	if (b)
		bound_arm(b, 0);
	*took_ns = clock_mono_ns() - t0;
	errno = e;
	return r;
}

void fbdev_bound_fini(fbdev_bound *b)
{
	if (!b)
		return;
	timer_delete(b->timer);
	sigaction(SIGRTMIN, &b->old, NULL);
}

static int wait_for_vsync(void *fdp)
{
	const int *fd = fdp;
	__u32 crtc = 0;

	return ioctl(*fd, FBIO_WAITFORVSYNC, &crtc);
}

/* One bounded wait.  Returns its duration, or -1 (and vsync off) when it
 * failed or ran past the bound. */
static int64_t bounded_wait(fbdev_vsync *vs)
{
	int64_t bound = (int64_t)vs->timeout_ms * 1000000, dt;
	int r, e;

	r = fbdev_bound_call(vs->have_bound ? &vs->bound : NULL,
			     wait_for_vsync, &vs->fd, vs->timeout_ms, &dt);
	e = errno;
	if (dt >= bound) {
		snprintf(vs->why, sizeof(vs->why),
			 "a wait took %lld ms, over the %d ms bound",
			 (long long)(dt / 1000000), vs->timeout_ms);
		vs->state = FBDEV_VSYNC_OFF;
		return -1;
	}
	/* EINTR before the bound: another signal (a console switch, a
	 * stop request); this frame just goes out without the wait. */
	if (r < 0 && e != EINTR) {
		snprintf(vs->why, sizeof(vs->why), "FBIO_WAITFORVSYNC: %s",
			 strerror(e));
		vs->state = FBDEV_VSYNC_OFF;
		return -1;
	}
	return dt;
}

void fbdev_vsync_start(fbdev_vsync *vs, int fd, int timeout_ms)
{
	int64_t a, b;

	vs->fd = fd;
	vs->timeout_ms = timeout_ms;
	vs->have_bound = fbdev_bound_init(&vs->bound) == 0;
	vs->state = FBDEV_VSYNC_ON;
	if (bounded_wait(vs) < 0)
		return;
	a = bounded_wait(vs);
	if (a < 0)
		return;
	b = bounded_wait(vs);
	if (b < 0)
		return;
	if (a < VSYNC_NOWAIT_NS && b < VSYNC_NOWAIT_NS) {
		snprintf(vs->why, sizeof(vs->why),
			 "the driver returns without waiting");
		vs->state = FBDEV_VSYNC_OFF;
	}
}

int64_t fbdev_vsync_wait(fbdev_vsync *vs)
{
	return vs->state == FBDEV_VSYNC_ON ? bounded_wait(vs) : -1;
}

void fbdev_vsync_stop(fbdev_vsync *vs)
{
	if (!vs || !vs->have_bound)
		return;
	fbdev_bound_fini(&vs->bound);
	vs->have_bound = 0;
}
