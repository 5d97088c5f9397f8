#!/bin/sh
# reflect on a DRM/KMS device (the DRM display, src/display/drm.c), on
# vkms in a guest with no other display:
#
#   sh board/qemu/tests/drm.sh REFLECT_STATIC OUTDIR [WxH [ROWS [FRAMES]]]
#
# The mode is WxH (default 640x480, vkms's smallest; video=Virtual-1:WxH),
# the sky data/sky.png's sky stretched over all but ROWS rows (default 24:
# little water, so that an emulated CPU renders a frame within a vblank;
# drm/sky.py) and painted on the console's framebuffer through /dev/fb0.  In the guest (drm/guest.sh): reflect --drm --frames FRAMES
# (default 60) --fps 60 while drmprobe captures the CRC of every frame the
# CRTC shows after each vblank; then SIGTERM, SIGINT and a crash while
# running, another DRM master, bad devices; after each, the CRTC must show
# the console's framebuffer in the mode it had, its bytes as before.  The
# host then checks the captures (drm/frames.py) against what the same
# REFLECT_STATIC renders with --image for the same times: every frame
# pixel-exact, none mixed, in order.  Exit 0 when everything passed.
set -eu
[ $# -ge 2 ] || { echo "usage: sh board/qemu/tests/drm.sh REFLECT_STATIC OUTDIR [WxH [ROWS [FRAMES]]]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
board=$(cd "$here/.." && pwd)
root=$(cd "$board/../.." && pwd)
reflect=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
out=$2
size=${3:-640x480}
rows=${4:-24}
frames=${5:-60}
mkdir -p "$out"
out=$(cd "$out" && pwd)
# A program without the DRM display has nothing to test here.
if ! "$reflect" --help | grep -q -- '--drm'; then
	echo "drm: skipped ($reflect has no --drm)"
	exit 0
fi

kver=$(cd "$board" && python3 -c 'import kernel; print(kernel.kernel_version())')
sh "$board/vkms/build.sh" "$root/build/vkms" "$kver" >&2
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/vkms/drmprobe.c" -o "$out/drmprobe"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/fbprobe.c" -o "$out/fbprobe"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -O2 -Wall -Wextra -Werror \
	-I"$root/src" "$board/vkms/framehash.c" "$root/src/pixels/image.c" \
	"$root/src/pixels/canvas.c" "$root/src/pixels/memfb.c" "$root/src/base/err.c" \
	-lpng -lz -o "$out/framehash"

# The sky and the frames reflect must show, rendered here.
python3 "$here/drm/sky.py" "$root/data/sky.png" "$size" "$rows" "$out/sky.png"
python3 "$here/fbdev/fbcompare.py" ppm "$out/sky.png" "$out/sky.ppm"
rm -rf "$out/ref"
mkdir -p "$out/ref"
"$reflect" --image "$out/sky.png" --frames $((frames * 4)) --fps 60 --out "$out/ref/"
"$out/framehash" "$out/sky.png" > "$out/sky.hash"
"$out/framehash" "$out"/ref/*.png > "$out/ref.hash"

python3 "$board/mkinitramfs.py" -o "$out/initramfs.cpio.gz" --fb none --kver "$kver" \
	--script "$here/drm/guest.sh" --file "$out/drmprobe" --file "$out/fbprobe" \
	--file "$reflect:/bin/reflect" --file "$out/sky.ppm" \
	--module drm_kms_helper --module drm_shmem_helper \
	--file "$root/build/vkms/vkms.ko:/lib/modules/extra/vkms.ko"
status=0
python3 "$here/drm/boot.py" --initramfs "$out/initramfs.cpio.gz" --out "$out" \
	--append "video=Virtual-1:$size drmtest.frames=$frames" || status=$?
grep -E "drm-test: (FAIL|console|flips)" "$out/serial.log" >&2 || true
ok=yes
[ $status -eq 0 ] || { echo "drm: the guest reported status $status (console: $out/serial.log)" >&2; ok=no; }
python3 "$here/drm/frames.py" "$out/serial.log" "$out/sky.hash" "$out/ref.hash" "$frames" || ok=no
[ $ok = yes ] || { echo "drm: FAILED" >&2; exit 1; }
echo "drm: all passed ($size, $frames frames)"
