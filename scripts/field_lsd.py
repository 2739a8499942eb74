"""Field-trial comparison of treatments as seed 001 Table 13 reports it: one-way ANOVA and Fisher's
LSD letters per indicator, from a CSV of plots (one row per replicate) or of published summaries.

    /usr/bin/python3 scripts/field_lsd.py TRIAL.csv --group treatment
        --response burial_pct --response flatness_mm:ascending [--alpha 0.05] [--protected]
    /usr/bin/python3 scripts/field_lsd.py TABLE.csv --group treatment
        --summary burial_mean_pct:burial_sd_pct --n 3
    /usr/bin/python3 scripts/field_lsd.py TABLE.csv --group treatment
        --summary burial_mean_pct:burial_sd_pct --n n_plots

``--response COLUMN[:ascending]``: raw values per replicate; letters from the largest mean ('a'),
or with ``:ascending`` from the smallest (an indicator where less is better, such as Table 13's
flatness). ``--summary MEAN:SD[:ascending]``: a row per treatment with mean and sample sd, and
``--n`` replicates each: a whole number for every treatment, or a column of the table that
gives each treatment its own (a trial with a lost plot). Table 13: whether its +- is an sd and
its n the 3 runs is not said; the letters depend on both (``fieldstats.lsd_from_summary``). Empty cells are left out of that
indicator. Writes ``report.md`` (mean +- sd and letter per treatment and indicator, with the
ANOVA's F and p and the LSD), ``lsd_<indicator>.csv`` (treatment, mean, sd, n, letter),
``pairs_<indicator>.csv`` (i, j, diff, lsd, se, significant, p) and ``summary.json`` (with the
input's sha256 and the command) into ``--out`` (default out/lsd_<CSV name>; never over an existing
folder). Bad input: one line naming the file, row or column, exit 2, nothing written.
"""
import argparse
import hashlib
import os
import re
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))

import numpy as np   # noqa: E402
import pandas as pd  # noqa: E402

from paddydem import csvinput, fieldstats, paths, records  # noqa: E402


def _spec(text, option, parts, columns=()):
    """([column, ...], ascending) of ``COLUMN[:ascending]`` (``parts`` 1) or
    ``MEAN:SD[:ascending]`` (2). A column of the table may hold colons ('K: flat (mm)', as
    design programs export): every way to cut ``text`` into ``parts`` names is tried, and one
    where each is a column wins; otherwise the plain cut at each colon."""
    bits = text.split(":")
    ascending = len(bits) > parts and bits[-1].strip().lower() == "ascending"
    if ascending:
        bits = bits[:-1]
    cols = set(columns)
    if parts == 1 and ":".join(bits).strip() in cols:
        return [":".join(bits).strip()], ascending
    if parts == 2:
        for k in range(1, len(bits)):
            names = [":".join(bits[:k]).strip(), ":".join(bits[k:]).strip()]
            if all(n in cols for n in names):
                return names, ascending
    if len(bits) != parts or not all(b.strip() for b in bits):
        raise ValueError(f"{option} {text!r}: expected "
                         + ("COLUMN[:ascending]" if parts == 1 else "MEAN:SD[:ascending]")
                         + " naming columns of the table")
    return [b.strip() for b in bits], ascending


def _replicates(df, n, keep, path):
    """Replicates behind each kept summary row, as a Series over the rows: ``n`` a whole number
    >= 2 for all, or the name of a column holding each row's (checked where ``keep``: a whole
    number >= 1; 1 is a single plot, whose mean has no sd)."""
    if isinstance(n, int):
        return pd.Series(n, index=df.index)
    if n not in df.columns:
        raise ValueError(f"--n {n!r}: neither a whole number nor a column of {path}")
    v = csvinput.numbers(df, n, path, allow_empty=True)
    bad = keep & ~(v.notna() & (v >= 1) & (v == v.round()))
    if bad.any():
        line = int(bad.index[np.flatnonzero(bad.to_numpy())[0]])
        raise ValueError(f"{path}:{line}: column '{n}' = {df[n][line]!r}: replicates behind a "
                         "mean must be a whole number >= 1")
    return v


