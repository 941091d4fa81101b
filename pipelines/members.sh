#!/usr/bin/env bash
# Thesis 7.6: member design of the structured hex wall (L = 11 m, RSc = 20 %):
#   (1) one profile RHS 600 x 20 everywhere; (2) four thickness groups 24/18/14/8 mm by
#   stress (the start 20 mm no group of its own); (3) three region groups 22/14/8 mm:
#   regions of one profile around the demanding lines (method zone; bands along the wall
#   all need 22 mm, each holds a stress peak near a support).
#   pipelines/members.sh OUTDIR
. "$(dirname "$0")/lib.sh"
begin "${1:?usage: pipelines/members.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
chain hex tri -L 11 --rsc 0.2 --seed 1 -- hex
step solve cw-solve hex_loaded.txt -o uniform.txt
step stress cw-members uniform.txt --method stress --thicknesses 24,18,14,8 \
    --no-start-candidate --report stress_groups.xlsx -o stress_groups.txt
step region cw-members uniform.txt --method zone --thicknesses 22,14,8 \
    --no-start-candidate --report region_groups.xlsx -o region_groups.txt
step plot1 cw-plot stress_groups.txt --kind groups --name "groups by stress" -o groups_stress.png
step plot2 cw-plot region_groups.txt --kind groups --name "groups by region" -o groups_region.png
step compare cw-compare uniform.txt stress_groups.txt region_groups.txt \
    --name "one profile t=20" --name "4 groups by stress 24/18/14/8" \
    --name "3 region groups 22/14/8 (zones)" \
    -o summary.csv --md summary.md
finish
