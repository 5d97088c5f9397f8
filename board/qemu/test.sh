#!/bin/sh
# The qemu board's part of "make check" (Makefile target qemu):
#
#   sh board/qemu/test.sh REFLECT_STATIC BUILDDIR
#
# First the board proves itself with its own probe (selftest.sh, then
# gpio-sim/selftest.sh), so a failure below is reflect's and not the
# board's; then every
# board/qemu/tests/*.sh runs as: sh FILE REFLECT_STATIC OUTDIR, where OUTDIR
# is BUILDDIR/qemu/<name> (those scripts build an initramfs with
# mkinitramfs.py and boot it with run.py).  Exit 0 when all passed.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
[ $# -eq 2 ] || { echo "usage: sh board/qemu/test.sh REFLECT_STATIC BUILDDIR" >&2; exit 2; }
reflect=$1
build=$2
sh "$here/setup.sh" >/dev/null
sh "$here/selftest.sh" "$build/qemu/selftest"
# gpio-sim's own proof (modules built out of tree), when it is there.
if [ -f "$here/gpio-sim/selftest.sh" ]; then
	sh "$here/gpio-sim/selftest.sh" "$build/qemu/gpio-sim-selftest"
fi
failed=""
for t in "$here"/tests/*.sh; do
	[ -f "$t" ] || continue
	name=$(basename "$t" .sh)
	t0=$(date +%s)
	if sh "$t" "$reflect" "$build/qemu/$name"; then
		echo "qemu: $name: ok"
	else
		echo "qemu: $name: FAILED" >&2
		failed="$failed $name"
	fi
	echo "qemu: $name took $(($(date +%s) - t0)) s"
done
[ -z "$failed" ] || { echo "qemu: failed:$failed" >&2; exit 1; }
echo "qemu: all passed"
