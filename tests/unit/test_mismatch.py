"""paddydem.mismatch and scripts/locate_mismatch.py: a mismatch concealed in made-up runs is
found where it was put, and only there; the standard study against the seed's Table 6."""
import numpy as np
import pandas as pd
import pytest

from paddydem import designs, mismatch, paperdata, paths

FACTORS = ["A", "B", "C"]
STUDY = paths.DATA / "tillage" / "wedge_study_2026-12-21"
TABLE6 = paths.DATA / "paper" / "table06_power.csv"


def seed_power(coded):
    """The seed's Eq. (1) [kW] at coded points (an (n, 3) array)."""
    c = paperdata.load_equations()["equations"]["PC"]["coefficients"]
    A, B, C = coded.T
    return (c["Intercept"] + c["A"] * A + c["B"] * B + c["C"] * C + c["AC"] * A * C
            + c["BC"] * B * C + c["A2"] * A ** 2)


def study(rng, bias, noise=0.02, centre=5):
    """(sim, ref): a Box-Behnken with ``centre`` centre runs; the reference is Eq. (1) at the
    points, the simulation the same times exp(bias(A, B, C)) and a lognormal DEM scatter."""
    coded = designs.box_behnken(3, center=centre)
    ref = pd.DataFrame(coded, columns=FACTORS).assign(P=seed_power(coded))
    sim = ref.assign(P=ref["P"] * np.exp(bias(*coded.T) + noise * rng.standard_normal(len(ref))))
    return sim, ref.drop_duplicates(FACTORS)


def located(sim, ref, **kw):
    return mismatch.locate(mismatch.paired(sim, ref, FACTORS, "P"), FACTORS, **kw)


def test_a_concealed_rate_effect_is_found_in_the_factor_it_follows_and_sized():
    rng = np.random.default_rng(1)
    hits, sizes = [], []
    for _ in range(100):
        out = located(*study(rng, lambda A, B, C: 0.08 * C))
        hits.append(out["follows"])
        sizes.append(out["table"].loc["C", "pct"])
    assert sum(f == ["C"] for f in hits) >= 85          # C alone, in most studies
    assert np.mean(sizes) == pytest.approx(100 * np.expm1(0.08), abs=0.5)


def test_no_mismatch_is_found_where_none_was_put():
    rng = np.random.default_rng(2)
    false = [located(*study(rng, lambda A, B, C: 0 * A))["follows"] for _ in range(100)]
    # three tests at 0.05 each: ~14 % of studies name some factor by chance
    assert sum(bool(f) for f in false) / len(false) < 0.25


def test_an_offset_alone_is_an_offset_not_a_factor():
    out = located(*study(np.random.default_rng(3), lambda A, B, C: 0 * A - 0.10))
    assert out["follows"] == [] and out["offset"]
    assert out["table"].loc["Intercept", "pct"] == pytest.approx(-9.5, abs=1.5)


def test_an_interaction_shows_as_lack_of_fit_then_as_its_term():
    rng = np.random.default_rng(4)
    lof, first, fits = 0, 0, 0
    for _ in range(100):
        sim, ref = study(rng, lambda A, B, C: 0.12 * A * C)
        lin = located(sim, ref)
        lof += lin["lack_of_fit"]["p"] < 0.05 and "try model '2fi'" in " ".join(lin["reading"])
        fi = located(sim, ref, model="2fi")
        first += fi["follows"][:1] == ["A:C"]
        fits += fi["lack_of_fit"]["p"] > 0.05
    assert lof >= 85 and first >= 95 and fits >= 85


def test_a_difference_scale_finds_an_added_effect():
    rng = np.random.default_rng(5)
    coded = designs.box_behnken(3, center=5)
    ref = pd.DataFrame(coded, columns=FACTORS).assign(M=92.0 + 1.0 * coded[:, 0])
    alone, covered = 0, 0
    for _ in range(100):
        sim = ref.assign(M=ref["M"] + 3.0 * coded[:, 1] + 1.0 * rng.standard_normal(len(ref)))
        out = mismatch.locate(mismatch.paired(sim, ref.drop_duplicates(FACTORS), FACTORS, "M"),
                              FACTORS, scale="diff")
        alone += out["follows"] == ["B"]
        covered += out["table"].loc["B", "ci_low"] < 3.0 < out["table"].loc["B", "ci_high"]
    assert alone >= 80 and covered >= 88


