"""Design-Expert's Analysis and Numerical Optimization on any table of runs (plain Python).

A researcher with runs from EDEM, a soil bin, a field trial or a PaddyDEM study has one CSV:
a row per run, a column per factor in natural units and a column per response. This module
codes the factors, fits every response by OLS (:mod:`paddydem.rsm`: the ANOVA with Type III
sums of squares, lack of fit against pure error, R2, adjusted and predicted R2, adequate
precision), reduces the model by backward elimination (Design-Expert's default alpha out 0.1,
hierarchy kept), writes both equations (coded and natural) and, where goals are given, finds
the desirability optimum (:mod:`paddydem.desirability`, Derringer-Suich as Design-Expert
computes it). ``scripts/analyse_doe.py`` is its command line; what it writes is listed in
:func:`write_outputs`.

Specifications (strings, as on the command line):

``factor``   ``NAME[:LOW:HIGH[:UNIT]]``: the CSV column NAME in natural units [UNIT], coded
             -1 at LOW and +1 at HIGH (LOW may exceed HIGH: seed 001 codes Ln 0 mm as -1 and
             -80 mm as +1). Without LOW:HIGH the column's own minimum and maximum. Runs outside
             [LOW, HIGH] are kept (a central composite's axial runs lie there) and reported.
             Factors get the symbols A, B, C, ... in the order given (I is skipped, as in
             Design-Expert).
``response`` ``COLUMN[:GOAL[:IMPORTANCE[:LOW:HIGH[:TARGET]]]]``: GOAL one of minimize,
             maximize, target, none (default none: analysed, not optimised); IMPORTANCE 1-5
             (default 3); LOW:HIGH the desirability limits (default the observed range, as
             Design-Expert); TARGET for a target goal. Rows with an empty response cell are
             left out of that response's fit only (Design-Expert's "ignore").
``terms``    ``[COLUMN=]T1,T2,...``: the starting model (e.g. ``A,B,C,AC,A2``), for every
             response or for COLUMN only; default the ``model`` family (linear, 2fi,
             quadratic).

Every error in the input is one line naming the file, the row or column and what is allowed
(``ValueError``), raised before anything is written.
"""
import hashlib
import math
import re
import string
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd

from paddydem import csvinput, designs, paths, plots, rsm, rsmstudy, transforms as tfm

__all__ = ["MODELS", "parse_factor", "parse_response", "parse_terms", "factor_symbols",
           "load_runs", "analyse", "write_outputs", "report_markdown"]

#: model families: name -> function of the symbols giving the terms (without intercept)
MODELS = {"linear": rsm.linear_terms,
          "2fi": lambda s: rsm.linear_terms(s) + rsm.interaction_terms(s),
          "quadratic": rsm.quadratic_terms, "cubic": rsm.cubic_terms}
#: ``--model suggested``: each response starts from the order its fit summary suggests
SUGGESTED = "suggested"
_ORDER_MODEL = {"Linear": "linear", "2FI": "2fi", "Quadratic": "quadratic", "Cubic": "cubic"}

_GOALS = ("minimize", "maximize", "target", "in_range", "none")

#: a run coded beyond this [-] is an input error (LOW:HIGH of another column or unit), not a
#: design point: a rotatable central composite's axial alpha is 2.83 at 6 factors, 4 at 8
MAX_CODED = 5.0


def _number(text, what):
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{what}: {text!r} is not a finite number")
    return value


def _split(spec, columns=None):
    """(name, [fields]) of a ``NAME:field:...`` spec. With the table's ``columns`` the name is
    the longest prefix that is a column, so a header with colons in it ('A: Ln', as some design
    programs export) still works.

    >>> _split("A: Ln:0:-80:mm", ["A: Ln", "PC"])
    ('A: Ln', ['0', '-80', 'mm'])
    """
    parts = spec.split(":")
    if columns is not None:
        for k in range(len(parts), 0, -1):
            name = ":".join(parts[:k]).strip()
            if name in columns:
                return name, parts[k:]
    return parts[0].strip(), parts[1:]


def parse_factor(spec, columns=None):
    """``'NAME[:LOW:HIGH[:UNIT]]'`` -> {name, low, high, unit} (low/high None: from the data);
    ``'NAME:cat[:LEVEL1:LEVEL2]'`` a two-level categorical factor (labels; LEVEL1 coded -1,
    default the labels in sorted order) -> {name, categorical: True, levels, ...};
    ``columns``: the table's, to find a NAME with colons in it (:func:`_split`).

    >>> parse_factor("Ln_mm:0:-80:mm")
    {'name': 'Ln_mm', 'low': 0.0, 'high': -80.0, 'unit': 'mm'}
    >>> parse_factor("w_rpm")
    {'name': 'w_rpm', 'low': None, 'high': None, 'unit': ''}
    >>> parse_factor("tiller:cat:CK:DT")["levels"]
    ['CK', 'DT']
    >>> parse_factor("v:0.6")
    Traceback (most recent call last):
    ...
    ValueError: --factor 'v:0.6': expected NAME, NAME:LOW:HIGH, NAME:LOW:HIGH:UNIT or NAME:cat[:LEVEL1:LEVEL2]
    """
    name, fields = _split(spec, columns)
    parts = [name] + fields
    usage = (f"--factor {spec!r}: expected NAME, NAME:LOW:HIGH, NAME:LOW:HIGH:UNIT or "
             "NAME:cat[:LEVEL1:LEVEL2]")
    if len(parts) >= 2 and parts[1].strip().lower() in ("cat", "categorical"):
        if len(parts) not in (2, 4) or not name:
            raise ValueError(usage)
        levels = [x.strip() for x in parts[2:]] or None
        if levels and (levels[0] == levels[1] or not all(levels)):
            raise ValueError(f"--factor {spec!r}: two different LEVEL names")
        return {"name": name, "low": None, "high": None, "unit": "", "categorical": True,
                "levels": levels}
    if len(parts) not in (1, 3, 4) or not name:
        raise ValueError(usage)
    out = {"name": name, "low": None, "high": None, "unit": ""}
    if len(parts) >= 3:
        out["low"] = _number(parts[1], f"--factor {spec!r}: LOW")
        out["high"] = _number(parts[2], f"--factor {spec!r}: HIGH")
        if out["low"] == out["high"]:
            raise ValueError(f"--factor {spec!r}: LOW and HIGH must differ")
    if len(parts) == 4:
        out["unit"] = parts[3].strip()
    return out


