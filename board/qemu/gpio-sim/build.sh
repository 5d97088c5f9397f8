#!/bin/sh
# Builds gpio-sim.ko and irq_sim.ko for Debian 12's 6.1 kernel, out of tree.
#
#   sh board/qemu/gpio-sim/build.sh [OUTDIR [KERNEL_VERSION]]
#
# OUTDIR defaults to build/gpio-sim.  KERNEL_VERSION defaults to the newest
# installed linux-image-6.1.*-amd64 package (the qemu board's guest kernel),
# not the running kernel: the host may run something else entirely.
#
# Debian builds neither CONFIG_GPIO_SIM nor CONFIG_IRQ_SIM, so both come from
# linux-source-6.1 and are compiled against the matching linux-headers
# package.  Only three files are taken from the source tarball; irq_sim.c
# gets two edits (see below) because in tree it is built-in, not a module.
#
# Output: OUTDIR/irq_sim.ko, OUTDIR/gpio-sim.ko, OUTDIR/kernel-version.
# A second run for the same kernel and the same script is a no-op.
set -eu

out=${1:-build/gpio-sim}
kver=${2:-}
here=$(cd "$(dirname "$0")" && pwd)

me=gpio-sim/build.sh
# shellcheck source=../modbuild.sh
. "$(dirname "$0")/../modbuild.sh"

stamp="$kver $(cksum < "$0" | cut -d' ' -f1)"
if [ -f "$out/kernel-version" ] && [ "$(cat "$out/kernel-version")" = "$stamp" ] &&
   [ -f "$out/irq_sim.ko" ] && [ -f "$out/gpio-sim.ko" ]; then
	echo "gpio-sim/build.sh: $out already built for $kver"
	exit 0
fi

need_source_tree

mkdir -p "$out"
work=$(mktemp -d "${TMPDIR:-/tmp}/gpio-sim.XXXXXX")
trap 'rm -rf "$work"' EXIT

top=linux-source-6.1
tar -xJf "$tarball" -C "$work" \
	"$top/drivers/gpio/gpio-sim.c" "$top/drivers/gpio/gpiolib.h" "$top/kernel/irq/irq_sim.c" ||
	die "could not extract gpio-sim.c, gpiolib.h, irq_sim.c from $tarball"
src=$work/src
mkdir -p "$src"
mv "$work/$top/drivers/gpio/gpio-sim.c" "$work/$top/drivers/gpio/gpiolib.h" \
   "$work/$top/kernel/irq/irq_sim.c" "$src/"

# Edit 1: built in, irq_sim reaches the irq descriptor directly, but
# irq_to_desc() is not exported to modules; generic_handle_irq() does the
# same look-up and is exported.
grep -q 'handle_simple_irq(irq_to_desc(irqnum))' "$src/irq_sim.c" ||
	die "irq_sim.c: 'handle_simple_irq(irq_to_desc(irqnum))' not found: the source changed, review the edit"
sed -i 's/handle_simple_irq(irq_to_desc(irqnum))/generic_handle_irq(irqnum)/' "$src/irq_sim.c"
grep -q 'generic_handle_irq(irqnum)' "$src/irq_sim.c" || die "irq_sim.c: edit 1 did not apply"
# Edit 2: a module without a licence taints the kernel and cannot use the
# GPL-only exports it needs.
if ! grep -q 'MODULE_LICENSE' "$src/irq_sim.c"; then
	printf '\n#include <linux/module.h>\nMODULE_LICENSE("GPL");\n' >> "$src/irq_sim.c"
fi
grep -q 'MODULE_LICENSE("GPL")' "$src/irq_sim.c" || die "irq_sim.c: edit 2 did not apply"

printf 'obj-m := irq_sim.o gpio-sim.o\n' > "$src/Kbuild"

make -C "$kdir" M="$src" modules > "$work/make.log" 2>&1 || {
	cat "$work/make.log" >&2
	die "module build failed (log above)"
}
grep -i 'warning:.*undefined' "$work/make.log" >&2 && die "unresolved symbols (above)"

for m in irq_sim gpio-sim; do
	cp "$src/$m.ko" "$out/$m.ko"
done
printf '%s\n' "$stamp" > "$out/kernel-version"
echo "gpio-sim/build.sh: built $out/irq_sim.ko $out/gpio-sim.ko for $kver"
