"""One local model of both calibration tests, and the point that meets both targets.

The calibration pins its knobs in turn: the shear the soil modulus and soil-soil friction, the
angle surface energy and the rolling frictions. That works while each test feels only its own
knobs. It stops working where they share one: at the 26 deg study's coupling point (friction
0.99) only soil-soil rolling friction moved the heap, and rolling friction strengthens the shear
too (data/calibration/se_sweep_standard_2026-12-18, rolling_sw_standard_2026-12-18), so each
test's round undid the other's. This module solves the two together: a local linear model of the
heap angle and of the shear strength at each stress in the same knobs, fitted to every run
measured near the point, and the knobs that bring all of them nearest their targets, each error
counted in units of its tolerance.

Coordinates: ``x`` is a vector over the knobs in a fixed order, in model units (the log of a
knob that acts by its log, e.g. the soil modulus factor). Plain numpy / scipy, no YADE.
"""
import math

import numpy as np

from paddydem import designs, heap

__all__ = ["corner_points", "LocalLinear", "fit_local_linear", "ShearLocal", "solve_joint",
           "joint_score", "pooled_rounds"]


def corner_points(centre, half_steps):
    """The points of a two-level resolution III design around ``centre``: the Plackett-Burman
    rows (``designs.plackett_burman``; for 3 knobs the 4-run half fraction of the 2^3) scaled by
    ``half_steps``. Every main effect is estimated from all the points, independently of the
    others; the centre's own runs add the intercept's replicates.

    >>> corner_points([0.0, 1.0, 10.0], [1.0, 0.5, 2.0]).tolist()
    [[1.0, 1.5, 8.0], [-1.0, 1.5, 12.0], [1.0, 0.5, 12.0], [-1.0, 0.5, 8.0]]
    """
    c = np.asarray(centre, float)
    h = np.asarray(half_steps, float)
    if c.shape != h.shape or c.ndim != 1:
        raise ValueError("corner_points: centre and half_steps must be vectors of one length")
    if np.any(h <= 0):
        raise ValueError(f"corner_points: every half step must be > 0, got {h.tolist()}")
    return c + designs.plackett_burman(len(c)) * h


class LocalLinear:
    """A least-squares plane ``y = b0 + b . (x - centre)`` and its 95 % confidence band.

    Attributes: ``centre``, ``coef`` (b0 first) [response; response per model unit], ``se``
    (standard errors of ``coef``), ``residual_sd``, ``n`` observations, ``dof`` (n - p)."""

    def __init__(self, centre, coef, cov_unscaled, residual_sd, n):
        self.centre = np.asarray(centre, float)
        self.coef = np.asarray(coef, float)
        self._cu = np.asarray(cov_unscaled, float)
        self.residual_sd = float(residual_sd)
        self.n = int(n)
        self.dof = self.n - len(self.coef)
        self.se = self.residual_sd * np.sqrt(np.diag(self._cu))

    def _row(self, x):
        d = np.asarray(x, float)[: len(self.centre)] - self.centre
        return np.concatenate([[1.0], d])

    def __call__(self, x):
        return float(self._row(x) @ self.coef)

    def ci95(self, x):
        """Half width of the 95 % CI of the plane's mean at ``x`` (Student t, ``dof``)."""
        r = self._row(x)
        return float(heap.t975(self.dof) * self.residual_sd * math.sqrt(r @ self._cu @ r))

    def as_dict(self, names=None):
        names = names or [f"x{i}" for i in range(len(self.centre))]
        return {"centre": dict(zip(names, self.centre.tolist())),
                "intercept": float(self.coef[0]), "intercept_se": float(self.se[0]),
                "slopes": dict(zip(names, self.coef[1:].tolist())),
                "slopes_se": dict(zip(names, self.se[1:].tolist())),
                "residual_sd": self.residual_sd, "n": self.n}


