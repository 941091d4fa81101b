#!/usr/bin/env bash
# Run a parameter sweep:
#   pipelines/sweep.sh PARAMS.csv OUTDIR [CORES] [--executor local|slurm] [snakemake options...]
#
# Every row of PARAMS.csv is a variant (see pipelines/sweep/Snakefile for the columns).
# Snakemake runs the variants on CORES cores (default 2), keeps going past a failed
# variant, and this script then collects every finished variant into OUTDIR/summary.csv
# and OUTDIR/summary.md (one row per variant, with its parameters), plots steel weight
# and max von Mises against the grid size (OUTDIR/sweep.png), lists the failures in
# OUTDIR/failures.txt and the job each step ran in in OUTDIR/jobs.csv. Exit status 0
# when every variant finished, 1 when some failed, 2 on bad arguments.
#
# --executor slurm submits every step of every variant as a SLURM job through
# snakemake-executor-plugin-slurm, with the profile pipelines/sweep/profiles/slurm
# (another with --profile DIR); CORES, when given, is then the number of jobs queued at
# once. The summary, failures and plot are the same as from a local run.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
usage="usage: pipelines/sweep.sh PARAMS.csv OUTDIR [CORES] [--executor local|slurm] [snakemake options...]"
params=${1:?$usage}
out=${2:?$usage}
shift 2
cores=
if [[ ${1:-} =~ ^[0-9]+$ ]]; then
    cores=$1
    shift
fi
executor=local
extra=()
profile_given=no
while [ $# -gt 0 ]; do
    case $1 in
        --executor) executor=${2:-}; shift 2 || { echo "sweep.sh: --executor needs a value" >&2; exit 2; } ;;
        --executor=*) executor=${1#--executor=}; shift ;;
        --profile | --profile=*) profile_given=yes; extra+=("$1"); shift ;;
        *) extra+=("$1"); shift ;;
    esac
done
[ -f "$params" ] || { echo "sweep.sh: $params: no such file" >&2; exit 2; }
command -v snakemake >/dev/null || { echo "sweep.sh: snakemake is not installed (pip install 'cellwall[sweep]')" >&2; exit 2; }
case $executor in
    local) run=(--cores "${cores:-2}") ;;
    slurm)
        py=$(head -1 "$(command -v snakemake)" | sed 's/^#! *//')
        "$py" -c "import snakemake_executor_plugin_slurm" 2>/dev/null || {
            echo "sweep.sh: the SLURM executor plugin is not installed (pip install 'cellwall[slurm]')" >&2
            exit 2
        }
        command -v sbatch >/dev/null || { echo "sweep.sh: sbatch not found: no SLURM client on this host" >&2; exit 2; }
        timeout 30 sinfo -h -o %P >/dev/null 2>&1 \
            || { echo "sweep.sh: no SLURM controller answers sinfo (SLURM_CONF=${SLURM_CONF:-unset})" >&2; exit 2; }
        run=()
        [ "$profile_given" = yes ] || run+=(--profile "$here/sweep/profiles/slurm")
        [ -n "$cores" ] && run+=(--jobs "$cores")
        ;;
    *) echo "sweep.sh: --executor: '$executor' is not local or slurm" >&2; exit 2 ;;
esac
mkdir -p "$out"
params_abs=$(cd "$(dirname "$params")" && pwd)/$(basename "$params")
# Snakemake runs inside OUTDIR, so its bookkeeping (.snakemake/) stays with the results
snakemake -s "$here/sweep/Snakefile" -d "$out" --config params="$params_abs" out=. \
    "${run[@]}" --keep-going --rerun-incomplete --quiet rules "${extra[@]}" \
    2> "$out/snakemake.log" &
pid=$!
trap 'kill -TERM "$pid" 2>/dev/null; wait "$pid"; exit 143' TERM
trap 'kill -INT "$pid" 2>/dev/null; wait "$pid"; exit 130' INT
if [ -t 2 ]; then  # progress on a terminal: Snakemake's step count, elapsed time
    while kill -0 "$pid" 2>/dev/null; do
        line=$(grep -E '^[0-9]+ of [0-9]+ steps' "$out/snakemake.log" 2>/dev/null | tail -1)
        printf '\rsweep.sh: %s, %d s elapsed ' "${line:-starting}" "$SECONDS" >&2
        sleep 2
    done
    printf '\n' >&2
fi
status=0
wait "$pid" || status=$?
trap - TERM INT
python3 - "$params" "$out" <<'PY'
import csv, pathlib, sys
params, out = sys.argv[1], pathlib.Path(sys.argv[2])
rows = list(csv.DictReader(open(params, newline="")))
done, failed = [], []
steps = ["grid", "mesh", "uvmap", "loads", "solve", "members"]
for r in rows:
    v = r["variant"]
    want = "designed.txt" if (r.get("members.method") or "").strip() else "solved.txt"
    if (out / v / want).exists():
        done.append(str(out / v / want))
        continue
    step = next((s for s in steps if (out / v / f"{s}.log").exists()
                 and not (out / v / {"grid": "grid.txt", "mesh": "pattern.txt", "uvmap": "wall.txt",
                                      "loads": "loaded.txt", "solve": "solved.txt",
                                      "members": "designed.txt"}[s]).exists()), "?")
    log = out / v / f"{step}.log"
    last = log.read_text().strip().splitlines()[-1:] if log.exists() else ["not run"]
    failed.append(f"{v}: step {step}: {last[0] if last else 'no message'}")
# the job each step ran in (SLURM job id, or local), as the steps recorded it
jobs = ["variant,step,job"]
if (out / "surface.job").exists():
    jobs.append(f",surface,{(out / 'surface.job').read_text().strip()}")
for r in rows:
    v = r["variant"]
    for s in steps:
        f = out / v / f"{s}.job"
        if f.exists():
            jobs.append(f"{v},{s},{f.read_text().strip()}")
(out / "jobs.csv").write_text("\n".join(jobs) + "\n")
(out / "done.txt").write_text("\n".join(done) + ("\n" if done else ""))
(out / "failures.txt").write_text("\n".join(failed) + ("\n" if failed else ""))
PY
mapfile -t models < "$out/done.txt"
if [ "${#models[@]}" -gt 0 ]; then
    names=()
    for m in "${models[@]}"; do names+=(--name "$(basename "$(dirname "$m")")"); done
    cw-compare "${models[@]}" "${names[@]}" --params "$params" -o "$out/summary.csv" \
        --md "$out/summary.md" --png "$out/sweep.png" -q || { echo "sweep.sh: collecting the summary failed" >&2; exit 1; }
fi
n_failed=$(grep -c . "$out/failures.txt" || true)
if [ "${#models[@]}" -gt 0 ]; then
    echo "sweep.sh: ${#models[@]} variants finished, $n_failed failed; summary in $out/summary.csv" >&2
else
    echo "sweep.sh: no variant finished, $n_failed failed" >&2
fi
if [ "$n_failed" -gt 0 ]; then
    sed 's/^/sweep.sh: failed: /' "$out/failures.txt" >&2
    exit 1
fi
[ "$status" -eq 0 ] || { echo "sweep.sh: snakemake failed (see $out/snakemake.log)" >&2; exit 1; }
exit 0