def test_pairing_averages_the_references_replicates_and_keeps_every_simulated_run():
    ref = pd.DataFrame({"A": [0, 0, 1, 2], "P": [1.0, 3.0, 4.0, 9.0]})
    sim = pd.DataFrame({"A": [0, 0, 1, 5], "P": [2.0, 2.5, 4.4, 1.0]})
    p = mismatch.paired(sim, ref, ["A"], "P")
    assert p["ref"].tolist() == [2.0, 2.0, 4.0] and p["ref_n"].tolist() == [2, 2, 1]
    assert p["ratio"].tolist() == pytest.approx([1.0, 1.25, 1.1])
    assert mismatch.points(p, ["A"])["sim_n"].tolist() == [2, 1]
    assert p.attrs["unpaired_sim_runs"] == 1                          # A = 5: no reference
    with pytest.raises(ValueError, match="no design point in both"):
        mismatch.paired(sim.assign(A=sim["A"] + 10), ref, ["A"], "P")
    with pytest.raises(ValueError, match="at least 3 are needed"):
        mismatch.locate(p, ["A"])
    with pytest.raises(ValueError, match="positive responses"):
        mismatch.locate(mismatch.paired(sim.assign(P=-1.0), ref, ["A"], "P"), ["A"])


def test_the_standard_study_against_table6_follows_the_forward_speed(load_script, capsys):
    """Reference values printed by
    ``PYTHONPATH=lib /usr/bin/python3 scripts/locate_mismatch.py data/tillage/wedge_study_2026-12-21
    data/paper/table06_power.csv --factors A B C --response r.power_total_0.9m_kW --ref-response PC_kW``
    (2026-12-24): our power reads 6 % under the seed's at the centre and rises 9 % more per coded
    unit of v; with the interactions, the rate mismatch is largest with the rear shaft deep (A:C)."""
    lm = load_script("locate_mismatch")
    assert lm.main([str(STUDY), str(TABLE6), "--factors", *FACTORS, "--response",
                    "r.power_total_0.9m_kW", "--ref-response", "PC_kW"]) == 0
    text = capsys.readouterr().out
    assert "17 simulated runs at 13 design points in both" in text
    sim = mismatch.read_runs(STUDY, FACTORS, "r.power_total_0.9m_kW")
    ref = mismatch.read_runs(TABLE6, FACTORS, "PC_kW")
    pairs = mismatch.paired(sim, ref, FACTORS, "r.power_total_0.9m_kW", "PC_kW")
    out = mismatch.locate(pairs, FACTORS)
    assert out["n"] == 17 and out["n_points"] == 13 and out["follows"] == ["C"]
    t = out["table"]
    assert t.loc["C", "pct"] == pytest.approx(9.4, abs=0.05) and t.loc["C", "p"] == pytest.approx(0.00367, rel=0.01)
    assert t.loc["Intercept", "pct"] == pytest.approx(-6.4, abs=0.05)
    assert out["lack_of_fit"]["p"] == pytest.approx(0.0183, rel=0.01)
    fi = mismatch.locate(pairs, FACTORS, model="2fi")
    assert fi["follows"][:2] == ["C", "A:C"] and fi["lack_of_fit"]["p"] > 0.05


@pytest.mark.parametrize("args, message", [
    (["--response", "nosuch"], "no column 'nosuch'"),
    (["--response", "r.power_total_0.9m_kW", "--ref-response", "PC_kW", "--factors", "A", "X"],
     "no column 'X'"),
    (["--response", "r.flatness_mm", "--ref-response", "PC_kW", "--alpha", "2"], "--alpha 2"),
])
def test_bad_input_is_one_line(load_script, capsys, args, message):
    lm = load_script("locate_mismatch")
    argv = [str(STUDY), str(TABLE6)] + (["--factors", *FACTORS] if "--factors" not in args else []) + args
    assert lm.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0]


def test_a_decimal_comma_in_the_reference_is_refused_and_csv_is_never_overwritten(load_script, tmp_path, capsys):
    lm = load_script("locate_mismatch")
    bad = tmp_path / "ref.csv"
    bad.write_text("A,B,C,PC_kW\n0,0,0,15,6\n")
    base = [str(STUDY), str(bad), "--factors", *FACTORS, "--response", "r.power_total_0.9m_kW",
            "--ref-response", "PC_kW"]
    assert lm.main(base) == 2 and "decimal comma" in capsys.readouterr().err
    keep = tmp_path / "pairs.csv"
    keep.write_text("mine\n")
    assert lm.main(base[:1] + [str(TABLE6)] + base[2:] + ["--csv", str(keep)]) == 2
    assert keep.read_text() == "mine\n"
    new = tmp_path / "new.csv"
    assert lm.main(base[:1] + [str(TABLE6)] + base[2:] + ["--csv", str(new)]) == 0
    assert len(pd.read_csv(new)) == 17


