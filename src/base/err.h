/*
 * err.h - the one formatter of the project's one-line error messages.
 *
 * Lower layers report a failure as a return of -1 (errno set where a
 * system call failed) and a message in a caller's buffer; only main prints.
 */
#ifndef BASE_ERR_H
#define BASE_ERR_H

#include <stdarg.h>
#include <stddef.h>

/*
 * Formats a message into err[errlen] (nothing when err is NULL or errlen
 * is 0), always terminated.  A message too long for err loses its middle,
 * not its end: "/very/long/pa...th/sky.png: No such file or directory",
 * so that the reason after a long file name survives any buffer.  errno
 * is left as it was.  Returns -1, so that a failing path can end with
 * `return err_set(...)`.
 */
int err_set(char *err, size_t errlen, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
int err_vset(char *err, size_t errlen, const char *fmt, va_list ap)
	__attribute__((format(printf, 3, 0)));

#endif
