#!/bin/sh
# Proves the qemu board on each of its framebuffers, with the board's own
# probe (fbprobe.c) instead of reflect:
#   - fbprobe sees the expected geometry and pixel layout;
#   - a pattern painted in the guest reaches the host's screendump exactly
#     (for RGB565, as QEMU widens 565 to 888: see ppmcheck.py);
#   - the guest can read the screen: save it, overpaint it, restore it, and
#     the restored dump equals the first one byte for byte;
#   - host-driven mode: the host runs commands in the guest and takes its
#     own screendumps;
#   - "protocol": a guest's exit status comes out of run.py unchanged, and
#     a hung guest is killed at --timeout with status 125 and a message
#     naming what run.py was waiting for.
#
#   sh board/qemu/selftest.sh [OUTDIR [FB...]]
#
# OUTDIR defaults to build/qemu-selftest; FB defaults to all three plus
# protocol.
# Exit 0 when every framebuffer passed.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-build/qemu-selftest}
[ $# -gt 0 ] && shift
fbs=${*:-vesa32 vesa16 bochs:1000x700 protocol}

mkdir -p "$out"
cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$here/fbprobe.c" -o "$out/fbprobe"
# Odd sizes, and wider than the 640-column screen, so show's clipping and
# row stepping are both exercised.
python3 "$here/ppmcheck.py" sample "$out/sample.ppm" 701x203

# W H BPP R G B as fbprobe reports them.
expect_of() {
	case $1 in
	vesa32) echo "800 600 32 8 8 8" ;;
	vesa16) echo "640 480 16 5 6 5" ;;
	bochs:*) wh=${1#bochs:}; echo "${wh%x*} ${wh#*x} 32 8 8 8" ;;
	bochs) echo "800 600 32 8 8 8" ;;
	esac
}

# Exit status passing and the overall timeout, on the cheapest framebuffer.
protocol() {
	dir=$out/protocol
	rm -rf "$dir"
	mkdir -p "$dir"
	printf 'echo protocol: exiting 7\nexit 7\n' > "$dir/exit7.sh"
	printf 'echo protocol: hanging\nsleep 600\n' > "$dir/hang.sh"
	for t in exit7 hang; do
		python3 "$here/mkinitramfs.py" -o "$dir/$t.cpio.gz" --fb vesa32 \
			--script "$dir/$t.sh"
	done
	status=0
	python3 "$here/run.py" --fb vesa32 --initramfs "$dir/exit7.cpio.gz" \
		--out "$dir/exit7" --timeout 60 || status=$?
	[ $status -eq 7 ] || { echo "selftest: protocol: exit 7 came out as $status" >&2; return 1; }
	status=0
	# The bound is meant to be past the boot (6-12 s here), so that it is
	# the hang that it cuts short; on a host so loaded that the boot takes
	# longer, the message names the boot instead, as truthfully.
	python3 "$here/run.py" --fb vesa32 --initramfs "$dir/hang.cpio.gz" \
		--out "$dir/hang" --timeout 30 2> "$dir/hang.err" || status=$?
	cat "$dir/hang.err" >&2
	[ $status -eq 125 ] || { echo "selftest: protocol: a hung guest gave $status, not 125" >&2; return 1; }
	grep -q -E "timeout \(--timeout 30 s\) waiting for the guest (test to finish \(@@EXIT\)|to boot \(@@READY\))" "$dir/hang.err" ||
		{ echo "selftest: protocol: the timeout message does not say what it waited for" >&2; return 1; }
}

failed=""
for fb in $fbs; do
	if [ "$fb" = protocol ]; then
		if protocol; then
			echo "selftest: protocol: ok"
		else
			echo "selftest: protocol: FAILED" >&2
			failed="$failed protocol"
		fi
		continue
	fi
	name=$(echo "$fb" | tr ':' '-')
	dir=$out/$name
	rm -rf "$dir"
	mkdir -p "$dir"
	expect=$(expect_of "$fb")
	[ -n "$expect" ] || { echo "selftest: unknown framebuffer $fb" >&2; exit 2; }
	set -- $expect
	size=$1x$2
	rgb=$4,$5,$6
	{ echo "EXPECT='$expect'"; cat "$here/selftest/guest.sh"; } > "$dir/test.sh"
	python3 "$here/mkinitramfs.py" -o "$dir/initramfs.cpio.gz" \
		--script "$dir/test.sh" --file "$out/fbprobe" --file "$out/sample.ppm"
	status=0
	python3 "$here/run.py" --fb "$fb" --initramfs "$dir/initramfs.cpio.gz" \
		--out "$dir" --timeout 90 --host "$here/selftest/host.py" || status=$?
	ok=yes
	if [ $status -ne 0 ]; then
		echo "selftest: $fb: run.py exited $status (console: $dir/serial.log)" >&2
		ok=no
	else
		python3 "$here/ppmcheck.py" pattern "$dir/sky.ppm" "$size" "$rgb" xy || ok=no
		python3 "$here/ppmcheck.py" pattern "$dir/painted.ppm" "$size" "$rgb" inv || ok=no
		python3 "$here/ppmcheck.py" same "$dir/sky.ppm" "$dir/restored.ppm" || ok=no
		python3 "$here/ppmcheck.py" pattern "$dir/host-inv.ppm" "$size" "$rgb" inv || ok=no
		python3 "$here/ppmcheck.py" same "$dir/sky.ppm" "$dir/host-restored.ppm" || ok=no
		python3 "$here/ppmcheck.py" shown "$dir/shown.ppm" "$dir/sky.ppm" \
			"$out/sample.ppm" "$rgb" || ok=no
	fi
	if [ $ok = yes ]; then
		echo "selftest: $fb: ok"
	else
		echo "selftest: $fb: FAILED" >&2
		failed="$failed $fb"
	fi
done
if [ -n "$failed" ]; then
	echo "selftest: failed:$failed" >&2
	exit 1
fi
echo "selftest: all passed ($fbs)"
