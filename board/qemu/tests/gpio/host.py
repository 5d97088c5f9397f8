#!/usr/bin/python3
"""The gpio test's driver (python3 stdlib only; see ../gpio.sh).

    host.py --reflect REFLECT_STATIC --out DIR --modules DIR --sky SKY.png
            [--kver VERSION] [--fb vesa32] [-v]

Boots the qemu board once with irq_sim and gpio-sim loaded and two simulated
chips (guest.sh), starts reflect on the real /dev/fb0 with its buttons on the
simulated lines, presses them through sysfs (ctl.sh), and checks each effect
twice: in reflect's log (one line per applied step, the heights 1.6 * 1.05^k
as reflect prints them, k the steps taken: reflect computes each from the
count, not from the last) and on the screen (a QMP screendump equal, pixel for
pixel, to what the same binary renders on this host with --image for the
viewpoint the log says).  The water is calm (--waves none), so the screen
depends on the viewpoint only.

One "ok"/"FAIL" line per check on stdout; exit 0 when all passed, 1 if a
check failed, 125 when the board itself failed.
"""

import argparse
import os
import re
import struct
import subprocess
import sys
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
BOARD = os.path.dirname(os.path.dirname(HERE))
ROOT = os.path.dirname(os.path.dirname(BOARD))
sys.path.insert(0, BOARD)
sys.path.insert(0, os.path.join(ROOT, "tests"))
import run  # noqa: E402
import ppmcheck  # noqa: E402
import pngcheck  # noqa: E402

# What reflect runs with in the guest.  The debounce is longer than the
# default so that a chatter of shell writes (about 1 ms apart under TCG)
# certainly falls inside it; fov steps of 10 reach the limit in a second.
DEBOUNCE_MS = 50
REPEAT_DELAY_MS = 400
REPEAT_RATE = 10
STEP_FOV = 10
BASE = {"height": 1.6, "distance": 30.0, "fov": 60.0}
BUTTONS = ["height-up=btn-up", "height-down=btn-down", "wider=btn-wider",
           "reset=btn-reset", "pause=btn-pause"]
LINE = {"btn-up": 0, "btn-down": 1, "btn-wider": 2, "btn-reset": 3,
        "btn-pause": 4}
COMMON = ["--waves", "none"]
DEVICE = ["--paint", "/data/sky.png", "--fps", "20", "--keys", "none"]

STEP_LINE = re.compile(r"^reflect: ([a-z-]+): height ([0-9.e+-]+) m, distance "
                       r"([0-9.e+-]+) m, fov ([0-9.e+-]+) deg$")


class Check:
    def __init__(self):
        self.failed = []
        self.t0 = time.monotonic()

    def __call__(self, cond, what):
        print("%s %5.1fs %s" % ("ok  " if cond else "FAIL",
                                time.monotonic() - self.t0, what), flush=True)
        if not cond:
            self.failed.append(what)
        return cond


