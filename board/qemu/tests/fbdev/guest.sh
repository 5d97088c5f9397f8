# Guest half of board/qemu/tests/fbdev.sh (and of arm64.sh), run as
# /test.sh.  The kernel command line names the configuration
# (fbtest.cfg=vesa32), which groups of steps to run
# (fbtest.sets=basic,signals,vt,novt,single,frames,moments,baddev or
# layout), the frames step's run (fbtest.frames=4 fbtest.fps=0.5) and the
# moments step's times (fbtest.moments=0.7,4.1).  Every step runs; each
# failed check prints "fbdev-test: FAIL: ..." and the exit status is the
# number of failures.  The host compares the dumps.
set -u
CFG="" SETS="" TRIES=20 FRAMES=4 FPS=0.5 MOMENTS=""
for word in $(cat /proc/cmdline); do
	case $word in
	fbtest.cfg=*) CFG=${word#fbtest.cfg=} ;;
	fbtest.sets=*) SETS=$(echo "${word#fbtest.sets=}" | tr , ' ') ;;
	fbtest.tries=*) TRIES=${word#fbtest.tries=} ;;
	fbtest.frames=*) FRAMES=${word#fbtest.frames=} ;;
	fbtest.fps=*) FPS=${word#fbtest.fps=} ;;
	fbtest.moments=*) MOMENTS=$(echo "${word#fbtest.moments=}" | tr , ' ') ;;
	esac
done
# What --stats must say about the pages, as measured on each driver.
case $CFG in
vesa32 | vesa16) MODE="single buffer (the driver cannot pan: ypanstep is 0)" ;;
bochs | bochs2) MODE="single buffer (bochs-drmdrmfb is a DRM fbdev emulation of card0: a pan it accepts may not be shown)" ;;
virtio | virtio2) MODE="single buffer (virtio_gpudrmfb is a DRM fbdev emulation of card0: a pan it accepts may not be shown)" ;;
cirrus) MODE="fbdev /dev/fb0 800x600 rgb565, double buffer (pan)" ;;
*) MODE="" ;;
esac
fails=0
fail() {
	echo "fbdev-test: FAIL: $*"
	fails=$((fails + 1))
}
note() { echo "fbdev-test: $*"; }
has() { case " $SETS " in *" $1 "*) return 0 ;; esac; return 1; }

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
console_is() {
	m=$(fbtool vtmode 2>&1)
	[ "$m" = "$2" ] || fail "$1: console is '$m', expected '$2'"
}
# The screen equals the sky saved at the start (what fbprobe reads back:
# the mapping; the dumps prove what is shown).
screen_is_sky() {
	fbprobe save /tmp/now.raw || fail "$1: fbprobe save failed"
	cmp -s /tmp/sky.raw /tmp/now.raw || fail "$1: the screen is not the sky any more"
	fbprobe info | grep -E 'offset|virtual' > /tmp/info.now
	cmp -s /tmp/info.sky /tmp/info.now ||
		fail "$1: pan offset or virtual size not restored: $(tr '\n' ' ' < /tmp/info.now)"
}
# start LABEL ARGS...: reflect in the background, $pid; waits (at most 10 s)
# until its console is in graphics mode (with --no-vt: 1.5 s), then 0.5 s
# more so both pages hold a frame.
start() {
	label=$1
	shift
	reflect --fb /dev/fb0 "$@" >/tmp/bg.out 2>&1 &
	pid=$!
	case " $* " in
	*" --no-vt "*) sleep 1.5 ;;
	*)
		i=0
		while [ "$(fbtool vtmode 2>&1)" != "tty1 graphics process" ]; do
			i=$((i + 1))
			if [ $i -gt 100 ] || ! kill -0 $pid 2>/dev/null; then
				fail "$label: reflect did not take over the console"
				cat /tmp/bg.out
				break
			fi
			sleep 0.1
		done
		;;
	esac
	sleep 0.5
}
# stop LABEL SIGNAL WANT...: signal the background reflect, wait for it,
# its exit status must be one of WANT.
stop() {
	label=$1 sig=$2
	shift 2
	kill -"$sig" $pid
	wait $pid
	rc=$?
	sed "s/^/  $label: /" /tmp/bg.out
	for w in "$@"; do
		[ "$rc" -eq "$w" ] && return 0
	done
	fail "$label: exit status $rc after SIG$sig, expected $*"
}

