# gpio-sim selftest, guest side (becomes /test.sh; see selftest.sh).
# Loads the out-of-tree modules, builds a simulated chip through configfs,
# checks that sim_gpioK/pull drives the value libgpiod reads, then runs
# gpioprobe's buttons scenario.  Exit status: 0 when all passed.
set -u
say() { echo "gpio-sim selftest: $*"; }
fail() { say "FAIL $*"; exit 1; }

insmod /lib/modules/extra/irq_sim.ko || fail "insmod irq_sim.ko"
insmod /lib/modules/extra/gpio-sim.ko || fail "insmod gpio-sim.ko"
grep -q '^irq_sim ' /proc/modules || fail "irq_sim not in /proc/modules"
grep -q '^gpio_sim ' /proc/modules || fail "gpio_sim not in /proc/modules"
say "ok   irq_sim and gpio-sim loaded"
grep -q ' /sys/kernel/config configfs ' /proc/mounts || fail "configfs not mounted"
[ -d /sys/kernel/config/gpio-sim ] || fail "no /sys/kernel/config/gpio-sim"
say "ok   configfs mounted, gpio-sim registered"

cfg=/sys/kernel/config/gpio-sim/chip0
mkdir "$cfg" "$cfg/bank0" || fail "mkdir in configfs"
echo 8 > "$cfg/bank0/num_lines" || fail "num_lines"
mkdir "$cfg/bank0/line0" "$cfg/bank0/line3" || fail "mkdir line dirs"
echo btn-up > "$cfg/bank0/line0/name" || fail "line0 name"
echo btn-pause > "$cfg/bank0/line3/name" || fail "line3 name"
echo 1 > "$cfg/live" || fail "live=1"
dev=$(cat "$cfg/dev_name")
chip=$(cat "$cfg/bank0/chip_name")
sim=/sys/devices/platform/$dev/$chip
say "chip $chip on $dev"
[ -c "/dev/$chip" ] || fail "/dev/$chip missing"
[ -f "$sim/sim_gpio0/pull" ] || fail "$sim/sim_gpio0/pull missing"
say "ok   chip live: /dev/$chip, $sim/sim_gpio0/pull"

for k in 0 3 7; do
	for p in pull-up:1 pull-down:0 pull-up:1; do
		echo "${p%:*}" > "$sim/sim_gpio$k/pull" || fail "write $sim/sim_gpio$k/pull"
		v=$(gpioprobe value "$chip" "$k") || fail "gpioprobe value $chip $k"
		[ "$v" = "${p#*:}" ] || fail "line $k after ${p%:*}: libgpiod reads $v"
	done
done
say "ok   sim_gpioK/pull sets the value libgpiod reads (lines 0 3 7)"

gpioprobe buttons "/dev/$chip" "$sim" "$cfg" || fail "gpioprobe buttons"
gpioprobe evdev || fail "gpioprobe evdev (uinput standing in for gpio-keys)"
# Removing a chip whose lines are still requested makes 6.1's gpio-sim
# dispose of irq mappings that are in use: one remove_proc_entry warning per
# held line, from gpio_sim_dispose_mappings.  That is the kernel's teardown,
# which this test provokes on purpose; any other warning is a failure.
dmesg > /tmp/dmesg.txt
known=$(grep -c 'WARNING: .* remove_proc_entry' /tmp/dmesg.txt)
if [ "$known" -gt 0 ] && ! grep -q gpio_sim_dispose_mappings /tmp/dmesg.txt; then
	known=0
fi
bad=$(grep -E 'BUG:|Oops|WARNING:|general protection' /tmp/dmesg.txt |
	grep -v -c 'WARNING: .* remove_proc_entry')
[ "$known" -gt 0 ] || bad=$(grep -c -E 'BUG:|Oops|WARNING:|general protection' /tmp/dmesg.txt)
if [ "$bad" -gt 0 ]; then
	tail -n 60 /tmp/dmesg.txt
	fail "kernel warnings (above)"
fi
say "note: $known known gpio-sim teardown warnings (chip removed with lines held)"
say "all passed"
