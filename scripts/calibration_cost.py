"""What a frozen calibration study cost, stage by stage: runs, core seconds and particle-steps.

    /usr/bin/python3 scripts/calibration_cost.py data/calibration/NAME [NAME2 ...]

Reads the ``*_responses.csv`` of a folder written by ``scripts/freeze_calibration.py`` (column
``stage`` = the sub-study) and prints, per stage group (PB, shear, steepest ascent, Box-Behnken,
verification), the runs, the core seconds (``wall_time_s``: each run's whole job, packing
generation included) and the particle-steps (``r.n_particles`` x ``r.steps``: the scene's own
work, which does not depend on the machine's speed; a packing's generation is not in it). Core
seconds / 2 is the least wall time on 2 cores. Several folders print one block each, so two
studies can be compared on the machine-independent column when their days' speeds differ.
"""
import argparse
import sys
from pathlib import Path

import pandas as pd

#: stage group -> the first characters of its sub-studies' stage names (column ``stage``)
GROUPS = (("PB", ("pb",)), ("shear", ("shear",)), ("steepest ascent", ("sa",)),
          ("Box-Behnken", ("bbd",)), ("verification", ("verify",)))


def stage_costs(folder):
    """DataFrame (group, runs, core_s, particle_steps) of the frozen study in ``folder``, with a
    last row 'all'."""
    folder = Path(folder)
    files = sorted(folder.glob("*_responses.csv"))
    if not files:
        raise FileNotFoundError(f"{folder}: no *_responses.csv (a scripts/freeze_calibration.py "
                                f"folder is expected)")
    runs = pd.concat([pd.read_csv(f) for f in files], ignore_index=True)
    for col in ("stage", "wall_time_s", "r.n_particles", "r.steps"):
        if col not in runs:
            raise KeyError(f"{folder}: column {col!r} missing from its responses")
    rows = []
    for name, prefixes in GROUPS:
        sel = runs[runs["stage"].astype(str).str.startswith(prefixes)]
        rows.append({"group": name, "runs": len(sel), "core_s": sel["wall_time_s"].sum(),
                     "particle_steps": (sel["r.n_particles"] * sel["r.steps"]).sum()})
    out = pd.DataFrame(rows)
    total = {"group": "all", "runs": len(runs), "core_s": runs["wall_time_s"].sum(),
             "particle_steps": (runs["r.n_particles"] * runs["r.steps"]).sum()}
    if out["runs"].sum() != len(runs):
        raise ValueError(f"{folder}: {len(runs) - out['runs'].sum()} runs of unknown stages")
    return pd.concat([out, pd.DataFrame([total])], ignore_index=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+")
    args = ap.parse_args(argv)
    for folder in args.folders:
        try:
            df = stage_costs(folder)
        except (OSError, KeyError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        total = df.iloc[-1]
        df["share_core_pct"] = 100 * df["core_s"] / total["core_s"]
        df["Mparticle_steps"] = df.pop("particle_steps") / 1e6
        print(f"## {folder}")
        print(df.to_string(index=False, float_format=lambda v: f"{v:.1f}"))
        print(f"least wall time on 2 cores: {total['core_s'] / 120:.1f} min\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
