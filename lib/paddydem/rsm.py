"""Response surfaces on coded factors, with a Design-Expert-grade ANOVA.

A response-surface model is a polynomial in *coded* factors (``-1 .. +1`` over the studied range)
fitted by ordinary least squares.  Terms are named by factor symbols, as Design-Expert names them:

=============  ====================================================================
``Intercept``  the constant
``A``          main (linear) effect of factor A
``AB``         two-factor interaction A*B (``ABC`` = A*B*C, and so on)
``A2``         pure quadratic A^2 (``A2B`` = A^2*B; any monomial can be named)
=============  ====================================================================

Symbols are single upper-case letters (``A`` .. ``Z``; Design-Expert skips ``I``, this module
does not care).  Spellings ``A^2``, ``A²``, ``A*B``, ``A:B`` and ``AA`` are accepted wherever a
term name is read and are converted to the canonical names above (:func:`canonical_term`).

Contents
--------
* :func:`linear_terms`, :func:`interaction_terms`, :func:`square_terms`, :func:`quadratic_terms`
  -- term lists in Design-Expert order (A, B, C, AB, AC, BC, A2, B2, C2).
* :func:`fit` -> :class:`RSMFit` -- coefficients, standard errors, 95 % intervals, VIF, ANOVA
  with Type III (partial) sums of squares, lack of fit / pure error, fit statistics (R², adjusted
  and predicted R², PRESS, adequate precision), residual diagnostics, coded and natural-unit
  equations.
* :func:`backward_eliminate` -- hierarchical backward elimination by p-value.
* :func:`compare_coefficients` -- a refit against the coefficients printed in a paper.
* :func:`anova_table_markdown` -- the ANOVA table for a report.

Example
-------
A 3-factor Box-Behnken design with three centre points (seed paper 001, Table 8, straw burial
rate M [%]):

>>> import pandas as pd
>>> from paddydem import rsm
>>> runs = [(0, 0, 0, 91.88), (-1, 0, -1, 90.94), (1, 0, 1, 94.42), (0, -1, 1, 89.72),
...         (-1, 1, 0, 90.97), (0, -1, -1, 91.32), (1, 1, 0, 95.95), (0, 1, -1, 92.49),
...         (0, 1, 1, 92.40), (0, 0, 0, 91.97), (1, 0, -1, 95.96), (-1, -1, 0, 89.74),
...         (-1, 0, 1, 90.61), (0, 0, 0, 91.99), (1, -1, 0, 93.32)]
>>> data = pd.DataFrame(runs, columns=["A", "B", "C", "M"])
>>> f = rsm.fit(data, "M")
>>> f.terms
['A', 'B', 'C', 'AB', 'AC', 'BC', 'A2', 'B2', 'C2']
>>> round(f.coefficients["A"], 3), round(f.coefficients["Intercept"], 3)
(2.174, 91.947)
>>> print(f.equation_coded(digits=3))  # doctest: +NORMALIZE_WHITESPACE
M = 91.9 + 2.17*A + 0.964*B - 0.445*C + 0.35*A*B - 0.303*A*C + 0.378*B*C + 1.02*A^2
    - 0.476*B^2 + 0.0117*C^2
>>> list(f.anova.index)  # doctest: +NORMALIZE_WHITESPACE
['Model', 'A', 'B', 'C', 'AB', 'AC', 'BC', 'A2', 'B2', 'C2', 'Residual', 'Lack of Fit',
 'Pure Error', 'Cor Total']
>>> list(f.anova.columns)
['sum_sq', 'df', 'mean_sq', 'F', 'p']
>>> int(f.anova.loc["Pure Error", "df"]), int(f.anova.loc["Lack of Fit", "df"])
(2, 3)
>>> round(f.stats["R2"], 4), round(f.anova.loc["C2", "p"], 3)
(0.9996, 0.738)

References
----------
* [M13] D.C. Montgomery, *Design and Analysis of Experiments*, 8th ed., Wiley, 2013 --
  Ch. 10 (regression, extra sum of squares, PRESS, leverage, studentized residuals, Cook's
  distance), Ch. 11 (response surfaces, lack of fit; the chemical-process CCD, Example 11-1
  of the 5th ed., 2001, p. 431, whose ANOVA and natural-unit equation ReliaWiki reproduces at
  https://reliawiki.org/index.php/Central_Composite_Response_Surface_Method -- matched in
  tests/unit/test_rsm.py).
* [MMA16] R.H. Myers, D.C. Montgomery, C.M. Anderson-Cook, *Response Surface Methodology*, 4th
  ed., Wiley, 2016 -- Ch. 2-3 (lack of fit, pure error from any replicated design point), VIF.
* [DS98] N.R. Draper, H. Smith, *Applied Regression Analysis*, 3rd ed., Wiley, 1998 --
  Sec. 2.1 (pure error, lack of fit), Ch. 6 (extra sum of squares), Sec. 8.3 (R² adjusted).
* [A74] D.M. Allen, "The relationship between variable selection and data augmentation and a
  method for prediction", *Technometrics* 16 (1974) 125-127 -- PRESS.
* [C77] R.D. Cook, "Detection of influential observation in linear regression",
  *Technometrics* 19 (1977) 15-18.
* [BKW80] D.A. Belsley, E. Kuh, R.E. Welsch, *Regression Diagnostics*, Wiley, 1980 --
  externally studentized residuals.
* [B58] G. Blom, *Statistical Estimates and Transformed Beta-Variables*, Wiley, 1958 --
  normal plotting positions (i - 3/8)/(n + 1/4).
* [SE] Stat-Ease, *Design-Expert* help: "Fit Summary", "ANOVA Output", "Fit Statistics" (Std. Dev., C.V. %,
  Adeq Precision = range of predicted values over sqrt(mean prediction variance), mean
  V(y_hat) = p*sigma²/n), "Diagnostics" (leverage, externally studentized residuals, Cook's
  distance), "Coefficients table" (VIF).  Design-Expert reports Type III (partial) sums of squares.
"""
import itertools
import math
import re
from collections import Counter
from collections.abc import Mapping

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import stats as _st

__all__ = [
    "INTERCEPT", "canonical_term", "term_exponents", "term_label",
    "linear_terms", "interaction_terms", "square_terms", "quadratic_terms",
    "RSMFit", "fit", "backward_eliminate", "compare_coefficients", "anova_table_markdown",
    "cubic_terms", "fit_summary", "fit_summary_markdown", "missing_parents",
]

#: Name of the constant term.
INTERCEPT = "Intercept"

#: Rows of :attr:`RSMFit.anova` that are not model terms.
ANOVA_SPECIAL_ROWS = ("Block", "Model", "Residual", "Lack of Fit", "Pure Error", "Cor Total")

_SUPERSCRIPTS = str.maketrans({"²": "2", "³": "3", "⁴": "4"})
_TOKEN = re.compile(r"([A-Z])(\d*)")


# ------------------------------------------------------------------------------------------------
# term names
# ------------------------------------------------------------------------------------------------
def term_exponents(term):
    """``{symbol: exponent}`` of a term name (``'A2B'`` -> ``{'A': 2, 'B': 1}``; Intercept -> ``{}``).

    Accepts the aliases listed in the module docstring (``A^2``, ``A²``, ``A*B``, ``A:B``, ``AA``).
    """
    if term in (INTERCEPT, "1", "const"):
        return {}
    s = str(term).translate(_SUPERSCRIPTS).replace("^", "").replace("*", "").replace(":", "")
    s = s.replace(" ", "")
    if not s or _TOKEN.sub("", s):
        raise ValueError(f"cannot parse term name {term!r}")
    exps = {}
    for sym, e in _TOKEN.findall(s):
        e = int(e) if e else 1
        if e < 1:
            raise ValueError(f"exponent must be >= 1 in term {term!r}")
        exps[sym] = exps.get(sym, 0) + e
    return exps


def _name_from_exponents(exps):
    if not exps:
        return INTERCEPT
    return "".join(s + (str(e) if e > 1 else "") for s, e in sorted(exps.items()))


