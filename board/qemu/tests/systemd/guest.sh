#!/bin/sh
# Guest half of board/qemu/tests/systemd.sh, started by board-test.service
# once multi-user.target is reached.  The kernel command line names the
# configuration (systemdtest.cfg=bochs, vesa or hd).  Each check prints
# "systemd-test: ok: CHECK" or "systemd-test: FAIL: CHECK: why"; the host
# compares the screendumps (board dump NAME).  Every wait is bounded.  The
# exit status (reported with @@EXIT) is the number of failures.
set -u
exec </dev/null >/dev/console 2>&1
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
CFG="" BOARD_FB=""
for word in $(cat /proc/cmdline); do
	case $word in
	systemdtest.cfg=*) CFG=${word#systemdtest.cfg=} ;;
	board.fb=*) BOARD_FB=${word#board.fb=} ;;
	esac
done
export BOARD_FB
# /bin/board reads with a timeout (read -t), which dash lacks.
board() { bash /usr/local/bin/board "$@"; }
stty -F /dev/ttyS1 raw -echo clocal || { echo "@@ERROR cannot set up /dev/ttyS1"; exit 1; }
echo "@@READY"

fails=0
ok() { echo "systemd-test: ok: $*"; }
fail() {
	echo "systemd-test: FAIL: $*"
	fails=$((fails + 1))
}
note() { echo "systemd-test: $*"; }
# A heading with the seconds since the test started (the board's README
# has the timings).
step() { note "-- $* (t=$((($(now) - t_start) / 100)) s)"; }
# check NAME CMD...: ok when CMD succeeds
check() {
	name=$1
	shift
	if "$@"; then ok "$name"; else fail "$name: '$*' failed"; fi
}
prop() { systemctl show -p "$1" --value reflect.service; }
state() {
	systemctl show -p ActiveState -p SubState reflect.service |
		awk -F= '{ v[$1] = $2 } END { print v["ActiveState"] "/" v["SubState"] }'
}
# Centiseconds since boot.
now() {
	read -r up _ </proc/uptime
	c=${up#*.}
	echo $((${up%.*} * 100 + ${c#0}))
}
# wait_for SECS CMD...: until CMD succeeds, at most SECS seconds; 1 on timeout
wait_for() {
	end=$(($(now) + $1 * 100))
	shift
	until "$@"; do
		[ "$(now)" -lt $end ] || return 1
		sleep 0.5
	done
}
# What reflect wrote (stderr, into the journal) this boot: one line each.
journal_check() {
	journalctl -q --no-pager -o cat -b _SYSTEMD_UNIT=reflect.service _TRANSPORT=stdout >/tmp/msgs
	note "reflect's messages this boot: $(wc -l </tmp/msgs)"
	sort /tmp/msgs | uniq -c | sed 's/^/  /'
	case $CFG in
	bochs) check "journal: the failed starts' messages" grep -q "^reflect: --paint: /nonexistent/sky.png: " /tmp/msgs ;;
	# --paint fits the bundled sky to the screen (cover), so it has no
	# blank bottom: the water starts at the centre row, which the default
	# eye shows, and no other height is chosen.
	hd) check "journal: the fitted sky at 1080p needs no chosen height" \
		sh -c '! grep -q "using height" /tmp/msgs' ;;
	*) check "journal: nothing but one-line messages" true ;;
	esac
	check "journal: each a line 'reflect: ...'" test "$(grep -vc '^reflect: ' /tmp/msgs)" -eq 0
}
# The status to the host, then off (no need to stop the services).
finish() {
	sync
	board req -t 10 EXIT $fails >/dev/null
	systemctl poweroff --force --force
	exit $fails
}
running() { [ "$(state)" = active/running ]; }
# A bounded systemctl: a job that hangs is a failure, not a hung test.
sctl() { timeout 60 systemctl "$@"; }
journal_since() { journalctl -q --no-pager -o cat -u reflect.service --after-cursor="$1"; }
cursor() { journalctl -q -n 0 --show-cursor | sed -n 's/^-- cursor: //p'; }
# What the console shows and how it is set: the text screen with its
# attributes and cursor, the console's modes, the framebuffer's geometry
# and pan offset, its bytes.
console_state() {
	cat /dev/vcsa1 >"$1.vcsa"
	fbtool vtmode >"$1.vt" 2>&1
	stty -F /dev/tty1 -g >"$1.stty" 2>&1
	fbprobe info >"$1.info"
	fbprobe save "$1.raw"
}
same_console() {
	why=""
	for part in vcsa vt stty info raw; do
		cmp -s "$1.$part" "$2.$part" || why="$why $part"
	done
	[ -z "$why" ] && return 0
	echo "  differs:$why; modes $(cat "$1.vt") / $(cat "$2.vt")"
	return 1
}

t_start=$(now)
note "uptime $((t_start / 100)) s: cfg=$CFG fb=$BOARD_FB $(cat /sys/class/graphics/fb0/name 2>/dev/null), $(systemctl --version | head -1)"

# ---- at boot -------------------------------------------------------------
step boot
case $CFG in
bochs) want="bochs-drmdrmfb 800,600" ;;  # loaded by udev
vesa) want="VESA VGA 800,600" ;;         # bochs blacklisted
hd) want="bochs-drmdrmfb 1920,1080" ;;
esac
check "framebuffer: $want" test "$(cat /sys/class/graphics/fb0/name) $(cat /sys/class/graphics/fb0/virtual_size)" = "$want"
# multi-user.target waits for reflect's start job (WantedBy= orders the
# target after it), so reflect is up or has failed by now, unless a
# framebuffer that came late made it restart.
if wait_for 60 running; then
	ok "active (running) after boot"