# waiting PID: one line naming the wait reflect PID is in between two
# frames, or status 1 while it draws (or is gone): its main thread asleep
# in clock_nanosleep (230), poll (7), ppoll (271) or nanosleep (35) (x86-64
# numbers), and how often it has gone to sleep so far, which stays the
# same for as long as that one sleep lasts.
waiting() {
	read -r _ _ st _ 2>/dev/null </proc/"$1"/stat && [ "$st" != Z ] || return 1
	read -r nr _ 2>/dev/null </proc/"$1"/syscall || return 1
	case $nr in 7 | 35 | 230 | 271) ;; *) return 1 ;; esac
	echo "$nr $(grep '^voluntary_ctxt_switches' /proc/"$1"/status)"
}
# frames_dump LABEL N ARGS...: reflect --frames N --keep ARGS in the
# background, and for each of the N - 1 waits between its frames one dump,
# LABEL-I.ppm, taken while reflect stays in that one wait from before the
# dump until after it: the screen then shows frame I whole, whatever the
# buffering (a dump that straddles a frame is taken again, in the next
# wait).  LABEL-kept.ppm is the last frame, kept at exit.  Slowness cannot
# make a dump show another frame; a wait missed altogether (a dump longer
# than a frame period) is a failure here.
frames_dump() {
	label=$1 n=$2
	shift 2
	reflect --fb /dev/fb0 --frames "$n" --keep "$@" >/tmp/bg.out 2>&1 &
	pid=$!
	i=0 seen="" again=0 polls=0
	while [ $polls -lt 3000 ]; do
		if ! read -r _ _ st _ 2>/dev/null </proc/$pid/stat || [ "$st" = Z ]; then
			break
		fi
		polls=$((polls + 1))
		if ! w=$(waiting $pid) || [ "$w" = "$seen" ]; then
			sleep 0.02
			continue
		fi
		board dump "$label-$i"
		if [ "$(waiting $pid)" = "$w" ]; then
			i=$((i + 1)) seen=$w
		else
			again=$((again + 1))
		fi
	done
	wait $pid
	rc=$?
	sed "s/^/  $label: /" /tmp/bg.out
	[ $rc -eq 0 ] || fail "$label: exit status $rc, expected 0"
	board dump "$label-kept"
	note "frames: $label: $i dumps between $n frames ($again taken again)"
	[ $i -eq $((n - 1)) ] ||
		fail "$label: saw $i waits between $n frames, expected $((n - 1))"
}

note "fb=$BOARD_FB cfg=$CFG sets: $SETS"
fbprobe info | sed 's/^/  /'

