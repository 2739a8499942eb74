"""scripts/analyse_doe.py and paddydem.doe_analysis: Design-Expert's analysis and optimisation
on a plain CSV of runs, checked against seed 001's printed numbers (Tables 5, 6, 8, 10 and
Eq. (2), data/paper/) and against the paper audit's own optimiser."""
import importlib.util
import json

import numpy as np
import pandas as pd
import pytest

from paddydem import audit, designs, doe_analysis, paperdata, paths

spec = importlib.util.spec_from_file_location("analyse_doe", paths.SCRIPTS / "analyse_doe.py")
cli = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cli)

FACTORS = ["--factor", "Ln_mm:0:-80:mm", "--factor", "w_rpm:240:300:r/min",
           "--factor", "v_ms:0.6:1.2:m/s"]
GOALS = ["--response", "PC_kW:minimize:3:10.5:22.6", "--response", "M_pct:maximize:5:89.72:95.96"]


@pytest.fixture(scope="module")
def runs_csv(tmp_path_factory):
    """Tables 6 and 8 (the same 15 Box-Behnken runs) in natural units by Table 5's levels."""
    t6, t8 = paperdata.load_table("table06_power"), paperdata.load_table("table08_burial")
    m = t6.merge(t8, on=["run", "A", "B", "C"], validate="one_to_one")
    assert len(m) == 15
    levels = paperdata.load_table("table05_levels").set_index("level")
    runs = pd.DataFrame({"run": m["run"],
                         "Ln_mm": m["A"].map(levels["Ln_mm"]), "w_rpm": m["B"].map(levels["w_rpm"]),
                         "v_ms": m["C"].map(levels["v_ms"]), "PC_kW": m["PC_kW"],
                         "M_pct": m["M_pct"]})
    path = tmp_path_factory.mktemp("doe") / "runs.csv"
    runs.to_csv(path, index=False)
    return path


def _run(argv, capsys):
    rc = cli.main([str(a) for a in argv])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_the_full_quadratic_of_table_8_gives_eq_2s_printed_terms(runs_csv, tmp_path, capsys):
    out = tmp_path / "m"
    rc, _, err = _run([runs_csv, *FACTORS, "--response", "M_pct", "--no-reduce", "--out", out],
                      capsys)
    assert rc == 0, err
    co = pd.read_csv(out / "coefficients_M_pct.csv", index_col="term")["coefficient"]
    printed = paperdata.load_equations()["equations"]["M"]["coefficients"]
    # the linear and interaction terms are the least-squares values to the printed digits
    # (the intercept and squares differ: two centre runs of Table 9 were not printed)
    for term in ("A", "B", "C", "AB", "AC", "BC"):
        assert co[term] == pytest.approx(printed[term], abs=0.005), term
    summary = json.loads((out / "summary.json").read_text())
    assert summary["input"]["rows"] == 15 and len(summary["input"]["sha256"]) == 64
    assert summary["provenance"]["argv"][0] == "scripts/analyse_doe.py"
    assert "optimum" not in summary            # no goal given
    for f in ("report.md", "anova_M_pct.md", "anova_M_pct.csv", "natural_M_pct.csv",
              "residuals_M_pct.csv", "pareto_M_pct.png", "surfaces.png"):
        assert (out / f).stat().st_size > 0, f


def test_table_10s_optimum_matches_the_paper_audits_optimiser(runs_csv, tmp_path, capsys):
    """The audit refits Eq. (1)'s terms on Table 6 and the full quadratic on Table 8 and
    optimises Table 10 through its own predictor of coded equations; the CLI, given the same
    models, must land on the same point."""
    out = tmp_path / "opt"
    rc, stdout, err = _run([runs_csv, *FACTORS, *GOALS, "--terms", "PC_kW=A,B,C,AC,BC,A2",
                            "--no-reduce", "--out", out], capsys)
    assert rc == 0, err
    summary = json.loads((out / "summary.json").read_text())
    eqs = paperdata.load_equations()["equations"]
    pc_terms = [t for t in eqs["PC"]["coefficients"] if t != "Intercept"]
    fits = {"PC": audit.refit("table06", "PC_kW", pc_terms),
            "M": audit.refit("table08", "M_pct", designs_quadratic())}
    ref = audit.optimise({k: f.coefficients.to_dict() for k, f in fits.items()})["optimum"]
    opt = summary["optimum"]
    assert opt["D"] == pytest.approx(ref["D"], abs=2e-4)
    assert opt["natural"]["Ln_mm"] == pytest.approx(ref["Ln_mm"], abs=0.5)
    assert opt["natural"]["w_rpm"] == pytest.approx(ref["w_rpm"], abs=0.5)
    assert opt["natural"]["v_ms"] == pytest.approx(ref["v_ms"], abs=0.005)
    assert opt["predictions"]["PC_kW"] == pytest.approx(ref["PC_kW"], abs=0.01)
    # the natural-unit equation, evaluated at the natural optimum, predicts what the coded did
    nat = pd.read_csv(out / "natural_PC_kW.csv", index_col="term")["coefficient"]
    x = opt["natural"]
    value = sum(c * _monomial(term, x) for term, c in nat.items())
    assert value == pytest.approx(opt["predictions"]["PC_kW"], rel=1e-9)
    table = pd.read_csv(out / "optimum.csv")
    assert table["selected"].iloc[0] and table["desirability"].is_monotonic_decreasing
    assert "optimum: Ln_mm" in stdout


def designs_quadratic():
    from paddydem import rsm
    return rsm.quadratic_terms(["A", "B", "C"])


