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

import numpy as np
import pandas as pd
import pytest

from paddydem import paths


#: [deg] amplitude of the made-up heap's seed scatter
JAG = 0.3


def angle_of(p):
    # [deg] rises with surface energy and rolling, a little with soil-steel rolling; soil-soil
    # friction lowers it slightly (as the PB screening found); a seed adds a small scatter
    jag = JAG * math.sin(7.0 * p["seed"])
    return (14.0 + 2.0 * p["surface_energy"] + 25.0 * p["rolling_ss"] + 20.0 * p["rolling_sw"]
            - 3.0 * p["friction_ss"] - 0.5 * math.log(p.get("young_scale", 1.0)) + jag)


#: [Pa per unit of rolling_ss above the PB centre 0.2] a rolling term in the made-up strength;
#: 0 in most tests (test_coupling_rounds_bring_the_shear_back sets it)
ROLLING_GAIN = 0.0

#: [-] amplitude of a factor per packing seed on the made-up strength (sin(5 seed): seed 1
#: -0.96, 2 -0.54, 3 +0.65, 4 +0.91 of it); 0 in most tests
PACKING = 0.0


#: [Pa per J/m2] surface energy's term in the made-up strength: the scenes measured +0.10 +-
#: 0.09 kPa per J/m2 at 50 kPa (data/calibration/shear_surface_energy_standard_2026-12-17d)
SE_GAIN = 100.0


def tau_of(p):
    # [Pa] Mohr-Coulomb line: the soil modulus (by its log) sets most of the slope, friction
    # the intercept and some slope; surface energy adds a little (SE_GAIN)
    tan_phi = 0.1 + 0.2 * math.log(p.get("young_scale", 1.0)) + 0.1 * p["friction_ss"]
    cohesion = 5e3 + 25e3 * p["friction_ss"] + SE_GAIN * p.get("surface_energy", 0.0)
    return ((cohesion + p["normal_stress"] * tan_phi + ROLLING_GAIN * (p.get("rolling_ss", 0.2) - 0.2))
            * (1.0 + PACKING * math.sin(5.0 * p["seed"])))


def with_profile(mod, monkeypatch, out, **changes):
    """The driver reads a copy of data/calibration with the standard profile's ``changes``."""
    import shutil
    cal = out / "cal"
    shutil.copytree(mod.CAL, cal, ignore=shutil.ignore_patterns("standard_*", "dt_check_*", "*_2026-*"))
    prof = json.loads((cal / "profiles.json").read_text())
    prof["standard"].update(changes)
    (cal / "profiles.json").write_text(json.dumps(prof))
    monkeypatch.setattr(mod, "CAL", cal)


@pytest.fixture
def study(load_script, monkeypatch, tmp_path):
    mod = load_script("study_calibration")
    monkeypatch.setattr(paths, "OUT", tmp_path)
    calls = []

    def fake_run_rows(scene, study, stage, rows, jobs):
        calls.append((scene, stage, len(rows), study, sorted({r["seed"] for r in rows})))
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
    # ... and says so before the rounds: the corners' model reaches the targets in the box
    assert s["shear"]["model_reach"]["max_err_pct"] < 0.5
    # the shear pins the soil modulus and soil-soil friction before the angle is verified; the
    # angle is refined on what is left, at the pinned values
    ver = s["verification"]
    # (and, profile "shear_held", soil-soil rolling friction at the value the shear ran)
    assert set(ver["pinned_by_shear"]) == {"young_scale", "friction_ss", "rolling_ss"}
    assert ver["pinned_by_shear"]["rolling_ss"] == s["shear"]["held"]["rolling_ss"]
    # the made-up angle is smooth, so its BBD is significant and orders the refinement's knobs
    assert s["bbd"]["p_model"] < 0.05 and s["bbd"]["refine_order_from"] == "bbd"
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
    # profile "shear_pins_first": the shear right after the PB, shared by every target angle of
    # the profile; the angle's DOE then runs at the pinned values over the factors left free,
    # its direction taken from the centre run there
    assert stages.index("pb") < stages.index("shear_f") < stages.index("sa_centre") \
        < stages.index("sa") < stages.index("bbd")
    assert {c[3] for c in calls if c[1].startswith("shear_") and c[1] != "shear_check"} \
        == {"calib_standard"}
    assert s["shear"]["order"] == "first"
    kept = {f["name"] for f in s["bbd"]["factors"]}
    assert not kept & set(ver["pinned_by_shear"])
    assert s["steepest"]["direction_from"]["seeds"] == [1, 2]
    for r in s["steepest"]["path"]:
        for k, v in ver["pinned_by_shear"].items():
            assert r[k] == v


def test_coupling_rounds_bring_the_shear_back(study, monkeypatch):
    # the strength now rises with soil-soil rolling (as the scenes measured: +50-77 kPa per
    # unit), and the shear ran at the PB centre 0.2: where the angle sets another rolling
    # friction, the first check misses. The coupling rounds run the shear again at the angle's
    # values, then the angle at the new modulus and friction, then the check
    import sys
    monkeypatch.setattr(sys.modules[__name__], "ROLLING_GAIN", 1e5)
    mod, calls, out = study
    # (shear_held empty: the angle's DOE moves rolling friction, as before 2026-12-21 b)
    with_profile(mod, monkeypatch, out, coupling_rule="sequential", shear_held=[])
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "cpl"]) == 0
    s = json.loads((out / "cpl" / "summary.json").read_text())
    first = s["shear_check"]
    rolling = s["verification"]["best"]["params"]["rolling_ss"]
    assert abs(rolling - 0.2) > 0.01
    assert not first["reached"], first
    loops = s["coupling"]
    assert loops and "shear_check" in loops[-1]
    fin = s["final"]
    assert fin["shear_check"] == loops[-1]["shear_check"]
    assert max(map(abs, fin["shear_check"]["err_pct"])) < max(map(abs, first["err_pct"]))
    assert fin["shear_check"]["reached"] and s["reached"], fin
    assert abs(fin["angle"]["error_pct"]) <= s["verification"]["tolerance_pct"]
    # the new knobs come from the check's miss, and the angle is verified at them
    new = loops[0]["shear"]["best"]["knobs"]
    assert new != s["shear"]["best"]["knobs"]
    for k, v in new.items():
        assert fin["angle"]["params"][k] == v
    # the shear-neutral knob (surface energy) first
    assert loops[0]["verification"]["angle_knobs"][0] == "surface_energy"
    stages = [c[1] for c in calls]
    i = stages.index("shear_check")
    assert stages[i + 1:i + 3] == ["shear_c1v0", "verify_c1r0"]
    # the checks on the profile's seeds, the coupling's next on the next block, none of them
    # the shear rounds' runs again
    seeds = {c[1]: c[4] for c in calls}
    panel = json.loads((mod.CAL / "profiles.json").read_text())["standard"]["shear_check_seeds"]
    assert seeds["shear_check"] == panel and seeds["shear_check_c1"] == mod.round_seeds(panel, 1)
    assert fin["shear_check"]["seeds"] == mod.round_seeds(panel, len(loops))
    assert stages[-1] == f"shear_check_c{len(loops)}"
    # the shared shear stage is not run again: the coupling's shear is per study
    assert {c[3] for c in calls if c[1].startswith("shear_c")} == {"cpl"}


