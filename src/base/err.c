#include "base/err.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ELLIPSIS "..."

/* 1 for a byte inside a UTF-8 sequence, where no cut may fall. */
static int continues(char c)
{
	return ((unsigned char)c & 0xc0) == 0x80;
}

/* The n-byte msg into err[errlen] with its middle left out: the start
 * (which says what was being done) and the end (which says why it failed,
 * after the file name) are kept, with "..." between. */
static void cut_middle(char *err, size_t errlen, const char *msg, size_t n)
{
	size_t keep = errlen - 1 - strlen(ELLIPSIS);
	size_t head = keep / 3, tail = n - (keep - head);

	while (head > 0 && continues(msg[head]))
		head--;
	while (tail < n && continues(msg[tail]))
		tail++;
	memcpy(err, msg, head);
	memcpy(err + head, ELLIPSIS, strlen(ELLIPSIS));
	memcpy(err + head + strlen(ELLIPSIS), msg + tail, n - tail + 1);
}

int err_vset(char *err, size_t errlen, const char *fmt, va_list ap)
{
	int e = errno, n;
	va_list again;
	char *msg;

	if (!err || !errlen)
		return -1;
	va_copy(again, ap);
	n = vsnprintf(err, errlen, fmt, ap);
	/* too long: the whole message, then the part that fits; without
	 * the memory for it the message stays cut at its end */
	if (n > 0 && (size_t)n >= errlen && errlen > 4 * sizeof(ELLIPSIS) &&
	    (msg = malloc((size_t)n + 1)) != NULL) {
		vsnprintf(msg, (size_t)n + 1, fmt, again);
		cut_middle(err, errlen, msg, (size_t)n);
		free(msg);
	}
	va_end(again);
	errno = e;
	return -1;
}

int err_set(char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	err_vset(err, errlen, fmt, ap);
	va_end(ap);
	return -1;
}