def fit_local_linear(xs, ys, centre):
    """Ordinary least squares of ``ys`` on the knobs ``xs`` (rows) about ``centre``.

    Needs more observations than coefficients and the points spanning every knob (a design such
    as ``corner_points`` plus the centre's runs).

    >>> xs = [[1, 1], [-1, 1], [1, -1], [-1, -1], [0, 0], [0, 0]]
    >>> ys = [3 + 2 * a - b for a, b in xs]
    >>> ys[4] += 0.1; ys[5] -= 0.1
    >>> f = fit_local_linear(xs, ys, [0, 0])
    >>> [round(v, 6) for v in f.coef], round(f(([0.5, 0.0])), 6)
    ([3.0, 2.0, -1.0], 4.0)
    """
    X = np.asarray(xs, float)
    y = np.asarray(ys, float)
    c = np.asarray(centre, float)
    if X.ndim != 2 or X.shape[0] != len(y) or X.shape[1] != len(c):
        raise ValueError("fit_local_linear: xs must be (n, k) with k = len(centre), ys length n")
    A = np.column_stack([np.ones(len(y)), X - c])
    if len(y) <= A.shape[1]:
        raise ValueError(f"fit_local_linear: {len(y)} observations for {A.shape[1]} coefficients")
    if np.linalg.matrix_rank(A) < A.shape[1]:
        raise ValueError("fit_local_linear: the points do not span every knob")
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    sd = math.sqrt(float(res @ res) / (len(y) - A.shape[1]))
    return LocalLinear(c, coef, np.linalg.inv(A.T @ A), sd, len(y))


