"""The calibration driver's logic end to end, without YADE: scripts/study_calibration.py with its
``run_rows`` replaced by closed-form responses.

This tests the study's bookkeeping and search (PB -> steepest ascent -> BBD -> solve -> angle
shear knobs at the optimum -> angle verification and refinement at the shear's values -> final
shear check), not physics: the
responses below are made-up smooth functions, chosen so that a correct driver can reach both
targets. The physics of the heap and the shear box is tested with real scenes in tests/scenes.
"""
import json
import math

import pandas as pd
import pytest

from paddydem import paths


def angle_of(p):
    # [deg] rises with surface energy and rolling, a little with soil-steel rolling; soil-soil
    # friction lowers it slightly (as the PB screening found); a seed adds a small scatter
    jag = 0.3 * math.sin(7.0 * p["seed"])
    return (14.0 + 2.0 * p["surface_energy"] + 25.0 * p["rolling_ss"] + 20.0 * p["rolling_sw"]
            - 3.0 * p["friction_ss"] - 0.5 * math.log(p.get("young_scale", 1.0)) + jag)


def tau_of(p):
    # [Pa] Mohr-Coulomb line: the soil modulus (by its log) sets most of the slope, friction
    # the intercept and some slope; surface energy adds a little (as the scenes measured)
    tan_phi = 0.1 + 0.2 * math.log(p.get("young_scale", 1.0)) + 0.1 * p["friction_ss"]
    cohesion = 5e3 + 25e3 * p["friction_ss"] + 1e3 * p.get("surface_energy", 0.0)
    return cohesion + p["normal_stress"] * tan_phi


@pytest.fixture
def study(load_script, monkeypatch, tmp_path):
    mod = load_script("study_calibration")
    monkeypatch.setattr(paths, "OUT", tmp_path)
    calls = []

    def fake_run_rows(scene, study, stage, rows, jobs):
        calls.append((scene, stage, len(rows)))
        out = []
        for r in rows:
            if scene == "repose":
                out.append({"description": r["description"], "r.angle_deg": angle_of(r)})
            else:
                tau = tau_of(r)
                d = tmp_path / f"{study}_{stage}" / "runs" / r["description"]
                d.mkdir(parents=True, exist_ok=True)
                (d / "shear.csv").write_text("u_m,tau_Pa\n0,0\n0.01,%g\n" % tau)
                out.append({"description": r["description"], "r.tau_strength_Pa": tau,
                            "r.tau_peak_Pa": tau})
        return pd.DataFrame(out)
    monkeypatch.setattr(mod, "run_rows", fake_run_rows)
    return mod, calls, tmp_path


def test_angle_and_shear_targets_reached_jointly(study):
    mod, calls, out = study
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "flow"]) == 0
    s = json.loads((out / "flow" / "summary.json").read_text())
    tol = s["verification"]["tolerance_pct"]
    # the made-up strength is linear in log(young_scale) and friction, so the factorial's model in
    # the log coordinate ("shear_knobs_log") hits the targets in its first round
    assert s["shear"]["best"]["round"] == 0, s["shear"]["history"]
    assert max(abs(e) for e in s["shear"]["best"]["err_pct"]) < 0.5
    # the shear pins the soil modulus and soil-soil friction before the angle is verified; the
    # angle is refined on what is left, at the pinned values
    ver = s["verification"]
    assert set(ver["pinned_by_shear"]) <= {"young_scale", "friction_ss"}
    assert ver["pinned_by_shear"]
    assert not set(ver["angle_knobs"]) & set(ver["pinned_by_shear"])
    for k, v in ver["pinned_by_shear"].items():
        assert ver["best"]["params"][k] == v
    assert ver["reached"], ver["rounds"]
    assert abs(ver["best"]["error_pct"]) <= tol
    # the final shear check uses the verified values: every stress within a few % of its target
    chk = s["shear_check"]
    assert max(abs(e) for e in chk["err_pct"]) < 3.0, chk
    assert chk["params"]["surface_energy"] == ver["best"]["params"]["surface_energy"]
    assert s["reached"]
    for name in ("pb_pareto.png", "response_surface.png", "shear_curves.png", "mohr_coulomb.png"):
        assert (out / "flow" / name).stat().st_size > 0
    # order of the stages: the shear factorial (one batch of 4 corners x 3 stresses) before the
    # first angle verification, the check last; no second refinement
    stages = [c[1] for c in calls]
    assert ("shear_f", 12) in [(c[1], c[2]) for c in calls]
    assert stages.index("shear_f") < stages.index("verify0")
    assert stages[-1] == "shear_check"
    assert not any(st.startswith("joint") for st in stages)


def test_a_different_target_moves_the_solution(study):
    mod, _, out = study
    mod.main(["--profile", "standard", "--target-angle", "24", "--study", "t24", "--skip-shear"])
    mod.main(["--profile", "standard", "--target-angle", "30", "--study", "t30", "--skip-shear"])
    a = json.loads((out / "t24" / "summary.json").read_text())["verification"]
    b = json.loads((out / "t30" / "summary.json").read_text())["verification"]
    assert a["reached"] and b["reached"]
    assert a["best"]["mean"] < b["best"]["mean"]
