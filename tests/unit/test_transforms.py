"""Response transforms and the Box-Cox plot (paddydem.transforms) through scripts/analyse_doe.py:
a transformed response is fitted in its transformed units (checked against statsmodels on
log(y)) and optimised in its own; Box-Cox finds the transform a response was made with."""
import importlib.util
import json

import numpy as np
import pandas as pd
import pytest

from paddydem import paths, transforms

spec = importlib.util.spec_from_file_location("analyse_doe", paths.SCRIPTS / "analyse_doe.py")
cli = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cli)


def _ccd(tmp_path, rng_seed=3):
    """A 3-factor face-centred composite (6 centre runs) of a draft force that grows
    exponentially: y = exp(2 + 0.5 A + 0.3 B - 0.2 C + 0.1 AB + noise) [kN]."""
    pts = [(a, b, c) for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
    pts += [tuple(s if j == i else 0 for j in range(3)) for i in range(3) for s in (-1, 1)]
    pts += [(0, 0, 0)] * 6
    d = pd.DataFrame(pts, columns=["A", "B", "C"]).astype(float)
    rng = np.random.default_rng(rng_seed)
    d["draft_kN"] = np.exp(2 + 0.5 * d.A + 0.3 * d.B - 0.2 * d.C + 0.1 * d.A * d.B
                           + rng.normal(0, 0.03, len(d)))
    runs = pd.DataFrame({"depth_mm": 150 + 30 * d.A, "speed_ms": 1.0 + 0.4 * d.B,
                         "rpm": 270 + 30 * d.C, "draft_kN": d.draft_kN})
    path = tmp_path / "runs.csv"
    runs.to_csv(path, index=False)
    return path, d


FACTORS = ["--factor", "depth_mm:120:180:mm", "--factor", "speed_ms:0.6:1.4:m/s",
           "--factor", "rpm:240:300:r/min"]


def test_a_log_transformed_response_is_fitted_on_ln_and_optimised_in_its_units(tmp_path, capsys):
    import statsmodels.formula.api as smf
    path, d = _ccd(tmp_path)
    out = tmp_path / "o"
    rc = cli.main([str(path), *FACTORS, "--response", "draft_kN:minimize:3:3:20",
                   "--transform", "draft_kN=ln", "--no-reduce", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    r = s["responses"]["draft_kN"]
    assert r["transform"]["label"] == "ln(draft_kN)"
    assert r["reduced"]["equation_coded"].startswith("ln(draft_kN) = ")
    ols = smf.ols("np.log(draft_kN) ~ A + B + C + A:B + A:C + B:C + I(A**2) + I(B**2) + I(C**2)",
                  d).fit()
    co = pd.read_csv(out / "coefficients_draft_kN.csv", index_col="term")["coefficient"]
    assert co["Intercept"] == pytest.approx(ols.params["Intercept"], rel=1e-9)
    assert co["A"] == pytest.approx(ols.params["A"], rel=1e-9)
    assert co["AB"] == pytest.approx(ols.params["A:B"], rel=1e-9)
    # the observed range and the goal are in kN; the optimum's prediction is exp(the fit)
    assert r["observed"]["min"] == pytest.approx(d.draft_kN.min())
    opt = s["optimum"]
    x = opt["coded"]
    pr = ols.get_prediction(pd.DataFrame({k: [v] for k, v in x.items()})).summary_frame(alpha=0.05)
    assert opt["predictions"]["draft_kN"] == pytest.approx(np.exp(pr["mean"].iloc[0]), rel=1e-6)
    iv = opt["intervals"]["draft_kN"]
    assert (iv["pi_low"], iv["pi_high"]) == pytest.approx(
        (np.exp(pr["obs_ci_lower"].iloc[0]), np.exp(pr["obs_ci_upper"].iloc[0])), rel=1e-6)
    # minimised: the smallest draft of the box, at low depth and speed, high rpm
    assert (x["A"], x["B"], x["C"]) == pytest.approx((-1, -1, 1), abs=1e-3)
    # Box-Cox of the fitted model read on the original values: ln (lambda 0) inside, 1 not
    bc = r["box_cox"]
    assert bc["ci_low"] <= 0.0 <= bc["ci_high"] < 1.0 and bc["current"] == "ln"
    assert (out / "boxcox_draft_kN.png").is_file()
    assert "Fitted as **ln(draft_kN)**" in (out / "report.md").read_text()


def test_box_cox_recommends_ln_for_the_untransformed_response_and_none_for_a_linear_one(
        tmp_path, capsys):
    path, d = _ccd(tmp_path)
    out = tmp_path / "o"
    assert cli.main([str(path), *FACTORS, "--response", "draft_kN", "--terms", "A,B,C,AB",
                     "--no-reduce", "--out", str(out)]) == 0
    bc = json.loads((out / "summary.json").read_text())["responses"]["draft_kN"]["box_cox"]
    assert bc["recommended"] == "ln" and bc["current"] == "none"
    lin = pd.read_csv(path).assign(force=lambda t: 40 + 5 * d.A + 3 * d.B
                                   + np.random.default_rng(1).normal(0, 0.5, len(t)))
    lin.to_csv(path, index=False)
    assert cli.main([str(path), *FACTORS, "--response", "force", "--terms", "A,B,C",
                     "--no-reduce", "--out", str(tmp_path / "l")]) == 0
    bc = json.loads((tmp_path / "l" / "summary.json").read_text())["responses"]["force"]["box_cox"]
    assert bc["ci_low"] <= 1.0 <= bc["ci_high"] and bc["recommended"] == "none"


def test_an_inverse_transform_keeps_its_intervals_in_order_and_a_bad_domain_names_the_line(
        tmp_path, capsys):
    path, d = _ccd(tmp_path)
    out = tmp_path / "o"
    assert cli.main([str(path), *FACTORS, "--response", "draft_kN:maximize",
                     "--transform", "draft_kN=inverse", "--out", str(out)]) == 0
    iv = json.loads((out / "summary.json").read_text())["optimum"]["intervals"]["draft_kN"]
    assert iv["ci_low"] < iv["predicted"] < iv["ci_high"] and iv["pi_low"] < iv["ci_low"]
    runs = pd.read_csv(path)
    runs.loc[4, "draft_kN"] = -1.0                   # line 6 of the file
    runs.to_csv(path, index=False)
    rc = cli.main([str(path), *FACTORS, "--response", "draft_kN", "--transform", "draft_kN=ln",
                   "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and not (tmp_path / "x").exists()
    assert "runs.csv: line 6: column 'draft_kN' = -1: ln(draft_kN) needs draft_kN + k > 0 (k 0); give k > 1" in err[0]
    assert cli.main([str(path), *FACTORS, "--response", "draft_kN", "--transform",
                     "draft_kN=ln:k=1.5", "--out", str(tmp_path / "k")]) == 0


@pytest.mark.parametrize("text, message", [
    ("y", "expected COLUMN=KIND"),
    ("y=power", "power needs lambda=L"),
    ("y=power:lambda=0", "lambda 0 is ln"),
    ("y=ln:lambda=2", "lambda is only for power"),
    ("y=ln:k=x", "k 'x' is not a number"),
    ("y=ln:k=1:k=2", "once each"),
])
def test_transform_specs(text, message):
    with pytest.raises(ValueError, match=message):
        transforms.parse(text)


def test_forward_and_inverse_agree_and_a_prediction_outside_the_range_is_nan():
    y = np.array([0.5, 1.0, 7.0])
    for spec in ("y=sqrt", "y=ln", "y=log10", "y=inverse", "y=inverse_sqrt", "y=power:lambda=-0.5",
                 "y=power:lambda=2:k=3", "y=none"):
        t = transforms.parse(spec)
        assert t.inverse(t.forward(y)) == pytest.approx(y, rel=1e-12), spec
    assert np.isnan(transforms.parse("y=sqrt").inverse(-0.2))
    assert transforms.parse("y=column=ln", columns=["y=column"]).column == "y=column"


def test_an_interval_past_the_transforms_range_ends_at_its_edge():
    """A sqrt interval reaching below 0 in sqrt units ends at y = -k; an inverse one crossing 0
    is unbounded above: a bound, not NaN."""
    t = transforms.parse("y=sqrt:k=1")
    assert t.inverse(-0.3, edge=True) == -1.0 and np.isnan(t.inverse(-0.3))
    inv = transforms.parse("y=inverse")
    assert inv.inverse(-0.1, edge=True) == np.inf and inv.inverse(0.5, edge=True) == 2.0
