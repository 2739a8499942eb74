#!/usr/bin/python3
"""Benchmark of the tillage scene (not a test): throughput, probe overhead, 2 jobs vs 1.

    PYTHONPATH=lib /usr/bin/python3 bench/bench_tillage.py [--profile smoke] [--skip-quick]
                                                         [--skip-parallel] [--duration 0.4]
                                                         [--engine-timing]

Prints
  1. particle-steps per second of the tillage scene at -j1 (aim >= 2.0 M), beside YADE's own
     ``yade --quickperformance`` figure (iterations/s of its 4,428-sphere test, x 4,428);
  2. the overhead of our probes: the same run with probes every ``probe_period`` steps vs
     probes every 100,000 steps (A/B wall time), and the time spent inside the probe callback
     (aim <= 10 %); and the cost of the in-memory checkpoints kept for a rollback;
  3. throughput of 2 simultaneous jobs vs 1 (aim >= 1.8x), beside the same ratio for a
     pure-Python loop (the machine's own scaling). Run this part only on an otherwise idle
     machine (--skip-parallel otherwise);
  4. with --engine-timing, YADE's per-engine timing of one more run (bench/timed_job.py).
Each run is a real job of scripts/sim_tillage.py in a temporary run root, one thread each.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
YADE = ROOT / "scripts" / "yade-quiet"


def job(tmp, desc, cols, wait=True, script=None, env_extra=None):
    table = Path(tmp) / f"{desc}.table"
    table.write_text("description " + " ".join(cols) + "\n" + desc + " " +
                     " ".join(repr(v) for v in cols.values()) + "\n")
    env = dict(os.environ, YADE_BATCH=f"{table}:2", PADDYDEM_RUN_ROOT=str(Path(tmp) / "runs"),
               OMP_NUM_THREADS="1", PADDYDEM_FORCE="1", **(env_extra or {}))
    script = script or ROOT / "scripts" / "sim_tillage.py"
    p = subprocess.Popen(["nice", str(YADE), "--threads=1", "-x", str(script)],
                         env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return (p, Path(tmp) / "runs" / desc / "record.json")


def finish(pr):
    p, rec = pr
    out, _ = p.communicate()
    if not rec.exists():
        sys.exit(f"job failed:\n{out[-3000:]}")
    r = json.loads(rec.read_text())
    if r["status"] != "ok":
        sys.exit(f"job failed: {r['reason']}\n{out[-2000:]}")
    return r["results"]


def quickperformance(cwd):
    """(iterations/s, spheres) of ``yade --quickperformance`` at 1 thread (its SUMMARY line)."""
    try:
        out = subprocess.run(["nice", "yade", "-n", "--threads=1", "--quickperformance"], cwd=cwd,
                             capture_output=True, text=True, timeout=1200).stdout
    except subprocess.TimeoutExpired:
        return None, None, ""
    out = re.sub(r"\x1b\[[0-9;]*m", "", out)
    m = re.search(r"(\d+)\s+spheres,\s*calculation velocity=\s*([0-9.eE+-]+)\s*iter/sec", out)
    if m:
        return float(m.group(2)), int(m.group(1)), out
    m = re.findall(r"Performance\s+([0-9.eE+-]+)\s+iter/sec", out)
    return (float(m[-1]) if m else None), None, out


# a fixed amount of pure-Python work (~3 s on this VM): the machine's own 2-process scaling,
# printed beside the scene's, so a low 2-job figure can be told apart from a busy or throttled VM
CPU_REFERENCE = "s = 0\nfor i in range(60_000_000):\n    s += i & 7\n"


def cpu_reference_scaling():
    """(2-process throughput / 1-process throughput, 1-process wall [s]) of CPU_REFERENCE."""
    cmd = [sys.executable, "-c", CPU_REFERENCE]
    t0 = time.time()
    subprocess.run(cmd, check=True)
    t1 = time.time() - t0
    t0 = time.time()
    ps = [subprocess.Popen(cmd) for _ in range(2)]
    for p in ps:
        p.wait()
    return 2 * t1 / (time.time() - t0), t1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--profile", default="smoke")
    ap.add_argument("--duration", type=float, default=0.0, help="simulated time [s] (0 = scene default)")
    ap.add_argument("--skip-quick", action="store_true")
    ap.add_argument("--skip-parallel", action="store_true")
    ap.add_argument("--engine-timing", action="store_true", help="one more run with YADE's engine "
                    "timing (O.timingEnabled): where the wall time goes, engine by engine")
    a = ap.parse_args()
    base = {"profile": a.profile, "seed": 1}
    if a.duration > 0:
        base["duration"] = a.duration
    with tempfile.TemporaryDirectory() as tmp:
        # warm the packing cache (not timed)
        finish(job(tmp, "warm", dict(base, duration=0.02, window_start=0.005)))
        r1 = finish(job(tmp, "probes_on", dict(base)))
        r0 = finish(job(tmp, "probes_off", dict(base, probe_period=1000, traj_period=1.0)))
        ps = r1.get("sphere_steps_per_s", r1["particle_steps_per_s"])
        print(f"tillage scene ({a.profile}): {r1['n_soil']} soil spheres + {r1['n_straw']} straws, "
              f"{r1['n_facets']} facets, {r1['steps']} steps, dt {r1['dt_s']:.3g} s")
        print(f"  particle-steps/s at -j1: {ps / 1e6:.2f} M spheres x steps / wall s of the tillage "
              f"phase (aim >= 2.0 M); per dynamic body {r1['particle_steps_per_s'] / 1e6:.2f} M")
        if not a.skip_quick:
            it, n, _ = quickperformance(tmp)
            if it:
                n = n or 4428
                print(f"  yade --quickperformance: {it:.0f} iter/s x {n} spheres = {it * n / 1e6:.2f} M "
                      "particle-steps/s")
            else:
                print("  yade --quickperformance: no figure parsed")
        ovh_ab = (r1["wall_tillage_s"] - r0["wall_tillage_s"]) / r0["wall_tillage_s"] * 100
        ovh_in = r1["probe_cost_s"] / r1["wall_tillage_s"] * 100
        print(f"  probe overhead: A/B {ovh_ab:+.1f} % of wall time, inside callback {ovh_in:.1f} % "
              "(aim <= 10 %)")
        if r1.get("checkpoints_n"):
            print(f"  checkpoints for rollback (unstable_rollback): {r1['checkpoints_n']} saves, "
                  f"{r1['checkpoint_cost_s']:.2f} s = "
                  f"{100 * r1['checkpoint_cost_s'] / r1['wall_tillage_s']:.1f} % of the tillage phase")
        if a.engine_timing:
            tj = Path(tmp) / "timing.json"
            finish(job(tmp, "timed", dict(base), script=ROOT / "bench" / "timed_job.py",
                       env_extra={"PADDYDEM_TIMING_OUT": str(tj)}))
            rows = json.loads(tj.read_text())
            total = sum(r["time_s"] for r in rows) or 1.0
            print("  engine timing (YADE O.timingEnabled; settling and tillage together):")
            for r in sorted(rows, key=lambda r: -r["time_s"]):
                print(f"    {r['engine']:<28} {r['count']:>8} calls {r['time_s']:>9.2f} s "
                      f"{100 * r['time_s'] / total:5.1f} %")
        if not a.skip_parallel:
            t0 = time.time()
            finish(job(tmp, "single", dict(base)))
            t1 = time.time() - t0
            t0 = time.time()
            ps2 = [job(tmp, f"par{k}", dict(base)) for k in range(2)]
            for p in ps2:
                finish(p)
            t2 = time.time() - t0
            print(f"  2 jobs on 2 cores: {2 * t1 / t2:.2f} x the throughput of 1 (aim >= 1.8x; "
                  f"1 job {t1:.1f} s, 2 jobs {t2:.1f} s)")
            ref, tr = cpu_reference_scaling()
            print(f"  machine reference (pure-Python loop, same 1 vs 2 processes): {ref:.2f} x "
                  f"(1 process {tr:.1f} s); below ~1.9x the machine, not the scene, limits the above")


if __name__ == "__main__":
    main()
