"""Lifted-cylinder heaps (272 soil spheres of 20 mm, seed 001 sizes) show the physics:
the fitted angle rises with soil-soil static friction and with rolling friction; the damped
time-step rule sets the step a low restitution needs.

Each pair differs in one parameter only (same seed, same cached packing). The margins (3 deg)
are well above the sector-to-sector standard error of one heap (about 1.5 deg) and were chosen
before the runs; a heap that stays a column or a fit on too few sectors fails the test.
"""
import pytest

from conftest import run_table

# one worker makes the module's YADE runs once (run_tests.sh: pytest-xdist --dist loadgroup)
pytestmark = pytest.mark.xdist_group("repose_heaps")

BASE = {"seed": 3, "lift_speed": 0.15, "settle_max_s": 2.0}


@pytest.fixture(scope="module")
def heaps(tmp_path_factory):
    # spheres roll: friction only shows once rolling is resisted (and rolling once sliding is)
    rows = [dict(BASE, description="mu_low", friction_ss=0.2, rolling_ss=0.3),
            dict(BASE, description="mu_high", friction_ss=0.8, rolling_ss=0.3),
            dict(BASE, description="roll_off", friction_ss=0.6, rolling_ss=0.0),
            dict(BASE, description="roll_high", friction_ss=0.6, rolling_ss=0.3),
            # the damped time-step rule at a low restitution (the standard profile's dt_factor)
            dict(BASE, description="damped_step", friction_ss=0.6, rolling_ss=0.3,
                 restitution_ss=0.2, dt_damping=True, dt_factor=1.13)]
    return run_table("repose", rows, tmp_path_factory.mktemp("repose"))


def angle(rec):
    r = rec["results"]
    assert r["n_sectors"] >= 6, r
    assert r["heap_height_m"] < 0.9 * rec["params"]["fill_height"], "the column did not collapse"
    return r["angle_deg"]


def test_angle_rises_with_friction(heaps):
    lo, hi = angle(heaps["mu_low"]), angle(heaps["mu_high"])
    assert hi > lo + 3.0, (lo, hi)


def test_angle_rises_with_rolling_friction(heaps):
    lo, hi = angle(heaps["roll_off"]), angle(heaps["roll_high"])
    assert hi > lo + 3.0, (lo, hi)


def test_record_has_fit_and_particles(heaps):
    rec = heaps["mu_low"]
    assert {"heap.csv", "fit.json"} <= set(rec["files"])
    assert rec["results"]["n_particles"] > 200
    assert rec["results"]["particle_steps_per_s"] > 0


def test_damped_step_rule_sets_the_time_step_and_the_heap_forms(heaps):
    from paddydem.sim import materials
    plain, damped = heaps["roll_high"], heaps["damped_step"]
    factor = damped["results"]["dt_pwave_factor"]
    # lowest restitution: soil-soil 0.2 (soil-steel keeps its 0.6)
    assert factor == pytest.approx(1.13 * materials.damped_step_factor(0.2))
    assert plain["results"]["dt_pwave_factor"] == pytest.approx(0.5)
    # same packing and moduli, so the same P-wave step: the steps differ by the factors alone
    assert damped["results"]["dt_s"] / plain["results"]["dt_s"] == pytest.approx(factor / 0.5)
    assert damped["status"] == "ok"          # the column came to rest before the lift
    angle(damped)
