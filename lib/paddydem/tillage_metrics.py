"""Tillage indicators from probe data, in plain Python (numpy; no YADE).

Everything here works on arrays the scene's probes write (positions, radii, masses, torques), so
it is unit-tested without YADE (tests/unit/test_tillage_metrics.py) and can be re-run on the
CSV files of a finished run. SI units in and out unless a name says otherwise (``_mm``, ``_kw``).

Definitions (seed 001 = Zhang et al. 2025, IJABE 18(5): 171-180)
----------------------------------------------------------------
* **Soil surface height** h(x, y): on a grid of cells, the upper envelope of the soil spheres at
  the cell centre (straw and stubble excluded), see :func:`surface_grid`. NaN where no sphere
  covers the point.
* **Buried straw** (§3.3.2): a straw clump is buried when its centre of mass lies at least one
  straw radius below the local soil surface, ``z_c + r_straw <= h(x_c, y_c)``: its whole
  cross-section at mid-length is under the soil. A clump lying on top has z_c = h + r > h - r.
* **Straw burial rate** (§3.3.2, GB/T 5668): ``100 (M_surface_before - M_surface_after) /
  M_surface_before`` over the measured zone (bins of 0.5 m x 0.5 m in the seed; any bins here).
  Per bin it is :func:`paddydem.fieldstats.straw_burial_rate`; straw can move between bins, so a
  bin may end with more surface straw than it started with: the pooled rate is the robust one.
* **Surface flatness** (Eq. 4): cross-sections perpendicular to travel (rows of constant x of the
  height grid); K_j = sample sd of the heights along the row; K = mean over rows
  (:func:`paddydem.fieldstats.surface_flatness`).
* **Tillage depth**: in each slab along x, the soil moved by more than ``disturb`` (default one
  particle diameter, 20 mm) is tilled; depth = initial surface height - lowest initial bottom
  (z - r) of the moved particles. Depth stability =
  (1 - sd/mean) 100 over the slabs (:func:`paddydem.fieldstats.depth_stability`).
* **Power**: drive torque of a shaft = -(soil's torque on it about +y); power = omega * drive
  torque, averaged over the steady window; total = sum over shafts (§3.3.1).
* **Scaling to the seed's 0.9 m shafts** (§3.2): a slice holds whole flanges of the same helix, so
  power per blade is the same as on the full shaft; P_0.9 = P_slice * n_blades(0.9 m) /
  n_blades(slice), which equals the width ratio 0.9 / width when the slice is an integer number
  of flange pitches. Side walls of the slice add wall friction that the full shaft does not see
  at its interior flanges: the scaled value is an estimate (docs/tillage.md).
"""
from pathlib import Path

import numpy as np

from paddydem import fieldstats


# ---------------------------------------------------------------------------------------------
# surface
# ---------------------------------------------------------------------------------------------

def surface_grid(xyz, radius, x_edges, y_edges, method="envelope"):
    """Soil surface height per (x, y) cell: array (nx, ny) [m], NaN where nothing is found.

    ``method="envelope"`` (default): the upper envelope of the spheres at the cell centre,
    max over spheres covering that point of z + sqrt(r^2 - d^2) (d = horizontal distance): what a
    needle profilometer or a ruler's sampling point touches. ``"cellmax"``: the highest sphere top
    z + r among spheres whose centre lies in the cell (noisy when cells are smaller than grains:
    a cell holding only a deep grain reads a hole)."""
    p = np.asarray(xyz, float).reshape(-1, 3)
    r = np.broadcast_to(np.asarray(radius, float), (len(p),))
    nx, ny = len(x_edges) - 1, len(y_edges) - 1
    h = np.full((nx, ny), np.nan)
    if method == "envelope":
        from scipy.spatial import cKDTree
        xc = 0.5 * (np.asarray(x_edges[1:]) + np.asarray(x_edges[:-1]))
        yc = 0.5 * (np.asarray(y_edges[1:]) + np.asarray(y_edges[:-1]))
        X, Y = np.meshgrid(xc, yc, indexing="ij")
        pts = np.column_stack([X.ravel(), Y.ravel()])
        tree = cKDTree(p[:, :2])
        out = np.full(len(pts), np.nan)
        for k, nb in enumerate(tree.query_ball_point(pts, float(r.max()) if len(r) else 0.0)):
            if not nb:
                continue
            nb = np.asarray(nb)
            d2 = (p[nb, 0] - pts[k, 0]) ** 2 + (p[nb, 1] - pts[k, 1]) ** 2
            ok = d2 < r[nb] ** 2
            if ok.any():
                out[k] = np.max(p[nb[ok], 2] + np.sqrt(r[nb[ok]] ** 2 - d2[ok]))
        return out.reshape(nx, ny)
    ix = np.searchsorted(x_edges, p[:, 0], side="right") - 1
    iy = np.searchsorted(y_edges, p[:, 1], side="right") - 1
    ok = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
    top = p[:, 2] + r
    for i, j, z in zip(ix[ok], iy[ok], top[ok]):
        if not (h[i, j] >= z):
            h[i, j] = z
    return h


