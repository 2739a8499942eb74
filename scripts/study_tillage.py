"""Seed 001's Box-Behnken tillage study on YADE: design -> yade-batch -> ANOVA -> optimum -> verification.

    /usr/bin/python3 scripts/study_tillage.py [--profile smoke|standard|paper] [-j 2] [--no-verify]
                                              [--study NAME] [--redo-stale]

Factors (seed 001 Table 5): A = Ln (rear shaft height relative to the front one: 0, -40, -80 mm),
B = w (240, 270, 300 r/min), C = v (0.6, 0.9, 1.2 m/s); responses PC = total power of both shafts
scaled to the seed's 0.9 m shafts [kW] and M = straw burial rate [%]. Centre runs use different
packing seeds. Profiles: data/tillage/study_profiles.json. Outputs in out/tillage_<profile>/:
design.table, design_coded.csv, runs/, responses.csv, summary.json, report.md, fig_*.png; the
verification runs in out/tillage_<profile>_verify/ (``--study NAME``: out/NAME/ and out/NAME_verify/).
Resumes: finished runs are not redone, unless they were made with other parameters than their line
gives now (a changed scene default): that stops the study, ``--redo-stale`` redoes them.
"""
import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from paddydem import (batch, designs, mismatch, paperdata, paths, plots, records,  # noqa: E402
                      rsm, rsmstudy, tables, tillage_metrics as tm)

RPM = 2 * np.pi / 60
FACTORS = [designs.Factor("rear_offset_z", 0.0, -0.08, "m", "A", "Ln, seed 001 Table 5 (0 .. -80 mm)"),
           designs.Factor("rotation_speed", 240 * RPM, 300 * RPM, "rad/s", "B", "w, Table 5 (240 .. 300 r/min)"),
           designs.Factor("forward_speed", 0.6, 1.2, "m/s", "C", "v, Table 5 (0.6 .. 1.2 m/s)")]
RESPONSES = [rsmstudy.Response("PC", "r.power_total_0.9m_kW", "kW", "minimize", 3),
             rsmstudy.Response("M", "r.straw_burial_rate_pct", "%", "maximize", 5)]
SEED_SIGNS = {"PC": {"A": 1, "B": 1, "C": 1}, "M": {"A": 1, "B": 1, "C": -1}}   # seed 001 Eqs. (1)-(2)
SEED_PC_BAND = (10.5, 22.6)                                                     # Table 10 [kW]


def against_seed(response, symbol, sign, p):
    """'p 0.0186; seed -, DIFFERS': a main effect's p beside the seed's sign (SEED_SIGNS), and
    whether ours differs from it or misses p < 0.05."""
    seed = SEED_SIGNS[response][symbol]
    return (f"p {p:.3g}; seed {'+' if seed > 0 else '-'}{'' if sign == seed else ', DIFFERS'}"
            f"{'' if p < 0.05 else ', not significant at 0.05'}")


def seed_units(natural):
    """Scene SI values -> the seed's units (Ln mm, w r/min, v m/s)."""
    return {"Ln_mm": natural["rear_offset_z"] * 1000.0, "w_rpm": natural["rotation_speed"] / RPM,
            "v_ms": natural["forward_speed"]}


