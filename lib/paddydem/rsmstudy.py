"""A response-surface study over a scene, from design to optimum (plain Python, no YADE).

The pieces every RSM study of PaddyDEM shares (the tillage Box-Behnken of seed 001, the calibration
Box-Behnken of seed 000):

1. :func:`write_design` — coded design -> ``out/<study>/design.table`` (yade-batch, scene parameter
   names, SI values) + ``design_coded.csv``; centre replicates get *different packing seeds* so that
   pure error is real DEM scatter, not a repeated identical run.
2. the table runs through :mod:`paddydem.batch` (yade-batch, resumable records);
3. :func:`analyse` — merge ``design_coded.csv`` with ``responses.csv``, fit the full quadratic, reduce
   it by backward elimination (hierarchy kept), ANOVA tables, main-effect signs and p-values, the
   desirability optimum (:mod:`paddydem.desirability`);
4. :func:`verification_table` — runs at the optimum over several seeds, to compare prediction and
   simulation.

Summary dict (``analyse``) per response: ``full`` and ``reduced`` (coefficients, ANOVA records,
``stats``: R2, adj_R2, pred_R2, adeq_precision, CV_pct, ...), ``main_effects`` ({symbol: {coef, p,
sign}}), ``equation_coded``, ``equation_natural``; and ``optimum`` (coded, natural, predictions, d, D).
"""
import itertools
from dataclasses import dataclass

import numpy as np
import pandas as pd

from paddydem import desirability, designs, parameters, rsm, tables


@dataclass(frozen=True)
class Response:
    """One response of a study.

    ``name``: short label (e.g. 'PC'); ``column``: column of responses.csv (e.g.
    'r.power_total_0.9m_kW'); ``unit``; ``goal``: desirability kind ('minimize', 'maximize',
    'target', 'none'); ``importance`` 1..5; ``low``/``high``: desirability limits (None: the observed
    range, Design-Expert's default); ``target`` for 'target' goals.
    """
    name: str
    column: str
    unit: str = ""
    goal: str = "none"
    importance: int = 3
    low: float = None
    high: float = None
    target: float = None


def write_design(path, coded, factors, fixed=None, seed_column="seed", base_seed=1,
                 descriptions=None):
    """Write the design table with one packing seed per replicate of the same factor setting.

    Runs at identical coded settings (e.g. the Box-Behnken centre points) get seeds base_seed,
    base_seed+1, ...; every other run gets base_seed. Returns (table path, csv path).
    """
    coded = np.asarray(coded, float)
    seeds, seen = [], {}
    for row in map(tuple, np.round(coded, 9)):
        seen[row] = seen.get(row, -1) + 1
        seeds.append(base_seed + seen[row])
    fixed = dict(fixed or {})
    fixed.pop(seed_column, None)
    return designs.write_design_table(path, coded, factors, fixed=fixed, descriptions=descriptions,
                                      extra_columns={seed_column: seeds})


def parse_overrides(items):
    """``["NAME=VALUE", ...]`` (command-line ``--set``) as {name: value}: numbers as float,
    True/False as bool, anything else as a string. Names and ranges are checked later, against
    the scene, when the study's table is validated.

    >>> parse_overrides(["front_depth=0.13", "profile=standard", "snapshots=False"])
    {'front_depth': 0.13, 'profile': 'standard', 'snapshots': False}
    >>> parse_overrides(["depth"])
    Traceback (most recent call last):
    ...
    ValueError: --set 'depth': expected NAME=VALUE
    """
    out = {}
    for item in items:
        name, sep, raw = item.partition("=")
        name, raw = name.strip(), raw.strip()
        if not sep or not name.isidentifier() or not raw:
            raise ValueError(f"--set {item!r}: expected NAME=VALUE")
        if raw in ("True", "False"):
            out[name] = raw == "True"
            continue
        try:
            out[name] = float(raw)
        except ValueError:
            out[name] = raw
    return out


