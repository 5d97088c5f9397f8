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
# memcpy of their bytes.  Then, per build scene, the table builds
# (reflect-icount --build: a fresh render_new, a button step that keeps
# the shore row and one that moves it), 3 builds less 1, over 2.  Counts
# are of executed guest instructions, the same on every run; an
# emulator's instruction is not a cycle, so these say what the code asks
# of a Pi's core, not how fast it goes.  Markdown on stdout: the table,
# then the goals with the measured value of each, then frames of each of
# reflect-bench's scenes over 2 and 4 render threads, counted per thread
# (the plugin's vcpus=on), twice, then the table builds and their goals.
# The counts by function stay in BUILD_DIR/icount/.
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

# name, size, then the scene options of the table builds
build_scenes() {
	cat <<EOF2
800x480 800x480 --preset breeze
1920x1080 1920x1080 --preset breeze
1920x1080-flat 1920x1080 --waves none
3840x2160 3840x2160 --preset breeze
EOF2
}

# The stage a function's instructions count to, by its name
# (src/render/fixed/, src/render/slopes*.c, src/render/gather.c).
stage_awk='
function stage(f) {
	if (f == "row_gen_for") return "hash"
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

# The scenes counted per render thread: reflect-bench's (tools/bench.c),
# as name, size, then reflect-icount's scene options.
thread_scenes() {
	cat <<EOF2
1920x1080 1920x1080 --preset breeze
1920x1080-calm 1920x1080 --preset calm
flat 800x480 --waves none
gentle 800x480 --preset breeze
steep 800x480 --waves none --wave 0.015,1.0,80 --wave 0.008,0.5,130 --wave 0.004,0.3,40
grazing 800x480 --preset breeze --height 0.3 --distance 200
far-shore 800x480 --preset breeze --height 2 --sky-distance 20000
sphere 800x480 --preset breeze --projection sphere --fov 120
EOF2
}

# One scene on NT render threads, counted per thread: prints "MAIN-ONLY T0
# T1 ..." (instructions per frame).  T0 is the main thread, which also
# renders.  Which thread takes which rows changes from run to run, so the
# threads' counts are a run of 3 frames less a run of none, over 3 (only
# the setup differs between those two runs).  MAIN-ONLY is the main
# thread's part in functions no other thread ran, the dispatch and the
# frame's setup, and in the pool's own loop over row chunks, pool_rows,
# which every thread runs: a run of 3 frames less one of 1, over 2, so
# that the first frame's allocations are not counted.
#   thread_pair DIR QEMU CPU NAME NT RUN SIZE OPTIONS...
thread_pair() {
	tdir=$1 tqemu=$2 tcpu=$3 tr=$W/$1-threads-$4-$5-$6 tnt=$5 tsize=$7
	shift 7
	for n in 0 1 3; do
		"$tqemu" -cpu "$tcpu" -plugin "build/icount.so,syms=$W/$tdir.syms,out=$tr-$n.count,vcpus=on" \
			"build/$tdir/reflect-icount" --frames "$n" --size "$tsize" "$@" \
			--threads "$tnt" >"$tr-$n.out" 2>&1 || return 1
	done
	awk -v nt="$tnt" '
		FNR == 1 { run++ }
		$1 != "vcpu" || $3 == "total" { next }
		{ f = $4; for (i = 5; i <= NF; i++) f = f " " $i
		  c[run, $2, f] = $3; seen[$2, f] = 1 }
		END {
			for (key in seen) {
				split(key, kf, SUBSEP)
				d = (c[3, kf[1], kf[2]] - c[1, kf[1], kf[2]]) / 3
				t[kf[1]] += d
				if (kf[1] > 0 && d > 0) worker[kf[2]] = 1
			}
			for (key in seen) {
				split(key, kf, SUBSEP)
				if (kf[1] == 0 && (!(kf[2] in worker) || kf[2] ~ /^pool_rows/))
					main += (c[3, 0, kf[2]] - c[2, 0, kf[2]]) / 2
			}
			printf "%d", main
			for (i = 0; i < nt; i++) printf " %d", t[i]
			printf "\n"
		}' "$tr-0.count" "$tr-1.count" "$tr-3.count"
}

# Each of thread_scenes on 2 and on 4 render threads, 2 runs each: lines
# "ARCH SCENE SIZE THREADS RUN MAIN-ONLY T0 T1 ...".
#   thread_split DIR QEMU CPU
thread_split() {
	thread_scenes | while read -r name size opts; do
		for nt in 2 4; do
			for k in 1 2; do
				# shellcheck disable=SC2086 # the options split on spaces, on purpose
				c=$(thread_pair "$1" "$2" "$3" "$name" "$nt" "$k" "$size" $opts) ||
					exit 1
				echo "$1 $name $size $nt $k $c"
			done
		done
	done
}

# Totals only: instructions per frame and water pixel of a pair of runs.
total_pp() {
	awk -v water="$3" 'FNR == 1 { t[++n] = $2 }
		END { printf "%.2f\n", (t[2] - t[1]) / 2 / water }' "$1" "$2"
}

# One table build of each kind per build scene, in instructions: lines
# "ARCH SCENE SIZE FRESH STEP SHORE".
#   builds DIR QEMU CPU
builds() {
	build_scenes | while read -r name size opts; do
		line="$1 $name $size"
		for kind in fresh step shore; do
			for n in 1 3; do
				# shellcheck disable=SC2086 # the options split on spaces, on purpose
				if ! run "$1" "$2" "$3" "build-$name-$kind" "$n" --size "$size" \
					--build "$kind" $opts; then
					echo "$1 build $name $kind: $(tail -n 1 "$W/$1-build-$name-$kind-$n.out")" >&2
					exit 1
				fi
			done
			line="$line $(awk 'FNR == 1 { t[++n] = $2 }
				END { printf "%d", (t[2] - t[1]) / 2 }' \
				"$W/$1-build-$name-$kind-1.count" "$W/$1-build-$name-$kind-3.count")"
		done
		echo "$line"
	done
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
if ! { thread_split aarch64 qemu-aarch64 cortex-a72 && thread_split armhf qemu-arm cortex-a7; } \
	>"$W/threads.dat"; then
	not_measured "a run on 4 threads failed (see $W/*-threads*.out)."
fi
if ! { builds aarch64 qemu-aarch64 cortex-a72 && builds armhf qemu-arm cortex-a7; } \
	>"$W/builds.dat"; then
	not_measured "a table build run failed (see $W/*-build-*.out)."
fi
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
being unchanged, as reflect-bench times them; the check of whether a row
can be left, render.c's row_gen_for, still runs on every row); the
second count less the first, over 2
frames and W x (S - shore row) water pixels, is one frame's executed
instructions per water pixel.  Each function's count goes to a stage by
its name: geometry the fixed engine's rfixed_* and rect_row, slopes
slopes_*, Fresnel *fresnel*, gather gather_* (with the blend), row hash
row_gen_for (a comparison a row since rows are left by what they are
computed from, no longer a hash of their pixels), other the row loop,
the dispatch and the C library.  *plain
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
echo
cat <<EOF2
Each of reflect-bench's scenes on 2 and on 4 render threads (\`--threads
N\`, the render pool of reflect; a Pi 4 or Zero 2 W has 4 cores), counted
per guest thread (qemu-user's vCPU; the plugin's \`vcpus=on\`), every row
written: a run of 3 frames less a run of none, over 3.  Thread 0 is the
main thread, which dispatches and renders too; *main only* is its part in
functions no other thread ran (the dispatch, the frame's setup, the
handshake) and in the pool's loop that takes the next chunk of rows (3
frames less 1, over 2).  The threads take chunks of rows as they come
free, so which thread renders which rows follows how the host ran the
emulated threads (here: on a machine of $(nproc) cores, with whatever else
ran): two runs of each.  The *busiest share* is the busiest thread's part
of the total (ideal 1/2 and 1/4); the *bound*, the total over the busiest
thread, is the speed-up the cores could have given if instructions were
time.  Counted $(date -u +%Y-%m-%d):

EOF2
echo "| build | scene | threads | thread 0 (main) | of it main only | threads 1... | total | busiest share | bound (total / busiest) |"
echo "|---|---|---|---|---|---|---|---|---|"
awk 'function range(a, b) { return a == b ? a : (a < b ? a "-" b : b "-" a) }
	{ key = $1 " " $2 " " $3 " " $4; r = $5
	  tot = 0; mx = 0; others = ""
	  for (i = 7; i <= NF; i++) { tot += $i; if ($i > mx) mx = $i }
	  for (i = 8; i <= NF; i++) others = others (i > 8 ? " / " : "") $i
	  if (r == 1) order[++n] = key
	  m[key, r] = $6; t0[key, r] = $7; o[key, r] = others; all[key, r] = tot
	  sh[key, r] = sprintf("%.3f", mx / tot); bd[key, r] = sprintf("%.2f", tot / mx) }
	END {
		for (k = 1; k <= n; k++) {
			x = order[k]; split(x, f, " ")
			printf "| %s | %s %s | %s | %s | %s | %s | %s | %s | **%s** |\n",
			       f[1], f[2], f[3], f[4],
			       range(t0[x, 1], t0[x, 2]), range(m[x, 1], m[x, 2]),
			       o[x, 1] " (run 1); " o[x, 2] " (run 2)",
			       range(all[x, 1], all[x, 2]), range(sh[x, 1], sh[x, 2]),
			       range(bd[x, 1], bd[x, 2])
		}
	}' "$W/threads.dat"
echo
echo "Table builds, counted the same way (\`reflect-icount --build\`, 3 builds"
echo "less 1, over 2): a fresh renderer (render_new, and render_free of the one"
echo "before), a button step that keeps the shore row (the eye 1.05 times higher"
echo "and back, render_renew: the saved sky and its virtual rows taken over) and"
echo "one that moves it (the same steps with the sky plane held at y = H: the sky"
echo "saved and its virtual rows filled again).  Instructions per build, millions:"
echo
echo "| build | scene | fresh | step | shore-moving step |"
echo "|---|---|---|---|---|"
awk '{ printf "| %s | %s | %.2f | %.2f | %.2f |\n", $1, $2 == $3 ? $2 : $2 " " $3,
	$4 / 1e6, $5 / 1e6, $6 / 1e6 }' "$W/builds.dat"
echo
echo "| goal (instructions per table build, 1920x1080) | measured, millions | |"
echo "|---|---|---|"
awk '$1 == "aarch64" && ($2 == "1920x1080" || $2 == "1920x1080-flat") {
		split("fresh step shore-moving", k, " ")
		for (i = 1; i <= 3; i++)
			printf "| aarch64 %s %s: <= 10 M | %.2f | %s |\n", $2,
			       k[i] (i == 3 ? " step" : ""), $(i + 3) / 1e6,
			       $(i + 3) <= 10e6 ? "met" : "not met"
	}' "$W/builds.dat"
