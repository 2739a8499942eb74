"""The plow pan's bond strength at the four (Ln, v) corners
(data/tillage/pan_factor1_2026-12-25/README.md), recomputed from the frozen records: with the pan
bonded as the plough layer (pan_bond_factor 1 against 2) every run reads less power (-12 %), and
the power rises faster with v (b_v 0.77 / 0.80 against 0.70 / 0.73), away from the seed's flat deep
edge (0.14)."""
import math

import numpy as np
import pytest
from scipy import stats

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed", "stubble_areal")
SEED_TABLE6 = {"run05": 10.78, "run07": 17.34, "run06": 19.94, "run08": 21.93}   # [kW]


def powers():
    new = study_records(TIL / "pan_factor1_2026-12-25")
    base = study_records(TIL / "areal_study_2026-12-25")
    assert sorted(new) == ["run05_pf1", "run06_pf1", "run07_pf1", "run08_pf1"]
    out = {}
    for run in ("run05", "run06", "run07", "run08"):
        r, b = new[f"{run}_pf1"], base[run]
        assert r["status"] == "ok" and r["params"]["pan_bond_factor"] == 1.0
        assert b["params"]["pan_bond_factor"] == 2.0
        assert all(r["params"][k] == b["params"][k] for k in POINT), run
        out[run] = (r["results"]["power_total_0.9m_kW"], b["results"]["power_total_0.9m_kW"])
    return out


def b_v(p, slow, fast):
    return math.log(p[fast] / p[slow]) / math.log(2.0)


def test_a_weaker_pan_lowers_every_runs_power():
    p = powers()
    shift = np.array([100 * (a / b - 1) for a, b in p.values()])
    assert (shift < 0).all()
    assert shift.mean() == pytest.approx(-12.00, abs=0.01)
    assert stats.ttest_1samp(shift, 0.0).pvalue == pytest.approx(0.026, abs=0.001)


def test_a_weaker_pan_steepens_the_forward_speed_effect_away_from_the_seeds():
    p = powers()
    weak = {k: v[0] for k, v in p.items()}
    strong = {k: v[1] for k, v in p.items()}
    for edge, (slow, fast) in {"Ln 0": ("run05", "run07"), "Ln -80": ("run06", "run08")}.items():
        assert b_v(weak, slow, fast) > b_v(strong, slow, fast) + 0.05, edge
    assert b_v(strong, "run06", "run08") == pytest.approx(0.725, abs=0.001)
    assert b_v(weak, "run06", "run08") == pytest.approx(0.796, abs=0.001)
    assert b_v(SEED_TABLE6, "run06", "run08") == pytest.approx(0.137, abs=0.001)
    # and the Ln effect at 1.2 m/s grows (the seed's is 4.6 kW)
    assert weak["run08"] - weak["run07"] > strong["run08"] - strong["run07"] > 11.0
