#!/usr/bin/env bash
# Thesis 7.7: four design cases under the same loads, supports and D/t ratio, each reduced
# until a criterion fails (buckling factor < 6 or von Mises > 400 MPa):
#   1 cell-like Voronoi with tuned densities, element length ~4 m (cells 7 m, 6 m in the
#     high centre; a Voronoi edge is ~ cell size / sqrt(3));
#   2 triangular grid, regular (equilateral), element length 7 m;
#   3 beam-column (rectangular) grid, 4 x 4 m;
#   4 brick-like: the beam-column grid 4 x 4 m with the beams of neighbouring bays offset
#     by half a row (the horizontal components discontinuous).
# Sections: RHS with D/t = 50 (start 600 x 12), kept while reducing. Loads: one glass
# thickness for every case, 26.7 mm (= 4.0 m / 150), and the true cell areas per node,
# so that the glass and wind totals are the same for the same facade.
#   pipelines/design_cases.sh OUTDIR
. "$(dirname "$0")/lib.sh"
here=$(cd "$(dirname "$0")" && pwd)
LOADS=(--glass-thickness 0.0267 --glass-area cells)
begin "${1:?usage: pipelines/design_cases.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
chain cell springs --size 7 --region "$here/data/centre.txt:6" --seed 1 -- cvt
chain tri tri -L 7 --rows equilateral --rsc 0 --seed 1
chain rect rect --size 4 --height 4
chain brick brick --size 4 --height 4 --continuous columns
for c in cell tri rect brick; do
    step "$c-reduce" cw-members "${c}_loaded.txt" --uniform --D 0.6 --t 0.012 \
        -o "${c}_reduced.txt"
    step "$c-plot" cw-plot "${c}_reduced.txt" --kind stress --name "design case: $c" \
        -o "stress_${c}.png"
done
step compare cw-compare cell_reduced.txt tri_reduced.txt rect_reduced.txt brick_reduced.txt \
    --name "1 cell-like Voronoi" --name "2 triangular" --name "3 beam-column" \
    --name "4 brick-like" -o summary.csv --md summary.md
finish
