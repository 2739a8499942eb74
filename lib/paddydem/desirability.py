"""Multi-response optimisation by desirability functions (Derringer & Suich 1980), as Design-Expert
(Stat-Ease) does it: one-sided and two-sided d-functions with shape weights, an
importance-weighted geometric mean D, and a multi-start numerical search for the maximum of D.

Plain Python (numpy, scipy, pandas); importable without YADE.

Which goals enter D
-------------------
Stat-Ease's documentation ("Desirability Details", statease.com/docs/latest/contents/optimization/
desirability-details/) says: "The d_i for 'in range' are included in the product of the
desirability function D, but are not counted in determining n in the formula D = (prod d_i)^(1/n)",
and ("Importance") D = (prod d_i^r_i)^(1/sum r_i) with importances r_i = 1..5 (+ to +++++). So an
'in range' goal (the default for factors) is a constraint: d = 1 inside its limits, 0 outside,
multiplying D without changing its value inside. That is the default here
(``include_in_range=False``); we take it that the in-range goals' importances are likewise left out
of sum r_i (the page states this for n; for importances it is our reading). With
``include_in_range=True`` in-range goals count like any other goal (d_i^r_i in the product, r_i in
the sum): inside the feasible region D_incl = D_excl^(S/(S+R)) (S, R the summed importances of the
other and of the in-range goals), a monotone map, so the argmax is the same either way -- only the
reported value of D differs. 'none' goals never enter.

Design-Expert also softens the zero plateaus with a vanishing "tail" during its search; here the
numerical search minimises -log D with a floor plus a distance-outside-limits penalty (see
:func:`optimize`), and every candidate is finally scored with the exact D.

References
----------
* Derringer, G. & Suich, R. (1980) Simultaneous optimization of several response variables.
  J. Quality Technology 12(4):214-219.
* Montgomery, D. C. Design and Analysis of Experiments (Wiley), multiple-response optimisation by
  desirability; Myers, Montgomery & Anderson-Cook, Response Surface Methodology (Wiley).
* Stat-Ease, Design-Expert documentation: Desirability Details, Importance, Weight.
"""
import math
import numbers
import string
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import optimize as _scipy_optimize
from scipy.stats import qmc

from .designs import symbols_of, to_natural

__all__ = ["Goal", "GOAL_KINDS", "WEIGHT_RANGE", "IMPORTANCE_RANGE", "desirability", "overall_desirability",
           "desirabilities", "DesirabilityResult", "optimize", "evaluate", "table"]

