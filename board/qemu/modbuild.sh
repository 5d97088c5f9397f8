# modbuild.sh - what the out-of-tree module builds share (gpio-sim/build.sh,
# vkms/build.sh), sourced after they set `me` (the name in messages), `out`
# and `kver` (empty: the board's guest kernel).
#
# die MESSAGE: one line on stderr, exit 1.
# need_pkgs PACKAGE...: installs the Debian packages that are missing (as
#   root; apt may be busy with another install, so its lock is waited for).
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

if [ -z "$kver" ]; then
	kver=$(dpkg-query -W -f='${Package} ${Status}\n' 'linux-image-6.1.*-amd64' \
		2>/dev/null | awk '/install ok installed/ { sub("^linux-image-", "", $1); print $1 }' |
		sort -V | tail -n 1)
	[ -n "$kver" ] || die "no linux-image-6.1.*-amd64 package installed (apt-get install linux-image-amd64)"
fi
