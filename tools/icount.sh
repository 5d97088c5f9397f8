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
# then the goals with the measured value of each, then one frame of
# 1920x1080 breeze over 4 render threads, counted per thread (the
# plugin's vcpus=on), twice, then the table builds and their goals.  The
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

# One frame of 1920x1080 breeze on 4 render threads, counted per thread,
# for each of 2 runs: lines "ARCH RUN T0 T1 T2 T3 MAIN-ONLY" (instructions
# per frame; T0 the main thread, which also renders band 0; MAIN-ONLY its
# part in functions no other thread ran in those frames: the dispatch and
# the frame's setup).
#   split DIR QEMU CPU
thread_split() {
	for k in 1 2; do
		for n in 1 3; do
			r=$W/$1-threads$k-$n
			"$2" -cpu "$3" -plugin "build/icount.so,syms=$W/$1.syms,out=$r.count,vcpus=on" \
				"build/$1/reflect-icount" --frames "$n" --size 1920x1080 \
				--preset breeze --threads 4 >"$r.out" 2>&1 || return 1
		done
		awk -v arch="$1" -v run="$k" '
			$1 != "vcpu" || $3 == "total" { next }
			{ f = $4; for (i = 5; i <= NF; i++) f = f " " $i
			  d[$2, f] += (FNR == NR ? -$3 : $3) / 2; seen[$2, f] = 1 }
			END {
				for (key in seen) {
					split(key, kf, SUBSEP)
					t[kf[1]] += d[key]
					if (kf[1] > 0 && d[key] > 0) worker[kf[2]] = 1
				}
				for (key in seen) {
					split(key, kf, SUBSEP)
					if (kf[1] == 0 && !(kf[2] in worker)) main += d[key]
				}
				printf "%s %s %d %d %d %d %d\n", arch, run, t[0], t[1], t[2], t[3], main
			}' "$W/$1-threads$k-1.count" "$W/$1-threads$k-3.count"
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
echo "One frame of 1920x1080 breeze on 4 render threads (\`--threads 4\`, the"
echo "render pool of reflect, one band of rows each; a Pi 4 or Zero 2 W has 4"
echo "cores), counted per guest thread (qemu-user's vCPU; the plugin's"
echo "\`vcpus=on\`) the same way: 3 frames less 1, over 2.  Thread 0 is the main"
echo "thread, which dispatches and renders band 0; *main only* is its part in"
echo "functions no other thread ran (the dispatch, the frame's setup, the"
echo "handshake).  The bound is the total over the busiest thread: the speed-up"
echo "4 cores could give at best if instructions were time.  Two runs, $(date -u +%Y-%m-%d):"
echo
echo "| build | thread 0 (main) | of it main only | thread 1 | thread 2 | thread 3 | total | busiest share | bound (total / busiest) |"
echo "|---|---|---|---|---|---|---|---|---|"
awk 'function cell(a, i,  lo, hi) {
		lo = v[a, 1, i]; hi = v[a, 2, i]
		if (lo > hi) { lo = hi; hi = v[a, 1, i] }
		return lo == hi ? lo : lo "-" hi
	}
	{ for (i = 3; i <= 7; i++) v[$1, $2, i] = $i
	  tot = $3 + $4 + $5 + $6; mx = $3
	  for (i = 4; i <= 6; i++) if ($i > mx) mx = $i
	  sh[$1, $2] = mx / tot; bd[$1, $2] = tot / mx; v[$1, $2, 8] = tot
	  if ($2 == 1) order[++n] = $1 }
	END {
		for (k = 1; k <= n; k++) {
			a = order[k]
			s1 = sprintf("%.3f", sh[a, 1]); s2 = sprintf("%.3f", sh[a, 2])
			b1 = sprintf("%.2f", bd[a, 1]); b2 = sprintf("%.2f", bd[a, 2])
			printf "| %s | %s | %s | %s | %s | %s | %s | %s | **%s** |\n", a,
			       cell(a, 3), cell(a, 7), cell(a, 4), cell(a, 5), cell(a, 6),
			       cell(a, 8), s1 == s2 ? s1 : s1 "-" s2, b1 == b2 ? b1 : b1 "-" b2
			for (i = 3; i <= 8; i++) if (v[a, 1, i] != v[a, 2, i]) differ = 1
		}
		print ""
		if (differ)
			print "The split differs between the two runs (where a thread waits on a lock depends on scheduling): ranges over both."
		else
			print "The two runs counted the same per thread."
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
