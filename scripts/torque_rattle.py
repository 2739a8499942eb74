"""Rattle index of every finished tillage run of a study, from its torque series.

    PYTHONPATH=lib /usr/bin/python3 scripts/torque_rattle.py out/STUDY [--csv FILE]

For each run folder in ``STUDY/runs/`` with ``torque.csv`` and ``record.json``: per shaft, the
mean drive torque over the run's steady window [N m] and ``tillage_metrics.torque_rattle``, the
RMS of the torque's second difference over its mean [-]; ``rattling`` when above
``tillage_metrics.RATTLE_LIMIT``. Runs made since 2026-12-17 e record the index themselves
(``torque_rattle_<shaft>``); this script reads it off the series of older runs, whose records
do not have it. Writes CSV (columns run, shaft, window_start_s, window_end_s,
mean_drive_torque_Nm, rattle_index, rattling) to ``--csv`` or stdout.
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

import pandas as pd   # noqa: E402

from paddydem import records, tables, tillage_metrics as tm   # noqa: E402


def rattle_table(study_dir):
    rows = []
    for run in sorted(Path(study_dir, "runs").iterdir()):
        rec = records.read_record(run)
        series = records.run_file(run, "torque.csv")
        if rec is None or series is None:
            continue
        d = pd.read_csv(series)
        res = rec.get("results", {})
        for col in d.columns:
            if not col.startswith("soil_torque_"):
                continue
            shaft = col[len("soil_torque_"):].rsplit("_", 1)[0]
            window = res.get(f"window_{shaft}_s")
            if not window:
                continue
            # the scene's own window mean (the record's torque_<shaft>_Nm)
            torque, _ = tm.mean_power(d["t_s"], d[col], 1.0, window)
            idx = tm.torque_rattle(d["t_s"], d[col], window)
            rows.append({"run": run.name, "shaft": shaft, "window_start_s": window[0],
                         "window_end_s": window[1], "mean_drive_torque_Nm": torque,
                         "rattle_index": idx, "rattling": bool(idx > tm.RATTLE_LIMIT)})
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study_dir")
    ap.add_argument("--csv", default=None, help="output file (refused if it exists)")
    a = ap.parse_args(argv)
    if not Path(a.study_dir, "runs").is_dir():
        print(f"error: {a.study_dir}: no runs/ folder (is it a study?)", file=sys.stderr)
        return 2
    df = rattle_table(a.study_dir)
    text = df.to_csv(index=False, float_format="%.6g")
    if a.csv:
        if Path(a.csv).exists():
            print(f"error: {a.csv} exists (nothing is overwritten)", file=sys.stderr)
            return 2
        tables.atomic_write_text(Path(a.csv), text)
    else:
        sys.stdout.write(text)
    n = int(df["rattling"].sum()) if len(df) else 0
    print(f"[rattle] {len(df)} shaft windows, {n} rattling (index > {tm.RATTLE_LIMIT})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
