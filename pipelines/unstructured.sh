#!/usr/bin/env bash
# Thesis 7.5.3: unstructured Voronoi walls from a region size field (loads of 7.4 with
# each model's nominal edge length, facade 1.3 L^2 per node):
#   pattern 1: cell size 8 m, 6 m in the high central part (D = 6-8 m);
#   pattern 2: cell size 7 m, 5 m in the high central part (D = 5-7 m),
#     2a with the self-weight of pattern 1, 2b with the RHS wall reduced to 16 mm.
# The mapped walls are planarized (cw-mesh planarize) before the loads.
#   pipelines/unstructured.sh OUTDIR
. "$(dirname "$0")/lib.sh"
here=$(cd "$(dirname "$0")" && pwd)
begin "${1:?usage: pipelines/unstructured.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
PLANARIZE=1  # the mapped Voronoi walls: planar glass before the loads
chain p1 springs --size 8 --region "$here/data/centre.txt:6" --seed 1 -- cvt
chain p2 springs --size 7 --region "$here/data/centre.txt:5" --seed 1 -- cvt
step p1-solve cw-solve p1_loaded.txt -o p1_solved.txt
step p2-solve cw-solve p2_loaded.txt -o p2_solved.txt
step p2a cw-members p2_solved.txt --match-weight p1_solved.txt -o p2a.txt
step p2b cw-solve p2_loaded.txt --t 0.016 -o p2b.txt
step plot1 cw-plot p1_pattern.txt --kind pattern --name "Voronoi D = 6-8 m" -o pattern_p1.png
step plot2 cw-plot p2_pattern.txt --kind pattern --name "Voronoi D = 5-7 m" -o pattern_p2.png
step plot3 cw-plot p2a.txt --kind stress --name "Voronoi D = 5-7 m, weight of pattern 1" \
    -o stress_p2a.png
step compare cw-compare p1_solved.txt p2_solved.txt p2a.txt p2b.txt \
    --name "D 6-8 m t=20" --name "D 5-7 m t=20" --name "D 5-7 m equal weight" \
    --name "D 5-7 m t=16" -o summary.csv --md summary.md
finish
