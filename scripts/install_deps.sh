#!/bin/bash
# Install what PaddyDEM needs from Debian 12, idempotently: only missing packages are installed.
# Everything runs on Debian's /usr/bin/python3 so that one interpreter sees YADE and the
# scientific stack (the pyenv python3 on PATH cannot import YADE).
#   yade                 the DEM engine (2023.02a in Debian 12), yade-batch, its python package
#   python3-numpy/scipy  arrays, optimisers, distributions (designs, desirability, statistics)
#   python3-pandas       tables of runs and responses (records.collect, reports)
#   python3-statsmodels  OLS fits behind the response-surface ANOVA (rsm.py)
#   python3-matplotlib   every figure (PNG, Agg backend, no display needed)
#   python3-pytest       the test runner (Debian's, so it runs under /usr/bin/python3)
#   python3-pytest-xdist one test worker per core (run_tests.sh -n auto)
#   git                  provenance: each run record stores the commit it ran from
#   procps               ps/pkill, used by tests and benchmarks to watch job processes
set -euo pipefail
PACKAGES=(yade python3-numpy python3-scipy python3-pandas python3-statsmodels python3-matplotlib
          python3-pytest python3-pytest-xdist git procps)
missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "[install] missing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO="sudo"; else
    echo "error: packages ${missing[*]} are missing and this user cannot install them (not root, no sudo)" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "[install] done"
