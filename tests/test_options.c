/*
 * test_options.c - string values from a scene file outlive
 * the file's reading.
 *
 * A scene file's values once lived in the reader's line buffer, and
 * options kept the pointer, so `gpio-chip = gpiochip0` in a scene file came
 * out as "" ("reflect: buttons: : no such GPIO chip", found with
 * board/raspberrypi/reflect.scene); now the file's text is kept in the
 * options.  Every string-valued key is checked after options_parse()
 * returned, and after the stack has been reused.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <unistd.h>

#include "app/options.h"
#include "test.h"

/* Overwrites the stack where the loader's buffers were. */
static void __attribute__((noinline)) scribble(void)
{
	volatile char junk[8192];

	for (size_t i = 0; i < sizeof(junk); i++)
		junk[i] = 'x';
}

TEST(options_scene_file_strings_outlive_the_file)
{
	static const char text[] =
		"gpio-chip = pinctrl-bcm2711   # a label\n"
		"fb = /dev/fb1\n"
		"paint = /usr/local/share/reflect/sky.png\n"
		"input = /dev/input/by-path/platform-reflect-buttons-event\n"
		"button = height-up=17\n"
		"button = pause=GPIO16,no-pull\n"
		"buttons-optional = yes\n";
	char path[] = "/tmp/reflect-test-XXXXXX";
	char a0[] = "reflect", a1[] = "--scene", a3[] = "--gpio-chip", a4[] = "gpiochip4";
	char *argv[] = { a0, a1, path, NULL };
	char err[512];
	options o;
	int fd = mkstemp(path);

	REQUIRE(fd >= 0);
	REQUIRE(write(fd, text, sizeof(text) - 1) == (ssize_t)(sizeof(text) - 1));
	close(fd);
	CHECKF(options_parse(&o, 3, argv, err, sizeof(err)) == 0, "%s", err);
	unlink(path);
	scribble();
	CHECKF(o.gpio_chip && !strcmp(o.gpio_chip, "pinctrl-bcm2711"), "gpio-chip '%s'",
	       o.gpio_chip ? o.gpio_chip : "(null)");
	CHECKF(o.fb && !strcmp(o.fb, "/dev/fb1"), "fb '%s'", o.fb ? o.fb : "(null)");
	CHECKF(o.paint && !strcmp(o.paint, "/usr/local/share/reflect/sky.png"), "paint '%s'",
	       o.paint ? o.paint : "(null)");
	CHECKF(o.keys && !strcmp(o.keys, "/dev/input/by-path/platform-reflect-buttons-event"),
	       "input '%s'", o.keys ? o.keys : "(null)");
	CHECK(o.nbuttons == 2 && o.buttons[0].offset == 17 &&
	      !strcmp(o.buttons[1].line, "GPIO16") && o.buttons[1].offset == -1 &&
	      o.buttons[1].bias == BUTTONS_BIAS_DISABLE);
	CHECK(o.buttons_optional == 1);

	/* the command line still wins over the file */
	{
		char *argv2[] = { a0, a1, path, a3, a4, NULL };

		fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0600);
		REQUIRE(fd >= 0);
		REQUIRE(write(fd, text, sizeof(text) - 1) == (ssize_t)(sizeof(text) - 1));
		close(fd);
		CHECKF(options_parse(&o, 5, argv2, err, sizeof(err)) == 0, "%s", err);
		unlink(path);
		scribble();
		CHECK(o.gpio_chip && !strcmp(o.gpio_chip, "gpiochip4"));
		CHECK(o.fb && !strcmp(o.fb, "/dev/fb1"));
	}
}