def canonical_term(term):
    """Canonical name of a term: ``'A^2'`` -> ``'A2'``, ``'B*A'`` -> ``'AB'``, ``'1'`` -> ``'Intercept'``."""
    return _name_from_exponents(term_exponents(term))


def term_label(term, names=None, power="^", times="*"):
    """Human-readable form of a term: ``'A2B'`` -> ``'A^2*B'``; with ``names={'A': 'Ln_mm', ...}``
    -> ``'Ln_mm^2*B'``.  The intercept gives ``'1'``."""
    exps = term_exponents(term)
    if not exps:
        return "1"
    names = names or {}
    return times.join(names.get(s, s) + (f"{power}{e}" if e > 1 else "")
                      for s, e in sorted(exps.items()))


def _order_key(exps, symbols):
    """Design-Expert ordering: by total degree, then interactions before pure powers, then by
    symbol order (AB, AC, BC; A2, B2, C2)."""
    vec = tuple(-exps.get(s, 0) for s in symbols)
    return (sum(exps.values()), max(exps.values(), default=0), vec)


def _sort_terms(terms, symbols):
    return sorted(terms, key=lambda t: _order_key(term_exponents(t), symbols))


def linear_terms(symbols):
    """Main effects ``['A', 'B', ...]`` for the given symbols (a string ``'ABC'`` or a list)."""
    return [s for s in _symbols_list(symbols)]


def interaction_terms(symbols):
    """Two-factor interactions ``['AB', 'AC', 'BC', ...]`` in Design-Expert order."""
    s = _symbols_list(symbols)
    return [s[i] + s[j] for i in range(len(s)) for j in range(i + 1, len(s))]


def square_terms(symbols):
    """Pure quadratic terms ``['A2', 'B2', ...]``."""
    return [s + "2" for s in _symbols_list(symbols)]


def quadratic_terms(symbols):
    """Full second-order model (without intercept): linear, two-factor interactions, squares."""
    return linear_terms(symbols) + interaction_terms(symbols) + square_terms(symbols)


def cubic_terms(symbols):
    """Full third-order model (without intercept): the quadratic's terms, then every monomial
    of degree 3 (``ABC``, ``A2B``, ``AB2``, ..., ``A3``) in Design-Expert order.

    >>> cubic_terms("AB")
    ['A', 'B', 'AB', 'A2', 'B2', 'A2B', 'AB2', 'A3', 'B3']
    """
    s = _symbols_list(symbols)
    third = [_name_from_exponents(dict(Counter(c)))
             for c in itertools.combinations_with_replacement(s, 3)]
    return quadratic_terms(s) + _sort_terms(third, s)


def missing_parents(terms):
    """The lower-order terms a model lacks for hierarchy: every term whose exponents a model
    term contains (``AB`` needs ``A`` and ``B``; ``A2B`` needs ``A2``, ``AB``, ``A``, ``B``)
    [MMA16]. A model without them changes with the factors' coding (natural vs coded units).

    >>> missing_parents(["A", "AB", "A2"])
    ['B']
    """
    have = {canonical_term(t) for t in terms}
    need = set()
    for t in have:
        exps = term_exponents(t)
        syms = sorted(exps)
        # every monomial below t: each exponent from 0 to its own, not all equal to t's
        for combo in itertools.product(*[range(exps[x] + 1) for x in syms]):
            sub = {x: e for x, e in zip(syms, combo) if e > 0}
            if sub and sub != exps:
                need.add(_name_from_exponents(sub))
    return _sort_terms(sorted(need - have), sorted({x for t in have for x in term_exponents(t)}))


def _symbols_list(symbols):
    out = list(symbols)
    for s in out:
        if not (isinstance(s, str) and len(s) == 1 and s.isupper()):
            raise ValueError(f"factor symbols are single upper-case letters, got {s!r}")
    if len(set(out)) != len(out):
        raise ValueError(f"repeated factor symbol in {symbols!r}")
    return out


def _contains(big, small):
    """True if monomial ``big`` contains ``small`` (every exponent of small <= that of big)."""
    return big != small and all(big.get(s, 0) >= e for s, e in small.items())


# ------------------------------------------------------------------------------------------------
# factors (natural units)
# ------------------------------------------------------------------------------------------------
def _factor_get(f, key):
    if isinstance(f, Mapping):
        return f[key]
    return getattr(f, key)


def _factor_name(f, default):
    try:
        name = _factor_get(f, "name")
    except (KeyError, AttributeError):
        return default
    return name or default


def _factors_by_symbol(factors, symbols):
    """Normalise ``factors`` (mapping symbol -> factor, or sequence in symbol order)."""
    if isinstance(factors, Mapping):
        missing = [s for s in symbols if s not in factors]
        if missing:
            raise KeyError(f"no factor given for symbol(s) {missing}")
        return {s: factors[s] for s in symbols}
    factors = list(factors)
    if len(factors) != len(symbols):
        raise ValueError(f"{len(factors)} factors given for symbols {symbols}")
    return dict(zip(symbols, factors))


# ------------------------------------------------------------------------------------------------
# the fit
# ------------------------------------------------------------------------------------------------
def _model_matrix(coded, terms, symbols, block=None, block_levels=()):
    """Model matrix (DataFrame) with an ``Intercept`` column and one column per term; with a
    ``block`` column, one more column per block level after the first (:func:`block_column`),
    effect-coded (+1 in that block, -1 in the first, 0 elsewhere): the block effects sum to zero,
    so the intercept and every term read as the average over the blocks."""
    cols = {INTERCEPT: np.ones(len(coded))}
    for t in terms:
        col = np.ones(len(coded))
        for s, e in term_exponents(t).items():
            col = col * np.asarray(coded[s], dtype=float) ** e
        cols[t] = col
    if block is not None:
        b = coded[block].to_numpy()
        first = block_levels[0]
        for lev in block_levels[1:]:
            cols[block_column(lev)] = np.where(b == lev, 1.0, np.where(b == first, -1.0, 0.0))
    return pd.DataFrame(cols, index=coded.index)


def _block_levels(column):
    """The sorted levels of a block column; a missing block raises ValueError."""
    if column.isna().any():
        raise ValueError(f"block column {column.name!r}: {int(column.isna().sum())} run(s) "
                         "without a block")
    levels = list(pd.unique(column))
    try:
        return sorted(levels)
    except TypeError:           # mixed types: a stable order all the same
        return sorted(levels, key=lambda v: (type(v).__name__, str(v)))


def block_column(level):
    """Name of a block level's column in a blocked model matrix, e.g. ``'Block[2]'``."""
    return f"Block[{level}]"


def _pure_error(settings, y, block_columns=None):
    """(SS [response unit^2], df) of pure error: ``y`` about one mean per distinct row of
    ``settings`` (the coded factors), and with ``block_columns`` (a blocked model matrix's
    block columns) about those means plus the block effects (replicates in different blocks
    differ by their blocks too). SS 0 where df is 0."""
    key = settings.astype(float).round(10)
    groups = key.apply(tuple, axis=1) if key.shape[1] else pd.Series(0, index=key.index)
    if block_columns is None:
        g = pd.Series(y, index=key.index).groupby(groups.values)
        return float(g.apply(lambda v: np.sum((v - v.mean()) ** 2)).sum()), int((g.size() - 1).sum())
    cells = pd.get_dummies(pd.Series(groups.values, dtype=object)).to_numpy(dtype=float)
    xs = np.hstack([cells, block_columns])
    beta, *_ = np.linalg.lstsq(xs, y, rcond=None)
    df_pe = int(len(y) - np.linalg.matrix_rank(xs))
    return (float(np.sum((y - xs @ beta) ** 2)) if df_pe > 0 else 0.0), df_pe


