"""paddydem.joint: the local model of both calibration tests and its solve."""
import numpy as np
import pytest

from paddydem import joint


def test_corner_points_are_a_balanced_orthogonal_design():
    pts = joint.corner_points([1.0, 0.5, 0.2], [0.2, 0.1, 0.04])
    d = (pts - [1.0, 0.5, 0.2]) / [0.2, 0.1, 0.04]
    assert np.allclose(d.sum(axis=0), 0) and np.allclose(d.T @ d, 4 * np.eye(3))
    with pytest.raises(ValueError, match="half step"):
        joint.corner_points([0, 0], [1, 0])
    with pytest.raises(ValueError, match="one length"):
        joint.corner_points([0, 0], [1, 1, 1])


def test_the_planes_confidence_band_covers_the_truth_95_percent_of_the_time():
    # the design of the study: 4 corners x 2 heaps + 4 heaps at the centre, heap scatter 2 deg
    rng = np.random.default_rng(3)
    xc = np.array([1.3, 0.6, 0.17])
    pts = joint.corner_points(xc, [0.22, 0.12, 0.04])
    xs = [xc] * 4 + [p for p in pts for _ in range(2)]
    truth = lambda x: 26 + 1.5 * (x[0] - 1.3) + 6 * (x[1] - 0.6) + 120 * (x[2] - 0.17)
    probe = xc + [0.3, -0.1, 0.05]
    hits = 0
    for _ in range(600):
        ys = [truth(x) + rng.normal(0, 2.0) for x in xs]
        f = joint.fit_local_linear(xs, ys, xc)
        hits += abs(f(probe) - truth(probe)) <= f.ci95(probe)
    assert 0.92 <= hits / 600 <= 0.98


def test_fit_refuses_points_that_do_not_span_the_knobs():
    with pytest.raises(ValueError, match="span"):
        joint.fit_local_linear([[0, 0], [1, 0], [2, 0], [3, 0]], [1, 2, 3, 4], [0, 0])
    with pytest.raises(ValueError, match="observations"):
        joint.fit_local_linear([[0, 0], [1, 0], [0, 1]], [1, 2, 3], [0, 0])


def test_shear_local_learns_offsets_slopes_and_packing_factors():
    # base: the corners' model in (log modulus, friction), measured on packing 1 at another
    # rolling friction; the truth: an offset per stress, a relative slope per stress in
    # rolling and one in friction (the base errs there), and a factor per packing (seed). Runs at one stress
    # each (NaN elsewhere), as the study's runs are: the corners on seed 1, the check's point
    # on seeds 1-4
    sig = np.array([50e3, 100e3, 150e3])
    base = lambda x: 20e3 + sig * (0.3 + 0.2 * x[0]) + 10e3 * x[1]
    xc = np.array([1.3, 0.6, 0.17])
    factor = {1: 0.0, 2: -0.08, 3: -0.12, 4: 0.02}

    def truth(x, seed):
        rel = (np.array([-0.04, 0.01, 0.03]) + 0.1 * (x[1] - 0.6)
               + np.array([1.3, 0.6, 0.5]) * (x[2] - 0.17))
        return base(x) * np.exp(rel + factor[seed])
    runs = [(xc, s) for s in (1, 2, 3, 4)]
    runs += [(x, 1) for x in joint.corner_points(xc, [0.22, 0.12, 0.04])]
    obs = []
    for x, seed in runs:
        for j in range(3):
            v = np.full(3, np.nan)
            v[j] = truth(x, seed)[j]
            obs.append((x, v, seed))
    m = joint.ShearLocal(base, [0, 1, 2], xc, obs)
    probe = xc + [0.1, -0.05, 0.02]
    panel_mean = np.mean([truth(probe, s) for s in (1, 2, 3, 4)], axis=0)
    assert np.allclose(m(probe), panel_mean, rtol=1e-9)
    assert m.seed_factors() == pytest.approx(factor, abs=1e-12)
    d = m.as_dict(["young_scale", "friction_ss", "rolling_ss"])
    assert [b["rolling_ss"] for b in d["slopes"]] == pytest.approx([1.3, 0.6, 0.5])
    assert [b["young_scale"] for b in d["slopes"]] == pytest.approx([0, 0, 0], abs=1e-9)
    assert d["dof"] == 24 - 15
    # the population a check reads: here packings 2 and 3 only
    m23 = joint.ShearLocal(base, [0, 1, 2], xc, obs, population=[2, 3])
    assert np.allclose(m23(probe), (truth(probe, 2) + truth(probe, 3)) / 2, rtol=1e-9)
    # without the packing factors the same runs read seeds 2-3 as a lower strength at the
    # centre, and the corners (all on seed 1) pull the other way: the prediction misses
    m0 = joint.ShearLocal(base, [0, 1, 2], xc, [o[:2] for o in obs])
    assert np.max(np.abs(m0(probe) / panel_mean - 1)) > 0.01
    with pytest.raises(ValueError, match="population seeds \\[7\\]"):
        joint.ShearLocal(base, [0, 1, 2], xc, obs, population=[1, 7])


