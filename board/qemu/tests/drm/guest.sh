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
# one_line LABEL: reflect said exactly one line.
one_line() { [ "$(wc -l </tmp/out)" -eq 1 ] || fail "$1: $(wc -l </tmp/out) lines, not one"; }
# captured TAG LABEL CMD...: CMD as run's LABEL (exit 0) while drmprobe
# hashes every frame the CRTC shows; the captures on lines "drm-test: TAG:"
# for the host (drm/frames.py).
captured() {
	tag=$1 label=$2
	shift 2
	drmprobe capture $((FRAMES * 2 + 8)) 60 > /tmp/cap 2>&1 &
	cap=$!
	sleep 0.5
	run 0 "$label" "$@"
	wait $cap || fail "$label: drmprobe capture failed"
	sed "s/^/drm-test: $tag: /" /tmp/cap
	grep -q ', restored$' /tmp/cap || fail "$label: the console's framebuffer did not come back"
}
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
# flips LABEL ARGS...: drmflip ARGS as run's LABEL, passing when one of
# three runs does: its checks are of rates over two seconds, which a busy
# host's stalls of the guest can spoil once, hardly three times running.
flips() {
	label=$1
	shift
	for k in 1 2 3; do
		drmflip "$@" >/tmp/out 2>&1
		rc=$?
		sed "s/^/  $label (try $k): /" /tmp/out
		[ "$rc" -ne 0 ] || return 0
	done
	fail "$label: drmflip failed three times: $(grep -m1 FAIL /tmp/out)"
}
flips flip-atomic atomic 120
flips flip-legacy legacy 120
flips flip-late atomic 60 4
console_is_back flip

# N frames by page flips, each captured after the vblank that showed it.
captured cap frames reflect --drm /dev/dri/card0 --frames "$FRAMES" --fps 60 --stats
says frames "drm /dev/dri/card0 Virtual-1"
says frames "640x480@59.94 $FMT, double buffer (atomic page flip)"
says frames "$FRAMES flips"
says frames "sky through /dev/fb0"
says frames "display chosen by --drm"
console_is_back frames

# Without --drm: /dev/fb0 is vkms's fbdev emulation, so the same flips.
captured capdefault default reflect --frames "$FRAMES" --fps 60 --stats
says default "drm /dev/dri/card0 Virtual-1"
says default "$FRAMES flips"
says default "; drm /dev/dri/card0 Virtual-1 640x480"
says default "display chosen by default: /dev/fb0 is vkms's DRM fbdev emulation (card0, Virtual-1 connected)"
console_is_back default

# --fb: fbdev on the emulation, its one page.
run 0 forced reflect --fb /dev/fb0 --frames 3 --fps 60 --stats
says forced "fbdev /dev/fb0 640x480 $FMT, single buffer"
says forced "display chosen by --fb"
console_is_back forced

# The sky read through /dev/fb0 and from the CRTC's framebuffer (the
# fbdev device missing): the same bytes, the console's.
run 0 sky-fbdev drmflip sky /tmp/sky-fbdev.raw
says sky-fbdev "sky through /dev/fb0"
run 0 sky-crtc drmflip sky /tmp/sky-crtc.raw /dev/fb9
says sky-crtc "sky from the CRTC's framebuffer $(cut -d' ' -f2 /tmp/before.info)"
cmp -s /tmp/sky-fbdev.raw /tmp/sky-crtc.raw ||
	fail "sky: read through /dev/fb0 and from the CRTC's framebuffer, it differs"
cmp -s /tmp/sky-fbdev.raw /tmp/before.raw || fail "sky: not the console's framebuffer's bytes"
console_is_back sky
# ... and reflect's frames from that sky, by default with no /dev/fb0
# (the emulation still in sysfs).
mv /dev/fb0 /dev/fb0-hidden || fail "nofb: cannot hide /dev/fb0"
captured capnofb nofb reflect --frames "$FRAMES" --fps 60 --stats
says nofb "sky from the CRTC's framebuffer"
says nofb "$FRAMES flips"
mv /dev/fb0-hidden /dev/fb0 || fail "nofb: cannot put /dev/fb0 back"
console_is_back nofb

