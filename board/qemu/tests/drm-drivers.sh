#!/bin/sh
# reflect's DRM display on drivers other than vkms, whose screens QEMU can
# dump:
#
#   sh board/qemu/tests/drm-drivers.sh REFLECT_STATIC OUTDIR [CONFIG...]
#
# One boot per driver (CONFIG defaults to both), the mode 640x480:
#   bochs    QEMU's -device VGA: buffers in VRAM
#   virtio   virtio-gpu-pci: buffers in guest memory, flushed to the host
# Neither has a vblank interrupt (flip events come at once, so the frame
# loop's own clock paces), and both fbdev emulations draw into a shadow
# buffer.  The guest (drm/drivers-guest.sh) paints the sky on /dev/fb0,
# runs reflect --drm for 30 frames, the same without --drm (the default
# on a DRM fbdev emulation), then with calm water until SIGTERM,
# then with --keep, and checks that the CRTC shows the console's
# framebuffer in its mode, its bytes as before, after the first two.  The
# host compares QEMU's screendumps: the calm frame while running must be
# what reflect --image renders from the same sky, pixel for pixel, the
# screen after SIGTERM the screen before, and after --keep the calm frame.
# Exit 0 when everything passed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "[CONFIG...]" "$@"
shift 2
configs=${*:-bochs virtio}
size=640x480
cmp_py="python3 $here/fbdev/fbcompare.py"

cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/vkms/drmprobe.c" -o "$out/drmprobe"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/fbprobe.c" -o "$out/fbprobe"
python3 "$here/drm/sky.py" "$root/data/sky.png" "$size" 120 "$out/sky.png"
$cmp_py ppm "$out/sky.png" "$out/sky.ppm"
"$reflect" --image "$out/sky.png" --waves none --out "$out/calm.png"
$cmp_py ppm "$out/calm.png" "$out/calm.ppm"
files="--script $here/drm/drivers-guest.sh --file $out/drmprobe --file $out/fbprobe
	--file $reflect:/bin/reflect --file $out/sky.ppm"

failed=""
for cfg in $configs; do
	dir=$out/$cfg
	rm -rf "$dir"
	mkdir -p "$dir"
	status=0
	case $cfg in
	bochs)
		# shellcheck disable=SC2086 # $files is a list of options
		python3 "$board/mkinitramfs.py" -o "$dir/initramfs.cpio.gz" --fb bochs $files
		python3 "$board/run.py" --fb "bochs:$size" --initramfs "$dir/initramfs.cpio.gz" \
			--out "$dir" --timeout 150 || status=$?
		;;
	virtio)
		# shellcheck disable=SC2086
		python3 "$board/mkinitramfs.py" -o "$dir/initramfs.cpio.gz" --fb none $files \
			--module virtio_pci --module virtio_gpu
		python3 "$here/drm/boot.py" --initramfs "$dir/initramfs.cpio.gz" --out "$dir" \
			--device "virtio-gpu-pci,xres=${size%x*},yres=${size#*x}" || status=$?
		;;
	*) echo "drm-drivers: unknown configuration $cfg" >&2; exit 2 ;;
	esac
	grep -E "drm-drivers: (FAIL|console)" "$dir/serial.log" >&2 || true
	ok=yes
	[ $status -eq 0 ] ||
		{ echo "drm-drivers: $cfg: the guest reported status $status (console: $dir/serial.log)" >&2; ok=no; }
	for d in before running after keep; do
		[ -f "$dir/$d.ppm" ] || { echo "drm-drivers: $cfg: no dump $d.ppm" >&2; ok=no; }
	done
	if [ $ok = yes ]; then
		$cmp_py same "$dir/before.ppm" "$out/sky.ppm" ||
			{ echo "drm-drivers: $cfg: the painted screen is not the sky" >&2; ok=no; }
		$cmp_py same "$dir/running.ppm" "$out/calm.ppm" ||
			{ echo "drm-drivers: $cfg: the running screen is not reflect --image's calm frame" >&2; ok=no; }
		$cmp_py same "$dir/after.ppm" "$dir/before.ppm" ||
			{ echo "drm-drivers: $cfg: the screen after SIGTERM is not the screen before" >&2; ok=no; }
		$cmp_py same "$dir/keep.ppm" "$out/calm.ppm" ||
			{ echo "drm-drivers: $cfg: after --keep the screen is not the calm frame" >&2; ok=no; }
	fi
	if [ $ok = yes ]; then
		echo "drm-drivers: $cfg: ok"
	else
		echo "drm-drivers: $cfg: FAILED" >&2
		failed="$failed $cfg"
	fi
done
[ -z "$failed" ] || { echo "drm-drivers: failed:$failed" >&2; exit 1; }
echo "drm-drivers: all passed ($configs)"
