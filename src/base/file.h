/*
 * file.h - opening the files a user names (a picture, a scene file).
 */
#ifndef BASE_FILE_H
#define BASE_FILE_H

#include <stddef.h>
#include <stdint.h>

/*
 * Opens path for reading if it is a regular file, without ever blocking:
 * the open is non-blocking, so a FIFO with no writer (or a device) is
 * refused at once instead of hanging the program.  Returns the file
 * descriptor (close-on-exec, blocking again for reading) and its size in
 * *size, or -1 with errno (EISDIR for a directory, EINVAL for anything
 * else that is not a regular file) and "PATH: why" in err.
 */
int file_open_regular(const char *path, uint64_t *size, char *err,
		      size_t errlen);

#endif
