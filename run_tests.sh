#!/bin/bash
# The test command of PaddyDEM (README "Tests"; .ci/run calls exactly this).
# Installs what is missing (Debian packages), then runs unit tests, doctests of the plain-Python
# rooms, and the small real YADE scenes, all on Debian's /usr/bin/python3.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/install_deps.sh
export PYTHONPATH="$PWD/lib${PYTHONPATH:+:$PYTHONPATH}"
export OMP_NUM_THREADS=1 MPLBACKEND=Agg
# One pytest worker per core (pytest-xdist; PADDYDEM_TEST_WORKERS=0 runs everything in this one
# process). Every test and YADE job runs at one thread (no OpenMP oversubscription), but a scene
# test may start two YADE jobs (yade-batch -j 2, two tillage rows at once) beside the other
# worker's, so up to four share the two cores at a low priority: the scene tests' timeouts
# allow for that. A module whose tests share one fixture of YADE runs (tests/scenes: repose,
# shear, mechanism switches) is one xdist_group, so its runs are made once, on one worker.
exec /usr/bin/python3 -m pytest -q -p no:cacheprovider --doctest-modules \
  -n "${PADDYDEM_TEST_WORKERS:-auto}" --dist loadgroup \
  --ignore=lib/paddydem/sim lib/paddydem tests "$@"