def parse_response(spec, columns=None):
    """``'COLUMN[:GOAL[:IMPORTANCE[:LOW:HIGH[:TARGET]]]]'`` -> {column, goal, importance, low,
    high, target}; ``columns`` as for :func:`parse_factor`.

    >>> parse_response("PC_kW:minimize:3:10.5:22.6")["high"]
    22.6
    >>> parse_response("M_pct:maximize:5")["importance"]
    5
    >>> parse_response("M_pct:best")
    Traceback (most recent call last):
    ...
    ValueError: --response 'M_pct:best': GOAL must be one of minimize, maximize, target, in_range, none
    """
    name, fields = _split(spec, columns)
    parts = [name] + fields
    if not name or len(parts) not in (1, 2, 3, 5, 6):
        raise ValueError(f"--response {spec!r}: expected COLUMN[:GOAL[:IMPORTANCE[:LOW:HIGH"
                         "[:TARGET]]]]")
    out = {"column": name, "goal": "none", "importance": 3, "low": None,
           "high": None, "target": None}
    if len(parts) >= 2:
        out["goal"] = parts[1].strip().lower()
        if out["goal"] not in _GOALS:
            raise ValueError(f"--response {spec!r}: GOAL must be one of {', '.join(_GOALS)}")
    if len(parts) >= 3:
        imp = parts[2].strip()
        if not imp.isdigit() or not 1 <= int(imp) <= 5:
            raise ValueError(f"--response {spec!r}: IMPORTANCE must be an integer from 1 to 5")
        out["importance"] = int(imp)
    if len(parts) >= 5:
        out["low"] = _number(parts[3], f"--response {spec!r}: LOW")
        out["high"] = _number(parts[4], f"--response {spec!r}: HIGH")
        if not out["low"] < out["high"]:
            raise ValueError(f"--response {spec!r}: LOW must be less than HIGH")
    if len(parts) == 6:
        out["target"] = _number(parts[5], f"--response {spec!r}: TARGET")
    if out["goal"] == "target":
        if out["target"] is None:
            raise ValueError(f"--response {spec!r}: a target goal needs LOW:HIGH:TARGET")
        if not out["low"] < out["target"] < out["high"]:
            raise ValueError(f"--response {spec!r}: TARGET must lie strictly between LOW and HIGH")
    elif out["target"] is not None:
        raise ValueError(f"--response {spec!r}: TARGET is only for a target goal")
    if out["goal"] == "in_range" and out["low"] is None:
        # a constraint on the observed range would hold everywhere the runs went
        raise ValueError(f"--response {spec!r}: an in_range goal needs LOW:HIGH (the range "
                         "the response must stay in)")
    return out


def parse_terms(spec):
    """``'[COLUMN=]T1,T2,...'`` -> (column or None, [terms]).

    >>> parse_terms("PC_kW=A,B,C,AC,BC,A2")
    ('PC_kW', ['A', 'B', 'C', 'AC', 'BC', 'A2'])
    >>> parse_terms("A, B")
    (None, ['A', 'B'])
    """
    column, sep, rest = spec.rpartition("=")
    # the intercept is always in the model: '1' or 'Intercept' in a list is dropped
    terms = [t.strip() for t in rest.split(",")
             if t.strip() and t.strip().lower() not in ("1", "intercept")]
    if not terms:
        raise ValueError(f"--terms {spec!r}: expected [COLUMN=]T1,T2,... (e.g. A,B,AB,A2)")
    return (column.strip() or None) if sep else None, terms


def factor_symbols(n):
    """Design-Expert's factor letters: A, B, ..., H, J, ... (I is skipped).

    >>> "".join(factor_symbols(10))
    'ABCDEFGHJK'
    """
    letters = [c for c in string.ascii_uppercase if c != "I"]
    if n > len(letters):
        raise ValueError(f"at most {len(letters)} factors, got {n}")
    return letters[:n]


#: the block column's key inside the analysis frame (a user's column may be called 'A')
BLOCK = "_block"