def test_joint_rule_solves_both_tests_in_one_model(study, monkeypatch):
    # the standard profile's rule: the same rolling-coupled strength as above; the first check
    # misses, and one local model of both tests (a 4-point design around the check's point,
    # then solve-and-verify rounds, heaps on fresh seeds, the shear on the check's packings)
    # meets both at one point. Each packing (seed) makes the strength 3-5 % stronger or weaker
    # wherever it runs, and the shear stage ran on seed 1 (-5.8 %): the model's packing factors
    # carry that. Without the heap's seed scatter the responses are planes (in the log of the
    # modulus) times the packing factor, so the model's first solution is the answer: one round
    import sys
    monkeypatch.setattr(sys.modules[__name__], "ROLLING_GAIN", 1e5)
    monkeypatch.setattr(sys.modules[__name__], "PACKING", 0.06)
    monkeypatch.setattr(sys.modules[__name__], "JAG", 0.0)
    mod, calls, out = study
    # the angle's DOE moves rolling friction (shear_held empty), and the shear's rounds run on
    # seed 1 (shear_round_seeds absent), as before 2026-12-21 b: the first check misses
    with_profile(mod, monkeypatch, out, shear_held=[], shear_round_seeds=None)
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "jnt"]) == 0
    s = json.loads((out / "jnt" / "summary.json").read_text())
    prof = json.loads((mod.CAL / "profiles.json").read_text())["standard"]
    assert prof["coupling_rule"] == "joint"
    first = s["shear_check"]
    assert not first["reached"], first
    cpl = s["coupling"]
    assert cpl["rule"] == "joint" and len(cpl["design"]["corners"]) == 4
    assert cpl["design"]["n_heaps"] == 4 * len(prof["joint_corner_seeds"])
    assert cpl["design"]["n_shear_runs"] == 12
    fin = s["final"]
    assert fin["rule"] == "joint" and fin["coupling_rounds"] == len(cpl["loops"]) == 1
    assert s["reached"], fin
    assert fin["score"] <= 1
    assert abs(fin["angle"]["error_pct"]) <= prof["angle_tolerance_pct"]
    assert max(map(abs, fin["shear_check"]["err_pct"])) <= prof["shear_tolerance_pct"]
    # the shear and the heap ran at one point: the check's loose-soil values are the angle's
    for k in ("rolling_ss", "friction_ss"):
        assert fin["shear_check"]["params"][k] == fin["angle"]["params"][k]
    assert fin["shear_check"]["knobs"]["young_scale"] == fin["angle"]["params"]["young_scale"]
    # the made-up responses are planes in the knobs (log of the modulus): the fits find their
    # slopes (the angle's -3 per unit friction, 25 per unit rolling, -0.5 per log modulus)
    slopes = cpl["loops"][0]["fits"]["angle"]["slopes"]
    assert abs(slopes["friction_ss"] + 3.0) < 0.5 and abs(slopes["rolling_ss"] - 25.0) < 3.0
    assert abs(slopes["young_scale"] + 0.5) < 0.5
    # the shear's local correction: 1e5 Pa per unit rolling at every stress (a slope of the
    # log, read at seed 1's strength at the check's point), and each packing's factor against
    # seed 1's
    fs = cpl["loops"][0]["fits"]["shear"]
    p1 = 1 + 0.06 * math.sin(5.0)
    m = np.mean([1 + 0.06 * math.sin(5.0 * sd) for sd in first["seeds"]])
    for b, t in zip(fs["slopes"], first["tau_Pa"]):
        # (the log's slope of an additive truth changes over the corners by +-20 %: second
        # order)
        assert b["rolling_ss"] * t / m * p1 == pytest.approx(1e5, rel=0.1)
    for sd, f in fs["seed_factors"].items():
        assert f == pytest.approx(math.log((1 + 0.06 * math.sin(5.0 * int(sd))) / p1), abs=1e-3)
    assert fs["population"] == first["seeds"]
    assert "model_at_end" in cpl and cpl["pooled_rounds"]["n_heaps"] == 4
    stages = [c[1] for c in calls]
    i = stages.index("shear_check")
    assert stages[i + 1:i + 5] == ["shear_check", "joint_d", "shear_jd", "joint_v1"]
    seeds = {c[1]: c[4] for c in calls}
    assert seeds["joint_v1"] == [5, 6, 7, 8] and seeds["shear_check_j1"] == first["seeds"]
    assert not any(st.startswith(("shear_c1", "verify_c")) for st in stages)


def test_no_coupling_round_without_a_shear_miss(study):
    mod, calls, out = study
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "nc"]) == 0
    s = json.loads((out / "nc" / "summary.json").read_text())
    assert s["shear_check"]["reached"] and s["coupling"] == []
    assert s["final"]["coupling_rounds"] == 0
    import re
    assert not any(re.match(r"(shear_c|verify_c|shear_check_c)\d", c[1]) for c in calls)


