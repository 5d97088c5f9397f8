"""Which guest kernel the qemu board boots, shared by mkinitramfs.py and run.py.

The guest kernel is Debian's linux-image-amd64, which is generally not the
kernel the host runs (CI containers share whatever the host booted), so the
version comes from the installed package's dependency, never from uname -r.
BOARD_KVER in the environment overrides it (e.g. 6.1.0-58-amd64).

The arm64 guest boots the same version's arm64 flavour (6.1.0-58-arm64),
and its busybox is busybox-static:arm64.  Neither can be installed beside
the amd64 ones (same paths), so both are fetched with `apt-get download`
(arm64 is a foreign architecture of dpkg already, for the cross builds'
libraries) and unpacked with dpkg-deb -x into BOARD_CACHE (default
build/qemu-debs), once; depmod writes the kernel's modules.dep there,
which the package leaves to its postinst.
"""

import os
import re
import shutil
import subprocess

ARCHES = ("amd64", "arm64")
HERE = os.path.dirname(os.path.abspath(__file__))


class KernelError(Exception):
    pass


def _installed(pkg):
    r = subprocess.run(["dpkg-query", "-W", "-f=${Status}", pkg],
                       capture_output=True, text=True)
    return r.returncode == 0 and "install ok installed" in r.stdout


def kernel_version(arch="amd64"):
    """Version string of the guest kernel, e.g. '6.1.0-58-amd64', or
    '6.1.0-58-arm64' for arch arm64 (the amd64 one's other flavour)."""
    if arch != "amd64":
        return re.sub(r"-amd64$", "-" + arch, kernel_version())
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


def cache_dir():
    return os.environ.get("BOARD_CACHE") or os.path.join(
        HERE, "..", "..", "build", "qemu-debs")


def _check_arch(arch):
    if arch not in ARCHES:
        raise KernelError("unknown architecture %r (%s)"
                          % (arch, ", ".join(ARCHES)))


def foreign_package(pkg, arch, keep, after=None):
    """The root of package pkg:arch, downloaded and unpacked into the cache
    once, with only the paths in keep (the rest, such as busybox's
    conf-hooks.d, would be taken for dependency files by the Makefile);
    after(root) runs before the tree counts as complete."""
    base = os.path.abspath(os.path.join(cache_dir(), "%s_%s" % (pkg, arch)))
    root = os.path.join(base, "root")
    if os.path.exists(os.path.join(base, "complete")):
        return root
    tmp = base + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.rmtree(base, ignore_errors=True)
    os.makedirs(tmp)
    r = subprocess.run(["apt-get", "download", "%s:%s" % (pkg, arch)],
                       cwd=tmp, capture_output=True, text=True)
    debs = [f for f in os.listdir(tmp) if f.endswith(".deb")]
    if r.returncode != 0 or len(debs) != 1:
        why = (r.stderr.strip().splitlines() or ["status %d" % r.returncode])
        raise KernelError("apt-get download %s:%s failed: %s (is %s a dpkg "
                          "architecture, after apt-get update?  make deps)"
                          % (pkg, arch, why[-1], arch))
    r = subprocess.run(["dpkg-deb", "-x", debs[0], "all"], cwd=tmp,
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise KernelError("dpkg-deb -x %s failed: %s" % (debs[0],
                                                         r.stderr.strip()))
    os.remove(os.path.join(tmp, debs[0]))
    for rel in keep:
        dst = os.path.join(tmp, "root", rel)
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        try:
            os.rename(os.path.join(tmp, "all", rel), dst)
        except FileNotFoundError:
            raise KernelError("%s:%s has no %s" % (pkg, arch, rel))
    shutil.rmtree(os.path.join(tmp, "all"))
    if after:
        after(os.path.join(tmp, "root"))
    with open(os.path.join(tmp, "complete"), "w") as f:
        f.write(debs[0] + "\n")
    os.rename(tmp, base)
    return root


def _depmod(kver):
    def run(root):
        # /usr/sbin is not in every user's PATH
        depmod = shutil.which("depmod") or "/usr/sbin/depmod"
        r = subprocess.run([depmod, "-b", root, kver],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise KernelError("depmod -b %s %s failed: %s"
                              % (root, kver, r.stderr.strip()))
    return run


def busybox(arch="amd64"):
    """Path of a static busybox for the guest of that architecture."""
    _check_arch(arch)
    if arch == "amd64":
        return "/bin/busybox"
    return os.path.join(foreign_package("busybox-static", arch,
                                        ["bin/busybox"]), "bin", "busybox")


def kernel_paths(kver=None, arch="amd64"):
    """(kver, path of vmlinuz, path of the module tree)."""
    _check_arch(arch)
    kver = kver or kernel_version(arch)
    if arch == "amd64":
        vmlinuz = "/boot/vmlinuz-" + kver
        moddir = "/lib/modules/" + kver
    else:
        root = foreign_package("linux-image-" + kver, arch,
                               ["boot", "lib/modules"], _depmod(kver))
        vmlinuz = os.path.join(root, "boot", "vmlinuz-" + kver)
        moddir = os.path.join(root, "lib", "modules", kver)
    for p in (vmlinuz, moddir + "/modules.dep"):
        if not os.path.exists(p):
            raise KernelError("%s missing: is linux-image-%s fully installed?"
                              % (p, kver))
    if not os.access(vmlinuz, os.R_OK):
        raise KernelError("%s is not readable (Debian installs it mode 0600:"
                          " run as root or chmod it)" % vmlinuz)
    return kver, vmlinuz, moddir
