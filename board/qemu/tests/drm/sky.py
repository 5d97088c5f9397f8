#!/usr/bin/python3
"""The sky for a DRM test screen (python3 stdlib only).

    sky.py IN.png WxH ROWS OUT.png [R,G,B]

OUT is W x H: the sky of IN (its rows down to the last that is not all
black) stretched over the top H - ROWS rows (nearest pixel), black below, so that there are only ROWS rows of water: a frame an
emulated CPU renders within a vblank, on a mode the driver has.  With
R,G,B (bits a channel, e.g. 5,6,5) every channel is rounded to that many
bits and widened back, so that the sky is the same whether a device cuts
it to its bits (fbprobe show) or reflect rounds it (--format rgb565).
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "fbdev"))
import fbcompare  # noqa: E402


def main(argv):
    if len(argv) not in (5, 6):
        print(__doc__, file=sys.stderr)
        return 2
    iw, ih, pix = fbcompare.read_png(argv[1])
    w, h = (int(v) for v in argv[2].split("x"))
    sh = h - int(argv[3])
    row = iw * 3
    used = max(y for y in range(ih) if any(pix[y * row:(y + 1) * row])) + 1
    out = bytearray(w * h * 3)
    for y in range(sh):
        sy = y * used // sh
        for x in range(w):
            s = (sy * iw + x * iw // w) * 3
            out[(y * w + x) * 3:(y * w + x) * 3 + 3] = pix[s:s + 3]
    if len(argv) == 6:
        out = fbcompare.cut(bytes(out), [int(b) for b in argv[5].split(",")])
    fbcompare.write_png(argv[4], w, h, bytes(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
