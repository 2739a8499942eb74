"""Soil-blade adhesion in the standard scene (data/tillage/blade_adhesion_2026-12-25/README.md),
recomputed from the frozen records: run07 of the areal study again at the commit that made the
scene's materials and contact laws functions reads every result to the bit; blade_adhesion
10 J/m2 at the Ln 0 edge (v 0.6 and 1.2 m/s) moves the power by -1.7 and +2.0 %, within the
centre replicates' sd of 3.9 %, and leaves the forward-speed exponent b_v at ~0.7 (the seed's
Table 6 reads 0.69 on this edge)."""
import math

import pytest

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed", "stubble_areal")
TIMING = ("wall", "_cost_s", "_per_s", "packing_wait_s")


def test_the_refactored_scene_reruns_a_study_run_to_the_bit():
    new = study_records(TIL / "blade_adhesion_2026-12-25")["run07"]
    old = study_records(TIL / "areal_study_2026-12-25")["run07"]
    assert new["git_commit"] != old["git_commit"] and new["params"]["blade_adhesion"] == 0.0
    assert all(new["params"][k] == old["params"][k] for k in POINT)
    compared = 0
    for k, v in old["results"].items():
        if any(t in k for t in TIMING) or k.startswith("eff."):
            continue
        assert new["results"][k] == v, k
        compared += 1
    assert compared >= 68                  # powers, torques, burial, flatness, depth, stubbles ...


def test_blade_adhesion_of_10_j_m2_moves_the_power_within_the_scatter():
    new = study_records(TIL / "blade_adhesion_2026-12-25")
    base = study_records(TIL / "areal_study_2026-12-25")
    pc = {}
    for run in ("run05", "run07"):
        r, b = new[f"{run}_ad10"], base[run]
        assert r["status"] == "ok" and r["params"]["blade_adhesion"] == 10.0
        assert all(r["params"][k] == b["params"][k] for k in POINT), run
        pc[run] = (r["results"]["power_total_0.9m_kW"], b["results"]["power_total_0.9m_kW"])
    shift = {k: 100 * (a / b - 1) for k, (a, b) in pc.items()}
    assert shift["run05"] == pytest.approx(-1.70, abs=0.01)
    assert shift["run07"] == pytest.approx(2.03, abs=0.01)
    assert max(abs(s) for s in shift.values()) < 3.9          # the centre replicates' sd [%]
    b_v = {arm: math.log(pc["run07"][i] / pc["run05"][i]) / math.log(2.0) for i, arm in
           enumerate(("adhesion", "plain"))}
    assert b_v["plain"] == pytest.approx(0.703, abs=0.001)
    assert b_v["adhesion"] == pytest.approx(0.757, abs=0.001)
