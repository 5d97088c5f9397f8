#!/usr/bin/python3
"""Image checks for the fbdev board tests (python3 stdlib only).

    fbcompare.py mirror IN.png OUT.png
        OUT is IN mirrored left to right (a second sky of the same
        layout, for the --follow-sky step)
    fbcompare.py paint IN.png WxH OUT.png
        OUT is IN fitted to a W x H screen as reflect --paint puts it on
        a device of that size (--fit cover, the default: src/pixels/fit.h,
        the same integer arithmetic, redone here apart from the C)
    fbcompare.py same A B [--bits R,G,B] [--max-diff N]
        A and B (PNG or P6 PPM, 8 bits a channel) have the same size and
        pixels; with --bits, B is first cut to R, G, B bits a channel
        (rounded to nearest, as canvas_pack does) and widened back by bit
        replication (as canvas_unpack and QEMU's screendump do); with
        --max-diff, up to N pixels may differ (for reporting only)
    fbcompare.py differ A B
        A and B differ in at least one pixel
    fbcompare.py frames DIR LABEL EXPECTED_DIR N
        every frame of a bounded run was on the screen, in order, whole:
        DIR/LABEL-I.ppm (I < N - 1, dumped between frames I and I + 1)
        is EXPECTED_DIR/frame-0000I.png and DIR/LABEL-kept.ppm (the last
        frame, kept at exit) is frame N - 1; the expected frames must
        differ from one another, else the check would prove nothing.
        Prints which frame each dump shows
    fbcompare.py png IN.ppm OUT.png
        a screendump as PNG, to look at
    fbcompare.py ppm IN.png OUT.ppm
        a PNG as P6 PPM (decoded once: comparing PPMs is fast)

The PNG reader takes 8-bit grey, RGB and RGBA, not interlaced (what
tools/mksky.py and reflect write); it is written apart from the program's
libpng path so that a bug there cannot hide itself.  Exit 0 when the check
holds, 1 with the first differences listed, 2 on bad usage or input.
"""

import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", ".."))
import ppmcheck  # noqa: E402

SIG = b"\x89PNG\r\n\x1a\n"