def test_natural_units_read_as_the_coded_design_with_the_offset_at_its_centre():
    sim, ref = study(np.random.default_rng(6), lambda A, B, C: 0.08 * A - 0.05)
    natural = {"A": (lambda a: -40.0 - 40.0 * a), "B": (lambda b: 270 + 30 * b),
               "C": (lambda c: 0.9 + 0.3 * c)}          # Ln mm (level +1 = -80), r/min, m/s
    nat = [d.assign(**{f: g(d[f]) for f, g in natural.items()}) for d in (sim, ref)]
    coded, real = located(sim, ref, model="2fi"), located(*nat, model="2fi")
    assert real["coding"]["A"] == (-40.0, 40.0) and real["coding"]["C"] == pytest.approx((0.9, 0.3))
    assert coded["follows"] == real["follows"] and "A" in real["follows"]
    for term in ("Intercept", "B", "C", "B:C"):
        assert real["table"].loc[term, "coef"] == pytest.approx(coded["table"].loc[term, "coef"], abs=1e-12)
    # Ln's coding runs the other way (-40 - 40 A): its coefficient changes sign, not size
    assert real["table"].loc["A", "coef"] == pytest.approx(-coded["table"].loc["A", "coef"])
    assert real["table"].loc["Intercept", "pct"] == pytest.approx(-4.9, abs=1.5)


def test_a_design_that_cannot_tell_terms_apart_is_refused():
    sim, ref = study(np.random.default_rng(7), lambda A, B, C: 0.1 * A)
    const = [d.assign(D=1.0) for d in (sim, ref)]
    with pytest.raises(ValueError, match="factor D does not vary"):
        mismatch.locate(mismatch.paired(*const, FACTORS + ["D"], "P"), FACTORS + ["D"])
    twin = [d.assign(rpm=250 + 50 * d["A"]) for d in (sim, ref)]
    with pytest.raises(ValueError, match="terms A, rpm cannot be told apart"):
        mismatch.locate(mismatch.paired(*twin, FACTORS + ["rpm"], "P"), FACTORS + ["rpm"])
    for bad in (["A", "ratio"], ["A", "A"], ["A", "B:C"]):
        with pytest.raises(ValueError, match="not allowed|given twice"):
            mismatch.paired(sim, ref, bad, "P")


def test_an_exact_constant_mismatch_names_no_factor():
    _, ref = study(np.random.default_rng(8), lambda A, B, C: 0 * A)
    sim = pd.concat([ref, ref.iloc[:3]]).assign(P=lambda d: 0.93 * d["P"])
    out = located(sim, ref)
    assert out["exact"] and out["follows"] == [] and out["offset"]
    assert out["table"].loc["Intercept", "pct"] == pytest.approx(-7.0)
    assert out["reading"][0].startswith("Exact:") and out["pure_error"]["identical"]


def test_a_study_folder_keeps_its_line_numbers_and_only_its_ok_runs(tmp_path, capsys):
    (tmp_path / "responses.csv").write_text(
        "description,status,r.P\nrun01,ok,10\nrun02,failed,99\nrun03,ok,\nrun04,ok,12\n")
    (tmp_path / "design_coded.csv").write_text(
        "description,A\nrun01,-1\nrun02,0\nrun03,0\nrun04,1\n")
    runs = mismatch.read_runs(tmp_path, ["A"], "r.P")
    assert runs.index.tolist() == [2, 5] and runs["A"].tolist() == [-1.0, 1.0]
    err = capsys.readouterr().err
    assert "status is not 'ok' left out (line(s) 3)" in err and "without r.P left out (line(s) 4)" in err
    (tmp_path / "design_coded.csv").write_text("description,A\nrun01,-1\nrun02,0\nrun04,1\nrun04,1\n")
    with pytest.raises(ValueError, match=r"design_coded.csv:5: run 'run04' is listed twice"):
        mismatch.read_runs(tmp_path, ["A"], "r.P")
    (tmp_path / "design_coded.csv").write_text("description,A\nrun01,-1\nrun02,0\n")
    with pytest.raises(ValueError, match=r"responses.csv:4: run 'run03' is not in design_coded.csv"):
        mismatch.read_runs(tmp_path, ["A"], "r.P")
    (tmp_path / "responses.csv").write_text("description,status,r.P\nrun01,ok,10\nrun01,ok,10\n")
    with pytest.raises(ValueError, match=r"responses.csv:3: run 'run01' is listed twice"):
        mismatch.read_runs(tmp_path, ["A"], "r.P")