# A number 0 .. N-1, from the kernel's random pool.
random_below() {
	echo $(($(od -An -N2 -tu2 /dev/urandom | tr -d ' ') % $1))
}
# sleep_ms N: N milliseconds.
sleep_ms() {
	sleep "$(printf '%d.%03d' $(($1 / 1000)) $(($1 % 1000)))"
}
# race LABEL SIGNAL WANT ARGS...: TRIES runs of reflect ARGS, every
# second one with --single-buffer, each hit by SIGNAL (TERM2: SIGTERM
# twice, up to a few milliseconds apart) at a random moment while its
# render threads draw; after each the screen, the pan offset and the
# console must be as before, byte for byte.  Prints "race: LABEL: N tries,
# N restored byte for byte (...)".  ARGS have --stats: the startup line
# tells which tries were double buffered.
race() {
	label=$1 sig=$2 want=$3
	shift 3
	tries=0 good=0 emergency=0 double=0
	while [ $tries -lt "$TRIES" ]; do
		tries=$((tries + 1))
		buf=""
		[ $((tries % 2)) -eq 0 ] && buf=--single-buffer
		reflect --fb /dev/fb0 "$@" $buf >/tmp/bg.out 2>&1 &
		pid=$!
		i=0
		while [ "$(fbtool vtmode 2>&1)" != "tty1 graphics process" ] && [ $i -lt 200 ]; do
			i=$((i + 1))
			sleep 0.05
		done
		sleep_ms $((100 + $(random_below 300)))
		if [ "$sig" = TERM2 ]; then
			# a busy wait in the shell: a sleep process would take
			# longer than the cleanup the second signal is for
			n=$(random_below 200) j=0
			kill -TERM $pid
			while [ $j -lt "$n" ]; do j=$((j + 1)); done
			kill -TERM $pid
		else
			kill -"$sig" $pid
		fi
		wait $pid
		rc=$?
		why=""
		case " $want " in *" $rc "*) ;; *) why="exit status $rc, expected $want" ;; esac
		[ "$rc" -eq 0 ] || emergency=$((emergency + 1))
		fbprobe save /tmp/now.raw
		if ! cmp -s /tmp/sky.raw /tmp/now.raw; then
			rows=$(cmp -l /tmp/sky.raw /tmp/now.raw | awk -v s="$ROW" \
				'{ k = int(($1 - 1) / s); if (!(k in r)) { r[k] = 1; n++ } } END { print n + 0 }')
			why="${why:+$why; }$rows rows differ from the sky"
		fi
		fbprobe info | grep -E 'offset|virtual' > /tmp/info.now
		cmp -s /tmp/info.sky /tmp/info.now ||
			why="${why:+$why; }pan offset or virtual size: $(tr '\n' ' ' < /tmp/info.now)"
		m=$(fbtool vtmode 2>&1)
		[ "$m" = "tty1 text auto" ] || why="${why:+$why; }console '$m'"
		# Which pages this try had, from its startup line (--stats;
		# a try stopped before printing it says nothing).
		if grep -qF "double buffer (pan)" /tmp/bg.out; then
			[ -z "$buf" ] || why="${why:+$why; }double buffered with $buf"
			double=$((double + 1))
		fi
		if [ -z "$why" ]; then
			good=$((good + 1))
		else
			fail "$label: try $tries${buf:+ $buf}: $why"
			sed "s/^/  $label: /" /tmp/bg.out
			# the next try needs the sky and a text console again
			# (reflect keeps the console as it finds it)
			fbtool kdmode text >/dev/null 2>&1
			reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none >/dev/null 2>&1
		fi
	done
	note "race: $label: $tries tries, $good restored byte for byte ($emergency by the emergency restore, $double seen double buffered)"
	# Where the driver pans, the race is for the double buffer's restore
	# paths: some tries must have been seen in it.
	case $MODE in *"double buffer (pan)"*)
		[ $double -gt 0 ] || fail "$label: no try was seen double buffered" ;;
	esac
}

if has race; then
	run 0 race-sky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	fbprobe save /tmp/sky.raw
	fbprobe info | grep -E 'offset|virtual' > /tmp/info.sky
	ROW=$(fbprobe info | awk -F= '$1 == "xres" { x = $2 } $1 == "bits_per_pixel" { b = $2 } END { print x * b / 8 }')
	race QUIT QUIT 131 --threads 4 --fps 30 --stats
	race ABRT ABRT 134 --threads 4 --fps 30 --stats
	race SEGV SEGV 139 --threads 4 --fps 30 --stats
	race "TERM twice" TERM2 "143 0" --threads 4 --fps 30 --stats
	board dump race
	if ! has basic; then
		echo "fbdev-test: $fails failures"
		exit $fails
	fi
fi

if has layout; then
	run 1 layout reflect --fb /dev/fb0 --frames 1
	says layout "/dev/fb0: unsupported pixel layout (found 8 bpp, red 0/8, green 0/8, blue 0/8 as offset/length): 8 bpp (palette) is not supported"
	says layout "supported: xrgb8888"
	console_is layout "tty1 text auto"
	echo "fbdev-test: $fails failures"
	exit $fails
fi