class Bad(Exception):
    pass


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != SIG:
        raise Bad("%s: not a PNG" % path)
    pos, idat, hdr = 8, [], None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
        pos += 12 + n
    if hdr is None:
        raise Bad("%s: no IHDR" % path)
    w, h, depth, ctype, _c, _f, interlace = hdr
    chans = {0: 1, 2: 3, 6: 4}.get(ctype)
    if depth != 8 or chans is None or interlace:
        raise Bad("%s: only 8-bit grey/RGB/RGBA, not interlaced" % path)
    raw = zlib.decompress(b"".join(idat))
    stride = w * chans
    out = bytearray(w * h * 3)
    prev = bytearray(stride)
    for y in range(h):
        line = raw[y * (stride + 1):(y + 1) * (stride + 1)]
        ft, cur = line[0], bytearray(line[1:])
        for i in range(stride):
            a = cur[i - chans] if i >= chans else 0
            b = prev[i]
            c = prev[i - chans] if i >= chans else 0
            if ft == 1:
                cur[i] = (cur[i] + a) & 255
            elif ft == 2:
                cur[i] = (cur[i] + b) & 255
            elif ft == 3:
                cur[i] = (cur[i] + (a + b) // 2) & 255
            elif ft == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else b if pb <= pc else c
                cur[i] = (cur[i] + pr) & 255
            elif ft != 0:
                raise Bad("%s: bad filter %d" % (path, ft))
        for x in range(w):
            px = cur[x * chans:x * chans + chans]
            rgb = (px[0], px[0], px[0]) if chans == 1 else px[:3]
            # Alpha composited on black, as image_load_png does.
            if chans == 4:
                al = px[3]
                rgb = [(v * al + 127) // 255 for v in rgb]
            out[(y * w + x) * 3:(y * w + x) * 3 + 3] = bytes(rgb)
        prev = cur
    return w, h, bytes(out)


def read_ppm(path):
    # the board's own PPM reader (board/qemu/ppmcheck.py)
    try:
        return ppmcheck.read_ppm(path)
    except ValueError as e:
        raise Bad(str(e))


def read_any(path):
    with open(path, "rb") as f:
        head = f.read(8)
    return read_png(path) if head == SIG else read_ppm(path)


def write_png(path, w, h, rgb):
    raw = b"".join(b"\0" + rgb[y * w * 3:(y + 1) * w * 3] for y in range(h))

    def chunk(kind, body):
        c = struct.pack(">I", len(body)) + kind + body
        return c + struct.pack(">I", zlib.crc32(kind + body) & 0xffffffff)

    with open(path, "wb") as f:
        f.write(SIG + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0,
                                                 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def narrow(v, n):
    return v if n >= 8 else (v * ((1 << n) - 1) + 127) // 255


def widen(v, n):
    if n >= 8:
        return v
    out, shift = 0, 8 - n
    while shift > 0:
        out |= v << shift
        shift -= n
    return (out | v >> -shift) & 0xff


def cut(pix, bits):
    tables = [bytes(widen(narrow(v, n), n) for v in range(256)) for n in bits]
    out = bytearray(pix)
    for c in range(3):
        out[c::3] = out[c::3].translate(tables[c])
    return bytes(out)


FIT_SHIFT = 14
FIT_ONE = 1 << FIT_SHIFT


def muldiv(a, b, c):
    return (2 * a * b + c) // (2 * c)


def cover_rect(pw, ph, sw, sh):
    """Where --fit cover puts a pw x ph picture on an sw x sh screen."""
    if sw * ph >= sh * pw:
        w, h = sw, muldiv(ph, sw, pw)
    else:
        w, h = muldiv(pw, sh, ph), sh
    w, h = max(w, 1), max(h, 1)
    # C's division truncates toward zero
    return int((sw - w) / 2), int((sh - h) / 2), w, h


def axis_taps(length, n, m, off):
    """For each screen position, [(source index, weight)]: area weights
    when n source pixels shrink to m, linear ones when they grow, a copy
    when n == m; [] outside the picture."""
    taps = []
    for i in range(length):
        j = i - off
        if j < 0 or j >= m:
            taps.append([])
        elif m == n:
            taps.append([(j, FIT_ONE)])
        elif m < n:
            lo, hi = j * n, (j + 1) * n
            first, last = lo // m, (hi - 1) // m
            t = []
            for k in range(first, last + 1):
                ov = min(hi, (k + 1) * m) - max(lo, k * m)
                t.append([k, muldiv(ov, FIT_ONE, n)])
            big = 0
            for q in range(len(t)):
                if t[q][1] > t[big][1]:
                    big = q
            t[big][1] += FIT_ONE - sum(w for _, w in t)
            taps.append([tuple(x) for x in t])
        else:
            num, den = (2 * j + 1) * n - m, 2 * m
            k = num // den
            if k < 0 or k >= n - 1:
                taps.append([(0 if k < 0 else n - 1, FIT_ONE)])
            else:
                w1 = muldiv(num - k * den, FIT_ONE, den)
                taps.append([(k, FIT_ONE - w1), (k + 1, w1)])
    return taps


def cmd_paint(src, size, dst):
    w, h = (int(v) for v in size.split("x"))
    sw, sh, pix = read_png(src)
    x0, y0, fw, fh = cover_rect(sw, sh, w, h)
    tx = axis_taps(w, sw, fw, x0)
    ty = axis_taps(h, sh, fh, y0)
    half, shift = 1 << (2 * FIT_SHIFT - 1), 2 * FIT_SHIFT
    out = bytearray(w * h * 3)
    for y in range(h):
        if not ty[y]:
            continue
        acc = [0] * (sw * 3)
        for k, wt in ty[y]:
            row = pix[k * sw * 3:(k + 1) * sw * 3]
            acc = [a + v * wt for a, v in zip(acc, row)]
        line = bytearray(w * 3)
        for x in range(w):
            if tx[x]:
                for c in range(3):
                    line[3 * x + c] = (sum(acc[3 * k + c] * wt
                                           for k, wt in tx[x]) + half) >> shift
        out[y * w * 3:(y + 1) * w * 3] = line
    write_png(dst, w, h, bytes(out))
    return 0


def cmd_mirror(src, dst):
    w, h, pix = read_png(src)
    out = bytearray(len(pix))
    for y in range(h):
        for x in range(w):
            s, d = (y * w + x) * 3, (y * w + w - 1 - x) * 3
            out[d:d + 3] = pix[s:s + 3]
    write_png(dst, w, h, bytes(out))
    return 0


def differences(a, b, w, limit=8):
    diffs = []
    for i in range(0, len(a), 3):
        if a[i:i + 3] != b[i:i + 3]:
            diffs.append(i // 3)
    lines = []
    for p in diffs[:limit]:
        x, y = p % w, p // w
        lines.append("  (%d, %d): %s vs %s" % (x, y, a[p * 3:p * 3 + 3].hex(),
                                               b[p * 3:p * 3 + 3].hex()))
    return diffs, lines


def cmd_same(pa, pb, bits=None, max_diff=0):
    wa, ha, a = read_any(pa)
    wb, hb, b = read_any(pb)
    if (wa, ha) != (wb, hb):
        print("fbcompare: %s is %dx%d, %s is %dx%d" % (pa, wa, ha, pb, wb, hb))
        return 1
    if bits:
        b = cut(b, bits)
    if a == b:
        return 0
    diffs, lines = differences(a, b, wa)
    rows = sorted({p // wa for p in diffs})
    print("fbcompare: %s and %s differ in %d pixels (rows %d..%d):"
          % (pa, pb, len(diffs), rows[0], rows[-1]))
    print("\n".join(lines))
    return 0 if len(diffs) <= max_diff else 1


def cmd_differ(pa, pb):
    wa, ha, a = read_any(pa)
    wb, hb, b = read_any(pb)
    if (wa, ha) == (wb, hb) and a == b:
        print("fbcompare: %s and %s are the same image" % (pa, pb))
        return 1
    return 0


def cmd_frames(d, label, expected_dir, n):
    frames = [read_any(os.path.join(expected_dir, "frame-%05d.png" % k))
              for k in range(n)]
    for k in range(1, n):
        if frames[k] == frames[k - 1]:
            print("fbcompare: expected frames %d and %d are the same image: "
                  "the run shows no motion to check" % (k - 1, k))
            return 1
    names = ["%s-%d.ppm" % (label, k) for k in range(n - 1)]
    names.append("%s-kept.ppm" % label)
    shown, bad = [], []
    for k, name in enumerate(names):
        path = os.path.join(d, name)
        if not os.path.exists(path):
            shown.append("-")
            bad.append("%s: missing" % name)
            continue
        dump = read_any(path)
        match = [j for j, f in enumerate(frames) if f == dump]
        shown.append(str(match[0]) if match else "?")
        if match == [k]:
            continue
        if match:
            bad.append("%s shows frame %d, not frame %d" % (name, match[0], k))
        elif dump[:2] != frames[k][:2]:
            bad.append("%s is %dx%d, the frames %dx%d" % (
                name, dump[0], dump[1], frames[k][0], frames[k][1]))
        else:
            diffs, _ = differences(dump[2], frames[k][2], dump[0])
            bad.append("%s is no frame of the run (%d pixels differ from "
                       "frame %d)" % (name, len(diffs), k))
    print("fbcompare: %s: frames on the screen: %s (expected %s)" % (
        label, " ".join(shown), " ".join(str(k) for k in range(n))))
    missing = [str(k) for k in range(n) if str(k) not in shown]
    if missing:
        bad.append("never on the screen: frame %s" % ", ".join(missing))
    for line in bad:
        print("fbcompare: " + line)
    return 1 if bad else 0


def main(argv):
    try:
        if len(argv) == 3 and argv[0] == "mirror":
            return cmd_mirror(*argv[1:])
        if len(argv) == 4 and argv[0] == "paint":
            return cmd_paint(*argv[1:])
        if len(argv) >= 3 and argv[0] == "same":
            bits, max_diff, rest = None, 0, argv[3:]
            while rest:
                if rest[0] == "--bits" and len(rest) >= 2:
                    bits = [int(v) for v in rest[1].split(",")]
                elif rest[0] == "--max-diff" and len(rest) >= 2:
                    max_diff = int(rest[1])
                else:
                    raise Bad("unknown option %s" % rest[0])
                rest = rest[2:]
            return cmd_same(argv[1], argv[2], bits, max_diff)
        if len(argv) == 5 and argv[0] == "frames":
            return cmd_frames(argv[1], argv[2], argv[3], int(argv[4]))
        if len(argv) == 3 and argv[0] == "differ":
            return cmd_differ(argv[1], argv[2])
        if len(argv) == 3 and argv[0] == "ppm":
            w, h, pix = read_any(argv[1])
            with open(argv[2], "wb") as f:
                f.write(b"P6\n%d %d\n255\n" % (w, h) + pix)
            return 0
        if len(argv) == 3 and argv[0] == "png":
            w, h, pix = read_any(argv[1])
            write_png(argv[2], w, h, pix)
            return 0
    except (Bad, OSError, ValueError, zlib.error) as e:
        print("fbcompare: %s" % e, file=sys.stderr)
        return 2
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
