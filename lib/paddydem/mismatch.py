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
* :func:`gain_offset` — the other reading of the same pairs: the simulated runs regressed on
  the reference, sim = offset + gain x ref. A gain other than 1 is a model whose response
  changes more (or less) than the reference's between the design points, on average over the
  design (the factor terms say which factors carry it); the level is sim - ref at the
  reference's mean. If the line leaves no lack of fit, the replicates' scatter resolves nothing
  beyond a gain and an offset, and a gain with an offset of the other sign reads as a part that
  does not change over the design, which one of the two has and the other lacks.

The reference's own scatter is not modelled: its replicates are averaged into one number per
point (a paper's table gives one value, or near-identical centre runs).

Factors are coded inside :func:`locate`: centred on their mid-range among the paired runs and
divided by their half-range (a Box-Behnken coded -1 / 0 / +1 is unchanged; natural units such as
mm or r/min become the same), so the offset is the design centre's and every coefficient is per
half-range of its factor (``coding`` gives both).

Output of :func:`locate` (a dict):

``table`` (DataFrame, one row per term: ``Intercept``, each factor, and with ``model`` '2fi'
each two-factor interaction 'A:B'):
    ``coef`` the discrepancy's coefficient per half-range of the factor (log scale [-];
    difference scale: the response's unit), ``se``, ``t``, ``p`` (two-sided t test,
    ``df_resid``; NaN for an exact fit), ``ci_low``/``ci_high`` (the 1 - alpha interval),
    ``pct`` (log scale only: 100 (exp(coef) - 1), the ratio's change per half-range [%]; for the
    intercept, the ratio's offset at the design centre), ``significant`` (p < alpha).
``coding`` ({factor: (mid, half-range)} in the factor's own units), ``n`` simulated runs paired,
``n_points`` their design points, ``df_resid``, ``R2`` of the discrepancy model, ``resid_sd``
(its residual sd), ``scale``, ``model``, ``exact`` (True: the model describes every run to
round-off, no scatter to test against; a term is then significant if it is not zero),
``follows`` (significant terms, most significant first), ``offset`` (True if the intercept is
significant), ``pure_error`` ({"sd", "df", "identical"}: the simulated replicates' sd about their
point's mean on the discrepancy's scale; ``identical`` True if they do not scatter at all, e.g.
one packing seed; None without replicates), ``ref_scatter`` ({"sd", "df"}: the reference's own
replicates' sd on the same scale, which the tests leave out: the reference is taken as exact;
None if it has no replicates), ``lack_of_fit`` ({"F", "df", "p"}: the points' means about the
model against the pure error; a small p says the mismatch has structure the model does not
describe, e.g. an interaction; None without replicates or spare points), ``reading`` (list of
sentences).

>>> import pandas as pd
>>> ref = pd.DataFrame({"A": [-1, 1, -1, 1, 0], "C": [-1, -1, 1, 1, 0],
...                     "P": [10.0, 20.0, 15.0, 25.0, 17.0]})
>>> sim = ref.assign(P=ref["P"] * [0.9, 0.9, 1.1, 1.1, 1.0])    # ~10 % per coded unit of C
>>> out = locate(paired(sim, ref, ["A", "C"], "P"), ["A", "C"])
>>> out["follows"], round(float(out["table"].loc["C", "pct"]), 1)
(['C'], 10.6)
"""
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from paddydem import csvinput, rsm

SCALES = ("log", "diff")
MODELS = ("linear", "2fi")
#: column names :func:`paired` writes: a factor may not have one
RESERVED = ("sim", "sim_n", "ref", "ref_n", "ref_sd", "ref_log_sd", "ratio", "log_ratio",
            "difference", "Intercept")


def check_factors(factors):
    """The factor names as a list; a name :func:`paired` writes itself (:data:`RESERVED`), one
    with ':' (the interaction terms' separator) or one given twice is an error."""
    factors = [str(f) for f in factors]
    for i, f in enumerate(factors):
        if f in RESERVED or ":" in f or not f:
            raise ValueError(f"factor name {f!r}: not allowed (reserved: {', '.join(RESERVED)}; "
                             "no ':'); rename the column")
        if f in factors[:i]:
            raise ValueError(f"factor {f!r} given twice")
    return factors


def paired(sim, ref, factors, sim_response, ref_response=None, decimals=6):
    """Pair every simulated run with the reference at its design point.

    ``sim``, ``ref``: one row per run, with the ``factors`` columns (the same coding in both:
    coded levels or SI values) and a response column (``ref_response`` defaults to
    ``sim_response``). Rows whose factor values agree to ``decimals`` places are one design
    point; the reference's replicates are averaged. Returns a DataFrame, one row per simulated
    run at a point the reference has, in factor order: the factors, ``sim`` (the run's value),
    ``ref`` (the reference mean there), ``ref_n`` (its runs), ``ref_sd`` / ``ref_log_sd`` (their
    sd and the sd of their log; NaN for one run), ``ratio`` (sim / ref),
    ``log_ratio``, ``difference`` (sim - ref, in the response's unit). Raises ValueError naming
    what is missing. ``attrs["unpaired_sim_runs"]``: the simulated runs left out, at points the
    reference lacks; ``attrs["unpaired_ref_points"]``: the reference's points no run has.
    :func:`points` averages it per design point.
    """
    ref_response = ref_response or sim_response
    factors = check_factors(factors)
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
    with np.errstate(divide="ignore", invalid="ignore"):
        ref_log = np.log(tabs[1]["ref"].where(tabs[1]["ref"] > 0))
    ref_mean = pd.DataFrame({"ref": g.mean(), "ref_n": g.size(), "ref_sd": g.std(),
                             "ref_log_sd": ref_log.groupby([tabs[1][f] for f in factors]).std()
                             }).reset_index()
    out = tabs[0].merge(ref_mean, on=factors, how="inner").sort_values(factors, kind="stable")
    if out.empty:
        raise ValueError(f"no design point in both tables (factors {', '.join(factors)}; "
                         "are both coded the same way?)")
    out = out.reset_index(drop=True)
    # runs at points the reference lacks are left out, and reference points no run has: say so
    out.attrs["unpaired_sim_runs"] = int(len(tabs[0]) - len(out))
    out.attrs["unpaired_ref_points"] = int(len(ref_mean) - len(out.groupby(factors)))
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


def read_runs(path, factors, response, positive=False):
    """DataFrame (the factors and the response as floats, one row per run, indexed by its line
    in the file) of a CSV file or a study folder (its ``responses.csv``, joined with
    ``design_coded.csv`` on ``description`` for the coded factors). Read by
    :mod:`paddydem.csvinput` (one-line errors naming the file, line and column). Left out, and
    named on stderr: rows whose ``status`` column (a study's) is not 'ok' (any case), and rows
    without a response. ``positive``: a response <= 0 is an error naming its line (the log
    scale; a 0 written for a missing value would otherwise be averaged into a point).
    ``attrs["others"]``: the file's other numeric columns (:func:`hidden_factors`)."""
    path = Path(path)
    if path.is_dir():
        resp, coded = path / "responses.csv", path / "design_coded.csv"
        df, _ = csvinput.read(resp)
        csvinput.require(df, ["description"], resp)
        csvinput.unique(df, "description", resp, "run")   # a run collected twice is no replicate
        if not set(factors) <= set(df.columns) and coded.is_file():
            dc, _ = csvinput.read(coded)
            csvinput.require(dc, ["description"], coded)
            csvinput.unique(dc, "description", coded, "run")
            extra = [c for c in dc.columns if c not in df.columns or c == "description"]
            lines = df.index
            df = df.merge(dc[extra], on="description", how="left", indicator=True)
            df.index = lines                           # keep responses.csv's line numbers
            lost = df[df.pop("_merge") == "left_only"]
            if len(lost):
                raise ValueError(f"{resp}:{lost.index[0]}: run {lost['description'].iloc[0]!r} "
                                 f"is not in {coded.name}")
        where = resp
    else:
        df, _ = csvinput.read(path)
        where = path
    csvinput.require(df, [*factors, response], where)
    if response in factors:
        raise ValueError(f"{where}: column '{response}' is given as a factor and as the response")
    if "status" in df.columns:
        bad = df["status"].astype(str).str.strip().str.lower() != "ok"
        if bad.any():
            print(f"note: {where}: {int(bad.sum())} run(s) whose status is not 'ok' left out "
                  f"(line(s) {', '.join(map(str, df.index[bad]))})", file=sys.stderr)
            df = df[~bad]
    out = pd.DataFrame({f: csvinput.numbers(df, f, where) for f in factors}, index=df.index)
    out[response] = csvinput.numbers(df, response, where, allow_empty=True)
    gone = out[response].isna()
    if gone.any():
        print(f"note: {where}: {int(gone.sum())} row(s) without {response} left out (line(s) "
              f"{', '.join(map(str, out.index[gone]))})", file=sys.stderr)
    out = out[~gone]
    if positive and (out[response] <= 0).any():
        line = int(out.index[np.flatnonzero((out[response] <= 0).to_numpy())[0]])
        raise ValueError(f"{where}:{line}: column '{response}' = {out[response][line]:g}: the log "
                         "scale needs a positive response (a missing value: leave the cell "
                         "empty; else --scale diff)")
    others = df.loc[out.index, [c for c in df.columns if c not in (*factors, response)]]
    out.attrs["others"] = others.apply(pd.to_numeric, errors="coerce").dropna(axis=1, how="all")
    return out


#: columns that tell replicates apart, never a design factor (:func:`hidden_factors`; a
#: study's ``p.`` prefix and any case allowed)
REPLICATE_COLUMNS = ("seed", "run", "run_order", "std", "std_order", "order", "rep",
                     "replicate", "repeat", "block", "plot", "id", "description")


def hidden_factors(sim, ref, factors, decimals=6, max_levels=5):
    """Columns that look like a factor left out of ``factors``: numeric in both tables
    (``attrs["others"]`` of :func:`read_runs`), with at most ``max_levels`` values in each (a
    design factor, not a run order), varying among the reference rows of one design point,
    which :func:`paired` would average as replicates. A study's results (``r.*``) and the
    columns that tell replicates apart (:data:`REPLICATE_COLUMNS`: a seed, a run number) are
    no factors. Returns {column: number of such points}.

    >>> sim = pd.DataFrame({"A": [-1.0, 1.0]}); ref = pd.DataFrame({"A": [-1.0, -1.0, 1.0]})
    >>> sim.attrs["others"] = pd.DataFrame({"C": [-1.0, 1.0]})
    >>> ref.attrs["others"] = pd.DataFrame({"C": [-1.0, 1.0, 1.0]}, index=ref.index)
    >>> hidden_factors(sim, ref, ["A"])
    {'C': 1}
    """
    so, ro = sim.attrs.get("others"), ref.attrs.get("others")
    if so is None or ro is None:
        return {}
    out = {}
    keys = [ref[f].round(decimals) for f in factors]
    for c in [c for c in ro.columns if c in so.columns]:
        base = str(c).lower().removeprefix("p.").strip()
        if (str(c).startswith("r.") or base in REPLICATE_COLUMNS
                or max(so[c].nunique(), ro[c].nunique()) > max_levels):
            continue
        spread = ro[c].groupby(keys).nunique()
        if (spread > 1).any():
            out[c] = int((spread > 1).sum())
    return out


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
    """Regress the runs' discrepancy of :func:`paired` on the factors, coded on their mid-range
    and half-range (see the module's doc for every output). ``scale`` 'log' (sim / ref, for
    positive responses such as power) or 'diff' (sim - ref, e.g. a burial rate in %);
    ``model`` 'linear' (the factors) or '2fi' (and their two-factor interactions: needs more
    points). A factor that does not vary, or terms the runs cannot tell apart (collinear,
    aliased), are an error naming them."""
    import statsmodels.api as sm
    if scale not in SCALES:
        raise ValueError(f"scale {scale!r}: allowed {', '.join(SCALES)}")
    if not 0 < alpha < 1:
        raise ValueError(f"alpha {alpha}: must be in (0, 1)")
    factors = check_factors(factors)
    col = "log_ratio" if scale == "log" else "difference"
    if scale == "log" and not ((pairs["sim"] > 0) & (pairs["ref"] > 0)).all():
        raise ValueError("scale 'log' needs positive responses in both tables (use scale 'diff')")
    coding = {}
    for f in factors:
        lo, hi = float(pairs[f].min()), float(pairs[f].max())
        if hi == lo:
            raise ValueError(f"factor {f} does not vary among the paired runs ({lo:g} in all): "
                             "leave it out")
        coding[f] = (0.5 * (lo + hi), 0.5 * (hi - lo))
    coded = pd.DataFrame({f: (pairs[f] - coding[f][0]) / coding[f][1] for f in factors})
    X = sm.add_constant(design_terms(coded, factors, model), has_constant="add")
    terms = list(X.columns[1:])
    n, k = len(pairs), len(terms)
    y = pairs[col].astype(float)
    # pure error (the replicates' scatter about their point's mean, the DEM scatter): rsm's,
    # which the Design-Expert ANOVA and fit summary use
    ss_pe, df_pe = rsm._pure_error(pairs[factors], y.to_numpy())
    n_points = n - df_pe
    if n_points < k + 2:
        raise ValueError(f"{n_points} paired design points: at least {k + 2} are needed for the "
                         f"{model} model's {k} term(s), its intercept and a residual")
    _check_rank(X)
    with np.errstate(over="ignore", invalid="ignore"):
        fit = sm.OLS(y, X).fit()
    _check_finite(fit, _size(pairs["sim"], pairs["ref"]))
    # an exact fit (a constant factor between two tables, a deterministic rerun): no scatter,
    # so no test; what is not zero is then the mismatch
    # round-off relative to the responses (a log ratio is relative already): a fit of tiny
    # SI values (m3) with real scatter is no exact fit, and huge ones do not overflow
    scale_y = 1.0 if scale == "log" else _size(pairs["sim"], pairs["ref"])
    exact = _round_off(fit.ssr, n, scale_y)
    ci = fit.conf_int(alpha)
    table = pd.DataFrame({"coef": fit.params, "se": fit.bse, "t": fit.tvalues, "p": fit.pvalues,
                          "ci_low": ci[0], "ci_high": ci[1]})
    table.index = ["Intercept", *terms]
    if exact:
        table[["se", "t", "p"]] = np.nan
        table["ci_low"] = table["ci_high"] = table["coef"]
        table["significant"] = table["coef"].abs() > 1e-9 * scale_y
    else:
        table["significant"] = table["p"] < alpha
    if scale == "log":
        table["pct"] = 100.0 * np.expm1(table["coef"])
    df_resid = int(fit.df_resid)
    resid_ms = float(fit.ssr / df_resid) if df_resid else float("nan")
    # lack of fit: the residual split into pure error and the points' means about the model
    pure, lof = _lack_of_fit(fit.ssr, ss_pe, df_pe, n_points - (k + 1), scale_y, exact)
    sig = table.loc[terms][table.loc[terms, "significant"]]
    order = (sig["coef"].abs() if exact else sig["t"].abs()).sort_values(ascending=False)
    out = {"table": table, "coding": coding, "n": n, "n_points": int(n_points),
           "df_resid": df_resid, "R2": float(fit.rsquared) if not exact else 1.0,
           "resid_sd": float(np.sqrt(resid_ms)), "scale": scale, "model": model, "exact": exact,
           "follows": order.index.tolist(), "offset": bool(table.loc["Intercept", "significant"]),
           "pure_error": pure, "ref_scatter": _ref_scatter(pairs, scale, factors),
           "lack_of_fit": lof, "alpha": alpha}
    out["reading"] = _reading(out)
    return out


def _check_rank(X):
    """Raise naming the terms the runs cannot tell apart (a column in the span of the others)."""
    A = X.to_numpy(float)
    if np.linalg.matrix_rank(A) == A.shape[1]:
        return
    bad = []
    for j in range(1, A.shape[1]):
        others = np.delete(A, j, axis=1)
        if np.linalg.matrix_rank(others) == np.linalg.matrix_rank(A):
            bad.append(X.columns[j])
    raise ValueError("terms " + ", ".join(bad) + " cannot be told apart in these runs (collinear "
                     "or aliased): leave a factor out, or use model 'linear'")


def _ref_scatter(pairs, scale, factors):
    """The reference's pooled replicate sd on the discrepancy's scale (one value per point)."""
    pts = pairs.drop_duplicates(factors)
    sd = pts["ref_log_sd" if scale == "log" else "ref_sd"]
    n = pts["ref_n"]
    ok = (n >= 2) & sd.notna()
    df = int((n[ok] - 1).sum())
    if not df:
        return None
    return {"sd": float(np.sqrt(((n[ok] - 1) * sd[ok] ** 2).sum() / df)), "df": df}


#: both readings' sentence for replicates that do not scatter at all
IDENTICAL_REPLICATES = ("The simulated replicates are identical (one packing seed?): no DEM "
                        "scatter to test against, and the p-values count them as independent "
                        "runs, which they are not.")


def _lof_test(pure, lof, resid_sd):
    """'(replicate sd .., residual sd ..; lack of fit F .., p ..)'."""
    return (f"(replicate sd {pure['sd']:.3g}, residual sd {resid_sd:.3g}; lack of fit "
            f"F {lof['F']:.2f}, p {lof['p']:.3g})")


def _reading(out):
    t, log, alpha = out["table"], out["scale"] == "log", out["alpha"]
    level = f"{100 * (1 - alpha):g} %"

    def size(term):
        r = t.loc[term]
        if log:
            est = f"{r['pct']:+.1f} %"
            ci = f"{100 * np.expm1(r['ci_low']):+.1f} .. {100 * np.expm1(r['ci_high']):+.1f} %"
        else:
            est, ci = f"{r['coef']:+.4g}", f"{r['ci_low']:+.4g} .. {r['ci_high']:+.4g}"
        return est if out["exact"] else f"{est} ({level} CI {ci})"

    def half(f):
        mid, h = out["coding"][f]
        return f"half-range of {f} ({f} {mid:g} -> {mid + h:g})"

    def p(term):
        return "" if out["exact"] else f" (p {t.loc[term, 'p']:.3g})"
    what = "sim / reference" if log else "sim - reference"
    lines = []
    if out["exact"]:
        lines.append("Exact: the model describes every run to round-off (no scatter to test "
                     "against, so no p-values); the terms that are not zero:")
    for f in out["follows"]:
        if ":" in f:
            a, b = f.split(":")
            lines.append(f"The mismatch follows {f}: the effect of {a} on {what} changes by "
                         f"{size(f)} per {half(b)}, and that of {b} as much per half-range of "
                         f"{a}{p(f)}.")
        else:
            lines.append(f"The mismatch follows {f}: {what} changes by {size(f)} per "
                         f"{half(f)}{p(f)}" + (", at the other factors' centre." if
                                                 out["model"] == "2fi" else "."))
    if not out["follows"]:
        lines.append(f"The mismatch follows no factor" + ("" if out["exact"] else
                     f" at p < {alpha:g}") + f" ({out['n']} runs at {out['n_points']} points).")
    lines.append(f"At the design centre {what} differs from {'1' if log else '0'} by "
                 f"{size('Intercept')}" + (p("Intercept") + "." if out["offset"]
                                           else f", not significant at p < {alpha:g}."))
    lof, pure = out["lack_of_fit"], out["pure_error"]
    if pure is not None and pure["identical"]:
        lines.append(IDENTICAL_REPLICATES)
    elif lof is not None:
        test = _lof_test(pure, lof, out["resid_sd"])
        if lof["p"] < alpha:
            lines.append(f"The points lie off the {out['model']} model by more than the "
                         f"simulation's replicate scatter {test}: the mismatch has structure it "
                         "does not describe" + (" (try model '2fi')." if out["model"] == "linear"
                                                else " (curvature, a higher interaction)."))
        else:
            lines.append(f"The points lie within the simulation's replicate scatter of the "
                         f"{out['model']} model {test}.")
    elif pure is None and not out["exact"]:
        lines.append("No replicates: the residual cannot be set against the DEM scatter.")
    rs = out["ref_scatter"]
    if rs is not None and not out["exact"]:
        lines.append(f"The reference's own replicates scatter by sd {rs['sd']:.3g} ({rs['df']} "
                     "df); the tests take the reference as exact, so part of a lack of fit may "
                     "be the reference's.")
    return lines


def gain_offset(pairs, factors, alpha=0.05):
    """OLS of the simulated runs on the reference at their points: sim = offset + gain x ref
    (the reference taken as exact, as in :func:`locate`; every run enters, so the simulation's
    replicates are its scatter). Returns a dict:

    ``gain`` [-] and ``offset`` [the response's unit; sim at ref = 0, an extrapolation], each
    with ``*_se`` and ``*_ci`` (the 1 - alpha interval); ``p_gain`` (two-sided t test of
    gain = 1: the model's response varies as much as the reference's), ``p_offset`` (of
    offset = 0); ``level`` (sim - ref on the line at the reference's mean ``ref_mean``, the
    level shift where the data are) with ``level_se``, ``level_ci``, ``p_level``; ``inverse``
    (b, a): the same line solved for the reference, ref = a + b x sim (not the regression of the
    reference on the simulation); ``ref_range`` (the reference's lowest and highest point);
    ``n``, ``n_points``, ``df_resid``, ``R2``, ``resid_sd``; ``exact`` (the line meets every run
    to round-off, relative to the responses' size: no test); ``pure_error``, ``ref_scatter``
    and ``lack_of_fit`` as in :func:`locate` (the points' means about the line against the
    replicates' scatter; None without replicates or spare points); ``alpha``; ``reading``
    (sentences). With a lack of fit the intervals count the points' departures from the line as
    run scatter (Design-Expert's convention): read them as rough.

    A reference that does not vary over the paired points, or fewer than 3 points, is an error.

    >>> ref = pd.DataFrame({"A": [-1, 0, 1, 0], "P": [10.0, 15.0, 20.0, 15.0]})
    >>> sim = pd.DataFrame({"A": [-1, 0, 1, 0, 0], "P": [8.0, 15.0, 23.0, 16.0, 15.5]})
    >>> g = gain_offset(paired(sim, ref, ["A"], "P"), ["A"])
    >>> round(g["gain"], 3), round(g["offset"], 3), g["p_gain"] < 0.05, g["lack_of_fit"]["p"]
    (1.5, -7.0, True, 1.0)
    >>> round(g["level"], 3)             # sim - ref at the reference's mean (15)
    0.5
    """
    import statsmodels.api as sm
    from scipy import stats
    if not 0 < alpha < 1:
        raise ValueError(f"alpha {alpha}: must be in (0, 1)")
    factors = check_factors(factors)
    ref, sim = pairs["ref"].astype(float), pairs["sim"].astype(float)
    size = _size(sim, ref)
    ss_pe, df_pe = rsm._pure_error(pairs[factors], sim.to_numpy())
    n = len(pairs)
    n_points = n - df_pe
    if n_points < 3:
        raise ValueError(f"{n_points} paired design points: a line through the reference needs "
                         "at least 3")
    lo, hi = float(ref.min()), float(ref.max())
    if hi - lo <= 1e-12 * max(abs(lo), abs(hi)):
        raise ValueError(f"the reference is {lo:g} at every paired point: no gain to read")
    r_mean = float(pairs.drop_duplicates(factors)["ref"].mean())
    with np.errstate(over="ignore", invalid="ignore"):
        fit = sm.OLS(sim, sm.add_constant(ref.to_numpy(), has_constant="add")).fit()
    _check_finite(fit, size)
    offset, gain = (float(v) for v in fit.params)
    exact = _round_off(fit.ssr, n, size)
    df_resid = int(fit.df_resid)
    level = offset + (gain - 1.0) * r_mean
    if exact:
        offset = 0.0 if abs(offset) <= 1e-9 * size else offset
        level = 0.0 if abs(level) <= 1e-9 * size else level
        se_o = se_g = se_l = 0.0
        p_gain = p_offset = p_level = float("nan")
        ci_o, ci_g, ci_l = (offset, offset), (gain, gain), (level, level)
    else:
        se_o, se_g = (float(v) for v in fit.bse)
        cov = fit.cov_params().to_numpy()
        at_mean = np.array([1.0, r_mean])
        with np.errstate(over="ignore", invalid="ignore"):
            se_l = float(np.sqrt(at_mean @ cov @ at_mean))
        tq = stats.t.ppf(1 - alpha / 2, df_resid)
        ci_o, ci_g = (offset - tq * se_o, offset + tq * se_o), (gain - tq * se_g, gain + tq * se_g)
        ci_l = (level - tq * se_l, level + tq * se_l)

        def two_sided(t):
            return float(2 * stats.t.sf(abs(t), df_resid))
        p_gain = two_sided((gain - 1.0) / se_g)
        p_offset = two_sided(offset / se_o) if se_o > 0 else float("nan")
        p_level = two_sided(level / se_l) if se_l > 0 else float("nan")
    pure, lof = _lack_of_fit(fit.ssr, ss_pe, df_pe, n_points - 2, size, exact)
    out = {"gain": gain, "gain_se": se_g, "gain_ci": ci_g, "p_gain": p_gain,
           "offset": offset, "offset_se": se_o, "offset_ci": ci_o, "p_offset": p_offset,
           "level": level, "level_se": se_l, "level_ci": ci_l, "p_level": p_level,
           "ref_mean": r_mean,
           "inverse": (1.0 / gain, -offset / gain) if gain != 0 else (float("nan"), float("nan")),
           "ref_range": (lo, hi), "n": n, "n_points": int(n_points), "df_resid": df_resid,
           "R2": float(fit.rsquared), "resid_sd": float(np.sqrt(fit.ssr / df_resid)) if df_resid
           else float("nan"), "exact": exact, "pure_error": pure,
           "ref_scatter": _ref_scatter(pairs, "diff", factors), "lack_of_fit": lof,
           "alpha": alpha}
    out["reading"] = _gain_reading(out)
    return out


def _lack_of_fit(ss_resid, ss_pe, df_pe, df_lof, size, exact):
    """(pure, lof) of both fits: the replicates' pure error {"sd", "df", "identical"} (None
    without replicates) and Design-Expert's lack-of-fit test {"F", "df", "p"} of the points'
    means about the model against it (None without spare points, with identical replicates or
    an exact fit)."""
    from scipy import stats
    if df_pe <= 0:
        return None, None
    identical = _round_off(ss_pe, df_pe, size)
    pure = {"sd": float(np.sqrt(ss_pe / df_pe)), "df": df_pe, "identical": bool(identical)}
    if df_lof <= 0 or identical or exact:
        return pure, None
    F = ((ss_resid - ss_pe) / df_lof) / (ss_pe / df_pe)
    return pure, {"F": float(F), "df": df_lof, "p": float(stats.f.sf(F, df_lof, df_pe))}


def _check_finite(fit, size):
    """Raise if the fit's sums of squares overflowed (responses near 1e154 and beyond)."""
    if not (np.isfinite(fit.ssr) and np.all(np.isfinite(fit.bse))):
        raise ValueError(f"the responses (up to {size:.3g}) overflow the fit's sums of squares: "
                         "give them in a larger unit")


def _size(*columns):
    """The responses' size [their unit]: the largest magnitude (round-off is relative to it)."""
    return max(float(np.nanmax(np.abs(np.asarray(c, float)))) for c in columns) or 1.0


def _round_off(ss, n, size):
    """True if a sum of ``n`` squares is round-off of numbers of this ``size``: rms <= 1e-10 x
    size (compared as roots, so nothing overflows or underflows)."""
    return bool(np.sqrt(ss / max(n, 1)) <= 1e-10 * size)


def _line(a, b, x):
    """'a + b x X' with one sign between the terms."""
    return f"{a:+.4g} {'-' if b < 0 else '+'} {abs(b):.4g} x {x}"


def _gain_reading(g):
    alpha = g["alpha"]
    level = f"{100 * (1 - alpha):g} %"
    lo, hi = g["ref_range"]
    line = f"sim = {_line(g['offset'], g['gain'], 'ref')} over the reference's {lo:.4g} .. {hi:.4g}"
    if g["exact"]:
        return [line + ": exact (every run on the line; no scatter to test against)."]
    gl, gh = g["gain_ci"]
    L = [line + f" (gain {level} CI {gl:.4g} .. {gh:.4g}; R2 {g['R2']:.3f})."]
    lof, pure = g["lack_of_fit"], g["pure_error"]
    off_line = lof is not None and lof["p"] < alpha
    if gl <= 0:
        L.append("The simulation does not follow the reference across these points (the gain's "
                 "interval reaches 0 or below): no gain to read; see the factor terms.")
    elif g["p_gain"] < alpha:
        L.append(f"The gain differs from 1 (p {g['p_gain']:.3g}): between the design points the "
                 f"simulation's response changes {g['gain']:.3g} x as much as the reference's, on "
                 "average over the design (the factor terms say which factors carry it).")
        if lof is not None and not off_line:
            # the line is all the replicates resolve: say what a gain and an offset could be
            if not g["p_offset"] < alpha:
                L.append("The offset is not significant: sim ~ gain x ref, a uniform ratio.")
            elif (g["gain"] > 1) == (g["offset"] < 0):
                share = -g["offset"] / g["gain"] if g["gain"] > 1 else g["offset"]
                whose = "the reference has and the model lacks" if g["gain"] > 1 else \
                    "the model has and the reference lacks"
                L.append(f"As if a part of about {abs(share):.4g} that does not change over the "
                         f"design were one {whose} (or the changing part were {g['gain']:.3g} x "
                         "in the model).")
            else:
                L.append("Gain and offset move the same way: the model reads "
                         + ("higher and steeper" if g["gain"] > 1 else "lower and flatter")
                         + " than the reference.")
    else:
        L.append(f"The gain's difference from 1 is not significant at p < {alpha:g} "
                 f"(p {g['p_gain']:.3g}).")
    L.append(f"At the reference's mean ({g['ref_mean']:.4g}) sim - ref on the line is "
             f"{g['level']:+.4g} ({level} CI {g['level_ci'][0]:+.4g} .. {g['level_ci'][1]:+.4g}"
             + (f"; p {g['p_level']:.3g}): a level shift." if g["p_level"] < alpha
                else f"), not significant at p < {alpha:g}."))
    if pure is not None and pure["identical"]:
        L.append(IDENTICAL_REPLICATES)
    elif lof is not None:
        test = _lof_test(pure, lof, g["resid_sd"])
        if off_line:
            L.append(f"The points lie off the line by more than the replicate scatter {test}: a "
                     "gain and an offset are not the whole mismatch; the factors' own terms "
                     "(above) say where the rest lies.")
        else:
            L.append(f"The points lie on the line within the replicate scatter {test}: this "
                     "scatter resolves no mismatch beyond a gain and an offset.")
    elif pure is None:
        L.append("No replicates: the line cannot be checked against the DEM scatter; see the "
                 "factor terms.")
    rs = g["ref_scatter"]
    if rs is not None:
        L.append(f"The reference's own replicates scatter by sd {rs['sd']:.3g} ({rs['df']} df); "
                 "the line takes the reference as exact, so part of a lack of fit may be the "
                 "reference's, and its scatter pulls the gain towards 0.")
    return L


def gain_markdown(g):
    """Markdown lines of :func:`gain_offset`: a table of the gain, the offset (at ref = 0) and
    the level (sim - ref at the reference's mean), and its reading."""
    level = f"{100 * (1 - g['alpha']):g} %"

    def fmt(v):
        return "-" if g["exact"] else f"{v:.3g}"
    rows = [("gain", "gain", "1", ""), ("offset (at ref = 0)", "offset", "0", "+"),
            (f"level (sim - ref at ref {g['ref_mean']:.4g})", "level", "0", "+")]
    L = ["| term | estimate | se | " + level + " CI | p (null) |", "|---|---|---|---|---|"]
    for label, k, null, sign in rows:
        lo, hi = g[f"{k}_ci"]
        L.append(f"| {label} | {g[k]:{sign}.4g} | {fmt(g[f'{k}_se'])} | {lo:{sign}.4g} .. "
                 f"{hi:{sign}.4g} | {fmt(g['p_' + k])} ({null}) |")
    return L + [""] + g["reading"] + [""]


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
    level = f"{100 * (1 - out['alpha']):g} %"
    L += ["Factors coded on the paired runs: " + ", ".join(
              f"{f} = ({f} - {mid:g}) / {h:g}" for f, (mid, h) in out["coding"].items())
          + "; coefficients per half-range, the intercept at the centre.", "",
          "| term | coef | se | p | " + ("per half-range [%] |" if log else f"{level} CI |"),
          "|---|---|---|---|---|"]
    for term, r in out["table"].iterrows():
        L.append(f"| {term} | {r['coef']:+.4g} | {r['se']:.3g} | {r['p']:.3g} | "
                 + (f"{r['pct']:+.1f} |" if log else f"{r['ci_low']:+.4g} .. {r['ci_high']:+.4g} |"))
    return L + [""] + out["reading"] + [""]
