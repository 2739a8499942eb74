"""scripts/field_lsd.py: Table 13's comparison on any field trial, from replicates or summaries."""
import json

import pandas as pd
import pytest

from paddydem import paths

#: Montgomery, Design and Analysis of Experiments: tensile strength of cotton fibre [lb/in2]
COTTON = {"15%": [7, 7, 15, 11, 9], "20%": [12, 17, 12, 18, 18], "25%": [14, 18, 18, 19, 19],
          "30%": [19, 25, 22, 19, 23], "35%": [7, 10, 11, 15, 11]}


@pytest.fixture
def field_lsd(load_script):
    return load_script("field_lsd").main


def test_table_13_summaries_give_the_printed_letters(field_lsd, tmp_path, capsys):
    out = tmp_path / "t13"
    rc = field_lsd([str(paths.PAPER / "table13_field.csv"), "--group", "treatment",
                    "--summary", "burial_mean_pct:burial_sd_pct",
                    "--summary", "depth_mean_mm:depth_sd_mm", "--n", "3", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    t13 = pd.read_csv(paths.PAPER / "table13_field.csv").set_index("treatment")
    for ind, printed in (("burial_mean_pct", "burial_letter"), ("depth_mean_mm", "depth_letter")):
        got = pd.read_csv(out / f"lsd_{ind}.csv").set_index("treatment")["letter"]
        assert got.to_dict() == t13[printed].to_dict(), ind
    pairs = pd.read_csv(out / "pairs_burial_mean_pct.csv")
    assert pairs.loc[0, "lsd"] == pytest.approx(3.39, abs=0.005)
    s = json.loads((out / "summary.json").read_text())
    assert len(s["input"]["sha256"]) == 64 and s["provenance"]["argv"][0] == "scripts/field_lsd.py"


def test_replicates_give_montgomerys_letters_and_ascending_mirrors_them(field_lsd, tmp_path,
                                                                         capsys):
    rows = [{"cotton": k, "strength": v} for k, vs in COTTON.items() for v in vs]
    rows.append({"cotton": "35%", "strength": None})           # a lost plot: left out
    csv = tmp_path / "cotton.csv"
    pd.DataFrame(rows).to_csv(csv, index=False)
    assert field_lsd([str(csv), "--group", "cotton", "--response", "strength",
                      "--out", str(tmp_path / "d")]) == 0
    s = pd.read_csv(tmp_path / "d" / "lsd_strength.csv")
    assert s["letter"].tolist() == ["c", "b", "b", "a", "c"] and s["n"].tolist() == [5] * 5
    assert field_lsd([str(csv), "--group", "cotton", "--response", "strength:ascending",
                      "--out", str(tmp_path / "a")]) == 0
    s = pd.read_csv(tmp_path / "a" / "lsd_strength.csv")
    assert s["letter"].tolist() == ["a", "b", "b", "c", "a"]
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["indicators"]["strength"]["F"] == pytest.approx(14.76, abs=0.01)


@pytest.mark.parametrize("args, message", [
    (["--group", "plot", "--response", "strength"], "no group column 'plot'"),
    (["--group", "cotton", "--response", "mass"], "no column 'mass'"),
    (["--group", "cotton", "--summary", "strength:strength"], "needs --n"),
    (["--group", "cotton"], "nothing to compare"),
    (["--group", "cotton", "--response", "strength", "--alpha", "2"], "--alpha 2.0: must lie in (0, 1)"),
    (["--group", "cotton", "--response", "strength", "--response", "strength"], "given twice"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(field_lsd, tmp_path, capsys, args,
                                                          message):
    csv = tmp_path / "cotton.csv"
    pd.DataFrame([{"cotton": k, "strength": v} for k, vs in COTTON.items() for v in vs]) \
        .to_csv(csv, index=False)
    out = tmp_path / "o"
    assert field_lsd([str(csv), *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


def test_a_cell_that_is_not_a_number_names_its_line(field_lsd, tmp_path, capsys):
    csv = tmp_path / "t.csv"
    csv.write_text("cotton,strength\nA,1\nA,2\nB,x\nB,4\n")
    assert field_lsd([str(csv), "--group", "cotton", "--response", "strength",
                      "--out", str(tmp_path / "o")]) == 2
    assert "t.csv:4: column 'strength' = 'x' is not a number" in capsys.readouterr().err


def test_labels_are_stripped_and_no_scatter_still_separates(field_lsd, tmp_path, capsys):
    csv = tmp_path / "t.csv"
    csv.write_text("treatment,score\nCK ,2\nCK,2\nCK,2\nDT,3\nDT,3\nDT, 3\n")
    assert field_lsd([str(csv), "--group", "treatment", "--response", "score", "--protected",
                      "--out", str(tmp_path / "o")]) == 0
    s = pd.read_csv(tmp_path / "o" / "lsd_score.csv")
    assert s["treatment"].tolist() == ["CK", "DT"] and s["letter"].tolist() == ["b", "a"]
    assert s["n"].tolist() == [3, 3]


def test_columns_with_colons_and_duplicate_headers(field_lsd, tmp_path, capsys):
    """'K: flat (mm)' (a design program's export) is one column, for --response and for both
    halves of --summary; a header naming a column twice ('g' and 'g ') is refused."""
    csv = tmp_path / "k.csv"
    rows = [{"g": k, "K: flat (mm)": v} for k, vs in COTTON.items() for v in vs]
    pd.DataFrame(rows).to_csv(csv, index=False)
    assert field_lsd([str(csv), "--group", "g", "--response", "K: flat (mm):ascending",
                      "--out", str(tmp_path / "a")]) == 0, capsys.readouterr().err
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert s["indicators"]["K: flat (mm)"]["F"] == pytest.approx(14.76, abs=0.01)
    summ = tmp_path / "s.csv"
    summ.write_text("g,K: mean,K: sd\nA,3.22,0.4\nB,2.80,0.3\n")
    assert field_lsd([str(summ), "--group", "g", "--summary", "K: mean:K: sd:ascending",
                      "--n", "3", "--out", str(tmp_path / "b")]) == 0, capsys.readouterr().err
    dup = tmp_path / "dup.csv"
    dup.write_text("g,g ,y\nA,A,1\nA,A,2\nB,B,3\nB,B,4\n")
    assert field_lsd([str(dup), "--group", "g", "--response", "y", "--out", str(tmp_path / "c")]) == 2
    assert "dup.csv:1: column 'g' appears twice in the header" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_summaries_with_their_own_n_read_as_the_replicates_do(field_lsd, tmp_path, capsys):
    """--n COLUMN: each treatment's own replicate count. Montgomery's cotton trial with a lost
    plot (35 %: 4 of 5) summarised to mean, sd and n gives the replicates' F, MSE and letters;
    the same summary at a common --n 5 does not (its pooled MSE weighs 35 % as 5 plots)."""
    raw = {k: (v[:4] if k == "35%" else v) for k, v in COTTON.items()}
    plots = tmp_path / "plots.csv"
    pd.DataFrame([{"cotton": k, "strength": v} for k, vs in raw.items() for v in vs]) \
        .to_csv(plots, index=False)
    summ = tmp_path / "summ.csv"
    pd.DataFrame([{"cotton": k, "mean": pd.Series(v).mean(), "sd": pd.Series(v).std(),
                   "plots": len(v)} for k, v in raw.items()]).to_csv(summ, index=False)
    assert field_lsd([str(plots), "--group", "cotton", "--response", "strength",
                      "--out", str(tmp_path / "r")]) == 0
    assert field_lsd([str(summ), "--group", "cotton", "--summary", "mean:sd", "--n", "plots",
                      "--out", str(tmp_path / "s")]) == 0, capsys.readouterr().err
    assert field_lsd([str(summ), "--group", "cotton", "--summary", "mean:sd", "--n", "5.0",
                      "--out", str(tmp_path / "c")]) == 0
    by = {d: json.loads((tmp_path / d / "summary.json").read_text())["indicators"]
          for d in "rsc"}
    r, s, c = by["r"]["strength"], by["s"]["mean"], by["c"]["mean"]
    assert s["F"] == pytest.approx(r["F"], rel=1e-9) and s["mse"] == pytest.approx(r["mse"], rel=1e-9)
    assert s["df_error"] == r["df_error"] == 19 and c["df_error"] == 20
    assert [t["n"] for t in s["treatments"]] == [5, 5, 5, 5, 4]
    assert [t["letter"] for t in s["treatments"]] == [t["letter"] for t in r["treatments"]]
    assert c["mse"] != pytest.approx(r["mse"], rel=1e-3)


@pytest.mark.parametrize("n, message", [
    ("plots", "summ.csv:3: column 'sd' is not 0: a single plot (n 1) has no sd"),
    ("reps", "--n 'reps': neither a whole number nor a column of"),
    ("1", "--n 1: a summary's sd needs >= 2 replicates"),
])
def test_a_bad_replicate_count_is_one_line(field_lsd, tmp_path, capsys, n, message):
    summ = tmp_path / "summ.csv"
    summ.write_text("cotton,mean,sd,plots\nA,9.8,3.35,5\nB,15.4,3.13,1\nC,17.6,2.07,5\n")
    out = tmp_path / "o"
    assert field_lsd([str(summ), "--group", "cotton", "--summary", "mean:sd", "--n", n,
                      "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


def test_a_single_plot_and_an_unmeasured_treatment_in_a_summary(field_lsd, tmp_path, capsys):
    """--n COLUMN with n 1 and no sd: a single plot, kept (it adds nothing to the error sum of
    squares, as a raw single plot does); a row with no mean is left out and said, where it
    used to vanish without a word with a mean and no sd (helper review, 2026-12-25 c)."""
    summ = tmp_path / "summ.csv"
    summ.write_text("treatment,m,sd,n\nCK,85.41,1.73,3\nDT,92.60,,1\nRT,90.10,2.05,4\nNT,,,\n")
    raw = tmp_path / "raw.csv"     # plots with those means and sds
    import numpy as np
    rows = []
    for name, m, sd, n in (("CK", 85.41, 1.73, 3), ("DT", 92.6, 0.0, 1), ("RT", 90.1, 2.05, 4)):
        z = np.arange(n) - (n - 1) / 2
        z = z / z.std(ddof=1) if n > 1 else z
        rows += [{"treatment": name, "y": m + sd * v} for v in z]
    pd.DataFrame(rows).to_csv(raw, index=False)
    assert field_lsd([str(summ), "--group", "treatment", "--summary", "m:sd", "--n", "n",
                      "--out", str(tmp_path / "s")]) == 0, capsys.readouterr().err
    assert "left out, no mean: NT" in capsys.readouterr().out
    assert field_lsd([str(raw), "--group", "treatment", "--response", "y",
                      "--out", str(tmp_path / "r")]) == 0
    s = json.loads((tmp_path / "s" / "summary.json").read_text())["indicators"]["m"]
    r = json.loads((tmp_path / "r" / "summary.json").read_text())["indicators"]["y"]
    assert s["F"] == pytest.approx(r["F"], rel=1e-9) and s["df_error"] == r["df_error"] == 5
    assert [t["letter"] for t in s["treatments"]] == [t["letter"] for t in r["treatments"]]
    assert s["left_out"] == ["NT"] and s["treatments"][1]["sd"] is None
    assert "Left out (no mean in the table): NT." in (tmp_path / "s" / "report.md").read_text()
    summ.write_text("treatment,m,sd,n\nCK,85.41,,1\nDT,92.60,,1\n")
    assert field_lsd([str(summ), "--group", "treatment", "--summary", "m:sd", "--n", "n",
                      "--out", str(tmp_path / "one")]) == 2
    assert "summ.csv: columns 'm' / 'sd': single plots only" in capsys.readouterr().err
    summ.write_text("treatment,m,sd,n\nCK,85.41,1.73,3\nDT,92.60,,3\n")
    assert field_lsd([str(summ), "--group", "treatment", "--summary", "m:sd", "--n", "n",
                      "--out", str(tmp_path / "e")]) == 2
    assert "summ.csv:3: column 'sd' is empty: a mean of several replicates needs its sd" in \
        capsys.readouterr().err


def test_treatments_of_one_repeated_value_do_not_differ(field_lsd, tmp_path, capsys):
    """92.6 in 3 plots and in 7: the means differ by one ulp (92.6 * 3 / 3), which with no
    scatter was read as F 8.0, p 0.022 and letters b / a (helper review, 2026-12-25 c)."""
    csv = tmp_path / "zv.csv"
    csv.write_text("treatment,burial_pct\n" + "CK,92.6\n" * 3 + "DT,92.6\n" * 7 + "RT,95.0\n" * 3)
    assert field_lsd([str(csv), "--group", "treatment", "--response", "burial_pct",
                      "--out", str(tmp_path / "o")]) == 0
    s = pd.read_csv(tmp_path / "o" / "lsd_burial_pct.csv").set_index("treatment")
    assert s["letter"].to_dict() == {"CK": "b", "DT": "b", "RT": "a"}
    assert (s.loc[["CK", "DT"], "sd"] == 0).all()
    two = tmp_path / "two.csv"
    two.write_text("treatment,burial_pct\n" + "CK,92.6\n" * 3 + "DT,92.6\n" * 7)
    assert field_lsd([str(two), "--group", "treatment", "--response", "burial_pct",
                      "--out", str(tmp_path / "t")]) == 0
    s = json.loads((tmp_path / "t" / "summary.json").read_text())["indicators"]["burial_pct"]
    assert s["F"] is None or s["F"] != s["F"]         # NaN (JSON null)
    assert [t["letter"] for t in s["treatments"]] == ["a", "a"]
