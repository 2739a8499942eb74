"""Calibration study on YADE: accumulation angle (repose) and direct shear, end to end.

    PYTHONPATH=lib python3 scripts/study_calibration.py --profile smoke
    PYTHONPATH=lib python3 scripts/study_calibration.py --profile standard [--targets FILE]
        [--target-angle 36.0] [--target-shear 50e3:59e3,100e3:85e3,150e3:111e3] [--skip-shear]
        [--lift-speed 0.05] [--study NAME] [-j 1]
    PYTHONPATH=lib python3 scripts/study_calibration.py --profile paper -j 2   # 5,400-sphere heaps

Every simulation goes through yade-batch tables and run records (:mod:`paddydem.batch`); finished
runs are never redone, so an interrupted study resumes where it stopped. Output in
``out/<study>/`` (study default ``calib_<profile>_a<target>``, with ``_lift<v>`` for a
``--lift-speed`` other than the profile's, ``_t<hash>`` for shear targets other than the
repository's, ``_noshear`` with ``--skip-shear``): one sub-study per stage
(``<study>_pb``, ``_sa``, ``_bbd``, ``_shear_f``, ``_shear_v<k>``, ``_verify<k>``,
``_shear_check``), ``summary.json`` (the targets with their sources, ``criteria``: each
criterion's end-state error, tolerance and ``reached``; ``reached``: all of them), PNG figures.
A study run again with other targets (a ``--study`` name given twice) removes its earlier
figures first; each is drawn again when its stage ends.

Targets: ``--targets FILE`` (the layout of ``data/targets/calibration_targets.json``, the
default), each value overridden by ``--target-angle`` / ``--target-shear``; the default file is not
read when both are given (a ``--targets`` file is always read and checked whole). ``--skip-shear``
calibrates the angle alone and needs no shear
targets. The smoke profile runs one heap and one shear (at the target stress nearest 100 kPa)
and reports their misses; it calibrates nothing (``calibrated`` false).

Stages (standard profile; ``data/calibration/profiles.json``, ranges ``data/calibration/ranges.csv``,
targets ``data/targets/calibration_targets.json`` unless given on the command line)
1. Plackett-Burman screening (12 runs) of the candidate factors on the angle; main effects,
   t and p values (OLS on the coded columns, residual from the unused columns); Pareto chart.
2. The ``n_bbd_factors`` factors with the largest |t| (significant ones first) are kept; the
   others stay at their centres. Steepest ascent/descent from the centre toward the target angle;
   the step whose angle is nearest the target becomes the Box-Behnken centre, with the step size
   as half range.
3. Box-Behnken (3 factors, centre points on the ``bbd_center_seeds`` for pure error: 4 in the
   standard profile, 16 runs in 8 batches of two, as long as 15), quadratic fit, ANOVA. With
   ``bbd_blocks`` the edge runs are spread over the same seeds too (``designs.assign_blocks``)
   and the packings are fitted as blocks (``rsm.fit(..., block="seed")``): the surface is the
   average of the packings the verification runs on, not the PB seed's packing. The price:
   with one centre per block there is no pure error (the centres differ by their packings),
   and the blocks take 3 of the residual's 6 degrees of freedom.
4. Solve the quadratic model for the target angle in the coded cube: the solutions form a
   surface; we pick the one closest to the design centre (smallest coded distance: least
   extrapolation, lowest prediction variance in a BBD) and list others.
5. Direct shear (soil-stubble mixture) at 50, 100, 150 kPa at the optimum's soil contact:
   the profile's two shear knobs (standard: the soil modulus factor ``young_scale``, by its log
   (``shear_knobs_log``), and soil-soil friction, on the heap's contact law) are fitted to the
   target strengths (``tau_strength_Pa``) by a 2x2 factorial (bilinear model, one batch) +
   model-corrected refinements inside the factorial box.
6. Verification of the angle over ``verify_seeds`` at the optimum with the shear knobs that are
   loose-soil contact values too (profile ``angle_shares``): mean +- 95 % CI and error %. If the
   error exceeds the tolerance, up to ``refine_rounds`` corrections along the strongest BBD
   factor the shear did not pin (by the PB's coefficients where the BBD model has p >= alpha:
   ``calibration.refine_order``; each verified over the same seeds again): secant steps until
   the target is bracketed, then guarded false position (``calibration.next_root_step``), which
   shrinks the bracket every round even though the seed mean is jagged.
7. The shear once more at the final values (``summary.json`` "shear_check"). So the shear pins
   the soil modulus and friction, the angle surface energy and the rolling frictions.
   ``--skip-shear``: stage 6 alone, at the optimum.
8. Coupling rounds (profile ``coupling_rounds``), while the check misses its tolerance: the
   shear again at the angle's final values (the check's miss corrects the corners' model;
   ``<study>_shear_c<c>v<k>``), the angle again at the new modulus and friction, the knobs the
   shear does not feel first (``shear_neutral``; ``_verify_c<c>r<k>``), the check again
   (``_shear_check_c<c>``). ``summary.json`` "final" holds the end state, "coupling" each round.
   That is profile ``coupling_rule`` "sequential". The standard profile's "joint" rule
   (``joint_rounds``) solves both tests in one local model instead, while either misses: a
   4-point design around the check's point in ``joint_knobs`` (heaps ``_joint_d``, shear
   ``_shear_jd``), a plane of the angle and a correction of the strengths (with one factor per
   packing seed) fitted to every run there, the knobs that meet both (errors in tolerance
   units), and both tests at them: heaps on fresh seeds (``_joint_v<c>``), the shear on the
   first check's packings (``_shear_check_j<c>``); they join the fits for the next round.

With ``shear_pins_first`` (standard and paper profiles since 2026-12-17 d) stage 5 runs right
after stage 1, at the PB centres of the loose-soil values, as sub-studies ``calib_<profile>_shear_*``
that studies of other target angles share; stages 2-4 then run at the shear's modulus and
friction over the PB factors it left free, and the steepest ascent takes its direction from the
centre run on two seeds (``<study>_sa_centre``), not from the PB mean. Since 2026-12-21 b
(standard and paper): the shear's rounds run on the check's packings (``shear_round_seeds``),
soil-soil rolling friction stays at the shear's value (``shear_held``), and the steepest path
runs in batches until it crosses the target (``sa_sequential``).
"""
import argparse
import hashlib
import json
import math
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "lib"))

import numpy as np            # noqa: E402
import pandas as pd           # noqa: E402

from paddydem import batch, calibration, designs, heap, parameters, paths, plots, rsm, tables  # noqa: E402

CAL = paths.DATA / "calibration"
# the loose-soil contact values the shear sample takes from the heap's calibration
SHEAR_FROM_HEAP = ("friction_ss", "rolling_ss", "restitution_ss", "surface_energy")


def log(msg):
    print(f"[calib] {msg}", flush=True)


def load_factors():
    df = pd.read_csv(CAL / "ranges.csv", comment="#")
    spec = parameters.scene_params("repose")
    facs = []
    for _, r in df.iterrows():
        if r["name"] not in spec:
            raise SystemExit(f"{CAL / 'ranges.csv'}: factor {r['name']} is not a repose parameter")
        p = spec[r["name"]]
        for v in (r["low"], r["high"]):
            if p.check(float(v)):
                raise SystemExit(f"{CAL / 'ranges.csv'}: {r['name']} = {v} {p.check(float(v))}")
        facs.append(designs.Factor(r["name"], float(r["low"]), float(r["high"]), r["unit"],
                                   r["symbol"], r["source"]))
    return facs


#: set by --redo-stale: redo finished runs made with other parameters (else they stop the study)
REDO_STALE = False


class AllRunsFailed(SystemExit):
    """Every run of a stage failed (e.g. every column stood): a one-line exit unless caught."""


def run_rows(scene, study, stage, rows, jobs):
    """Run rows (dicts with description) of a scene as sub-study ``<study>_<stage>``.

    A run that failed (e.g. the column stood) is kept failed on resume, not run again: a scene
    with the same parameters and seed fails the same way (one thread is deterministic)."""
    name = f"{study}_{stage}"
    sdir = paths.study_dir(name)
    columns = ["description"] + sorted({k for r in rows for k in r} - {"description"})
    table = sdir / "design.table"
    tables.write(table, columns, rows, overwrite=True)
    df = batch.run_study(scene, table, name, jobs=jobs, echo=lambda m: log(m), allow_missing=True,
                         redo_stale=REDO_STALE, keep_failed=True)
    failed = df.attrs.get("failed", []) + df.attrs.get("missing", [])
    if failed:
        log(f"{name}: {len(failed)} run(s) failed and are left out: {'; '.join(failed)}")
    if df.empty:
        raise AllRunsFailed(f"{name}: every run failed")
    keep = [r["description"] for r in rows if r["description"] in set(df["description"])]
    return df.set_index("description").loc[keep].reset_index()


def knob_coord(name, value, log_knobs):
    """A knob's model coordinate: its log for a knob in ``log_knobs`` (profile
    ``shear_knobs_log``: the soil modulus factor acts by its log), else the value itself."""
    return math.log(value) if name in log_knobs else float(value)


def knob_value(name, coord, log_knobs):
    """The inverse of ``knob_coord``."""
    return math.exp(coord) if name in log_knobs else float(coord)


def clip_params(values, scene="repose"):
    spec = parameters.scene_params(scene)
    out = {}
    for k, v in values.items():
        p = spec[k]
        if p.kind == "float":
            v = float(v)
            if p.lo is not None:
                v = max(p.lo, v)
            if p.hi is not None:
                v = min(p.hi, v)
            v = float(f"{v:.6g}")
        out[k] = v
    return out


# ------------------------------------------------------------------ stage 1: Plackett-Burman
def stage_pb(study, facs, base, prof, jobs):
    n = len(facs)
    X = designs.plackett_burman(n, prof.get("pb_runs"))
    rows = []
    for i, x in enumerate(X):
        vals = {f.name: f.decode(x[j]) for j, f in enumerate(facs)}
        rows.append(dict(base, **clip_params(vals), seed=prof["pb_seed"], description=f"pb{i + 1:02d}"))
    # (PB rows depend only on the profile and ranges.csv; a changed ranges.csv makes new names)
    tag = _tag(rows)
    for r in rows:
        r["description"] = f"{r['description']}_{tag}"
    df = run_rows("repose", study, "pb", rows, jobs)
    ok = [int(d[2:4]) - 1 for d in df["description"]]
    X = X[ok]
    y = df["r.angle_deg"].to_numpy()
    data = pd.DataFrame(X, columns=[f.symbol for f in facs])
    data["angle"] = y
    fit = rsm.fit(data, "angle", terms=rsm.linear_terms([f.symbol for f in facs]))
    eff = []
    for f in facs:
        coef = fit.coefficients[f.symbol]
        se = fit.std_errors[f.symbol]
        eff.append({"symbol": f.symbol, "name": f.name, "effect_deg": 2 * coef, "coef": coef,
                    "t": coef / se if se > 0 else float("inf"), "p": float(fit.anova.loc[f.symbol, "p"])})
    eff.sort(key=lambda e: -abs(e["t"]))
    df_res = int(fit.anova.loc["Residual", "df"])
    return {"effects": eff, "df_residual": df_res, "angles": y.tolist(),
            "anova_md": rsm.anova_table_markdown(fit)}


