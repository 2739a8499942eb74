"""YADE-side wrapper for bench_tillage.py --engine-timing: one scene job with YADE's engine timing.

    YADE_BATCH=t.table:2 PADDYDEM_RUN_ROOT=... PADDYDEM_TIMING_OUT=timing.json \\
        scripts/yade-quiet --threads=1 -x bench/timed_job.py

Runs the job exactly as scripts/sim_tillage.py does, with ``O.timingEnabled`` on, and writes
every engine's label or class, execution count and time [s] (``Engine.execTime`` is in ns) to
PADDYDEM_TIMING_OUT.
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from yade import O  # noqa: E402

O.timingEnabled = True
from paddydem.sim import runner  # noqa: E402

code = runner.main(os.environ.get("PADDYDEM_SCENE", "tillage"))
rows = [{"engine": e.label or e.__class__.__name__, "count": int(e.execCount),
         "time_s": e.execTime * 1e-9} for e in O.engines]
with open(os.environ["PADDYDEM_TIMING_OUT"], "w") as fh:
    json.dump(rows, fh, indent=1)
os._exit(code)