def test_the_older_order_runs_the_shear_after_the_box_behnken(study, monkeypatch):
    # shear_pins_first false (the studies frozen before 2026-12-17 d): PB -> SA -> BBD -> shear
    mod, calls, out = study
    with_profile(mod, monkeypatch, out, shear_pins_first=False)
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "old"]) == 0
    stages = [c[1] for c in calls]
    assert stages.index("bbd") < stages.index("shear_f") < stages.index("verify0")
    assert "sa_centre" not in stages
    assert {c[3] for c in calls if c[1] == "shear_f"} == {"old"}
    s = json.loads((out / "old" / "summary.json").read_text())
    assert "order" not in s["shear"] and "pb_mean" in s["steepest"]["direction_from"]


def test_a_different_target_moves_the_solution(study):
    mod, _, out = study
    mod.main(["--profile", "standard", "--target-angle", "24", "--study", "t24", "--skip-shear"])
    mod.main(["--profile", "standard", "--target-angle", "30", "--study", "t30", "--skip-shear"])
    a = json.loads((out / "t24" / "summary.json").read_text())["verification"]
    b = json.loads((out / "t30" / "summary.json").read_text())["verification"]
    assert a["reached"] and b["reached"]
    assert a["best"]["mean"] < b["best"]["mean"]


