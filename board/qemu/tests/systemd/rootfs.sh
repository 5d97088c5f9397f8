#!/bin/sh
# A minimal Debian 12 root file system with systemd, from Debian's archive
# (the mirrors of this machine's apt sources, sources.py), cached:
#
#   sh board/qemu/tests/systemd/rootfs.sh CACHEDIR
#
# prints the path of the tree, CACHEDIR/KEY/root.  KEY hashes everything
# the tree is built from (suite, packages, options, the mirror lines and
# STAMP), so a later run only finds it; a change of any of them builds a
# new tree and removes the others.  Needs root (mmdebstrap's root mode: the
# tree's owners and device nodes are real).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
[ $# -eq 1 ] || { echo "usage: sh rootfs.sh CACHEDIR" >&2; exit 2; }
cache=$1
# Raise STAMP to force a rebuild with unchanged inputs.
STAMP=1
SUITE=bookworm
PACKAGES=systemd-sysv,udev
# Left out, as of no use to the test guest and a third of what its
# initramfs would carry (the kernel unpacks every byte, emulated): the
# documentation, translations, iconv's converters and udev's hardware
# database (which only names USB and PCI devices).
OPTS="--variant=essential --hook-dir=/usr/share/mmdebstrap/hooks/merged-usr
--include=$PACKAGES --dpkgopt=path-exclude=/usr/share/doc/*
--dpkgopt=path-exclude=/usr/share/man/*
--dpkgopt=path-exclude=/usr/share/locale/*
--dpkgopt=path-exclude=/usr/share/info/*
--dpkgopt=path-exclude=/usr/lib/x86_64-linux-gnu/gconv/*
--dpkgopt=path-exclude=/usr/lib/udev/hwdb.d/*"

[ "$(id -u)" -eq 0 ] ||
	{ echo "rootfs.sh: needs root (mmdebstrap writes a tree owned by root)" >&2; exit 1; }
command -v mmdebstrap >/dev/null ||
	{ echo "rootfs.sh: mmdebstrap missing (apt-get install mmdebstrap)" >&2; exit 1; }
sources=$(python3 "$here/sources.py" "$SUITE")
key=$(printf '%s\n' "$STAMP" "$SUITE" "$OPTS" "$sources" | sha256sum | cut -c1-16)
dir=$cache/$key
if [ -f "$dir/done" ]; then
	echo "$dir/root"
	exit 0
fi
mkdir -p "$cache"
rm -rf "$dir.tmp"
mkdir -p "$dir.tmp"
echo "rootfs.sh: building a Debian $SUITE tree with $PACKAGES (once: it is cached)" >&2
# shellcheck disable=SC2086 # $OPTS is a list of options
if ! printf '%s\n' "$sources" |
	mmdebstrap $OPTS "$SUITE" "$dir.tmp/root" - >"$dir.tmp/mmdebstrap.log" 2>&1; then
	tail -20 "$dir.tmp/mmdebstrap.log" >&2
	echo "rootfs.sh: mmdebstrap failed (log: $dir.tmp/mmdebstrap.log)" >&2
	exit 1
fi
printf '%s\n' "$sources" > "$dir.tmp/sources"
for old in "$cache"/*; do
	[ "$old" = "$dir.tmp" ] || rm -rf "$old"
done
touch "$dir.tmp/done"
mv "$dir.tmp" "$dir"
echo "$dir/root"