# --paint: another sky on the console, then reflect's frames of it, by
# default and with --drm; at exit, and after SIGTERM, the CRTC shows the
# console's framebuffer with the painted sky, as fbprobe would paint it.
fbprobe show /data/paint.ppm || fail "paint: fbprobe show failed"
drmprobe save /tmp/paint.raw > /tmp/paint.info || fail "paint: drmprobe save failed"
fbprobe show /data/sky.ppm || fail "paint: fbprobe show failed"
console_is_back paint-ref
painted_is_shown() {
	drmprobe save /tmp/now.raw > /tmp/now.info 2>&1 || fail "$1: drmprobe save failed"
	cmp -s /tmp/paint.info /tmp/now.info ||
		fail "$1: the CRTC shows $(cat /tmp/now.info), not $(cat /tmp/paint.info)"
	cmp -s /tmp/paint.raw /tmp/now.raw || fail "$1: the console's framebuffer is not the painted sky"
}
captured cappaint paint reflect --paint /data/paint.png --frames "$FRAMES" --fps 60 --stats
says paint "drm /dev/dri/card0 Virtual-1"
says paint "$FRAMES flips"
says paint "sky painted"
says paint "display chosen by default"
painted_is_shown paint
fbprobe show /data/sky.ppm || fail "paint: fbprobe show failed"
run 0 paint-drm reflect --drm /dev/dri/card0 --paint /data/paint.png --frames 3 --fps 60 --stats
says paint-drm "3 flips"
says paint-drm "sky painted"
says paint-drm "display chosen by --drm"
painted_is_shown paint-drm
fbprobe show /data/sky.ppm || fail "paint: fbprobe show failed"
reflect --paint /data/paint.png --fps 60 >/tmp/bg.out 2>&1 &
pid=$!
sleep 3
kill -TERM $pid
wait $pid
rc=$?
sed 's/^/  paint-term: /' /tmp/bg.out
[ $rc -eq 0 ] || fail "paint-term: exit status $rc after SIGTERM"
painted_is_shown paint-term
fbprobe show /data/sky.ppm || fail "paint: fbprobe show failed"
run 2 paint-single reflect --drm /dev/dri/card0 --single-buffer --frames 1
says paint-single "reflect: --drm flips between two buffers: no --single-buffer"
one_line paint-single
console_is_back paint

# Figures (docs/accuracy.md): the same frames by page flips and on
# fbdev's one page; the --stats lines say how evenly they were shown.
run 0 figures-drm reflect --frames 300 --fps 60 --stats
run 0 figures-fbdev reflect --fb /dev/fb0 --frames 300 --fps 60 --stats
console_is_back figures

# SIGTERM while running: the console comes back.
# Meanwhile an fbdev run on the same screen is refused in one line naming
# the DRM run (which holds fbdev's lock on /dev/fb0), also by default.
reflect --drm /dev/dri/card0 --fps 60 --stats >/tmp/bg.out 2>&1 &
pid=$!
sleep 3
run 1 fb-while-drm reflect --fb /dev/fb0 --frames 1
says fb-while-drm "reflect: /dev/fb0: in use by reflect (pid $pid)"
one_line fb-while-drm
run 1 default-while-drm reflect --frames 1
says default-while-drm "reflect: /dev/fb0: in use by reflect (pid $pid)"
kill -0 $pid 2>/dev/null || fail "fb-while-drm: the DRM run is gone"
kill -TERM $pid
wait $pid
rc=$?
sed 's/^/  term: /' /tmp/bg.out
[ $rc -eq 0 ] || fail "term: exit status $rc after SIGTERM"
console_is_back term

# The other way round: a DRM run while an fbdev run draws is refused.
reflect --fb /dev/fb0 --fps 30 >/tmp/bg.out 2>&1 &
pid=$!
sleep 2
run 1 drm-while-fb reflect --drm /dev/dri/card0 --frames 1
says drm-while-fb "reflect: /dev/fb0: in use by reflect (pid $pid)"
one_line drm-while-fb
kill -0 $pid 2>/dev/null || fail "drm-while-fb: the fbdev run is gone"
kill -TERM $pid
wait $pid
rc=$?
sed 's/^/  drm-while-fb: /' /tmp/bg.out
[ $rc -eq 0 ] || fail "drm-while-fb: the fbdev run's exit status $rc after SIGTERM"
console_is_back drm-while-fb
[ ! -e /run/reflect/fb0.sky ] || fail "term: /run/reflect/fb0.sky is left after a clean end"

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
[ ! -e /run/reflect/fb0.sky ] || fail "segv: the crash handler left /run/reflect/fb0.sky"