def pareto_png(eff, df_res, alpha, png):
    plots.pareto_figure([f"{e['symbol']} {e['name']}" for e in eff], [e["t"] for e in eff],
                        [e["p"] for e in eff], alpha, df_res, png,
                        xlabel="|t| of the main effect on the angle",
                        title="Plackett-Burman screening (red: significant)")


# ------------------------------------------------------------------ stage 2: steepest ascent
def run_sa_path(study, rows, rising, centre_run, prof, target, jobs):
    """Run the steepest path ``rows`` (step 0 first) and return (rows run, angles [deg], why it
    stopped). ``rising``: the path was sent up toward the target (its direction came from the
    centre run's seed mean, or the PB mean, which may lie on the other side of the target
    from step 0 on the PB seed).

    Profile ``sa_sequential`` (standard since 2026-12-21 b): step 0 is taken from the centre run
    when that ran the same parameters on the PB seed (the same run, deterministic at one
    thread), and the steps after it run in batches of ``cores`` until
    ``calibration.steepest_path_stop`` says the path crossed the target or turned away. Before
    (and without the profile key), every step ran in one batch: in
    ``standard_2026-12-21_a28_dt_damping`` 4 of the path's 6 heaps lay beyond a crossing at
    step 1 and its step 0 repeated a centre run (2.8 of the 35 min of its first loop)."""
    if not prof.get("sa_sequential"):
        df = run_rows("repose", study, "sa", rows, jobs)
        ok = set(df["description"])
        return [r for r in rows if r["description"] in ok], df["r.angle_deg"].to_numpy(), "all steps"
    done, angles, steps = [], [], []    # rows run in path order, their angles, their steps
    if centre_run and {k: v for k, v in rows[0].items() if k != "description"} == \
            centre_run.get("params"):
        # step 0 is the centre run on the PB seed: its record, under its own name
        done.append(dict(rows[0], description=centre_run["description"]))
        angles.append(float(centre_run["angle"]))
        steps.append(0)
        todo = list(enumerate(rows))[1:]
    else:
        todo = list(enumerate(rows))
    width = max(1, int(prof.get("cores", 2)))
    ran = []
    stop = "all steps"
    while todo:
        batch, todo = todo[:width], todo[width:]
        ran += [r for _, r in batch]
        df = run_rows("repose", study, "sa", ran, jobs)
        got = dict(zip(df["description"], df["r.angle_deg"]))
        for i, r in batch:
            if r["description"] in got:
                done.append(r)
                angles.append(float(got[r["description"]]))
                steps.append(i)
        if not steps or steps[0] != 0:
            continue                    # no step 0 (it failed): the path has no start to compare
        ends, why = calibration.steepest_path_stop(angles[0], target, angles[1:], rising=rising)
        if ends:
            stop = why
            break
    return done, np.array(angles), stop


def stage_sa(study, facs, keep, pb, base, prof, target, jobs, centre_seeds=None):
    """Steepest ascent (or descent) toward the target from the kept factors' centres. The
    direction: the PB runs' mean against the target, or with ``centre_seeds`` the mean of the
    path's first point run on those seeds (when ``base`` holds values the PB did not run at,
    such as the shear's modulus, the PB mean says nothing of where the centre stands)."""
    sym = {f.symbol: f for f in facs}
    coefs = {e["symbol"]: e["coef"] for e in pb["effects"] if e["symbol"] in keep}
    centre = float(np.mean(pb["angles"]))
    kf = [sym[s] for s in keep]
    centre_run = None
    if centre_seeds:
        row0 = dict(base, **clip_params({f.name: f.centre for f in kf}))
        stat, angles, df0 = verify(study, "sa_centre", row0, centre_seeds, jobs)
        centre = stat["mean"]
        centre_run = {"seeds": list(centre_seeds), "angles": angles, "mean": centre}
        on_pb = df0[df0["description"] == verify_description("sa_centre", row0, prof["pb_seed"])]
        if len(on_pb):      # the path's step 0 (run_sa_path reuses it)
            centre_run.update(params=dict(row0, seed=prof["pb_seed"]),
                              description=str(on_pb["description"].iloc[0]),
                              angle=float(on_pb["r.angle_deg"].iloc[0]))
        log(f"steepest: the centre at the pinned values stands at {centre:.2f} deg "
            f"({len(angles)} seeds)")
    maximise = centre < target
    key = max(coefs, key=lambda s: abs(coefs[s]))
    step = 0.5 * abs(sym[key].half_range)
    path = designs.steepest_ascent({s: coefs[s] for s in keep}, kf, key, step,
                                   n_steps=prof["sa_steps"], maximise=maximise)
    rows = []
    for i, r in path.iterrows():
        vals = {f.name: r[f.name] for f in kf}
        rows.append(dict(base, **clip_params(vals), seed=prof["pb_seed"], description=f"sa{i:02d}"))
    tag = _tag(rows)              # over the whole planned path: the run names do not depend on
    for r in rows:                # where it stops
        r["description"] = f"{r['description']}_{tag}"
    rows, y, stop = run_sa_path(study, rows, maximise, centre_run, prof, target, jobs)
    best = int(np.argmin(np.abs(y - target)))
    bracketed = bool(len(y) and y.min() <= target <= y.max())
    if not bracketed:
        # said, not stopped: the BBD around the nearest step and the refinement may still
        # reach it, but a target beyond every step is likely beyond the screened ranges
        # (data/calibration/ranges.csv)
        log(f"WARNING: the steepest path did not cross {target:g} deg: its heaps read "
            f"{y.min():.2f}-{y.max():.2f} deg; the target may lie outside the screened ranges")
    centre_vals = {f.name: float(rows[best][f.name]) for f in kf}
    half = {f.name: abs(path[f.name].iloc[1] - path[f.name].iloc[0]) if len(path) > 1 else f.half_range
            for f in kf}
    for f in kf:        # a factor that did not move keeps half of its PB half range (a step
        # of ~1e-17 from a zero effect would give the BBD a zero range after rounding)
        if half[f.name] <= 1e-6 * abs(f.half_range):
            half[f.name] = 0.5 * abs(f.half_range)
    return {"path": [dict(r, angle_deg=float(a)) for r, a in zip(rows, y)], "best_step": best,
            "stopped": stop, "bracketed": bracketed,
            "best_description": rows[best]["description"],
            "centre": centre_vals, "half_range": half, "maximise": maximise, "key": key,
            "direction_from": centre_run or {"pb_mean": centre}}


# ------------------------------------------------------------------ stage 3: Box-Behnken
def stage_bbd(study, facs, keep, sa, base, prof, jobs):
    sym = {f.symbol: f for f in facs}
    bf = []
    spec = parameters.scene_params("repose")
    for s in keep:
        f = sym[s]
        c, h = sa["centre"][f.name], sa["half_range"][f.name]
        lo, hi = c - h, c + h
        p = spec[f.name]
        if p.lo is not None and lo < p.lo:
            lo, hi = p.lo, p.lo + 2 * h
        if p.hi is not None and hi > p.hi:
            lo, hi = p.hi - 2 * h, p.hi
        bf.append(designs.Factor(f.name, float(f"{lo:.6g}"), float(f"{hi:.6g}"), f.unit, s))
    n_c = len(prof["bbd_center_seeds"])
    X = designs.box_behnken(len(bf), center=n_c)
    blocked = bool(prof.get("bbd_blocks")) and n_c >= 2
    if blocked:
        seeds = designs.assign_blocks(X, prof["bbd_center_seeds"])
    else:
        # the studies frozen before 2026-12-20 d: edges on the PB seed, centres on the seeds
        cs = iter(prof["bbd_center_seeds"])
        seeds = [next(cs) if np.all(x == 0) else prof["pb_seed"] for x in X]
    rows = []
    for i, x in enumerate(X):
        vals = {f.name: f.decode(x[j]) for j, f in enumerate(bf)}
        rows.append(dict(base, **clip_params(vals), seed=int(seeds[i]), description=f"bbd{i + 1:02d}"))
    tag = _tag(rows)
    for r in rows:
        r["description"] = f"{r['description']}_{tag}"
    df = run_rows("repose", study, "bbd", rows, jobs)
    X = X[[int(d[3:5]) - 1 for d in df["description"]]]
    data = pd.DataFrame(X, columns=[f.symbol for f in bf])
    data["angle"] = df["r.angle_deg"].to_numpy()
    seed_of = {r["description"]: r["seed"] for r in rows}
    data["seed"] = [int(seed_of[d]) for d in df["description"]]
    # symbols in bf's order: solve_target and surface_png pass coded arrays in that order to
    # predict(), which reads them in fit.symbols order (inferred, they would be sorted: C, D, G
    # for bf D, C, G, and the solution's coordinates came out swapped before 2026-12-20 d)
    fit = rsm.fit(data, "angle", symbols=[f.symbol for f in bf], block="seed" if blocked else None)
    return fit, bf, data


def solve_target(fit, bf, target, n=41):
    """Points of the coded cube where the quadratic model equals the target (several)."""
    from scipy.optimize import minimize
    k = len(bf)
    g = np.linspace(-1, 1, n)
    mesh = np.array(np.meshgrid(*([g] * k), indexing="ij")).reshape(k, -1).T
    pred = np.asarray(fit.predict(mesh), dtype=float)
    close = np.abs(pred - target) < 0.25
    candidates = mesh[close]
    sols = []
    if len(candidates):
        # the solution nearest the centre: min |x|^2 subject to f(x) = target
        x0 = candidates[np.argmin((candidates ** 2).sum(1))]
        cons = {"type": "eq", "fun": lambda x: float(np.asarray(fit.predict(x[None, :]))[0]) - target}
        res = minimize(lambda x: float((x ** 2).sum()), x0, constraints=[cons],
                       bounds=[(-1, 1)] * k, method="SLSQP")
        xbest = res.x if res.success else x0
        sols.append({"coded": xbest.tolist(), "why": "nearest the design centre (least "
                     "extrapolation, lowest prediction variance)"})
        # other representative solutions: extremes of each factor along the surface
        for j in range(k):
            for pick in (np.argmin, np.argmax):
                x = candidates[pick(candidates[:, j])]
                sols.append({"coded": x.tolist(), "why": f"extreme of {bf[j].name} on the surface"})
    else:
        # target outside the cube's predicted range: closest prediction
        i = int(np.argmin(np.abs(pred - target)))
        sols.append({"coded": mesh[i].tolist(), "why": "target not reached inside the cube: "
                     "closest predicted angle"})
    for s in sols:
        x = np.array(s["coded"])
        s["predicted_deg"] = float(np.asarray(fit.predict(x[None, :]))[0])
        s["natural"] = {f.name: float(f.decode(x[j])) for j, f in enumerate(bf)}
    return sols


def surface_png(fit, bf, x_opt, png, target):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # two strongest factors by |linear coefficient|
    order = sorted(range(len(bf)), key=lambda j: -abs(fit.coefficients[bf[j].symbol]))
    a, b = order[0], order[1]
    g = np.linspace(-1, 1, 41)
    A, B = np.meshgrid(g, g)
    X = np.tile(np.asarray(x_opt, dtype=float), (A.size, 1))
    X[:, a], X[:, b] = A.ravel(), B.ravel()
    Z = np.asarray(fit.predict(X), dtype=float).reshape(A.shape)
    fa, fb = bf[a], bf[b]
    fig, ax = plt.subplots(figsize=(5, 4))
    cs = ax.contourf(fa.decode(A), fb.decode(B), Z, levels=15, cmap="viridis")
    fig.colorbar(cs, label="predicted angle [deg]")
    ct = ax.contour(fa.decode(A), fb.decode(B), Z, levels=[target], colors="r")
    ax.clabel(ct, fmt=f"target %.2f")
    ax.plot([fa.decode(x_opt[a])], [fb.decode(x_opt[b])], "w*", ms=12)
    ax.set_xlabel(f"{fa.name} [{fa.unit}]")
    ax.set_ylabel(f"{fb.name} [{fb.unit}]")
    ax.set_title("Box-Behnken quadratic model of the angle")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


