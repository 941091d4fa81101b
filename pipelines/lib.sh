# Shared by the pipelines: build the results in a side folder, name the failing step,
# and swap the folder into place only when every step succeeded.
#   . "$(dirname "$0")/lib.sh"; begin OUTDIR; step NAME command...; finish
# Interrupted (Ctrl-C, SIGTERM), the running step is stopped and the side folder removed;
# an earlier complete OUTDIR stays as it was until the new one replaces it in one rename.
set -euo pipefail

child=""

_stop() {  # on SIGINT/SIGTERM: stop the running step, clean up, exit 128+signal
    trap - INT TERM
    if [ -n "$child" ]; then
        kill -TERM "$child" 2>/dev/null || true
        wait "$child" 2>/dev/null || true
    fi
    echo "$prog: interrupted; $out left as it was" >&2
    exit "$1"
}

begin() {
    local parent
    parent=$(dirname "${1%/}")
    mkdir -p "$parent"
    parent=$(cd "$parent" && pwd)
    out="$parent/$(basename "${1%/}")"
    work=$(mktemp -d "$parent/.$(basename "$out").partial.XXXXXX")
    prog=$(basename "$0")
    trap 'rm -rf "$work"' EXIT
    trap '_stop 130' INT
    trap '_stop 143' TERM
    cd "$work"
}

step() {
    local name=$1
    shift
    printf '%s: %-14s %s\n' "$prog" "$name" "$*" >&2
    # in the background, so that a signal reaches the traps at once, not after the step
    "$@" <&0 2>"$work/$name.log" &  # stdin kept (a here-document step)
    child=$!
    local rc=0
    wait "$child" || rc=$?
    child=""
    if [ "$rc" -ne 0 ]; then
        echo "$prog: step '$name' failed:" >&2
        sed 's/^/  /' "$work/$name.log" >&2
        exit 1
    fi
}

# Put $1 at the name $2 in one step: exchange the two folders (renameat2
# RENAME_EXCHANGE) when $2 exists, so that $2 is complete, old or new, at every instant.
_swap() {
    python3 - "$1" "$2" <<'PY'
import ctypes, os, sys
src, dst = sys.argv[1], sys.argv[2]
if not os.path.lexists(dst):
    os.rename(src, dst)
    sys.exit(0)
libc = ctypes.CDLL(None, use_errno=True)
if libc.renameat2(-100, src.encode(), -100, dst.encode(), 2) != 0:  # AT_FDCWD, EXCHANGE
    # a file system without the exchange: two renames, the old folder kept until the end
    old = src + ".old"
    os.rename(dst, old)
    os.rename(src, dst)
    os.rename(old, src)
PY
}

finish() {
    rm -f "$work"/*.log
    cd - >/dev/null
    _swap "$work" "$out"   # $work now holds the previous results, removed on exit
    echo "$prog: done in $SECONDS s; results in $out" >&2
    if [ -f "$out/summary.csv" ]; then
        column -s, -t < "$out/summary.csv" >&2 || cat "$out/summary.csv" >&2
    fi
}

# The load options of the thesis's studies (7.4): glass = nominal edge length / 150 (the
# default of cw-loads), facade area per node by the regular-hexagon rule 1.3 L^2, wind
# into the opening on the faces it meets. A study may set LOADS before calling chain,
# e.g. LOADS=(--glass-thickness 0.0267 --glass-area cells) for one glass for all models.
LOADS=(--glass-area hex)
# PLANARIZE=1 before chain: planar glass on the mapped non-hexagon walls (cw-mesh
# planarize against 0_surface.txt; tolerances missed are a warning, the step goes on).
PLANARIZE=${PLANARIZE:-}

# planarize NAME: NAME_wall.txt made planar in place, when PLANARIZE is set
planarize() {
    [ -n "$PLANARIZE" ] || return 0
    step "$1-planar" cw-mesh planarize "$1_wall.txt" --surface 0_surface.txt -o "$1_wall.txt"
    grep -h 'warning\|after:' "$work/$1-planar.log" | sed "s/^/$prog: $1: /" >&2 || true
}

# chain NAME GRID_ARGS... -- MESH_ARGS... : surface 0_surface.txt must exist in the folder;
# writes NAME_pattern.txt, NAME_wall.txt, NAME_loaded.txt (mesh step skipped when empty).
# Hexagons are built on the mapped triangles (planar); other patterns are made in the
# domain and then mapped.
chain() {
    local name=$1
    shift
    local grid=() mesh=()
    while [ $# -gt 0 ] && [ "$1" != "--" ]; do grid+=("$1"); shift; done
    [ $# -gt 0 ] && shift
    mesh=("$@")
    step "$name-grid" cw-grid "${grid[@]}" 0_surface.txt -o "${name}_grid.txt"
    if [ ${#mesh[@]} -gt 0 ] && [ "${mesh[0]}" = hex ]; then
        # hexagons on the mapped triangles: planar, as in thesis 6.2.2
        step "$name-map" cw-uvmap "${name}_grid.txt" --surface 0_surface.txt -o "${name}_tri.txt"
        step "$name-mesh" cw-mesh hex "${name}_tri.txt" "${mesh[@]:1}" -o "${name}_wall.txt"
        cp "${name}_wall.txt" "${name}_pattern.txt"
        step "$name-loads" cw-loads "${name}_wall.txt" "${LOADS[@]}" -o "${name}_loaded.txt"
        return
    fi
    if [ ${#mesh[@]} -gt 0 ]; then
        step "$name-mesh" cw-mesh "${mesh[0]}" "${name}_grid.txt" "${mesh[@]:1}" -o "${name}_pattern.txt"
        case ${mesh[0]} in
            voronoi | cvt | delaunay | combine)  # clipped cells leave short boundary edges
                step "$name-clean" cw-mesh clean "${name}_pattern.txt" -o "${name}_pattern.txt" ;;
        esac
    else
        cp "${name}_grid.txt" "${name}_pattern.txt"
    fi
    step "$name-map" cw-uvmap "${name}_pattern.txt" --surface 0_surface.txt -o "${name}_wall.txt"
    planarize "$name"
    step "$name-loads" cw-loads "${name}_wall.txt" "${LOADS[@]}" -o "${name}_loaded.txt"
}