def height_at(grid, x_edges, y_edges, x, y):
    """Surface height of the cell holding (x, y) (NaN outside or empty)."""
    x = np.atleast_1d(np.asarray(x, float))
    y = np.atleast_1d(np.asarray(y, float))
    ix = np.searchsorted(x_edges, x, side="right") - 1
    iy = np.searchsorted(y_edges, y, side="right") - 1
    out = np.full(x.shape, np.nan)
    ok = (ix >= 0) & (ix < grid.shape[0]) & (iy >= 0) & (iy < grid.shape[1])
    out[ok] = grid[ix[ok], iy[ok]]
    return out


def flatness(grid, min_points=2):
    """Eq. (4) over the rows of a height grid (rows = cross-sections at constant x) [grid unit].

    Rows with fewer than ``min_points`` finite cells are skipped. Returns (K, K_j array)."""
    rows = [r[np.isfinite(r)] for r in np.asarray(grid, float)]
    rows = [r for r in rows if r.size >= min_points]
    if not rows:
        raise ValueError("no cross-section with enough surface points")
    return fieldstats.surface_flatness(rows, per_traverse=True)


# ---------------------------------------------------------------------------------------------
# straw burial
# ---------------------------------------------------------------------------------------------

def buried(com, r_straw, grid, x_edges, y_edges, margin=0.0):
    """Boolean per clump: centre of mass at least ``r_straw + margin`` below the local surface.

    ``margin`` [m] > 0 makes a straw lying in a hollow between grains (whose cell's highest grain
    top is above it) count as on the surface; 0 is the plain definition."""
    c = np.asarray(com, float).reshape(-1, 3)
    h = height_at(grid, x_edges, y_edges, c[:, 0], c[:, 1])
    return np.isfinite(h) & (c[:, 2] + r_straw + margin <= h)


def bin_masses(com, mass, on_surface, x_edges, y_edges):
    """Surface straw mass per bin (nx, ny) [kg] of the clumps flagged ``on_surface``."""
    c = np.asarray(com, float).reshape(-1, 3)
    m = np.broadcast_to(np.asarray(mass, float), (len(c),))
    sel = np.asarray(on_surface, bool)
    hist, _, _ = np.histogram2d(c[sel, 0], c[sel, 1], bins=[x_edges, y_edges], weights=m[sel])
    return hist


def burial_rate(mass_before, mass_after):
    """(pooled rate %, per-bin rates %) from surface straw masses per bin before/after.

    Per-bin rates use :func:`fieldstats.straw_burial_rate` where a bin had straw and did not gain
    any (else NaN); the pooled rate is 100 (sum before - sum after) / sum before, clipped at 0."""
    b = np.asarray(mass_before, float)
    a = np.asarray(mass_after, float)
    per = np.full(b.shape, np.nan)
    ok = (b > 0) & (a <= b)
    if ok.any():
        per[ok] = fieldstats.straw_burial_rate(b[ok], a[ok])
    tot = b.sum()
    if tot <= 0:
        raise ValueError("no straw on the surface before tillage")
    pooled = max(0.0, 100.0 * (tot - a.sum()) / tot)
    return pooled, per


