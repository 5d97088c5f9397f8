#!/bin/sh
# tests/fbdev-host.sh BINARY - reflect --fb on device files this host has
# (no framebuffer needed): each bad device gives exit status 1, one line
# "reflect: PATH: ..." on stderr saying what is wrong, nothing on stdout.
# The cases that need a kernel framebuffer (unsupported layout, mmap
# refused, the console) run on the qemu board: board/qemu/tests/fbdev.sh.
#
# Permission denied needs a user without rights: as root the test drops to
# nobody with setpriv (util-linux); as anyone else a file without write
# permission does.  Also: board/raspberrypi/reflect.service passes
# systemd-analyze verify.  The last line is "N passed, N failed".
set -u
if [ $# -ne 1 ]; then
	echo "usage: tests/fbdev-host.sh BINARY" >&2
	exit 2
fi
bin=$1
case $bin in /*) ;; */*) bin=$(pwd)/$bin ;; esac
tmp=$(mktemp -d /tmp/fbdev-host.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0

# case NAME WANT_STATUS EXPECTED_STDERR_PREFIX [RUNNER...] -- ARGS...
check() {
	name=$1 want=$2 says=$3
	shift 3
	runner=""
	while [ "$1" != -- ]; do
		runner="$runner $1"
		shift
	done
	shift
	status=0
	$runner "$bin" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null || status=$?
	why=""
	[ "$status" -eq "$want" ] || why="exit status $status, expected $want"
	[ -s "$tmp/out" ] && why="${why:+$why; }stdout not empty"
	[ "$(wc -l < "$tmp/err")" -eq 1 ] || why="${why:+$why; }stderr is not one line"
	case $(cat "$tmp/err") in
	"$says"*) ;;
	*) why="${why:+$why; }stderr does not start with '$says'" ;;
	esac
	if [ -z "$why" ]; then
		echo "ok $name"
		passed=$((passed + 1))
	else
		echo "not ok $name: $why"
		sed 's/^/    /' "$tmp/err"
		failed=$((failed + 1))
	fi
}

mkdir "$tmp/dir"
printf 'not a framebuffer\n' > "$tmp/plain"
check missing 1 "reflect: $tmp/fb9: no such device (is a framebuffer driver loaded?" \
	-- --fb "$tmp/fb9" --frames 1
check null 1 "reflect: /dev/null: not a framebuffer device (FBIOGET_VSCREENINFO: " \
	-- --fb /dev/null --frames 1
check regular-file 1 "reflect: $tmp/plain: not a framebuffer device (FBIOGET_VSCREENINFO: " \
	-- --fb "$tmp/plain" --frames 1 --no-vt
check directory 1 "reflect: $tmp/dir: a directory, not a framebuffer" \
	-- --fb "$tmp/dir" --frames 1
# A character device that is no framebuffer either, when the host has one.
if [ -c /dev/zero ]; then
	check char-device 1 "reflect: /dev/zero: not a framebuffer device" \
		-- --fb /dev/zero --frames 1
fi

if [ "$(id -u)" -eq 0 ]; then
	if command -v setpriv >/dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups true 2>/dev/null; then
		chmod 0755 "$tmp"
		chmod 0660 "$tmp/plain"
		chgrp 0 "$tmp/plain"
		check permission 1 "reflect: $tmp/plain: permission denied (join the '$(getent group 0 | cut -d: -f1)' group, the device's group, or run as root)" \
			setpriv --reuid=65534 --regid=65534 --clear-groups -- --fb "$tmp/plain" --frames 1
		chmod 0600 "$tmp/plain"
		check permission-0600 1 "reflect: $tmp/plain: permission denied (mode 0600: only its owner may write it" \
			setpriv --reuid=65534 --regid=65534 --clear-groups -- --fb "$tmp/plain" --frames 1
	else
		echo "skip permission: cannot drop privileges (no setpriv)"
	fi
else
	chmod 0444 "$tmp/plain"
	check permission 1 "reflect: $tmp/plain: permission denied (" -- --fb "$tmp/plain" --frames 1
fi

# The kiosk unit parses (its ExecStart pointed at BINARY: verify wants an
# executable there); skipped without systemd.
unit=$(dirname "$0")/../board/raspberrypi/reflect.service
if command -v systemd-analyze >/dev/null && [ -f "$unit" ]; then
	sed "s|/usr/local/bin/reflect|$bin|" "$unit" > "$tmp/reflect.service"
	if systemd-analyze verify "$tmp/reflect.service" > "$tmp/err" 2>&1 && [ ! -s "$tmp/err" ]; then
		echo "ok unit-verifies"
		passed=$((passed + 1))
	else
		echo "not ok unit-verifies"
		sed 's/^/    /' "$tmp/err"
		failed=$((failed + 1))
	fi
else
	echo "skip unit-verifies: no systemd-analyze"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
