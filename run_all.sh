#!/bin/bash
# The main job of PaddyDEM: reproduces the paper audit and runs the studies of the chosen profile.
#   ./run_all.sh                     # profile smoke (minutes; what CI-sized machines can afford)
#   ./run_all.sh --profile standard  # the full studies on a 2-core machine (measured: calibration ~1 h,
#                                    tillage Box-Behnken ~2-3 h)
#   ./run_all.sh --profile paper     # the seeds' full scale (for a cluster; see README)
# Installs missing Debian packages itself. Every step writes under out/ and resumes: finished
# runs are not redone when the job is started again.
set -euo pipefail
cd "$(dirname "$0")"
profile=smoke
jobs=2
while [ $# -gt 0 ]; do
  case "$1" in
    --profile) profile="$2"; shift 2;;
    --profile=*) profile="${1#*=}"; shift;;
    -j|--jobs) jobs="$2"; shift 2;;
    -h|--help) sed -n '2,8p' "$0"; exit 0;;
    *) echo "error: unknown argument '$1' (allowed: --profile smoke|standard|paper, -j N)" >&2; exit 2;;
  esac
done
case "$profile" in smoke|standard|paper) ;; *)
  echo "error: --profile '$profile' is not one of smoke, standard, paper" >&2; exit 2;; esac
./scripts/install_deps.sh
export PYTHONPATH="$PWD/lib${PYTHONPATH:+:$PYTHONPATH}" OMP_NUM_THREADS=1 MPLBACKEND=Agg
PY=/usr/bin/python3
start=$(date +%s)
step() { local name="$1"; shift; echo "== [$profile] $name"; local t0=$(date +%s); "$@";
         echo "   ($name: $(( $(date +%s) - t0 )) s)"; }

step "paper audit (seed 001 Tables 5-10, 13)" $PY scripts/audit_paper.py --out out/paper_audit
step "check scene: drop (restitution)" $PY -m paddydem.batch drop "data/designs/drop_$profile.table" \
     --study "drop_$profile" -j "$jobs"
for extra in scripts/run_all.d/*.sh; do
  [ -e "$extra" ] || continue
  step "$(basename "$extra" .sh)" bash "$extra" "$profile" "$jobs"
done
echo "== done in $(( $(date +%s) - start )) s; outputs under out/"