def report(summary, out, profile):
    L = [f"# Tillage Box-Behnken study (profile {profile}) beside seed 001 Tables 6-10", "",
         f"{summary['n_runs']} runs; factors A = Ln, B = w, C = v coded as in Table 5; responses PC "
         "(power of both shafts scaled to 0.9 m) and M (straw burial rate).", "",
         (f"**Not analysed (not finished): {', '.join(summary['not_analysed'])}.**\n\n"
          if summary.get("not_analysed") else "") +
         "Fixed in every run: " + ", ".join(f"`{k}` = {v}" for k, v in
                                            summary.get("provenance", {}).get("fixed", {}).items()), ""]
    seed_eq = paperdata.load_equations()["equations"]
    for r in RESPONSES:
        s = summary["responses"][r.name]
        L += [f"## {r.name} [{r.unit}]", "", f"observed {s['observed']['min']:.3f} .. {s['observed']['max']:.3f} "
              f"(mean {s['observed']['mean']:.3f})", "",
              "| term | ours (full quadratic) | p | seed (printed) |", "|---|---|---|---|"]
        full = s["full"]
        p = {row["source"]: row["p"] for row in full["anova"]}
        for t in full["terms"]:
            sp = seed_eq[r.name]["coefficients"].get(t, "")
            pv = p.get(t)
            L.append(f"| {t} | {full['coefficients'][t]:.4f} | {'' if pv is None else f'{pv:.4g}'} | {sp} |")
        L += ["", f"Reduced model (backward elimination, hierarchical): `{s['reduced']['equation_coded']}`", "",
              "Main effects vs the seed: " + ", ".join(
                  f"{k} {'+' if v['sign'] > 0 else '-'} ({against_seed(r.name, k, v['sign'], v['p'])})"
                  for k, v in s["main_effects"].items()), ""]
        pw = {k: v["power"] for k, v in s["main_effects"].items() if "power" in v}
        if pw:
            goal = next(iter(pw.values()))["goal"]
            L += ["Power of this design for the seed's main effects (full quadratic, its residual sd "
                  f"{full['stats']['std_dev']:.3g} {r.unit}; t test at 0.05): the chance that an effect of the "
                  "seed's printed size shows at p < 0.05, and the repeats of the whole design that "
                  f"reach {goal:.0%}.", "",
                  "| effect | seed coefficient | our se | power | designs for " f"{goal:.0%} |",
                  "|---|---|---|---|---|"]
            for k, v in pw.items():
                rep = v["replicates_for_goal"]
                L.append(f"| {k} | {v['reference_coef']:+.4g} | {v['se']:.3g} | {v['power']:.2f} | "
                         f"{'> 100' if rep is None else rep} |")
            L.append("")
    if "optimum" in summary:
        o = summary["optimum"]
        su = seed_units(o["natural"])
        L += ["## Desirability optimum (Table 10 settings)", "",
              f"Ln {su['Ln_mm']:.1f} mm, w {su['w_rpm']:.1f} r/min, v {su['v_ms']:.3f} m/s: "
              + ", ".join(f"{k} {v:.3f}" for k, v in o["predictions"].items()) + f", D {o['D']:.3f} "
              "(seed: -73.3 mm, 273.6 r/min, 0.6 m/s, 17.4 kW, 95.3 %)", ""]
    if "verification" in summary:
        v = summary["verification"]
        L += ["## Verification at the optimum", "",
              "Design-Expert's confirmation: the mean of the n runs against the reduced model's 95 % "
              "prediction interval for a mean of n new runs at the optimum.", "",
              "| response | predicted | 95 % PI (mean of n) | simulated mean | sd | n | error % | inside PI |",
              "|---|---|---|---|---|---|---|---|"]
        for k, row in v.items():
            pi = (f"{row['pi95_low']:.3f} .. {row['pi95_high']:.3f}" if "pi95_low" in row else "-")
            inside = ("yes" if row["inside_pi95"] else "**no**") if "inside_pi95" in row else "-"
            L.append(f"| {k} | {row['predicted']:.3f} | {pi} | {row['mean']:.3f} | {row['sd']:.3f} | "
                     f"{row['n']} | {row['error_pct']:.1f} | {inside} |")
    pc = summary["responses"]["PC"]["observed"]
    inside = SEED_PC_BAND[0] <= pc["min"] and pc["max"] <= SEED_PC_BAND[1]
    L += ["", f"Scaled power {pc['min']:.2f} .. {pc['max']:.2f} kW: {'inside' if inside else 'OUTSIDE'} the seed's "
          f"{SEED_PC_BAND[0]}-{SEED_PC_BAND[1]} kW band (Table 10)." + band_outliers(out), ""]
    L += counting_noise_lines(summary, out)
    L += packing_block_lines(out)
    L += seed_mismatch_lines(out)
    L += rate_exponents_table(out)
    L += indicator_table(out)
    tables.atomic_write_text(out / "report.md", "\n".join(L))


def band_outliers(out):
    """' Outside: run05 9.10, ...' for the runs whose PC lies outside SEED_PC_BAND ('' if none)."""
    resp = pd.read_csv(out / "responses.csv")
    pc = resp[RESPONSES[0].column].astype(float)
    bad = resp[(pc < SEED_PC_BAND[0]) | (pc > SEED_PC_BAND[1])]
    if bad.empty:
        return ""
    return " Outside: " + ", ".join(f"{d} {v:.2f}" for d, v in
                                     zip(bad["description"], bad[RESPONSES[0].column])) + " kW."