else
	fail "active (running) after boot: $(state)"
	systemctl status --no-pager reflect.service
fi
systemctl status --no-pager reflect.service | sed -n 's/^ *Active: /  Active: /p'
note "restarts during the boot: $(prop NRestarts)"
check "getty@tty1 gave way" test "$(systemctl is-active getty@tty1.service)" != active
pid=$(prop MainPID)
uid=$(awk '$1 == "Uid:" { print $2 }' "/proc/$pid/status" 2>/dev/null)
video=$(getent group video | cut -d: -f3)
# DynamicUser= takes its ids from 61184-65519.
if [ -n "$uid" ] && [ "$uid" -ge 61184 ] && [ "$uid" -le 65519 ] &&
	awk -v g="$video" '$1 == "Groups:" { for (i = 2; i <= NF; i++) if ($i == g) f = 1 } END { exit !f }' "/proc/$pid/status"; then
	ok "runs as a dynamic user ($uid) in group video"
else
	fail "runs as a dynamic user in group video: uid '$uid', $(grep Groups: "/proc/$pid/status" 2>/dev/null)"
fi
check "tty1 is in graphics mode, reflect's" test "$(fbtool vtmode 2>&1)" = "tty1 graphics process"
# The display the unit leaves to reflect: the DRM card behind bochs's fbdev
# emulation, page flips; on vesafb, fbdev.
holds() { ls -l "/proc/$pid/fd" 2>/dev/null | grep -q " -> $1\$"; }
case $CFG in
vesa) check "display: fbdev /dev/fb0 (vesafb), no DRM card" eval 'holds /dev/fb0 && ! holds "/dev/dri/card.*"' ;;
*) check "display: DRM /dev/dri/card0 (behind bochs's fbdev emulation)" holds /dev/dri/card0 ;;
esac
board dump boot

# ---- stop, start, stop: the screen and the console -------------------------
step stop and start
sctl stop reflect.service
check "stop: inactive, exit status 0" test "$(state) $(prop Result)" = "inactive/dead success"
check "stop: the console is back in text mode" test "$(fbtool vtmode 2>&1)" = "tty1 text auto"
board dump stopped
if [ "$CFG" != bochs ]; then
	journal_check
	finish
fi

console_state /tmp/before
board dump before
sctl start reflect.service
check "start: active (running) when systemctl start returns" running
sctl stop reflect.service
console_state /tmp/after
board dump after
if same_console /tmp/before /tmp/after; then
	ok "stop restores the console and the framebuffer byte for byte"
else
	fail "stop restores the console and the framebuffer byte for byte"
fi

# A picture already on the screen (REFLECT_PAINT= empty): mirrored, and
# back on the screen after the stop.
cp /etc/default/reflect /tmp/default
echo "REFLECT_PAINT=" >>/etc/default/reflect
fbprobe paint xy >/dev/null
console_state /tmp/found
board dump found
sctl start reflect.service
check "REFLECT_PAINT=: active (running)" running
board dump found-lake
sctl stop reflect.service
console_state /tmp/found-after
board dump found-after
if same_console /tmp/found /tmp/found-after; then
	ok "REFLECT_PAINT=: stop restores console and framebuffer byte for byte"
else
	fail "REFLECT_PAINT=: stop restores console and framebuffer byte for byte"
fi
cp /tmp/default /etc/default/reflect

# ---- READY=1 -------------------------------------------------------------
step READY
# systemd runs ExecStartPost= once READY=1 has arrived: the test's drop-in
# (freeze.conf) stops reflect there while /run/reflect-test-freeze exists,
# which freezes the screen as it was at that moment: the first frame.
touch /run/reflect-test-freeze
sctl start reflect.service
rm /run/reflect-test-freeze
pid=$(prop MainPID)
st=$(awk '{ print $3 }' "/proc/$pid/stat" 2>/dev/null)
check "READY=1: active (running), frozen at READY" test "$(state) $st" = "active/running T"
board dump ready
kill -CONT "$pid"

