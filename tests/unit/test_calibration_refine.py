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