def test_solve_stays_in_its_box():
    # the angle wants rolling 0.6 above the centre; the box allows 0.1: the solve stops there
    ang = lambda x: 20 + 10 * x[2]
    shr = lambda x: np.array([50e3]) * (1 + 0.2 * x[0])
    x, a, t = joint.solve_joint(ang, shr, 26.0, [55e3], 0.5, 3.0, [-1, -1, -0.1], [1, 1, 0.1],
                                [0, 0, 0])
    assert x[2] == pytest.approx(0.1) and a == pytest.approx(21.0)
    assert t[0] == pytest.approx(55e3, rel=1e-6)
    assert joint.joint_score(0.5, [3.0, -3.0], 0.5, 3.0) == 1.0


def test_the_frozen_joint_study_refits_from_its_records():
    """data/calibration/standard_2026-12-18_a26_joint: the angle's plane over its 24 heaps (the
    best first-loop round, the design and the three rounds) refitted from the frozen run records
    gives the summary's reading at the end point (26.23 +- 0.95 deg, the target in the CI)."""
    import json
    import math
    import pandas as pd
    from paddydem import paths
    d = paths.DATA / "calibration" / "standard_2026-12-18_a26_joint"
    s = json.loads((d / "summary.json").read_text())
    names = s["coupling"]["design"]["knobs"]
    v = pd.read_csv(d / "verify_responses.csv")
    best = s["verification"]["best"]["stage"]
    heaps = v[v["stage"].isin([best, "joint_d", "joint_v1", "joint_v2", "joint_v3"])]
    assert len(heaps) == 24

    def x_of(df):
        return [[math.log(r["p.young_scale"]), r["p.friction_ss"], r["p.rolling_ss"]]
                for _, r in df.iterrows()]
    assert names == ["young_scale", "friction_ss", "rolling_ss"]
    end = s["coupling"]["model_at_end"]
    xc = [end["fit"]["centre"][k] for k in names]
    f = joint.fit_local_linear(x_of(heaps), heaps["r.angle_deg"], xc)
    assert f.residual_sd == pytest.approx(end["fit"]["residual_sd"], rel=1e-6)
    fin = s["final"]["angle"]["params"]
    xe = [math.log(fin["young_scale"]), fin["friction_ss"], fin["rolling_ss"]]
    # (the records hold the knobs to 6 digits, as the runs had them)
    assert f(xe) == pytest.approx(end["angle_deg"], rel=1e-5)
    assert f.ci95(xe) == pytest.approx(end["ci95"], rel=1e-5)
    assert abs(f(xe) - 26.0) <= f.ci95(xe) and end["target_in_ci95"]
    # the rounds' 4-heap means, as the summary reports them; none met both tests
    for loop in s["coupling"]["loops"]:
        a = heaps[heaps["stage"] == loop["angle"]["stage"]]["r.angle_deg"]
        assert a.mean() == pytest.approx(loop["angle"]["mean"], rel=1e-12)
        assert loop["score"] > 1
    assert s["reached"] is False


@pytest.mark.parametrize("study, target, angle, shear", [
    ("standard_2026-12-18_a26_joint", 26.0, 26.46, [1.01, 2.52, -1.39]),
    ("standard_2026-12-18_a28_joint", 28.0, 28.71, [0.42, 1.20, -1.59])])
