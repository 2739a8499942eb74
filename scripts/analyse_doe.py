"""Response-surface analysis and desirability optimisation of any table of runs (Design-Expert's
Analysis and Numerical Optimization, on a CSV from EDEM, a soil bin, a field trial or PaddyDEM).

    /usr/bin/python3 scripts/analyse_doe.py RUNS.csv --factor NAME[:LOW:HIGH[:UNIT]] ...
        --response COLUMN[:GOAL[:IMPORTANCE[:LOW:HIGH[:TARGET]]]] ...
        [--model linear|2fi|quadratic|cubic|suggested] [--terms [COLUMN=]A,B,AB,A2] [--no-reduce]
        [--alpha-out 0.1] [--block COLUMN] [--coded] [--transform COLUMN=ln] [--out DIR]

Example, seed 001's Tables 6 and 8 with Table 10's goals (the runs in natural units):

    scripts/analyse_doe.py runs.csv --factor Ln_mm:0:-80:mm --factor w_rpm:240:300:r/min
        --factor v_ms:0.6:1.2:m/s --response PC_kW:minimize:3:10.5:22.6
        --response M_pct:maximize:5:89.72:95.96

Writes report.md, summary.json, per response the ANOVA, coefficients, natural equation,
residuals and a Pareto chart, the response surfaces and optimum.csv into DIR (default
out/doe_<CSV name>); DIR must not exist (nothing is overwritten) and appears whole or not at all.
Bad input: one line on stderr naming the file, row or column, exit code 2, nothing written.
See lib/paddydem/doe_analysis.py.
"""
import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))

from paddydem import doe_analysis, paths  # noqa: E402


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", help="CSV: one row per run, factor and response columns")
    ap.add_argument("--factor", action="append", default=[], metavar="NAME[:LOW:HIGH[:UNIT]]",
                    help="a factor column in natural units, coded -1 at LOW and +1 at HIGH "
                         "(default: the column's min and max); NAME:cat[:LEVEL1:LEVEL2] a "
                         "two-level categorical one (labels); repeat, in symbol order A, B, ...")
    ap.add_argument("--response", action="append", default=[],
                    metavar="COLUMN[:GOAL[:IMPORTANCE[:LOW:HIGH[:TARGET]]]]",
                    help="a response column; GOAL minimize|maximize|target|in_range|none "
                         "(in_range: a constraint, LOW:HIGH needed), IMPORTANCE 1-5, LOW:HIGH "
                         "desirability limits (default the observed range)")
    ap.add_argument("--model", default="quadratic",
                    choices=sorted(doe_analysis.MODELS) + [doe_analysis.SUGGESTED],
                    help="starting model family (default quadratic); suggested: the order each "
                         "response's fit summary suggests (Design-Expert's default)")
    ap.add_argument("--terms", action="append", default=[], metavar="[COLUMN=]T1,T2,...",
                    help="starting model terms, for every response or one COLUMN")
    ap.add_argument("--no-reduce", action="store_true",
                    help="keep the starting model (no backward elimination)")
    ap.add_argument("--alpha-out", type=float, default=0.1,
                    help="backward elimination removes terms with p above this (default 0.1)")
    ap.add_argument("--transform", action="append", default=[], metavar="COLUMN=KIND[:lambda=L][:k=K]",
                    help="fit a response transformed: KIND sqrt|ln|log10|inverse|inverse_sqrt|"
                         "power (lambda=L), of the response + k; optimised in its own units "
                         "(the report's Box-Cox line says which transform the data suggest)")
    ap.add_argument("--block", default=None, help="a column naming each run's block")
    ap.add_argument("--coded", action="store_true",
                    help="the factor columns hold coded values (LOW:HIGH give natural units)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the optimiser's random starts")
    ap.add_argument("--out", default=None, help="output folder (must not exist)")
    args = ap.parse_args(argv)
    try:
        if not 0 < args.alpha_out < 1:
            raise ValueError(f"--alpha-out {args.alpha_out}: must lie in (0, 1)")
        out = paths.new_out_dir(args.out, paths.OUT / f"doe_{Path(args.runs).stem}")
        # the specs are parsed against the table's columns (a header may hold colons)
        data, facs, resps, info = doe_analysis.load_runs(args.runs, args.factor, args.response,
                                                         coded=args.coded, block=args.block)
        names = [r.name for r in resps]
        terms, common = {}, None
        for spec in args.terms:
            column, t = doe_analysis.parse_terms(spec)
            if column is None:
                if common is not None:
                    raise ValueError(f"--terms {spec!r}: a model for every response is given twice")
                common = t
            elif column not in names:
                raise ValueError(f"--terms {spec!r}: {column!r} is not a --response")
            elif column in terms:
                raise ValueError(f"--terms {spec!r}: {column!r} has its terms twice")
            else:
                terms[column] = t
        if common is not None:
            terms = {n: terms.get(n, common) for n in names}
        summary, fits = doe_analysis.analyse(
            data, facs, resps, model=args.model, terms=terms or None, reduce=not args.no_reduce,
            alpha_out=args.alpha_out, block=args.block, seed=args.seed,
            transforms=args.transform, categorical=info["categorical"])
    except (ValueError, KeyError) as exc:
        msg = str(exc.args[0] if isinstance(exc, KeyError) else exc)
        if not msg.startswith(str(args.runs)) and not msg.startswith("--"):
            msg = f"{args.runs}: {msg}"          # the model's checks name the response only
        print(f"error: {msg}", file=sys.stderr)
        return 2
    for note in info["notes"]:
        print(f"warning: {note}", file=sys.stderr)
    summary["input"] = info
    summary["provenance"] = doe_analysis.provenance(["scripts/analyse_doe.py", *argv])
    dest = doe_analysis.write_outputs(out, summary, fits, facs)
    for name, r in summary["responses"].items():
        st = r["reduced"]["stats"]
        p = next((a["p"] for a in r["reduced"]["anova"] if a["source"] == "Model"), None)
        print(f"{name}: {r['reduced']['equation_coded']}   (model p "
              f"{'n/a' if p is None else format(p, '.4g')}, R2 {st['R2']:.4f}, adj R2 "
              f"{st['adj_R2']:.4f})")
    for note in summary.get("model_notes", []):
        print(f"warning: {note}", file=sys.stderr)
    if "optimum" in summary:
        o = summary["optimum"]
        print("optimum: " + ", ".join(f"{k} {v if isinstance(v, str) else format(v, '.6g')}"
                                      for k, v in o["natural"].items()) + "; "
              + ", ".join(f"{k} {v:.6g}" for k, v in o["predictions"].items())
              + f"; D {o['D']:.4f}")
        for note in o.get("notes", []):
            print(f"warning: {note}", file=sys.stderr)
    print(f"-> {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
