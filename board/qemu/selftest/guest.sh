# Guest half of selftest.sh, run as /test.sh.  EXPECT (W H BPP R G B) is
# prepended by selftest.sh.  Exit status names the first failed step.
set -u
echo "selftest: fb=$BOARD_FB expecting $EXPECT"
fbprobe info
# shellcheck disable=SC2086 # EXPECT is six words on purpose
fbprobe expect $EXPECT || exit 3
# gpio-sim tests need configfs where libgpiod's tools and the docs expect it.
grep -q ' /sys/kernel/config configfs ' /proc/mounts || exit 16

# Guest-driven: paint, read back, dump; save the screen, overpaint it,
# restore it from the saved copy.
fbprobe paint xy || exit 4
fbprobe check xy || exit 5
board dump sky || exit 6
fbprobe save /tmp/sky.raw || exit 7
fbprobe paint inv || exit 8
fbprobe check inv || exit 9
board dump painted || exit 10
fbprobe load /tmp/sky.raw || exit 11
fbprobe check xy || exit 12
board dump restored || exit 13

# Host-driven: selftest/host.py sends commands and takes dumps itself.
board serve || exit 14
fbprobe check xy || exit 15
# show: a PPM onto the screen, channels cut to the native bits.
fbprobe show /data/sample.ppm || exit 17
board dump shown || exit 18
echo "selftest: guest side passed"
exit 0
