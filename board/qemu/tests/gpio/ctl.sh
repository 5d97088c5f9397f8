# /bin/ctl in the gpio test's guest: what host.py asks the guest to do, one
# command per call of "board serve".  Every wait is bounded.
#
#   ctl press K HOLD            line K pulled down (pressed: the buttons
#                               are active-low) for HOLD seconds, then up;
#                               prints "@@LOG press: T0 T1" (uptime before
#                               and after: the hold as it happened)
#   ctl bounce K N HOLD         a chattering press: N down/up pairs
#                               back to back, then down; HOLD s later the
#                               same chatter on release, ending up; prints
#                               "@@LOG bounce: T0 T1 T2 T3" (uptime around
#                               each chatter)
#   ctl start NAME ARGS...      reflect ARGS in the background, stdin
#                               /dev/null, stderr in /tmp/NAME.log,
#                               exit status later in /tmp/NAME.rc
#   ctl alive NAME              exit 0 if it still runs
#   ctl stop NAME [SECS]        SIGTERM, then wait up to SECS (default 10)
#                               for it to end; prints "rc N"
#   ctl wait NAME [SECS]        wait for it to end by itself; "rc N"
#   ctl log NAME                its log, as "@@LOG NAME: line" markers
#   ctl out TAG CMD...          CMD's output (and status), as markers
set -u
sim=$(cat /tmp/sim.buttons)

pull() { echo "$2" > "$sim/sim_gpio$1/pull"; }

waitrc() { # NAME SECS
	i=0
	while [ ! -f "/tmp/$1.rc" ]; do
		i=$((i + 1))
		[ $i -le $(($2 * 20)) ] || { echo "@@LOG $1: rc timeout"; return 1; }
		sleep 0.05
	done
	echo "@@LOG $1: rc $(cat "/tmp/$1.rc")"
}

cmd=$1
shift
case $cmd in
press)
	read -r t0 _ < /proc/uptime
	pull "$1" pull-down
	sleep "$2"
	pull "$1" pull-up
	read -r t1 _ < /proc/uptime
	echo "@@LOG press: $t0 $t1"
	;;
bounce)
	# The chatter's span, from /proc/uptime (10 ms steps) read by the
	# shell itself, so the host can check it stayed within the debounce.
	read -r t0 _ < /proc/uptime
	i=0
	while [ $i -lt "$2" ]; do pull "$1" pull-down; pull "$1" pull-up; i=$((i + 1)); done
	pull "$1" pull-down
	read -r t1 _ < /proc/uptime
	sleep "$3"
	read -r t2 _ < /proc/uptime
	i=0
	while [ $i -lt "$2" ]; do pull "$1" pull-up; pull "$1" pull-down; i=$((i + 1)); done
	pull "$1" pull-up
	read -r t3 _ < /proc/uptime
	echo "@@LOG bounce: $t0 $t1 $t2 $t3"
	;;
start)
	name=$1
	shift
	rm -f "/tmp/$name.rc" "/tmp/$name.pid"
	: > "/tmp/$name.log"
	# The wrapper shell is reflect's parent, so it can collect the status.
	sh -c 'reflect "$@" </dev/null 4<&- >/dev/null 2>>"/tmp/$0.log" & echo $! > "/tmp/$0.pid"
		wait $!; echo $? > "/tmp/$0.rc"' "$name" "$@" &
	i=0
	while [ ! -s "/tmp/$name.pid" ]; do
		i=$((i + 1)); [ $i -le 100 ] || exit 1; sleep 0.05
	done
	;;
alive)
	[ ! -f "/tmp/$1.rc" ] && kill -0 "$(cat "/tmp/$1.pid")" 2>/dev/null
	;;
stop)
	[ -f "/tmp/$1.rc" ] || kill -TERM "$(cat "/tmp/$1.pid")" 2>/dev/null
	waitrc "$1" "${2:-10}"
	;;
wait)
	waitrc "$1" "${2:-10}"
	;;
log)
	sed "s/^/@@LOG $1: /" "/tmp/$1.log"
	;;
out)
	tag=$1
	shift
	"$@" > /tmp/out.txt 2>&1
	rc=$?
	sed "s/^/@@LOG $tag: /" /tmp/out.txt
	echo "@@LOG $tag: rc $rc"
	;;
*)
	echo "ctl: unknown command $cmd" >&2
	exit 2
	;;
esac
