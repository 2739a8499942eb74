"""The frozen 27 deg study (data/calibration/standard_2026-12-20e_a27): its records give the
errors its summary and README state, and its joint rounds on fresh packings read higher than
its verification panel (packings 1-4) at nearby knobs. (Not a low panel: a heap's angle on one
packing is re-drawn by any change of the run, data/calibration/dt_damping_standard_2026-12-21;
the gap is the stopping rule's winner's curse.)"""
import json

import numpy as np
import pandas as pd
import pytest

from paddydem import calibration, heap, joint, paths

STUDY = paths.DATA / "calibration" / "standard_2026-12-20e_a27"


@pytest.fixture(scope="module")
def frozen():
    summary = json.loads((STUDY / "summary.json").read_text())
    verify = pd.read_csv(STUDY / "verify_responses.csv")
    shear = pd.read_csv(STUDY / "shear_responses.csv")
    return summary, verify, shear


def _angles(verify, stage):
    d = verify[(verify["stage"] == stage) & (verify["status"] == "ok")]
    return d["r.angle_deg"].to_numpy(), d["p.seed"].to_numpy()


def test_the_first_loops_end_state_from_its_records(frozen):
    summary, verify, shear = frozen
    a, seeds = _angles(verify, "verify5")
    assert sorted(seeds) == [1, 2, 3, 4]
    mean, half, _ = heap.mean_ci(a)
    assert calibration.percent_error(mean, 27.0) == pytest.approx(0.5085, abs=1e-3)
    assert summary["final"]["angle"]["error_pct"] == pytest.approx(0.5085, abs=1e-3)
    # the shear check: the mean over packings 1-4 per stress against the targets
    chk = shear[(shear["stage"] == "shear_check") & (shear["status"] == "ok")]
    assert sorted(set(chk["p.seed"])) == [1, 2, 3, 4] and len(chk) == 12
    taus = chk.groupby("p.normal_stress")["r.tau_strength_Pa"].mean()
    targets = np.array([summary["target_shear_Pa"][k]
                        for k in sorted(summary["target_shear_Pa"], key=float)])
    err = 100 * (taus.to_numpy() - targets) / targets
    assert err == pytest.approx([-3.548, -1.933, -3.331], abs=1e-3)
    assert summary["shear_check"]["err_pct"] == pytest.approx(err.tolist(), abs=1e-9)
    assert summary["reached"] is False


def test_fresh_packings_read_higher_than_the_verification_panel(frozen):
    summary, verify, _ = frozen
    panel = np.concatenate([_angles(verify, f"verify{r}")[0] for r in (3, 4, 5, 6)])
    fresh = np.concatenate([_angles(verify, f"joint_v{r}")[0] for r in (1, 2, 3)])
    seeds = np.concatenate([_angles(verify, f"joint_v{r}")[1] for r in (1, 2, 3)])
    assert not set(seeds) & {1, 2, 3, 4} and len(fresh) == 12
    pooled = joint.pooled_rounds(summary["coupling"]["loops"], 27.0,
                                 [summary["target_shear_Pa"][k] for k in
                                  sorted(summary["target_shear_Pa"], key=float)])
    assert pooled["angle_deg"] == pytest.approx(fresh.mean(), abs=1e-9)
    assert pooled["angle_deg"] == pytest.approx(29.046, abs=1e-3)
    assert fresh.mean() - panel.mean() > 1.5
