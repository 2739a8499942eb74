"""Field-test statistics of seed 001 section 5 (Table 13, Figure 12): LSD letters and GB/T 5668 indicators.

Seed 001: Zhang Y F, Shi W, Zhou H N, Zheng X G. Int J Agric & Biol Eng, 2025; 18(5): 171-180,
DOI 10.25165/ijabe.20251805.9300. Section 5.3 takes the indicators from GB/T 5668-2017
*Rotary tiller* (straw burial rate by the five-point method, tillage depth stability, surface
flatness by Eq. (4)); section 5.4 compares treatments by the least significant difference
(LSD) method in SPSS, reported as letters ('a' = best / largest mean, Table 13).

Contents

* :func:`oneway_anova` - one-way ANOVA from raw groups or from (mean, sd, n) summaries.
* :func:`lsd_letters`, :func:`lsd_from_summary` - Fisher's LSD after one-way ANOVA with a
  compact letter display (Piepho 2004 insert-and-absorb; letters ordered from the largest mean).
* :func:`straw_burial_rate`, :func:`depth_stability`, :func:`surface_flatness` - GB/T 5668-2017
  indicators as used in seed 001.
* :func:`relative_change` - percentage change, to check the text's "+80.23 %" and similar.
* :func:`paired_shift` - the paired shift of a response between two settings of the same runs
  (seeds or design points): mean, sd, se, 95 % CI, t-test p.

References: Montgomery D C, *Design and Analysis of Experiments* (tensile strength of cotton
fibre, one-way ANOVA and Fisher LSD example); Piepho H-P (2004) An algorithm for a
letter-based representation of all-pairwise comparisons, J Comput Graph Stat 13(2): 456-466.

>>> summary, pairs = lsd_from_summary({"CK": 85.41, "DT": 92.60}, {"CK": 1.73, "DT": 1.22}, 3)
>>> summary[["treatment", "letter"]].values.tolist()
[['CK', 'b'], ['DT', 'a']]
>>> round(depth_stability([200, 210, 220]), 2)
95.24
"""
from collections.abc import Mapping

import numpy as np
import pandas as pd
from scipy import stats

__all__ = ["oneway_anova", "lsd_letters", "lsd_from_summary", "letters_from_pairs",
           "straw_burial_rate", "depth_stability", "surface_flatness", "relative_change",
           "paired_shift"]

_LETTERS = "abcdefghijklmnopqrstuvwxyz"


# ---------------------------------------------------------------------------------------------
# one-way ANOVA and Fisher's LSD
# ---------------------------------------------------------------------------------------------

def _summary_arrays(means, sds, ns, names):
    """Names, means, sds, ns as aligned arrays from dicts / sequences / scalars."""
    if isinstance(means, Mapping):
        if names is None:
            names = list(means)
        means = [means[k] for k in names]
    m = np.asarray(means, float).ravel()
    k = m.size
    if names is None:
        names = ["T%d" % (i + 1) for i in range(k)]
    names = [str(x) for x in names]
    if len(names) != k:
        raise ValueError("names must have one entry per mean (got %d names for %d means)"
                         % (len(names), k))

    def align(x, label):
        if isinstance(x, Mapping):
            missing = [nm for nm in names if nm not in x]
            if missing:
                raise ValueError("%s is missing treatments %s" % (label, missing))
            x = [x[nm] for nm in names]
        a = np.broadcast_to(np.asarray(x, float), (k,)).astype(float)
        return a

    s = align(sds, "sds")
    n = align(ns, "ns")
    if k < 2:
        raise ValueError("means must hold at least 2 treatments (got %d)" % k)
    if not np.all(np.isfinite(m)):
        raise ValueError("means must be finite numbers")
    if not np.all(np.isfinite(s)) or np.any(s < 0):
        raise ValueError("sds must be finite and >= 0 (got %s)" % s.tolist())
    if np.any(n < 1) or np.any(n != np.round(n)):
        raise ValueError("ns must be integers >= 1 (got %s)" % n.tolist())
    if n.sum() - k < 1:
        raise ValueError("ns must give at least one error degree of freedom: sum(ns) - k >= 1 "
                         "(got sum(ns)=%d, k=%d)" % (n.sum(), k))
    return names, m, s, n.astype(int)


