#!/bin/sh
# tools/above-pictures.sh SKY [OUTDIR [OPTION...]]: the README's pictures
# of --above (docs/model.md §5.8), SKY reflected under each rule into
# OUTDIR/above-NAME-RULE.png (NAME: SKY's file name without its suffix;
# OUTDIR: docs/images).  The options give the viewpoint; without them, an
# eye 1 m back from the point it looks at, whose near water mirrors rays
# that leave the picture's top edge.  REFLECT names the program
# (build/reflect).
set -eu
if [ $# -lt 1 ]; then
	echo "usage: tools/above-pictures.sh SKY [OUTDIR [OPTION...]]" >&2
	exit 2
fi
sky=$1
out=${2:-docs/images}
[ $# -ge 2 ] && shift 2 || shift 1
[ $# -gt 0 ] || set -- --distance 1
bin=${REFLECT:-build/reflect}
name=$(basename "$sky")
name=${name%.*}
for rule in clamp extend mirror; do
	"$bin" --image "$sky" "$@" --above "$rule" --out "$out/above-$name-$rule.png"
	echo "$out/above-$name-$rule.png: $bin --image $sky $* --above $rule"
done
