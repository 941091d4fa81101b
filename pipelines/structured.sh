#!/usr/bin/env bash
# Thesis 7.5.1: the structured hexagon series L = 11, 8, 6.5 m at RSc = 20 %,
#   series 1: the same section (RHS 600 x 20) for every L;
#   series 2: the same self-weight as L = 11 (the wall thickness reduced for L = 8, 6.5):
#     the thesis's comparison ("analysed ... at equal self-weight", marked "thesis").
# Triangle rows L apart (6.2.1); loads of 7.4 with each model's own nominal edge length
# (glass L/150, facade 1.3 L^2 per node), wind into the opening.
#   pipelines/structured.sh OUTDIR      -> OUTDIR/summary.csv, summary.md, models, pictures
. "$(dirname "$0")/lib.sh"
begin "${1:?usage: pipelines/structured.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
models=() names=()
for L in 11 8 6.5; do
    chain "L$L" tri -L "$L" --rsc 0.2 --seed 1 -- hex
    step "L$L-solve" cw-solve "L${L}_loaded.txt" -o "L${L}_solved.txt"
done
models+=(L11_solved.txt) names+=(--name "hex L=11 t=20 (reference)")
for L in 8 6.5; do
    models+=("L${L}_solved.txt") names+=(--name "hex L=$L t=20 (series 1: same section)")
done
for L in 8 6.5; do
    step "L$L-equal-weight" cw-members "L${L}_solved.txt" --match-weight L11_solved.txt \
        -o "L${L}_eqw.txt"
    models+=("L${L}_eqw.txt") names+=(--name "hex L=$L equal weight (series 2: thesis)")
done
step plot cw-plot L11_solved.txt --kind stress --name "hex L=11 RSc=0.2" -o stress_L11.png
step plot6 cw-plot L6.5_solved.txt --kind stress --name "hex L=6.5 RSc=0.2" -o stress_L6.5.png
step compare cw-compare "${models[@]}" "${names[@]}" -o summary.csv --md summary.md
finish
