"""Every entry-point script at least compiles and answers --help (plain-Python ones) quickly."""
import py_compile
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted((ROOT / "scripts").glob("*.py")) + sorted((ROOT / "bench").glob("*.py"))
PLAIN = ["audit_paper.py", "study_tillage.py", "study_ck_vs_dt.py", "study_calibration.py",
         "calibrate_tillage_bonds.py"]


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_compiles(script, tmp_path):
    py_compile.compile(str(script), cfile=str(tmp_path / "x.pyc"), doraise=True)


@pytest.mark.parametrize("name", PLAIN)
def test_help(name):
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / name), "--help"], capture_output=True,
                          text=True, timeout=60, env={"PYTHONPATH": str(ROOT / "lib"), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0 and "usage" in proc.stdout.lower()


@pytest.mark.parametrize("name", [p.stem for p in SCRIPTS if p.parent.name == "scripts"
                                  and ">>>" in p.read_text()])
def test_script_doctests(name, load_script):
    # run_tests.sh collects the doctests of lib/ only; the plain-Python scripts' examples run here
    import doctest
    res = doctest.testmod(load_script(name), optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0, res
