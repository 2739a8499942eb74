"""scripts/study_tillage.py's report on the frozen standard study of 2026-12-15 (data/tillage/):
the main effects are set beside the seed's signs, with those that differ or are not significant
named, and the power band is checked; the frozen 105 kPa study's verification against the
model's prediction interval."""
import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FROZEN = ROOT / "data" / "tillage" / "standard_study_2026-12-15"


def test_report_names_differing_signs_and_the_power_band(tmp_path, load_script):
    mod = load_script("study_tillage")
    summary = json.loads((FROZEN / "summary.json").read_text())
    shutil.copy(FROZEN / "responses.csv", tmp_path / "responses.csv")
    mod.report(summary, tmp_path, "standard")
    text = (tmp_path / "report.md").read_text()
    pc = next(l for l in text.splitlines() if l.startswith("Main effects") and "C +" in l and "p 0.00147" in l)
    # PC: A came out negative (seed +) and not significant; C positive and significant
    assert "A - (p 0.699; seed +, DIFFERS, not significant at 0.05)" in pc
    assert "C + (p 0.00147; seed +)" in pc
    m = [l for l in text.splitlines() if l.startswith("Main effects")][1]
    assert "B - (p 0.456; seed +, DIFFERS, not significant at 0.05)" in m
    assert "C - (p 0.158; seed -, not significant at 0.05)" in m
    # frozen PC 15.2-36.3 kW: outside the seed's 10.5-22.6 kW band
    assert "OUTSIDE the seed's 10.5-22.6 kW band" in text
    assert "| run01 |" in text and "| run17 |" in text


def test_report_sets_the_verification_beside_the_prediction_interval(tmp_path, load_script):
    mod = load_script("study_tillage")
    summary = json.loads((FROZEN / "summary.json").read_text())
    shutil.copy(FROZEN / "responses.csv", tmp_path / "responses.csv")
    summary["verification"] = {
        "PC": {"predicted": 7.2, "mean": 12.0, "sd": 0.5, "n": 3, "error_pct": 66.7,
               "pi95_low": 4.0, "pi95_high": 10.4, "inside_pi95": False},
        "M": {"predicted": 93.5, "mean": 92.0, "sd": 2.0, "n": 3, "error_pct": 1.6,
              "pi95_low": 88.0, "pi95_high": 99.0, "inside_pi95": True}}
    mod.report(summary, tmp_path, "standard")
    text = (tmp_path / "report.md").read_text()
    assert "| PC | 7.200 | 4.000 .. 10.400 | 12.000 | 0.500 | 3 | 66.7 | **no** |" in text
    assert "| M | 93.500 | 88.000 .. 99.000 | 92.000 | 2.000 | 3 | 1.6 | yes |" in text


def test_frozen_b105_verification_falls_outside_the_pc_prediction_interval(load_script):
    # the study at the calibrated 105 kPa bonds (data/tillage/standard_study_2026-12-17_b105,
    # docs/tillage.md "Fourth run"): refit from its frozen records, the reduced PC model is
    # linear and puts the optimum corner (Ln 0, 240 r/min, 0.6 m/s) at 7.2 kW; the 3 frozen
    # verification runs there read 15.2 / 8.7 / 9.6 kW, outside the model's 95 % PI for their
    # mean, while M (a constant) passes
    import pandas as pd
    from paddydem import rsmstudy
    mod = load_script("study_tillage")
    b105 = ROOT / "data" / "tillage" / "standard_study_2026-12-17_b105"
    data = rsmstudy.load(b105, mod.RESPONSES)
    summary, fits = rsmstudy.analyse(data, mod.FACTORS, mod.RESPONSES)
    frozen = json.loads((b105 / "summary.json").read_text())
    x0 = [frozen["optimum"]["coded"][f.symbol] for f in mod.FACTORS]
    assert x0 == [-1.0, -1.0, -1.0]
    ver = pd.read_csv(b105 / "verify" / "responses.csv")
    for r in mod.RESPONSES:
        vals = ver[r.column].astype(float)
        c = fits[r.name].confirmation(x0, n=len(vals))
        fv = frozen["verification"][r.name]
        assert c["pi_low"] == pytest.approx(fv["pi95_low"], rel=1e-9)
        assert c["pi_high"] == pytest.approx(fv["pi95_high"], rel=1e-9)
        assert vals.mean() == pytest.approx(fv["mean"], rel=1e-12)
        assert fv["inside_pi95"] == (c["pi_low"] <= vals.mean() <= c["pi_high"])
    assert frozen["verification"]["PC"]["inside_pi95"] is False
    assert frozen["verification"]["PC"]["mean"] > frozen["verification"]["PC"]["pi95_high"]
    assert frozen["verification"]["M"]["inside_pi95"] is True


