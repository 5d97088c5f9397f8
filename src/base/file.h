/*
 * file.h - opening the files a user names (a picture, a scene file), and
 * the temporary names that make a save atomic.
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

/*
 * Atomic saves write a temporary file beside the target and rename it over
 * the target.  Temporary names are ".reflect-PID-N.tmp": short and of fixed
 * length, so that any target name the file system takes has one, and
 * naming the process that wrote it, so that the leftovers of a killed run
 * can be told from another run's file in progress.
 *
 * file_remove_stale_temps: removes from path's directory the temporary
 * files of processes that are gone.  file_open_temp: a fresh temporary
 * file beside path, created with mode (before the umask); its fd and, in
 * *tmp_out, its malloc'd name; or -1 with errno.  file_sync_dir_of: fsyncs
 * path's directory, so that a rename in it is durable.
 */
void file_remove_stale_temps(const char *path);
int file_open_temp(const char *path, unsigned mode, char **tmp_out);
void file_sync_dir_of(const char *path);

#endif
