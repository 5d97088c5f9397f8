#!/bin/sh
# Installs the Debian 12 packages that building and testing reflect need
# (tests/packages.txt); with `build`, only those for building (the lines
# above the "# ==" marker).  As root it runs apt-get; otherwise it prints
# the exact line and stops.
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
if [ "$(id -u)" -ne 0 ]; then
	echo "reflect needs these packages; run as root:" >&2
	echo "  apt-get update && apt-get install -y --no-install-recommends$missing" >&2
	exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends $missing
