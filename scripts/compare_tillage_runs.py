"""The same tillage runs in two studies side by side: what a change of the model did, run by run.

    PYTHONPATH=lib /usr/bin/python3 scripts/compare_tillage_runs.py BEFORE AFTER [--csv FILE]

BEFORE and AFTER are study folders (``out/<study>`` or a frozen copy in ``data/tillage/``) with a
``responses.csv`` (:mod:`paddydem.batch`). Runs are paired by their description (run01, run13,
...) and must have the same design point (Ln, w, v and seed); a pair whose point differs is an
error, not a comparison. For every pair it prints PC [kW, 0.9 m shafts], M [%], each shaft's
rattle index (from ``torque_rattle.csv`` for studies whose records predate it) and the
stubbles jammed, before and after, and for the runs at the design centre
(the replicates) the mean and sd of PC and M in both studies: the pure error each study's ANOVA
rests on. Where AFTER lacks a run of BEFORE it is listed as missing (a study still running).
Writes the paired table as CSV with ``--csv`` (refused if the file exists).
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

import numpy as np    # noqa: E402
import pandas as pd   # noqa: E402

from paddydem import tables, tillage_metrics as tm   # noqa: E402

POINT = ["p.rear_offset_z", "p.rotation_speed", "p.forward_speed", "p.seed"]
SHOWN = [("r.power_total_0.9m_kW", "PC_kW"), ("r.straw_burial_rate_pct", "M_pct"),
         ("r.torque_rattle_front", "rattle_front"), ("r.torque_rattle_rear", "rattle_rear"),
         ("r.stubble_jammed_n", "stubble_jammed")]


def load(study):
    f = Path(study) / "responses.csv"
    if not f.is_file():
        raise FileNotFoundError(f"{f}: missing (not a study folder, or nothing collected yet)")
    d = pd.read_csv(f)
    missing = [c for c in ["description"] + POINT if c not in d.columns]
    if missing:
        raise ValueError(f"{f}: no column(s) {', '.join(missing)} (not a tillage study)")
    # studies frozen before the scene recorded the rattle index: read off their stored series
    return tm.with_rattle_index(d, study).set_index("description")


def paired(before, after):
    """DataFrame, one row per run of ``before``: its design point and the SHOWN values in both
    (suffixes _before / _after; NaN where a study lacks the value or the run).

    >>> b = pd.DataFrame({"p.rear_offset_z": [-0.04], "p.rotation_speed": [28.27],
    ...                   "p.forward_speed": [0.9], "p.seed": [1],
    ...                   "r.power_total_0.9m_kW": [17.4]}, index=pd.Index(["run13"], name="description"))
    >>> a = b.assign(**{"r.power_total_0.9m_kW": [15.1], "r.stubble_jammed_n": [4]})
    >>> p = paired(b, a)
    >>> float(p.loc["run13", "PC_kW_after"]), float(p.loc["run13", "stubble_jammed_after"])
    (15.1, 4.0)
    >>> paired(b, a.assign(**{"p.seed": [2]}))
    Traceback (most recent call last):
    ...
    ValueError: run13: design point differs between the studies (p.seed 1 / 2)
    """
    rows = []
    for run, rb in before.iterrows():
        row = {"run": run, **{c[2:]: rb[c] for c in POINT}}
        ra = after.loc[run] if run in after.index else None
        if ra is not None:
            for c in POINT:
                if not np.isclose(float(rb[c]), float(ra[c])):
                    raise ValueError(f"{run}: design point differs between the studies "
                                     f"({c} {rb[c]:g} / {ra[c]:g})")
        for col, name in SHOWN:
            row[f"{name}_before"] = float(rb[col]) if col in before.columns else np.nan
            row[f"{name}_after"] = (float(ra[col]) if ra is not None and col in after.columns
                                    else np.nan)
        rows.append(row)
    return pd.DataFrame(rows).set_index("run")


def centre_stats(p):
    """Mean and sd of PC and M over the runs at the design centre (Ln, w, v all at their
    middle level), before and after, counting only runs present in both."""
    pts = p[["rear_offset_z", "rotation_speed", "forward_speed"]]
    mid = (pts == pts.median()).all(axis=1) & p["PC_kW_after"].notna()
    out = {"n": int(mid.sum())}
    for name in ("PC_kW", "M_pct"):
        for tag in ("before", "after"):
            v = p.loc[mid, f"{name}_{tag}"].dropna()
            out[f"{name}_{tag}_mean"] = float(v.mean()) if len(v) else np.nan
            out[f"{name}_{tag}_sd"] = float(v.std(ddof=1)) if len(v) > 1 else np.nan
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--csv", default=None)
    a = ap.parse_args(argv)
    try:
        p = paired(load(a.before), load(a.after))
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        print(p.drop(columns=["rear_offset_z", "rotation_speed", "forward_speed", "seed"])
              .to_string(float_format=lambda v: f"{v:.2f}"))
    gone = p.index[p["PC_kW_after"].isna()].tolist()
    if gone:
        print(f"\nnot in {a.after}: {', '.join(gone)}")
    c = centre_stats(p)
    print(f"\ncentre replicates in both ({c['n']}): PC {c['PC_kW_before_mean']:.2f} +- "
          f"{c['PC_kW_before_sd']:.2f} -> {c['PC_kW_after_mean']:.2f} +- {c['PC_kW_after_sd']:.2f} "
          f"kW (sd); M {c['M_pct_before_mean']:.2f} +- {c['M_pct_before_sd']:.2f} -> "
          f"{c['M_pct_after_mean']:.2f} +- {c['M_pct_after_sd']:.2f} %")
    if a.csv:
        if Path(a.csv).exists():
            print(f"error: {a.csv} exists (nothing is overwritten)", file=sys.stderr)
            return 2
        tables.atomic_write_text(Path(a.csv), p.to_csv(float_format="%.6g"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
