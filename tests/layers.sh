#!/bin/sh
# The layer check: every file under src/LAYER/ includes only headers of its
# own layer or of the layers below it, in this order (README.md, "Where
# things are"):
#
#   base < pixels < scene < render < display < input < app
#
# A quoted include must name its layer ("render/render.h"); one that does
# not, or that names a layer above its own, fails the check.
#
#   sh tests/layers.sh [SRC_DIR]
set -u
src=${1:-src}
order="base pixels scene render display input app"

rank() {
	n=0
	for l in $order; do
		[ "$l" = "$1" ] && { echo $n; return; }
		n=$((n + 1))
	done
	echo -1
}

passed=0
failed=0
for f in $(find "$src" -name '*.[ch]' | sort); do
	rel=${f#"$src"/}
	layer=${rel%%/*}
	mine=$(rank "$layer")
	bad=""
	if [ "$mine" -lt 0 ]; then
		bad="$rel: not inside a layer ($order)"
	else
		for inc in $(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f"); do
			theirs=$(rank "${inc%%/*}")
			case $inc in
			*/*) ;;
			*) theirs=-1 ;;
			esac
			if [ "$theirs" -lt 0 ]; then
				bad="$bad${bad:+; }$rel includes \"$inc\", which names no layer"
			elif [ "$theirs" -gt "$mine" ]; then
				bad="$bad${bad:+; }$rel ($layer) includes \"$inc\", a layer above it"
			fi
		done
	fi
	if [ -n "$bad" ]; then
		echo "FAIL $bad"
		failed=$((failed + 1))
	else
		passed=$((passed + 1))
	fi
done
echo "layers: $passed files within their layers"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
