"""Seed spread behind the bounds of ``tests/scenes/test_shear.py::test_cohesion_raises_intercept_not_slope``.

The test's scene (box 50 x 30 mm, ``young_scale`` 4, 0.08 m/s) sheared at 50 / 100 / 150 kPa with
weak (1 Pa) and strong (300 kPa) bonds, on packing seeds 1-4; per seed the Mohr-Coulomb line of
the peaks for each bond strength, and the changes the test bounds: the intercept's gain dc [kPa],
the friction angle's change dphi [deg], and the relative changes of the intercept and the slope
(tan phi). Prints one line a seed; ``shear_cohesion_seeds.txt`` (next to this script) is its
output at the commit that set the bounds.

Run (about 5 min on 2 cores; 24 real YADE runs through yade-batch, in a temporary folder):
    PYTHONPATH=lib /usr/bin/python3 tests/reference/shear_cohesion_seeds.py [--seeds 1 2 3 4]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "lib"))

from paddydem import calibration, parameters, tables  # noqa: E402

# the test's BASE, seeds varied
BASE = {"box_width": 0.05, "half_height": 0.015, "shear_speed": 0.08, "max_disp_frac": 0.08,
        "young_scale": 4.0}
BONDS = {"weak": 1.0, "strong": 3e5}
SIGMAS = (50e3, 100e3, 150e3)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    a = ap.parse_args(argv)
    rows = [dict(BASE, description=f"{kind}_{int(s / 1e3)}_s{seed}", seed=seed, normal_stress=s,
                 bond_strength=bs)
            for seed in a.seeds for kind, bs in BONDS.items() for s in SIGMAS]
    cols = ["description"] + sorted({k for r in rows for k in r} - {"description"})
    d = parameters.defaults("shear")
    rows = [dict({c: d.get(c) for c in cols}, **r) for r in rows]
    with tempfile.TemporaryDirectory() as tmp:
        table = Path(tmp) / "cohesion.table"
        tables.write(table, cols, rows, overwrite=True)
        env = dict(os.environ, PYTHONPATH=str(ROOT / "lib"), OMP_NUM_THREADS="1",
                   PADDYDEM_OUT=str(Path(tmp) / "out"))
        subprocess.run([sys.executable, "-m", "paddydem.batch", "shear", str(table), "--study",
                        "cohesion", "-j", "2"], env=env, check=True, capture_output=True)
        runs = Path(tmp) / "out" / "cohesion" / "runs"
        recs = {p.name: json.loads((p / "record.json").read_text()) for p in runs.iterdir()
                if (p / "record.json").exists()}
    print("seed  c_weak[kPa] phi_weak[deg]  c_strong[kPa] phi_strong[deg]  dc[kPa] dphi[deg] "
          "rel_c rel_slope")
    for seed in a.seeds:
        mc = {}
        for kind in BONDS:
            rr = [recs[f"{kind}_{int(s / 1e3)}_s{seed}"] for s in SIGMAS]
            if any(r["status"] != "ok" for r in rr):
                sys.exit(f"seed {seed} {kind}: a run failed: {[r['reason'] for r in rr]}")
            mc[kind] = calibration.mohr_coulomb([r["results"]["sigma_mean_Pa"] for r in rr],
                                                [r["results"]["tau_peak_Pa"] for r in rr])
        w, s = mc["weak"], mc["strong"]
        rel_c = (s["c_Pa"] - w["c_Pa"]) / abs(w["c_Pa"])
        rel_slope = abs(s["tan_phi"] - w["tan_phi"]) / w["tan_phi"]
        print(f"{seed:4d}  {w['c_Pa'] / 1e3:11.1f} {w['phi_deg']:13.1f}  {s['c_Pa'] / 1e3:13.1f} "
              f"{s['phi_deg']:15.1f}  {(s['c_Pa'] - w['c_Pa']) / 1e3:7.1f} "
              f"{s['phi_deg'] - w['phi_deg']:+9.1f} {rel_c:5.2f} {rel_slope:9.2f}")


if __name__ == "__main__":
    main()
