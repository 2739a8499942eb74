"""scripts/study_ck_vs_dt.py's comparison of CK and DT runs (Table 13 style), on synthetic records."""

import numpy as np
import pandas as pd
import pytest


def test_compare_means_sd_and_letters(load_script):
    mod = load_script("study_ck_vs_dt")
    df = pd.DataFrame({
        "description": ["CK_s1", "CK_s2", "CK_s3", "DT_s1", "DT_s2", "DT_s3"],
        # burial: DT clearly higher (letters differ); power: same within the scatter
        "r.straw_burial_rate_pct": [60.0, 62.0, 61.0, 90.0, 91.0, 92.0],
        "r.power_total_0.9m_kW": [10.0, 14.0, 12.0, 11.0, 15.0, 13.0],
        "r.tillage_depth_mm": [115.0, 118.0, np.nan, 205.0, 210.0, 212.0],
    })
    rows, lines = mod.compare(df, "standard")
    b = rows[rows.indicator == "straw_burial_rate_pct"].set_index("machine")
    assert b.loc["CK", "mean"] == pytest.approx(61.0) and b.loc["DT", "mean"] == pytest.approx(91.0)
    assert b.loc["CK", "sd"] == pytest.approx(1.0) and b.loc["DT", "n"] == 3
    assert b.loc["DT", "letter"] == "a" and b.loc["CK", "letter"] == "b"
    p = rows[rows.indicator == "power_total_0.9m_kW"].set_index("machine")
    assert p.loc["CK", "letter"] == p.loc["DT", "letter"] == "a"
    d = rows[rows.indicator == "tillage_depth_mm"].set_index("machine")
    assert d.loc["CK", "n"] == 2                       # a missing value is left out, not averaged
    # a column the runs do not have is reported n/a, and the field values stand beside ours
    assert any(l.startswith("| depth stability") and "n/a" in l for l in lines)
    burial = next(l for l in lines if l.startswith("| straw burial"))
    assert "61.00 +- 1.00 b" in burial and "91.00 +- 1.00 a" in burial


def test_frozen_study_with_the_jam_guard(load_script):
    """The comparison on the frozen CK vs DT study of 2026-12-18 (jam guard on): the report's
    numbers of docs/tillage.md come from these records, and DT's power is 3.7x CK's."""
    from paddydem import paths
    mod = load_script("study_ck_vs_dt")
    frozen = paths.ROOT / "data" / "tillage" / "ck_vs_dt_standard_2026-12-18_jam"
    df = pd.read_csv(frozen / "responses.csv")
    assert (df["status"] == "ok").all() and len(df) == 6
    rows, lines = mod.compare(df, "standard")
    p = rows[rows.indicator == "power_total_0.9m_kW"].set_index("machine")
    assert p.loc["CK", "mean"] == pytest.approx(4.45, abs=0.01)
    assert p.loc["DT", "mean"] == pytest.approx(16.41, abs=0.01)
    assert p.loc["CK", "letter"] != p.loc["DT", "letter"]
    d = rows[rows.indicator == "tillage_depth_loosened_mm"].set_index("machine")
    assert d.loc["CK", "mean"] == pytest.approx(142.86, abs=0.01) and d.loc["DT", "letter"] == "a"
    # the frozen report is what compare() writes from the frozen records, but for the field's
    # flatness: Table 13's 3.22 / 2.80 printed as they stand then, in mm (x 10) since 2026-12-21 h
    old = (frozen / "report.md").read_text().splitlines()
    flat = [i for i, l in enumerate(lines) if l.startswith("| surface flatness")]
    assert len(flat) == 1 and lines[flat[0]].endswith("| 32.2 | 28 |")
    assert old[flat[0]] == lines[flat[0]].replace("| 32.2 | 28 |", "| 3.22 | 2.8 |")
    assert old[:flat[0]] + old[flat[0] + 1:] == lines[:flat[0]] + lines[flat[0] + 1:len(old)]
    assert "Eq. (4) defines K in cm" in lines[-1]
    # no shaft rattled with the guard on
    rattle = df.filter(like="r.torque_rattle_").to_numpy(dtype=float)
    assert np.nanmax(rattle) < 2.0


@pytest.mark.parametrize("argv, message", [
    (["--set", "pan_thickness=0.5"], "--set pan_thickness=0.5: is outside [0.0, 0.3] m"),
    (["--set", "n_shafts=2"], "--set n_shafts: set per machine or for both by this comparison"),
    (["--set", "forward_speed=0.9"], "--set forward_speed: set per machine or for both"),
    (["--set", "seed=4"], "--set seed: the packings are the repeats"),
    (["--set", "no_such_knob=1"], "--set no_such_knob: not a parameter of the tillage scene"),
    (["-j", "0"], "-j 0: must be >= 1"),
])
def test_a_bad_option_stops_the_comparison_before_anything_is_written(argv, message, refused):
    assert message in refused("study_ck_vs_dt", argv)


def test_the_set_parameters_are_in_every_run_and_in_the_title(load_script, tmp_path, monkeypatch):
    """--set goes into both machines' table lines (checked, an int parameter as an int) and the
    report's title; the runs themselves are stopped at the batch (nothing runs here)."""
    from paddydem import batch, paths, records, tables
    monkeypatch.setattr(paths, "OUT", tmp_path / "out")
    mod = load_script("study_ck_vs_dt")
    seen = {}

    def no_run(scene, table, study, **kw):
        seen["rows"] = [r for _, r in tables.validate(table, scene)]
        raise records.IncompleteStudy("stopped by the test")
    monkeypatch.setattr(batch, "run_study", no_run)
    monkeypatch.setattr(batch, "report_error", lambda exc: 1)
    assert mod.main(["--profile", "standard", "--set", "pan_thickness=0.15",
                     "--set", "snapshots=0"]) == 1
    rows = seen["rows"]
    assert len(rows) == 6 and {r["pan_thickness"] for r in rows} == {0.15}
    assert {r["snapshots"] for r in rows} == {0} and isinstance(rows[0]["snapshots"], int)
    assert {r["n_shafts"] for r in rows} == {1, 2}
    _, lines = mod.compare(pd.DataFrame({"description": ["CK_s1", "DT_s1"]}), "standard",
                           {"pan_thickness": 0.15})
    assert lines[0].startswith("# CK vs DT in the same soil bin (profile standard, pan_thickness = 0.15)")