def test_a_lift_speed_is_the_heaps_protocol(study, monkeypatch, capsys):
    """--lift-speed: every heap of the study lifts at it, its screening is its own (the shared
    PB of the profile's speed is not reused), and the shear stage, which has no heap, stays
    shared. A speed out of range is a one-line error before anything runs."""
    mod, calls, out = study
    inner, lifts = mod.run_rows, {}

    def spy(scene, study_name, stage, rows, jobs):
        if scene == "repose":
            lifts.setdefault(study_name, set()).update(r["lift_speed"] for r in rows)
        return inner(scene, study_name, stage, rows, jobs)
    monkeypatch.setattr(mod, "run_rows", spy)
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--lift-speed", "0.025"]) == 0
    name = "calib_standard_a27_lift0p025"
    assert json.loads((out / name / "summary.json").read_text())["lift_speed_m_s"] == 0.025
    assert set().union(*lifts.values()) == {0.025}
    assert {st for _, _, _, st, _ in calls if st} >= {"calib_standard_lift0p025", name, "calib_standard"}
    assert ("repose", "pb") in {(sc, stg) for sc, stg, _, st, _ in calls if st == "calib_standard_lift0p025"}
    assert {sc for sc, _, _, st, _ in calls if st == "calib_standard"} == {"shear"}
    n = len(calls)
    assert mod.main(["--profile", "standard", "--lift-speed", "5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--lift-speed" in err[0] and "m/s" in err[0] and len(calls) == n


def test_shear_rows_and_seed_means(load_script):
    # one point on several seeds: a row per seed and stress, and the strength is the seed mean
    # per stress (the 150 kPa rows must not be read as 50 kPa ones)
    mod = load_script("study_calibration")
    rows = mod.shear_rows({"seed": 1, "young_scale": 4.0}, {"friction_ss": 0.7}, [50e3, 150e3],
                          "c_x", seeds=[2, 3])
    assert [r["description"] for r in rows] == ["c_x_s2_50k", "c_x_s2_150k", "c_x_s3_50k",
                                                "c_x_s3_150k"]
    assert [r["seed"] for r in rows] == [2, 2, 3, 3]
    assert all(r["friction_ss"] == 0.7 for r in rows)
    df = pd.DataFrame({"description": [r["description"] for r in rows],
                       "r.tau_strength_Pa": [50.0, 150.0, 60.0, 170.0]})
    assert mod.shear_taus(df, [50e3, 150e3], n_each=2).tolist() == [55.0, 160.0]
    # without seeds: the base's seed, the old names
    plain = mod.shear_rows({"seed": 1}, {}, [50e3], "v0_y")
    assert plain[0]["description"] == "v0_y_50k" and plain[0]["seed"] == 1


def test_pool_rounds_puts_every_heap_on_one_line(load_script):
    # three rounds on surface energy (angle = 20 + 2 x, seeds +-1 deg), one on another knob that
    # must not enter the line
    mod = load_script("study_calibration")
    rounds = [{"stage": f"verify{i}", "params": {"surface_energy": x, "rolling_ss": 0.2},
               "angles": [20 + 2 * x + d for d in (-1, 1, -1, 1)]}
              for i, x in enumerate([2.0, 3.0, 2.5])]
    rounds.append({"stage": "verify3", "params": {"surface_energy": 2.5, "rolling_ss": 0.3},
                   "angles": [40.0, 41.0]})
    rounds.append({"stage": "verify4", "params": {"surface_energy": 2.8, "rolling_ss": 0.2},
                   "failed": "every column stood"})
    best = dict(rounds[2], mean=25.0, error_pct=0.0)
    p = mod.pool_rounds(rounds, best, 26.0)
    assert p["knob"] == "surface_energy"
    assert p["rounds"] == ["verify0", "verify1", "verify2"] and p["n_runs"] == 12
    assert abs(p["slope"] - 2.0) < 1e-9 and abs(p["x_target"] - 3.0) < 1e-9
    assert abs(p["mean_at_best"] - 25.0) < 1e-9
    # 12 heaps: the line's CI at the best round is far tighter than one round's (+-1.8 deg)
    assert 0 < p["ci95_at_best"] < 0.8
    # 26 is 1 deg above the line there: outside its CI
    assert p["target_in_ci95"] is False
    assert mod.pool_rounds(rounds, best, 25.2)["target_in_ci95"] is True
    # one round only: nothing to pool
    assert mod.pool_rounds(rounds[:1], dict(rounds[0], mean=24.0), 26.0) is None


def test_a_stress_without_a_finished_run_stops_the_shear_stage(load_script):
    mod = load_script("study_calibration")
    df = pd.DataFrame({"description": ["v0_x_50k", "v0_x_100k"], "r.tau_strength_Pa": [1.0, 2.0]})
    with pytest.raises(mod.AllRunsFailed, match="150 kPa"):
        mod.shear_taus(df, [50e3, 100e3, 150e3])
    # a point on two seeds where one seed's 100 kPa run is missing: no mean over one seed
    two = pd.DataFrame({"description": ["c_s1_50k", "c_s1_100k", "c_s2_50k"],
                        "r.tau_strength_Pa": [1.0, 2.0, 3.0]})
    with pytest.raises(mod.AllRunsFailed, match="1 of 2 runs finished at 100 kPa"):
        mod.shear_taus(two, [50e3, 100e3], n_each=2)
    assert mod.shear_taus(two, [50e3], n_each=2).tolist() == [2.0]


def test_model_reach_says_whether_the_tolerance_can_be_met(load_script):
    import numpy as np
    mod = load_script("study_calibration")
    tvec = np.array([60e3, 85e3, 110e3])

    # a model that meets every target at (0.3, 0.7): reach ~0 there
    def exact(x):
        a, b = x
        return tvec * (1 + (a - 0.3) * np.array([1.0, 0.5, 0.2]) + (b - 0.7) * np.array([0.1, 0.3, 1.0]))
    r = mod.model_reach(exact, [0, 0], [1, 1], tvec)
    assert r["max_err_pct"] < 1.0
    assert r["x"] == pytest.approx([0.3, 0.7], abs=0.02)
    # a model whose middle stress always reads 8 % above the line of the other two (a concave
    # envelope) can at best split it: 4 % either way, wherever the knobs are
    def concave(x):
        a, b = x
        return tvec * (1 + 0.2 * (a - 0.5) + 0.1 * (b - 0.5)) * np.array([1.0, 1.08, 1.0])
    r = mod.model_reach(concave, [0, 0], [1, 1], tvec)
    assert r["max_err_pct"] == pytest.approx(100 * 0.08 / 2.08, rel=0.02)
    assert r["errors_pct"][1] > 0 > r["errors_pct"][0]


def test_shear_rule_is_checked(study):
    mod, _, out = study
    import json as _json
    prof = _json.loads((paths.DATA / "calibration" / "profiles.json").read_text())["standard"]
    with pytest.raises(ValueError, match="shear_rule"):
        mod.stage_shear("bad", {"seed": 1}, dict(prof, shear_rule="refit"),
                        {50e3: 59e3, 100e3: 85e3, 150e3: 111e3}, 1)


@pytest.mark.parametrize("frozen, reach_pct", [("standard_2026-12-17b_a26_shear_first", 2.26),
                                               ("standard_2026-12-17b_a28_shear_first", 3.59),
                                               ("standard_2026-12-17d_a26_pins_first", 3.56)])
def test_frozen_shear_corners_barely_reach_the_tolerance(load_script, frozen, reach_pct):
    # the documented reach of the frozen studies' shear factorials (docs/calibration.md): the
    # corners' bilinear model in (log young_scale, friction) cannot meet all three stresses
    # better than this anywhere in the box
    import numpy as np
    mod = load_script("study_calibration")
    s = json.loads((paths.DATA / "calibration" / frozen / "summary.json").read_text())
    corners = s["shear"]["history"][:4]
    P = np.array([[1, math.log(h["knobs"]["young_scale"]), h["knobs"]["friction_ss"],
                   math.log(h["knobs"]["young_scale"]) * h["knobs"]["friction_ss"]] for h in corners])
    coef = np.linalg.solve(P, np.array([h["tau_Pa"] for h in corners]))

    def model(x):
        a, b = x
        return coef[0] + coef[1] * a + coef[2] * b + coef[3] * a * b
    tvec = np.array([s["target_shear_Pa"][k] for k in sorted(s["target_shear_Pa"], key=float)])
    r = mod.model_reach(model, [math.log(2.5), 0.5], [math.log(6.0), 1.1], tvec)
    assert r["max_err_pct"] == pytest.approx(reach_pct, abs=0.05)
    # the pattern of a concave envelope: the middle stress high, the outer two low
    assert r["errors_pct"][1] > 0 and r["errors_pct"][2] < 0


def test_shear_rounds_fill_the_idle_core_with_a_second_seed_at_50_kpa(study, load_script, monkeypatch):
    # -j 2: a round's 3 runs leave a core idle in their second batch; profile "shear_fill_idle"
    # runs seed 2 at 50 kPa there, and the 50 kPa strength is the mean of both seeds (rounds on
    # one seed: the profile without shear_round_seeds, as the studies frozen before 2026-12-21 b)
    mod, calls, out = study
    with_profile(mod, monkeypatch, out, shear_round_seeds=None)
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "j2", "-j", "2"]) == 0
    sizes = {c[1]: c[2] for c in calls}
    assert sizes["shear_v0"] == 4 and sizes["shear_f"] == 12
    # the check on the profile's shear_check_seeds (4 x 3 runs: no core idle, nothing added)
    assert sizes["shear_check"] == 12
    assert mod.idle_fill([50e3, 100e3, 150e3], 3, 2, [1]) == [(50e3, 2)]
    assert mod.idle_fill([50e3, 100e3, 150e3], 6, 2, [1, 2]) == []
    rows = mod.shear_rows({"seed": 1}, {}, [50e3, 100e3], "v0_t", extra=[(50e3, 2)])
    assert [r["description"] for r in rows] == ["v0_t_50k", "v0_t_100k", "v0_t_s2_50k"]
    df = pd.DataFrame({"description": [r["description"] for r in rows],
                       "r.tau_strength_Pa": [50.0, 80.0, 60.0]})
    assert mod.shear_taus(df, [50e3, 100e3], {50e3: 2, 100e3: 1}).tolist() == [55.0, 80.0]
    # the same study at -j 1 runs the same rows (the fill is laid out on the profile's "cores"):
    # -j schedules, it does not change what runs, so a study resumed at another -j stays the same
    j2 = [(c[1], c[2], tuple(c[4])) for c in calls]
    calls.clear()
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "j2", "-j", "1"]) == 0
    assert [(c[1], c[2], tuple(c[4])) for c in calls] == j2


def test_frozen_pins_first_study_pools_its_rounds_as_recorded(load_script):
    # data/calibration/standard_2026-12-17d_a26_pins_first: the 7 verification rounds on
    # rolling_ss pooled on one line (28 heaps) give the summary's numbers again, from the rounds'
    # own angles: the reversed slope the refinement wandered on, and the chosen point at -2.4 %
    mod = load_script("study_calibration")
    s = json.loads((paths.DATA / "calibration" / "standard_2026-12-17d_a26_pins_first" /
                    "summary.json").read_text())
    v = s["verification"]
    p = mod.pool_rounds(v["rounds"], v["best"], s["target_angle_deg"])
    assert p["n_runs"] == 28 and p["knob"] == "rolling_ss"
    for k in ("slope", "x_target", "mean_at_best", "ci95_at_best", "error_pct_at_best"):
        assert p[k] == pytest.approx(v["pooled"][k], rel=1e-9)
    assert p["slope"] < 0 and "+ 1.67*C" in s["bbd"]["equation_coded"]     # the BBD said +
    # the shear pinned the modulus and friction, and every angle stage ran at them
    assert s["shear"]["order"] == "first"
    assert v["best"]["params"]["young_scale"] == s["shear"]["best"]["knobs"]["young_scale"]


