/*
 * test_skyrecord.c - the sky record: its bytes, what a record found means,
 * and its file (in a temporary runtime directory; the whole story, a run
 * killed and the next one putting the sky back, runs on the qemu board).
 */
#include "display/skyrecord.h"
#include "test.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/kd.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include "pixels/memfb.h"

/* A 7x5 xrgb8888 record of /dev/fb0 with padded rows, and its sky. */
static memfb *sample(skyrec *r)
{
	memfb *sky;

	memset(r, 0, sizeof(*r));
	if (canvas_format_by_name("xrgb8888", &r->fmt) < 0)
		abort();
	r->rdev = makedev(29, 0);
	r->xres = 7;
	r->yres = 5;
	r->xres_virtual = 7;
	r->yres_virtual = 10;
	r->yoffset = 5;
	r->stride = 32;
	r->kd_mode = KD_TEXT;
	r->vt = 1;
	r->pid = 4242;
	snprintf(r->boot_id, sizeof(r->boot_id), "%s",
		 "0c4f3c2e-7d0a-4b7e-9f3e-2a1b5c6d7e8f");
	sky = memfb_new(7, 5, &r->fmt, 4);
	if (!sky)
		abort();
	for (int j = 0; j < 5; j++)
		for (int i = 0; i < 7; i++)
			canvas_put_native(&sky->cv, i, j,
					  0x00010203u * (uint32_t)(j * 7 + i + 1));
	return sky;
}

/* The file skyrec_save would write, in memory: *len bytes to free. */
static uint8_t *encode(const skyrec *r, const canvas *sky, size_t *len)
{
	size_t row = (size_t)r->xres * 4, n = skyrec_pixels_len(r);
	uint8_t *b = malloc(SKYREC_HEADER + n + SKYREC_TRAILER);
	uint64_t sum;

	if (!b)
		abort();
	skyrec_encode_header(r, b);
	for (uint32_t j = 0; j < r->yres; j++)
		memcpy(b + SKYREC_HEADER + j * row, canvas_row(sky, (int)j), row);
	sum = skyrec_sum(SKYREC_SUM_INIT, b, SKYREC_HEADER + n);
	for (int k = 0; k < 8; k++)
		b[SKYREC_HEADER + n + (size_t)k] = (uint8_t)(sum >> (8 * k));
	*len = SKYREC_HEADER + n + SKYREC_TRAILER;
	return b;
}

/* A header field changed after encoding, the checksum made right again:
 * what decode says then comes from the field, not the checksum. */
static void set32(uint8_t *b, size_t len, size_t at, uint32_t v)
{
	uint64_t sum;

	for (int k = 0; k < 4; k++)
		b[at + (size_t)k] = (uint8_t)(v >> (8 * k));
	sum = skyrec_sum(SKYREC_SUM_INIT, b, len - SKYREC_TRAILER);
	for (int k = 0; k < 8; k++)
		b[len - SKYREC_TRAILER + (size_t)k] = (uint8_t)(sum >> (8 * k));
}

static int sky_equals(const uint8_t *pixels, const canvas *sky)
{
	for (int j = 0; j < sky->height; j++)
		if (memcmp(pixels + (size_t)j * 28, canvas_row(sky, j), 28))
			return 0;
	return 1;
}

TEST(skyrecord_round_trip)
{
	skyrec r, back;
	memfb *sky = sample(&r);
	const uint8_t *px = NULL;
	char why[200] = "";
	size_t len;
	uint8_t *b = encode(&r, &sky->cv, &len);

	CHECK(len == SKYREC_HEADER + 7 * 5 * 4 + SKYREC_TRAILER);
	CHECKF(skyrec_decode(b, len, &back, &px, why, sizeof(why)) == 0, "%s",
	       why);
	CHECK(!memcmp(&back, &r, sizeof(r)));
	CHECK(px == b + SKYREC_HEADER && sky_equals(px, &sky->cv));
	free(b);
	memfb_free(sky);
}

