"""Tests of paddydem.fieldstats against Table 13 of seed 001 and a textbook LSD example."""
import doctest

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from paddydem import fieldstats as fs
from paddydem import paperdata

# Montgomery, Design and Analysis of Experiments: tensile strength of cotton/synthetic fibre
# [lb/in^2] at five cotton weight percentages, n = 5 each.
COTTON = {"15": [7, 7, 15, 11, 9], "20": [12, 17, 12, 18, 18], "25": [14, 18, 18, 19, 19],
          "30": [19, 25, 22, 19, 23], "35": [7, 10, 11, 15, 11]}


def test_doctests():
    res = doctest.testmod(fs)
    assert res.attempted > 0 and res.failed == 0


# --- one-way ANOVA / LSD ---------------------------------------------------------------------

def test_cotton_anova_and_lsd():
    a = fs.oneway_anova(COTTON)
    assert a["ss_treat"] == pytest.approx(475.76)
    assert a["ss_error"] == pytest.approx(161.20)
    assert a["df_error"] == 20 and a["mse"] == pytest.approx(8.06)
    assert a["F"] == pytest.approx(14.757, abs=1e-3)
    s, p = fs.lsd_letters(COTTON)
    assert s["mean"].tolist() == pytest.approx([9.8, 15.4, 17.6, 21.6, 10.8])
    assert s.n.tolist() == [5] * 5
    lsd = stats.t.ppf(0.975, 20) * np.sqrt(2 * 8.06 / 5)
    assert p.lsd.to_numpy() == pytest.approx(lsd)
    assert round(lsd, 2) == 3.75
    not_sig = {tuple(r) for r in p.loc[~p.significant, ["i", "j"]].to_numpy()}
    assert not_sig == {("15", "35"), ("20", "25")}
    assert dict(zip(s.treatment, s.letter)) == {"30": "a", "25": "b", "20": "b",
                                                 "15": "c", "35": "c"}
    assert s.attrs["df_error"] == 20 and s.attrs["mse"] == pytest.approx(8.06)


def test_summary_matches_raw():
    s_raw, p_raw = fs.lsd_letters(COTTON)
    s_sum, p_sum = fs.lsd_from_summary(
        {k: np.mean(v) for k, v in COTTON.items()},
        {k: np.std(v, ddof=1) for k, v in COTTON.items()}, 5)
    assert s_sum.letter.tolist() == s_raw.letter.tolist()
    assert p_sum[["diff", "lsd", "p"]].to_numpy() == pytest.approx(
        p_raw[["diff", "lsd", "p"]].to_numpy())


def test_two_groups_equal_pooled_t_test():
    g = {"x": [1.0, 2.0, 3.5, 2.2], "y": [2.9, 3.1, 4.4, 3.6, 5.0]}
    _, p = fs.lsd_letters(g)
    ref = stats.ttest_ind(g["x"], g["y"], equal_var=True)
    assert p.p[0] == pytest.approx(ref.pvalue)
    assert bool(p.significant[0]) == (ref.pvalue < 0.05)


def test_table13_letters_reproduced():
    t = paperdata.load_table(13).set_index("treatment")
    for mean_col, sd_col, let_col in (("burial_mean_pct", "burial_sd_pct", "burial_letter"),
                                      ("depth_mean_mm", "depth_sd_mm", "depth_letter")):
        s, p = fs.lsd_from_summary(t[mean_col].to_dict(), t[sd_col].to_dict(), 3)
        assert s.letter.tolist() == t[let_col].tolist()
        assert bool(p.significant[0])
    s, p = fs.lsd_from_summary({"CK": 85.41, "DT": 92.60}, {"CK": 1.73, "DT": 1.22}, 3)
    assert p.lsd[0] == pytest.approx(stats.t.ppf(0.975, 4) * np.sqrt(
        (1.73 ** 2 + 1.22 ** 2) / 2 * 2 / 3))


def test_non_transitive_letters_and_order():
    sig = np.zeros((3, 3), bool)
    sig[0, 2] = sig[2, 0] = True           # only the extremes differ
    assert fs.letters_from_pairs(["hi", "mid", "lo"], [3.0, 2.0, 1.0], sig) == \
        ["a", "ab", "b"]
    assert fs.letters_from_pairs(["hi", "mid", "lo"], [3.0, 2.0, 1.0], sig,
                                 descending=False) == ["b", "ab", "a"]
    assert fs.letters_from_pairs(["p", "q"], [1.0, 2.0], np.zeros((2, 2), bool)) == ["a", "a"]