GOAL_KINDS = ("minimize", "maximize", "target", "in_range", "none")
#: Allowed shape weights (Design-Expert: 0.1 to 10; 1 = linear ramp).
WEIGHT_RANGE = (0.1, 10.0)
#: Allowed importances (Design-Expert: 1 to 5, '+' to '+++++'; default 3).
IMPORTANCE_RANGE = (1, 5)
#: Desirability floor inside log D during the numerical search (exact D is reported).
LOG_FLOOR = 1e-10


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True)
class Goal:
    """Goal for one response (or one factor, named by symbol or name) [units of that variable].

    ``kind``: 'minimize' (``low`` = best, ``high`` = worst acceptable), 'maximize' (``low`` = worst
    acceptable, ``high`` = best), 'target' (``low`` < ``target`` < ``high``), 'in_range' (a
    constraint: d = 1 on [low, high], 0 outside; either limit may be None = unbounded), 'none'
    (reported, not optimised). ``weight``: shape exponent of the ramp, 0.1..10 (1 linear, > 1
    stricter near the goal); for 'target' ``weight_low`` / ``weight_high`` shape the two sides
    (default ``weight``). ``importance``: integer 1..5 (default 3), the exponent r_i in D.

    >>> g = Goal('M', 'maximize', 89.72, 95.96, importance=5)
    >>> g.counts, g.weight
    (True, 1.0)
    >>> Goal('M', 'maximize', 89.72, 95.96, importance=6)
    Traceback (most recent call last):
    ...
    ValueError: Goal 'M': importance must be an integer from 1 to 5, got 6
    """
    name: str
    kind: str
    low: float = None
    high: float = None
    target: float = None
    weight: float = 1.0
    weight_low: float = None
    weight_high: float = None
    importance: int = 3

    def __post_init__(self):
        label = f"Goal {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Goal.name must be a non-empty string, got {self.name!r}")
        if self.kind not in GOAL_KINDS:
            raise ValueError(f"{label}: kind must be one of {', '.join(GOAL_KINDS)}; got {self.kind!r}")
        if (isinstance(self.importance, bool) or not isinstance(self.importance, numbers.Integral)
                or not IMPORTANCE_RANGE[0] <= self.importance <= IMPORTANCE_RANGE[1]):
            raise ValueError(f"{label}: importance must be an integer from {IMPORTANCE_RANGE[0]} to "
                             f"{IMPORTANCE_RANGE[1]}, got {self.importance!r}")
        for name in ("weight", "weight_low", "weight_high"):
            value = getattr(self, name)
            if value is None and name != "weight":
                continue
            if not _is_number(value) or not WEIGHT_RANGE[0] <= value <= WEIGHT_RANGE[1]:
                raise ValueError(f"{label}: {name} must be a number from {WEIGHT_RANGE[0]} to {WEIGHT_RANGE[1]}, "
                                 f"got {value!r}")
        if self.kind == "none":
            return
        for name in ("low", "high"):
            value = getattr(self, name)
            if value is None and self.kind == "in_range":
                continue
            if not _is_number(value) or not math.isfinite(value):
                raise ValueError(f"{label}: {name} must be a finite number for a {self.kind!r} goal, got {value!r}")
        if self.low is not None and self.high is not None and not self.low < self.high:
            raise ValueError(f"{label}: low must be less than high, got low={self.low!r}, high={self.high!r}")
        if self.kind == "target":
            if not _is_number(self.target) or not self.low < self.target < self.high:
                raise ValueError(f"{label}: target must be a number strictly between low={self.low!r} and "
                                 f"high={self.high!r}, got {self.target!r}")
        elif self.target is not None:
            raise ValueError(f"{label}: target is only used by a 'target' goal, got target={self.target!r}")

    @property
    def counts(self):
        """True for goals that enter D with their importance (minimize, maximize, target)."""
        return self.kind in ("minimize", "maximize", "target")


def desirability(y, goal):
    """Individual desirability d in [0, 1] of value(s) ``y`` [units of the goal] (vectorised;
    NaN stays NaN). Derringer & Suich (1980) with Design-Expert's names:

    * maximize: 0 for y <= low, ((y - low)/(high - low))^w between, 1 for y >= high;
    * minimize: 1 for y <= low, ((high - y)/(high - low))^w between, 0 for y >= high;
    * target: ((y - low)/(T - low))^w_low up to T, ((high - y)/(high - T))^w_high after, 0 outside;
    * in_range: 1 on [low, high], 0 outside; none: 1.

    >>> desirability([10.5, 16.55, 22.6, 30.0], Goal('PC', 'minimize', 10.5, 22.6)).tolist()
    [1.0, 0.5, 0.0, 0.0]
    >>> desirability(5.0, Goal('y', 'target', 0.0, 20.0, target=10.0, weight_low=2.0))
    0.25
    """
    y = np.asarray(y, dtype=float)
    low, high = goal.low, goal.high
    with np.errstate(invalid="ignore"):
        if goal.kind == "none":
            d = np.ones_like(y)
        elif goal.kind == "maximize":
            d = np.clip((y - low) / (high - low), 0.0, 1.0) ** goal.weight
        elif goal.kind == "minimize":
            d = np.clip((high - y) / (high - low), 0.0, 1.0) ** goal.weight
        elif goal.kind == "target":
            w_low = goal.weight if goal.weight_low is None else goal.weight_low
            w_high = goal.weight if goal.weight_high is None else goal.weight_high
            below = np.clip((y - low) / (goal.target - low), 0.0, 1.0) ** w_low
            above = np.clip((high - y) / (high - goal.target), 0.0, 1.0) ** w_high
            d = np.where(y <= goal.target, below, above)
        else:                                                          # in_range
            lo = -np.inf if low is None else low
            hi = np.inf if high is None else high
            d = ((y >= lo) & (y <= hi)).astype(float)
    d = np.where(np.isnan(y), np.nan, d)
    return d if d.ndim else float(d)