def test_a_point_verified_again_gets_new_seeds(study, monkeypatch):
    # a step clipped back onto a point already verified (the 28 deg study of 2026-12-17 d, round
    # 2 = round 0) runs it on the next block of seeds: the same seeds would give the same heaps
    mod, calls, out = study
    seen = []

    def back_and_forth(xs, ys, target, slope, x_last, max_step):
        seen.append(x_last)
        return 1.0 if x_last != 1.0 else 2.0      # 1.0 -> 2.0 -> 1.0 -> 2.0 ...
    monkeypatch.setattr(mod.calibration, "next_pooled_step", back_and_forth)
    prof = json.loads((paths.DATA / "calibration" / "profiles.json").read_text())["standard"]
    prof = dict(prof, angle_tolerance_pct=0.0)       # never reached: every round runs
    knobs = [("surface_energy", 2.0, 1.0)]
    params = dict(prof["repose"], surface_energy=1.0, rolling_ss=0.2, rolling_sw=0.08,
                  friction_ss=0.6, young_scale=3.0)
    rounds, best = mod.refine_angle("rs", "verify", params, knobs, ["surface_energy"], 40.0, prof,
                                    4, 1)
    assert [r["params"]["surface_energy"] for r in rounds] == [1.0, 2.0, 1.0, 2.0, 1.0]
    assert [r["seeds"] for r in rounds] == [[1, 2, 3, 4], [1, 2, 3, 4], [5, 6, 7, 8],
                                            [5, 6, 7, 8], [9, 10, 11, 12]]
    # the angles differ between visits (the fake's seed jag), as new heaps would
    assert rounds[0]["angles"] != rounds[2]["angles"]
    assert mod.round_seeds([11, 12, 13], 1) == [14, 15, 16]


def test_pooling_counts_a_repeated_round_once(load_script):
    # data/calibration/standard_2026-12-17d_a28_pins_first: round 2 re-ran round 0's point on
    # the same seeds (before round_seeds), so its 4 heaps are round 0's again; the driver's
    # pooled line counted 28 heaps, the distinct ones are 24
    mod = load_script("study_calibration")
    s = json.loads((paths.DATA / "calibration" / "standard_2026-12-17d_a28_pins_first" /
                    "summary.json").read_text())
    v = s["verification"]
    assert v["rounds"][2]["angles"] == v["rounds"][0]["angles"]
    assert v["pooled"]["n_runs"] == 28
    p = mod.pool_rounds(v["rounds"], v["best"], s["target_angle_deg"])
    assert p["n_runs"] == 24
    # the 24 heaps: the line at the best round 28.34 +- 0.77 deg (+1.21 %; the driver's 28
    # said 28.56, +1.99 %), the target at surface energy 3.54 +- 0.19 (se)
    assert p["mean_at_best"] == pytest.approx(28.339, abs=0.001)
    assert p["error_pct_at_best"] == pytest.approx(1.21, abs=0.01)
    assert p["x_target"] == pytest.approx(3.535, abs=0.001)


def _paired_slope(df, col):
    # slope of the strength [kPa] in one knob with an intercept per seed, and its standard error
    import numpy as np
    X = np.column_stack([df[col], (df["p.seed"] == df["p.seed"].max()).astype(float),
                         np.ones(len(df))])
    y = df["r.tau_strength_Pa"].to_numpy() / 1e3
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    r = y - X @ b
    cov = (r @ r) / (len(y) - 3) * np.linalg.inv(X.T @ X)
    return b[0], math.sqrt(cov[0, 0])


def test_frozen_shear_sensitivities_rolling_moves_the_strength_surface_energy_does_not():
    # data/calibration/shear_{surface_energy,rolling}_standard_2026-12-17d: at the pins-first
    # shear point, surface energy (1.5-4.5 J/m2) leaves the strength alone while soil-soil
    # rolling (0.15-0.25) raises it at every stress: the angle's rolling, not its surface
    # energy, is what moved the studies' shear checks (docs/calibration.md)
    root = paths.DATA / "calibration"
    se = pd.read_csv(root / "shear_surface_energy_standard_2026-12-17d" / "responses.csv")
    rl = pd.read_csv(root / "shear_rolling_standard_2026-12-17d" / "responses.csv")
    assert len(se) == len(rl) == 18 and (se["status"] == "ok").all() and (rl["status"] == "ok").all()
    for s in (50e3, 100e3, 150e3):
        b_se, e_se = _paired_slope(se[se["p.normal_stress"] == s], "p.surface_energy")
        b_rl, e_rl = _paired_slope(rl[rl["p.normal_stress"] == s], "p.rolling_ss")
        assert abs(b_se) < 2 * e_se + 0.3           # [kPa per J/m2]: nothing
        assert b_rl > 2 * e_rl and b_rl > 30         # [kPa per unit rolling]
    b50, _ = _paired_slope(se[se["p.normal_stress"] == 50e3], "p.surface_energy")
    assert b50 == pytest.approx(0.10, abs=0.01)


