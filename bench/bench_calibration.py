"""Throughput of the calibration scenes: particle-steps per second and wall time.

    PYTHONPATH=lib python3 bench/bench_calibration.py [--repeat 1] [--quick]
        [--profile standard [--young-scale 3.93]]

Runs the 'repose' scene (defaults: 20 mm soil, lifted cylinder, ~270 spheres) and the 'shear'
scene (defaults: 5 mm scaled soil, 60 mm box, 100 kPa; --quick: 50 mm box, shorter shear) one at a
time at one thread through ``scripts/yade-quiet -x scripts/sim_<scene>.py`` (the job path of a
study), into a temporary run root, and prints one line per run: particles, steps, wall time [s],
particle-steps/s (scene time only, from the run record) and the physical result. ``--profile``
takes the heap and shear box of a calibration profile (``data/calibration/profiles.json``) instead,
``--young-scale`` the soil modulus factor of both (the standard study pins ~x4 with the shear; the
time step shrinks as 1/sqrt of it). Never run it beside another YADE process if the numbers are to
mean anything.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "lib"))
from paddydem import parameters, tables  # noqa: E402

CASES = {
    "repose": {"seed": 1},
    "shear": {"seed": 1, "normal_stress": 100e3},
}
QUICK = {"shear": {"box_width": 0.05, "half_height": 0.0125, "shear_speed": 0.08,
                   "max_disp_frac": 0.08}}


def run_case(scene, values, tmp, name):
    cols = ["description"] + sorted(values)
    table = Path(tmp) / f"{name}.table"
    tables.write(table, cols, [dict(values, description=name)], overwrite=True)
    env = dict(os.environ, OMP_NUM_THREADS="1", PADDYDEM_RUN_ROOT=str(Path(tmp) / "runs"),
               YADE_BATCH=f"{table}:2", PADDYDEM_FORCE="1",
               PYTHONPATH=str(ROOT / "lib"))
    t0 = time.time()
    proc = subprocess.run([str(ROOT / "scripts" / "yade-quiet"), "-j1", "-x",
                           str(ROOT / "scripts" / f"sim_{scene}.py")], env=env,
                          capture_output=True, text=True)
    wall = time.time() - t0
    rec = json.loads((Path(tmp) / "runs" / name / "record.json").read_text())
    if rec["status"] != "ok":
        raise SystemExit(f"{name} failed: {rec['reason']}\n{proc.stderr[-2000:]}")
    return rec["results"], wall


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--profile", default=None, help="smoke | standard | paper: the scenes of that "
                    "calibration profile")
    ap.add_argument("--young-scale", type=float, default=None, help="soil modulus factor [-]")
    args = ap.parse_args(argv)
    cases = {k: dict(v) for k, v in CASES.items()}
    if args.profile:
        prof = json.loads((ROOT / "data" / "calibration" / "profiles.json").read_text())[args.profile]
        for scene in cases:
            cases[scene].update(prof[scene])
    if args.young_scale is not None:
        for scene in cases:
            cases[scene]["young_scale"] = args.young_scale
    with tempfile.TemporaryDirectory() as tmp:
        print("scene   run  particles   steps   scene_wall_s  process_wall_s  particle_steps/s  result")
        for scene, vals in cases.items():
            vals = dict(vals, **(QUICK.get(scene, {}) if args.quick else {}))
            parameters.validate_values(scene, vals)
            for k in range(args.repeat):
                res, wall = run_case(scene, vals, tmp, f"{scene}{k}")
                out = (f"angle {res['angle_deg']:.2f} deg" if scene == "repose"
                       else f"tau_peak {res['tau_peak_Pa'] / 1e3:.1f} kPa")
                print(f"{scene:7s} {k:3d}  {res['n_particles']:9d}  {res['steps']:6d}  "
                      f"{res['wall_s']:12.1f}  {wall:14.1f}  {res['particle_steps_per_s']:16.0f}  {out}")


if __name__ == "__main__":
    main()
