"""Single-shaft shallow tiller (seed 001's CK) vs the biaxial deep tiller (DT) in the same soil bin.

    /usr/bin/python3 scripts/study_ck_vs_dt.py [--profile smoke|standard|paper] [-j 2]
                                              [--study NAME] [--set NAME=VALUE ...]

Runs both machines on the same packings (seeds 1..n), then sets burial rate, tillage depth, depth
stability, flatness and power side by side as seed 001's Table 13 does in the field, with Fisher LSD
letters (alpha 0.05) over the seeds as repeats. CK: one shaft at the shallow depth the seed measured
for its 1GQQN tiller (114.8 mm, Table 13); DT: two shafts, rear at 210 mm, Ln -73.3 mm (the optimum).
Outputs in out/ck_vs_dt_<profile>/: table, runs/, responses.csv, comparison.csv, report.md.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from paddydem import batch, fieldstats, paperdata, paths, rsmstudy, tables  # noqa: E402

RPM = 2 * np.pi / 60
MACHINES = {
    # both machines are set by the depth of their deepest shaft (front_depth 0: the standard
    # profile's front_depth 0.13 would put CK's one shaft at 130 mm)
    "CK": {"n_shafts": 1, "depth": 0.115, "rear_offset_z": 0.0, "front_depth": 0.0},
    "DT": {"n_shafts": 2, "depth": 0.21, "rear_offset_z": -0.0733, "front_depth": 0.0},
}
COMMON = {"rotation_speed": 273.6 * RPM, "forward_speed": 0.6}
SEEDS = {"smoke": [1, 2], "standard": [1, 2, 3], "paper": [1, 2, 3]}
STRAW = {"smoke": {"straw_load_fraction": 0.2}}
INDICATORS = [("straw_burial_rate_pct", "straw burial rate [%]", "burial_mean_pct", True),
              ("tillage_depth_mm", "tillage depth, moved > 20 mm [mm]", "depth_mean_mm", True),
              ("depth_stability_pct", "depth stability, moved > 20 mm [%]", "depth_stability_pct", True),
              ("tillage_depth_loosened_mm", "tillage depth, bonds lost [mm]", "depth_mean_mm", True),
              ("depth_stability_loosened_pct", "depth stability, bonds lost [%]", "depth_stability_pct", True),
              ("flatness_mm", "surface flatness [mm]", "flatness", False),
              ("power_total_0.9m_kW", "power scaled to 0.9 m [kW]", None, False)]
# Table 13 prints its flatness (3.22 / 2.80) under "mm", but Eq. (4) defines K in cm and the
# abstract and §6 give "2.80 cm" (data/paper/README.md, Table 13 remark 3): the field column is
# shown in mm, x 10, beside ours
FIELD_SCALE = {"flatness": 10.0}


def compare(df, profile, overrides=None):
    """(comparison DataFrame, report lines) of collected CK / DT runs beside Table 13.

    ``df``: the study's responses (``description`` ``CK_s<seed>`` / ``DT_s<seed>``, result
    columns ``r.<indicator>``). Comparison columns: indicator, machine, mean, sd (ddof 1), n (runs
    with a value), letter (Fisher LSD at alpha 0.05 over the seeds as repeats; '' when a machine
    has fewer than 2 values). ``overrides``: the ``--set`` parameters, named in the report's title.
    """
    df = df.copy()
    df["machine"] = df["description"].str.split("_").str[0]
    field = paperdata.load_table("table13_field").set_index("treatment")
    sets = "".join(f", {k} = {v}" for k, v in (overrides or {}).items())
    out_rows, L = [], [f"# CK vs DT in the same soil bin (profile {profile}{sets}), beside seed 001 Table 13", "",
                       "Mean +- sd over packings (seeds); letters: Fisher LSD at alpha 0.05 over the seeds as repeats "
                       "(the seed's letters: field trial, n = 3 runs).", "",
                       "| indicator | CK (ours) | DT (ours) | CK (field) | DT (field) |", "|---|---|---|---|---|"]
    for col, label, field_col, high_is_a in INDICATORS:
        c = f"r.{col}"
        if c not in df:
            L.append(f"| {label} | n/a | n/a | | |")
            continue
        groups = {m: df.loc[df["machine"] == m, c].dropna().astype(float).to_numpy() for m in MACHINES}
        letters = {m: "" for m in MACHINES}
        if all(len(g) >= 2 for g in groups.values()):
            summary, _ = fieldstats.lsd_letters(groups, descending=high_is_a)
            letters = dict(zip(summary["treatment"], summary["letter"]))
        cells = []
        for m in MACHINES:
            g = groups[m]
            cells.append(f"{g.mean():.2f} +- {g.std(ddof=1) if len(g) > 1 else 0:.2f} {letters[m]}" if len(g) else "n/a")
            out_rows.append({"indicator": col, "machine": m, "mean": g.mean() if len(g) else np.nan,
                             "sd": g.std(ddof=1) if len(g) > 1 else np.nan, "n": len(g), "letter": letters[m]})
        fc = [(f"{field.loc[m, field_col] * FIELD_SCALE[field_col]:g}" if field_col in FIELD_SCALE
               else f"{field.loc[m, field_col]}") if field_col else "" for m in MACHINES]
        L.append(f"| {label} | {cells[0]} | {cells[1]} | {fc[0]} | {fc[1]} |")
    printed = " / ".join(f"{field.loc[m, 'flatness']:.2f}" for m in MACHINES)
    L += ["", f"Field flatness: Table 13 prints {printed} under \"mm\", but Eq. (4) defines K in cm "
          "and the abstract gives 2.80 cm; shown here in mm (x 10; data/paper/README.md)."]
    return pd.DataFrame(out_rows), L


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--profile", default="smoke", choices=("smoke", "standard", "paper"))
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--study", default=None, help="study name (default ck_vs_dt_<profile>)")
    ap.add_argument("--redo-stale", action="store_true", help="redo finished runs made with other "
                    "parameters (changed scene defaults); otherwise they stop the study")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                    help="a scene parameter fixed in every run of both machines, over the "
                    "profile's (e.g. --set pan_thickness=0.15 for a deeper bin); checked "
                    "against the scene's ranges")
    args = ap.parse_args(argv)
    reserved = {k: "set per machine or for both by this comparison" for m in MACHINES.values()
                for k in list(m) + list(COMMON)}
    reserved["seed"] = "the packings are the repeats (seeds 1..n)"
    try:
        overrides = rsmstudy.check_overrides("tillage", rsmstudy.parse_overrides(args.overrides),
                                             reserved)
        if args.jobs < 1:
            raise ValueError(f"-j {args.jobs}: must be >= 1")
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    study = args.study or f"ck_vs_dt_{args.profile}"
    out = paths.study_dir(study)
    rows = []
    for machine, setting in MACHINES.items():
        for s in SEEDS[args.profile]:
            row = {"description": f"{machine}_s{s}", "seed": s, "profile": args.profile}
            # straw: the profile's own load (standard: 0.1 of the seed's on x 0.2-1.1 m); the
            # smoke profile has none, so give it some to have a burial rate at all
            row.update(STRAW.get(args.profile, {}))
            row.update(COMMON)
            row.update(setting)
            row.update(overrides)
            rows.append(row)
    columns = list(rows[0])
    tables.write(out / "compare.table", columns, rows, comment="CK vs DT, same packings (seed = packing)")
    try:
        df = batch.run_study("tillage", out / "compare.table", study, jobs=args.jobs,
                             redo_stale=args.redo_stale)
    except batch.STUDY_ERRORS as exc:
        return batch.report_error(exc)
    out_rows, L = compare(df, args.profile, overrides)
    tables.atomic_write_text(out / "comparison.csv", out_rows.to_csv(index=False))
    tables.atomic_write_text(out / "report.md", "\n".join(L) + "\n")
    print(f"[ck_vs_dt] -> {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
