#!/usr/bin/python3
"""Each shaft's power along the bin, from a tillage run's torque series: is its window mean a
steady value, or does it still trend with x?

    /usr/bin/python3 scripts/power_along_bin.py RUN [RUN ...] [--step 0.1] [--from X0] [--to X1]
        [--csv FILE]

RUN: a tillage run folder with ``record.json`` and ``torque.csv`` (kept in ``out/``; a few
frozen studies keep it as ``torque.csv.gz``). Per shaft, the power scaled to the seed's 0.9 m
shaft [kW] in equal stretches of about ``--step`` [m] of the shaft centre's x, from ``--from`` (default the run's window start,
``window_start_x``) to ``--to`` (default the end of the run's window), and the running window
mean from ``--from`` to each stretch's end: the number a shorter bin would report
(:func:`paddydem.tillage_metrics.power_along_x`). The shaft's x comes from the record: its
window opens at ``window_start_x`` at the window's first time. ``--csv`` writes the table
(refused if the file exists).
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

import numpy as np    # noqa: E402
import pandas as pd   # noqa: E402

from paddydem import records, tables, tillage_metrics as tm  # noqa: E402


def profile(run, step, x_from=None, x_to=None):
    """DataFrame: run, shaft, x0, x1 [m], power_kW (the stretch), running_kW (from x_from)."""
    run = Path(run)
    try:
        rec = json.loads((run / "record.json").read_text())
        res, par = rec["results"], rec["params"]
        series = records.run_file(run, "torque.csv")
        if series is None:
            raise ValueError("no torque.csv or torque.csv.gz")
        tq = pd.read_csv(series)
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"{run}: not a finished tillage run with torque.csv ({exc})") from None
    v, omega = float(par["forward_speed"]), float(res["omega_rad_s"])
    # the profile's preset where the table left it (results 'eff.<name>'), else the parameter
    start = float(res.get("eff.window_start_x", par["window_start_x"]))
    rows = []
    for col in [c for c in tq.columns if c.startswith("soil_torque_")]:
        shaft = col[len("soil_torque_"):].rsplit("_", 1)[0]
        window = res.get(f"window_{shaft}_s")
        if not window or not res.get(f"power_{shaft}_W"):
            continue
        x0 = start - v * window[0]                       # the centre's x at t = 0
        scale = res[f"power_{shaft}_0.9m_kW"] / res[f"power_{shaft}_W"]
        a = start if x_from is None else x_from
        b = x0 + v * window[1] if x_to is None else x_to
        # equal stretches of about --step (no sliver at the end)
        edges = list(np.linspace(a, b, max(1, int(round((b - a) / step))) + 1))
        stretch = tm.power_along_x(tq["t_s"], tq[col], omega, x0, v, edges)
        for i, p in enumerate(stretch):
            run_mean = tm.mean_power(tq["t_s"], tq[col], omega, ((a - x0) / v, (edges[i + 1] - x0) / v))[1]
            rows.append({"run": run.name, "shaft": shaft, "x0": edges[i], "x1": edges[i + 1],
                         "power_kW": p * scale, "running_kW": run_mean * scale})
    if not rows:
        raise ValueError(f"{run}: no shaft with a torque window in record.json")
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--step", type=float, default=0.1, help="stretch of x [m]")
    ap.add_argument("--from", dest="x_from", type=float, default=None, help="first x [m]")
    ap.add_argument("--to", dest="x_to", type=float, default=None, help="last x [m]")
    ap.add_argument("--csv", default=None)
    args = ap.parse_args(argv)
    try:
        if not 0.0 < args.step < 5.0:
            raise ValueError(f"--step {args.step}: must be in (0, 5) m")
        out = pd.concat([profile(r, args.step, args.x_from, args.x_to) for r in args.runs])
        if args.csv and Path(args.csv).exists():
            raise ValueError(f"--csv {args.csv}: exists (nothing is overwritten)")
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    with pd.option_context("display.width", 200, "display.max_rows", 500):
        print(out.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if args.csv:
        tables.atomic_write_text(Path(args.csv), out.to_csv(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
