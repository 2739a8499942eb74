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