def _frozen_comparison(mod, folder, power_ratio):
    """A frozen CK vs DT study: 6 ok runs, its report.md is compare()'s, DT takes
    ``power_ratio`` x CK's power with another letter. Returns (responses, compare rows)."""
    from paddydem import paths
    frozen = paths.ROOT / "data" / "tillage" / folder
    df = pd.read_csv(frozen / "responses.csv")
    assert (df["status"] == "ok").all() and len(df) == 6
    rows, lines = mod.compare(df, "standard")
    assert (frozen / "report.md").read_text().splitlines() == lines
    p = rows[rows.indicator == "power_total_0.9m_kW"].set_index("machine")
    assert p.loc["DT", "mean"] / p.loc["CK", "mean"] == pytest.approx(power_ratio, abs=0.01)
    assert p.loc["CK", "letter"] != p.loc["DT", "letter"]
    return df, rows


def test_frozen_study_at_todays_standard_profile(load_script):
    """CK vs DT at the standard profile of 2026-12-21 g (data/tillage/ck_vs_dt_standard_2026-12-21_wedge/):
    the report is compare()'s, DT takes ~3.6x CK's power, and run by run the power is within a
    few per cent of the jam study's on the same packings."""
    from paddydem import paths
    til = paths.ROOT / "data" / "tillage"
    df, rows = _frozen_comparison(load_script("study_ck_vs_dt"), "ck_vs_dt_standard_2026-12-21_wedge", 3.63)
    assert (df["r.eff.clump_dt_scale"] == 1.0).all() and (df["r.eff.stubble_wedge_time"] == 0.02).all()
    d = rows[rows.indicator == "tillage_depth_loosened_mm"].set_index("machine")
    assert d.loc["CK", "mean"] < 150 < 215 < d.loc["DT", "mean"] < 220      # the 220 mm bed
    jam = pd.read_csv(til / "ck_vs_dt_standard_2026-12-18_jam" / "responses.csv").set_index("description")
    ratio = df.set_index("description")["r.power_total_0.9m_kW"] / jam["r.power_total_0.9m_kW"]
    assert ratio.between(0.93, 1.04).all()


def test_the_deeper_bin_unclips_dts_depth_but_not_its_power(load_script):
    """CK vs DT with the plow pan 150 mm (data/tillage/ck_vs_dt_deep_2026-12-21/) against the
    220 mm bed of the same day, paired by packing seed: DT's bonds-lost depth rises ~9 % (it was
    bounded by the floor 10 mm below its tips), CK's does not, and neither power changes by
    more than a few per cent."""
    from paddydem import paths
    mod = load_script("study_ck_vs_dt")
    til = paths.ROOT / "data" / "tillage"
    deep = pd.read_csv(til / "ck_vs_dt_deep_2026-12-21" / "responses.csv").set_index("description")
    flat = pd.read_csv(til / "ck_vs_dt_standard_2026-12-21_wedge" / "responses.csv").set_index("description")
    assert (deep["status"] == "ok").all() and (deep["p.pan_thickness"] == 0.15).all()
    _, lines = mod.compare(deep.reset_index(), "standard", {"pan_thickness": 0.15})
    frozen = (til / "ck_vs_dt_deep_2026-12-21" / "report.md").read_text().splitlines()
    assert frozen == lines and "pan_thickness = 0.15" in lines[0]
    depth = deep["r.tillage_depth_loosened_mm"] / flat["r.tillage_depth_loosened_mm"]
    dt = [d for d in deep.index if d.startswith("DT")]
    ck = [d for d in deep.index if d.startswith("CK")]
    assert depth[dt].between(1.07, 1.11).all() and depth[ck].between(0.95, 1.0).all()
    assert (deep.loc[dt, "r.tillage_depth_loosened_mm"] > 230).all()
    power = deep["r.power_total_0.9m_kW"] / flat["r.power_total_0.9m_kW"]
    assert power.between(0.93, 1.04).all()


def test_frozen_study_at_the_areal_stubble_profile(load_script):
    """CK vs DT at the standard profile of 2026-12-25 b (the seed's stubble density,
    data/tillage/ck_vs_dt_standard_2026-12-25_areal/): the report is compare()'s, DT still
    takes ~3.6x CK's power, and DT's power rose ~2 % over the profile before on the same
    packings, as the Box-Behnken study's did."""
    from paddydem import paths
    til = paths.ROOT / "data" / "tillage"
    df, _ = _frozen_comparison(load_script("study_ck_vs_dt"), "ck_vs_dt_standard_2026-12-25_areal", 3.64)
    assert (df["r.eff.stubble_areal"] == 1).all() and (df["r.n_stubble"] == 3).all()
    before = pd.read_csv(til / "ck_vs_dt_standard_2026-12-21_wedge" / "responses.csv").set_index("description")
    ratio = df.set_index("description")["r.power_total_0.9m_kW"] / before["r.power_total_0.9m_kW"]
    dt = ratio[[d for d in ratio.index if d.startswith("DT")]]
    assert dt.between(1.01, 1.035).all() and ratio.between(0.98, 1.07).all()