class RSMFit:
    """An OLS response surface in coded factors (built by :func:`fit`; do not construct directly).

    Attributes
    ----------
    response : str
        Name of the response column.
    symbols : list of str
        Factor symbols, in the column order :meth:`predict` expects for arrays.
    terms : list of str
        Model terms (canonical names, without ``Intercept``), Design-Expert order.
    data : DataFrame
        The runs used (factor columns, response, and ``run_order`` if supplied).
    model_matrix : DataFrame
        X, columns ``Intercept`` + :attr:`terms`.
    results : statsmodels RegressionResults
        The underlying ``statsmodels.api.OLS(y, X).fit()``.
    coefficients : Series
        Estimates, index ``Intercept``, terms [response unit per coded unit^degree]; with
        blocks, the average over the blocks (the block effects are in :attr:`block_effects`).
    block : str or None
        The data column that names each run's block (e.g. ``seed``: runs on one packing), or
        None for an unblocked fit.
    block_effects : Series
        With blocks: every block level's offset from the block average [response unit]
        (effect coding: they sum to zero); empty otherwise.
    std_errors : Series
        Standard errors of the coefficients [response unit].
    conf_int95 : DataFrame
        95 % two-sided t intervals, columns ``low``, ``high`` [response unit].
    vif : Series
        Variance inflation factor per term (not for the intercept) [-]:
        ``1 / (1 - R_j^2)``, R_j^2 of term column j regressed on all other columns (with
        intercept) -- Design-Expert's VIF; 1 for an orthogonal column [MMA16].
    anova : DataFrame
        Analysis of variance.  Index (rows):

        ``Block``
            (blocked fits only) the blocks' sum of squares, taken out first (sequential: Cor
            Total - Residual of intercept + blocks); no F test, as Design-Expert prints it.
        ``Model``
            regression on all terms (sum_sq = Cor Total - Block - Residual, df = number of
            terms).
        each term (e.g. ``A``, ``AB``, ``A2``)
            Type III (partial) sum of squares: the increase of the residual sum of squares when
            that term alone is dropped from the model, all others kept (extra sum of squares
            [DS98 Ch. 6]); equals the sequential SS for orthogonal columns.  Terms' SS need not
            add up to the Model SS.
        ``Residual``
            error of the fitted model, df = n - p.
        ``Lack of Fit``
            Residual - Pure Error (df likewise) [DS98 Sec. 2.1].
        ``Pure Error``
            SS of the responses about their group means, groups = runs with identical settings of
            all factors in :attr:`symbols` (any replicated point, not only centre points);
            df = sum over groups of (n_g - 1).  With blocks: the residual of one mean per
            distinct setting plus the block effects (replicates in different blocks differ by
            their blocks too).  Without replicates both rows are NaN (see :attr:`notes`).
        ``Cor Total``
            total SS corrected for the mean, df = n - 1.  With blocks, R2, adjusted and
            predicted R2 are taken over Cor Total - Block, as Design-Expert does.

        Columns:

        ``sum_sq``  sum of squares [response unit^2].
        ``df``      degrees of freedom [-] (float, NaN where undefined).
        ``mean_sq`` sum_sq / df [response unit^2] (NaN for ``Cor Total``).
        ``F``       F value [-]: MS_term / MS_Residual for ``Model`` and terms; MS_LoF / MS_PE
                    for ``Lack of Fit``; NaN elsewhere.
        ``p``       P(F(df, df_denominator) > F) [-] ("Prob > F"), NaN where F is NaN.
    stats : dict
        ``std_dev`` root mean square error [response unit]; ``mean`` mean response [response
        unit]; ``CV_pct`` 100 std_dev / mean [%]; ``R2`` 1 - SS_res/SS_tot [-]; ``adj_R2`` 1 -
        (SS_res/(n-p))/(SS_tot/(n-1)) [-]; ``PRESS`` sum (e_i / (1 - h_ii))^2 [response unit^2]
        [A74] (NaN if some h_ii = 1); ``pred_R2`` 1 - PRESS/SS_tot [-]; ``adeq_precision``
        (max y_hat - min y_hat) / sqrt(p MSE / n) over the design points [-] (Design-Expert's
        signal-to-noise ratio; > 4 is desirable [SE]; with blocks y_hat is the block-free
        surface and p MSE / n its mean prediction variance there); ``n`` number of runs; ``p`` number of
        model parameters including the intercept; ``df_residual`` n - p.
    residuals : DataFrame
        Per run (index = data index).  Columns: ``actual`` observed response [response unit];
        ``predicted`` fitted value [response unit]; ``residual`` actual - predicted [response
        unit]; ``leverage`` h_ii, diagonal of the hat matrix [-]; ``studentized_internal``
        e_i / (s sqrt(1 - h_ii)) [-]; ``studentized_external`` e_i / (s_(i) sqrt(1 - h_ii)),
        s_(i) the residual std. dev. without run i [-] [BKW80] (Design-Expert's "Externally
        Studentized Residuals"); ``cooks_distance`` r_i^2 h_ii / (p (1 - h_ii)), r_i internally
        studentized [-] [C77]; ``run_order`` the data's ``run_order`` column if present, else
        1..n in data order [-].
    notes : list of str
        Warnings about the analysis (no replication, zero lack-of-fit df, leverage 1, ...).
    elimination_log : list of (str, float)
        (term, p at removal) in removal order, filled by :func:`backward_eliminate`; empty
        otherwise.
    """

    def __init__(self, data, response, terms, symbols, block=None):
        self.response = response
        self.symbols = list(symbols)
        self.terms = list(terms)
        self.notes = []
        self.elimination_log = []
        self.data = data
        self.block = block
        self.block_levels = _block_levels(data[block]) if block is not None else []
        if block is not None and len(self.block_levels) < 2:
            self.block, self.block_levels = None, []
            self.notes.append(f"one block only ({block}): fitted without blocks")
        y = pd.Series(np.asarray(data[response], dtype=float), index=data.index, name=response)
        X = _model_matrix(data, self.terms, self.symbols, self.block, self.block_levels)
        self.model_matrix = X
        n, p = X.shape
        rank = np.linalg.matrix_rank(X.values)
        if rank < p:
            raise ValueError(f"model matrix is rank deficient ({rank} < {p}): some of the terms "
                             f"{self.terms} are aliased in this design")
        if n - p < 1:
            raise ValueError(f"{n} runs cannot fit {p} parameters with residual degrees of "
                             "freedom left")
        res = sm.OLS(y, X).fit()
        self.results = res
        model_cols = [INTERCEPT] + self.terms
        self.coefficients = res.params[model_cols].copy()
        self.std_errors = res.bse[model_cols].copy()
        ci = res.conf_int(alpha=0.05).loc[model_cols]
        ci.columns = ["low", "high"]
        self.conf_int95 = ci
        self.block_effects = pd.Series(dtype=float, name="block_effect")
        if self.block is not None:
            b = {lev: float(res.params[block_column(lev)]) for lev in self.block_levels[1:]}
            b = {self.block_levels[0]: -sum(b.values()), **b}
            self.block_effects = pd.Series(b, name="block_effect", dtype=float)
        self.vif = self._compute_vif(X)
        self._compute_anova(y, X)
        self._compute_diagnostics(y)

    # --- pieces ---------------------------------------------------------------------------------
    def _compute_vif(self, X):
        vif = {}
        for t in self.terms:
            others = X.drop(columns=[t])
            xj = X[t].values
            beta, *_ = np.linalg.lstsq(others.values, xj, rcond=None)
            ss_res = float(np.sum((xj - others.values @ beta) ** 2))
            ss_tot = float(np.sum((xj - xj.mean()) ** 2))
            vif[t] = ss_tot / ss_res if ss_res > 0 else math.inf
        return pd.Series(vif, dtype=float, name="VIF")

    def _compute_anova(self, y, X):
        res = self.results
        n, p = X.shape
        yv = y.values
        ss_tot = float(np.sum((yv - yv.mean()) ** 2))
        ss_res = float(np.sum(res.resid.values ** 2))
        df_res = n - p
        ms_res = ss_res / df_res
        ss_block, df_block = 0.0, 0
        if self.block is not None:
            xb = X[[INTERCEPT] + [block_column(v) for v in self.block_levels[1:]]].values
            beta, *_ = np.linalg.lstsq(xb, yv, rcond=None)
            ss_block = ss_tot - float(np.sum((yv - xb @ beta) ** 2))
            df_block = len(self.block_levels) - 1
        ss_model = ss_tot - ss_block - ss_res
        df_model = len(self.terms)
        cov_unscaled = res.normalized_cov_params  # (X'X)^-1
        rows = {}

        def _row(ss, df, denom_ms=ms_res, denom_df=df_res, test=True):
            ms = ss / df if df > 0 else math.nan
            if test and df > 0 and denom_df > 0 and denom_ms > 0:
                F = ms / denom_ms
                pv = float(_st.f.sf(F, df, denom_df))
            else:
                F = pv = math.nan
            return [ss, float(df), ms, F, pv]

        if self.block is not None:
            rows["Block"] = _row(ss_block, df_block, test=False)
        rows["Model"] = _row(ss_model, df_model)
        for t in self.terms:
            # Type III: b_j^2 / [(X'X)^-1]_jj  ==  SSE(model without t) - SSE(full model)
            ss_t = float(self.coefficients[t] ** 2 / cov_unscaled.loc[t, t])
            rows[t] = _row(ss_t, 1)
        rows["Residual"] = _row(ss_res, df_res, test=False)

        ss_pe, df_pe = _pure_error(
            self.data[self.symbols], yv,
            X[[block_column(v) for v in self.block_levels[1:]]].values if self.block is not None else None)
        if df_pe == 0:
            self.notes.append(("no factor setting replicated within a block" if self.block is not None
                               else "no replicated factor settings")
                              + ": Lack of Fit and Pure Error cannot be separated (rows set to NaN)")
            rows["Lack of Fit"] = [math.nan] * 5
            rows["Pure Error"] = [math.nan] * 5
        else:
            df_lof = df_res - df_pe
            ss_lof = max(ss_res - ss_pe, 0.0) if df_lof > 0 else ss_res - ss_pe
            ms_pe = ss_pe / df_pe
            if df_lof == 0:
                self.notes.append("as many parameters as distinct design points: no degrees of "
                                  "freedom for Lack of Fit")
            if ss_pe <= 1e-12 * max(1.0, float(np.sum(yv ** 2))):
                # a deterministic simulation run twice on one packing seed gives the same
                # number: replicates must differ in what scatters (another seed)
                self.notes.append("the replicates are identical (pure error 0): Lack of Fit cannot "
                                  "be tested; replicate on other packing seeds")
            rows["Lack of Fit"] = _row(ss_lof, df_lof, denom_ms=ms_pe, denom_df=df_pe)
            rows["Pure Error"] = _row(ss_pe, df_pe, test=False)
        rows["Cor Total"] = [ss_tot, float(n - 1), math.nan, math.nan, math.nan]
        self.anova = pd.DataFrame.from_dict(rows, orient="index",
                                            columns=["sum_sq", "df", "mean_sq", "F", "p"])
        # Design-Expert's R2 of a blocked design leaves the blocks' SS out of the total
        self._ss_tot, self._ss_res, self._ms_res = ss_tot - ss_block, ss_res, ms_res
        self._df_tot = n - 1 - df_block

    def _compute_diagnostics(self, y):
        res = self.results
        n, p = self.model_matrix.shape
        infl = res.get_influence()
        h = np.asarray(infl.hat_matrix_diag, dtype=float)
        e = res.resid.values
        yhat = res.fittedvalues.values
        s = math.sqrt(self._ms_res)
        df_res = n - p
        one_minus_h = 1.0 - h
        lev1 = one_minus_h <= 1e-10
        with np.errstate(divide="ignore", invalid="ignore"):
            r_int = np.where(lev1, np.nan, e / (s * np.sqrt(one_minus_h)))
            if df_res > 1:
                s2_i = (df_res * s ** 2 - e ** 2 / one_minus_h) / (df_res - 1)
                r_ext = np.where(lev1 | (s2_i <= 0), np.nan, e / np.sqrt(s2_i * one_minus_h))
            else:
                r_ext = np.full(n, np.nan)
            cook = np.where(lev1, np.nan, r_int ** 2 * h / (p * one_minus_h))
        if "run_order" in self.data.columns:
            run_order = np.asarray(self.data["run_order"])
        else:
            run_order = np.arange(1, n + 1)
        self.residuals = pd.DataFrame({
            "actual": y.values, "predicted": yhat, "residual": e, "leverage": h,
            "studentized_internal": r_int, "studentized_external": r_ext,
            "cooks_distance": cook, "run_order": run_order}, index=y.index)
        if lev1.any():
            self.notes.append("some runs have leverage 1: PRESS and predicted R2 are undefined")
            press = math.nan
        else:
            press = float(np.sum((e / one_minus_h) ** 2))
        ss_tot = self._ss_tot
        mean = float(y.mean())
        # mean prediction variance of the surface over the design points (p MSE / n unblocked:
        # the leverages sum to p); with blocks, of the block-free surface, whose range is the
        # signal (the blocks' offsets are not)
        Xs = _model_matrix(self.data, self.terms, self.symbols)
        C = res.normalized_cov_params.loc[Xs.columns, Xs.columns].values
        mean_var = float(np.mean(np.einsum("ij,jk,ik->i", Xs.values, C, Xs.values))) * self._ms_res
        yhat_s = Xs.values @ self.coefficients[Xs.columns].values
        self.stats = {
            "std_dev": s,
            "mean": mean,
            "CV_pct": 100.0 * s / mean if mean != 0 else math.nan,
            "R2": 1.0 - self._ss_res / ss_tot,
            "adj_R2": 1.0 - (self._ss_res / df_res) / (ss_tot / self._df_tot),
            "pred_R2": 1.0 - press / ss_tot,
            "PRESS": press,
            "adeq_precision": (float(yhat_s.max() - yhat_s.min()) / math.sqrt(mean_var)
                               if mean_var > 0 else math.nan),
            "n": int(n),
            "p": int(p),
            "df_residual": int(df_res),
        }

    # --- use ------------------------------------------------------------------------------------
    def _coded_frame(self, coded):
        if isinstance(coded, pd.DataFrame):
            missing = [s for s in self.symbols if s not in coded.columns]
            if missing:
                raise KeyError(f"coded points lack factor column(s) {missing}")
            return coded[self.symbols].astype(float)
        if isinstance(coded, pd.Series):
            return coded[self.symbols].astype(float).to_frame().T
        arr = np.asarray(coded, dtype=float)
        if arr.ndim == 1:
            arr = arr.reshape(1, -1)
        if arr.ndim != 2 or arr.shape[1] != len(self.symbols):
            raise ValueError(f"coded points must have {len(self.symbols)} columns "
                             f"({''.join(self.symbols)}), got shape {arr.shape}")
        return pd.DataFrame(arr, columns=self.symbols)

    def predict(self, coded):
        """Predicted response [response unit] at coded points.

        ``coded``: DataFrame with the symbol columns, a Series indexed by symbol, or an array of
        shape (n, k) / (k,) with columns in :attr:`symbols` order.  Returns a 1-D ndarray.
        """
        if not isinstance(coded, (pd.DataFrame, pd.Series)):
            # arrays (the optimiser's millions of single points): numpy only; the frame path
            # below cost ~10 ms a point, most of an optimisation's time
            arr = np.asarray(coded, dtype=float)
            arr = arr.reshape(1, -1) if arr.ndim == 1 else arr
            if arr.ndim != 2 or arr.shape[1] != len(self.symbols):
                raise ValueError(f"coded points must have {len(self.symbols)} columns "
                                 f"({''.join(self.symbols)}), got shape {arr.shape}")
            powers, beta = self._polynomial()
            return np.prod(arr[:, None, :] ** powers[None, :, :], axis=2) @ beta
        frame = self._coded_frame(coded)
        X = _model_matrix(frame, self.terms, self.symbols)      # blocked fits: the block average
        return X.values @ self.coefficients[X.columns].values

    def _polynomial(self):
        """(exponents [term, symbol], coefficients [term]) of the model, the intercept first
        (what :meth:`predict` evaluates on arrays); cached."""
        cache = getattr(self, "_poly_cache", None)
        if cache is None:
            names = [INTERCEPT] + list(self.terms)
            powers = np.array([[term_exponents(t).get(sym, 0) for sym in self.symbols]
                               for t in names], dtype=float).reshape(len(names), len(self.symbols))
            cache = (powers, self.coefficients[names].to_numpy(dtype=float))
            self._poly_cache = cache
        return cache

    def confirmation(self, coded, n=1, level=0.95):
        """Design-Expert's point prediction / confirmation of one coded point: the predicted mean
        [response unit], its confidence interval, and the prediction interval for the mean of
        ``n`` new runs there (a confirmation passes when that mean falls inside it).

        se_mean = s sqrt(x0' (X'X)^-1 x0), se_pred = s sqrt(1/n + x0' (X'X)^-1 x0), both with
        the residual's t quantile (Montgomery, Design and Analysis of Experiments, 10.4-10.6).

        Returns {"predicted", "se_mean", "se_pred", "n", "level", "ci_low", "ci_high",
        "pi_low", "pi_high", "df"}.

        A line through (-1, 1), (0, 2), (0, 2.2), (1, 3): y = 2.05 + 1.0 A, s^2 = 0.03 / 2 =
        0.015 on 2 df; at x0 = (1, 0.5), x0'(X'X)^-1 x0 = 1/4 + 0.25/2 = 0.375, so se_mean =
        sqrt(0.015 x 0.375) = 0.075 and, for 2 runs, se_pred = sqrt(0.015 x (1/2 + 0.375)) =
        0.1146; t(0.975, 2) = 4.303 (for n = 1 the interval is statsmodels' ``obs_ci``).

        >>> d = pd.DataFrame({'A': [-1, 0, 0, 1], 'y': [1.0, 2.0, 2.2, 3.0]})
        >>> c = fit(d, 'y', terms=['A']).confirmation([0.5], n=2)
        >>> round(c['predicted'], 3), round(c['se_mean'], 4), round(c['se_pred'], 4)
        (2.55, 0.075, 0.1146)
        >>> round(c['pi_low'], 3), round(c['pi_high'], 3)
        (2.057, 3.043)
        """
        if n < 1:
            raise ValueError(f"confirmation: n must be >= 1 runs, got {n}")
        frame = self._coded_frame(coded)
        if len(frame) != 1:
            raise ValueError(f"confirmation: one coded point, got {len(frame)}")
        x0 = _model_matrix(frame, self.terms, self.symbols)
        cols = list(x0.columns)
        v = x0.values[0]
        cov = self.results.normalized_cov_params.loc[cols, cols].values
        h0 = float(v @ cov @ v)
        s2 = self._ms_res
        df = int(self.stats["df_residual"])
        t = float(_st.t.ppf(0.5 + level / 2, df))
        pred = float(v @ self.coefficients[cols].values)
        se_mean = math.sqrt(s2 * h0)
        se_pred = math.sqrt(s2 * (1.0 / n + h0))
        return {"predicted": pred, "se_mean": se_mean, "se_pred": se_pred, "n": int(n),
                "level": level, "df": df, "ci_low": pred - t * se_mean, "ci_high": pred + t * se_mean,
                "pi_low": pred - t * se_pred, "pi_high": pred + t * se_pred}

    def term_power(self, term, coefficient, alpha=0.05, replicates=1, sigma=None):
        """Power of this design to find a term: the probability that the two-sided t test of
        ``term`` (level ``alpha``) rejects 0 when its true coefficient is ``coefficient``
        [response unit per coded unit^degree], the design run ``replicates`` times over with the
        same model. The noise sd is ``sigma`` [response unit], by default this fit's residual
        sd (``stats['std_dev']``) -- which makes it a planning figure: how many repeats of the
        design a published effect of that size needs before our scatter lets it show.

        se = sigma sqrt(c_jj / r), c_jj the term's diagonal of (X'X)^-1 and r = ``replicates``;
        the test statistic is noncentral t with df = r n - p and noncentrality coefficient / se
        (Montgomery, Design and Analysis of Experiments, 10.3 and 14.1).

        Returns {"term", "coefficient", "se", "df", "noncentrality" (|coefficient| / se),
        "power", "replicates", "alpha", "sigma"}.

        A one-factor line at x = -1, 0, 0, 1 has c_AA = 1/2: with sigma 1 the slope's se is
        0.707 on 2 df; a true slope of 3 gives power 0.60, and 4 repeats of the design (14 df,
        se 0.354) give 1.0:

        >>> d = pd.DataFrame({'A': [-1, 0, 0, 1], 'y': [1.0, 2.0, 2.2, 3.0]})
        >>> f = fit(d, 'y', terms=['A'])
        >>> round(f.term_power('A', 3.0, sigma=1.0)['power'], 2)
        0.6
        >>> p4 = f.term_power('A', 3.0, sigma=1.0, replicates=4)
        >>> p4['df'], round(p4['se'], 3), round(p4['power'], 3)
        (14, 0.354, 1.0)
        """
        term = canonical_term(term)
        if term not in self.terms:
            raise ValueError(f"term_power: {term!r} is not a term of this model ({self.terms})")
        if replicates < 1:
            raise ValueError(f"term_power: replicates must be >= 1, got {replicates}")
        s = float(self.stats["std_dev"] if sigma is None else sigma)
        n, p = self.model_matrix.shape
        c = float(self.results.normalized_cov_params.loc[term, term])
        se = s * math.sqrt(c / replicates)
        df = int(replicates * n - p)
        t = float(_st.t.ppf(1 - alpha / 2, df))
        nc = abs(float(coefficient)) / se if se > 0 else math.inf
        with np.errstate(all="ignore"):
            # the far tail of a large noncentrality comes back NaN from scipy's boost: it is 0
            tails = [float(_st.nct.sf(t, df, nc)), float(_st.nct.cdf(-t, df, nc))]
        power = min(1.0, sum(x for x in tails if np.isfinite(x)))
        return {"term": term, "coefficient": float(coefficient), "se": se, "df": df,
                "noncentrality": nc, "power": power, "replicates": int(replicates),
                "alpha": alpha, "sigma": s}

    def replicates_for_power(self, term, coefficient, power=0.8, alpha=0.05, sigma=None,
                             max_replicates=100):
        """The fewest repeats of the whole design (1, 2, ...) whose :meth:`term_power` for
        ``coefficient`` reaches ``power``; None if ``max_replicates`` do not.

        >>> d = pd.DataFrame({'A': [-1, 0, 0, 1], 'y': [1.0, 2.0, 2.2, 3.0]})
        >>> fit(d, 'y', terms=['A']).replicates_for_power('A', 1.0, sigma=1.0)
        5
        """
        for r in range(1, int(max_replicates) + 1):
            if self.term_power(term, coefficient, alpha=alpha, replicates=r,
                               sigma=sigma)["power"] >= power:
                return r
        return None

    def equation_coded(self, digits=4):
        """The coded equation, e.g. ``'PC = 15.67 + 3.43*A + ... + 1.2*A^2'`` (``digits``
        significant figures)."""
        return _equation(self.response, [(term_label(t) if t != INTERCEPT else "1", c)
                                          for t, c in self.coefficients.items()], digits)

    def natural_coefficients(self, factors):
        """The polynomial rewritten in natural units, expanded exactly.

        ``factors``: mapping symbol -> factor, or a sequence in :attr:`symbols` order.  Each factor
        has ``centre`` and ``half_range`` (coded = (x - centre) / half_range; half_range may be
        negative) and optionally ``name`` (attributes or mapping keys); the name defaults to the
        symbol.  Returns a Series indexed ``'1'``, ``'Ln_mm'``, ``'Ln_mm*v_ms'``, ``'Ln_mm^2'``,
        ... [response unit per natural unit^degree], Design-Expert order.
        """
        fs = _factors_by_symbol(factors, self.symbols)
        names = {s: str(_factor_name(f, s)) for s, f in fs.items()}
        a = {}
        b = {}
        for s, f in fs.items():
            hr = float(_factor_get(f, "half_range"))
            c = float(_factor_get(f, "centre"))
            if hr == 0:
                raise ValueError(f"factor {s} has half_range 0")
            a[s], b[s] = 1.0 / hr, -c / hr  # coded = a*x + b
        acc = {}
        for t, coef in self.coefficients.items():
            # prod_s (a_s x_s + b_s)^e_s, expanded binomially
            partial = {(): float(coef)}
            for s, e in term_exponents(t).items():
                nxt = {}
                for key, val in partial.items():
                    for k in range(e + 1):
                        w = math.comb(e, k) * a[s] ** k * b[s] ** (e - k)
                        kk = tuple(sorted(dict(key, **({s: k} if k else {})).items()))
                        nxt[kk] = nxt.get(kk, 0.0) + val * w
                partial = nxt
            for key, val in partial.items():
                acc[key] = acc.get(key, 0.0) + val
        keys = sorted(acc, key=lambda kk: _order_key(dict(kk), self.symbols))
        labels = [term_label(_name_from_exponents(dict(kk)), names=names) for kk in keys]
        return pd.Series([acc[k] for k in keys], index=labels, name=self.response, dtype=float)

    def equation_natural(self, factors, digits=6):
        """The natural-unit equation, e.g. ``'M = 80.1 + 0.02*Ln_mm - ...'``."""
        nat = self.natural_coefficients(factors)
        return _equation(self.response, list(nat.items()), digits)

    def normal_plot_data(self, kind="residual", a=0.375):
        """Points of a normal probability plot of the residuals.

        ``kind``: a column of :attr:`residuals` (``'residual'``, ``'studentized_internal'``,
        ``'studentized_external'``).  Returns a DataFrame sorted by value with columns
        ``run`` (index label of the run), ``value`` (ordered residual) [response unit, or - if
        studentized], ``probability_pct`` plotting position 100 (i - a)/(n + 1 - 2a), i = 1..n
        [%], and ``normal_quantile`` the standard-normal quantile of that probability [-].
        ``a = 3/8`` is Blom's choice [B58]; ``a = 0.5`` gives Hazen's (i - 0.5)/n.
        """
        v = self.residuals[kind].dropna().sort_values(kind="mergesort")
        n = len(v)
        i = np.arange(1, n + 1)
        prob = (i - a) / (n + 1 - 2 * a)
        return pd.DataFrame({"run": v.index, "value": v.values, "probability_pct": 100 * prob,
                             "normal_quantile": _st.norm.ppf(prob)})

    def __repr__(self):
        return (f"<RSMFit {self.response} ~ {' + '.join(self.terms) or '1'}; "
                f"n={self.stats['n']}, R2={self.stats['R2']:.4f}>")


