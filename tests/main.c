/* main.c - the test runner: runs every registered case, prints a summary. */
#include "test.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define MAX_TESTS 1024

static struct {
	const char *name;
	test_fn fn;
} cases[MAX_TESTS];
static int ncases;
static int case_failures;
static const char *case_name;

void test_register(const char *name, test_fn fn)
{
	if (ncases == MAX_TESTS) {
		fprintf(stderr, "too many tests (raise MAX_TESTS)\n");
		exit(2);
	}
	cases[ncases].name = name;
	cases[ncases].fn = fn;
	ncases++;
}

void test_fail(const char *file, int line, const char *fmt, ...)
{
	va_list ap;

	/* Keep the log readable when a loop fails thousands of times. */
	if (case_failures < 20) {
		fprintf(stderr, "FAIL %s (%s:%d): ", case_name, file, line);
		va_start(ap, fmt);
		vfprintf(stderr, fmt, ap);
		va_end(ap);
		fputc('\n', stderr);
	}
	case_failures++;
}

int test_failures(void)
{
	return case_failures;
}

static int by_name(const void *a, const void *b)
{
	const char *const *x = a, *const *y = b;
	return strcmp(*x, *y);
}

int main(int argc, char **argv)
{
	int passed = 0, failed = 0;
	const char *filter = argc > 1 ? argv[1] : NULL;

	/* Constructor order is link order; sort so runs are reproducible. */
	qsort(cases, (size_t)ncases, sizeof(cases[0]), by_name);
	for (int i = 0; i < ncases; i++) {
		if (filter && !strstr(cases[i].name, filter))
			continue;
		case_name = cases[i].name;
		case_failures = 0;
		cases[i].fn();
		if (case_failures) {
			failed++;
			printf("not ok %s (%d failures)\n", case_name, case_failures);
		} else {
			passed++;
			printf("ok %s\n", case_name);
		}
		fflush(stdout);
	}
	printf("%d passed, %d failed\n", passed, failed);
	return failed ? 1 : 0;
}