def test_decimals_pair_a_papers_rounded_axial_points():
    sim = pd.DataFrame({"A": [-1.41421, 0, 0, 1.41421, -1, 1], "P": [1.0, 2.0, 2.1, 3.0, 1.5, 2.5]})
    ref = pd.DataFrame({"A": [-1.414, 0.0, 1.414, -1, 1], "P": [1.0, 2.0, 3.0, 1.5, 2.5]})
    assert len(mismatch.paired(sim, ref, ["A"], "P")) == 4
    p = mismatch.paired(sim, ref, ["A"], "P", decimals=2)
    assert len(p) == 6 and p.attrs["unpaired_ref_points"] == 0


def test_a_zero_reference_replicate_and_a_hidden_factor_are_named(load_script, tmp_path, capsys):
    """On the log scale a 0 written for a missing replicate was averaged into its point (the
    -5.9 % offset read -0.7 %); a factor left out of --factors pooled distinct points as
    'replicates' without a word; a factor given as the response and an 'OK' status were taken
    (helper review, 2026-12-25 c)."""
    lm = load_script("locate_mismatch")
    sim, ref = study(np.random.default_rng(3), lambda A, B, C: 0.0 * A - 0.06)
    s_csv, r_csv = tmp_path / "sim.csv", tmp_path / "ref.csv"
    sim.to_csv(s_csv, index=False)
    zero = pd.concat([ref, ref[(ref[FACTORS] == 0).all(axis=1)].iloc[:1].assign(P=0.0)])
    zero.to_csv(r_csv, index=False)
    base = [str(s_csv), str(r_csv), "--response", "P", "--factors"]
    assert lm.main(base + FACTORS) == 2
    err = capsys.readouterr().err
    assert f"ref.csv:{len(zero) + 1}: column 'P' = 0: the log scale needs a positive response" in err
    ref.to_csv(r_csv, index=False)
    assert lm.main(base + ["A", "B"]) == 0
    err = capsys.readouterr().err
    assert "column 'C' varies among the rows of" in err and "a factor left out?" in err
    assert lm.main(base + FACTORS) == 0
    assert "a factor left out?" not in capsys.readouterr().err
    assert lm.main([str(s_csv), str(r_csv), "--response", "A", "--factors", *FACTORS]) == 2
    assert "is given as a factor and as the response" in capsys.readouterr().err
    sim.assign(status="OK").to_csv(s_csv, index=False)
    assert mismatch.read_runs(s_csv, FACTORS, "P").shape[0] == len(sim)


def test_two_study_folders_with_seeds_raise_no_left_out_factor_warning(load_script, capsys):
    """Two frozen tillage studies: their centre replicates differ in the packing seed and in
    results that follow it (r.n_soil, ...), which are no factors (helper review 2026-12-25 c:
    six false warnings)."""
    from paddydem import paths
    lm = load_script("locate_mismatch")
    til = paths.ROOT / "data" / "tillage"
    assert lm.main([str(til / "heavy_straw_study_2026-12-21"), str(til / "standard_study_2026-12-16_closed_fd13"),
                    "--factors", *FACTORS, "--response", "r.power_total_0.9m_kW"]) == 0
    assert "a factor left out?" not in capsys.readouterr().err


AREAL = paths.DATA / "tillage" / "areal_study_2026-12-25"


def gained(rng, gain, offset, noise=0.3, centre=5):
    """(sim, ref): the reference is Eq. (1) at a Box-Behnken's points; the simulation
    offset + gain x it, with a normal DEM scatter of ``noise`` kW."""
    coded = designs.box_behnken(3, center=centre)
    ref = pd.DataFrame(coded, columns=FACTORS).assign(P=seed_power(coded))
    sim = ref.assign(P=offset + gain * ref["P"] + noise * rng.standard_normal(len(ref)))
    return mismatch.paired(sim, ref.drop_duplicates(FACTORS), FACTORS, "P")


