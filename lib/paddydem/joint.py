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
    """Strength at each stress [Pa]: a wide model of the shear knobs, corrected locally.

    ``base(x)`` -> strengths [Pa per stress] is the shear stage's corners' model, a fit over a
    wide box of the knobs it varied (here the soil modulus and friction); it was measured at
    other loose-soil values (the screening's centres). Here its residuals at the runs near the
    point are fitted, per stress, by a plane in the knobs the base does not have (``other``,
    indices into ``x``: rolling friction): an offset for the loose-soil values it was not
    measured at, and a slope for the knob it does not know. The base keeps its (well measured)
    slopes in its own knobs."""

    def __init__(self, base, other, centre, obs):
        """``obs``: (x, per-stress strengths [Pa]) of every run (NaN where a stress did not run)."""
        self.base = base
        self.other = list(other)
        self.centre = np.asarray(centre, float)
        xs = np.array([o[0] for o in obs], float)
        taus = np.array([o[1] for o in obs], float)
        res = taus - np.array([base(x) for x in xs])
        self.fits = []
        c_o = self.centre[self.other]
        for j in range(taus.shape[1]):
            ok = np.isfinite(res[:, j])
            self.fits.append(fit_local_linear(xs[ok][:, self.other], res[ok, j], c_o))

    def __call__(self, x):
        x = np.asarray(x, float)
        return np.asarray(self.base(x), float) + np.array([f(x[self.other]) for f in self.fits])

    def ci95(self, x):
        """95 % CI half widths [Pa per stress] of the local correction at ``x`` (the base's own
        error is not in it)."""
        x = np.asarray(x, float)
        return np.array([f.ci95(x[self.other]) for f in self.fits])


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
