"""The same tillage runs in two studies side by side: what a change of the model did, run by run.

    PYTHONPATH=lib /usr/bin/python3 scripts/compare_tillage_runs.py BEFORE AFTER [--csv FILE]
        [--before-suffix S] [--after-suffix S]

BEFORE and AFTER are study folders (``out/<study>`` or a frozen copy in ``data/tillage/``) with a
``responses.csv`` (:mod:`paddydem.batch`). Runs are paired by their description (run01, run13,
...) and must have the same design point (Ln, w, v and seed); a pair whose point differs is an
error, not a comparison. ``--before-suffix`` / ``--after-suffix`` pair two arms of one
study (or of two) by their descriptions without the suffix. For every pair it prints PC [kW, 0.9 m shafts], M [%], each shaft's
rattle index (from ``torque_rattle.csv`` for studies whose records predate it), the
stubbles jammed, and each shaft's power and stubbles present in its torque window (read from the
run records, ``runs/<run>/record.json``, where the folder has them), before and after; for the
runs at the design centre (the replicates) the mean and sd of PC and M in both studies: the
pure error each study's ANOVA rests on. Then the paired shifts (``shifts``): PC, each shaft's
power [% of BEFORE] and M [points] as mean, sd, se, paired-t p and runs lower, and the PC
shift regressed on the shift of stubbles present in the windows, so a change that makes the
jam guard take stubbles out earlier is told from one that moves the soil's load. Where both
studies recorded each shaft's torque by the kind of body (``torque_split_period``), the shift of
each kind's share (``kind_shifts``): which bodies carry the change. Where AFTER
lacks a run of BEFORE it is listed as missing (a study still running). Writes the paired table
as CSV with ``--csv`` (refused if the file exists).
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

import numpy as np    # noqa: E402
import pandas as pd   # noqa: E402

from scipy import stats   # noqa: E402

from paddydem import fieldstats, records, tables, tillage_metrics as tm   # noqa: E402

SHAFTS = ("front", "rear")
POINT = ["p.rear_offset_z", "p.rotation_speed", "p.forward_speed", "p.seed"]
SHOWN = [("r.power_total_0.9m_kW", "PC_kW"), ("r.straw_burial_rate_pct", "M_pct"),
         ("r.torque_rattle_front", "rattle_front"), ("r.torque_rattle_rear", "rattle_rear"),
         ("r.stubble_jammed_n", "stubble_jammed"),
         ("r.power_front_0.9m_kW", "PC_front_kW"), ("r.power_rear_0.9m_kW", "PC_rear_kW"),
         ("r.stubbles_front", "stubbles_front"), ("r.stubbles_rear", "stubbles_rear")]


def load(study, suffix=""):
    """The study's runs (responses.csv, with the stubbles present in each shaft's window from
    the records) indexed by description; with ``suffix``, only the runs whose description ends
    with it, the suffix stripped (arms of one study: run07_m1_c05 and run07_m4_c10 pair as
    run07)."""
    f = Path(study) / "responses.csv"
    if not f.is_file():
        raise FileNotFoundError(f"{f}: missing (not a study folder, or nothing collected yet)")
    d = pd.read_csv(f)
    missing = [c for c in ["description"] + POINT if c not in d.columns]
    if missing:
        raise ValueError(f"{f}: no column(s) {', '.join(missing)} (not a tillage study)")
    # studies frozen before the scene recorded the rattle index: read off their stored series
    d = tm.with_rattle_index(d, study)
    recs = records.study_records(study)      # each run's record read once, for both shafts
    present = [window_stubbles(recs.get(run), Path(study) / "runs" / run)
               for run in d["description"]]
    for shaft in SHAFTS:
        d[f"r.stubbles_{shaft}"] = [x[shaft] for x in present]
    if suffix:
        d = d[d["description"].str.endswith(suffix)].copy()
        if d.empty:
            raise ValueError(f"{f}: no run's description ends with {suffix!r}")
        d["description"] = d["description"].str[:-len(suffix)]
    return d.set_index("description")


def window_stubbles(record, run_dir):
    """{shaft: stubbles present in its torque window} (:func:`tillage_metrics.stubbles_present`)
    from the run's ``record`` (:func:`records.study_records`: an unreadable one is an error
    there, so a comparison does not quietly lose a run); NaN without a record, a window or a
    stubble count (runs without stubble, or a study frozen without its records). ``run_dir``
    names the run in the error for a record without results."""
    if record is None:
        return dict.fromkeys(SHAFTS, np.nan)
    if "results" not in record:
        raise ValueError(f"{Path(run_dir) / 'record.json'}: unreadable record (no 'results')")
    res = record["results"]
    n = res.get("n_stubble")
    times = [j["t_s"] for j in res.get("stubble_jammed") or []]
    out = {}
    for shaft in SHAFTS:
        window = res.get(f"window_{shaft}_s")
        out[shaft] = tm.stubbles_present(times, n, window) if window and n else np.nan
    return out


def paired(before, after):
    """DataFrame, one row per run of ``before``: its design point and the SHOWN values in both
    (suffixes _before / _after; NaN where a study lacks the value or the run).

    >>> b = pd.DataFrame({"p.rear_offset_z": [-0.04], "p.rotation_speed": [28.27],
    ...                   "p.forward_speed": [0.9], "p.seed": [1],
    ...                   "r.power_total_0.9m_kW": [17.4]}, index=pd.Index(["run13"], name="description"))
    >>> a = b.assign(**{"r.power_total_0.9m_kW": [15.1], "r.stubble_jammed_n": [4]})
    >>> p = paired(b, a)
    >>> float(p.loc["run13", "PC_kW_after"]), float(p.loc["run13", "stubble_jammed_after"])
    (15.1, 4.0)
    >>> paired(b, a.assign(**{"p.seed": [2]}))
    Traceback (most recent call last):
    ...
    ValueError: run13: design point differs between the studies (p.seed 1 / 2)
    """
    rows = []
    for run, rb in before.iterrows():
        row = {"run": run, **{c[2:]: rb[c] for c in POINT}}
        ra = after.loc[run] if run in after.index else None
        if ra is not None:
            for c in POINT:
                if not np.isclose(float(rb[c]), float(ra[c])):
                    raise ValueError(f"{run}: design point differs between the studies "
                                     f"({c} {rb[c]:g} / {ra[c]:g})")
        for col, name in SHOWN:
            row[f"{name}_before"] = float(rb[col]) if col in before.columns else np.nan
            row[f"{name}_after"] = (float(ra[col]) if ra is not None and col in after.columns
                                    else np.nan)
        rows.append(row)
    return pd.DataFrame(rows).set_index("run")


def centre_stats(p):
    """Mean and sd of PC and M over the runs at the design centre (Ln, w, v all at their
    middle level), before and after, counting only runs present in both."""
    pts = p[["rear_offset_z", "rotation_speed", "forward_speed"]]
    mid = (pts == pts.median()).all(axis=1) & p["PC_kW_after"].notna()
    out = {"n": int(mid.sum())}
    for name in ("PC_kW", "M_pct"):
        for tag in ("before", "after"):
            v = p.loc[mid, f"{name}_{tag}"].dropna()
            out[f"{name}_{tag}_mean"] = float(v.mean()) if len(v) else np.nan
            out[f"{name}_{tag}_sd"] = float(v.std(ddof=1)) if len(v) > 1 else np.nan
    return out


def shifts(p):
    """Paired shifts AFTER against BEFORE over the runs both have: a DataFrame indexed by
    response (PC, PC_front, PC_rear in % of BEFORE; M in points), columns ``n`` (pairs),
    ``mean``, ``sd`` (of a pair), ``se``, ``p`` (paired t-test of a zero mean) and ``lower``
    (runs where AFTER is below BEFORE); and a dict ``jam`` of the PC shift [%] regressed on the
    shift of stubbles present in the two windows (mean of front and rear [-]): ``slope`` [% per
    stubble], ``intercept`` [%] (the shift at equal stubbles), their ``se`` and ``n``; empty with
    fewer than 3 pairs or no spread in the stubble shift.

    >>> idx = pd.Index(["run01", "run02", "run03", "run04"], name="run")
    >>> p = pd.DataFrame({"PC_kW_before": [10.0, 20.0, 15.0, 12.0],
    ...                   "PC_kW_after": [9.5, 19.0, 15.0, 11.4],
    ...                   "M_pct_before": [90.0, 92.0, 94.0, 96.0],
    ...                   "M_pct_after": [91.0, 92.0, 93.0, 96.0]}, index=idx)
    >>> tab, jam = shifts(p)
    >>> round(float(tab.loc["PC", "mean"]), 2), int(tab.loc["PC", "lower"]), jam
    (-3.75, 3, {})
    >>> float(tab.loc["M", "mean"])
    0.0
    """
    rows = {}
    for name, unit in (("PC", "%"), ("PC_front", "%"), ("PC_rear", "%"), ("M", "points")):
        col = "M_pct" if name == "M" else f"{name}_kW"
        if f"{col}_before" not in p.columns:
            continue
        s = fieldstats.paired_shift(p[f"{col}_after"], p[f"{col}_before"],
                                    relative=unit == "%")
        if s["n"] >= 2:
            rows[name] = {"unit": unit, **{k: s[k] for k in ("n", "mean", "sd", "se", "p", "lower")}}
    jam = {}
    need = [f"stubbles_{s}_{t}" for s in SHAFTS for t in ("before", "after")]
    if all(c in p.columns for c in need) and "PC_kW_after" in p.columns:
        ok = p[need + ["PC_kW_before", "PC_kW_after"]].notna().all(axis=1)
        q = p[ok]
        ds = ((q["stubbles_front_after"] + q["stubbles_rear_after"])
              - (q["stubbles_front_before"] + q["stubbles_rear_before"])) / 2.0
        dpc = fieldstats.relative_change(q["PC_kW_before"], q["PC_kW_after"])
        if len(q) >= 3 and ds.std() > 0:
            lr = stats.linregress(ds, dpc)
            jam = {"n": int(len(q)), "stubble_shift_mean": float(ds.mean()),
                   "slope": float(lr.slope), "slope_se": float(lr.stderr),
                   "intercept": float(lr.intercept), "intercept_se": float(lr.intercept_stderr)}
    return pd.DataFrame.from_dict(rows, orient="index"), jam


def kind_shifts(before, after):
    """Each shaft's torque change AFTER against BEFORE split by the kind of body that carries it
    (the runs' ``r.torque_<shaft>_<kind>_Nm``, recorded with ``torque_split_period`` > 0,
    :class:`paddydem.sim.probes.TorqueByKind`), over the runs both studies have with the split:
    a DataFrame with one row per shaft and kind, columns ``n`` (pairs), ``before_Nm`` (mean of
    BEFORE [N m]), ``shift_Nm`` (mean of after - before [N m]), ``se_Nm``, ``p`` (paired t) and
    ``pct_of_shaft`` (the shift in % of the shaft's mean BEFORE torque: the kinds' entries add
    up to the shaft's own shift, up to the rolling couples). Empty when either study has no
    split.

    >>> idx = pd.Index(["run07", "run08"], name="description")
    >>> b = pd.DataFrame({"r.torque_rear_Nm": [30.0, 40.0], "r.torque_rear_soil_plough_Nm": [25.0, 33.0],
    ...                   "r.torque_rear_straw_Nm": [5.0, 7.0]}, index=idx)
    >>> a = pd.DataFrame({"r.torque_rear_Nm": [28.0, 37.0], "r.torque_rear_soil_plough_Nm": [24.5, 32.0],
    ...                   "r.torque_rear_straw_Nm": [3.5, 5.0]}, index=idx)
    >>> k = kind_shifts(b, a)
    >>> [(r.kind, round(r.shift_Nm, 2), round(r.pct_of_shaft, 2)) for r in k.itertuples()]
    [('soil_plough', -0.75, -2.14), ('straw', -1.75, -5.0)]
    """
    rows = []
    common = before.index.intersection(after.index)
    for shaft in SHAFTS:
        total = f"r.torque_{shaft}_Nm"
        pre = f"r.torque_{shaft}_"
        kinds = [c[len(pre):-3] for c in before.columns
                 if c.startswith(pre) and c.endswith("_Nm") and c != total and c in after.columns]
        if not kinds or total not in before.columns:
            continue
        cols = [pre + k + "_Nm" for k in kinds]
        # runs whose shaft torque and every kind's share are finite in both studies
        finite = (np.isfinite(before.loc[common, [total] + cols].astype(float)).all(axis=1)
                  & np.isfinite(after.loc[common, cols].astype(float)).all(axis=1))
        ok = common[finite.to_numpy()]
        if not len(ok):
            continue
        ref = float(before.loc[ok, total].mean())
        for kind, col in zip(kinds, cols):
            s = fieldstats.paired_shift(after.loc[ok, col], before.loc[ok, col])
            rows.append({"shaft": shaft, "kind": kind, "n": s["n"],
                         "before_Nm": float(before.loc[ok, col].mean()), "shift_Nm": s["mean"],
                         "se_Nm": s["se"], "p": s["p"], "pct_of_shaft": 100.0 * s["mean"] / ref})
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--before-suffix", default="", help="only BEFORE's runs whose description "
                    "ends with this, paired without it (two arms of one study: give the same "
                    "folder twice)")
    ap.add_argument("--after-suffix", default="", help="the same for AFTER")
    a = ap.parse_args(argv)
    try:
        before, after = load(a.before, a.before_suffix), load(a.after, a.after_suffix)
        p = paired(before, after)
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        print(p.drop(columns=["rear_offset_z", "rotation_speed", "forward_speed", "seed"])
              .to_string(float_format=lambda v: f"{v:.2f}"))
    gone = p.index[p["PC_kW_after"].isna()].tolist()
    if gone:
        print(f"\nnot in {a.after}: {', '.join(gone)}")
    c = centre_stats(p)
    print(f"\ncentre replicates in both ({c['n']}): PC {c['PC_kW_before_mean']:.2f} +- "
          f"{c['PC_kW_before_sd']:.2f} -> {c['PC_kW_after_mean']:.2f} +- {c['PC_kW_after_sd']:.2f} "
          f"kW (sd); M {c['M_pct_before_mean']:.2f} +- {c['M_pct_before_sd']:.2f} -> "
          f"{c['M_pct_after_mean']:.2f} +- {c['M_pct_after_sd']:.2f} %")
    tab, jam = shifts(p)
    if len(tab):
        print("\npaired shifts, after - before (PC and each shaft's power in % of before, M in points):")
        print(tab.to_string(float_format=lambda v: f"{v:.3g}"))
    if jam:
        print(f"PC shift on the shift of stubbles present in the windows ({jam['n']} runs, "
              f"{jam['stubble_shift_mean']:+.2f} stubbles on average): "
              f"{jam['slope']:+.2f} +- {jam['slope_se']:.2f} % per stubble; at equal stubbles "
              f"{jam['intercept']:+.2f} +- {jam['intercept_se']:.2f} % (se)")
    kinds = kind_shifts(before, after)
    if len(kinds):
        print("\neach shaft's torque shift by the kind of body that carries it (runs with "
              "torque_split_period; N m, and % of the shaft's torque before):")
        print(kinds.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    if a.csv:
        if Path(a.csv).exists():
            print(f"error: {a.csv} exists (nothing is overwritten)", file=sys.stderr)
            return 2
        tables.atomic_write_text(Path(a.csv), p.to_csv(float_format="%.6g"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
