#!/bin/sh
# Installs the Debian 12 packages that building and testing reflect need
# (tests/packages.txt); with `build`, only those for building (the lines
# above the "# ==" marker).  Names with :ARCH (Debian multiarch) need that
# architecture added to dpkg first; that is done once, before apt-get
# update.  As root it runs dpkg and apt-get; otherwise it prints the exact
# lines and stops.
set -eu
here=$(dirname "$0")
if [ "${1:-}" = build ]; then
	pkgs=$(sed '/^# ==/q' "$here/packages.txt" | grep -v '^#' | tr '\n' ' ')
else
	pkgs=$(grep -v '^#' "$here/packages.txt" | tr '\n' ' ')
fi
missing=""
for p in $pkgs; do
	dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
		missing="$missing $p"
done
[ -z "$missing" ] && exit 0
# The foreign architectures named by the missing packages, not yet added.
add=""
for arch in $(echo "$missing" | tr ' ' '\n' | sed -n 's/.*://p' | sort -u); do
	dpkg --print-foreign-architectures | grep -qx "$arch" || add="$add $arch"
done
if [ "$(id -u)" -ne 0 ]; then
	echo "reflect needs these packages; run as root:" >&2
	for arch in $add; do
		echo "  dpkg --add-architecture $arch" >&2
	done
	echo "  apt-get update && apt-get install -y --no-install-recommends$missing" >&2
	exit 1
fi
for arch in $add; do
	dpkg --add-architecture "$arch"
done
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
# shellcheck disable=SC2086 # one argument per package, on purpose
apt-get install -y -q --no-install-recommends $missing
