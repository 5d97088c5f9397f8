# Sourced by every board/qemu/tests/*.sh, after set -eu:
#
#   . "$(dirname "$0")/../testlib.sh"
#   board_args "[CONFIG...]" "$@"
#   shift 2
#
# board_args TAIL ARGS...: ARGS must be REFLECT_STATIC OUTDIR and, when
# TAIL names more (for the usage line), anything after them; with TAIL ""
# exactly those two.  Sets here (the tests folder), board (board/qemu),
# root (the repository), reflect (REFLECT_STATIC, absolute) and out
# (OUTDIR, absolute, created).
board_args() {
	tail=$1
	shift
	if { [ -z "$tail" ] && [ $# -ne 2 ]; } || [ $# -lt 2 ]; then
		echo "usage: sh board/qemu/tests/$(basename "$0") REFLECT_STATIC OUTDIR${tail:+ $tail}" >&2
		exit 2
	fi
	here=$(cd "$(dirname "$0")" && pwd)
	board=$(cd "$here/.." && pwd)
	root=$(cd "$board/../.." && pwd)
	reflect=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
	mkdir -p "$2"
	out=$(cd "$2" && pwd)
}
