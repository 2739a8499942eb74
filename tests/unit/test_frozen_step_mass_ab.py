"""The straw's mass at the half step, with each shaft's torque split by body kind, from the frozen
records (data/tillage/step_mass_ab_2026-12-21/README.md; docs/tillage.md "Where the doubled
step's shift sits").

1. Runs are deterministic across commits: the x1 arm reproduces the jam study's runs (2026-12-18)
   bit for bit, and the x4 run08 the heavy-straw study's half-step retry.
2. The kinds (probes.TorqueByKind) add up to each shaft's torque.
3. At the same step, x4 straw lowers the rear shaft's power, and the whole drop is the stubbles'
   share (wedged stubbles), not the soil's or the straw's: the heavy-straw study's "step" shift
   of the rear shaft is mostly the mass scale acting on the stubbles.
"""
import numpy as np

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
AB = TIL / "step_mass_ab_2026-12-21"
POINTS = ("run07", "run08", "run11", "run12")
KINDS = ("soil_plough", "soil_pan", "straw", "stubble", "other")


def test_the_x1_arm_reproduces_the_jam_study_bit_for_bit():
    ab, jam = study_records(AB), study_records(TIL / "standard_study_2026-12-18_jam")
    heavy = study_records(TIL / "heavy_straw_study_2026-12-21")
    assert sorted(ab) == sorted(f"{r}_m{m}_c05" for r in POINTS for m in (1, 4))
    for run in POINTS:
        a, j = ab[f"{run}_m1_c05"], jam[run]
        assert a["git_commit"] != j["git_commit"]          # other code, the same run
        for k in ("power_total_0.9m_kW", "power_front_W", "power_rear_W", "straw_burial_rate_pct"):
            assert a["results"][k] == j["results"][k], (run, k)
    # heavy-straw run08 blew up at the doubled step and was redone at half of it: the x4 arm
    assert heavy["run08"]["results"]["dt_retry_scale"] == 0.5
    assert (ab["run08_m4_c05"]["results"]["power_total_0.9m_kW"]
            == heavy["run08"]["results"]["power_total_0.9m_kW"])


def test_the_kinds_add_up_to_each_shafts_torque():
    # the split samples every 10 steps, the torque probe every 5: with wedged stubbles' bursts
    # (up to 190 N m for a few samples) the two means differ by up to ~3 % (0.2 % at the same
    # sampling, tests/scenes/test_tillage.py)
    rel = []
    for run, rec in study_records(AB).items():
        r = rec["results"]
        assert r["torque_split_cost_s"] < 0.03 * r["wall_tillage_s"]     # the probe's cost
        for shaft in ("front", "rear"):
            parts = [r[f"torque_{shaft}_{k}_Nm"] for k in KINDS]
            assert parts[-1] == 0.0
            rel.append(sum(parts) / r[f"torque_{shaft}_Nm"] - 1)
    rel = np.abs(rel)
    assert rel.max() < 0.04 and rel.mean() < 0.015


def test_heavier_straw_lowers_the_rear_shaft_through_the_stubbles_share(load_script):
    cmp = load_script("compare_tillage_runs")
    light, heavy = cmp.load(AB, "_m1_c05"), cmp.load(AB, "_m4_c05")
    tab, _ = cmp.shifts(cmp.paired(light, heavy))
    assert tab.loc["PC_rear", "lower"] == 4 and tab.loc["PC_rear", "mean"] < -5
    k = cmp.kind_shifts(light, heavy).set_index(["shaft", "kind"])
    rear_stubble = k.loc[("rear", "stubble")]
    assert rear_stubble["p"] < 0.05 and rear_stubble["shift_Nm"] < -4
    # the stubble's share is the rear shaft's drop; the soil's and the straw's are not
    assert abs(rear_stubble["pct_of_shaft"] - tab.loc["PC_rear", "mean"]) < 2.0
    for kind in ("soil_plough", "soil_pan", "straw"):
        assert k.loc[("rear", kind), "p"] > 0.05, kind
    # in the reference (Table 3 straw) wedged stubbles carry a tenth of the rear shaft's torque
    assert rear_stubble["before_Nm"] > 0.1 * light["r.torque_rear_Nm"].mean()
