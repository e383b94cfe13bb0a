#!/usr/bin/env bash
# make_fixtures.sh for an early clmfit (779f253: calibrate writes --json, simulate takes --fmax,
# no transfer, forces or extended CLM yet):
#   cd /tmp/old-779f253 && PYTHONPATH=/tmp/old-779f253 bash make_fixtures_early.sh OUT_DIR
set -euo pipefail
root=$(pwd)
mkdir -p "$1"
cd "$1"
py=${PYTHON:-python}
run() { "$py" -m clmfit "$@"; }
run soil --E 160e6 --rho 1600 --nu 0.30 --beta 4e-4 --n 3 --fmin 1 --fmax 20 --df 1 \
    -o spectra.csv
run calibrate "$root/datasets/table1_soil.csv" --json clm.json --lysmer --lysmer-json lysmer.json
# the CLM set of the paper's Table 1 (this clmfit divides by m_f, which the fit of table1 sets to 0)
run simulate --compare clm,lysmer --lysmer-params lysmer.json --sleepers 24 \
    --fmax 100 -o run.csv --json run.json
run receptance --soil "$root/datasets/table1_soil.csv" --foundation lysmer,clm,halfspace \
    --fmin 5 --fmax 50 --df 15 -o receptance.csv --summary receptance_summary.json