def _violation(y, goal):
    """Distance outside a goal's acceptable limits, in units of (high - low); 0 when acceptable."""
    y = np.asarray(y, dtype=float)
    if goal.kind == "none":
        return np.zeros_like(y)
    lo = -np.inf if goal.low is None else goal.low
    hi = np.inf if goal.high is None else goal.high
    scale = (hi - lo) if np.isfinite(hi - lo) else max(abs(lo if np.isfinite(lo) else hi), 1.0)
    if goal.kind == "maximize":
        hi = np.inf
    elif goal.kind == "minimize":
        lo = -np.inf
    return (np.maximum(lo - y, 0.0) + np.maximum(y - hi, 0.0)) / scale


def overall_desirability(d_values, importances=None, constraints=()):
    """Overall desirability D = (prod d_i^r_i)^(1 / sum r_i) (importance-weighted geometric mean,
    Derringer & Suich 1980; Design-Expert), times the product of ``constraints`` (d of 'in range'
    goals, which Design-Expert multiplies in without counting them in the exponent).

    ``d_values``: sequence of m arrays (or scalars) of the same shape; ``importances``: m numbers
    (default all equal, giving the plain geometric mean). Any d_i = 0 gives D = 0.

    >>> overall_desirability([0.5, 0.8])                      # sqrt(0.4)
    0.6324555320336759
    >>> overall_desirability([0.5, 0.8], importances=[3, 5])  # (0.5^3 0.8^5)^(1/8)
    0.6707257712003314
    """
    d = [np.asarray(v, dtype=float) for v in d_values]
    c = [np.asarray(v, dtype=float) for v in constraints]
    if not d and not c:
        raise ValueError("overall_desirability needs at least one desirability value")
    r = np.ones(len(d)) if importances is None else np.asarray(importances, dtype=float)
    if r.shape != (len(d),) or (r <= 0).any():
        raise ValueError(f"importances must be {len(d)} positive numbers, got {importances!r}")
    shape = np.broadcast_shapes(*(v.shape for v in d + c))
    if d:
        with np.errstate(divide="ignore"):
            log_d = sum(r_i * np.log(np.clip(d_i, 0.0, 1.0)) for r_i, d_i in zip(r, d)) / r.sum()
        D = np.exp(log_d)
        nan = np.logical_or.reduce([np.isnan(d_i) for d_i in d] + [np.zeros(shape, bool)])
        D = np.where(nan, np.nan, D)
    else:
        D = np.ones(shape)
    for c_i in c:
        D = D * c_i
    D = np.broadcast_to(D, shape)
    return D.copy() if D.ndim else float(D)


def desirabilities(values, goals, include_in_range=False):
    """Individual d of every goal and the overall D for ``values`` ({goal name: array}).

    'none' goals get d = 1 and do not enter D; 'in_range' goals are constraints (Design-Expert)
    unless ``include_in_range`` (see the module docstring). Returns ({name: d}, D).

    >>> goals = [Goal('PC', 'minimize', 10.5, 22.6, importance=3), Goal('M', 'maximize', 89.72, 95.96, importance=5)]
    >>> d, D = desirabilities({'PC': 17.4, 'M': 95.3}, goals)
    >>> round(d['PC'], 4), round(d['M'], 4), round(D, 4)
    (0.4298, 0.8942, 0.6794)
    """
    d = {g.name: desirability(values[g.name], g) for g in goals}
    counted = [g for g in goals if g.counts or (include_in_range and g.kind == "in_range")]
    constraints = [d[g.name] for g in goals if g.kind == "in_range" and not include_in_range]
    if not counted and not constraints:
        raise ValueError("no goal enters the overall desirability: give at least one goal other than 'none'")
    D = overall_desirability([d[g.name] for g in counted], [g.importance for g in counted], constraints)
    return d, D


