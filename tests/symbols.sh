#!/bin/sh
# The installed program carries no code that only the tests and the
# benchmark use.  build/libreflect.a holds everything but main, and the
# linker takes from it only the objects main needs; this lists the
# symbols of build/reflect and fails if the accuracy module (measure_*,
# which compares a renderer with the reference for the tests and
# reflect-bench), the guard checks and conditioning (in files the program
# links, dropped function by function), or anything defined by the unit
# tests' own files was linked in.
#
#   sh tests/symbols.sh BUILD_DIR
set -u
B=${1:-build}
bin=$B/reflect
passed=0
failed=0

ok() {
	echo "ok $1"
	passed=$((passed + 1))
}
bad() {
	echo "FAIL $1"
	failed=$((failed + 1))
}

# Defined global symbols of the files given, one a line.
globals() {
	nm --defined-only -g "$@" 2>/dev/null | awk 'NF == 3 { print $3 }' | sort -u
}

have=$(globals "$bin")
if echo "$have" | grep -qx main; then
	ok "$bin has its symbol table"
else
	bad "$bin: no symbol table to check (stripped, or not built)"
fi

# Must be in the library, or this test no longer checks anything.
lib=$(globals "$B/libreflect.a")
measure=$(echo "$lib" | grep '^measure_')
if echo "$measure" | grep -qx measure_compare; then
	ok "$B/libreflect.a defines measure_compare"
else
	bad "$B/libreflect.a does not define measure_compare: update this test"
fi
for s in $measure; do
	if echo "$have" | grep -qx "$s"; then
		bad "$s (test and benchmark only) is linked into $bin"
	else
		ok "$s is not in $bin"
	fi
done

# The guard checks and conditioning sit in files the program links, beside
# what it calls; the link drops them function by function (-Wl,--gc-sections).
for s in memfb_guard_ok memfb_padding_ok memfb_poison reference_slopes_at \
	reference_position_at condition_at condition_init; do
	if ! echo "$lib" | grep -qx "$s"; then
		bad "$B/libreflect.a does not define $s: update this test"
	elif echo "$have" | grep -qx "$s"; then
		bad "$s (test and benchmark only) is linked into $bin"
	else
		ok "$s is not in $bin"
	fi
done

# The unit tests' helpers and cases belong to build/unit alone.
n=0
for s in $(globals "$B"/tobj/*.o | grep -vx main); do
	n=$((n + 1))
	echo "$have" | grep -qx "$s" && bad "$s (defined in tests/) is in $bin"
done
[ "$n" -gt 0 ] && ok "none of the $n symbols defined in tests/ is in $bin"
[ "$n" -eq 0 ] && bad "no symbols found in $B/tobj/*.o"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
