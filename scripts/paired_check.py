"""Paired comparison of one response across the levels of one parameter, over seeds.

    /usr/bin/python3 scripts/paired_check.py data/calibration/lift_speed_standard_2026-12-18 \
        --factor p.lift_speed --reference 0.05 [--response r.angle_deg] [--pair p.seed]
        [--where p.surface_energy=0] [--relative]

Reads the ``responses.csv`` of one or more study folders (frozen or under ``out/``; or a CSV
named directly, e.g. a frozen calibration's ``verify_responses.csv``), keeps the
finished runs (``status`` ok), and prints per level of ``--factor``: the number of runs, the mean
and sd of ``--response``; then, per level against ``--reference``, the mean paired difference
over the ``--pair`` values (seeds) that both levels have, its 95 % CI (Student t) and the paired
t-test's p (``--relative``: the difference in % of the pair's reference run, level / reference
- 1, and the t-test on those ratios; for a response such as a torque whose scatter grows with
it). The lift-speed and surface-energy checks of docs/calibration.md are read with it
(one pairing column: a check paired by seed and stress, as the shear rate's, is not). A run
duplicated across folders (same factor level and seed, e.g. a check that repeats a study's
runs) counts once.
"""
import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

from paddydem import fieldstats   # noqa: E402


def load(folders, factor, response, pair, where=()):
    """The finished runs of ``folders`` as one DataFrame (factor, pair, response), one row per
    (factor level, pair value): duplicates across folders are dropped (they must agree).
    ``where``: (column, value) pairs a run must have (e.g. the lift speed, when a folder holds
    several)."""
    frames = []
    for f in folders:
        path = Path(f) if str(f).endswith(".csv") else Path(f) / "responses.csv"
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such file (a study folder with responses.csv, "
                                    f"or a responses CSV such as a frozen study's verify_responses.csv)")
        df = pd.read_csv(path)
        for col in (factor, response, pair) + tuple(c for c, _ in where):
            if col not in df:
                raise KeyError(f"{path}: no column {col!r}")
        if "status" in df:
            df = df[df["status"] == "ok"]
        for col, value in where:
            df = df[np.isclose(df[col].astype(float), value)]
        frames.append(df[[factor, pair, response]])
    d = pd.concat(frames, ignore_index=True)
    spread = d.groupby([factor, pair])[response].agg(lambda x: x.max() - x.min())
    if (spread > 1e-9 * d[response].abs().max()).any():
        bad = spread[spread > 0].index[0]
        raise ValueError(f"{factor} {bad[0]!r}, {pair} {bad[1]!r}: runs in several folders "
                         f"disagree on {response}")
    return d.drop_duplicates([factor, pair]).reset_index(drop=True)


def levels(d, factor, response):
    """Per level: n, mean, sd of the response."""
    return d.groupby(factor)[response].agg(n="count", mean="mean", sd="std").reset_index()


def paired(d, factor, response, pair, reference, relative=False):
    """Per level other than ``reference``: n pairs, mean difference (level - reference; with
    ``relative`` in % of the reference run of the pair), its 95 % CI half width, the sd of one
    pair's difference and the t-test's p (paired; with ``relative`` one-sample on the ratios).

    >>> d = pd.DataFrame({"v": [1, 1, 1, 2, 2, 2], "seed": [1, 2, 3, 1, 2, 3],
    ...                   "y": [10.0, 12.0, 11.0, 12.0, 13.0, 13.5]})
    >>> paired(d, "v", "y", "seed", 1).round(3).to_dict("records")
    [{'v': 2, 'n': 3, 'diff': 1.833, 'ci95': 1.897, 'sd': 0.764, 'p': 0.053}]
    >>> paired(d, "v", "y", "seed", 1, relative=True).round(2).to_dict("records")
    [{'v': 2, 'n': 3, 'diff_pct': 17.02, 'ci95': 18.99, 'sd': 7.65, 'p': 0.06}]
    """
    wide = d.pivot_table(index=pair, columns=factor, values=response)
    if reference not in wide:
        raise KeyError(f"reference level {reference!r} not among {list(wide.columns)}")
    rows = []
    for lev in wide.columns:
        if lev == reference:
            continue
        s = fieldstats.paired_shift(wide[lev], wide[reference], relative=relative)
        rows.append({factor: lev, "n": s["n"], "diff_pct" if relative else "diff": s["mean"],
                     "ci95": s["ci95"], "sd": s["sd"], "p": s["p"]})
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+")
    ap.add_argument("--factor", required=True, help="column whose levels are compared, e.g. p.lift_speed")
    ap.add_argument("--reference", type=float, required=True, help="the level the others are paired with")
    ap.add_argument("--response", default="r.angle_deg")
    ap.add_argument("--pair", default="p.seed")
    ap.add_argument("--where", action="append", default=[], metavar="COLUMN=VALUE",
                    help="keep only runs with this (numeric) value, e.g. p.lift_speed=0.05")
    ap.add_argument("--relative", action="store_true",
                    help="differences in %% of the reference run of each pair")
    args = ap.parse_args(argv)
    try:
        where = []
        for w in args.where:
            col, sep, val = w.partition("=")
            if not sep:
                raise ValueError(f"--where {w!r}: expected COLUMN=VALUE")
            where.append((col, float(val)))
        d = load(args.folders, args.factor, args.response, args.pair, tuple(where))
        lv = levels(d, args.factor, args.response)
        pr = paired(d, args.factor, args.response, args.pair, args.reference, args.relative)
    except (OSError, KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"## {args.response} by {args.factor} ({', '.join(args.folders)})")
    print(lv.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"\npaired by {args.pair} against {args.factor} = {args.reference:g}:")
    print(pr.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