def tracked_burial(com_before, surface_before, com_after, buried_after, zone_x, bin_x, bin_y):
    """Per-straw burial rate [%]: of the straws on the surface in ``zone_x`` before tillage and
    still inside the bin (``bin_x``, ``bin_y`` [m]) after it, the share now buried.

    Returns (rate % or NaN if no straw qualifies, n counted, n that left the bin). Unlike the
    seed's bin-mass rate (:func:`burial_rate`), a straw thrown out of the measured zone or out of
    a short bin is not counted as buried: it is left out (the count that left is returned).

    >>> import numpy as np
    >>> before = np.array([[0.1, 0.05, 0.23], [0.2, 0.05, 0.23], [0.3, 0.05, 0.23]])
    >>> after = np.array([[0.1, 0.05, 0.10], [0.5, 0.05, 0.25], [-2.0, 0.05, 0.0]])
    >>> tracked_burial(before, [True] * 3, after, [True, False, False], (0.0, 0.4), (0, 1), (0, 0.15))
    (50.0, 2, 1)
    """
    b = np.asarray(com_before, float).reshape(-1, 3)
    a = np.asarray(com_after, float).reshape(-1, 3)
    start = np.asarray(surface_before, bool) & (b[:, 0] >= zone_x[0]) & (b[:, 0] < zone_x[1])
    inside = ((a[:, 0] >= bin_x[0]) & (a[:, 0] <= bin_x[1]) & (a[:, 1] >= bin_y[0])
              & (a[:, 1] <= bin_y[1]))
    counted = start & inside
    n = int(counted.sum())
    rate = 100.0 * float(np.asarray(buried_after, bool)[counted].sum()) / n if n else float("nan")
    return rate, n, int((start & ~inside).sum())


def counting_noise(rates_pct, n_counted):
    """The binomial scatter of burial rates measured by counting straws.

    A rate p of n straws buried independently has the sd 100 sqrt(p (1 - p) / n) [%]: the part
    of a run-to-run scatter that comes from the finite number of straws alone. ``rates_pct``
    [%] and ``n_counted`` [-] per run (the straws on the surface of the measured zone before
    tillage); runs with n <= 0 or a missing rate are left out.

    Returns {"n_runs", "n_mean", "n_min", "n_max", "sd_pct"}: ``sd_pct`` [%] is the pooled sd,
    100 sqrt(mean over runs of p (1 - p) / n), the one to set beside a fit's residual sd.

    >>> c = counting_noise([90.0, 90.0], [100, 100])
    >>> round(c["sd_pct"], 6), c["n_mean"]
    (3.0, 100.0)
    """
    p = np.asarray(rates_pct, float) / 100.0
    n = np.asarray(n_counted, float)
    ok = np.isfinite(p) & np.isfinite(n) & (n > 0)
    if not ok.any():
        raise ValueError("counting_noise: no run with a rate and a positive straw count")
    p, n = np.clip(p[ok], 0.0, 1.0), n[ok]
    return {"n_runs": int(ok.sum()), "n_mean": float(n.mean()), "n_min": float(n.min()),
            "n_max": float(n.max()), "sd_pct": float(100.0 * np.sqrt(np.mean(p * (1 - p) / n)))}


# ---------------------------------------------------------------------------------------------
# tillage depth
# ---------------------------------------------------------------------------------------------

