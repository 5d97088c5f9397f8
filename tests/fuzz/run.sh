#!/bin/sh
# The fuzz harnesses of tests/fuzz (README.md there): replay their corpora
# under gcc's sanitizers, or fuzz them with libFuzzer.
#
#   sh tests/fuzz/run.sh replay BUILD_DIR           (make check)
#   sh tests/fuzz/run.sh fuzz BUILD_DIR [SECONDS]   (clang, 60 s a harness)
#   sh tests/fuzz/run.sh merge BUILD_DIR            (new inputs -> corpus)
#
# replay links each harness with tests/fuzz/replay.c and
# BUILD_DIR/libreflect-san.a (made first if it is missing or stale) and runs
# it over tests/fuzz/corpus/NAME and tests/fuzz/crashes/NAME: one
# "ok NAME: N inputs" or "FAILED NAME" line each, then "N passed, N failed".
# fuzz compiles src/ with clang's libFuzzer instrumentation into
# BUILD_DIR/fuzz, runs each harness on a writable copy of its corpus
# (BUILD_DIR/fuzz/corpus-NAME, kept between runs) and reports executions,
# coverage and the new crashes by kind; a crashing input is left as
# BUILD_DIR/fuzz/crash-NAME-*, and the exit status is 1.  merge adds to
# tests/fuzz/corpus/NAME only those inputs of the writable copy that reach
# edges the corpus does not (hit counts aside, to keep it small).
#
# make sets FUZZ_CFLAGS, FUZZ_SAN and FUZZ_LIBS (its language and warning
# flags, sanitizers and libraries); CC (gcc), CLANG (clang) and MAKE may be
# set in the environment.
set -u
mode=${1:-}
B=${2:-build}
secs=${3:-60}
here=tests/fuzz
names="png jpeg render scene"
# The Makefile's own flags and libraries (make fuzz, fuzz-replay, check).
: "${FUZZ_CFLAGS:?run through make: make fuzz-replay or make fuzz}"
: "${FUZZ_SAN:?run through make: make fuzz-replay or make fuzz}"
: "${FUZZ_LIBS:?run through make: make fuzz-replay or make fuzz}"
SAN=$FUZZ_SAN
LIBS=$FUZZ_LIBS
out=$B/fuzz

# Extra sources a harness needs besides src/.
extra() {
	case $1 in
	render) echo tests/testutil.c ;;
	esac
}

# Inputs longer than this are not tried (small inputs keep the corpus small).
max_len() {
	case $1 in
	png | jpeg) echo 8192 ;;
	render) echo 128 ;;
	scene) echo 2048 ;;
	esac
}

replay() {
	passed=0
	failed=0
	${MAKE:-make} -s --no-print-directory B="$B" "$B/libreflect-san.a" || exit 1
	mkdir -p "$out"
	export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
	for n in $names; do
		bin=$out/replay-$n
		log=$out/replay-$n.log
		# shellcheck disable=SC2046,SC2086
		if ! ${CC:-gcc} $FUZZ_CFLAGS -O1 -g $SAN -Isrc -Itests -I$here \
			"$here/fuzz_$n.c" "$here/replay.c" $(extra "$n") \
			"$B/libreflect-san.a" -o "$bin" $LIBS; then
			echo "FAILED $n: does not build"
			failed=$((failed + 1))
			continue
		fi
		set -- "$here/corpus/$n"
		[ -d "$here/crashes/$n" ] && set -- "$@" "$here/crashes/$n"
		if "$bin" "$@" >"$log.out" 2>"$log"; then
			echo "ok $n: $(cat "$log.out")"
			passed=$((passed + 1))
		else
			echo "FAILED $n: the last input named below"
			tail -n 40 "$log"
			failed=$((failed + 1))
		fi
	done
	echo "$passed passed, $failed failed"
	[ $failed -eq 0 ]
}

