/*
 * err_set: a message too long for its buffer keeps its start and its end,
 * so the reason after a long file name survives.
 */
#include <errno.h>
#include <string.h>

#include "base/err.h"
#include "test.h"

TEST(err_short_messages_are_whole)
{
	char err[64];

	errno = EACCES;
	CHECK(err_set(err, sizeof(err), "%s: %s", "/dev/fb0", "no") == -1);
	CHECK(!strcmp(err, "/dev/fb0: no"));
	CHECK(errno == EACCES);
	/* exactly full: nothing left out */
	memset(err, 'x', sizeof(err));
	err_set(err, sizeof(err), "%063d", 7);
	CHECK(strlen(err) == 63 && err[62] == '7' && !strstr(err, "..."));
	CHECK(err_set(NULL, 10, "x") == -1 && err_set(err, 0, "x") == -1);
}

TEST(err_long_messages_lose_their_middle)
{
	char path[4001], err[256], small[12];
	const char *reason = ": No such file or directory";

	memset(path, 'd', sizeof(path) - 1);
	memcpy(path + sizeof(path) - 9, "/sky.png", 9);
	errno = ENOENT;
	err_set(err, sizeof(err), "%s%s", path, reason);
	CHECK(errno == ENOENT);
	CHECKF(strlen(err) == sizeof(err) - 1, "%zu bytes", strlen(err));
	CHECK(!strncmp(err, "ddddd", 5));
	CHECK(strstr(err, "dd...dd") != NULL);
	CHECKF(strstr(err, "/sky.png: No such file or directory") ==
		       err + strlen(err) - strlen("/sky.png") - strlen(reason),
	       "'%s'", err);
	/* too small for both ends: the start, as snprintf cuts it */
	err_set(small, sizeof(small), "%s", path);
	CHECK(!strcmp(small, "ddddddddddd"));
}

/* A cut never splits a UTF-8 sequence: "é" is two bytes. */
TEST(err_cuts_between_characters)
{
	char name[3001], err[100];

	for (size_t k = 0; k + 2 < sizeof(name); k += 2)
		memcpy(name + k, "\xc3\xa9", 2);
	name[sizeof(name) - 1] = '\0';
	for (size_t len = 90; len <= sizeof(err); len++) {
		const unsigned char *p;

		err_set(err, len, "%s: gone", name);
		p = (const unsigned char *)strstr(err, "...");
		REQUIRE(p);
		CHECKF(p > (const unsigned char *)err && p[-1] == 0xa9 &&
			       p[3] == 0xc3,
		       "size %zu: '%s'", len, err);
		CHECK(!strcmp(err + strlen(err) - 6, ": gone"));
	}
}
