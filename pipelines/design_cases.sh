#!/usr/bin/env bash
# Thesis 7.7: four design cases under the same loads, supports and D/t ratio (600/20),
# each reduced until a criterion fails (buckling factor < 6 or von Mises > 400 MPa):
#   1 cell-like Voronoi with tuned densities, 2 triangular grid, 3 beam-column
#   (rectangular) grid, 4 brick-like grid.
#   pipelines/design_cases.sh OUTDIR
. "$(dirname "$0")/lib.sh"
here=$(cd "$(dirname "$0")" && pwd)
begin "${1:?usage: pipelines/design_cases.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
chain cell springs --size 7 --region "$here/data/centre.txt:5" --seed 1 -- cvt
chain tri tri -L 6 --rsc 0 --seed 1
chain rect rect --size 5 --height 5
chain brick brick --size 5 --height 2.5
for c in cell tri rect brick; do
    step "$c-reduce" cw-members "${c}_loaded.txt" --uniform -o "${c}_reduced.txt"
    step "$c-plot" cw-plot "${c}_reduced.txt" --kind stress --name "design case: $c" \
        -o "stress_${c}.png"
done
step compare cw-compare cell_reduced.txt tri_reduced.txt rect_reduced.txt brick_reduced.txt \
    --name "1 cell-like Voronoi" --name "2 triangular" --name "3 beam-column" \
    --name "4 brick-like" -o summary.csv --md summary.md
finish