def counting_noise_lines(summary, out):
    """Markdown lines: M's scatter against what the straw count alone gives. All straws weigh the
    same, so a run's M counts straws: M = 1 - k / N, N the straws on the measured zone's surface
    before tillage (``r.straw_tracked_n`` + ``r.straw_left_bin_n``), k those (from anywhere) on
    it after. Were every straw's fate an independent draw, M would
    scatter between straw layouts binomially (:func:`tillage_metrics.counting_noise`, a floor:
    straws moved together scatter more). Set beside the centre replicates' scatter (pure error,
    each replicate on its own packing and straw layout), with the 95 % interval of the ratio from
    its degrees of freedom, and beside the lack of fit of the runs that share a packing (they
    share their straws' fates too). [] without the columns, an M fit, or with M fitted
    transformed (its residual is not in %)."""
    from scipy import stats
    resp = pd.read_csv(out / "responses.csv")
    m = summary.get("responses", {}).get("M")
    need = [RESPONSES[1].column, "r.straw_tracked_n", "r.straw_left_bin_n"]
    if m is None or m.get("transform") or any(c not in resp.columns for c in need):
        return []
    n = resp["r.straw_tracked_n"].astype(float) + resp["r.straw_left_bin_n"].astype(float)
    try:
        c = tm.counting_noise(resp[RESPONSES[1].column].astype(float), n)
    except ValueError:
        return []
    var = c["sd_pct"] ** 2
    anova = {row["source"]: row for row in m["full"]["anova"]}
    L = ["## M's counting noise", "",
         f"All straws weigh the same, so a run's M counts straws: M = 1 - k / N, with N the "
         f"straws on the measured zone's surface before tillage and k those (from anywhere) on "
         f"it after; a straw thrown off the zone counts as buried. N is "
         f"{c['n_min']:.0f}-{c['n_max']:.0f} a run (mean "
         f"{c['n_mean']:.1f}, {c['n_runs']} runs). Were every straw's fate an independent draw, M "
         f"would scatter between straw layouts by 100 sqrt(p (1 - p) / N): pooled over the runs "
         f"**{c['sd_pct']:.2f} %**, a floor (straws moved together scatter more)."]
    coded_csv = out / designs.DESIGN_CODED_CSV
    seeds = resp.set_index("description")["p.seed"] if "p.seed" in resp.columns else None
    centre = set()
    if coded_csv.is_file():
        coded = pd.read_csv(coded_csv)
        sym = [k for k in designs.symbols_of(FACTORS) if k in coded.columns]
        centre = set(coded.loc[(coded[sym].abs() < 1e-9).all(axis=1), "description"])
    pe = anova.get("Pure Error")
    if pe and pe.get("mean_sq") and pe["df"] > 0:
        lo, hi = (var * stats.chi2.ppf(q, pe["df"]) / (pe["df"] * pe["mean_sq"])
                  for q in (0.025, 0.975))
        on = ""
        if seeds is not None and centre:
            k = seeds.reindex(sorted(centre)).dropna().nunique()
            on = f" on {k} packing{'s' if k != 1 else ''}"
        L[-1] += (f" The centre replicates{on} scatter by {pe['mean_sq'] ** 0.5:.2f} % (pure error, "
                  f"{pe['df']:.0f} df): the count alone makes {100 * var / pe['mean_sq']:.0f} % of "
                  f"that variance (95 % interval {100 * lo:.0f}-{100 * hi:.0f} % from its df).")
    lof = anova.get("Lack of Fit")
    if seeds is not None and centre and lof and lof.get("mean_sq") is not None and lof["df"] > 0:
        edge = seeds.drop(index=[d for d in centre if d in seeds.index])
        shared = edge.value_counts()
        if len(edge) and shared.max() > 1:
            packs = (f"all ran on packing {shared.index[0]}, one straw layout" if len(shared) == 1
                     else "ran on " + ", ".join(f"packing {k} ({int(v)})" for k, v in shared.items()))
            L[-1] += (f" The other {len(edge)} runs {packs}: their departures from the full "
                      f"quadratic (lack of fit, {lof['df']:.0f} df) scatter by "
                      f"{lof['mean_sq'] ** 0.5:.2f} %, against the count's {c['sd_pct']:.2f} %, as "
                      "runs sharing their straws' fates would. So the factor effects are measured "
                      f"on {'that layout' if len(shared) == 1 else 'those layouts'}, while the "
                      "residual the ANOVA tests them against is "
                      + (f"{100 * pe['sum_sq'] / (pe['sum_sq'] + lof['sum_sq']):.0f} % the "
                         "replicates' between-layout scatter." if pe else "their lack of fit."))
    return L + [""]


