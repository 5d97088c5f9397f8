#!/bin/sh
# reflect's arm64 build on a real arm64 kernel: Debian's linux-image-*-arm64
# (the amd64 guest's version) under qemu-system-aarch64 -M virt, a
# Cortex-A72, with virtio-gpu's DRM fbdev emulation as /dev/fb0:
#
#   sh board/qemu/tests/arm64.sh REFLECT_STATIC OUTDIR [CONFIG...]
#
# REFLECT_STATIC is this machine's build: it renders the expected screens
# (tests/arm.sh proves the two architectures render byte for byte the
# same).  The guest runs build/aarch64/reflect-static, made here with
# make CROSS=aarch64-linux-gnu (a no-op after tests/arm.sh), with the
# board's probes cross-compiled beside it.  Configurations (default
# virtio and probe):
#   virtio   virtio-gpu 480x320, one page, 2 CPUs (so 2 render threads):
#            fbdev/guest.sh's basic steps
#            (sky, calm, waves, SIGTERM while running, a second reflect
#            refused), more frames at fixed times (moments), signals
#            (INT, HUP, SEGV, ABRT, TERM twice), console switches (vt);
#            the dumps compared pixel for pixel with what REFLECT_STATIC
#            renders with --image, the screen after SIGTERM byte for byte
#            the screen before
#   probe    the same device with drm_kms_helper.drm_fbdev_overalloc=200
#            (arm64/probe.sh): two pages, a pan to the second succeeds,
#            and what is written there is never shown (board/qemu/README.md);
#            then the basic steps again, reflect keeping to one page
#   race     fbdev/guest.sh's race set on 2 CPUs, --threads 4, with and
#            without --single-buffer: SIGQUIT, SIGABRT, SIGSEGV, SIGTERM
#            twice at random moments, $FBTEST_TRIES times each (default
#            3 here), the screen restored byte for byte every time
# Exit 0 when everything passed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "[CONFIG...]" "$@"
shift 2
configs=${*:-virtio probe}
cmp_py="python3 $here/fbdev/fbcompare.py"
size=480x320
moments="0.7 4.1 9.3"

# The guest's programs: reflect from the cross build tests/arm.sh uses,
# the probes compiled the same way as for the amd64 guest.
if ! MAKEFLAGS="" make -C "$root" CROSS=aarch64-linux-gnu build/aarch64/reflect-static \
	>"$out/build.log" 2>&1; then
	tail -n 20 "$out/build.log" >&2
	echo "arm64: make CROSS=aarch64-linux-gnu build/aarch64/reflect-static failed" >&2
	exit 1
fi
guest_reflect=$root/build/aarch64/reflect-static
xcc="aarch64-linux-gnu-gcc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static"
$xcc "$board/fbprobe.c" -o "$out/fbprobe"
$xcc "$here/fbdev/fbtool.c" -o "$out/fbtool"
files="--file $out/fbprobe --file $out/fbtool --file $guest_reflect:/bin/reflect --file $root/data/sky.png"

# basic_checks: the dumps of fbdev/guest.sh's basic and moments steps
basic_checks() {
	$cmp_py paint "$root/data/sky.png" "$size" "$dir/sky-expected.png"
	"$reflect" --image "$dir/sky-expected.png" --waves none --out "$dir/calm-expected.png"
	"$reflect" --image "$dir/sky-expected.png" --time 2.5 --out "$dir/waves-expected.png"
	for e in sky calm waves; do
		$cmp_py ppm "$dir/$e-expected.png" "$dir/$e-expected.ppm"
	done
	sky=$dir/sky-expected.ppm calm=$dir/calm-expected.ppm
	same "$cfg" sky "$sky"
	same "$cfg" calm "$calm"
	same "$cfg" waves "$dir/waves-expected.ppm"
	same "$cfg" before "$sky"
	same "$cfg" running "$calm"
	[ -f "$dir/after.ppm" ] && $cmp_py same "$dir/after.ppm" "$dir/before.ppm" ||
		bad "$cfg" "the screen after SIGTERM is not the screen before"
}

