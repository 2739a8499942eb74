"""The three-step convergence check of the tillage torque on the smoke scene, from the frozen
records (data/tillage/dt3_smoke_2026-12-21/README.md; docs/tillage.md "Mass-scaled straw").

1. Each seed ran on one packing at three steps in the ratio 1 : 2 : 4 (the same soil spheres).
2. The torque does not follow the step: paired against the finest step, both coarser ones read
   within a few per cent and their 95 % CIs hold zero.
"""

import numpy as np
from scipy import stats

from paddydem import paths
from paddydem.records import study_records

DIR = paths.DATA / "tillage" / "dt3_smoke_2026-12-21"


def test_three_steps_on_the_same_packings():
    recs = list(study_records(DIR).values())
    assert len(recs) == 36 and all(r["status"] == "ok" for r in recs)
    by_seed = {}
    for r in recs:
        by_seed.setdefault(r["params"]["seed"], {})[r["params"]["dt_factor"]] = r["results"]
    assert sorted(by_seed) == list(range(1, 13))
    for seed, lv in by_seed.items():
        assert sorted(lv) == [0.075, 0.15, 0.3], seed
        assert len({lv[d]["n_soil"] for d in lv}) == 1, seed          # one packing per seed
        assert np.isclose(lv[0.15]["dt_s"], 2 * lv[0.075]["dt_s"], rtol=1e-9)
        assert np.isclose(lv[0.3]["dt_s"], 4 * lv[0.075]["dt_s"], rtol=1e-9)
        assert all(lv[d]["n_straw"] == 0 and lv[d]["n_stubble"] == 0 for d in lv), seed


def test_the_torque_does_not_follow_the_step(load_script):
    pc = load_script("paired_check")
    d = pc.load([DIR], "p.dt_factor", "r.torque_front_Nm", "p.seed")
    tab = pc.paired(d, "p.dt_factor", "r.torque_front_Nm", "p.seed", 0.075, relative=True)
    tab = tab.set_index("p.dt_factor")
    for step in (0.15, 0.3):
        assert tab.loc[step, "n"] == 12
        assert abs(tab.loc[step, "diff_pct"]) < 3.0
        assert abs(tab.loc[step, "diff_pct"]) < tab.loc[step, "ci95"]      # CI holds zero
    # the same numbers straight from the records' torques (the script's arithmetic checked)
    wide = d.pivot_table(index="p.seed", columns="p.dt_factor", values="r.torque_front_Nm")
    ratio = 100 * (wide[0.3] / wide[0.075] - 1)
    assert np.isclose(ratio.mean(), tab.loc[0.3, "diff_pct"])
    assert np.isclose(stats.ttest_1samp(ratio, 0).pvalue, tab.loc[0.3, "p"])