if has asfound; then
	# A console another program left in graphics mode, panned to its
	# second page: reflect puts it back so, after a stop and a crash.
	# First thing after the boot: after the console switches below, the
	# DRM emulation refuses a pan by another program (ENOSPC).  What the
	# mapping holds is compared, not screendumps: measured on this
	# kernel, the emulation does not bring writes to the second page to
	# the screen (after --paint there the dump still shows the frame
	# before).  cirrusfb starts with one page: the virtual height is
	# doubled first (and put back after), as the other program would.
	yres=$(fbprobe info | awk -F= '$1 == "yres" { print $2 }')
	vyres=$(fbprobe info | awk -F= '$1 == "yres_virtual" { print $2 }')
	if [ "$vyres" -lt $((2 * yres)) ]; then
		fbtool virtual $((2 * yres)) || fail "asfound: fbtool virtual"
	fi
	fbtool kdmode graphics || fail "asfound: fbtool kdmode"
	fbtool pan "$yres" || fail "asfound: fbtool pan"
	run 0 asfound-sky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	console_is asfound-sky "tty1 graphics auto"
	fbprobe info | grep -E 'offset|virtual' > /tmp/info.found
	grep -qx "yoffset=$yres" /tmp/info.found ||
		fail "asfound-sky: not at line $yres: $(tr '\n' ' ' < /tmp/info.found)"
	fbprobe save /tmp/found.raw
	for how in TERM:0 SEGV:139; do
		start "asfound-${how%:*}" --fps 10
		stop "asfound-${how%:*}" "${how%:*}" "${how#*:}"
		console_is "asfound-${how%:*}" "tty1 graphics auto"
		fbprobe info | grep -E 'offset|virtual' > /tmp/info.now
		cmp -s /tmp/info.found /tmp/info.now ||
			fail "asfound-${how%:*}: pan offset or virtual size: $(tr '\n' ' ' < /tmp/info.now)"
		fbprobe save /tmp/now.raw
		cmp -s /tmp/found.raw /tmp/now.raw || fail "asfound-${how%:*}: the screen is not as found"
	done
	fbtool pan 0
	fbtool kdmode text
	[ "$vyres" -ge $((2 * yres)) ] || fbtool virtual "$vyres" ||
		fail "asfound: fbtool virtual $vyres"
fi

if has frames; then
	# Every frame of a bounded run on the screen, not only the last:
	# one dump per wait between two frames (see frames_dump), the last
	# frame kept at exit.  The host compares dump I with frame I of
	# reflect --image at the same --time and --fps.  Before the console
	# switches below: after those the DRM emulation refuses pans (see
	# asfound), which would hide what an accepted pan shows.
	run 0 frames-sky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	frames_dump frames "$FRAMES" --fps "$FPS" --time 2.5 --stats
fi

# ---- the sky record, on a console found panned (src/display/skyrecord.h)
# A reflect killed on the console asfound leaves: the next start puts back
# the pan offset and the graphics mode that run found, and the screen.
if has asfound; then
	# as above: cirrusfb's virtual height is doubled for the second page
	if [ "$vyres" -lt $((2 * yres)) ]; then
		fbtool virtual $((2 * yres)) || fail "asfound-kill: fbtool virtual"
	fi
	fbtool kdmode graphics || fail "asfound-kill: fbtool kdmode"
	fbtool pan "$yres" || fail "asfound-kill: fbtool pan"
	# what is on that page now (the frames step, double-buffered where
	# the driver pans, has drawn there since) is the console as found
	fbprobe info | grep -E 'offset|virtual' > /tmp/info.found
	fbprobe save /tmp/found.raw
	reflect --fb /dev/fb0 --fps 10 >/tmp/bg.out 2>&1 &
	pid=$!
	sleep 2
	kill -KILL $pid
	wait $pid
	note "asfound-kill: killed, the screen at line $(fbprobe info | awk -F= '$1 == "yoffset" { print $2 }')"
	run 0 asfound-restore reflect --fb /dev/fb0 --frames 2 --fps 10 --waves none
	says asfound-restore "/dev/fb0: put back the sky that reflect (pid $pid) left under its water when it was killed; tty1 goes back to graphics mode at exit"
	console_is asfound-restore "tty1 graphics auto"
	fbprobe info | grep -E 'offset|virtual' > /tmp/info.now
	cmp -s /tmp/info.found /tmp/info.now ||
		fail "asfound-restore: pan offset or virtual size: $(tr '\n' ' ' < /tmp/info.now)"
	fbprobe save /tmp/now.raw
	cmp -s /tmp/found.raw /tmp/now.raw || fail "asfound-restore: the screen is not as found"
	[ ! -e /run/reflect/fb0.sky ] || fail "asfound-restore: the record is left"
	fbtool pan 0
	fbtool kdmode text
	[ "$vyres" -ge $((2 * yres)) ] || fbtool virtual "$vyres" ||
		fail "asfound-kill: fbtool virtual $vyres"
fi
# ---- end of the sky record on a console found panned ---------------------

# The sky: painted by reflect itself, restored at exit.
run 0 sky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none --stats
says sky "$MODE"
console_is sky "tty1 text auto"
board dump sky
fbprobe save /tmp/sky.raw
fbprobe info | grep -E 'offset|virtual' > /tmp/info.sky

# Calm water (time-independent), left on the screen with --keep.
run 0 calm reflect --fb /dev/fb0 --frames 4 --fps 20 --waves none --keep
console_is calm "tty1 text auto"
board dump calm

