/*
 * fbdev_lock.h - inside the fbdev display: one reflect per device.
 *
 * An exclusive flock(2) on the open device, taken before anything touches
 * the screen.  The kernel keeps the lock on the device node's inode, so
 * every process that opens the node competes, whichever user it runs as
 * and without a lock file to agree on; it goes with the process, also on
 * SIGKILL.  A second node for the same device (another mknod) is not
 * covered.  flock does not say who holds a lock: /proc/locks does.
 */
#ifndef FBDEV_LOCK_H
#define FBDEV_LOCK_H

#include <stddef.h>

/* 0 with the lock held until fd's file is closed; or -1 with errno EBUSY
 * and err "PATH: in use by NAME (pid N)", or flock's errno. */
int fbdev_lock(int fd, const char *path, char *err, size_t errlen);

#endif