def check_overrides(scene, overrides, reserved=None):
    """``overrides`` ({name: value}, from :func:`parse_overrides`) checked against the parameters
    of ``scene`` (``lib/paddydem/specs/<scene>.py``): known names, ranges and kinds (a whole
    number given for an integer parameter becomes an int). ``reserved``: {name: why} for the
    parameters the study sets itself (its factors, its packing seeds). Returns the checked dict;
    a bad item raises ValueError with a one-line message naming it.

    >>> check_overrides("tillage", {"front_depth": 0.13, "frame": 0.0})
    {'front_depth': 0.13, 'frame': 0}
    >>> check_overrides("tillage", {"depth": 0.5})
    Traceback (most recent call last):
    ...
    ValueError: --set depth=0.5: is outside [0.03, 0.3] m (lib/paddydem/specs/tillage.py)
    >>> check_overrides("tillage", {"seed": 3.0}, reserved={"seed": "each run has its own packing"})
    Traceback (most recent call last):
    ...
    ValueError: --set seed: each run has its own packing; it cannot be fixed
    """
    spec = parameters.scene_params(scene)
    out = {}
    for name, value in overrides.items():
        if name in (reserved or {}):
            raise ValueError(f"--set {name}: {reserved[name]}; it cannot be fixed")
        if name not in spec:
            raise ValueError(f"--set {name}: not a parameter of the {scene} scene "
                             f"(lib/paddydem/specs/{scene}.py)")
        if spec[name].kind == "int" and isinstance(value, float) and value.is_integer():
            value = int(value)
        bad = spec[name].check(value)
        if bad:
            raise ValueError(f"--set {name}={value}: {bad} (lib/paddydem/specs/{scene}.py)")
        out[name] = value
    return out


def load(study_dir, responses):
    """design_coded.csv merged with responses.csv (columns renamed to the responses' short names)."""
    design = pd.read_csv(f"{study_dir}/{designs.DESIGN_CODED_CSV}", float_precision="round_trip")
    resp = pd.read_csv(f"{study_dir}/responses.csv")
    missing = [r.column for r in responses if r.column not in resp.columns]
    if missing:
        raise KeyError(f"{study_dir}/responses.csv has no column(s) {', '.join(missing)} "
                       f"(it has: {', '.join(c for c in resp.columns if c.startswith('r.'))})")
    keep = ["description"] + [r.column for r in responses]
    data = design.merge(resp[keep], on="description", how="inner")
    return data.rename(columns={r.column: r.name for r in responses})


def _fit_summary(fit, factors):
    return {"terms": list(fit.coefficients.index),
            "coefficients": {t: float(v) for t, v in fit.coefficients.items()},
            "anova": fit.anova.reset_index().rename(columns={"index": "source"})
                     .replace({np.nan: None}).to_dict(orient="records"),
            "stats": {k: (None if v is None or (isinstance(v, float) and not np.isfinite(v)) else float(v))
                      for k, v in fit.stats.items()},
            "equation_coded": fit.equation_coded(),
            "equation_natural": fit.equation_natural(factors),
            "elimination_log": [(t, float(p)) for t, p in getattr(fit, "elimination_log", []) or []],
            "block_effects": {str(k): float(v) for k, v in fit.block_effects.items()},
            "notes": list(fit.notes)}


