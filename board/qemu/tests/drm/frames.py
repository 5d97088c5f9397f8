#!/usr/bin/python3
"""Checks the frames drmprobe captured in the guest (python3 stdlib only).

    frames.py [--text WxH] SERIAL.LOG SKY.hash REF.hash FRAMES [TAG]

SERIAL.LOG holds the guest's "drm-test: TAG: frame I vblank S fb F hash
H" lines (TAG: one run's captures, "cap" unless given); SKY.hash the hash of the sky (framehash; one a line when several pictures count
as the sky: the console's and the one --paint puts there), REF.hash those of reflect
--image's frames 0, 1, ... for the same --fps.  Every captured frame must
be the sky (the console, or reflect's first buffer before any frame) or
exactly one of the reference frames (so no capture mixes two frames), the
reference frames in increasing order (each shown once, never an older one
after a newer), at least FRAMES / 3 of them seen (the capture competes
with reflect for the one emulated CPU and misses some); on stdout the figures:
frames seen, vblanks between consecutive flips.  Exit 0 when all hold.

With --text WxH, the last capture (the console's framebuffer shown again)
may also be the text console, empty and so black over W x H: leaving
graphics mode (KD_TEXT) makes the kernel's fbdev emulation show its
framebuffer at once, even to a DRM master, and the text console redraw
it, before reflect can put the sky back over it; the guest's byte
comparison after the run checks that it did.
"""

import re
import sys


def hashes(path):
    with open(path) as f:
        return [line.split()[0] for line in f if line.strip()]


def black_hash(w, h):
    """drmprobe's hash_rgb of a black w x h screen: FNV-1a over zero words."""
    hash_ = 0xcbf29ce484222325
    for _ in range(w * h):
        hash_ = (hash_ * 0x100000001b3) & 0xffffffffffffffff
    return "%016x" % hash_


def main(argv):
    text = None
    if len(argv) > 2 and argv[1] == "--text":
        w, h = (int(v) for v in argv[2].split("x"))
        text = black_hash(w, h)
        argv = argv[:1] + argv[3:]
    if len(argv) not in (5, 6):
        print(__doc__, file=sys.stderr)
        return 2
    log, sky, refs, frames = argv[1], set(hashes(argv[2])), hashes(argv[3]), int(argv[4])
    tag = argv[5] if len(argv) == 6 else "cap"
    index = {}
    for k, c in enumerate(refs):
        index.setdefault(c, k)
    cap = []
    with open(log, errors="replace") as f:
        for line in f:
            m = re.search(r"drm-test: %s: frame (\d+) vblank (\d+) fb (\d+) "
                          r"hash ([0-9a-f]{16})" % re.escape(tag), line)
            if m:
                cap.append((int(m.group(2)), int(m.group(3)), m.group(4)))
    bad = []
    seen = []  # (vblank, reference index)
    for k, (vb, fb, c) in enumerate(cap):
        if c in sky or (c == text and k == len(cap) - 1 and fb == cap[0][1]):
            continue
        if c not in index:
            bad.append("fb %d at vblank %d (hash %s) is neither the sky nor a "
                       "frame of reflect --image" % (fb, vb, c))
            continue
        if seen and index[c] <= seen[-1][1]:
            bad.append("frame %d shown at vblank %d after frame %d"
                       % (index[c], vb, seen[-1][1]))
        seen.append((vb, index[c]))
    if len(seen) < frames // 3:
        bad.append("only %d of %d frames seen" % (len(seen), frames))
    gaps = {}
    for (v0, _), (v1, _) in zip(seen, seen[1:]):
        gaps[v1 - v0] = gaps.get(v1 - v0, 0) + 1
    print("frames: %s: %d captured, %d of reflect's (reference frames %s), "
          "vblanks between them: %s" % (
              tag, len(cap), len(seen),
              "%d..%d" % (seen[0][1], seen[-1][1]) if seen else "none",
              ", ".join("%d x%d" % (g, n) for g, n in sorted(gaps.items()))))
    for b in bad[:10]:
        print("frames: %s: FAIL: %s" % (tag, b))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
