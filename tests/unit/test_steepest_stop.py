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
        if "stopped" in s["steepest"]:
            continue        # a study that ran the rule itself (sa_sequential): no full path
        df = pd.read_csv(d / "sa_responses.csv")
        path = df[df["stage"] == "sa"].sort_values("description")["r.angle_deg"].tolist()
        # before 2026-12-17 d the direction came from the PB mean, and the summary said so later
        came = s["steepest"].get("direction_from") or {"pb_mean": sum(s["pb"]["angles"]) / len(s["pb"]["angles"])}
        centre = came["mean"] if "mean" in came else came["pb_mean"]
        key = (s["target_angle_deg"], tuple(round(a, 6) for a in path))
        out.setdefault(key, (centre, s["steepest"]["best_step"], d.name))
    return out


def replay(centre, target, path, width=2):
    """(steps run beyond step 0, the chosen step, why the path stopped); ``centre``: the
    response the direction came from, ``path[0]`` step 0 on the path's seed."""
    run = []
    rest = list(path[1:])
    why = "all steps"
    while rest:
        run += rest[:width]
        rest = rest[width:]
        stop, reason = calibration.steepest_path_stop(path[0], target, run, rising=centre < target)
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


@pytest.mark.parametrize("start, target, steps, rising, expect", [
    (28.82, 28.0, [22.79], None, (True, "crossed")),          # descending: past it at step 1
    (24.03, 28.0, [27.93, 29.43], None, (True, "crossed")),   # ascending: past it at step 2
    (24.03, 30.0, [27.93, 29.43], None, (False, "")),          # still below: the next batch
    (24.03, 30.0, [27.93, 29.43, 24.12], None, (False, "")),   # one step back may be scatter
    (24.03, 30.0, [27.93, 29.43, 24.12, 23.0], None, (True, "turned")),
    (26.0, 30.0, [25.0, 24.0], None, (True, "turned")),        # the wrong way from the start
    # the direction from a seed mean above the target, step 0 on the PB seed below it: the
    # path descends, and a first step below the target has crossed it
    (27.7, 28.0, [26.5], False, (True, "crossed")),
    # the 28 deg study of 2026-12-21 b: the seed mean 26.77 sent the path up; step 0 on seed 1
    # read 24.77, the steps 26.17 and 25.91 are both nearer than that: on
    (24.77, 28.0, [26.17, 25.91], True, (False, "")),
])
def test_stop_rule_cases(start, target, steps, rising, expect):
    assert calibration.steepest_path_stop(start, target, steps, rising=rising) == expect


def test_the_studies_that_ran_the_rule_stopped_where_it_says():
    # the studies frozen since sa_sequential: their recorded path (step 0 the centre run on the
    # PB seed) replayed in batches of 2 stops as it did, and none ran a step after the stop
    ran = 0
    for d in sorted(CAL.glob("standard_*")):
        if not (d / "summary.json").exists():
            continue
        s = json.loads((d / "summary.json").read_text())
        sa = s.get("steepest", {})
        if "stopped" not in sa:
            continue
        ran += 1
        ys = [r["angle_deg"] for r in sa["path"]]
        assert sa["path"][0]["description"].startswith("sa_centre_")
        rising = sa["direction_from"]["mean"] < s["target_angle_deg"]
        n_run, best, why = replay(sa["direction_from"]["mean"], s["target_angle_deg"], ys)
        assert n_run == len(ys) - 1 and why == sa["stopped"] and best == sa["best_step"], d.name
        assert rising == sa["maximise"]          # the direction the study recorded
    assert ran >= 2
