"""Stubble trajectories during rotary tillage: burial scenarios and Spearman agreement (seed 000, part 3).

Seed 000 tracked rice stubbles in a soil-bin test and in its MBD-DEM simulation and found two burial
scenarios, with Spearman rank correlations of 0.91 and 0.84 between simulated and recorded
trajectories:

* ``carried`` — the stubble follows the blade, falls backwards (against the travel direction), is
  pushed by the following blades to the bottom of the furrow and buried there by thrown soil;
* ``thrown`` — the stubble leaves the blade's path on a curved flight (its centre of mass is biased
  toward the root) and is buried by airborne soil.

A trajectory is a table of time ``t`` [s], ``x`` [m] (travel direction, in the bin frame) and ``z``
[m] (height); the original soil surface is at ``z_surface``. Recorded trajectories come as CSV files
with exactly these columns (units in the header are converted: ``x_mm`` / ``z_mm`` / ``t_ms`` are
accepted and turned into SI).

Classification (:func:`classify`), from features that both a simulation and a video tracking give:

``rise``         highest point above the start height [m]
``final_depth``  depth of the last position below ``z_surface`` [m] (positive = below)
``back_travel``  x displacement from start to end against the travel direction [m]

``thrown`` if ``rise >= throw_height`` (it flew), ``carried`` if it ends buried without such a flight,
``not_buried`` if it ends above ``z_surface - bury_depth``. The thresholds are parameters because they
depend on the scale of the test; defaults (0.05 m flight, 0.01 m cover) are one soil-particle
diameter scale of seed 001 (20 mm particles x 2.5).
"""
import numpy as np
import pandas as pd
from scipy import stats

_UNITS = {"t": {"t": 1.0, "t_s": 1.0, "t_ms": 1e-3},
          "x": {"x": 1.0, "x_m": 1.0, "x_mm": 1e-3, "x_cm": 1e-2},
          "z": {"z": 1.0, "z_m": 1.0, "z_mm": 1e-3, "z_cm": 1e-2}}


def load_recording(path):
    """A recorded trajectory CSV -> DataFrame with columns t [s], x [m], z [m], sorted by t.

    Raises ValueError (one line, naming file and column) if a column is missing or not numeric,
    or if times are not strictly increasing.
    """
    df = pd.read_csv(path)
    out = {}
    for q, options in _UNITS.items():
        found = [c for c in df.columns if c.strip() in options]
        if not found:
            raise ValueError(f"{path}: no column for {q} (expected one of {', '.join(options)})")
        col = found[0]
        values = pd.to_numeric(df[col], errors="coerce")
        if values.isna().any():
            bad = int(values.isna().idxmax()) + 2
            raise ValueError(f"{path}:{bad}: column '{col}' is not a number")
        out[q] = values.to_numpy(float) * options[col.strip()]
    tr = pd.DataFrame(out)
    if not np.all(np.diff(tr["t"].to_numpy()) > 0):
        raise ValueError(f"{path}: column 't' must be strictly increasing")
    return tr


