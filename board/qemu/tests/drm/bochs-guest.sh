# Guest half of board/qemu/tests/drm-bochs.sh, run as /test.sh: reflect's
# DRM display on the bochs DRM driver (a second driver: no vblank
# interrupt, VRAM buffers, an fbdev emulation with a shadow buffer).  Each
# failed check prints "drm-bochs: FAIL: ..."; the exit status is the number
# of failures.  The host compares the screendumps.
set -u
fails=0
fail() {
	echo "drm-bochs: FAIL: $*"
	fails=$((fails + 1))
}
run() {
	want=$1 label=$2
	shift 2
	"$@" >/tmp/out 2>&1
	rc=$?
	sed "s/^/  $label: /" /tmp/out
	[ "$rc" -eq "$want" ] || fail "$label: exit status $rc, expected $want"
}
says() { grep -qF -- "$2" /tmp/out || fail "$1: the output lacks '$2'"; }
console_is_back() {
	drmprobe save /tmp/now.raw > /tmp/now.info 2>&1 || fail "$1: drmprobe save failed"
	cmp -s /tmp/before.info /tmp/now.info ||
		fail "$1: the CRTC shows $(cat /tmp/now.info), not $(cat /tmp/before.info)"
	cmp -s /tmp/before.raw /tmp/now.raw || fail "$1: the console's framebuffer changed"
}

drmprobe info | sed 's/^/  /'
fbprobe show /data/sky.ppm || fail "fbprobe show failed"
drmprobe save /tmp/before.raw > /tmp/before.info || fail "drmprobe save failed"
echo "drm-bochs: console: $(cat /tmp/before.info)"
board dump before

run 0 frames reflect --drm /dev/dri/card0 --frames 30 --stats
says frames "double buffer (atomic page flip)"
says frames "30 flips, 0 missed vblanks (not counted)"
console_is_back frames

reflect --drm /dev/dri/card0 --waves none --fps 10 >/tmp/bg.out 2>&1 &
pid=$!
sleep 3
board dump running
kill -TERM $pid
wait $pid
rc=$?
sed 's/^/  term: /' /tmp/bg.out
[ $rc -eq 0 ] || fail "term: exit status $rc after SIGTERM"
console_is_back term
board dump after

# --keep: the last frame stays, written into the console's framebuffer.
run 0 keep reflect --drm /dev/dri/card0 --waves none --frames 3 --keep
board dump keep

echo "drm-bochs: $fails failures"
exit $fails