# ------------------------------------------------------------------ stage 5: verification
def _tag(params):
    """Short hash of a parameter set: a resumed study never reuses a run made with other values."""
    import hashlib
    return hashlib.sha1(json.dumps(params, sort_keys=True).encode()).hexdigest()[:6]


def verify_description(stage, params, seed):
    """The run name of ``params`` on ``seed`` in a verification-like stage (``verify``)."""
    return f"{stage}_{_tag(params)}_s{seed}"


def verify(study, stage, params, seeds, jobs):
    rows = [dict(params, seed=s, description=verify_description(stage, params, s)) for s in seeds]
    df = run_rows("repose", study, stage, rows, jobs)
    angles = df["r.angle_deg"].tolist()
    return calibration.seed_summary(angles), angles, df


def round_seeds(seeds, visit):
    """The seeds of the ``visit``-th verification of one point (0: the profile's own): each
    later visit the next block of as many seeds.

    >>> round_seeds([1, 2, 3, 4], 0), round_seeds([1, 2, 3, 4], 2)
    ([1, 2, 3, 4], [9, 10, 11, 12])
    """
    width = max(seeds) - min(seeds) + 1
    return [int(s) + visit * width for s in seeds]


def refine_angle(study, stage, params, knobs, report, target, prof, rounds_max, jobs,
                 first_may_fail=True):
    """Verify ``params`` over the profile's seeds; while the seed mean misses the target by more
    than the tolerance, move one knob (profile ``refine_rule``: "pooled",
    ``calibration.next_pooled_step`` on every heap so far; "bracket",
    ``calibration.next_root_step`` on the round means: secant, then guarded false position once
    bracketed) and verify again, up to ``rounds_max`` more rounds. ``knobs``:
    [(name, model slope [deg per natural unit], longest step [natural units])] strongest first; a knob stuck at its bound hands
    over to the next, and so does one the seed means contradict, and one whose step formed no
    heap (every column stood: the next knob starts from the best round). Rounds run as sub-studies ``<stage>0``, ``<stage>1``, ...

    Returns (rounds, best): every round's ``params`` (the ``report`` keys), tag, angles, mean,
    ci95, std, error_pct (or ``failed``), and the best round with its ``round`` and ``stage``."""
    k = 0
    kname, slope, reach = knobs[k]
    rounds, best = [], None
    points = []          # (value of kname, seed-mean angle) of the rounds on the current knob
    runs = []            # (value of kname, heap angle) of every heap of those rounds
    # profile "refine_rule": "pooled" steps to the root of the line through every heap on the
    # current knob (calibration.next_pooled_step); "bracket" (the rule of the studies frozen
    # before 2026-12-17 c) to the secant / false position of the round means. With per-heap
    # noise the pooled rule lands nearer the true root (tests/unit/test_calibration_refine.py)
    rule = prof.get("refine_rule", "bracket")
    if rule not in ("pooled", "bracket"):
        raise ValueError(f"profile: refine_rule {rule!r} is not 'pooled' or 'bracket'")
    visits = {}          # parameter tag -> rounds run there so far
    failed_knobs = 0     # knobs given up because a step on them formed no heap
    for rnd in range(rounds_max + 1):
        # a point verified again (a step clipped back onto it) gets the next seeds: one seed
        # gives the same heap every time, so the same seeds again would add nothing (the 28 deg
        # study of 2026-12-17 d re-ran round 0's four heaps as its round 2)
        tag = _tag(params)
        seeds = round_seeds(prof["verify_seeds"], visits.get(tag, 0))
        visits[tag] = visits.get(tag, 0) + 1
        entry = {"params": {key: params[key] for key in report}, "tag": tag,
                 "stage": f"{stage}{rnd}", "seeds": seeds}
        try:
            stat, angles, _ = verify(study, f"{stage}{rnd}", params, seeds, jobs)
        except AllRunsFailed as exc:
            if rnd == 0 and not first_may_fail:
                raise
            rounds.append(dict(entry, failed=str(exc)))
            if best is None or len(knobs) < 2 or failed_knobs >= len(knobs) - 1:
                # no round to go back to, or every other knob failed too: the best round stands
                log(f"{stage} round {rnd}: {kname} {params[kname]:.4g}: {exc}; refinement stops")
                break
            # a step into a region where no heap forms (every column stood): this knob cannot
            # go further; the next one starts from the best round (before 2026-12-20 d the
            # refinement stopped here)
            log(f"{stage} round {rnd}: {kname} {params[kname]:.4g}: {exc}; next knob from "
                f"round {best['round']}")
            failed_knobs += 1
            params, stat, angles = dict(best_full), {"mean": best["mean"]}, best["angles"]
            switch_first = True
        else:
            err = calibration.percent_error(stat["mean"], target)
            rounds.append(dict(entry, angles=angles, mean=stat["mean"], ci95=stat["ci95"],
                               std=stat["std"], error_pct=err))
            log(f"{stage} round {rnd}: {kname} {params[kname]:.4g}: angle {stat['mean']:.2f} +- "
                f"{stat['ci95']:.2f} (95 % CI), error {err:+.2f} %")
            if best is None or abs(err) < abs(best["error_pct"]):
                best = dict(rounds[-1], round=rnd)
                best_full = dict(params)
            if abs(err) <= prof["angle_tolerance_pct"]:
                break
            points.append((params[kname], stat["mean"]))
            runs += [(params[kname], a) for a in angles]
            switch_first = False
        for attempt in range(len(knobs)):
            if attempt or switch_first:
                # the next knob, from where params now stand
                k = (k + 1) % len(knobs)
                kname, slope, reach = knobs[k]
                points = [(params[kname], stat["mean"])]
                runs = [(params[kname], a) for a in angles]
            if rule == "pooled":
                step = calibration.next_pooled_step([x for x, _ in runs], [y for _, y in runs],
                                                    target, slope, x_last=params[kname],
                                                    max_step=reach)
            else:
                step = calibration.next_root_step(points, target, slope, max_step=reach)
            if step is None:
                # the knob does not act as the model says: the next one starts from the best
                # round so far, not from where this one wandered
                log(f"{stage}: {kname} moves the angle against the model; next knob from "
                    f"round {best['round']}")
                params = dict(best_full)
                stat = {"mean": best["mean"]}
                angles = best["angles"]
            else:
                new = clip_params({kname: step})[kname]
                if new != params[kname]:
                    break
        else:
            log(f"{stage}: every knob is at a bound; stopping")
            break
        params = dict(params, **{kname: new})
    return rounds, best


def pool_rounds(rounds, best, target):
    """The refinement's rounds pooled on one line (``calibration.pooled_line``): every heap of the
    rounds that differ from the best round in one knob only, the knob value where the line meets
    the target, and the line's mean angle at the best round with its 95 % CI (tighter than the
    round's own: it rests on all those heaps). None with fewer than two such rounds."""
    ok, seen = [], set()
    for r in rounds:
        # a round that re-ran a point on the same seeds (before round_seeds) holds the same
        # heaps again: counted once, or the line's CI would claim heaps it does not have
        key = (r.get("tag"), tuple(r.get("seeds") or ()), tuple(r.get("angles") or ()))
        if "angles" in r and key not in seen:
            seen.add(key)
            ok.append(r)
    moved = {k for r in ok for k in r["params"] if r["params"][k] != best["params"][k]}
    if len(ok) < 2 or not moved:
        return None
    # the knob of the best round's line: the one that moved most often
    knob = max(moved, key=lambda k: sum(r["params"][k] != best["params"][k] for r in ok))
    same = [r for r in ok if all(r["params"][k] == best["params"][k]
                                 for k in r["params"] if k != knob)]
    xs = [r["params"][knob] for r in same for _ in r["angles"]]
    ys = [a for r in same for a in r["angles"]]
    if len(same) < 2 or len(set(xs)) < 2:
        return None
    fit = calibration.pooled_line(xs, ys, target)
    m, half = fit["mean_at"](best["params"][knob])
    return {"knob": knob, "rounds": [r["stage"] for r in same], "n_runs": fit["n"],
            "slope": fit["slope"], "intercept": fit["intercept"], "residual_sd": fit["residual_sd"],
            "x_target": fit["x_target"], "x_target_se": fit["x_target_se"],
            "mean_at_best": m, "ci95_at_best": half,
            "error_pct_at_best": calibration.percent_error(m, target),
            # the statistical reading of "reached": the target inside the line's 95 % CI there
            "target_in_ci95": bool(abs(m - target) <= half)}


# ------------------------------------------------------------------ stage 6: direct shear
def stress_suffix(sigma):
    """The end of a shear run's description that names its normal stress [Pa]: ``_<kPa>k``,
    the decimal point as ``p`` (``read_targets`` refuses stresses that share a suffix).

    >>> stress_suffix(50e3), stress_suffix(50.4e3)
    ('_50k', '_50p4k')
    """
    return f"_{sigma / 1e3:.6g}k".replace(".", "p")


def shear_rows(shear_base, knobs, sigmas, tag, seeds=None, extra=()):
    """Rows of one shear point at every stress; with ``seeds``, one row per seed and stress
    (descriptions ``<tag>_s<seed>_<kPa>k``), else on the base's seed (``<tag>_<kPa>k``).
    ``extra``: (stress [Pa], seed) pairs of further runs (``idle_fill``), named like the seeded
    rows, that ``shear_taus`` averages with the others at their stress."""
    def seeded(s, seed):
        return dict(shear_base, **knobs, seed=int(seed), normal_stress=float(s),
                    description=f"{tag}_s{seed}{stress_suffix(s)}")
    if not seeds:
        rows = [dict(shear_base, **knobs, normal_stress=float(s),
                     description=f"{tag}{stress_suffix(s)}") for s in sigmas]
    else:
        rows = [seeded(s, seed) for seed in seeds for s in sigmas]
    return rows + [seeded(s, seed) for s, seed in extra]


def idle_fill(sigmas, n_runs, cores, seeds_used):
    """Runs that fill the cores left idle by the last batch of ``n_runs`` shear runs on ``cores``
    cores (the profile's), as (stress [Pa], seed): one more seed at the lowest stresses first, whose strength
    scatters most between seeds (8.0 / 3.8 / 3.5 % at 50 / 100 / 150 kPa, docs/calibration.md).
    They cost no wall time, and a two-seed mean at 50 kPa scatters by 1/sqrt(2) of one run.

    >>> idle_fill([50e3, 100e3, 150e3], 3, 2, [1])
    [(50000.0, 2)]
    >>> idle_fill([50e3, 100e3, 150e3], 3, 1, [1]), idle_fill([50e3, 100e3, 150e3], 12, 2, [1])
    ([], [])
    """
    n = (-n_runs) % cores
    seed = max(seeds_used) + 1
    return [(float(s), seed) for s in sorted(sigmas)[:n]]


