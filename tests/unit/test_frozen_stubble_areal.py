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


def test_the_centre_at_the_seeds_stubble_density_and_a_run_repeated_bit_for_bit():
    """data/tillage/stubble_areal_centre_2026-12-25/README.md: run05 again on another day and
    commit reads the same power and burial to the bit; with the centre replicates on packings
    2-5 the nine distinct pairs read PC +1.9 % (p 0.04) and M unchanged."""
    first = study_records(TIL / "stubble_areal_2026-12-24")
    centre = study_records(TIL / "stubble_areal_centre_2026-12-25")
    base = study_records(TIL / "wedge_study_2026-12-21")
    assert sorted(centre) == ["run05", "run14", "run15", "run16", "run17"]
    assert centre["run05"]["git_commit"] != first["run05"]["git_commit"]
    for k in ("power_total_0.9m_kW", "straw_burial_rate_pct", "n_soil"):
        assert centre["run05"]["results"][k] == first["run05"]["results"][k]
    runs = dict(first, **centre)
    pc = {k: 100 * (r["results"]["power_total_0.9m_kW"] / base[k]["results"]["power_total_0.9m_kW"] - 1)
          for k, r in runs.items()}
    for k, r in runs.items():
        assert all(r["params"][p] == base[k]["params"][p] for p in POINT), k
        assert r["results"]["n_stubble"] == 3 and base[k]["results"]["n_stubble"] == 5
    shift = np.array(list(pc.values()))
    assert len(shift) == 9 and shift.mean() == pytest.approx(1.92, abs=0.01)
    assert stats.ttest_1samp(shift, 0.0).pvalue == pytest.approx(0.0435, abs=5e-4)
    dm = [r["results"]["straw_burial_rate_pct"] - base[k]["results"]["straw_burial_rate_pct"]
          for k, r in runs.items()]
    assert abs(np.mean(dm)) < 0.1
    centre_pc = [runs[k]["results"]["power_total_0.9m_kW"] for k in ("run13", "run14", "run15", "run16", "run17")]
    assert np.mean(centre_pc) == pytest.approx(15.20, abs=0.01)
    assert np.std(centre_pc, ddof=1) == pytest.approx(0.59, abs=0.01)
