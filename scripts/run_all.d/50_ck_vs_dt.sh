#!/bin/bash
# Seed 001's Table 13 in the simulation: single-shaft shallow tiller (CK) against the biaxial deep
# tiller (DT) on the same packings (scripts/study_ck_vs_dt.py): burial rate, tillage depth and its
# stability, flatness and power side by side with Fisher LSD letters over the seeds. Standard
# profile: 6 runs, ~35 min on 2 cores (docs/tillage.md, "CK vs DT with the jam guard"). Skipped in
# the smoke profile: its scene measures power only (burial, depth and flatness read n/a), and its
# 4 runs took 12 min on 2 cores (2026-12-20), not a smoke step's seconds.
set -euo pipefail
profile="$1"; jobs="$2"
if [ "$profile" = smoke ]; then
  echo "   skipped in the smoke profile (power only, 12 min); run: ./run_all.sh --profile standard"
  exit 0
fi
/usr/bin/python3 scripts/study_ck_vs_dt.py --profile "$profile" -j "$jobs"
