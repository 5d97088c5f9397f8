#!/bin/sh
# The Raspberry Pi builds, tested on this machine under qemu-user:
#
#   sh tests/arm.sh BUILD_DIR
#
# For the 64-bit Raspberry Pi OS (make CROSS=aarch64-linux-gnu, run as a
# Cortex-A72, the Pi 4's) and the 32-bit one (make CROSS=arm-linux-gnueabihf,
# run as a Cortex-A7, the Pi 2's): the build, the unit tests, the
# command-line tests (tests/cli.sh through a wrapper that starts the ARM
# binary under qemu), and a set of scenes rendered from coordinate skies
# (tests/coordsky.py) that must be byte for byte the PNGs BUILD_DIR/reflect
# renders on this machine, and one instruction count under qemu-user's
# plugin (tools/icount.sh): that it loads and counts the same twice, with
# no budget.  The two architectures run side by side, one
# job each.  Failed cases are shown; each step's whole output stays in
# BUILD_DIR/arm/ARCH/*.log.  The last line is "N passed, N failed".
set -u
B=${1:-build}
cd "$(dirname "$0")/.." || exit 1
root=$(pwd)
W=$B/arm
rm -rf "$W"
mkdir -p "$W/x86" || exit 1

# The scenes: name, then reflect's options (SKY is the sky of that size).
scenes() {
	for size in 1920x1080 480x320; do
		shore=$((${size#*x} / 2))
		base="--image SKY$size --shore $shore --time 12.3"
		for preset in calm breeze choppy; do
			echo "$size-$preset $base --preset $preset"
			echo "$size-$preset-sphere $base --preset $preset --projection sphere"
		done
		echo "$size-none $base --waves none"
		echo "$size-fresnel $base --preset breeze --reflectance fresnel --water-colour 203848"
		echo "$size-rgb565 $base --preset breeze --format rgb565"
		# the accuracy settings: the first order's single precision
		# gives the same bits on every machine (docs/model.md §10.7)
		echo "$size-first-order $base --preset choppy --accuracy first-order"
		echo "$size-first-order-half-rate $base --preset breeze --accuracy first-order-half-rate"
	done
	for renderer in float reference; do
		base="--image SKY480x320 --shore 160 --time 12.3 --preset choppy --renderer $renderer"
		echo "480x320-$renderer $base"
		echo "480x320-$renderer-sphere $base --projection sphere"
	done
}

# Renders every scene with the command given into DIR.  Prints the names
# that failed.
render_all() {
	dir=$1
	shift
	scenes | while read -r name args; do
		opts=$(echo "$args" | sed "s|SKY\([0-9x]*\)|$W/sky\1.png|")
		# shellcheck disable=SC2086 # the options split on spaces, on purpose
		"$@" $opts --out "$dir/$name.png" >"$dir/$name.err" 2>&1 </dev/null ||
			echo "$name"
	done
}

# Finds qemu-user for an architecture: the static build or the plain one.
qemu_for() {
	for q in "qemu-$1-static" "qemu-$1"; do
		if command -v "$q" >/dev/null 2>&1; then
			echo "$q"
			return 0
		fi
	done
	return 1
}

# One architecture, its lines to stdout, "N passed, N failed" last.
#   arch TRIPLET DIR QEMU-ARCH CPU
arch() {
	cross=$1 dir=$2 cpu=$4
	bd=build/$dir
	out=$W/$dir
	p=0 f=0
	mkdir -p "$out"
	if ! qemu=$(qemu_for "$3"); then
		echo "FAIL $dir: no qemu-$3 (sh tests/deps.sh installs qemu-user-static)"
		echo "0 passed, 1 failed"
		return
	fi
	if MAKEFLAGS="" make -j1 CROSS="$cross" "$bd/reflect" "$bd/unit" \
		"$bd/reflect-static" "$bd/reflect-icount" >"$out/build.log" 2>&1; then
		echo "ok   $dir: make CROSS=$cross"
		p=$((p + 1))
	else
		echo "FAIL $dir: make CROSS=$cross:"
		tail -n 20 "$out/build.log"
		echo "$p passed, $((f + 1)) failed"
		return
	fi
	if "$qemu" -cpu "$cpu" "$bd/reflect-static" --version >"$out/static.log" 2>&1; then
		echo "ok   $dir: reflect-static runs"
		p=$((p + 1))
	else
		echo "FAIL $dir: reflect-static --version: $(head -n 1 "$out/static.log")"
		f=$((f + 1))
	fi
	printf '#!/bin/sh\nexec %s -cpu %s %s "$@"\n' "$qemu" "$cpu" "$root/$bd/reflect" >"$out/reflect"
	chmod +x "$out/reflect"

	timeout 1200 "$qemu" -cpu "$cpu" "$bd/unit" >"$out/unit.log" 2>&1
	count "$dir: unit" "$out/unit.log"
	timeout 1200 sh tests/cli.sh "$out/reflect" >"$out/cli.log" 2>&1
	count "$dir: cli" "$out/cli.log"

	icount_twice "$cross" "$3" "$cpu" "$bd" "$out"

	mkdir -p "$out/scenes"
	broken=$(render_all "$out/scenes" "$qemu" -cpu "$cpu" "$bd/reflect")
	same=0 all=0
	for name in $(scenes | cut -d' ' -f1); do
		all=$((all + 1))
		if echo "$broken" | grep -qx "$name"; then
			echo "FAIL $dir: $name: $(head -n 1 "$out/scenes/$name.err")"
		elif cmp -s "$W/x86/$name.png" "$out/scenes/$name.png"; then
			same=$((same + 1))
		else
			echo "FAIL $dir: $name: not the PNG this machine renders"
		fi
	done
	echo "     $dir: $same of $all scenes byte for byte this machine's"
	p=$((p + same))
	f=$((f + all - same))
	echo "$p passed, $f failed"
}

# Counts a small scene's instructions twice under the dynamic qemu-user
# (the -static one loads no plugins): the counts must be the same, and the
# renderer's functions among them.
#   icount_twice TRIPLET QEMU-ARCH CPU BUILD OUT
icount_twice() {
	iq=qemu-$2 what="$(basename "$4"): instruction count"
	if [ ! -f build/icount.so ]; then
		echo "FAIL $what: the plugin did not build: $(tail -n 1 "$W/icount.log")"
		f=$((f + 1))
		return
	fi
	if ! command -v "$iq" >/dev/null 2>&1; then
		echo "FAIL $what: no $iq (sh tests/deps.sh installs qemu-user)"
		f=$((f + 1))
		return
	fi
	"$1-nm" -S --defined-only "$4/reflect-icount" >"$5/icount.syms"
	for k in 1 2; do
		if ! "$iq" -cpu "$3" -plugin "build/icount.so,syms=$5/icount.syms,out=$5/icount$k.count" \
			"$4/reflect-icount" --size 160x120 --preset breeze --frames 2 \
			>"$5/icount$k.log" 2>&1; then
			echo "FAIL $what: $(tail -n 1 "$5/icount$k.log")"
			f=$((f + 1))
			return
		fi
	done
	if ! cmp -s "$5/icount1.count" "$5/icount2.count"; then
		echo "FAIL $what: two runs counted differently: $(head -n 1 "$5/icount1.count"), $(head -n 1 "$5/icount2.count")"
		f=$((f + 1))
	elif ! grep -q ' gather_row$' "$5/icount1.count"; then
		echo "FAIL $what: no count for gather_row in $5/icount1.count"
		f=$((f + 1))
	else
		echo "ok   $what: $(sed -n 's/^total //p' "$5/icount1.count") instructions, twice the same"
		p=$((p + 1))
	fi
}

# A runner's closing line added to arch's counts; its failed cases shown.
count() {
	line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$2" | tail -n 1)
	if [ -z "$line" ]; then
		echo "FAIL $1: no closing line; its end:"
		tail -n 5 "$2"
		f=$((f + 1))
		return
	fi
	grep -E '^(FAIL|not ok)' "$2" | sed "s|^|$1: |"
	echo "     $1: $line"
	p=$((p + ${line%% passed*}))
	n=${line#*passed, }
	f=$((f + ${n%% failed*}))
}

python3 tests/coordsky.py "$W" 1920x1080 480x320 || exit 1
# the plugin is a library of this machine's, for both architectures
MAKEFLAGS="" make build/icount.so >"$W/icount.log" 2>&1 || rm -f build/icount.so
broken=$(render_all "$W/x86" "$B/reflect")
if [ -n "$broken" ]; then
	echo "FAIL this machine's renders: $broken"
	echo "0 passed, 1 failed"
	exit 1
fi

arch aarch64-linux-gnu aarch64 aarch64 cortex-a72 >"$W/aarch64.out" 2>&1 &
a=$!
arch arm-linux-gnueabihf armhf arm cortex-a7 >"$W/armhf.out" 2>&1 &
h=$!
wait $a
wait $h

passed=0
failed=0
for dir in aarch64 armhf; do
	sed '$d' "$W/$dir.out"
	line=$(tail -n 1 "$W/$dir.out")
	case $line in
	*" passed, "*" failed") ;;
	*) line="0 passed, 1 failed" ;;
	esac
	passed=$((passed + ${line%% passed*}))
	n=${line#*passed, }
	failed=$((failed + ${n%% failed*}))
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
