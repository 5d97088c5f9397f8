#!/bin/sh
# Instructions per water pixel of the Raspberry Pi builds, counted under
# qemu-user by the plugin of tools/icount/ (make report; docs/accuracy.md):
#
#   sh tools/icount.sh [BUILD_DIR]
#
# For each scene, on aarch64 (-cpu cortex-a72) and armhf (-cpu cortex-a7):
# build/ARCH/reflect-icount renders 1 frame and then 3 frames; the second
# count less the first, over 2 frames and the water pixels, is one frame's
# instructions per water pixel, per stage by function name (stage() below;
# "other" is the row loop, the dispatch and the C library).  The same for
# a plain gather of the same pixels through a precomputed index and for a
# memcpy of their bytes.  Counts are of executed guest instructions, the
# same on every run; an emulator's instruction is not a cycle, so these say
# what the code asks of a Pi's core, not how fast it goes.  Markdown on
# stdout: the table, then the goals with the measured value of each.  The
# counts by function stay in BUILD_DIR/icount/.
set -u
B=${1:-build}
cd "$(dirname "$0")/.." || exit 1
W=$B/icount
mkdir -p "$W" || exit 1

# name, size, then reflect-icount's scene options
scenes() {
	cat <<EOF2
breeze 1920x1080 --preset breeze
default-calm 1920x1080
breeze-fresnel 1920x1080 --preset breeze --reflectance fresnel
waves-none 1920x1080 --waves none
steep 800x480 --waves none --wave 0.015,1.0,80 --wave 0.008,0.5,130
sphere 800x480 --projection sphere
EOF2
}

# The stage a function's instructions count to, by its name
# (src/render/fixed/, src/render/slopes*.c, src/render/gather.c).
stage_awk='
function stage(f) {
	if (f == "row_hash") return "hash"
	if (f ~ /fresnel|^fz_/) return "fresnel"
	if (f ~ /^slopes/) return "slopes"
	if (f ~ /^gather_|^blend_/) return "gather"
	if (f ~ /^rfixed_|^rect_row$|^geometry_|^fast_setup$|^sphere_|^fx_/)
		return "geometry"
	return "other"
}'

# One run, into $W/DIR-RUN-FRAMES.count and .out:
#   run DIR QEMU CPU RUN FRAMES OPTIONS...
run() {
	r=$W/$1-$4-$5 rdir=$1 rqemu=$2 rcpu=$3 rn=$5
	shift 5
	"$rqemu" -cpu "$rcpu" -plugin "build/icount.so,syms=$W/$rdir.syms,out=$r.count" \
		"build/$rdir/reflect-icount" --frames "$rn" "$@" >"$r.out" 2>&1
}

# Per frame and water pixel, by function and by stage, of a pair of runs:
# prints "geometry slopes fresnel gather hash other total".
per_pixel() {
	f1=$1 f3=$2 water=$3 funcs=$4
	awk -v water="$water" -v funcs="$funcs" "$stage_awk"'
		FNR == 1 { next }
		{ v = $1; f = $2 }
		$1 == "outside" { v = $2; f = "(no symbol)" }
		FNR == NR { c1[f] = v; next }
		{ d = (v - c1[f]) / 2 / water; delete c1[f]; add(f, d) }
		END {
			for (f in c1) add(f, -c1[f] / 2 / water)
			printf "%.2f %.2f %.2f %.2f %.2f %.2f %.2f\n", s["geometry"],
			       s["slopes"], s["fresnel"], s["gather"], s["hash"],
			       s["other"], tot
		}
		function add(f, d) {
			s[stage(f)] += d
			tot += d
			if (d > 0.005 || d < -0.005)
				printf "%8.3f %s\n", d, f | ("sort -rn >" funcs)
		}' "$f1" "$f3"
}

# Totals only: instructions per frame and water pixel of a pair of runs.
total_pp() {
	awk -v water="$3" 'FNR == 1 { t[++n] = $2 }
		END { printf "%.2f\n", (t[2] - t[1]) / 2 / water }' "$1" "$2"
}

# One architecture: lines "ARCH SCENE SIZE WATER g s f ga h o total gather memcpy".
#   arch TRIPLET DIR QEMU-ARCH CPU
arch() {
	cross=$1 dir=$2 qemu=qemu-$3 cpu=$4
	if ! MAKEFLAGS="" make -j1 CROSS="$cross" "build/$dir/reflect-icount" \
		>"$W/$dir-build.log" 2>&1; then
		echo "$dir: make CROSS=$cross failed: $W/$dir-build.log" >&2
		return 1
	fi
	"$cross-nm" -S --defined-only "build/$dir/reflect-icount" >"$W/$dir.syms" || return 1
	scenes | while read -r name size opts; do
		for n in 1 3; do
			for what in "" gather memcpy; do
				rname=$name${what:+-$what}
				# shellcheck disable=SC2086 # the options split on spaces, on purpose
				if ! run "$dir" "$qemu" "$cpu" "$rname" "$n" --size "$size" $opts \
					${what:+--baseline $what}; then
					echo "$dir $rname: $(tail -n 1 "$W/$dir-$rname-$n.out")" >&2
					exit 1
				fi
			done
		done
		water=$(sed -n 's/^water //p' "$W/$dir-$name-1.out")
		p="$W/$dir-$name"
		echo "$dir $name $size $water $(per_pixel "$p-1.count" "$p-3.count" "$water" "$p.funcs")" \
			"$(total_pp "$p-gather-1.count" "$p-gather-3.count" "$water")" \
			"$(total_pp "$p-memcpy-1.count" "$p-memcpy-3.count" "$water")"
	done
}