/* Every byte counts: one flipped anywhere is a checksum mismatch (or, in
 * the fields checked before the sum, their own complaint). */
TEST(skyrecord_refuses_damage)
{
	skyrec r, back;
	memfb *sky = sample(&r);
	const uint8_t *px;
	char why[200];
	size_t len;
	uint8_t *b = encode(&r, &sky->cv, &len);

	for (size_t at = 0; at < len; at++) {
		b[at] ^= 0x40;
		CHECKF(skyrec_decode(b, len, &back, &px, why, sizeof(why)) < 0,
		       "byte %zu flipped: accepted", at);
		if (at >= 88 && at < 96)
			CHECKF(!strcmp(why, "checksum mismatch") ||
			       !strcmp(why, "impossible PID"),
			       "pid byte %zu: %s", at, why);
		if (at >= SKYREC_HEADER)
			CHECKF(!strcmp(why, "checksum mismatch"), "byte %zu: %s",
			       at, why);
		b[at] ^= 0x40;
	}
	free(b);
	memfb_free(sky);
}

TEST(skyrecord_refuses_truncation)
{
	skyrec r, back;
	memfb *sky = sample(&r);
	const uint8_t *px;
	char why[200];
	size_t len;
	uint8_t *b = encode(&r, &sky->cv, &len), *longer;

	CHECK(skyrec_decode(b, 0, &back, &px, why, sizeof(why)) < 0);
	CHECK(!strcmp(why, "truncated (0 bytes)"));
	CHECK(skyrec_decode(b, SKYREC_HEADER, &back, &px, why,
			    sizeof(why)) < 0);
	CHECKF(!strcmp(why, "truncated (144 bytes)"), "%s", why);
	CHECK(skyrec_decode(b, SKYREC_HEADER + SKYREC_TRAILER, &back, &px, why,
			    sizeof(why)) < 0);
	CHECKF(!strcmp(why, "truncated (152 of 292 bytes)"), "%s", why);
	CHECK(skyrec_decode(b, len - 1, &back, &px, why, sizeof(why)) < 0);
	CHECKF(!strcmp(why, "truncated (291 of 292 bytes)"), "%s", why);
	longer = calloc(1, len + 1);
	REQUIRE(longer);
	memcpy(longer, b, len);
	CHECK(skyrec_decode(longer, len + 1, &back, &px, why, sizeof(why)) < 0);
	CHECKF(!strcmp(why, "293 bytes, 292 expected"), "%s", why);
	free(longer);
	free(b);
	memfb_free(sky);
}

/* Fields that cannot be: refused by name even with a right checksum. */
TEST(skyrecord_refuses_what_cannot_be)
{
	static const struct {
		size_t at;
		uint32_t v;
		const char *why;
	} cases[] = {
		{0, 0x4c464552, "not a sky record"},          /* magic */
		{8, 2, "version 2 (this reflect reads version 1)"},
		{12, 152, "a header of 152 bytes, not 144"},
		{24, 0, "impossible geometry"},               /* xres */
		{28, 16385, "impossible geometry"},           /* yres */
		{36, 9, "impossible geometry"},               /* yres_virtual */
		{48, 27, "impossible geometry"},              /* stride */
		{52, 8, "impossible geometry"},               /* bpp */
		{80, 7, "impossible console"},                /* kd_mode */
		{84, 0, "impossible console"},                /* vt */
		{84, 64, "impossible console"},
		{88, 0, "impossible PID"},
		{136, 141, "the pixel count does not match the geometry"},
	};
	skyrec r, back;
	memfb *sky = sample(&r);
	const uint8_t *px;
	char why[200];
	size_t len;

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		uint8_t *b = encode(&r, &sky->cv, &len);

		set32(b, len, cases[k].at, cases[k].v);
		CHECKF(skyrec_decode(b, len, &back, &px, why, sizeof(why)) < 0,
		       "byte %zu = %u accepted", cases[k].at,
		       (unsigned)cases[k].v);
		CHECKF(!strcmp(why, cases[k].why), "byte %zu = %u: '%s'",
		       cases[k].at, (unsigned)cases[k].v, why);
		free(b);
	}
	/* No console at all is fine: a run with --no-vt. */
	r.kd_mode = SKYREC_NO_CONSOLE;
	r.vt = 0;
	{
		uint8_t *b = encode(&r, &sky->cv, &len);

		CHECKF(skyrec_decode(b, len, &back, &px, why, sizeof(why)) == 0,
		       "%s", why);
		CHECK(back.kd_mode == SKYREC_NO_CONSOLE);
		free(b);
	}
	memfb_free(sky);
}