# SIGKILL: no cleanup, so the record of the sky (src/display/skyrecord.h),
# named after /dev/fb0 whose sky the DRM display reads, stays, and the
# console in graphics mode.  The next run, DRM or fbdev, puts the sky back
# on the console's framebuffer (painted over here, as a killed fbdev run
# leaves its water there), says so in one line, draws from it, and at its
# end the CRTC shows the console's framebuffer with the sky and the
# console is in text mode again; a killed fbdev run's record serves a DRM
# run alike.
SKYREC=/run/reflect/fb0.sky
# sky_kill LABEL ARGS...: reflect ARGS killed by SIGKILL while running,
# its record checked, the console's framebuffer painted over; $killed is
# its PID.
sky_kill() {
	label=$1
	shift
	reflect "$@" --fps 60 >/tmp/bg.out 2>&1 &
	killed=$!
	i=0
	until [ -s $SKYREC ]; do
		i=$((i + 1))
		[ $i -le 100 ] || { fail "$label: no record while running"; break; }
		sleep 0.1
	done
	sleep 1
	# HOLD: another process keeps the card open (fd 3) from here
	[ -z "${HOLD:-}" ] || exec 3</dev/dri/card0
	kill -KILL $killed
	wait $killed
	[ -s $SKYREC ] || fail "$label: the record went with SIGKILL"
	m=$(fbtool vtmode 2>&1)
	[ "$m" = "tty1 graphics process" ] || fail "$label: console is '$m' after SIGKILL"
	fbprobe show /data/paint.ppm || fail "$label: fbprobe show failed"
}
# sky_restored LABEL DEVICE: what the run after sky_kill said and left.
sky_restored() {
	says "$1" "reflect: $2: put back the sky that reflect (pid $killed) left under its water when it was killed; tty1 goes back to text mode at exit"
	one_line "$1"
	console_is_back "$1"
	m=$(fbtool vtmode 2>&1)
	[ "$m" = "tty1 text auto" ] || fail "$1: console is '$m', not 'tty1 text auto'"
	[ ! -e $SKYREC ] || fail "$1: $SKYREC is left after a clean end"
}
sky_kill drm-kill --drm /dev/dri/card0
run 0 drm-restore reflect --drm /dev/dri/card0 --frames 3 --fps 60
sky_restored drm-restore /dev/dri/card0
sky_kill drm-kill-fbdev --drm /dev/dri/card0
run 0 drm-restore-fbdev reflect --fb /dev/fb0 --frames 3 --fps 60
sky_restored drm-restore-fbdev /dev/fb0
sky_kill fbdev-kill-drm --fb /dev/fb0
run 0 fbdev-restore-drm reflect --drm /dev/dri/card0 --frames 3 --fps 60
sky_restored fbdev-restore-drm /dev/dri/card0
# The frames come from the record's sky, not from the paint over it.
sky_kill drm-kill-stats --drm /dev/dri/card0
run 0 drm-restore-stats reflect --frames 3 --fps 60 --stats
says drm-restore-stats "sky from the record of reflect (pid $killed)"
console_is_back drm-restore-stats
# Killed while another process keeps the card open: removing the killed
# run's framebuffers turns the CRTC off, and the kernel puts the console
# back only when the card's last file closes; the next --drm run has the
# fbdev emulation show it again first.
HOLD=yes
sky_kill drm-kill-held --drm /dev/dri/card0
HOLD=
drmprobe save /tmp/now.raw > /tmp/now.info 2>&1
note "drm-kill-held: the CRTC after SIGKILL: $(cat /tmp/now.info)"
run 0 drm-restore-held reflect --drm /dev/dri/card0 --frames 3 --fps 60
sky_restored drm-restore-held /dev/dri/card0
exec 3<&-
console_is_back drm-restore-held-closed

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
one_line busy
# by default: fbdev instead, with a warning
run 0 busy-default reflect --frames 1 --waves none --stats
says busy-default "reflect: /dev/dri/card0: another process is DRM master (a compositor?); using fbdev /dev/fb0 instead"
says busy-default "fbdev /dev/fb0 640x480"
says busy-default "fbdev as a fallback: /dev/dri/card0: another process is DRM master"
kill $holder
wait $holder
console_is_back busy

