# modbuild.sh - what the out-of-tree module builds share (gpio-sim/build.sh,
# vkms/build.sh), sourced after they set `me` (the name in messages), `out`
# and `kver` (empty: the board's guest kernel).
#
# die MESSAGE: one line on stderr, exit 1.
# need_pkgs PACKAGE...: installs the Debian packages that are missing (as
#   root; apt may be busy with another install, so its lock is waited for).
# need_source_tree: see below.
# After sourcing, kver is set: given, or the newest installed
# linux-image-6.1.*-amd64 package (the guest's kernel, not the host's).

die() { echo "$me: $*" >&2; exit 1; }

need_pkgs() {
	missing=""
	for p in "$@"; do
		dpkg-query -W -f='${Status}' "$p" 2>/dev/null |
			grep -q "install ok installed" || missing="$missing $p"
	done
	[ -z "$missing" ] && return 0
	[ "$(id -u)" -eq 0 ] ||
		die "needs packages:$missing (run as root or install them)"
	echo "$me: installing$missing" >&2
	DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=900 \
		install -y -q --no-install-recommends $missing >&2 ||
		die "apt-get install$missing failed"
}

# need_source_tree: installs and checks what a build against the guest's
# kernel needs; sets kdir (its headers' build directory) and tarball (the
# kernel source).  A source tree of a different upload than the headers
# may not match the kernel's internal structures: that is said, since the
# module may then misbehave.
need_source_tree() {
	need_pkgs "linux-headers-$kver" linux-source-6.1 xz-utils make gcc
	kdir=/lib/modules/$kver/build
	[ -f "$kdir/Makefile" ] || die "$kdir/Makefile missing: linux-headers-$kver is incomplete"
	tarball=$(ls /usr/src/linux-source-6.1.tar.xz 2>/dev/null) ||
		die "/usr/src/linux-source-6.1.tar.xz missing"
	img_ver=$(dpkg-query -W -f='${Version}' "linux-image-$kver" 2>/dev/null || true)
	src_ver=$(dpkg-query -W -f='${Version}' linux-source-6.1 2>/dev/null || true)
	[ "$img_ver" = "$src_ver" ] ||
		echo "$me: warning: linux-image-$kver is $img_ver but linux-source-6.1 is $src_ver" >&2
}

if [ -z "$kver" ]; then
	kver=$(dpkg-query -W -f='${Package} ${Status}\n' 'linux-image-6.1.*-amd64' \
		2>/dev/null | awk '/install ok installed/ { sub("^linux-image-", "", $1); print $1 }' |
		sort -V | tail -n 1)
	[ -n "$kver" ] || die "no linux-image-6.1.*-amd64 package installed (apt-get install linux-image-amd64)"
fi
