#include "base/file.h"
#include "base/err.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int file_open_regular(const char *path, uint64_t *size, char *err,
		      size_t errlen)
{
	struct stat st;
	int fd, e;

	fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
	if (fd < 0) {
		e = errno;
		err_set(err, errlen, "%s: %s", path, strerror(e));
		errno = e;
		return -1;
	}
	if (fstat(fd, &st) != 0) {
		e = errno;
		err_set(err, errlen, "%s: %s", path, strerror(e));
	} else if (S_ISDIR(st.st_mode)) {
		e = EISDIR;
		err_set(err, errlen, "%s: is a directory", path);
	} else if (!S_ISREG(st.st_mode)) {
		e = EINVAL;
		err_set(err, errlen,
			"%s: not a regular file (a FIFO, device or socket)",
			path);
	} else {
		/* reads of a regular file never block: clear it for stdio */
		fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
		*size = (uint64_t)st.st_size;
		return fd;
	}
	close(fd);
	errno = e;
	return -1;
}
