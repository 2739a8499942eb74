"""The shear strength's factor per packing seed, from a study's run records (no YADE).

Usage: /usr/bin/python3 scripts/shear_packing_factors.py STUDY_DIR_OR_CSV [...] [--out FILE.md]

Each argument: a frozen study folder (its ``shear_responses.csv``), a batch folder (its
``responses.csv``) or a CSV of shear run records. All runs together are fitted by
``paddydem.packing_factors.fit_packing_factors`` (log strength: intercept and knob slopes per
stress, one factor per seed); prints a markdown table (seed, runs, solid fraction, factor against
the seeds' geometric mean, its SE) and the summary (between-packing sd, the scatter left within a
packing with and without the factors, the factors against the packings' solid fraction). With
``--out`` it writes the same text there (refuses to overwrite).
"""
import argparse
import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "lib"))
from paddydem.packing_factors import fit_packing_factors  # noqa: E402


def read_runs(arg):
    p = Path(arg)
    for f in (p / "shear_responses.csv", p / "responses.csv", p):
        if f.is_file():
            return pd.read_csv(f)
    raise SystemExit(f"shear_packing_factors: {arg}: no shear_responses.csv, responses.csv or CSV file")


def report(r, sources):
    lines = [f"Shear runs of {', '.join(sources)}: {r['n']} runs, knobs {r['knobs']}, "
             f"{r['dof']} degrees of freedom left.", "",
             "| seed | runs | solid fraction [-] | factor [%] | SE [%] |", "|---|---|---|---|---|"]
    for s in r["seeds"]:
        lines.append(f"| {s['seed']} | {s['runs']} | {s['solid_fraction']:.4f} | "
                     f"{100 * s['factor']:+.1f} | {100 * s['factor_se']:.1f} |")
    lines += ["", f"- between packings: sd {100 * r['between_sd']:.1f} % (of the log)",
              f"- within one packing: sd {100 * r['residual_sd']:.1f} % "
              f"({100 * r['residual_sd_without']:.1f} % without the factors)",
              f"- the factors on the solid fraction: {r['solid_fraction_slope'] / 1000:+.3f} per "
              f"0.001 (R2 {r['solid_fraction_r2']:.2f})"]
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sources", nargs="+")
    ap.add_argument("--out", help="also write the report here (markdown; never overwritten)")
    a = ap.parse_args(argv)
    df = pd.concat([read_runs(s) for s in a.sources], ignore_index=True)
    need = ["p.seed", "p.normal_stress", "r.tau_strength_Pa"]
    missing = [c for c in need if c not in df]
    if missing:
        raise SystemExit(f"shear_packing_factors: {a.sources}: no column {missing[0]} "
                         "(not shear run records)")
    try:
        text = report(fit_packing_factors(df), a.sources)
    except ValueError as exc:
        raise SystemExit(f"shear_packing_factors: {exc}")
    if a.out:
        out = Path(a.out)
        if out.exists():
            raise SystemExit(f"shear_packing_factors: {out} exists; not overwritten")
        out.write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