def _fmt(v, digits):
    return f"{v:.{digits}g}"


def _equation(lhs, pairs, digits):
    parts = []
    for label, c in pairs:
        c = float(c)
        mag = _fmt(abs(c), digits)
        body = mag if label == "1" else f"{mag}*{label}"
        if not parts:
            parts.append(("-" if c < 0 else "") + body)
        else:
            parts.append(("- " if c < 0 else "+ ") + body)
    return f"{lhs} = " + (" ".join(parts) if parts else "0")


# ------------------------------------------------------------------------------------------------
# public functions
# ------------------------------------------------------------------------------------------------
def _resolve(data, response, terms, symbols):
    if response not in data.columns:
        raise KeyError(f"response column {response!r} not in data")
    if terms is not None:
        terms = [canonical_term(t) for t in terms]
        terms = [t for t in terms if t != INTERCEPT]
        if len(set(terms)) != len(terms):
            raise ValueError(f"repeated term in {terms}")
    note = None
    if symbols is None:
        if terms is not None:
            symbols = sorted({s for t in terms for s in term_exponents(t)})
        else:
            symbols = sorted(c for c in data.columns
                             if isinstance(c, str) and len(c) == 1 and c.isupper() and c != response)
            note = ("factor symbols inferred from the single-letter data columns: "
                    + ", ".join(symbols))
    symbols = _symbols_list(symbols)
    if terms is None:
        terms = quadratic_terms(symbols)
    unknown = sorted({s for t in terms for s in term_exponents(t)} - set(symbols))
    if unknown:
        raise ValueError(f"terms use symbol(s) {unknown} not among the factors {symbols}")
    missing = [s for s in symbols if s not in data.columns]
    if missing:
        raise KeyError(f"data lack coded factor column(s) {missing}")
    return _sort_terms(terms, symbols), symbols, note