def tillage_depths(pos0, pos1, radius, z_surface, x_edges, disturb=0.02):
    """Tilled depth per x slab [m]: z_surface - min(z0 - r) of particles displaced > disturb.

    Slabs with no moved particle give 0. Returns an array of len(x_edges) - 1."""
    p0 = np.asarray(pos0, float).reshape(-1, 3)
    p1 = np.asarray(pos1, float).reshape(-1, 3)
    r = np.broadcast_to(np.asarray(radius, float), (len(p0),))
    moved = np.linalg.norm(p1 - p0, axis=1) > disturb
    ix = np.searchsorted(x_edges, p0[:, 0], side="right") - 1
    out = np.zeros(len(x_edges) - 1)
    for k in range(len(out)):
        sel = moved & (ix == k)
        if sel.any():
            out[k] = max(0.0, z_surface - np.min(p0[sel, 2] - r[sel]))
    return out


def loosened_depths(pos0, radius, loosened, z_surface, x_edges, quantile=0.05):
    """Tilled depth per x slab [m] from the bonds: z_surface - the ``quantile`` of (z0 - r) over
    the spheres that were bonded before tillage and kept no bond after (``loosened``).

    Unlike :func:`tillage_depths` (any displacement > ``disturb``), an intact bonded block that
    slides or settles as a whole is not counted as tilled; the low quantile (5 %) ignores the few
    grains shaken loose below the furrow bottom. Slabs without loosened spheres give 0.
    ``pos0`` (n, 3) [m] initial centres, ``radius`` [m] (scalar or (n,)), ``loosened`` (n,) bool.

    >>> p0 = np.array([[0.05, 0, z] for z in (0.01, 0.03, 0.05, 0.07, 0.09)])
    >>> loosened_depths(p0, 0.01, np.array([False, False, True, True, True]), 0.1, [0.0, 0.1],
    ...                 quantile=0.0).round(3).tolist()
    [0.06]
    """
    p0 = np.asarray(pos0, float).reshape(-1, 3)
    r = np.broadcast_to(np.asarray(radius, float), (len(p0),))
    loose = np.asarray(loosened, bool)
    ix = np.searchsorted(x_edges, p0[:, 0], side="right") - 1
    out = np.zeros(len(x_edges) - 1)
    for k in range(len(out)):
        sel = loose & (ix == k)
        if sel.any():
            out[k] = max(0.0, z_surface - float(np.quantile(p0[sel, 2] - r[sel], quantile)))
    return out


def depth_stability(depths):
    """Tillage depth stability [%] (GB/T 5668), slabs with depth 0 excluded."""
    d = np.asarray(depths, float)
    d = d[d > 0]
    return fieldstats.depth_stability(d)


def soil_fate(pos0, pos1, bin_x, zone_x=None):
    """Where the soil went: fractions that ended behind the bin entry / beyond its far end, and
    the travel of the rest along x (negative = backwards, against the travel direction).

    pos0, pos1 : (n, 3) positions before tillage and after the settling [m]
    bin_x      : (x0, x1) of the bin [m]
    zone_x     : (a, b) of the measured zone [m]; adds the fraction of the soil that started in it
                 and ended in it
    Returns {"behind_entry_frac", "beyond_end_frac", "travel_median_m", "travel_p10_m",
    "travel_p90_m", "zone_kept_frac"} (fractions of all spheres; travel percentiles over the
    spheres that stayed in the bin; the 10 % quantile is the long backward throws).

    >>> import numpy as np
    >>> p0 = np.array([[0.5, 0, 0.1], [1.0, 0, 0.1], [1.2, 0, 0.1], [0.2, 0, 0.1]])
    >>> p1 = np.array([[0.4, 0, 0.1], [0.7, 0, 0.1], [1.6, 0, 0.1], [-0.3, 0, 0.0]])
    >>> f = soil_fate(p0, p1, (0.0, 1.5), zone_x=(0.4, 1.1))
    >>> f["behind_entry_frac"], f["beyond_end_frac"], round(f["travel_median_m"], 2), f["zone_kept_frac"]
    (0.25, 0.25, -0.2, 1.0)
    """
    pos0, pos1 = np.asarray(pos0, float), np.asarray(pos1, float)
    x0, x1 = pos0[:, 0], pos1[:, 0]
    n = max(len(x0), 1)
    inside = (x1 >= bin_x[0]) & (x1 <= bin_x[1])
    travel = (x1 - x0)[inside]
    q = np.percentile(travel, [10, 50, 90]) if len(travel) else [float("nan")] * 3
    out = {"behind_entry_frac": float((x1 < bin_x[0]).sum() / n),
           "beyond_end_frac": float((x1 > bin_x[1]).sum() / n),
           "travel_p10_m": float(q[0]), "travel_median_m": float(q[1]), "travel_p90_m": float(q[2])}
    if zone_x is not None:
        start = (x0 >= zone_x[0]) & (x0 <= zone_x[1])
        kept = start & (x1 >= zone_x[0]) & (x1 <= zone_x[1])
        out["zone_kept_frac"] = float(kept.sum() / max(start.sum(), 1))
    return out