@dataclass
class DesirabilityResult:
    """One point of the factor space and its scores.

    ``coded``: {symbol: coded value [-]}; ``natural``: {factor name: natural value [unit]} (None
    without factors); ``predictions``: {response: predicted value}; ``d``: {goal name: d};
    ``D``: overall desirability; ``starts``: number of local searches behind this result
    (0 for :func:`evaluate`); ``solutions``: the distinct local optima found, best first
    (:func:`optimize` only; feed to :func:`table`).
    """
    coded: dict
    natural: dict
    predictions: dict
    d: dict
    D: float
    starts: int = 0
    solutions: list = field(default_factory=list, repr=False)


class _Problem:
    """Predictors + goals + factor naming, scored on (n, k) arrays of coded points."""

    def __init__(self, predictors, goals, k, factors, include_in_range):
        if factors is not None and len(factors) != k:
            raise ValueError(f"{len(factors)} factors for {k} factor bounds")
        self.k = k
        self.factors = factors
        self.symbols = symbols_of(factors) if factors is not None else list(string.ascii_uppercase[:k])
        self.names = [f.name for f in factors] if factors is not None else list(self.symbols)
        if factors is not None:
            self.centres = np.array([f.centre for f in factors])
            self.half_ranges = np.array([f.half_range for f in factors])
            self.lows = np.array([float(f.low) for f in factors])
            self.highs = np.array([float(f.high) for f in factors])
        self.predictors = dict(predictors)
        self.goals = list(goals)
        self.include_in_range = include_in_range
        seen = set()
        for g in self.goals:
            if not isinstance(g, Goal):
                raise TypeError(f"goals must be Goal objects, got {g!r}")
            if g.name in seen:
                raise ValueError(f"two goals for {g.name!r}")
            seen.add(g.name)
            if g.name not in self.predictors and self._factor_index(g.name) is None:
                raise ValueError(f"goal {g.name!r} names neither a response ({sorted(self.predictors)}) "
                                 f"nor a factor ({self.symbols} / {self.names})")
        if not any(g.kind != "none" for g in self.goals):
            raise ValueError("give at least one goal other than 'none'")

    def _factor_index(self, name):
        for j, (s, n) in enumerate(zip(self.symbols, self.names)):
            if name in (s, n):
                return j
        return None

    def values(self, X):
        """Predictions and factor values of the (n, k) coded points X."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        predictions = {}
        for name, predictor in self.predictors.items():
            out = np.asarray(predictor(X), dtype=float).reshape(-1)
            predictions[name] = np.broadcast_to(out, (len(X),)).astype(float)
        natural = X
        if self.factors is not None:       # linear decoding (fast), exact at coded -1 and +1
            natural = self.centres[None, :] + self.half_ranges[None, :] * X
            natural = np.where(X == -1.0, self.lows[None, :], np.where(X == 1.0, self.highs[None, :], natural))
        values = dict(predictions)
        for g in self.goals:
            j = self._factor_index(g.name)
            if g.name not in predictions and j is not None:
                values[g.name] = natural[:, j]
        return predictions, values

    def score(self, X):
        predictions, values = self.values(X)
        d, D = desirabilities(values, self.goals, self.include_in_range)
        return predictions, values, d, np.asarray(D, dtype=float).reshape(-1)

    def objective(self, x):
        """Smooth-ish search objective: -log D (floored) plus a distance-outside-limits penalty."""
        _, values = self.values(x[None, :])
        total_r, log_sum, penalty = 0.0, 0.0, 0.0
        for g in self.goals:
            if g.kind == "none":
                continue
            d = desirability(values[g.name][0], g)
            if not np.isfinite(d):
                return 1e6
            log_d = math.log(max(d, LOG_FLOOR))
            if g.counts or self.include_in_range:
                total_r += g.importance
                log_sum += g.importance * log_d
            else:
                log_sum += log_d                                  # constraint: 0 inside, floor outside
            penalty += 100.0 * float(_violation(values[g.name][0], g))
        return -(log_sum / total_r if total_r else log_sum) + penalty

    def result(self, x, starts=0):
        x = np.asarray(x, dtype=float).reshape(1, -1)
        predictions, _, d, D = self.score(x)
        coded = {s: float(v) for s, v in zip(self.symbols, x[0])}
        natural = None
        if self.factors is not None:
            natural = {n: float(v) for n, v in zip(self.names, to_natural(x, self.factors)[0])}
        return DesirabilityResult(coded=coded, natural=natural,
                                  predictions={k: float(v[0]) for k, v in predictions.items()},
                                  d={k: float(np.asarray(v).reshape(-1)[0]) for k, v in d.items()},
                                  D=float(D[0]), starts=starts)


def _bounds(factor_bounds_coded, factors):
    if factor_bounds_coded is None:
        if factors is None:
            raise ValueError("give factor_bounds_coded or factors (the number of factors is unknown)")
        factor_bounds_coded = [(-1.0, 1.0)] * len(factors)
    bounds = np.array([(float(lo), float(hi)) for lo, hi in factor_bounds_coded])
    # lo == hi holds a factor there (a categorical factor at one of its levels)
    if bounds.ndim != 2 or not (bounds[:, 0] <= bounds[:, 1]).all() or \
            not (bounds[:, 0] < bounds[:, 1]).any():
        raise ValueError(f"factor_bounds_coded must be (lo, hi) pairs with lo <= hi, one at least "
                         f"with lo < hi, got {factor_bounds_coded!r}")
    return bounds


def _grid(bounds, k):
    """A dense grid over the ``k`` free factors (lo < hi) of ``bounds``; held ones at lo."""
    points = {1: 201, 2: 61, 3: 31}[k]
    axes = [np.linspace(lo, hi, points) if hi > lo else np.array([lo]) for lo, hi in bounds]
    return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)


def _distinct(points, scores, min_distance, limit=None):
    """Indices of up to ``limit`` points, best score first, skipping any point within
    ``min_distance`` (max-norm, coded units) of a better kept one."""
    order = np.argsort(-scores, kind="stable")
    kept = []
    for i in order:
        if kept and np.min(np.max(np.abs(points[kept] - points[i]), axis=1)) <= min_distance:
            continue
        kept.append(i)
        if limit is not None and len(kept) >= limit:
            break
    return kept


#: [coded, max-norm] solutions closer than this are one optimum: L-BFGS-B polishes a flat top
#: from different starts to points ~0.006 apart (Derringer-Suich's tread compound: ten "best
#: solutions" within 0.006 of each other, 2026-12-25)
DISTINCT = 0.05


def optimize(predictors, goals, factor_bounds_coded=None, n_starts=64, seed=0, factors=None,
             include_in_range=False, min_distance=DISTINCT):
    """Maximise the overall desirability D over a box in coded factor space (Design-Expert's
    numerical optimisation).

    ``predictors``: {response name: callable taking an (n, k) array of coded factor values
    [-] and returning n predictions}. ``goals``: :class:`Goal` objects for responses and,
    optionally, for factors (named by symbol or by name; factor goals are in natural units when
    ``factors`` are given, else in coded units; symbols default to 'A', 'B', ...).
    ``factor_bounds_coded``: k (lo, hi) pairs [-] (default (-1, 1) for each of ``factors``;
    lo == hi holds that factor there).

    Search: ``n_starts`` Latin-hypercube starts (scipy.stats.qmc, ``seed``) plus the box centre,
    each polished by L-BFGS-B on -log D (floored at :data:`LOG_FLOOR`) plus a penalty on the
    distance outside every goal's limits; for up to 3 free factors a dense grid (201, 61^2 or 31^3 points) is
    scored too and its best points are polished as extra starts, so the answer does not hinge on
    the random starts. Every polished candidate is scored with the exact D (the grid's points
    only start the polish: L-BFGS-B ends no worse than it starts); the best is returned, with
    the distinct local optima (coded max-norm distance > ``min_distance``) in ``.solutions``.
    """
    bounds = _bounds(factor_bounds_coded, factors)
    k = len(bounds)
    problem = _Problem(predictors, goals, k, factors, include_in_range)
    lo, hi = bounds[:, 0], bounds[:, 1]
    starts = [lo + (hi - lo) * qmc.LatinHypercube(d=k, seed=seed).random(n_starts)] if n_starts else []
    starts.append(((lo + hi) / 2)[None, :])
    candidates, grid_scores = [], None
    free = hi > lo
    if int(free.sum()) <= 3:
        grid = _grid(bounds, int(free.sum()))
        grid_scores = problem.score(grid)[3]
        grid_scores = np.where(np.isnan(grid_scores), -1.0, grid_scores)
        best_grid = _distinct(grid, grid_scores, 0.1 * float(np.min((hi - lo)[free])), limit=8)
        starts.append(grid[best_grid])
    starts = np.vstack(starts)
    for x0 in starts:
        fit = _scipy_optimize.minimize(problem.objective, x0, method="L-BFGS-B", bounds=list(map(tuple, bounds)))
        candidates.append(np.clip(fit.x, lo, hi)[None, :])
    candidates = np.vstack(candidates)
    scores = problem.score(candidates)[3]
    scores = np.where(np.isnan(scores), -1.0, scores)
    # tie-break equal D (e.g. all zero) by the search objective
    tie = np.array([-problem.objective(x) for x in candidates])
    key = scores + 1e-12 * (tie - tie.min()) / (np.ptp(tie) + 1.0)
    kept = _distinct(candidates, key, min_distance)
    solutions = [problem.result(candidates[i], starts=len(starts)) for i in kept]
    best = solutions[0]
    best.solutions = solutions
    return best


def evaluate(point_coded, predictors, goals, factors=None, include_in_range=False):
    """Score one point [coded units] -- e.g. a paper's own optimum -- exactly as :func:`optimize`
    scores its candidates. ``point_coded``: {symbol: value} or a length-k sequence in factor order.

    >>> res = evaluate([0.5], {'y': lambda X: 10 * X[:, 0]}, [Goal('y', 'maximize', 0.0, 10.0)])
    >>> res.predictions, res.d, res.D
    ({'y': 5.0}, {'y': 0.5}, 0.5)
    """
    if isinstance(point_coded, dict):
        k = len(factors) if factors is not None else len(point_coded)
        symbols = symbols_of(factors) if factors is not None else list(string.ascii_uppercase[:k])
        if set(point_coded) != set(symbols):
            raise ValueError(f"point_coded keys {sorted(point_coded)} must be the factor symbols {symbols}")
        x = np.array([float(point_coded[s]) for s in symbols])
    else:
        x = np.asarray(point_coded, dtype=float).reshape(-1)
    problem = _Problem(predictors, goals, len(x), factors, include_in_range)
    return problem.result(x, starts=0)


def table(results, n=10, min_distance=DISTINCT):
    """The best ``n`` distinct solutions as a DataFrame, like Design-Expert's solutions list:
    ``number``, coded columns (by symbol), natural columns (by factor name, when known), one
    column per prediction, ``desirability``, ``selected`` (True on the best row).

    ``results``: a :class:`DesirabilityResult` from :func:`optimize` (its ``solutions`` are used)
    or a list of results.
    """
    if isinstance(results, DesirabilityResult):
        results = results.solutions or [results]
    results = list(results)
    if not results:
        return pd.DataFrame()
    points = np.array([list(r.coded.values()) for r in results])
    scores = np.array([r.D if np.isfinite(r.D) else -1.0 for r in results])
    kept = _distinct(points, scores, min_distance, limit=n)
    rows = []
    for number, i in enumerate(kept, start=1):
        r = results[i]
        row = {"number": number}
        # a factor named like a symbol (coded columns called A, B, C) would hide its coded value
        clash = set(r.coded) & set(r.natural or {})
        row.update({f"coded_{k}" if k in clash else k: v for k, v in r.coded.items()})
        row.update(r.natural or {})
        row.update(r.predictions)
        row["desirability"] = r.D
        row["selected"] = number == 1
        rows.append(row)
    return pd.DataFrame(rows)
