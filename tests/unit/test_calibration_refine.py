"""The angle refinement rule (calibration.next_root_step) on responses shaped like seed means."""
import math

import pytest

from paddydem import calibration


def jagged(x):
    # monotone trend (3 deg per unit) with a jag of +-0.6 deg on the scale of 0.1 units, like the
    # 3-seed mean angle vs surface energy of the standard heap (docs/calibration.md)
    return 20.0 + 3.0 * x + 0.6 * math.sin(60.0 * x)


def search(f, x0, target, slope, rounds, tol):
    pts = []
    x = x0
    for _ in range(rounds):
        y = f(x)
        pts.append((x, y))
        if abs(y - target) <= tol:
            return pts
        x = calibration.next_root_step(pts, target, slope)
    return pts


def test_converges_on_a_jagged_response():
    tol = 0.005 * 26.0
    pts = search(jagged, 3.11, 26.0, 3.0, 12, tol)
    assert abs(pts[-1][1] - 26.0) <= tol, pts


def test_bracket_shrinks_every_round():
    # a response with a jump at the crossing: no x meets the tolerance, the bracket must still
    # shrink (guard) instead of repeating one end
    def step(x):
        return 24.0 + 3.0 * x + (1.0 if x > 0.7 else 0.0)
    pts = search(step, 0.0, 27.0, 3.0, 10, 1e-9)
    widths = []
    for k in range(2, len(pts) + 1):
        below = [p[0] for p in pts[:k] if p[1] < 27.0]
        above = [p[0] for p in pts[:k] if p[1] > 27.0]
        if below and above:
            widths.append(min(above) - max(below))
    assert len(widths) >= 5
    assert all(b < a for a, b in zip(widths, widths[1:]))
    assert widths[-1] < 0.05


def test_a_knob_that_goes_against_the_model_is_given_up():
    # two rounds that say the angle falls with x, where the model says it rises: None (the
    # caller hands over to the next knob) instead of a step further into the wrong region
    assert calibration.next_root_step([(1.0, 22.0), (1.2, 21.0)], 26.0, 3.0) is None
    # the least-squares slope of all the rounds decides, not the last two
    x = calibration.next_root_step([(1.0, 22.0), (2.0, 25.0), (2.2, 24.8)], 26.0, 3.0)
    assert x is not None and x > 2.2


def test_steps_without_a_bracket_stay_within_max_step():
    x = calibration.next_root_step([(4.5, 29.0)], 30.0, 0.25, max_step=1.5)
    assert x == pytest.approx(6.0)


def test_zero_slope_is_an_error():
    with pytest.raises(ValueError):
        calibration.next_root_step([(1.0, 22.0)], 26.0, 0.0)


# ---- the pooled rule (calibration.next_pooled_step) against the bracket rule on noisy heaps ----
# A synthetic refinement shaped like the standard profile's (docs/calibration.md, 2026-12-17):
# true angle 26 + 2.67 (x - 2.856) deg per J/m2 of surface energy, every heap scattered by
# 1.6 deg (the pooled within-setting sd of the standard heaps), 4 seeds a round, 7 rounds, steps
# at most one BBD half range (1.0 J/m2), stop when a round's mean is within 0.5 %; the study
# starts from a BBD solution that is off by a random amount and uses a model slope that may be
# off by 2x either way.
TARGET, SLOPE, ROOT, HEAP_SD = 26.0, 2.67, 2.856, 1.6


def noisy_refinement(rule, rng, x0, model_slope, seeds=4, rounds=7, tol_pct=0.5):
    """(x of the best round by |error|, x where the rule would go next or stopped): as
    scripts/study_calibration.py's refine_angle does on one knob."""
    x, pts, runs, best = x0, [], [], None
    for _ in range(rounds):
        ys = [TARGET + SLOPE * (x - ROOT) + rng.gauss(0.0, HEAP_SD) for _ in range(seeds)]
        m = sum(ys) / seeds
        if best is None or abs(m - TARGET) < abs(best[1] - TARGET):
            best = (x, m)
        if abs(m - TARGET) <= tol_pct / 100 * TARGET:
            return best[0], x
        pts.append((x, m))
        runs += [(x, y) for y in ys]
        if rule == "pooled":
            nxt = calibration.next_pooled_step([r[0] for r in runs], [r[1] for r in runs], TARGET,
                                               model_slope, x_last=x, max_step=1.0)
        else:
            nxt = calibration.next_root_step(pts, TARGET, model_slope, max_step=1.0)
        if nxt is None:
            return best[0], x
        x = nxt
    return best[0], x


@pytest.mark.parametrize("slope_error", [0.5, 1.0, 2.0])
def test_pooled_rule_lands_nearer_the_true_root_than_the_bracket(slope_error):
    import random
    rms = {}
    for rule in ("bracket", "pooled"):
        errs = []
        for i in range(1000):
            rng = random.Random(i)     # the same heaps for both rules
            x0 = ROOT + random.Random(10_000 + i).gauss(0.0, 0.4)
            best_x, _ = noisy_refinement(rule, rng, x0, SLOPE * slope_error)
            errs.append(SLOPE * (best_x - ROOT))      # the true angle error there [deg]
        rms[rule] = math.sqrt(sum(e * e for e in errs) / len(errs))
    # measured with 4,000 studies: bracket 0.59 / 0.62 / 0.68 deg, pooled 0.52 / 0.48 / 0.47 deg
    # (slope error 0.5 / 1 / 2); with these 1,000: pooled / bracket 0.89 / 0.74 / 0.65
    assert rms["pooled"] < 0.93 * rms["bracket"], rms


def test_pooled_rule_steps_and_hands_over():
    # one x: the model slope through the round's mean
    assert calibration.next_pooled_step([2.0] * 4, [24.0] * 4, 26.0, 2.0) == pytest.approx(3.0)
    # tight runs outweigh a wrong model slope (1 against their 4 per unit: nearly 2.5, where
    # the model slope alone would step to 5.5)
    xs = [1.0] * 4 + [2.0] * 4
    ys = [20.0, 20.2, 19.8, 20.0, 24.0, 24.2, 23.8, 24.0]
    assert calibration.next_pooled_step(xs, ys, 26.0, 1.0) == pytest.approx(2.5, abs=0.05)
    # the trust region from the last round's x
    assert calibration.next_pooled_step(xs, ys, 40.0, 4.0, x_last=2.0, max_step=0.5) == 2.5
    # runs that say the knob goes the other way: None, the caller hands over
    assert calibration.next_pooled_step(xs, ys, 26.0, -1.0) is None
    with pytest.raises(ValueError):
        calibration.next_pooled_step(xs, ys, 26.0, 0.0)
