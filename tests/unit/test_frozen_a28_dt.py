"""The frozen 28 deg study on the damped time step (data/calibration/standard_2026-12-21_a28_dt_damping):
its records give the end states its README states, every run took the step the profile's rule
gives, and its heaps took about a third fewer steps than the same study on the flat 0.5 step."""
import json

import numpy as np
import pandas as pd
import pytest

from paddydem import calibration, heap, paths
from paddydem.sim import materials

CAL = paths.DATA / "calibration"
STUDY = CAL / "standard_2026-12-21_a28_dt_damping"
FLAT = CAL / "standard_2026-12-20c_a28_packing_factors"      # the same study, flat 0.5 step


def frame(folder, name):
    d = pd.read_csv(folder / f"{name}_responses.csv")
    return d[d["status"] == "ok"]


def shear_err(shear, stage, summary):
    chk = shear[shear["stage"] == stage]
    taus = chk.groupby("p.normal_stress")["r.tau_strength_Pa"].mean().to_numpy()
    targets = np.array([summary["target_shear_Pa"][k]
                        for k in sorted(summary["target_shear_Pa"], key=float)])
    return 100 * (taus - targets) / targets


def test_end_states_from_the_records():
    summary = json.loads((STUDY / "summary.json").read_text())
    verify, shear = frame(STUDY, "verify"), frame(STUDY, "shear")
    # first loop: the angle met on verification round 2, the shear check missed
    a = verify[verify["stage"] == "verify2"]["r.angle_deg"].to_numpy()
    assert len(a) == 4
    assert calibration.percent_error(heap.mean_ci(a)[0], 28.0) == pytest.approx(0.229, abs=1e-3)
    assert shear_err(shear, "shear_check", summary) == pytest.approx([-7.09, -3.84, -4.68], abs=0.01)
    # end state: joint round 2, the shear met and the angle +1.16 %
    fin = summary["final"]
    assert fin["angle"]["stage"] == "joint_v2" and fin["shear_check"]["stage"] == "shear_check_j2"
    a = verify[verify["stage"] == "joint_v2"]["r.angle_deg"].to_numpy()
    assert calibration.percent_error(a.mean(), 28.0) == pytest.approx(fin["angle"]["error_pct"])
    assert fin["angle"]["error_pct"] == pytest.approx(1.165, abs=1e-3)
    err = shear_err(shear, "shear_check_j2", summary)
    assert err == pytest.approx(fin["shear_check"]["err_pct"]) and np.all(np.abs(err) < 3.0)
    assert summary["reached"] is False


def test_every_run_took_the_rules_step():
    for name in ("pb", "sa", "bbd", "verify"):
        d = frame(STUDY, name)
        assert d["p.dt_damping"].all() and np.allclose(d["p.dt_factor"], 1.13)
        low = np.minimum(d["p.restitution_ss"], d["p.restitution_sw"])
        want = [1.13 * materials.damped_step_factor(e) for e in low]
        assert np.allclose(d["r.dt_pwave_factor"], want)
    shear = frame(STUDY, "shear")
    assert np.allclose(shear["r.dt_pwave_factor"], 1.13 * materials.damped_step_factor(0.3))


@pytest.mark.parametrize("stage, most", [("pb", 0.9), ("sa", 0.7), ("bbd", 0.7), ("shear", 0.9)])
def test_fewer_steps_than_on_the_flat_step(stage, most):
    new, old = frame(STUDY, stage)["r.steps"].mean(), frame(FLAT, stage)["r.steps"].mean()
    assert new / old < most