def load_runs(path, factor_specs, response_specs, coded=False, block=None):
    """Read and check a table of runs: returns (data, factors, responses, info).

    ``factor_specs`` / ``response_specs``: the dicts of :func:`parse_factor` /
    :func:`parse_response`, or their spec strings (parsed here against the table's columns).

    ``data``: one row per run (index: its line in the file) with the coded factor columns
    (symbols), one column per response (named by its column) and the blocks under
    :data:`BLOCK`; ``factors``: :class:`designs.Factor` in symbol order; ``responses``:
    :class:`rsmstudy.Response`; ``info``: {path, sha256, rows, outside_low_high (runs outside a
    factor's [LOW, HIGH]: {factor: n})}. ``coded``: the factor columns hold coded values already
    (LOW:HIGH then give the natural units, default -1 and +1). The file is read by
    :func:`paddydem.csvinput.read` (line numbers, stripped labels, one-line errors).
    """
    if not factor_specs:
        raise ValueError("no factor given (--factor NAME[:LOW:HIGH[:UNIT]])")
    if not response_specs:
        raise ValueError("no response given (--response COLUMN[:GOAL...])")
    df, raw = csvinput.read(path)
    # specs given as text are parsed against the table's columns (names with colons)
    factor_specs = [parse_factor(f, df.columns) if isinstance(f, str) else f for f in factor_specs]
    response_specs = [parse_response(r, df.columns) if isinstance(r, str) else r
                      for r in response_specs]
    names = [f["name"] for f in factor_specs] + [r["column"] for r in response_specs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"column(s) {', '.join(dup)} given twice (as factor or response)")
    csvinput.require(df, names + ([block] if block else []), path)
    if block and block in names:
        raise ValueError(f"--block {block!r} is also a factor or a response")
    if len(df) == 0:
        raise ValueError(f"{path}: no rows")
    symbols = factor_symbols(len(factor_specs))
    clash = [r["column"] for r in response_specs if r["column"] in symbols]
    if clash:
        raise ValueError(f"response column(s) {', '.join(clash)} clash with the factor symbols "
                         f"{', '.join(symbols)}: rename the column(s)")
    # a factor's name is a table column elsewhere (no whitespace): 'Ln (mm)' -> 'Ln_(mm)'
    fnames = [re.sub(r"\s+", "_", spec["name"]) for spec in factor_specs]
    # a factor may be called by its own symbol (coded columns A, B, C), not by another's
    taken = [n for i, n in enumerate(fnames) if fnames.count(n) > 1
             or (n in symbols and symbols.index(n) != i)
             or n in [r["column"] for r in response_specs]]
    if taken:
        raise ValueError(f"factor name(s) {', '.join(sorted(set(taken)))} clash with another "
                         f"factor, a response or another factor's symbol ({', '.join(symbols)} "
                         "in the order given) once blanks are '_': rename the column(s)")
    data = pd.DataFrame(index=df.index)
    factors, outside, from_data, categorical, short_coded = [], {}, [], {}, []
    for spec, sym, fname in zip(factor_specs, symbols, fnames):
        if spec.get("categorical"):
            # two levels coded -1 / +1: every model then reads it as a numeric factor without
            # powers (the square of +-1 is the intercept)
            lab = csvinput.labels(df, spec["name"], path)
            found = sorted(pd.unique(lab))
            levels = spec["levels"] or found
            if len(found) != 2 or set(found) != set(levels):
                raise ValueError(f"{path}: column '{spec['name']}' holds {len(found)} level(s) "
                                 f"({', '.join(map(str, found[:6]))}); a categorical factor "
                                 f"here has the 2 levels {'given' if spec['levels'] else 'of the column'}"
                                 f"{' (' + ', '.join(levels) + ')' if spec['levels'] else ''} "
                                 "(for a nuisance factor of more levels use --block)")
            data[sym] = np.where(lab == levels[0], -1.0, 1.0)
            factors.append(designs.Factor(fname, -1.0, 1.0, "", sym, description=spec["name"]))
            categorical[sym] = list(levels)
            continue
        x = csvinput.numbers(df, spec["name"], path)
        low, high = spec["low"], spec["high"]
        if low is None:
            low, high = (-1.0, 1.0) if coded else (float(x.min()), float(x.max()))
            if not coded:
                # a central composite's axial runs then become +-1 and its factorial runs
                # +-1/alpha: say so (give LOW:HIGH for the factorial levels)
                from_data.append(spec["name"])
        if x.nunique() < 2:
            raise ValueError(f"{path}: column '{spec['name']}' has one value only "
                             f"({x.iloc[0]:g}); a factor needs at least two levels")
        f = designs.Factor(fname, float(low), float(high), spec["unit"], sym,
                           description=spec["name"])
        c = x.to_numpy() if coded else np.asarray(f.code(x.to_numpy()), float)
        data[sym] = c
        n_out = int(np.sum(np.abs(c) > 1 + 1e-9))
        if coded and (n_out == len(c) or np.max(np.abs(c)) > MAX_CODED):
            # natural units under --coded: an equation of -1579 + 9.56 A otherwise
            raise ValueError(f"{path}: column '{spec['name']}' runs {x.min():g}..{x.max():g}, "
                             f"but --coded reads coded levels (at least one run within -1..+1 "
                             f"and none beyond +-{MAX_CODED:g}): leave out --coded for columns "
                             "in natural units")
        if coded and (c.min() >= 0 or c.max() <= 0):
            # a natural column that happens to lie within +-1 (v 0.6..1.2 m/s): every design
            # codes its levels about a centre 0, so a coded column has runs on both sides
            raise ValueError(f"{path}: column '{spec['name']}' runs {x.min():g}..{x.max():g}, "
                             "all on one side of 0, but --coded reads coded levels (low -1, "
                             "high +1, centre 0): leave out --coded for columns in natural units "
                             f"(a coded part of a design: give it as '{spec['name']}:-1:1')")
        if coded and np.max(np.abs(c)) < 1 - 1e-9:
            short_coded.append(f"{spec['name']} ({x.min():g}..{x.max():g})")
        if not coded and (n_out == len(c) or np.max(np.abs(c)) > MAX_CODED):
            # LOW:HIGH of another column (swapped factors) or in other units: every run far
            # outside; a design's own points lie within [-1, 1] or at a composite's axial
            # +-alpha (at most 2.83 for a rotatable 6-factor one)
            raise ValueError(f"{path}: column '{spec['name']}' runs {x.min():g}..{x.max():g} "
                             f"lie outside LOW:HIGH {f.low:g}:{f.high:g} (coded "
                             f"{c.min():.3g}..{c.max():.3g}; at least one run within and none "
                             f"beyond +-{MAX_CODED:g}): LOW and HIGH are this factor's levels "
                             "in the column's units")
        if n_out:
            outside[spec["name"]] = n_out
        factors.append(f)
    responses = []
    for spec in response_specs:
        col = spec["column"]
        y = csvinput.numbers(df, col, path, allow_empty=True)
        if y.nunique() < 2:
            raise ValueError(f"{path}: column '{col}' has " + (
                "no value" if y.notna().sum() == 0 else f"one value only ({y.dropna().iloc[0]:g})")
                + ": nothing to fit")
        data[col] = y
        responses.append(rsmstudy.Response(col, col, "", spec["goal"], spec["importance"],
                                           spec["low"], spec["high"], spec["target"]))
    if block:
        data[BLOCK] = csvinput.labels(df, block, path)
    # Design-Expert exports its run order as "Run" (a column "run_order" is ours): the
    # residuals' run order, for a drift in time, when it numbers the runs 1..n once each
    order_col = next((c for c in df.columns if str(c).strip().lower() in ("run", "run_order")
                      and c not in names), None)
    if order_col is not None:
        ro = pd.to_numeric(df[order_col], errors="coerce")
        if ro.notna().all() and sorted(ro.astype(float)) == list(range(1, len(df) + 1)):
            data["run_order"] = ro.astype(int)
    notes = []
    if short_coded:
        # natural units centred on 0 within +-1 (Ln -0.04 .. 0.04 m) pass the checks above
        notes.append(f"{path}: under --coded, {', '.join(short_coded)} never reach(es) -1 or +1: "
                     "coded levels of a design do; if the column holds natural units, leave out "
                     "--coded")
    if from_data:
        levels = {f.description: set(np.round(data[f.symbol], 6)) for f in factors
                  if f.description in from_data}
        odd = [n for n, lv in levels.items() if len(lv) > 3]
        if odd:
            # a composite's axial runs taken as its +-1: coded coefficients unlike Design-Expert's
            notes.append(f"{', '.join(odd)}: more than 3 levels and no LOW:HIGH, so the extreme "
                         "runs are coded +-1; for a central composite give the factorial levels "
                         "as LOW:HIGH (the coded equation depends on it, the natural one does not)")
    used = [spec["name"] for spec in factor_specs] + [r["column"] for r in response_specs] \
        + ([block] if block else [])
    again = df.duplicated(subset=used)
    if again.any():
        lines = [int(i) for i in df.index[again]]
        notes.append(f"{path}: line(s) {', '.join(map(str, lines[:8]))}{' ...' if len(lines) > 8 else ''} "
                     "repeat an earlier line in every factor and response; they count as "
                     "replicates (pure error): remove them if they were pasted twice")
    for r in responses:
        empty = [int(i) for i in data.index[data[r.name].isna()]]
        if empty:
            notes.append(f"{path}: column '{r.name}' is empty on line(s) "
                         f"{', '.join(map(str, empty[:8]))}{' ...' if len(empty) > 8 else ''}: "
                         f"those runs are left out of its fit ({len(data) - len(empty)} runs)")
    info = {"path": str(path), "sha256": hashlib.sha256(raw).hexdigest(), "rows": int(len(df)),
            "outside_low_high": outside, "coded_by_data_range": from_data,
            "block_column": block, "notes": notes, "categorical": categorical,
            "run_order_column": order_col if "run_order" in data.columns else None}
    return data, factors, responses, info


