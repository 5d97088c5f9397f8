# Guest half of board/qemu/tests/drm-drivers.sh, run as /test.sh: reflect's
# DRM display on another driver than vkms (bochs, virtio-gpu: no vblank
# interrupt, an fbdev emulation with a shadow buffer).  Each failed check
# prints "drm-drivers: FAIL: ..."; the exit status is the number of
# failures.  The host compares the screendumps.
set -u
fails=0
fail() {
	echo "drm-drivers: FAIL: $*"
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

# The driver's modules are in (the board's lists); its probe may finish
# later.
i=0
while [ ! -e /dev/dri/card0 ] || [ ! -e /dev/fb0 ]; do
	i=$((i + 1))
	[ $i -le 100 ] || { fail "no /dev/dri/card0 and /dev/fb0 after 10 s"; exit 1; }
	sleep 0.1
done
# Deferred I/O: what fbdev wrote reaches the screen within 50 ms.
dump() {
	sleep 0.2
	board dump "$1"
}
drmprobe info | sed 's/^/  /'
fbprobe show /data/sky.ppm || fail "fbprobe show failed"
drmprobe save /tmp/before.raw > /tmp/before.info || fail "drmprobe save failed"
echo "drm-drivers: console: $(cat /tmp/before.info)"
dump before

run 0 frames reflect --drm /dev/dri/card0 --frames 30 --stats
says frames "double buffer (atomic page flip)"
says frames "30 flips"
console_is_back frames

# Without --drm: /dev/fb0 is the driver's fbdev emulation, so its card.
run 0 default reflect --frames 30 --stats
says default "double buffer (atomic page flip)"
says default "30 flips"
says default "display chosen by default: /dev/fb0 is"
says default "'s DRM fbdev emulation (card0,"
console_is_back default

reflect --drm /dev/dri/card0 --waves none --fps 10 >/tmp/bg.out 2>&1 &
pid=$!
sleep 3
dump running
kill -TERM $pid
wait $pid
rc=$?
sed 's/^/  term: /' /tmp/bg.out
[ $rc -eq 0 ] || fail "term: exit status $rc after SIGTERM"
console_is_back term
dump after

# --keep: the last frame stays, written into the console's framebuffer.
run 0 keep reflect --drm /dev/dri/card0 --waves none --frames 3 --keep
dump keep

echo "drm-drivers: $fails failures"
exit $fails