# Waves: one frame at a fixed time.
run 0 waves reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --time 2.5 --keep
board dump waves

if has moments; then
	# More moments (fbtest.moments=), a run of one kept frame each: the
	# host compares every dump with --image at that --time.
	for t in $MOMENTS; do
		run 0 "frame-$t" reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --time "$t" --keep
		board dump "frame-$t"
	done
fi

# SIGTERM while running: the sky comes back byte for byte.
run 0 resky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
screen_is_sky resky
board dump before
start term --waves none --fps 10
console_is term "tty1 graphics process"
sleep 0.5 # margin for a slow emulator: both pages drawn
board dump running
# A second reflect on the same device: refused in one line naming the
# first, which goes on undisturbed.
fbprobe save /tmp/held.raw
run 1 second reflect --fb /dev/fb0 --frames 1
says second "reflect: /dev/fb0: in use by reflect (pid $pid)"
[ "$(wc -l < /tmp/out)" -eq 1 ] || fail "second: not one line of output"
console_is second "tty1 graphics process"
fbprobe save /tmp/now.raw
cmp -s /tmp/held.raw /tmp/now.raw || fail "second: the screen changed"
kill -0 $pid 2>/dev/null || fail "second: the first reflect is gone"
stop term TERM 0
board dump after
console_is term "tty1 text auto"
screen_is_sky term

if has signals; then
	for s in INT HUP; do
		start "$s" --waves none --fps 10
		stop "$s" "$s" 0
		console_is "$s" "tty1 text auto"
		screen_is_sky "$s"
	done
	# A crash: the handler restores what it safely can, then dies by
	# the signal (the shell sees 128 + signal).
	start segv --fps 10
	stop segv SEGV 139
	console_is segv "tty1 text auto"
	screen_is_sky segv
	start abrt --fps 10
	stop abrt ABRT 134
	console_is abrt "tty1 text auto"
	screen_is_sky abrt
	# Two signals at once: the second may land during cleanup (then
	# 128 + 15) or merge with the first (0); the console and the screen
	# come back either way.
	start twice --fps 10
	kill -TERM $pid
	stop twice TERM 0 143
	console_is twice "tty1 text auto"
	screen_is_sky twice
fi

