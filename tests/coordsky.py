#!/usr/bin/env python3
"""coordsky.py - skies whose every pixel says where it is.

    python3 tests/coordsky.py DIR WxH...

Writes DIR/skyWxH.png for each size: red is the column's low byte, green the
row's low byte, blue their high bits (column's in the top nibble, row's in
the bottom one).  No two pixels of a screen up to 4096x4096 are alike, so
two renders agree byte for byte only if every water pixel sampled the same
sky pixel.  Python stdlib only, the same bytes on every Python.
"""
import os
import struct
import sys
import zlib


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


def sky(w, h):
    reds = bytes(i & 255 for i in range(w))
    highs = [(i >> 8) << 4 for i in range(w)]
    rows = []
    for j in range(h):
        row = bytearray(3 * w + 1)  # filter byte 0: none
        row[1::3] = reds
        row[2::3] = bytes([j & 255]) * w
        row[3::3] = bytes(x | (j >> 8) for x in highs)
        rows.append(bytes(row))
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)  # 8-bit RGB
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) +
            chunk(b"IDAT", zlib.compress(b"".join(rows), 6)) + chunk(b"IEND", b""))


def main(argv):
    if len(argv) < 3:
        sys.stderr.write("usage: coordsky.py DIR WxH...\n")
        return 2
    os.makedirs(argv[1], exist_ok=True)
    for size in argv[2:]:
        w, h = (int(v) for v in size.split("x"))
        with open(os.path.join(argv[1], "sky%dx%d.png" % (w, h)), "wb") as f:
            f.write(sky(w, h))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
