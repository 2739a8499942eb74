"""Where a simulated study and a reference one differ, design point by design point (plain Python).

The first step of a diagnosis: before asking which physics a model left out, locate its mismatch.
Two sets of runs over the same design (ours and a paper's table, or ours and field recordings at
the same settings) are paired by their factor values; each simulated run's discrepancy from the
reference at its point (the log ratio sim / reference, or the difference) is then regressed on
the factors. A mismatch that follows a factor says which process the model gets wrong: e.g. a
power that rises faster with the forward speed than the reference's is a rate effect, not a
level offset.

* :func:`read_runs` — a run table from a CSV file or a study folder.
* :func:`paired` — every simulated run beside the reference mean at its design point;
  :func:`points` averages them per point.
* :func:`locate` — OLS of the discrepancy on the factors over the runs (so the simulation's
  replicates enter as its DEM scatter), with p-values, and Design-Expert's lack-of-fit test of
  that description against the replicates' scatter (pure error).

The reference's own scatter is not modelled: its replicates are averaged into one number per
point (a paper's table gives one value, or near-identical centre runs).

Output of :func:`locate` (a dict):

``table`` (DataFrame, one row per term: ``Intercept``, each factor, and with ``model`` '2fi'
each two-factor interaction 'A:B'):
    ``coef`` the discrepancy's coefficient (log scale [-] per unit of the factor; difference scale:
    the response's unit per unit), ``se``, ``t``, ``p`` (two-sided t test, ``df_resid``),
    ``ci_low``/``ci_high`` (95 %), ``pct`` (log scale only: 100 (exp(coef) - 1), the ratio's change
    per unit of the factor [%]; for the intercept, the ratio's offset at the factors' zero),
    ``significant`` (p < alpha).
``n`` simulated runs paired, ``n_points`` their design points, ``df_resid``, ``R2`` of the
discrepancy model, ``resid_sd`` (its residual sd), ``scale``, ``model``, ``follows`` (terms with
p < alpha, strongest first), ``offset`` (True if the intercept is significant), ``pure_error``
({"sd", "df"}: the replicates' sd about their point's mean on the discrepancy's scale; None
without replicates), ``lack_of_fit`` ({"F", "df", "p"}: the points' means about the model against
the pure error; a small p says the mismatch has structure the model does not describe, e.g. an
interaction; None without replicates or spare points), ``reading`` (list of sentences).

>>> import pandas as pd
>>> ref = pd.DataFrame({"A": [-1, 1, -1, 1, 0], "C": [-1, -1, 1, 1, 0],
...                     "P": [10.0, 20.0, 15.0, 25.0, 17.0]})
>>> sim = ref.assign(P=ref["P"] * [0.9, 0.9, 1.1, 1.1, 1.0])    # 10 % per coded unit of C
>>> out = locate(paired(sim, ref, ["A", "C"], "P"), ["A", "C"])
>>> out["follows"], round(float(out["table"].loc["C", "pct"]), 1)
(['C'], 10.6)
"""
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from paddydem import csvinput

SCALES = ("log", "diff")
MODELS = ("linear", "2fi")


def paired(sim, ref, factors, sim_response, ref_response=None, decimals=6):
    """Pair every simulated run with the reference at its design point.

    ``sim``, ``ref``: one row per run, with the ``factors`` columns (the same coding in both:
    coded levels or SI values) and a response column (``ref_response`` defaults to
    ``sim_response``). Rows whose factor values agree to ``decimals`` places are one design
    point; the reference's replicates are averaged. Returns a DataFrame, one row per simulated
    run at a point the reference has, in factor order: the factors, ``sim`` (the run's value),
    ``ref`` (the reference mean there), ``ref_n`` (its runs), ``ratio`` (sim / ref),
    ``log_ratio``, ``difference`` (sim - ref, in the response's unit). Raises ValueError naming
    what is missing. ``attrs["unpaired_sim_runs"]``: the simulated runs left out, at points the
    reference lacks. :func:`points` averages it per design point.
    """
    ref_response = ref_response or sim_response
    factors = list(factors)
    tabs = []
    for name, d, col in (("sim", sim, sim_response), ("ref", ref, ref_response)):
        missing = [c for c in [*factors, col] if c not in d.columns]
        if missing:
            raise ValueError(f"{name} table: no column(s) {', '.join(missing)} "
                             f"(has {', '.join(map(str, d.columns))})")
        x = pd.DataFrame({f: pd.to_numeric(d[f], errors="coerce").round(decimals) for f in factors})
        x[name] = pd.to_numeric(d[col], errors="coerce")
        tabs.append(x.dropna())
    g = tabs[1].groupby(factors)["ref"]
    ref_mean = pd.DataFrame({"ref": g.mean(), "ref_n": g.size()}).reset_index()
    out = tabs[0].merge(ref_mean, on=factors, how="inner").sort_values(factors, kind="stable")
    if out.empty:
        raise ValueError(f"no design point in both tables (factors {', '.join(factors)}; "
                         "are both coded the same way?)")
    out = out.reset_index(drop=True)
    # runs at points the reference lacks are left out: say how many
    out.attrs["unpaired_sim_runs"] = int(len(tabs[0]) - len(out))
    out["ratio"] = out["sim"] / out["ref"]
    with np.errstate(divide="ignore", invalid="ignore"):
        out["log_ratio"] = np.log(out["ratio"].where(out["ratio"] > 0))
    out["difference"] = out["sim"] - out["ref"]
    return out