def analyse(data, factors, responses, alpha_out=0.1, hierarchical=True, n_starts=64, seed=0,
            reference=None, power_goal=0.8, terms=None, block=None, reduce=True,
            transforms=None, categorical=()):
    """Fits, ANOVA, main effects and desirability optimum of a study; returns (summary, fits).

    ``data``: frame with coded columns (factor symbols) and one column per response short name.
    ``terms``: the starting model, a list of terms for every response or {response: terms}
    (default: the full quadratic); ``block``: a data column of blocks (``rsm.fit``);
    ``reduce``: backward elimination from that model at ``alpha_out`` (False: the model as
    given is the one returned and optimised). ``full`` in the summary is the starting model,
    and each returned fit carries its starting model's fit as ``.starting``.
    ``reference``: {response: {term: coefficient}} of a published model (coded units, e.g. the
    seed's printed equations); each main effect it has then gets ``power`` in the summary
    (``RSMFit.term_power`` of the full quadratic at its residual sd: the chance this design
    finds an effect of the published size, and the repeats of the whole design that reach
    ``power_goal``).
    ``transforms``: {response: :class:`paddydem.transforms.Transform`}: that response is
    fitted as y' = f(y + k) (the equations, ANOVA and residuals in y' units), while its
    observed range, the goals, the optimum's predictions and intervals are in y's own units
    (the inverse of the fit's prediction: for a nonlinear f the median of y there, not its mean).
    The values must lie in the transform's domain (checked by the caller).
    ``categorical``: symbols of two-level categorical factors (coded -1 / +1): no powers of
    them in the default model, and the optimum is searched at each of their level combinations
    (the solutions of all, best first), not between the levels.
    """
    symbols = designs.symbols_of(factors)
    summary, fits = {"n_runs": int(len(data)), "responses": {}}, {}
    transforms = transforms or {}
    for r in responses:
        start = terms.get(r.name) if isinstance(terms, dict) else terms
        start = list(start) if start is not None else \
            rsm.without_categorical_powers(rsm.quadratic_terms(symbols), categorical)
        # the runs' order rides along (residuals against run order)
        d = data[symbols + [r.name] + ([block] if block else [])
                 + (["run_order"] if "run_order" in data.columns else [])].dropna()
        observed = d[r.name].copy()
        tr = transforms.get(r.name)
        if tr is not None and tr.kind != "none":
            d = d.assign(**{r.name: tr.forward(d[r.name])})
        full = rsm.fit(d, r.name, terms=start, symbols=symbols, block=block)
        reduced = (rsm.backward_eliminate(d, r.name, terms=start, alpha_out=alpha_out,
                                          hierarchical=hierarchical, symbols=symbols, block=block)
                   if reduce else full)
        # the model the reduction started from, kept with the result (Pareto chart, report),
        # and the transform its response was fitted in (own_units)
        reduced.starting = full
        reduced.transform = tr if tr is not None and tr.kind != "none" else None
        fits[r.name] = reduced
        effects = {}
        ref = (reference or {}).get(r.name, {})
        for s in symbols:
            if s not in full.terms:
                continue
            coef = float(full.coefficients.get(s, 0.0))
            effects[s] = {"coef": coef, "p": float(full.anova.loc[s, "p"]), "sign": int(np.sign(coef))}
            if s in ref:
                # could our scatter have shown the published effect? (a sign that differs at
                # p 0.9 says nothing if the design had no power for an effect that size)
                pw = full.term_power(s, float(ref[s]))
                effects[s]["power"] = {"reference_coef": float(ref[s]), "se": pw["se"],
                                       "power": pw["power"], "goal": power_goal,
                                       "replicates_for_goal": full.replicates_for_power(
                                           s, float(ref[s]), power=power_goal)}
        summary["responses"][r.name] = {"column": r.column, "unit": r.unit, "n_runs": int(len(d)),
                                        "full": _fit_summary(full, factors),
                                        "reduced": _fit_summary(reduced, factors), "main_effects": effects,
                                        "observed": {"min": float(observed.min()), "max": float(observed.max()),
                                                     "mean": float(observed.mean())}}
        if tr is not None and tr.kind != "none":
            label = tr.label(r.name)
            summary["responses"][r.name]["transform"] = {"kind": tr.kind, "lambda": tr.lam,
                                                         "k": tr.k, "label": label}
            for part in ("full", "reduced"):
                for eq in ("equation_coded", "equation_natural"):
                    text = summary["responses"][r.name][part][eq]
                    if text.startswith(f"{r.name} ="):
                        summary["responses"][r.name][part][eq] = label + text[len(r.name):]
    goals = []
    for r in responses:
        if r.goal == "none":
            continue
        obs = summary["responses"][r.name]["observed"]
        goals.append(desirability.Goal(r.name, r.goal, obs["min"] if r.low is None else r.low,
                                       obs["max"] if r.high is None else r.high, target=r.target,
                                       importance=r.importance))
    if goals:
        predictors = {name: own_units(f) for name, f in fits.items()}
        cat = [i for i, sym in enumerate(symbols) if sym in set(categorical)]
        found = []
        for levels in itertools.product((-1.0, 1.0), repeat=len(cat)):
            bounds = [(-1.0, 1.0)] * len(symbols)
            for i, lev in zip(cat, levels):
                bounds[i] = (lev, lev)
            if len(cat) == len(symbols):
                # nothing free to search: score the level combination itself
                found.append(desirability.evaluate([lo for lo, _ in bounds], predictors, goals,
                                                   factors=factors))
            else:
                found.append(desirability.optimize(predictors, goals, bounds, n_starts=n_starts,
                                                   seed=seed, factors=factors))
        best = max(found, key=lambda b: b.D if np.isfinite(b.D) else -1.0)
        every = sorted((x for b in found for x in (b.solutions or [b])),
                       key=lambda x: -(x.D if np.isfinite(x.D) else -1.0))
        summary["optimum"] = {"coded": {k: float(v) for k, v in best.coded.items()},
                              "natural": {k: float(v) for k, v in (best.natural or {}).items()},
                              "predictions": {k: float(v) for k, v in best.predictions.items()},
                              "d": {k: float(v) for k, v in best.d.items()}, "D": float(best.D),
                              "goals": [g.__dict__ for g in goals],
                              # the distinct local optima, best first (Design-Expert's list)
                              "solutions": desirability.table(every, n=10).to_dict(orient="records")}
        # Design-Expert's point prediction at the selected solution: the 95 % CI of the mean
        # and the PI of one new run per response (what a confirmation run is judged against)
        x0 = [best.coded[sym] for sym in symbols]
        summary["optimum"]["intervals"] = {name: _interval(f, x0) for name, f in fits.items()}
        notes = optimum_notes(fits, goals, float(best.D))
        if notes:
            summary["optimum"]["notes"] = notes
    return summary, fits


