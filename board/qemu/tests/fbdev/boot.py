#!/usr/bin/python3
"""Boots one qemu board guest for fbdev.sh: run.py's Guest, plus --vga.

    boot.py --fb FB --initramfs FILE --out DIR [--append ARGS]
            [--vga MODE] [--timeout SECS] [--smp N]

--vga replaces the vga= that run.py passes for vesa32 (the boot code takes
the first vga= on the command line, so --append cannot override it): with
0x301, vesafb comes up at 640x480 in 8 bpp with a palette, a layout reflect
must refuse.  Exit status as run.py's: the guest's, or 125 when the board
failed.
"""

import argparse
import os
import sys

BOARD = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, BOARD)
import run  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fb", required=True)
    ap.add_argument("--initramfs", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--append", default="")
    ap.add_argument("--vga")
    ap.add_argument("--timeout", type=float, default=150.0)
    ap.add_argument("--smp", type=int, default=1)
    args = ap.parse_args()
    guest = None
    try:
        guest = run.Guest(args.fb, args.initramfs, args.out,
                          timeout=args.timeout, append=args.append,
                          smp=args.smp)
        if args.vga:
            words = [w for w in guest.append.split() if not w.startswith("vga=")]
            guest.append = " ".join(words + ["vga=" + args.vga])
        guest.start()
        guest.boot()
        status = guest.finish()
    except (run.BoardError, run.kernel.KernelError, OSError) as e:
        print("boot.py: board failure (--fb %s): %s" % (args.fb, e),
              file=sys.stderr)
        return run.HARNESS_FAILURE
    finally:
        if guest:
            guest.close()
    return status


if __name__ == "__main__":
    sys.exit(main())
