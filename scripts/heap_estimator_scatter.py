"""Seed-to-seed scatter of the heap angle under each way of fitting it, from finished repose runs.

Usage: /usr/bin/python3 scripts/heap_estimator_scatter.py STUDY_DIR [STUDY_DIR ...] [--csv F]

Every finished repose run under ``STUDY_DIR/runs/`` that kept its particles (``heap.csv``) is
refitted by :func:`paddydem.heap.fit_angle` with each estimator below. Runs that differ only in
their packing ``seed`` form a setting; the pooled within-setting standard deviation
(:func:`paddydem.heap.pooled_within_sd`) is the estimator's seed-to-seed scatter, the quantity
that sets how many heaps a verification needs. Printed columns: ``estimator``; ``sd_deg``
[deg] the pooled within-setting sd; ``df`` its degrees of freedom; ``mean_deg`` [deg] the mean
angle over the runs used (estimators differ in level: compare a target only with the estimator
it was calibrated with); ``n_heaps``, ``n_settings`` (settings with >= 2 seeds).
Plain Python (no YADE).
"""
import argparse
import csv
import json
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "lib"))
from paddydem import heap  # noqa: E402

#: name -> (sectors, pooling); fit_angle returns both poolings of one fit (the scene's defaults
#: are "flank", 8 sectors, pooling "mean")
ESTIMATORS = {
    "mean_8": (8, "mean"),
    "common_8": (8, "common"),
    "mean_16": (16, "mean"),
    "common_16": (16, "common"),
}


def load_heaps(study_dirs):
    """[(setting key, heap spheres)] of the finished repose runs that kept heap.csv. A run of
    the same setting and seed found again (studies that share stages, or a copy) is counted
    once: one thread is deterministic, and a repeat would add a difference of zero."""
    out, seen = [], set()
    for d in study_dirs:
        runs = Path(d) / "runs"
        if not runs.is_dir():
            raise SystemExit(f"heap_estimator_scatter: {d}: no runs/ folder (a study's output)")
        for rec_path in sorted(runs.glob("*/record.json")):
            rec = json.loads(rec_path.read_text())
            hc = rec_path.parent / "heap.csv"
            if rec.get("scene") != "repose" or rec.get("status") != "ok" or not hc.exists():
                continue
            params = rec.get("params") or {}
            key = json.dumps({k: v for k, v in sorted(params.items())
                              if k not in ("seed", "threads")}, sort_keys=True)
            if (key, params.get("seed")) in seen:
                continue
            seen.add((key, params.get("seed")))
            with open(hc) as fh:
                spheres = [(float(r["x_m"]), float(r["y_m"]), float(r["z_m"]), float(r["r_m"]))
                           for r in csv.DictReader(fh)]
            out.append((key, spheres))
    return out


def scatter_table(heaps, estimators=ESTIMATORS):
    """One row per estimator (see the module docstring for the columns)."""
    # one fit per heap and sector count: it carries both poolings' angles
    fits = {n: [heap.fit_angle(spheres, n_azimuth=n) for _, spheres in heaps]
            for n in sorted({n for n, _ in estimators.values()})}
    rows = []
    for name, (n_azimuth, pooling) in estimators.items():
        groups = defaultdict(list)
        for (key, _), fit in zip(heaps, fits[n_azimuth]):
            groups[key].append(fit[f"angle_{pooling}_deg"])
        multi = [g for g in groups.values() if len(g) >= 2]
        sd, df = heap.pooled_within_sd(multi)
        used = [a for g in multi for a in g]
        rows.append({"estimator": name, "sd_deg": sd, "df": df,
                     "mean_deg": sum(used) / len(used), "n_heaps": len(used),
                     "n_settings": len(multi)})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study_dirs", nargs="+")
    ap.add_argument("--csv", help="also write the table here")
    args = ap.parse_args(argv)
    heaps = load_heaps(args.study_dirs)
    if not heaps:
        raise SystemExit("heap_estimator_scatter: no finished repose run with heap.csv in "
                         + ", ".join(args.study_dirs))
    try:
        rows = scatter_table(heaps)
    except ValueError as e:
        raise SystemExit(f"heap_estimator_scatter: {e} (each setting needs >= 2 seeds)")
    print(f"{'estimator':12s} {'sd_deg':>7s} {'df':>4s} {'mean_deg':>8s} {'n_heaps':>7s} {'n_settings':>10s}")
    for r in rows:
        print(f"{r['estimator']:12s} {r['sd_deg']:7.3f} {r['df']:4d} {r['mean_deg']:8.2f} "
              f"{r['n_heaps']:7d} {r['n_settings']:10d}")
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