def _check_model(data, factors, responses, terms_by_response, block):
    symbols = designs.symbols_of(factors)
    for r in responses:
        terms = terms_by_response[r.name]
        unknown = sorted({s for t in terms for s in rsm.term_exponents(t)} - set(symbols))
        if unknown:
            raise ValueError(f"--terms for {r.name}: symbol(s) {', '.join(unknown)} are not "
                             f"factors (the factors are {', '.join(symbols)})")
        twice = sorted({t for t in terms if terms.count(t) > 1})
        if twice:
            raise ValueError(f"--terms for {r.name}: term(s) {', '.join(twice)} given twice")
        d = data.loc[data[r.name].notna()]
        if block:
            within = d[r.name] - d.groupby(BLOCK)[r.name].transform("mean")
            if not (within.abs() > 1e-12 * max(1.0, d[r.name].abs().max())).any():
                raise ValueError(f"{r.name}: the blocks ({block}) take all of its variation: "
                                 "nothing is left to fit")
        # the fit's own model matrix (blocks included), checked here so that the message names
        # the response and what to do
        X = rsm._model_matrix(d, terms, symbols, BLOCK if block else None,
                              rsm._block_levels(d[BLOCK]) if block else ())
        n, p = X.shape
        if n <= p:
            raise ValueError(f"{r.name}: {n} runs for {p} coefficients of the model "
                             f"({', '.join(terms)}{' + blocks' if block else ''}): a fit needs "
                             "more runs than coefficients (choose a smaller --model or --terms)")
        M = X.to_numpy()
        if np.linalg.matrix_rank(M) < p:
            # name the terms the runs cannot tell from the ones before them (in model order:
            # a 2^3 factorial with centre points has A2 = B2 = C2, the curvature only)
            keep, aliased = [], []
            for j, col in enumerate(X.columns):
                if np.linalg.matrix_rank(M[:, keep + [j]]) > len(keep):
                    keep.append(j)
                else:
                    aliased.append(col)
            raise ValueError(f"{r.name}: the runs cannot separate every term of the model "
                             f"({', '.join(terms)}): {', '.join(aliased)} aliased with the terms "
                             "before them; choose a smaller --model or --terms")


