/*
 * test.h - a small self-registering test harness.
 *
 * Each test file defines cases with TEST(name) { ... }; they register
 * themselves at load time, so adding a file to tests/ needs no edit of a
 * shared list.  The runner (tests/main.c) runs them all, or those whose name
 * contains argv[1], and ends with the line "N passed, N failed".
 *
 * CHECK records a failure and carries on; REQUIRE returns from the case.
 */
#ifndef TEST_H
#define TEST_H

#include <stdio.h>

typedef void (*test_fn)(void);

void test_register(const char *name, test_fn fn);
void test_fail(const char *file, int line, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
/* Number of failures recorded in the current case so far. */
int test_failures(void);

#define TEST(name)                                                        \
	static void test_##name(void);                                    \
	__attribute__((constructor)) static void test_reg_##name(void)    \
	{                                                                 \
		test_register(#name, test_##name);                        \
	}                                                                 \
	static void test_##name(void)

#define CHECK(cond)                                                       \
	do {                                                              \
		if (!(cond))                                              \
			test_fail(__FILE__, __LINE__, "%s", #cond);       \
	} while (0)

#define CHECKF(cond, ...)                                                 \
	do {                                                              \
		if (!(cond))                                              \
			test_fail(__FILE__, __LINE__, __VA_ARGS__);       \
	} while (0)

#define REQUIRE(cond)                                                     \
	do {                                                              \
		if (!(cond)) {                                            \
			test_fail(__FILE__, __LINE__, "%s", #cond);       \
			return;                                           \
		}                                                         \
	} while (0)

#define ARRAY_LEN(a) (sizeof(a) / sizeof((a)[0]))

#endif
