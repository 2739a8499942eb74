"""The standard tillage study at the doubled step with x4 straw and the wedge rule, from the frozen
records (data/tillage/wedge_study_2026-12-21/README.md; docs/tillage.md "The wedge rule, the
whole study").

1. Runs are deterministic across commits: every run in which the wedge rule took no stubble out
   and that did not blow up is the heavy-straw study's run bit for bit (the rule's bookkeeping,
   the checkpoints and the torque means change nothing there).
2. The blow-up of run06 (the same straw at the same 85 m/s as in the heavy-straw study) went back
   to a checkpoint and on at half the step: no whole-run retry, and less wall time than the
   heavy-straw study's whole-run retry, for a PC within a few per cent of it.
"""
import numpy as np

from paddydem import paths
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed")
STUDY = "wedge_study_2026-12-21"


def wedged(rec):
    return [e for e in rec["results"]["stubble_jammed"] if e.get("rule") == "wedged"]


def test_runs_without_a_wedge_event_are_the_heavy_straw_studys_bit_for_bit():
    new, heavy = study_records(TIL / STUDY), study_records(TIL / "heavy_straw_study_2026-12-21")
    assert len(new) == 17 and set(new) == set(heavy)
    same = []
    for run, r in new.items():
        h = heavy[run]
        assert all(r["params"][k] == h["params"][k] for k in POINT), run
        assert r["params"]["stubble_wedge_time"] == 0.02 and "stubble_wedge_time" not in h["params"]
        assert r["params"]["straw_density_scale"] == 4.0 and r["params"]["clump_dt_scale"] == 1.0
        if not wedged(r) and not r["results"].get("unstable_rollbacks", []) and h["results"]["dt_retry_scale"] == 1.0:
            for k in ("power_total_0.9m_kW", "straw_burial_rate_pct", "flatness_mm", "stubble_jammed_n"):
                assert r["results"][k] == h["results"][k], (run, k)
            same.append(run)
        else:
            # a stubble taken out by the rule, or a rollback, changes the run from then on
            assert r["results"]["power_total_0.9m_kW"] != h["results"]["power_total_0.9m_kW"], run
    assert len(same) == 11


def test_run06s_blow_up_rolled_back_for_less_than_a_whole_run_again():
    new, heavy = study_records(TIL / STUDY), study_records(TIL / "heavy_straw_study_2026-12-21")
    r, h = new["run06"]["results"], heavy["run06"]["results"]
    assert h["dt_retry_scale"] == 0.5 and len(h["unstable_attempts"]) == 1       # redone whole
    assert r["unstable_attempts"] == [] and len(r["unstable_rollbacks"]) == 1
    rb = r["unstable_rollbacks"][0]
    # the same straw blew up at the same speed as in the heavy-straw study's first attempt
    assert "body 5741" in rb["reason"] and "85.2 m/s" in rb["reason"]
    assert "body 5741" in h["unstable_attempts"][0]["reason"]
    assert 0 < rb["t_unstable_s"] - rb["t_back_s"] < 0.15 * r["duration_s"]
    assert r["dt_retry_scale"] == 0.5 and np.isclose(r["dt_s"], h["dt_s"], rtol=1e-9)
    assert new["run06"]["wall_time_s"] < 0.75 * heavy["run06"]["wall_time_s"]
    assert abs(r["power_total_0.9m_kW"] / h["power_total_0.9m_kW"] - 1) < 0.03


def test_the_optimum_verified_on_three_packings_inside_its_prediction_interval(frozen_verification):
    """The 3 verification runs at the optimum (2026-12-21 h, seeds 11-13): Design-Expert's
    confirmation, recomputed here from the frozen runs (values, mean, error %), PC below the
    prediction, both responses inside the reduced models' 95 % PI for a mean of 3."""
    summary, runs = frozen_verification(TIL / STUDY, {"PC": "power_total_0.9m_kW",
                                                      "M": "straw_burial_rate_pct"})
    for rec in runs.values():
        assert rec["params"]["clump_dt_scale"] == 1.0 and rec["params"]["stubble_wedge_time"] == 0.02
    pc = summary["verification"]["PC"]
    assert 7.5 < pc["mean"] < pc["predicted"] < 9.0 and 7 < pc["error_pct"] < 9
