"""Angle of repose from particle positions: free-surface fits on several azimuths (plain Python).

No numpy (YADE's /usr/bin/python3 has none): used inside the repose scene and in unit tests.

Method (:func:`fit_angle`)
--------------------------
The heap around the vertical axis through ``center`` is cut into ``n_azimuth`` equal sectors
(default 8, so every sector has its opposite: both sides of the heap). In each sector the radial
distance is binned (bin width ``bin_width``, default one mean particle diameter) and the free
surface in each bin is the highest particle top ``z + r``. The band height ``Hb`` is the median
over sectors of their highest surface bin (one particle perched on the heap does not move it).
Rule ``"flank"`` (default): in each sector, the fit starts outward of the last bin at or above
``hi_frac*Hb`` (default 0.85: the plateau left by the cylinder, its rounded edge and the bins
near the axis, whose small area holds few particle tops and under-reads the surface, are left
out) and runs outward to the first bin below ``max(lo_frac*Hb, toe_layers*d)`` (default 0.15 and
one mean diameter: the one-particle layer rolled out past the toe is left out). The bins are
fitted by least squares ``z = a + b*r``; the sector's angle is ``atan(-b)``. The heap angle
(``pooling``) is either the mean of the sector angles over sectors with >= ``min_points`` points
(``"mean"``, the default) or ``atan(-b)`` of one slope common to all fitted sectors, each with its
own intercept (``"common"``: the least-squares slope of the points centred within their sector,
so a sector weighs by its points and radial extent, and a heap whose apex is off the axis is not
penalised). Both are always returned (``angle_mean_deg``, ``angle_common_deg``). On 134 heaps
of the standard profile (40 settings with 2-4 seeds each) the common slope scattered 11 % less
from seed to seed (pooled within-setting sd 1.57 against 1.76 deg; 19 % in the earlier studies,
2 % in the shear-first ones) and read 1.0 deg lower (``scripts/heap_estimator_scatter.py``;
docs/calibration.md). The spread over sectors (std) and
the per-sector lines are returned for the figure. Rule ``"band"`` (before December 2026; kept to
refit old records): every bin between 0.15 and 0.85 of the highest particle top, from the axis
outward — it reads 5-8 deg low on a rough heap with a plateau (tests/unit/test_heap.py).

References: the lifted-cylinder accumulation-angle test of seed 000 (EDEM), measured there by
fitting the heap profile from images; here the fit is of the particles' surface directly.
"""
import math
import statistics

__all__ = ["fit_angle", "linear_fit", "mean_ci", "t975", "plot_heap", "pooled_within_sd",
           "POOLINGS"]

# two-sided 95 % Student t quantiles t(0.975, df), df = 1..30
_T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
         2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
         2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def t975(df):
    """Two-sided 95 % Student t quantile for ``df`` degrees of freedom (>= 1)."""
    if df < 1:
        raise ValueError("df must be >= 1")
    return _T975[df - 1] if df <= 30 else 1.96 + 2.4 / df


def mean_ci(values):
    """(mean, half width of the 95 % CI of the mean, std) of a list (n >= 2 for a CI)."""
    n = len(values)
    if n == 0:
        raise ValueError("mean_ci of nothing")
    m = sum(values) / n
    if n == 1:
        return m, float("nan"), float("nan")
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return m, t975(n - 1) * sd / math.sqrt(n), sd


def pooled_within_sd(groups):
    """Pooled within-group standard deviation of lists of repeats (e.g. one heap angle per
    packing seed at each parameter setting): sqrt(sum of squares about each group's mean / sum of
    (n_k - 1)). Groups of one value add nothing. Returns (sd, degrees of freedom).

    >>> sd, df = pooled_within_sd([[30.0, 32.0], [25.0, 26.0, 27.0], [40.0]])
    >>> round(sd, 4), df
    (1.1547, 3)
    """
    ss, df = 0.0, 0
    for g in groups:
        if len(g) < 2:
            continue
        m = sum(g) / len(g)
        ss += sum((v - m) ** 2 for v in g)
        df += len(g) - 1
    if df == 0:
        raise ValueError("pooled_within_sd: no group has two values")
    return math.sqrt(ss / df), df


def linear_fit(xs, ys):
    """Least squares ``y = a + b x``: (a, b, r2)."""
    n = len(xs)
    if n < 2:
        raise ValueError("linear_fit needs >= 2 points")
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    if sxx == 0:
        raise ValueError("linear_fit: all x equal")
    b = sxy / sxx
    a = my - b * mx
    syy = sum((y - my) ** 2 for y in ys)
    ss_res = sum((y - a - b * x) ** 2 for x, y in zip(xs, ys))
    r2 = 1.0 - ss_res / syy if syy > 0 else 1.0
    return a, b, r2


