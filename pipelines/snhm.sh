#!/usr/bin/env bash
# The main job on the built-in SNHM wall (thesis Appendix B flow, as one script):
#   loft -> structured triangle grid (L = 11 m, RSc = 20 %) -> map -> hexagons on the
#   mapped triangles (planar glass panels) -> loads
#   -> ULS/SLS statics + buckling -> member design -> pictures and summary.
#
#   pipelines/snhm.sh OUTDIR
#
# Settings by environment: L (grid size, m, default 11), RSC (randomness, default 0.2),
# SEED (default 1), MODEL_EXT (txt: native text; cwz: the binary carrier, some 30 times
# faster to write and read for walls of 10k nodes and more; auto, the default: the grid
# in text, then text while the grid has at most CWZ_NODES nodes, default 800, a wall of
# some 5000, else cwz, said on stderr; cw-convert -o turns one into the other).
# Writes into OUTDIR: the model after every step (.txt or .cwz),
# results.xlsx, wall.dxf, wall.vtu, members.xlsx, quality.xlsx, the pictures (*.png), the 3-D
# page wall.html and summary.csv/.md. The folder is built beside OUTDIR and renamed into place only when every
# step succeeded, so a failed run never leaves a results folder that looks complete.
. "$(dirname "$0")/lib.sh"
L=${L:-11}
RSC=${RSC:-0.2}
SEED=${SEED:-1}
X=${MODEL_EXT:-auto}
CWZ_NODES=${CWZ_NODES:-800}
case $X in txt | cwz | auto) ;; *)
    echo "snhm.sh: MODEL_EXT must be txt, cwz or auto, not '$X'" >&2; exit 2 ;; esac
case $CWZ_NODES in '' | *[!0-9]*)
    echo "snhm.sh: CWZ_NODES must be a whole number of nodes, not '$CWZ_NODES'" >&2; exit 2 ;; esac
begin "${1:?usage: pipelines/snhm.sh OUTDIR}"
step loft     cw-loft -o 0_surface.txt --dxf surface.dxf --segments 8 2 \
              --report segments.xlsx --segments-dxf segments.dxf
G=1_grid.${X/auto/txt}
step grid     cw-grid tri 0_surface.txt -L "$L" --rsc "$RSC" --seed "$SEED" -o "$G"
if [ "$X" = auto ]; then
    n=$(sed -n 's/^\[nodes\][ \t]*\([0-9]*\).*/\1/p' "$G" | head -n 1)
    if [ "${n:-0}" -gt "$CWZ_NODES" ]; then
        X=cwz
        echo "$prog: the grid has $n nodes (more than CWZ_NODES=$CWZ_NODES): the models" \
             "after it as .cwz (MODEL_EXT=txt keeps text)" >&2
    else
        X=txt
    fi
fi
step uvmap    cw-uvmap "$G" --surface 0_surface.txt -o 2_triangles.$X
step mesh     cw-mesh hex 2_triangles.$X -o 3_wall.$X
step loads    cw-loads 3_wall.$X -o 4_loaded.$X --report loads.xlsx
step solve    cw-solve 4_loaded.$X -o 5_solved.$X --report results.xlsx --vtu wall.vtu \
              --dxf wall.dxf
step members  cw-members 5_solved.$X -o 6_designed.$X --report members.xlsx --dxf members.dxf
step check    cw-mesh check 3_wall.$X -o quality.xlsx
name="SNHM hex L=$L m RSc=$RSC"
# the six pictures in one cw-plot run (one start of matplotlib, each model read once)
step plots cw-plot --batch - <<EOF
3_wall.$X --kind pattern --name "$name" -o pattern.png
5_solved.$X --kind stress --case ULS --name "$name" -o stress.png
5_solved.$X --kind deformed --case SLS --scale 100 --name "$name" -o deformed.png
5_solved.$X --kind buckling --case ULS --mode 1 --name "$name" -o buckling.png
6_designed.$X --kind groups --name "$name, member design" -o groups.png
0_surface.txt --kind segments --name "SNHM surface" -o segments.png
EOF
step view     cw-view 5_solved.$X --name "$name" -o wall.html
step compare  cw-compare 5_solved.$X 6_designed.$X --name uniform --name designed \
              -o summary.csv --md summary.md
finish
