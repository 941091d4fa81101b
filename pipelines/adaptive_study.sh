#!/usr/bin/env bash
# The adaptive-pattern study (docs/adaptive.md): every demand rule of
# pipelines/adaptive_study.py on the SNHM wall against its own start (the uniform CVT wall of
# the same mean cell size), same criteria; the uniform wall with five other seeds beside it.
#   pipelines/adaptive_study.sh OUTDIR [options of adaptive_study.py]
# Writes OUTDIR/study.csv, study.md, iterations.csv (CPU and wall seconds of every
# iteration), spread.csv and the models of every step. Runs under nice (a shared machine).
set -euo pipefail
exec nice -n 10 python3 "$(dirname "$0")/adaptive_study.py" "${1:?usage: pipelines/adaptive_study.sh OUTDIR}" \
    --spread 5 "${@:2}"