def shear_taus(df, sigmas, n_each=1):
    """Strength [Pa] per stress: the mean of its runs (one per seed where a point ran on several
    seeds). ``n_each``: the runs expected per stress, one number or {stress: number}. A stress
    with fewer finished runs stops the stage (AllRunsFailed): never a NaN in the fit, nor a seed
    mean over the seeds that happened to finish."""
    out = []
    for s in sigmas:
        want = n_each.get(s, 1) if isinstance(n_each, dict) else n_each
        sel = df.loc[df["description"].str.endswith(stress_suffix(s)), "r.tau_strength_Pa"]
        if len(sel) != want:
            raise AllRunsFailed(f"shear: {len(sel)} of {want} runs finished at {s / 1e3:g} kPa "
                                f"({', '.join(df['description'])})")
        out.append(sel.mean())
    return np.array(out)


def shear_point(study, stage, base, knobs, sigmas, tag, prof, jobs, seeds=None, with_runs=False):
    """Run one shear point at every stress (as sub-study ``<study>_<stage>``) and return its
    strengths [Pa] per stress. Profile ``shear_fill_idle``: the cores the last batch leaves idle
    run more seeds (``idle_fill``), counted on the profile's ``cores``, not on ``jobs``: what
    runs, and so every result, must not depend on how many jobs a resumed study is given (a
    30 deg study started at -j 1 in the 28 deg study's output root dropped the second 50 kPa seed of the shared shear and
    moved its rounds; 2026-12-17 e)."""
    used = list(seeds) if seeds else [int(base.get("seed", 1))]
    n = len(sigmas) * len(used)
    extra = idle_fill(sigmas, n, int(prof.get("cores", 2)), used) if prof.get("shear_fill_idle") else []
    df = run_rows("shear", study, stage, shear_rows(base, knobs, sigmas, tag, seeds, extra), jobs)
    n_each = {s: len(used) + sum(1 for x, _ in extra if x == s) for s in sigmas}
    taus = shear_taus(df, sigmas, n_each)
    # with_runs: the runs too (the joint model fits single runs, not the seed means)
    return (taus, df) if with_runs else taus


def shear_model(study, shear_base, prof, targets, jobs):
    """The shear's 2x2 factorial over the profile's two ``shear_knobs`` (sub-study
    ``<study>_shear_f``) and its bilinear model of the strength per stress.

    Returns a namespace: ``model(x)`` [Pa per stress] in the knobs' model coordinates ``x``
    (the log of a knob in ``shear_knobs_log``), ``to_x(knobs)`` and ``knobs_at(x)`` between the
    two, the box ``lo``/``hi`` (the factorial's: the model is a fit there, not beyond) and its
    ``centre``, ``sigmas``, ``tvec`` (targets [Pa]), ``history`` (the corners), ``reach``
    (``model_reach``), ``solve(x0, off, anchor)``: the knobs that bring ``model + off`` nearest
    the targets (least squares on the relative errors, inside the box; with an ``anchor`` and
    profile ``shear_step_weight`` w > 0, a step from the anchor of one box width costs as much
    as a relative error w), and ``same(xa, xb)``: two points within 1e-4 of the box."""
    from types import SimpleNamespace
    from scipy.optimize import least_squares
    sigmas = sorted(targets)
    tvec = np.array([targets[s] for s in sigmas])
    (k1, r1), (k2, r2) = list(prof["shear_knobs"].items())
    # a knob listed in "shear_knobs_log" (the soil modulus factor) enters the model by its log:
    # the strength rose by about the same step for each tripling of the modulus (docs)
    logk = set(prof.get("shear_knobs_log", []))

    def fwd(k, v):
        return knob_coord(k, v, logk)

    def knobs_at(x):
        return clip_params({k1: knob_value(k1, x[0], logk), k2: knob_value(k2, x[1], logk)},
                           "shear")

    def to_x(knobs):
        return np.array([fwd(k1, knobs[k1]), fwd(k2, knobs[k2])])
    pts = [(a, b) for a in r1 for b in r2]
    # the four corners in one sub-study: one batch keeps both cores busy (four batches of three
    # runs left a core idle in each)
    rows, tags = [], []
    for i, (a, b) in enumerate(pts):
        ftag = f"f{i}_{_tag(dict(shear_base, **{k1: a, k2: b}))}"
        tags.append(ftag)
        rows += shear_rows(shear_base, {k1: a, k2: b}, sigmas, ftag)
    df = run_rows("shear", study, "shear_f", rows, jobs)
    resp = []
    for ftag in tags:
        resp.append(shear_taus(df[df["description"].str.startswith(ftag + "_")], sigmas))
    # bilinear model tau_j = c0_j + g1_j a + g2_j b + g12_j a b from the 2x2 factorial (per
    # stress), in the knobs' model coordinates
    P = np.array([[1, fwd(k1, a), fwd(k2, b), fwd(k1, a) * fwd(k2, b)] for a, b in pts])
    coef = np.linalg.lstsq(P, np.array(resp), rcond=None)[0]
    history = [{"knobs": {k1: a, k2: b}, "tau_Pa": t.tolist()} for (a, b), t in zip(pts, resp)]

    def model(x):
        a, b = x
        return coef[0] + coef[1] * a + coef[2] * b + coef[3] * a * b
    lo = [fwd(k1, min(r1)), fwd(k2, min(r2))]
    hi = [fwd(k1, max(r1)), fwd(k2, max(r2))]

    # the two knobs move the three strengths along nearly parallel lines (friction adds about
    # the same to each, the modulus a little more at high stress), so the targets pin one
    # combination well and the other poorly: one round's 3.5-8 % scatter, read as a model
    # offset, moved soil friction 0.57 -> 0.80 in one step (2026-12-20), and the heap then needed
    # 6-7 J/m2 of surface energy, where it scatters twice as much. The step weight makes a
    # correction move the knobs no further than the misses ask (0: the plain solve)
    step_w = float(prof.get("shear_step_weight", 0.0))
    width = np.subtract(hi, lo)

    def solve(x0, off=0.0, anchor=None):
        def resid(y):
            r = (model(y) + off - tvec) / tvec
            if anchor is None or step_w <= 0:
                return r
            return np.concatenate([r, step_w * (y - anchor) / width])
        return least_squares(resid, x0, bounds=(lo, hi)).x

    def same(xa, xb):
        # the same point to 1e-4 of the box: a solve that ends on a bound returns it to the 6th
        # digit or so, and a run there would be the last one again (same seed) or a chance draw
        return bool(np.all(np.abs(np.subtract(xa, xb)) <= 1e-4 * (np.array(hi) - np.array(lo))))
    reach = model_reach(model, lo, hi, tvec)
    reach["knobs"] = knobs_at(reach.pop("x"))
    log(f"shear: the corners' model meets the targets at best within {reach['max_err_pct']:.2f} % "
        f"(at {reach['knobs']})")
    if reach["max_err_pct"] > prof["shear_tolerance_pct"]:
        log(f"shear: no point of the knobs' box meets the {prof['shear_tolerance_pct']} % "
            "tolerance in the model: the simulated strength's shape over the stresses is out of "
            "these two knobs' reach")
    return SimpleNamespace(model=model, to_x=to_x, knobs_at=knobs_at, lo=lo, hi=hi,
                           centre=(np.array(lo) + np.array(hi)) / 2, solve=solve, same=same,
                           sigmas=sigmas, tvec=tvec, history=history, reach=reach)


def refine_shear(study, stage, shear_base, sm, prof, jobs, x, offs=(), history=None):
    """Shear rounds (sub-studies ``<study>_<stage><k>``) at the knobs ``x`` of the model ``sm``
    (``shear_model``), each one correcting the model by how far the rounds so far missed it
    (profile ``shear_rule``), until every stress is within the tolerance or
    ``shear_refine_rounds`` more rounds ran.

    Profile ``shear_round_seeds`` (standard since 2026-12-21 b): a round is the mean over those
    packings, the check's (``shear_check_seeds``), and its miss corrects the corners' model (run
    on the shear's seed) for how far their mean lies from that seed too. Before, the rounds ran
    on seed 1 alone. A packing's strength is set by the packing (r 0.9999 between two runs of
    one), and seed 1's is the panel's strongest: in the 28 and 26 deg studies on the damped step
    the check read seed 1 within 0.4 % of the shear stage's last round and seeds 2-4 3-24 %
    below it, so the check missed by -7.1 / -3.8 / -4.7 % at the shear's own values, whatever
    the angle did (``data/calibration/standard_2026-12-21_a28_dt_damping/``).

    ``offs``: misses [Pa per stress] measured before at this ``shear_base`` (the coupling rounds
    start from the check's). Returns the best round
    (its knobs, tau_Pa, err_pct, round, stage, tag); appends each round to ``history``."""
    # profile "shear_rule": both keep the corners' model and shift it by how far the rounds
    # missed it: "offset" (the studies frozen before 2026-12-17 c) by the last round's miss,
    # "mean_offset" by the mean miss of every round so far. One run per point scatters by
    # 3.5-8 %, and the rounds of the frozen studies sat 2-6 % below the corners' model (a
    # bias a refit through the corners would keep); the mean offset averages the scatter and
    # keeps the bias correction (scripts/mc_refinement_rules.py: synthetic shear stages)
    rule = prof.get("shear_rule", "offset")
    if rule not in ("offset", "mean_offset"):
        raise ValueError(f"profile: shear_rule {rule!r} is not 'offset' or 'mean_offset'")
    offs = list(offs)
    history = [] if history is None else history
    best = None
    for rnd in range(prof["shear_refine_rounds"] + 1):
        knobs = sm.knobs_at(x)
        vtag = f"v{rnd}_{_tag(dict(shear_base, **knobs))}"
        # profile "shear_round_seeds": each round on the packings the check reads (their mean);
        # without it, on the shear's one seed
        taus = shear_point(study, f"{stage}{rnd}", shear_base, knobs, sm.sigmas, vtag, prof, jobs,
                           seeds=prof.get("shear_round_seeds"))
        err = 100 * (taus - sm.tvec) / sm.tvec
        history.append({"knobs": knobs, "tau_Pa": taus.tolist(), "err_pct": err.tolist()})
        log(f"{stage} round {rnd}: {knobs} tau {np.round(taus / 1e3, 2)} kPa, err {np.round(err, 2)} %")
        if best is None or np.max(np.abs(err)) < np.max(np.abs(best["err_pct"])):
            best = {"knobs": knobs, "tau_Pa": taus.tolist(), "err_pct": err.tolist(),
                    "round": rnd, "stage": f"{stage}{rnd}", "tag": vtag}
        if np.max(np.abs(err)) <= prof["shear_tolerance_pct"]:
            break
        # correct the model by the observed offset (this round's, or the rounds' mean), re-solve
        offs.append(taus - sm.model(x))
        off = np.mean(offs, axis=0) if rule == "mean_offset" else offs[-1]
        x = sm.solve(x, off, anchor=x)
        if sm.same(x, sm.to_x(knobs)):
            log(f"{stage}: the corrected model gives the same knobs again; stopping")
            break
    return best