def write_png(path, w, h, rows):
    """An 8-bit RGB PNG, filter 0 on every row."""
    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body)))
    raw = b"".join(b"\0" + r for r in rows)
    data = (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(data)


def g3(v):
    """A number as reflect's log prints it (%.3g)."""
    return "%.3g" % v


class Lake:
    """Expected screens, rendered on the host with --image."""

    def __init__(self, reflect, sky, out):
        self.reflect = reflect
        self.sky = sky
        self.out = out
        self.cache = {}

    def args(self, height, distance, fov):
        # repr() round-trips: the guest's double k steps up, 1.6 * pow(1.05,
        # k), is the host's 1.6 * 1.05 ** k, exactly.
        return ["--height", repr(height), "--distance", repr(distance),
                "--fov", repr(fov)]

    def valid(self, height, distance, fov):
        p = subprocess.run([self.reflect, "--image", self.sky, "--out",
                            os.path.join(self.out, "probe.png")] + COMMON +
                           self.args(height, distance, fov),
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                           timeout=60)
        return p.returncode == 0, p.stderr.decode(errors="replace").strip()

    def pixels(self, height, distance, fov):
        key = (height, distance, fov)
        if key not in self.cache:
            name = os.path.join(self.out, "expect-%d.png" % len(self.cache))
            subprocess.run([self.reflect, "--image", self.sky, "--out", name]
                           + COMMON + self.args(height, distance, fov),
                           check=True, timeout=60)
            _w, _h, rows = pngcheck.decode(name)
            self.cache[key] = (name, b"".join(rows))
        return self.cache[key]


class Test:
    def __init__(self, g, lake, check, w, h):
        self.g = g
        self.lake = lake
        self.check = check
        self.w, self.h = w, h
        self.seen = {}          # reflect name -> log lines already read
        self.dumps = 0

    # ---- the guest ------------------------------------------------------

    def ctl(self, *args, timeout=30):
        return self.g.run("sh /bin/ctl " + " ".join(args), timeout=timeout)

    def output(self, tag, command, timeout=30):
        """The lines a guest command marked "@@LOG TAG: ...", without the
        prefix (how output comes back: the console carries the markers)."""
        start = len(self.g.markers)
        self.g.run(command, timeout=timeout)
        prefix = tag + ": "
        lines = [a[len(prefix):] for w, a in self.g.markers[start:]
                 if w == "LOG" and a.startswith(prefix)]
        return lines

    def log(self, name):
        return self.output(name, "sh /bin/ctl log " + name)

    def new_lines(self, name):
        lines = self.log(name)
        fresh = lines[self.seen.get(name, 0):]
        self.seen[name] = len(lines)
        return fresh

    def wait_lines(self, name, pred, timeout, settle=0.0):
        """Polls name's log until pred(new lines) holds or timeout s pass;
        then waits settle s more and returns every new line."""
        start = self.seen.get(name, 0)
        end = time.monotonic() + timeout
        while True:
            lines = self.log(name)[start:]
            if pred(lines) or time.monotonic() >= end:
                break
            time.sleep(0.2)
        if settle:
            time.sleep(settle)
            lines = self.log(name)[start:]
        self.seen[name] = start + len(lines)
        return lines

    def rc(self, name, how="wait", secs=10):
        lines = self.output(name, "sh /bin/ctl %s %s %d" % (how, name, secs),
                            timeout=secs + 20)
        for line in lines:
            if line.startswith("rc "):
                return line[3:]
        return None

    # ---- the screen -----------------------------------------------------

    def screen_is(self, what, height, distance, fov, timeout=15):
        """Polls screendumps until one equals the host's rendering of the
        viewpoint (a frame may still be on its way), bounded."""
        name, want = self.lake.pixels(height, distance, fov)
        t0 = time.monotonic()
        end = t0 + timeout
        self.dumps += 1
        while True:
            # One file per check, the last dump of the poll: what failed.
            path = self.g.screendump("screen-%02d" % self.dumps)
            w, h, have = ppmcheck.read_ppm(path)
            if (w, h) == (self.w, self.h) and have == want:
                return self.check(True, "%s: screen equals the host's render "
                                  "(height %s, fov %s) after %.1f s"
                                  % (what, g3(height), g3(fov),
                                     time.monotonic() - t0))
            if time.monotonic() >= end:
                break
            time.sleep(0.3)
        bad = [i // 3 for i in range(0, min(len(have), len(want)), 3)
               if have[i:i + 3] != want[i:i + 3]]
        detail = "%d pixels differ" % len(bad)
        if bad:
            detail += ", first at (%d, %d)" % (bad[0] % w, bad[0] // w)
        return self.check(False, "%s: screen %s (%dx%d) is not %s: %s"
                          % (what, path, w, h, name, detail))


def up_steps(k):
    """The height k steps of height-up from the start."""
    return BASE["height"] * 1.05 ** k


def step_fields(line):
    m = STEP_LINE.match(line)
    return m.groups() if m else None


def scenario(t, c):
    lake = t.lake
    v = dict(BASE)
    args = (COMMON + DEVICE + ["--gpio-chip", "reflect-buttons",
                               "--debounce", str(DEBOUNCE_MS),
                               "--repeat-delay", str(REPEAT_DELAY_MS),
                               "--repeat-rate", str(REPEAT_RATE),
                               "--step-fov", str(STEP_FOV)])
    for b in BUTTONS:
        args += ["--button", b]

    # ---- A: reflect with five buttons on the simulated chip --------------
    if not c(t.ctl("start", "a", *args) == 0 and t.ctl("alive", "a") == 0,
             "reflect started on /dev/fb0 with buttons on chip "
             "'reflect-buttons' (by label, lines by name)"):
        return
    if not t.screen_is("start", v["height"], v["distance"], v["fov"],
                       timeout=30):
        print("".join("  %s\n" % x for x in t.log("a")), end="")
        return
    c(t.new_lines("a") == [], "nothing logged before any press")

    # Three presses, 0.2 s each: shorter than the repeat delay.
    heights = []
    ups = 0
    for _ in range(3):
        t.ctl("press", str(LINE["btn-up"]), "0.2")
        time.sleep(0.2)
        ups += 1
        v["height"] = up_steps(ups)
        heights.append(v["height"])
    lines = t.wait_lines("a", lambda l: len(l) >= 3, 10, settle=0.5)
    want = ["reflect: height-up: height %s m, distance 30 m, fov 60 deg" % g3(x)
            for x in heights]
    c(lines == want, "3 presses of height-up: 3 steps logged, heights %s "
      "(got %r)" % (" ".join(g3(x) for x in heights), lines))
    t.screen_is("3 presses", v["height"], v["distance"], v["fov"])

    # A chattering press and release: 5 bounces each way within the
    # debounce time, held 0.3 s between.
    span = t.output("bounce", "sh /bin/ctl bounce %d 5 0.3" % LINE["btn-up"])
    ts = [float(x) for x in span[0].split()] if span else [0, 1, 0, 1]
    c(ts[1] - ts[0] <= 0.02 and ts[3] - ts[2] <= 0.02,
      "each chatter took %.2f s and %.2f s by the guest's uptime (10 ms "
      "steps): within the debounce" % (ts[1] - ts[0], ts[3] - ts[2]))
    ups += 1
    v["height"] = up_steps(ups)
    lines = t.wait_lines("a", lambda l: len(l) >= 1, 10, settle=0.6)
    c(lines == ["reflect: height-up: height %s m, distance 30 m, fov 60 deg"
                % g3(v["height"])],
      "a bouncing press (10 edges within %d ms, then 10 on release) counts "
      "once (got %r)" % (DEBOUNCE_MS, lines))

    # Held 1.45 s: the press counts DEBOUNCE_MS after the edge, repeats
    # come REPEAT_DELAY_MS after that, then every 100 ms, and go on until
    # the release has been stable for DEBOUNCE_MS: 1 + 1 + (held - 400 ms)
    # / 100 ms steps, for the hold the guest measured (+-10 ms: uptime's
    # resolution; the hold is off the 100 ms grid).  Fewer if frames ran
    # late (repeats beyond BUTTONS_CATCHUP_MAX per frame are skipped), but
    # more than one.
    hold = 1.45
    span = t.output("press", "sh /bin/ctl press %d %s" % (LINE["btn-up"], hold))
    ts = [float(x) for x in span[0].split()] if span else [0, hold]
    held_ms = (ts[1] - ts[0]) * 1000
    ideal = 2 + int((held_ms - REPEAT_DELAY_MS) * REPEAT_RATE / 1000)
    nominal = 2 + int((held_ms + 20 - REPEAT_DELAY_MS) * REPEAT_RATE / 1000)
    lines = t.wait_lines("a", lambda l: False, 0, settle=0.8)
    ok = all(step_fields(x) and step_fields(x)[0] == "height-up" for x in lines)
    n = len(lines)
    expect = []
    h0 = v["height"]
    for _ in range(n):
        ups += 1
        v["height"] = up_steps(ups)
        expect.append(v["height"])
    c(ok and 3 <= n <= nominal, "height-up held %.2f s repeats: %d steps "
      "(on time: %d; want 3..%d)" % (held_ms / 1000, n, ideal, nominal))
    c([step_fields(x)[1] for x in lines] == [g3(x) for x in expect],
      "each repeat is one step of 1.05 from %s: %s" % (
          g3(h0), " ".join(step_fields(x)[1] for x in lines if step_fields(x))))
    later = t.wait_lines("a", lambda l: False, 0, settle=0.6)
    c(later == [], "release stops the repeat (%d lines after)" % len(later))
    t.screen_is("after the hold", v["height"], v["distance"], v["fov"])

    # wider held until past the limit: fov 60 + 10 k up to the largest
    # valid one, then one "refused" line, however many repeats follow.
    t.ctl("press", str(LINE["btn-wider"]), "1.6")
    lines = t.wait_lines("a", lambda l: False, 0, settle=0.8)
    steps = [step_fields(x) for x in lines if step_fields(x)]
    refused = [x for x in lines if x.startswith("reflect: wider refused: ")]
    fovs = [float(s[3]) for s in steps]
    c(len(steps) + len(refused) == len(lines) and
      all(s[0] == "wider" for s in steps), "wider held: only wider steps and "
      "refusals logged (%r)" % lines)
    c(fovs == [60.0 + STEP_FOV * (k + 1) for k in range(len(fovs))] and fovs,
      "wider steps of %d deg: %s" % (STEP_FOV, " ".join(s[3] for s in steps)))
    c(len(refused) == 1 and lines and lines[-1] == refused[0],
      "the refused step is logged once, last: %r" % refused)
    last = fovs[-1] if fovs else v["fov"]
    ok_last, _ = lake.valid(v["height"], v["distance"], last)
    ok_next, why = lake.valid(v["height"], v["distance"], last + STEP_FOV)
    c(ok_last and not ok_next, "fov %g is the largest valid one on the host "
      "too (%g: %s)" % (last, last + STEP_FOV, why))
    v["fov"] = last
    t.screen_is("fov at its limit", v["height"], v["distance"], v["fov"])

    # reset: back to the start-up viewpoint, once however long it is held.
    t.ctl("press", str(LINE["btn-reset"]), "1.0")
    v = dict(BASE)
    lines = t.wait_lines("a", lambda l: len(l) >= 1, 5, settle=0.4)
    c(lines == ["reflect: reset: height 1.6 m, distance 30 m, fov 60 deg"],
      "reset held 1 s: one step back to the scene's viewpoint (%r)" % lines)
    t.screen_is("reset", v["height"], v["distance"], v["fov"])

    # pause toggles and does not repeat.
    t.ctl("press", str(LINE["btn-pause"]), "0.9")
    time.sleep(0.3)             # released for longer than the debounce
    t.ctl("press", str(LINE["btn-pause"]), "0.2")
    lines = t.wait_lines("a", lambda l: len(l) >= 2, 5, settle=0.4)
    c(lines == ["reflect: paused", "reflect: resumed"],
      "pause held 0.9 s then pressed again: paused, resumed (%r)" % lines)

    # ---- B: an offline render beside it never touches the GPIO lines ----
    # (a busy line is the kernel hog's case below; a second reflect on
    # the same screen is refused by the display's lock before buttons)
    b_args = ["--image", "/data/sky.png", "--out", "/tmp/b.png", "--gpio-chip",
              "reflect-buttons", "--button", "reset=btn-reset"] + COMMON
    t.ctl("start", "b", *b_args)
    rc = t.rc("b")
    msg = t.log("b")
    made = t.g.run("test -s /tmp/b.png", timeout=10) == 0
    c(rc == "0" and made and msg == [],
      "--image with a held line's button: rendered, GPIO untouched, exit %s "
      "(%r)" % (rc, msg))
    c(t.ctl("alive", "a") == 0, "... and the first reflect keeps running")

    # ---- the chip goes away under the running reflect -------------------
    t.g.run("echo 0 > /sys/kernel/config/gpio-sim/buttons/live", timeout=10)
    lines = t.wait_lines("a", lambda l: len(l) >= 1, 5, settle=1.0)
    c(len(lines) == 1 and re.fullmatch(r"reflect: buttons lost \(.*\): "
                                       r"carrying on without them", lines[0]),
      "chip removed while running: logged once (%r)" % lines)
    c(t.ctl("alive", "a") == 0, "... and reflect keeps running")
    t.screen_is("buttons lost", v["height"], v["distance"], v["fov"])
    rc = t.rc("a", "stop")
    c(rc == "0", "SIGTERM: reflect exits 0 (%s)" % rc)

    # ---- a line the kernel holds (a hog named kiosk-led) ----------------
    d_args = COMMON + DEVICE + ["--gpio-chip", "reflect-hogged",
                                "--button", "pause=btn-hogged"]
    t.ctl("start", "d", *d_args)
    rc = t.rc("d")
    msg = t.log("d")
    c(rc == "1" and any("busy, held by 'kiosk-led'" in m for m in msg),
      "line held by the kernel: exit %s, %r" % (rc, msg))
    t.ctl("start", "d2", *(d_args + ["--buttons-optional"]))
    t.screen_is("kernel-held line, --buttons-optional", v["height"],
                v["distance"], v["fov"], timeout=30)
    msg = t.log("d2")
    c(t.ctl("alive", "d2") == 0 and len(msg) == 1 and
      "busy, held by 'kiosk-led'" in msg[0] and
      msg[0].endswith("; carrying on without them"),
      "... with --buttons-optional: a warning and the lake runs (%r)" % msg)
    rc = t.rc("d2", "stop")
    c(rc == "0", "SIGTERM: exit 0 (%s)" % rc)

    # The kernel's side: removing a chip with requested lines makes 6.1's
    # gpio-sim warn in remove_proc_entry (gpio_sim_dispose_mappings), once
    # per held line; anything else is a failure.
    lines = t.output("dmesg", "sh /bin/ctl out dmesg dmesg")
    bad = [x for x in lines if re.search(r"BUG:|Oops|WARNING:|general "
                                         r"protection", x)]
    known = [x for x in bad if "remove_proc_entry" in x]
    c(len(bad) == len(known) and (not known or any(
        "gpio_sim_dispose_mappings" in x for x in lines)),
      "no kernel warnings but gpio-sim's teardown ones (%d known: %r)"
      % (len(known), [x for x in bad if x not in known]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reflect", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--modules", required=True, help="irq_sim.ko, gpio-sim.ko")
    ap.add_argument("--sky", required=True)
    ap.add_argument("--kver")
    ap.add_argument("--fb", default="vesa32")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    t0 = time.monotonic()
    w, h = 800, 600             # vesa32 (run.py FRAMEBUFFERS)

    # The sky at the top-left of a black screen: what --paint leaves on the
    # device, as an --image for the host's renders.
    sw, sh, rows = pngcheck.decode(a.sky)
    black = bytes(3 * w)
    screen = [(r[:3 * w] + black)[:3 * w] for r in rows[:h]]
    screen += [black] * (h - len(screen))
    sky = os.path.join(a.out, "sky-screen.png")
    write_png(sky, w, h, screen)

    initramfs = os.path.join(a.out, "initramfs.cpio.gz")
    cmd = [sys.executable, os.path.join(BOARD, "mkinitramfs.py"), "-o",
           initramfs, "--fb", a.fb.split(":")[0], "--script",
           os.path.join(HERE, "guest.sh"),
           "--file", a.reflect + ":/bin/reflect",
           "--file", os.path.join(HERE, "ctl.sh") + ":/bin/ctl",
           "--file", sky + ":/data/sky.png",
           "--ko", os.path.join(a.modules, "irq_sim.ko"),
           "--ko", os.path.join(a.modules, "gpio-sim.ko")]
    if a.kver:
        cmd += ["--kver", a.kver]
    subprocess.run(cmd, check=True)

    c = Check()
    lake = Lake(a.reflect, sky, a.out)
    # The first expected screen while QEMU boots is not worth a thread.
    lake.pixels(BASE["height"], BASE["distance"], BASE["fov"])
    try:
        with run.Guest(a.fb, initramfs, a.out, timeout=240, kver=a.kver,
                       verbose=a.verbose) as g:
            g.boot()
            c(True, "booted, irq_sim and gpio-sim loaded")
            scenario(Test(g, lake, c, w, h), c)
            g.end_serving()
            status = g.finish()
            c(status == 0, "guest script exit status %d" % status)
    except (run.BoardError, OSError, subprocess.SubprocessError) as e:
        print("gpio test: board failure: %s (console: %s/serial.log)"
              % (e, a.out), file=sys.stderr)
        return 125
    print("gpio test: %d failed, %.0f s in all" % (len(c.failed),
                                                   time.monotonic() - t0))
    for f in c.failed:
        print("gpio test: FAILED: %s" % f, file=sys.stderr)
    return 1 if c.failed else 0


if __name__ == "__main__":
    sys.exit(main())
