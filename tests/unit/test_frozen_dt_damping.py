"""The standard profile's time-step rule against the frozen runs that chose it
(data/calibration/dt_damping_standard_2026-12-21, README there): every heap and shear step the
profile gives lies at or below a step observed stable at that restitution and below every step
that failed, and the longer steps changed neither the angle nor the strength beyond the noise."""
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from paddydem import paths
from paddydem.records import study_records
from paddydem.sim import materials

FROZEN = paths.DATA / "calibration" / "dt_damping_standard_2026-12-21"


def records(sub):
    return list(study_records(FROZEN / sub).values())


def normal_mode_factor(e):
    """The first rule tried (commit b1a9c56, the dt_pb runs): the normal mode's damping only."""
    log_e = math.log(e)
    zeta = math.sqrt(5.0 / 6.0) * -log_e / math.sqrt(log_e ** 2 + math.pi ** 2)
    return math.sqrt(1.0 + zeta ** 2) - zeta


def observed():
    """(lowest restitution, step / P-wave step, ok) of every PB heap run with dt_damping."""
    out = []
    for sub, factor in (("dt_pb", normal_mode_factor), ("dt_pb2", materials.damped_step_factor),
                        ("dt_pb3", materials.damped_step_factor)):
        for r in records(sub):
            p = r["params"]
            e = min(p["restitution_ss"], p["restitution_sw"])
            step = p["dt_factor"] * factor(e)
            if r["status"] == "ok":
                assert r["results"]["dt_pwave_factor"] == pytest.approx(step)
            out.append((e, step, r["status"] == "ok"))
    return out


def profile():
    return json.loads((paths.DATA / "calibration" / "profiles.json").read_text())["standard"]


def test_the_heap_rule_stays_inside_what_was_seen_stable():
    obs = observed()
    failed = [(e, s) for e, s, ok in obs if not ok]
    # the six e 0.2 heaps under the normal-mode rule (0.667 x P-wave), and 4 of the same six
    # at dt_factor 1.27 under the rolling-mode rule (0.621; dt_pb3): every failure at e 0.2
    assert len(failed) == 10 and {e for e, _ in failed} == {0.2}
    assert min(s for _, s in failed) == pytest.approx(1.27 * materials.damped_step_factor(0.2))
    rep = profile()["repose"]
    assert rep["dt_damping"] is True
    for e in sorted({e for e, _, _ in obs}):
        rule = rep["dt_factor"] * materials.damped_step_factor(e)
        stable = [s for e2, s, ok in obs if ok and e2 == e]
        assert stable and rule <= max(stable) * (1 + 1e-9), (e, rule, stable)
        assert all(rule < s for e2, s in failed if e2 == e)
    # the normal-mode rule would have run the e 0.2 heaps where they failed
    assert sum(s == pytest.approx(normal_mode_factor(0.2)) for _, s in failed) == 6


def test_a_longer_step_fails_at_low_restitution_first():
    # dt_pb3: the 12 PB heaps at dt_factor 1.27 (1.12 x the profile's): the e 0.3 and 0.6 heaps
    # ran (0.712 and 0.969 x P-wave), 4 of the 6 at e 0.2 did not come to rest before the lift
    # (0.621): the rule's damping factor falls too slowly toward low restitution to carry one
    # dt_factor much past the profile's, so the profile stays at 1.13
    runs = [(min(r["params"]["restitution_ss"], r["params"]["restitution_sw"]), r["status"])
            for r in records("dt_pb3")]
    assert len(runs) == 12
    assert all(st == "ok" for e, st in runs if e > 0.2)
    assert sum(st != "ok" for e, st in runs if e == 0.2) == 4
    assert profile()["repose"]["dt_factor"] < 1.27


def test_longer_heap_steps_leave_the_angle_within_its_noise():
    old = pd.read_csv(FROZEN / "panel_a27v5" / "responses.csv").set_index("p.seed")["r.angle_deg"]
    new = pd.read_csv(FROZEN / "dt_a27v5" / "responses.csv").set_index("p.seed")["r.angle_deg"]
    d = (new - old).dropna()
    assert len(d) == 12
    assert stats.ttest_1samp(d, 0.0).pvalue > 0.05
    assert abs(d.mean()) < 1.5                  # deg; one heap scatters by ~2
    # the step the profile now gives at restitution 0.4 is no longer than the one checked
    rep = profile()["repose"]
    checked = pd.read_csv(FROZEN / "dt_a27v5" / "responses.csv")["r.dt_pwave_factor"].min()
    assert rep["dt_factor"] * materials.damped_step_factor(0.4) <= checked


def test_longer_shear_steps_leave_the_strength_within_a_fraction_of_the_tolerance():
    new = pd.read_csv(FROZEN / "dt_shear" / "responses.csv")
    ref = pd.read_csv(FROZEN / "shear_reference.csv")
    key = ["p.seed", "p.normal_stress"]
    m = new.merge(ref, on=key, suffixes=("", "_ref"))
    assert len(m) == 12
    rel = 100.0 * (m["r.tau_strength_Pa"] / m["r.tau_strength_Pa_ref"] - 1.0)
    assert abs(rel.mean()) < 1.0 and rel.abs().max() < 1.5          # % (tolerance 3 %)
    sh = profile()["shear"]
    checked = new["r.dt_pwave_factor"].min()
    # the shear's lowest pair restitution: no table value of these runs is below the data's
    lowest = materials.lowest_restitution(materials.load(), ["soil_plough", "steel", "stubble"])
    assert lowest == 0.3 and min(new["p.restitution_ss"].min(), new["p.restitution_sb"].min()) > lowest
    assert sh["dt_damping"] is True
    assert sh["dt_factor"] * materials.damped_step_factor(lowest) <= checked
    assert np.all(new["r.steps"] < m["r.steps_ref"])