def stage_shear(study, shear_base, prof, targets, jobs):
    """The shear stage: the corners' model (``shear_model``), then its rounds (``refine_shear``,
    sub-studies ``<study>_shear_v<k>``) from the model's best point.
    Returns (best round, history, sigmas, tvec, reach, model namespace)."""
    sm = shear_model(study, shear_base, prof, targets, jobs)
    history = list(sm.history)
    best = refine_shear(study, "shear_v", shear_base, sm, prof, jobs, sm.solve(sm.centre),
                        history=history)
    return best, history, sm.sigmas, sm.tvec, sm.reach, sm


def shear_check(study, stage, shear_base, knobs, angle_params, sigmas, tvec, prof, jobs,
                seeds=None, with_runs=False):
    """The shear at the shear's ``knobs`` and the loose-soil values the angle chose
    (``SHEAR_FROM_HEAP`` of ``angle_params``), as sub-study ``<study>_<stage>`` on ``seeds``
    (default: profile ``shear_check_seeds``, else the shear's seed). Returns (check, the point's
    full shear parameters): check has knobs, params, tau_Pa, err_pct [%], stage, tag, seeds,
    reached."""
    fin = dict(shear_base, **knobs)
    fin.update({k: v for k, v in angle_params.items() if k in SHEAR_FROM_HEAP})
    fin = clip_params(fin, "shear")
    ftag = f"c_{_tag(fin)}"
    seeds = seeds or prof.get("shear_check_seeds")
    taus, df = shear_point(study, stage, fin, {}, sigmas, ftag, prof, jobs, seeds, with_runs=True)
    err = 100 * (taus - tvec) / tvec
    check = {"knobs": dict(knobs), "params": {k: fin[k] for k in SHEAR_FROM_HEAP},
             "tau_Pa": taus.tolist(), "err_pct": err.tolist(), "stage": stage, "tag": ftag,
             "seeds": list(seeds) if seeds else [int(fin.get("seed", 1))],
             "reached": bool(np.max(np.abs(err)) <= prof["shear_tolerance_pct"])}
    return (check, fin, df) if with_runs else (check, fin)


def coupling_rounds(study, prof, sm, fin, shear_base, check, knobs_now, full, best, angle_knobs,
                    report, target, jobs, summary, save_summary):
    """Close the loop between the two tests: while the shear check misses its tolerance, up to
    profile ``coupling_rounds`` times,

    a. the shear again at the angle's loose-soil values (``fin``): the check's miss corrects the
       corners' model (it is the first round there), the knobs are solved again and run as
       ``refine_shear`` rounds (sub-studies ``shear_c<c>v<k>``);
    b. the angle again at the new modulus and friction (``refine_angle``, ``verify_c<c>r<k>``,
       up to ``coupling_angle_rounds`` more rounds), the knobs the shear does not feel (profile
       ``shear_neutral``, measured) first, so that the angle's corrections leave the shear be;
    c. the check again (``shear_check_c<c>``), on the next block of the check's seeds (1-2 ->
       3-4 -> 5-6), independent of the shear rounds' runs.

    A round stops the loop when the shear's rounds do not beat the check (its knobs stay) or the
    model gives the same knobs again. Returns {"angle": best round, "shear_check",
    "coupling_rounds": the rounds run, "loops": one entry per round}; also kept in
    ``summary["coupling"]`` after every round."""
    loops = []
    first_seeds = check["seeds"]       # the first check's; each coupling check takes the next block
    summary["coupling"] = loops
    neutral = set(prof.get("shear_neutral", []))
    # stable sort: the shear-neutral knobs first, each group in the BBD's order (strongest first)
    order = sorted(angle_knobs, key=lambda kv: kv[0] not in neutral)
    for c in range(1, int(prof.get("coupling_rounds", 0)) + 1):
        if check["reached"]:
            break
        x_now = sm.to_x(knobs_now)
        off0 = np.array(check["tau_Pa"]) - sm.model(x_now)
        x_new = sm.solve(x_now, off0, anchor=x_now)
        entry = {"round": c, "from_check": check["stage"]}
        if sm.same(x_new, x_now):
            log(f"coupling {c}: the check's miss gives the same shear knobs; stopping")
            loops.append(dict(entry, stopped="same knobs"))
            break
        hist = []
        sb = refine_shear(study, f"shear_c{c}v", fin, sm, prof, jobs, x_new, offs=[off0],
                          history=hist)
        entry["shear"] = {"best": sb, "history": hist}
        if np.max(np.abs(sb["err_pct"])) >= np.max(np.abs(check["err_pct"])):
            # the check is a measured point of this shear too (same loose-soil values, on the
            # check seeds): new knobs must beat it, or the angle would be redone for nothing
            log(f"coupling {c}: no shear round beat the check; its knobs stay")
            loops.append(dict(entry, stopped="check stays"))
            break
        knobs_now = dict(sb["knobs"])
        pinned = {k: v for k, v in knobs_now.items() if k in prof["angle_shares"]}
        start = dict(full, **pinned)
        rounds, best_c = refine_angle(study, f"verify_c{c}r", start, order, report, target, prof,
                                      int(prof.get("coupling_angle_rounds", prof["refine_rounds"])),
                                      jobs)
        entry["verification"] = {"pinned_by_shear": pinned, "angle_knobs": [k for k, *_ in order],
                                 "rounds": rounds, "best": best_c}
        if best_c is None:
            log(f"coupling {c}: no heap formed at the new shear values; stopping")
            loops.append(dict(entry, stopped="no heap"))
            break
        pooled = pool_rounds(rounds, best_c, target)
        if pooled and pooled["x_target"] is not None:
            entry["verification"]["pooled"] = pooled
        best, full = best_c, dict(start, **best_c["params"])
        # on the next block of seeds: the shear rounds ran on the shear's seed (and a second one
        # at 50 kPa), and the same seed at the same values gives the same strength, so a check
        # on them would partly repeat the round it confirms (the 28 deg study of 2026-12-17 e)
        check, fin = shear_check(study, f"shear_check_c{c}", shear_base, knobs_now, best["params"],
                                 sm.sigmas, sm.tvec, prof, jobs, seeds=round_seeds(first_seeds, c))
        entry["shear_check"] = check
        loops.append(entry)
        log(f"coupling {c}: angle {best['mean']:.2f} deg ({best['error_pct']:+.2f} %), shear check "
            f"err {np.round(check['err_pct'], 2)} %")
        save_summary()
    return {"angle": best, "shear_check": check,
            "coupling_rounds": sum(1 for e in loops if "shear_check" in e), "loops": loops}


def shear_run_obs(df, sigmas, x, seed=None):
    """(x, strengths [Pa per stress], NaN but at the run's own stress, packing seed) of every
    shear run of ``df``: the observations of ``joint.ShearLocal``. ``x``: the runs' knobs, one
    vector for all or {description: vector}. The seed is the record's ``p.seed``, else the
    ``_s<seed>_`` of a seeded row's description (``shear_rows``), else ``seed`` (the base's)."""
    out = []
    seeds = df["p.seed"] if "p.seed" in df else [None] * len(df)
    for desc, tau, sd in zip(df["description"], df["r.tau_strength_Pa"], seeds):
        v = np.full(len(sigmas), np.nan)
        for j, s in enumerate(sigmas):
            if desc.endswith(stress_suffix(s)):
                v[j] = tau
        if sd is None or (isinstance(sd, float) and math.isnan(sd)):
            m = re.search(r"_s(\d+)_[\dp]+k$", desc)       # stress_suffix: _50k, _50p4k
            sd = int(m.group(1)) if m else seed
        out.append((np.asarray(x[desc] if isinstance(x, dict) else x, float), v,
                    None if sd is None else int(sd)))
    return out


