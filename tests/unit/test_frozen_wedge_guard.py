"""The jam guard's wedge rule at the half and the doubled step, from the frozen records
(data/tillage/wedge_guard_ab_2026-12-21/README.md; docs/tillage.md "The wedge rule").

1. The rule acts by the time a stubble touches two tiller parts: every stubble it took out was
   wedged for the rule's 20 ms, and the others for less.
2. With the rule the doubled step with x4 straw reads PC within ~2 % of the half step with
   Table 3 straw at the four 1.2 m/s points, where without it the same pairs read ~6 % lower.
3. The rule lowers the half step's power through the stubbles' share of the rear shaft.
"""
import numpy as np

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
WEDGE = TIL / "wedge_guard_ab_2026-12-21"
AB = TIL / "step_mass_ab_2026-12-21"
POINTS = ("run07", "run08", "run11", "run12")


def test_the_wedge_rule_takes_out_only_stubbles_wedged_for_its_time():
    recs = study_records(WEDGE)
    assert sorted(recs) == sorted(f"{r}_{arm}" for r in POINTS for arm in ("m1_c05_w20", "m4_c10_w20"))
    n_wedged = 0
    for run, rec in recs.items():
        r = rec["results"]
        assert rec["params"]["stubble_wedge_time"] == 0.02
        taken = {str(e["stubble"]) for e in r["stubble_jammed"]}
        for e in r["stubble_jammed"]:
            assert e["rule"] in ("wedged", "overlap")
            if e["rule"] == "wedged":
                n_wedged += 1
                assert e["wedged_s"] >= 0.02 - 1e-9
            else:
                assert e["overlap_mm"] >= 3.0 - 0.2
        for sid, longest in r["stubble_wedge_longest_s"].items():
            if sid not in taken:
                assert longest < 0.02, (run, sid)
    assert n_wedged >= 5


def test_with_the_wedge_rule_the_doubled_step_reads_the_half_steps_power(load_script):
    cmp = load_script("compare_tillage_runs")
    half = cmp.load(WEDGE, "_m1_c05_w20")
    tab, _ = cmp.shifts(cmp.paired(half, cmp.load(WEDGE, "_m4_c10_w20")))
    assert abs(tab.loc["PC", "mean"]) < 2.0 and tab.loc["PC", "sd"] < 1.5
    assert abs(tab.loc["PC_rear", "mean"]) < 3.0
    # the same pairs without the rule: the jam study against the heavy-straw study
    old, _ = cmp.shifts(cmp.paired(cmp.load(TIL / "standard_study_2026-12-18_jam"),
                                   cmp.load(TIL / "heavy_straw_study_2026-12-21")).loc[list(POINTS)])
    assert old.loc["PC", "mean"] < -4 and old.loc["PC_rear", "mean"] < -5


def test_the_wedge_rule_lowers_the_half_steps_power_by_the_stubbles_share(load_script):
    cmp = load_script("compare_tillage_runs")
    plain, ruled = cmp.load(AB, "_m1_c05"), cmp.load(WEDGE, "_m1_c05_w20")
    tab, _ = cmp.shifts(cmp.paired(plain, ruled))
    assert tab.loc["PC", "lower"] == 4 and -9 < tab.loc["PC", "mean"] < -3
    k = cmp.kind_shifts(plain, ruled).set_index(["shaft", "kind"])
    assert k.loc[("rear", "stubble"), "shift_Nm"] < -4 and k.loc[("rear", "stubble"), "p"] < 0.05
    assert np.isclose(k.loc[("rear", "stubble"), "pct_of_shaft"], tab.loc["PC_rear", "mean"], atol=3.0)
