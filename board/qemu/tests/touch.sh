#!/bin/sh
# A touch panel on a real kernel: reflect on the qemu board's /dev/fb0
# with a uinput touchscreen (touch/uitouch.c) that the guest drives.
#
#   sh board/qemu/tests/touch.sh REFLECT_STATIC OUTDIR
#
# uinput and evdev are modules of Debian's kernel, loaded by the guest's
# /init.  One boot (vesa32); touch/guest.sh does the checks and says what
# it proves, one "ok"/"FAIL" line each on the console (OUTDIR/serial.log).
# Exit 0 when every check passed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "" "$@"

kver=$(cd "$board" && python3 -c 'import kernel; print(kernel.kernel_version())')
cc -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -O2 -Wall -Wextra -Werror -static \
	"$here/touch/uitouch.c" -o "$out/uitouch"
python3 "$board/mkinitramfs.py" -o "$out/initramfs.cpio.gz" --fb vesa32 --kver "$kver" \
	--script "$here/touch/guest.sh" --file "$reflect:/bin/reflect" \
	--file "$out/uitouch:/bin/uitouch" --file "$root/data/sky.png:/data/sky.png" \
	--module uinput --module evdev
status=0
python3 "$board/run.py" --fb vesa32 --initramfs "$out/initramfs.cpio.gz" --out "$out" \
	--timeout 400 || status=$?
grep -F "touch test: " "$out/serial.log" | sed 's/^.*touch test: /touch: /' >&2 || true
[ $status -eq 0 ] || { echo "touch: FAILED (status $status, console: $out/serial.log)" >&2; exit 1; }
echo "touch: passed"