def joint_rounds(study, prof, sm, shear_base, check, full, best, report, target, jobs, summary,
                 save_summary):
    """Solve the angle and the shear together (profile ``coupling_rule`` "joint") where the
    first shear check or the angle's verification misses its tolerance.

    The sequential coupling (``coupling_rounds``) moves the shear's knobs for the shear, then the
    angle's for the angle; where one knob acts on both (soil-soil rolling friction: the heap's
    strongest knob at the 26 deg study's coupling point, and +5 % of strength per 0.05 at 50 kPa)
    each round undoes the other's. Here one model holds both (``paddydem.joint``):

    a. a two-level design (``joint.corner_points``) in the profile's ``joint_knobs`` {name: half
       step} (a knob in ``shear_knobs_log`` by its log: its half step is a factor) around the
       check's point: heaps on ``joint_corner_seeds`` (sub-study ``joint_d``), the shear at every
       stress on the shear's seed (``shear_jd``);
    b. the angle: a plane over every heap at the point and the corners
       (``joint.fit_local_linear``); the strengths: the shear stage's corners' model times
       exp(an offset per stress, a slope per stress in every joint knob, a factor per packing
       seed) (``joint.ShearLocal``), fitted to every run of the check, the corners and the
       rounds, and read as the mean over the check's packings;
    c. the knobs that bring the angle and the three strengths nearest their targets, errors in
       tolerance units (``joint.solve_joint``), inside twice the design's half steps about the
       last verified point and inside the corners' model box;
    d. heaps there on the next block of the verification seeds (``joint_v<c>``) and the shear
       on the check's own seeds (``shear_check_j<c>``; the panel whose packings' factors the
       model knows); both join the fits, and b-d
       repeat up to ``joint_rounds`` times, until both tests are met in one round.

    Returns like ``coupling_rounds``: {"angle", "shear_check", "coupling_rounds", "loops", "rule",
    "score"}: the end state is the round (or the first loop's state) with the smallest
    ``joint.joint_score``. ``summary["coupling"]``: the design, each round with its fits and
    predictions, ``model_at_end`` (the angle's plane over every heap, read there) and
    ``pooled_rounds`` (``joint.pooled_rounds``: the rounds' heaps and checks as one point)."""
    from paddydem import joint
    jk = prof["joint_knobs"]
    names = list(jk)
    logk = set(prof.get("shear_knobs_log", []))
    sm_names = list(prof["shear_knobs"])
    missing = [k for k in sm_names if k not in names]
    if missing:
        raise ValueError(f"profile: joint_knobs must hold the shear knobs {sm_names} (missing {missing})")
    sm_idx = [names.index(k) for k in sm_names]
    tol_a, tol_s = prof["angle_tolerance_pct"], prof["shear_tolerance_pct"]

    def fwd(k, v):
        return knob_coord(k, v, logk)

    def natural(x):
        return clip_params({k: knob_value(k, v, logk) for k, v in zip(names, x)})

    xc = np.array([fwd(k, full[k]) for k in names])
    # a log knob's half step is a factor: its log is the step in the model coordinate
    h = np.array([fwd(k, jk[k]) for k in names])

    def box(x):
        # twice the design's half steps about the last verified point (a plane is a fit near its
        # runs, and each round adds runs where it went), inside the corners' model box (a fit
        # there, not beyond)
        lo, hi = x - 2 * h, x + 2 * h
        for j, i in enumerate(sm_idx):
            lo[i], hi[i] = max(lo[i], sm.lo[j]), min(hi[i], sm.hi[j])
        return lo, hi
    heaps = [(xc, a) for a in best["angles"]]
    _, _, df_c = shear_check(study, check["stage"], shear_base, check["knobs"], best["params"],
                             sm.sigmas, sm.tvec, prof, jobs, seeds=check["seeds"] or None,
                             with_runs=True)
    seed0 = int(shear_base.get("seed", 1))
    shears = shear_run_obs(df_c, sm.sigmas, xc, seed0)
    # a. the design
    corners = joint.corner_points(xc, h)
    seeds_d = prof.get("joint_corner_seeds", [1, 2])
    rows, where = [], {}
    for i, xk in enumerate(corners):
        pk = dict(full, **natural(xk))
        for sd in seeds_d:
            d = f"jd{i}_{_tag(pk)}_s{sd}"
            rows.append(dict(pk, seed=int(sd), description=d))
            where[d] = xk
    dfh = run_rows("repose", study, "joint_d", rows, jobs)
    heaps += [(where[d], a) for d, a in zip(dfh["description"], dfh["r.angle_deg"])]
    srows, swhere = [], {}
    for i, xk in enumerate(corners):
        # the check's sample (shear_check) with the corner's knobs
        fin = dict(shear_base)
        fin.update({k: full[k] for k in SHEAR_FROM_HEAP if k in full})
        fin = clip_params(dict(fin, **natural(xk)), "shear")
        for r in shear_rows(fin, {}, sm.sigmas, f"jd{i}_{_tag(fin)}"):
            srows.append(r)
            swhere[r["description"]] = xk
    dfs = run_rows("shear", study, "shear_jd", srows, jobs)
    shears += shear_run_obs(dfs, sm.sigmas, swhere, seed0)
    design = {"knobs": names, "centre": natural(xc), "half_steps": dict(zip(names, h.tolist())),
              "corners": [natural(xk) for xk in corners], "heap_seeds": list(seeds_d),
              "n_heaps": len(dfh), "n_shear_runs": len(dfs)}
    loops = []
    summary["coupling"] = {"rule": "joint", "design": design, "loops": loops}

    def base_model(x):
        return sm.model(np.asarray(x, float)[sm_idx])
    # every round's check on the first check's packings (the panel): the model knows each
    # packing's factor from the runs so far, and the check's mean over the panel is what it
    # predicts. On fresh packings each round (the studies frozen before 2026-12-20 b) every
    # check drew new factors (sd ~5 %, seeds 1-8 of 2026-12-20) that no model could know
    panel = list(check["seeds"])
    start = {"angle": best, "shear_check": check,
             "score": joint.joint_score(best["error_pct"], check["err_pct"], tol_a, tol_s)}
    end, x_prev = start, xc
    fits = None
    for c in range(1, int(prof.get("joint_rounds", 3)) + 1):
        # b. the fits over every run so far
        am = joint.fit_local_linear([x for x, _ in heaps], [a for _, a in heaps], xc)
        shm = joint.ShearLocal(base_model, range(len(names)), xc, shears, population=panel)
        # c. the solve
        x, a_pred, t_pred = joint.solve_joint(am, shm, target, sm.tvec, tol_a, tol_s, *box(x_prev),
                                              x_prev)
        nk = natural(x)
        x = np.array([fwd(k, nk[k]) for k in names])      # as clipped and rounded
        fits = {"angle": am.as_dict(names), "shear": dict(shm.as_dict(names),
                                                          sigma_Pa=list(sm.sigmas))}
        entry = {"round": c, "knobs": nk, "n_heaps": len(heaps), "n_shear_runs": len(shears),
                 "predicted": {"angle_deg": a_pred, "angle_ci95": am.ci95(x),
                               "tau_Pa": t_pred.tolist(),
                               "err_pct": (100 * (t_pred - sm.tvec) / sm.tvec).tolist()},
                 "fits": fits}
        log(f"joint {c}: {nk}: the model gives angle {a_pred:.2f} +- {am.ci95(x):.2f} deg, "
            f"shear err {np.round(100 * (t_pred - sm.tvec) / sm.tvec, 2)} % (packing factors "
            f"{ {k: round(v, 3) for k, v in shm.seed_factors().items()} })")
        # d. both tests there: heaps on fresh seeds, the shear on the panel
        params = dict(full, **nk)
        seeds = round_seeds(prof["verify_seeds"], c)
        try:
            stat, angles, _ = verify(study, f"joint_v{c}", params, seeds, jobs)
        except AllRunsFailed as exc:
            log(f"joint {c}: {exc}; stopping")
            loops.append(dict(entry, failed=str(exc)))
            break
        heaps += [(x, a) for a in angles]
        err = calibration.percent_error(stat["mean"], target)
        ang = {"params": {k: params[k] for k in report}, "tag": _tag(params),
               "stage": f"joint_v{c}", "seeds": seeds, "angles": angles, "mean": stat["mean"],
               "ci95": stat["ci95"], "std": stat["std"], "error_pct": err, "round": c}
        chk, _, df_k = shear_check(study, f"shear_check_j{c}", shear_base,
                                   {k: nk[k] for k in sm_names}, params, sm.sigmas, sm.tvec, prof,
                                   jobs, seeds=panel, with_runs=True)
        shears += shear_run_obs(df_k, sm.sigmas, x, seed0)
        score = joint.joint_score(err, chk["err_pct"], tol_a, tol_s)
        entry.update(angle=ang, shear_check=chk, score=score)
        loops.append(entry)
        log(f"joint {c}: angle {stat['mean']:.2f} +- {stat['ci95']:.2f} deg ({err:+.2f} %), "
            f"shear err {np.round(chk['err_pct'], 2)} % (score {score:.2f}; <= 1 meets both)")
        if score < end["score"]:
            end = {"angle": ang, "shear_check": chk, "score": score}
        save_summary()
        x_prev = x
        if score <= 1:
            break
    # the angle's plane over every heap, read at the end point: a steadier estimate than the
    # round's four heaps (the 26 deg studies' heaps scatter by 1.5-2.4 deg)
    if fits is not None:
        am = joint.fit_local_linear([x for x, _ in heaps], [a for _, a in heaps], xc)
        xe = np.array([fwd(k, end["angle"]["params"].get(k, full[k])) for k in names])
        m, half = am(xe), am.ci95(xe)
        summary["coupling"]["model_at_end"] = {
            "angle_deg": m, "ci95": half, "error_pct": calibration.percent_error(m, target),
            "target_in_ci95": bool(abs(m - target) <= half), "n_heaps": len(heaps),
            "fit": am.as_dict(names)}
        # the rounds together, as one point (they lie close: each solve starts from the last)
        pooled = joint.pooled_rounds(loops, target, sm.tvec)
        if pooled:
            summary["coupling"]["pooled_rounds"] = pooled
            log(f"joint rounds pooled ({pooled['n_heaps']} heaps, knobs within "
                f"{pooled['spread']}): angle {pooled['angle_deg']:.2f} +- "
                f"{pooled['angle_ci95']:.2f} deg ({pooled['angle_err_pct']:+.2f} %), shear err "
                f"{np.round(pooled['shear_err_pct'], 2)} %")
    return {"angle": end["angle"], "shear_check": end["shear_check"],
            "coupling_rounds": len([e for e in loops if "shear_check" in e]), "loops": loops,
            "rule": "joint", "score": end["score"]}


def model_reach(model, lo, hi, tvec, n=101):
    """The smallest largest relative error [%] a model of the strengths can reach inside the
    box [lo, hi] (model coordinates; a grid of n x n points), and where: whether the tolerance
    is in reach of the two knobs at all, before rounds are spent on it. With the frozen studies'
    corners it was 2.3 and 3.6 %: the simulated strength is concave over 50-150 kPa at low
    modulus and friction, the targets lie on a line, and no knob setting of the two straightens
    it enough.

    Returns {"max_err_pct", "errors_pct" (per stress there), "x" (model coordinates)}."""
    g0 = np.linspace(lo[0], hi[0], n)
    g1 = np.linspace(lo[1], hi[1], n)
    A, B = np.meshgrid(g0, g1, indexing="ij")
    T = np.array(model((A[..., None], B[..., None])))       # (n, n, stresses)
    err = 100 * (T - tvec) / tvec
    worst = np.max(np.abs(err), axis=-1)
    i, j = np.unravel_index(np.argmin(worst), worst.shape)
    return {"max_err_pct": float(worst[i, j]), "errors_pct": err[i, j].tolist(),
            "x": [float(g0[i]), float(g1[j])]}


def heap_png(study, best, seed, png):
    """Heap with its fitted lines of a round's run on ``seed`` (``best`` from refine_angle)."""
    run = paths.OUT / f"{study}_{best['stage']}" / "runs" / f"{best['stage']}_{best['tag']}_s{seed}"
    try:
        heap.plot_heap(pd.read_csv(run / "heap.csv").to_numpy().tolist(),
                       json.loads((run / "fit.json").read_text()), png)
    except OSError as exc:
        log(f"no heap figure: {exc}")


