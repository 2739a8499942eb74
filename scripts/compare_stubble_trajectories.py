"""Stubble trajectories of a tillage run against recorded ones (seed 000, part 3): burial scenario
of every trajectory and Spearman rank correlation per recorded trajectory.

    /usr/bin/python3 scripts/compare_stubble_trajectories.py out/<study>/runs/<run> REC.csv [REC.csv ...]
        [--throw-height 0.05] [--bury-depth 0.01] [--out DIR]

A recorded trajectory is a CSV with columns t, x, z (or t_s/t_ms, x_m/x_mm/x_cm, z_m/z_mm/z_cm),
x along travel in the bin frame and z the height, with the original soil surface at the run's
``surface_height_m`` (record.json). Every simulated stubble is classified (carried / thrown /
not_buried, ``paddydem.trajectories``); each recorded trajectory is paired with the simulated one
of the same scenario that ranks best (seed 000 reports one rho per scenario: 0.91 and 0.84).
Writes ``trajectory_comparison.csv``, ``trajectory_scenarios.csv`` and ``fig_trajectories.png`` in
the run folder (or ``--out``).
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
    ap.add_argument("--out", default=None, help="output folder (default: the run folder)")
    args = ap.parse_args(argv)
    run = Path(args.run)
    try:
        rec_path = run / "record.json"
        if not rec_path.exists():
            raise ValueError(f"{rec_path}: missing (give a tillage run folder)")
        results = json.loads(rec_path.read_text())["results"]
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
        recorded = {Path(p).stem: trajectories.load_recording(p) for p in args.recorded}
    except (ValueError, FileNotFoundError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    kw = dict(throw_height=args.throw_height, bury_depth=args.bury_depth)
    scen = pd.DataFrame([{"stubble": k, "scenario": trajectories.classify(v, z_surface, **kw),
                          **trajectories.features(v, z_surface)} for k, v in sim.items()])
    comp = trajectories.compare_scenarios(sim, recorded, z_surface, **kw)
    out = Path(args.out) if args.out else run
    out.mkdir(parents=True, exist_ok=True)
    tables.atomic_write_text(out / "trajectory_scenarios.csv", scen.to_csv(index=False))
    tables.atomic_write_text(out / "trajectory_comparison.csv", comp.to_csv(index=False))
    fig, axes = plots.figure(ncols=len(recorded), width=3.4, height=2.6)
    for ax, (_, row) in zip(axes[0], comp.iterrows()):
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
              f"(x {row['rho_x']:.3f}, z {row['rho_z']:.3f}, n {row['n']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
