"""The standard tillage study in a 1.2 m bin instead of 1.5 m, from the frozen records
(data/tillage/bin12_study_2026-12-22/README.md; docs/tillage.md "A shorter bin").

It costs 0.64 x the work of the standard study (fewer spheres, a shorter travel), still reads
the seed's three PC main effects at p < 0.001, but its power is not the 1.5 m bin's: -4 % paired
by design point, most of it the rear shaft's. The numbers are recomputed from the records."""
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from paddydem import paths, rsm
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
STUDY, BASE = TIL / "bin12_study_2026-12-22", TIL / "wedge_study_2026-12-21"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed")


def sphere_steps(recs):
    return sum(r["results"]["n_spheres"] * r["results"]["steps"] for r in recs.values())


def test_the_shorter_bin_is_the_standard_studys_design_at_two_thirds_of_the_work():
    new, base = study_records(STUDY), study_records(BASE)
    assert len(new) == 17 and set(new) == set(base)
    for run, r in new.items():
        assert all(r["params"][k] == base[run]["params"][k] for k in POINT), run
        assert r["params"]["length"] == 1.2 and r["params"]["straw_length"] == 0.6
        assert r["status"] == "ok" and r["results"]["zone_x1_m"] == pytest.approx(0.63)
    ratio = sphere_steps(new) / sphere_steps(base)
    assert 0.60 < ratio < 0.68                      # 0.77 x the spheres, 0.85 x the steps
    assert sum(r["wall_time_s"] for r in new.values()) / 60 == pytest.approx(111.0, abs=0.5)


def test_it_reads_the_seeds_pc_effects_but_4_percent_less_power():
    new, base = study_records(STUDY), study_records(BASE)
    coded = pd.read_csv(STUDY / "design_coded.csv").set_index("description")
    coded["PC"] = [new[r]["results"]["power_total_0.9m_kW"] for r in coded.index]
    fit = rsm.fit(coded, "PC", rsm.quadratic_terms("ABC"), symbols="ABC")
    for term, value in (("A", 4.20), ("B", 1.73), ("C", 3.49)):
        assert fit.coefficients[term] == pytest.approx(value, abs=0.01)
        assert fit.anova.loc[term, "p"] < 1e-3
    runs = sorted(new)
    shift = np.array([new[r]["results"]["power_total_0.9m_kW"] / base[r]["results"]["power_total_0.9m_kW"] - 1
                      for r in runs]) * 100
    assert shift.mean() == pytest.approx(-4.02, abs=0.01) and (shift < 0).sum() == 14
    assert stats.ttest_1samp(shift, 0.0).pvalue < 0.002
    rear = np.array([new[r]["results"]["power_rear_0.9m_kW"] / base[r]["results"]["power_rear_0.9m_kW"] - 1
                     for r in runs]) * 100
    assert rear.mean() == pytest.approx(-6.47, abs=0.01)
    # the centre's scatter (pure error) grows with the shorter windows: sd 0.39 -> 0.65 kW
    centre = [r for r in runs if r >= "run13"]
    sd = np.std([new[r]["results"]["power_total_0.9m_kW"] for r in centre], ddof=1)
    assert sd == pytest.approx(0.65, abs=0.01)
    # a third of the straws tracked in the shorter zone
    assert sum(new[r]["results"]["straw_tracked_n"] for r in runs) < 0.45 * sum(
        base[r]["results"]["straw_tracked_n"] for r in runs)


def test_the_rear_shafts_power_is_not_steady_along_the_short_bin(load_script):
    """From the frozen torque series (runs/*/torque.csv.gz, scripts/power_along_bin.py): over
    the 17 runs the rear shaft's first 0.1 m reads 1.35x its window's mean and 0.6-0.7 m 0.75x;
    the front shaft stays within 8 %."""
    pab = load_script("power_along_bin")
    df = pd.concat([pab.profile(STUDY / "runs" / r, 0.1) for r in sorted(study_records(STUDY))])
    df["i"] = df.groupby(["run", "shaft"]).cumcount()
    df["rel"] = df["power_kW"] / df.groupby(["run", "shaft"])["running_kW"].transform("last")
    rel = df.groupby(["shaft", "i"])["rel"].mean()
    assert rel["rear"].round(3).tolist() == [1.345, 0.953, 0.745, 0.957]
    assert (abs(rel["front"] - 1) < 0.08).all()
    # the running mean over the whole window is the record's power
    last = df.groupby(["run", "shaft"])["running_kW"].last()
    rec = study_records(STUDY)
    assert last[("run13", "rear")] == pytest.approx(rec["run13"]["results"]["power_rear_0.9m_kW"], rel=1e-4)   # the CSV keeps 6 digits


def test_the_torque_scripts_read_the_frozen_compressed_series(load_script, tmp_path):
    """The study keeps its torque series as torque.csv.gz (records.run_file finds it):
    scripts/torque_rattle.py's window means are the records' torques, and
    scripts/fig_tillage_torque.py draws the same runs."""
    rec = study_records(STUDY)
    table = load_script("torque_rattle").rattle_table(STUDY)
    assert len(table) == 2 * len(rec)
    for row in table.itertuples():
        assert row.mean_drive_torque_Nm == pytest.approx(
            rec[row.run]["results"][f"torque_{row.shaft}_Nm"], rel=1e-4), (row.run, row.shaft)
    fig = load_script("fig_tillage_torque")
    assert [d.name for d in fig.run_dirs(STUDY, ["run01", "run17"])] == ["run01", "run17"]
    assert fig.main([str(STUDY), "--runs", "run01", "--out", str(tmp_path / "t.png")]) == 0
    assert (tmp_path / "t.png").stat().st_size > 10_000
