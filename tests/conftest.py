"""Shared pytest set-up: the package is imported from lib/ (run_tests.sh sets PYTHONPATH too)."""
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "lib"))
os.environ.setdefault("OMP_NUM_THREADS", "1")
