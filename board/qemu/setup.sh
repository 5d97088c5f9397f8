#!/bin/sh
# Installs what the qemu board needs (the project's tests/packages.txt, via
# tests/deps.sh) and checks the result: the guest kernel named by
# linux-image-amd64's dependency (not uname -r), its modules, a static
# busybox, QEMU; for the arm64 guest, qemu-system-aarch64 and the same
# kernel version's arm64 flavour and busybox-static:arm64, which are
# downloaded (apt-get download) and unpacked into build/qemu-debs the
# first time (kernel.py).  Prints the guest kernel versions on success.
#
#   sh board/qemu/setup.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
sh "$here/../../tests/deps.sh"
command -v qemu-system-x86_64 >/dev/null ||
	{ echo "qemu board: qemu-system-x86_64 missing (qemu-system-x86)" >&2; exit 1; }
command -v qemu-system-aarch64 >/dev/null ||
	{ echo "qemu board: qemu-system-aarch64 missing (qemu-system-arm)" >&2; exit 1; }
[ -x /bin/busybox ] ||
	{ echo "qemu board: /bin/busybox missing (busybox-static)" >&2; exit 1; }
python3 -c '
import sys
sys.path.insert(0, sys.argv[1])
import kernel
for arch in kernel.ARCHES:
    try:
        kver, vmlinuz, moddir = kernel.kernel_paths(arch=arch)
        kernel.busybox(arch)
    except (kernel.KernelError, OSError) as e:
        sys.exit("qemu board: %s" % e)
    print("qemu board: %s guest kernel %s (%s)" % (arch, kver, vmlinuz))
' "$here"
