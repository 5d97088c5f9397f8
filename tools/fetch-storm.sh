#!/bin/sh
# Fetches the photograph the README's JPEG example uses: Storm.jpg from
# Debian 12's mate-backgrounds (1920x1280, "Storm" by Sergey Nazarov,
# 2008, GPL-2+; the package's copyright file says so), into
# BUILD_DIR/photos/Storm.jpg.  The photo is not in the repository: the
# package comes from the machine's own apt sources (apt-get download, no
# root needed) and only the one file is kept.  Prints its path.
#
#   sh tools/fetch-storm.sh [BUILD_DIR]      (default: build)
set -eu
B=${1:-build}
out=$B/photos
rel=usr/share/backgrounds/mate/nature/Storm.jpg
if [ -s "$out/Storm.jpg" ]; then
	echo "$out/Storm.jpg"
	exit 0
fi
tmp=$out/.fetch
rm -rf "$tmp"
mkdir -p "$tmp"
(cd "$tmp" && apt-get download -q mate-backgrounds >download.log 2>&1) || {
	echo "fetch-storm: apt-get download mate-backgrounds failed" \
		"(after apt-get update?):" >&2
	tail -n 3 "$tmp/download.log" >&2
	exit 1
}
deb=$(ls "$tmp"/mate-backgrounds_*.deb)
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" "./$rel" \
	"./usr/share/doc/mate-backgrounds/copyright"
mv "$tmp/$rel" "$out/Storm.jpg"
mv "$tmp/usr/share/doc/mate-backgrounds/copyright" "$out/Storm.copyright"
rm -rf "$tmp"
echo "$out/Storm.jpg"
