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
