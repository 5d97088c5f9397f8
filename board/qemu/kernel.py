"""Which guest kernel the qemu board boots, shared by mkinitramfs.py and run.py.

The guest kernel is Debian's linux-image-amd64, which is generally not the
kernel the host runs (CI containers share whatever the host booted), so the
version comes from the installed package's dependency, never from uname -r.
BOARD_KVER in the environment overrides it (e.g. 6.1.0-58-amd64).
"""

import os
import re
import subprocess


class KernelError(Exception):
    pass


def _installed(pkg):
    r = subprocess.run(["dpkg-query", "-W", "-f=${Status}", pkg],
                       capture_output=True, text=True)
    return r.returncode == 0 and "install ok installed" in r.stdout


def kernel_version():
    """Version string of the guest kernel, e.g. '6.1.0-58-amd64'."""
    env = os.environ.get("BOARD_KVER")
    if env:
        return env
    r = subprocess.run(["dpkg-query", "-W", "-f=${Depends}", "linux-image-amd64"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise KernelError("linux-image-amd64 is not installed "
                          "(make deps, or apt-get install linux-image-amd64)")
    # Depends: linux-image-6.1.0-58-amd64 (= 6.1.194-1)
    for m in re.finditer(r"linux-image-(\d[^\s,|()]*-amd64)", r.stdout):
        if _installed("linux-image-" + m.group(1)):
            return m.group(1)
    raise KernelError("linux-image-amd64 depends on %r, which is not installed"
                      % r.stdout.strip())


def kernel_paths(kver=None):
    """(kver, path of vmlinuz, path of the module tree)."""
    kver = kver or kernel_version()
    vmlinuz = "/boot/vmlinuz-" + kver
    moddir = "/lib/modules/" + kver
    for p in (vmlinuz, moddir + "/modules.dep"):
        if not os.path.exists(p):
            raise KernelError("%s missing: is linux-image-%s fully installed?"
                              % (p, kver))
    if not os.access(vmlinuz, os.R_OK):
        raise KernelError("%s is not readable (Debian installs it mode 0600:"
                          " run as root or chmod it)" % vmlinuz)
    return kver, vmlinuz, moddir