static int calls;
static int64_t asked;

static int answer_alive(int64_t pid, void *ctx)
{
	calls++;
	asked = pid;
	return *(const int *)ctx;
}

TEST(skyrecord_judge_table)
{
	const char *boot = "0c4f3c2e-7d0a-4b7e-9f3e-2a1b5c6d7e8f";
	skyrec r, dev;
	memfb *sky = sample(&r);
	char why[200];
	int yes = 1, no = 0;

	dev = r;
	/* What the dead run left may differ: the pan offset, its PID. */
	dev.yoffset = 0;
	dev.yres_virtual = 5;
	dev.pid = 1;
	dev.kd_mode = KD_GRAPHICS;
	calls = 0;
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &no, why,
			   sizeof(why)) == SKYREC_RESTORE);
	CHECK(calls == 1 && asked == 4242);
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &yes, why,
			   sizeof(why)) == SKYREC_LIVE);
	CHECKF(!strcmp(why, "reflect (pid 4242) still runs"), "%s", why);
	/* Unknown boot IDs are not compared. */
	CHECK(skyrec_judge(&r, &dev, "", answer_alive, &no, why,
			   sizeof(why)) == SKYREC_RESTORE);
	r.boot_id[0] = '\0';
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &no, why,
			   sizeof(why)) == SKYREC_RESTORE);
	/* Another boot: the PID means nothing, it is not even asked. */
	snprintf(r.boot_id, sizeof(r.boot_id), "%s", "another boot");
	calls = 0;
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &yes, why,
			   sizeof(why)) == SKYREC_STALE);
	CHECK(calls == 0 && !strcmp(why, "written before the last boot"));
	snprintf(r.boot_id, sizeof(r.boot_id), "%s", boot);

	dev.rdev = makedev(29, 1);
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &no, why,
			   sizeof(why)) == SKYREC_STALE);
	CHECK(!strcmp(why, "written for another device"));
	dev.rdev = r.rdev;
	dev.xres = 8;
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &no, why,
			   sizeof(why)) == SKYREC_STALE);
	CHECKF(!strcmp(why, "written for 7x5 xrgb8888, stride 32, the device "
			    "is 8x5 xrgb8888, stride 32 now"), "%s", why);
	dev.xres = 7;
	dev.stride = 28;
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &no, why,
			   sizeof(why)) == SKYREC_STALE);
	dev.stride = 32;
	canvas_format_by_name("xbgr8888", &dev.fmt);
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &no, why,
			   sizeof(why)) == SKYREC_STALE);
	CHECKF(strstr(why, "xbgr8888") != NULL, "%s", why);
	/* A live writer is the lock's business, whatever its geometry. */
	CHECK(skyrec_judge(&r, &dev, boot, answer_alive, &yes, why,
			   sizeof(why)) == SKYREC_LIVE);
	memfb_free(sky);
}

/* ---- files ----------------------------------------------------------- */

/* A fresh directory as $RUNTIME_DIRECTORY; the old value in *old. */
static void runtime_dir(char *dir, size_t len)
{
	snprintf(dir, len, "/tmp/reflect-sky.XXXXXX");
	if (!mkdtemp(dir))
		abort();
	setenv("RUNTIME_DIRECTORY", dir, 1);
}

static void remove_dir(const char *dir)
{
	char cmd[300];

	snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "could not remove %s\n", dir);
	unsetenv("RUNTIME_DIRECTORY");
}

