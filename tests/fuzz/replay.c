/*
 * replay.c - runs a harness over files, without libFuzzer.
 *
 *   replay-NAME FILE|DIR...
 *
 * Each file, and each regular file directly under each directory (in name
 * order, dot files skipped), is read into a buffer of exactly its size, so
 * that AddressSanitizer sees a read past the end, and passed to
 * LLVMFuzzerTestOneInput.  The path goes to stderr before the input runs:
 * when a sanitizer stops the process, the last path named is the culprit.
 * Ends with "N inputs" on stdout; exit 1 if a file cannot be read.
 */
#include "fuzz.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int replay_file(const char *path)
{
	FILE *fp = fopen(path, "rb");
	uint8_t *buf = NULL;
	long len;
	int rc = -1;

	if (!fp) {
		fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
		return -1;
	}
	if (fseek(fp, 0, SEEK_END) < 0 || (len = ftell(fp)) < 0 ||
	    fseek(fp, 0, SEEK_SET) < 0)
		goto close_file;
	buf = malloc(len ? (size_t)len : 1);
	if (!buf || fread(buf, 1, (size_t)len, fp) != (size_t)len)
		goto free_buf;
	fprintf(stderr, "%s\n", path);
	LLVMFuzzerTestOneInput(buf, (size_t)len);
	rc = 0;
free_buf:
	free(buf);
close_file:
	if (rc < 0)
		fprintf(stderr, "replay: %s: cannot read\n", path);
	fclose(fp);
	return rc;
}

static int by_name(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The regular files directly under dir, in name order; -1 if dir cannot
 * be listed. */
static int replay_dir(const char *dir, int *count)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	char **names = NULL;
	size_t n = 0, cap = 0;
	int rc = 0;

	if (!d) {
		fprintf(stderr, "replay: %s: %s\n", dir, strerror(errno));
		return -1;
	}
	while ((e = readdir(d))) {
		char **more;

		if (e->d_name[0] == '.')
			continue;
		if (n == cap) {
			cap = cap ? 2 * cap : 64;
			more = realloc(names, cap * sizeof(*names));
			if (!more)
				goto free_names;
			names = more;
		}
		names[n] = malloc(strlen(dir) + strlen(e->d_name) + 2);
		if (!names[n])
			goto free_names;
		sprintf(names[n], "%s/%s", dir, e->d_name);
		n++;
	}
	if (n)
		qsort(names, n, sizeof(*names), by_name);
	for (size_t k = 0; k < n; k++) {
		struct stat st;

		if (stat(names[k], &st) < 0 || !S_ISREG(st.st_mode))
			continue;
		if (replay_file(names[k]) < 0)
			rc = -1;
		else
			(*count)++;
	}
	goto close_dir;
free_names:
	fprintf(stderr, "replay: %s: out of memory\n", dir);
	rc = -1;
close_dir:
	for (size_t k = 0; k < n; k++)
		free(names[k]);
	free(names);
	closedir(d);
	return rc;
}

int main(int argc, char **argv)
{
	int count = 0, status = 0;

	for (int k = 1; k < argc; k++) {
		struct stat st;

		if (stat(argv[k], &st) == 0 && S_ISDIR(st.st_mode)) {
			if (replay_dir(argv[k], &count) < 0)
				status = 1;
		} else if (replay_file(argv[k]) < 0) {
			status = 1;
		} else {
			count++;
		}
	}
	printf("%d inputs\n", count);
	return status;
}
