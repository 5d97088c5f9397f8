/*
 * fuzz_scene.c - the scene-file reader and the option table on arbitrary
 * bytes.
 *
 * The input is written to a file and parsed as `reflect --scene FILE`
 * would parse it, so the `key = value` syntax, every scene key and every
 * program key a file may set run.  A refused file must say so in one line
 * that starts with the file's name; a file that parses must give a scene
 * that scene_geom_init either fits to a small screen or refuses with a
 * message; a fitted scene's waves derive their constants and time phases.
 */
#include "fuzz.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/options.h"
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

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static options o; /* large: a copy of the file's text */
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
	char arg0[] = "reflect", arg1[] = "--scene";
	char *argv[] = {arg0, arg1, path, NULL};
	int rc = options_parse(&o, 3, argv, err, sizeof(err));
	if (rc != 0) {
		if (!err[0] || strncmp(err, path, strlen(path)) ||
		    strchr(err, '\n'))
			abort(); /* a failure names the file, in one line */
		return 0;
	}
	sc = o.sc;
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
