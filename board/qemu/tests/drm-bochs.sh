#!/bin/sh
# reflect's DRM display on a second driver: bochs (QEMU's -device VGA),
# whose CRTC has no vblank interrupt (flip events come at once, so the
# frame loop's own clock paces), whose buffers are in VRAM and whose fbdev
# emulation draws into a shadow buffer:
#
#   sh board/qemu/tests/drm-bochs.sh REFLECT_STATIC OUTDIR
#
# The guest (drm/bochs-guest.sh) paints the sky on /dev/fb0, runs reflect
# --drm for 30 frames, then with calm water until SIGTERM, then with
# --keep, and checks that
# the CRTC shows the console's framebuffer in its mode, its bytes as
# before, after each.  The host compares QEMU's screendumps: the calm
# frame while running must be what reflect --image renders from the same
# sky, pixel for pixel, the screen after SIGTERM the screen before, and
# after a run with --keep the calm frame.
# Exit 0 when everything passed (or, for a program without --drm, at
# once).
set -eu
[ $# -ge 2 ] || { echo "usage: sh board/qemu/tests/drm-bochs.sh REFLECT_STATIC OUTDIR" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
board=$(cd "$here/.." && pwd)
root=$(cd "$board/../.." && pwd)
reflect=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
out=$2
size=640x480
mkdir -p "$out"
out=$(cd "$out" && pwd)
if ! "$reflect" --help | grep -q -- '--drm'; then
	echo "drm-bochs: skipped ($reflect has no --drm)"
	exit 0
fi
cmp_py="python3 $here/fbdev/fbcompare.py"

cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/vkms/drmprobe.c" -o "$out/drmprobe"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/fbprobe.c" -o "$out/fbprobe"
python3 "$here/drm/sky.py" "$root/data/sky.png" "$size" 120 "$out/sky.png"
$cmp_py ppm "$out/sky.png" "$out/sky.ppm"
"$reflect" --image "$out/sky.png" --waves none --out "$out/calm.png"
$cmp_py ppm "$out/calm.png" "$out/calm.ppm"
python3 "$board/mkinitramfs.py" -o "$out/initramfs.cpio.gz" --fb bochs \
	--script "$here/drm/bochs-guest.sh" --file "$out/drmprobe" --file "$out/fbprobe" \
	--file "$reflect:/bin/reflect" --file "$out/sky.ppm"
status=0
python3 "$board/run.py" --fb "bochs:$size" --initramfs "$out/initramfs.cpio.gz" \
	--out "$out" --timeout 150 || status=$?
grep -E "drm-bochs: (FAIL|console)" "$out/serial.log" >&2 || true
ok=yes
[ $status -eq 0 ] || { echo "drm-bochs: the guest reported status $status (console: $out/serial.log)" >&2; ok=no; }
for d in before running after keep; do
	[ -f "$out/$d.ppm" ] || { echo "drm-bochs: no dump $d.ppm" >&2; ok=no; }
done
if [ $ok = yes ]; then
	$cmp_py same "$out/before.ppm" "$out/sky.ppm" ||
		{ echo "drm-bochs: the painted screen is not the sky" >&2; ok=no; }
	$cmp_py same "$out/running.ppm" "$out/calm.ppm" ||
		{ echo "drm-bochs: the running screen is not reflect --image's calm frame" >&2; ok=no; }
	$cmp_py same "$out/after.ppm" "$out/before.ppm" ||
		{ echo "drm-bochs: the screen after SIGTERM is not the screen before" >&2; ok=no; }
	$cmp_py same "$out/keep.ppm" "$out/calm.ppm" ||
		{ echo "drm-bochs: after --keep the screen is not the calm frame" >&2; ok=no; }
fi
[ $ok = yes ] || { echo "drm-bochs: FAILED" >&2; exit 1; }
echo "drm-bochs: all passed"