POOLINGS = ("mean", "common")


def _common_slope_angle(sectors):
    """atan(-b) [deg] of the slope b common to the sectors' points, each sector with its own
    intercept: b = sum_k Sxy_k / sum_k Sxx_k over the points centred within their sector."""
    sxy = sxx = 0.0
    for sec in sectors:
        pts = sec["points"]
        mr = sum(p[0] for p in pts) / len(pts)
        mz = sum(p[1] for p in pts) / len(pts)
        sxy += sum((r - mr) * (z - mz) for r, z in pts)
        sxx += sum((r - mr) ** 2 for r, _ in pts)
    return math.degrees(math.atan(-sxy / sxx))


def fit_angle(spheres, center=(0.0, 0.0), z0=0.0, n_azimuth=8, bin_width=None, lo_frac=0.15,
              hi_frac=0.85, min_points=3, method="flank", toe_layers=1.0, pooling="mean"):
    """Fit the heap's free surface; return a dict.

    Parameters
    ----------
    spheres : iterable of (x, y, z, r) [m]
    center : heap axis (x, y) [m]
    z0 : floor height [m]
    n_azimuth : number of sectors [-] (even: each sector has an opposite one)
    bin_width : radial bin width [m] (default: mean particle diameter)
    lo_frac, hi_frac : fitted band of the heap height [-]
    min_points : bins needed for a sector fit [-]
    method : ``"flank"`` (default): in each sector the fit starts outward of the last bin at or
        above ``hi_frac`` x the heap's median sector top (the plateau left by the cylinder and
        the sparse bins near the axis, whose highest particle under-reads the surface, are left
        out) and stops at the first bin below the band; ``"band"``: every bin inside the band
        from the axis outward (the rule before December 2026, kept to refit old records)
    toe_layers : ``"flank"`` only: the band's lower edge is at least this many mean diameters
        [-] above the floor (on a heap 6 diameters high 0.15 H is below one diameter, and the
        one-particle layer that rolls out past the toe would be fitted)
    pooling : how the sectors make the heap angle: ``"mean"`` (default) the mean of the sector
        angles; ``"common"`` the angle of one slope common to all fitted sectors, each with its
        own intercept

    Returns
    -------
    dict: ``angle_deg`` (by ``pooling``), ``angle_mean_deg`` (mean of the sector angles) and
    ``angle_common_deg`` (the common slope's angle) [deg], ``pooling``, ``angle_std_deg``
    (spread of the sector angles) [deg],
    ``sectors`` (list of dicts: ``azimuth_deg``, ``angle_deg``, ``a``, ``b``, ``r2``, ``points``
    [(r, z), ...]), ``n_sectors`` (fitted), ``height_m`` (H), ``bin_width_m``.
    If fewer than half of the sectors can be fitted, the band is widened once to 0.05-0.95 with
    2 points per sector (``widened_band`` True); if that fails too, ValueError (a standing column).
    """
    spheres = [tuple(s) for s in spheres]
    if not spheres:
        raise ValueError("fit_angle: no particles")
    d_mean = 2.0 * sum(s[3] for s in spheres) / len(spheres)
    if bin_width is None:
        bin_width = d_mean
    if method not in ("flank", "band"):
        raise ValueError(f"fit_angle: method {method!r} is not 'flank' or 'band'")
    if pooling not in POOLINGS:
        raise ValueError(f"fit_angle: pooling {pooling!r} is not one of {POOLINGS}")
    cx, cy = center
    height = max(s[2] + s[3] for s in spheres) - z0
    if height <= 0:
        raise ValueError("fit_angle: heap height <= 0")
    surf = {}
    for x, y, z, r in spheres:
        dx, dy = x - cx, y - cy
        rad = math.hypot(dx, dy)
        az = math.atan2(dy, dx) % (2 * math.pi)
        k = int(az / (2 * math.pi / n_azimuth)) % n_azimuth
        j = int(rad / bin_width)
        top = z + r - z0
        key = (k, j)
        if top > surf.get(key, -1.0):
            surf[key] = top
    if method == "flank":
        # the band is set by the typical top of a sector, not by one particle perched on the heap
        band_h = statistics.median(max(h for (kk, _), h in surf.items() if kk == k)
                                   for k in {kk for kk, _ in surf})
        hi_h = hi_frac * band_h
        lo_h = max(lo_frac * band_h, toe_layers * d_mean)
    else:
        hi_h, lo_h = hi_frac * height, lo_frac * height
    sectors = []
    for k in range(n_azimuth):
        pts = []
        j = 0
        nbins = 1 + max(jj for kk, jj in surf if kk == k) if any(kk == k for kk, _ in surf) else 0
        if method == "flank" and nbins:
            # start outward of the plateau: after the last bin at or above the band's top (or
            # after the sector's highest bin if none reaches it)
            high = [jj for jj in range(nbins) if surf.get((k, jj), -1.0) >= hi_h]
            j = 1 + (high[-1] if high else max(range(nbins), key=lambda jj: surf.get((k, jj), -1.0)))
        started = False
        while j < nbins:
            h = surf.get((k, j))
            j += 1
            if h is None:
                if started:
                    break
                continue
            if h > hi_h:
                continue
            if h < lo_h:
                if started:
                    break
                continue
            started = True
            pts.append(((j - 0.5) * bin_width, h))
        entry = {"azimuth_deg": (k + 0.5) * 360.0 / n_azimuth, "points": pts}
        if len(pts) >= min_points:
            a, b, r2 = linear_fit([p[0] for p in pts], [p[1] for p in pts])
            entry.update(a=a, b=b, r2=r2, angle_deg=math.degrees(math.atan(-b)))
        sectors.append(entry)
    fitted = [s for s in sectors if "angle_deg" in s]
    if len(fitted) < max(1, n_azimuth // 2):
        if lo_frac > 0.05 or min_points > 2:
            # a steep or standing heap leaves few bins in the band: widen it once
            out = fit_angle(spheres, center, z0, n_azimuth, bin_width, 0.05, 0.95, 2, method,
                            min(toe_layers, 0.5), pooling)
            out["widened_band"] = True
            return out
        raise ValueError(f"fit_angle: only {len(fitted)} of {n_azimuth} sectors could be fitted "
                         f"(heap height {height:.4f} m, bin {bin_width:.4f} m): the column "
                         "did not collapse into a heap")
    angles = [s["angle_deg"] for s in fitted]
    m = sum(angles) / len(angles)
    sd = math.sqrt(sum((a - m) ** 2 for a in angles) / (len(angles) - 1)) if len(angles) > 1 else 0.0
    common = _common_slope_angle(fitted)
    return {"angle_deg": m if pooling == "mean" else common, "angle_mean_deg": m,
            "angle_common_deg": common, "pooling": pooling, "angle_std_deg": sd,
            "sectors": sectors, "n_sectors": len(fitted),
            "height_m": height, "bin_width_m": bin_width, "widened_band": False,
            "method": method, "band_m": [lo_h, hi_h]}


def plot_heap(spheres, fit, png, center=(0.0, 0.0), z0=0.0, title=None):
    """PNG of the heap: side view (particles within one diameter of the x-z plane through the
    axis) with the fitted lines of the two opposite sectors nearest to +x and -x, plus a
    polar plot of the angle per sector. Needs matplotlib (plain Python side only)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle
    cx, cy = center
    d = fit["bin_width_m"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4), gridspec_kw={"width_ratios": [2.2, 1]})
    for x, y, z, r in spheres:
        if abs(y - cy) < d:
            ax.add_patch(Circle((x - cx, z - z0), r, fc="#b08850", ec="#5a4020", lw=0.3, alpha=0.8))
    n = len(fit["sectors"])
    for s in fit["sectors"]:
        if "angle_deg" not in s:
            continue
        az = math.radians(s["azimuth_deg"])
        sign = math.cos(az)
        if abs(sign) < math.cos(math.pi / n) - 1e-9:
            continue
        rs = [p[0] for p in s["points"]]
        r0, r1 = min(rs), max(rs)
        xs = [sign * r0, sign * r1]
        zs = [s["a"] + s["b"] * r0, s["a"] + s["b"] * r1]
        ax.plot(xs, zs, "r-", lw=2)
        ax.plot([sign * p[0] for p in s["points"]], [p[1] for p in s["points"]], "k.", ms=4)
        ax.text(xs[1], zs[1] + 0.3 * d, f"{s['angle_deg']:.1f}°", color="r",
                ha="left" if sign > 0 else "right")
    xmax = max(abs(x - cx) for x, y, z, r in spheres) + d
    ax.set_xlim(-xmax, xmax)
    ax.set_ylim(0, fit["height_m"] * 1.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x - axis [m]")
    ax.set_ylabel("height [m]")
    ax.set_title(title or f"heap, angle {fit['angle_deg']:.2f} ± {fit['angle_std_deg']:.2f}° "
                 f"(sd over {fit['n_sectors']} sectors)")
    az = [s["azimuth_deg"] for s in fit["sectors"] if "angle_deg" in s]
    an = [s["angle_deg"] for s in fit["sectors"] if "angle_deg" in s]
    ax2.bar(az, an, width=0.8 * 360 / n, color="#b08850")
    ax2.axhline(fit["angle_deg"], color="r")
    ax2.set_xlabel("sector azimuth [deg]")
    ax2.set_ylabel("fitted angle [deg]")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