def fit(data, response, terms=None, symbols=None, block=None):
    """Fit a response surface by OLS (``statsmodels.api.OLS`` on a model matrix built here).

    ``data``: DataFrame with coded factor columns named by symbol and the ``response`` column
    (optionally a ``run_order`` column).  ``terms``: term names (default: full quadratic in the
    symbols); the intercept is always included.  ``symbols``: the factors (default: the letters
    used by ``terms``, else every single-upper-case-letter column except the response), in the
    order :meth:`RSMFit.predict` expects; all of them define replicate groups for pure error.
    Rows with a missing response are dropped.  ``block``: a data column naming each run's
    block (e.g. the packing ``seed`` of a heap: runs on one packing share its offset), fitted as
    effect-coded block effects (:attr:`RSMFit.block_effects`, a ``Block`` row in the ANOVA); the
    surface then reads as the average over the blocks, and :meth:`RSMFit.predict` predicts it.
    Returns an :class:`RSMFit`.

    A line y = 2 + 2 A measured in two blocks offset by -+0.5: the blocked fit finds both.

    >>> d = pd.DataFrame({"A": [-1, 0, 1, -1, 0, 1], "b": [1, 1, 1, 2, 2, 2],
    ...                   "y": [-0.5, 1.5, 3.5, 0.5, 2.5, 4.5]})
    >>> f = fit(d, "y", terms=["A"], block="b")
    >>> round(f.coefficients["A"], 6), round(f.coefficients["Intercept"], 6)
    (2.0, 2.0)
    >>> f.block_effects.round(6).to_dict()
    {1: -0.5, 2: 0.5}
    >>> list(f.anova.index)[:2], round(f.anova.loc["Block", "sum_sq"], 6)
    (['Block', 'Model'], 1.5)
    """
    terms, symbols, note = _resolve(data, response, terms, symbols)
    keep = symbols + [response] + ([block] if block is not None else []) + \
        (["run_order"] if "run_order" in data.columns else [])
    if block is not None and block not in data.columns:
        raise KeyError(f"block column {block!r} not in data")
    if block is not None and block in symbols:
        raise ValueError(f"block column {block!r} is also a factor symbol")
    d = data[keep].dropna(subset=[response])
    if d[symbols].isna().any().any():
        raise ValueError("missing coded factor values")
    result = RSMFit(d, response, terms, symbols, block=block)
    if note:
        result.notes.insert(0, note)
    return result