def packing_block_lines(out):
    """Markdown lines: the main effects again with each run's packing (``p.seed``) as a block.

    The standard study runs the design points on one packing and the centre replicates on
    several, so its pure error holds the packings' own levels, which do not enter the contrasts
    between runs on one packing. With the packing as a block (``rsm.fit(block=...)``, effect-coded
    like Design-Expert's blocks) those levels leave the residual, which is then the scatter of
    runs that share a packing: the within-layout reading of the effects. Neither reading says how
    the effects vary between packings (that needs the design on more than one). [] when every
    run has its own packing, all share one, or the blocked fit has no residual df."""
    from paddydem import rsm
    resp = pd.read_csv(out / "responses.csv")
    if "p.seed" not in resp.columns or not (out / designs.DESIGN_CODED_CSV).is_file():
        return []
    try:
        data = rsmstudy.load(out, RESPONSES)
    except KeyError:
        return []
    data = data.merge(resp[["description", "p.seed"]], on="description")
    data["packing"] = data["p.seed"].astype(int).astype(str)
    counts = data["packing"].value_counts()
    if len(counts) < 2 or counts.max() < 2:
        return []
    symbols = designs.symbols_of(FACTORS)
    L = ["## Packing as a block (the within-layout reading)", "",
         f"{len(data)} runs on {len(counts)} packings ("
         + ", ".join(f"{v} on {k}" for k, v in counts.items()) + "). With each run's packing as a "
         "block, the packings' own levels leave the residual: the effects are tested against the "
         "scatter of runs that share a packing. They are the effects on those packings; neither "
         "this nor the reading above says how they vary between packings.", ""]
    for r in RESPONSES:
        d = data[symbols + [r.name, "packing"]].dropna()
        try:
            f = rsm.fit(d, r.name, terms=rsm.quadratic_terms(symbols), symbols=symbols,
                        block="packing")
        except ValueError:
            continue
        df = f.anova.loc["Residual", "df"]
        if not df or df < 1:
            continue
        effects = []
        for k in symbols:
            coef, p = float(f.coefficients[k]), float(f.anova.loc[k, "p"])
            sign = int(np.sign(coef))
            effects.append(f"{k} {'+' if sign > 0 else '-'}{abs(coef):.3g} "
                           f"({against_seed(r.name, k, sign, p)})")
        L.append(f"- {r.name}: residual sd {f.anova.loc['Residual', 'mean_sq'] ** 0.5:.3g} {r.unit} "
                 f"({df:.0f} df): " + ", ".join(effects))
    return L + [""]


#: the seed's tables of the two responses at the Box-Behnken points, and the scale on which
#: ours is set against them (a ratio for power, a difference for a rate in %)
SEED_RUN_TABLES = {"PC": ("table06_power.csv", "PC_kW", "log"),
                   "M": ("table08_burial.csv", "M_pct", "diff")}


