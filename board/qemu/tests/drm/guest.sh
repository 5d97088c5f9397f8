# Guest half of board/qemu/tests/drm.sh, run as /test.sh.  The kernel
# command line says how many frames to run (drmtest.frames=N) and the
# format reflect must choose (drmtest.fmt=xrgb8888).  Each failed
# check prints "drm-test: FAIL: ..."; the exit status is the number of
# failures.  Lines "drm-test: cap: ..." are drmprobe's captures, for the
# host to compare with reflect --image.
set -u
FRAMES=30 FMT=xrgb8888
for word in $(cat /proc/cmdline); do
	case $word in
	drmtest.frames=*) FRAMES=${word#drmtest.frames=} ;;
	drmtest.fmt=*) FMT=${word#drmtest.fmt=} ;;
	esac
done
fails=0
fail() {
	echo "drm-test: FAIL: $*"
	fails=$((fails + 1))
}
note() { echo "drm-test: $*"; }
# run WANT LABEL CMD...: CMD's output into /tmp/out (and the log), its exit
# status must be WANT.
run() {
	want=$1 label=$2
	shift 2
	"$@" >/tmp/out 2>&1
	rc=$?
	sed "s/^/  $label: /" /tmp/out
	[ "$rc" -eq "$want" ] || fail "$label: exit status $rc, expected $want"
}
says() { grep -qF -- "$2" /tmp/out || fail "$1: the output lacks '$2'"; }
# The console's framebuffer, its bytes and the CRTC's mode, as at the start.
console_is_back() {
	drmprobe save /tmp/now.raw > /tmp/now.info 2>&1 || fail "$1: drmprobe save failed"
	cmp -s /tmp/before.info /tmp/now.info ||
		fail "$1: the CRTC shows $(cat /tmp/now.info), not $(cat /tmp/before.info)"
	cmp -s /tmp/before.raw /tmp/now.raw || fail "$1: the console's framebuffer changed"
}

insmod /lib/modules/extra/vkms.ko || fail "insmod vkms.ko failed"
i=0
while [ ! -e /dev/dri/card0 ] || [ ! -e /dev/fb0 ]; do
	i=$((i + 1))
	[ $i -le 100 ] || { fail "no /dev/dri/card0 and /dev/fb0 10 s after insmod"; exit 1; }
	sleep 0.1
done
# The sky on the console's framebuffer, through fbdev (fsync'ed: the DRM
# fbdev emulation copies its shadow buffer to the framebuffer then).
fbprobe show /data/sky.ppm || fail "fbprobe show failed"
drmprobe save /tmp/before.raw > /tmp/before.info || fail "drmprobe save failed"
note "console: $(cat /tmp/before.info)"

# The flips alone (drmflip: the display without the renderer): at the
# mode's rate through both kinds of flip, and a late frame shown at the
# next vblank.
run 0 flip-atomic drmflip atomic 120
run 0 flip-legacy drmflip legacy 120
run 0 flip-late drmflip atomic 60 4
console_is_back flip

# N frames by page flips, each captured after the vblank that showed it.
drmprobe capture $((FRAMES * 2 + 8)) 60 > /tmp/cap 2>&1 &
cap=$!
sleep 0.5
run 0 frames reflect --drm /dev/dri/card0 --frames "$FRAMES" --fps 60 --stats
says frames "drm /dev/dri/card0 Virtual-1"
says frames "640x480@59.94 $FMT, double buffer (atomic page flip)"
says frames "$FRAMES flips"
wait $cap || fail "drmprobe capture failed"
sed 's/^/drm-test: cap: /' /tmp/cap
grep -q ', restored$' /tmp/cap || fail "capture: the console's framebuffer did not come back"
console_is_back frames

# SIGTERM while running: the console comes back.
reflect --drm /dev/dri/card0 --fps 60 --stats >/tmp/bg.out 2>&1 &
pid=$!
sleep 3
kill -TERM $pid
wait $pid
rc=$?
sed 's/^/  term: /' /tmp/bg.out
[ $rc -eq 0 ] || fail "term: exit status $rc after SIGTERM"
console_is_back term

# Console switches: away, the CRTC shows the console's framebuffer (the
# other console's text now); back, reflect's frames again.
reflect --drm /dev/dri/card0 --fps 60 >/tmp/bg.out 2>&1 &
pid=$!
sleep 2
console_fb=$(cut -d' ' -f2 /tmp/before.info)
timeout 5 chvt 2 || fail "vt: chvt 2 did not complete (switch not acknowledged?)"
sleep 0.5
drmprobe save /tmp/away.raw > /tmp/away.info 2>&1
[ "$(cut -d' ' -f2 /tmp/away.info)" = "$console_fb" ] ||
	fail "vt: switched away, the CRTC shows $(cat /tmp/away.info), not fb $console_fb"
timeout 5 chvt 1 || fail "vt: chvt 1 did not complete"
sleep 1
drmprobe save /tmp/back.raw > /tmp/back.info 2>&1
[ "$(cut -d' ' -f2 /tmp/back.info)" != "$console_fb" ] ||
	fail "vt: switched back, the CRTC still shows the console's framebuffer"
kill -TERM $pid
wait $pid
rc=$?
sed 's/^/  vt: /' /tmp/bg.out
[ $rc -eq 0 ] || fail "vt: exit status $rc after SIGTERM"
console_is_back vt

# A crash: the handler restores the CRTC before dying.
reflect --drm /dev/dri/card0 --fps 60 >/tmp/bg.out 2>&1 &
pid=$!
sleep 2
kill -SEGV $pid
wait $pid
rc=$?
[ $rc -eq 139 ] || fail "segv: exit status $rc, expected 139"
console_is_back segv

# Another process is master: a one-line refusal, nothing changed.
drmprobe hold 6 > /tmp/hold 2>&1 &
holder=$!
i=0
while ! grep -q holding /tmp/hold; do
	i=$((i + 1))
	[ $i -le 50 ] || { fail "busy: drmprobe hold did not take master"; break; }
	sleep 0.1
done
run 1 busy reflect --drm /dev/dri/card0 --frames 1
says busy "reflect: /dev/dri/card0: another process is DRM master (a compositor?)"
kill $holder
wait $holder
console_is_back busy

run 1 missing reflect --drm /dev/dri/card7 --frames 1
says missing "/dev/dri/card7: no such device"
run 1 notdrm reflect --drm /dev/null --frames 1
says notdrm "/dev/null: not a DRM device"

echo "drm-test: $fails failures"
exit $fails
