"""Reference values of tests/unit/test_straw_placement.py: straw poses of clumps.place_straw as
it was before 2026-12-21 h (commit 9d8ac11), when a straw that found no free layer was left out.

    /usr/bin/python3 tests/reference/straw_poses_before_2026-12-21h.py   (from the repository root)

Prints the standard profile's straw count on a synthetic bed (0.15 m wide, straw on x 0.2-1.1 m),
how many the old code placed, the sum of its poses' numbers and its last pose; then, at the
seed's full load on 0.12 m x 0.12 m, how many of the straws the old code placed.
"""
import importlib.util
import subprocess
import tempfile

import numpy as np


def soil(L, W, seed=1):
    """A rough bed top: spheres r 8-12 mm on a 20 mm grid, tops at z ~ 0.22-0.24 m."""
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(np.arange(0, L, 0.02) + 0.01, np.arange(0, W, 0.02) + 0.01)
    return np.column_stack([xs.ravel(), ys.ravel(), 0.21 + rng.uniform(0, 0.01, xs.size),
                            rng.uniform(0.008, 0.012, xs.size)])


def old_clumps(commit="9d8ac11"):
    """``lib/paddydem/sim/clumps.py`` as it was at ``commit``, as a module (from git)."""
    src = subprocess.run(["git", "show", f"{commit}:lib/paddydem/sim/clumps.py"], check=True,
                         capture_output=True, text=True).stdout
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write(src)
    spec = importlib.util.spec_from_file_location("clumps_old", f.name)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


if __name__ == "__main__":
    old = old_clumps()
    n = old.straw_count(0.9 * 0.15, 0.1)
    a = old.place_straw(n, (0.2, 1.1), (0, 0.15), soil(1.2, 0.15), np.random.default_rng(1))
    print(n, len(a), repr(float(sum(p[0].sum() + p[1] for p in a))),
          [repr(float(v)) for v in a[-1][0]], repr(a[-1][1]))
    n2 = old.straw_count(0.12 * 0.12, 1.0)
    a2 = old.place_straw(n2, (0, 0.12), (0, 0.12), soil(0.12, 0.12), np.random.default_rng(1))
    print("full load:", n2, "asked,", len(a2), "placed")
