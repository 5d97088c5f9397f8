#!/usr/bin/env python3
"""mkseeds.py - writes the generated seeds of tests/fuzz/corpus.

  python3 tests/fuzz/mkseeds.py [CORPUS_DIR]

png/: small PNGs of every colour type and bit depth, plain and Adam7, with
each row filter, and a few broken ones (bad CRC, truncated, zero width,
a huge declared size, a palette index past the palette, skipped chunks);
render/: inputs of tests/fuzz/fuzz_render.c for a few typical scenes.
Stdlib only, deterministic: the same files every run.
"""
import os
import struct
import sys
import zlib

SIG = b"\x89PNG\r\n\x1a\n"
CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}
ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4),
         (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]


def chunk(kind, data, crc=None):
    if crc is None:
        crc = zlib.crc32(kind + data)
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def sample(x, y, c, depth):
    return (x * 37 + y * 91 + c * 53 + x * y) % (1 << depth)


def pack_row(samples, depth):
    if depth == 8:
        return bytes(samples)
    if depth == 16:
        return b"".join(struct.pack(">H", s) for s in samples)
    out, acc, n = bytearray(), 0, 0
    for s in samples:
        acc = acc << depth | s
        n += depth
        if n == 8:
            out.append(acc)
            acc, n = 0, 0
    if n:
        out.append(acc << (8 - n))
    return bytes(out)


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def filter_row(kind, row, prev, bpp):
    out = bytearray([kind])
    for i, x in enumerate(row):
        a = row[i - bpp] if i >= bpp else 0
        b = prev[i] if prev else 0
        c = prev[i - bpp] if prev and i >= bpp else 0
        pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][kind]
        out.append((x - pred) & 0xff)
    return bytes(out)


