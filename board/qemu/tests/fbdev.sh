#!/bin/sh
# reflect on real kernel framebuffers (the fbdev backend, src/display/fbdev.c):
#
#   sh board/qemu/tests/fbdev.sh REFLECT_STATIC OUTDIR [CONFIG...]
#
# One boot per framebuffer configuration (CONFIG defaults to all):
#   vesa32   vesafb 800x600 XRGB8888: single buffer (vesafb cannot pan);
#            every step: signals, crash, console switch, --no-vt, bad
#            devices (missing, /dev/null, /dev/tty0, permissions, mmap)
#   vesa16   vesafb 640x480 RGB565: single buffer, the sky cut at the sides
#   bochs    bochs DRM fbdev emulation 800x600: one page of memory; single
#            buffer, as on every DRM emulation (its pans are not trusted)
#   bochs2   the same with drm_kms_helper.drm_fbdev_overalloc=200: two
#            pages of memory, a pan that succeeds and is not shown (the
#            board's README), so single buffer still; signals, console
#            switch, --single-buffer, a console found in graphics mode on
#            its second page
#   cirrus   cirrusfb 800x600 RGB565 on QEMU's Cirrus VGA, 2 CPUs: the
#            one driver here whose pans are shown, so double buffered by
#            panning (reflect doubles the virtual height, puts it back at
#            exit); every step of bochs2, plus the race step with
#            --threads 4 (each try of it restores the one-page virtual
#            height, also after a crash), every frame of a panned run
#            seen, and a console found panned to its second page
#   vesa8    vesafb 640x480 8 bpp palette: refused with a clear message
#   race     bochs2 at 512x384 with 2 CPUs and --threads 4, with and
#            without --single-buffer in turn (one page either way):
#            SIGQUIT, SIGABRT, SIGSEGV and SIGTERM twice at random
#            moments, $FBTEST_TRIES times each (20), the screen restored
#            byte for byte every time
# follow (vesa32, bochs, cirrus): reflect --follow-sky runs on data/sky.png
# while another program (fbprobe load) paints the whole first page with a
# second sky (data/sky.png mirrored, as reflect --paint put it there
# before); the screen must then show the calm water of the new sky
# (reflect --image of it), and after SIGTERM, a crash (SIGSEGV) and a
# SIGKILL followed by the next start (its sky record), the new sky.
# In each, the guest (fbdev/guest.sh) paints data/sky.png with reflect
# --paint, runs reflect, and dumps the screen: after --paint (the sky
# fitted to the screen, --fit cover), after calm water with --keep, after
# one frame of waves at --time 2.5 with --keep, while running, and after
# SIGTERM.  The host then checks the dumps against what the same
# REFLECT_STATIC renders with --image from the sky fitted to the screen
# (fbcompare.py paint), in the device's --format: pixel-exact, also for RGB565 (canvas_unpack and QEMU's
# screendump both widen 5/6-bit channels by bit replication).  The screen
# after SIGTERM must equal the screen before, byte for byte.  The guest
# checks exit statuses, messages, the console mode (fbtool vtmode) and the
# restored pan offset itself.
#
# Every frame, not only the last (vesa32, vesa16, cirrus, bochs, bochs2): a bounded
# run, --frames $FBTEST_FRAMES (4) at --fps $FBTEST_FPS (0.5) from --time
# 2.5 with --keep, is dumped once in each wait between two frames, while
# reflect is seen asleep in that one wait before and after the dump (so
# the dump cannot straddle a frame), and once after its exit for the last
# frame.  Dump I must equal frame I of reflect --image at the same --time
# and --fps, pixel for pixel: each frame seen, whole, in order.  A pan
# the driver accepts but does not show fails here (frames 0 0 2 3 on
# bochs2 with a reflect that pans there), where a check of the last frame
# alone passes.  Exit 0 when everything passed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "[CONFIG...]" "$@"
shift 2
configs=${*:-vesa32 vesa16 cirrus bochs bochs2 vesa8 race}
# The frames step: N frames at FPS, slow enough that a whole frame stays
# on the screen well beyond a dump even when TCG draws slowly.
frames=${FBTEST_FRAMES:-4} fps=${FBTEST_FPS:-0.5}
cmp_py="python3 $here/fbdev/fbcompare.py"

cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/fbprobe.c" -o "$out/fbprobe"
cc -std=c11 -O2 -Wall -Wextra -Werror -static \
	"$here/fbdev/fbtool.c" -o "$out/fbtool"

# Two images: the DRM fbdev emulation's overallocation is a module
# parameter of drm_kms_helper, which mkinitramfs.py writes into the load
# lists of that image.
# The second sky of the follow step.
$cmp_py mirror "$root/data/sky.png" "$out/sky2.png"
files="--file $out/fbprobe --file $out/fbtool --file $reflect:/bin/reflect --file $root/data/sky.png --file $out/sky2.png"
# shellcheck disable=SC2086 # $files is a list of options
python3 "$board/mkinitramfs.py" -o "$out/plain.cpio.gz" --script "$here/fbdev/guest.sh" $files
case " $configs " in *" bochs2 "* | *" race "*)
	# shellcheck disable=SC2086
	python3 "$board/mkinitramfs.py" -o "$out/overalloc.cpio.gz" --script "$here/fbdev/guest.sh" \
		$files --module drm_kms_helper=drm_fbdev_overalloc=200 ;;
esac

failed=""
bad() {
	echo "fbdev: $1: FAIL: $2" >&2
	ok=no
}
# same NAME DUMP EXPECTED [--bits R,G,B]: OUT/CFG/DUMP.ppm shows EXPECTED
same() {
	name=$1 dump=$2 want=$3
	shift 3
	[ -f "$dir/$dump.ppm" ] || { bad "$name" "no dump $dump.ppm"; return; }
	$cmp_py same "$dir/$dump.ppm" "$want" "$@" || bad "$name" "$dump.ppm is not $(basename "$want")"
}

