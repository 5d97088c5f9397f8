#!/bin/sh
# reflect.service under a real systemd: the kiosk unit as `make install
# install-service` writes it, in a Debian 12 guest that boots systemd as
# PID 1 from an uncompressed cpio initramfs (rdinit=/sbin/init):
#
#   sh board/qemu/tests/systemd.sh REFLECT_STATIC OUTDIR [CONFIG...]
#
# The root file system comes from Debian's archive (systemd/rootfs.sh,
# cached under build/debian-rootfs); into a copy go the guest kernel's
# DRM modules (udev loads bochs), reflect installed by the Makefile's
# install and install-service targets with REFLECT_STATIC as the binary,
# /etc/default/reflect (calm water, --fps 5) and the test itself,
# systemd/guest.sh, run by systemd/board-test.service once multi-user.target
# is reached.  One boot per CONFIG (default all three):
#   bochs  bochs DRM 800x600, loaded by udev (fb0 its fbdev emulation, so
#          the unit presents through DRM/KMS): the service is up at boot,
#          active only once its first frame is on the screen (READY=1),
#          stop restores the screen and the console byte for byte (also
#          a picture found on the screen), SIGSEGV is restarted after
#          RestartSec, SIGSTOP by the watchdog, a crash loop ends at the
#          start limit, the journal holds reflect's one-line messages
#   vesa   vesafb 800x600 (bochs blacklisted; fbdev): up at boot, stop
#          restores
#   hd     bochs 1920x1080 (DRM): up at boot, stop restores
# The guest prints "systemd-test: ok: CHECK" or "systemd-test: FAIL:
# CHECK: why"; the host adds the screendump checks against what the same
# REFLECT_STATIC renders with --image.  Each check is one line here, then
# "systemd: N passed, N failed"; exit 0 when none failed.
set -eu
. "$(dirname "$0")/../testlib.sh"
board_args "[CONFIG...]" "$@"
shift 2
configs=${*:-bochs vesa hd}
cmp_py="python3 $here/fbdev/fbcompare.py"
t_start=$(date +%s)

tree=$(sh "$here/systemd/rootfs.sh" "$root/build/debian-rootfs")
kver=$(cd "$board" && python3 -c 'import kernel; print(kernel.kernel_version())')

cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra -Werror -static \
	"$board/fbprobe.c" -o "$out/fbprobe"
cc -std=c11 -O2 -Wall -Wextra -Werror -static \
	"$here/fbdev/fbtool.c" -o "$out/fbtool"

# The guest's root: a copy of the cached tree, the kernel's modules for
# udev, reflect the way an administrator installs it, the test.
# (Named debian-rootfs: the Makefile skips that name looking for *.d files.)
img=$out/debian-rootfs
rm -rf "$img"
cp -a "$tree" "$img"
# Not a first boot (which would ask for settings on the console).
echo 5265666c656374426f617264546573ff > "$img/etc/machine-id"
echo reflect-board > "$img/etc/hostname"
# udev's compiled hardware database (13 MB to unpack at every boot) names
# USB and PCI devices; the guest has none it needs named.
rm -f "$img/usr/lib/udev/hwdb.bin"
python3 - "$board" "$kver" "$img" <<'PY'
import os, shutil, sys
sys.path.insert(0, sys.argv[1])
import kernel, mkinitramfs
kver, _vmlinuz, moddir = kernel.kernel_paths(sys.argv[2])
dst = os.path.join(sys.argv[3], "usr/lib/modules", kver)
deps = mkinitramfs.load_modules_dep(moddir)
for rel in mkinitramfs.resolve(["bochs"], deps):
    os.makedirs(os.path.dirname(os.path.join(dst, rel)), exist_ok=True)
    shutil.copy(os.path.join(moddir, rel), os.path.join(dst, rel))
for f in ("modules.builtin", "modules.builtin.modinfo", "modules.order"):
    shutil.copy(os.path.join(moddir, f), dst)