def check_transforms(data, responses, transforms):
    """{response: Transform} of the ``--transform`` specs (:func:`paddydem.transforms.parse`
    results or their text), each naming a response once and every value of it inside the
    transform's domain (the error names the line and the k that would do)."""
    names = [r.name for r in responses]
    out = {}
    for t in transforms or []:
        t = tfm.parse(t, names) if isinstance(t, str) else t
        if t.column not in names:
            raise ValueError(f"--transform {t.column}=...: {t.column!r} is not a --response")
        if t.column in out:
            raise ValueError(f"--transform: {t.column!r} has two transforms")
        y = data[t.column]
        bad = y.notna() & ~t.domain_ok(y.fillna(0.0))
        if bad.any():
            line = int(bad.index[np.flatnonzero(bad.to_numpy())[0]])
            need = float(-y[y.notna()].min())
            raise ValueError(f"line {line}: column '{t.column}' = {y[line]:g}: {t.label()} needs "
                             f"{t.column} + k {t.domain_text()} (k {t.k:g}); give k "
                             f"{'>=' if t.kind == 'sqrt' else '>'} {need:.6g}")
        out[t.column] = t
    return out


def analyse(data, factors, responses, model="quadratic", terms=None, reduce=True, alpha_out=0.1,
            block=None, n_starts=64, seed=0, transforms=None, categorical=None):
    """Fit, reduce and optimise (:func:`rsmstudy.analyse` on checked input).

    ``terms``: {response: [terms]} overriding ``model`` (one of :data:`MODELS`) for those
    responses; ``transforms``: ``--transform`` specs (:func:`check_transforms`; each response
    then fitted in its transformed units, optimised in its own). Every response gets a Box-Cox
    plot of its kept model (``summary["responses"][r]["box_cox"]``, :func:`transforms.box_cox`)
    where its values (+ k) are positive. Returns (summary, fits): ``fits`` the models kept
    (reduced unless ``reduce`` is False), each with its starting model's fit as ``.starting``
    (for the Pareto chart). ``categorical``: {symbol: [level coded -1, level coded +1]} of
    the two-level categorical factors (``load_runs``' info): no powers of them in a model, the
    optimum searched at their levels, which its natural values name."""
    categorical = categorical or {}
    if model not in MODELS and model != SUGGESTED:
        raise ValueError(f"--model {model!r}: must be one of {', '.join(MODELS)}, {SUGGESTED}")
    by_transform = check_transforms(data, responses, transforms)
    original = data
    data = data.copy()
    for name, t in by_transform.items():
        data[name] = t.forward(data[name])
    symbols = designs.symbols_of(factors)
    key = BLOCK if block else None
    # Design-Expert's first screen: which polynomial order the data support (and, with
    # --model suggested, the order each response starts from)
    screens = {}
    for r in responses:
        try:
            screens[r.name] = rsm.fit_summary(data, r.name, symbols, block=key,
                                              categorical=tuple(categorical))
        except (ValueError, np.linalg.LinAlgError) as exc:
            screens[r.name] = exc
    started_from = {}
    by_response = {}
    for r in responses:
        family = model
        if model == SUGGESTED:
            fs = screens[r.name]
            order = None if isinstance(fs, Exception) else fs["suggested"]
            # nothing significant (or no screen): the main effects, said in the summary
            family = _ORDER_MODEL.get(order, "linear")
            started_from[r.name] = {"suggested": order, "model": family}
        given = (terms or {}).get(r.name)
        if given is not None:
            try:
                given = [rsm.canonical_term(t) for t in given]
            except (ValueError, KeyError) as exc:
                raise ValueError(f"--terms for {r.name}: {exc}") from None
        if given:
            bad = [t for t in given if t not in rsm.without_categorical_powers([t], categorical)]
            if bad:
                raise ValueError(f"--terms for {r.name}: {', '.join(bad)} raise a categorical "
                                 "factor to a power (its square is the intercept)")
        by_response[r.name] = given or rsm.without_categorical_powers(MODELS[family](symbols),
                                                                      categorical)
    _check_model(data, factors, responses, by_response, block)
    # rsmstudy transforms the original values itself (observed ranges, goals in y's units)
    summary, fits = rsmstudy.analyse(original, factors, responses, alpha_out=alpha_out,
                                     n_starts=n_starts, seed=seed, terms=by_response,
                                     block=key, reduce=reduce, transforms=by_transform,
                                     categorical=tuple(categorical))
    names = {f.symbol: f.name for f in factors}
    if categorical:
        summary["categorical"] = {names[s]: v for s, v in categorical.items()}
    if "optimum" in summary:
        # a categorical factor's natural value is its level's label
        opt = summary["optimum"]
        for sym, levels in categorical.items():
            opt["natural"][names[sym]] = levels[0] if opt["coded"][sym] < 0 else levels[1]
            for row in opt["solutions"]:
                row[names[sym]] = levels[0] if row[sym] < 0 else levels[1]
    for r in responses:
        # the kept model's own matrix (its runs, blocks included), on the untransformed values
        X = fits[r.name].model_matrix
        t = by_transform.get(r.name) or tfm.Transform(r.name)
        bc = tfm.box_cox(X.to_numpy(), original.loc[X.index, r.name].to_numpy(), k=t.k)
        if bc is not None:
            bc.update(current=t.spec, current_lambda=t.box_cox_lambda)
        summary["responses"][r.name]["box_cox"] = bc
    for r in responses:
        fs = screens[r.name]
        if isinstance(fs, Exception):
            summary["responses"][r.name]["fit_summary"] = {"error": str(fs)}
            fs = None
        else:
            summary["responses"][r.name]["fit_summary"] = {
                "suggested": fs["suggested"],
                "orders": fs["summary"].reset_index(names="order").to_dict(orient="records"),
                "curvature": _curvature(fs, data, symbols, tuple(categorical))}
            if r.name in started_from:
                summary["responses"][r.name]["fit_summary"]["started_from"] = started_from[r.name]
        fits[r.name].fit_summary = fs
    missing = {name: rsm.missing_parents(t) for name, t in by_response.items()}
    summary["model_notes"] = [
        f"{name}: the model is not hierarchical (no {', '.join(rsm.term_label(t) for t in miss)}): "
        "its terms' meaning changes with the factors' coding" for name, miss in missing.items() if miss]
    summary["model"] = {"family": model, "terms_given_for": sorted(terms or {}),
                        "reduce": bool(reduce), "alpha_out": alpha_out, "block": block,
                        "starting_terms": by_response}
    return summary, fits


