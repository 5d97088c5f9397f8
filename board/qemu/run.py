#!/usr/bin/python3
"""Boots one qemu board guest and serves its requests (python3 stdlib only).

    run.py --fb vesa32|vesa16|cirrus|bochs[:WxH] --initramfs FILE --out DIR
           [--timeout SECS] [--boot-timeout SECS] [--host SCRIPT.py]
           [--append KERNEL_ARGS] [--mem MB] [--smp N] [--kver VERSION] [-v]
           [--arch amd64|arm64]

--arch arm64 boots Debian's arm64 kernel on qemu-system-aarch64 -M virt
(a Cortex-A72) with --fb virtio[:WxH]; its console is ttyAMA0 and the
answers go to a virtio console, hvc0 (the machine has one serial port).

The guest (guest/init, guest/board) talks to this script with marker lines
on its console, ttyS0, which is logged to DIR/serial.log as it arrives:

    @@BOOT ...          /init started                 (no answer)
    @@READY             modules loaded, /dev/fb0 there (no answer)
    @@DUMP NAME         screendump into DIR/NAME.ppm, then "@@ACK DUMP NAME"
    @@EXIT N            the test's status, then "@@ACK EXIT N"; guest powers off
    @@ERROR MESSAGE     board failure in the guest: give up
    @@SERVING/@@SERVED  the guest runs "board serve": host commands accepted
    @@DONE ID STATUS    a host command finished
    @@LOG MESSAGE       nothing to do

Answers go to the guest's ttyS1.  With --host SCRIPT.py the script's
host(guest) function runs once the guest is ready, typically while the guest
is in "board serve"; it may call guest.run("cmd"), guest.screendump("name"),
guest.wait_marker("WORD").  The same Guest class is usable from other Python
test drivers (import run).

Exit status: the guest's N; 1 when the --host script raised (other than a
board failure); 125 when the board itself failed (QEMU would
not start, a timeout, a guest @@ERROR, the guest ended without @@EXIT); the
reason is printed on stderr.  Every wait has a bound: --boot-timeout for
@@READY, --timeout for the whole run, QMP_TIMEOUT for each QMP command.
"""

import argparse
import json
import os
import re
import runpy
import select
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import kernel  # noqa: E402

HARNESS_FAILURE = 125
HOST_FAILURE = 1      # the --host script raised: a test failure, seen host-side
QMP_TIMEOUT = 30.0
MARKER = re.compile(r"^@@([A-Z]+)(?: (.*))?$")

# Kernel arguments.  console=ttyS0 keeps kernel messages off the framebuffer
# (and must stay last: the last console= becomes /dev/console);
# vt.global_cursor_default=0 stops fbcon's cursor painting the top-left
# corner; consoleblank=0 stops it blanking the screen after 10 minutes;
# panic=-1 with -no-reboot turns a guest panic into a QEMU exit.
BASE_APPEND = "loglevel=3 vt.global_cursor_default=0 consoleblank=0 panic=-1"

# vga= values are VESA mode numbers + 0x200: QEMU's VGA BIOS has 0x143 =
# 800x600x32 and 0x111 = 640x480x16 (RGB565).  vesafb is built into Debian's
# kernel and binds to the mode the boot code set: nothing else is needed.
# cirrus: no vga=, so the boot stays in text mode and no vesafb takes the
# device; cirrusfb (a module, its mode in mkinitramfs.py) is the one
# framebuffer of the board whose pans the screen shows.
FRAMEBUFFERS = {
    "vesa32": (["-vga", "std"], "vga=0x343"),
    "vesa16": (["-vga", "std"], "vga=0x311"),
    "cirrus": (["-vga", "cirrus"], ""),
}
BOCHS_DEFAULT = (800, 600)

# Per guest architecture: the emulator (and its Debian package), the
# machine, the console, and the answer channel: the guest device name
# (board.tty=, none means ttyS1) and the QEMU arguments behind chardev ser1.
ARCH = {
    "amd64": {"qemu": "qemu-system-x86_64", "package": "qemu-system-x86",
              "machine": [], "console": "ttyS0", "tty": None,
              "ser1": ["-serial", "chardev:ser1"]},
    "arm64": {"qemu": "qemu-system-aarch64", "package": "qemu-system-arm",
              "machine": ["-M", "virt", "-cpu", "cortex-a72"],
              "console": "ttyAMA0", "tty": "hvc0",
              "ser1": ["-device", "virtio-serial-pci",
                       "-device", "virtconsole,chardev=ser1"]},
}
FB_KINDS = {"amd64": ("vesa32", "vesa16", "cirrus", "bochs"), "arm64": ("virtio",)}


