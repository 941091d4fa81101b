#!/usr/bin/env bash
# The adaptive pattern closed loop (thesis 8.2.3), on the built-in SNHM wall:
#   start from a uniform centroidal Voronoi pattern with the mean cell size of the
#   structured hex wall (L = 11 m: cell spacing sqrt(3) L / 3 = 6.35 m), analyse and size
#   the members; then turn the von Mises field into a size field (denser where the stress
#   is high: RULE, clamped to its distances, gradient limited by GRADE), regenerate,
#   re-map, re-load, re-analyse and size again; stop when the steel weight for the same
#   criteria has not improved by more than TOL (default 0.5 %) for two iterations, or
#   after ITER iterations (default 5).
#   pipelines/adaptive.sh OUTDIR
# Writes every iteration's models (it<k>_*.txt), convergence.csv/.md (one row per
# iteration, and the structured hex wall of the same mean cell size for reference, both
# sized by cw-members), convergence.png, and the pictures of the best wall.
. "$(dirname "$0")/lib.sh"
ITER=${ITER:-5}
TOL=${TOL:-0.005}
RULE=${RULE:-vm:100:8,350:4.5}
GRADE=${GRADE:-0.3}
SIZE=${SIZE:-6.35}
# the thickness candidates (mm): the thesis's 24/18/14/8 and 30 for the peaks that the
# loads of 7.4 (wind into the opening, 1.3 L^2 per node) raise beyond what 24 mm carries
DESIGN=(--thicknesses 30,24,18,14,8)
begin "${1:?usage: pipelines/adaptive.sh OUTDIR}"
step loft cw-loft -o 0_surface.txt
# reference: the structured hex wall of the same mean cell size, member-designed
chain hex tri -L 11 --rsc 0.2 --seed 1 -- hex
step hex-design cw-members hex_loaded.txt "${DESIGN[@]}" -o hex_designed.txt
# iteration 0: the uniform unstructured pattern; every mapped wall planarized before its loads
PLANARIZE=1
chain it0 springs --size "$SIZE" --seed 1 -- cvt
step it0-solve cw-solve it0_loaded.txt -o it0_solved.txt
step it0-design cw-members it0_loaded.txt "${DESIGN[@]}" -o it0_designed.txt
weights() {  # the steel weight of each designed model, one per line
    cw-compare "$@" -o - | python3 -c '
import csv, sys
for r in csv.DictReader(sys.stdin):
    print(r["steel_t"])'
}
best=$(weights it0_designed.txt)  # the lightest wall so far
best_it=0
ref=$best  # the weight the next iteration must improve on by TOL
stale=0
k=0
while [ "$k" -lt "$ITER" ]; do
    j=$k
    k=$((k + 1))
    step "it$k-grid" cw-grid springs 0_surface.txt --from-results "it${j}_solved.txt" \
        --results-on "it${j}_pattern.txt" --rule "$RULE" --grade "$GRADE" --seed 1 \
        -o "it${k}_grid.txt"
    step "it$k-mesh" cw-mesh cvt "it${k}_grid.txt" -o "it${k}_pattern.txt"
    step "it$k-clean" cw-mesh clean "it${k}_pattern.txt" -o "it${k}_pattern.txt"
    step "it$k-map" cw-uvmap "it${k}_pattern.txt" --surface 0_surface.txt -o "it${k}_wall.txt"
    planarize "it$k"
    step "it$k-loads" cw-loads "it${k}_wall.txt" "${LOADS[@]}" -o "it${k}_loaded.txt"
    step "it$k-solve" cw-solve "it${k}_loaded.txt" -o "it${k}_solved.txt"
    step "it$k-design" cw-members "it${k}_loaded.txt" "${DESIGN[@]}" -o "it${k}_designed.txt"
    w=$(weights "it${k}_designed.txt")
    if python3 -c "import sys; sys.exit(0 if $w < $best else 1)"; then
        best=$w best_it=$k
    fi
    if python3 -c "import sys; sys.exit(0 if $w < $ref * (1 - $TOL) else 1)"; then
        ref=$w stale=0
    else
        stale=$((stale + 1))
    fi
    echo "adaptive.sh: iteration $k: $w t (best $best t at iteration $best_it)" >&2
    [ "$stale" -ge 2 ] && break
done
models=(hex_designed.txt) names=(--name "structured hex L=11 (reference)")
for i in $(seq 0 "$k"); do models+=("it${i}_designed.txt") names+=(--name "iteration $i"); done
step table cw-compare "${models[@]}" "${names[@]}" -o convergence.csv --md convergence.md
step plot python3 - <<PY
import csv
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open("convergence.csv")))
ref, its = rows[0], rows[1:]
w = [float(r["steel_t"]) for r in its]
fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
ax.plot(range(len(w)), w, "o-", label="adaptive Voronoi, member-designed")
ax.axhline(float(ref["steel_t"]), color="k", ls="--", label=ref["model"])
ax.set_xlabel("iteration")
ax.set_ylabel("steel weight [t] (von Mises <= 400 MPa, buckling >= 6)")
ax.set_title("SNHM adaptive pattern loop")
ax.grid(alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig("convergence.png")
PY
step best-pattern cw-plot "it${best_it}_pattern.txt" --kind pattern \
    --name "adaptive pattern, iteration $best_it" -o best_pattern.png
step best-groups cw-plot "it${best_it}_designed.txt" --kind groups \
    --name "adaptive pattern, iteration $best_it" -o best_groups.png
python3 - "$best" "$best_it" <<'PY' >&2
import csv, sys
rows = list(csv.DictReader(open("convergence.csv")))
ref = float(rows[0]["steel_t"])
best, it = float(sys.argv[1]), sys.argv[2]
print(f"adaptive.sh: best wall at iteration {it}: {best:.1f} t against {ref:.1f} t for the "
      f"structured hex wall ({100 * (best - ref) / ref:+.1f} %), same criteria")
PY
cp convergence.csv summary.csv
finish