def test_a_concealed_gain_and_offset_are_found_and_leave_no_lack_of_fit():
    rng = np.random.default_rng(11)
    fits = [mismatch.gain_offset(gained(rng, 1.4, -6.0), FACTORS) for _ in range(100)]
    assert np.mean([g["gain"] for g in fits]) == pytest.approx(1.4, abs=0.01)
    assert np.mean([g["offset"] for g in fits]) == pytest.approx(-6.0, abs=0.2)
    assert sum(g["p_gain"] < 0.05 for g in fits) >= 95
    # the line is the whole mismatch: its lack of fit is no more frequent than the test's 5 %
    assert sum(g["lack_of_fit"]["p"] < 0.05 for g in fits) <= 12
    # the interval covers the concealed gain about as often as it says
    assert sum(g["gain_ci"][0] <= 1.4 <= g["gain_ci"][1] for g in fits) >= 88
    # and the fit is the OLS of the runs on their reference
    p = gained(np.random.default_rng(12), 1.4, -6.0)
    g = mismatch.gain_offset(p, FACTORS)
    assert [g["gain"], g["offset"]] == pytest.approx(np.polyfit(p["ref"], p["sim"], 1), rel=1e-9)
    assert g["inverse"] == pytest.approx((1 / g["gain"], -g["offset"] / g["gain"]))
    assert "differs from 1" in " ".join(g["reading"])


def test_no_gain_is_found_where_none_was_put_and_a_factor_effect_is_not_a_gain():
    rng = np.random.default_rng(13)
    plain = [mismatch.gain_offset(gained(rng, 1.0, 0.0), FACTORS) for _ in range(100)]
    assert sum(g["p_gain"] < 0.05 for g in plain) <= 12
    # a mismatch in one factor alone (the seed's power x exp(0.15 C)) leaves the line a lack of fit
    rng = np.random.default_rng(14)
    rate = [mismatch.gain_offset(mismatch.paired(*study(rng, lambda A, B, C: 0.15 * C), FACTORS,
                                                 "P"), FACTORS) for _ in range(50)]
    assert sum(g["lack_of_fit"]["p"] < 0.05 for g in rate) >= 40


def test_a_line_needs_three_points_and_a_reference_that_varies():
    ref = pd.DataFrame({"A": [-1.0, 1.0, 0.0], "P": [10.0, 10.0, 10.0]})
    sim = ref.assign(P=[9.0, 11.0, 10.5])
    with pytest.raises(ValueError, match="10 at every paired point"):
        mismatch.gain_offset(mismatch.paired(sim, ref, ["A"], "P"), ["A"])
    with pytest.raises(ValueError, match="at least 3"):
        mismatch.gain_offset(mismatch.paired(sim[:2], ref[:2].assign(P=[10.0, 12.0]), ["A"], "P"),
                             ["A"])


def test_the_areal_study_against_table6_has_no_significant_gain_and_a_lack_of_fit(load_script, capsys):
    """Reference values printed by
    ``PYTHONPATH=lib /usr/bin/python3 scripts/locate_mismatch.py data/tillage/areal_study_2026-12-25
    data/paper/table06_power.csv --factors A B C --response r.power_total_0.9m_kW --ref-response PC_kW``
    (2026-12-25 d): sim = -4.64 + 1.255 x the seed's (gain p 0.076), and the points lie off that
    line (lack of fit p 0.013): the mismatch is not one gain; it follows A and C (the factor terms)."""
    lm = load_script("locate_mismatch")
    assert lm.main([str(AREAL), str(TABLE6), "--factors", *FACTORS, "--response",
                    "r.power_total_0.9m_kW", "--ref-response", "PC_kW"]) == 0
    text = capsys.readouterr().out
    assert "## Gain and offset" in text and "a gain and an offset are not the whole mismatch" in text
    sim = mismatch.read_runs(AREAL, FACTORS, "r.power_total_0.9m_kW")
    ref = mismatch.read_runs(TABLE6, FACTORS, "PC_kW")
    g = mismatch.gain_offset(mismatch.paired(sim, ref, FACTORS, "r.power_total_0.9m_kW", "PC_kW"),
                             FACTORS)
    assert g["n"] == 17 and g["n_points"] == 13
    assert g["gain"] == pytest.approx(1.255, abs=0.001) and g["p_gain"] == pytest.approx(0.0759, rel=0.01)
    assert g["offset"] == pytest.approx(-4.637, abs=0.001)
    assert g["lack_of_fit"]["p"] == pytest.approx(0.0132, rel=0.01)


