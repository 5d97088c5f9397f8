#!/usr/bin/python3
"""Boots one qemu board guest with no display device: the DRM tests' board.

    boot.py --initramfs FILE --out DIR [--append ARGS] [--timeout SECS]
            [--device QEMU_DEVICE]

vkms is a virtual device, so QEMU gets no VGA at all (-vga none) and the
kernel no vga=: nothing but vkms (loaded by the guest script) registers a
framebuffer, and vkms's fbdev emulation becomes /dev/fb0 with the console
on it.  --device adds a display device instead (virtio-gpu-pci,...), whose
screen QEMU can dump.  The initramfs must be built with mkinitramfs.py --fb none (the
guest is told board.fb=none, so /init does not wait for /dev/fb0).  Without
--device there is nothing for QEMU to dump: the guest reads what the CRTC
shows itself.
Exit status as run.py's: the guest's, or 125 when the board failed.
"""

import argparse
import os
import sys

BOARD = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, BOARD)
import run  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--initramfs", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--append", default="")
    ap.add_argument("--timeout", type=float, default=400.0)
    ap.add_argument("--device")
    args = ap.parse_args()
    guest = None
    try:
        guest = run.Guest("vesa32", args.initramfs, args.out,
                          timeout=args.timeout, append=args.append)
        guest.display_args = ["-vga", "none"] + (
            ["-device", args.device] if args.device else [])
        words = [w for w in guest.append.split()
                 if not w.startswith(("vga=", "board.fb="))]
        guest.append = " ".join(words + ["board.fb=none"])
        guest.start()
        guest.boot()
        status = guest.finish()
    except (run.BoardError, run.kernel.KernelError, OSError) as e:
        print("boot.py: board failure: %s" % e, file=sys.stderr)
        return run.HARNESS_FAILURE
    finally:
        if guest:
            guest.close()
    return status


if __name__ == "__main__":
    sys.exit(main())
