"""Monte Carlo of the calibration's search rules on synthetic noisy responses (no YADE).

Usage: /usr/bin/python3 scripts/mc_refinement_rules.py [--angle-studies N] [--shear-studies N]

Produces the numbers quoted in docs/calibration.md ("Refinement rule", "Shear rounds"):

* **angle**: ``refine_rule`` "bracket" against "pooled" on one knob, with the synthetic
  refinement of tests/unit/test_calibration_refine.py (true slope 2.67 deg per J/m2, 1.6 deg per
  heap, 4 seeds, 7 rounds, a start off by ~1 deg). Column ``rms_true_err_deg``: RMS over the
  studies of the true angle error [deg] at the chosen (best) round.
* **shear**: ``shear_rule`` "offset" against "mean_offset" with the study's own ``stage_shear``
  (scripts/study_calibration.py, its ``run_rows`` replaced by the true strength times a
  Gaussian scatter of 8 / 3.8 / 3.5 % at 50 / 100 / 150 kPa, the scatter measured over seeds).
  The true strength is the bilinear model in (log young_scale, friction) through the mean of the
  frozen 26 and 28 deg studies' factorial corners, optionally bent by ``curvature`` (x (1 + k
  (log young_scale - log 3.9)^2): 0.3 puts the centre ~6 % below the corners, as the frozen rounds
  sat 2-6 % below). Columns: ``median_true_max_err_pct`` / ``mean_true_max_err_pct``, the true
  largest error over the stresses [%] at the chosen round; ``at_box_edge``: share whose chosen
  knobs lie on the factorial's edge.
"""
import argparse
import importlib.util
import json
import math
import random
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "lib"))
sys.path.insert(0, str(ROOT / "tests" / "unit"))
from paddydem import paths  # noqa: E402
import test_calibration_refine as angle_mc  # noqa: E402

FROZEN = ["standard_2026-12-17b_a26_shear_first", "standard_2026-12-17b_a28_shear_first"]
SHEAR_SCATTER = (0.08, 0.038, 0.035)      # sd / mean of one run at 50 / 100 / 150 kPa


def angle_table(n):
    rows = []
    for slope_error in (0.5, 1.0, 2.0):
        for rule in ("bracket", "pooled"):
            errs = []
            for i in range(n):
                x0 = angle_mc.ROOT + random.Random(10_000 + i).gauss(0.0, 0.4)
                best_x, _ = angle_mc.noisy_refinement(rule, random.Random(i), x0,
                                                      angle_mc.SLOPE * slope_error)
                errs.append(angle_mc.SLOPE * (best_x - angle_mc.ROOT))
            rows.append({"model_slope_x": slope_error, "rule": rule,
                         "rms_true_err_deg": math.sqrt(sum(e * e for e in errs) / n)})
    return rows


def load_study():
    spec = importlib.util.spec_from_file_location("study_calibration",
                                                  ROOT / "scripts" / "study_calibration.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.log = lambda *a, **k: None
    return mod


def true_strength_model():
    """Bilinear strengths [Pa] per stress through the frozen studies' mean corners."""
    corners = {}
    for name in FROZEN:
        s = json.loads((paths.DATA / "calibration" / name / "summary.json").read_text())
        for h in s["shear"]["history"][:4]:
            key = (h["knobs"]["young_scale"], h["knobs"]["friction_ss"])
            corners.setdefault(key, []).append(h["tau_Pa"])
        targets = {float(k): v for k, v in s["target_shear_Pa"].items()}
    P = np.array([[1, math.log(a), b, math.log(a) * b] for a, b in corners])
    Y = np.array([np.mean(v, axis=0) for v in corners.values()])
    return np.linalg.solve(P, Y), targets


def shear_table(n, curvatures=(0.0, 0.3)):
    mod = load_study()
    coef, targets = true_strength_model()
    sigmas = sorted(targets)
    tvec = np.array([targets[s] for s in sigmas])
    prof = json.loads((paths.DATA / "calibration" / "profiles.json").read_text())["standard"]
    (k1, r1), (k2, r2) = list(prof["shear_knobs"].items())
    rows = []
    for curv in curvatures:
        def truth(ys, f):
            la = math.log(ys)
            return (np.array([1, la, f, la * f]) @ coef) * (1 + curv * (la - math.log(3.9)) ** 2)
        for rule in ("offset", "mean_offset"):
            errs, edge = [], 0
            for i in range(n):
                rng = random.Random(i)

                def fake_run_rows(scene, study, stage, rows_, jobs):
                    out = []
                    for r in rows_:
                        j = sigmas.index(r["normal_stress"])
                        tau = truth(r[k1], r[k2])[j] * (1 + rng.gauss(0.0, SHEAR_SCATTER[j]))
                        out.append({"description": r["description"], "r.tau_strength_Pa": tau})
                    return pd.DataFrame(out)
                mod.run_rows = fake_run_rows
                best, *_ = mod.stage_shear("mc", {"seed": 1}, dict(prof, shear_rule=rule),
                                           targets, 1)
                kn = best["knobs"]
                errs.append(float(np.max(np.abs(100 * (truth(kn[k1], kn[k2]) - tvec) / tvec))))
                edge += kn[k1] in r1 or kn[k2] in r2
            rows.append({"curvature": curv, "rule": rule,
                         "median_true_max_err_pct": float(np.median(errs)),
                         "mean_true_max_err_pct": float(np.mean(errs)), "at_box_edge": edge / n})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--angle-studies", type=int, default=4000)
    ap.add_argument("--shear-studies", type=int, default=300)
    args = ap.parse_args(argv)
    print(pd.DataFrame(angle_table(args.angle_studies)).to_string(index=False,
                                                                 float_format="%.3f"))
    print()
    print(pd.DataFrame(shear_table(args.shear_studies)).to_string(index=False,
                                                                 float_format="%.2f"))


if __name__ == "__main__":
    main()