def _groups_arrays(groups):
    """Names and 1-D finite arrays from a dict name -> values."""
    if not isinstance(groups, Mapping):
        raise ValueError("groups must be a dict treatment name -> 1-D array of values")
    names, arrays = [], []
    for key, vals in groups.items():
        a = np.asarray(vals, float).ravel()
        if a.size < 1 or not np.all(np.isfinite(a)):
            raise ValueError("groups[%r] must hold >= 1 finite values (got %d values)"
                             % (key, a.size))
        names.append(str(key))
        arrays.append(a)
    return names, arrays


def oneway_anova(groups=None, *, means=None, sds=None, ns=None, names=None):
    """One-way ANOVA, from raw ``groups`` (dict name -> values) or from ``means``/``sds``/``ns``.

    Summaries: ``sds`` are sample standard deviations (ddof = 1) in the unit of the means;
    ``ns`` the replicate counts (a scalar applies to every treatment).

    Returns a dict: ``k`` (treatments), ``N`` (observations), ``grand_mean``, ``ss_treat``,
    ``ss_error``, ``df_treat`` = k - 1, ``df_error`` = N - k, ``ms_treat``, ``mse`` (pooled
    within-treatment variance [unit^2]), ``F``, ``p`` (upper tail of F(df_treat, df_error);
    with mse 0: F inf and p 0 where the means differ, both NaN where they do not).

    >>> a = oneway_anova(means=[9.8, 15.4, 17.6, 21.6, 10.8], sds=[3.346640, 3.130495,
    ...                  2.073644, 2.607681, 2.863564], ns=5)
    >>> round(a["mse"], 2), a["df_error"], round(a["F"], 2)
    (8.06, 20, 14.76)
    """
    if groups is not None:
        names, arrays = _groups_arrays(groups)
        # a constant treatment's mean is its value: a.mean() of 92.6 x 3 is 1 ulp off, and
        # between two such treatments that ulp was read as a difference when nothing scatters
        m = np.array([a[0] if np.ptp(a) == 0 else a.mean() for a in arrays])
        n = np.array([a.size for a in arrays])
        ss_err = float(sum(((a - mi) ** 2).sum() for a, mi in zip(arrays, m)))
        if len(arrays) < 2:
            raise ValueError("groups must hold at least 2 treatments (got %d)" % len(arrays))
        if n.sum() - len(arrays) < 1:
            raise ValueError("groups must give at least one error degree of freedom: "
                             "total values - treatments >= 1")
    else:
        if means is None or sds is None or ns is None:
            raise ValueError("give either groups or all of means, sds, ns")
        names, m, s, n = _summary_arrays(means, sds, ns, names)
        ss_err = float(((n - 1) * s ** 2).sum())
    k, N = m.size, int(n.sum())
    grand = float((n * m).sum() / N)
    # equal means have no treatment sum of squares, whatever the grand mean's last bit
    ss_tr = 0.0 if np.ptp(m) == 0 else float((n * (m - grand) ** 2).sum())
    df_tr, df_err = k - 1, N - k
    ms_tr, mse = ss_tr / df_tr, ss_err / df_err
    if mse > 0:
        F = ms_tr / mse
        p = float(stats.f.sf(F, df_tr, df_err))
    else:
        # no scatter within treatments: means that differ differ for certain (F infinite,
        # p 0); equal ones leave F and p undefined
        F, p = (np.inf, 0.0) if ss_tr > 0 else (float("nan"), float("nan"))
    return {"names": names, "means": m, "ns": n, "k": k, "N": N, "grand_mean": grand,
            "ss_treat": ss_tr, "ss_error": ss_err, "df_treat": df_tr, "df_error": df_err,
            "ms_treat": ms_tr, "mse": mse, "F": F, "p": p}


