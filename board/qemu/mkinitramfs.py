#!/usr/bin/python3
"""Builds the qemu board's initramfs (cpio newc, gzip), without root.

    mkinitramfs.py -o OUT.cpio.gz [--fb all|vesa32|vesa16|cirrus|bochs[:WxH]|none]
                   [--script TEST.sh] [--file SRC[:DEST]]... [--ko FILE.ko]...
                   [--module NAME[=ARGS]]... [--kver VERSION]
                   [--arch amd64|arm64]

Contents: busybox (from busybox-static) with a link per applet, /init and
/bin/board from guest/, /test.sh (--script), the kernel modules the chosen
framebuffer needs (default all: the image boots on any --fb of run.py; the
bochs DRM modules add about 1 MB) plus --module NAME (dependencies resolved through
modules.dep of the guest kernel) and --ko FILE (out-of-tree, loaded last, in
the order given), and any --file.  A --file without DEST goes to /bin when it
is executable, else to /data.  configfs.ko is always included and loaded
first so gpio-sim and other configfs users work.

--arch arm64 builds for run.py --arch arm64: that kernel's modules and
busybox (kernel.py fetches both), --fb all|virtio[:WxH]|none, and the
virtio transport and console modules the board's reply channel needs.
Executables and modules of another architecture are refused.

The archive is written by this script (no cpio(1), no fakeroot): every entry
is owned by root, timestamps are 0, so the same inputs give the same bytes.
"""

import argparse
import gzip
import io
import lzma
import os
import stat
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import kernel  # noqa: E402

# Modules whose probe creates /dev/fb0, by architecture and framebuffer
# kind.  vesafb is built into Debian's amd64 kernel (CONFIG_FB_VESA=y), so
# vesa needs none.  Each kind's list goes to /etc/board/modules.KIND, which
# /init loads only when run.py booted that kind (board.fb=), so one
# initramfs serves every framebuffer of its architecture.  Entries are
# NAME[=ARGS] as for --module.  cirrusfb comes up in 640x400 at 8 bpp
# unless told a mode; it refuses 32 bpp on QEMU's CL-GD5446 (EINVAL), so
# RGB565: two 800x600 pages fit its 4 MB.
FB_MODULES = {
    "amd64": {
        "vesa32": [],
        "vesa16": [],
        "cirrus": ["cirrusfb=mode_option=800x600-16@60"],
        "bochs": ["bochs"],
        "none": [],
    },
    "arm64": {
        "virtio": ["virtio_gpu"],
        "none": [],
    },
}
# Loaded before every other module: on arm64 the board's reply channel is
# a virtio console (hvc0) on PCI, both modules in Debian's kernel.
BASE_MODULES = {
    "amd64": [],
    "arm64": ["virtio_pci", "virtio_console"],
}
# ELF e_machine of each architecture, and how this machine runs one of its
# programs (busybox --list-full).
ELF_MACHINE = {"amd64": 62, "arm64": 183}
RUNNER = {"amd64": [], "arm64": ["qemu-aarch64-static"]}

class BuildError(Exception):
    pass


def fb_kind(fb):
    return fb.split(":", 1)[0]


class Cpio:
    """A newc archive being written: entries in call order, then a trailer."""

    def __init__(self):
        self.buf = io.BytesIO()
        self.ino = 1
        self.names = set()

    def _entry(self, name, mode, data=b"", rdev=(0, 0), nlink=1):
        name = name.lstrip("/")
        if name in self.names:
            raise BuildError("initramfs: %s added twice" % name)
        self.names.add(name)
        raw = name.encode() + b"\0"
        fields = (self.ino, mode, 0, 0, nlink, 0, len(data), 0, 0,
                  rdev[0], rdev[1], len(raw), 0)
        self.ino += 1
        hdr = b"070701" + b"".join(b"%08X" % f for f in fields)
        self.buf.write(hdr + raw)
        self._pad()
        self.buf.write(data)
        self._pad()

    def _pad(self):
        self.buf.write(b"\0" * (-self.buf.tell() % 4))

    def dir(self, name):
        self._entry(name, stat.S_IFDIR | 0o755, nlink=2)

    def file(self, name, data, mode=0o644):
        self._entry(name, stat.S_IFREG | mode, data)

    def symlink(self, name, target):
        self._entry(name, stat.S_IFLNK | 0o777, target.encode())

    def chardev(self, name, major, minor, mode=0o600):
        self._entry(name, stat.S_IFCHR | mode, rdev=(major, minor))

    def finish(self):
        self._entry("TRAILER!!!", 0, nlink=1)
        return self.buf.getvalue()


