#!/usr/bin/env python3
"""pngcheck.py - the PNG side of tests/cli.sh, Python stdlib only.

A decoder written apart from the program's (which uses libpng), so that a
bug in image.c cannot hide itself: chunk CRCs, zlib, the five row filters.
It reads what the tests need and refuses the rest: 8-bit grey, grey+alpha,
RGB and RGBA, not interlaced.  Pixels are compared as RGB.

  pngcheck.py size FILE                 print WIDTHxHEIGHT
  pngcheck.py sky IN OUT ROWS [565]     OUT is a valid PNG of IN's size
                                        whose rows 0..ROWS-1 equal IN's
                                        (after 5-6-5 rounding if 565), and
                                        whose rows ROWS.. are not all IN's
  pngcheck.py same A B                  A and B have the same pixels
  pngcheck.py zero-width OUT            write a PNG whose IHDR says width 0
                                        (every CRC correct)

Exit status 0 if the check holds, 1 with a one-line reason if not.
"""
import struct
import sys
import zlib

SIGNATURE = b"\x89PNG\r\n\x1a\n"
CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}


class Bad(Exception):
    pass


def chunks(data, name):
    if data[:8] != SIGNATURE:
        raise Bad("%s: no PNG signature" % name)
    pos = 8
    while True:
        if pos + 8 > len(data):
            raise Bad("%s: truncated at byte %d" % (name, pos))
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        crc = data[pos + 8 + length:pos + 12 + length]
        if len(body) != length or len(crc) != 4:
            raise Bad("%s: chunk %r truncated" % (name, kind))
        if struct.unpack(">I", crc)[0] != zlib.crc32(kind + body):
            raise Bad("%s: chunk %r has a bad CRC" % (name, kind))
        yield kind, body
        if kind == b"IEND":
            return
        pos += 12 + length


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def decode(name):
    """(width, height, rows): rows[y] is a bytes of width*3 RGB samples."""
    with open(name, "rb") as f:
        data = f.read()
    ihdr, idat = None, []
    for kind, body in chunks(data, name):
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
    if ihdr is None:
        raise Bad("%s: no IHDR" % name)
    w, h, depth, ctype, _, _, interlace = ihdr
    if depth != 8 or ctype not in CHANNELS or interlace:
        raise Bad("%s: depth %d type %d interlace %d: not what the tests "
                  "read" % (name, depth, ctype, interlace))
    if w < 1 or h < 1:
        raise Bad("%s: %dx%d" % (name, w, h))
    bpp = CHANNELS[ctype]
    stride = w * bpp
    raw = zlib.decompress(b"".join(idat))
    if len(raw) != h * (stride + 1):
        raise Bad("%s: %d bytes of image data, want %d"
                  % (name, len(raw), h * (stride + 1)))
    prev = bytearray(stride)
    rows = []
    for y in range(h):
        ft = raw[y * (stride + 1)]
        cur = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if ft == 1:
            for i in range(bpp, stride):
                cur[i] = (cur[i] + cur[i - bpp]) & 255
        elif ft == 2:
            for i in range(stride):
                cur[i] = (cur[i] + prev[i]) & 255
        elif ft == 3:
            for i in range(stride):
                left = cur[i - bpp] if i >= bpp else 0
                cur[i] = (cur[i] + ((left + prev[i]) >> 1)) & 255
        elif ft == 4:
            for i in range(stride):
                left = cur[i - bpp] if i >= bpp else 0
                up_left = prev[i - bpp] if i >= bpp else 0
                cur[i] = (cur[i] + paeth(left, prev[i], up_left)) & 255
        elif ft != 0:
            raise Bad("%s: row %d has filter type %d" % (name, y, ft))
        prev = cur
        rows.append(bytes(to_rgb(cur, ctype)))
    return w, h, rows


def to_rgb(row, ctype):
    if ctype == 2:
        return row
    out = bytearray()
    step = CHANNELS[ctype]
    for i in range(0, len(row), step):
        if ctype in (0, 4):
            out += bytes((row[i],)) * 3
        else:  # RGBA: the program composites on black, so must we
            a = row[i + 3]
            out += bytes((row[i + k] * a + 127) // 255 for k in range(3))
    return out


def round_565(row):
    """What an RGB565 screen keeps of 8-bit RGB: the nearest 5/6-bit level,
    shown again as 8 bits by replicating the top bits (canvas.h)."""
    def level(v, bits):
        top = (1 << bits) - 1
        n = (v * top + 127) // 255
        return ((n << (8 - bits)) | (n >> (2 * bits - 8))) & 255
    out = bytearray(len(row))
    for i in range(0, len(row), 3):
        out[i] = level(row[i], 5)
        out[i + 1] = level(row[i + 1], 6)
        out[i + 2] = level(row[i + 2], 5)
    return bytes(out)


def cmd_sky(inp, outp, nrows, bits=None):
    w, h, a = decode(inp)
    w2, h2, b = decode(outp)
    if (w, h) != (w2, h2):
        raise Bad("%s is %dx%d, %s is %dx%d" % (outp, w2, h2, inp, w, h))
    if nrows > h:
        raise Bad("%d sky rows asked of a %d-row image" % (nrows, h))
    for y in range(nrows):
        want = round_565(a[y]) if bits == "565" else a[y]
        if b[y] != want:
            x = next(i for i in range(len(want)) if b[y][i] != want[i]) // 3
            raise Bad("%s: sky pixel (%d, %d) is %s, want %s"
                      % (outp, x, y, b[y][3 * x:3 * x + 3].hex(),
                         want[3 * x:3 * x + 3].hex()))
    if nrows < h and a[nrows:] == b[nrows:]:
        raise Bad("%s: rows %d.. are unchanged: nothing was rendered"
                  % (outp, nrows))


def cmd_same(p, q):
    if decode(p) != decode(q):
        raise Bad("%s and %s differ" % (p, q))


def chunk(kind, body):
    return (struct.pack(">I", len(body)) + kind + body
            + struct.pack(">I", zlib.crc32(kind + body)))


def cmd_zero_width(outp):
    # Everything but the width is a plausible 480-row RGB image: one filter
    # byte a row and nothing else, as a width of 0 would imply.
    ihdr = struct.pack(">IIBBBBB", 0, 480, 8, 2, 0, 0, 0)
    png = (SIGNATURE + chunk(b"IHDR", ihdr)
           + chunk(b"IDAT", zlib.compress(bytes(480)))
           + chunk(b"IEND", b""))
    with open(outp, "wb") as f:
        f.write(png)


def main(argv):
    try:
        if len(argv) == 3 and argv[1] == "size":
            w, h, _ = decode(argv[2])
            print("%dx%d" % (w, h))
        elif len(argv) in (5, 6) and argv[1] == "sky":
            cmd_sky(argv[2], argv[3], int(argv[4]),
                    argv[5] if len(argv) == 6 else None)
        elif len(argv) == 4 and argv[1] == "same":
            cmd_same(argv[2], argv[3])
        elif len(argv) == 3 and argv[1] == "zero-width":
            cmd_zero_width(argv[2])
        else:
            sys.stderr.write(__doc__)
            return 2
    except (Bad, OSError, zlib.error) as e:
        print("pngcheck: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