PY
depmod -b "$img" "$kver"
mkdir -p "$out/bin"
cp "$reflect" "$out/bin/reflect"
# -o: the Makefile's install would build $(B)/reflect; the static build is
# installed instead, the rest (paths, the unit's sed) as the Makefile has it.
make -s -C "$root" -o "$out/bin/reflect" B="$out/bin" DESTDIR="$img" install install-service
chroot "$img" systemctl enable --quiet reflect.service
install -m 0755 "$out/fbprobe" "$out/fbtool" "$img/usr/local/bin/"
install -m 0755 "$board/guest/board" "$img/usr/local/bin/board"
install -D -m 0755 "$here/systemd/guest.sh" "$img/usr/local/libexec/reflect-test/guest.sh"
install -m 0644 "$here/systemd/board-test.service" "$img/etc/systemd/system/"
install -m 0644 "$here/systemd/default-reflect" "$img/etc/default/reflect"
install -D -m 0644 "$here/systemd/freeze.conf" "$img/etc/systemd/system/reflect.service.d/freeze.conf"
chroot "$img" systemctl enable --quiet board-test.service
# The serial console is the board's protocol line, not a login prompt.
# What reflect.service neither needs nor is ordered against, off: the
# emulated boot is CPU-bound (getty-static starts gettys on tty2-6).
# The journal stays in /run (no flush to /var); the users exist already.
chroot "$img" systemctl mask --quiet serial-getty@ttyS0.service getty-static.service \
	systemd-pstore.service systemd-random-seed.service dpkg-db-backup.timer \
	fstrim.timer dev-hugepages.mount dev-mqueue.mount sys-kernel-debug.mount \
	sys-kernel-tracing.mount sys-fs-fuse-connections.mount systemd-journal-flush.service \
	systemd-sysusers.service systemd-update-utmp.service systemd-update-utmp-runlevel.service \
	modprobe@loop.service modprobe@dm_mod.service modprobe@efi_pstore.service \
	modprobe@fuse.service systemd-modules-load.service
# Generators for what the guest has not (encrypted, verity or GPT disks,
# hibernation, SysV scripts, rc.local): each is a process systemd waits
# for before it loads a unit; a link to /dev/null in /etc turns one off.
mkdir -p "$img/etc/systemd/system-generators"
for g in cryptsetup gpt-auto hibernate-resume integritysetup rc-local \
	sysv veritysetup debug run system-update; do
	ln -s /dev/null "$img/etc/systemd/system-generators/systemd-$g-generator"
done
(cd "$img" && find . -mindepth 1 | LC_ALL=C sort |
	cpio -o -H newc --reproducible --quiet) > "$out/rootfs.cpio"
rm -rf "$img"

passed=0 failed=0
pass() { echo "systemd: $cfg: $1: ok"; passed=$((passed + 1)); }
fail() { echo "systemd: $cfg: $1: FAIL: $2" >&2; failed=$((failed + 1)); }
# same CHECK DUMP EXPECTED: OUT/CFG/DUMP.ppm shows EXPECTED, pixel for pixel
same() {
	if [ ! -f "$dir/$2.ppm" ]; then
		fail "$1" "no screendump $2.ppm"
	elif $cmp_py same "$dir/$2.ppm" "$3" >"$dir/cmp.out" 2>&1; then
		pass "$1"
	else
		fail "$1" "$2.ppm is not $(basename "$3"): $(head -1 "$dir/cmp.out")"
	fi
}