def letters_from_pairs(names, means, significant, descending=True):
    """Compact letter display from a symmetric significance matrix (Piepho 2004).

    Insert-and-absorb: start with one letter shared by all treatments; for every significant
    pair split each letter group holding both; drop groups contained in another. Letters are
    then assigned in order of the best treatment of each group, so 'a' goes to the group with
    the largest mean (``descending=True``, the SPSS / Table 13 convention) or the smallest
    (``descending=False``, e.g. for surface flatness where lower is better). Treatments sharing
    a letter are not significantly different.

    ``significant`` is a (k, k) boolean array. Returns a list of letter strings aligned with
    ``names``.

    >>> sig = np.array([[0, 1, 1], [1, 0, 0], [1, 0, 0]], bool)
    >>> letters_from_pairs(["x", "y", "z"], [1.0, 5.0, 4.0], sig)
    ['b', 'a', 'a']
    """
    k = len(names)
    m = np.asarray(means, float)
    sig = np.asarray(significant, bool)
    if sig.shape != (k, k) or m.shape != (k,):
        raise ValueError("significant must be (k, k) and means length k (k=%d)" % k)
    groups = [set(range(k))]
    for i in range(k):
        for j in range(i + 1, k):
            if not (sig[i, j] or sig[j, i]):
                continue
            new = []
            for g in groups:
                if i in g and j in g:
                    new.extend([g - {i}, g - {j}])
                else:
                    new.append(g)
            # absorb: drop duplicates and groups contained in another group
            uniq = []
            for g in sorted(new, key=len, reverse=True):
                if g and not any(g <= h for h in uniq):
                    uniq.append(g)
            groups = uniq
    order = sorted(range(k), key=lambda t: (-m[t] if descending else m[t], t))
    rank = {t: r for r, t in enumerate(order)}
    groups.sort(key=lambda g: sorted(rank[t] for t in g))
    if len(groups) > len(_LETTERS):
        raise ValueError("more than %d letter groups are needed" % len(_LETTERS))
    return ["".join(_LETTERS[c] for c, g in enumerate(groups) if t in g) for t in range(k)]


def _lsd(names, m, sd, n, anova, alpha, descending, protected):
    mse, df_err, p_anova = anova["mse"], anova["df_error"], anova["p"]
    if not 0 < alpha < 1:
        raise ValueError("alpha must be in (0, 1) (got %r)" % alpha)
    k = len(names)
    t_crit = float(stats.t.ppf(1 - alpha / 2, df_err))
    rows = []
    sig = np.zeros((k, k), bool)
    for i in range(k):
        for j in range(i + 1, k):
            se = np.sqrt(mse * (1.0 / n[i] + 1.0 / n[j]))
            diff = float(m[i] - m[j])
            lsd = t_crit * se
            if se > 0:
                p = float(2 * stats.t.sf(abs(diff) / se, df_err))
            else:
                p = 0.0 if diff != 0 else 1.0
            s = bool(abs(diff) > lsd)
            if protected and not (p_anova < alpha):
                s = False
            sig[i, j] = sig[j, i] = s
            rows.append({"i": names[i], "j": names[j], "diff": diff, "lsd": float(lsd),
                         "se": float(se), "significant": s, "p": p})
    letters = letters_from_pairs(names, m, sig, descending=descending)
    summary = pd.DataFrame({"treatment": names, "mean": m, "sd": sd, "n": n.astype(int),
                            "letter": letters})
    pairs = pd.DataFrame(rows, columns=["i", "j", "diff", "lsd", "se", "significant", "p"])
    for df in (summary, pairs):
        df.attrs.update({"alpha": alpha, "mse": float(mse), "df_error": int(df_err),
                         "t_crit": t_crit, "p_anova": float(p_anova), "protected": protected,
                         "F": float(anova["F"]), "df_treat": int(anova["df_treat"])})
    return summary, pairs