def _monomial(term, x):
    if term == "1":
        return 1.0
    value = 1.0
    for part in term.split("*"):
        name, _, power = part.partition("^")
        value *= x[name] ** (int(power) if power else 1)
    return value


def test_coded_columns_give_the_same_model_as_natural_ones(runs_csv, tmp_path, capsys):
    t6 = paperdata.load_table("table06_power")
    coded_csv = tmp_path / "coded.csv"
    t6.rename(columns={"A": "Ln_mm", "B": "w_rpm", "C": "v_ms"}).to_csv(coded_csv, index=False)
    rc, _, err = _run([coded_csv, *FACTORS, "--response", "PC_kW", "--coded", "--out",
                       tmp_path / "c"], capsys)
    assert rc == 0, err
    rc, _, err = _run([runs_csv, *FACTORS, "--response", "PC_kW", "--out", tmp_path / "n"],
                      capsys)
    assert rc == 0, err
    a = pd.read_csv(tmp_path / "c" / "natural_PC_kW.csv", index_col="term")
    b = pd.read_csv(tmp_path / "n" / "natural_PC_kW.csv", index_col="term")
    pd.testing.assert_frame_equal(a, b, rtol=1e-9)


def test_a_plackett_burman_screening_finds_its_two_real_effects(tmp_path, capsys):
    X = designs.plackett_burman(7, 12)
    rng = np.random.default_rng(3)
    y = 30 + 3.0 * X[:, 0] - 2.0 * X[:, 3] + rng.normal(0, 0.3, len(X))
    names = [f"k{i}" for i in range(7)]
    df = pd.DataFrame(0.2 + 0.1 * X, columns=names)       # natural 0.1 .. 0.3
    df["angle"] = y
    csv = tmp_path / "pb.csv"
    df.to_csv(csv, index=False)
    argv = [csv, *sum((["--factor", f"{n}:0.1:0.3"] for n in names), []), "--response", "angle",
            "--model", "linear", "--no-reduce", "--out", tmp_path / "pb"]
    rc, _, err = _run(argv, capsys)
    assert rc == 0, err
    effects = json.loads((tmp_path / "pb" / "summary.json").read_text())["responses"]["angle"][
        "main_effects"]
    # the two real effects lead by far; an inactive one may pass p 0.05 by chance (4 df)
    ranked = sorted(effects, key=lambda s: effects[s]["p"])
    assert ranked[:2] == ["A", "D"] and effects["D"]["p"] < 1e-3
    assert all(abs(effects[s]["coef"]) < 0.5 for s in ranked[2:])
    assert effects["A"]["sign"] == 1 and effects["D"]["sign"] == -1
    assert effects["A"]["coef"] == pytest.approx(3.0, abs=0.3)


def test_blocks_are_fitted_and_taken_out_of_the_surface(tmp_path, capsys):
    coded = designs.box_behnken(3, center=4)
    blocks = designs.assign_blocks(coded, [1, 2, 3, 4], seed=0)
    offset = {1: 2.0, 2: -1.0, 3: 0.5, 4: -1.5}
    rng = np.random.default_rng(1)
    y = (10 + 2 * coded[:, 0] - coded[:, 1] + 0.5 * coded[:, 2] ** 2
         + np.array([offset[b] for b in blocks]) + rng.normal(0, 0.05, len(coded)))
    df = pd.DataFrame(coded, columns=["a", "b", "c"])
    df["packing"], df["y"] = blocks, y
    csv = tmp_path / "blocked.csv"
    df.to_csv(csv, index=False)
    rc, _, err = _run([csv, "--factor", "a:-1:1", "--factor", "b:-1:1", "--factor", "c:-1:1",
                       "--response", "y", "--block", "packing", "--out", tmp_path / "b"], capsys)
    assert rc == 0, err
    r = json.loads((tmp_path / "b" / "summary.json").read_text())["responses"]["y"]["reduced"]
    mean = np.mean(list(offset.values()))
    for level, value in r["block_effects"].items():
        assert value == pytest.approx(offset[int(level)] - mean, abs=0.15), level
    assert r["coefficients"]["A"] == pytest.approx(2.0, abs=0.1)
    assert r["anova"][0]["source"] == "Block"