class BoardError(Exception):
    """The board failed (not the test): exit HARNESS_FAILURE."""


def parse_fb(fb):
    """(kind, qemu display args, kernel args) for a --fb value."""
    if fb in FRAMEBUFFERS:
        qargs, append = FRAMEBUFFERS[fb]
        return fb, list(qargs), append
    m = re.fullmatch(r"virtio(?::(\d+)x(\d+))?", fb)
    if m:
        w, h = (int(m.group(1)), int(m.group(2))) if m.group(1) else BOCHS_DEFAULT
        if not 160 <= w <= 2560 or not 120 <= h <= 1600:
            raise BoardError("--fb %s: virtio sizes are 160..2560 x 120..1600"
                             % fb)
        # The guest's DRM driver takes the device's display size as its
        # preferred mode: no kernel arguments.
        return "virtio", ["-device", "virtio-gpu-pci,xres=%d,yres=%d"
                          % (w, h)], ""
    m = re.fullmatch(r"bochs(?::(\d+)x(\d+))?", fb)
    if not m:
        raise BoardError("unknown --fb %r: vesa32, vesa16, cirrus, "
                         "bochs[:WxH], virtio[:WxH]" % fb)
    w, h = (int(m.group(1)), int(m.group(2))) if m.group(1) else BOCHS_DEFAULT
    # Measured: with xres=1001 the guest's fb reports 1001 columns but QEMU
    # scans out (and dumps) 1000: its VBE emulation rounds widths down to 8.
    if w % 8 or not 320 <= w <= 2560 or not 200 <= h <= 1600:
        raise BoardError("--fb %s: bochs widths must be multiples of 8 (QEMU "
                         "rounds them down), 320..2560 x 200..1600" % fb)
    # No vga=: the boot stays in text mode, so no vesafb competes with the
    # bochs DRM driver, whose EDID advertises xres x yres as preferred mode.
    return "bochs", ["-vga", "none", "-device", "VGA,xres=%d,yres=%d" % (w, h)], ""