def load_run(path):
    r"""A tillage run's ``stubble_traj.csv`` (columns t_s, stubble_id, x_m, y_m, z_m) -> dict
    ``{"stubble_<id>": DataFrame(t, x, z)}`` sorted by time (one entry per tracked stubble).

    >>> import io
    >>> csv = io.StringIO("t_s,stubble_id,x_m,y_m,z_m\n0.0,7,0.1,0.05,0.2\n0.01,7,0.12,0.05,0.25\n")
    >>> tr = load_run(csv)
    >>> list(tr), tr["stubble_7"]["z"].tolist()
    (['stubble_7'], [0.2, 0.25])
    """
    df = pd.read_csv(path)
    need = ["t_s", "stubble_id", "x_m", "z_m"]
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: no column(s) {', '.join(missing)} (a tillage run's stubble_traj.csv)")
    out = {}
    for sid, g in df.groupby("stubble_id"):
        g = g.sort_values("t_s")
        out[f"stubble_{int(sid)}"] = pd.DataFrame({"t": g["t_s"].to_numpy(float),
                                                   "x": g["x_m"].to_numpy(float),
                                                   "z": g["z_m"].to_numpy(float)})
    return out


def features(traj, z_surface, travel_sign=1.0):
    """Scenario features of one trajectory (see module docstring) [m]."""
    z, x = np.asarray(traj["z"], float), np.asarray(traj["x"], float)
    return {"rise": float(z.max() - z[0]), "final_depth": float(z_surface - z[-1]),
            "back_travel": float(-(x[-1] - x[0]) * travel_sign), "apex_z": float(z.max())}


def classify(traj, z_surface, throw_height=0.05, bury_depth=0.01, travel_sign=1.0):
    """'carried', 'thrown' or 'not_buried' for one trajectory (see module docstring)."""
    f = features(traj, z_surface, travel_sign)
    if f["final_depth"] < bury_depth:
        return "not_buried"
    return "thrown" if f["rise"] >= throw_height else "carried"


def resample(traj, times):
    """Linear interpolation of x and z at ``times`` [s] (inside the trajectory's time span)."""
    t = np.asarray(traj["t"], float)
    times = np.asarray(times, float)
    inside = (times >= t[0]) & (times <= t[-1])
    return pd.DataFrame({"t": times[inside], "x": np.interp(times[inside], t, traj["x"]),
                         "z": np.interp(times[inside], t, traj["z"])})


def spearman(simulated, recorded, align="start"):
    """Spearman rank correlation of a simulated and a recorded trajectory.

    Both are put on the recorded times (``align='start'``: times counted from each trajectory's
    first sample, as a video and a simulation start their clocks independently). Returns
    {'rho_x', 'rho_z', 'rho_xz' (x and z sequences together), 'n'}.

    >>> t = np.linspace(0, 1, 21)
    >>> rec = pd.DataFrame({"t": t, "x": t, "z": np.sin(3 * t)})
    >>> sim = pd.DataFrame({"t": t, "x": 2 * t, "z": np.sin(3 * t) + 0.01})
    >>> spearman(sim, rec)["rho_z"]
    1.0
    """
    sim, rec = simulated.copy(), recorded.copy()
    if align == "start":
        sim["t"] = sim["t"] - sim["t"].iloc[0]
        rec["t"] = rec["t"] - rec["t"].iloc[0]
    s = resample(sim, rec["t"])
    r = rec[rec["t"].isin(s["t"])]
    if len(s) < 3:
        raise ValueError("fewer than 3 common time points between simulated and recorded trajectory")
    rx = stats.spearmanr(s["x"], r["x"]).correlation
    rz = stats.spearmanr(s["z"], r["z"]).correlation
    rxz = stats.spearmanr(np.r_[s["x"], s["z"]], np.r_[r["x"], r["z"]]).correlation
    return {"rho_x": float(rx), "rho_z": float(rz), "rho_xz": float(rxz), "n": int(len(s))}


def compare_scenarios(simulated, recorded, z_surface, **kw):
    """Per recorded trajectory: its scenario, the simulated trajectory of the same scenario that
    ranks best, and their Spearman rho (seed 000 reports one rho per scenario).

    ``simulated``/``recorded``: dicts name -> trajectory frame. Returns a DataFrame with columns
    recorded, scenario, simulated, rho_x, rho_z, rho_xz, n (NaN when no simulated trajectory of the
    same scenario exists).
    """
    sim_class = {k: classify(v, z_surface, **kw) for k, v in simulated.items()}
    rows = []
    for name, rec in recorded.items():
        scen = classify(rec, z_surface, **kw)
        best = None
        for sname, strj in simulated.items():
            if sim_class[sname] != scen:
                continue
            try:
                rho = spearman(strj, rec)
            except ValueError:
                continue
            if best is None or rho["rho_xz"] > best[1]["rho_xz"]:
                best = (sname, rho)
        row = {"recorded": name, "scenario": scen, "simulated": best[0] if best else None}
        row.update(best[1] if best else {"rho_x": np.nan, "rho_z": np.nan, "rho_xz": np.nan, "n": 0})
        rows.append(row)
    return pd.DataFrame(rows)
