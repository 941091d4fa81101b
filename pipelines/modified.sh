#!/usr/bin/env bash
# Thesis 7.5.2: the modified structured grids on L = 11 m, RSc = 20 %:
#   inserted triangles and locally doubled-up hexagons where the first analysis shows
#   von Mises > VM MPa (default 300), each re-solved with the wall thickness that keeps
#   the self-weight of the original model.
#   pipelines/modified.sh OUTDIR
. "$(dirname "$0")/lib.sh"
VM=${VM:-300}
begin "${1:?usage: pipelines/modified.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
# the modifications work on the pattern in the unfolded domain: hexagons made there
step base-grid cw-grid tri 0_surface.txt -L 11 --rsc 0.2 --seed 1 -o base_grid.txt
step base-hex cw-mesh hex base_grid.txt -o base_pattern.txt
step base-map cw-uvmap base_pattern.txt --surface 0_surface.txt -o base_wall.txt
step base-loads cw-loads base_wall.txt -o base_loaded.txt
step base-solve cw-solve base_loaded.txt -o base_solved.txt
for mod in insert-triangles double-up; do
    step "$mod" cw-mesh "$mod" base_pattern.txt --select-field "vm>$VM" --results base_solved.txt \
        -o "${mod}_pattern.txt"
    step "$mod-clean" cw-mesh clean "${mod}_pattern.txt" --collapse 0 -o "${mod}_pattern.txt"
    step "$mod-map" cw-uvmap "${mod}_pattern.txt" --surface 0_surface.txt -o "${mod}_wall.txt"
    step "$mod-loads" cw-loads "${mod}_wall.txt" -o "${mod}_loaded.txt"
    step "$mod-solve" cw-solve "${mod}_loaded.txt" -o "${mod}_solved.txt"
    step "$mod-equal-weight" cw-members "${mod}_solved.txt" --match-weight base_solved.txt \
        -o "${mod}_eqw.txt"
    step "$mod-plot" cw-plot "${mod}_eqw.txt" --kind stress --name "$mod where vM > $VM MPa" \
        -o "stress_${mod}.png"
done
step compare cw-compare base_solved.txt insert-triangles_eqw.txt double-up_eqw.txt \
    --name "hex L=11" --name "inserted triangles" --name "doubled-up hexagons" \
    -o summary.csv --md summary.md
finish