class ShearLocal:
    """Strength at each stress [Pa]: a wide model of the shear knobs, corrected locally, with
    one factor per packing.

    ``base(x)`` -> strengths [Pa per stress] is the shear stage's corners' model, a fit over a
    wide box of the knobs it varied (the soil modulus and friction), measured on one packing
    (the shear's seed) and at other loose-soil values (the screening's centres). The runs near
    the point correct it by a multiplicative model fitted to all of them at once (least
    squares on the log)::

        tau_ij = base_j(x_i) * exp(a_j + b_j . (x_i - centre)[knobs] + delta_s(i))

    ``a_j`` [-] an offset per stress (the loose-soil values the base was not measured at),
    ``b_j`` [-/model unit] a relative slope per stress and knob in ``knobs`` (indices into
    ``x``; the knobs the base does not have, and its own knobs where it errs locally; per
    stress, as rolling friction adds +77 / +50 / +58 kPa per unit at 50 / 100 / 150 kPa,
    data/calibration/shear_rolling_standard_2026-12-17d), and ``delta_s`` [-] one factor per
    packing seed, shared by the stresses and knobs (the first seed's is 0): a packing makes
    the whole strength stronger or weaker by one factor, so the log keeps the factor apart
    from the knobs' effect (with a relative offset, 1 + a + delta, their product leaks into
    both). The seed factor is why: with packings keyed on their seed, one seed's
    packing is stronger or weaker by the same few per cent wherever it runs (the 26 deg study
    of 2026-12-20: seeds 2-8 are 2-15 % weaker than seed 1, whose packing the shear stage ran
    on), and a plane without it reads a point's seeds as the knobs' effect.

    The model's strength (``__call__``) is the mean over ``population`` (seeds; default every
    seed seen) of the packings' strengths: what the check on those seeds measures."""

    def __init__(self, base, knobs, centre, obs, population=None):
        """``obs``: (x, per-stress strengths [Pa] (NaN where a stress did not run), seed) of
        every run; a 2-tuple is a run on one common seed."""
        self.base = base
        self.knobs = list(knobs)
        self.centre = np.asarray(centre, float)
        rows = []
        for o in obs:
            x, taus = np.asarray(o[0], float), np.asarray(o[1], float)
            seed = o[2] if len(o) > 2 else None
            b = np.asarray(base(x), float)
            for j in np.flatnonzero(np.isfinite(taus)):
                rows.append((x, j, seed, math.log(taus[j] / b[j])))
        if not rows:
            raise ValueError("ShearLocal: no run")
        self.n_stress = len(np.asarray(base(self.centre)))
        self.seeds = sorted({r[2] for r in rows}, key=lambda s: (s is None, s))
        self.population = list(population) if population else list(self.seeds)
        unknown = [s for s in self.population if s not in self.seeds]
        if unknown:
            raise ValueError(f"ShearLocal: population seeds {unknown} have no run")
        A = np.array([self._design(x, j, seed) for x, j, seed, _ in rows])
        y = np.array([r[3] for r in rows])
        p = A.shape[1]
        if len(y) <= p:
            raise ValueError(f"ShearLocal: {len(y)} observations for {p} coefficients")
        if np.linalg.matrix_rank(A) < p:
            raise ValueError("ShearLocal: the runs do not span every stress, knob and seed")
        self.coef, *_ = np.linalg.lstsq(A, y, rcond=None)
        res = y - A @ self.coef
        self.n, self.dof = len(y), len(y) - p
        self.residual_sd = math.sqrt(float(res @ res) / self.dof)
        self._cu = np.linalg.inv(A.T @ A)

    def _design(self, x, j, seed):
        ns, k = self.n_stress, len(self.knobs)
        row = np.zeros(ns * (1 + k) + len(self.seeds) - 1)
        row[j] = 1.0
        row[ns + j * k:ns + (j + 1) * k] = (np.asarray(x, float) - self.centre)[self.knobs]
        if seed is not None and seed != self.seeds[0]:
            row[ns * (1 + k) + self.seeds.index(seed) - 1] = 1.0
        return row

    def _weights(self):
        # each population seed's share of the mean strength: exp(delta_s), normalised
        f = self.seed_factors()
        w = np.array([math.exp(f[s]) for s in self.population])
        return w / w.sum(), float(np.mean(w))

    def _mean_rows(self, x):
        # the gradient of the log of the population's mean strength at x in the coefficients
        w, _ = self._weights()
        return np.array([w @ np.array([self._design(x, j, s) for s in self.population])
                         for j in range(self.n_stress)])

    def seed_factors(self):
        """{seed: delta_s} [-] (log of the packing's strength over the first seed's), the
        first seed's 0."""
        ns, k = self.n_stress, len(self.knobs)
        return dict(zip(self.seeds, [0.0] + self.coef[ns * (1 + k):].tolist()))

    def __call__(self, x):
        x = np.asarray(x, float)
        _, mean_factor = self._weights()
        rows = np.array([self._design(x, j, None) for j in range(self.n_stress)])
        return np.asarray(self.base(x), float) * np.exp(rows @ self.coef) * mean_factor

    def ci95(self, x):
        """95 % CI half widths [Pa per stress] of the local correction at ``x`` (Student t,
        to first order in the log; the base's own error is not in it)."""
        x = np.asarray(x, float)
        R = self._mean_rows(x)
        half = heap.t975(self.dof) * self.residual_sd * np.sqrt(np.einsum("ij,jk,ik->i", R,
                                                                          self._cu, R))
        return self(x) * half

    def as_dict(self, names=None):
        """The fit for a summary: ``offsets`` a_j [-], ``slopes`` b_j [-/model unit] (one dict
        per stress), their standard errors, ``seed_factors`` delta_s [-], ``population``,
        ``residual_sd`` [-] (of the log), ``n`` observations and ``dof``."""
        ns, k = self.n_stress, len(self.knobs)
        names = names or [f"x{i}" for i in range(len(self.centre))]
        se = self.residual_sd * np.sqrt(np.diag(self._cu))
        def per_stress(v):
            return [{names[i]: float(b) for i, b in zip(self.knobs, v[ns + j * k:ns + (j + 1) * k])}
                    for j in range(ns)]
        return {"offsets": self.coef[:ns].tolist(), "offsets_se": se[:ns].tolist(),
                "slopes": per_stress(self.coef), "slopes_se": per_stress(se),
                "seed_factors": {str(s): v for s, v in self.seed_factors().items()},
                "population": [None if s is None else int(s) for s in self.population],
                "residual_sd": self.residual_sd, "n": self.n, "dof": self.dof}


def joint_score(angle_err_pct, shear_err_pct, angle_tol_pct, shear_tol_pct):
    """The largest error in units of its tolerance: <= 1 means both tests are met.

    >>> joint_score(-0.25, [1.5, -2.9, 0.3], 0.5, 3.0)
    0.9666666666666667
    """
    return max(abs(angle_err_pct) / angle_tol_pct,
               max(abs(e) for e in shear_err_pct) / shear_tol_pct)