# ---- the sky record (src/display/skyrecord.h) ---------------------------
# A reflect killed by SIGKILL leaves its water on the screen, the console in
# graphics mode and its record of the sky in /run/reflect; the next start
# (no --paint) puts the sky back, draws from it, and at its end leaves the
# sky and the text console, byte for byte.  With the signals set.
SKYREC=/run/reflect/fb0.sky
no_record() {
	[ ! -e $SKYREC ] || fail "$1: $SKYREC is left after a clean end"
	for t in /run/reflect/.reflect-*.tmp; do
		[ ! -e "$t" ] || fail "$1: temporary file left: $t"
	done
}
# sky_kill LABEL ARGS...: reflect ARGS started on the sky and killed;
# $killed is its PID.
sky_kill() {
	label=$1
	shift
	start "$label" "$@"
	[ -s $SKYREC ] || fail "$label: no record while running"
	kill -KILL $pid
	wait $pid
	killed=$pid
	# the page shown: with two pages the first may still hold the sky
	fbprobe shown /tmp/now.raw
	cmp -s /tmp/sky.raw /tmp/now.raw && fail "$label: the sky is on the screen after SIGKILL"
	console_is "$label" "tty1 graphics process"
	[ -s $SKYREC ] || fail "$label: the record went with SIGKILL"
	# On the second page where there is one (the water is there too),
	# the next start must pan back to where the killed run began: left
	# there by the killed run, or panned there now if the driver lets
	# another program pan (the DRM emulation may refuse: ENOSPC).
	yres=$(fbprobe info | awk -F= '$1 == "yres" { print $2 }')
	vyres=$(fbprobe info | awk -F= '$1 == "yres_virtual" { print $2 }')
	off=$(fbprobe info | awk -F= '$1 == "yoffset" { print $2 }')
	if [ "$off" = 0 ] && [ "$vyres" -ge $((2 * yres)) ]; then
		fbtool pan "$yres" 2>/dev/null && off=$yres
	fi
	note "$label: killed, the screen at line $off"
}
restored_line() {
	echo "/dev/fb0: put back the sky that reflect (pid $1) left under its water when it was killed; tty1 goes back to text mode at exit"
}
if has signals; then
	# A crash's handler removes the record with the screen restored.
	start sky-segv --fps 10
	[ -s $SKYREC ] || fail "sky-segv: no record while running"
	stop sky-segv SEGV 139
	no_record sky-segv
	# The calm frame reflect draws from the sky, for comparison.
	run 0 sky-calm reflect --fb /dev/fb0 --frames 4 --fps 20 --waves none --keep
	fbprobe save /tmp/skycalm.raw
	no_record sky-calm
	run 0 sky-resky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	screen_is_sky sky-resky

	# Killed; the next run's frames come from the sky, not the lake.
	sky_kill sky-kill --fps 10
	run 0 sky-frames reflect --fb /dev/fb0 --frames 4 --fps 20 --waves none --keep
	says sky-frames "$(restored_line $killed)"
	[ "$(wc -l < /tmp/out)" -eq 1 ] || fail "sky-frames: not one line of output"
	fbprobe save /tmp/now.raw
	cmp -s /tmp/skycalm.raw /tmp/now.raw || fail "sky-frames: the frames were not drawn from the sky"
	fbprobe info | grep -E 'offset|virtual' > /tmp/info.now
	cmp -s /tmp/info.sky /tmp/info.now ||
		fail "sky-frames: pan offset or virtual size not restored: $(tr '\n' ' ' < /tmp/info.now)"
	console_is sky-frames "tty1 text auto"
	no_record sky-frames

	# Killed; the next run, stopped by SIGTERM, leaves the sky.
	run 0 sky-resky2 reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	sky_kill sky-kill2 --fps 10
	reflect --fb /dev/fb0 --waves none --fps 10 >/tmp/bg.out 2>&1 &
	pid=$!
	i=0
	until grep -qF "$(restored_line $killed)" /tmp/bg.out; do
		i=$((i + 1))
		if [ $i -gt 100 ] || ! kill -0 $pid 2>/dev/null; then
			fail "sky-term: reflect did not put the sky back"
			break
		fi
		sleep 0.1
	done
	sleep 1 # frames drawn into every page
	fbprobe save /tmp/now.raw
	cmp -s /tmp/skycalm.raw /tmp/now.raw || fail "sky-term: the frames shown were not drawn from the sky"
	[ -s $SKYREC ] || fail "sky-term: no record of its own"
	cp $SKYREC /tmp/record.sky
	stop sky-term TERM 0
	console_is sky-term "tty1 text auto"
	screen_is_sky sky-term
	no_record sky-term

	# Damaged records: refused in one line, removed, the screen left be.
	head -c 1000 /tmp/record.sky > $SKYREC
	run 0 sky-short reflect --fb /dev/fb0 --frames 1 --waves none
	says sky-short "reflect: $SKYREC: ignored and removed: truncated (1000 of "
	cp /tmp/record.sky $SKYREC
	printf '\377' | dd of=$SKYREC bs=1 seek=5000 conv=notrunc 2>/dev/null
	run 0 sky-sum reflect --fb /dev/fb0 --frames 1 --waves none
	says sky-sum "reflect: $SKYREC: ignored and removed: checksum mismatch"
	[ "$(wc -l < /tmp/out)" -eq 1 ] || fail "sky-sum: not one line of output"
	screen_is_sky sky-sum
	no_record sky-sum
fi
# ---- end of the sky record ------------------------------------------------