def test_letter_display_is_valid_on_random_data():
    rng = np.random.default_rng(1)
    for _ in range(20):
        k = rng.integers(3, 7)
        groups = {"g%d" % i: rng.normal(rng.normal(0, 2), 1, size=4) for i in range(k)}
        s, p = fs.lsd_letters(groups)
        let = dict(zip(s.treatment, s.letter))
        for _, r in p.iterrows():           # share a letter <=> not significant
            share = bool(set(let[r.i]) & set(let[r.j]))
            assert share == (not r.significant)
        assert "a" in let[s.treatment[s["mean"].idxmax()]]


def test_flatness_letters_lower_is_better():
    # Table 13 gives DT (2.80, lower = better) the letter 'a': descending=False
    s, _ = fs.lsd_from_summary([3.22, 2.80], [0.1, 0.1], 3, names=["CK", "DT"],
                               descending=False)
    assert s.letter.tolist() == ["b", "a"]


def test_protected_lsd():
    g = {"a": [1.0, 2.0, 3.0], "b": [2.0, 3.0, 4.0], "c": [1.5, 2.5, 5.5]}
    s, p = fs.lsd_letters(g, protected=True)
    assert s.attrs["p_anova"] > 0.05 and not p.significant.any()
    assert set(s.letter) == {"a"}


def test_lsd_bad_input():
    with pytest.raises(ValueError, match="sds"):
        fs.lsd_from_summary([1, 2], [-1, 1], 3)
    with pytest.raises(ValueError, match="ns"):
        fs.lsd_from_summary([1, 2], [1, 1], 0)
    with pytest.raises(ValueError, match="alpha"):
        fs.lsd_from_summary([1, 2], [1, 1], 3, alpha=1.5)
    with pytest.raises(ValueError, match="groups"):
        fs.lsd_letters({"only": [1, 2, 3]})
    with pytest.raises(ValueError, match="groups"):
        fs.lsd_letters([[1, 2], [3, 4]])


# --- GB/T 5668-2017 indicators -----------------------------------------------------------------

def _with_moments(mean, sd, n, seed=0):
    z = np.random.default_rng(seed).normal(size=n)
    z = (z - z.mean()) / z.std(ddof=1)
    return mean + sd * z


def test_depth_stability_table13():
    t = paperdata.load_table(13).set_index("treatment")
    for trt in ("CK", "DT"):
        d = _with_moments(t.loc[trt, "depth_mean_mm"], t.loc[trt, "depth_sd_mm"], 60)
        assert round(fs.depth_stability(d), 1) == t.loc[trt, "depth_stability_pct"]
    assert round((1 - 9.70 / 206.9) * 100, 1) == 95.3
    assert round((1 - 11.9 / 114.8) * 100, 1) == 89.6


def test_depth_stability_values_and_errors():
    assert fs.depth_stability([200, 200, 200]) == 100.0
    assert fs.depth_stability([[190, 210], [200, 200]]) == pytest.approx(
        (1 - np.std([190, 210, 200, 200], ddof=1) / 200) * 100)
    for bad in ([5.0], [], [1.0, np.nan], [-1.0, -2.0]):
        with pytest.raises(ValueError, match="depths"):
            fs.depth_stability(bad)


def test_straw_burial_rate():
    assert fs.straw_burial_rate(200.0, 0.0) == 100.0
    assert fs.straw_burial_rate(200.0, 200.0) == 0.0
    before = np.array([[100, 120, 90, 110, 80], [100, 100, 100, 100, 100]], float)
    after = np.array([[10, 12, 9, 11, 8], [5, 10, 15, 20, 25]], float)
    r = fs.straw_burial_rate(before, after)
    assert r.shape == (2, 5) and np.allclose(r[0], 90.0)
    assert fs.straw_burial_rate(before, after, mean=True) == pytest.approx([90.0, 85.0])
    assert fs.straw_burial_rate(100.0, [10, 20]).tolist() == [90.0, 80.0]   # broadcasting


@pytest.mark.parametrize("before,after,arg", [
    ([100, -1], [10, 0], "mass_before"),
    ([100, 100], [-5, 0], "mass_after_surface"),
    ([100, 100], [10, 120], "mass_after_surface"),
    ([0, 100], [0, 0], "mass_before"),
    ([100, np.nan], [1, 1], "mass_before"),
    ([100, 100, 100], [1, 1], "mass_before"),
])
def test_straw_burial_rate_errors(before, after, arg):
    with pytest.raises(ValueError) as e:
        fs.straw_burial_rate(before, after)
    msg = str(e.value)
    assert msg.startswith(arg) and "\n" not in msg