def elf_machine(data):
    """e_machine of an ELF file, None if not ELF."""
    if data[:4] != b"\x7fELF" or len(data) < 20:
        return None
    return struct.unpack_from("<H", data, 18)[0]


def check_machine(src, data, arch):
    m = elf_machine(data)
    if m is not None and m != ELF_MACHINE[arch]:
        other = [a for a, v in ELF_MACHINE.items() if v == m]
        raise BuildError("%s is built for %s (ELF machine %d), not for this "
                         "%s initramfs" % (src, other[0] if other else "another "
                                           "architecture", m, arch))


def elf_interpreter(data):
    """PT_INTERP of a 64-bit little-endian ELF, None if static or not ELF."""
    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:
        return None
    phoff, = struct.unpack_from("<Q", data, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", data, 0x36)
    for i in range(phnum):
        off = phoff + i * phentsize
        ptype, = struct.unpack_from("<I", data, off)
        if ptype == 3:
            p_offset, = struct.unpack_from("<Q", data, off + 8)
            p_filesz, = struct.unpack_from("<Q", data, off + 32)
            return data[p_offset:p_offset + p_filesz].rstrip(b"\0").decode()
    return None


def read_module(path):
    """Module bytes, decompressed: busybox insmod takes plain .ko only."""
    with open(path, "rb") as f:
        data = f.read()
    if path.endswith(".xz"):
        return lzma.decompress(data)
    if path.endswith(".zst"):
        r = subprocess.run(["zstd", "-dc", path], capture_output=True)
        if r.returncode != 0:
            raise BuildError("cannot decompress %s (install zstd)" % path)
        return r.stdout
    if path.endswith(".gz"):
        return gzip.decompress(data)
    return data


def mod_key(name):
    base = os.path.basename(name)
    for suf in (".xz", ".zst", ".gz"):
        if base.endswith(suf):
            base = base[:-len(suf)]
    if base.endswith(".ko"):
        base = base[:-3]
    return base.replace("-", "_")


def load_modules_dep(moddir):
    """{module key: (relative path, [relative paths of its dependencies])}."""
    deps = {}
    with open(os.path.join(moddir, "modules.dep")) as f:
        for line in f:
            if ":" not in line:
                continue
            mod, rest = line.split(":", 1)
            deps[mod_key(mod)] = (mod, rest.split())
    return deps


def resolve(names, deps):
    """Relative module paths in load order (dependencies first, no repeats)."""
    by_path = {path: d for path, d in deps.values()}
    order, seen = [], set()

    def visit(path, chain):
        if path in seen:
            return
        if path in chain:
            raise BuildError("module dependency loop: %s" % " -> ".join(chain))
        for d in by_path.get(path, []):
            visit(d, chain + [path])
        seen.add(path)
        order.append(path)

    for n in names:
        key = mod_key(n)
        if key not in deps:
            raise BuildError("module %s is not in this kernel's modules.dep" % n)
        visit(deps[key][0], [])
    return order


def build(args):
    arch = args.arch
    kver, _vmlinuz, moddir = kernel.kernel_paths(args.kver, arch)
    fb_modules = FB_MODULES[arch]
    kind = fb_kind(args.fb)
    if kind != "all" and kind not in fb_modules:
        raise BuildError("unknown --fb %s for %s (all, %s)" % (
            args.fb, arch, ", ".join(k + ("[:WxH]" if fb_modules[k] else "")
                                     for k in fb_modules)))
    kinds = sorted(fb_modules) if kind == "all" else [kind]

    cp = Cpio()
    for d in ("bin", "sbin", "usr", "usr/bin", "usr/sbin", "dev", "proc",
              "sys", "tmp", "run", "root", "etc", "etc/board", "lib",
              "lib/modules", "lib/modules/" + kver, "lib/modules/extra",
              "data"):
        cp.dir(d)
    # The kernel opens /dev/console for init before devtmpfs is mounted.
    cp.chardev("dev/console", 5, 1)

    bbpath = kernel.busybox(arch)
    with open(bbpath, "rb") as f:
        bb = f.read()
    if elf_interpreter(bb):
        raise BuildError("%s is dynamically linked: install busybox-static"
                         % bbpath)
    check_machine(bbpath, bb, arch)
    cp.file("bin/busybox", bb, 0o755)
    applets = subprocess.run(RUNNER[arch] + [bbpath, "--list-full"],
                             capture_output=True, text=True,
                             check=True).stdout.split()
    for a in applets:
        if a != "bin/busybox" and a not in ("linuxrc",):
            cp.symlink(a, "/bin/busybox")

    for src, dst in (("init", "init"), ("board", "bin/board")):
        with open(os.path.join(HERE, "guest", src), "rb") as f:
            cp.file(dst, f.read(), 0o755)

    # Load lists: /etc/board/modules (configfs, --module, then --ko) and
    # /etc/board/modules.KIND (the framebuffer's, loaded first).
    deps = load_modules_dep(moddir)
    margs = {}
    for m in [m for k in kinds for m in fb_modules[k]] + args.module:
        n, _, a = m.partition("=")
        margs[mod_key(n)] = a
    added = set()

    def add(rel):
        dst = "lib/modules/%s/%s" % (kver, rel)
        for suf in (".xz", ".zst", ".gz"):
            if dst.endswith(suf):
                dst = dst[:-len(suf)]
        if dst not in added:
            parts = dst.split("/")
            for i in range(3, len(parts)):
                sub = "/".join(parts[:i])
                if sub not in cp.names:
                    cp.dir(sub)
            cp.file(dst, read_module(os.path.join(moddir, rel)))
            added.add(dst)
        return ("/" + dst + " " + margs.get(mod_key(rel), "")).rstrip()

    lists = {}
    for k in kinds:
        lists["modules." + k] = [add(rel) for rel in resolve(
            [m.partition("=")[0] for m in fb_modules[k]], deps)]
    common = [add(rel) for rel in resolve(
        ["configfs"] + [m.partition("=")[0] for m in args.module], deps)]
    for ko in args.ko:
        dst = "lib/modules/extra/" + os.path.basename(mod_key(ko)) + ".ko"
        data = read_module(ko)
        check_machine(ko, data, arch)
        cp.file(dst, data)
        common.append("/" + dst)
    lists["modules"] = common
    if BASE_MODULES[arch]:
        lists["modules.base"] = [add(rel) for rel in
                                 resolve(BASE_MODULES[arch], deps)]
    for name, lines in lists.items():
        cp.file("etc/board/" + name, "".join(l + "\n" for l in lines).encode())
    load = (lists.get("modules.base", []) +
            [m for k in kinds for m in lists["modules." + k]] + common)

    if args.script:
        with open(args.script, "rb") as f:
            cp.file("test.sh", f.read(), 0o755)

    for spec in args.file:
        src, _, dst = spec.partition(":")
        with open(src, "rb") as f:
            data = f.read()
        execbit = os.access(src, os.X_OK)
        if not dst:
            dst = ("/bin/" if execbit else "/data/") + os.path.basename(src)
        interp = elf_interpreter(data)
        if interp:
            raise BuildError("%s is dynamically linked (needs %s): the guest "
                             "has no shared libraries, link it -static"
                             % (src, interp))
        check_machine(src, data, arch)
        parts = dst.strip("/").split("/")
        for i in range(1, len(parts)):
            sub = "/".join(parts[:i])
            if sub not in cp.names:
                cp.dir(sub)
        cp.file(dst, data, 0o755 if execbit else 0o644)

    # Level 1: compressing ~2 MB costs more time than it saves in the guest.
    out = gzip.compress(cp.finish(), compresslevel=1, mtime=0)
    tmp = args.output + ".tmp"
    with open(tmp, "wb") as f:
        f.write(out)
    os.replace(tmp, args.output)
    return load


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--fb", default="all")
    ap.add_argument("--script", help="guest test script, becomes /test.sh")
    ap.add_argument("--file", action="append", default=[],
                    metavar="SRC[:DEST]")
    ap.add_argument("--ko", action="append", default=[],
                    help="out-of-tree module, loaded after the others")
    ap.add_argument("--module", action="append", default=[],
                    metavar="NAME[=ARGS]", help="module of the guest kernel")
    ap.add_argument("--kver", help="guest kernel version (default: the one "
                    "linux-image-amd64 depends on, in the --arch flavour)")
    ap.add_argument("--arch", default="amd64", choices=kernel.ARCHES,
                    help="the guest's architecture (default amd64)")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args()
    try:
        load = build(args)
    except (BuildError, kernel.KernelError, OSError) as e:
        print("mkinitramfs.py: %s" % e, file=sys.stderr)
        return 1
    if args.verbose:
        print("mkinitramfs.py: %s, modules: %s" % (args.output, " ".join(
            os.path.basename(m.split()[0]) for m in load)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
