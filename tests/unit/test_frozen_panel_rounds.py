"""The shear's rounds on the check's panel of packings (profile ``shear_round_seeds``), from the
frozen records (READMEs in data/calibration/standard_2026-12-21_a28_dt_damping and
standard_2026-12-21b_a28_panel_held).

1. Rounds on seed 1 alone calibrate seed 1's packing: at the 28 deg study on the damped step the
   check read seed 1 within 0.4 % of the stage's last round at every stress, and the panel's other
   seeds 3-24 % below it, so the check missed at the shear's own knobs.
2. Rounds on the panel (with soil rolling held where the stage ran it) leave the check where the
   last round ended: within 1 % at every stress, after seven angle rounds.
"""
import json

import numpy as np
import pandas as pd

from paddydem import paths

CAL = paths.DATA / "calibration"


def strengths(df, stage):
    """{(seed, stress [Pa]): strength [Pa]} of one stage's finished runs."""
    d = df[(df["stage"] == stage) & (df["status"] == "ok")]
    return {(int(s), float(p)): float(t) for s, p, t in
            zip(d["p.seed"], d["p.normal_stress"], d["r.tau_strength_Pa"])}


def test_rounds_on_seed_1_calibrate_seed_1s_packing():
    df = pd.read_csv(CAL / "standard_2026-12-21_a28_dt_damping" / "shear_responses.csv")
    last = strengths(df, "shear_v1")          # the stage's last round (seed 1; seed 2 at 50 kPa)
    check = strengths(df, "shear_check")      # seeds 1-4 at the angle's final values
    stresses = sorted({p for _, p in check})
    for p in stresses:
        assert abs(check[(1, p)] / last[(1, p)] - 1) < 0.004
        others = [check[(s, p)] / check[(1, p)] - 1 for s in (2, 3, 4)]
        assert all(-0.24 < o < -0.02 for o in others), (p, others)
    # so the check's mean missed below the round's, at the round's own knobs
    s = json.loads((CAL / "standard_2026-12-21_a28_dt_damping" / "summary.json").read_text())
    assert max(s["shear_check"]["err_pct"]) < -3.0
    assert s["shear_check"]["knobs"] == s["shear"]["best"]["knobs"]


def test_rounds_on_the_panel_leave_the_check_where_they_ended():
    d = CAL / "standard_2026-12-21b_a28_panel_held"
    s = json.loads((d / "summary.json").read_text())
    best, chk = s["shear"]["best"], s["shear_check"]
    assert best["stage"] == "shear_v2" and max(abs(e) for e in best["err_pct"]) <= 3.0
    assert chk["seeds"] == [1, 2, 3, 4] and chk["reached"]
    assert np.allclose(chk["err_pct"], best["err_pct"], atol=1.0)
    # the rounds ran on the check's four packings, 12 runs each
    df = pd.read_csv(d / "shear_responses.csv")
    for r in ("shear_v0", "shear_v1", "shear_v2"):
        assert sorted(df.loc[df["stage"] == r, "p.seed"].unique()) == [1, 2, 3, 4]
        assert (df["stage"] == r).sum() == 12
    # soil rolling stayed where the stage ran it, and the angle's knobs moved a long way
    assert s["shear"]["held"] == {"rolling_ss": 0.2}
    assert chk["params"]["rolling_ss"] == 0.2
    assert chk["params"]["surface_energy"] > 3.0 + 5.0
    # the recorded errors are the runs' means against the targets
    t = {float(k): v for k, v in s["target_shear_Pa"].items()}
    c = strengths(df, "shear_check")
    for j, p in enumerate(sorted(t)):
        mean = np.mean([c[(sd, p)] for sd in (1, 2, 3, 4)])
        assert abs(100 * (mean - t[p]) / t[p] - chk["err_pct"][j]) < 1e-6


def test_the_joint_rounds_at_the_held_pin_chase_the_heaps_scatter():
    """The three joint rounds of the held study (README there, point 3): each predicted 28 deg
    and both tests within tolerance, and each 4-heap mean landed 1.3-2.8 deg off; the local plane
    through their 24 heaps scatters by ~2.8 deg per heap, with no slope in soil friction beyond
    its standard error."""
    s = json.loads((CAL / "standard_2026-12-21b_a28_panel_held" / "summary.json").read_text())
    loops = s["coupling"]["loops"]
    assert [lp["round"] for lp in loops] == [1, 2, 3]
    for lp in loops:
        assert abs(lp["predicted"]["angle_deg"] - 28.0) < 0.05
        assert 1.3 < abs(lp["angle"]["mean"] - lp["predicted"]["angle_deg"]) < 2.9
        assert lp["score"] > 1.0                     # neither round met both tests
    fit = s["coupling"]["model_at_end"]["fit"]
    assert fit["n"] == 24 and 2.5 < fit["residual_sd"] < 3.2
    assert abs(fit["slopes"]["friction_ss"]) < fit["slopes_se"]["friction_ss"]
    assert fit["slopes"]["rolling_ss"] < -2 * fit["slopes_se"]["rolling_ss"]
    assert s["reached"] is False
