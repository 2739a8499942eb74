"""How much of the shear strength's scatter belongs to the packing: one factor per seed.

A scene's packing is generated once per seed and reused wherever that seed runs (``packing.get``
keys the shear box's packing on its seed and box only since 2026-12-20). A packing that came out
denser or better interlocked makes the whole strength higher by about one factor, at every
stress and knob value, so the runs of one seed are not independent draws: a stage that runs on
one seed calibrates that packing, not the soil.

:func:`fit_packing_factors` separates the two by least squares over every run of a study::

    log tau_i = a_j + b_j . z_i + delta_s(i) + e_i

``j`` the run's normal stress, ``z`` the knobs (a knob in ``log_knobs`` by its log), ``a_j``,
``b_j`` an intercept and slopes per stress, ``delta_s`` a factor per packing seed (sum zero over
the seeds: each packing against their mean), ``e`` the rest of the scatter. Plain numpy, no YADE.
"""
import math

import numpy as np

__all__ = ["fit_packing_factors"]


def fit_packing_factors(df, knobs=("young_scale", "friction_ss", "rolling_ss", "surface_energy"),
                        log_knobs=("young_scale",)):
    """Fit the packing factors of the shear runs ``df`` (a study's ``shear_responses.csv`` or a
    batch's ``responses.csv``: columns ``p.seed``, ``p.normal_stress`` [Pa], ``p.<knob>``,
    ``r.tau_strength_Pa`` [Pa], optionally ``r.packing_solid_fraction`` [-] and ``status``).

    Knobs that do not vary over the runs, or vary only together with knobs before them in
    ``knobs``, are left out. Returns a dict:

    * ``seeds``: one dict per seed: ``seed``, ``runs``, ``factor`` [-] (exp(delta) - 1: the
      packing's strength over the seeds' geometric mean), ``factor_se`` [-] (first order),
      ``solid_fraction`` [-] (the packing's, NaN where the records lack it);
    * ``between_sd`` [-]: the sd of the seeds' delta (how far one packing lies from another);
    * ``residual_sd`` [-]: sd of ``e`` (the scatter left within one packing), and
      ``residual_sd_without`` [-]: the same fit without the factors;
    * ``solid_fraction_slope`` [-/unit solid fraction], ``solid_fraction_r2``: the seeds' delta
      regressed on their packings' solid fraction (NaN under 3 seeds with a solid fraction);
    * ``n`` runs, ``knobs`` used, ``dof``.

    >>> import pandas as pd
    >>> rows = []
    >>> for seed, f in ((1, 0.10), (2, -0.05), (3, -0.05)):
    ...     for s in (50e3, 100e3):
    ...         for fr in (0.5, 0.7):
    ...             tau = (20e3 + 0.5 * s + 30e3 * fr) * math.exp(f)
    ...             rows.append({"p.seed": seed, "p.normal_stress": s, "p.friction_ss": fr,
    ...                          "r.tau_strength_Pa": tau * (1 + 0.001 * (-1) ** len(rows))})
    >>> r = fit_packing_factors(pd.DataFrame(rows), knobs=("friction_ss",))
    >>> [round(x["factor"], 3) for x in r["seeds"]], round(r["between_sd"], 3)
    ([0.105, -0.049, -0.049], 0.087)
    """
    if "status" in df:
        df = df[df["status"] == "ok"]
    df = df[np.isfinite(df["r.tau_strength_Pa"]) & (df["r.tau_strength_Pa"] > 0)]
    used = [k for k in knobs if f"p.{k}" in df and df[f"p.{k}"].nunique() > 1]
    stresses = sorted(df["p.normal_stress"].unique())
    seeds = sorted(int(s) for s in df["p.seed"].unique())
    if len(seeds) < 2:
        raise ValueError("fit_packing_factors: the runs are on one seed: nothing to separate")
    # a knob that moved only together with others (e.g. the angle's values set at one check)
    # cannot be told apart from them: keep the knobs in the given order while each adds rank
    cols, keep = [np.ones(len(df))], []
    for k in used:
        c = np.log(df[f"p.{k}"].to_numpy(float)) if k in log_knobs else df[f"p.{k}"].to_numpy(float)
        if np.linalg.matrix_rank(np.column_stack(cols + [c])) > len(cols):
            cols.append(c)
            keep.append(k)
    used = keep
    z = np.column_stack(cols[1:]) if used else np.zeros((len(df), 0))
    z = z - z.mean(axis=0)
    jj = np.array([stresses.index(s) for s in df["p.normal_stress"]])
    ss = np.array([seeds.index(int(s)) for s in df["p.seed"]])
    y = np.log(df["r.tau_strength_Pa"].to_numpy(float))
    ns, k, nd = len(stresses), len(used), len(seeds)

    def design(with_seeds):
        A = np.zeros((len(y), ns * (1 + k) + (nd - 1 if with_seeds else 0)))
        for i in range(len(y)):
            A[i, jj[i]] = 1.0
            A[i, ns + jj[i] * k:ns + (jj[i] + 1) * k] = z[i]
            if with_seeds:
                # sum-zero coding: the last seed's delta is minus the others' sum
                if ss[i] < nd - 1:
                    A[i, ns * (1 + k) + ss[i]] = 1.0
                else:
                    A[i, ns * (1 + k):] = -1.0
        return A

    def ols(A):
        if len(y) <= A.shape[1]:
            raise ValueError(f"fit_packing_factors: {len(y)} runs for {A.shape[1]} coefficients")
        if np.linalg.matrix_rank(A) < A.shape[1]:
            raise ValueError("fit_packing_factors: the runs do not separate every stress, knob "
                             "and seed")
        b, *_ = np.linalg.lstsq(A, y, rcond=None)
        res = y - A @ b
        dof = len(y) - A.shape[1]
        return b, math.sqrt(float(res @ res) / dof), np.linalg.inv(A.T @ A), dof
    b, sd, cu, dof = ols(design(True))
    _, sd0, _, _ = ols(design(False))
    # each seed's delta as a linear combination L of the coefficients (the last: minus the sum)
    p0 = ns * (1 + k)
    L = np.zeros((nd, len(b)))
    for i in range(nd - 1):
        L[i, p0 + i] = 1.0
    L[nd - 1, p0:] = -1.0
    delta = L @ b
    se = sd * np.sqrt(np.einsum("ij,jk,ik->i", L, cu, L))
    phi = {}
    if "r.packing_solid_fraction" in df:
        phi = df.groupby("p.seed")["r.packing_solid_fraction"].first().to_dict()
    out = [{"seed": s, "runs": int((ss == i).sum()), "factor": math.expm1(delta[i]),
            "factor_se": float(math.exp(delta[i]) * se[i]),
            "solid_fraction": float(phi.get(s, float("nan")))} for i, s in enumerate(seeds)]
    ph = np.array([o["solid_fraction"] for o in out])
    ok = np.isfinite(ph)
    slope = r2 = float("nan")
    if ok.sum() >= 3 and np.ptp(ph[ok]) > 0:
        slope, icpt = np.polyfit(ph[ok], delta[ok], 1)
        fit = icpt + slope * ph[ok]
        r2 = 1 - np.sum((delta[ok] - fit) ** 2) / np.sum((delta[ok] - delta[ok].mean()) ** 2)
    return {"seeds": out, "between_sd": float(np.std(delta, ddof=1)), "residual_sd": sd,
            "residual_sd_without": sd0, "solid_fraction_slope": float(slope),
            "solid_fraction_r2": float(r2), "n": int(len(y)), "knobs": used, "dof": dof}
