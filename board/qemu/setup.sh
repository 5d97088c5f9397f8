#!/bin/sh
# Installs what the qemu board needs (the project's tests/packages.txt, via
# tests/deps.sh) and checks the result: the guest kernel named by
# linux-image-amd64's dependency (not uname -r), its modules, a static
# busybox, QEMU.  Prints the guest kernel version on success.
#
#   sh board/qemu/setup.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
sh "$here/../../tests/deps.sh"
command -v qemu-system-x86_64 >/dev/null ||
	{ echo "qemu board: qemu-system-x86_64 missing (qemu-system-x86)" >&2; exit 1; }
[ -x /bin/busybox ] ||
	{ echo "qemu board: /bin/busybox missing (busybox-static)" >&2; exit 1; }
python3 -c '
import sys
sys.path.insert(0, sys.argv[1])
import kernel
try:
    kver, vmlinuz, moddir = kernel.kernel_paths()
except kernel.KernelError as e:
    sys.exit("qemu board: %s" % e)
print("qemu board: guest kernel %s (%s)" % (kver, vmlinuz))
' "$here"
