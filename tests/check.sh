#!/bin/sh
# make check: every test group, then one closing line for all of them.
#
#   sh tests/check.sh BUILD_DIR
#
# Groups: the layer check of src/, the generated tables, no merge
# conflict markers left in the tree, every script parses, what the installed
# binary links, the unit tests (plain and under ASan/UBSan), the accuracy
# claim on random scenes (tools/accuracy.c; half of them from a seed new
# each run, which REFLECT_ACCURACY_SEED repeats), the
# command-line tests, bad framebuffer devices on the host, the Raspberry Pi
# builds under qemu-user (tests/arm.sh), and the qemu board (real kernel
# framebuffers, simulated GPIO).  A group that fails does not stop the
# others; the exit status is non-zero if any failed.  Each group's own
# output is kept in BUILD_DIR/check-*.log and shown as it runs.
set -u
B=${1:-build}
passed=0
failed=0
status=0
failed_groups=""

# Adds a runner's "N passed, N failed" closing line to the totals; a runner
# that died without one counts as one failure.
tally() {
	line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$1" | tail -n 1)
	if [ -z "$line" ]; then
		failed=$((failed + 1))
		return
	fi
	p=${line%% passed*}
	f=${line#*passed, }
	f=${f%% failed*}
	passed=$((passed + p))
	failed=$((failed + f))
}

group() {
	name=$1
	shift
	log="$B/check-$name.log"
	echo "== $name"
	t0=$(date +%s)
	"$@" >"$log" 2>&1
	rc=$?
	cat "$log"
	[ $rc -eq 0 ] || { status=1; failed_groups="$failed_groups $name"; }
	echo "== $name: exit $rc, $(($(date +%s) - t0)) s"
}

# The committed fixed-point tables against the generator's output now.
tables() {
	if cmp -s "$B/fxtables.c" src/render/fixed/fxtables.c; then
		echo "ok src/render/fixed/fxtables.c is tools/gen_tables.c's output"
		echo "1 passed, 0 failed"
	else
		echo "FAIL src/render/fixed/fxtables.c differs from $B/fxtables.c (make tables):"
		diff "$B/fxtables.c" src/render/fixed/fxtables.c | head -n 20
		echo "0 passed, 1 failed"
		return 1
	fi
}

# No file of the tree keeps a merge's conflict markers.
merged() {
	if git ls-files -z 2>/dev/null | xargs -0 grep -n -E '^(<<<<<<< |>>>>>>> )' -- 2>/dev/null; then
		echo "FAIL conflict markers in the files above"
		echo "0 passed, 1 failed"
		return 1
	fi
	echo "ok no conflict markers in the tracked files"
	echo "1 passed, 0 failed"
}

# Every tracked shell script and Python file parses (sh -n, py_compile).
scripts() {
	n=0 bad=0
	for f in $(git ls-files '*.sh' '*.py' 2>/dev/null); do
		n=$((n + 1))
		case $f in
		*.sh) sh -n "$f" 2>&1 || { echo "FAIL $f does not parse"; bad=$((bad + 1)); } ;;
		*.py) python3 -c 'import ast, sys; ast.parse(open(sys.argv[1]).read(), sys.argv[1])' "$f" 2>&1 ||
			{ echo "FAIL $f does not parse"; bad=$((bad + 1)); } ;;
		esac
	done
	echo "$((n - bad)) passed, $bad failed"
	[ $bad -eq 0 ]
}

group layers sh tests/layers.sh src
tally "$B/check-layers.log"
group tables tables
tally "$B/check-tables.log"
group merged merged
tally "$B/check-merged.log"
group scripts scripts
tally "$B/check-scripts.log"
group symbols sh tests/symbols.sh "$B"
tally "$B/check-symbols.log"
group unit "$B/unit"
tally "$B/check-unit.log"
group unit-san "$B/unit-san"
tally "$B/check-unit-san.log"
group accuracy "$B/reflect-accuracy"
tally "$B/check-accuracy.log"
group fuzz-replay sh tests/fuzz/run.sh replay "$B"
tally "$B/check-fuzz-replay.log"
group cli sh tests/cli.sh "$B/reflect-san"
tally "$B/check-cli.log"
group fbdev-host sh tests/fbdev-host.sh "$B/reflect-san"
tally "$B/check-fbdev-host.log"
group arm sh tests/arm.sh "$B"
tally "$B/check-arm.log"
group qemu sh board/qemu/test.sh "$B/reflect-static" "$B"
# the board reports one line per test script
q_ok=$(grep -c '^qemu: .*: ok$' "$B/check-qemu.log")
q_bad=$(grep -c '^qemu: .*: FAILED$' "$B/check-qemu.log")
if [ "$q_ok" -eq 0 ] && [ "$q_bad" -eq 0 ] && [ $rc -ne 0 ]; then
	q_bad=1 # the board itself failed before its tests
fi
passed=$((passed + q_ok))
failed=$((failed + q_bad))
if [ $rc -ne 0 ] && [ "$q_bad" -eq 0 ]; then
	failed=$((failed + 1))
fi

# The failures again, just above the closing line, where a CI log's tail
# shows them.
# A group that died without naming a failure (a build error) shows its
# last lines instead.
for name in $failed_groups; do
	lines=$(grep -E 'FAIL|not ok|failed:|error' "$B/check-$name.log" |
		grep -v -E '^[0-9]+ passed, [0-9]+ failed' | head -n 12)
	[ -n "$lines" ] || lines=$(tail -n 6 "$B/check-$name.log")
	printf '%s\n' "$lines" | sed "s/^/failed in $name: /"
done
echo "$passed passed, $failed failed"
[ $status -eq 0 ] && [ $failed -eq 0 ]