# fb, size and kernel arguments of configuration $cfg
setup() {
	case $cfg in
	bochs) fb=bochs size=800x600 append="" ;;
	vesa) fb=vesa32 size=800x600 append="modprobe.blacklist=bochs" ;;
	hd) fb=bochs:1920x1080 size=1920x1080 append="" ;;
	*) echo "systemd: unknown configuration $cfg" >&2; exit 2 ;;
	esac
	dir=$out/$cfg
}
# The boots run at the same time: bochs's guest spends most of its time
# waiting (for RestartSec, the watchdog), the others are short.
pids=""
for cfg in $configs; do
	setup
	rm -rf "$dir"
	mkdir -p "$dir"
	(
		t0=$(date +%s)
		status=0
		python3 "$board/run.py" --fb "$fb" --initramfs "$out/rootfs.cpio" --out "$dir" \
			--mem 768 --boot-timeout 300 --timeout 600 \
			--append "rdinit=/sbin/init systemd.show_status=0 $append systemdtest.cfg=$cfg" \
			2>"$dir/run.err" || status=$?
		echo "$status $(($(date +%s) - t0))" >"$dir/status"
	) &
	pids="$pids $!"
done
# Meanwhile, what the screens must show: the sky fitted to the screen
# (--paint, --fit cover), and the calm lake reflect renders from it.
for cfg in $configs; do
	setup
	$cmp_py paint "$root/data/sky.png" "$size" "$dir/sky.png"
	"$reflect" --image "$dir/sky.png" --format xrgb8888 --waves none --out "$dir/calm.png" 2>/dev/null
	$cmp_py ppm "$dir/sky.png" "$dir/sky.ppm"
	$cmp_py ppm "$dir/calm.png" "$dir/calm.ppm"
done
# shellcheck disable=SC2086 # one argument per process
wait $pids
for cfg in $configs; do
	setup
	read -r status secs <"$dir/status"
	sed -n 's/.*systemd-test: ok: \(.*\)/\1/p' "$dir/serial.log" | tr -d '\r' |
		while read -r what; do echo "systemd: $cfg: $what: ok"; done
	n=$(grep -c "systemd-test: ok: " "$dir/serial.log" || true)
	passed=$((passed + n))
	grep "systemd-test: FAIL: " "$dir/serial.log" | tr -d '\r' |
		sed "s/.*systemd-test: FAIL: /systemd: $cfg: FAIL: /" >&2 || true
	n=$(grep -c "systemd-test: FAIL: " "$dir/serial.log" || true)
	failed=$((failed + n))
	# The guest's status is its number of failures; else the board failed.
	if [ "$status" -ne "$n" ]; then
		fail guest "run.py exit status $status: $(cat "$dir/run.err") (console: $dir/serial.log)"
	fi
	same "boot screen is the lake" boot "$dir/calm.ppm"
	same "stopped: the painted sky stays" stopped "$dir/sky.ppm"
	if [ "$cfg" = bochs ]; then
		same "at READY=1 the first frame is on the screen" ready "$dir/calm.ppm"
		if [ -f "$dir/before.ppm" ] && cmp -s "$dir/before.ppm" "$dir/after.ppm"; then
			pass "screen before start = after stop, byte for byte"
		else
			fail "screen before start = after stop, byte for byte" "before.ppm and after.ppm differ"
		fi
		if [ -f "$dir/found.ppm" ] && cmp -s "$dir/found.ppm" "$dir/found-after.ppm"; then
			pass "a picture found on the screen (REFLECT_PAINT=) is restored byte for byte"
		else
			fail "a picture found on the screen (REFLECT_PAINT=) is restored byte for byte" \
				"found.ppm and found-after.ppm differ"
		fi
		# The picture reflect found is what the screendump shows.
		if [ -f "$dir/found.ppm" ]; then
			$cmp_py png "$dir/found.ppm" "$dir/found.png"
			"$reflect" --image "$dir/found.png" --format xrgb8888 --waves none \
				--out "$dir/found-lake.png" 2>/dev/null
			$cmp_py ppm "$dir/found-lake.png" "$dir/found-lake-expected.ppm"
			same "a picture found on the screen is mirrored" found-lake "$dir/found-lake-expected.ppm"
		else
			fail "a picture found on the screen is mirrored" "no screendump found.ppm"
		fi
	fi
	echo "systemd: $cfg: boot and checks took $secs s"
done
echo "systemd: $((passed + failed)) checks in $(($(date +%s) - t_start)) s"
echo "systemd: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
