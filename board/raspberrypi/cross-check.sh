#!/bin/sh
# Compiles every source file for the Raspberry Pi's ARM targets, 64-bit
# (aarch64) and 32-bit (armhf), with the Makefile's own flags and warnings
# as errors, without linking: this needs only the cross compilers
# (apt-get install gcc-aarch64-linux-gnu gcc-arm-linux-gnueabihf), not the
# Pi's libraries; the build machine's libpng and libgpiod headers serve.
# The objects are those of `make CROSS=...`, in build/aarch64 and
# build/armhf; the whole build and its tests under qemu-user are
# tests/arm.sh (make check).
#
#   sh board/raspberrypi/cross-check.sh
#
# Exit 0 when every installed cross compiler compiled everything, 1 on a
# failure or when none is installed.
set -eu
cd "$(dirname "$0")/../.."
done_any=0
for cross in aarch64-linux-gnu arm-linux-gnueabihf; do
	if ! command -v "$cross-gcc" >/dev/null 2>&1; then
		echo "cross-check: $cross-gcc not installed (apt-get install gcc-$cross)"
		continue
	fi
	case $cross in
	arm-linux-gnueabihf) b=build/armhf ;;
	*) b=build/${cross%%-*} ;;
	esac
	objs=""
	# shellcheck disable=SC2044 # the names in src/ have no spaces
	for f in $(find src -name "*.c"); do
		n=${f#src/}
		objs="$objs $b/obj/${n%.c}.o"
	done
	# shellcheck disable=SC2086 # one make argument per object, on purpose
	make -s CROSS="$cross" $objs
	echo "cross-check: $cross-gcc: $(echo "$objs" | wc -w) files compiled with -Werror"
	done_any=1
done
[ "$done_any" -eq 1 ]