# ---- snapshots (src/app/snapshot.h) -------------------------------------
# SIGUSR1 to a running reflect: a PNG of the screen as shown in
# --snapshot-dir, one line on stderr, and the run goes on, drawing.  The
# host compares the screendumps: before the signal (snap-running), after
# it (snap-after, the run going on) and of the PNG painted back with
# --paint, which is what reflect restores at exit (snap-painted): the
# PNG must show what the screen showed.  (Not the mapping: on cirrus,
# panned, fbprobe shown reads another page than the one shown.)  Into a
# directory that is missing: one line saying so, and the run goes on.
# Calm water, so that the screen stays the same while it is taken.
# snap_signal LABEL: SIGUSR1 to $pid, then (at most 20 s) a line of it in
# /tmp/bg.out; reflect must still run half a second later.
snap_signal() {
	kill -USR1 $pid
	i=0
	until grep -qF "reflect: snapshot: " /tmp/bg.out; do
		i=$((i + 1))
		if [ $i -gt 200 ]; then
			fail "$1: no snapshot line"
			break
		fi
		sleep 0.1
	done
	sleep 0.5
	kill -0 $pid 2>/dev/null || fail "$1: reflect ended after SIGUSR1"
}
# snap_steady LABEL: (at most 10 s) until the first page holds water, not
# the sky, and stays the same; then 0.5 s for a second page.
snap_steady() {
	i=0
	while :; do
		fbprobe save /tmp/snap-a.raw
		sleep 0.3
		fbprobe save /tmp/snap-b.raw
		if ! cmp -s /tmp/sky.raw /tmp/snap-b.raw &&
			cmp -s /tmp/snap-a.raw /tmp/snap-b.raw; then
			sleep 0.5
			return 0
		fi
		i=$((i + 1))
		[ $i -lt 30 ] || { fail "$1: the screen does not settle"; return 1; }
	done
}
if has signals; then
	run 0 snap-resky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	mkdir -p /tmp/snaps
	start snap --waves none --fps 10 --snapshot-dir /tmp/snaps
	snap_steady snap
	board dump snap-running
	snap_signal snap
	board dump snap-after
	stop snap TERM 0
	snap=$(ls /tmp/snaps)
	case $snap in
	reflect-[0-9]*-[0-9]*-1.png) ;;
	*) fail "snap: /tmp/snaps holds '$snap'" ;;
	esac
	[ "$(grep -c "snapshot: " /tmp/bg.out)" -eq 1 ] &&
		grep -qx "reflect: snapshot: /tmp/snaps/$snap" /tmp/bg.out ||
		fail "snap: not one line naming the file"
	run 0 snap-paint reflect --fb /dev/fb0 --paint "/tmp/snaps/$snap" --frames 1 --waves none
	board dump snap-painted
	run 0 snap-resky2 reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	start snap-missing --waves none --fps 10 --snapshot-dir /tmp/no-such-dir
	snap_signal snap-missing
	stop snap-missing TERM 0
	[ "$(grep -c "snapshot: " /tmp/bg.out)" -eq 1 ] || fail "snap-missing: not one line"
	grep -q "^reflect: snapshot: /tmp/no-such-dir/reflect-.*: No such file or directory\$" /tmp/bg.out ||
		fail "snap-missing: the line does not say why"
	[ ! -e /tmp/no-such-dir ] || fail "snap-missing: the directory was made"
	screen_is_sky snap-missing
fi
# ---- end of snapshots ----------------------------------------------------

if has vt; then
	# Switching consoles: reflect lets go, the other VT draws, and
	# switching back repaints the calm frame.
	start vt --waves none --fps 10
	timeout 5 chvt 2 || fail "vt: chvt 2 did not complete (switch not acknowledged?)"
	sleep 0.3
	console_is vt-away "tty2 text auto"
	board dump away
	timeout 5 chvt 1 || fail "vt: chvt 1 did not complete"
	sleep 1
	console_is vt-back "tty1 graphics process"
	board dump back
	stop vt TERM 0
	console_is vt "tty1 text auto"
	screen_is_sky vt
	# Stopped while switched away: the other console's screen is not
	# touched, and tty1 is back in text mode when it is shown again.
	start vt-gone --waves none --fps 10
	timeout 5 chvt 2 || fail "vt-gone: chvt 2 did not complete"
	sleep 0.3
	fbprobe save /tmp/other.raw
	stop vt-gone TERM 0
	console_is vt-gone "tty2 text auto"
	fbprobe save /tmp/now.raw
	cmp -s /tmp/other.raw /tmp/now.raw || fail "vt-gone: reflect wrote over another console's screen"
	timeout 5 chvt 1 || fail "vt-gone: chvt 1 did not complete"
	console_is vt-gone "tty1 text auto"
	run 0 vt-resky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	screen_is_sky vt-resky
fi

if has novt; then
	start novt --no-vt --waves none --fps 10
	console_is novt "tty1 text auto"
	board dump novt
	stop novt TERM 0
	screen_is_sky novt
fi

if has single; then
	run 0 single reflect --fb /dev/fb0 --single-buffer --frames 3 --fps 20 --waves none --keep --stats
	says single "single buffer (--single-buffer)"
	board dump single
	run 0 single-resky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
fi

