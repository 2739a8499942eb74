"""paddydem.packing_factors and scripts/shear_packing_factors.py: one strength factor per
packing seed, on synthetic runs with known factors and on a frozen study's records."""
import math

import numpy as np
import pandas as pd
import pytest

from paddydem import paths
from paddydem.packing_factors import fit_packing_factors

STEP_WEIGHT = paths.DATA / "calibration" / "standard_2026-12-20_a26_step_weight"


def synthetic_runs(factors, scatter, rng, points=4):
    # a Mohr-Coulomb strength in (log modulus, friction) times the packing's factor and a
    # within-packing scatter; each seed at its own few points, as a study's checks are
    rows = []
    for seed, f in factors.items():
        for _ in range(points):
            y, fr = math.exp(rng.uniform(0.9, 1.8)), rng.uniform(0.5, 0.9)
            for s in (50e3, 100e3, 150e3):
                tau = (5e3 + 30e3 * fr + s * (0.2 + 0.15 * math.log(y)))
                rows.append({"p.seed": seed, "p.normal_stress": s, "p.young_scale": y,
                             "p.friction_ss": fr, "p.rolling_ss": 0.2, "status": "ok",
                             "r.packing_solid_fraction": 0.496 + 0.05 * f,
                             "r.tau_strength_Pa": tau * math.exp(f + rng.normal(0, scatter))})
    return pd.DataFrame(rows)


def test_known_factors_come_back_within_their_errors():
    rng = np.random.default_rng(5)
    true = {1: 0.08, 2: -0.02, 3: -0.10, 4: 0.03, 5: 0.01}
    r = fit_packing_factors(synthetic_runs(true, 0.03, rng), knobs=("young_scale", "friction_ss",
                                                                    "rolling_ss"))
    assert r["knobs"] == ["young_scale", "friction_ss"]          # rolling never moved
    mean = np.mean(list(true.values()))
    z = [(math.log1p(s["factor"]) - (true[s["seed"]] - mean)) / (s["factor_se"] / (1 + s["factor"]))
         for s in r["seeds"]]
    assert max(map(abs, z)) < 3.5
    assert r["residual_sd"] == pytest.approx(0.03, rel=0.35)
    assert r["residual_sd_without"] > 1.5 * r["residual_sd"]
    # the solid fraction was made to follow the factor exactly: slope 1 / 0.05, R2 1
    assert r["solid_fraction_slope"] == pytest.approx(20.0, rel=0.2)
    assert r["solid_fraction_r2"] > 0.9


def test_no_factor_where_there_is_none():
    rng = np.random.default_rng(8)
    r = fit_packing_factors(synthetic_runs({s: 0.0 for s in range(1, 7)}, 0.03, rng))
    assert max(abs(s["factor"]) for s in r["seeds"]) < 4 * 0.03 / math.sqrt(12)
    assert r["residual_sd_without"] < 1.2 * r["residual_sd"]


def test_one_seed_is_refused():
    rng = np.random.default_rng(1)
    with pytest.raises(ValueError, match="one seed"):
        fit_packing_factors(synthetic_runs({1: 0.0}, 0.03, rng))


def test_the_frozen_26_deg_study_ran_its_shear_stage_on_its_strongest_packing(load_script, tmp_path,
                                                                             capsys):
    """data/calibration/standard_2026-12-20_a26_step_weight (56 shear runs, seeds 1-8): seed 1,
    on which the shear stage's corners and rounds ran, is the strongest of the 8 (+9.8 %
    over the seeds' geometric mean), the packings differ by more than the scatter within one,
    and the denser packings are the stronger."""
    r = fit_packing_factors(pd.read_csv(STEP_WEIGHT / "shear_responses.csv"))
    f = {s["seed"]: s["factor"] for s in r["seeds"]}
    assert sorted(f) == list(range(1, 9)) and r["n"] == 56
    assert f[1] == pytest.approx(0.098, abs=0.002) and sorted(f.values())[-1] == f[1]
    assert r["between_sd"] > 1.5 * r["residual_sd"]
    assert r["solid_fraction_slope"] > 0 and r["solid_fraction_r2"] > 0.4
    mod = load_script("shear_packing_factors")
    out = tmp_path / "f.md"
    assert mod.main([str(STEP_WEIGHT), "--out", str(out)]) == 0
    assert "| 1 | 33 | 0.4984 | +9.8 |" in out.read_text()
    with pytest.raises(SystemExit, match="exists; not overwritten"):
        mod.main([str(STEP_WEIGHT), "--out", str(out)])
    with pytest.raises(SystemExit, match="no shear_responses.csv"):
        mod.main([str(tmp_path / "nothing")])


def test_twelve_packings_at_one_point_differ_by_one_factor_each():
    """data/calibration/shear_packings_standard_2026-12-20 (36 runs: seeds 1-12 at the first
    shear check's point, 50/100/150 kPa; README there): the packings scatter more at 50 kPa
    than at 100-150, seed 1 (the shear stage's packing) is the strongest, and a packing's
    deviation from the mean at one stress predicts its deviation at the next (the one factor
    per seed that joint.ShearLocal fits)."""
    runs = pd.read_csv(paths.DATA / "calibration" / "shear_packings_standard_2026-12-20"
                       / "responses.csv")
    tau = runs.pivot_table(index="p.seed", columns="p.normal_stress", values="r.tau_strength_Pa")
    assert list(tau.index) == list(range(1, 13)) and list(tau.columns) == [50e3, 100e3, 150e3]
    sd = (tau.std() / tau.mean()).to_numpy()
    assert sd == pytest.approx([0.091, 0.042, 0.043], abs=0.002)
    assert tau.idxmax().tolist() == [1, 1, 5] and tau.loc[1, 50e3] == pytest.approx(61921, abs=1)
    dev = np.log(tau / tau.mean())
    assert dev.corr().to_numpy()[[0, 1], [1, 2]].min() > 0.7
    r = fit_packing_factors(runs)
    assert r["residual_sd"] < 0.7 * r["residual_sd_without"] and r["between_sd"] > r["residual_sd"]
