# touch test, guest side (becomes /test.sh; see ../touch.sh).
#
# uinput and evdev are loaded by /init.  /bin/uitouch makes a touchscreen
# (800 x 480, multitouch), reflect runs on /dev/fb0 and must find it by
# default (the only touchscreen); then a drag from the bottom edge to the
# top must raise the eye by 20 steps (1.6 m * 1.05^20 = 4.25 m, logged
# once the drag ends), a tap must pause, and the panel unplugged must be a
# one-line warning with the lake still running.  With two touchscreens
# none is chosen, said in one line.  Every wait is bounded; none assumes
# a speed (a tap is by definition short: uitouch writes its touch and its
# lift back to back, and the kernel stamps each).  Exit 0 when every check
# passed.
set -u
failed=0
ok() { echo "touch test: ok   $*"; }
bad() { echo "touch test: FAIL $*"; failed=1; }

# until SECS CMD...: runs CMD every 0.1 s until it succeeds or SECS pass.
until_ok() {
	n=$(($1 * 10))
	shift
	while [ "$n" -gt 0 ]; do
		"$@" && return 0
		n=$((n - 1))
		sleep 0.1
	done
	return 1
}
# shellcheck disable=SC2317 # called through until_ok
logged() { grep -qF "$1" /tmp/r.log; }

[ -c /dev/uinput ] || { echo "touch test: FAIL no /dev/uinput (uinput not loaded)"; exit 1; }

mkdir -p /tmp/t1 /tmp/t2
uitouch /tmp/t1 2>/tmp/t1.err &
until_ok 60 test -f /tmp/t1/ready || bad "uitouch did not make a panel: $(cat /tmp/t1.err)"

reflect --paint /data/sky.png --waves none --keys none --fps 10 --stats \
	</dev/null >/dev/null 2>/tmp/r.log &
pid=$!
if until_ok 120 logged "reflect: touch panel /dev/input/event"; then
	ok "found by default: $(grep -F 'reflect: touch panel' /tmp/r.log)"
else
	bad "no touch panel chosen by default"
fi
grep -q ', chosen by default$' /tmp/r.log || bad "the --stats line does not say 'chosen by default'"

: > /tmp/t1/drag
until_ok 60 test -f /tmp/t1/dragged || bad "uitouch did not drag"
want="reflect: touch: height 4.25 m, distance 30 m, fov 60 deg"
if until_ok 120 logged "$want"; then
	ok "a drag up the whole panel: '$want'"
else
	bad "no '$want' after the drag"
fi
[ "$(grep -c '^reflect: touch: ' /tmp/r.log)" = 1 ] || bad "more than one view line for one drag"

: > /tmp/t1/tap
until_ok 60 test -f /tmp/t1/tapped || bad "uitouch did not tap"
if until_ok 120 logged "reflect: paused"; then ok "a tap pauses"; else bad "a tap did not pause"; fi

: > /tmp/t1/unplug
if until_ok 120 logged "reflect: touch panel lost: carrying on without it"; then
	ok "unplugged: one line"
else
	bad "no warning when the panel went away"
fi
sleep 1
if kill -0 "$pid" 2>/dev/null; then ok "... and reflect runs on"; else bad "reflect ended when the panel went away"; fi
kill -TERM "$pid" 2>/dev/null
wait "$pid"
rc=$?
if [ "$rc" = 0 ]; then ok "SIGTERM: exit 0"; else bad "SIGTERM: exit $rc"; fi
wait

# Two touchscreens: none is chosen by default, and reflect says so.
mkdir -p /tmp/t3
uitouch /tmp/t2 2>/tmp/t2.err &
uitouch /tmp/t3 2>/tmp/t3.err &
until_ok 60 test -f /tmp/t2/ready -a -f /tmp/t3/ready || bad "uitouch did not make two panels"
reflect --paint /data/sky.png --waves none --keys none --frames 2 --stats \
	</dev/null >/dev/null 2>/tmp/r2.log
rc=$?
if [ "$rc" = 0 ] && grep -q '^reflect: 2 touchscreens (/dev/input/event[0-9]* /dev/input/event[0-9]*): none chosen by default, give --touch$' /tmp/r2.log &&
   ! grep -q 'reflect: touch panel' /tmp/r2.log; then
	ok "two touchscreens: none chosen, said once"
else
	bad "two touchscreens: exit $rc, $(cat /tmp/r2.log)"
fi
: > /tmp/t2/unplug
: > /tmp/t3/unplug
wait

if [ "$failed" != 0 ]; then
	echo "touch test: reflect's log:"
	sed 's/^/  /' /tmp/r.log | grep -v '^  stats:'
fi
echo "touch test: $([ "$failed" = 0 ] && echo "every check passed" || echo FAILED)"
exit "$failed"
