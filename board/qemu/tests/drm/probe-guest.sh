# Guest half of board/qemu/tests/drm-probe.sh, run as /test.sh: loads vkms
# (its dependencies are already in from the board's module list), waits for
# its card and its fbdev emulation, and checks what drmprobe sees.  Each
# failed check prints "drm-probe: FAIL: ..."; the exit status is the number
# of failures.
set -u
fails=0
fail() {
	echo "drm-probe: FAIL: $*"
	fails=$((fails + 1))
}
insmod /lib/modules/extra/vkms.ko enable_writeback=1 || fail "insmod vkms.ko failed"
i=0
while [ ! -e /dev/dri/card0 ] || [ ! -e /dev/fb0 ]; do
	i=$((i + 1))
	[ $i -le 100 ] || { fail "no /dev/dri/card0 and /dev/fb0 10 s after insmod"; break; }
	sleep 0.1
done
ls -l /dev/dri /dev/fb0 2>&1 | sed 's/^/  /'
grep -q 'vkms' /sys/class/graphics/fb0/name 2>/dev/null ||
	fail "/dev/fb0 is not vkms's fbdev emulation: $(cat /sys/class/graphics/fb0/name 2>&1)"
drmprobe info > /tmp/info 2>&1 || fail "drmprobe info failed"
sed 's/^/  /' /tmp/info
grep -q '^connector .* Virtual-1: connected' /tmp/info || fail "no connected Virtual-1 connector"
grep -q '^connector .* Writeback-1: ' /tmp/info || fail "no writeback connector (enable_writeback=1)"
grep -q '^caps: dumb 1,' /tmp/info || fail "no dumb buffers"
drmprobe check > /tmp/check 2>&1 || fail "drmprobe check: $(cat /tmp/check)"
sed 's/^/  /' /tmp/check
fbprobe info > /tmp/fb 2>&1 || fail "fbprobe info failed: $(cat /tmp/fb)"
sed 's/^/  /' /tmp/fb
echo "drm-probe: $fails failures"
exit $fails
