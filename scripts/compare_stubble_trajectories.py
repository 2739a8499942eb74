"""Stubble trajectories of a tillage run against recorded ones (seed 000, part 3): burial scenario
of every trajectory and Spearman rank correlation per recorded trajectory.

    /usr/bin/python3 scripts/compare_stubble_trajectories.py out/<study>/runs/<run> REC.csv [REC.csv ...]
        [--throw-height 0.05] [--bury-depth 0.01] [--align start|onset|run]
        [--onset-distance 0.01] [--recorded-t0 S] [--recorded-z-origin bin|surface]
        [--recorded-x-frame bin|machine] [--recorded-x-sign 1|-1] [--start-tolerance 0.15] [--out DIR]

A recorded trajectory is a CSV with columns t, x, z, units in the header (t_ms, x [mm], z (cm),
...; ``paddydem.trajectories.load_recordings``), optionally a track column (id, track, stubble,
...) for several stubbles in one file; x along travel and z the height; an empty, NaN or NA
cell of x or z is a frame the tracking lost. By default z is in the
bin frame, with the original soil surface at the run's ``surface_height_m`` (record.json);
``--recorded-z-origin surface`` reads heights measured from the soil surface (as a video is
scaled); ``--recorded-x-frame machine`` reads x seen from the tiller (a camera on the carriage)
and adds the run's forward_speed x time; ``--recorded-x-sign -1`` reads an x that points against
the run's travel (a camera on the other side of the bin). A recording must start where the
simulated stubbles do, on the soil surface: one whose first height lies more than
``--start-tolerance`` [m] (0.15) outside their first heights (with ``--align run``: theirs at
its first time) is refused, naming the likely cause (mm or cm without a unit in the header, or
the wrong z origin); the simulated z is the stubble clump's centre of mass, ~14 mm under the
surface at rest. A recording whose first frames were lost is not checked.

Clocks (``--align``): ``start`` (default) counts both from their first sample, so a video must
start when the run does; ``onset`` matches the times at which each stubble first moves
``--onset-distance`` from where it stood (a video started any time before the strike);
``run`` reads the recorded times as the run's, after adding ``--recorded-t0`` (the run's time
of the video's t = 0). The shift used is written per recording (``t_shift_s``).

Every simulated stubble is classified (carried / thrown / not_buried,
``paddydem.trajectories``); each recorded trajectory is paired with the simulated one of the
same scenario that ranks best (seed 000 reports one rho per scenario: 0.91 and 0.84; the best of
several simulated stubbles is an optimistic pick, more so the more stubbles a run has). Writes,
in the run folder (or ``--out``):

``trajectory_comparison.csv``       per recording: recorded, scenario, simulated (the partner,
                                    empty if none), rho_x, rho_z, rho_xz, n (common time
                                    points), t_shift_s [s], note (why it has no partner),
                                    caveat (what to know about the pairing: it ends in
                                    flight, frames outside the simulated span, a partner that
                                    does not move, x reversed, a clock not from 0;
                                    ``trajectories.caveats``), lost_frames
``trajectory_scenario_summary.csv`` per scenario of the recordings: recordings, paired (with a
                                    partner), rho_xz_mean, rho_xz_min
``trajectory_scenarios.csv``        per simulated stubble: stubble, scenario, rise,
                                    final_depth, back_travel, apex_z [m]
                                    (``trajectories.features``)
``fig_trajectories.png``            each recording beside its partner

A recording without a partner, and every caveat, is also named on stderr; if no recording has a
partner the files are written and the exit status is 1. Bad input: one line on stderr naming the
file and field, exit 2, nothing written. No p-value is given for rho: the frames of a trajectory
are serially correlated (``trajectories.spearman``).
"""
import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))

import pandas as pd  # noqa: E402