def analyse(df, path, group, responses, summaries, n, alpha, protected):
    """{indicator: (summary, pairs, ascending)} for every --response and --summary (the ANOVA
    in ``summary.attrs``: F, df_treat, df_error, mse, p_anova)."""
    if group not in df.columns:
        raise ValueError(f"{path}: no group column '{group}' (columns: {', '.join(map(str, df.columns))})")
    treatment = csvinput.labels(df, group, path)
    names = list(pd.unique(treatment))
    if len(names) < 2:
        raise ValueError(f"{path}: column '{group}' names {len(names)} treatment(s); at least 2 "
                         "are needed to compare")
    out = {}
    for spec in responses:
        (col,), asc = _spec(spec, "--response", 1, df.columns)
        if col in out:
            raise ValueError(f"--response {spec!r}: column '{col}' given twice")
        v = csvinput.numbers(df, col, path, allow_empty=True)
        groups = {}
        for g in names:
            vals = v[treatment == g].dropna().to_numpy()
            if vals.size == 0:
                raise ValueError(f"{path}: treatment '{g}' has no value in column '{col}'")
            groups[g] = vals
        if sum(a.size for a in groups.values()) - len(groups) < 1:
            raise ValueError(f"{path}: column '{col}': one value per treatment leaves no error "
                             "degree of freedom (give the replicates, or --summary with --n)")
        s, p = fieldstats.lsd_letters(groups, alpha=alpha, descending=not asc, protected=protected)
        out[col] = (s, p, asc)
    for spec in summaries:
        (mcol, scol), asc = _spec(spec, "--summary", 2, df.columns)
        if mcol in out:
            raise ValueError(f"--summary {spec!r}: column '{mcol}' given twice")
        if n is None:
            raise ValueError(f"--summary {spec!r}: needs --n (replicates behind each mean)")
        if treatment.duplicated().any():
            raise ValueError(f"{path}: --summary needs one row per treatment in '{group}'")
        m = csvinput.numbers(df, mcol, path, allow_empty=True)
        sd = csvinput.numbers(df, scol, path, allow_empty=True)
        # a row without a mean is a treatment not measured for this indicator: left out, and
        # said in the report; a mean of several replicates needs its sd; a single plot (n 1)
        # has none and adds nothing to the error sum of squares
        keep = m.notna()
        ns = _replicates(df, n, keep, path)
        for bad, text in ((keep & sd.isna() & (ns >= 2), "is empty: a mean of several replicates "
                           "needs its sd (a single plot: n 1)"),
                          (keep & sd.notna() & (sd < 0), "is a standard deviation: must be >= 0"),
                          (keep & (ns == 1) & sd.notna() & (sd != 0), "is not 0: a single plot "
                           "(n 1) has no sd")):
            if bad.any():
                line = int(bad.index[np.flatnonzero(bad.to_numpy())[0]])
                raise ValueError(f"{path}:{line}: column '{scol}' {text}")
        tr = treatment[keep].tolist()
        if len(tr) < 2:
            raise ValueError(f"{path}: columns '{mcol}' / '{scol}': fewer than 2 treatments with values")
        if int(ns[keep].sum()) - len(tr) < 1:
            raise ValueError(f"{path}: columns '{mcol}' / '{scol}': single plots only (n 1 each) "
                             "leave no error degree of freedom")
        s, p = fieldstats.lsd_from_summary(m[keep].tolist(), sd[keep].fillna(0.0).tolist(),
                                           [int(x) for x in ns[keep]], alpha=alpha, names=tr,
                                           descending=not asc, protected=protected)
        s.loc[s["n"] == 1, "sd"] = np.nan
        s.attrs["left_out"] = treatment[~keep].tolist()
        out[mcol] = (s, p, asc)
    if not out:
        raise ValueError("nothing to compare: give --response COLUMN or --summary MEAN:SD")
    return out