failed=""
bad() {
	echo "arm64: $1: FAIL: $2" >&2
	ok=no
}
# same NAME DUMP EXPECTED: OUT/CFG/DUMP.ppm shows EXPECTED
same() {
	[ -f "$dir/$2.ppm" ] || { bad "$1" "no dump $2.ppm"; return; }
	$cmp_py same "$dir/$2.ppm" "$3" || bad "$1" "$2.ppm is not $(basename "$3")"
}
# boot INITRAMFS APPEND [CPUS]: one guest; its failed checks shown
boot() {
	status=0
	python3 "$board/run.py" --arch arm64 --fb "virtio:$size" --initramfs "$1" \
		--out "$dir" --timeout 300 --boot-timeout 120 --smp "${3:-1}" \
		--append "$2" || status=$?
	grep -E "^(fbdev|probe)-test: FAIL" "$dir/serial.log" >&2 || true
	[ $status -eq 0 ] || bad "$cfg" "the guest reported status $status (console: $dir/serial.log)"
}

for cfg in $configs; do
	dir=$out/$cfg
	rm -rf "$dir"
	mkdir -p "$dir"
	ok=yes
	case $cfg in
	virtio)
		sets="basic moments signals vt"
		# shellcheck disable=SC2086 # $files is a list of options
		python3 "$board/mkinitramfs.py" --arch arm64 -o "$out/virtio.cpio.gz" \
			--script "$here/fbdev/guest.sh" $files
		boot "$out/virtio.cpio.gz" "fbtest.cfg=virtio fbtest.sets=$(echo "$sets" | tr ' ' ,) fbtest.moments=$(echo "$moments" | tr ' ' ,)" 2
		basic_checks
		for t in $moments; do
			"$reflect" --image "$dir/sky-expected.png" --time "$t" --out "$dir/frame-$t-expected.png"
			same "$cfg" "frame-$t" "$dir/frame-$t-expected.png"
		done
		same "$cfg" back "$calm"
		$cmp_py differ "$dir/away.ppm" "$calm" ||
			bad "$cfg" "switched away, the screen still shows reflect"
		[ ! -f "$dir/waves.ppm" ] || $cmp_py png "$dir/waves.ppm" "$dir/screen.png"
		;;
	probe)
		# shellcheck disable=SC2086 # $files is a list of options
		python3 "$board/mkinitramfs.py" --arch arm64 -o "$out/probe.cpio.gz" \
			--script "$here/arm64/probe.sh" --file "$here/fbdev/guest.sh:/fbdev-guest.sh" \
			$files --module drm_kms_helper=drm_fbdev_overalloc=200
		boot "$out/probe.cpio.gz" "fbtest.cfg=virtio2 fbtest.sets=basic"
		basic_checks
		pat="python3 $board/ppmcheck.py pattern"
		for d in page0:xy page0-again:xy; do
			[ -f "$dir/${d%:*}.ppm" ] && $pat "$dir/${d%:*}.ppm" "$size" 8,8,8 "${d#*:}" ||
				bad "$cfg" "${d%:*}.ppm is not fbprobe's ${d#*:} pattern"
		done
		# Measured: writes to the second page never reach the device.
		if [ -f "$dir/page1.ppm" ] && $pat "$dir/page1.ppm" "$size" 8,8,8 inv >/dev/null; then
			bad "$cfg" "the second page shows what was written there: double buffering by panning could work now (board/qemu/README.md)"
		fi
		;;
	race)
		# shellcheck disable=SC2086 # $files is a list of options
		python3 "$board/mkinitramfs.py" --arch arm64 -o "$out/race.cpio.gz" \
			--script "$here/fbdev/guest.sh" $files
		boot "$out/race.cpio.gz" "fbtest.cfg=race fbtest.sets=race fbtest.tries=${FBTEST_TRIES:-3}" 2
		grep -F "fbdev-test: race:" "$dir/serial.log" || true
		$cmp_py paint "$root/data/sky.png" "$size" "$dir/sky-expected.png"
		same "$cfg" race "$dir/sky-expected.png"
		;;
	*) echo "arm64: unknown configuration $cfg" >&2; exit 2 ;;
	esac
	if [ $ok = yes ]; then
		echo "arm64: $cfg: ok"
	else
		echo "arm64: $cfg: FAILED" >&2
		failed="$failed $cfg"
	fi
done
[ -z "$failed" ] || { echo "arm64: failed:$failed" >&2; exit 1; }
echo "arm64: all passed ($configs)"
