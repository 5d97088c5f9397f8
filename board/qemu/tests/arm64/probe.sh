# Guest half of arm64.sh's probe configuration, run as /test.sh: what
# virtio-gpu's DRM fbdev emulation does when drm_kms_helper's
# drm_fbdev_overalloc=200 gives it two pages (the one-page default is
# checked by the virtio configuration), then fbdev/guest.sh's steps
# (fbtest.cfg=virtio2: reflect must keep to one page).  Prints
# "probe-test: FAIL: ..." per failed check; the exit status is their number
# plus guest.sh's.  The host checks the dumps: page0 (fbprobe's xy
# pattern on the first page), page1 (after a pan to the second page and
# painting the inverse pattern there: the measured driver never shows
# it), page0-again (panned back), and guest.sh's.
set -u
fails=0
fail() {
	echo "probe-test: FAIL: $*"
	fails=$((fails + 1))
}
info() { fbprobe info | awk -F= -v k="$1" '$1 == k { print $2 }'; }

fbprobe info | sed 's/^/  /'
[ "$(info id)" = virtio_gpudrmfb ] || fail "fb0 is '$(info id)', not virtio_gpudrmfb"
yres=$(info yres)
[ "$(info yres_virtual)" -eq $((2 * yres)) ] ||
	fail "virtual height $(info yres_virtual), expected $((2 * yres)) with drm_fbdev_overalloc=200"
[ "$(info smem_len)" -eq $((2 * yres * $(info line_length))) ] ||
	fail "smem_len $(info smem_len) is not two pages"

fbprobe paint xy || fail "fbprobe paint xy"
board dump page0
# Graphics mode: fbcon must not redraw while the pages are probed.
fbtool kdmode graphics || fail "fbtool kdmode graphics"
fbtool pan "$yres" || fail "fbtool pan $yres"
[ "$(info yoffset)" -eq "$yres" ] || fail "yoffset $(info yoffset) after the pan"
fbprobe paint inv || fail "fbprobe paint inv on the second page"
board dump page1
fbtool pan 0 || fail "fbtool pan 0"
board dump page0-again
fbtool kdmode text

echo "probe-test: $fails failures"
sh /fbdev-guest.sh
exit $((fails + $?))