for cfg in $configs; do
	sets="basic" initrd=plain vga="" fb=$cfg smp=1 tmo=150 bits="" rsize=""
	case $cfg in
	vesa32) size=800x600 fmt=xrgb8888 bits=8,8,8 sets="basic signals vt novt baddev frames follow" ;;
	vesa16) size=640x480 fmt=rgb565 bits=5,6,5 sets="basic frames" ;;
	cirrus) size=800x600 fmt=rgb565 bits=5,6,5 rsize=$size smp=2 tmo=480
		sets="basic signals vt single asfound frames race follow" ;;
	bochs) size=800x600 fmt=xrgb8888 bits=8,8,8 sets="basic frames follow" ;;
	bochs2) fb=bochs initrd=overalloc size=800x600 fmt=xrgb8888 bits=8,8,8
		sets="basic signals vt single asfound frames" ;;
	vesa8) fb=vesa32 vga=0x301 size="" sets=layout ;;
	race) fb=bochs:512x384 initrd=overalloc size="" rsize=512x384 sets=race smp=2 tmo=300 ;;
	*) echo "fbdev: unknown configuration $cfg" >&2; exit 2 ;;
	esac
	dir=$out/$cfg
	rm -rf "$dir"
	mkdir -p "$dir"
	ok=yes
	status=0
	# guest.sh reads its configuration from the kernel command line.
	python3 "$here/fbdev/boot.py" --fb "$fb" --initramfs "$out/$initrd.cpio.gz" --out "$dir" \
		${vga:+--vga $vga} --smp $smp --timeout $tmo \
		--append "fbtest.cfg=$cfg fbtest.sets=$(echo "$sets" | tr ' ' ,) fbtest.tries=${FBTEST_TRIES:-20} fbtest.frames=$frames fbtest.fps=$fps" ||
		status=$?
	grep -F "fbdev-test: FAIL" "$dir/serial.log" >&2 || true
	grep -F "fbdev-test: race:" "$dir/serial.log" || true
	[ $status -eq 0 ] || bad "$cfg" "the guest reported status $status (console: $dir/serial.log)"
	if [ -n "$rsize" ]; then
		# The sky the race step leaves, at that configuration's size.
		$cmp_py paint "$root/data/sky.png" "$rsize" "$dir/race-expected.png"
		same "$cfg" race "$dir/race-expected.png" ${bits:+--bits "$bits"}
	fi
	if [ -n "$size" ]; then
		# The expected screens, decoded once into PPMs.
		$cmp_py paint "$root/data/sky.png" "$size" "$dir/sky-expected.png"
		"$reflect" --image "$dir/sky-expected.png" --format "$fmt" --waves none \
			--out "$dir/calm-expected.png"
		"$reflect" --image "$dir/sky-expected.png" --format "$fmt" --time 2.5 \
			--out "$dir/waves-expected.png"
		for e in sky calm waves; do
			$cmp_py ppm "$dir/$e-expected.png" "$dir/$e-expected.ppm"
		done
		sky=$dir/sky-expected.ppm calm=$dir/calm-expected.ppm
		same "$cfg" sky "$sky" --bits "$bits"
		same "$cfg" calm "$calm"
		same "$cfg" waves "$dir/waves-expected.ppm"
		same "$cfg" before "$sky" --bits "$bits"
		same "$cfg" running "$calm"
		[ -f "$dir/after.ppm" ] && $cmp_py same "$dir/after.ppm" "$dir/before.ppm" ||
			bad "$cfg" "the screen after SIGTERM is not the screen before"
		case " $sets " in *" vt "*)
			same "$cfg" back "$calm"
			$cmp_py differ "$dir/away.ppm" "$calm" ||
				bad "$cfg" "switched away, the screen still shows reflect" ;;
		esac
		case " $sets " in *" novt "*) same "$cfg" novt "$calm" ;; esac
		case " $sets " in *" single "*) same "$cfg" single "$calm" ;; esac
		case " $sets " in *" follow "*)
			# The new sky's calm water while running, the new sky
			# after the stops.
			$cmp_py paint "$out/sky2.png" "$size" "$dir/sky2-expected.png"
			"$reflect" --image "$dir/sky2-expected.png" --format "$fmt" --waves none \
				--out "$dir/follow-expected.png"
			same "$cfg" follow "$dir/follow-expected.png"
			same "$cfg" follow-after "$dir/sky2-expected.png" --bits "$bits" ;;
		esac
		# Snapshots (guest.sh, with the signals): the screen before
		# and after SIGUSR1 is reflect's, and the PNG painted back
		# shows it.
		case " $sets " in *" signals "*)
			same "$cfg" snap-running "$calm"
			same "$cfg" snap-after "$calm"
			same "$cfg" snap-painted "$dir/snap-running.ppm" ;;
		esac
		case " $sets " in *" frames "*)
			# What guest.sh's frames step runs, frame by frame.
			mkdir -p "$dir/frames-expected"
			"$reflect" --image "$dir/sky-expected.png" --format "$fmt" --fps "$fps" \
				--time 2.5 --frames "$frames" --out "$dir/frames-expected/"
			$cmp_py frames "$dir" frames "$dir/frames-expected" "$frames" ||
				bad "$cfg" "not every frame was on the screen, whole and in order" ;;
		esac
		# To look at (board/raspberrypi/qemu-screen.png is bochs2's).
		[ ! -f "$dir/waves.ppm" ] || $cmp_py png "$dir/waves.ppm" "$dir/screen.png"
	fi
	if [ $ok = yes ]; then
		echo "fbdev: $cfg: ok"
	else
		echo "fbdev: $cfg: FAILED" >&2
		failed="$failed $cfg"
	fi
done
[ -z "$failed" ] || { echo "fbdev: failed:$failed" >&2; exit 1; }
echo "fbdev: all passed ($configs)"
