/* scenefile.c - reads `key = value` lines in place. */
#include "scene/scenefile.h"
#include "base/file.h"
#include "base/err.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static char *trim(char *s)
{
	char *e;

	while (isspace((unsigned char)*s))
		s++;
	e = s + strlen(s);
	while (e > s && isspace((unsigned char)e[-1]))
		*--e = '\0';
	return s;
}

/* The whole file into buf, NUL-terminated: its length, or -1. */
static long slurp(const char *path, char *buf, size_t size, char *err,
		  size_t errlen)
{
	uint64_t bytes;
	int fd = file_open_regular(path, &bytes, err, errlen);
	FILE *fp;
	size_t n;
	long rc = -1;

	if (fd < 0)
		return -1;
	fp = fdopen(fd, "r");
	if (!fp) {
		close(fd);
		return err_set(err, errlen, "%s: %s", path, strerror(errno));
	}
	n = fread(buf, 1, size - 1, fp);
	if (ferror(fp)) {
		err_set(err, errlen, "%s: read error", path);
		goto close_file;
	}
	if (n == size - 1 && fgetc(fp) != EOF) {
		err_set(err, errlen, "%s: too long (at most %zu bytes)", path,
			size - 1);
		goto close_file;
	}
	if (memchr(buf, '\0', n)) {
		err_set(err, errlen, "%s: not a text file", path);
		goto close_file;
	}
	buf[n] = '\0';
	rc = (long)n;
close_file:
	fclose(fp);
	return rc;
}

int scenefile_read(const char *path, char *buf, size_t size, scenefile_fn fn,
		   void *ctx, char *err, size_t errlen)
{
	char msg[512];
	char *line, *next;
	int lineno = 0;

	if (slurp(path, buf, size, err, errlen) < 0)
		return -1;
	for (line = buf; *line; line = next) {
		char *key, *eq, *hash, *nl = strchr(line, '\n');

		next = nl ? nl + 1 : line + strlen(line);
		if (nl)
			*nl = '\0';
		lineno++;
		hash = strchr(line, '#');
		if (hash)
			*hash = '\0';
		key = trim(line);
		if (!*key)
			continue;
		eq = strchr(key, '=');
		if (!eq)
			return err_set(err, errlen, "%s:%d: want 'key = value'",
				       path, lineno);
		*eq = '\0';
		if (fn(ctx, trim(key), trim(eq + 1), msg, sizeof(msg)) < 0)
			return err_set(err, errlen, "%s:%d: %s", path, lineno,
				       msg);
	}
	return 0;
}
