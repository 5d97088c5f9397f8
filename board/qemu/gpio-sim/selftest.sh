#!/bin/sh
# Proves gpio-sim on the qemu board: builds the modules (build.sh) and a
# static probe linked with libgpiod.a and reflect's buttons modules, boots
# the guest, and there loads irq_sim and gpio-sim, creates a chip through
# configfs, checks that writing pull-up/pull-down to sim_gpioK/pull changes
# the value libgpiod reads, and runs the buttons scenario of gpioprobe.c
# (debounce, repeat, polarity, queue overflow, busy/out-of-range/missing
# faults, chip removal while held); then keys_evdev.c's reader on a uinput
# device standing in for a gpio-keys board.
#
#   sh board/qemu/gpio-sim/selftest.sh [OUTDIR]
#
# OUTDIR defaults to build/gpio-sim-selftest (console log: OUTDIR/serial.log);
# the modules are cached in build/gpio-sim.  Exit 0 when everything passed.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
out=${1:-$root/build/gpio-sim-selftest}
mods=$root/build/gpio-sim

# The guest's kernel, as the board chooses it (BOARD_KVER overrides).
kver=$(cd "$here/.." && python3 -c 'import kernel; print(kernel.kernel_version())')
sh "$here/build.sh" "$mods" "$kver"

mkdir -p "$out"
[ -f /usr/lib/x86_64-linux-gnu/libgpiod.a ] ||
	{ echo "gpio-sim selftest: libgpiod.a missing (apt-get install libgpiod-dev)" >&2; exit 1; }
${CC:-cc} -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -O2 -Wall -Wextra \
	-Werror -Wshadow -static -I"$root/src" "$here/gpioprobe.c" \
	"$root"/src/input/*.c "$root"/src/base/*.c \
	-lgpiod -lm -o "$out/gpioprobe"

python3 "$here/../mkinitramfs.py" -o "$out/initramfs.cpio.gz" --fb vesa32 \
	--kver "$kver" --script "$here/guest.sh" --file "$out/gpioprobe" \
	--module uinput --module evdev \
	--file "$mods/irq_sim.ko:/lib/modules/extra/irq_sim.ko" \
	--file "$mods/gpio-sim.ko:/lib/modules/extra/gpio-sim.ko"
status=0
python3 "$here/../run.py" --fb vesa32 --kver "$kver" --initramfs "$out/initramfs.cpio.gz" \
	--out "$out" --timeout 240 || status=$?
grep -E 'gpio-sim selftest:|^(ok|FAIL) |passed:|FAILED:' "$out/serial.log" || true
if [ $status -ne 0 ]; then
	echo "gpio-sim selftest: FAILED (status $status, console: $out/serial.log)" >&2
	exit 1
fi
echo "gpio-sim selftest: passed"
