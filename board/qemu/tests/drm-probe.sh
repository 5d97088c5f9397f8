#!/bin/sh
# The DRM board proves itself: vkms built out of tree (vkms/build.sh),
# loaded in a guest without any other display, its card and connectors
# listed by the board's own probe (vkms/drmprobe.c), the console's
# framebuffer (/dev/fb0, the DRM fbdev emulation) there.
#
#   sh board/qemu/tests/drm-probe.sh REFLECT_STATIC OUTDIR
#
# REFLECT_STATIC is not used (the argument list is test.sh's).  Console
# log: OUTDIR/serial.log.  Exit 0 when everything passed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "" "$@"

kver=$(cd "$board" && python3 -c 'import kernel; print(kernel.kernel_version())')
sh "$board/vkms/build.sh" "$root/build/vkms" "$kver" >&2
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/vkms/drmprobe.c" -o "$out/drmprobe"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/fbprobe.c" -o "$out/fbprobe"
python3 "$board/mkinitramfs.py" -o "$out/initramfs.cpio.gz" --fb none --kver "$kver" \
	--script "$here/drm/probe-guest.sh" --file "$out/drmprobe" --file "$out/fbprobe" \
	--module drm_kms_helper --module drm_shmem_helper \
	--file "$root/build/vkms/vkms.ko:/lib/modules/extra/vkms.ko"
status=0
python3 "$here/drm/boot.py" --initramfs "$out/initramfs.cpio.gz" --out "$out" ||
	status=$?
grep -F "drm-probe: FAIL" "$out/serial.log" >&2 || true
[ $status -eq 0 ] || { echo "drm-probe: FAILED (status $status, console: $out/serial.log)" >&2; exit 1; }
echo "drm-probe: passed"