@pytest.mark.parametrize("weight", [0.1, 0.3])
def test_shear_step_weight_moves_friction_only_as_far_as_the_misses_ask(load_script, weight):
    # the frozen study of 2026-12-20 (the seed-keyed shear packings): its corners' model and its
    # first round's miss moved soil friction 0.574 -> 0.803 in one plain solve (the heap then
    # needed 6-7 J/m2 of surface energy and scattered ~3.3 deg per heap). The weighted solve
    # steps a fraction of that while the model's largest error stays within ~0.3 points
    import numpy as np
    mod = load_script("study_calibration")
    mod.log = lambda *a, **k: None
    s = json.loads((paths.DATA / "calibration" / "standard_2026-12-20_a26_seedkey_firstloop" /
                    "summary.json").read_text())
    hist = s["shear"]["history"]
    targets = {float(k): v for k, v in s["target_shear_Pa"].items()}
    sig = sorted(targets)
    corners = {(h["knobs"]["young_scale"], h["knobs"]["friction_ss"]): h["tau_Pa"] for h in hist[:4]}

    def corner_runs(scene, study, stage, rows, jobs):
        return pd.DataFrame([{"description": r["description"], "r.tau_strength_Pa":
                              corners[(r["young_scale"], r["friction_ss"])][sig.index(r["normal_stress"])]}
                             for r in rows])
    mod.run_rows = corner_runs
    prof = json.loads((paths.DATA / "calibration" / "profiles.json").read_text())["standard"]
    steps, errs = {}, {}
    for w in (0.0, weight):
        sm = mod.shear_model("w", {"seed": 1}, dict(prof, shear_step_weight=w), targets, 1)
        x0 = sm.solve(sm.centre)
        # no anchor, no penalty: the first solve is the plain one at any weight
        assert sm.knobs_at(x0)["friction_ss"] == pytest.approx(hist[4]["knobs"]["friction_ss"], abs=1e-4)
        off = np.array(hist[4]["tau_Pa"]) - sm.model(x0)
        x1 = sm.solve(x0, off, anchor=x0)
        steps[w] = sm.knobs_at(x1)["friction_ss"] - sm.knobs_at(x0)["friction_ss"]
        errs[w] = np.max(np.abs((sm.model(x1) + off - sm.tvec) / sm.tvec)) * 100
    # the plain solve reproduces the recorded round 1 (friction 0.803)
    assert steps[0.0] == pytest.approx(hist[5]["knobs"]["friction_ss"] - hist[4]["knobs"]["friction_ss"],
                                       abs=1e-3)
    assert 0 < steps[weight] < 0.3 * steps[0.0]
    assert errs[weight] < errs[0.0] + 0.3


@pytest.mark.parametrize("study, target, angle, shear", [
    ("standard_2026-12-20b_a26_packing_factors", 26.0, 0.19, [2.92, 2.11, 0.40]),
    ("standard_2026-12-20c_a28_packing_factors", 28.0, -0.31, [-0.69, -0.67, -2.83])])
def test_a_frozen_study_met_both_criteria_by_its_own_records(study, target, angle, shear):
    """A frozen study that says it met both tests (README there): its final angle is the mean
    of >= 3 heaps of its final round within 0.5 % of the target, its final shear the mean over
    the check's packing seeds within 3 % at every stress, each recomputed from the frozen run
    records, not read from the summary alone."""
    from paddydem.calibration import percent_error, seed_summary
    d = paths.DATA / "calibration" / study
    s = json.loads((d / "summary.json").read_text())
    assert s["reached"] is True and s["target_angle_deg"] == target
    fa, fs = s["final"]["angle"], s["final"]["shear_check"]
    heaps = pd.read_csv(d / "verify_responses.csv")
    heaps = heaps[(heaps["stage"] == fa["stage"]) & (heaps["status"] == "ok")]
    assert sorted(heaps["p.seed"]) == fa["seeds"] and len(heaps) >= 3
    stat = seed_summary(heaps["r.angle_deg"])
    err_angle = percent_error(stat["mean"], target)
    assert err_angle == pytest.approx(angle, abs=0.005)
    assert abs(err_angle) <= 0.5 and stat["ci95"] == pytest.approx(fa["ci95"])
    runs = pd.read_csv(d / "shear_responses.csv")
    runs = runs[(runs["stage"] == fs["stage"]) & (runs["status"] == "ok")]
    assert sorted(runs["p.seed"].unique()) == fs["seeds"]
    tau = runs.groupby("p.normal_stress")["r.tau_strength_Pa"].mean()
    err = percent_error(tau.to_numpy(), np.array(list(s["target_shear_Pa"].values()), float))
    assert err == pytest.approx(shear, abs=0.005) and np.abs(err).max() < 3.0


def test_the_box_behnken_runs_on_the_verification_packings_as_blocks(study, monkeypatch):
    # the made-up heap's packing offsets (JAG sin(7 seed)) are the blocks' effects; the edges no
    # longer all run on the PB seed
    mod, calls, out = study
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "blocks"]) == 0
    s = json.loads((out / "blocks" / "summary.json").read_text())
    bbd = s["bbd"]
    assert bbd["blocks"] == "seed"
    assert sorted(set(bbd["seeds"])) == [1, 2, 3, 4]
    assert all(bbd["seeds"].count(k) == 4 for k in (1, 2, 3, 4))
    jag = {k: JAG * math.sin(7.0 * k) for k in (1, 2, 3, 4)}
    mean = sum(jag.values()) / 4
    for k, v in jag.items():
        assert bbd["block_effects_deg"][str(k)] == pytest.approx(v - mean, abs=1e-6)
    # the older flow (bbd_blocks false): edges on the PB seed, no blocks
    with_profile(mod, monkeypatch, out, bbd_blocks=False)
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "noblocks"]) == 0
    s0 = json.loads((out / "noblocks" / "summary.json").read_text())
    assert s0["bbd"]["blocks"] is None and s0["bbd"]["seeds"][:12] == [1] * 12


def test_a_knob_that_forms_no_heap_hands_over_to_the_next(load_script, monkeypatch):
    # made-up heap: the angle rises with surface energy and soil-steel rolling, but above
    # 5.5 J/m2 every column stands (AllRunsFailed). The refinement must go back to its best
    # round and move the next knob, not stop (it stopped before 2026-12-20 d)
    mod = load_script("study_calibration")

    def fake_verify(study, stage, params, seeds, jobs):
        if params["surface_energy"] > 5.5:
            raise mod.AllRunsFailed(f"{stage}: every run failed")
        a = 20.0 + 2.0 * params["surface_energy"] + 25.0 * params["rolling_sw"]
        angles = [a - 0.1, a + 0.1, a, a]
        return mod.calibration.seed_summary(angles), angles, None
    monkeypatch.setattr(mod, "verify", fake_verify)
    prof = {"verify_seeds": [1, 2, 3, 4], "refine_rule": "pooled", "angle_tolerance_pct": 0.5}
    params = {"surface_energy": 3.0, "rolling_sw": 0.1, "rolling_ss": 0.2}
    knobs = [("surface_energy", 2.0, 2.0), ("rolling_sw", 25.0, 0.1)]
    rounds, best = mod.refine_angle("s", "verify", params, knobs, list(params), 34.0, prof,
                                    rounds_max=6, jobs=1)
    assert any("failed" in r for r in rounds)
    assert abs(best["error_pct"]) <= 0.5
    assert best["params"]["surface_energy"] <= 5.5 and best["params"]["rolling_sw"] > 0.1


