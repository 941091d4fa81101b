#!/usr/bin/env bash
# Thesis 7.5.2: the modified structured grids on L = 11 m, RSc = 20 %, on the mapped wall
# (hexagons on the mapped triangles, so the glass panels are planar, and the
# modifications keep them so):
#   modified-1: triangles inserted at the most stressed nodes ("based on local stiffness
#     requirements", 6.3.1), modified-2: the most stressed cells doubled up ("where stress
#     was needed", 6.3.2); the large stresses lie near the supported boundaries, where
#     both selections land.
# Each is sized by the member length it adds, so that at the self-weight of the original
# the wall thickness is about the thesis's: INSERT (default 0.078: 20 -> 18.5 mm) and
# DOUBLE (default 0.241: 20 -> 16 mm), spread over ITER (default 3) modify - analyse -
# feedback iterations: every iteration selects by the stresses of the previous one's
# equal-weight analysis. Loads: the same cases for every model (glass thickness of the
# original, true cell areas), so the compared walls carry the same facade.
# FIELD (default vm) is the results field that selects, highest first.
#   pipelines/modified.sh OUTDIR   -> summary.csv/.md (one row per iteration) and
#   iterations.txt (what each iteration selected and the member length it added)
. "$(dirname "$0")/lib.sh"
ITER=${ITER:-3}
INSERT=${INSERT:-0.078}
DOUBLE=${DOUBLE:-0.241}
FIELD=${FIELD:-vm}  # the results field that selects (vm: von Mises; ux..uz: displacement)
LOADS=(--glass-area cells)
begin "${1:?usage: pipelines/modified.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
chain base tri -L 11 --rsc 0.2 --seed 1 -- hex
step base-solve cw-solve base_loaded.txt -o base_solved.txt
glass=$(python3 -c 'import sys; from cellwall.formats.io import read_model
print(read_model(sys.argv[1]).meta["glass_thickness"])' base_loaded.txt)
models=(base_solved.txt) names=(--name "hex L=11 t=20 (original)")
for mod in insert-triangles double-up; do
    total=$([ "$mod" = insert-triangles ] && echo "$INSERT" || echo "$DOUBLE")
    frac=$(python3 -c "print((1 + $total) ** (1 / $ITER) - 1)")
    cur=base_wall.txt res=base_solved.txt
    for k in $(seq 1 "$ITER"); do
        n="${mod}_it$k"
        step "$n" cw-mesh "$mod" "$cur" --select-top "$FIELD:$frac" --results "$res" \
            -o "${n}_wall.txt"
        sed -n "s/^cw-mesh: \($mod: .*\)/$mod iteration $k: \1/p" "$work/$n.log" >> iterations.txt
        step "$n-loads" cw-loads "${n}_wall.txt" --glass-thickness "$glass" "${LOADS[@]}" \
            -o "${n}_loaded.txt"
        step "$n-solve" cw-solve "${n}_loaded.txt" -o "${n}_solved.txt"
        step "$n-equal-weight" cw-members "${n}_solved.txt" --match-weight base_solved.txt \
            -o "${n}_eqw.txt"
        models+=("${n}_eqw.txt") names+=(--name "$mod iteration $k (equal weight)")
        cur="${n}_wall.txt" res="${n}_eqw.txt"
    done
    step "$mod-plot" cw-plot "$res" --kind stress --name "$mod, iteration $ITER, equal weight" \
        -o "stress_${mod}.png"
    step "$mod-pattern" cw-plot "$cur" --kind pattern --name "$mod, iteration $ITER" \
        -o "pattern_${mod}.png"
done
step plot-base cw-plot base_solved.txt --kind stress --name "hex L=11 original" -o stress_base.png
step compare cw-compare "${models[@]}" "${names[@]}" -o summary.csv --md summary.md
cat iterations.txt >&2
finish