def lsd_letters(groups, alpha=0.05, descending=True, protected=False):
    """Fisher's least significant difference from raw values, with letters.

    ``groups``: dict treatment name -> 1-D array of observations (any unit). One-way ANOVA
    gives the pooled MSE with df_error = N - k; for each pair
    LSD_ij = t_{1-alpha/2, df_error} * sqrt(MSE (1/n_i + 1/n_j)) and the pair differs when
    |mean_i - mean_j| > LSD_ij. ``protected=True`` declares no pair significant unless the
    ANOVA F test is significant at ``alpha`` (Fisher's protected LSD); SPSS's "LSD" is the
    unprotected form (default).

    Returns ``(summary, pairs)``:

    * ``summary`` - one row per treatment in input order: ``treatment``, ``mean`` [unit],
      ``sd`` (sample sd, ddof = 1; NaN when n = 1) [unit], ``n``, ``letter`` ('a' = largest
      mean when ``descending``).
    * ``pairs`` - one row per pair i < j in input order: ``i``, ``j``, ``diff`` = mean_i -
      mean_j [unit], ``lsd`` [unit], ``se`` = sqrt(MSE (1/n_i + 1/n_j)) [unit],
      ``significant`` (bool), ``p`` (two-sided t test on df_error).

    Both carry ``attrs``: ``alpha``, ``mse``, ``df_error``, ``t_crit``, ``p_anova``,
    ``protected``, and the ANOVA's ``F`` and ``df_treat``.

    Montgomery's cotton / tensile-strength example (5 treatments, n = 5):

    >>> data = {"15%": [7, 7, 15, 11, 9], "20%": [12, 17, 12, 18, 18],
    ...         "25%": [14, 18, 18, 19, 19], "30%": [19, 25, 22, 19, 23],
    ...         "35%": [7, 10, 11, 15, 11]}
    >>> s, p = lsd_letters(data)
    >>> round(s.attrs["mse"], 2), round(p["lsd"].iloc[0], 2)
    (8.06, 3.75)
    >>> s["letter"].tolist()
    ['c', 'b', 'b', 'a', 'c']
    """
    names, arrays = _groups_arrays(groups)
    a = oneway_anova(dict(zip(names, arrays)))
    sd = np.array([(0.0 if np.ptp(x) == 0 else x.std(ddof=1)) if x.size > 1 else np.nan
                   for x in arrays])
    return _lsd(names, a["means"], sd, a["ns"], a, alpha, descending, protected)


def lsd_from_summary(means, sds, ns, alpha=0.05, names=None, descending=True, protected=False):
    """Fisher's LSD from published summaries (mean +- sample sd, n replicates).

    ``means``, ``sds``, ``ns``: dicts keyed by treatment or aligned sequences (``ns`` or ``sds``
    may be scalars). Pooled MSE = sum((n_i - 1) sd_i^2) / (N - k) [unit^2], then as
    :func:`lsd_letters` (same return value). Caveat for Table 13: the paper does not say
    whether "+-" is an sd or a standard error, nor whether n is the 3 runs or the individual
    sampling points; the result depends on both.

    Table 13 straw burial rate [%] and tillage depth [mm], CK vs DT, n = 3 runs:

    >>> s, p = lsd_from_summary({"CK": 85.41, "DT": 92.60}, {"CK": 1.73, "DT": 1.22}, 3)
    >>> s.letter.tolist(), round(p.lsd[0], 2), bool(p.significant[0])
    (['b', 'a'], 3.39, True)
    >>> s, p = lsd_from_summary([114.8, 206.9], [11.9, 9.70], [3, 3], names=["CK", "DT"])
    >>> s.letter.tolist(), round(p.lsd[0], 1)
    (['b', 'a'], 24.6)
    """
    a = oneway_anova(means=means, sds=sds, ns=ns, names=names)
    _, m, sd, n = _summary_arrays(means, sds, ns, names)
    return _lsd(a["names"], m, sd, n, a, alpha, descending, protected)


# ---------------------------------------------------------------------------------------------
# GB/T 5668-2017 indicators
# ---------------------------------------------------------------------------------------------

def _first_bad(mask):
    idx = np.argwhere(np.asarray(mask))
    return tuple(int(x) for x in idx[0]) if idx.size else None