def backward_eliminate(data, response, terms=None, alpha_out=0.1, hierarchical=True,
                       symbols=None, block=None):
    """Backward elimination by p-value; returns the :class:`RSMFit` of the reduced model.

    Starting from ``terms`` (default: full quadratic), repeatedly refit and remove the single term
    with the largest Type III p-value above ``alpha_out``.  With ``hierarchical=True`` a term is
    not a candidate while a remaining term contains it (a main effect stays while any of its
    interactions or squares remains; ``AB`` stays while ``A2B`` remains) [MMA16].  The steps are
    recorded on the result as ``elimination_log``: a list of ``(term, p)`` in removal order.
    """
    terms, symbols, _ = _resolve(data, response, terms, symbols)
    log = []
    current = fit(data, response, terms, symbols, block=block)
    while current.terms:
        pv = current.anova.loc[current.terms, "p"]
        cands = []
        for t in current.terms:
            if not (pv[t] > alpha_out):
                continue
            if hierarchical:
                et = term_exponents(t)
                if any(_contains(term_exponents(u), et) for u in current.terms if u != t):
                    continue
            cands.append(t)
        if not cands:
            break
        worst = max(cands, key=lambda t: pv[t])  # ties: first in model order
        log.append((worst, float(pv[worst])))
        current = fit(data, response, [t for t in current.terms if t != worst], symbols, block=block)
    current.elimination_log = log
    return current


