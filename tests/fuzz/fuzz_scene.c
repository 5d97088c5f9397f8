/*
 * fuzz_scene.c - the scene-file reader on arbitrary bytes.
 *
 * The input is written to a file and read by scene_load_file; keys the
 * scene does not know go to a callback that takes those starting with
 * "x-" (as the program's own options do), so both paths run.  A file that
 * loads must give a scene that scene_geom_init either fits to a small
 * screen or refuses with a message; a fitted scene's waves derive their
 * constants and time phases.
 */
#include "fuzz.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scene/scene.h"

static char dir[256], path[300];

static void remove_dir(void)
{
	unlink(path);
	rmdir(dir);
}

static void make_dir(void)
{
	const char *tmp = getenv("TMPDIR");

	snprintf(dir, sizeof(dir), "%s/reflect-fuzz-scene-XXXXXX",
		 tmp && *tmp ? tmp : "/tmp");
	if (!mkdtemp(dir)) {
		perror("fuzz_scene: mkdtemp");
		abort();
	}
	snprintf(path, sizeof(path), "%s/in.scene", dir);
	atexit(remove_dir);
}

static int other_key(void *ctx, const char *key, const char *value,
		     char *err, size_t errlen)
{
	(void)ctx;
	(void)value;
	(void)err;
	(void)errlen;
	return strncmp(key, "x-", 2) ? 1 : 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	int fd;
	scene sc;
	scene_geom g;
	char err[1024] = "";

	if (!dir[0])
		make_dir();
	fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
	if (fd < 0 || (size && write(fd, data, size) != (ssize_t)size) ||
	    close(fd) < 0) {
		perror("fuzz_scene: writing the input");
		abort();
	}
	scene_defaults(&sc);
	if (scene_load_file(&sc, path, other_key, NULL, err, sizeof(err)) < 0) {
		if (!err[0] || strncmp(err, path, strlen(path)))
			abort(); /* a failure names the file */
		return 0;
	}
	if (sc.nwaves < 0 || sc.nwaves > SCENE_MAX_WAVES)
		abort();
	err[0] = '\0';
	if (scene_geom_init(&g, &sc, 16, 12, 9, err, sizeof(err)) < 0) {
		if (!err[0])
			abort();
		return 0;
	}
	for (int k = 0; k < sc.nwaves; k++) {
		scene_wave_k wk;

		scene_wave_derive(&sc.waves[k], &wk);
		(void)scene_wave_time_phase(&wk, sc.time);
	}
	return 0;
}