# ---- SIGSEGV: restarted after RestartSec ------------------------------------
step SIGSEGV
# Every start counts towards StartLimitBurst=5 in 120 s, the test's own
# too: a clean count for the restart to come.
systemctl reset-failed reflect.service
n0=$(prop NRestarts) pid0=$(prop MainPID) t0=$(now)
systemctl kill -s SEGV reflect.service
fbprobe save /tmp/crashed.raw
s2=$(state)
note "after SIGSEGV: $s2"
# Compared only when saved before the restart (which is 3 s away).
if [ "$s2" != activating/auto-restart ]; then
	note "SIGSEGV: the screen was saved after the restart, not compared"
elif cmp -s /tmp/crashed.raw /tmp/before.raw; then
	ok "SIGSEGV: the sky is restored before the restart"
else
	fail "SIGSEGV: the sky is restored before the restart"
fi
if wait_for 30 running && [ "$(prop MainPID)" != "$pid0" ]; then
	dt=$(($(now) - t0))
	ok "SIGSEGV: restarted ($((dt / 100)).$((dt % 100 / 10)) s)"
	check "SIGSEGV: not before RestartSec=3" test $dt -ge 300
	check "SIGSEGV: one restart counted" test "$(prop NRestarts)" -eq $((n0 + 1))
else
	fail "SIGSEGV: restarted: $(state), NRestarts $(prop NRestarts)"
fi

# ---- the watchdog ----------------------------------------------------------
step watchdog
# reflect pings every WatchdogSec / 2 = 15 s: systemd's time of the last
# ping moves on ...
systemctl reset-failed reflect.service
pid0=$(prop MainPID) c0=$(cursor)
w0=$(prop WatchdogTimestampMonotonic)
pinged() { [ "$(prop WatchdogTimestampMonotonic)" != "$w0" ]; }
if wait_for 40 pinged && [ "$(prop MainPID)" = "$pid0" ]; then
	ok "watchdog: pinged"
else
	fail "watchdog: pinged: $(state), last ping at $(prop WatchdogTimestampMonotonic) us, was $w0"
fi
# ... and a stopped reflect is killed WatchdogSec after its last ping and
# restarted RestartSec later.
t0=$(now)
systemctl kill -s STOP reflect.service
replaced() { [ "$(prop MainPID)" != "$pid0" ] && running; }
if wait_for 75 replaced; then
	dt=$(($(now) - t0))
	ok "SIGSTOP: restarted by the watchdog ($((dt / 100)) s)"
	check "SIGSTOP: not before 15 s" test $dt -ge 1500
else
	fail "SIGSTOP: restarted by the watchdog: $(state)"
fi
journal_since "$c0" >/tmp/wd.log
check "SIGSTOP: the journal says watchdog timeout" grep -q "Watchdog timeout" /tmp/wd.log
check "SIGSTOP: killed by SIGABRT (its cleanup ran)" grep -q "status=6/ABRT" /tmp/wd.log

# ---- a crash loop ends at the start limit ------------------------------------
step crash loop
systemctl reset-failed reflect.service
c0=$(cursor)
echo "REFLECT_PAINT=--paint /nonexistent/sky.png" >>/etc/default/reflect
sctl restart reflect.service 2>/dev/null
# The unit's Result stays the first failure's (exit-code); the limit is in
# the journal.
failed() { [ "$(state)" = failed/failed ]; }
wait_for 90 failed
journal_since "$c0" >/tmp/loop.log
starts=$(grep -c "^reflect: " /tmp/loop.log)
check "crash loop: failed at the start limit" grep -q "Start request repeated too quickly" /tmp/loop.log
check "crash loop: StartLimitBurst=5 starts" test "$starts" -eq 5
sleep 5
journal_since "$c0" >/tmp/loop2.log
check "crash loop: no start after the limit" test "$(grep -c "^reflect: " /tmp/loop2.log)" -eq "$starts"
sed -n 's/^/  /; /^  reflect: /p' /tmp/loop.log | sort | uniq -c
cp /tmp/default /etc/default/reflect
systemctl reset-failed reflect.service
sctl start reflect.service
check "after reset-failed: active (running) again" running

# ---- the journal -------------------------------------------------------------
step journal
journal_check
step done
# For the log: what systemd did with the unit, and when.
journalctl -q --no-pager -o short-monotonic -b -u reflect.service | sed 's/^/  journal: /'

finish