def test_the_frozen_joint_rounds_pooled(study, target, angle, shear):
    """The frozen studies' three joint rounds as one point (their knobs within 0.08 in friction
    and 0.03 in rolling): 12 heaps put the target inside the angle's CI and 6 shear seeds put
    every stress within 3 %, which no single round did at both (README of each folder)."""
    import json
    from paddydem import paths
    s = json.loads((paths.DATA / "calibration" / study / "summary.json").read_text())
    r = joint.pooled_rounds(s["coupling"]["loops"], target,
                            list(s["target_shear_Pa"].values()))
    assert r["n_heaps"] == 12 and r["target_in_ci95"]
    assert r["angle_deg"] == pytest.approx(angle, abs=0.005)
    assert r["shear_err_pct"] == pytest.approx(shear, abs=0.005)
    assert max(map(abs, r["shear_err_pct"])) < 3.0
    assert r["spread"]["friction_ss"] < 0.08 and r["spread"]["rolling_ss"] < 0.03
    assert not any(l["score"] <= 1 for l in s["coupling"]["loops"])


def test_the_frozen_packing_factor_rounds_refit_from_their_records():
    """data/calibration/standard_2026-12-20b_a26_packing_factors: the shear model of each joint
    round refitted from the frozen shear records (the corners' bilinear model, then every run
    of the first check on seeds 1-4, the design's corners and the rounds before) gives the
    summary's packing factors and predicted strengths; round 3 met both tests on the panel."""
    import json
    import math
    import pandas as pd
    from paddydem import paths
    d = paths.DATA / "calibration" / "standard_2026-12-20b_a26_packing_factors"
    s = json.loads((d / "summary.json").read_text())
    runs = pd.read_csv(d / "shear_responses.csv")
    runs = runs[runs["status"] == "ok"]
    sig = sorted(runs["p.normal_stress"].unique())
    cor = runs[runs["stage"] == "shear_f"]
    coef = []
    for sg in sig:
        c = cor[cor["p.normal_stress"] == sg]
        ly = np.log(c["p.young_scale"])
        P = np.column_stack([np.ones(len(c)), ly, c["p.friction_ss"], ly * c["p.friction_ss"]])
        coef.append(np.linalg.lstsq(P, c["r.tau_strength_Pa"], rcond=None)[0])
    coef = np.array(coef)

    def base(x):
        return coef @ np.array([1.0, x[0], x[1], x[0] * x[1]])

    def obs(df):
        out = []
        for _, r in df.iterrows():
            v = np.full(len(sig), np.nan)
            v[sig.index(r["p.normal_stress"])] = r["r.tau_strength_Pa"]
            out.append(([math.log(r["p.young_scale"]), r["p.friction_ss"], r["p.rolling_ss"]],
                        v, int(r["p.seed"])))
        return out
    names = s["coupling"]["design"]["knobs"]
    cen = s["coupling"]["design"]["centre"]
    xc = [math.log(cen["young_scale"]), cen["friction_ss"], cen["rolling_ss"]]
    seen = ["shear_check", "shear_jd"]
    tt = np.array([s["target_shear_Pa"][k] for k in sorted(s["target_shear_Pa"], key=float)])
    for loop in s["coupling"]["loops"]:
        m = joint.ShearLocal(base, [0, 1, 2], xc, obs(runs[runs["stage"].isin(seen)]),
                             population=[1, 2, 3, 4])
        want = loop["fits"]["shear"]["seed_factors"]
        assert {str(k): v for k, v in m.seed_factors().items()} == pytest.approx(want, abs=1e-6)
        k = loop["knobs"]
        x = [math.log(k["young_scale"]), k["friction_ss"], k["rolling_ss"]]
        # (the records hold the knobs to 6 digits, as the runs had them)
        assert m(x) == pytest.approx(loop["predicted"]["tau_Pa"], rel=1e-4)
        assert loop["shear_check"]["seeds"] == [1, 2, 3, 4]
        seen.append(loop["shear_check"]["stage"])
    assert names == ["young_scale", "friction_ss", "rolling_ss"]
    last = s["coupling"]["loops"][-1]
    assert last["score"] <= 1 and s["reached"] is True
    assert max(map(abs, last["shear_check"]["err_pct"])) <= 3.0
    assert abs(last["angle"]["error_pct"]) <= 0.5
    # the packings: seeds 2-4 weaker than seed 1, on which the corners ran
    assert all(v < -0.03 for kk, v in last["fits"]["shear"]["seed_factors"].items() if kk != "1")
    assert np.max(np.abs(100 * (np.array(s["final"]["shear_check"]["tau_Pa"]) - tt) / tt)) <= 3.0