TEST(skyrecord_path_names_the_device)
{
	char path[64];

	setenv("RUNTIME_DIRECTORY", "/run/reflect-test:/run/other", 1);
	CHECK(skyrec_path(makedev(29, 3), path, sizeof(path)) == 0);
	CHECK(!strcmp(path, "/run/reflect-test/fb3.sky"));
	CHECK(skyrec_path(makedev(226, 1), path, sizeof(path)) == 0);
	CHECK(!strcmp(path, "/run/reflect-test/dev-226-1.sky"));
	/* Only an absolute directory counts. */
	setenv("RUNTIME_DIRECTORY", "run/x", 1);
	CHECK(skyrec_path(makedev(29, 0), path, sizeof(path)) == 0);
	CHECK(!strcmp(path, "/run/reflect/fb0.sky"));
	unsetenv("RUNTIME_DIRECTORY");
	CHECK(skyrec_path(makedev(29, 0), path, sizeof(path)) == 0);
	CHECK(!strcmp(path, "/run/reflect/fb0.sky"));
	errno = 0;
	CHECK(skyrec_path(makedev(29, 0), path, 12) < 0 &&
	      errno == ENAMETOOLONG);
}

/* A DRM display without an fbdev device names its record itself. */
TEST(skyrecord_path_named)
{
	char path[64];

	setenv("RUNTIME_DIRECTORY", "/run/reflect-test", 1);
	CHECK(skyrec_path_named("card0-Virtual-1", path, sizeof(path)) == 0);
	CHECK(!strcmp(path, "/run/reflect-test/card0-Virtual-1.sky"));
	errno = 0;
	CHECK(skyrec_path_named("", path, sizeof(path)) < 0 && errno == EINVAL);
	errno = 0;
	CHECK(skyrec_path_named("../fb0", path, sizeof(path)) < 0 &&
	      errno == EINVAL);
	errno = 0;
	CHECK(skyrec_path_named("card0-Virtual-1", path, 30) < 0 &&
	      errno == ENAMETOOLONG);
	unsetenv("RUNTIME_DIRECTORY");
}

/* A dead process's PID, for leftovers of a killed run. */
static pid_t dead_pid(void)
{
	pid_t p = fork();

	if (p == 0)
		_exit(0);
	waitpid(p, NULL, 0);
	return p;
}

TEST(skyrecord_save_and_load)
{
	char dir[64], path[128], stale[160], why[300];
	skyrec r, back;
	memfb *sky = sample(&r);
	const uint8_t *px;
	uint8_t *buf;
	struct stat st;
	int fd;

	runtime_dir(dir, sizeof(dir));
	REQUIRE(skyrec_path(r.rdev, path, sizeof(path)) == 0);
	CHECK(skyrec_load(path, &back, &buf, &px, why, sizeof(why)) == 0);
	/* A killed run's temporary file goes with the next save. */
	snprintf(stale, sizeof(stale), "%s/.reflect-%ld-0.tmp", dir,
		 (long)dead_pid());
	fd = open(stale, O_WRONLY | O_CREAT, 0600);
	REQUIRE(fd >= 0);
	close(fd);
	CHECKF(skyrec_save(path, &r, &sky->cv, why, sizeof(why)) == 0, "%s",
	       why);
	CHECK(access(stale, F_OK) < 0);
	CHECK(stat(path, &st) == 0 && (st.st_mode & 0777) == 0600);
	CHECK(st.st_size == 292);
	CHECKF(skyrec_load(path, &back, &buf, &px, why, sizeof(why)) == 1, "%s",
	       why);
	CHECK(!memcmp(&back, &r, sizeof(r)) && sky_equals(px, &sky->cv));
	free(buf);

	/* Cut short (a full disk, say): refused as truncated. */
	REQUIRE(truncate(path, 200) == 0);
	errno = 0;
	CHECK(skyrec_load(path, &back, &buf, &px, why, sizeof(why)) < 0);
	CHECK(errno == EINVAL);
	CHECKF(!strcmp(why, "truncated (200 of 292 bytes)"), "%s", why);
	CHECK(buf == NULL);
	/* Not a file: not a record either, but nothing to remove. */
	REQUIRE(unlink(path) == 0 && mkdir(path, 0700) == 0);
	CHECK(skyrec_load(path, &back, &buf, &px, why, sizeof(why)) < 0);
	CHECK(errno == EISDIR);
	CHECKF(!strcmp(why, "cannot read it: Is a directory"), "%s", why);
	remove_dir(dir);
	memfb_free(sky);
}