def test_frozen_b105_has_no_power_for_the_seeds_burial_effects(load_script, tmp_path):
    # why M's main effects are not significant in the 105 kPa study: refit from its frozen
    # records, the full quadratic's residual sd (~5 %) gives the seed's printed M effects
    # (2.17, 0.96, -0.45 % per coded unit) little chance to show at p < 0.05 in one 17-run BBD,
    # while the seed's PC effects (3.07, 1.66, 2.53 kW) are found; the report prints both
    from paddydem import paperdata, rsmstudy
    mod = load_script("study_tillage")
    b105 = ROOT / "data" / "tillage" / "standard_study_2026-12-17_b105"
    data = rsmstudy.load(b105, mod.RESPONSES)
    ref = {k: v["coefficients"] for k, v in paperdata.load_equations()["equations"].items()}
    summary, _ = rsmstudy.analyse(data, mod.FACTORS, mod.RESPONSES, reference=ref)
    m = {k: v["power"] for k, v in summary["responses"]["M"]["main_effects"].items()}
    pc = {k: v["power"] for k, v in summary["responses"]["PC"]["main_effects"].items()}
    assert max(v["power"] for v in m.values()) < 0.5, m
    assert all(v["replicates_for_goal"] is None or v["replicates_for_goal"] >= 3 for v in m.values())
    assert m["A"]["reference_coef"] == 2.17
    assert all(v["power"] > 0.8 for k, v in pc.items() if k != "B"), pc
    # a larger effect is easier to find; se does not depend on the effect
    assert m["A"]["power"] > m["C"]["power"] and m["A"]["se"] == pytest.approx(m["C"]["se"])
    import shutil
    shutil.copy(b105 / "responses.csv", tmp_path / "responses.csv")    # the report's run table
    mod.report(dict(summary, provenance={"fixed": {"profile": "standard"}}), tmp_path, "standard")
    text = (tmp_path / "report.md").read_text()
    assert "Power of this design for the seed's main effects" in text
    assert f"| A | +2.17 | {m['A']['se']:.3g} | {m['A']['power']:.2f} |" in text


def test_frozen_b105_power_scales_faster_with_w_than_the_seeds(load_script, tmp_path):
    # why the power band is missed (docs/tillage.md): over the 17 frozen runs our power grows as
    # w^(2.10 +- 0.36), the seed's Table 6 as w^(1.07 +- 0.26) (a torque nearly independent of
    # w). Per shaft the front one grows faster than the rear (2.41 vs 1.37), but each has se
    # ~0.8, so that split is a pinned reading of these records, not a finding
    mod = load_script("study_tillage")
    b105 = ROOT / "data" / "tillage" / "standard_study_2026-12-17_b105"
    import shutil
    shutil.copy(b105 / "responses.csv", tmp_path / "responses.csv")
    rows = {line.split("|")[1].strip(): line for line in mod.rate_exponents_table(tmp_path)
            if line.startswith("| ") and "+-" in line}
    def b_w(label):
        return float(rows[label].split("|")[2].split("+-")[0])
    assert b_w("seed Table 6 (PC)") == pytest.approx(1.07, abs=0.01)
    assert b_w("PC, both shafts") == pytest.approx(2.10, abs=0.01)
    assert b_w("front shaft") > b_w("PC, both shafts") > b_w("rear shaft") > b_w("seed Table 6 (PC)")


