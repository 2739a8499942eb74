"""The standard tillage study with mass-scaled straw against the jam study, from the frozen records
(data/tillage/heavy_straw_study_2026-12-21/README.md; docs/tillage.md "Mass-scaled straw").

1. The same design point and packing seed per run, so the runs pair; the straw lies where it lay
   (same count, same surface mass: the record's masses are Table 3's, the x4 divided back).
2. The doubled step lowers PC: most runs lower, the mean ratio a few per cent below 1.
"""
import numpy as np

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed")


def records(study):
    return study_records(TIL / study)


def test_mass_scaled_straw_pairs_with_the_jam_study_and_lowers_pc():
    heavy, jam = records("heavy_straw_study_2026-12-21"), records("standard_study_2026-12-18_jam")
    assert len(heavy) == 17 and set(heavy) <= set(jam)
    ratios = []
    for run, h in heavy.items():
        j = jam[run]
        assert all(h["params"][k] == j["params"][k] for k in POINT), run
        # the jam study predates the parameter: its straw had Table 3's density
        assert h["params"]["straw_density_scale"] == 4.0 and "straw_density_scale" not in j["params"]
        # the doubled step (x the half of a retry)
        assert h["params"]["clump_dt_scale"] == 1.0
        assert np.isclose(h["results"]["dt_s"], 2 * h["results"]["dt_retry_scale"] * j["results"]["dt_s"],
                          rtol=1e-6)
        assert h["results"]["n_straw"] == j["results"]["n_straw"]
        assert np.isclose(h["results"]["straw_surface_mass_before_kg"],
                          j["results"]["straw_surface_mass_before_kg"], rtol=1e-9)
        ratios.append(h["results"]["power_total_0.9m_kW"] / j["results"]["power_total_0.9m_kW"])
    ratios = np.array(ratios)
    assert (ratios < 1).sum() >= 12
    assert 0.95 < ratios.mean() < 0.99
    # the retried runs ran at half the step (the jam study's), the others at the doubled one
    retried = sorted(r for r, h in heavy.items() if h["results"]["dt_retry_scale"] != 1.0)
    assert retried == ["run06", "run08"]


def test_the_doubled_steps_power_shift_sits_in_the_rear_shaft_not_in_the_jam_guard(load_script):
    """scripts/compare_tillage_runs.py's paired shifts on the two frozen studies: the rear shaft
    reads clearly lower, the front one not; and the PC shift does not follow the stubbles the
    guard took out: at equal stubbles it is still a few per cent."""
    cmp = load_script("compare_tillage_runs")
    p = cmp.paired(cmp.load(TIL / "standard_study_2026-12-18_jam"),
                   cmp.load(TIL / "heavy_straw_study_2026-12-21"))
    assert p["stubbles_rear_after"].notna().all() and (p["stubbles_front_before"] <= 5).all()
    tab, jam = cmp.shifts(p)
    assert tab.loc["PC_rear", "p"] < 1e-3 and -8 < tab.loc["PC_rear", "mean"] < -4
    assert tab.loc["PC_front", "p"] > 0.1
    assert jam["n"] == 17 and jam["stubble_shift_mean"] < 0      # the guard took out more
    assert abs(jam["slope"]) < 2 * jam["slope_se"]                # ... and that is not the shift
    assert jam["intercept"] + 2 * jam["intercept_se"] < 0
