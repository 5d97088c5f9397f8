#!/bin/sh
# tests/cli.sh BINARY - reflect's command line, end to end.
#
# Run from anywhere (the Makefile's `cli` target passes build/reflect-san,
# built with ASan/UBSan, so a leak or an overflow on any path below shows up
# as extra stderr or a wrong exit status).  Every row of the tables is one
# case and prints one line; the last line is "N passed, N failed".
#
# What a case checks:
#   rejects  - the exit status; stderr is exactly one line, "reflect: ...",
#              naming the bad option and value or the file; stdout is empty;
#              and the sandbox holds the same files as before (no output,
#              no temporary file, no directory made on the way).
#   renders  - exit 0, silent; exactly the one output file appears; it is a
#              PNG of the input's size whose sky rows (0 .. 263 of
#              data/sky.png) are the input's, byte for byte, and whose water
#              rows were written (tests/pngcheck.py, a decoder independent
#              of libpng).
set -u
set -f # no globbing anywhere: the rows carry '*'-free words, split on spaces

if [ $# -ne 1 ]; then
	echo "usage: tests/cli.sh BINARY" >&2
	exit 2
fi
bin=$1
case $bin in */*) ;; *) bin=./$bin ;; esac
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
sky=$root/data/sky.png
example=$root/data/example.scene
sky_rows=264 # data/sky.png: picture in rows 0..263, flat black below

# A value every option refuses ('' for EMPTY); the options themselves come
# from the program's table (--list-options), and one without a row here
# fails.  Flags need none: any value is refused on the command line, and
# anything but yes/no in a scene file.
bad_values="
image EMPTY
out EMPTY
format rgb332
renderer gpu
accuracy coarse
fb EMPTY
drm EMPTY
paint EMPTY
size 0x48
fit square
fps 0
frames 1.5
threads 0
snapshot-dir EMPTY
button quit=17
gpio-chip EMPTY
debounce 10001
repeat-delay -1
repeat-rate 1001
keys EMPTY
input EMPTY
touch EMPTY
step-height 1
step-distance 11
step-fov 91
step-waves 0.5
scene EMPTY
distance 0
height -1
fov 171
projection fisheye
shore top
sky-distance abc
above sideways
wave 0.1,0,90
waves some
preset stormy
time soon
reflectance 2
water-colour blue
water-color 12345
"
formats="xrgb8888 xbgr8888 rgbx8888 bgrx8888 rgb888 bgr888 rgb565 bgr565"

W=$(mktemp -d "${TMPDIR:-/tmp}/reflect-cli.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
trap 'exit 130' INT TERM
box=$W/box # the only place cases may write into
log=$W/log # stdout, stderr, saved renders: outside the box
mkdir "$box" "$box/out" "$log"
out=$box/out/result.png

passed=0
failed=0
pass() {
	passed=$((passed + 1))
	echo "ok   $1"
}
fail() {
	failed=$((failed + 1))
	echo "FAIL $1: $2"
}
# Appends a reason; a case passes when it collected none.
why=""
because() { why="${why:+$why; }$1"; }
verdict() {
	if [ -z "$why" ]; then pass "$1"; else fail "$1" "$why"; fi
	why=""
}

png() { python3 "$here/pngcheck.py" "$@" </dev/null; }
snapshot() { (cd "$box" && find . | LC_ALL=C sort); }
run() {
	"$bin" "$@" </dev/null >"$log/stdout" 2>"$log/stderr"
	rc=$?
}
first_err() { head -n 1 "$log/stderr" | cut -c 1-160; }

# rejects NAME STATUS EXPECT [+sky|+out] ARGS...: EXPECT is '&'-separated
# strings that the one-line message must all contain.  +sky stands for
# --image data/sky.png --out OUT, +out for --out OUT (words, not a
# variable to split, so that paths with spaces survive).
rejects() {
	name=$1 want=$2 expect=$3
	shift 3
	case ${1-} in
	+sky) shift && set -- --image "$sky" --out "$out" "$@" ;;
	+out) shift && set -- --out "$out" "$@" ;;
	esac
	before=$(snapshot)
	run "$@"
	after=$(snapshot)
	[ "$rc" -eq "$want" ] || because "exit $rc, want $want"
	n=$(wc -l <"$log/stderr")
	lines=$(awk 'END { print NR }' "$log/stderr")
	if [ "$n" -ne 1 ] || [ "$lines" -ne 1 ]; then
		because "stderr has $lines lines, want one"
	elif ! grep -q '^reflect: ' "$log/stderr"; then
		because "stderr does not start with 'reflect: '"
	fi
	old_ifs=$IFS
	IFS='&'
	for s in $expect; do
		grep -Fq -e "$s" "$log/stderr" || because "message lacks \"$s\""
	done
	IFS=$old_ifs
	[ -s "$log/stdout" ] && because "wrote to stdout"
	[ "$before" = "$after" ] ||
		because "left behind: $(echo "$after" | grep -vxF "$before" | tr '\n' ' ')"
	[ -n "$why" ] && because "stderr: $(first_err)"
	verdict "$name"
}

# ran_clean ARGS...: reflect ARGS, which write $out: exit 0, silent, and
# $out the one file it left.  Status 0 when $out is there.
ran_clean() {
	before=$(snapshot)
	run "$@"
	after=$(snapshot)
	[ "$rc" -eq 0 ] || because "exit $rc"
	[ -s "$log/stderr" ] && because "stderr: $(first_err)"
	[ -s "$log/stdout" ] && because "wrote to stdout"
	want=$(printf '%s\n%s\n' "$before" ./out/result.png | LC_ALL=C sort)
	if [ ! -f "$out" ]; then
		because "no output file"
		return 1
	fi
	[ "$after" = "$want" ] || because "also left: $(echo "$after" | grep -vxF "$want" | tr '\n' ' ')"
	return 0
}

# renders KEY MODE ARGS...: renders data/sky.png with ARGS into
# $log/KEY.png.  MODE: exact; 565 for the formats that round the sky; or
# sphere: the equidistant projection bends the straight shore line up
# toward the screen's sides (for the default view it reaches row 261.8 at
# column 0, by docs/model.md §4.1), so there rows 0..259 are the sky that
# every column keeps.
renders() {
	key=$1 mode=$2
	shift 2
	name="render ${*:-(defaults)}"
	if ran_clean --image "$sky" --out "$out" "$@"; then
		case $mode in
		565) set -- "$sky_rows" 565 ;;
		sphere) set -- 260 ;;
		*) set -- "$sky_rows" ;;
		esac
		msg=$(png sky "$sky" "$out" "$@" 2>&1) || because "$msg"
		mv "$out" "$log/$key.png"
	fi
	verdict "$name"
}

# identical NAME KEY1 KEY2: two renders are the same file.
identical() {
	if [ ! -f "$log/$2.png" ] || [ ! -f "$log/$3.png" ]; then
		because "a render is missing"
	elif ! cmp -s "$log/$2.png" "$log/$3.png"; then
		because "the files differ"
	fi
	verdict "$1"
}

# differs NAME KEY1 KEY2: two renders have different pixels (the option
# compared really changes something, so `identical` proves something).
differs() {
	if [ ! -f "$log/$2.png" ] || [ ! -f "$log/$3.png" ]; then
		because "a render is missing"
	elif png same "$log/$2.png" "$log/$3.png" 2>/dev/null; then
		because "the pixels are the same"
	fi
	verdict "$1"
}

# skies DIR SIZE...: data/sky.png at the top left of a black screen of
# each size (cropped if smaller), a screen with more room than its sky:
# DIR/skyWxH.png; and DIR/striped.png, the bundled sky with a striped last
# row, which leaves it no blank bottom.
skies() {
	python3 - "$here" "$sky" "$@" <<'PY'
import struct, sys, zlib
sys.path.insert(0, sys.argv[1])
import pngcheck

def write(path, w, rows):
    ihdr = struct.pack(">IIBBBBB", w, len(rows), 8, 2, 0, 0, 0)
    data = zlib.compress(b"".join(b"\0" + r for r in rows), 1)
    with open(path, "wb") as f:
        f.write(pngcheck.SIGNATURE + pngcheck.chunk(b"IHDR", ihdr)
                + pngcheck.chunk(b"IDAT", data) + pngcheck.chunk(b"IEND", b""))

w0, h0, rows = pngcheck.decode(sys.argv[2])
out = sys.argv[3]
for size in sys.argv[4:]:
    w, h = (int(n) for n in size.split("x"))
    pad = bytes(3 * max(0, w - w0))
    write("%s/sky%s.png" % (out, size), w,
          [rows[y][:3 * w] + pad if y < h0 else bytes(3 * w)
           for y in range(h)])
write(out + "/striped.png", w0,
      rows[:-1] + [bytes(255 * (x // 3 % 2) for x in range(3 * w0))])
PY
}
# ihdr FILE: WIDTHxHEIGHT from the PNG's header (a 4K picture is too slow
# to decode here).
ihdr() {
	od -An -tu1 -j16 -N8 "$1" |
		awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4 "x" \
			     $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }'
}

# ------------------------------------------------------------- fixtures

printf 'not a picture\n' >"$W/text.png"
head -c 20000 "$sky" >"$W/truncated.png"
png zero-width "$W/zero-width.png"
mkdir "$W/dir.png"
printf '# calm\nwaves = none\n' >"$W/calm.scene"
printf 'fov = 30\nwaves = none\n' >"$W/fov30.scene"
printf 'preset = breeze\naccuracy = first-order-half-rate\n' >"$W/accuracy.scene"
printf 'wave = 0.05,2,90\nwave = 0.01,0.5,20\n' >"$W/waves.scene"
printf 'wave = 0.01,1.7,80\n' >"$W/onewave.scene"
i=0
while [ $i -lt 8 ]; do # SCENE_MAX_WAVES, all from the file
	echo "wave = 0.00$i,1.$i,$((i * 20))"
	i=$((i + 1))
done >"$W/eightwaves.scene"
printf '# ok\nfov = 60\n\nthis is not a setting\n' >"$W/badline.scene"
printf 'height = 2\nfov = 500\n' >"$W/badvalue.scene"
printf 'image = data/sky.png\n' >"$W/badkey.scene"
printf 'keep me\n' >"$box/out/keep.png"
# reflectance and water colour, in both orders (the rule: both as given)
printf 'reflectance = none\nwater-colour = 203040\n' >"$W/none-cw.scene"
printf 'water-colour = 203040\nreflectance = none\n' >"$W/none-wc.scene"
printf 'reflectance = 0.5\nwater-colour = 203040\n' >"$W/half-cw.scene"
printf 'water-colour = 203040\nreflectance = 0.5\n' >"$W/half-wc.scene"
# the kiosk's own file, its buttons on a chip this machine lacks and
# without buttons-optional: a render to a PNG opens no buttons
grep -v '^buttons-optional' "$root/board/raspberrypi/reflect.scene" >"$W/kiosk.scene"
echo 'gpio-chip = no-such-chip' >>"$W/kiosk.scene"
# the bundled sky on every common screen size (docs/model.md §4.7)
screens="480x320 800x480 1024x600 1280x720 1280x800 1366x768 1920x1080 3840x2160"
# shellcheck disable=SC2086 # the sizes are words
skies "$W" $screens || echo "FAIL: cannot make the padded skies"
printf 'height = 1.6\n' >"$W/height.scene"
# JPEGs: a seed of the fuzz corpus, stored 24x16 and turned a quarter
# clockwise by its EXIF orientation (6), so shown 16x24
jpg=$here/fuzz/corpus/jpeg/exif6-ii.jpg
cp "$jpg" "$W/photo.png"
head -c 300 "$jpg" >"$W/cut.jpg"
printf 'fit = contain\n' >"$W/contain.scene"

# ------------------------------------------------------- help, version

run --list-options
[ "$rc" -eq 0 ] || because "exit $rc"
[ -s "$log/stderr" ] && because "stderr: $(first_err)"
mv "$log/stdout" "$log/options"
grep -Eqvx '[a-z][a-z-]* (flag|value) (cli|file)( hidden)?' "$log/options" &&
	because "a line is not 'NAME flag|value cli|file[ hidden]'"
[ "$(wc -l <"$log/options")" -ge 40 ] || because "too few options"
verdict "--list-options lists the table"

run --help
[ "$rc" -eq 0 ] || because "exit $rc"
[ -s "$log/stderr" ] && because "stderr: $(first_err)"
while read -r o kind where hidden <&3; do
	[ -n "$hidden" ] && continue
	grep -Eq -e "^ +--$o( |\$)" "$log/stdout" || because "no --$o"
done 3<"$log/options"
verdict "--help lists every option"

# README.md's options block is exactly what --help prints.
awk '/^From `reflect --help`:/ { f = 1; next }
     f == 1 && /^```/ { f = 2; next }
     f == 2 && /^```/ { exit }
     f == 2' "$root/README.md" >"$log/readme-help"
cmp -s "$log/readme-help" "$log/stdout" ||
	because "README.md's block differs: $(diff "$log/readme-help" "$log/stdout" | head -n 3 | tr '\n' ' ')"
verdict "README.md shows --help verbatim"

run --version
[ "$rc" -eq 0 ] || because "exit $rc"
[ -s "$log/stderr" ] && because "stderr: $(first_err)"
if ! grep -Eqx 'reflect [0-9][0-9.]*' "$log/stdout" ||
	[ "$(wc -l <"$log/stdout")" -ne 1 ]; then
	because "stdout is not 'reflect VERSION'"
fi
verdict "--version"

# -------------------------------------------------------- usage errors: 2

rejects "unknown option"          2 "--bogus"                 --bogus
rejects "stray argument"          2 "'sky.png'"               sky.png
rejects "option missing its value" 2 "--distance"             +sky --distance
rejects "--image without --out"   2 "--out"                   --image "$sky"
rejects "--image --frames 0"      2 "--frames 0&--image"      +sky --frames 0
rejects "--fov abc"               2 "fov: bad value 'abc' (1 .. 170)" +sky --fov abc
rejects "--fov 0"                 2 "fov: bad value '0' (1 .. 170)" +sky --fov 0
rejects "--shore -1"              2 "shore: bad value '-1'"   +sky --shore -1
rejects "--above sideways"        2 "above: bad value 'sideways' (clamp, extend or mirror)" +sky --above sideways
rejects "--accuracy bogus"        2 "accuracy: bad value 'bogus' (exact, half-rate, first-order or first-order-half-rate)" +sky --accuracy bogus
rejects "--accuracy, not fixed"   2 "--accuracy half-rate&fixed renderer&--renderer float" +sky --accuracy half-rate --renderer float
rejects "--wave 0.1"              2 "wave: bad value '0.1' (AMPLITUDE" +sky --wave 0.1
rejects "--button quit (no quit button)" 2 "button: bad value 'quit=17' (unknown action" \
	+sky --button quit=17

# Numbers are decimal, whole and finite: no hex, no half exponent, nothing
# after them, no empty field; wave angles within 1e6 degrees, so that no
# later arithmetic overflows.
rejects "--height 0x10 (hex)"     2 "height: bad value '0x10' (metres" +sky --height 0x10
rejects "--fps 0x10 (hex)"        2 "fps: bad value '0x10' (0.1 .. 1000)" +sky --fps 0x10
rejects "--frames 0x2 (hex)"      2 "frames: bad value '0x2' (a whole" +sky --frames 0x2
rejects "--threads 0x2 (hex)"     2 "threads: bad value '0x2' (1 .. 256)" +sky --threads 0x2
rejects "--debounce 0x10 (hex)"   2 "debounce: bad value '0x10' (milliseconds" +sky --debounce 0x10
rejects "--repeat-rate 0x10 (hex)" 2 "repeat-rate: bad value '0x10' (repeats" +sky --repeat-rate 0x10
rejects "--time 0x10 (hex)"       2 "time: bad value '0x10' (seconds" +sky --time 0x10
rejects "--sky-distance 0x10 (hex)" 2 "sky-distance: bad value '0x10' (metres" +sky --sky-distance 0x10
rejects "--reflectance 0x0.8 (hex)" 2 "reflectance: bad value '0x0.8' (0 .. 1" +sky --reflectance 0x0.8
rejects "--step-fov 0x1 (hex)"    2 "step-fov: bad value '0x1' (degrees" +sky --step-fov 0x1
rejects "--wave 0.01,1,0x10 (hex)" 2 "wave: bad value '0.01,1,0x10' (AMPLITUDE" +sky --wave 0.01,1,0x10
rejects "--height 1e (no exponent)" 2 "height: bad value '1e' (metres" +sky --height 1e
rejects "--height 2m (junk after)" 2 "height: bad value '2m' (metres" +sky --height 2m
rejects "--height inf"            2 "height: bad value 'inf' (metres" +sky --height inf
rejects "--fov nan"               2 "fov: bad value 'nan' (1 .. 170)" +sky --fov nan
rejects "--time -inf"             2 "time: bad value '-inf' (seconds" +sky --time -inf
rejects "--wave 0.01,1,nan"       2 "wave: bad value '0.01,1,nan' (AMPLITUDE" +sky --wave 0.01,1,nan
rejects "--wave 0.01,,1,90 (empty field)" 2 "wave: bad value '0.01,,1,90' (field 2 is empty" \
	+sky --wave 0.01,,1,90
rejects "--wave 0.01,1,90, (empty last field)" 2 "wave: bad value '0.01,1,90,' (field 4 is empty" \
	+sky --wave 0.01,1,90,
rejects "--wave 0.01,1,1e308 (direction)" 2 \
	"wave: bad value '0.01,1,1e308' (direction and phase must be within 1e6 degrees" \
	+sky --wave 0.01,1,1e308
rejects "--wave 0.01,1,90,6e307 (phase)" 2 \
	"wave: bad value '0.01,1,90,6e307' (direction and phase must be within 1e6 degrees" \
	+sky --wave 0.01,1,90,6e307
printf 'wave = 0.01,,1,90\n' >"$W/emptyfield.scene"
rejects "scene file: an empty wave field" 1 \
	"$W/emptyfield.scene:1: wave: bad value '0.01,,1,90' (field 2 is empty" \
	+sky --scene "$W/emptyfield.scene"

# --help, --version and --list-options whose text cannot be written fail.
if [ -w /dev/full ]; then
	for o in help version list-options; do
		"$bin" --$o </dev/null >/dev/full 2>"$log/stderr"
		rc=$?
		[ "$rc" -eq 1 ] || because "exit $rc, want 1"
		[ "$(awk 'END { print NR }' "$log/stderr")" -eq 1 ] ||
			because "stderr has not one line"
		grep -q '^reflect: standard output: write error' "$log/stderr" ||
			because "stderr: $(first_err)"
		verdict "--$o >/dev/full: a write error"
	done
fi

# Every option of the table refuses a bad value, with the same message on
# the command line (exit 2) and from a scene file (exit 1, after FILE:1:);
# an option that belongs to one run is refused in a scene file.
while read -r o kind where hidden <&3; do
	bad=""
	if [ "$kind" = flag ]; then
		rejects "--$o=yes" 2 "reflect: option '--$o' takes no value" --$o=yes
		bad=maybe
		reason="$o: bad value 'maybe' (yes or no)"
	else
		bad=$(echo "$bad_values" | awk -v o="$o" '$1 == o { print $2 }')
		if [ -z "$bad" ]; then
			because "no bad value for --$o in tests/cli.sh's bad_values"
			verdict "--$o has a reject case"
			continue
		fi
		[ "$bad" = EMPTY ] && bad=""
		rejects "--$o '$bad'" 2 "reflect: $o: bad value '$bad' (" +sky --$o "$bad"
		reason=$(sed 's/^reflect: //' "$log/stderr")
	fi
	[ "$kind" = value ] &&
		rejects "--$o= (empty)" 2 "reflect: $o: bad value '' (" +sky --$o=
	f=$W/bad-$o.scene
	printf '%s = %s\n' "$o" "$bad" >"$f"
	if [ "$where" = cli ]; then
		rejects "scene file: $o = $bad" 1 "reflect: $f:1: $o: only on the command line" \
			+sky --scene "$f"
	else
		rejects "scene file: $o = $bad" 1 "reflect: $f:1: $reason" +sky --scene "$f"
		msg=$(cat "$log/stderr")
		[ "$msg" = "reflect: $f:1: $reason" ] ||
			because "'$msg' is not the command line's '$reason'"
		verdict "scene file: $o = $bad: the command line's message"
	fi
done 3<"$log/options"
for o in $(echo "$bad_values" | awk '{ print $1 }'); do
	grep -q "^$o " "$log/options" || because "--$o is not an option"
done
verdict "every bad_values row is an option's"

# ------------------------------------------------------ runtime errors: 1

rejects "--image missing file"    1 "$W/missing.png"          +out --image "$W/missing.png"
rejects "--image a directory"     1 "$W/dir.png"              +out --image "$W/dir.png"
rejects "--image a text file"     1 "$W/text.png"             +out --image "$W/text.png"
rejects "--image truncated PNG"   1 "$W/truncated.png"        +out --image "$W/truncated.png"
rejects "--image zero-width PNG"  1 "$W/zero-width.png"       +out --image "$W/zero-width.png"
rejects "--out in a missing dir"  1 "$box/missing/o.png"      --image "$sky" --out "$box/missing/o.png"
rejects "--out is a directory"    1 "$box/out"                --image "$sky" --out "$box/out"
rejects "--shore 10 --height 1.6 (above the vanishing line)" 1 "shore row 10" \
	+sky --shore 10 --height 1.6
rejects "--sky-distance -100 (behind the eye)"  1 "sky distance&-100" +sky --sky-distance -100
rejects "--scene missing file"    1 "$W/missing.scene"        +sky --scene "$W/missing.scene"
rejects "--scene bad line"        1 "$W/badline.scene:4"      +sky --scene "$W/badline.scene"
rejects "--scene bad value"       1 "$W/badvalue.scene:2&fov" +sky --scene "$W/badvalue.scene"
rejects "--height 1e-13: no sky gap" 1 "too close to the eye"   +sky --height 1e-13 --shore 400
rejects "--height 1e-30: Y = -H"   1 "too close to the eye"      +sky --height 1e-30 --shore 400

# Names of 4000 bytes: the message keeps the start of the name and its
# end, with the reason after it (err_set leaves out the middle instead).
pad() { printf "%0${2}d" 0 | tr 0 "$1"; }
deep=$W/deep
while [ $((${#deep} + 251)) -le 3780 ]; do deep=$deep/$(pad n 250); done
[ ${#deep} -lt 3779 ] && deep=$deep/$(pad n $((3779 - ${#deep})))
mkdir -p "$deep"
z=$(pad z 211) # $deep/$z.png is 4000 bytes
head="reflect: $W/deep/nnnnnnnnnn"
rejects "--image, a 4000-byte name: the reason survives" 1 \
	"$head&zzzzzzzzzz.png: No such file or directory" +out --image "$deep/$z.png"
rejects "--scene, a 4000-byte name: the reason survives" 1 \
	"$head&zzzzzzzzzz.scene: No such file or directory" +sky --scene "$deep/$z.scene"
rejects "--out, a 4000-byte name: the reason survives" 1 \
	"$head&zzzzzzzzzz.png: cannot create a temporary file: No such file or directory" \
	--image "$sky" --out "$deep/missing/$z.png"
printf 'fov = 60\nheight = -1\n' >"$deep/$z.scene"
rejects "scene file with a 4000-byte name: FILE:LINE and the reason" 1 \
	"$head&zzzzzzzzzz.scene:2: height: bad value '-1' (" +sky --scene "$deep/$z.scene"
rm -f "$deep/$z.scene"
# DIR/ plus a frame's name past PATH_MAX names the frame, not a cut name
long=$deep/$(pad y 250)/$(pad y $((4084 - ${#deep} - 252)))
mkdir -p "$long"
rejects "--out DIR/ whose frame names are too long" 1 \
	"$head&yyyy/frame-00000.png: File name too long" \
	--image "$sky" --out "$long/" --frames 1
rm -rf "$W/deep"

# A FIFO with no writer is refused at once, never waited on (a hang would
# end at the timeout and fail).
mkfifo "$W/fifo.png" "$W/fifo.scene"
for a in "--image $W/fifo.png" "--scene $W/fifo.scene"; do
	set -- $a
	[ "$1" = --scene ] && set -- "$@" --image "$sky"
	timeout 20 "$bin" "$@" --out "$out" </dev/null >/dev/null 2>"$log/stderr"
	rc=$?
	[ "$rc" -eq 1 ] || because "exit $rc, want 1"
	grep -q "not a regular file" "$log/stderr" || because "said: $(first_err)"
	verdict "$1 a FIFO with no writer: refused at once"
done
rejects "--scene unknown key"     1 "$W/badkey.scene:1&image" +sky --scene "$W/badkey.scene"

# A failed run must not touch an --out that already exists.
rejects "failure keeps an existing --out" 1 "sky distance" \
	--image "$sky" --out "$box/out/keep.png" --sky-distance -100
grep -qx 'keep me' "$box/out/keep.png" || because "keep.png was changed"
verdict "existing --out is unchanged"
rm -f "$box/out/keep.png"

# ------------------------------------------------------------ successes

for f in $formats; do
	case $f in *565) mode=565 ;; *) mode=exact ;; esac
	renders "fmt-$f" "$mode" --format "$f"
done
renders default         exact
renders reference       exact --renderer reference
renders accuracy-exact  exact --accuracy exact --preset breeze
renders accuracy-half   exact --accuracy half-rate --preset breeze
renders accuracy-first  exact --accuracy first-order --preset breeze
renders accuracy-both   exact --accuracy first-order-half-rate --preset choppy
renders accuracy-file   exact --scene "$W/accuracy.scene"
renders sphere          sphere --projection sphere
renders time            exact --time 1.5
renders preset-calm     exact --preset calm
renders preset-breeze   exact --preset breeze
renders preset-choppy   exact --preset choppy
renders example         exact --scene "$example"
renders calm-cli        exact --waves none
renders calm-file       exact --scene "$W/calm.scene"
renders fov45-cli       exact --waves none --fov 45
renders fov30-cli       exact --waves none --fov 30
renders fov45-override  exact --scene "$W/fov30.scene" --fov 45
renders wave-cli        exact --wave 0.01,1.7,80
renders wave-override   exact --scene "$W/waves.scene" --wave 0.01,1.7,80
renders wave-file       exact --scene "$W/onewave.scene"
renders eight-waves     exact --scene "$W/eightwaves.scene"
renders half-cw         exact --reflectance 0.5 --water-colour 203040
renders half-wc         exact --water-colour 203040 --reflectance 0.5
renders none-cw         exact --reflectance none --water-colour 203040
renders none-wc         exact --water-colour 203040 --reflectance none
renders colour-only     exact --water-colour 203040
renders fresnel-colour  exact --reflectance fresnel --water-colour 203040
renders half-cw-file    exact --scene "$W/half-cw.scene"
renders half-wc-file    exact --scene "$W/half-wc.scene"
renders none-cw-file    exact --scene "$W/none-cw.scene"
renders none-wc-file    exact --scene "$W/none-wc.scene"
renders none-file-cli   exact --scene "$W/none-cw.scene" --water-colour 203040
renders kiosk           exact --scene "$W/kiosk.scene"
# an eye 1 m back from where it looks: the near water reflects rays that
# leave the top of the picture (docs/model.md §5.8)
renders near-default    exact --distance 1
renders near-extend     exact --distance 1 --above extend
renders near-clamp      exact --distance 1 --above clamp
renders near-mirror     exact --distance 1 --above mirror
renders clamp           exact --above clamp

identical "default render is deterministic"          default fmt-xrgb8888
# The README's "after" picture is what the program draws today.
cp "$root/docs/images/after.png" "$log/readme-after.png"
identical "README's after.png is the default render"  default readme-after
identical "scene file waves=none == --waves none"     calm-file calm-cli
identical "--fov after --scene overrides the file"    fov45-override fov45-cli
differs   "... and --fov really changes the picture"  fov30-cli fov45-cli
identical "--wave replaces the scene file's waves"    wave-override wave-cli
identical "a file's wave lines replace the defaults"  wave-file wave-cli
differs   "--waves none differs from the default"     calm-cli default
identical "--preset calm is the default"              preset-calm default
differs   "--preset breeze differs from calm"         preset-breeze default
differs   "--preset choppy differs from breeze"       preset-choppy preset-breeze
differs   "--time moves the waves"                    time default
differs   "--projection sphere differs"               sphere default
identical "reflectance 0.5, colour: either order"      half-cw half-wc
identical "reflectance none, colour: either order"     none-cw none-wc
identical "... and none means untinted"                none-cw default
identical "a colour alone implies fresnel"             colour-only fresnel-colour
differs   "... which tints"                            colour-only default
differs   "reflectance 0.5 differs from fresnel"       half-cw colour-only
identical "a file's reflectance 0.5, colour: either order" half-cw-file half-wc-file
identical "... the same as on the command line"        half-cw-file half-cw
identical "a file's reflectance none, colour: either order" none-cw-file none-wc-file
identical "... the same as on the command line"        none-cw-file none-cw
identical "a file's none stays with a --water-colour"  none-file-cli none-cw
identical "--above extend is the default"              near-default near-extend
differs   "... and differs from clamp above the top"   near-extend near-clamp
differs   "--above mirror differs from extend"         near-mirror near-extend
differs   "--above mirror differs from clamp"          near-mirror near-clamp
identical "no ray leaves the top: every rule the same" clamp default

# The README shows data/example.scene: keep them the same.
if [ -f "$root/README.md" ] && [ -f "$example" ]; then
	while IFS= read -r line; do
		[ -z "$line" ] && continue
		grep -Fqx -e "$line" "$root/README.md" ||
			because "README lacks: $line"
	done <"$example"
else
	because "README.md or data/example.scene is missing"
fi
verdict "README shows data/example.scene verbatim"

# ------------------------------------------ the default eye on any screen

# chooses NAME NOTE IMAGE ARGS...: renders IMAGE (of WxH) with ARGS; exit
# 0, the one-line NOTE on stderr ('' for none), nothing on stdout, and an
# output of the image's size.  The render is kept as $log/NAME.png.
chooses() {
	name=$1 note=$2 img=$3
	shift 3
	run --image "$img" --out "$out" "$@"
	[ "$rc" -eq 0 ] || because "exit $rc"
	[ -s "$log/stdout" ] && because "wrote to stdout"
	if [ -z "$note" ]; then
		[ -s "$log/stderr" ] && because "stderr: $(first_err)"
	elif [ "$(cat "$log/stderr")" != "reflect: $note" ]; then
		because "stderr is not the one note: $(first_err)"
	fi
	if [ ! -f "$out" ]; then
		because "no output file"
	else
		[ "$(ihdr "$out")" = "$(ihdr "$img")" ] ||
			because "output is $(ihdr "$out"), want $(ihdr "$img")"
		mv "$out" "$log/$name.png"
	fi
	verdict "$name"
}

for s in $screens; do
	case $s in
	1280x720) h=2.99 ;;
	1280x800) h=4.12 ;;
	1366x768) h=3.44 ;;
	1920x1080) h=5.37 ;;
	3840x2160) h=7.76 ;;
	*) h="" ;;
	esac
	note=""
	[ -n "$h" ] && note="height 1.6 m cannot show a shore at row 264 on this $s screen; using height $h m"
	chooses "padded sky $s: default eye${h:+ at $h m}" "$note" "$W/sky$s.png"
done
msg=$(png sky "$W/sky1280x800.png" "$log/padded sky 1280x800: default eye at 4.12 m.png" "$sky_rows" 2>&1) ||
	because "$msg"
verdict "padded sky 1280x800: the sky kept, the water drawn"
chooses "padded 1280x800, --height 4.12" "" "$W/sky1280x800.png" --height 4.12
identical "the note's height is the very eye used" \
	"padded sky 1280x800: default eye at 4.12 m" "padded 1280x800, --height 4.12"
chooses "padded 1280x800, --distance 60: height chosen" \
	"height 1.6 m cannot show a shore at row 264 on this 1280x800 screen; using height 8.23 m" \
	"$W/sky1280x800.png" --distance 60
rejects "padded 1280x800, --height 1.6: refused" 1 \
	"invalid scene: shore row 264 is at or above the vanishing line" \
	--image "$W/sky1280x800.png" --out "$out" --height 1.6
rejects "padded 1280x800, height = 1.6 in a file: refused" 1 \
	"invalid scene: shore row 264 is at or above the vanishing line" \
	--image "$W/sky1280x800.png" --out "$out" --scene "$W/height.scene"
rejects "padded 1280x800, --shore 264 --height 2: refused" 1 \
	"invalid scene: shore row 264" \
	--image "$W/sky1280x800.png" --out "$out" --shore 264 --height 2
chooses "--shore 10: the height chosen for it" \
	"height 1.6 m cannot show a shore at row 10 on this 800x480 screen; using height 10.4 m" \
	"$sky" --shore 10
# no blank bottom: the default shore is the centre row; auto is an error
chooses "no blank bottom: the centre row" "" "$W/striped.png"
rejects "no blank bottom: --shore auto refused" 1 \
	"shore auto: the screen has no blank area" \
	--image "$W/striped.png" --out "$out" --shore auto

# ------------------------------------------------- JPEG and --fit

# picture NAME WxH ARGS...: exit 0, silent, one output PNG of WxH, kept
# as $log/NAME.png.
picture() {
	name=$1 size=$2
	shift 2
	if ran_clean "$@" --out "$out" --shore 12 --height 3; then
		[ "$(ihdr "$out")" = "$size" ] || because "output is $(ihdr "$out"), want $size"
		mv "$out" "$log/$name.png"
	fi
	verdict "$name"
}
picture "--image x.jpg: the EXIF-turned photo's size" 16x24 --image "$jpg"
picture "--image a JPEG named .png: by content" 16x24 --image "$W/photo.png"
identical "a JPEG is a JPEG whatever its name" \
	"--image x.jpg: the EXIF-turned photo's size" \
	"--image a JPEG named .png: by content"
for f in cover contain stretch none; do
	picture "--size 41x27 --fit $f" 41x27 --image "$jpg" --size 41x27 --fit "$f"
done
picture "--size 41x27: cover by default" 41x27 --image "$jpg" --size 41x27
identical "--fit cover is the default" "--size 41x27 --fit cover" \
	"--size 41x27: cover by default"
differs "--fit contain is not cover" "--size 41x27 --fit cover" \
	"--size 41x27 --fit contain"
picture "fit = contain in a scene file" 41x27 --image "$jpg" --size 41x27 \
	--scene "$W/contain.scene"
identical "the scene file's fit is --fit's" "--size 41x27 --fit contain" \
	"fit = contain in a scene file"
picture "--size of a PNG, --fit stretch" 41x27 --image "$sky" --size 41x27 --fit stretch
rejects "--fit square"            2 "fit: bad value 'square' (cover, contain, stretch or none)" \
	+sky --fit square
rejects "--size 41x27x3"          2 "size: bad value '41x27x3' (WIDTHxHEIGHT, each 1 .. 16384)" \
	+sky --size 41x27x3
rejects "--size 16385x2"          2 "size: bad value '16385x2'" +sky --size 16385x2
rejects "--image cut JPEG"        1 "$W/cut.jpg: truncated JPEG" +out --image "$W/cut.jpg"

# --frames N --out DIR/ writes N numbered PNGs, calm water too
mkdir "$box/frames"
run --image "$sky" --out "$box/frames/" --frames 3 --waves none
n=$(find "$box/frames" -name 'frame-*.png' | wc -l)
[ "$rc" -eq 0 ] || because "exit $rc"
[ "$n" -eq 3 ] || because "$n frames written, want 3"
verdict "--frames 3 --out DIR/ writes 3 PNGs (calm water)"
rm -rf "$box/frames"

# SIGUSR1: a PNG of the screen as shown in --snapshot-dir, one line on
# stderr, and the run goes on; into a directory that is missing, one line
# saying so, and the run goes on.  A long --image run of calm water stands
# in for a display: every frame it writes is the screen.
# Up to 30 s (a loaded machine) until the command in "$@" succeeds.
within() {
	n=0
	until "$@"; do
		n=$((n + 1))
		[ $n -le 300 ] || return 1
		sleep 0.1
	done
}
has_lines() { [ "$(wc -l <"$log/stderr")" -ge "$1" ]; }
snapshot_run() { # DIR: starts the run, sends SIGUSR1 once it draws
	rm -f "$box/live.png"
	"$bin" --image "$sky" --out "$box/live.png" --frames 1000000000 \
		--waves none --snapshot-dir "$1" >"$log/stdout" 2>"$log/stderr" &
	pid=$!
	within test -f "$box/live.png" || because "no frame written"
	kill -USR1 $pid
	within has_lines 1 || because "no line on stderr"
	sleep 0.3 # still running?
	kill -0 $pid 2>/dev/null || because "the run ended"
	kill -TERM $pid
	wait $pid
	rc=$?
	[ "$rc" -eq 0 ] || because "exit $rc"
	[ "$(wc -l <"$log/stderr")" -eq 1 ] ||
		because "stderr: $(head -c 300 "$log/stderr")"
}
mkdir "$box/snaps"
snapshot_run "$box/snaps"
snap=$(find "$box/snaps" -type f)
case $snap in
"$box/snaps/reflect-"[0-9]*-[0-9]*-1.png) ;;
*) because "the directory holds '$snap'" ;;
esac
[ "$(cat "$log/stderr")" = "reflect: snapshot: $snap" ] ||
	because "stderr: $(cat "$log/stderr")"
[ -n "$snap" ] && { png same "$snap" "$box/live.png" >/dev/null ||
	because "not the screen: $(png same "$snap" "$box/live.png")"; }
verdict "SIGUSR1: one PNG of the screen in --snapshot-dir, the run goes on"
snapshot_run "$box/missing"
grep -q "^reflect: snapshot: $box/missing/reflect-.*: No such file or directory\$" \
	"$log/stderr" || because "stderr: $(cat "$log/stderr")"
[ -e "$box/missing" ] && because "$box/missing was made"
verdict "SIGUSR1 into a missing directory: one line, the run goes on"
rm -rf "$box/snaps" "$box/live.png"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