def test_frozen_rattle_tables_come_from_the_runs_and_leave_the_w_exponent(load_script):
    # scripts/torque_rattle.py read the b105 study's and the CK / DT runs' torque series
    # (torque_rattle.csv beside their records): its window means are the records' torques, so
    # the table is of those runs. 11 of 17 BBD runs and 3 of the 6 CK / DT runs rattle; the 6 BBD runs that do not give the
    # same w exponent as all 17 (2.14 +- 0.20 against 2.10 +- 0.36): the rattle is not why the
    # power grows faster with w than the seed's
    import pandas as pd
    mod = load_script("study_tillage")
    for folder, n_bad in (("standard_study_2026-12-17_b105", 11), ("ck_vs_dt_standard_2026-12-17_b105", 3)):
        d = ROOT / "data" / "tillage" / folder
        rt = pd.read_csv(d / "torque_rattle.csv")
        resp = pd.read_csv(d / "responses.csv").set_index("description")
        for _, r in rt.iterrows():
            assert r["mean_drive_torque_Nm"] == pytest.approx(resp.loc[r["run"], f"r.torque_{r['shaft']}_Nm"], rel=1e-5)
        assert mod.rattling_runs(d, resp.reset_index()).sum() == n_bad
    ck = pd.read_csv(ROOT / "data" / "tillage" / "ck_vs_dt_standard_2026-12-17_b105" / "torque_rattle.csv")
    assert ck.query("rattling")["run"].tolist() == ["CK_s3", "DT_s1", "DT_s2"]
    lines = mod.rate_exponents_table(ROOT / "data" / "tillage" / "standard_study_2026-12-17_b105")
    clean = [x for x in lines if "runs without torque rattle" in x]
    assert len(clean) == 1 and "| 2.14 +- 0.20 |" in clean[0]
    assert any("11 of 17 runs" in x for x in lines)


@pytest.mark.parametrize("argv, message", [
    (["--set", "front_depth=5"], "--set front_depth=5.0: is outside [0.0, 0.3] m"),
    (["--set", "no_such_knob=1"], "--set no_such_knob: not a parameter of the tillage scene"),
    (["--set", "front_depth"], "--set 'front_depth': expected NAME=VALUE"),
    (["-j", "0"], "-j 0: must be >= 1"),
])
def test_a_bad_option_stops_the_study_before_anything_is_written(argv, message, refused):
    assert message in refused("study_tillage", argv)


@pytest.mark.parametrize("name", ["rear_offset_z=-0.04", "seed=7"])
def test_set_cannot_fix_a_design_factor_or_the_packing_seed(name, refused):
    assert "it cannot be fixed" in refused("study_tillage", ["--set", name])


def test_report_names_the_runs_outside_the_band_and_where_they_differ_from_the_seeds(tmp_path, load_script):
    # the frozen standard study of 2026-12-21 against Tables 6 and 8 (paddydem.mismatch): the
    # power's mismatch follows v (and, with the interactions the linear terms leave as a lack
    # of fit, Ln x v); the burial rate's follows w
    mod = load_script("study_tillage")
    wedge = ROOT / "data" / "tillage" / "wedge_study_2026-12-21"
    for f in ("responses.csv", "design_coded.csv"):
        shutil.copy(wedge / f, tmp_path / f)
    mod.report(json.loads((wedge / "summary.json").read_text()), tmp_path, "standard")
    text = (tmp_path / "report.md").read_text()
    assert "Outside: run04 23.41, run05 9.10, run08 25.68, run09 10.07 kW." in text
    section = text.split("## Against the seed's Tables 6 and 8")[1].split("\n## ")[0]
    pc, m = section.split("### M against")
    assert "### PC against table06_power.csv (2fi terms; 17 runs at 13 points)" in pc
    assert "The mismatch follows C: sim / reference changes by +9.4 %" in pc
    assert "The mismatch follows A:C" in pc
    assert "table08_burial.csv (linear terms" in m and "The mismatch follows B: sim - reference" in m
    # and ours on the seed's, run by run (mismatch.gain_offset), after each factor model
    assert "Ours on the seed's, run by run (PC = offset + gain x the seed's)" in pc
    assert "| gain |" in pc and "| gain |" in m and "sim = " in pc