run 1 missing reflect --drm /dev/dri/card7 --frames 1
says missing "/dev/dri/card7: no such device"
run 1 notdrm reflect --drm /dev/null --frames 1
says notdrm "/dev/null: not a DRM device"

# The card's node missing: --drm fails; by default, fbdev.
mv /dev/dri/card0 /dev/dri/card0-hidden || fail "nocard: cannot hide /dev/dri/card0"
run 1 nocard reflect --drm /dev/dri/card0 --frames 1
says nocard "reflect: /dev/dri/card0: no such device"
one_line nocard
run 0 nocard-default reflect --frames 1 --waves none --stats
says nocard-default "reflect: /dev/dri/card0: no such device (is a DRM driver loaded? see ls /dev/dri); using fbdev /dev/fb0 instead"
says nocard-default "fbdev /dev/fb0 640x480"
mv /dev/dri/card0-hidden /dev/dri/card0 || fail "nocard: cannot put /dev/dri/card0 back"
console_is_back nocard

# Not permitted: a user of group video (44) may open /dev/fb0, not the
# card (mode 000): --drm fails; by default, fbdev.
cardmode=$(stat -c %a /dev/dri/card0)
fbown=$(stat -c %u:%g /dev/fb0) fbmode=$(stat -c %a /dev/fb0)
grep -q '^video:' /etc/group 2>/dev/null || echo "video:x:44:" >> /etc/group
chown 0:44 /dev/fb0 && chmod 0660 /dev/fb0 && chmod 000 /dev/dri/card0 ||
	fail "perm: cannot change the devices' modes"
run 1 perm fbtool asuser 1000 1000,44 -- reflect --drm /dev/dri/card0 --no-vt --frames 1
says perm "reflect: /dev/dri/card0: permission denied (mode 0000"
one_line perm
run 0 perm-default fbtool asuser 1000 1000,44 -- reflect --no-vt --frames 1 --waves none --stats
says perm-default "reflect: /dev/dri/card0: permission denied (mode 0000"
says perm-default "using fbdev /dev/fb0 instead"
says perm-default "fbdev /dev/fb0 640x480"
# The card in group video too: DRM as a plain user (the first to open a
# card is its master); without --no-vt and no console of its own, the
# console is refused, the warning naming the card.
cardown=$(stat -c %u:%g /dev/dri/card0)
chown 0:44 /dev/dri/card0 && chmod 0660 /dev/dri/card0 || fail "perm: cannot chown the card"
run 0 perm-video fbtool asuser 1000 1000,44 -- reflect --no-vt --frames 3 --stats
says perm-video "drm /dev/dri/card0 Virtual-1"
says perm-video "3 flips"
run 1 perm-vt fbtool asuser 1000 1000,44 -- reflect --frames 1
says perm-vt "reflect: /dev/dri/card0: cannot open the console"
says perm-vt "using fbdev /dev/fb0 instead"
chown "$cardown" /dev/dri/card0
chmod "$cardmode" /dev/dri/card0
chown "$fbown" /dev/fb0
chmod "$fbmode" /dev/fb0
console_is_back perm

# No connected connector (the connector forced off through sysfs): --drm
# fails; by default, fbdev.  Last: the console's output changes.
conn=/sys/class/drm/card0-Virtual-1/status
if echo off > $conn; then
	sleep 1
	note "unplugged: $conn says $(cat $conn)"
	run 1 unplugged reflect --drm /dev/dri/card0 --frames 1
	says unplugged "reflect: /dev/dri/card0: no connected connector"
	one_line unplugged
	run 0 unplugged-default reflect --frames 1 --waves none --stats
	says unplugged-default "reflect: /dev/dri/card0: no connected connector (Virtual-1 disconnected); using fbdev /dev/fb0 instead"
	says unplugged-default "fbdev /dev/fb0 640x480"
	echo detect > $conn || fail "unplugged: cannot set $conn back to detect"
else
	fail "unplugged: cannot force $conn off"
fi

echo "drm-test: $fails failures"
exit $fails
