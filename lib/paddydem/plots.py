"""One house style for every figure (PNG through matplotlib's Agg backend: no display needed)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "figure.dpi": 110, "savefig.dpi": 150, "font.size": 9, "axes.grid": True, "grid.alpha": 0.3,
    "axes.spines.top": False, "axes.spines.right": False, "legend.frameon": False,
    "savefig.bbox": "tight",
    # labels are built from users' column names: '$' there is text, never mathtext (a column
    # 'y_$^$' made savefig raise and a report fail half-written)
    "text.parse_math": False,
}
COLOURS = {"sim": "#1f77b4", "paper": "#d62728", "fit": "#2ca02c", "grey": "#7f7f7f",
           "buried": "#8c564b", "surface": "#ff7f0e"}


def figure(ncols=1, nrows=1, width=3.4, height=2.8, **kw):
    """A new figure in house style; ``width``/``height`` per panel [inch]."""
    plt.rcParams.update(STYLE)
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows), squeeze=False, **kw)
    return fig, axes


def save(fig, path):
    """Save atomically (temporary name then rename) and close; returns the path."""
    import os
    from pathlib import Path
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, path)
    return path


def surfaces_figure(fits, factors, path, title="", n=41, fixed=None):
    """Contour maps of fitted response surfaces: one row per response, one panel per factor pair
    (the other factors at their centre), axes in natural units.

    ``fits``: {response name: object with ``predict(coded (n, k) array)``}; ``factors``: sequence of
    objects with ``name``, ``unit``, ``low``, ``high`` (coded -1 / +1), in coded column order;
    ``fixed``: {factor index: coded value} of factors held there and drawn in no pair (a
    categorical factor at one of its levels).
    """
    import itertools
    import numpy as np
    fixed = fixed or {}
    pairs = list(itertools.combinations([i for i in range(len(factors)) if i not in fixed], 2))
    fig, axes = figure(len(pairs), len(fits), width=4.0, height=3.0, constrained_layout=True)
    g = np.linspace(-1, 1, n)
    for i, (name, fit) in enumerate(fits.items()):
        for j, (p, q) in enumerate(pairs):
            P, Q = np.meshgrid(g, g)
            X = np.zeros((P.size, len(factors)))
            for i_, v_ in fixed.items():
                X[:, i_] = v_
            X[:, p], X[:, q] = P.ravel(), Q.ravel()
            Z = np.asarray(fit.predict(X)).reshape(P.shape)
            fp, fq = factors[p], factors[q]
            xp = fp.low + (P + 1) / 2 * (fp.high - fp.low)
            xq = fq.low + (Q + 1) / 2 * (fq.high - fq.low)
            ax = axes[i, j]
            cs = ax.contourf(xp, xq, Z, levels=12, cmap="viridis")
            if np.ptp(Z) > 1e-12 * max(1.0, float(np.abs(Z).max())):
                ax.contour(xp, xq, Z, levels=6, colors="k", linewidths=0.4)
            else:       # a reduced model with no term in these factors (the mean): no lines
                ax.set_title(f"{name} flat: {float(Z.mean()):.4g}", fontsize=8)
            fig.colorbar(cs, ax=ax, label=name)
            ax.set(xlabel=f"{fp.name} [{fp.unit}]", ylabel=f"{fq.name} [{fq.unit}]")
    if title:
        fig.suptitle(title, y=1.02)
    return save(fig, path)


def diagnostics_figure(residuals, path, title="Residual diagnostics"):
    """Design-Expert's four diagnostics from ``RSMFit.residuals``: normal probability plot of
    the externally studentized residuals, those against predicted and against run order
    (+-3 dashed: Design-Expert's outlier limits), predicted against actual. Returns the path."""
    import numpy as np
    from scipy import stats
    r = residuals
    ext = r["studentized_external"].to_numpy(float)
    fig, axes = figure(2, 2, width=3.4, height=2.8, constrained_layout=True)
    ok = np.isfinite(ext)
    x = np.sort(ext[ok])
    q = stats.norm.ppf((np.arange(1, x.size + 1) - 0.375) / (x.size + 0.25))   # Blom
    ax = axes[0, 0]
    ax.plot(x, q, "o", ms=3, color=COLOURS["sim"])
    if x.size > 1:
        ax.plot([x.min(), x.max()], [x.min(), x.max()], color=COLOURS["grey"], lw=1)
    ax.set(xlabel="externally studentized residual", ylabel="normal quantile", title="Normal plot")
    for ax, xs, xl in ((axes[0, 1], r["predicted"], "predicted"), (axes[1, 0], r["run_order"], "run")):
        ax.plot(np.asarray(xs, float)[ok], ext[ok], "o", ms=3, color=COLOURS["sim"])
        for y in (-3, 0, 3):
            ax.axhline(y, color="#c0392b" if y else COLOURS["grey"], ls="--" if y else "-", lw=0.8)
        ax.set(xlabel=xl, ylabel="ext. studentized residual", title=f"Residuals vs {xl}")
    ax = axes[1, 1]
    ax.plot(r["actual"], r["predicted"], "o", ms=3, color=COLOURS["sim"])
    lo, hi = float(min(r["actual"].min(), r["predicted"].min())), float(max(r["actual"].max(), r["predicted"].max()))
    ax.plot([lo, hi], [lo, hi], color=COLOURS["grey"], lw=1)
    ax.set(xlabel="actual", ylabel="predicted", title="Predicted vs actual")
    fig.suptitle(title)
    return save(fig, path)


def box_cox_figure(bc, path, title="Box-Cox plot"):
    """Design-Expert's Box-Cox plot from :func:`paddydem.transforms.box_cox`'s result ``bc``:
    ln(residual SS) against lambda, the 95 % interval's bounds (dashed), the best lambda (red)
    and the current one (green). Returns the path."""
    import numpy as np
    fig, axes = figure(width=4.5, height=3.2)
    ax = axes[0, 0]
    ax.plot(bc["lambda"], bc["ln_ss"], color=COLOURS["sim"])
    for x in (bc["ci_low"], bc["ci_high"]):
        ax.axvline(x, color=COLOURS["grey"], ls="--", lw=1)
    ax.axvline(bc["best"], color="#c0392b", lw=1, label=f"best {bc['best']:.2f}")
    current = bc.get("current_lambda")
    if current is not None:
        ax.axvline(current, color=COLOURS["fit"], lw=1, label=f"current {current:g}")
    lo, hi = np.min(bc["ln_ss"]), np.percentile(bc["ln_ss"], 90)
    ax.set_ylim(lo - 0.1 * (hi - lo + 1e-9), hi)
    ax.set_xlabel("lambda")
    ax.set_ylabel("ln(residual SS)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    return save(fig, path)


def pareto_figure(labels, t_values, p_values, alpha, df_residual, path, xlabel="|t| of the term",
                  title="Pareto chart of the standardised effects (red: significant)"):
    """Horizontal bars of |t| per term, largest on top, red where p < ``alpha``, with the
    two-sided critical |t| at ``alpha`` and ``df_residual`` as a dashed line (Design-Expert's
    Pareto chart of t-values; no line where the residual has no df). Returns the path."""
    import math
    from scipy import stats
    order = sorted(range(len(labels)), key=lambda i: abs(t_values[i]))
    fig, axes = figure(width=6.0, height=max(2.0, 0.3 * len(labels) + 1.2))
    ax = axes[0, 0]
    ax.barh([labels[i] for i in order], [abs(t_values[i]) for i in order],
            color=["#c0392b" if p_values[i] < alpha else COLOURS["grey"] for i in order])
    if df_residual > 0:
        t_crit = stats.t.ppf(1 - alpha / 2, df_residual)
        if math.isfinite(t_crit):
            ax.axvline(t_crit, color="k", ls="--", lw=1)
            ax.text(t_crit, -0.6, f" t crit {t_crit:.2f} (p = {alpha})", fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    return save(fig, path)
