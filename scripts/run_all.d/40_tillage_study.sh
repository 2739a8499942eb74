#!/bin/bash
# Seed 001's Box-Behnken tillage study (scripts/study_tillage.py): 17 runs with straw and stubble,
# ANOVA, desirability optimum and verification runs. Standard profile: ~1.5 h on 2 cores
# (docs/tillage.md, "The standard Box-Behnken study"); the smoke profile has no straw and one shaft, so it has no
# burial rate and no Ln: the study is skipped there.
set -euo pipefail
profile="$1"; jobs="$2"
if [ "$profile" = smoke ]; then
  echo "   skipped in the smoke profile (no straw, one shaft); run: ./run_all.sh --profile standard"
  exit 0
fi
/usr/bin/python3 scripts/study_tillage.py --profile "$profile" -j "$jobs"