# The section without figures, and why (make report goes on).
not_measured() {
	echo "## Instructions per water pixel on the Raspberry Pi builds"
	echo
	echo "Not measured: $1"
	exit 0
}

for q in aarch64 arm; do
	if ! command -v "qemu-$q" >/dev/null 2>&1 ||
		! "qemu-$q" -h 2>/dev/null | grep -q -- '^-plugin'; then
		not_measured "no qemu-$q that loads plugins (Debian's qemu-user; the -static one does not)."
	fi
done
if ! MAKEFLAGS="" make build/icount.so >"$W/plugin.log" 2>&1; then
	not_measured "the plugin does not build ($W/plugin.log)."
fi
arch aarch64-linux-gnu aarch64 aarch64 cortex-a72 >"$W/aarch64.dat" &
a=$!
arch arm-linux-gnueabihf armhf arm cortex-a7 >"$W/armhf.dat" &
h=$!
ok=0
wait $a || ok=1
wait $h || ok=1
if [ $ok -ne 0 ]; then
	not_measured "a run failed (see $W/)."
fi

cat "$W/aarch64.dat" "$W/armhf.dat" >"$W/all.dat"
cat <<EOF2
## Instructions per water pixel on the Raspberry Pi builds

Counted $(date -u +%Y-%m-%d) by \`sh tools/icount.sh\` (which \`make report\` runs),
$(qemu-aarch64 --version | head -n 1).

The Pi builds (\`make CROSS=aarch64-linux-gnu\`,
\`make CROSS=arm-linux-gnueabihf\`, static)
under Debian's qemu-user as a Cortex-A72 (\`-cpu cortex-a72\`, a Pi 4)
and a Cortex-A7 (\`-cpu cortex-a7\`, a Pi 2), with the
instruction-counting plugin of tools/icount/, one thread.
\`build/ARCH/reflect-icount\` renders 1 frame, then 3 frames, each 1/60 s
after the one before and every row written (no row left as it was for
being unchanged, as reflect-bench times them, so the row hash runs on
every row: what it costs in the first frames after a row starts changing,
and every 32nd frame after); the second count less the first, over 2
frames and W x (S - shore row) water pixels, is one frame's executed
instructions per water pixel.  Each function's count goes to a stage by
its name: geometry the fixed engine's rfixed_* and rect_row, slopes
slopes_*, Fresnel *fresnel*, gather gather_* (with the blend), row hash
row_hash, other the row loop, the dispatch and the C library.  *plain
gather* and *memcpy* are reflect-bench's baselines, counted the same way
on the same pixels; *x gather* is the total over the plain gather.
default-calm is the default preset (calm, small waves); waves-none has
no waves; steep is waves-none plus the two waves 0.015,1.0,80 and
0.008,0.5,130.  The counts are the same on every run (the tool reads no
clock); an emulated instruction is not a cycle, so they say how much work
each stage asks of the core, not how fast it goes.

EOF2
echo "| build | scene | water px | geometry | slopes | Fresnel | gather | row hash | other | total | plain gather | memcpy | x gather |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
awk '{ printf "| %s | %s %s | %d | %s | %s | %s | %s | %s | %s | **%s** | %s | %s | %.2f |\n",
	$1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $11 / $12 }' "$W/all.dat"
echo
echo "The goals, against these figures:"
echo
echo "| goal (instructions per water pixel, 1920x1080) | measured | |"
echo "|---|---|---|"
awk 'function goal(what, v, ok) {
		printf "| %s | %.2f | %s |\n", what, v, ok ? "met" : "not met"
	}
	{ tot[$1, $2] = $11; hash[$1, $2] = $9; gat[$1, $2] = $12 }
	END {
		goal("aarch64 breeze: total <= 35", tot["aarch64", "breeze"], tot["aarch64", "breeze"] <= 35)
		goal("armhf breeze: total <= 45", tot["armhf", "breeze"], tot["armhf", "breeze"] <= 45)
		split("aarch64 armhf", a, " ")
		for (k = 1; k <= 2; k++) {
			d = tot[a[k], "breeze-fresnel"] - tot[a[k], "breeze"]
			goal(a[k] " Fresnel: adds <= 15 over breeze", d, d <= 15)
		}
		for (k = 1; k <= 2; k++) {
			r = tot[a[k], "waves-none"] / gat[a[k], "waves-none"]
			goal(a[k] " waves none: <= 1.5 x the plain gather (ratio)", r, r <= 1.5)
		}
		for (k = 1; k <= 2; k++)
			goal(a[k] " breeze: row hash < 1", hash[a[k], "breeze"], hash[a[k], "breeze"] < 1)
	}' "$W/all.dat"