def points(pairs, factors):
    """:func:`paired`'s runs averaged per design point: the factors, ``sim`` (mean), ``sim_n``,
    ``ref``, ``ref_n``, ``ratio`` (of the means), ``difference``."""
    g = pairs.groupby(list(factors))
    out = pd.DataFrame({"sim": g["sim"].mean(), "sim_n": g["sim"].size(), "ref": g["ref"].first(),
                        "ref_n": g["ref_n"].first()}).reset_index()
    out["ratio"] = out["sim"] / out["ref"]
    out["difference"] = out["sim"] - out["ref"]
    return out


def read_runs(path, factors, response):
    """DataFrame (the factors and the response as floats, one row per run) of a CSV file or a
    study folder (its ``responses.csv`` joined with ``design_coded.csv`` on ``description``,
    for the coded factors). Read by :mod:`paddydem.csvinput` (one-line errors naming the file,
    line and column); rows without a response (a failed run) are left out and named on stderr."""
    path = Path(path)
    if path.is_dir():
        resp, coded = path / "responses.csv", path / "design_coded.csv"
        df, _ = csvinput.read(resp)
        csvinput.require(df, ["description"], resp)
        if not set(factors) <= set(df.columns) and coded.is_file():
            dc, _ = csvinput.read(coded)
            csvinput.require(dc, ["description"], coded)
            extra = [c for c in dc.columns if c not in df.columns or c == "description"]
            df = df.merge(dc[extra], on="description", how="left")
        where = resp
    else:
        df, _ = csvinput.read(path)
        where = path
    csvinput.require(df, [*factors, response], where)
    out = pd.DataFrame({f: csvinput.numbers(df, f, where) for f in factors}, index=df.index)
    out[response] = csvinput.numbers(df, response, where, allow_empty=True)
    gone = out[response].isna()
    if gone.any():
        print(f"note: {where}: {int(gone.sum())} row(s) without {response} left out (line(s) "
              f"{', '.join(map(str, out.index[gone]))})", file=sys.stderr)
    return out[~gone]


def design_terms(data, factors, model="linear"):
    """Columns of the discrepancy model: each factor ('linear'), and for '2fi' each product of
    two factors too, named 'A:B'.

    >>> d = pd.DataFrame({"A": [1.0, -1.0], "B": [2.0, 3.0]})
    >>> design_terms(d, ["A", "B"], "2fi").to_dict("list")
    {'A': [1.0, -1.0], 'B': [2.0, 3.0], 'A:B': [2.0, -3.0]}
    """
    if model not in MODELS:
        raise ValueError(f"model {model!r}: allowed {', '.join(MODELS)}")
    X = data[list(factors)].astype(float).copy()
    if model == "2fi":
        for i, a in enumerate(factors):
            for b in factors[i + 1:]:
                X[f"{a}:{b}"] = X[a] * X[b]
    return X


def locate(pairs, factors, scale="log", model="linear", alpha=0.05):
    """Regress the runs' discrepancy of :func:`paired` on the factors (see the module's doc
    for every output). ``scale`` 'log' (sim / ref, for positive responses such as power) or
    'diff' (sim - ref, e.g. a burial rate in %); ``model`` 'linear' (the factors) or '2fi' (and
    their two-factor interactions: needs more points)."""
    import statsmodels.api as sm
    from scipy import stats
    if scale not in SCALES:
        raise ValueError(f"scale {scale!r}: allowed {', '.join(SCALES)}")
    factors = list(factors)
    col = "log_ratio" if scale == "log" else "difference"
    if scale == "log" and not ((pairs["sim"] > 0) & (pairs["ref"] > 0)).all():
        raise ValueError("scale 'log' needs positive responses in both tables (use scale 'diff')")
    X = design_terms(pairs, factors, model)
    terms = list(X.columns)
    n, k = len(pairs), len(terms)
    n_points = len(pairs.groupby(factors))
    if n_points < k + 2:
        raise ValueError(f"{n_points} paired design points: at least {k + 2} are needed for the "
                         f"{model} model's {k} term(s), its intercept and a residual")
    fit = sm.OLS(pairs[col].astype(float), sm.add_constant(X, has_constant="add")).fit()
    ci = fit.conf_int(0.05)
    table = pd.DataFrame({"coef": fit.params, "se": fit.bse, "t": fit.tvalues, "p": fit.pvalues,
                          "ci_low": ci[0], "ci_high": ci[1]})
    table.index = ["Intercept", *terms]
    if scale == "log":
        table["pct"] = 100.0 * np.expm1(table["coef"])
    table["significant"] = table["p"] < alpha
    df_resid = int(fit.df_resid)
    resid_ms = float(fit.ssr / df_resid) if df_resid else float("nan")
    # lack of fit: the residual split into the replicates' scatter about their point's mean
    # (pure error, the DEM scatter) and the points' means about the model
    y = pairs[col].astype(float)
    groups = y.groupby([pairs[f] for f in factors])
    ss_pe = float(((y - groups.transform("mean")) ** 2).sum())
    df_pe = int(len(y) - groups.ngroups)
    pure = lof = None
    if df_pe > 0:
        pure = {"sd": float(np.sqrt(ss_pe / df_pe)), "df": df_pe}
        df_lof = groups.ngroups - (k + 1)
        if df_lof > 0 and ss_pe > 0:
            F = ((fit.ssr - ss_pe) / df_lof) / (ss_pe / df_pe)
            lof = {"F": float(F), "df": df_lof, "p": float(stats.f.sf(F, df_lof, df_pe))}
    sig = table.loc[terms][table.loc[terms, "significant"]]
    follows = sig.reindex(sig["t"].abs().sort_values(ascending=False).index).index.tolist()
    out = {"table": table, "n": n, "n_points": int(groups.ngroups), "df_resid": df_resid,
           "R2": float(fit.rsquared), "resid_sd": float(np.sqrt(resid_ms)), "scale": scale,
           "model": model, "follows": follows, "offset": bool(table.loc["Intercept", "significant"]),
           "pure_error": pure, "lack_of_fit": lof}
    out["reading"] = _reading(out, alpha)
    return out