class Guest:
    def __init__(self, fb, initramfs, out, timeout=120.0, boot_timeout=60.0,
                 append="", mem=256, kver=None, verbose=False, smp=1,
                 arch="amd64"):
        self.kind, self.display_args, fb_append = parse_fb(fb)
        if arch not in ARCH or self.kind not in FB_KINDS[arch]:
            raise BoardError("--fb %s is not a framebuffer of --arch %s (%s)"
                             % (fb, arch, ", ".join(FB_KINDS.get(arch, ()))))
        self.arch = arch
        self.fb = fb
        self.initramfs = initramfs
        self.out = out
        self.timeout = timeout
        self.boot_timeout = boot_timeout
        tty = ARCH[arch]["tty"]
        self.append = " ".join(a for a in (BASE_APPEND, fb_append,
                                           "board.fb=" + fb,
                                           tty and "board.tty=" + tty,
                                           append) if a)
        self.mem = mem
        self.smp = smp
        self.kver = kver
        self.verbose = verbose
        self.handlers = {}          # WORD -> f(args) -> answer, for @@WORD
        self.proc = None
        self.tmp = None
        self.socks = {}
        self.closed = []            # sockets QEMU has closed
        self.partial = b""
        self.last_line = ""
        self.ready = False
        self.serving = False
        self.exit_status = None
        self.done = {}
        self.markers = []           # (word, args) in arrival order
        self.qmp_buf = b""
        self.next_id = 1
        self.deadline = None
        self.log = None

    # ---- start and stop ------------------------------------------------

    def start(self):
        _kver, vmlinuz, _moddir = kernel.kernel_paths(self.kver, self.arch)
        a = ARCH[self.arch]
        os.makedirs(self.out, exist_ok=True)
        self.log = open(os.path.join(self.out, "serial.log"), "wb")
        # Unix socket paths are limited to 108 bytes: keep them short.
        self.tmp = tempfile.mkdtemp(prefix="qemu-board-")
        listeners = {}
        for name in ("qmp", "ser0", "ser1"):
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.bind(os.path.join(self.tmp, name))
            s.listen(1)
            listeners[name] = s
        # QEMU connects to sockets this script already listens on, so no
        # output can be lost to a connection race.
        chardevs = []
        for name in ("qmp", "ser0", "ser1"):
            chardevs += ["-chardev", "socket,id=%s,path=%s"
                         % (name, os.path.join(self.tmp, name))]
        cmd = ([a["qemu"]] + a["machine"] +
               ["-accel", "tcg", "-nodefaults",
                "-no-user-config", "-no-reboot", "-display", "none",
                "-m", str(self.mem), "-smp", str(self.smp)] + self.display_args +
               chardevs +
               ["-mon", "chardev=qmp,mode=control",
                "-serial", "chardev:ser0"] + a["ser1"] +
               ["-kernel", vmlinuz, "-initrd", self.initramfs,
                "-append", self.append + " console=" + a["console"]])
        with open(os.path.join(self.out, "qemu.cmd"), "w") as f:
            f.write(" ".join(cmd) + "\n")
        self.deadline = time.monotonic() + self.timeout
        qlog = open(os.path.join(self.out, "qemu.log"), "wb")
        try:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL,
                                         stdout=qlog, stderr=subprocess.STDOUT)
        except OSError as e:
            raise BoardError("cannot start %s: %s (apt-get install %s)"
                             % (a["qemu"], e, a["package"]))
        finally:
            qlog.close()
        for name, s in listeners.items():
            s.settimeout(1.0)
            until = time.monotonic() + 20
            while True:
                try:
                    conn, _ = s.accept()
                    break
                except socket.timeout:
                    if self.proc.poll() is not None:
                        raise BoardError("QEMU exited with status %d before "
                                         "connecting (see %s/qemu.log): %s"
                                         % (self.proc.returncode, self.out,
                                            self._qemu_log_tail()))
                    if time.monotonic() > until:
                        raise BoardError("QEMU did not connect to its %s "
                                         "socket within 20 s" % name)
            s.close()
            conn.setblocking(False)
            self.socks[name] = conn
        self._qmp_handshake()

    def _sock(self, name):
        if name not in self.socks:
            raise BoardError("QEMU has closed its %s connection (exit status "
                             "%s)" % (name, self.proc.poll()))
        return self.socks[name]

    def _qemu_log_tail(self):
        try:
            with open(os.path.join(self.out, "qemu.log"), "rb") as f:
                return f.read()[-500:].decode(errors="replace").strip()
        except OSError:
            return ""

    def close(self):
        """Kills QEMU if it still runs; always safe to call."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                pass
        for s in list(self.socks.values()) + self.closed:
            s.close()
        self.socks = {}
        self.closed = []
        if self.tmp:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.tmp = None
        if self.log:
            self.log.close()
            self.log = None

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.close()

    # ---- the event loop --------------------------------------------------

    def _pump(self, done, what, timeout=None):
        """Handles guest traffic until done() is true; BoardError on timeout,
        naming `what`, or when QEMU ends first."""
        end = self.deadline
        if timeout is not None:
            end = min(end, time.monotonic() + timeout)
        while not done():
            if self.exit_status is not None:
                raise BoardError("the guest finished (@@EXIT %d) while "
                                 "waiting for %s" % (self.exit_status, what))
            now = time.monotonic()
            if now >= end:
                overall = end >= self.deadline
                raise BoardError("timeout (%s %.0f s) waiting for %s; last "
                                 "serial line: %r" % (
                                     "--timeout" if overall else "limit",
                                     self.timeout if overall else timeout,
                                     what, self.last_line))
            r, _, _ = select.select(list(self.socks.values()), [], [],
                                    min(end - now, 0.5))
            eof = False
            for s in r:
                try:
                    data = s.recv(65536)
                except BlockingIOError:
                    continue
                except ConnectionError:
                    data = b""
                if not data:
                    # Closed: only QEMU's exit does that; stop polling it.
                    eof = True
                    self.socks = {k: v for k, v in self.socks.items()
                                  if v is not s}
                    self.closed.append(s)
                elif s is self.socks.get("ser0"):
                    self._serial(data)
                elif s is self.socks.get("qmp"):
                    self.qmp_buf += data
                # ser1 only carries what the guest tty echoes: dropped.
            if (eof or not r) and self.proc.poll() is not None:
                if done():
                    return
                raise BoardError("QEMU exited (status %d) while waiting for "
                                 "%s; last serial line: %r %s" % (
                                     self.proc.returncode, what,
                                     self.last_line, self._qemu_log_tail()))

    def _serial(self, data):
        self.log.write(data)
        self.log.flush()
        if self.verbose:
            sys.stderr.write(data.decode(errors="replace"))
        self.partial += data
        *lines, self.partial = self.partial.split(b"\n")
        for raw in lines:
            line = raw.decode(errors="replace").rstrip("\r")
            if line.strip():
                self.last_line = line
            m = MARKER.search(line)
            if m:
                self._marker(m.group(1), m.group(2) or "")

    def _answer(self, word, args, extra=""):
        line = "@@ACK %s %s" % (word, args)
        if extra:
            line += " " + extra
        self.send_raw(line)

    def _marker(self, word, args):
        self.markers.append((word, args))
        if word in ("BOOT", "LOG", "SERVED"):
            if word == "SERVED":
                self.serving = False
        elif word == "READY":
            self.ready = True
        elif word == "SERVING":
            self.serving = True
        elif word == "DUMP":
            self.screendump(args.strip(), settle=0)
            self._answer(word, args)
        elif word == "EXIT":
            try:
                self.exit_status = int(args)
            except ValueError:
                raise BoardError("guest sent a bad exit status %r" % args)
            self._answer(word, args)
        elif word == "DONE":
            ident, _, status = args.partition(" ")
            self.done[ident] = int(status or 0)
        elif word == "ERROR":
            raise BoardError("the guest reports: %s" % args)
        elif word in self.handlers:
            self._answer(word, args, self.handlers[word](args) or "")
        else:
            raise BoardError("the guest sent an unknown request @@%s %s"
                             % (word, args))

    # ---- QMP --------------------------------------------------------------

    def _qmp_read(self, what):
        sock = self._sock("qmp")
        end = min(self.deadline, time.monotonic() + QMP_TIMEOUT)
        while b"\n" not in self.qmp_buf:
            now = time.monotonic()
            if now >= end:
                raise BoardError("timeout waiting for QMP %s" % what)
            r, _, _ = select.select([sock], [], [], end - now)
            if r:
                try:
                    data = sock.recv(65536)
                except BlockingIOError:
                    continue
                if not data:
                    raise BoardError("QMP closed while waiting for %s" % what)
                self.qmp_buf += data
        line, self.qmp_buf = self.qmp_buf.split(b"\n", 1)
        return json.loads(line)

    def _qmp_handshake(self):
        greeting = self._qmp_read("greeting")
        if "QMP" not in greeting:
            raise BoardError("unexpected QMP greeting %r" % greeting)
        self.qmp("qmp_capabilities")

    def qmp(self, command, **arguments):
        """Runs one QMP command; returns its "return" value."""
        msg = {"execute": command}
        if arguments:
            msg["arguments"] = arguments
        sock = self._sock("qmp")
        sock.setblocking(True)
        try:
            sock.sendall(json.dumps(msg).encode() + b"\n")
        finally:
            sock.setblocking(False)
        while True:
            reply = self._qmp_read(command)
            if "return" in reply:
                return reply["return"]
            if "error" in reply:
                raise BoardError("QMP %s failed: %s"
                                 % (command, reply["error"].get("desc")))
            # Asynchronous events (RESET, SHUTDOWN...) are not needed.

    # ---- what tests call --------------------------------------------------

    def boot(self):
        """Waits for @@READY: kernel up, modules loaded, /dev/fb0 present."""
        self._pump(lambda: self.ready, "the guest to boot (@@READY)",
                   self.boot_timeout)

    def screendump(self, name, settle=None):
        """The screen now, into OUT/NAME.ppm; returns the path.  settle:
        seconds to let a deferred-I/O driver flush first (bochs, virtio:
        0.15)."""
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
            raise BoardError("bad screendump name %r" % name)
        if settle is None:
            settle = 0.15 if self.kind in ("bochs", "virtio") else 0.0
        if settle:
            time.sleep(settle)
        path = os.path.abspath(os.path.join(self.out, name + ".ppm"))
        self.qmp("screendump", filename=path)
        return path

    def send_raw(self, line):
        """One line to the guest's ttyS1."""
        s = self._sock("ser1")
        s.setblocking(True)
        try:
            s.sendall(line.encode() + b"\n")
        finally:
            s.setblocking(False)

    def wait_marker(self, word, timeout=None):
        """Waits for the next @@WORD from the guest; returns its arguments."""
        start = len(self.markers)

        def seen():
            return any(w == word for w, _ in self.markers[start:])
        self._pump(seen, "@@" + word + " from the guest", timeout)
        return next(a for w, a in self.markers[start:] if w == word)

    def run(self, command, timeout=60.0):
        """Runs a shell command in the guest (which must be in `board serve`)
        and returns its exit status."""
        if not self.serving:
            self._pump(lambda: self.serving, "the guest to serve commands "
                       "(@@SERVING, from 'board serve')", timeout)
        ident = str(self.next_id)
        self.next_id += 1
        if "\n" in command:
            raise BoardError("guest commands are one line: %r" % command)
        self.send_raw("@@RUN %s %s" % (ident, command))
        self._pump(lambda: ident in self.done,
                   "the guest command %r to finish" % command, timeout)
        return self.done.pop(ident)

    def end_serving(self):
        if not self.serving:
            self._pump(lambda: self.serving, "@@SERVING from the guest")
        self.send_raw("@@END")
        self._pump(lambda: not self.serving, "@@SERVED from the guest")

    def finish(self):
        """Waits for @@EXIT and for QEMU to end; returns the guest's status."""
        self._pump(lambda: self.exit_status is not None,
                   "the guest test to finish (@@EXIT)")
        try:
            self.proc.wait(min(15.0, max(1.0, self.deadline - time.monotonic())))
        except subprocess.TimeoutExpired:
            sys.stderr.write("run.py: guest did not power off within 15 s "
                             "after @@EXIT; killed\n")
        return self.exit_status


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fb", required=True, help="vesa32, vesa16, cirrus, "
                    "bochs[:WxH]; virtio[:WxH] with --arch arm64")
    ap.add_argument("--initramfs", required=True)
    ap.add_argument("--out", required=True, help="directory for serial.log, "
                    "qemu.log and the screendumps")
    ap.add_argument("--timeout", type=float, default=120.0,
                    help="bound on the whole run, seconds")
    ap.add_argument("--boot-timeout", type=float, default=60.0)
    ap.add_argument("--host", help="python file whose host(guest) runs once "
                    "the guest is ready")
    ap.add_argument("--append", default="", help="extra kernel arguments")
    ap.add_argument("--mem", type=int, default=256, help="guest RAM, MiB")
    ap.add_argument("--smp", type=int, default=1, help="guest CPUs")
    ap.add_argument("--kver")
    ap.add_argument("--arch", default="amd64", choices=sorted(ARCH),
                    help="guest architecture (default amd64)")
    ap.add_argument("-v", "--verbose", action="store_true",
                    help="copy the guest console to stderr")
    args = ap.parse_args()

    host = None
    if args.host:
        host = runpy.run_path(args.host).get("host")
        if not callable(host):
            print("run.py: %s defines no host(guest)" % args.host, file=sys.stderr)
            return HARNESS_FAILURE
    t0 = time.monotonic()
    guest = None
    try:
        guest = Guest(args.fb, args.initramfs, args.out, args.timeout,
                      args.boot_timeout, args.append, args.mem, args.kver,
                      args.verbose, args.smp, args.arch)
        guest.start()
        guest.boot()
        if host:
            try:
                host(guest)
            except (BoardError, kernel.KernelError, OSError):
                raise
            except Exception:
                traceback.print_exc()
                print("run.py: the host script failed (--fb %s); guest "
                      "console: %s/serial.log" % (args.fb, args.out),
                      file=sys.stderr)
                return HOST_FAILURE
        status = guest.finish()
    except (BoardError, kernel.KernelError, OSError) as e:
        print("run.py: board failure (--fb %s): %s" % (args.fb, e), file=sys.stderr)
        print("run.py: guest console: %s/serial.log" % args.out, file=sys.stderr)
        return HARNESS_FAILURE
    finally:
        if guest:
            guest.close()
    print("run.py: --fb %s: guest exit status %d after %.1f s"
          % (args.fb, status, time.monotonic() - t0), file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
