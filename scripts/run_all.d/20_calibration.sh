#!/bin/bash
# Calibration study of seed 000 (scripts/study_calibration.py): PB -> steepest ascent -> BBD ->
# optimum -> direct shear -> verification of the angle at the shear's modulus -> shear check.
# Profiles smoke (one run per scene), standard (2 cores) and paper (5,400-sphere heaps, a cluster).
set -euo pipefail
profile="$1"; jobs="$2"
/usr/bin/python3 scripts/study_calibration.py --profile "$profile" -j "$jobs" --study "calib_$profile"
