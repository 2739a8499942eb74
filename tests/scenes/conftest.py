"""Helpers to run real (tiny) YADE scenes from pytest through the project's own pipeline.

``run_table(scene, rows, tmp_path)`` writes a yade-batch table (one dict per run, with a
``description``), runs it with ``python3 -m paddydem.batch SCENE TABLE --study t -j 2 --out TMP``
(yade-batch -> ``scripts/yade-quiet -x scripts/sim_<scene>.py``, one job per core at one thread)
and returns ``{description: record dict}`` read from the run records. Packings are cached in the
normal ``out/cache/packings`` (so a second test session does not regenerate them).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "lib"), OMP_NUM_THREADS="1")


def run_table(scene, rows, tmp_path, study="t", timeout=1500, allow_fail=False):
    """Run ``rows`` (list of dicts) of ``scene``; return {description: record} (a failed run fails
    the test unless ``allow_fail``)."""
    sys.path.insert(0, str(ROOT / "lib"))
    from paddydem import tables, parameters
    columns = ["description"] + sorted({k for r in rows for k in r} - {"description"})
    defaults = parameters.defaults(scene)
    rows = [dict({c: defaults.get(c) for c in columns}, **r) for r in rows]
    table = Path(tmp_path) / f"{scene}.table"
    tables.write(table, columns, rows, overwrite=True)
    out = Path(tmp_path) / "out"
    proc = subprocess.run(["nice", sys.executable, "-m", "paddydem.batch", scene, str(table),
                           "--study", study, "-j", "2", "--out", str(out)], env=ENV,
                          capture_output=True, text=True, timeout=timeout)
    recs = {}
    for r in rows:
        f = out / study / "runs" / r["description"] / "record.json"
        recs[r["description"]] = json.loads(f.read_text()) if f.exists() else None
    bad = [d for d, rec in recs.items() if rec is None or rec["status"] != "ok"]
    if bad and not allow_fail:
        logs = ""
        for d in bad:
            lf = out / study / "logs" / f"{d}.log"
            if lf.exists():
                logs += f"\n--- {d}.log ---\n" + lf.read_text()[-3000:]
        pytest.fail(f"runs failed: {bad}\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}{logs}")
    return recs
