#!/bin/sh
# make report: runs reflect-bench and writes docs/accuracy.md with a plot
# of error against time per frame (docs/accuracy.png, by gnuplot), and the
# instruction counts of the Raspberry Pi builds (tools/icount.sh).
# Usage: sh tools/report.sh BUILD_DIR
set -eu
B=${1:-build}
cd "$(dirname "$0")/.."
mkdir -p docs
"$B/reflect-bench" --data "$B/bench.dat" >"$B/bench.md"
sh tools/icount.sh "$B" >"$B/icount.md"
# The claim on random scenes; its failures are figures too, not a stop.
"$B/reflect-accuracy" >"$B/accuracy.md" || true

# Error (mean and p99, px) against frame time (ms) for the 800x480 scenes.
if command -v gnuplot >/dev/null 2>&1; then
	awk '$1 == "800x480" || $1 == "gentle" || $1 == "steep" || $1 == "grazing" || $1 == "far-shore" || $1 == "sphere"' "$B/bench.dat" >"$B/plot.dat"
	plots=""
	# a colour and a shape each: the accuracy settings are squares,
	# triangles and diamonds
	for sp in reference:7:#9400d3 fixed:7:#009e73 fixed-cos12:7:#56b4e9 \
		fixed-cos10:7:#e69f00 fixed-cos8:7:#f0e442 \
		fixed-half-rate:5:#0072b2 fixed-first-order:9:#d55e00 \
		fixed-first-order-half-rate:13:#000000 float:7:#cc79a7; do
		s=${sp%%:*} pc=${sp#*:}
		awk -v s="$s" '$2 == s' "$B/plot.dat" >"$B/plot-$s.dat"
		plots="$plots${plots:+, }\"$B/plot-$s.dat\" using 6:(\$3>0?\$3:1e-5) with points pt ${pc%%:*} ps 1.4 lc rgb \"${pc#*:}\" title \"$s\""
	done
	gnuplot <<GP
set terminal pngcairo size 900,560 noenhanced font ",11"
set output "docs/accuracy.png"
set title "Sample error against time per frame: six 800x480 scenes, one core"
set xlabel "time per frame, ms (log scale)"
set ylabel "mean error against the reference, px (log; 0 drawn at 1e-5)"
set logscale xy
set key outside right top title "renderer"
set grid
plot $plots
GP
fi

cpu=$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')
{
	cat <<EOF2
# Accuracy and speed

Made by \`make report\` (tools/report.sh, which runs \`build/reflect-bench\`);
rerun it to get the figures of your own machine.  This run: $(date -u +%Y-%m-%d),
$cpu, $(nproc) cores, one thread per renderer.

**What is measured.**  For each scene and each renderer or accuracy setting:
the distance, in pixels, between the sky pixel a water pixel shows and the
one the double-precision reference shows (mean, 99th percentile, maximum),
the share of water pixels within 1 px and the share whose sample differs at
all; pixels where the reference itself took a fallback or a clamp
(s_y <= 0, a dive to the shore, above the screen, a position outside the
saved sky) are *excluded* from mean/p99/max, since the model has no
well-conditioned answer there (their share is given).  The *conditioning*
(docs/model.md §10.3) is how far the reference's own sample moves, per
axis, when the slopes are off by as much as the table engines' rounding
lets them be (p99 over the water, px): large values mark pixels where any
finite precision shows.

**Times** are the median of repeated frames; *x memcpy* and *x gather*
divide by a plain memcpy of the water region's bytes and by a plain gather
of the same pixels through a precomputed index, both measured in the same
run on the same buffers, so the ratios hold on other machines; *x
reference* is the reference's time over the renderer's.  *build ms* is the
table build per viewpoint (what a held button costs per step; a 60 Hz
frame is 16.7 ms).  *fixed-cosN* uses a cosine table of 2^N entries;
*fixed-half-rate*, *fixed-first-order* and *fixed-first-order-half-rate*
are the fixed renderer's coarser settings (\`--accuracy\`, docs/model.md
§10.7: the slopes at every second pixel, the sample position linear in
the slopes, both), measured up to 1920x1080.

## Headline figures

EOF2
	grep '^- ' "$B/bench.md"
	cat <<EOF2

## Scenes

EOF2
	sed -n '1,/^$/p' "$B/bench.md"
	cat <<EOF2

![error against time per frame](accuracy.png)

## What each scene pays for

The fixed renderer with its stage timers on (they cost a little, so the
frame times here are a bit above the table's): time per frame in each
stage, whether normals were computed at all, the share of pixels on the
fast path (rectilinear rows whose every intermediate provably fits 32-bit
lanes), the share on the exact path in SIMD lanes (its AVX-512 kernel;
the exact path's other pixels, sphere rows and those that fall back or
saturate a ratio, and every pixel of it on other kernel sets, run in C), whether anything was blended, and
how many rows a second render of the same frame left untouched (their
pixels were already right).
EOF2
	sed -n '/^| scene (fixed renderer)/,/^$/p' "$B/bench.md"
	cat <<EOF2

## Table builds against the frame budget

What a new viewpoint costs the fixed renderer before its first frame,
against a 60 Hz frame (16.7 ms): a fresh build (\`render_new\`), a button
step that keeps the shore row (the eye 1.05 times higher and back,
\`render_renew\`: the saved sky and its virtual rows are taken over), and
one that moves it (the same steps with the sky plane held at y = H: the
sky is saved and its virtual rows, docs/model.md §5.8, filled again);
medians of 9.  *-*: the steps leave the shore row where it was, or no
such view.

EOF2
	sed -n '/^| table build (fixed renderer)/,/^$/p' "$B/bench.md"
	cat <<EOF2

## Two render threads against one

The speed-up of the render pool of reflect (\`--threads 2\` against
\`--threads 1\`, the fixed renderer, every row written) on each scene:
the median time per frame of each, measured in the same run, frames of
the two taken in turn, and the ratio of the medians.  The threads take
chunks of rows from one counter as they come free; *same bytes* says
whether the two wrote the same frame (they must).  On a machine whose
cores other work shares too, the second thread is often not running when
it is woken: these ratios say what this machine gave, on this day; the
instruction counts per thread below say how evenly the work was split.

EOF2
	sed -n '/^| scene (2 threads over 1/,/^$/p' "$B/bench.md"
	cat "$B/icount.md"
	cat <<EOF2

## Stiff and extreme cases

These run in the test suite too (tests/test_render.c), under ASan and
UBSan: nothing is written outside the water, every sample lies in the saved
sky, and where the case is well-conditioned the fast renderers keep the
bound below.  Where it is not (grazing rays, huge distances), the
conditioning column says how ill-conditioned, rather than hiding it.
EOF2
	sed -n '/^| extreme case/,$p' "$B/bench.md"
	cat <<EOF2

## The sky above the top edge

What \`--above\` costs (docs/model.md §5.8): an eye 1 m back on the
800x480 sky, whose near water samples the virtual rows above it under
\`extend\` (the default) and \`mirror\`, against \`clamp\`; and 1920x1080
with the default eye, whose bottom rows reach above the top, under the
default and \`clamp\`.  The frame is one gather under every rule; *build
ms* includes filling the virtual rows.

EOF2
	head -n 2 "$B/bench.md"
	grep -E '^\| (near-(clamp|extend|mirror)|1920x1080(-clamp)?) [0-9]' "$B/bench.md" |
		grep -E '\| (fixed|float) \|'
	cat <<EOF2

## Random scenes: the claim

The claim of docs/model.md §10.4, checked by \`make check\` (the accuracy
group, tools/accuracy.c): at every water pixel outside the exclusions, the
error per axis, max(|di|, |dj|), is at most 1 px where the conditioning c
is below 1 px, and at most c + 1 px everywhere; the fixed renderer's
coarser settings are held to their own form of it (docs/model.md §10.7:
c over a box widened by the half rate's slope error, plus the first
order's bound per row).  This run's scenes (sizes
2 to 2000 each way, both projections, 0 to 8 waves, extreme heights,
distances, fovs and times; scene k under the rule clamp, extend or mirror
of docs/model.md §5.8 by k mod 3, each renderer's sample read as the
index of the saved sky's pixel or virtual row it shows; scenes larger than
20000 pixels on a stride of 20000 of them):

EOF2
	sed -n '/^Scenes until/p' "$B/accuracy.md"
	sed -n '/^| random scenes/,$p' "$B/accuracy.md" | grep -v '^[0-9]* passed'
	echo
	echo "Scenes and pixels that break the claim in this run:"
	echo
	grep -E '^(scene|FAIL|not ok)' "$B/accuracy.md" | sed 's/^/    /' |
		grep . || echo "    none"
	cat <<EOF2

## The bound on the named scenes

On every named scene above the fixed-point renderer's sample is within
1 px of the reference's on at least 99.5 % of the water pixels and within
2 px on all pixels outside fallbacks and clamps (tests/test_fixed.c and
tests/test_render.c enforce it there; random scenes break it at
ill-conditioned pixels, as the claim above allows).  The error comes from
the cosine table (see src/render/fixed/fx.h: about 2 F A K 2e-4 px for a
wave of steepness A K on a screen of focal length F pixels) and from
samples whose exact position lies within rounding of a pixel edge.

## Why each fast path exists

Measured once each, when the path was written, on the development machine
(x86-64, one core); the code's comments say why a path is shaped as it is,
and these are the figures behind them.  Rerun \`make report\` for today's.

| path | scene | with it | without it |
| --- | --- | --- | --- |
| table engines' slopes and geometry (render/slopes.c, render/fixed/) | 1920x1080 breeze, 1.04 M water pixels | slopes 0.4 ms + geometry 1.0 ms a frame (AVX-512; geometry 1.95 ms with AVX2) | 17.7 ms, the per-pixel exact path alone |
| Fresnel kernels (render/fixed/fresnel.c, kernels_*.c) | 800x480 breeze, 192000 water pixels | 0.29 ms AVX-512, 0.49 ms AVX2, 1.2 ms C | 10.1 ms with a 64-bit division and a 32-step square root a pixel |
| one-by-one table loads in the AVX2 Fresnel kernel | the same | 0.49 ms | 0.60 ms with vpgather (Zen 4) |
| float engine's Fresnel in chunks (render/float.c) | 800x480 breeze | 0.18 ms a frame (AVX2) | 0.87 ms with a call per pixel and branches |
| tinted gather per layout (render/gather.c) | 800x480 breeze, Fresnel, 192000 pixels | xrgb8888 0.10 ms, rgb888 0.26, rgb565 0.30 (SSE2 alone 0.21, 0.30, 0.50) | 3.2-3.4 ms through canvas_get/canvas_put; the untinted gather is 0.07 ms |
| rows left as they were by what they are computed from (render/render.c) | any | one comparison a row; a row left is neither computed nor written | a hash of every row's indices, about 1 ns a pixel, with the engine's work done anyway |
| stage timers (--stats, the report) | any | about 20 ns a stage per row chunk | - |

## DRM page flips against fbdev's one page (qemu board, vkms)

The emulator's figures, not a Pi's: QEMU 7.2 TCG, one vCPU, Debian's
6.1 kernel with vkms (a 59.94 Hz vblank timer), on a host of 2 cores
shared with other work (load average 9 to 11 during the run).  The scene
of board/qemu/tests/drm.sh: 640x480, the sky of data/sky.png over all but
24 rows, the default waves.  In the guest (board/qemu/tests/drm/guest.sh,
"figures"), 300 frames at --fps 60 with --stats, once through DRM (the
default there: /dev/fb0 is vkms's fbdev emulation; atomic page flips) and
once with --fb /dev/fb0 (fbdev, single buffer: the emulation has one
page).  Each --stats line covers one second: "shown every" is the time
between the ends of two presents (for DRM, two flips), "frame" the
render and present of one frame (for DRM it includes the wait for the
flip), CPU time a frame is the process's CPU share over the frame rate.
Ranges over the full seconds of each run.

| console format | path | frames a second | shown every, median ms | shown every, max ms | CPU ms a frame | missed vblanks |
| --- | --- | --- | --- | --- | --- | --- |
| xrgb8888 | DRM, atomic flips | 52.9-56.8 | 16.6-17.0 | 33-95 | 3.7-6.6 | 16 in 300 flips |
| xrgb8888 | fbdev, single buffer | 54.9-60.9 | 16.5-16.7 | 27-91 | 3.3-3.9 | - |
| rgb565 | DRM, atomic flips | 35.9-53.2 | 16.8-18.3 | 43-239 | 5.7-12.8 | 74 in 300 flips |
| rgb565 | fbdev, single buffer | 56.8-60.9 | 16.5-17.0 | 26-102 | 3.0-4.7 | - |

Both paths keep the 60 Hz median; the maxima are the busy host stalling
the emulated CPU.  What fbdev's figures do not show is that its frames are
written into the page being scanned out (they tear), while every DRM frame
is shown whole at a vblank (drmprobe's captures in the same test: each one
exactly a frame of reflect --image).  A DRM frame that misses its vblank
waits for the next one, which is why DRM loses more frames than fbdev on
this loaded emulator; the extra CPU time a frame (the atomic commit, the
flip event, under TCG) was not analysed further.
EOF2
} >docs/accuracy.md
echo "wrote docs/accuracy.md"