TEST(skyrecord_save_names_the_directory)
{
	char why[300];
	skyrec r;
	memfb *sky = sample(&r);

	setenv("RUNTIME_DIRECTORY", "/nonexistent/reflect", 1);
	CHECK(skyrec_save("/nonexistent/reflect/fb0.sky", &r, &sky->cv, why,
			  sizeof(why)) < 0);
	CHECKF(!strcmp(why, "cannot keep the sky in /nonexistent/reflect: No "
			    "such file or directory"), "%s", why);
	unsetenv("RUNTIME_DIRECTORY");
	memfb_free(sky);
}

TEST(skyrecord_emergency_remove)
{
	char dir[64], path[128], why[300];
	skyrec r;
	memfb *sky = sample(&r);

	runtime_dir(dir, sizeof(dir));
	REQUIRE(skyrec_path(r.rdev, path, sizeof(path)) == 0);
	REQUIRE(skyrec_save(path, &r, &sky->cv, why, sizeof(why)) == 0);
	skyrec_emergency_arm(NULL);
	skyrec_emergency_remove();
	CHECK(access(path, F_OK) == 0);
	skyrec_emergency_arm(path);
	skyrec_emergency_remove();
	CHECK(access(path, F_OK) < 0);
	/* Once: a record written again since is not touched. */
	REQUIRE(skyrec_save(path, &r, &sky->cv, why, sizeof(why)) == 0);
	skyrec_emergency_remove();
	CHECK(access(path, F_OK) == 0);
	remove_dir(dir);
	memfb_free(sky);
}

/* Alive means: running, not the caller, and called reflect. */
TEST(skyrecord_pid_alive)
{
	int go[2];
	pid_t child;
	char c = 0;

	CHECK(!skyrec_pid_alive((int64_t)getpid(), NULL));
	CHECK(!skyrec_pid_alive((int64_t)dead_pid(), NULL));
	CHECK(!skyrec_pid_alive(0, NULL) && !skyrec_pid_alive(-1, NULL));
	REQUIRE(pipe(go) == 0);
	child = fork();
	REQUIRE(child >= 0);
	if (child == 0) {
		prctl(PR_SET_NAME, "reflect-static", 0, 0, 0);
		if (write(go[1], &c, 1) != 1)
			_exit(1);
		pause();
		_exit(0);
	}
	CHECK(read(go[0], &c, 1) == 1);
	CHECK(skyrec_pid_alive((int64_t)child, NULL));
	kill(child, SIGKILL);
	waitpid(child, NULL, 0);
	CHECK(!skyrec_pid_alive((int64_t)child, NULL));
	child = fork();
	REQUIRE(child >= 0);
	if (child == 0) {
		prctl(PR_SET_NAME, "sleep", 0, 0, 0);
		if (write(go[1], &c, 1) != 1)
			_exit(1);
		pause();
		_exit(0);
	}
	CHECK(read(go[0], &c, 1) == 1);
	CHECK(!skyrec_pid_alive((int64_t)child, NULL));
	kill(child, SIGKILL);
	waitpid(child, NULL, 0);
	close(go[0]);
	close(go[1]);
}

TEST(skyrecord_boot_id)
{
	char id[SKYREC_BOOT_ID];

	skyrec_boot_id(id);
	/* Linux has one (36 characters); elsewhere it is "". */
	CHECK(strlen(id) == 36 || (id[0] == '\0' &&
				   access("/proc/sys/kernel/random/boot_id",
					  R_OK) < 0));
}