def compare_coefficients(fit, printed, tol):
    """Refitted vs printed coefficients.

    ``printed``: ``{term: value}`` (aliases such as ``'A^2'`` accepted; ``'Intercept'`` or ``'1'``
    for the constant).  ``tol``: absolute tolerance, a number or ``{term: tol}``.
    Returns a DataFrame, one row per printed term, columns ``term`` (canonical name),
    ``printed`` [response unit], ``refit`` (NaN if the term is not in the fit) [response unit],
    ``difference`` refit - printed [response unit], ``within_tol`` |difference| <= tol [bool].
    """
    rows = []
    for key, val in printed.items():
        t = canonical_term(key)
        refit = float(fit.coefficients[t]) if t in fit.coefficients.index else math.nan
        tt = float(tol.get(key, tol.get(t)) if isinstance(tol, Mapping) else tol)
        diff = refit - float(val)
        rows.append({"term": t, "printed": float(val), "refit": refit, "difference": diff,
                     "within_tol": bool(abs(diff) <= tt)})
    return pd.DataFrame(rows, columns=["term", "printed", "refit", "difference", "within_tol"])


def _fmt_p(p):
    """A p-value as Design-Expert prints it (4 decimals, ``< 0.0001``), with more digits where
    4 would round it onto the 0.05 or 0.1 line the verdicts read, so that the printed value
    and its verdict agree.

    >>> _fmt_p(0.04996), _fmt_p(0.0312), _fmt_p(0.100004), _fmt_p(3e-6), _fmt_p(0.049999999999)
    ('0.04996', '0.0312', '0.100004', '< 0.0001', '0.049999999999')
    """
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return ""
    if p < 1e-4:
        return "< 0.0001"
    for digits in range(4, 9):
        text = f"{p:.{digits}f}"
        if not any(float(text) == line and p != line for line in (0.05, 0.1)):
            return text
    return repr(float(p))            # the shortest text that reads back as p


def _fmt_num(v, digits):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    return f"{v:.{digits}g}"


def anova_table_markdown(fit, digits=4):
    """The ANOVA table (plus fit statistics) as a Markdown string, Design-Expert layout:
    Source | Sum of Squares | df | Mean Square | F-value | p-value | and Design-Expert's last
    column, which reads the Model and the Lack of Fit rows only (``significant`` at p < 0.05,
    else ``not significant``); p < 0.0001 printed as such."""
    unit = fit.response
    lines = [f"ANOVA for {unit} (Type III partial sums of squares)", "",
             "| Source | Sum of Squares | df | Mean Square | F-value | p-value | |",
             "|---|---:|---:|---:|---:|---:|---|"]
    for name, r in fit.anova.iterrows():
        label = term_label(name) if name not in ANOVA_SPECIAL_ROWS else name
        df = "" if math.isnan(r["df"]) else str(int(round(r["df"])))
        verdict = ""
        if name in ("Model", "Lack of Fit") and not math.isnan(r["p"]):
            verdict = "significant" if r["p"] < 0.05 else "not significant"
        lines.append(f"| {label} | {_fmt_num(r['sum_sq'], digits)} | {df} | "
                     f"{_fmt_num(r['mean_sq'], digits)} | {_fmt_num(r['F'], digits)} | "
                     f"{_fmt_p(r['p'])} | {verdict} |")
    s = fit.stats
    lines += ["", f"Std. Dev. {_fmt_num(s['std_dev'], digits)}; Mean {_fmt_num(s['mean'], digits)};"
              f" C.V. % {_fmt_num(s['CV_pct'], digits)}; R² {s['R2']:.4f}; adjusted R² "
              f"{s['adj_R2']:.4f}; predicted R² "
              f"{'N/A' if math.isnan(s['pred_R2']) else format(s['pred_R2'], '.4f')}; "
              f"PRESS {_fmt_num(s['PRESS'], digits)}; Adeq Precision "
              f"{_fmt_num(s['adeq_precision'], digits)}"]
    for note in fit.notes:
        lines.append(f"Note: {note}.")
    return "\n".join(lines) + "\n"


#: the model orders of a fit summary, each with the terms it adds to the one before
FIT_SUMMARY_ORDERS = (("Linear", linear_terms),
                      ("2FI", lambda s: linear_terms(s) + interaction_terms(s)),
                      ("Quadratic", quadratic_terms), ("Cubic", cubic_terms))


def without_categorical_powers(terms, categorical=()):
    """``terms`` without those that raise a two-level categorical factor (coded -1 / +1) to a
    power: its square is the intercept again.

    >>> without_categorical_powers(quadratic_terms("ABD"), "D")
    ['A', 'B', 'D', 'AB', 'AD', 'BD', 'A2', 'B2']
    """
    cat = set(categorical)
    return [t for t in terms if not any(e > 1 and s in cat for s, e in term_exponents(t).items())]