def test_report_says_how_much_of_ms_scatter_the_straw_count_explains(tmp_path, load_script):
    # the frozen areal study (data/tillage/areal_study_2026-12-25): the runs count 53-63 straws
    # in the zone; the binomial sd, pooled by hand here, against the centre replicates' 5.06 %
    # (seeds 1-5) and the lack of fit of runs 01-12, which all ran on packing 1
    import numpy as np
    import pandas as pd
    from scipy import stats
    mod = load_script("study_tillage")
    areal = ROOT / "data" / "tillage" / "areal_study_2026-12-25"
    summary = json.loads((areal / "summary.json").read_text())
    resp = pd.read_csv(areal / "responses.csv")
    n = resp["r.straw_tracked_n"] + resp["r.straw_left_bin_n"]
    # all straws weigh the same: N is the surface mass before over one straw's mass
    m_straw = resp["r.straw_surface_mass_before_kg"] / n
    assert np.allclose(m_straw, m_straw.iloc[0], rtol=1e-3)
    p = resp["r.straw_burial_rate_pct"] / 100.0
    sd = 100.0 * np.sqrt(np.mean(p * (1 - p) / n))
    text = "\n".join(mod.counting_noise_lines(summary, areal))
    assert text.startswith("## M's counting noise")
    assert f"N is {n.min():.0f}-{n.max():.0f} a run (mean {n.mean():.1f}, 17 runs)" in text
    assert f"**{sd:.2f} %**" in text and 3.0 < sd < 3.5
    pe = 25.645
    lo, hi = (sd ** 2 * stats.chi2.ppf(q, 4) / (4 * pe) for q in (0.025, 0.975))
    assert (f"The centre replicates on 5 packings scatter by 5.06 % (pure error, 4 df): the count "
            f"alone makes {100 * sd ** 2 / pe:.0f} % of that variance (95 % interval "
            f"{100 * lo:.0f}-{100 * hi:.0f} %") in text
    assert "The other 12 runs all ran on packing 1, one straw layout" in text
    assert "(lack of fit, 3 df) scatter by 1.45 %" in text
    assert "94 % the replicates' between-layout scatter" in text
    # in the whole report, after the band line
    shutil.copy(areal / "responses.csv", tmp_path / "responses.csv")
    shutil.copy(areal / "design_coded.csv", tmp_path / "design_coded.csv")
    mod.report(summary, tmp_path, "standard")
    report = (tmp_path / "report.md").read_text()
    assert report.index("kW band (Table 10)") < report.index("## M's counting noise")


def test_counting_noise_is_the_whole_scatter_of_purely_binomial_runs(tmp_path, load_script):
    # made-up replicates whose M is nothing but the count: 400 centre runs on 400 packings, 60
    # straws each buried at 0.9; the pooled binomial sd is their pure error (to sampling), the
    # share reads ~100 %, and no runs share a packing
    import numpy as np
    import pandas as pd
    mod = load_script("study_tillage")
    rng = np.random.default_rng(3)
    n = np.full(400, 60)
    m = 100.0 * rng.binomial(n, 0.9) / n
    names = [f"r{i}" for i in range(400)]
    pd.DataFrame({"description": names, "p.seed": range(400), "r.straw_burial_rate_pct": m,
                  "r.straw_tracked_n": n - 2, "r.straw_left_bin_n": 2}).to_csv(
        tmp_path / "responses.csv", index=False)
    pd.DataFrame({"description": names, "A": 0.0, "B": 0.0, "C": 0.0}).to_csv(
        tmp_path / "design_coded.csv", index=False)
    var = float(np.var(m, ddof=1))
    summary = {"responses": {"M": {"full": {"anova": [
        {"source": "Pure Error", "sum_sq": 399 * var, "df": 399, "mean_sq": var}]}}}}
    text = "\n".join(mod.counting_noise_lines(summary, tmp_path))
    share = float(text.split("the count alone makes ")[1].split(" %")[0])
    assert 85 <= share <= 115, text
    assert "on 400 packings" in text and "share" not in text.split("the count alone")[1]
    # without the count columns (an older study) there is no section
    pd.DataFrame({"description": ["r0"], "r.straw_burial_rate_pct": [90.0]}).to_csv(
        tmp_path / "responses.csv", index=False)
    assert mod.counting_noise_lines(summary, tmp_path) == []


