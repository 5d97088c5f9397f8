#!/bin/sh
# GPIO buttons on a real kernel: reflect on the qemu board's /dev/fb0 with
# its buttons on gpio-sim lines, pressed by the host through sysfs.
#
#   sh board/qemu/tests/gpio.sh REFLECT_STATIC OUTDIR
#
# Builds irq_sim.ko and gpio-sim.ko (board/qemu/gpio-sim/build.sh, cached in
# build/gpio-sim), one initramfs with reflect, the bundled sky padded to the
# screen, gpio/guest.sh and gpio/ctl.sh, and boots it once (vesa32,
# 800x600 XRGB8888).  gpio/host.py then drives the whole test and says what
# it proves, one "ok"/"FAIL" line per check; the expected screens are
# rendered on this host with the same REFLECT_STATIC and --image.
# Exit 0 when every check passed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "" "$@"

kver=$(cd "$board" && python3 -c 'import kernel; print(kernel.kernel_version())')
sh "$board/gpio-sim/build.sh" "$root/build/gpio-sim" "$kver" >&2
exec python3 "$here/gpio/host.py" --reflect "$reflect" --out "$out" --kver "$kver" \
	--modules "$root/build/gpio-sim" --sky "$root/data/sky.png"