def seed_mismatch_lines(out):
    """Markdown lines: each response's runs against the seed's Table 6 / 8 at the same coded
    points (``paddydem.mismatch``): which factor our discrepancy from the seed follows, on the
    linear terms, and on the two-factor interactions too where the linear terms leave a lack of
    fit; then ours regressed on the seed's (``mismatch.gain_offset``: whether ours changes more
    than the seed's between the points, on average over the design). (The seed's printed runs are EDEM runs, not
    measurements: this says where our model and the seed's differ, not which is right.)"""
    L = ["## Against the seed's Tables 6 and 8, point by point", "",
         "Every run beside the seed's run at the same coded point; the discrepancy (ln of "
         "ours / the seed's for PC, ours - the seed's for M) regressed on A, B, C "
         "(`scripts/locate_mismatch.py`, `paddydem.mismatch`). Pure error: our centre "
         "replicates.", ""]
    symbols = [f.symbol for f in FACTORS]
    for r in RESPONSES:
        name, col, scale = SEED_RUN_TABLES[r.name]
        try:
            sim = mismatch.read_runs(out, symbols, r.column)
            ref = mismatch.read_runs(paths.PAPER / name, symbols, col)
            pairs = mismatch.paired(sim, ref, symbols, r.column, col)
            fit = mismatch.locate(pairs, symbols, scale)
        except ValueError as exc:
            L += [f"### {r.name}: not compared ({exc})", ""]
            continue
        if fit["lack_of_fit"] and fit["lack_of_fit"]["p"] < 0.05:
            try:
                fit = mismatch.locate(pairs, symbols, scale, model="2fi")
            except ValueError as exc:     # e.g. too few points for the interactions
                L += [f"(The interactions cannot be fitted: {exc}.)", ""]
        L += [f"### {r.name} against {name} ({fit['model']} terms; {fit['n']} runs at "
              f"{fit['n_points']} points)", ""] + mismatch.markdown(fit, pairs, symbols, r.name,
                                                                     with_points=False)
        try:
            L += [f"Ours on the seed's, run by run ({r.name} = offset + gain x the seed's):", ""]
            L += mismatch.gain_markdown(mismatch.gain_offset(pairs, symbols))
        except ValueError as exc:
            L += [f"(No line: {exc}.)", ""]
    return L


#: power columns of the runs whose rate exponents the report gives (results keys of the scene)
POWER_COLUMNS = [("r.power_total_0.9m_kW", "PC, both shafts"), ("r.power_front_0.9m_kW", "front shaft"),
                 ("r.power_rear_0.9m_kW", "rear shaft")]


def rate_exponents_table(out):
    """Markdown lines: how power scales with w and v (``rsmstudy.power_law_exponents``, Ln as a
    coded covariate), ours per shaft beside the seed's Table 6. Where our exponent in w is
    larger, our torque rises with the rotation speed where the seed's does not, and the w effect
    (and the power band) is steeper."""
    resp = pd.read_csv(out / "responses.csv")
    need = {"p.rear_offset_z", "p.rotation_speed", "p.forward_speed"}
    if not need <= set(resp.columns):
        return []
    runs = pd.DataFrame({"w": resp["p.rotation_speed"] / RPM, "v": resp["p.forward_speed"],
                         "A": paperdata.to_coded(resp["p.rear_offset_z"] * 1000.0, 270.0, 0.9)[0]})
    t6 = paperdata.load_table("table06_power")
    _, w, v = paperdata.to_natural(t6["A"], t6["B"], t6["C"])
    clean = ~rattling_runs(out, resp)
    todo = [(label, runs.assign(P=resp[c])) for c, label in POWER_COLUMNS if c in resp.columns]
    if 5 <= clean.sum() < len(resp):
        todo.append((f"PC, the {int(clean.sum())} runs without torque rattle",
                     runs.assign(P=resp[POWER_COLUMNS[0][0]])[clean.to_numpy()]))
    todo.append(("seed Table 6 (PC)", pd.DataFrame({"w": w, "v": v, "A": t6["A"], "P": t6["PC_kW"]})))
    fits = []
    for label, d in todo:
        # a shaft without power in some runs (lifted out, failed) is fitted on the others; one
        # with too few positive values is left out of the table rather than stopping the report
        d = d[d["P"] > 0]
        if len(d) >= 5:
            fits.append((label, rsmstudy.power_law_exponents(d, "P", ["w", "v"], ["A"])))
    L = ["## How power scales with w and v", "",
         "P ~ w^b_w v^b_v exp(c A), fitted on ln P over the runs (OLS; +- se). b_w 1: a torque "
         "that does not depend on the rotation speed (cutting); 2: one that rises with it "
         "(throwing soil at the tip speed).", "",
         "| power | b_w | b_v | R2 | n |", "|---|---|---|---|---|"]
    for label, f in fits:
        e = f["exponents"]
        L.append(f"| {label} | {e['w']['b']:.2f} +- {e['w']['se']:.2f} | {e['v']['b']:.2f} +- "
                 f"{e['v']['se']:.2f} | {f['R2']:.3f} | {f['n']} |")
    bad = resp.loc[~clean, "description"].tolist()
    if bad:
        L += ["", f"Torque rattle (`tillage_metrics.torque_rattle` > {tm.RATTLE_LIMIT} on a shaft): "
              f"{len(bad)} of {len(resp)} runs ({', '.join(bad)}). A body vibrating against the "
              "blades adds what its contact dissipates to their power; they stay in the analysis "
              "above, flagged here. (Traced on 2026-12-18: a stubble wedged between two flanges' "
              "blades; runs with `stubble_jam_overlap` > 0 take such a stubble out, column "
              "'stubble jammed' below.)"]
    return L + [""]


