#!/usr/bin/env python3
"""mksky.py - draws data/sky.png, the bundled sky: python3 tools/mksky.py OUT

An 800x480 evening sky, as a picture viewer would show a landscape photo on
a taller screen: rows 0..263 hold the picture (sky, clouds, a hazy range of
hills and a dark tree line whose lowest row is 263), rows 264..479 are flat
black.  So the shore row of the centre column (and of every column) is 264.

Python stdlib only.  Deterministic: the noise comes from an integer hash of
the lattice point and a fixed seed, not from `random`, so every Python
version draws the same picture.
"""
import math
import os
import struct
import sys
import zlib

W, H = 800, 480
SHORE = 264  # first row below the picture
SEED = 20240611

# ------------------------------------------------------------------ noise


def hash01(ix, iy, salt):
    """A lattice value in [0, 1) from a 32-bit integer mix."""
    h = (ix * 374761393 + iy * 668265263 + salt * 2246822519 + SEED) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    h ^= h >> 16
    return h / 4294967296.0


def fade(t):
    return t * t * (3.0 - 2.0 * t)


def value_noise(x, y, salt):
    ix, iy = math.floor(x), math.floor(y)
    fx, fy = fade(x - ix), fade(y - iy)
    a = hash01(ix, iy, salt)
    b = hash01(ix + 1, iy, salt)
    c = hash01(ix, iy + 1, salt)
    d = hash01(ix + 1, iy + 1, salt)
    top = a + (b - a) * fx
    bot = c + (d - c) * fx
    return top + (bot - top) * fy


def fbm(x, y, octaves, salt, gain=0.5):
    """Fractal value noise in about [0, 1]."""
    total, amp, norm = 0.0, 1.0, 0.0
    for o in range(octaves):
        total += amp * value_noise(x, y, salt + o * 101)
        norm += amp
        amp *= gain
        # rotate-free lacunarity that is not a power of two hides the grid
        x, y = x * 2.03 + 17.1, y * 2.03 + 5.3
    return total / norm


def smoothstep(e0, e1, v):
    if v <= e0:
        return 0.0
    if v >= e1:
        return 1.0
    return fade((v - e0) / (e1 - e0))


def mix(a, b, t):
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t,
            a[2] + (b[2] - a[2]) * t)


# --------------------------------------------------------------- the sky

# Gradient stops, top of the picture (0) to the horizon behind the hills (1).
STOPS = [
    (0.00, (22, 52, 112)),
    (0.30, (48, 98, 170)),
    (0.58, (104, 150, 208)),
    (0.78, (178, 186, 206)),
    (0.90, (238, 190, 156)),
    (1.00, (252, 170, 110)),
]
HORIZON = 250.0  # row of the (hidden) horizon; the hills stand on it
SUN_X, SUN_Y = 560.0, 232.0  # just set behind the hills


def sky_colour(x, y):
    t = min(max(y / HORIZON, 0.0), 1.0)
    for (t0, c0), (t1, c1) in zip(STOPS, STOPS[1:]):
        if t <= t1:
            c = mix(c0, c1, fade((t - t0) / (t1 - t0)))
            break
    # Warm glow around the sun, wider sideways than up.
    dx, dy = (x - SUN_X) / 300.0, (y - SUN_Y) / 150.0
    g = math.exp(-(dx * dx + dy * dy))
    return mix(c, (255, 206, 150), 0.7 * g), g


def cloud_density(x, y):
    """Clouds on a plane above the viewer, seen in perspective: the rows
    near the horizon see far, so the noise gets flatter and finer there,
    and fainter (haze) so it never aliases."""
    dist = 120.0 / (HORIZON + 30.0 - y)  # 0.43 at the top, 4 near horizon
    u = (x - 400.0) / 800.0 * dist * 3.0 + 7.0
    v = dist * 4.0
    n = fbm(u * 1.6, v * 1.6, 5, 11)
    # Broad shapes from a low octave, wisps on top of them.
    shape = fbm(u * 0.5 + 3.0, v * 0.5, 2, 37)
    d = smoothstep(0.40, 0.75, n * 0.65 + shape * 0.5 - 0.06)
    haze = smoothstep(0.2, 2.6, dist)
    return d * (1.0 - 0.75 * haze)


def sky_pixel(x, y):
    c, glow = sky_colour(x, y)
    d = cloud_density(x, y)
    if d <= 0.0:
        return c
    # Lit from below-right by the setting sun: compare density a little
    # toward the sun; thinner there means this is the lit rim.
    toward = cloud_density(x + 6.0, y + 5.0)
    lit = min(max(0.5 + (d - toward) * 2.5, 0.0), 1.0)
    t = min(max(y / HORIZON, 0.0), 1.0)
    bright = mix((250, 244, 238), (255, 196, 150), smoothstep(0.35, 0.95, t))
    bright = mix(bright, (255, 226, 180), glow)
    shade = mix((112, 118, 156), (170, 120, 130), smoothstep(0.4, 1.0, t))
    cc = mix(shade, bright, lit)
    return mix(c, cc, 0.9 * d)


# -------------------------------------------------------------- the land

