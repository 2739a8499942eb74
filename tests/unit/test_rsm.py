"""Tests of ``paddydem.rsm``.

Reference values:

* ``tests/reference/anova_by_hand.json``, written by ``tests/reference/anova_by_hand.py``
  (textbook formulas, numpy only) -- compared to 1e-9.
* Montgomery, *Design and Analysis of Experiments* (Wiley, 2001), Example 11-1 p. 431 (the
  chemical-process CCD: yield vs time and temperature, 5 centre points, alpha = 1.414), whose
  ANOVA table and natural-unit equation are reproduced on ReliaWiki, "Central Composite Response
  Surface Method" (https://reliawiki.org/index.php/Central_Composite_Response_Surface_Method).
  The published F values and p-values are reproduced with alpha = sqrt(2) exactly.
* Seed paper 001, Table 8 / Eq. (2) (straw burial M) and Table 6 (power PC).
"""
import doctest
import itertools
import json
import math

import numpy as np
import pandas as pd
import pytest

from paddydem import paths, rsm

REF = paths.TESTS / "reference" / "anova_by_hand.json"

TABLE8 = [
    (0, 0, 0, 91.88), (-1, 0, -1, 90.94), (1, 0, 1, 94.42), (0, -1, 1, 89.72),
    (-1, 1, 0, 90.97), (0, -1, -1, 91.32), (1, 1, 0, 95.95), (0, 1, -1, 92.49),
    (0, 1, 1, 92.40), (0, 0, 0, 91.97), (1, 0, -1, 95.96), (-1, -1, 0, 89.74),
    (-1, 0, 1, 90.61), (0, 0, 0, 91.99), (1, -1, 0, 93.32),
]
TABLE6_PC = [15.6, 10.78, 21.93, 15.79, 15.96, 11.59, 22.26, 14.68, 20.41, 15.6, 19.94, 11.73,
             17.34, 15.58, 19.11]
EQ2_PRINTED = {"Intercept": 91.92, "A": 2.17, "B": 0.9638, "C": -0.445, "AB": 0.35,
               "AC": -0.3025, "BC": 0.3775, "A2": 1.04, "B2": -0.4645, "C2": 0.023}


@pytest.fixture(scope="module")
def bbd():
    d = pd.DataFrame(TABLE8, columns=["A", "B", "C", "M"])
    d["PC"] = TABLE6_PC
    return d


@pytest.fixture(scope="module")
def ref():
    return json.loads(REF.read_text())["cases"]


def _montgomery_ccd(alpha=math.sqrt(2)):
    a = alpha
    runs = [(-1, -1, 76.5), (-1, 1, 77.0), (1, -1, 78.0), (1, 1, 79.5), (0, 0, 79.9),
            (0, 0, 80.3), (0, 0, 80.0), (0, 0, 79.7), (0, 0, 79.8), (a, 0, 78.4), (-a, 0, 75.6),
            (0, a, 78.5), (0, -a, 77.0)]
    return pd.DataFrame(runs, columns=["A", "B", "yield_pct"])


