#!/bin/sh
# Builds vkms.ko (the kernel's virtual KMS driver) for Debian 12's 6.1
# kernel, out of tree, the way gpio-sim/build.sh builds gpio-sim.ko.
#
#   sh board/qemu/vkms/build.sh [OUTDIR [KERNEL_VERSION]]
#
# OUTDIR defaults to build/vkms.  KERNEL_VERSION defaults to the newest
# installed linux-image-6.1.*-amd64 package (the qemu board's guest kernel),
# not the running kernel.
#
# Debian does not build CONFIG_DRM_VKMS, but everything it needs is there as
# modules (drm, drm_kms_helper, drm_shmem_helper), so the driver's directory
# of linux-source-6.1 compiles unchanged against the linux-headers package.
# vkms gives the guest a DRM device with one CRTC, one virtual connector,
# vblank interrupts from a 60 Hz timer, atomic modesetting, the DRM fbdev
# emulation (/dev/fb0) and, with enable_writeback=1, a writeback connector.
#
# Output: OUTDIR/vkms.ko, OUTDIR/kernel-version.  A second run for the same
# kernel and the same script is a no-op.
set -eu

out=${1:-build/vkms}
kver=${2:-}

me=vkms/build.sh
# shellcheck source=../modbuild.sh
. "$(dirname "$0")/../modbuild.sh"

stamp="$kver $(cksum < "$0" | cut -d' ' -f1)"
if [ -f "$out/kernel-version" ] && [ "$(cat "$out/kernel-version")" = "$stamp" ] &&
   [ -f "$out/vkms.ko" ]; then
	echo "vkms/build.sh: $out already built for $kver"
	exit 0
fi

need_source_tree

mkdir -p "$out"
work=$(mktemp -d "${TMPDIR:-/tmp}/vkms.XXXXXX")
trap 'rm -rf "$work"' EXIT

dir=linux-source-6.1/drivers/gpu/drm/vkms
tar -xJf "$tarball" -C "$work" "$dir" || die "could not extract $dir from $tarball"
src=$work/$dir
# The driver's Makefile builds vkms.o when CONFIG_DRM_VKMS=m: the
# configuration of the headers says it is not set, so say it here.
make -C "$kdir" M="$src" CONFIG_DRM_VKMS=m modules > "$work/make.log" 2>&1 || {
	cat "$work/make.log" >&2
	die "module build failed (log above)"
}
grep -i 'warning:.*undefined' "$work/make.log" >&2 && die "unresolved symbols (above)"

cp "$src/vkms.ko" "$out/vkms.ko"
printf '%s\n' "$stamp" > "$out/kernel-version"
echo "vkms/build.sh: built $out/vkms.ko for $kver"
