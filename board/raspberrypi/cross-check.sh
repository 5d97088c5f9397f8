#!/bin/sh
# Compiles every source file for the Raspberry Pi's ARM targets, 64-bit
# (aarch64) and 32-bit (armhf), with the Makefile's own flags and warnings
# as errors, without linking: a link needs the Pi's libpng, zlib and
# libgpiod (multiarch, see README.md), this needs only the cross compilers
# (apt-get install gcc-aarch64-linux-gnu gcc-arm-linux-gnueabihf).  The
# headers of the build machine's libpng-dev and libgpiod-dev serve: they
# are the same on every architecture.  Objects go to build/cross-ARCH.
#
#   sh board/raspberrypi/cross-check.sh
#
# Exit 0 when every installed cross compiler compiled everything, 1 on a
# failure or when none is installed.
set -eu
cd "$(dirname "$0")/../.."
done_any=0
for cc in aarch64-linux-gnu-gcc arm-linux-gnueabihf-gcc; do
	if ! command -v "$cc" >/dev/null 2>&1; then
		echo "cross-check: $cc not installed (apt-get install gcc-${cc%-gcc})"
		continue
	fi
	b=build/cross-${cc%%-*}
	objs=""
	for f in $(find src -name "*.c"); do
		n=${f#src/}
		objs="$objs $b/obj/${n%.c}.o"
	done
	# shellcheck disable=SC2086 # one make argument per object, on purpose
	make -s B="$b" CC="$cc" $objs
	echo "cross-check: $cc: $(echo $objs | wc -w) files compiled with -Werror"
	done_any=1
done
[ "$done_any" -eq 1 ]
