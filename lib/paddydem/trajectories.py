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
(:func:`load_recordings`): columns ``t`` (or ``time``), ``x`` and ``z``, each with its unit in the
header in any of the usual spellings (``t_ms``, ``t [ms]``, ``time (s)``, ``x_mm``, ``z [cm]``; no
unit: SI), converted to SI; optionally a track column (``id``, ``track``, ``stubble``,
``stubble_id``, ``trajectory``) for several tracked stubbles in one file. A row whose x or z
cell is empty (or NaN, NA, -) is a frame the tracking lost: it is left out and counted; any
other cell that is not a number is an error.

Classification (:func:`classify`), from features that both a simulation and a video tracking give:

``rise``         highest point above the start height [m]
``final_depth``  depth of the last position below ``z_surface`` [m] (positive = below)
``back_travel``  x displacement from start to end against the travel direction [m]

``thrown`` if ``rise >= throw_height`` (it flew), ``carried`` if it ends buried without such a flight,
``not_buried`` if it ends above ``z_surface - bury_depth``. The thresholds are parameters because they
depend on the scale of the test; defaults (0.05 m flight, 0.01 m cover) are one soil-particle
diameter scale of seed 001 (20 mm particles x 2.5).
"""
import re
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from paddydem import csvinput

_QUANTITY = {"t": "t", "time": "t", "x": "x", "z": "z"}
_SCALE = {"t": {"": 1.0, "s": 1.0, "sec": 1.0, "ms": 1e-3, "msec": 1e-3, "us": 1e-6, "µs": 1e-6,
                "μs": 1e-6},
          "x": {"": 1.0, "m": 1.0, "cm": 1e-2, "mm": 1e-3},
          "z": {"": 1.0, "m": 1.0, "cm": 1e-2, "mm": 1e-3}}
#: names of a track column (case and blanks ignored: 'Track ID' is track_id)
TRACK_COLUMNS = ("id", "track", "track_id", "stubble", "stubble_id", "trajectory", "trajectory_id")


def _header(column):
    """A header cell -> (quantity, unit) or None: 'x_mm', 'x [mm]', 'x (mm)', 'time_s', 'z'.

    >>> _header("t [ms]"), _header("Z_cm"), _header("time"), _header("y_m"), _header("t [µs]")
    (('t', 'ms'), ('z', 'cm'), ('t', ''), None, ('t', 'µs'))
    """
    m = re.fullmatch(r"\s*([A-Za-z]+)\s*(?:[_ ]\s*([A-Za-zµμ]+)|[\[(]\s*([A-Za-zµμ]+)\s*[\])])?\s*",
                     str(column))
    if not m or m.group(1).lower() not in _QUANTITY:
        return None
    return _QUANTITY[m.group(1).lower()], (m.group(2) or m.group(3) or "").lower()


def load_recordings(path, z_origin=0.0):
    r"""A recorded trajectory CSV -> {name: DataFrame(t [s], x [m], z [m])}, one per track, each
    with strictly increasing t (a track whose times do not increase is refused, not sorted).

    One trajectory per file is named by the file's stem ('recording' for a file object without a
    name); with a track column (:data:`TRACK_COLUMNS`)
    each track is ``<stem>_<track>``. ``z_origin`` [m] is added to z: the run's
    ``surface_height_m`` for a recording whose heights are measured from the soil surface.
    ``.attrs["lost_frames"]`` of each frame counts the rows left out for an empty x or z (or
    NaN, NA, -: :data:`paddydem.csvinput.MISSING_TOKENS`); ``.attrs["t_first"]`` [s] is the
    time of its first row, lost or not (where its clock starts for :func:`spearman`).

    Raises ValueError (one line, naming the file, the line or column and what is allowed) for a
    missing or doubled column, an unknown unit, a cell that is not a number, fewer than 2 frames,
    or times that do not increase within a track.

    >>> import io
    >>> f = io.StringIO("track,time (ms),x [mm],z [mm]\n1,0,500,10\n1,10,497,\n1,20,494,15\n"
    ...                 "2,0,300,5\n2,10,310,9\n")
    >>> rec = load_recordings(f)
    >>> sorted(rec), rec["recording_1"]["z"].tolist(), rec["recording_1"].attrs["lost_frames"]
    (['recording_1', 'recording_2'], [0.01, 0.015], 1)
    """
    name = getattr(path, "name", None)
    where = name if isinstance(name, str) else (str(path) if isinstance(path, (str, Path))
                                                else "recording")
    stem = Path(where).stem
    df, _ = csvinput.read(path, name=where)
    known, unknown = {}, {}
    for c in df.columns:
        h = _header(c)
        if h is None:
            continue
        q, unit = h
        (known if unit in _SCALE[q] else unknown).setdefault(q, []).append((c, unit))
    cols = {}
    for q, spell in (("t", "t, t_s, t_ms, time, t [s], ..."), ("x", "x, x_m, x_mm, x [cm], ..."),
                     ("z", "z, z_m, z_mm, z [cm], ...")):
        found = known.get(q, [])
        if len(found) > 1:
            raise ValueError(f"{where}: two columns for {q} ('{found[0][0]}' and '{found[1][0]}')")
        if not found:
            if q in unknown:
                c, unit = unknown[q][0]
                raise ValueError(f"{where}: column '{c}': unknown unit {unit!r} for {q} "
                                 f"(allowed: {', '.join(u for u in _SCALE[q] if u)}, or none: SI)")
            raise ValueError(f"{where}: no column for {q} (expected one of {spell})")
        # other columns of the quantity with words that are no unit (x_raw, z_smooth) are
        # left alone once one column has a unit we know
        cols[q] = (found[0][0], _SCALE[q][found[0][1]])
    track = [c for c in df.columns if re.sub(r"[\s-]+", "_", c.lower()) in TRACK_COLUMNS]
    if len(track) > 1:
        raise ValueError(f"{where}: more than one track column ({', '.join(track)})")
    t = csvinput.numbers(df, cols["t"][0], where) * cols["t"][1]
    frame = pd.DataFrame({"t": t,
                          "x": csvinput.numbers(df, cols["x"][0], where, allow_empty=True) * cols["x"][1],
                          "z": csvinput.numbers(df, cols["z"][0], where, allow_empty=True) * cols["z"][1]
                          + float(z_origin)})
    if track:
        ids = csvinput.labels(df, track[0], where)
        groups = [(k, frame[ids == k]) for k in pd.unique(ids)]
    else:
        groups = [(None, frame)]
    out = {}
    for key, g in groups:
        label = f"{stem}_{key}" if key is not None else stem
        lost = int(g[["x", "z"]].isna().any(axis=1).sum())
        # the recording's clock starts at its first frame, kept or lost: aligning on the first
        # kept frame would shift the whole trajectory by the lost ones' time
        t_first = float(g["t"].min())
        g = g.dropna()
        if len(g) < 2:
            raise ValueError(f"{where}: {'track ' + str(key) if key is not None else 'the trajectory'}"
                             f" has {len(g)} frame(s) with x and z; at least 2 are needed")
        back = np.flatnonzero(np.diff(g["t"].to_numpy()) <= 0)
        if len(back):
            # the index is the file's line number (csvinput.read)
            raise ValueError(f"{where}:{int(g.index[back[0] + 1])}: column '{cols['t'][0]}' must "
                             f"increase strictly{' within track ' + str(key) if key is not None else ''}"
                             f" ({g['t'].iloc[back[0] + 1] / cols['t'][1]:g} after "
                             f"{g['t'].iloc[back[0]] / cols['t'][1]:g})")
        g = g.reset_index(drop=True)
        g.attrs["lost_frames"] = lost
        g.attrs["t_first"] = t_first
        out[label] = g
    return out


def load_recording(path):
    """One recorded trajectory (a file without a track column) -> DataFrame(t, x, z) [s, m, m]
    (:func:`load_recordings`)."""
    rec = load_recordings(path)
    if len(rec) != 1:
        raise ValueError(f"{path}: holds {len(rec)} tracks; use load_recordings")
    return next(iter(rec.values()))


def load_run(path):
    r"""A tillage run's ``stubble_traj.csv`` (columns t_s, stubble_id, x_m, y_m, z_m) -> dict
    ``{"stubble_<id>": DataFrame(t, x, z)}`` sorted by time (one entry per tracked stubble).

    >>> import io
    >>> csv = io.StringIO("t_s,stubble_id,x_m,y_m,z_m\n0.0,7,0.1,0.05,0.2\n0.01,7,0.12,0.05,0.25\n")
    >>> tr = load_run(csv)
    >>> list(tr), tr["stubble_7"]["z"].tolist()
    (['stubble_7'], [0.2, 0.25])
    """
    try:
        df = pd.read_csv(path)
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file (a tillage run with stubble writes it)") from None
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"{path}: cannot read as CSV ({str(exc).splitlines()[0]})") from None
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


#: fewest recorded frames inside the simulated span that :func:`spearman` ranks (at 3, a rank
#: correlation can only be +-1 or +-0.5)
MIN_COMMON = 5

#: ways to put a recorded and a simulated trajectory on one clock (:func:`spearman`)
ALIGN = ("start", "onset", "run")


def clock_start(traj):
    """Where a trajectory's clock starts [s]: its first row, counting rows a recording lost
    (``.attrs["t_first"]``, :func:`load_recordings`)."""
    t0 = float(traj["t"].iloc[0])
    return min(t0, float(traj.attrs.get("t_first", t0)))


def onset_time(traj, distance=0.01):
    """Time [s] of the first sample at least ``distance`` [m] (in x, z) from the trajectory's
    first position: when the stubble starts to move. ValueError if it never does.

    >>> onset_time(pd.DataFrame({"t": [0.0, 0.1, 0.2, 0.3], "x": [0.5, 0.5, 0.503, 0.52],
    ...                          "z": [0.2, 0.2, 0.2, 0.21]}))
    0.3
    """
    x, z = np.asarray(traj["x"], float), np.asarray(traj["z"], float)
    moved = np.hypot(x - x[0], z - z[0]) >= distance
    if not moved.any():
        raise ValueError(f"the trajectory never moves {distance} m from its start")
    return float(np.asarray(traj["t"], float)[np.flatnonzero(moved)[0]])


def time_shift(simulated, recorded, align="start", onset_distance=0.01):
    """The shift [s] added to the recorded times to put them on the simulated clock.

    ``align``: ``'start'`` both clocks start at their first sample (a video and a simulation
    started independently, the video at the run's start); ``'onset'`` both at their motion
    onset (:func:`onset_time`: a video that starts any time before the stubble is struck);
    ``'run'`` the recorded times are already the run's (0).
    """
    if align == "start":
        return clock_start(simulated) - clock_start(recorded)
    if align == "onset":
        return onset_time(simulated, onset_distance) - onset_time(recorded, onset_distance)
    if align == "run":
        return 0.0
    raise ValueError(f"align {align!r}: allowed {', '.join(ALIGN)}")


def spearman(simulated, recorded, align="start", onset_distance=0.01):
    """Spearman rank correlation of a simulated and a recorded trajectory.

    The simulated one is put on the recorded times, shifted to the simulated clock by
    :func:`time_shift` (``align``, ``onset_distance`` [m]; the default ``'start'`` counts both
    from their first sample, lost recorded frames included). Returns {'rho_x', 'rho_z',
    'rho_xz', 'n', 't_shift_s'}: ``rho_xz`` is the mean of ``rho_x`` and ``rho_z`` (an axis
    along which one trajectory moves and the other does not counts 0; one along which neither
    moves is left out), so, like each of them, it does not depend on where either frame puts its
    origin or on its units. ``t_shift_s`` [s] is the shift used. (Until 2026-12-20 it was the
    rank correlation of the x and z sequences pooled into one; that mixes the two axes' ranges:
    two trajectories of the same shape, one 0.22 m lower, read 0.66 instead of 1.0.)

    Read rho with two caveats. The ranks are over time, so any two trajectories that move
    steadily one way along an axis rank alike there: ``rho_x`` of two stubbles both carried
    backwards is ~1 whatever their paths, and ``rho_xz`` is then ~0.5 or more by that axis
    alone; ``rho_z`` carries most of the shape. And the frames are serially correlated, so a
    p-value of rho over n frames (scipy's) would overstate the evidence many times: none is
    given. Seed 000 reports rho alone (0.91, 0.84).

    >>> t = np.linspace(0, 1, 21)
    >>> rec = pd.DataFrame({"t": t, "x": t, "z": np.sin(3 * t)})
    >>> sim = pd.DataFrame({"t": t, "x": 2 * t, "z": np.sin(3 * t) + 0.01})
    >>> spearman(sim, rec)["rho_z"]
    1.0
    """
    shift = time_shift(simulated, recorded, align, onset_distance)
    rec = recorded.copy()
    rec["t"] = rec["t"] + shift
    s = resample(simulated, rec["t"])
    r = rec[rec["t"].isin(s["t"])]
    if len(s) < MIN_COMMON:
        # the spans say why: a clock in ms read as s, a video on another clock, no overlap
        ts, tr = simulated["t"], rec["t"]
        ratio = (tr.iloc[-1] - tr.iloc[0]) / max(ts.iloc[-1] - ts.iloc[0], 1e-12)
        hint = ("; t in ms? name the unit in the header (t_ms)" if 200 <= ratio <= 5000
                else "")
        raise ValueError(f"fewer than {MIN_COMMON} common time points between simulated and "
                         f"recorded trajectory (recorded t {tr.iloc[0]:.4g}-{tr.iloc[-1]:.4g} s "
                         f"on the run's clock, simulated {ts.iloc[0]:.4g}-{ts.iloc[-1]:.4g} s{hint})")
    rho, score = {}, []
    for q in ("x", "z"):
        a, b = s[q].to_numpy(), r[q].to_numpy()
        moves = (np.ptp(a) > 0, np.ptp(b) > 0)
        # a trajectory that does not move along an axis has no rank order there (rho
        # undefined, NaN): if only one of the two moves, they do not agree along it (0 in
        # rho_xz); if neither does, the axis says nothing and rho_xz is the other axis's
        rho[q] = float(stats.spearmanr(a, b).correlation) if all(moves) else float("nan")
        if any(moves):
            score.append(rho[q] if all(moves) else 0.0)
    rxz = float(np.mean(score)) if score else float("nan")
    return {"rho_x": rho["x"], "rho_z": rho["z"], "rho_xz": rxz, "n": int(len(s)),
            "t_shift_s": float(shift)}


def start_height_problem(simulated, recorded, z_surface, from_surface=False, tolerance=0.15,
                         at_time=None):
    """Why a recording's first height cannot be the run's, or None.

    The first z of ``recorded`` (in the bin frame: ``z_surface`` [m] already added if
    ``from_surface``) is compared with the simulated stubbles' heights: their first ones (every
    stubble starts on the soil surface, so a video tracked before the strike starts there
    too), or, with ``at_time`` (the recording's first time on the run's clock, ``--align
    run``), theirs at that time. More than ``tolerance`` [m] outside their range is a problem,
    named with its likely cause: lengths in mm or cm without a unit in the header, or heights
    from the surface read in the bin frame (or the other way round), which would otherwise give
    a scenario and a pairing from the wrong heights. The simulated z is the stubble clump's
    centre of mass (~14 mm under the surface at rest): a marker on the stem sits higher, hence
    the tolerance. A recording whose first frames were lost is not checked (its first kept
    frame may be in flight).

    >>> sim = {"s": pd.DataFrame({"t": [0.0, 1.0], "x": [0.5, 0.4], "z": [0.22, 0.1]})}
    >>> rec = lambda z: pd.DataFrame({"t": [0, 1], "x": [0.5, 0.4], "z": z})
    >>> start_height_problem(sim, rec([0.23, 0.1]), 0.23)
    >>> start_height_problem(sim, rec([230.0, 100.0]), 0.23)
    'first height 230 m, the simulated stubbles start at 0.22 m: in mm? name the unit in the header (z_mm)'
    >>> start_height_problem(sim, rec([0.23 + 5.0, 0.1]), 0.23, from_surface=True)
    'first height 5.23 m, the simulated stubbles start at 0.22 m: in mm? name the unit in the header (z_mm)'
    >>> start_height_problem(sim, rec([0.0, 0.1]), 0.23)
    'first height 0 m, the simulated stubbles start at 0.22 m: heights measured from the soil surface? give --recorded-z-origin surface'
    """
    t = recorded["t"].to_numpy(float)
    if clock_start(recorded) < t[0]:
        return None
    if at_time is None:
        ref = [float(tr["z"].iloc[0]) for tr in simulated.values()]
        what = "start at"
    else:
        ref = [float(np.interp(at_time, tr["t"], tr["z"])) for tr in simulated.values()
               if tr["t"].iloc[0] <= at_time <= tr["t"].iloc[-1]]
        what = f"stand at {at_time:.4g} s at"
        if not ref:
            return None                   # no simulated stubble then: the clocks say why
    lo, hi = min(ref), max(ref)

    def fits(height):
        return lo - tolerance <= height <= hi + tolerance

    z = float(recorded["z"].iloc[0])
    if fits(z):
        return None
    origin = z_surface if from_surface else 0.0
    other = z_surface - origin             # the other origin's offset
    cause, cure = (("heights measured from the soil surface", "give --recorded-z-origin surface")
                   if not from_surface else
                   ("heights in the bin frame", "leave out --recorded-z-origin surface"))

    # each explanation gives a first height; the one nearest the simulated stubbles' wins
    # (the plainer on a tie: a unit, then the origin, then both). Another unit is offered only
    # for a value that cannot be metres (>= 1 m from its origin in a bin ~0.3 m deep): scaled
    # by 1/100, any small value lands near the surface, which is no evidence
    centre = 0.5 * (lo + hi)
    units = (("mm", 1e-3), ("cm", 1e-2)) if abs(z - origin) >= 1.0 else ()
    explain = []
    for unit, scale in units:
        explain.append(((z - origin) * scale + origin,
                        f"in {unit}? name the unit in the header (z_{unit})"))
    explain.append((z - origin + other, f"{cause}? {cure}"))
    for unit, scale in units:
        explain.append(((z - origin) * scale + other,
                        f"in {unit}, and {cause}? name the unit in the header (z_{unit}) and {cure}"))
    fitting = [(abs(h - centre), i, text) for i, (h, text) in enumerate(explain) if fits(h)]
    if fitting:
        hint = min(fitting)[2]
    else:
        hint = ("check the recording's unit and z origin (the simulated z is the stubble "
                "clump's centre of mass)")
    span = f"{lo:.3g} m" if hi - lo < 5e-4 else f"{lo:.3g}-{hi:.3g} m"
    return f"first height {z:.4g} m, the simulated stubbles {what} {span}: {hint}"


def caveats(recorded, simulated=None, rho=None, align="start", end_speed=0.2, z_surface=None):
    """What to know about one pairing, as a list of short texts (empty: nothing):

    * the recording ends while the stubble still moves faster than ``end_speed`` [m/s] over
      its last 0.05 s (at least 2 frames): its scenario is read from a last frame in motion
      (in flight if it is above ``z_surface`` [m]);
    * ``rho`` given (:func:`spearman` of it with ``simulated``): recorded frames that lie
      outside the simulated span after the shift (left out of rho);
    * the partner does not move over the common times (its rho say nothing);
    * ``rho_x`` < -0.5: x runs against the run's travel (a mirrored camera);
    * ``align`` 'start' and a recording whose clock does not start at 0;
    * frames lost before its first kept one: its rise (and so its scenario) counts from there,
      and its start height was not checked (:func:`start_height_problem`).

    >>> t = np.linspace(0.0, 0.3, 31)
    >>> flying = pd.DataFrame({"t": t, "x": 0.5 - t, "z": 0.22 + 2 * t})
    >>> caveats(flying, z_surface=0.22)
    ['ends moving at 2.24 m/s, in flight: its scenario is read from its last frame']
    """
    out = []
    t = recorded["t"].to_numpy(float)
    last = max(int(np.searchsorted(t, t[-1] - 0.05, side="right")) - 1, 0)
    last = min(last, len(t) - 2)
    dt = t[-1] - t[last]
    if dt > 0:
        speed = float(np.hypot(recorded["x"].iloc[-1] - recorded["x"].iloc[last],
                               recorded["z"].iloc[-1] - recorded["z"].iloc[last]) / dt)
        if speed > end_speed:
            where = ""
            if z_surface is not None:
                where = (", in flight" if recorded["z"].iloc[-1] > z_surface
                         else ", under the surface")
            out.append(f"ends moving at {speed:.3g} m/s{where}: its scenario is read from its "
                       "last frame")
    if rho is not None and simulated is not None and np.isfinite(rho.get("t_shift_s", np.nan)):
        shifted = t + rho["t_shift_s"]
        ts = simulated["t"].to_numpy(float)
        outside = int(((shifted < ts[0]) | (shifted > ts[-1])).sum())
        if outside:
            out.append(f"{outside} of {len(t)} recorded frames lie outside the simulated span "
                       "(left out of rho)")
        if not np.isfinite(rho["rho_x"]) and not np.isfinite(rho["rho_z"]):
            out.append("the partner does not move over the common times: its rho say nothing")
        if np.isfinite(rho["rho_x"]) and rho["rho_x"] < -0.5:
            out.append(f"rho_x {rho['rho_x']:.2f}: x runs against the run's travel (a mirrored "
                       "view? --recorded-x-sign -1)")
    t_first = clock_start(recorded)
    if t_first < t[0]:
        out.append(f"tracked from {t[0]:.4g} s, its frames from {t_first:.4g} s lost: its rise "
                   "(and scenario) counts from there")
    if align == "start":
        t0 = clock_start(recorded)
        if abs(t0) > 1e-9:
            out.append(f"its clock starts at t = {t0:.4g} s, which --align start takes as the "
                       "run's start (if its t = 0 is the run's start: --align run)")
    return out


def _rank_key(rho):
    v = rho["rho_xz"]
    return v if np.isfinite(v) else -np.inf


def compare_scenarios(simulated, recorded, z_surface, align="start", onset_distance=0.01, **kw):
    """Per recorded trajectory: its scenario, the simulated trajectory of the same scenario that
    ranks best, and their Spearman rho (seed 000 reports one rho per scenario).

    ``simulated``/``recorded``: dicts name -> trajectory frame; ``align``, ``onset_distance``:
    how the clocks are matched (:func:`time_shift`); ``kw``: thresholds of :func:`classify`.
    Returns a DataFrame with columns recorded, scenario, simulated, rho_x, rho_z, rho_xz, n,
    t_shift_s (:func:`spearman`), note: empty for a pairing, else why there is none (no
    simulated stubble of that scenario, or none sharing :data:`MIN_COMMON` time points with it;
    its rho are then NaN and n 0), and caveat: what to know about the pairing
    (:func:`caveats`, joined by '; ').

    >>> t = np.linspace(0.0, 0.5, 11)
    >>> flight = pd.DataFrame({"t": t, "x": 0.5 - 0.2 * t, "z": 0.2 + 1.0 * t - 3.0 * t**2})
    >>> table = compare_scenarios({"stubble_1": flight}, {"video": flight.iloc[:2]}, 0.2)
    >>> table.loc[0, ["scenario", "n", "note"]].tolist()
    ['not_buried', 0, 'no simulated stubble is not_buried (simulated: thrown 1)']
    >>> table.loc[0, "caveat"]
    'ends moving at 0.873 m/s, in flight: its scenario is read from its last frame'
    """
    sim_class = {k: classify(v, z_surface, **kw) for k, v in simulated.items()}
    counts = pd.Series(list(sim_class.values()), dtype=object).value_counts()
    rows = []
    for name, rec in recorded.items():
        scen = classify(rec, z_surface, **kw)
        best, reasons = None, set()
        for sname, strj in simulated.items():
            if sim_class[sname] != scen:
                continue
            try:
                rho = spearman(strj, rec, align, onset_distance)
            except ValueError as exc:
                reasons.add(str(exc))
                continue
            # a NaN rank correlation (no motion on either axis) never wins over a number
            if best is None or _rank_key(rho) > _rank_key(best[1]):
                best = (sname, rho)
        row = {"recorded": name, "scenario": scen, "simulated": best[0] if best else None}
        row.update(best[1] if best else {"rho_x": np.nan, "rho_z": np.nan, "rho_xz": np.nan,
                                         "n": 0, "t_shift_s": np.nan})
        row["caveat"] = "; ".join(caveats(rec, simulated[best[0]] if best else None,
                                          best[1] if best else None, align,
                                          z_surface=z_surface))
        if best is not None:
            row["note"] = ""
        elif scen not in counts:
            row["note"] = (f"no simulated stubble is {scen} (simulated: "
                           + ", ".join(f"{k} {v}" for k, v in counts.items()) + ")")
        else:
            row["note"] = (f"none of the {counts[scen]} simulated {scen} stubbles pairs with it: "
                           + "; ".join(sorted(reasons)))
        rows.append(row)
    return pd.DataFrame(rows)