def test_packing_as_a_block_reads_the_effects_within_the_shared_packing(tmp_path, load_script):
    # the frozen areal study: runs 01-13 on packing 1, the other centre runs on 2-5. With the
    # packing as a block, M is tested against the scatter of the packing-1 runs (1.45 %, 3 df):
    # C (v) is then significant, and positive where the seed's is negative
    mod = load_script("study_tillage")
    areal = ROOT / "data" / "tillage" / "areal_study_2026-12-25"
    text = "\n".join(mod.packing_block_lines(areal))
    assert "17 runs on 5 packings (13 on 1, 1 on 2, 1 on 3, 1 on 4, 1 on 5)" in text
    m = next(l for l in text.splitlines() if l.startswith("- M:"))
    assert "residual sd 1.45 % (3 df)" in m
    assert "C +2.39 (p 0.0186; seed -, DIFFERS)" in m
    assert "A +1.59 (p 0.0528; seed +, not significant at 0.05)" in m
    pc = next(l for l in text.splitlines() if l.startswith("- PC:"))
    assert "DIFFERS" not in pc and "not significant" not in pc


def test_a_packing_block_finds_an_effect_the_packings_levels_hide(tmp_path, load_script):
    # made-up study: a Box-Behnken design on packing 1 with M = 90 + 1.0 A (+ noise 0.3), centre
    # replicates on packings 2-6 whose levels scatter by 5 %: the standard fit's pure error hides
    # A, the packing block finds it; and a study with a packing a run has no such section
    import numpy as np
    import pandas as pd
    from paddydem import designs, rsmstudy
    mod = load_script("study_tillage")
    rng = np.random.default_rng(11)
    coded = designs.box_behnken(3, center=6)
    names = [f"run{i + 1:02d}" for i in range(len(coded))]
    centre = np.all(np.abs(coded) < 1e-9, axis=1)
    seeds = np.ones(len(coded), int)
    seeds[np.flatnonzero(centre)[1:]] = np.arange(2, 2 + centre.sum() - 1)
    level = {s: (0.0 if s == 1 else rng.normal(0, 5.0)) for s in set(seeds)}
    m = 90 + 1.0 * coded[:, 0] + np.array([level[s] for s in seeds]) + rng.normal(0, 0.3, len(coded))
    pc = 15 + 3 * coded[:, 0] + rng.normal(0, 0.3, len(coded))
    pd.DataFrame(coded, columns=["A", "B", "C"]).assign(description=names).to_csv(
        tmp_path / designs.DESIGN_CODED_CSV, index=False)
    pd.DataFrame({"description": names, "p.seed": seeds, "r.power_total_0.9m_kW": pc,
                  "r.straw_burial_rate_pct": m}).to_csv(tmp_path / "responses.csv", index=False)
    data = rsmstudy.load(tmp_path, mod.RESPONSES)
    summary, _ = rsmstudy.analyse(data, mod.FACTORS, mod.RESPONSES)
    assert summary["responses"]["M"]["main_effects"]["A"]["p"] > 0.05      # hidden
    line = next(l for l in mod.packing_block_lines(tmp_path) if l.startswith("- M:"))
    p_a = float(line.split("A +")[1].split("(p ")[1].split(";")[0])
    assert p_a < 0.01, line
    pd.DataFrame({"description": names, "p.seed": np.arange(len(coded)) + 1,
                  "r.power_total_0.9m_kW": pc, "r.straw_burial_rate_pct": m}).to_csv(
        tmp_path / "responses.csv", index=False)
    assert mod.packing_block_lines(tmp_path) == []
