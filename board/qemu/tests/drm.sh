#!/bin/sh
# reflect on a DRM/KMS device (the DRM display, src/display/drm.c), on
# vkms in a guest with no other display:
#
#   sh board/qemu/tests/drm.sh REFLECT_STATIC OUTDIR [CONFIG...]
#
# One boot per configuration (CONFIG defaults to both):
#   xrgb8888  the console's framebuffer at 32 bpp: reflect's buffers XRGB8888
#   rgb565    the console at 16 bpp (video=...-16): reflect's buffers RGB565
# The mode is 640x480 (vkms's smallest; video=Virtual-1:640x480), the sky
# data/sky.png's sky stretched over all but 24 rows (little water, so that
# an emulated CPU renders a frame within a vblank; drm/sky.py) and painted
# on the console's framebuffer through /dev/fb0.  In the guest
# (drm/guest.sh): the display's flips alone (vkms/drmflip.c: atomic and
# legacy, at the mode's rate, a late frame not queued), reflect --drm --frames 60 --fps 60 while drmprobe hashes
# every frame the CRTC shows after each vblank; the same without --drm
# (the default on a DRM fbdev emulation), by default and with --drm after
# --paint of another sky (drm/sky.py with more water: the frames those of
# that sky, the painted sky left at exit and after SIGTERM), with the sky
# read from the
# CRTC's framebuffer (/dev/fb0 hidden; drmflip sky: the same bytes as
# through /dev/fb0); --fb forcing fbdev; --stats figures of both paths
# (docs/accuracy.md); then SIGTERM, a console switch and a crash while
# running, another DRM master, bad devices, the card missing, not
# permitted (a user without access to the card) and without a connected
# connector (forced off through sysfs): with --drm a one-line error, by
# default fbdev with a one-line warning.  After each, the CRTC must show
# the console's framebuffer in the mode it had, its bytes as before.  The
# host then checks the captures (drm/frames.py) against what the same
# REFLECT_STATIC renders with --image for the same times: every frame
# pixel-exact, none mixed, in order.  Exit 0 when everything passed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "[CONFIG...]" "$@"
shift 2
configs=${*:-xrgb8888 rgb565}
size=640x480 rows=24 frames=60

kver=$(cd "$board" && python3 -c 'import kernel; print(kernel.kernel_version())')
sh "$board/vkms/build.sh" "$root/build/vkms" "$kver" >&2
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/vkms/drmprobe.c" -o "$out/drmprobe"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/fbprobe.c" -o "$out/fbprobe"
cc -std=c11 -O2 -Wall -Wextra -Werror -static \
	"$here/fbdev/fbtool.c" -o "$out/fbtool"
# drmflip drives the DRM display itself: linked against the library the
# Makefile built beside REFLECT_STATIC, so it takes whatever the display
# calls (a list of files here went stale).
lib=$(dirname "$reflect")/libreflect.a
[ -f "$lib" ] || { echo "drm.sh: no $lib (make builds it with REFLECT_STATIC)" >&2; exit 1; }
cc -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -D_FILE_OFFSET_BITS=64 -O2 -Wall -Wextra -Werror -static \
	-I"$root/src" "$board/vkms/drmflip.c" "$lib" -o "$out/drmflip"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -O2 -Wall -Wextra -Werror \
	-I"$root/src" "$board/vkms/framehash.c" "$root/src/pixels/image.c" \
	"$root/src/pixels/canvas.c" "$root/src/pixels/memfb.c" "$root"/src/base/*.c \
	-lpng -lz -o "$out/framehash"

# The captures' check (drm/frames.py), the text console allowed as the
# last frame (the guest's tty1 is empty: black).
frames() { python3 "$here/drm/frames.py" --text "$size" "$@"; }

failed=""
for cfg in $configs; do
	case $cfg in
	xrgb8888) video=$size bits="" ;;
	rgb565) video=$size-16 bits=5,6,5 ;;
	*) echo "drm: unknown configuration $cfg" >&2; exit 2 ;;
	esac
	dir=$out/$cfg
	rm -rf "$dir"
	mkdir -p "$dir/ref"
	# The sky and the frames reflect must show, rendered here.
	python3 "$here/drm/sky.py" "$root/data/sky.png" "$size" "$rows" "$dir/sky.png" $bits
	python3 "$here/fbdev/fbcompare.py" ppm "$dir/sky.png" "$dir/sky.ppm"
	"$reflect" --image "$dir/sky.png" --format "$cfg" --frames $((frames * 4)) \
		--fps 60 --out "$dir/ref/"
	"$out/framehash" "$dir/sky.png" > "$dir/sky.hash"
	"$out/framehash" "$dir"/ref/*.png > "$dir/ref.hash"
	# The sky --paint puts on the console, and its frames.
	mkdir -p "$dir/ref-paint"
	python3 "$here/drm/sky.py" "$root/data/sky.png" "$size" $((rows + 8)) "$dir/paint.png" $bits
	python3 "$here/fbdev/fbcompare.py" ppm "$dir/paint.png" "$dir/paint.ppm"
	"$reflect" --image "$dir/paint.png" --format "$cfg" --frames $((frames * 4)) \
		--fps 60 --out "$dir/ref-paint/"
	"$out/framehash" "$dir/sky.png" "$dir/paint.png" > "$dir/paint.hash"
	"$out/framehash" "$dir"/ref-paint/*.png > "$dir/ref-paint.hash"
	python3 "$board/mkinitramfs.py" -o "$dir/initramfs.cpio.gz" --fb none --kver "$kver" \
		--script "$here/drm/guest.sh" --file "$out/drmprobe" --file "$out/fbprobe" \
		--file "$out/fbtool" --file "$out/drmflip" --file "$reflect:/bin/reflect" --file "$dir/sky.ppm" \
		--file "$dir/paint.png" --file "$dir/paint.ppm" \
		--module drm_kms_helper --module drm_shmem_helper \
		--file "$root/build/vkms/vkms.ko:/lib/modules/extra/vkms.ko"
	status=0
	python3 "$here/drm/boot.py" --initramfs "$dir/initramfs.cpio.gz" --out "$dir" \
		--append "video=Virtual-1:$video drmtest.frames=$frames drmtest.fmt=$cfg" ||
		status=$?
	grep -E "drm-test: (FAIL|console)|frames: stats" "$dir/serial.log" >&2 || true
	ok=yes
	[ $status -eq 0 ] ||
		{ echo "drm: $cfg: the guest reported status $status (console: $dir/serial.log)" >&2; ok=no; }
	frames "$dir/serial.log" "$dir/sky.hash" "$dir/ref.hash" "$frames" || ok=no
	# The default's runs need only show that reflect flips its own
	# frames there (FRAMES 3: at least one seen), not how many a busy
	# host lets through.
	for tag in capdefault capnofb; do
		frames "$dir/serial.log" "$dir/sky.hash" "$dir/ref.hash" 3 $tag || ok=no
	done
	# after --paint: the painted sky's frames (before them, the console's
	# sky or the painted one)
	frames "$dir/serial.log" "$dir/paint.hash" "$dir/ref-paint.hash" 3 cappaint || ok=no
	if [ $ok = yes ]; then
		echo "drm: $cfg: ok"
	else
		echo "drm: $cfg: FAILED" >&2
		failed="$failed $cfg"
	fi
done
[ -z "$failed" ] || { echo "drm: failed:$failed" >&2; exit 1; }
echo "drm: all passed ($configs)"
