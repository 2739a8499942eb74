"""Response transforms and the Box-Cox plot's advice, as Design-Expert offers them.

A response y is fitted as y' = f(y + k) (``k`` the constant Design-Expert adds so that every
y + k lies in the transform's domain); predictions, desirability goals and intervals are read
back in y's own units by the inverse (Design-Expert optimises on the original scale too). The
equations, ANOVA and residuals of a transformed response are in y' units.

Kinds (``KINDS``): ``none``, ``sqrt`` (y + k >= 0), ``ln`` and ``log10`` (> 0), ``inverse``
(1 / (y + k), != 0; > 0 here, so that the inverse is monotone over the data),
``inverse_sqrt`` (> 0), ``power`` with ``lambda`` ((y + k)^lambda, > 0).

    >>> t = parse("PC_kW=ln")
    >>> t.column, t.label(), round(float(t.forward(10.0)), 4), round(float(t.inverse(t.forward(10.0))), 10)
    ('PC_kW', 'ln(PC_kW)', 2.3026, 10.0)
    >>> parse("y=power:lambda=0.5:k=1").label()
    '(y + 1)^0.5'

Box-Cox (Box and Cox 1964; Montgomery, Design and Analysis of Experiments, 15.1.1): the
model is refitted to y(lambda) = ((y + k)^lambda - 1) / (lambda g^(lambda - 1)) (g ln(y + k) at
lambda 0; g the geometric mean of y + k), which keeps the residual sums of squares
comparable across lambda; the best lambda minimises SS(lambda), and its 95 % interval is where
SS(lambda) <= SS_min (1 + t^2(0.975, df) / df). :func:`box_cox` recommends the standard
transform (power -1, -0.5, 0 = ln, 0.5 = sqrt, 1 = none, 2, 3) nearest the best lambda inside
that interval, and none when lambda 1 lies inside it.
"""
from dataclasses import dataclass

import numpy as np

KINDS = ("none", "sqrt", "ln", "log10", "inverse", "inverse_sqrt", "power")
#: Box-Cox lambdas of the standard transforms
STANDARD = {-1.0: "inverse", -0.5: "inverse_sqrt", 0.0: "ln", 0.5: "sqrt", 1.0: "none",
            2.0: "power:lambda=2", 3.0: "power:lambda=3"}


@dataclass
class Transform:
    """y' = f(y + k) of one response column (``kind`` one of :data:`KINDS`)."""
    column: str
    kind: str = "none"
    lam: float = 1.0
    k: float = 0.0

    def label(self, name=None):
        """The transformed response's name in equations: ``ln(PC_kW)``, ``(y + 1)^0.5``."""
        y = name or self.column
        if self.k:
            y = f"{y} {'+' if self.k > 0 else '-'} {abs(self.k):g}"
        return {"none": name or self.column, "sqrt": f"sqrt({y})", "ln": f"ln({y})",
                "log10": f"log10({y})", "inverse": f"1/({y})",
                "inverse_sqrt": f"1/sqrt({y})"}.get(self.kind, f"({y})^{self.lam:g}")

    def domain_ok(self, y):
        """Mask of the values of y that the transform takes (y + k inside its domain)."""
        z = np.asarray(y, float) + self.k
        if self.kind == "none":
            return np.isfinite(z)
        if self.kind == "sqrt":
            return z >= 0
        return z > 0

    def domain_text(self):
        return {"none": "any number", "sqrt": ">= 0"}.get(self.kind, "> 0")

    def forward(self, y):
        z = np.asarray(y, float) + self.k
        with np.errstate(divide="ignore", invalid="ignore"):
            return {"none": lambda: z, "sqrt": lambda: np.sqrt(z), "ln": lambda: np.log(z),
                    "log10": lambda: np.log10(z), "inverse": lambda: 1.0 / z,
                    "inverse_sqrt": lambda: 1.0 / np.sqrt(z),
                    "power": lambda: z ** self.lam}[self.kind]()

    def inverse(self, t, edge=False):
        """y from y' [y's unit]; a y' outside the transform's range (a negative sqrt, say, that
        a fitted polynomial can predict) gives NaN, not a wrong y. ``edge`` (an interval's
        bound): such a y' is taken to the range's edge instead (y = -k, or +inf for the
        inverse kinds), so the interval keeps its other end."""
        t = np.asarray(t, float)
        if edge:
            if self.kind in ("inverse", "inverse_sqrt") or (self.kind == "power" and self.lam < 0):
                t = np.where(t > 0, t, 0.0)          # 1 / 0+ = +inf
            elif self.kind in ("sqrt", "power"):
                t = np.maximum(t, 0.0)
            with np.errstate(divide="ignore"):
                if self.kind == "inverse":
                    return np.where(t > 0, 1.0 / np.where(t > 0, t, 1.0), np.inf) - self.k
                if self.kind == "inverse_sqrt":
                    return np.where(t > 0, 1.0 / np.where(t > 0, t, 1.0) ** 2, np.inf) - self.k
                if self.kind == "power" and self.lam < 0:
                    return np.where(t > 0, np.where(t > 0, t, 1.0) ** (1.0 / self.lam), np.inf) - self.k
                if self.kind == "sqrt":
                    return t ** 2 - self.k
                if self.kind == "power":
                    return t ** (1.0 / self.lam) - self.k
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            z = {"none": lambda: t, "sqrt": lambda: np.where(t >= 0, t ** 2, np.nan),
                 "ln": lambda: np.exp(t), "log10": lambda: 10.0 ** t,
                 "inverse": lambda: np.where(t > 0, 1.0 / t, np.nan),
                 "inverse_sqrt": lambda: np.where(t > 0, 1.0 / t ** 2, np.nan),
                 "power": lambda: np.where(t > 0, t, np.nan) ** (1.0 / self.lam)}[self.kind]()
        return z - self.k

    @property
    def spec(self):
        """The KIND part of its ``--transform`` spec: ``ln``, ``power:lambda=0.5`` (the names of
        :data:`STANDARD`)."""
        return f"power:lambda={self.lam:g}" if self.kind == "power" else self.kind

    @property
    def box_cox_lambda(self):
        """The Box-Cox lambda it stands for (ln and log10 both 0)."""
        return {"none": 1.0, "sqrt": 0.5, "ln": 0.0, "log10": 0.0, "inverse": -1.0,
                "inverse_sqrt": -0.5}.get(self.kind, self.lam)

    @property
    def increasing(self):
        """Whether y' rises with y (the inverse kinds and negative powers reverse an interval)."""
        return not (self.kind in ("inverse", "inverse_sqrt") or (self.kind == "power" and self.lam < 0))