def image_data(w, h, ctype, depth, xs, ys, first_filter):
    bpp = max(1, CHANNELS[ctype] * depth // 8)
    raw, prev = b"", None
    for n, y in enumerate(ys):
        samples = [sample(x, y, c, depth) for x in xs
                   for c in range(CHANNELS[ctype])]
        row = pack_row(samples, depth)
        raw += filter_row((first_filter + n) % 5, row, prev, bpp)
        prev = row
    return raw


def png(w, h, ctype, depth, interlace=0, palette=0, trns=False, extra=b"",
        idat_split=0):
    raw = b""
    if interlace:
        for k, (x0, y0, dx, dy) in enumerate(ADAM7):
            xs, ys = list(range(x0, w, dx)), list(range(y0, h, dy))
            if xs and ys:
                raw += image_data(w, h, ctype, depth, xs, ys, k)
    else:
        raw = image_data(w, h, ctype, depth, range(w), range(h), 0)
    z = zlib.compress(raw, 9)
    out = SIG + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, ctype,
                                           0, 0, interlace)) + extra
    if palette:
        out += chunk(b"PLTE", bytes((i * 7 + c * 80) & 0xff
                                    for i in range(palette) for c in range(3)))
    if trns:
        if ctype == 3:
            out += chunk(b"tRNS", bytes(range(0, 256, 256 // palette))[:palette])
        elif ctype == 0:
            out += chunk(b"tRNS", struct.pack(">H", 1))
        else:
            out += chunk(b"tRNS", struct.pack(">HHH", 1, 2, 3))
    if idat_split:
        for i in range(0, len(z), idat_split):
            out += chunk(b"IDAT", z[i:i + idat_split])
    else:
        out += chunk(b"IDAT", z)
    return out + chunk(b"IEND", b"")


def png_seeds():
    s = {}
    for d in (1, 2, 4, 8, 16):
        s["grey%d.png" % d] = png(9, 7, 0, d)
    s["grey16-adam7.png"] = png(11, 9, 0, 16, interlace=1)
    s["grey2-adam7.png"] = png(13, 10, 0, 2, interlace=1)
    s["grey8-trns.png"] = png(5, 4, 0, 8, trns=True)
    for d in (8, 16):
        s["rgb%d.png" % d] = png(8, 6, 2, d)
        s["greya%d.png" % d] = png(6, 5, 4, d)
        s["rgba%d.png" % d] = png(7, 6, 6, d)
    s["rgb8-adam7.png"] = png(17, 11, 2, 8, interlace=1)
    s["rgba16-adam7.png"] = png(9, 9, 6, 16, interlace=1)
    s["rgb8-trns.png"] = png(4, 4, 2, 8, trns=True)
    for d in (1, 2, 4, 8):
        s["pal%d.png" % d] = png(10, 6, 3, d, palette=1 << d)
    s["pal4-trns-adam7.png"] = png(12, 12, 3, 4, interlace=1, palette=16,
                                   trns=True)
    s["pal8-short.png"] = png(8, 8, 3, 8, palette=5)  # indices past PLTE
    s["rgb8-1x1.png"] = png(1, 1, 2, 8)
    s["rgb8-adam7-1x1.png"] = png(1, 1, 2, 8, interlace=1)
    s["rgb8-split.png"] = png(16, 8, 2, 8, idat_split=7)
    s["rgb8-ancillary.png"] = png(
        6, 6, 2, 8,
        extra=chunk(b"gAMA", struct.pack(">I", 45455)) +
        chunk(b"tEXt", b"Comment\0seed") +
        chunk(b"iCCP", b"p\0\0" + zlib.compress(b"x" * 64)) +
        chunk(b"zzZz", b"unknown safe-to-copy chunk"))
    good = png(8, 6, 2, 8)
    s["bad-crc.png"] = good[:29] + b"\0\0\0\0" + good[33:]
    s["bad-truncated.png"] = good[:-20]
    s["bad-no-iend.png"] = good[:-12]
    s["bad-signature.png"] = b"\x89PNG\r\n\x1a\x0a"[:7] + b"x" + good[8:]
    s["bad-zlib.png"] = good[:45] + bytes(b ^ 0x55 for b in good[45:60]) + \
        good[60:]
    s["bad-zero-width.png"] = SIG + chunk(
        b"IHDR", struct.pack(">IIBBBBB", 0, 4, 8, 2, 0, 0, 0)) + \
        chunk(b"IEND", b"")
    s["bad-huge.png"] = SIG + chunk(
        b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 6, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")
    s["bad-depth.png"] = SIG + chunk(
        b"IHDR", struct.pack(">IIBBBBB", 4, 4, 3, 2, 0, 0, 0)) + \
        chunk(b"IEND", b"")
    s["bad-text-length.png"] = good[:33] + struct.pack(">I", 0x7ffffff0) + \
        b"tEXt" + b"abc"
    return s


def render_seeds():
    # W-2, S-2, layout (format | pad << 2), time (2), time scale (2),
    # fov (2), height (2), distance (2), projection, shore mode, shore (2)
    # [, sky distance (2)], waves, 6 bytes a wave, colour mode, RGB [, R]
    def wave(a, l, d, p):
        return struct.pack(">HHBB", a, l, d, p)
    calm = wave(40000, 35000, 58, 0) + wave(35000, 30000, 84, 28)
    return {
        "default-64x48.bin": bytes([62, 46, 0]) + struct.pack(
            ">HHHHH", 4, 20000, 23000, 20971, 29360) +
        bytes([0, 0, 0, 0, 2]) + calm + bytes([0, 0, 0, 0]),
        "sphere-565-fresnel.bin": bytes([40, 30, 1 | 11 << 2]) + struct.pack(
            ">HHHHH", 901, 30000, 40000, 25000, 40000) +
        bytes([1, 1, 0, 20, 1]) + calm[:6] + bytes([1, 0x14, 0x34, 0x3c]),
        "sky-distance-888-const.bin": bytes([20, 14, 2 | 3 << 2]) +
        struct.pack(">HHHHH", 77, 9000, 30000, 26000, 42000) +
        bytes([0, 2, 0, 0]) + struct.pack(">H", 30000) + bytes([3]) +
        calm + calm[:6] + bytes([2, 0x10, 0x30, 0x3a, 128]),
        "tiny-2x2.bin": bytes([0, 0, 3, 0, 0]),
        "auto-shore.bin": bytes([9, 9, 0]) + struct.pack(
            ">HHHHH", 0, 0, 65535, 20971, 29360) + bytes([0, 3, 0, 7, 4]) +
        calm + calm,
    }


def main():
    top = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "corpus")
    for sub, seeds in (("png", png_seeds()), ("render", render_seeds())):
        os.makedirs(os.path.join(top, sub), exist_ok=True)
        for name, data in sorted(seeds.items()):
            with open(os.path.join(top, sub, name), "wb") as f:
                f.write(data)


if __name__ == "__main__":
    main()