# ---------------------------------------------------------------------------------------------
# torque and power
# ---------------------------------------------------------------------------------------------

def _window_mask(t, values, window):
    """(t, values, mask) arrays: the mask picks the finite samples with t in [window[0],
    window[1]]; NaN samples (a shaft already lifted out of the bin) are left out."""
    t = np.asarray(t, float)
    v = np.asarray(values, float)
    return t, v, (t >= window[0]) & (t <= window[1]) & np.isfinite(v)


def mean_power(t, soil_torque, omega, window):
    """(mean drive torque [N m], mean power [W]) over t in [window[0], window[1]].

    ``soil_torque``: soil's torque on the shaft about +y [N m]; drive torque = -soil_torque.
    NaN samples (a shaft already lifted out of the bin) are left out. Samples at a uniform
    interval weigh alike; when the interval changes (a rollback halved the time step, and the
    probe's interval with it: ``unstable_rollback``) each sample weighs the time since the
    previous one (the first in the window as its successor), so that the mean stays a mean
    over time: 3 s at 1 N m and 2 s at 3 N m read 1.8 N m, where the 7 samples average 2.14.

    >>> t = [1.0, 2.0, 3.0, 3.5, 4.0, 4.5, 5.0]          # the interval halves after t = 3
    >>> mean_power(t, [-1, -1, -1, -3, -3, -3, -3], 2.0, (0.0, 5.0))
    (1.8, 3.6)
    """
    t, v, sel = _window_mask(t, soil_torque, window)
    x = v[sel]
    if x.size < 2:
        raise ValueError(f"fewer than 2 torque samples in the window {window} (t {t.min() if t.size else None}"
                         f"..{t.max() if t.size else None})")
    dt = np.diff(t[sel])
    if dt.size > 1 and np.ptp(dt) > 1e-6 * dt.mean():
        T = float(-np.average(x, weights=np.concatenate([dt[:1], dt])))
    else:
        T = float(-x.mean())
    return T, T * omega


#: rattle index above which a shaft's torque window counts as rattling (``torque_rattle``): over
#: the 105 kPa study, its verification and the CK / DT runs of 2026-12-17 (34 + 6 + 9 shaft
#: windows, scripts/torque_rattle.py) smooth windows
#: read 0.07-1.57 and the ones with a sign-alternating oscillation 2.19-25.4
RATTLE_LIMIT = 2.0


def power_along_x(t, soil_torque, omega, x0, v, edges):
    """Mean power [W] of a shaft in each stretch of its travel: between ``edges[i]`` and
    ``edges[i + 1]`` [m] of its centre's x = ``x0`` + ``v`` t [m, m/s] (:func:`mean_power` over
    the times it takes). Whether a window's mean is a steady value: it should not trend along x.
    A stretch the series does not cover reads NaN.

    >>> t = np.linspace(0.0, 2.0, 2001)
    >>> torque = -(10.0 + 5.0 * (t > 1.0))                 # 10 N m, then 15 from x = 0.5 m
    >>> [round(p, 1) for p in power_along_x(t, torque, 2.0, 0.0, 0.5, [0.0, 0.25, 0.5, 0.75, 1.0])]
    [20.0, 20.0, 30.0, 30.0]
    """
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        try:
            out.append(mean_power(t, soil_torque, omega, ((a - x0) / v, (b - x0) / v))[1])
        except ValueError:
            out.append(float("nan"))
    return out