def report(results, alpha, protected, source):
    L = ["# Treatments compared (one-way ANOVA, Fisher's LSD)", "",
         f"Input: {source}. alpha {alpha}; {'protected' if protected else 'unprotected (as SPSS)'} "
         "LSD; 'a' = the best mean (the largest, or the smallest where marked ascending); "
         "treatments sharing a letter do not differ.", ""]
    for name, (s, p, asc) in results.items():
        a = s.attrs
        lsd = sorted(set(np.round(p["lsd"], 6)))
        L += [f"## {name}{' (smaller is better)' if asc else ''}", "",
              f"F({a['df_treat']}, {a['df_error']}) = {a['F']:.4g}, p = {a['p_anova']:.4g}; "
              f"MSE {a['mse']:.4g}; LSD {', '.join(f'{x:.4g}' for x in lsd)}", "",
              "| treatment | mean +- sd | n | letter |", "|---|---:|---:|:---:|"]
        for _, r in s.iterrows():
            sd = "" if pd.isna(r["sd"]) else f" +- {r['sd']:.4g}"
            L.append(f"| {r['treatment']} | {r['mean']:.4g}{sd} | {int(r['n'])} | {r['letter']} |")
        if a.get("left_out"):
            L += ["", f"Left out (no mean in the table): {', '.join(a['left_out'])}."]
        L.append("")
    return "\n".join(L)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("table", help="CSV: a treatment column and indicator columns")
    ap.add_argument("--group", required=True, help="the treatment column")
    ap.add_argument("--response", action="append", default=[], metavar="COLUMN[:ascending]")
    ap.add_argument("--summary", action="append", default=[], metavar="MEAN:SD[:ascending]")
    ap.add_argument("--n", default=None, metavar="N|COLUMN",
                    help="replicates behind each summary mean: a number, or a column giving each row's")
    ap.add_argument("--alpha", type=float, default=0.05)
    ap.add_argument("--protected", action="store_true",
                    help="no pair differs unless the ANOVA's F test does (Fisher's protected LSD)")
    ap.add_argument("--out", default=None, help="output folder (must not exist)")
    args = ap.parse_args(argv)
    path = Path(args.table)
    try:
        if not 0 < args.alpha < 1:
            raise ValueError(f"--alpha {args.alpha}: must lie in (0, 1)")
        if args.n is not None and re.fullmatch(r"\s*[+-]?\d+(\.0*)?\s*", args.n):
            args.n = int(float(args.n))
            if args.n < 2:
                raise ValueError(f"--n {args.n}: a summary's sd needs >= 2 replicates")
        out = paths.new_out_dir(args.out, paths.OUT / f"lsd_{path.stem}")
        df, raw = csvinput.read(path)
        results = analyse(df, path, args.group, args.response, args.summary, args.n, args.alpha,
                          args.protected)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    commit, dirty = records.git_commit()
    summary = {"input": {"path": str(path), "sha256": hashlib.sha256(raw).hexdigest()},
               "alpha": args.alpha, "protected": args.protected,
               "provenance": {"argv": ["scripts/field_lsd.py", *argv], "git_commit": commit,
                              "git_dirty": dirty},
               "indicators": {}}
    files = summary["files"] = paths.file_stems(results)
    with records.new_dir_whole(out) as tmp:
        tmp = Path(tmp)
        for name, (s, p, asc) in results.items():
            safe, a = files[name], s.attrs
            s.to_csv(tmp / f"lsd_{safe}.csv", index=False)
            p.to_csv(tmp / f"pairs_{safe}.csv", index=False)
            summary["indicators"][name] = {
                "ascending": asc, "F": a["F"], "p": a["p_anova"], "df_treat": a["df_treat"],
                "df_error": a["df_error"], "mse": a["mse"],
                "treatments": s.replace({np.nan: None}).to_dict(orient="records"),
                "left_out": list(a.get("left_out", []))}
        (tmp / "report.md").write_text(report(results, args.alpha, args.protected, path.name))
        records.write_json_atomic(tmp / "summary.json", summary)
    for name, (s, _, _) in results.items():
        print(f"{name}: " + ", ".join(f"{r.treatment} {r.mean:.4g} {r.letter}"
                                       for r in s.itertuples())
              + f" (ANOVA p {s.attrs['p_anova']:.3g})"
              + (f"; left out, no mean: {', '.join(s.attrs['left_out'])}"
                 if s.attrs.get("left_out") else ""))
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