def _reading(out, alpha):
    t, log = out["table"], out["scale"] == "log"

    def size(term):
        r = t.loc[term]
        if log:
            return f"{r['pct']:+.1f} % (95 % CI {100 * np.expm1(r['ci_low']):+.1f} .. " \
                   f"{100 * np.expm1(r['ci_high']):+.1f} %)"
        return f"{r['coef']:+.4g} (95 % CI {r['ci_low']:+.4g} .. {r['ci_high']:+.4g})"
    what = "sim / reference" if log else "sim - reference"
    lines = []
    if out["follows"]:
        for f in out["follows"]:
            lines.append(f"The mismatch follows {f}: {what} changes by {size(f)} per unit of {f} "
                         f"(p {t.loc[f, 'p']:.3g}).")
    else:
        lines.append(f"The mismatch follows no factor at p < {alpha} ({out['n']} runs at "
                     f"{out['n_points']} points).")
    lines.append(f"At the factors' zero {what} differs from {'1' if log else '0'} by "
                 f"{size('Intercept')}" + (f" (p {t.loc['Intercept', 'p']:.3g})." if out["offset"]
                                           else f", not significant at p < {alpha}."))
    lof = out["lack_of_fit"]
    if lof is not None:
        test = (f"(replicate sd {out['pure_error']['sd']:.3g}, residual sd "
                f"{out['resid_sd']:.3g}; lack of fit F {lof['F']:.2f}, p {lof['p']:.3g})")
        if lof["p"] < alpha:
            lines.append(f"The points lie off the {out['model']} model by more than the "
                         f"simulation's replicate scatter {test}: the mismatch has structure it "
                         "does not describe" + (" (try model '2fi')." if out["model"] == "linear"
                                                else " (curvature, a higher interaction)."))
        else:
            lines.append(f"The points lie within the simulation's replicate scatter of the "
                         f"{out['model']} model {test}.")
    elif out["pure_error"] is None:
        lines.append("No replicates: the residual cannot be set against the DEM scatter.")
    return lines


def markdown(out, pairs, factors, response="", with_points=True):
    """Markdown lines: the paired points (means of :func:`paired`'s runs; left out if not
    ``with_points``) and the discrepancy model of :func:`locate`."""
    log = out["scale"] == "log"
    L = []
    if with_points:
        L += ["| " + " | ".join(factors) + f" | sim {response} | n | reference | "
              + ("sim / ref |" if log else "sim - ref |"), "|" + "---|" * (len(factors) + 4)]
        for _, r in points(pairs, factors).iterrows():
            L.append("| " + " | ".join(f"{r[f]:g}" for f in factors)
                     + f" | {r['sim']:.4g} | {int(r['sim_n'])} | {r['ref']:.4g} | "
                     + (f"{r['ratio']:.3f} |" if log else f"{r['difference']:+.4g} |"))
        L.append("")
    L += ["| term | coef | se | p | " + ("per unit [%] |" if log else "95 % CI |"),
          "|---|---|---|---|---|"]
    for term, r in out["table"].iterrows():
        L.append(f"| {term} | {r['coef']:+.4g} | {r['se']:.3g} | {r['p']:.3g} | "
                 + (f"{r['pct']:+.1f} |" if log else f"{r['ci_low']:+.4g} .. {r['ci_high']:+.4g} |"))
    return L + [""] + out["reading"] + [""]