def _curvature(fs, data, symbols, categorical=()):
    """The curvature test of a two-level factorial with centre points, or None: its quadratic
    adds one column over the lower orders (every square is the same column on such runs), so
    the fit summary's "Quadratic vs ..." row (aliased) is the centre points against the
    factorial points, Design-Expert's "Curvature" [1 df]. {F, p, df}. Categorical factors
    (``categorical`` symbols) are left out of "centre" and "factorial": Design-Expert puts
    centre points at each of their levels."""
    numeric = [s for s in symbols if s not in set(categorical)]
    if not numeric:
        return None
    coded = data[numeric].to_numpy(float)
    two_level = np.all(np.isin(np.round(coded, 9), (-1.0, 0.0, 1.0)))
    centre = np.all(np.abs(coded) < 1e-9, axis=1)
    factorial = np.all(np.abs(np.abs(coded) - 1.0) < 1e-9, axis=1)
    if not (two_level and centre.any() and (centre | factorial).all()):
        return None
    # "Quadratic vs 2FI", or "vs Linear" where a fraction's 2FI adds nothing
    rows = [r for r in fs["sequential"].index if str(r).startswith("Quadratic vs ")]
    if not rows:
        return None
    row = fs["sequential"].loc[rows[0]]
    if row["df"] != 1 or not np.isfinite(row["p"]):
        return None
    return {"F": float(row["F"]), "p": float(row["p"]), "df": 1}


def _coefficients_frame(fit):
    """Coefficient table: coefficient, standard error, 95 % CI, VIF, t and p per term."""
    out = pd.DataFrame({"coefficient": fit.coefficients, "std_error": fit.std_errors,
                        "ci95_low": fit.conf_int95["low"], "ci95_high": fit.conf_int95["high"]})
    out["t"] = out["coefficient"] / out["std_error"]
    out["VIF"] = fit.vif.reindex(out.index)
    out["p"] = [float(fit.anova.loc[t, "p"]) if t in fit.anova.index else np.nan
                for t in out.index]
    out.index.name = "term"
    return out


