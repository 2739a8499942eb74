"""The standard tillage study with mass-scaled straw AND stubble at the doubled step, against the
jam study (half step, Table 3 / Table 2 masses) and against the heavy-straw study (doubled step,
Table 2 stubble), from the frozen records (data/tillage/heavy_stubble_study_2026-12-21/README.md;
docs/tillage.md "Mass-scaled straw").

1. The runs pair with both studies: same design point and packing seed, the straw where it lay,
   the stubble 4 x heavier, the step the heavy-straw study's.
2. PC agrees with the jam study on average, but by cancellation: against the heavy-straw study
   (same step) the heavier stubble raises PC, mostly through the front shaft, while the rear
   shaft keeps the doubled step's shift against the jam study.
"""
from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
STUDY = "heavy_stubble_study_2026-12-21"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed")


def records(study):
    return study_records(TIL / study)


def test_mass_scaled_stubble_runs_pair_with_the_heavy_straw_and_jam_studies():
    hs, heavy, jam = records(STUDY), records("heavy_straw_study_2026-12-21"), \
        records("standard_study_2026-12-18_jam")
    assert len(hs) == 17 and set(hs) == set(heavy) and set(hs) <= set(jam)
    for run, r in hs.items():
        h = heavy[run]
        assert all(r["params"][k] == h["params"][k] == jam[run]["params"][k] for k in POINT), run
        assert r["params"]["stubble_density_scale"] == 4.0 and "stubble_density_scale" not in h["params"]
        assert r["params"]["straw_density_scale"] == 4.0 and r["params"]["clump_dt_scale"] == 1.0
        assert r["results"]["n_straw"] == h["results"]["n_straw"]
        assert r["results"]["n_stubble"] == h["results"]["n_stubble"] == 5
        assert abs(r["results"]["straw_surface_mass_before_kg"]
                   - h["results"]["straw_surface_mass_before_kg"]) < 1e-12
        # the doubled step, unless the run was redone at half of it
        base = h["results"]["dt_s"] / h["results"]["dt_retry_scale"]
        assert abs(r["results"]["dt_s"] / r["results"]["dt_retry_scale"] / base - 1) < 1e-9


def test_heavier_stubble_raises_the_front_power_and_cancels_the_steps_pc_shift(load_script):
    """compare_tillage_runs' paired shifts: against the jam study PC does not move on average
    while the rear shaft reads lower; against the heavy-straw study (same step) PC and the front
    shaft read higher, the rear shaft not significantly."""
    cmp = load_script("compare_tillage_runs")
    hs = cmp.load(TIL / STUDY)
    vs_jam, _ = cmp.shifts(cmp.paired(cmp.load(TIL / "standard_study_2026-12-18_jam"), hs))
    assert vs_jam.loc["PC", "p"] > 0.5 and abs(vs_jam.loc["PC", "mean"]) < 2
    assert vs_jam.loc["PC_rear", "mean"] < -2 and vs_jam.loc["PC_rear", "p"] < 0.05
    vs_heavy, _ = cmp.shifts(cmp.paired(cmp.load(TIL / "heavy_straw_study_2026-12-21"), hs))
    assert vs_heavy.loc["PC", "mean"] > 2 and vs_heavy.loc["PC", "p"] < 0.05
    assert vs_heavy.loc["PC_front", "mean"] > 3 and vs_heavy.loc["PC_front", "p"] < 0.05
    assert vs_heavy.loc["PC_rear", "p"] > 0.05