@pytest.mark.parametrize("change, args, message", [
    (None, ["--factor", "Ln:0:-80", "--response", "PC_kW"], "runs.csv: no column 'Ln'"),
    ("v", ["--factor", "v_ms", "--response", "PC_kW"], "bad.csv:4: column 'v_ms' = 'abc' is not a"),
    (None, ["--factor", "v_ms:0.6:1.2", "--response", "PC_kW:best"], "GOAL must be one of"),
    (None, ["--factor", "v_ms:0.6:0.6", "--response", "PC_kW"], "LOW and HIGH must differ"),
    (None, ["--factor", "v_ms", "--response", "PC_kW", "--terms", "A,B"],
     "symbol(s) B are not factors"),
    ("few", FACTORS + ["--response", "PC_kW"], "7 runs for 10 coefficients"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(runs_csv, tmp_path, capsys, change,
                                                          args, message):
    src = runs_csv
    if change == "v":
        src = tmp_path / "bad.csv"
        text = runs_csv.read_text().splitlines()
        row = text[3].split(",")
        row[3] = "abc"
        text[3] = ",".join(row)
        src.write_text("\n".join(text) + "\n")
    elif change == "few":
        src = tmp_path / "few.csv"
        src.write_text("\n".join(runs_csv.read_text().splitlines()[:8]) + "\n")
    out = tmp_path / "out"
    rc, stdout, err = _run([src, *args, "--out", out], capsys)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err
    assert not out.exists() and not list(tmp_path.glob(".out*"))


def test_an_existing_output_folder_is_never_overwritten(runs_csv, tmp_path, capsys):
    out = tmp_path / "kept"
    out.mkdir()
    (out / "mine.txt").write_text("do not touch")
    rc, _, err = _run([runs_csv, *FACTORS, "--response", "PC_kW", "--out", out], capsys)
    assert rc == 2 and "exists" in err
    assert [p.name for p in out.iterdir()] == ["mine.txt"]


def test_specs_parse_like_the_docstring_says():
    assert doe_analysis.parse_response("y:target:4:1:3:2") == {
        "column": "y", "goal": "target", "importance": 4, "low": 1.0, "high": 3.0, "target": 2.0}
    with pytest.raises(ValueError, match="strictly between"):
        doe_analysis.parse_response("y:target:4:1:3:5")
    with pytest.raises(ValueError, match="IMPORTANCE must be an integer from 1 to 5"):
        doe_analysis.parse_response("y:minimize:6")
    assert doe_analysis.factor_symbols(9)[-1] == "J"


def test_column_names_with_spaces_and_units(runs_csv, tmp_path, capsys):
    df = pd.read_csv(runs_csv).rename(columns={"Ln_mm": "Ln (mm)", "PC_kW": "PC (kW)"})
    csv = tmp_path / "spaces.csv"
    df.to_csv(csv, index=False)
    rc, stdout, err = _run([csv, "--factor", "Ln (mm):0:-80:mm", "--factor", "w_rpm",
                            "--factor", "v_ms", "--response", "PC (kW):minimize", "--out",
                            tmp_path / "s"], capsys)
    assert rc == 0, err
    assert (tmp_path / "s" / "coefficients_PC_kW.csv").exists()
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    assert summary["input"]["coded_by_data_range"] == ["w_rpm", "v_ms"]
    assert "Coded by the column's own range (no LOW:HIGH given): w_rpm, v_ms" in \
        (tmp_path / "s" / "report.md").read_text()
    nat = pd.read_csv(tmp_path / "s" / "natural_PC_kW.csv", index_col="term")
    assert "Ln_(mm)" in nat.index


def test_reviewed_edge_cases(runs_csv, tmp_path, capsys):
    """A constant response, a blank line before a bad cell, a block column called 'A' with a
    label written 'B1 ' once, and two responses whose file names would coincide."""
    df = pd.read_csv(runs_csv)
    df["const"] = 5.0
    csv = tmp_path / "c.csv"
    df.to_csv(csv, index=False)
    rc, _, err = _run([csv, *FACTORS, "--response", "const", "--out", tmp_path / "o1"], capsys)
    assert rc == 2 and "column 'const' has one value only (5): nothing to fit" in err
    lines = runs_csv.read_text().splitlines()
    row = lines[3].split(",")
    row[3] = "abc"
    blank = tmp_path / "blank.csv"
    blank.write_text("\n".join(lines[:3] + ["", ""] + [",".join(row)] + lines[4:]) + "\n")
    rc, _, err = _run([blank, *FACTORS, "--response", "PC_kW", "--out", tmp_path / "o2"], capsys)
    assert rc == 2 and "blank.csv:6: column 'v_ms' = 'abc' is not a number" in err
    d = pd.read_csv(runs_csv)
    d["A"] = ["B1", "B2", "B3"] * 5
    d.loc[0, "A"] = "B1 "
    d["PC kW"] = d["PC_kW"] + 0.1 * np.arange(15)
    csv = tmp_path / "blocks.csv"
    d.to_csv(csv, index=False)
    rc, _, err = _run([csv, *FACTORS, "--response", "PC_kW", "--response", "PC kW",
                       "--block", "A", "--model", "2fi", "--out", tmp_path / "o3"], capsys)
    assert rc == 0, err
    s = json.loads((tmp_path / "o3" / "summary.json").read_text())
    assert sorted(s["responses"]["PC_kW"]["reduced"]["block_effects"]) == ["B1", "B2", "B3"]
    assert s["files"] == {"PC_kW": "PC_kW", "PC kW": "PC_kW_2"}
    a = pd.read_csv(tmp_path / "o3" / "coefficients_PC_kW.csv", index_col="term")
    b = pd.read_csv(tmp_path / "o3" / "coefficients_PC_kW_2.csv", index_col="term")
    assert a.loc["Intercept", "coefficient"] + 0.7 == pytest.approx(b.loc["Intercept", "coefficient"])


def test_headers_with_colons_as_design_programs_export_them(runs_csv, tmp_path, capsys):
    df = pd.read_csv(runs_csv).rename(columns={"Ln_mm": "A: Ln", "M_pct": "R2: M"})
    csv = tmp_path / "dx.csv"
    df.to_csv(csv, index=False)
    rc, _, err = _run([csv, "--factor", "A: Ln:0:-80:mm", "--factor", "w_rpm", "--factor", "v_ms",
                       "--response", "R2: M:maximize:5", "--out", tmp_path / "dx"], capsys)
    assert rc == 0, err
    s = json.loads((tmp_path / "dx" / "summary.json").read_text())
    assert s["optimum"]["goals"][0]["name"] == "R2: M"
    assert s["responses"]["R2: M"]["main_effects"]["A"]["sign"] == 1     # 0 -> -80 mm coded +1


def _edited(runs_csv, tmp_path, name, edit):
    """runs.csv with ``edit(DataFrame)`` applied, written as ``name``."""
    df = pd.read_csv(runs_csv)
    path = tmp_path / name
    edit(df).to_csv(path, index=False)
    return path


@pytest.mark.parametrize("name, edit, args, message", [
    # 'PC_kW ' and 'PC_kW' are one name once stripped: pandas had kept both (a traceback)
    ("dup.csv", lambda d: d.assign(**{"PC_kW ": d["PC_kW"] + 1}), FACTORS + ["--response", "PC_kW"],
     "dup.csv:1: column 'PC_kW' appears twice in the header"),
    # swapped levels: every run coded -19..-17; before, an 'optimum' on a corner with D 0
    ("runs.csv", None, ["--factor", "Ln_mm:240:300", "--factor", "w_rpm:0:-80", "--factor",
                        "v_ms:0.6:1.2", "--response", "PC_kW"],
     "column 'Ln_mm' runs -80..0 lie outside LOW:HIGH 240:300"),
])
def test_duplicate_headers_and_levels_of_another_column_are_one_line_errors(
        runs_csv, tmp_path, capsys, name, edit, args, message):
    src = _edited(runs_csv, tmp_path, name, edit) if edit else runs_csv
    out = tmp_path / "out"
    rc, _, err = _run([src, *args, "--out", out], capsys)
    assert rc == 2 and err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_a_response_named_like_a_suffix_keeps_every_file(runs_csv, tmp_path, capsys):
    """A response 'PC_kW_start' beside 'PC_kW': the starting model's ANOVA of PC_kW was written
    as anova_PC_kW_start.csv, the kept ANOVA of the other, and one overwrote the other."""
    src = _edited(runs_csv, tmp_path, "two.csv", lambda d: d.assign(PC_kW_start=d["M_pct"]))
    both, alone, other = tmp_path / "both", tmp_path / "alone", tmp_path / "other"
    for out, responses in ((both, ["PC_kW", "PC_kW_start"]), (alone, ["PC_kW"]),
                           (other, ["PC_kW_start"])):
        argv = [src, *FACTORS] + [a for r in responses for a in ("--response", r)]
        rc, _, err = _run(argv + ["--out", out], capsys)
        assert rc == 0, err
    for name in ("start/anova_PC_kW.csv", "anova_PC_kW.csv"):
        pd.testing.assert_frame_equal(pd.read_csv(both / name), pd.read_csv(alone / name))
    for name in ("start/anova_PC_kW_start.csv", "anova_PC_kW_start.csv"):
        pd.testing.assert_frame_equal(pd.read_csv(both / name), pd.read_csv(other / name))


def test_a_dollar_in_a_column_name_is_text_and_a_failed_write_leaves_nothing(
        runs_csv, tmp_path, capsys, monkeypatch):
    src = _edited(runs_csv, tmp_path, "math.csv", lambda d: d.rename(columns={"PC_kW": "P_$^$"}))
    out = tmp_path / "o"
    rc, _, err = _run([src, *FACTORS, "--response", "P_$^$:minimize", "--out", out], capsys)
    assert rc == 0, err                             # matplotlib's mathtext had raised in savefig
    assert (out / "pareto_P.png").exists() or list(out.glob("pareto_*.png"))
    # any failure while writing: no folder, no hidden partial
    from paddydem import plots

    def broken(*a, **k):
        raise RuntimeError("disk full")
    monkeypatch.setattr(plots, "pareto_figure", broken)
    with pytest.raises(RuntimeError):
        cli.main([str(runs_csv), *FACTORS, "--response", "PC_kW", "--out", str(tmp_path / "b")])
    assert not list(tmp_path.glob("*b*"))


def test_goals_no_point_meets_are_said_not_hidden(runs_csv, tmp_path, capsys):
    out = tmp_path / "o"
    rc, _, err = _run([runs_csv, *FACTORS, "--response", "PC_kW:minimize:3:1:2", "--out", out],
                      capsys)
    assert rc == 0
    assert "warning: D = 0 everywhere searched" in err
    assert "**Note:** D = 0 everywhere searched" in (out / "report.md").read_text()


#: Montgomery, Design and Analysis of Experiments, Example 11.2: process yield [%] on a
#: central composite in time [min] (80-90) and temperature [degF] (170-180), alpha 1.414
CCD_YIELD = pd.DataFrame({
    "time": [80, 80, 90, 90, 85, 85, 85, 85, 85, 92.07, 77.93, 85, 85],
    "temp": [170, 180, 170, 180, 175, 175, 175, 175, 175, 175, 175, 182.07, 167.93],
    "y": [76.5, 77.0, 78.0, 79.5, 79.9, 80.3, 80.0, 79.7, 79.8, 78.4, 75.6, 78.5, 77.0]})


def _nested_ols(d, formulas):
    """(extra SS, df, F against the larger model's residual) of each step, by statsmodels."""
    import statsmodels.formula.api as smf
    m = [smf.ols(f, d).fit() for f in formulas]
    return [(a.ssr - b.ssr, a.df_resid - b.df_resid,
             ((a.ssr - b.ssr) / (a.df_resid - b.df_resid)) / (b.ssr / b.df_resid), b)
            for a, b in zip(m, m[1:])]


def test_fit_summary_of_a_central_composite_matches_nested_least_squares(tmp_path, capsys):
    from paddydem import rsm
    d = CCD_YIELD.assign(A=(CCD_YIELD["time"] - 85) / 5, B=(CCD_YIELD["temp"] - 175) / 5)
    fs = rsm.fit_summary(d, "y", "AB")
    ref = _nested_ols(d, ["y ~ 1", "y ~ A + B", "y ~ A + B + A:B",
                          "y ~ A + B + A:B + I(A**2) + I(B**2)"])
    for row, (ss, df, F, big) in zip(("Linear vs Mean", "2FI vs Linear", "Quadratic vs 2FI"), ref):
        got = fs["sequential"].loc[row]
        assert (got["sum_sq"], got["df"], got["F"]) == pytest.approx((ss, df, F), rel=1e-9)
        order = row.split(" vs ")[0]
        assert fs["model_summary"].loc[order, "adj_R2"] == pytest.approx(big.rsquared_adj)
    # pure error from the 5 centre runs; each order's lack of fit is its residual minus it
    pe = float(np.sum((d["y"][4:9] - d["y"][4:9].mean()) ** 2))
    assert fs["lack_of_fit"].loc["Pure Error", ["sum_sq", "df"]].tolist() == pytest.approx([pe, 4])
    assert fs["lack_of_fit"].loc["Quadratic", "sum_sq"] == pytest.approx(ref[2][3].ssr - pe)
    # 9 distinct points cannot separate the cubic's 4 third-order terms from the rest
    assert fs["summary"]["aliased"].tolist() == [False, False, False, True]
    assert fs["suggested"] == "Quadratic"
    assert fs["sequential"].loc["Total", "sum_sq"] == pytest.approx(float(np.sum(d["y"] ** 2)))
    # the command writes it and the report shows it
    csv = tmp_path / "ccd.csv"
    CCD_YIELD.to_csv(csv, index=False)
    out = tmp_path / "o"
    rc, _, err = _run([csv, "--factor", "time:80:90", "--factor", "temp:170:180",
                       "--response", "y", "--out", out], capsys)
    assert rc == 0, err
    assert "| Quadratic vs 2FI |" in (out / "fit_summary_y.md").read_text()
    assert "| Quadratic | < 0.0001 |" in (out / "report.md").read_text()
    s = json.loads((out / "summary.json").read_text())
    assert s["responses"]["y"]["fit_summary"]["suggested"] == "Quadratic"


def test_fit_summary_takes_the_blocks_out_first():
    """Two blocks offset by +-1.5: 'Block vs Mean' holds the offset, and the orders are
    tested after it, as statsmodels' nested fits with the block as a factor give."""
    from paddydem import rsm
    d = CCD_YIELD.assign(A=(CCD_YIELD["time"] - 85) / 5, B=(CCD_YIELD["temp"] - 175) / 5,
                         blk=[1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2, 2])
    d["y"] = d["y"] + np.where(d["blk"] == 1, -1.5, 1.5)
    fs = rsm.fit_summary(d, "y", "AB", block="blk")
    ref = _nested_ols(d, ["y ~ 1", "y ~ C(blk)", "y ~ C(blk) + A + B", "y ~ C(blk) + A + B + A:B",
                          "y ~ C(blk) + A + B + A:B + I(A**2) + I(B**2)"])
    rows = ("Block vs Mean", "Linear vs Block", "2FI vs Linear", "Quadratic vs 2FI")
    for row, (ss, df, F, _) in zip(rows, ref):
        got = fs["sequential"].loc[row]
        assert (got["sum_sq"], got["df"]) == pytest.approx((ss, df), rel=1e-9)
        if row != "Block vs Mean":
            assert got["F"] == pytest.approx(F, rel=1e-9)
    assert fs["suggested"] == "Quadratic"


def test_a_model_without_its_parents_is_said_not_refused(tmp_path, capsys):
    from paddydem import rsm
    assert rsm.missing_parents(["A", "B", "AB", "A2"]) == []
    assert rsm.missing_parents(["A2B"]) == ["A", "B", "AB", "A2"]
    csv = tmp_path / "ccd.csv"
    CCD_YIELD.to_csv(csv, index=False)
    out = tmp_path / "o"
    rc, _, err = _run([csv, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                       "--terms", "y=A,AB,A2", "--no-reduce", "--out", out], capsys)
    assert rc == 0 and "warning: y: the model is not hierarchical (no B)" in err
    assert "**Note:** y: the model is not hierarchical" in (out / "report.md").read_text()


def test_the_report_gives_each_equation_once(runs_csv, tmp_path, capsys):
    out = tmp_path / "o"
    rc, _, err = _run([runs_csv, *FACTORS, *GOALS, "--out", out], capsys)
    assert rc == 0, err
    text = (out / "report.md").read_text()
    assert text.count("Coded: `PC_kW") == 1 and text.count("Natural units: `M_pct") == 1


#: Montgomery's Example 11.2 (the CCD above) with its viscosity and molecular weight, the
#: multi-response example of his section 11.3.4: maximise yield, viscosity on 65 (62-68), Mn
#: in range 3200-3400
CCD_THREE = CCD_YIELD.assign(
    visc=[62, 60, 66, 59, 72, 69, 68, 70, 71, 68, 71, 58, 57],
    Mn=[2940, 3470, 3680, 3890, 3480, 3200, 3410, 3290, 3500, 3360, 3020, 3630, 3150])


def test_in_range_goal_point_prediction_and_distinct_solutions(tmp_path, capsys):
    """An in_range goal is a constraint (Design-Expert): the optimum keeps Mn in 3200-3400;
    the selected solution carries each response's 95 % CI and PI, which statsmodels gives too;
    the solutions listed lie apart."""
    import statsmodels.formula.api as smf
    csv = tmp_path / "ccd3.csv"
    CCD_THREE.to_csv(csv, index=False)
    out = tmp_path / "o"
    rc, _, err = _run([csv, "--factor", "time:80:90", "--factor", "temp:170:180",
                       "--response", "y:maximize:3:78.5:80", "--response", "visc:target:3:62:68:65",
                       "--response", "Mn:in_range:3:3200:3400", "--no-reduce", "--out", out], capsys)
    assert rc == 0, err
    opt = json.loads((out / "summary.json").read_text())["optimum"]
    assert 3200 <= opt["predictions"]["Mn"] <= 3400 and opt["D"] > 0
    a, b = (opt["natural"]["time"] - 85) / 5, (opt["natural"]["temp"] - 175) / 5
    d = CCD_THREE.assign(A=(CCD_THREE["time"] - 85) / 5, B=(CCD_THREE["temp"] - 175) / 5)
    for name in ("y", "visc", "Mn"):
        m = smf.ols(f"{name} ~ A + B + A:B + I(A**2) + I(B**2)", d).fit()
        pr = m.get_prediction(pd.DataFrame({"A": [a], "B": [b]})).summary_frame(alpha=0.05)
        got = opt["intervals"][name]
        assert got["predicted"] == pytest.approx(pr["mean"].iloc[0], rel=1e-9)
        assert (got["ci_low"], got["ci_high"]) == pytest.approx(
            (pr["mean_ci_lower"].iloc[0], pr["mean_ci_upper"].iloc[0]), rel=1e-9)
        assert (got["pi_low"], got["pi_high"]) == pytest.approx(
            (pr["obs_ci_lower"].iloc[0], pr["obs_ci_upper"].iloc[0]), rel=1e-9)
    assert "95 % PI of one run" in (out / "report.md").read_text()
    sol = pd.read_csv(out / "optimum.csv")[["A", "B"]].to_numpy()
    for i in range(len(sol)):
        for j in range(i):
            assert np.abs(sol[i] - sol[j]).max() > 0.05
    # an in_range goal needs its range
    rc, _, err = _run([csv, "--factor", "time:80:90", "--factor", "temp:170:180",
                       "--response", "Mn:in_range", "--out", tmp_path / "x"], capsys)
    assert rc == 2 and "an in_range goal needs LOW:HIGH" in err


def test_input_the_fit_would_misread_is_said(tmp_path, capsys):
    """Natural units under --coded are refused as natural mode refuses LOW:HIGH of another
    column; a composite coded by its own range, pasted duplicate rows and empty response cells
    are warnings on stderr and in the report; an aliased model names its aliased terms and every
    error names the file."""
    csv = tmp_path / "ccd.csv"
    CCD_YIELD.to_csv(csv, index=False)
    rc, _, err = _run([csv, "--coded", "--factor", "time", "--factor", "temp", "--response", "y",
                       "--out", tmp_path / "c"], capsys)
    assert rc == 2 and "but --coded reads coded levels" in err and not (tmp_path / "c").exists()
    # a natural column that happens to lie partly within +-1 (v 0.6 .. 1.2 m/s of Table 5)
    t6 = paperdata.load_table("table06_power").rename(columns={"A": "Ln", "B": "w", "C": "v"})
    v_csv = tmp_path / "v_natural.csv"
    t6.assign(v=0.9 + 0.3 * t6["v"]).to_csv(v_csv, index=False)
    rc, _, err = _run([v_csv, "--coded", "--factor", "Ln", "--factor", "w", "--factor", "v",
                       "--response", "PC_kW", "--out", tmp_path / "v"], capsys)
    assert rc == 2 and "column 'v' runs 0.6..1.2, all on one side of 0" in err, err
    assert str(v_csv) in err and not (tmp_path / "v").exists()
    # ... and one centred on 0 within +-1 (Ln in m, -0.04 .. +0.04) is run, with a warning
    ln_csv = tmp_path / "ln_natural.csv"
    t6.assign(Ln=0.04 * t6["Ln"]).to_csv(ln_csv, index=False)
    rc, _, err = _run([ln_csv, "--coded", "--factor", "Ln", "--factor", "w", "--factor", "v",
                       "--response", "PC_kW", "--out", tmp_path / "ln"], capsys)
    assert rc == 0 and "under --coded, Ln (-0.04..0.04) never reach(es) -1 or +1" in err, err
    assert "never reach" in (tmp_path / "ln" / "report.md").read_text()
    t6.to_csv(tmp_path / "t6.csv", index=False)               # truly coded: no warning
    rc, _, err = _run([tmp_path / "t6.csv", "--coded", "--factor", "Ln", "--factor", "w",
                       "--factor", "v", "--response", "PC_kW", "--out", tmp_path / "t6"], capsys)
    assert rc == 0 and "never reach" not in err
    rc, _, err = _run([csv, "--factor", "time", "--factor", "temp", "--response", "y",
                       "--out", tmp_path / "r"], capsys)
    assert rc == 0 and "time, temp: more than 3 levels and no LOW:HIGH" in err
    pasted = pd.concat([CCD_YIELD, CCD_YIELD.iloc[:2]], ignore_index=True)
    pasted.loc[3, "y"] = None
    pasted.to_csv(csv, index=False)
    rc, _, err = _run([csv, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                       "--out", tmp_path / "d"], capsys)
    assert rc == 0
    assert "ccd.csv: line(s) 15, 16 repeat an earlier line in every factor and response" in err
    assert "column 'y' is empty on line(s) 5: those runs are left out of its fit (14 runs)" in err
    assert "repeat an earlier line" in (tmp_path / "d" / "report.md").read_text()
    # a 2^3 factorial with centre points: the squares are one curvature term
    fact = pd.DataFrame([(a, b, c) for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
                        + [(0, 0, 0)] * 3, columns=["a", "b", "c"])
    fact["y"] = 10 + 2 * fact["a"] - fact["b"] + np.arange(len(fact)) * 0.01
    fact.to_csv(csv, index=False)
    rc, _, err = _run([csv, "--factor", "a", "--factor", "b", "--factor", "c", "--response", "y",
                       "--out", tmp_path / "f"], capsys)
    assert rc == 2 and err.startswith(f"error: {csv}: y: the runs cannot separate")
    assert "B2, C2 aliased with the terms before them" in err


def test_a_two_level_categorical_factor(tmp_path, capsys):
    """A 3^2 factorial run with two tillers (CK, DT): the tiller is coded CK -1, DT +1, enters
    no square (the fit summary's quadratic is not aliased by it), its coefficients are the
    least-squares ones on that coding, the optimum is searched at each tiller and named by its
    label, and the surfaces hold it at the optimum's level."""
    import itertools
    import statsmodels.formula.api as smf
    rows = [(a, b, t) for a, b in itertools.product((-1, 0, 1), repeat=2) for t in ("CK", "DT")]
    d = pd.DataFrame(rows * 2, columns=["a", "b", "tiller"])
    D = np.where(d.tiller == "DT", 1.0, -1.0)
    rng = np.random.default_rng(5)
    d["burial_pct"] = (85 + 2 * d.a - 1.0 * d.b - 1.5 * d.a ** 2 + 3 * D + 0.8 * d.a * D
                       + rng.normal(0, 0.3, len(d)))
    d["depth"], d["speed"] = 200 + 10 * d.a, 1.0 + 0.3 * d.b
    csv = tmp_path / "trial.csv"
    d.drop(columns=["a", "b"]).to_csv(csv, index=False)
    out = tmp_path / "o"
    rc, stdout, err = _run([csv, "--factor", "depth:190:210:mm", "--factor", "speed:0.7:1.3:m/s",
                            "--factor", "tiller:cat", "--response", "burial_pct:maximize:3:75:95",
                            "--no-reduce", "--out", out], capsys)
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    r = s["responses"]["burial_pct"]
    assert "C2" not in r["reduced"]["terms"] and "AC" in r["reduced"]["terms"]
    ols = smf.ols("y ~ A + B + C + A:B + A:C + B:C + I(A**2) + I(B**2)",
                  pd.DataFrame({"A": d.a, "B": d.b, "C": D, "y": d.burial_pct})).fit()
    co = pd.read_csv(out / "coefficients_burial_pct.csv", index_col="term")["coefficient"]
    assert co["C"] == pytest.approx(ols.params["C"], rel=1e-9)
    assert co["AC"] == pytest.approx(ols.params["A:C"], rel=1e-9)
    fs = {o["order"]: o for o in r["fit_summary"]["orders"]}
    assert not fs["Quadratic"]["aliased"] and r["fit_summary"]["suggested"] == "Quadratic"
    opt = s["optimum"]
    assert opt["natural"]["tiller"] == "DT" and opt["coded"]["C"] == 1.0
    sol = pd.read_csv(out / "optimum.csv")
    assert set(sol["tiller"]) == {"CK", "DT"} and sol["tiller"].iloc[0] == "DT"
    assert "optimum: depth" in stdout and "tiller DT" in stdout
    report = (out / "report.md").read_text()
    assert "| C | tiller | CK | DT | categorical |" in report
    assert (out / "surfaces.png").is_file()
    # three levels, or levels the column lacks, are refused; powers of it too
    d.loc[0, "tiller"] = "RT"
    d.drop(columns=["a", "b"]).to_csv(csv, index=False)
    rc, _, err = _run([csv, "--factor", "depth", "--factor", "tiller:cat", "--response",
                       "burial_pct", "--out", tmp_path / "x"], capsys)
    assert rc == 2 and "holds 3 level(s) (CK, DT, RT)" in err and "--block" in err
    rc, _, err = _run([csv, "--factor", "depth", "--factor", "tiller:cat:CK:ZT", "--response",
                       "burial_pct", "--out", tmp_path / "x"], capsys)
    assert rc == 2 and "2 levels given (CK, ZT)" in err


def test_design_experts_run_column_orders_the_residuals_and_diagnostics_are_drawn(tmp_path,
                                                                                  capsys):
    """Design-Expert exports Std and Run: the run order of the residuals (and their plot
    against run) is the Run column, when it numbers the runs 1..n once each; a --out whose
    folder does not exist is refused, not made."""
    runs = CCD_YIELD.assign(Std=range(1, 14), Run=[13, 12, 11, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10])
    csv = tmp_path / "dx.csv"
    runs.to_csv(csv, index=False)
    out = tmp_path / "o"
    rc, _, err = _run([csv, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                       "--out", out], capsys)
    assert rc == 0, err
    res = pd.read_csv(out / "residuals_y.csv")
    assert res["run_order"].tolist() == runs["Run"].tolist()
    assert json.loads((out / "summary.json").read_text())["input"]["run_order_column"] == "Run"
    assert (out / "diagnostics_y.png").is_file()
    runs.assign(Run=1).to_csv(csv, index=False)            # not an order: file order kept
    assert _run([csv, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                 "--out", tmp_path / "p"], capsys)[0] == 0
    assert pd.read_csv(tmp_path / "p" / "residuals_y.csv")["run_order"].tolist() == list(range(1, 14))
    rc, _, err = _run([csv, "--factor", "time", "--response", "y",
                       "--out", tmp_path / "no" / "such" / "dir"], capsys)
    assert rc == 2 and "its folder" in err and not (tmp_path / "no").exists()


def test_a_factorial_with_centre_points_starts_from_its_suggested_order_and_tests_curvature(
        tmp_path, capsys):
    """--model suggested (Design-Expert's default) starts a 2^3 factorial with 4 centre points
    from the 2FI its fit summary suggests, where the quadratic default stops at aliased
    squares; the curvature test is the centre points against the factorial points, as an OLS
    with a centre-point indicator gives it."""
    import statsmodels.formula.api as smf
    pts = [(a, b, c) for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)] + [(0, 0, 0)] * 4
    d = pd.DataFrame(pts, columns=["a", "b", "c"]).astype(float)
    rng = np.random.default_rng(2)
    d["y"] = 10 + 2 * d.a - d.b + 1.0 * d.a * d.b + 0.4 * (d.a == 0) + rng.normal(0, 0.1, len(d))
    csv = tmp_path / "fact.csv"
    d.to_csv(csv, index=False)
    args = [csv, "--factor", "a", "--factor", "b", "--factor", "c", "--response", "y"]
    rc, _, err = _run(args + ["--out", tmp_path / "q"], capsys)
    assert rc == 2 and "B2, C2 aliased" in err
    out = tmp_path / "s"
    rc, _, err = _run(args + ["--model", "suggested", "--no-reduce", "--out", out], capsys)
    assert rc == 0, err
    fsr = json.loads((out / "summary.json").read_text())["responses"]["y"]["fit_summary"]
    assert fsr["started_from"] == {"suggested": "2FI", "model": "2fi"}
    ref = smf.ols("y ~ (a + b + c) ** 2 + I(a == 0)", d).fit()
    cur = ref.t_test("I(a == 0)[T.True] = 0")
    assert fsr["curvature"]["F"] == pytest.approx(float(cur.tvalue) ** 2, rel=1e-9)
    assert fsr["curvature"]["p"] == pytest.approx(float(cur.pvalue), rel=1e-9)
    assert fsr["curvature"]["p"] < 0.05
    assert "misses a curvature" in (out / "report.md").read_text()
    # a central composite has no such test (its squares are estimable)
    csv2 = tmp_path / "ccd.csv"
    CCD_YIELD.to_csv(csv2, index=False)
    assert _run([csv2, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                 "--model", "suggested", "--out", tmp_path / "c"], capsys)[0] == 0
    fsr = json.loads((tmp_path / "c" / "summary.json").read_text())["responses"]["y"]["fit_summary"]
    assert fsr["curvature"] is None and fsr["started_from"]["model"] == "quadratic"


def test_review_cases_fraction_with_centres_categorical_only_and_curvature_by_level(tmp_path,
                                                                                    capsys):
    """A 2^(3-1) fraction with centre points (its 2FI adds nothing, so the curvature row is
    "Quadratic vs Linear") runs and gets its curvature test; a design of one categorical factor
    is scored at each level; centre points at each categorical level give the curvature test
    over the numeric factors."""
    pts = [(a, b, a * b) for a in (-1, 1) for b in (-1, 1)] + [(0, 0, 0)] * 4
    d = pd.DataFrame(pts, columns=["a", "b", "c"]).astype(float)
    d["y"] = 3 + d.a + 0.5 * d.c + 1.0 * (d.a == 0) + np.random.default_rng(4).normal(0, 0.05, 8)
    csv = tmp_path / "frac.csv"
    d.to_csv(csv, index=False)
    out = tmp_path / "f"
    rc, _, err = _run([csv, "--factor", "a", "--factor", "b", "--factor", "c", "--response", "y",
                       "--model", "linear", "--out", out], capsys)
    assert rc == 0, err
    cur = json.loads((out / "summary.json").read_text())["responses"]["y"]["fit_summary"]["curvature"]
    assert cur is not None and cur["p"] < 0.05
    # one categorical factor: CK vs DT, each level scored
    t = pd.DataFrame({"tiller": ["CK"] * 4 + ["DT"] * 4, "burial": [84, 86, 85, 85.5, 92, 93, 91, 92.5]})
    t.to_csv(csv, index=False)
    rc, stdout, err = _run([csv, "--factor", "tiller:cat", "--response", "burial:maximize:3:80:95",
                            "--out", tmp_path / "t"], capsys)
    assert rc == 0, err
    opt = json.loads((tmp_path / "t" / "summary.json").read_text())["optimum"]
    assert opt["natural"]["tiller"] == "DT"
    assert opt["predictions"]["burial"] == pytest.approx(t.burial[4:].mean())
    assert len(pd.read_csv(tmp_path / "t" / "optimum.csv")) == 2
    # a 2^2 + 3 centres at each of two levels, with a bump at the centre
    rows = [(a, b, lev) for lev in ("CK", "DT") for a, b in
            [(-1, -1), (-1, 1), (1, -1), (1, 1), (0, 0), (0, 0), (0, 0)]]
    c = pd.DataFrame(rows, columns=["a", "b", "tiller"])
    c["y"] = (10 + c.a + 2 * (c.tiller == "DT") + 1.5 * ((c.a == 0) & (c.b == 0))
              + np.random.default_rng(6).normal(0, 0.05, len(c)))
    c.to_csv(csv, index=False)
    rc, _, err = _run([csv, "--factor", "a", "--factor", "b", "--factor", "tiller:cat",
                       "--response", "y", "--model", "suggested", "--out", tmp_path / "c"], capsys)
    assert rc == 0, err
    fsr = json.loads((tmp_path / "c" / "summary.json").read_text())["responses"]["y"]["fit_summary"]
    assert fsr["curvature"] is not None and fsr["curvature"]["p"] < 1e-3