def rattling_runs(out, resp):
    """Boolean Series over ``resp`` (responses.csv rows): a shaft's torque window rattled
    (``tillage_metrics.torque_rattle`` above ``RATTLE_LIMIT``), by the index of
    ``tillage_metrics.with_rattle_index``; all False without one."""
    resp = tm.with_rattle_index(resp, out)
    cols = [c for c in resp.columns if c.startswith("r.torque_rattle_")]
    return (resp[cols].astype(float) > tm.RATTLE_LIMIT).any(axis=1)


#: per-run indicators shown in the report beside the two responses (results keys of the scene)
INDICATORS = [("r.power_front_0.9m_kW", "P front kW"), ("r.power_rear_0.9m_kW", "P rear kW"),
              ("r.torque_rattle_front", "rattle front"), ("r.torque_rattle_rear", "rattle rear"),
              ("r.stubble_jammed_n", "stubble jammed"),
              ("r.straw_burial_rate_tracked_pct", "M tracked %"), ("r.straw_left_bin_n", "straw left bin"),
              ("r.flatness_mm", "K mm"), ("r.tillage_depth_mm", "depth mm"),
              ("r.soil_escaped", "soil escaped"), ("r.n_soil", "soil"),
              # < 1: the run ended at a smaller step than its profile's (a whole-run retry or a
              # rollback after a blow-up; record.json lists when and why)
              ("r.dt_retry_scale", "step x"), ("wall_time_s", "wall s")]


