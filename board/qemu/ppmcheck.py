#!/usr/bin/python3
"""Pixel-exact checks of the qemu board's screendumps (P6 PPM, 8 bits).

    ppmcheck.py pattern FILE.ppm WxH R,G,B xy|inv
        FILE shows fbprobe's pattern on a W x H screen whose channels have
        R, G, B bits (8,8,8 for XRGB8888, 5,6,5 for RGB565)
    ppmcheck.py same A.ppm B.ppm
        A and B are identical images
    ppmcheck.py sample OUT.ppm WxH
        writes a test image (smooth ramps plus a fine checkerboard)
    ppmcheck.py shown DUMP.ppm BASE.ppm IMAGE.ppm R,G,B
        DUMP is the screen BASE after "fbprobe show IMAGE": IMAGE clipped at
        the top-left corner, each channel cut to R, G, B bits then widened

The pattern is defined on native channel values exactly as in fbprobe.c
(pattern_channel).  A screendump widens each native channel to 8 bits: QEMU
converts the guest surface to 24-bit RGB with pixman, which fills the low
bits by repeating the value's top bits (5 bits abcde -> abcdeabc, 6 bits
abcdef -> abcdefab); widen() is that rule.  Exit 0 on a match, 1 with the
first mismatches listed otherwise, 2 on bad usage or an unreadable file.
"""

import sys


def read_ppm(path):
    with open(path, "rb") as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    if fields[0] != b"P6" or fields[3] != b"255":
        raise ValueError("%s: not an 8-bit P6 PPM" % path)
    w, h = int(fields[1]), int(fields[2])
    pix = data[pos + 1:]
    if len(pix) != w * h * 3:
        raise ValueError("%s: %d bytes of pixels, expected %d"
                         % (path, len(pix), w * h * 3))
    return w, h, pix


def widen(v, n):
    """An n-bit channel value as the screendump shows it (8 bits)."""
    if n >= 8:
        return v >> (n - 8)
    out, shift = 0, 8
    while shift > 0:
        shift -= n
        out |= v << shift if shift >= 0 else v >> -shift
    return out & 0xff


def pattern_rgb(pat, x, y, lens):
    lr, lg, lb = lens
    r = x & ((1 << lr) - 1)
    g = y & ((1 << lg) - 1)
    b = ((x >> lr) * 5 + (y >> lg) * 11 + (x ^ y)) & ((1 << lb) - 1)
    if pat == "inv":
        r, g, b = (~r & ((1 << lr) - 1), ~g & ((1 << lg) - 1),
                   ~b & ((1 << lb) - 1))
    return r, g, b


def expected_image(pat, w, h, lens):
    tables = [[widen(v, n) for v in range(1 << n)] for n in lens]
    out = bytearray(w * h * 3)
    i = 0
    for y in range(h):
        for x in range(w):
            r, g, b = pattern_rgb(pat, x, y, lens)
            out[i] = tables[0][r]
            out[i + 1] = tables[1][g]
            out[i + 2] = tables[2][b]
            i += 3
    return bytes(out)


def report(name, w, have, want, limit=5):
    if have == want:
        return 0
    bad = [i // 3 for i in range(0, len(want), 3)
           if have[i:i + 3] != want[i:i + 3]]
    print("%s: %d of %d pixels differ" % (name, len(bad), len(want) // 3))
    for p in bad[:limit]:
        print("  at %d,%d: %s, expected %s" % (
            p % w, p // w, tuple(have[p * 3:p * 3 + 3]),
            tuple(want[p * 3:p * 3 + 3])))
    return 1


def sample_image(w, h):
    out = bytearray()
    for y in range(h):
        for x in range(w):
            c = 255 if (x ^ y) & 1 else 0
            out += bytes(((x * 255) // max(w - 1, 1), (y * 255) // max(h - 1, 1),
                          c ^ ((x + y) & 0xff)))
    return bytes(out)


def write_ppm(path, w, h, pix):
    with open(path, "wb") as f:
        f.write(b"P6\n# ppmcheck sample\n%d %d\n255\n" % (w, h) + pix)


def shown_image(base, bw, bh, img, iw, ih, lens):
    """BASE with IMAGE over its top-left corner as fbprobe show puts it."""
    tables = [[widen(v >> (8 - n), n) for v in range(256)] for n in lens]
    out = bytearray(base)
    for y in range(min(bh, ih)):
        for x in range(min(bw, iw)):
            i, j = (y * bw + x) * 3, (y * iw + x) * 3
            for c in range(3):
                out[i + c] = tables[c][img[j + c]]
    return bytes(out)


def main(argv):
    try:
        if len(argv) == 4 and argv[1] == "sample":
            w, h = (int(v) for v in argv[3].split("x"))
            write_ppm(argv[2], w, h, sample_image(w, h))
            return 0
        if len(argv) == 6 and argv[1] == "shown":
            dw, dh, dump = read_ppm(argv[2])
            bw, bh, base = read_ppm(argv[3])
            iw, ih, img = read_ppm(argv[4])
            lens = tuple(int(v) for v in argv[5].split(","))
            if (dw, dh) != (bw, bh):
                print("%s is %dx%d, %s is %dx%d"
                      % (argv[2], dw, dh, argv[3], bw, bh))
                return 1
            return report(argv[2], dw, dump,
                          shown_image(base, bw, bh, img, iw, ih, lens))
        if len(argv) == 6 and argv[1] == "pattern":
            _, _, path, size, rgb, pat = argv
            w, h = (int(v) for v in size.split("x"))
            lens = tuple(int(v) for v in rgb.split(","))
            if pat not in ("xy", "inv") or len(lens) != 3:
                raise ValueError("bad pattern arguments")
            pw, ph, pix = read_ppm(path)
            if (pw, ph) != (w, h):
                print("%s: %dx%d, expected %dx%d" % (path, pw, ph, w, h))
                return 1
            return report(path, w, pix, expected_image(pat, w, h, lens))
        if len(argv) == 4 and argv[1] == "same":
            aw, ah, a = read_ppm(argv[2])
            bw, bh, b = read_ppm(argv[3])
            if (aw, ah) != (bw, bh):
                print("%s is %dx%d, %s is %dx%d"
                      % (argv[2], aw, ah, argv[3], bw, bh))
                return 1
            return report(argv[3] + " vs " + argv[2], aw, b, a)
    except (OSError, ValueError) as e:
        print("ppmcheck.py: %s" % e, file=sys.stderr)
        return 2
    print(__doc__.split("\n\n")[1], file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