def test_the_box_behnken_solution_is_where_its_model_says(study):
    # the made-up heap is linear in the BBD's factors, so the quadratic fits it exactly and the
    # first verification (seeds 1-4, the blocks' average) must read the solution's prediction.
    # The PB ranks surface energy (D) before rolling_ss (C): with the fit's symbols inferred
    # (sorted C, D, G) predict() read the solver's coded arrays swapped (before 2026-12-20 d)
    mod, calls, out = study
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "order"]) == 0
    s = json.loads((out / "order" / "summary.json").read_text())
    # (rolling_ss, C, is held for the shear: the BBD's factors are D, G and the next, F)
    assert [f["symbol"] for f in s["bbd"]["factors"]][:2] == ["D", "G"]
    v0 = s["verification"]["rounds"][0]
    # (the parameters are rounded to 6 significant digits for the tables)
    assert v0["mean"] == pytest.approx(s["solutions"][0]["predicted_deg"], abs=1e-3)


def test_the_frozen_30_deg_study_verified_its_blocked_models_solution(load_script):
    """The 30 deg study of 2026-12-20 d (README there), from its frozen records: the BBD refitted
    in blocks (one per packing seed) gives the recorded block effects, its solution is the point
    verification round 0 ran, and that round's heaps and the shear check's runs give the
    recorded errors: the angle within 0.5 %, the shear not (50 kPa +3.35 %), so `reached` false."""
    from paddydem import designs, rsm
    from paddydem.calibration import percent_error, seed_summary
    mod = load_script("study_calibration")
    d = paths.DATA / "calibration" / "standard_2026-12-20d_a30_blocks"
    s = json.loads((d / "summary.json").read_text())
    bf = [designs.Factor(f["name"], f["low"], f["high"], symbol=f["symbol"]) for f in s["bbd"]["factors"]]
    runs = pd.read_csv(d / "bbd_responses.csv")
    runs = runs[runs["status"] == "ok"]
    data = pd.DataFrame({f.symbol: (runs[f"p.{f.name}"] - f.centre) / f.half_range for f in bf})
    data["angle"], data["seed"] = runs["r.angle_deg"].to_numpy(), runs["p.seed"].to_numpy()
    fit = rsm.fit(data, "angle", symbols=[f.symbol for f in bf], block="seed")
    for k, v in s["bbd"]["block_effects_deg"].items():
        assert fit.block_effects[int(k)] == pytest.approx(v, abs=1e-3)
    sol = mod.solve_target(fit, bf, 30.0)[0]
    v0 = s["verification"]["rounds"][0]
    for name, value in sol["natural"].items():
        assert v0["params"][name] == pytest.approx(value, rel=1e-4)
    heaps = pd.read_csv(d / "verify_responses.csv")
    heaps = heaps[(heaps["stage"] == "verify0") & (heaps["status"] == "ok")]
    err = percent_error(seed_summary(heaps["r.angle_deg"])["mean"], 30.0)
    assert err == pytest.approx(-0.14, abs=0.005) and abs(err) <= 0.5
    shear = pd.read_csv(d / "shear_responses.csv")
    shear = shear[(shear["stage"] == "shear_check") & (shear["status"] == "ok")]
    tau = shear.groupby("p.normal_stress")["r.tau_strength_Pa"].mean()
    e = percent_error(tau.to_numpy(), np.array(list(s["target_shear_Pa"].values()), float))
    assert e == pytest.approx([3.35, 2.10, -1.56], abs=0.005)
    assert s["reached"] is False and np.abs(e).max() > 3.0


def test_the_steepest_path_runs_in_batches_until_it_crosses_the_target(study, monkeypatch):
    # profile "sa_sequential": step 0 is the centre run on the PB seed (not run again), the
    # later steps run two at a time (the profile's cores) until the path passes the target
    mod, calls, out = study
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "flow"]) == 0
    s = json.loads((out / "flow" / "summary.json").read_text())
    sa = s["steepest"]
    sa_calls = [c for c in calls if c[1] == "sa"]
    # cumulative tables: each call adds at most 2 rows; none holds step 0
    sizes = [c[2] for c in sa_calls]
    assert all(b - a <= 2 for a, b in zip([0] + sizes, sizes)), sizes
    assert sa["path"][0]["description"].startswith("sa_centre_")
    assert sa["path"][0]["angle_deg"] == sa["direction_from"]["angles"][0]
    assert len(sa["path"]) == 1 + sizes[-1]
    ys = [r["angle_deg"] for r in sa["path"]]
    side = 1 if sa["direction_from"]["mean"] > 27 else -1
    # the made-up heap rises steadily along the path: it stops at the batch that crosses 27 deg
    assert sa["stopped"] == "crossed"
    assert (ys[-1] - 27) * side <= 0 or (ys[-2] - 27) * side <= 0
    assert all((y - 27) * side > 0 for y in ys[1:-2])
    # without the profile key every step runs in one batch, step 0 on the PB seed included
    with_profile(mod, monkeypatch, out, sa_sequential=False)
    calls.clear()
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "plain"]) == 0
    s2 = json.loads((out / "plain" / "summary.json").read_text())
    assert [c[2] for c in calls if c[1] == "sa"] == [len(s2["steepest"]["path"])]
    assert s2["steepest"]["path"][0]["description"].startswith("sa00_")
    assert s2["steepest"]["stopped"] == "all steps"