def solve_joint(angle_model, shear_model, target_angle, target_taus, angle_tol_pct,
                shear_tol_pct, lo, hi, x0):
    """The knobs in the box [``lo``, ``hi``] that bring the angle and every strength nearest
    their targets: least squares on the relative errors, each divided by its tolerance (so 0.1
    deg of a 26 deg angle counts as much as 1.2 % of a strength at 0.5 % and 3 % tolerances).
    With three knobs, one angle and three stresses the angle is met exactly where the box
    allows, and the strengths as nearly as the model's shape over the stresses lets them.

    Returns (x, predicted angle [deg], predicted strengths [Pa]).

    >>> ang = lambda x: 20 + 10 * x[2]                    # rolling moves the heap only
    >>> shr = lambda x: np.array([50e3, 100e3]) * (1 + 0.2 * x[0] + 0.1 * x[2])
    >>> x, a, t = solve_joint(ang, shr, 26.0, np.array([56e3, 112e3]), 0.5, 3.0,
    ...                       [-1, -1, -1], [1, 1, 1], [0, 0, 0])
    >>> [round(v, 4) for v in x[[0, 2]]], round(a, 4), [round(v) for v in t]
    ([0.3, 0.6], 26.0, [56000, 112000])
    """
    from scipy.optimize import least_squares
    tt = np.asarray(target_taus, float)

    def resid(x):
        ea = (angle_model(x) - target_angle) / target_angle * 100 / angle_tol_pct
        es = (np.asarray(shear_model(x)) - tt) / tt * 100 / shear_tol_pct
        return np.concatenate([[ea], es])
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    x0 = np.clip(np.asarray(x0, float), lo, hi)
    # where a bound holds the angle off its target its residual dominates the cost: the default
    # ftol stopped with the strengths 0.06 % off theirs, and "trf" ran out of evaluations at
    # the active bound (0.02 % off); "dogbox" with tight tolerances meets them to 1e-9
    x = least_squares(resid, x0, bounds=(lo, hi), method="dogbox", ftol=1e-12, xtol=1e-12,
                      gtol=1e-12).x
    return x, float(angle_model(x)), np.asarray(shear_model(x), float)


def pooled_rounds(loops, target_angle, target_taus):
    """Every verified round taken together: their heaps' mean angle with its 95 % CI (Student t)
    and their checks' mean strength per stress, against the targets, and how far apart the
    rounds' knobs lie (``spread``: max - min per knob, natural units). The rounds of one study
    sit close together (each solve starts from the last), so this reads them as one point on 4x
    the heaps and 3x the shear seeds of one round; ``spread`` says how far that holds.

    ``loops``: ``summary["coupling"]["loops"]`` (each with "knobs", "angle" {"angles"} and
    "shear_check" {"tau_Pa"}); rounds without both are skipped.

    >>> loops = [{"knobs": {"f": 0.60}, "angle": {"angles": [25.0, 27.0]},
    ...           "shear_check": {"tau_Pa": [58e3, 86e3]}},
    ...          {"knobs": {"f": 0.64}, "angle": {"angles": [26.0, 28.0]},
    ...           "shear_check": {"tau_Pa": [60e3, 84e3]}}]
    >>> r = pooled_rounds(loops, 26.0, [59e3, 85e3])
    >>> r["angle_deg"], round(r["angle_ci95"], 3), r["n_heaps"], r["shear_err_pct"], r["spread"]
    (26.5, 2.054, 4, [0.0, 0.0], {'f': 0.04})
    """
    ok = [l for l in loops if "angle" in l and "shear_check" in l]
    if not ok:
        return None
    ang = [a for l in ok for a in l["angle"]["angles"]]
    m, half, sd = heap.mean_ci(ang)
    taus = np.mean([l["shear_check"]["tau_Pa"] for l in ok], axis=0)
    tt = np.asarray(target_taus, float)
    err = 100 * (taus - tt) / tt
    names = list(ok[0]["knobs"])
    spread = {k: round(max(l["knobs"][k] for l in ok) - min(l["knobs"][k] for l in ok), 12)
              for k in names}
    return {"rounds": [l.get("round") for l in ok], "n_heaps": len(ang), "angle_deg": m,
            "angle_ci95": half, "angle_sd": sd,
            "angle_err_pct": 100 * (m - target_angle) / target_angle,
            "target_in_ci95": bool(abs(m - target_angle) <= half),
            "tau_Pa": taus.tolist(), "shear_err_pct": err.tolist(),
            "spread": spread}