def fit_summary(data, response, symbols=None, block=None, alpha=0.05, categorical=()):
    """Design-Expert's Fit Summary: which polynomial order the data support, before a model is
    chosen [SE, MMA16 Sec. 3.5].

    Each order (linear, 2FI, quadratic, cubic) is fitted by least squares; an order whose
    model matrix is rank deficient is *aliased* (too few distinct points for its terms; the
    sums of squares of its estimable part are still given, with df = rank gain). Returns a dict
    of DataFrames (index: the row names below) and the suggestion:

    ``sequential``  Sequential Model Sum of Squares [Type I]. Rows ``Mean vs Total``,
                    ``Block vs Mean`` (blocked only), ``Linear vs Mean`` (``vs Block``),
                    ``2FI vs Linear``, ``Quadratic vs 2FI``, ``Cubic vs Quadratic``,
                    ``Residual`` (of the highest order fitted), ``Total`` (uncorrected).
                    Columns ``sum_sq`` [response unit^2], ``df`` [-], ``mean_sq`` [response
                    unit^2], ``F`` [-] (the added terms' mean square over the residual mean
                    square of the model that includes them), ``p`` [-], ``aliased`` (bool).
    ``lack_of_fit`` Lack of Fit Tests. One row per order and ``Pure Error``; columns as above
                    (F = MS_LoF / MS_PE); NaN without replicated points.
    ``model_summary`` Model Summary Statistics. One row per order; columns ``std_dev``
                    [response unit], ``R2``, ``adj_R2``, ``pred_R2`` [-], ``PRESS``
                    [response unit^2] (:attr:`RSMFit.stats`; pred_R2 and PRESS NaN for an
                    aliased order), ``aliased``.
    ``summary``     one row per order: ``sequential_p``, ``lack_of_fit_p``, ``adj_R2``,
                    ``pred_R2``, ``aliased``, ``suggested`` (bool).
    ``suggested``   the order printed as suggested, or None: the highest order whose added
                    terms are significant (sequential p < ``alpha``) and that is not aliased
                    (the rule the table prints; Design-Expert's Whitcomb score also weighs lack
                    of fit and the R2s, which are given beside it).

    ``data``: coded factor columns named by ``symbols`` and the ``response`` (rows without it
    are dropped); ``block``: a column naming each run's block, taken out first;
    ``categorical``: symbols of two-level categorical factors (no powers of them in any order).

    A 3^2 factorial of y = 1 + A + 0.5 B + 2 A^2 (+ noise): the quadratic is suggested, the
    cubic is aliased (9 points cannot give A^2 B, A B^2, A^3, B^3 apart from A, B).

    >>> import itertools
    >>> pts = pd.DataFrame(list(itertools.product([-1, 0, 1], repeat=2)) * 2, columns=["A", "B"])
    >>> noise = np.random.default_rng(1).normal(0, 0.05, len(pts))
    >>> pts["y"] = 1 + pts.A + 0.5 * pts.B + 2 * pts.A ** 2 + noise
    >>> fs = fit_summary(pts, "y", "AB")
    >>> fs["suggested"], fs["summary"]["aliased"].tolist()
    ('Quadratic', [False, False, False, True])
    >>> round(fs["sequential"].loc["Quadratic vs 2FI", "p"], 6) < 1e-6
    True
    """
    symbols = _symbols_list(symbols if symbols is not None else
                            sorted(c for c in data.columns if isinstance(c, str) and len(c) == 1
                                   and c.isupper() and c != response))
    keep = symbols + [response] + ([block] if block is not None else [])
    d = data[keep].dropna(subset=[response])
    y = d[response].to_numpy(float)
    n = len(y)
    levels = _block_levels(d[block]) if block is not None else []
    if block is not None and len(levels) < 2:
        block, levels = None, []

    def residual(terms):
        X = _model_matrix(d, terms, symbols, block, levels).to_numpy()
        beta, *_ = np.linalg.lstsq(X, y, rcond=None)
        return float(np.sum((y - X @ beta) ** 2)), int(np.linalg.matrix_rank(X)), X.shape[1]

    def row(ss, df, denom_ss=None, denom_df=None, aliased=False):
        ms = ss / df if df > 0 else math.nan
        F = p = math.nan
        if denom_df and denom_df > 0 and df > 0 and denom_ss > 0:
            F = ms / (denom_ss / denom_df)
            p = float(_st.f.sf(F, df, denom_df))
        return {"sum_sq": ss, "df": float(df), "mean_sq": ms, "F": F, "p": p, "aliased": aliased}

    seq = {"Mean vs Total": row(float(n * y.mean() ** 2), 1)}
    # the base every order adds to: the mean, and the blocks if any (their residual is the
    # total the R2s are taken over, as in RSMFit)
    base_ss, base_rank, _ = residual([])
    prev_name, prev_ss, prev_rank = "Mean", base_ss, base_rank
    if block is not None:
        seq["Block vs Mean"] = row(float(np.sum((y - y.mean()) ** 2)) - base_ss, base_rank - 1)
        prev_name = "Block"
    ss_pe, df_pe = _pure_error(
        d[symbols], y, _model_matrix(d, [], symbols, block, levels).to_numpy()[:, 1:]
        if block is not None else None)
    if df_pe == 0:
        ss_pe = math.nan
    lof, summ, stats_rows, suggested = {}, {}, {}, None
    last_res = None
    for name, terms_of in FIT_SUMMARY_ORDERS:
        terms = without_categorical_powers(terms_of(symbols), categorical)
        ss_res, rank, ncol = residual(terms)
        aliased = rank < ncol
        gain = rank - prev_rank
        df_res = n - rank
        if gain <= 0:
            seq[f"{name} vs {prev_name}"] = dict(row(0.0, 0), aliased=True)
            summ[name] = {"sequential_p": math.nan, "lack_of_fit_p": math.nan, "adj_R2": math.nan,
                          "pred_R2": math.nan, "aliased": True}
            stats_rows[name] = {"std_dev": math.nan, "R2": math.nan, "adj_R2": math.nan,
                                "pred_R2": math.nan, "PRESS": math.nan, "aliased": True}
            lof[name] = dict(row(math.nan, 0), aliased=True)
            continue
        seq[f"{name} vs {prev_name}"] = row(prev_ss - ss_res, gain, ss_res, df_res, aliased)
        last_res = (ss_res, df_res)
        df_lof = df_res - df_pe
        if df_pe > 0 and df_lof > 0:
            lof[name] = row(max(ss_res - ss_pe, 0.0), df_lof, ss_pe, df_pe, aliased)
        else:
            lof[name] = row(ss_res - ss_pe if df_pe > 0 else math.nan, max(df_lof, 0), aliased=aliased)
        if not aliased and df_res > 0:
            st = fit(d, response, terms, symbols, block=block).stats
            stats_rows[name] = {k: st[k] for k in ("std_dev", "R2", "adj_R2", "pred_R2", "PRESS")}
        else:
            # an aliased order: the statistics of its estimable part (no PRESS: leverage 1)
            df_tot = n - base_rank
            stats_rows[name] = {"std_dev": math.sqrt(ss_res / df_res) if df_res > 0 else math.nan,
                                "R2": 1 - ss_res / base_ss,
                                "adj_R2": (1 - (ss_res / df_res) / (base_ss / df_tot)) if df_res > 0
                                else math.nan, "pred_R2": math.nan, "PRESS": math.nan}
        stats_rows[name]["aliased"] = aliased
        p_seq = seq[f"{name} vs {prev_name}"]["p"]
        summ[name] = {"sequential_p": p_seq, "lack_of_fit_p": lof[name]["p"],
                      "adj_R2": stats_rows[name]["adj_R2"], "pred_R2": stats_rows[name]["pred_R2"],
                      "aliased": aliased}
        if not aliased and p_seq < alpha:
            suggested = name
        prev_name, prev_ss, prev_rank = name, ss_res, rank
    if last_res is not None:
        seq["Residual"] = row(last_res[0], last_res[1])
    seq["Total"] = row(float(np.sum(y ** 2)), n)
    lof["Pure Error"] = row(ss_pe, df_pe)
    summary = pd.DataFrame.from_dict(summ, orient="index")
    summary["suggested"] = summary.index == suggested
    return {"sequential": pd.DataFrame.from_dict(seq, orient="index"),
            "lack_of_fit": pd.DataFrame.from_dict(lof, orient="index"),
            "model_summary": pd.DataFrame.from_dict(stats_rows, orient="index"),
            "summary": summary, "suggested": suggested}


def fit_summary_markdown(fs, digits=4):
    """The three tables of :func:`fit_summary` as Design-Expert prints them (markdown)."""
    def mark(name, aliased):
        return " Aliased" if aliased else (" Suggested" if name == fs["suggested"] else "")
    L = ["| source | sequential p | lack of fit p | adjusted R2 | predicted R2 | |",
         "|---|---:|---:|---:|---:|---|"]
    for name, r in fs["summary"].iterrows():
        L.append(f"| {name} | {_fmt_p(r['sequential_p'])} | {_fmt_p(r['lack_of_fit_p'])} | "
                 f"{_fmt_num(r['adj_R2'], digits)} | {_fmt_num(r['pred_R2'], digits)} |"
                 f"{mark(name, r['aliased'])} |")
    for title, key in (("Sequential model sum of squares [Type I]", "sequential"),
                       ("Lack of fit tests", "lack_of_fit")):
        L += ["", f"{title}:", "", "| source | sum of squares | df | mean square | F | p | |",
              "|---|---:|---:|---:|---:|---:|---|"]
        for name, r in fs[key].iterrows():
            order = name.split(" vs ")[0]
            L.append(f"| {name} | {_fmt_num(r['sum_sq'], digits)} | {_fmt_num(r['df'], digits)} | "
                     f"{_fmt_num(r['mean_sq'], digits)} | {_fmt_num(r['F'], digits)} | "
                     f"{_fmt_p(r['p'])} |{mark(order, r['aliased']) if order in fs['summary'].index else ''} |")
    L += ["", "Model summary statistics:", "",
          "| source | std. dev. | R2 | adjusted R2 | predicted R2 | PRESS | |",
          "|---|---:|---:|---:|---:|---:|---|"]
    for name, r in fs["model_summary"].iterrows():
        L.append(f"| {name} | " + " | ".join(_fmt_num(r[c], digits) for c in
                                             ("std_dev", "R2", "adj_R2", "pred_R2", "PRESS"))
                 + f" |{mark(name, r['aliased'])} |")
    L += ["", "Suggested: the highest order whose added terms are significant and that is not "
          "aliased" + (f" ({fs['suggested']})." if fs["suggested"] else ": none.")]
    return "\n".join(L) + "\n"