def shear_pngs(study, best, sigmas, tvec, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    run_root = paths.OUT / f"{study}_{best['stage']}" / "runs"
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for s in sigmas:
        # the first seed's curve where the point ran on several
        k = stress_suffix(s)
        d = sorted([*run_root.glob(f"{best['tag']}{k}"),
                    *run_root.glob(f"{best['tag']}_s*{k}")])[0] / "shear.csv"
        c = pd.read_csv(d)
        ax.plot(c["u_m"] * 1e3, c["tau_Pa"] / 1e3, label=f"{s / 1e3:.0f} kPa")
    ax.set_xlabel("shear displacement [mm]")
    ax.set_ylabel("shear stress [kPa]")
    ax.legend()
    ax.set_title("direct shear, soil-stubble mixture")
    fig.tight_layout()
    fig.savefig(out_dir / "shear_curves.png", dpi=120)
    plt.close(fig)
    taus = np.array(best["tau_Pa"])
    mc = calibration.mohr_coulomb(sigmas, taus)
    mct = calibration.mohr_coulomb(sigmas, tvec)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    s = np.linspace(0, max(sigmas) * 1.1, 10)
    ax.plot(np.array(sigmas) / 1e3, taus / 1e3, "ko", label="simulation (strength)")
    ax.plot(s / 1e3, (mc["c_Pa"] + s * mc["tan_phi"]) / 1e3, "k-",
            label=f"c {mc['c_Pa'] / 1e3:.1f} kPa, phi {mc['phi_deg']:.1f} deg, R2 {mc['r2']:.3f}")
    ax.plot(np.array(sigmas) / 1e3, tvec / 1e3, "r^", label="target")
    ax.plot(s / 1e3, (mct["c_Pa"] + s * mct["tan_phi"]) / 1e3, "r--", lw=1)
    ax.set_xlabel("normal stress [kPa]")
    ax.set_ylabel("shear strength [kPa]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "mohr_coulomb.png", dpi=120)
    plt.close(fig)
    return mc


# ------------------------------------------------------------------ main
def _short(text, n=60):
    """A source's first ``n`` characters, for the log (the summary keeps it whole)."""
    text = str(text)
    return text if len(text) <= n else text[:n - 3] + "..."


def read_targets(args):
    """(target angle [deg], shear targets {normal stress [Pa]: shear stress [Pa]} or None,
    sources) from the command line and the targets file (``--targets``, default
    ``calibration.TARGETS_FILE``). The file is read when it is given or when the command line
    leaves a target to it; with ``--skip-shear`` it needs no shear section and the shear
    targets may be None. ``sources``: where each came from, and the file with its sha256."""
    if args.skip_shear and args.target_shear is not None:
        raise ValueError("--skip-shear with --target-shear: an angle-only study runs no shear "
                         "(give one or the other)")
    need = args.target_angle is None or (args.target_shear is None and not args.skip_shear)
    tg, source_file = None, None
    if args.targets is not None or need:
        path = Path(args.targets) if args.targets is not None else calibration.TARGETS_FILE
        tg = calibration.load_targets(path, shear=not args.skip_shear,
                                      angle=args.target_angle is None)
        source_file = {"path": str(path.resolve()),
                       "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
    if args.target_angle is not None:
        target, angle_source = calibration.check_angle_target(args.target_angle), "command line"
    else:
        target = float(tg["angle_of_repose_deg"]["value"])
        angle_source = tg["angle_of_repose_deg"]["source"]
    if args.target_shear is not None:
        if not args.target_shear.strip():
            raise ValueError("--target-shear '': give sigma:tau pairs [Pa], e.g. 50e3:59e3,100e3:85e3")
        shear_t, shear_source = calibration.parse_shear_targets(args.target_shear), "command line"
    elif tg is not None and "direct_shear" in tg and not args.skip_shear:
        shear_t = calibration.check_shear_targets(tg["direct_shear"]["targets_Pa"])  # float keys
        shear_source = tg["direct_shear"]["source"]
    else:
        # --skip-shear (a file's shear targets are not this study's), a file without shear
        shear_t, shear_source = None, None
    if shear_t is not None:
        names = [stress_suffix(x) for x in shear_t]
        clash = [x for x, name in zip(shear_t, names) if names.count(name) > 1]
        if clash:
            raise ValueError(f"shear targets at {clash[0]:.12g} and {clash[1]:.12g} Pa: normal stresses "
                             "must differ in their first 6 digits (a run is named by its stress in kPa)")
    return target, shear_t, {"angle": angle_source, "shear": shear_source, "file": source_file}


def shear_tag(shear_t, skip_shear=False):
    """The end of a study's name for its soil: ``''`` with the repository's shear targets,
    ``'_noshear'`` for an angle-only study, else ``'_t<8 hex>'`` of the targets (two soils in
    one output root get their own studies and shared shear stages).

    >>> shear_tag({50e3: 60e3, 100e3: 90e3})
    '_teea13a68'
    """
    if skip_shear:
        return "_noshear"
    try:
        repo = calibration.check_shear_targets(calibration.load_targets()["direct_shear"]["targets_Pa"])
    except ValueError:
        repo = None
    if shear_t == repo:
        return ""
    return "_t" + hashlib.sha1(json.dumps(sorted(shear_t.items())).encode()).hexdigest()[:8]


def verdict(summary, prof):
    """{criterion: {reached, error_pct, tolerance_pct, detail}} of the study's end state: the
    angle (mean over the verification seeds) and, unless the study skipped it, the shear at
    every stress; what ``summary["reached"]`` combines. The end state is the last round's
    (``final`` after coupling rounds): a criterion an earlier round met is not the end state's.

    >>> prof = {"angle_tolerance_pct": 0.5, "shear_tolerance_pct": 3.0}
    >>> v = verdict({"verification": {"best": {"error_pct": 0.3}},
    ...              "final": {"angle": {"error_pct": -0.7},
    ...                        "shear_check": {"err_pct": [1.0, -2.0, 2.5]}}}, prof)
    >>> v["angle"]["reached"], v["shear"]["reached"], v["shear"]["detail"]
    (False, True, 'worst stress 2.50 % against 3 %')
    """
    end = summary.get("final") or {}
    angle = end.get("angle") or summary["verification"]["best"]
    out = {"angle": {"error_pct": angle["error_pct"], "tolerance_pct": prof["angle_tolerance_pct"]}}
    out["angle"]["detail"] = f"{angle['error_pct']:+.2f} % against {prof['angle_tolerance_pct']:g} %"
    check = end.get("shear_check") or summary.get("shear_check")
    if check is not None:
        worst = max(abs(e) for e in check["err_pct"])
        out["shear"] = {"error_pct": list(check["err_pct"]), "tolerance_pct": prof["shear_tolerance_pct"],
                        "detail": f"worst stress {worst:.2f} % against {prof['shear_tolerance_pct']:g} %"}
    for c in out.values():
        err = c["error_pct"]
        c["reached"] = bool(max(abs(e) for e in (err if isinstance(err, list) else [err]))
                            <= c["tolerance_pct"])
    return out


#: what the study writes into its folder besides summary.json (drawn again as stages finish)
DRAWN = ("pb_pareto.png", "response_surface.png", "heap.png", "shear_curves.png",
         "mohr_coulomb.png", "pb_anova.md", "bbd_anova.md")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="standard", choices=["smoke", "standard", "paper"])
    ap.add_argument("--targets", default=None, metavar="FILE",
                    help="targets file in the layout of data/targets/calibration_targets.json "
                    "(the default); --target-angle / --target-shear override its values")
    ap.add_argument("--target-angle", type=float, default=None,
                    help="target angle [deg], in (5, 90) (not radians)")
    ap.add_argument("--target-shear", default=None,
                    help="target shear stresses 'sigma:tau,...' [Pa], at least two stresses "
                    "in the shear scene's servo range, e.g. 50e3:59e3,100e3:85e3")
    ap.add_argument("--lift-speed", type=float, default=None,
                    help="the heap's cylinder lifting speed [m/s] (default: the profile's). The "
                    "angle depends on it (standard heap: about -5 deg per doubling, "
                    "data/calibration/lift_speed_standard_2026-12-18): give the speed of the "
                    "measurement the target comes from, scaled to the same Froude number")
    ap.add_argument("--study", default=None)
    ap.add_argument("-j", "--jobs", type=int, default=1)
    ap.add_argument("--skip-shear", action="store_true",
                    help="calibrate the angle alone (no shear targets needed)")
    ap.add_argument("--redo-stale", action="store_true", help="redo finished runs made with other "
                    "parameters (changed scene defaults); otherwise they stop the study")
    args = ap.parse_args(argv)
    global REDO_STALE
    REDO_STALE = args.redo_stale
    prof = json.loads((CAL / "profiles.json").read_text())[args.profile]
    try:
        target, shear_t, sources = read_targets(args)
        if args.study is not None and not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.+-]*", args.study):
            raise ValueError(f"--study {args.study!r}: a name of letters, digits and _.+- "
                             "(it names folders in the output root)")
        if args.jobs < 1:
            raise ValueError(f"-j {args.jobs}: at least 1 job")
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    base = dict(prof["repose"])
    # the heap's protocol: a lifting speed other than the profile's makes its own heaps, so its
    # screening (shared by the target angles of one protocol) and its study get their own names;
    # the shear stage does not use the heap and stays shared
    shared = f"calib_{args.profile}"
    protocol = calibration.lift_protocol(args.lift_speed, base["lift_speed"])
    if args.lift_speed is not None:
        lift = parameters.scene_params("repose")["lift_speed"]
        bad = lift.check(args.lift_speed)
        if bad:
            print(f"error: --lift-speed {args.lift_speed:g} m/s: {bad} "
                  f"(lib/paddydem/specs/repose.py)", file=sys.stderr)
            return 2
        base["lift_speed"] = args.lift_speed
    # shear targets other than the repository's get their own study and shared shear stage
    # names: two soils calibrated in one output root must not rewrite each other's tables
    soil = shear_tag(shear_t, args.skip_shear)
    study = args.study or f"calib_{args.profile}_a{target:g}".replace(".", "p") + protocol + soil
    out_dir = paths.study_dir(study)
    off_line = calibration.off_line_warning(shear_t)
    if off_line:
        log(f"WARNING: {off_line}")
    log(f"targets: angle {target:g} deg ({_short(sources['angle'])}); shear "
        + ("none (--skip-shear)" if shear_t is None else
           ", ".join(f"{t:g} Pa at {s:g}" for s, t in shear_t.items())
           + f" ({_short(sources['shear'])})")
        + (f"; file {sources['file']['path']}" if sources["file"] else ""))
    summary = {"profile": args.profile, "target_angle_deg": target,
               "target_angle_source": sources["angle"],
               "target_shear_Pa": None if shear_t is None else {str(k): v for k, v in shear_t.items()},
               "target_shear_source": sources["shear"],
               "targets_file": sources["file"],
               "lift_speed_m_s": base["lift_speed"],
               # sub-studies shared with other studies: the PB (per heap protocol), the shear
               # (per soil) -- scripts/freeze_calibration.py freezes them from these
               "shared_prefixes": {"pb": shared + protocol, "shear": shared + soil}}
    # figures and tables of an earlier invocation with other targets or protocol (a --study
    # name given twice) go: each is drawn again when its stage finishes, from the runs, which
    # are kept. The same invocation resumed keeps them (a rerun that stops early loses none)
    same = ("profile", "target_angle_deg", "target_shear_Pa", "lift_speed_m_s")
    try:
        before = json.loads((out_dir / "summary.json").read_text())
    except (OSError, ValueError):
        before = None
    if before is not None and any(before.get(k) != summary[k] for k in same):
        old = [f for f in DRAWN if (out_dir / f).is_file()]
        for f in old:
            (out_dir / f).unlink()
        if old:
            log(f"removed {len(old)} figure(s) and table(s) of an earlier invocation of {study} "
                "with other targets (drawn again as their stages finish)")
    if args.skip_shear and not args.study:
        earlier = paths.OUT / study[:-len("_noshear")]
        if (earlier / "summary.json").is_file() and \
                "shear" not in json.loads((earlier / "summary.json").read_text()):
            log(f"note: {earlier.name} may hold an angle-only study from before the _noshear names "
                f"(2026-12-25); pass --study {earlier.name} to resume it")

    def save_summary():
        # after every stage, so that a study cut off later keeps what it has
        tables.atomic_write_text(out_dir / "summary.json",
                                 json.dumps(summary, indent=1, default=float))
    if not prof["calibrate"]:
        # smoke: one tiny run per scene type; no calibration at this size, but the misses
        # against the targets given are reported (what the standard profile's loop would
        # start from). The shear runs at the target stress nearest 100 kPa
        summary["calibrated"] = False
        summary["reached"] = None
        summary["note"] = ("smoke profile: one heap and one shear run, no calibration; the "
                           "errors are the uncalibrated scenes' misses")
        df = run_rows("repose", study, "smoke_repose", [dict(base, seed=1, description="repose1")],
                      args.jobs)
        summary.update(angle_deg=float(df["r.angle_deg"].iloc[0]))
        summary["angle_error_pct"] = 100.0 * (summary["angle_deg"] - target) / target
        text = (f"smoke ok (no calibration): angle {summary['angle_deg']:.2f} deg "
                f"({summary['angle_error_pct']:+.1f} % against {target:g} deg)")
        if shear_t is not None and not args.skip_shear:
            sigma = min(shear_t, key=lambda x: abs(x - 100e3))
            ds = run_rows("shear", study, "smoke_shear",
                          [dict(prof["shear"], seed=1, normal_stress=sigma,
                                description="shear" + stress_suffix(sigma))], args.jobs)
            summary.update(tau_peak_Pa=float(ds["r.tau_peak_Pa"].iloc[0]), tau_sigma_Pa=sigma)
            summary["tau_error_pct"] = 100.0 * (summary["tau_peak_Pa"] - shear_t[sigma]) / shear_t[sigma]
            text += (f", tau {summary['tau_peak_Pa']:.0f} Pa at {sigma:g} Pa "
                     f"({summary['tau_error_pct']:+.1f} % against {shear_t[sigma]:.0f} Pa)")
        save_summary()
        log(text)
        return 0
    facs = load_factors()
    # 1. PB
    # the screening does not depend on the target: shared by studies of one profile (reused)
    pb = stage_pb(shared + protocol, facs, base, prof, args.jobs)
    summary["pb"] = {k: v for k, v in pb.items() if k != "anova_md"}
    (out_dir / "pb_anova.md").write_text(pb["anova_md"])
    pareto_png(pb["effects"], pb["df_residual"], prof["alpha"], out_dir / "pb_pareto.png")
    sig = [e["symbol"] for e in pb["effects"] if e["p"] < prof["alpha"]]
    keep = [e["symbol"] for e in pb["effects"]][:prof["n_bbd_factors"]]
    summary["significant"] = sig
    summary["kept_for_bbd"] = keep
    summary["kept_why"] = (f"the {prof['n_bbd_factors']} largest |t| ({len(sig)} significant at "
                           f"p < {prof['alpha']})")
    log(f"PB effects: " + ", ".join(f"{e['name']} {e['effect_deg']:+.2f} (p {e['p']:.3f})"
                                    for e in pb["effects"]))
    pinned, shear_done = {}, None
    if prof.get("shear_pins_first") and not args.skip_shear:
        # 2a. the shear before the angle's DOE (profile "shear_pins_first"): it pins the soil
        # modulus and soil-soil friction, which change the heap too, so the steepest ascent and
        # the Box-Behnken then model the angle at those values. In the studies that ran the shear
        # after the Box-Behnken, pinning them moved the heap by -4 deg off the model's optimum
        # and the 28 deg study never came back within reach (docs/calibration.md). The other
        # loose-soil values of the shear sample are the PB centres, so the stage depends on the
        # shear targets only and studies of other target angles share it (sub-studies
        # calib_<profile>_shear_*)
        centres = {f.name: f.centre for f in facs}
        shear_base = dict(prof["shear"], seed=1, **{k: centres.get(k, base.get(k))
                                                    for k in SHEAR_FROM_HEAP})
        shear_done = stage_shear(shared + soil, clip_params(shear_base, "shear"), prof,
                                 shear_t, args.jobs)
        sbest, hist, sigmas, tvec, reach, smodel = shear_done
        summary["shear"] = {"best": sbest, "history": hist, "model_reach": reach, "order": "first",
                            "reached": max(abs(e) for e in sbest["err_pct"]) <= prof["shear_tolerance_pct"]}
        pinned = {k: v for k, v in sbest["knobs"].items() if k in prof["angle_shares"]}
        # profile "shear_held": loose-soil values the strength feels, held where the shear stage
        # ran them (the PB centres), so that the angle's knobs leave the strength where the
        # rounds put it. At 28 deg (2026-12-21 b) the steepest path moved soil-soil rolling
        # friction 0.20 -> 0.28, which adds ~+77 kPa per unit at 50 kPa (+10 % there)
        held = clip_params({k: shear_base[k] for k in prof.get("shear_held", []) if k in shear_base})
        pinned.update(held)
        # the angle's DOE runs over the factors the shear left free
        keep = [e["symbol"] for e in pb["effects"]
                if e["name"] not in pinned][:prof["n_bbd_factors"]]
        summary["kept_for_bbd"] = keep
        summary["shear"]["held"] = held
        summary["kept_why"] += f"; not pinned by the shear ({', '.join(pinned)})"
        save_summary()
    # non-kept factors: their centre values (the shear's where it pinned them)
    fixed = {f.name: f.centre for f in facs if f.symbol not in keep}
    base2 = dict(base, **clip_params(dict(fixed, **pinned)))
    # 2. steepest ascent
    sa = stage_sa(study, facs, keep, pb, base2, prof, target, args.jobs,
                  centre_seeds=prof["bbd_center_seeds"][:2] if pinned else None)
    summary["steepest"] = {k: v for k, v in sa.items()}
    log(f"steepest path angles: {[round(r['angle_deg'], 2) for r in sa['path']]}; "
        f"centre step {sa['best_step']}")
    # 3. BBD
    fit, bf, data = stage_bbd(study, facs, keep, sa, base2, prof, args.jobs)
    (out_dir / "bbd_anova.md").write_text(rsm.anova_table_markdown(fit))
    summary["bbd"] = {"factors": [{"name": f.name, "low": f.low, "high": f.high, "symbol": f.symbol}
                                  for f in bf],
                      "angles": data["angle"].tolist(), "R2": fit.stats.get("R2"),
                      "equation_coded": fit.equation_coded(digits=4),
                      "p_model": float(fit.anova.loc["Model", "p"]),
                      "seeds": data["seed"].tolist(), "blocks": fit.block,
                      "block_effects_deg": {str(k): float(v) for k, v in fit.block_effects.items()}}
    # 4. solve
    sols = solve_target(fit, bf, target)
    summary["solutions"] = sols
    chosen = sols[0]
    surface_png(fit, bf, chosen["coded"], out_dir / "response_surface.png", target)
    params = dict(base2, **clip_params(chosen["natural"]))
    save_summary()
    # strongest first by the BBD's coded coefficient (scale-free), or by the PB's where the BBD
    # has no signal (calibration.refine_order); slopes in deg per natural unit; no step longer
    # than the BBD half range (the model's reach)
    knobs, knob_source = calibration.refine_order(
        bf, fit.coefficients, summary["bbd"]["p_model"], pb["effects"], facs, prof["alpha"])
    summary["bbd"]["refine_order_from"] = knob_source
    report = list(chosen["natural"])
    if shear_done is None and not args.skip_shear:
        # 5. shear at the BBD optimum. It runs before the angle is verified because its knobs
        # that are loose-soil contact values too (profile "angle_shares": the soil modulus,
        # soil-soil friction) change the heap: verifying the angle first and again after the
        # shear ran two noise-limited refinements (the study of 2026-12-17: 30 of its 58 min)
        shear_base = dict(prof["shear"], seed=1, **{k: params[k] for k in SHEAR_FROM_HEAP})
        sbest, hist, sigmas, tvec, reach, smodel = stage_shear(study, clip_params(shear_base, "shear"),
                                                       prof, shear_t, args.jobs)
        summary["shear"] = {"best": sbest, "history": hist, "model_reach": reach,
                            "reached": max(abs(e) for e in sbest["err_pct"]) <= prof["shear_tolerance_pct"]}
        save_summary()
        pinned = {k: v for k, v in sbest["knobs"].items() if k in prof["angle_shares"]}
    # 6. verification over the seeds at the optimum (with the shear's pinned values), refined
    # along the strongest factor (refine_order) not pinned by the shear, handing over at a bound
    left = [kv for kv in knobs if kv[0] not in pinned]
    rounds, best = refine_angle(study, "verify", dict(params, **pinned), left or knobs[:1],
                                list(dict.fromkeys(report + list(pinned))), target, prof,
                                prof["refine_rounds"] if left else 0, args.jobs,
                                first_may_fail=False)
    summary["verification"] = {"pinned_by_shear": pinned, "angle_knobs": [kv[0] for kv in left],
                               "rounds": rounds, "best": best,
                               "tolerance_pct": prof["angle_tolerance_pct"],
                               "reached": abs(best["error_pct"]) <= prof["angle_tolerance_pct"]}
    pooled = pool_rounds(rounds, best, target)
    if pooled and pooled["x_target"] is not None:
        summary["verification"]["pooled"] = pooled
        log(f"pooled rounds ({pooled['n_runs']} heaps): {pooled['knob']} {pooled['x_target']:.4g} +- "
            f"{pooled['x_target_se']:.2g} (se) meets the target; at the best round the line gives "
            f"{pooled['mean_at_best']:.2f} +- {pooled['ci95_at_best']:.2f} deg "
            f"({pooled['error_pct_at_best']:+.2f} %)")
    heap_png(study, best, best.get("seeds", prof["verify_seeds"])[0], out_dir / "heap.png")
    save_summary()
    if not args.skip_shear:
        # 7. the shear once more at the final values: the refinement moved the angle's knobs
        # (rolling friction strengthens the shear: +50-77 kPa per unit; surface energy, measured
        # the same way, does not: docs/calibration.md)
        check, fin = shear_check(study, "shear_check", shear_base, sbest["knobs"], best["params"],
                                 sigmas, tvec, prof, args.jobs)
        summary["shear_check"] = check
        summary["reached"] = bool(summary["verification"]["reached"] and check["reached"])
        log(f"angle {best['mean']:.2f} deg ({best['error_pct']:+.2f} %), shear check "
            f"{np.round(np.array(check['tau_Pa']) / 1e3, 2)} kPa, err {np.round(check['err_pct'], 2)} %")
        save_summary()
        # 8. coupling rounds (profile "coupling_rounds"): the shear again at the angle's final
        # loose-soil values, then the angle at the shear's new modulus and friction, then the
        # check. The 28 deg study of 2026-12-17 d pinned the shear at the PB centres' rolling
        # friction 0.2; the angle then set 0.239, and the check rose from +1.2 / +4.6 / +0.9 to
        # +6.1 / +9.2 / +1.2 %
        full = {**params, **pinned, **best["params"]}
        report_keys = list(dict.fromkeys(report + list(pinned)))
        rule = prof.get("coupling_rule", "sequential")
        if rule not in ("sequential", "joint"):
            raise ValueError(f"profile: coupling_rule {rule!r} is not 'sequential' or 'joint'")
        if check["reached"] and summary["verification"]["reached"]:
            summary["coupling"] = []
            final = {"angle": best, "shear_check": check, "coupling_rounds": 0, "loops": [],
                     "rule": rule}
        elif rule == "joint":
            # profile "coupling_rule" "joint": both tests in one local model (joint_rounds); it
            # also runs when the check is met but the angle is not, since its solve keeps the
            # shear where the angle's knob moves it
            final = joint_rounds(study, prof, smodel, shear_base, check, full, best,
                                 list(dict.fromkeys(report_keys + list(prof["joint_knobs"]))),
                                 target, args.jobs, summary, save_summary)
        else:
            final = coupling_rounds(study, prof, smodel, fin, shear_base, check, sbest["knobs"],
                                    full, best, left or knobs[:1], report_keys, target, args.jobs,
                                    summary, save_summary)
        best, check = final["angle"], final["shear_check"]
        summary["final"] = final
        summary["reached"] = bool(abs(best["error_pct"]) <= prof["angle_tolerance_pct"]
                                  and check["reached"])
        mc = shear_pngs(study, check, sigmas, tvec, out_dir)
        check["mohr_coulomb"] = mc
        if final["coupling_rounds"]:
            heap_png(study, best, best["seeds"][0], out_dir / "heap.png")
        log(f"final: angle {best['mean']:.2f} deg ({best['error_pct']:+.2f} %), shear "
            f"{np.round(np.array(check['tau_Pa']) / 1e3, 2)} kPa, err {np.round(check['err_pct'], 2)} %")
    summary["calibrated"] = True
    summary["criteria"] = verdict(summary, prof)
    summary["reached"] = all(c["reached"] for c in summary["criteria"].values())
    save_summary()
    log("verdict: " + "; ".join(
        f"{k} {'reached' if c['reached'] else 'NOT reached'} ({c['detail']})"
        for k, c in summary["criteria"].items()))
    log(f"summary -> {out_dir / 'summary.json'}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except batch.STUDY_ERRORS as exc:
        sys.exit(batch.report_error(exc))