# clang's warnings differ from gcc's (which make check enforces): they go
# to BUILD_DIR/fuzz/build.log, shown only if the build fails.
build_fuzzers() {
	cflags="$FUZZ_CFLAGS -Wno-error -O1 -g -fno-omit-frame-pointer \
-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all"
	mkdir -p "$out/obj"
	: >"$out/build.log"
	objs=
	for f in $(find src -name '*.c' ! -name main.c | sort) tests/testutil.c; do
		o=$out/obj/$(echo "$f" | tr / _).o
		# shellcheck disable=SC2086
		${CLANG:-clang} $cflags -fsanitize=fuzzer-no-link -Isrc -c "$f" \
			-o "$o" >>"$out/build.log" 2>&1 ||
			{ cat "$out/build.log"; exit 1; }
		objs="$objs $o"
	done
	for n in $names; do
		# shellcheck disable=SC2086
		${CLANG:-clang} $cflags -fsanitize=fuzzer -Isrc -Itests -I$here \
			"$here/fuzz_$n.c" $objs -o "$out/fuzz-$n" $LIBS \
			>>"$out/build.log" 2>&1 || { cat "$out/build.log"; exit 1; }
	done
}

# The new crashes of harness $1 ($2, one a line) by kind: each one's first
# line of complaint, its numbers as N, with a count and one example.
crash_kinds() {
	mkdir -p "$out/rerun"
	for f in $2; do
		msg=$("$out/fuzz-$1" -artifact_prefix="$out/rerun/" "$f" 2>&1 |
			grep -m 1 -E \
			'^fuzz_|runtime error|ERROR: (Address|Leak)Sanitizer|deadly' |
			sed 's/^[^ ]*: runtime error/runtime error/; s/[0-9][0-9]*/N/g')
		echo "${msg:-no message}	$f"
	done | sort | awk -F '\t' '
		function show() { print "  " c " x " k " (e.g. " e ")" }
		$1 != k { if (c) show(); k = $1; c = 0; e = $2 }
		{ c++ }
		END { if (c) show() }'
	rm -rf "$out/rerun"
}

# One job at a time (-fork=1) that goes on after a crash (-ignore_crashes),
# so that a known failure does not end the run; libFuzzer's last status line
# gives the executions and the coverage.
fuzz() {
	status=0
	build_fuzzers
	[ -d /dev/shm ] && [ -w /dev/shm ] && export TMPDIR=/dev/shm
	for n in $names; do
		work=$out/corpus-$n
		log=$out/fuzz-$n.log
		mkdir -p "$work"
		cp "$here/corpus/$n/"* "$work/"
		: >"$out/.start-$n"
		t0=$(date +%s)
		"$out/fuzz-$n" -fork=1 -ignore_crashes=1 -max_total_time="$secs" \
			-rss_limit_mb=2048 -max_len="$(max_len "$n")" \
			-artifact_prefix="$out/crash-$n-" "$work" >"$log" 2>&1
		t=$(($(date +%s) - t0))
		last=$(grep -E '^#[0-9]+: cov:' "$log" | tail -n 1)
		execs=$(echo "$last" | sed -n 's/^#\([0-9]*\):.*/\1/p')
		cov=$(echo "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
		ft=$(echo "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
		new=$(find "$out" -maxdepth 1 -name "crash-$n-*" \
			-newer "$out/.start-$n" | sort)
		echo "$n: ${execs:-?} executions in $t s, cov ${cov:-?}," \
			"ft ${ft:-?}, corpus $(ls "$work" | wc -l) inputs," \
			"$(echo "$new" | grep -c .) new crashes"
		[ -z "$new" ] || { status=1; crash_kinds "$n" "$new"; }
	done
	return $status
}

merge() {
	for n in $names; do
		[ -x "$out/fuzz-$n" ] && [ -d "$out/corpus-$n" ] || continue
		before=$(ls "$here/corpus/$n" | wc -l)
		"$out/fuzz-$n" -merge=1 -use_counters=0 -max_len="$(max_len "$n")" \
			"$here/corpus/$n" "$out/corpus-$n" >"$out/merge-$n.log" 2>&1 ||
			{ echo "merge $n failed, see $out/merge-$n.log"; exit 1; }
		echo "$n: $before -> $(ls "$here/corpus/$n" | wc -l) inputs"
	done
}

case $mode in
replay) replay ;;
fuzz) fuzz ;;
merge) merge ;;
*)
	echo "usage: sh tests/fuzz/run.sh replay|fuzz|merge BUILD_DIR [SECONDS]" >&2
	exit 2
	;;
esac