def straw_burial_rate(mass_before, mass_after_surface, mean=False):
    """Straw burial rate [%] = (before - after) / before * 100, per sampling point.

    ``mass_before``: straw mass on the surface of a sampling point before tillage [any mass
    unit, e.g. g per 1 m x 1 m frame]; ``mass_after_surface``: straw mass still on the surface
    of the same point after tillage [same unit]. Arrays broadcast against each other. Seed 001
    section 5.3 (GB/T 5668-2017 five-point method: five 1 m x 1 m points per run).

    ``mean=False`` returns the per-point rates (float for scalar input). ``mean=True`` returns
    the mean of the per-point rates over the last axis (the five points of one run), i.e. a
    float for 1-D input or one value per run for (runs, points) input. Note: this is the mean
    of rates, not the pooled mass ratio sum(before - after) / sum(before).

    Raises ValueError for negative or non-finite masses, zero ``mass_before`` or
    ``mass_after_surface`` > ``mass_before``.

    >>> straw_burial_rate(100.0, 7.4)
    92.6
    >>> straw_burial_rate([120, 80, 100, 90, 110], [10, 8, 5, 9, 11]).round(2).tolist()
    [91.67, 90.0, 95.0, 90.0, 90.0]
    >>> round(straw_burial_rate([120, 80, 100, 90, 110], [10, 8, 5, 9, 11], mean=True), 3)
    91.333
    """
    b = np.asarray(mass_before, float)
    a = np.asarray(mass_after_surface, float)
    try:
        b, a = np.broadcast_arrays(b, a)
    except ValueError:
        raise ValueError("mass_before and mass_after_surface must have broadcastable shapes "
                         "(got %s and %s)" % (np.shape(mass_before), np.shape(mass_after_surface))
                         ) from None
    if b.size == 0:
        raise ValueError("mass_before must hold at least one sampling point (got none)")
    for arr, label in ((b, "mass_before"), (a, "mass_after_surface")):
        bad = _first_bad(~np.isfinite(arr) | (arr < 0))
        if bad is not None:
            raise ValueError("%s must be finite and >= 0 (got %r at index %s)"
                             % (label, float(arr[bad]), bad))
    bad = _first_bad(b <= 0)
    if bad is not None:
        raise ValueError("mass_before must be > 0 (got %r at index %s)" % (float(b[bad]), bad))
    bad = _first_bad(a > b)
    if bad is not None:
        raise ValueError("mass_after_surface must be in [0, mass_before] (got %r > %r at index "
                         "%s)" % (float(a[bad]), float(b[bad]), bad))
    rate = (b - a) / b * 100.0
    if mean:
        rate = rate.mean(axis=-1) if rate.ndim else rate
    return float(rate) if np.ndim(rate) == 0 else rate


def depth_stability(depths):
    """Tillage depth stability [%] = (1 - S / mean) * 100, S the sample sd (ddof = 1).

    ``depths``: measured tillage depths [any length unit, e.g. mm]; all values are pooled
    (pass one run's points for a per-run value, or all points of a treatment). Seed 001
    section 5.3 (GB/T 5668-2017; 20 points per run about 2 m apart). Table 13:
    DT (1 - 9.70 / 206.9) * 100 = 95.3 %, CK (1 - 11.9 / 114.8) * 100 = 89.6 %.

    Raises ValueError for fewer than 2 values, non-finite values or a mean <= 0.

    >>> round(depth_stability([195, 205, 200, 210, 190]), 2)
    96.05
    """
    d = np.asarray(depths, float).ravel()
    if d.size < 2:
        raise ValueError("depths must hold at least 2 values (got %d)" % d.size)
    if not np.all(np.isfinite(d)):
        raise ValueError("depths must be finite numbers")
    mu = d.mean()
    if mu <= 0:
        raise ValueError("depths must have a mean > 0 (got %r)" % float(mu))
    return float((1.0 - d.std(ddof=1) / mu) * 100.0)


def _traverses(profiles):
    """List of 1-D float arrays from a 1-D profile, a 2-D array (a DataFrame: each row one
    traverse) or a list of 1-D arrays."""
    if isinstance(profiles, (pd.DataFrame, pd.Series)):
        # iterating a DataFrame gives its column labels, not its rows
        profiles = profiles.to_numpy(dtype=float)
    if isinstance(profiles, np.ndarray):
        if profiles.ndim == 1:
            return [profiles.astype(float)]
        if profiles.ndim == 2:
            return [row.astype(float) for row in profiles]
        raise ValueError("profiles must be 1-D, 2-D or a list of 1-D arrays (got %d-D)"
                         % profiles.ndim)
    items = list(profiles)
    if items and all(np.ndim(x) == 0 for x in items):
        return [np.asarray(items, float)]
    out = []
    for j, x in enumerate(items):
        a = np.asarray(x, float)
        if a.ndim != 1:
            raise ValueError("profiles[%d] must be a 1-D array of distances (got %d-D)"
                             % (j, a.ndim))
        out.append(a)
    return out