def parse(spec, columns=None):
    """``'COLUMN=KIND[:lambda=L][:k=K]'`` -> :class:`Transform`. ``columns``: the responses; a
    column name holding '=' is found by the longest prefix that is one.

    >>> parse("M=sqrt:k=0.5")
    Transform(column='M', kind='sqrt', lam=1.0, k=0.5)
    >>> parse("M=cube")
    Traceback (most recent call last):
    ...
    ValueError: --transform 'M=cube': KIND must be one of none, sqrt, ln, log10, inverse, inverse_sqrt, power
    """
    cuts = [i for i, ch in enumerate(spec) if ch == "="]
    cut = next((i for i in reversed(cuts) if columns is not None and spec[:i] in columns), None)
    if cut is None:
        cut = cuts[0] if cuts else -1
    if cut <= 0:
        raise ValueError(f"--transform {spec!r}: expected COLUMN=KIND[:lambda=L][:k=K]")
    column, rest = spec[:cut].strip(), spec[cut + 1:].split(":")
    kind = rest[0].strip().lower()
    if kind not in KINDS:
        raise ValueError(f"--transform {spec!r}: KIND must be one of {', '.join(KINDS)}")
    values = {}
    for part in rest[1:]:
        key, _, value = part.partition("=")
        key = key.strip().lower()
        if key not in ("lambda", "k") or key in values:
            raise ValueError(f"--transform {spec!r}: options are lambda=L (power) and k=K, once each")
        try:
            values[key] = float(value)
        except ValueError:
            raise ValueError(f"--transform {spec!r}: {key} {value.strip()!r} is not a number") from None
        if not np.isfinite(values[key]):
            raise ValueError(f"--transform {spec!r}: {key} must be finite")
    if kind == "power":
        if "lambda" not in values or values["lambda"] == 0:
            raise ValueError(f"--transform {spec!r}: power needs lambda=L, L != 0 (lambda 0 is ln)")
    elif "lambda" in values:
        raise ValueError(f"--transform {spec!r}: lambda is only for power")
    return Transform(column, kind, values.get("lambda", 1.0), values.get("k", 0.0))


def box_cox(X, y, k=0.0, lambdas=None, level=0.95):
    """Box-Cox plot of one model: {lambda, ln_ss (ln of the residual SS at each lambda),
    best, ci_low, ci_high, recommended (a :data:`STANDARD` transform, 'none' when lambda 1 is
    inside the interval)}; None when some y + k <= 0 or the model leaves no residual df.

    ``X``: the model matrix (runs x coefficients, intercept included); ``y``: the response in
    its own units. A response that is exp(linear) is recommended ln:

    >>> x = np.linspace(-1, 1, 12); X = np.column_stack([np.ones(12), x])
    >>> y = np.exp(1.0 + 0.8 * x + 0.05 * np.sin(7 * x))
    >>> bc = box_cox(X, y)
    >>> bc["recommended"], bool(bc["ci_low"] <= 0.0 <= bc["ci_high"] < 1.0)
    ('ln', True)
    """
    from scipy import stats
    z = np.asarray(y, float) + k
    X = np.asarray(X, float)
    n, p = X.shape
    df = n - np.linalg.matrix_rank(X)
    if np.any(z <= 0) or df < 1:
        return None
    lambdas = np.round(np.linspace(-3, 3, 121), 10) if lambdas is None else np.asarray(lambdas, float)
    g = float(np.exp(np.mean(np.log(z))))
    ss = []
    for lam in lambdas:
        w = g * np.log(z) if lam == 0 else (z ** lam - 1.0) / (lam * g ** (lam - 1.0))
        beta, *_ = np.linalg.lstsq(X, w, rcond=None)
        ss.append(float(np.sum((w - X @ beta) ** 2)))
    ss = np.array(ss)
    if not np.all(np.isfinite(ss)) or ss.min() <= 0:
        return None
    i = int(np.argmin(ss))
    t = stats.t.ppf(0.5 + level / 2, df)
    inside = ss <= ss[i] * (1.0 + t * t / df)
    lo, hi = float(lambdas[inside].min()), float(lambdas[inside].max())
    if lo <= 1.0 <= hi:
        rec = "none"
    else:
        near = [lam for lam in STANDARD if lo <= lam <= hi]
        rec = STANDARD[min(near, key=lambda lam: abs(lam - lambdas[i]))] if near else \
            f"power:lambda={float(lambdas[i]):g}"
    return {"lambda": lambdas.tolist(), "ln_ss": np.log(ss).tolist(), "best": float(lambdas[i]),
            "ci_low": lo, "ci_high": hi, "level": level, "recommended": rec, "k": k}
