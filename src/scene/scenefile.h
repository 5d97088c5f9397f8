/*
 * scenefile.h - the scene file's syntax: `key = value` lines, `#` starts a
 * comment to the end of the line, blank lines are ignored.
 *
 * Only the syntax: what a key means is the caller's (its setting rows).
 */
#ifndef SCENEFILE_H
#define SCENEFILE_H

#include <stddef.h>

/* Called for each `key = value`, both trimmed.  Returns 0, or -1 with a
 * message in err (the reader puts "FILE:LINE: " before it). */
typedef int (*scenefile_fn)(void *ctx, const char *key, const char *value,
			    char *err, size_t errlen);

/*
 * Reads the file at path into buf[size] and calls fn for each setting in
 * order.  The key and value strings point into buf, so they last as long
 * as buf does.  Returns 0, or -1 with "FILE: ..." or "FILE:LINE: ..." in
 * err (a file that does not fit buf, or with a NUL byte, is refused).
 */
int scenefile_read(const char *path, char *buf, size_t size, scenefile_fn fn,
		   void *ctx, char *err, size_t errlen);

#endif
