#!/usr/bin/env bash
# Writes one small file of every format with the clmfit on PYTHONPATH (coarse grids):
#   cd /tmp/old-REV && PYTHONPATH=/tmp/old-REV bash make_fixtures.sh OUT_DIR
# Run from the checkout whose datasets/ it reads; the files are written in OUT_DIR, named there
# without a folder (so the files record short names). EARLY=1 for an early clmfit (779f253:
# calibrate writes --json, simulate takes --fmax and divides by m_f, which the fit of table1
# sets to 0, so it runs the CLM set of the paper's Table 1; no transfer, forces or extended CLM).
set -euo pipefail
root=$(pwd)
mkdir -p "$1"
cd "$1"
py=${PYTHON:-python}
run() { "$py" -m clmfit "$@"; }
soil=(--E 160e6 --rho 1600 --nu 0.30 --beta 4e-4 --n 3 --fmin 1 --fmax 20 --df 1)
table1="$root/datasets/table1_soil.csv"
receptance=(receptance --soil "$table1" --foundation lysmer,clm,halfspace --fmin 5 --fmax 50
            --df 15 -o receptance.csv --summary receptance_summary.json)
if [ "${EARLY:-0}" = 1 ]; then
    run soil "${soil[@]}" -o spectra.csv
    run calibrate "$table1" --json clm.json --lysmer --lysmer-json lysmer.json
    run simulate --compare clm,lysmer --lysmer-params lysmer.json --sleepers 24 --fmax 100 \
        -o run.csv --json run.json
    run "${receptance[@]}"
    exit 0
fi
run soil "${soil[@]}" --distances 2 --transfer transfer.csv --x-max 6 -o spectra.csv -q
run calibrate "$table1" -o clm.json --lysmer-json lysmer.json -q
run calibrate "$table1" --extended --neighbours 1 -o extended.json -q
run simulate --params clm.json --sleepers 660 --forces forces.csv --forces-length 1.2 \
    --forces-dt 0.02 -q
run simulate --params clm.json --compare clm,lysmer --lysmer-params lysmer.json --sleepers 24 \
    --dt-fmax 100 -o run.csv --json run.json -q
run "${receptance[@]}" -q
