/*
 * sdnotify.h - systemd's readiness protocol, without libsystemd.
 *
 * A service with Type=notify finds the path of a datagram socket in
 * $NOTIFY_SOCKET (a file system path, or "@name" in the abstract
 * namespace) and sends it newline-separated assignments: "READY=1" once the
 * screen is up, "STOPPING=1" when shutting down, "WATCHDOG=1" at least every
 * $WATCHDOG_USEC / 2 when WatchdogSec= is set.  Outside systemd the
 * variable is unset and every call does nothing.
 */
#ifndef SDNOTIFY_H
#define SDNOTIFY_H

#include <stdint.h>

/*
 * Sends state to $NOTIFY_SOCKET.  1 when sent, 0 when there is no socket
 * to send to (not under systemd), -1 with errno on failure (EINVAL for a
 * malformed variable).  One datagram, no retries: systemd reads it or the
 * service is treated as not ready.
 */
int sdnotify_send(const char *state);

/*
 * The watchdog interval systemd asks for, in microseconds: $WATCHDOG_USEC
 * when $WATCHDOG_PID is unset or this process, else 0 (no watchdog).
 */
uint64_t sdnotify_watchdog_usec(void);

#endif