from paddydem import plots, tables, trajectories  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", help="a tillage run folder (record.json, stubble_traj.csv)")
    ap.add_argument("recorded", nargs="+", help="recorded trajectory CSV file(s)")
    ap.add_argument("--throw-height", type=float, default=0.05, help="rise that counts as thrown [m]")
    ap.add_argument("--bury-depth", type=float, default=0.01, help="cover that counts as buried [m]")
    ap.add_argument("--recorded-z-origin", choices=("bin", "surface"), default="bin",
                    help="z of the recordings: in the bin frame (default) or from the soil surface")
    ap.add_argument("--recorded-x-frame", choices=("bin", "machine"), default="bin",
                    help="x of the recordings: in the bin frame (a camera fixed to the bin, "
                    "default) or moving with the tiller (a camera on the carriage): the run's "
                    "forward_speed x time is then added")
    ap.add_argument("--recorded-x-sign", type=int, choices=(1, -1), default=1,
                    help="-1: the recordings' x points against the run's travel (x is negated)")
    ap.add_argument("--start-tolerance", type=float, default=0.15,
                    help="how far [m] a recording's first height may lie outside the simulated "
                    "stubbles' first heights (theirs are the clumps' centres of mass)")
    ap.add_argument("--align", choices=trajectories.ALIGN, default="start",
                    help="how the clocks are matched: both from their first sample (default), "
                    "both from their motion onset (a video started any time before the strike), "
                    "or the recorded times are the run's (with --recorded-t0)")
    ap.add_argument("--onset-distance", type=float, default=0.01,
                    help="displacement from the start that marks the motion onset [m] (--align onset)")
    ap.add_argument("--recorded-t0", type=float, default=None,
                    help="the run's time of the recordings' t = 0 [s] (implies --align run)")
    ap.add_argument("--out", default=None, help="output folder (default: the run folder)")
    args = ap.parse_args(argv)
    run = Path(args.run)
    try:
        for name, value in (("--throw-height", args.throw_height), ("--bury-depth", args.bury_depth),
                            ("--onset-distance", args.onset_distance)):
            if not 0.0 < value < 1.0:
                raise ValueError(f"{name} {value}: must be in (0, 1) m")
        if not 0.0 < args.start_tolerance <= 10.0:
            raise ValueError(f"--start-tolerance {args.start_tolerance}: must be in (0, 10] m")
        if args.recorded_t0 is not None:
            if args.align not in ("start", "run"):
                raise ValueError(f"--recorded-t0 puts the recordings on the run's clock: it "
                                 f"cannot go with --align {args.align}")
            args.align = "run"
        out = Path(args.out) if args.out else run
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out {out}: is a file, not a folder")
        rec_path = run / "record.json"
        if not rec_path.exists():
            raise ValueError(f"{rec_path}: missing (give a tillage run folder)")
        try:
            record = json.loads(rec_path.read_text())
        except (OSError, ValueError) as exc:
            raise ValueError(f"{rec_path}: not a run record ({exc})") from None
        results = record.get("results") if isinstance(record, dict) else None
        if not isinstance(results, dict):
            raise ValueError(f"{rec_path}: no 'results' (a run that did not finish?)")
        z_surface = results.get("surface_height_m")
        if z_surface is None:
            raise ValueError(f"{rec_path}: results have no surface_height_m (not a tillage run?)")
        sim = trajectories.load_run(run / "stubble_traj.csv")
        if not sim:
            raise ValueError(f"{run / 'stubble_traj.csv'}: no stubble was tracked (stubble 0?)")
        # a stubble the run took out jammed between the blades (probes.StubbleJam) rode the
        # rotor and then vanished: no trajectory to compare with a recorded one
        jammed = {f"stubble_{int(e['stubble'])}" for e in results.get("stubble_jammed", [])}
        sim = {k: v for k, v in sim.items() if k not in jammed}
        if not sim:
            raise ValueError(f"{run}: every tracked stubble jammed ({len(jammed)})")
        z0 = float(z_surface) if args.recorded_z_origin == "surface" else 0.0
        v = None
        if args.recorded_x_frame == "machine":
            v = (record.get("params") or {}).get("forward_speed")
            if v is None:
                raise ValueError(f"{rec_path}: params have no forward_speed (needed for "
                                 "--recorded-x-frame machine)")
        recorded = {}
        for p in args.recorded:
            for name, tr in trajectories.load_recordings(p, z_origin=z0).items():
                if name in recorded:
                    raise ValueError(f"{p}: trajectory name {name!r} given twice (rename a file)")
                # on the run's clock a recording may start mid-flight: checked against the
                # simulated heights at its first time
                at = (float(tr["t"].iloc[0]) + (args.recorded_t0 or 0.0)
                      if args.align == "run" else None)
                problem = trajectories.start_height_problem(
                    sim, tr, float(z_surface), args.recorded_z_origin == "surface",
                    args.start_tolerance, at_time=at)
                if problem:
                    raise ValueError(f"{p}: {name}: {problem} (or widen --start-tolerance)")
                if args.recorded_t0 is not None:
                    tr = tr.assign(t=tr["t"] + args.recorded_t0)
                    tr.attrs["t_first"] += args.recorded_t0
                if args.recorded_x_sign == -1:
                    tr = tr.assign(x=-tr["x"])
                if v is not None:
                    # the tiller moves at +v along x: a position seen from it is x - v t
                    tr = tr.assign(x=tr["x"] + float(v) * (tr["t"] - trajectories.clock_start(tr)))
                recorded[name] = tr
    except (ValueError, FileNotFoundError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    kw = dict(throw_height=args.throw_height, bury_depth=args.bury_depth)
    scen = pd.DataFrame([{"stubble": k, "scenario": trajectories.classify(v, z_surface, **kw),
                          **trajectories.features(v, z_surface)} for k, v in sim.items()])
    comp = trajectories.compare_scenarios(sim, recorded, z_surface, align=args.align,
                                          onset_distance=args.onset_distance, **kw)
    comp["lost_frames"] = [int(recorded[r].attrs.get("lost_frames", 0)) for r in comp["recorded"]]
    by_scenario = comp.groupby("scenario").agg(recordings=("recorded", "size"),
                                               paired=("simulated", "count"),
                                               rho_xz_mean=("rho_xz", "mean"),
                                               rho_xz_min=("rho_xz", "min")).reset_index()
    out.mkdir(parents=True, exist_ok=True)
    tables.atomic_write_text(out / "trajectory_scenarios.csv", scen.to_csv(index=False))
    tables.atomic_write_text(out / "trajectory_comparison.csv", comp.to_csv(index=False))
    tables.atomic_write_text(out / "trajectory_scenario_summary.csv",
                             by_scenario.to_csv(index=False))
    ncols = min(4, len(recorded))
    nrows = -(-len(recorded) // ncols)
    fig, axes = plots.figure(ncols=ncols, nrows=nrows, width=3.4, height=2.6)
    for ax in axes.ravel()[len(recorded):]:
        ax.set_visible(False)
    for ax, (_, row) in zip(axes.ravel(), comp.iterrows()):
        r = recorded[row["recorded"]]
        ax.plot(r["x"], r["z"], "o-", ms=2, lw=0.8, color=plots.COLOURS["paper"], label="recorded")
        if isinstance(row["simulated"], str):
            s = sim[row["simulated"]]
            ax.plot(s["x"], s["z"], lw=0.8, color=plots.COLOURS["sim"],
                    label=f"{row['simulated']} (rho {row['rho_xz']:.2f})")
        ax.axhline(z_surface, color=plots.COLOURS["grey"], lw=0.6, ls="--")
        ax.set_title(f"{row['recorded']}: {row['scenario']}", fontsize=8)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.legend(fontsize=6)
    plots.save(fig, out / "fig_trajectories.png")
    counts = scen["scenario"].value_counts().to_dict()
    print(f"[trajectories] {len(sim)} simulated stubbles: {counts}"
          + (f"; {len(jammed)} jammed between the blades, left out" if jammed else ""))
    for _, row in comp.iterrows():
        print(f"   {row['recorded']}: {row['scenario']}, best {row['simulated']}, rho_xz {row['rho_xz']:.3f} "
              f"(x {row['rho_x']:.3f}, z {row['rho_z']:.3f}, n {row['n']}"
              + (f", {row['lost_frames']} lost frames left out" if row["lost_frames"] else "") + ")")
        if row["note"]:
            print(f"warning: {row['recorded']}: not paired: {row['note']}", file=sys.stderr)
        if row["caveat"]:
            print(f"warning: {row['recorded']}: {row['caveat']}", file=sys.stderr)
    for _, row in by_scenario.iterrows():
        print(f"   scenario {row['scenario']}: {row['recordings']} recording(s), {row['paired']} "
              f"paired, mean rho_xz {row['rho_xz_mean']:.3f}")
    if not comp["simulated"].notna().any():
        print(f"error: none of the {len(comp)} recording(s) pairs with a simulated stubble "
              f"(trajectory_comparison.csv in {out} says why)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