def torque_rattle(t, soil_torque, window):
    """Rattle index [-] of a shaft's torque over t in [window[0], window[1]]: the RMS of the
    series' second difference over its mean magnitude.

    A kinematically driven blade that traps a body against another surface can set it
    vibrating at the contact's natural frequency: the torque then flips sign from one sample to
    the next by several times its mean (seen at ~2.7 kHz, every other 5-step sample, with peaks
    of +-1000 N m on a 25-70 N m mean). The shaft pays for what the contact's damping dissipates,
    so such a window's mean torque is not the soil's cutting load. Blade impacts, a smooth
    signal at this sampling, keep the index near or below 1. NaN samples are left out; NaN
    with fewer than 3 samples.

    >>> t = np.arange(400) * 1e-4
    >>> smooth = -50 + 20 * np.sin(2 * np.pi * 25 * t)           # blade passes at 25 Hz
    >>> torque_rattle(t, smooth, (0, 1)) < 1e-3
    True
    >>> rattle = smooth + 300 * (-1.0) ** np.arange(400) * (t > 0.02)
    >>> round(torque_rattle(t, rattle, (0, 1)), 1)
    16.7
    """
    _, v, sel = _window_mask(t, soil_torque, window)
    x = v[sel]
    if x.size < 3:
        return float("nan")         # no second difference: nothing to say
    mean = abs(float(x.mean()))
    d2 = np.diff(x, 2)
    return float(np.sqrt(np.mean(d2 * d2)) / mean) if mean > 0 else float("inf")


def stubbles_present(removal_times, n_stubble, window):
    """Mean number of stubbles in the scene over a torque window [-]: ``n_stubble`` less those
    the jam guard took out (``removal_times`` [s], the record's ``stubble_jammed[*].t_s``), each
    counted for the part of the window after its removal. A study compared with another at a
    different step can then tell a power shift made by the guard (fewer stubbles in the window)
    from one made by the soil.

    >>> stubbles_present([], 5, (1.0, 2.0))
    5.0
    >>> stubbles_present([0.5, 1.5, 3.0], 5, (1.0, 2.0))   # one gone before, one halfway
    3.5
    >>> stubbles_present([1.0], 5, (2.0, 2.0))
    Traceback (most recent call last):
    ...
    ValueError: empty torque window (2.0, 2.0)
    """
    t0, t1 = float(window[0]), float(window[1])
    if not t1 > t0:
        raise ValueError(f"empty torque window {tuple(window)}")
    gone = sum(min(max((t1 - float(t)) / (t1 - t0), 0.0), 1.0) for t in removal_times)
    return float(n_stubble) - gone


def with_rattle_index(resp, study_dir):
    """A study's responses (``responses.csv`` rows with a ``description`` column) with every
    shaft's rattle index as ``r.torque_rattle_<shaft>``: the records' own (runs since
    2026-12-17 e), else read from ``torque_rattle.csv`` in ``study_dir`` (columns run, shaft,
    rattle_index: ``scripts/torque_rattle.py`` on the stored torque series of older studies);
    unchanged without either. A run the table lacks gets NaN."""
    import pandas as pd
    f = Path(study_dir) / "torque_rattle.csv"
    if not f.is_file():
        return resp
    out = resp.copy()
    for shaft, g in pd.read_csv(f).groupby("shaft"):
        col = f"r.torque_rattle_{shaft}"
        if col not in out.columns:
            out[col] = out["description"].map(g.set_index("run")["rattle_index"])
    return out


def scale_to_shaft(value, n_blades_slice, n_blades_full):
    """Power (or torque) of a slice scaled to the full shaft by its blade count."""
    if n_blades_slice <= 0:
        raise ValueError("slice has no blade")
    return value * n_blades_full / n_blades_slice


def rpm_to_rad_s(rpm):
    return rpm * 2 * np.pi / 60.0


def rad_s_to_rpm(w):
    return w * 60.0 / (2 * np.pi)
