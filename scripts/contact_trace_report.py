"""Which contacts make a shaft's torque rattle: a report on one run's ``contact_trace.csv``.

    PYTHONPATH=lib /usr/bin/python3 scripts/contact_trace_report.py out/STUDY/runs/RUN [--top 10]

Run the scene with ``contact_trace`` > 0 (a torque share [N m]; ``probes.ContactTrace``) and
``probe_period`` 1, so that ``torque.csv`` holds every step. For each shaft this prints

* the rattle index over its window, and the dominant period of the torque's fluctuation in
  steps (the peak of the spectrum of its first difference): 2 steps is the integrator's own
  limit, i.e. a contact too stiff for the time step; tens of steps a physical vibration;
* the logged contacts' mean torque share over the window by body kind (soil, straw, stubble): a
  lower bound of what each kind carries of the shaft's mean torque;
* the bodies whose contacts carry the largest torque shares, with their kind, how many steps
  they were logged in, the largest share, normal force and overlap, and the facets they touched
  (this shaft / other shafts / frame), in that order: a body counted against two parts of one
  shaft, or against a shaft and the frame, is squeezed between them.

Reads only; writes nothing.
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

import numpy as np    # noqa: E402
import pandas as pd   # noqa: E402

from paddydem import records, tillage_metrics as tm   # noqa: E402


def dominant_period(t, soil_torque, window, dt):
    """Period [steps] of the strongest fluctuation of a torque series, over ``window`` [s]: the
    peak of the power spectrum of its first difference (which removes the slow mean). ``dt``
    [s] is the run's time step; the series may be sampled every few steps (``probe_period``):
    the period is counted in steps all the same, and the shortest it can read is two samples
    (a faster flip aliases to a longer period). None with fewer than 16 samples.

    >>> t = np.arange(400) * 1e-4
    >>> y = 50 + 300 * np.cos(np.pi * np.arange(400))          # flips sign every step
    >>> round(dominant_period(t, y, (0.0, 1.0), 1e-4), 1)
    2.0
    >>> y = 50 + 300 * np.sin(2 * np.pi * np.arange(400) / 10)  # 10-step vibration
    >>> round(dominant_period(t, y, (0.0, 1.0), 1e-4), 1)
    10.0
    >>> t = np.arange(4000) * 1e-4                               # sampled every 5 steps
    >>> y = 50 + 300 * np.sin(2 * np.pi * np.arange(4000) / 40)
    >>> round(dominant_period(t[::5], y[::5], (0.0, 1.0), 1e-4), 1)
    40.0
    """
    t = np.asarray(t, float)
    y = np.asarray(soil_torque, float)
    sel = (t >= window[0]) & (t <= window[1]) & np.isfinite(y)
    d = np.diff(y[sel])
    if d.size < 16:
        return None
    steps_per_sample = float(np.median(np.diff(t[sel]))) / dt
    spec = np.abs(np.fft.rfft(d - d.mean())) ** 2
    freq = np.fft.rfftfreq(d.size, d=1.0)     # cycles per sample
    k = int(np.argmax(spec[1:])) + 1
    return float(steps_per_sample / freq[k])


def body_table(trace, shaft, top):
    """The ``top`` bodies of one shaft by their largest |torque share|, with what they touched."""
    d = trace[trace["shaft"] == shaft].copy()
    if d.empty:
        return d
    d["abs_share"] = d["torque_share_Nm"].abs()
    # a clump member stands for its clump
    d["who"] = np.where(d["clump"] >= 0, d["clump"], d["body"])
    g = d.groupby("who")
    out = pd.DataFrame({
        "kind": g["body_kind"].first(),
        "steps_logged": g["step"].nunique(),
        "first_t_s": g["t_s"].min(), "last_t_s": g["t_s"].max(),
        "max_share_Nm": g["abs_share"].max(),
        "mean_share_Nm": g["torque_share_Nm"].mean(),
        "max_normal_N": g["normal_force_N"].max(),
        "max_overlap_mm": 1e3 * g["overlap_m"].max(),
        "radius_mm": 1e3 * g["radius_m"].first(),
        "axis_distance_mm": 1e3 * g["axis_distance_m"].median(),
        "max_speed_m_s": g["speed_m_s"].max(),
        "parts": g["facet_part"].agg(lambda s: "/".join(sorted(set(s)))),
        "max_facets_this": g["facets_this_shaft"].max(),
        "max_facets_other": g["facets_other_shafts"].max(),
        "max_facets_frame": g["facets_frame"].max(),
    })
    return out.sort_values("max_share_Nm", ascending=False).head(top)


def kind_torque(trace, shaft, window, dt):
    """{body kind: mean torque share [N m]} of one shaft's logged contacts over ``window`` [s]:
    each kind's shares summed over the window's steps, divided by its number of steps
    (``window`` length / ``dt``). A lower bound of what each kind carries of the shaft's mean
    torque: only facets above the trace threshold are logged. Negative = resisting the drive.

    >>> tr = pd.DataFrame({"shaft": ["front"] * 3 + ["rear"], "t_s": [0.1, 0.2, 0.9, 0.2],
    ...                    "body_kind": ["stubble", "stubble", "stubble", "soil_plough"],
    ...                    "torque_share_Nm": [-30.0, -10.0, -99.0, -5.0]})
    >>> kind_torque(tr, "front", (0.0, 0.5), 0.01)
    {'stubble': -0.8}
    """
    d = trace[(trace["shaft"] == shaft) & (trace["t_s"] >= window[0]) & (trace["t_s"] <= window[1])]
    n_steps = (window[1] - window[0]) / dt
    return {k: float(v) / n_steps for k, v in d.groupby("body_kind")["torque_share_Nm"].sum().items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--top", type=int, default=10)
    a = ap.parse_args(argv)
    run = Path(a.run_dir)
    series = {f: records.run_file(run, f) for f in ("contact_trace.csv", "torque.csv")}
    why = {"contact_trace.csv": "run the scene with contact_trace > 0",
           "torque.csv": "the run's torque series; a frozen run may keep only its trace"}
    for f, path in series.items():
        if path is None:
            print(f"error: {run / f}: missing ({why[f]})", file=sys.stderr)
            return 2
    rec = records.read_record(run)
    if rec is None:
        print(f"error: {run}: no finished record.json", file=sys.stderr)
        return 2
    res, par = rec["results"], rec["params"]
    dt = res["dt_s"]
    tq = pd.read_csv(series["torque.csv"])
    trace = pd.read_csv(series["contact_trace.csv"])
    print(f"run {run.name}: dt {dt:.3g} s, probe_period {par.get('probe_period')}, trace threshold "
          f"{par.get('contact_trace')} N m, {len(trace)} contact rows")
    for col in [c for c in tq.columns if c.startswith("soil_torque_")]:
        shaft = col[len("soil_torque_"):].rsplit("_", 1)[0]
        window = res.get(f"window_{shaft}_s")
        if not window:
            continue
        idx = tm.torque_rattle(tq["t_s"], tq[col], window)
        per = dominant_period(tq["t_s"], tq[col], window, dt)
        torque, _ = tm.mean_power(tq["t_s"], tq[col], 1.0, window)
        print(f"\n## {shaft}: window {window[0]:.3f}-{window[1]:.3f} s, mean drive torque "
              f"{torque:.1f} N m, rattle index {idx:.2f}, dominant period "
              f"{per if per is None else round(per, 1)} steps")
        kinds = kind_torque(trace, shaft, window, dt)
        print("logged contacts' mean torque share over the window by body kind [N m]: "
              + (", ".join(f"{k} {v:.2f}" for k, v in sorted(kinds.items())) or "none"))
        bt = body_table(trace, shaft, a.top)
        with pd.option_context("display.width", 250, "display.max_columns", 30):
            print(bt.to_string(float_format=lambda v: f"{v:.4g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