def report_markdown(summary, fits, factors):
    """The report: per response its ANOVA, fit statistics, equations and main effects, then the
    optimisation's goals and best solutions."""
    L = ["# Response-surface analysis", "",
         f"Runs: {summary['input']['path']} ({summary['input']['rows']} rows, sha256 "
         f"{summary['input']['sha256'][:12]}); model {summary['model']['family']}"
         f"{' (own terms for ' + ', '.join(summary['model']['terms_given_for']) + ')' if summary['model']['terms_given_for'] else ''}"
         f"{', reduced by backward elimination at alpha out ' + str(summary['model']['alpha_out']) if summary['model']['reduce'] else ''}"
         f"{', blocks ' + summary['model']['block'] if summary['model']['block'] else ''}.", "",
         "| symbol | factor | coded -1 | coded +1 | unit |", "|---|---|---:|---:|---|"]
    levels = summary.get("categorical", {})
    for f in factors:
        lo, hi = levels.get(f.name, (f"{f.low:g}", f"{f.high:g}"))
        L.append(f"| {f.symbol} | {f.name} | {lo} | {hi} | "
                 f"{'categorical' if f.name in levels else f.unit} |")
    if levels:
        L += ["", "Categorical factors enter both equations coded (-1 = the first level, +1 = "
              "the second); the optimum is searched at each level, not between them."]
    if summary["input"].get("coded_by_data_range"):
        L += ["", "Coded by the column's own range (no LOW:HIGH given): "
              + ", ".join(summary["input"]["coded_by_data_range"])
              + ". For a central composite give the factorial levels as LOW:HIGH, or its axial "
              "runs are coded +-1."]
    if summary["input"]["outside_low_high"]:
        L += ["", "Runs outside [-1, +1]: " + ", ".join(
            f"{k} {v}" for k, v in summary["input"]["outside_low_high"].items())]
    L += [f"\n**Input:** {n}." for n in summary["input"].get("notes", [])]
    L += [f"\n**Note:** {n}." for n in summary.get("model_notes", [])]
    for name, r in summary["responses"].items():
        fit = fits[name]
        L += ["", f"## {name}", "",
              f"{r['n_runs']} runs; observed {r['observed']['min']:.6g} to "
              f"{r['observed']['max']:.6g} (mean {r['observed']['mean']:.6g})."
              + (f" Fitted as **{r['transform']['label']}**: the ANOVA, equations and residuals "
                 "are in its units; the optimum's predictions and intervals in "
                 f"{name}'s own (back-transformed: the median)." if r.get("transform") else ""),
              "", rsm.anova_table_markdown(fit).rstrip(), ""]
        bc = r.get("box_cox")
        if bc:
            L += [f"Box-Cox (the kept model): best lambda {bc['best']:.3g}, 95 % interval "
                  f"{bc['ci_low']:.3g} to {bc['ci_high']:.3g}; current {bc['current']}, "
                  f"recommended {bc['recommended']} (`boxcox_<response>.png`).", ""]
        if getattr(fit, "fit_summary", None) is not None:
            L += ["Fit summary (which order the data support; the full tables in "
                  "`fit_summary_<response>.md`):", "",
                  rsm.fit_summary_markdown(fit.fit_summary).split("\n\n")[0], ""]
            fsr = r.get("fit_summary", {})
            if fsr.get("curvature"):
                c = fsr["curvature"]
                L += [f"Curvature (centre points against the factorial points, 1 df; the "
                      f"Quadratic row above): F = {c['F']:.4g}, p = {c['p']:.4g}"
                      + (": the two-level model misses a curvature it cannot place (add axial "
                         "runs: a central composite)" if c["p"] < 0.05 else ": none shown") + ".", ""]
            if fsr.get("started_from"):
                sf = fsr["started_from"]
                L += [f"Started from the {sf['model']} model"
                      + (f" (suggested {sf['suggested']})." if sf["suggested"] else
                         " (no order suggested: no added terms significant).") , ""]
        L += [f"Coded: `{r['reduced']['equation_coded']}`", "",
              f"Natural units: `{r['reduced']['equation_natural']}`", ""]
        if r["reduced"]["elimination_log"]:
            L.append("Removed (term, p at removal): " + ", ".join(
                f"{rsm.term_label(t)} {p:.4f}" for t, p in r["reduced"]["elimination_log"]))
            L.append("")
        if r["main_effects"]:
            L += ["Main effects of the starting model:", "", "| factor | coefficient | p | sign |",
                  "|---|---:|---:|---:|"]
            for s, e in r["main_effects"].items():
                L.append(f"| {s} | {e['coef']:.6g} | {e['p']:.4g} | {e['sign']:+d} |")
    opt = summary.get("optimum")
    if opt:
        L += ["", "## Numerical optimisation (desirability)", "",
              "| response | goal | lower | upper | target | importance |",
              "|---|---|---:|---:|---:|---:|"]
        for g in opt["goals"]:
            L.append(f"| {g['name']} | {g['kind']} | {g['low']:.6g} | {g['high']:.6g} | "
                     f"{'' if g['target'] is None else format(g['target'], '.6g')} | "
                     f"{g['importance']} |")
        cols = [f.name for f in factors] + list(opt["predictions"]) + ["desirability"]
        L += ["", "Best solutions (the first is selected):", "",
              "| # | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
        for row in opt["solutions"]:
            L.append(f"| {row['number']} | " + " | ".join(
                row[c] if isinstance(row[c], str) else f"{row[c]:.6g}" for c in cols) + " |")
        if opt.get("intervals"):
            L += ["", "Point prediction at the selected solution (a confirmation run is judged "
                  "by the PI; the mean of n runs by a narrower one, `RSMFit.confirmation`):", "",
                  "| response | predicted | 95 % CI of the mean | 95 % PI of one run | df |",
                  "|---|---:|---|---|---:|"]
            for name, c in opt["intervals"].items():
                L.append(f"| {name} | {c['predicted']:.6g} | {c['ci_low']:.6g} .. "
                         f"{c['ci_high']:.6g} | {c['pi_low']:.6g} .. {c['pi_high']:.6g} | "
                         f"{int(c['df'])} |")
        if opt.get("notes"):
            L += [""] + [f"**Note:** {n}." for n in opt["notes"]]
    return "\n".join(L) + "\n"


def write_outputs(dest, summary, fits, factors):
    """Write one analysis into the folder ``dest`` (which appears whole or not at all and is
    never overwritten: :func:`paddydem.records.new_dir_whole`). Files:

    ``report.md``                       the report (:func:`report_markdown`)
    ``summary.json``                    everything, with the input's sha256 and provenance
    ``anova_<response>.md`` / ``.csv``  (<response>: the name made file-safe, ``summary["files"]``)
                                        ANOVA of the kept model (columns: source, sum_sq, df,
                                        mean_sq, F, p; see ``rsm.RSMFit.anova``)
    ``start/anova_<response>.csv``      ANOVA of the starting model (before 2026-12-22
                                        ``anova_<response>_start.csv``, which a response
                                        named '<response>_start' overwrote)
    ``coefficients_<response>.csv``     term, coefficient (coded units), std_error, ci95_low,
                                        ci95_high, t, VIF, p
    ``natural_<response>.csv``          term, coefficient in natural units
    ``fit_summary_<response>.md``       Design-Expert's Fit Summary (:func:`rsm.fit_summary`):
                                        sequential model sums of squares, lack of fit
                                        tests and model statistics per polynomial order
    ``residuals_<response>.csv``        actual, predicted, residual, leverage, studentized
                                        residuals, Cook's distance, run order (per run)
    ``pareto_<response>.png``           |t| of the starting model's terms
    ``diagnostics_<response>.png``      Design-Expert's diagnostics: normal plot of the
                                        externally studentized residuals, residuals against
                                        predicted and against run order (the table's "Run" or
                                        "run_order" column when it numbers the runs 1..n),
                                        predicted against actual
    ``boxcox_<response>.png``           Box-Cox plot: ln(residual SS) against lambda, its 95 %
                                        interval, the current and recommended lambdas (where
                                        the response (+ k) is positive)
    ``surfaces.png``                    contours of the kept models over each factor pair
                                        (2-4 factors; the others at their centre)
    ``optimum.csv``                     the best desirability solutions (with goals), distinct
                                        by more than ``desirability.DISTINCT`` coded: number,
                                        coded columns (symbols), natural columns (factor
                                        names), one prediction per response, desirability,
                                        selected; ``summary["optimum"]["intervals"]``: per
                                        response the predicted mean at the selected one, its
                                        95 % CI and the 95 % PI of one new run [response unit]
    """
    from paddydem import records
    files = summary["files"] = paths.file_stems(fits)
    with records.new_dir_whole(dest) as tmp:
        tmp = Path(tmp)
        for name, fit in fits.items():
            s = files[name]
            (tmp / f"anova_{s}.md").write_text(rsm.anova_table_markdown(fit))
            fit.anova.rename_axis("source").to_csv(tmp / f"anova_{s}.csv")
            full = fit.starting
            # in a folder of its own: a suffix could meet another response's name
            # ('yield' + '_start' is the file of a response 'yield_start')
            (tmp / "start").mkdir(exist_ok=True)
            full.anova.rename_axis("source").to_csv(tmp / "start" / f"anova_{s}.csv")
            _coefficients_frame(fit).to_csv(tmp / f"coefficients_{s}.csv")
            fit.natural_coefficients(factors).rename_axis("term").rename("coefficient") \
                .to_csv(tmp / f"natural_{s}.csv")
            fit.residuals.to_csv(tmp / f"residuals_{s}.csv", index_label="row")
            if getattr(fit, "fit_summary", None) is not None:
                (tmp / f"fit_summary_{s}.md").write_text(rsm.fit_summary_markdown(fit.fit_summary))
            if full.terms and full.stats["df_residual"] > 0:
                co = _coefficients_frame(full).drop(index="Intercept")
                plots.pareto_figure([rsm.term_label(t) for t in co.index], co["t"].tolist(),
                                    co["p"].tolist(), 0.05, int(full.stats["df_residual"]),
                                    tmp / f"pareto_{s}.png", title=f"{name}: Pareto chart of "
                                    "the standardised effects (red: p < 0.05)")
            plots.diagnostics_figure(fit.residuals, tmp / f"diagnostics_{s}.png",
                                     title=f"{name}: residual diagnostics")
            bc = summary["responses"][name].get("box_cox")
            if bc:
                plots.box_cox_figure(bc, tmp / f"boxcox_{s}.png", title=f"{name}: Box-Cox plot")
        # categorical factors held at the optimum's level (else their first); transformed
        # responses drawn in their own units
        levels = summary.get("categorical", {})
        at = summary.get("optimum", {}).get("coded", {})
        fixed = {i: (1.0 if at.get(f.symbol, -1.0) > 0 else -1.0)
                 for i, f in enumerate(factors) if f.name in levels}
        shown = {name: SimpleNamespace(predict=rsmstudy.own_units(fit)) for name, fit in fits.items()}
        if 2 <= len(factors) - len(fixed) <= 4:
            held = ", ".join(f"{factors[i].name} = {levels[factors[i].name][0 if v < 0 else 1]}"
                             for i, v in fixed.items())
            plots.surfaces_figure(shown, factors, tmp / "surfaces.png", fixed=fixed,
                                  title="Response surfaces (other factors at their centre"
                                  + (f"; {held}" if held else "") + ")")
        if "optimum" in summary:
            pd.DataFrame(summary["optimum"]["solutions"]).to_csv(tmp / "optimum.csv", index=False)
        (tmp / "report.md").write_text(report_markdown(summary, fits, factors))
        records.write_json_atomic(tmp / "summary.json", summary)
    return Path(dest)


def provenance(argv):
    """What produced an analysis: the command line, the git commit, the library versions."""
    import platform
    import scipy
    import statsmodels
    from paddydem import records
    commit, dirty = records.git_commit()
    return {"argv": list(argv), "git_commit": commit, "git_dirty": dirty,
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "pandas": pd.__version__,
            "statsmodels": statsmodels.__version__}

