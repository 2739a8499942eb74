"""The steepest path's stopping rule (``calibration.steepest_path_stop``, profile
``sa_sequential``) replayed on the paths the frozen standard studies ran in full.

Each frozen study ran all of its path's steps in one batch. Replaying them in batches of 2 (the
profile's ``cores``) through the rule says which steps a sequential path would have run and
which point it would have centred the Box-Behnken on. The replay is by records, not by new
runs: a step's heap is the same run whether or not the steps after it exist (one thread is
deterministic, and the run names hash the whole planned path).
"""
import json
from pathlib import Path

import pandas as pd
import pytest

from paddydem import calibration

CAL = Path(__file__).resolve().parents[2] / "data" / "calibration"


def frozen_paths():
    """{(target, path angles): (centre the direction came from, frozen best step, study)} over
    the frozen studies, one entry per distinct path and target."""
    out = {}
    for d in sorted(CAL.glob("standard_*")):
        if not (d / "sa_responses.csv").exists() or not (d / "summary.json").exists():
            continue
        s = json.loads((d / "summary.json").read_text())
        df = pd.read_csv(d / "sa_responses.csv")
        path = df[df["stage"] == "sa"].sort_values("description")["r.angle_deg"].tolist()
        # before 2026-12-17 d the direction came from the PB mean, and the summary said so later
        came = s["steepest"].get("direction_from") or {"pb_mean": sum(s["pb"]["angles"]) / len(s["pb"]["angles"])}
        centre = came["mean"] if "mean" in came else came["pb_mean"]
        key = (s["target_angle_deg"], tuple(round(a, 6) for a in path))
        out.setdefault(key, (centre, s["steepest"]["best_step"], d.name))
    return out


def replay(centre, target, path, width=2):
    """(steps run beyond step 0, the chosen step, why the path stopped)."""
    run = []
    rest = list(path[1:])
    why = "all steps"
    while rest:
        run += rest[:width]
        rest = rest[width:]
        stop, reason = calibration.steepest_path_stop(centre, target, run)
        if stop:
            why = reason
            break
    ys = [path[0]] + run
    best = min(range(len(ys)), key=lambda i: abs(ys[i] - target))
    return len(run), best, why


def test_the_rule_keeps_the_frozen_centre_on_all_paths_but_one_and_saves_heaps():
    paths = frozen_paths()
    assert len(paths) >= 10
    same, saved, differ = 0, 0, []
    for (target, path), (centre, best, name) in paths.items():
        n_run, chosen, why = replay(centre, target, path)
        saved += len(path) - 1 - n_run
        if chosen == best:
            same += 1
        else:
            differ.append((name, target, path, best, chosen, why))
    # the one that differs: the 30 deg path of 2026-12-17 e, 26.80 then 35.07 (crossed) then
    # 30.95; the full path centred on its 4th point, the sequential one stops at the crossing
    assert same >= len(paths) - 1, differ
    for name, target, path, best, chosen, why in differ:
        assert why == "crossed" and abs(path[chosen] - target) < 3.0, differ
    print(f"{same} of {len(paths)} paths keep their centre; {saved} heaps not run")
    # the steps not run: at least one per path on average
    assert saved >= len(paths), saved


@pytest.mark.parametrize("centre, target, steps, expect", [
    (28.85, 28.0, [22.79], (True, "crossed")),          # descending: past the target at step 1
    (26.99, 28.0, [27.93, 29.43], (True, "crossed")),   # ascending: past it at step 2
    (26.99, 30.0, [27.93, 29.43], (False, "")),          # still below: the next batch runs
    (26.99, 30.0, [27.93, 29.43, 24.12], (False, "")),   # one step back may be scatter
    (26.99, 30.0, [27.93, 29.43, 24.12, 23.0], (True, "turned")),
    (26.0, 30.0, [25.0, 24.0], (True, "turned")),        # the wrong way from the start
    (28.0, 28.0, [25.0], (True, "crossed")),             # a centre on the target
])
def test_stop_rule_cases(centre, target, steps, expect):
    assert calibration.steepest_path_stop(centre, target, steps) == expect