# ---- --follow-sky (src/display/skywatch.h) --------------------------------
# Another program paints a new sky over the whole first page while reflect
# --follow-sky runs: fbprobe load of what reflect --paint put there from
# /data/sky2.png.  The water follows (the host compares the dump follow
# with reflect --image of that sky), and what is put back at the end is
# the new sky: by close (SIGTERM), by the crash handler (SIGSEGV), and by
# the next start from the record a SIGKILL left.
if has follow; then
	run 0 follow-sky2 reflect --fb /dev/fb0 --paint /data/sky2.png --frames 1 --waves none
	fbprobe save /tmp/sky2.raw
	for how in TERM:0 SEGV:139 KILL:137; do
		sig=${how%:*}
		run 0 "follow-$sig-sky" reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
		start "follow-$sig" --follow-sky --waves none --fps 10
		fbprobe load /tmp/sky2.raw || fail "follow-$sig: fbprobe load failed"
		sleep 2 # the new sky taken, and the water drawn again
		[ "$sig" != TERM ] || board dump follow
		if [ "$sig" = KILL ]; then
			kill -KILL $pid
			wait $pid
			[ -s $SKYREC ] || fail "follow-KILL: no record left"
			run 0 follow-restore reflect --fb /dev/fb0 --frames 1 --waves none
			says follow-restore "$(restored_line $pid)"
		else
			stop "follow-$sig" "$sig" "${how#*:}"
		fi
		console_is "follow-$sig" "tty1 text auto"
		fbprobe save /tmp/now.raw
		cmp -s /tmp/sky2.raw /tmp/now.raw || fail "follow-$sig: the screen is not the new sky"
	done
	board dump follow-after
	run 0 follow-resky reflect --fb /dev/fb0 --paint /data/sky.png --frames 1 --waves none
	screen_is_sky follow-resky
fi

if has baddev; then
	run 1 missing reflect --fb /dev/fb7 --frames 1
	says missing "/dev/fb7: no such device"
	run 1 null reflect --fb /dev/null --frames 1
	says null "/dev/null: not a framebuffer device (FBIOGET_VSCREENINFO: "
	run 1 tty0 reflect --fb /dev/tty0 --frames 1
	says tty0 "/dev/tty0: not a framebuffer device"

	# Permissions: a user outside the device's group, then inside it
	# (but without the console), then inside it with --no-vt.
	echo "video:x:44:" >> /etc/group
	chown 0:44 /dev/fb0 && chmod 0660 /dev/fb0 || fail "perm: cannot chown /dev/fb0"
	run 1 perm fbtool asuser 1000 1000 -- reflect --fb /dev/fb0 --frames 1
	says perm "/dev/fb0: permission denied (join the 'video' group"
	run 1 perm-vt fbtool asuser 1000 1000,44 -- reflect --fb /dev/fb0 --frames 1
	says perm-vt "pass --no-vt"
	run 0 perm-novt fbtool asuser 1000 1000,44 -- reflect --fb /dev/fb0 --no-vt --frames 1 --waves none
	# What the kiosk service does (TTYPath=/dev/tty1, StandardInput=tty):
	# a plain user whose controlling terminal is the VT may take it over.
	run 0 perm-ctty fbtool asuser 1000 1000,44 -- setsid -c reflect --fb /dev/fb0 --frames 2 --waves none --stats </dev/tty1
	says perm-ctty "console tty1"
	console_is perm-ctty "tty1 text auto"
	chmod 0600 /dev/fb0
	run 1 perm-0600 fbtool asuser 1000 1000,44 -- reflect --fb /dev/fb0 --frames 1
	says perm-0600 "mode 0600"
	chown 0:0 /dev/fb0

	# mmap refused: an address-space limit just large enough for reflect
	# to reach its ioctls (proven on /dev/null) but not for the mapping.
	# shellcheck disable=SC3045 # busybox sh has ulimit -v
	limit=1024
	while [ $limit -le 16384 ]; do
		out=$( (ulimit -v $limit && exec reflect --fb /dev/null --frames 1) 2>&1)
		case $out in *"not a framebuffer device"*) break ;; esac
		limit=$((limit + 256))
	done
	note "mmap: address space limit ${limit} KiB"
	run 1 mmap sh -c "ulimit -v $limit && exec reflect --fb /dev/fb0 --frames 1"
	says mmap "/dev/fb0: cannot map its"
	console_is baddev "tty1 text auto"
	screen_is_sky baddev
fi

echo "fbdev-test: $fails failures"
exit $fails
