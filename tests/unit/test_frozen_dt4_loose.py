"""The doubled step in the two-shaft standard scene without straw or stubble, from the frozen
records (data/tillage/dt4_loose_2026-12-21/README.md; docs/tillage.md "Mass-scaled straw").

1. Each seed ran on one packing at two steps, 1 : 2, with no clump in the scene (so nothing
   halved the step) and both shafts at 130 mm.
2. The soil's own step shifts PC by about a per cent, a third of the heavy-straw study's shift
   (whose rear shaft read -8.4 % at this Ln), and the scatter between packings is small.
"""

import numpy as np

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
DIR = TIL / "dt4_loose_2026-12-21"


def test_two_steps_on_the_same_packings_without_clumps():
    recs = list(study_records(DIR).values())
    assert len(recs) == 16 and all(r["status"] == "ok" for r in recs)
    by_seed = {}
    for r in recs:
        assert r["results"]["n_straw"] == 0 and r["results"]["n_stubble"] == 0
        assert r["params"]["rear_offset_z"] == 0.0 and r["results"]["shaft_depths_m"] == [0.13, 0.13]
        by_seed.setdefault(r["params"]["seed"], {})[r["params"]["dt_factor"]] = r["results"]
    assert sorted(by_seed) == list(range(1, 9))
    for seed, lv in by_seed.items():
        assert lv[0.15]["n_soil"] == lv[0.3]["n_soil"], seed
        assert np.isclose(lv[0.3]["dt_s"], 2 * lv[0.15]["dt_s"], rtol=1e-9), seed


def test_the_soil_step_alone_shifts_pc_by_about_a_per_cent(load_script):
    pc = load_script("paired_check")
    shift, runs = {}, {}
    for resp in ("r.power_total_0.9m_kW", "r.power_rear_0.9m_kW"):
        runs[resp] = d = pc.load([DIR], "p.dt_factor", resp, "p.seed")
        tab = pc.paired(d, "p.dt_factor", resp, "p.seed", 0.15, relative=True).set_index("p.dt_factor")
        shift[resp] = tab.loc[0.3]
        assert shift[resp]["n"] == 8
    assert -2.5 < shift["r.power_total_0.9m_kW"]["diff_pct"] < 0
    # well short of the heavy-straw study's rear shaft at Ln 0 (-8.4 %): beyond this CI
    rear = shift["r.power_rear_0.9m_kW"]
    assert rear["diff_pct"] - rear["ci95"] > -5.0
    # the packings' scatter without straw and stubble: ~2 % of PC
    lv = pc.levels(runs["r.power_total_0.9m_kW"], "p.dt_factor",
                   "r.power_total_0.9m_kW").set_index("p.dt_factor")
    assert (lv["sd"] / lv["mean"] < 0.03).all()