# ------------------------------------------------------------------------------------------------
def test_doctest():
    res = doctest.testmod(rsm, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0


def test_term_helpers():
    assert rsm.linear_terms("ABC") == ["A", "B", "C"]
    assert rsm.interaction_terms("ABC") == ["AB", "AC", "BC"]
    assert rsm.quadratic_terms("ABC") == ["A", "B", "C", "AB", "AC", "BC", "A2", "B2", "C2"]
    q7 = rsm.quadratic_terms("ABCDEFG")
    assert len(q7) == 7 + 21 + 7 and q7[7] == "AB" and q7[-1] == "G2"
    for alias, canon in [("A^2", "A2"), ("A²", "A2"), ("B*A", "AB"), ("A:B", "AB"),
                         ("AA", "A2"), ("1", "Intercept"), ("B*A^2", "A2B")]:
        assert rsm.canonical_term(alias) == canon
    assert rsm.term_label("A2B", names={"A": "Ln_mm"}) == "Ln_mm^2*B"
    with pytest.raises(ValueError):
        rsm.canonical_term("a2")


def test_seven_factor_model_fits():
    rng = np.random.default_rng(7)
    X = rng.uniform(-1, 1, size=(60, 7))
    d = pd.DataFrame(X, columns=list("ABCDEFG"))
    d["y"] = 3 + X[:, 6] ** 2 - X[:, 0] * X[:, 5] + rng.normal(0, 0.01, 60)
    f = rsm.fit(d, "y")
    assert len(f.coefficients) == 36
    assert abs(f.coefficients["G2"] - 1) < 0.05 and abs(f.coefficients["AF"] + 1) < 0.05


@pytest.mark.parametrize("case,response", [("M_full_quadratic", "M"), ("PC_reduced", "PC")])
def test_anova_matches_hand_reference(bbd, ref, case, response):
    r = ref[case]
    f = rsm.fit(bbd, response, terms=r["terms"], symbols="ABC")
    tol = 1e-9
    for row, ss in r["sum_sq"].items():
        assert f.anova.loc[row, "sum_sq"] == pytest.approx(ss, abs=tol), row
        assert f.anova.loc[row, "df"] == r["df"][row], row
    for row, F in r["F"].items():
        assert f.anova.loc[row, "F"] == pytest.approx(F, rel=tol), row
    for t, b in r["coefficients"].items():
        assert f.coefficients[t] == pytest.approx(b, abs=tol), t
    np.testing.assert_allclose(f.residuals["leverage"], r["leverage"], atol=tol)
    for key in ("R2", "adj_R2", "PRESS", "pred_R2", "std_dev"):
        assert f.stats[key] == pytest.approx(r[key], abs=tol), key
    assert (f.stats["n"], f.stats["p"]) == (r["n"], r["p"])
    # mean squares are sum_sq / df
    a = f.anova.drop(index="Cor Total")
    np.testing.assert_allclose(a["mean_sq"], a["sum_sq"] / a["df"], rtol=1e-12)


def test_montgomery_ccd_published_anova():
    f = rsm.fit(_montgomery_ccd(), "yield_pct", symbols="AB")
    an = f.anova
    published = {  # row: (sum_sq, df, F, p) -- Montgomery Ex. 11-1 via ReliaWiki
        "Model": (28.25, 5, 79.85, None), "A": (7.92, 1, 111.93, None),
        "B": (2.12, 1, 30.01, 0.0009), "A2": (13.18, 1, 186.22, None),
        "B2": (6.97, 1, 98.56, None), "AB": (0.25, 1, 3.53, 0.1022),
        "Residual": (0.50, 7, None, None), "Lack of Fit": (0.28, 3, 1.78, 0.2897),
        "Pure Error": (0.21, 4, None, None), "Cor Total": (28.74, 12, None, None)}
    for row, (ss, df, F, p) in published.items():
        assert an.loc[row, "sum_sq"] == pytest.approx(ss, abs=0.006), row  # printed to 0.01
        assert an.loc[row, "df"] == df, row
        if F is not None:
            assert an.loc[row, "F"] == pytest.approx(F, abs=0.006), row
        if p is not None:
            assert an.loc[row, "p"] == pytest.approx(p, abs=6e-5), row
    for row in ("Model", "A", "A2", "B2"):
        assert an.loc[row, "p"] < 1e-4  # printed "< 0.0001"
    # final equation in actual factors (time [min], temperature [deg F]), as published
    factors = {"A": {"name": "time", "centre": 85.0, "half_range": 5.0},
               "B": {"name": "temp", "centre": 175.0, "half_range": 5.0}}
    nat = f.natural_coefficients(factors)
    printed = {"1": -1430.52285, "time": 7.80749, "temp": 13.27053, "time^2": -0.05505,
               "temp^2": -0.04005, "time*temp": 0.01}
    for k, v in printed.items():
        assert nat[k] == pytest.approx(v, rel=2e-5, abs=6e-6), k
    assert list(nat.index) == ["1", "time", "temp", "time*temp", "time^2", "temp^2"]


def test_table8_refit_reproduces_eq2(bbd):
    f = rsm.fit(bbd, "M", symbols="ABC")
    cmp = rsm.compare_coefficients(f, EQ2_PRINTED, tol=0.02)
    assert list(cmp.columns) == ["term", "printed", "refit", "difference", "within_tol"]
    assert list(cmp["term"]) == list(EQ2_PRINTED)
    by = cmp.set_index("term")
    slopes = by.drop(index="Intercept")
    assert slopes["within_tol"].all(), slopes
    # The intercept of a full quadratic on a Box-Behnken design is the mean of the centre runs:
    # (91.88 + 91.97 + 91.99)/3 = 91.9467, 0.027 above the printed 91.92 -- Table 8's centre
    # runs and Eq. (2) disagree slightly (see the next test).
    assert f.coefficients["Intercept"] == pytest.approx((91.88 + 91.97 + 91.99) / 3, abs=1e-9)
    assert by.loc["Intercept", "difference"] == pytest.approx(0.02667, abs=1e-4)
    # linear and interaction coefficients use no centre run and match the print to rounding
    for t in ("A", "B", "C", "AB", "AC", "BC"):
        assert abs(by.loc[t, "difference"]) < 0.004, t


def test_table8_eq2_consistent_with_centre_mean_9192(bbd):
    """Diagnostic: Eq. (2) is reproduced to 0.004 if the centre runs average 91.92 (e.g. the
    usual 5 centre points with two unlisted runs averaging 91.88)."""
    d = pd.concat([bbd[["A", "B", "C", "M"]],
                   pd.DataFrame({"A": [0, 0], "B": [0, 0], "C": [0, 0], "M": [91.88, 91.88]})],
                  ignore_index=True)
    f = rsm.fit(d, "M", symbols="ABC")
    cmp = rsm.compare_coefficients(f, EQ2_PRINTED, tol=0.004)
    assert cmp["within_tol"].all(), cmp


def test_table6_reduced_refit_differs_from_print(bbd):
    f = rsm.fit(bbd, "PC", terms=["A", "B", "C", "AC", "BC", "A2"])
    # A is orthogonal to every other column: b_A = sum(A*y)/sum(A^2) = 27.43/8
    assert f.coefficients["A"] == pytest.approx(3.42875, abs=1e-9)
    assert f.coefficients["A"] - 3.07 > 0.3
    cmp = rsm.compare_coefficients(f, {"A": 3.07}, tol=0.05)
    assert not cmp.loc[0, "within_tol"]


def test_vif_box_behnken(bbd):
    f = rsm.fit(bbd, "M", symbols="ABC")
    np.testing.assert_allclose(f.vif[["A", "B", "C", "AB", "AC", "BC"]], 1.0, atol=1e-12)
    # squares of a BBD are mildly correlated: Design-Expert prints 1.01
    np.testing.assert_allclose(f.vif[["A2", "B2", "C2"]], 1.0 + 1 / 90, rtol=1e-9)
    assert list(f.conf_int95.columns) == ["low", "high"]
    assert (f.conf_int95["low"] < f.coefficients).all()


def test_residual_diagnostics_by_formula(bbd):
    f = rsm.fit(bbd, "PC", terms=["A", "B", "C", "AC", "BC", "A2"])
    X = f.model_matrix.values
    y = bbd["PC"].values
    n, p = X.shape
    H = X @ np.linalg.solve(X.T @ X, X.T)
    h = np.diag(H)
    e = y - H @ y
    s2 = e @ e / (n - p)
    r = e / np.sqrt(s2 * (1 - h))
    s2_i = ((n - p) * s2 - e ** 2 / (1 - h)) / (n - p - 1)
    t = e / np.sqrt(s2_i * (1 - h))
    cook = r ** 2 * h / (p * (1 - h))
    R = f.residuals
    assert list(R.columns) == ["actual", "predicted", "residual", "leverage",
                               "studentized_internal", "studentized_external",
                               "cooks_distance", "run_order"]
    np.testing.assert_allclose(R["residual"], e, atol=1e-10)
    np.testing.assert_allclose(R["leverage"], h, atol=1e-12)
    np.testing.assert_allclose(R["studentized_internal"], r, rtol=1e-9)
    np.testing.assert_allclose(R["studentized_external"], t, rtol=1e-9)
    np.testing.assert_allclose(R["cooks_distance"], cook, rtol=1e-9)
    assert list(R["run_order"]) == list(range(1, 16))
    # cross-check with statsmodels' own influence measures
    infl = f.results.get_influence()
    np.testing.assert_allclose(R["studentized_external"], infl.resid_studentized_external,
                               rtol=1e-9)
    np.testing.assert_allclose(R["cooks_distance"], infl.cooks_distance[0], rtol=1e-9)
    # adequate precision: range of predictions over sqrt(p*MSE/n)
    yhat = H @ y
    assert f.stats["adeq_precision"] == pytest.approx(
        (yhat.max() - yhat.min()) / math.sqrt(p * s2 / n), rel=1e-12)
    assert f.stats["CV_pct"] == pytest.approx(100 * math.sqrt(s2) / y.mean(), rel=1e-12)
    # normal plot data
    npd = f.normal_plot_data()
    assert list(npd.columns) == ["run", "value", "probability_pct", "normal_quantile"]
    assert np.all(np.diff(npd["value"]) >= 0) and np.all(np.diff(npd["normal_quantile"]) > 0)
    assert npd["normal_quantile"].iloc[0] == pytest.approx(-npd["normal_quantile"].iloc[-1])
    assert sorted(npd["run"]) == list(bbd.index)


def test_predict_forms(bbd):
    f = rsm.fit(bbd, "M", symbols="ABC")
    np.testing.assert_allclose(f.predict(bbd), f.residuals["predicted"], atol=1e-10)
    arr = bbd[["A", "B", "C"]].values
    np.testing.assert_allclose(f.predict(arr), f.predict(bbd), atol=1e-12)
    assert f.predict([0, 0, 0])[0] == pytest.approx(f.coefficients["Intercept"])
    with pytest.raises(ValueError):
        f.predict(np.zeros((2, 2)))


def test_equation_and_markdown(bbd):
    f = rsm.fit(bbd, "PC", terms=["A", "B", "C", "AC", "BC", "A2"])
    eq = f.equation_coded()
    assert eq.startswith("PC = 15.61 + 3.429*A + 1.886*B + 2.31*C - 1.14")
    assert eq.endswith(" + 0.3825*B*C + 1.774*A^2")
    md = rsm.anova_table_markdown(f)
    for row in ("| Model |", "| A^2 |", "| Lack of Fit |", "| Pure Error |", "| Cor Total |"):
        assert row in md
    assert "< 0.0001" in md
    # Design-Expert's verdicts (both significant here: the fixture's centre points agree closely)
    model = next(line for line in md.splitlines() if line.startswith("| Model |"))
    lof = next(line for line in md.splitlines() if line.startswith("| Lack of Fit |"))
    assert model.endswith("| < 0.0001 | significant |") and lof.endswith("| 0.0012 | significant |")
    # centre points that scatter by +-1: the lack of fit is no longer told from pure error
    centre = (bbd[["A", "B", "C"]] == 0).all(axis=1).to_numpy()
    noisy = bbd.copy()
    noisy.loc[centre, "PC"] += np.resize([-1.0, 1.0, 0.0], centre.sum())
    g = rsm.fit(noisy, "PC", terms=["A", "B", "C", "AC", "BC", "A2"])
    lof_g = next(line for line in rsm.anova_table_markdown(g).splitlines() if line.startswith("| Lack of Fit |"))
    assert g.anova.loc["Lack of Fit", "p"] >= 0.05 and lof_g.endswith("| not significant |")
    assert all(line.endswith("|  |") for line in md.splitlines() if line.startswith(("| A |", "| Residual")))


def _backward_data(seed=1):
    g = np.array(list(itertools.product([-1, 0, 1], repeat=3)), float)
    g = np.vstack([g, g])
    A, B, C = g.T
    rng = np.random.default_rng(seed)
    y = 50 + 4 * A - 3 * B + 2.5 * A * B + 3 * A * A + rng.normal(0, 0.5, len(A))
    return pd.DataFrame({"A": A, "B": B, "C": C, "Y": y})


def test_backward_elimination_recovers_true_terms():
    d = _backward_data()
    f = rsm.backward_eliminate(d, "Y", alpha_out=0.05)
    assert f.terms == ["A", "B", "AB", "A2"]
    assert {t for t, _ in f.elimination_log} == {"C", "AC", "BC", "B2", "C2"}
    assert all(p > 0.05 for _, p in f.elimination_log)
    assert (f.anova.loc[f.terms, "p"] <= 0.05).all()
    # replay: every step removed the eligible term with the largest p
    terms = rsm.quadratic_terms("ABC")
    for removed, p in f.elimination_log:
        step = rsm.fit(d, "Y", terms=terms, symbols="ABC")
        pv = step.anova.loc[terms, "p"]
        eligible = [t for t in terms if pv[t] > 0.05 and not any(
            rsm._contains(rsm.term_exponents(u), rsm.term_exponents(t)) for u in terms)]
        assert removed == max(eligible, key=lambda t: pv[t])
        assert p == pytest.approx(pv[removed], rel=1e-12)
        terms.remove(removed)
    # the reduced fit still takes all three factors for prediction
    assert f.symbols == ["A", "B", "C"] and f.predict([[0, 0, 0]]).shape == (1,)


def test_backward_elimination_hierarchy():
    # y symmetric in A (so b_A = b_AB = 0 exactly, p = 1), strong curvature in A
    levels = [-1.0, 0.0, 1.0]
    rng = np.random.default_rng(3)
    rows = []
    for rep in range(2):
        for b in levels:
            noise = rng.normal(0, 0.3, 2)  # shared by A = -1 and A = +1
            for a in levels:
                eps = noise[0] if a != 0 else noise[1]
                rows.append((a, b, 10 + 3 * a * a + 2 * b + eps))
    d = pd.DataFrame(rows, columns=["A", "B", "y"])
    full = rsm.fit(d, "y", symbols="AB")
    assert full.anova.loc["A", "p"] == pytest.approx(1.0, abs=1e-9)
    hier = rsm.backward_eliminate(d, "y", terms=["A", "B", "AB", "A2", "B2"])
    assert "A2" in hier.terms and "A" in hier.terms  # A kept because A2 remains
    assert "A" not in [t for t, _ in hier.elimination_log]
    flat = rsm.backward_eliminate(d, "y", terms=["A", "B", "AB", "A2", "B2"],
                                  hierarchical=False)
    assert "A2" in flat.terms and "A" not in flat.terms
    assert "A" in [t for t, _ in flat.elimination_log]


def test_natural_coefficients_predict_equal_coded():
    rng = np.random.default_rng(11)
    X = rng.uniform(-1, 1, size=(40, 3))
    d = pd.DataFrame(X, columns=list("ABC"))
    d["PC"] = rng.normal(size=40)

    class F:
        def __init__(self, name, centre, half_range):
            self.name, self.centre, self.half_range = name, centre, half_range

    factors = [F("Ln_mm", 120.0, 30.0), F("w_mm", 8.0, -2.0), F("v_ms", 0.9, 0.3)]
    terms = rsm.quadratic_terms("ABC") + ["ABC", "A2B"]
    f = rsm.fit(d, "PC", terms=terms)
    nat = f.natural_coefficients(factors)
    assert nat.index[0] == "1" and "Ln_mm*w_mm" in nat.index and "Ln_mm^2" in nat.index
    assert "Ln_mm^2*w_mm" in nat.index and "Ln_mm*w_mm*v_ms" in nat.index
    pts = rng.uniform([90, 6, 0.6], [150, 10, 1.2], size=(25, 3))
    coded = (pts - [120.0, 8.0, 0.9]) / [30.0, -2.0, 0.3]
    names = {"Ln_mm": 0, "w_mm": 1, "v_ms": 2}
    via_nat = np.zeros(len(pts))
    for label, c in nat.items():
        term = np.ones(len(pts))
        if label != "1":
            for part in label.split("*"):
                name, _, e = part.partition("^")
                term = term * pts[:, names[name]] ** (int(e) if e else 1)
        via_nat += c * term
    np.testing.assert_allclose(via_nat, f.predict(coded), rtol=1e-10, atol=1e-9)
    eq = f.equation_natural(dict(zip("ABC", factors)))
    assert eq.startswith("PC = ") and "Ln_mm^2*w_mm" in eq


def test_no_replicates_lof_nan():
    g = np.array(list(itertools.product([-1, 0, 1], repeat=3)), float)  # 27 distinct points
    rng = np.random.default_rng(5)
    d = pd.DataFrame(g, columns=list("ABC"))
    d["y"] = 1 + g[:, 0] + rng.normal(0, 0.1, len(g))
    f = rsm.fit(d, "y")
    an = f.anova
    assert list(an.index) == ["Model", "A", "B", "C", "AB", "AC", "BC", "A2", "B2", "C2",
                              "Residual", "Lack of Fit", "Pure Error", "Cor Total"]
    assert an.loc[["Lack of Fit", "Pure Error"]].isna().all().all()
    assert an.loc["Residual", "df"] == 27 - 10
    assert any("no replicated" in n for n in f.notes)
    assert "Note: no replicated" in rsm.anova_table_markdown(f)


def test_pure_error_from_any_replicated_point():
    # 2^2 factorial + 2 centres, with the (1, 1) corner replicated: PE from both groups
    rows = [(-1, -1, 10.0), (1, -1, 12.0), (-1, 1, 11.0), (1, 1, 15.0), (1, 1, 15.6),
            (0, 0, 12.1), (0, 0, 12.5)]
    d = pd.DataFrame(rows, columns=["A", "B", "y"])
    f = rsm.fit(d, "y", terms=["A", "B"])
    ss_pe = (15.0 - 15.3) ** 2 + (15.6 - 15.3) ** 2 + (12.1 - 12.3) ** 2 + (12.5 - 12.3) ** 2
    assert f.anova.loc["Pure Error", "sum_sq"] == pytest.approx(ss_pe, abs=1e-12)
    assert f.anova.loc["Pure Error", "df"] == 2
    assert f.anova.loc["Lack of Fit", "df"] == 7 - 3 - 2
    lof = f.anova.loc["Lack of Fit"]
    assert lof["sum_sq"] == pytest.approx(f.anova.loc["Residual", "sum_sq"] - ss_pe, abs=1e-12)
    assert lof["F"] == pytest.approx((lof["sum_sq"] / 2) / (ss_pe / 2), rel=1e-12)


def test_intercept_only_after_elimination():
    rng = np.random.default_rng(2)
    g = np.array(list(itertools.product([-1, 0, 1], repeat=2)) * 2, float)
    d = pd.DataFrame(g, columns=["A", "B"])
    d["y"] = 5 + rng.normal(0, 1, len(g))
    f = rsm.backward_eliminate(d, "y", alpha_out=1e-12)
    assert f.terms == [] and len(f.elimination_log) == 5
    assert f.predict([[0.3, -0.2]])[0] == pytest.approx(d["y"].mean())
    assert f.anova.loc["Model", "df"] == 0


def test_confirmation_intervals_match_statsmodels_and_shrink_with_n(bbd):
    # the seed's Table 8 quadratic at its desirability optimum (Ln -73.3 mm, 273.6 r/min,
    # 0.6 m/s: coded 0.8325, 0.12, -1): n = 1 is statsmodels' observation interval
    f = rsm.fit(bbd, "M", symbols="ABC")
    x0 = [0.8325, 0.12, -1.0]
    c1 = f.confirmation(x0, n=1)
    X0 = rsm._model_matrix(pd.DataFrame([x0], columns=list("ABC")), f.terms, f.symbols)
    sf = f.results.get_prediction(X0).summary_frame(alpha=0.05)
    assert c1["predicted"] == pytest.approx(float(sf["mean"].iloc[0]), abs=1e-10)
    assert c1["ci_low"] == pytest.approx(float(sf["mean_ci_lower"].iloc[0]), abs=1e-10)
    assert c1["pi_low"] == pytest.approx(float(sf["obs_ci_lower"].iloc[0]), abs=1e-10)
    assert c1["pi_high"] == pytest.approx(float(sf["obs_ci_upper"].iloc[0]), abs=1e-10)
    # the mean of 3 runs: a narrower interval, never narrower than the mean's own CI
    c3 = f.confirmation(x0, n=3)
    assert c3["pi_high"] - c3["pi_low"] < c1["pi_high"] - c1["pi_low"]
    assert c3["pi_high"] - c3["pi_low"] > c3["ci_high"] - c3["ci_low"]
    assert c3["se_pred"] ** 2 == pytest.approx(c3["se_mean"] ** 2 + f.stats["std_dev"] ** 2 / 3)
    with pytest.raises(ValueError, match="n must be"):
        f.confirmation(x0, n=0)
    with pytest.raises(ValueError, match="one coded point"):
        f.confirmation(np.zeros((2, 3)))


def test_term_power_matches_a_simulated_box_behnken(bbd):
    # the seed's 15-run BBD, full quadratic: the share of simulated studies whose t test finds a
    # true A coefficient of 1.0 (noise sd 1.5; the design once and twice) is the noncentral-t
    # power. Each simulated study is an OLS fit of the same model matrix (vectorised here)
    from scipy import stats
    rng = np.random.default_rng(7)
    f0 = rsm.fit(bbd.assign(y=bbd["M"]), "y", symbols="ABC")
    X1 = f0.model_matrix.to_numpy()
    j = list(f0.model_matrix.columns).index("A")
    for reps, coef in ((1, 1.0), (2, 1.0), (1, 0.0)):
        X = np.vstack([X1] * reps)
        n, p = X.shape
        n_sim = 20000
        y = (coef * X[:, [j]] + 0.4 * X[:, [list(f0.model_matrix.columns).index("BC")]]
             + rng.normal(0.0, 1.5, (n, n_sim)))
        beta, *_ = np.linalg.lstsq(X, y, rcond=None)
        s2 = ((y - X @ beta) ** 2).sum(axis=0) / (n - p)
        c = np.linalg.inv(X.T @ X)[j, j]
        pval = 2 * stats.t.sf(np.abs(beta[j]) / np.sqrt(s2 * c), n - p)
        share = float(np.mean(pval < 0.05))
        pw = f0.term_power("A", coef, sigma=1.5, replicates=reps)["power"]
        # binomial sd of the simulated share <= 0.0035
        assert share == pytest.approx(pw, abs=0.015), (reps, coef, share, pw)
    assert f0.term_power("A", 0.0, sigma=1.5)["power"] == pytest.approx(0.05, abs=1e-9)
    # more repeats, more power; the replicate count is the first to reach the goal
    r = f0.replicates_for_power("A", 1.0, sigma=1.5)
    assert f0.term_power("A", 1.0, sigma=1.5, replicates=r)["power"] >= 0.8
    assert f0.term_power("A", 1.0, sigma=1.5, replicates=r - 1)["power"] < 0.8
    with pytest.raises(ValueError, match="not a term"):
        f0.term_power("D", 1.0)


def test_identical_replicates_are_said_to_leave_lack_of_fit_untested():
    """Runs repeated on one packing seed give the same number (a deterministic simulation):
    pure error 0, so the Lack of Fit F is blank, and the fit says why."""
    d = pd.DataFrame({"A": [-1, 1, -1, 1, 0, 0, 0], "B": [-1, -1, 1, 1, 0, 0, 0]})
    d["y"] = [0.1, 2.0, 4.1, 6.0, 3.0, 3.0, 3.0]
    f = rsm.fit(d, "y", ["A", "B"])
    assert f.anova.loc["Pure Error", "sum_sq"] == 0 and np.isnan(f.anova.loc["Lack of Fit", "F"])
    assert any("replicates are identical" in n for n in f.notes)
    d.loc[5, "y"] = 3.2
    assert not any("identical" in n for n in rsm.fit(d, "y", ["A", "B"]).notes)