def surface_flatness(profiles, per_traverse=False):
    """Surface flatness after tillage K by seed 001 Eq. (4) [unit of the input].

    K_j = sample sd (ddof = 1) of the vertical distances b_ji of traverse j from the
    horizontal reference line; K = mean of K_j over the N traverses. ``profiles`` is one 1-D
    profile, a 2-D array (rows = traverses) or a list of 1-D arrays (ragged allowed). Eq. (4)
    states distances in cm; Table 13 prints the result in mm (see ``data/paper/README.md``).

    ``per_traverse=True`` returns ``(K, K_j array)``.

    Raises ValueError for no traverse, a traverse with fewer than 2 points or non-finite
    distances.

    >>> surface_flatness([[10, 10, 10], [4, 4]])
    0.0
    >>> K, Kj = surface_flatness([[0, 1, 0, -1], [2, 4]], per_traverse=True)
    >>> Kj.round(4).tolist(), round(K, 4)
    ([0.8165, 1.4142], 1.1154)
    """
    trs = _traverses(profiles)
    if not trs:
        raise ValueError("profiles must hold at least one traverse (got none)")
    kj = np.empty(len(trs))
    for j, a in enumerate(trs):
        if a.size < 2:
            raise ValueError("profiles[%d] must hold >= 2 points (got %d)" % (j, a.size))
        if not np.all(np.isfinite(a)):
            raise ValueError("profiles[%d] must hold finite distances" % j)
        kj[j] = a.std(ddof=1)
    K = float(kj.mean())
    return (K, kj) if per_traverse else K


def relative_change(a, b):
    """Relative change from reference ``a`` to ``b`` [%] = (b - a) / a * 100 (array-friendly).

    Used to check the text of seed 001 section 5.5 against Table 13 (reference = CK):

    >>> round(relative_change(114.8, 206.9), 2)   # "tillage depth +80.23 %"
    80.23
    >>> round(relative_change(3.22, 2.80), 2)     # "flatness 13.04 %" (a reduction)
    -13.04
    >>> round(relative_change(85.41, 92.60), 2)   # text says 4.34 %
    8.42
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if np.any(a == 0):
        raise ValueError("a (the reference) must be non-zero")
    r = (b - a) / a * 100.0
    return float(r) if np.ndim(r) == 0 else r


def paired_shift(after, before, relative=False):
    """Paired shift of ``after`` against ``before`` (one pair per seed or design point; pairs
    with a NaN are left out): a dict with ``n`` (pairs), ``mean`` (after - before, or with
    ``relative`` in % of before, :func:`relative_change`), ``sd`` (of one pair's shift), ``se``,
    ``ci95`` (half width, Student t), ``p`` (t-test of a zero mean shift) and ``lower`` (pairs
    where after < before). sd, se, ci95 and p are NaN with fewer than 2 pairs; p also when
    every pair shifts alike (no spread).

    >>> s = paired_shift([12.0, 13.0, 13.5], [10.0, 12.0, 11.0])
    >>> round(s["mean"], 3), round(s["ci95"], 3), round(s["sd"], 3), round(s["p"], 3)
    (1.833, 1.897, 0.764, 0.053)
    >>> s = paired_shift([12.0, 13.0, 13.5], [10.0, 12.0, 11.0], relative=True)
    >>> round(s["mean"], 2), s["lower"]
    (17.02, 0)
    """
    a = np.asarray(after, float)
    b = np.asarray(before, float)
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    d = relative_change(b, a) if relative else a - b
    n = int(d.size)
    out = {"n": n, "mean": float(d.mean()) if n else float("nan"), "sd": float("nan"),
           "se": float("nan"), "ci95": float("nan"), "p": float("nan"),
           "lower": int((a < b).sum())}
    if n > 1:
        sd = float(d.std(ddof=1))
        out.update(sd=sd, se=sd / np.sqrt(n), ci95=float(stats.t.ppf(0.975, n - 1) * sd / np.sqrt(n)))
        if sd > 0:
            out["p"] = float(stats.ttest_1samp(d, 0.0).pvalue)
    return out