@pytest.mark.parametrize("round_seeds, check_within", [([1, 2, 3, 4], True), (None, False)])
def test_shear_rounds_on_the_check_panel_leave_the_check_where_they_ended(
        study, monkeypatch, round_seeds, check_within):
    # each packing scales the made-up strength by one factor (seed 1 -5.8 %, the panel's mean
    # +0.1 %): rounds on seed 1 calibrate seed 1's packing, and the check over seeds 1-4 then
    # misses by ~6 %, as the studies of 2026-12-21 did; rounds on the check's panel (profile
    # shear_round_seeds) read what the check reads
    import sys
    mod, calls, out = study
    monkeypatch.setattr(sys.modules[__name__], "PACKING", 0.06)
    with_profile(mod, monkeypatch, out, shear_round_seeds=round_seeds, coupling_rounds=0,
                 coupling_rule="sequential")
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--study", "panel"]) == 0
    s = json.loads((out / "panel" / "summary.json").read_text())
    v0 = [c for c in calls if c[1] == "shear_v0"][0]
    assert v0[4] == (round_seeds or [1, 2])          # [1, 2]: seed 1 and the idle core's
    best, chk = s["shear"]["best"], s["shear_check"]
    assert max(abs(e) for e in best["err_pct"]) <= 3.0
    assert (max(abs(e) for e in chk["err_pct"]) <= 3.0) == check_within, (best, chk)
    if round_seeds:
        # the check's knobs are the last round's, on the same packings: the same strengths but
        # for the made-up strength's surface-energy term (SE_GAIN); the shear stage's sample has
        # the PB centre, 3 J/m2 (data/calibration/ranges.csv 0-6)
        d_se = chk["params"]["surface_energy"] - 3.0
        assert np.allclose(chk["tau_Pa"], best["tau_Pa"], atol=SE_GAIN * abs(d_se) + 5.0)


def test_another_soils_shear_targets_get_their_own_study_and_shear_stage(study, load_script,
                                                                          capsys):
    """Two soils in one output root: the repository's targets and other shear targets at the
    same angle. The other soil's study and its shared shear stage carry a tag of its targets,
    the PB stays shared, each summary says where its targets came from and gives a verdict
    per criterion, and freeze_calibration takes the study's own shear stage."""
    mod, calls, out = study
    assert mod.main(["--profile", "standard", "--target-angle", "27"]) == 0
    other = "50e3:50e3,100e3:75e3,150e3:100e3"
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--target-shear", other]) == 0
    tag = mod.shear_tag(mod.calibration.parse_shear_targets(other))
    a, b = (json.loads((out / n / "summary.json").read_text())
            for n in ("calib_standard_a27", f"calib_standard_a27{tag}"))
    assert a["target_shear_source"] != "command line" and b["target_shear_source"] == "command line"
    assert b["target_shear_Pa"] == {"50000.0": 50e3, "100000.0": 75e3, "150000.0": 100e3}
    assert a["shared_prefixes"] == {"pb": "calib_standard", "shear": "calib_standard"}
    assert b["shared_prefixes"] == {"pb": "calib_standard", "shear": f"calib_standard{tag}"}
    shear_studies = {st for sc, _, _, st, _ in calls if sc == "shear"}
    assert "calib_standard" in shear_studies and f"calib_standard{tag}" in shear_studies
    for s in (a, b):
        c = s["criteria"]
        assert set(c) == {"angle", "shear"} and s["reached"] == (c["angle"]["reached"] and c["shear"]["reached"])
        assert s["steepest"]["bracketed"] in (True, False)
    # the other soil's check reads its own targets: the strength it reached is its own line's
    assert b["criteria"]["shear"]["reached"], b["criteria"]
    log = capsys.readouterr().out
    assert log.count("verdict: angle") == 2
    freeze = load_script("freeze_calibration")
    groups = freeze.stage_dirs(out, f"calib_standard_a27{tag}", "standard", b["shared_prefixes"])
    assert {d.name for _, d in groups["shear"]} >= {f"calib_standard{tag}_shear_f"}
    # (the made-up runs make only the shear's folders; the PB's prefix is in the doctest)
    assert not any(d.name.startswith("calib_standard_shear") for _, d in groups["shear"])


def test_an_angle_only_study_and_a_target_beyond_the_path(study, capsys):
    """--skip-shear: no shear run, no shear criterion, a study name of its own; a target the
    steepest path never crosses is said (a warning and ``bracketed`` false), and the verdict
    says it was not reached."""
    mod, calls, out = study
    assert mod.main(["--profile", "standard", "--target-angle", "27", "--skip-shear"]) == 0
    s = json.loads((out / "calib_standard_a27_noshear" / "summary.json").read_text())
    assert set(s["criteria"]) == {"angle"} and s["reached"] == s["criteria"]["angle"]["reached"]
    assert not any(sc == "shear" for sc, *_ in calls)
    assert mod.main(["--profile", "standard", "--target-angle", "80", "--skip-shear"]) == 0
    s = json.loads((out / "calib_standard_a80_noshear" / "summary.json").read_text())
    log = capsys.readouterr().out
    assert s["steepest"]["bracketed"] is False and "did not cross 80 deg" in log
    assert s["reached"] is False and "angle NOT reached" in log


def test_shear_figures_find_runs_at_stresses_of_no_whole_kpa(load_script, monkeypatch, tmp_path):
    """Runs are named by stress_suffix (50.4 kPa: _50p4k); the shear figures and the seed read
    from a run's name use the same names (a glob of int(kPa) found none and raised after every
    run of a study)."""
    mod = load_script("study_calibration")
    monkeypatch.setattr(paths, "OUT", tmp_path)
    sigmas = [50.4e3, 100e3, 150e3]
    for s in sigmas:
        d = tmp_path / "st_check" / "runs" / f"c_abc_s2{mod.stress_suffix(s)}"
        d.mkdir(parents=True)
        (d / "shear.csv").write_text("u_m,tau_Pa\n0,0\n0.001,%g\n" % (0.7 * s))
    best = {"stage": "check", "tag": "c_abc", "tau_Pa": [0.7 * s for s in sigmas]}
    mc = mod.shear_pngs("st", best, sigmas, np.array([0.7 * s for s in sigmas]), tmp_path)
    assert (tmp_path / "shear_curves.png").is_file() and (tmp_path / "mohr_coulomb.png").is_file()
    assert mc is not None
    df = pd.DataFrame({"description": [f"c_abc_s2{mod.stress_suffix(s)}" for s in sigmas],
                       "r.tau_strength_Pa": [0.7 * s for s in sigmas]})
    obs = mod.shear_run_obs(df, sigmas, np.zeros(2))
    assert {seed for _, _, seed in obs} == {2}