def indicator_table(out):
    """Markdown lines: every run's other indicators (from responses.csv; columns it lacks are skipped)."""
    import pandas as pd
    resp = pd.read_csv(out / "responses.csv")
    cols = [(c, h) for c, h in INDICATORS if c in resp.columns]
    L = ["## Every run's indicators", "",
         "M tracked = of the straws on the surface in the measured zone before and still in the bin "
         "after, the share buried (tillage_metrics.tracked_burial); M (the seed's bin-mass rate) counts "
         "a straw thrown out of the zone as buried.", "",
         "| run | PC kW | M % | " + " | ".join(h for _, h in cols) + " |",
         "|---|---|---|" + "---|" * len(cols)]
    for _, row in resp.iterrows():
        cells = [row.get(r.column) for r in RESPONSES] + [row[c] for c, _ in cols]
        L.append(f"| {row['description']} | " + " | ".join(
            "" if v is None or (isinstance(v, float) and not np.isfinite(v)) else
            (f"{v:.2f}" if isinstance(v, float) else str(v)) for v in cells) + " |")
    return L + [""]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--profile", default="smoke", choices=("smoke", "standard", "paper"))
    ap.add_argument("-j", "--jobs", type=int, default=None)
    ap.add_argument("--no-verify", action="store_true", help="skip the verification runs at the optimum")
    ap.add_argument("--allow-missing", action="store_true", help="analyse the runs that finished")
    ap.add_argument("--study", default=None, help="study name: output in out/<study>/ (default "
                    "tillage_<profile>); the verification goes to out/<study>_verify/")
    ap.add_argument("--redo-stale", action="store_true", help="redo finished runs made with other "
                    "parameters (changed scene defaults); otherwise they stop the study")
    ap.add_argument("--analyse-only", action="store_true", help="run nothing: analyse the runs "
                    "that have finished (a study cut short; implies --allow-missing and --no-verify)")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                    help="a scene parameter fixed in every run of this study, over the profile's "
                    "(e.g. --set front_depth=0.13); checked against the scene's ranges")
    args = ap.parse_args(argv)
    prof = json.loads((paths.DATA / "tillage" / "study_profiles.json").read_text())[args.profile]
    try:
        # checked here, before the study folder and its table are written
        reserved = {f.name: "a factor of the Box-Behnken design (Table 5); its levels are the "
                    "design's" for f in FACTORS}
        reserved["seed"] = "the study gives every centre run its own packing seed (1, 2, ...)"
        overrides = rsmstudy.check_overrides("tillage", rsmstudy.parse_overrides(args.overrides),
                                             reserved)
        if args.jobs is not None and args.jobs < 1:
            raise ValueError(f"-j {args.jobs}: must be >= 1")
        prof["fixed"].update(overrides)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    jobs = args.jobs or prof.get("jobs", 2)
    study = args.study or f"tillage_{args.profile}"
    out = paths.study_dir(study)
    coded = designs.box_behnken(3, center=prof["centre"])
    rsmstudy.write_design(out / "design.table", coded, FACTORS, fixed=prof["fixed"])
    if args.analyse_only:
        args.allow_missing = args.no_verify = True
    try:
        if args.analyse_only:
            rows = tables.validate(out / "design.table", "tillage")
            df = batch.collect_study(out, [r["description"] for _, r in rows], allow_missing=True)
            print(f"[tillage] analysing {len(df)} of {len(rows)} runs (missing or failed: "
                  f"{', '.join(df.attrs['missing'] + df.attrs['failed']) or 'none'})")
        else:
            batch.run_study("tillage", out / "design.table", study, jobs=jobs,
                            allow_missing=args.allow_missing, redo_stale=args.redo_stale)
        data = rsmstudy.load(out, RESPONSES)
        try:
            summary, fits = rsmstudy.analyse(data, FACTORS, RESPONSES, reference={
                k: v["coefficients"] for k, v in paperdata.load_equations()["equations"].items()})
        except ValueError as exc:       # too few runs (a study cut short) or a degenerate design
            print(f"error: {out}: {len(data)} runs cannot be analysed: {exc}", file=sys.stderr)
            return 1
        summary["not_analysed"] = sorted(set(pd.read_csv(out / designs.DESIGN_CODED_CSV)["description"])
                                         - set(data["description"]))
        if not args.no_verify and "optimum" in summary:
            vstudy = f"{study}_verify"
            vdir = paths.study_dir(vstudy)
            rsmstudy.verification_table(vdir / "verify.table", FACTORS, summary["optimum"]["natural"],
                                        fixed=prof["fixed"], seeds=prof["verify_seeds"])
            vdf = batch.run_study("tillage", vdir / "verify.table", vstudy, jobs=jobs,
                                  redo_stale=args.redo_stale)
            summary["verification"] = {}
            x0 = [summary["optimum"]["coded"][f.symbol] for f in FACTORS]
            for r in RESPONSES:
                sims = vdf[r.column].astype(float)
                pred = summary["optimum"]["predictions"][r.name]
                # Design-Expert's confirmation: the mean of the n runs against the reduced
                # model's 95 % prediction interval for a mean of n new runs there
                conf = fits[r.name].confirmation(x0, n=len(sims))
                summary["verification"][r.name] = {
                    "predicted": pred, "mean": float(sims.mean()), "n": int(len(sims)),
                    "sd": float(sims.std(ddof=1)) if len(sims) > 1 else 0.0,
                    "error_pct": float(abs(sims.mean() - pred) / abs(pred) * 100),
                    "pi95_low": conf["pi_low"], "pi95_high": conf["pi_high"],
                    "inside_pi95": bool(conf["pi_low"] <= sims.mean() <= conf["pi_high"]),
                    "values": sims.tolist()}
    except batch.STUDY_ERRORS as exc:
        return batch.report_error(exc)
    commit, dirty = records.git_commit()
    summary["provenance"] = {"git_commit": commit, "git_dirty": dirty, "profile": args.profile,
                             "fixed": prof["fixed"]}
    records.write_json_atomic(out / "summary.json", summary)
    for r in RESPONSES:
        tables.atomic_write_text(out / f"anova_{r.name}.md", rsm.anova_table_markdown(fits[r.name]))
    plots.surfaces_figure(fits, FACTORS, out / "fig_surfaces.png",
                          title=f"tillage study ({args.profile}): reduced models, third factor at centre")
    report(summary, out, args.profile)
    print(f"[tillage] {summary['n_runs']} runs analysed -> {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
