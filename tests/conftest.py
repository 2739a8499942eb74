"""Shared pytest set-up: the package is imported from lib/ (run_tests.sh sets PYTHONPATH too)."""
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "lib"))
os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture
def load_script():
    """Fixture: ``load_script(name)`` is the module of ``scripts/<name>.py`` (entry points are
    files, not a package)."""
    import importlib.util

    def load(name):
        spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod
    return load


@pytest.fixture
def refused(tmp_path, monkeypatch, capsys, load_script):
    """Fixture: ``refused(script, argv)`` runs ``scripts/<script>.py``'s ``main(argv)`` with out/
    in a temporary folder, asserts that it refuses before anything is written (exit 2, exactly
    one line on stderr, no out/ folder made) and returns that line."""
    from paddydem import paths
    out = tmp_path / "out"
    monkeypatch.setattr(paths, "OUT", out)

    def run(script, argv):
        assert load_script(script).main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1, err
        assert not out.exists()
        return err[0]
    return run


@pytest.fixture
def frozen_verification():
    """Fixture: ``frozen_verification(study_dir, columns)`` checks a frozen tillage study's
    verification at its optimum (Design-Expert's confirmation) against its own records: the
    runs of ``verify/`` (seeds 11-13) ran at ``summary["optimum"]["natural"]``, and for every
    response ({summary name: record results column}) the summary's values, mean and error %
    are those runs' and the mean lies inside the 95 % PI. Returns (summary, verify records)."""
    import json

    import numpy as np

    from paddydem.records import study_records

    def check(study_dir, columns):
        summary = json.loads((Path(study_dir) / "summary.json").read_text())
        runs = study_records(Path(study_dir) / "verify")
        assert sorted(runs) == ["verify_s11", "verify_s12", "verify_s13"]
        opt = summary["optimum"]["natural"]
        for rec in runs.values():
            assert all(np.isclose(rec["params"][k], opt[k]) for k in opt)
        for resp, col in columns.items():
            v = summary["verification"][resp]
            sims = [runs[r]["results"][col] for r in sorted(runs)]
            assert v["values"] == sims and np.isclose(v["mean"], np.mean(sims))
            assert np.isclose(v["error_pct"], abs(np.mean(sims) - v["predicted"]) / v["predicted"] * 100)
            assert v["pi95_low"] <= v["mean"] <= v["pi95_high"] and v["inside_pi95"]
        return summary, runs
    return check
