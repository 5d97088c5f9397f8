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
#include <stdint.h>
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

/* The button timings in milliseconds and repeats per second become the
 * nanoseconds the buttons count in, rounded to the nearest. */
TEST(options_button_timings_in_ns)
{
	static const struct {
		const char *opt, *value;
		int ok;
		int64_t debounce, delay, interval;
	} cases[] = {
		{"--debounce", "2.5", 1, 2500000, -1, -1},
		{"--debounce", "0", 1, 0, -1, -1},
		{"--debounce", "10000", 1, 10000000000LL, -1, -1},
		{"--debounce", "10001", 0, 0, 0, 0},
		{"--repeat-delay", "400", 1, -1, 400000000, -1},
		{"--repeat-delay", "-1", 0, 0, 0, 0},
		{"--repeat-rate", "3", 1, -1, -1, 333333333},
		{"--repeat-rate", "0.5", 1, -1, -1, 2000000000},
		{"--repeat-rate", "1000", 1, -1, -1, 1000000},
		{"--repeat-rate", "0", 1, -1, -1, 0},
		{"--repeat-rate", "0.001", 0, 0, 0, 0},
		{"--repeat-rate", "1001", 0, 0, 0, 0},
	};
	static options o;

	for (size_t k = 0; k < ARRAY_LEN(cases); k++) {
		char arg0[] = "reflect", err[256] = "";
		char *argv[] = {arg0, (char *)(uintptr_t)cases[k].opt,
				(char *)(uintptr_t)cases[k].value, NULL};
		int rc = options_parse(&o, 3, argv, err, sizeof(err));

		if (!cases[k].ok) {
			CHECKF(rc == OPT_EXIT_USAGE && err[0], "%s %s: rc %d",
			       cases[k].opt, cases[k].value, rc);
			continue;
		}
		CHECKF(rc == 0, "%s %s: %s", cases[k].opt, cases[k].value, err);
		CHECKF(cases[k].debounce < 0 || o.timing.debounce_ns == cases[k].debounce,
		       "%s %s: debounce %lld ns", cases[k].opt, cases[k].value,
		       (long long)o.timing.debounce_ns);
		CHECKF(cases[k].delay < 0 || o.timing.repeat_delay_ns == cases[k].delay,
		       "%s %s: delay %lld ns", cases[k].opt, cases[k].value,
		       (long long)o.timing.repeat_delay_ns);
		CHECKF(cases[k].interval < 0 ||
			       o.timing.repeat_interval_ns == cases[k].interval,
		       "%s %s: interval %lld ns", cases[k].opt, cases[k].value,
		       (long long)o.timing.repeat_interval_ns);
	}
}