def own_units(fit):
    """``fit.predict`` in its response's own units: through the inverse of the transform the
    response was fitted in (``fit.transform``, set by :func:`analyse`), else as it is."""
    tr = getattr(fit, "transform", None)
    if tr is None:
        return fit.predict
    return lambda X: tr.inverse(fit.predict(X))


def _interval(fit, x0):
    """The point prediction at coded ``x0`` (``RSMFit.confirmation``, one new run): predicted,
    its 95 % CI and PI [response unit], read back through the fit's transform (endpoints in
    order; ``se_*`` stay in the fitted units)."""
    c = {k: float(v) for k, v in fit.confirmation(x0, n=1).items()
         if k in ("predicted", "se_mean", "se_pred", "ci_low", "ci_high", "pi_low", "pi_high",
                  "df", "level")}
    tr = getattr(fit, "transform", None)
    if tr is not None:
        for lo, hi in (("ci_low", "ci_high"), ("pi_low", "pi_high")):
            a, b = float(tr.inverse(c[lo], edge=True)), float(tr.inverse(c[hi], edge=True))
            c[lo], c[hi] = (a, b) if tr.increasing else (b, a)
        c["predicted"] = float(tr.inverse(c["predicted"]))
        c["scale"] = tr.label()
    return c


def optimum_notes(fits, goals, D):
    """Why an optimum says little: [text] for D = 0 (no point meets every goal's limits, the
    point listed is any point) and for each goal whose kept model has no term (flat: its
    desirability is the same everywhere, it does not steer the optimum)."""
    notes = []
    if D <= 0.0:
        notes.append("D = 0 everywhere searched: no point of the region meets every goal's "
                     "limits, so the point listed is arbitrary (widen a goal's LOW:HIGH)")
    for g in goals:
        if not fits[g.name].terms:
            notes.append(f"{g.name}: the kept model has no term (flat at its mean): it does "
                         "not steer the optimum")
    return notes


def verification_table(path, factors, natural_point, fixed=None, seeds=(11, 12, 13), prefix="verify"):
    """A table of runs at one natural point, one per seed (verification of the optimum)."""
    rows, columns = [], ["description", "seed"] + [f.name for f in factors] + sorted(fixed or {})
    for s in seeds:
        row = {"description": f"{prefix}_s{s}", "seed": int(s)}
        row.update({f.name: float(natural_point[f.name]) for f in factors})
        row.update(fixed or {})
        rows.append(row)
    return tables.write(path, columns, rows, comment="verification runs at the desirability optimum")


def power_law_exponents(data, response, log_columns, linear_columns=()):
    """Exponents of a power-law response, ``y = C * prod(x_i ** b_i) * exp(sum(c_j z_j))``, by OLS
    on ln y: how a response scales with rates (e.g. shaft power with rotation and forward speed:
    an exponent of 1 in the rotation speed is a torque that does not depend on it, 2 one that
    rises in proportion, as throwing soil at the blade tip speed does).

    ``data``: one row per run; ``log_columns`` enter by their log, ``linear_columns`` as they are
    (e.g. a coded factor). Returns {"n", "R2", "exponents": {column: {"b", "se"}}} [-] (a linear
    column's b is per unit of that column).

    >>> w = np.array([240.0, 270, 300, 240, 300]); v = np.array([0.6, 0.9, 1.2, 1.2, 0.6])
    >>> d = pd.DataFrame({"w": w, "v": v, "P": 3e-4 * w ** 2 * v ** 0.5})
    >>> e = power_law_exponents(d, "P", ["w", "v"])["exponents"]
    >>> round(e["w"]["b"], 6), round(e["v"]["b"], 6)
    (2.0, 0.5)
    """
    import statsmodels.api as sm
    d = data[[response, *log_columns, *linear_columns]].dropna()
    if (d[[response, *log_columns]] <= 0).any().any():
        raise ValueError(f"power_law_exponents: {response} and {list(log_columns)} must be > 0")
    X = pd.DataFrame({c: np.log(d[c].astype(float)) for c in log_columns})
    for c in linear_columns:
        X[c] = d[c].astype(float)
    res = sm.OLS(np.log(d[response].astype(float)), sm.add_constant(X, has_constant="add")).fit()
    return {"n": int(len(d)), "R2": float(res.rsquared),
            "exponents": {c: {"b": float(res.params[c]), "se": float(res.bse[c])}
                          for c in [*log_columns, *linear_columns]}}