def test_surface_flatness():
    assert fs.surface_flatness([[3.0, 3.0, 3.0], [1.0, 1.0]]) == 0.0
    assert fs.surface_flatness(np.full((4, 10), 7.5)) == 0.0
    # hand computation: [0, 2, 0, 2] -> mean 1, SS 4, K1 = sqrt(4/3);
    # [1, 2, 3] -> mean 2, SS 2, K2 = 1; [5, 9] -> SS 8, K3 = sqrt(8) ; K = mean
    prof = [np.array([0.0, 2.0, 0.0, 2.0]), [1, 2, 3], (5, 9)]
    K, Kj = fs.surface_flatness(prof, per_traverse=True)
    assert Kj == pytest.approx([np.sqrt(4 / 3), 1.0, np.sqrt(8)])
    assert K == pytest.approx((np.sqrt(4 / 3) + 1.0 + np.sqrt(8)) / 3)
    # a sampled sine wave of amplitude a has sd -> a / sqrt(2)
    x = np.linspace(0, 2 * np.pi, 2001)[:-1]
    wave = 2.0 * np.sin(x)
    assert fs.surface_flatness(wave) == pytest.approx(2.0 / np.sqrt(2), rel=1e-3)
    assert fs.surface_flatness(list(wave)) == fs.surface_flatness(wave)
    # offsets of the reference line do not matter
    assert fs.surface_flatness(wave + 30.0) == pytest.approx(fs.surface_flatness(wave))


@pytest.mark.parametrize("bad", [[[1.0, 2.0], [3.0]], [[]], [], [[1.0, np.inf]],
                                 np.zeros((2, 2, 2))])
def test_surface_flatness_errors(bad):
    with pytest.raises(ValueError) as e:
        fs.surface_flatness(bad)
    msg = str(e.value)
    assert msg.startswith("profiles") and "\n" not in msg


def test_relative_change_checks_text():
    t = paperdata.load_table(13).set_index("treatment")
    txt = paperdata.load_equations()["text_values"]
    assert round(fs.relative_change(t.loc["CK", "depth_mean_mm"], t.loc["DT", "depth_mean_mm"]),
                 2) == txt["field_depth_increase_pct"]["value"] == 80.23
    assert round(-fs.relative_change(t.loc["CK", "flatness"], t.loc["DT", "flatness"]), 2) \
        == txt["field_flatness_change_pct"]["value"] == 13.04
    # the text's "+4.34 %" for the burial rate is not reproduced by Table 13 (8.42 %)
    r = fs.relative_change(t.loc["CK", "burial_mean_pct"], t.loc["DT", "burial_mean_pct"])
    assert round(r, 2) == 8.42 != txt["field_burial_increase_pct"]["value"]
    assert fs.relative_change([1.0, 2.0], [1.5, 1.0]).tolist() == [50.0, -50.0]
    with pytest.raises(ValueError, match="^a "):
        fs.relative_change(0.0, 1.0)


def test_surface_flatness_of_a_dataframe_reads_its_rows():
    """A DataFrame of traverses (rows) gives what its array gives; iterating it had given the
    column labels' sd (1.29 here instead of 1.47)."""
    a = np.array([[10, 12, 11, 13], [20, 25, 22, 21], [5, 6, 5, 7.0]])
    assert fs.surface_flatness(pd.DataFrame(a)) == pytest.approx(fs.surface_flatness(a))


def test_a_tiny_genuine_difference_far_from_zero_is_kept():
    """No rounding tolerance hides data: 1e12 + 0.001.. against 1e12 + 0.011.. differ (F ~150);
    constant treatments at 1e12 and 1e12 + 0.01 differ for certain (F inf)."""
    g = {"CK": 1e12 + np.array([0.001, 0.002, 0.003]), "DT": 1e12 + np.array([0.011, 0.012, 0.013])}
    assert fs.oneway_anova(g)["F"] > 100 and fs.lsd_letters(g)[0]["letter"].tolist() == ["b", "a"]
    c = {"CK": [1e12] * 3, "DT": [1e12 + 0.01] * 3}
    assert fs.oneway_anova(c)["F"] == np.inf
    same = {"CK": [92.6] * 3, "DT": [92.6] * 7}
    assert np.isnan(fs.oneway_anova(same)["F"]) and fs.lsd_letters(same)[0]["letter"].tolist() == ["a", "a"]