def two_factor(sim_of, rng, reps=3, ref_scale=1.0, noise=0.1):
    """(pairs): a 3x3 reference 10 + 4A + B (times ``ref_scale``) and ``reps`` simulated
    replicates sim_of(ref) + normal scatter ``noise`` x ``ref_scale`` at each point."""
    g = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)], float)
    ref = pd.DataFrame(g, columns=["A", "B"]).assign(P=ref_scale * (10 + 4 * g[:, 0] + g[:, 1]))
    sim = pd.concat([ref] * reps, ignore_index=True)
    sim["P"] = sim_of(sim["P"]) + noise * ref_scale * rng.standard_normal(len(sim))
    return mismatch.paired(sim, ref, ["A", "B"], "P")


@pytest.mark.parametrize("sim_of, expect", [
    # a uniform ratio: a gain, no offset
    (lambda r: 1.2 * r, ["The gain differs from 1", "a uniform ratio", "a level shift"]),
    # a constant the reference has and the model lacks (ref = 3 + sim / 1.5)
    (lambda r: 1.5 * r - 4.5, ["As if a part of about 2.9", "the reference has and the model lacks"]),
    # the same level, a shift only: the offset at ref = 0 is not what is tested
    (lambda r: r + 3.0, ["not significant at p < 0.05 (p", "+3", "a level shift"]),
    # a simulation that runs the other way
    (lambda r: 30.0 - r, ["does not follow the reference"]),
])
def test_the_gain_reading_says_what_the_line_supports(sim_of, expect):
    g = mismatch.gain_offset(two_factor(sim_of, np.random.default_rng(21)), ["A", "B"])
    text = " ".join(g["reading"])
    for e in expect:
        assert e in text, text
    assert "+ -" not in text and "- -" not in text


def test_the_level_is_tested_where_the_data_are_and_tiny_or_huge_responses_are_handled():
    # ref 100 .. 110, sim = ref + 3: the intercept at ref = 0 is far off and not significant,
    # the level at the reference's mean is 3 and significant
    g = mismatch.gain_offset(two_factor(lambda r: r + 3.0 * 100 / 105, np.random.default_rng(22),
                                        ref_scale=10.0, noise=0.05), ["A", "B"])
    assert g["level"] == pytest.approx(3.0 * 100 / 105, abs=0.3) and g["p_level"] < 1e-6
    assert g["level"] == pytest.approx(g["offset"] + (g["gain"] - 1) * g["ref_mean"])
    # SI values near 1e-11 with 1 % scatter: not 'exact', the same reading as at unit scale
    tiny = mismatch.gain_offset(two_factor(lambda r: 1.2 * r, np.random.default_rng(23),
                                           ref_scale=1e-12), ["A", "B"])
    unit = mismatch.gain_offset(two_factor(lambda r: 1.2 * r, np.random.default_rng(23)),
                                ["A", "B"])
    assert not tiny["exact"] and tiny["gain"] == pytest.approx(unit["gain"], rel=1e-6)
    assert tiny["p_gain"] == pytest.approx(unit["p_gain"], rel=1e-6)
    with pytest.raises(ValueError, match="overflow"):
        mismatch.gain_offset(two_factor(lambda r: 1.2 * r, np.random.default_rng(24),
                                        ref_scale=1e200), ["A", "B"])


def test_identical_replicates_and_a_scattered_reference_are_warned_about():
    pairs = two_factor(lambda r: 1.2 * r, np.random.default_rng(25), noise=0.0)
    pairs["sim"] += 0.01 * pairs["A"] ** 2          # off the line, identical within each point
    text = " ".join(mismatch.gain_offset(pairs, ["A", "B"])["reading"])
    assert "identical" in text and "count them as independent runs" in text
    rng = np.random.default_rng(26)
    g = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)] * 3, float)
    ref = pd.DataFrame(g, columns=["A", "B"]).assign(P=10 + 4 * g[:, 0] + g[:, 1]
                                                     + rng.standard_normal(len(g)))
    sim = ref.assign(P=10 + 4 * g[:, 0] + g[:, 1] + 0.1 * rng.standard_normal(len(g)))
    text = " ".join(mismatch.gain_offset(mismatch.paired(sim, ref, ["A", "B"], "P"),
                                         ["A", "B"])["reading"])
    assert "The reference's own replicates scatter" in text
