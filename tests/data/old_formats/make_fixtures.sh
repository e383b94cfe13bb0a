#!/usr/bin/env bash
# Writes one small file of every format with the clmfit on PYTHONPATH (coarse grids):
#   cd /tmp/old-REV && PYTHONPATH=/tmp/old-REV bash make_fixtures.sh OUT_DIR
# Run from the checkout whose datasets/ it reads; the files are written in OUT_DIR, named there
# without a folder (so the files record short names).
set -euo pipefail
root=$(pwd)
mkdir -p "$1"
cd "$1"
py=${PYTHON:-python}
run() { "$py" -m clmfit "$@"; }
soil=(--E 160e6 --rho 1600 --nu 0.30 --beta 4e-4)
run soil "${soil[@]}" --n 3 --fmin 1 --fmax 20 --df 1 --distances 2 --transfer "transfer.csv" \
    --x-max 6 -o "spectra.csv" -q
run calibrate "$root/datasets/table1_soil.csv" -o "clm.json" --lysmer-json "lysmer.json" -q
if [ "${EXTENDED:-1}" = 1 ]; then
    run calibrate "$root/datasets/table1_soil.csv" --extended --neighbours 1 -o "extended.json" -q
fi
run simulate --params "clm.json" --sleepers 660 --forces "forces.csv" \
    --forces-length 1.2 --forces-dt 0.02 -q
run simulate --params "clm.json" --compare clm,lysmer --lysmer-params "lysmer.json" \
    --sleepers 24 --dt-fmax 100 -o "run.csv" --json "run.json" -q
run receptance --soil "$root/datasets/table1_soil.csv" --foundation lysmer,clm,halfspace --fmin 5 \
    --fmax 50 --df 15 -o "receptance.csv" --summary "receptance_summary.json" -q
