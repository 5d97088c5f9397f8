# gpio test, guest side (becomes /test.sh; see ../gpio.sh and host.py).
#
# Builds two simulated chips through configfs, then serves the host, which
# starts reflect on /dev/fb0 and presses the buttons with /bin/btn:
#
#   "reflect-buttons"  8 lines; 0 btn-up, 1 btn-down, 2 btn-wider,
#                      3 btn-reset, 4 btn-pause (the rest unnamed)
#   "reflect-hogged"   2 lines; 0 btn-hogged, taken by the kernel at
#                      registration (a hog named "kiosk-led"), as a
#                      gpio-keys overlay or an LED would take a Pi's line
#
# The chips are found by label, so their gpiochipN numbers do not matter.
# /tmp/sim.buttons holds the sysfs directory of the first chip's sim_gpioK.
# Exit status: 0 when the host ended serving (the verdict is host.py's).
set -u
fail() { echo "gpio test: FAIL $*"; exit 1; }

grep -q '^gpio_sim ' /proc/modules || fail "gpio_sim not loaded"
cfg=/sys/kernel/config/gpio-sim
[ -d "$cfg" ] || fail "no $cfg (configfs or gpio-sim missing)"

# chip DIR LABEL NUM_LINES [OFFSET NAME]...
chip() {
	d=$cfg/$1 label=$2 n=$3
	shift 3
	mkdir "$d" "$d/bank0" || fail "mkdir $d"
	echo "$n" > "$d/bank0/num_lines" || fail "$d num_lines"
	echo "$label" > "$d/bank0/label" || fail "$d label"
	while [ $# -ge 2 ]; do
		mkdir "$d/bank0/line$1" || fail "mkdir $d line$1"
		echo "$2" > "$d/bank0/line$1/name" || fail "$d line$1 name"
		shift 2
	done
}

chip buttons reflect-buttons 8 0 btn-up 1 btn-down 2 btn-wider 3 btn-reset 4 btn-pause
echo 1 > "$cfg/buttons/live" || fail "buttons live"
chip hogged reflect-hogged 2 0 btn-hogged
mkdir "$cfg/hogged/bank0/line0/hog" || fail "mkdir hog"
echo kiosk-led > "$cfg/hogged/bank0/line0/hog/name" || fail "hog name"
echo input > "$cfg/hogged/bank0/line0/hog/direction" || fail "hog direction"
echo 1 > "$cfg/hogged/live" || fail "hogged live"

sim=/sys/devices/platform/$(cat "$cfg/buttons/dev_name")/$(cat "$cfg/buttons/bank0/chip_name")
[ -f "$sim/sim_gpio0/pull" ] || fail "$sim/sim_gpio0/pull missing"
echo "$sim" > /tmp/sim.buttons
echo "gpio test: buttons on $(cat "$cfg/buttons/bank0/chip_name") ($sim)," \
	"hogged on $(cat "$cfg/hogged/bank0/chip_name")"
board serve
