"""Figure: drive torque of each shaft vs time for tillage runs, with each shaft's steady window
(seed 001 Fig. 8's torque curves; the seed averages 1.8-3.8 s of its 4 m bin).

    /usr/bin/python3 scripts/fig_tillage_torque.py out/tillage_standard [--runs run13 run14] [--out FILE]

Reads every run folder's ``torque.csv`` (soil torque on each shaft about +y [N m]; the drive torque
is its negative) and ``record.json`` (windows, status). Writes ``fig_torque.png`` in the study folder
unless ``--out`` is given. A moving mean over ``--smooth`` seconds (default 0.02 s) tames the blade
impacts; the window means in the legend are of the raw samples, as in the run's results.
"""
import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from paddydem import plots, records  # noqa: E402


def run_dirs(study, names=None):
    root = Path(study) / "runs"
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no runs folder (give a study folder such as out/tillage_standard)")
    dirs = sorted(d for d in root.iterdir()
                  if records.run_file(d, "torque.csv") and (d / "record.json").exists())
    if names:
        missing = set(names) - {d.name for d in dirs}
        if missing:
            raise FileNotFoundError(f"{root}: no finished run(s) {', '.join(sorted(missing))}")
        dirs = [d for d in dirs if d.name in names]
    if not dirs:
        raise FileNotFoundError(f"{root}: no run has torque.csv and record.json yet")
    return dirs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study", help="study folder (out/<study>) with runs/<description>/torque.csv")
    ap.add_argument("--runs", nargs="*", help="run descriptions (default: all finished runs)")
    ap.add_argument("--smooth", type=float, default=0.02, help="moving-mean width [s] for the curves")
    ap.add_argument("--out", default=None, help="PNG path (default <study>/fig_torque.png)")
    args = ap.parse_args(argv)
    try:
        dirs = run_dirs(args.study, args.runs)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    shafts = ("front", "rear")
    fig, axes = plots.figure(ncols=1, nrows=2, width=6.5, height=2.4, sharex=True)
    for d in dirs:
        rec = json.loads((d / "record.json").read_text())
        tq = pd.read_csv(records.run_file(d, "torque.csv"))
        t = tq["t_s"].to_numpy()
        n = max(1, int(round(args.smooth / max(np.median(np.diff(t)), 1e-12))))
        for ax, name in zip(axes[:, 0], shafts):
            col = f"soil_torque_{name}_Nm"
            if col not in tq:
                continue
            drive = -tq[col].to_numpy()
            smooth = pd.Series(drive).rolling(n, center=True, min_periods=1).mean()
            w = rec["results"].get(f"window_{name}_s")
            label = d.name
            if w:
                sel = (t >= w[0]) & (t <= w[1]) & np.isfinite(drive)
                label += f" ({np.mean(drive[sel]):.0f} N m)" if sel.any() else ""
            line, = ax.plot(t, smooth, lw=0.8, label=label)
            if w:
                ax.axvspan(w[0], w[1], color=line.get_color(), alpha=0.05)
    for ax, name in zip(axes[:, 0], shafts):
        ax.set_ylabel(f"{name} shaft\ndrive torque [N m]")
        ax.legend(fontsize=6, ncol=3)
    axes[-1, 0].set_xlabel("time after the tiller starts [s] (shaded: steady windows)")
    out = Path(args.out) if args.out else Path(args.study) / "fig_torque.png"
    plots.save(fig, out)
    print(f"[fig] {len(dirs)} runs -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