def far_profile(x):
    """Height (arbitrary units) of the hazy range of hills."""
    n = fbm(x / 800.0 * 4.0 + 1.0, 0.5, 6, 71, gain=0.55)
    ridge = fbm(x / 800.0 * 1.3 + 9.0, 2.5, 2, 73)
    return n * 0.6 + ridge


def far_tops(xs, high, low):
    """Top rows (float) of the range, scaled so its highest point is at
    row high and its lowest at row low."""
    h = [far_profile(x) for x in xs]
    lo, hi = min(h), max(h)
    return [low - (v - lo) / (hi - lo) * (low - high) for v in h]


TREES = []


def plant_trees():
    """Crowns along the near shore: (centre x, half width, height, kind)."""
    x = -8.0
    i = 0
    while x < W + 8:
        r = hash01(i, 0, 501)
        half = 3.0 + 4.0 * hash01(i, 1, 501)
        height = 5.0 + 9.0 * hash01(i, 2, 501) ** 2
        kind = 1 if hash01(i, 3, 501) < 0.3 else 0  # 1: conifer
        if kind:
            half *= 0.65
            height *= 1.6
        TREES.append((x, half, height, kind))
        x += 2.0 + 5.0 * r
        i += 1


def near_top(x):
    """Top row (float) of the dark tree line."""
    base = 252.0 - 6.0 * fbm(x / 800.0 * 5.0, 7.5, 3, 91)
    top = base
    for cx, half, height, kind in TREES:
        dx = abs(x - cx)
        if dx >= half:
            continue
        if kind:
            h = height * (1.0 - dx / half)
        else:
            h = height * math.sqrt(1.0 - (dx / half) ** 2)
        top = min(top, base - h)
    return top


def coverage(tops, y):
    """Fraction of pixel row y under the silhouette, from sub-column
    tops (4 vertical subsamples each)."""
    cov = 0.0
    for top in tops:
        for s in (0.125, 0.375, 0.625, 0.875):
            if y + s >= top:
                cov += 1.0
    return cov / (4.0 * len(tops))


def render():
    plant_trees()
    sub = (0.25, 0.75)
    ft = far_tops([x + s for x in range(W) for s in sub], 196.0, 240.0)
    far = [ft[2 * x:2 * x + 2] for x in range(W)]
    near = [[near_top(x + s) for s in sub] for x in range(W)]
    rows = []
    for y in range(H):
        row = bytearray(W * 3)
        if y < SHORE:
            # Aerial perspective: the far range fades toward the sky
            # colour at its summits.
            hill = mix((118, 124, 152), (70, 84, 108),
                       smoothstep(196.0, 250.0, y))
            wood = mix((34, 54, 50), (18, 32, 30),
                       smoothstep(240.0, 262.0, y))
            for x in range(W):
                # The bottom rows are tree line whatever the crowns do.
                nc = 1.0 if y >= SHORE - 2 else coverage(near[x], y)
                if nc >= 1.0:
                    c = wood
                else:
                    fc = coverage(far[x], y)
                    c = hill if fc >= 1.0 else mix(sky_pixel(x, y), hill, fc)
                    c = mix(c, wood, nc)
                for k in range(3):
                    row[3 * x + k] = min(255, max(0, int(c[k] + 0.5)))
        rows.append(bytes(row))
    return rows


# ---------------------------------------------------------------- PNG out

def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def filter_rows(rows, bpp=3):
    """Each row with the filter whose output has the smallest sum of
    absolute values (the usual heuristic; it keeps the file small)."""
    out = bytearray()
    prev = bytes(len(rows[0]))
    for row in rows:
        n = len(row)
        cands = []
        cands.append((0, row))
        cands.append((1, bytes((row[i] - (row[i - bpp] if i >= bpp else 0)) & 255
                               for i in range(n))))
        cands.append((2, bytes((row[i] - prev[i]) & 255 for i in range(n))))
        cands.append((3, bytes((row[i] - (((row[i - bpp] if i >= bpp else 0)
                                           + prev[i]) >> 1)) & 255
                               for i in range(n))))
        cands.append((4, bytes((row[i] - paeth(row[i - bpp] if i >= bpp else 0,
                                               prev[i],
                                               prev[i - bpp] if i >= bpp else 0)) & 255
                               for i in range(n))))

        def cost(c):
            return sum(v if v < 128 else 256 - v for v in c[1])
        ftype, data = min(cands, key=cost)
        out.append(ftype)
        out += data
        prev = row
    return bytes(out)


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


def write_png(path, rows):
    raw = filter_rows(rows)
    png = (b"\x89PNG\r\n\x1a\n"
           + chunk(b"IHDR", struct.pack(">IIBBBBB", W, len(rows), 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 9))
           + chunk(b"IEND", b""))
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(png)
    os.replace(tmp, path)
    return len(png)


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: mksky.py OUT.png\n")
        return 2
    n = write_png(sys.argv[1], render())
    print("wrote %s (%dx%d, %d bytes)" % (sys.argv[1], W, H, n))
    return 0


if __name__ == "__main__":
    sys.exit(main())
