"""The standard slice at the seed's stubble density (data/tillage/stubble_areal_2026-12-24/README.md):
five runs of the standard study on the same packings with stubble_areal 1 read ~2 % more power,
every one of them higher; recomputed from the frozen records."""
import numpy as np
import pytest
from scipy import stats

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed")


def test_the_seeds_stubble_density_raises_the_power_by_two_percent():
    new = study_records(TIL / "stubble_areal_2026-12-24")
    base = study_records(TIL / "wedge_study_2026-12-21")
    assert sorted(new) == ["run05", "run06", "run07", "run08", "run13"]
    shift = []
    for run, r in new.items():
        b = base[run]
        assert all(r["params"][k] == b["params"][k] for k in POINT), run
        assert r["params"]["stubble_areal"] == 1 and r["status"] == "ok"
        assert (r["results"]["n_stubble"], b["results"]["n_stubble"]) == (3, 5)
        assert r["results"]["n_soil"] - b["results"]["n_soil"] == 83
        shift.append(100 * (r["results"]["power_total_0.9m_kW"] / b["results"]["power_total_0.9m_kW"] - 1))
    shift = np.array(shift)
    assert (shift > 0).all()
    assert shift.mean() == pytest.approx(2.17, abs=0.01)
    assert stats.ttest_1samp(shift, 0.0).pvalue == pytest.approx(0.0238, abs=5e-4)
