#!/usr/bin/python3
"""Where a simulated study and a reference one differ, design point by design point.

    /usr/bin/python3 scripts/locate_mismatch.py SIM REF --factors A B C --response COL
        [--ref-response COL] [--scale log|diff] [--model linear|2fi] [--alpha A]
        [--decimals N] [--csv FILE]

SIM, REF: a CSV file (one row per run: the factor columns and the response), or a study folder
(out/<study>, or a frozen one under data/) whose ``responses.csv`` is joined with its
``design_coded.csv`` on ``description``, so that its coded factors A, B, C ... can be paired with
a paper's coded table (e.g. data/paper/table06_power.csv). Both must code the factors the same
way. Replicates at a point are averaged; the simulation's replicates give the DEM scatter the
residual is set against. ``--scale log`` (default) reads the ratio sim / reference (power, force);
``diff`` the difference (a rate in %). ``--model 2fi`` adds the two-factor interactions. Prints
the paired points, the discrepancy's coefficients and what they say
(:mod:`paddydem.mismatch`), then the runs regressed on the reference, sim = offset + gain x ref
(:func:`paddydem.mismatch.gain_offset`: a gain other than 1 is a response that changes more or
less than the reference's between the design points, on average over the design); ``--csv`` writes every paired run beside its point's reference
(refused if the file exists). Factors are coded on the paired runs' mid-range and half-range, so
natural units work too; a run table's ``status`` other than 'ok' leaves the run out.

Example (our standard tillage study against the seed's Table 6)::

    PYTHONPATH=lib /usr/bin/python3 scripts/locate_mismatch.py data/tillage/wedge_study_2026-12-21 \\
        data/paper/table06_power.csv --factors A B C --response r.power_total_0.9m_kW \\
        --ref-response PC_kW
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

from paddydem import mismatch, tables   # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sim", help="simulated runs: CSV file or study folder")
    ap.add_argument("ref", help="reference runs: CSV file or study folder")
    ap.add_argument("--factors", nargs="+", required=True, help="factor columns, coded alike in both")
    ap.add_argument("--response", required=True, help="response column of SIM")
    ap.add_argument("--ref-response", default=None, help="response column of REF (default --response)")
    ap.add_argument("--scale", choices=mismatch.SCALES, default="log")
    ap.add_argument("--model", choices=mismatch.MODELS, default="linear")
    ap.add_argument("--alpha", type=float, default=0.05, help="significance level (and the "
                    "1 - alpha intervals)")
    ap.add_argument("--decimals", type=int, default=6, help="factor values that agree to this "
                    "many decimals are one design point (default 6; e.g. 3 pairs a paper's "
                    "1.414 with 1.41421)")
    ap.add_argument("--csv", default=None, help="write every paired run here (refused if it exists)")
    a = ap.parse_args(argv)
    ref_response = a.ref_response or a.response
    try:
        if not 0 < a.alpha < 1:
            raise ValueError(f"--alpha {a.alpha}: must be in (0, 1)")
        if a.csv and Path(a.csv).exists():
            raise ValueError(f"--csv {a.csv}: exists (nothing is overwritten)")
        if a.csv and not Path(a.csv).resolve().parent.is_dir():
            raise ValueError(f"--csv {a.csv}: no folder {Path(a.csv).parent}")
        if not 0 <= a.decimals <= 12:
            raise ValueError(f"--decimals {a.decimals}: must be in 0 .. 12")
        sim = mismatch.read_runs(a.sim, a.factors, a.response, positive=a.scale == "log")
        ref = mismatch.read_runs(a.ref, a.factors, ref_response, positive=a.scale == "log")
        for col, points in mismatch.hidden_factors(sim, ref, a.factors, a.decimals).items():
            print(f"warning: {a.ref}: column '{col}' varies among the rows of {points} design "
                  f"point(s) of --factors {' '.join(a.factors)}, which are averaged as "
                  f"replicates: a factor left out? (give --factors ... {col})", file=sys.stderr)
        pairs = mismatch.paired(sim, ref, a.factors, a.response, ref_response, a.decimals)
        if pairs.attrs["unpaired_sim_runs"]:
            print(f"note: {a.sim}: {pairs.attrs['unpaired_sim_runs']} run(s) at design points "
                  f"{a.ref} lacks, left out (see --decimals)", file=sys.stderr)
        if pairs.attrs["unpaired_ref_points"]:
            print(f"note: {a.ref}: {pairs.attrs['unpaired_ref_points']} design point(s) no "
                  f"run of {a.sim} has", file=sys.stderr)
        out = mismatch.locate(pairs, a.factors, a.scale, a.model, a.alpha)
        try:
            line = mismatch.gain_offset(pairs, a.factors, a.alpha)
        except ValueError as exc:
            line = exc
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"# {a.response} of {a.sim} against {ref_response} of {a.ref}\n")
    print(f"{out['n']} simulated runs at {out['n_points']} design points in both; discrepancy {'ln(sim / ref)' if a.scale == 'log' else 'sim - ref'}"
          f" on the {a.model} terms of {', '.join(a.factors)}: R2 {out['R2']:.3f}, "
          f"{out['df_resid']} residual df\n")
    print("\n".join(mismatch.markdown(out, pairs, a.factors, a.response)))
    print(f"## Gain and offset: {a.response} against the reference\n")
    if isinstance(line, ValueError):
        print(f"Not fitted: {line}.\n")
    else:
        print("\n".join(mismatch.gain_markdown(line)))
    if a.csv:
        tables.atomic_write_text(Path(a.csv), pairs.to_csv(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
