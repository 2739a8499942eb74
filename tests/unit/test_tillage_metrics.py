"""Unit tests of paddydem.tillage_metrics (plain Python)."""
import math

import numpy as np
import pytest

from paddydem import tillage_metrics as tm


def _bed(heights_fn, nx=10, ny=12, cell=0.02, r=0.01):
    """One sphere per cell whose top is heights_fn(x, y); returns xyz, r, edges."""
    xe = np.arange(nx + 1) * cell
    ye = np.arange(ny + 1) * cell
    xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
    pts = [(x, y, heights_fn(x, y) - r) for x in xc for y in yc]
    # add buried spheres below that must not change the surface
    pts += [(x, y, heights_fn(x, y) - 5 * r) for x in xc for y in yc]
    return np.array(pts), r, xe, ye


def test_flatness_flat_bed_is_zero():
    xyz, r, xe, ye = _bed(lambda x, y: 0.22)
    grid = tm.surface_grid(xyz, r, xe, ye)
    K, Kj = tm.flatness(grid)
    assert K == pytest.approx(0.0, abs=1e-12)
    assert len(Kj) == 10


def test_flatness_wavy_matches_eq4_by_hand():
    amp, lam = 0.01, 0.08
    f = lambda x, y: 0.22 + amp * math.sin(2 * math.pi * y / lam) + 0.003 * x
    xyz, r, xe, ye = _bed(f)
    grid = tm.surface_grid(xyz, r, xe, ye)
    K, Kj = tm.flatness(grid)
    # by hand: Eq. (4) for each cross-section j (constant x): sample sd over its n_j points
    yc = 0.5 * (ye[1:] + ye[:-1])
    by_hand = []
    for x in 0.5 * (xe[1:] + xe[:-1]):
        b = [f(x, y) for y in yc]
        mean = sum(b) / len(b)
        by_hand.append(math.sqrt(sum((v - mean) ** 2 for v in b) / (len(b) - 1)))
    assert K == pytest.approx(sum(by_hand) / len(by_hand), rel=1e-9)
    assert K > 0.005          # clearly not flat (a sine of amplitude 1 cm has sd ~ 7 mm)


def test_buried_clump_below_surface_and_not_on_top():
    xyz, r, xe, ye = _bed(lambda x, y: 0.22)
    grid = tm.surface_grid(xyz, r, xe, ye)
    rs = 0.0025
    below = (0.1, 0.1, 0.22 - 0.03)          # 3 cm under the surface
    on_top = (0.1, 0.1, 0.22 + rs)           # lying on the surface
    just_under = (0.05, 0.05, 0.22 - rs)     # cross-section just covered: buried
    half = (0.05, 0.15, 0.22)                # half sunk: not buried
    flags = tm.buried([below, on_top, just_under, half], rs, grid, xe, ye)
    assert flags.tolist() == [True, False, True, False]
    # with a margin of one grain radius the just-covered straw counts as on the surface
    assert tm.buried([below, just_under], rs, grid, xe, ye, margin=0.01).tolist() == [True, False]


def test_burial_rate_pooled_and_per_bin():
    com_before = np.array([[0.1, 0.1, 0.23], [0.3, 0.1, 0.23], [0.1, 0.3, 0.23], [0.3, 0.3, 0.23]])
    mass = np.array([1.0, 2.0, 3.0, 4.0])
    xe = ye = np.array([0.0, 0.2, 0.4])
    before = tm.bin_masses(com_before, mass, np.ones(4, bool), xe, ye)
    after = tm.bin_masses(com_before, mass, np.array([False, True, False, False]), xe, ye)
    pooled, per = tm.burial_rate(before, after)
    assert pooled == pytest.approx(80.0)
    assert per[1, 0] == pytest.approx(0.0) and per[0, 0] == pytest.approx(100.0)


def test_tillage_depth_and_stability():
    xe = np.array([0.0, 0.1, 0.2])
    p0 = np.array([[0.05, 0, 0.20], [0.05, 0, 0.10], [0.15, 0, 0.05], [0.15, 0, 0.2]])
    p1 = p0.copy()
    p1[0, 0] += 0.1        # moved, bottom at 0.19 -> depth 0.03
    p1[2, 2] += 0.05       # moved, bottom at 0.04 -> depth 0.18
    d = tm.tillage_depths(p0, p1, 0.01, 0.22, xe)
    assert d == pytest.approx([0.03, 0.18])
    assert tm.depth_stability([0.2, 0.21, 0.22]) == pytest.approx((1 - 0.01 / 0.21) * 100)


def test_power_and_scaling():
    t = np.linspace(0, 4, 401)
    soil = -100.0 * np.ones_like(t)          # soil resists forward rotation: negative about +y
    soil[t < 1.8] = 0.0
    T, P = tm.mean_power(t, soil, 28.0, (1.8, 3.8))
    assert T == pytest.approx(100.0) and P == pytest.approx(2800.0)
    assert tm.scale_to_shaft(P, 4, 24) == pytest.approx(16800.0)
    assert tm.rpm_to_rad_s(270) == pytest.approx(28.274, rel=1e-4)


def test_scene_layout_depths_and_profiles():
    """Shaft heights from depth and Ln (plain Python part of the scene module)."""
    from paddydem import parameters
    from paddydem.sim.scenes import tillage as sc
    p = parameters.defaults("tillage")
    H, shafts, t_end, win = sc.layout(p, 0.245)
    assert H == pytest.approx(0.22)
    (nf, xf, zf, df), (nr, xr, zr, dr) = shafts
    assert (nf, nr) == ("front", "rear")
    assert dr == pytest.approx(0.21) and df == pytest.approx(0.21 - 0.04)
    assert zr - zf == pytest.approx(p["rear_offset_z"])          # Ln: rear lower
    assert xf - xr == pytest.approx(p["rear_offset_x"])          # Lc
    assert zf - 0.245 == pytest.approx(H - df)                   # blade tips at the front depth
    (f0, f1), (r0, r1) = win
    v, lc, margin = p["forward_speed"], p["rear_offset_x"], p["window_end_margin"]
    assert 0 < f0 < f1 < t_end and 0 < r0 < r1 < t_end
    assert r0 - f0 == pytest.approx(lc / v) and r1 - f1 == pytest.approx(lc / v)  # same x, later
    # the windows close window_end_margin before the end wall, the run 3 cm before it
    assert t_end - r1 == pytest.approx((margin - 0.03) / v)
    assert p["length"] - 0.245 - (xf + v * f1) == pytest.approx(margin)
    lifts = sc.lift_times(p, shafts, 0.245, t_end)
    assert lifts[0] == pytest.approx(t_end - lc / v) and lifts[1] is None   # front lifted out at its end
    # the other reading of Ln: the front shaft at a fixed depth, the rear one Ln below it
    _, shafts, _, _ = sc.layout(dict(p, front_depth=0.13, rear_offset_z=-0.08), 0.245)
    (_, _, zf, df), (_, _, zr, dr) = shafts
    assert df == pytest.approx(0.13) and dr == pytest.approx(0.21) and zr - zf == pytest.approx(-0.08)
    _, shafts, _, _ = sc.layout(dict(p, front_depth=0.13, rear_offset_z=0.0), 0.245)
    assert shafts[0][3] == pytest.approx(0.13) and shafts[1][3] == pytest.approx(0.13)
    with pytest.raises(ValueError, match="less than 5 mm"):
        sc.layout(dict(p, front_depth=0.2, rear_offset_z=-0.08), 0.245)
    eff = sc.effective_params(dict(p, profile="smoke"), {"profile": "table", "depth": "table"})
    assert eff["n_shafts"] == 1 and eff["length"] == 0.6
    eff = sc.effective_params(dict(p, profile="smoke", n_shafts=2), {"n_shafts": "table"})
    assert eff["n_shafts"] == 2                                   # a table column wins
    # the torque windows open when each shaft's centre reaches window_start_x
    for x_open in (0.10, 0.4):
        _, shafts, _, win = sc.layout(dict(p, window_start_x=x_open), 0.245)
        for (_, x0, _, _), (w0, _) in zip(shafts, win):
            assert x0 + p["forward_speed"] * w0 == pytest.approx(x_open)
    eff = sc.effective_params(dict(p, profile="standard"), {"profile": "table"})
    assert eff["entry_wall"] == 1 and eff["window_start_x"] == 0.4  # the standard bin is closed


def test_tracked_burial_leaves_out_straw_that_left_the_bin_and_the_zone_filter():
    before = np.array([[0.1, 0.05, 0.23], [0.2, 0.05, 0.23], [0.3, 0.05, 0.23], [0.9, 0.05, 0.23]])
    surf = np.array([True, True, False, True])   # the third was buried before tillage
    after = np.array([[0.1, 0.05, 0.1], [0.2, 0.30, 0.1], [0.3, 0.05, 0.1], [0.9, 0.05, 0.1]])
    rate, n, left = tm.tracked_burial(before, surf, after, [True] * 4, (0.0, 0.5), (0.0, 1.0), (0.0, 0.15))
    # counted: straw 0 only (1 left sideways, 2 was not on the surface, 3 is outside the zone)
    assert (rate, n, left) == (100.0, 1, 1)
    # the seed's bin-mass rate counts the straw that left as buried: same 100 % here, but with
    # straw 0 on the surface after, tracked gives 0 % where the bin-mass rate still gives 50 %
    rate0, _, _ = tm.tracked_burial(before, surf, after, [False] * 4, (0.0, 0.5), (0.0, 1.0), (0.0, 0.15))
    assert rate0 == 0.0
    mb = tm.bin_masses(before, 1.0, surf, [0.0, 0.5], [0.0, 0.15])
    ma = tm.bin_masses(after, 1.0, [True, True, False, False], [0.0, 0.5], [0.0, 0.15])
    assert tm.burial_rate(mb, ma)[0] == 50.0
    nan, n0, _ = tm.tracked_burial(before, [False] * 4, after, [True] * 4, (0.0, 0.5), (0.0, 1.0), (0.0, 0.15))
    assert n0 == 0 and np.isnan(nan)


def test_unstable_run_is_redone_at_half_the_time_step_and_recorded(monkeypatch):
    """scenes.tillage.run: retry logic around one attempt (the attempt itself is replaced here;
    the YADE scene tests run real attempts)."""
    from paddydem import parameters
    from paddydem.records import UnstableSimulation
    from paddydem.sim.scenes import tillage as sc
    calls = []

    def attempt(params, run_rec, dt_scale=1.0, rollbacks_allowed=0):
        calls.append(dt_scale)
        if dt_scale > 0.3:
            raise UnstableSimulation(f"soil body 7 vel 4e3 m/s at {dt_scale}")
        return {"torque_front_Nm": 1.0}

    monkeypatch.setattr(sc, "_run_once", attempt)
    p = dict(parameters.defaults("tillage"), unstable_retries=2)
    res = sc.run(p, None)
    assert calls == [1.0, 0.5, 0.25]
    assert res["dt_retry_scale"] == 0.25 and [a["dt_scale"] for a in res["unstable_attempts"]] == [1.0, 0.5]
    calls.clear()
    with pytest.raises(UnstableSimulation, match="after 2 attempts"):
        sc.run(dict(p, unstable_retries=1), None)
    assert calls == [1.0, 0.5]
    calls.clear()
    with pytest.raises(UnstableSimulation):
        sc.run(dict(p, unstable_retries=0), None)
    assert calls == [1.0]                                  # 0 = plain behaviour: no retry


def test_rollbacks_count_against_the_retries_and_halve_the_recorded_step(monkeypatch):
    """scenes.tillage.run with unstable_rollback: an attempt that went back to a checkpoint
    (and on at half the step) is not redone; one that used up its rollbacks and blew up again
    is not redone whole either; a blow-up before any checkpoint (settling) still is."""
    from paddydem import parameters
    from paddydem.records import UnstableSimulation
    from paddydem.sim.scenes import tillage as sc
    calls = []

    def rolled_back_once(params, run_rec, dt_scale=1.0, rollbacks_allowed=0):
        calls.append((dt_scale, rollbacks_allowed))
        return {"unstable_rollbacks": [{"t_unstable_s": 1.2, "t_back_s": 1.1, "dt_s": 3.6e-5}]}

    monkeypatch.setattr(sc, "_run_once", rolled_back_once)
    p = dict(parameters.defaults("tillage"), unstable_retries=2)
    res = sc.run(p, None)
    assert calls == [(1.0, 2)] and res["dt_retry_scale"] == 0.5 and res["unstable_attempts"] == []

    def spent(params, run_rec, dt_scale=1.0, rollbacks_allowed=0):
        calls.append((dt_scale, rollbacks_allowed))
        exc = UnstableSimulation("straw body 9 vel 85 m/s")
        exc.rollbacks = rollbacks_allowed          # every rollback used, then unstable again
        raise exc

    calls.clear()
    monkeypatch.setattr(sc, "_run_once", spent)
    with pytest.raises(UnstableSimulation, match="after 1 attempts and 2 rollbacks"):
        sc.run(p, None)
    assert calls == [(1.0, 2)]

    def settling(params, run_rec, dt_scale=1.0, rollbacks_allowed=0):
        calls.append((dt_scale, rollbacks_allowed))
        if dt_scale == 1.0:
            raise UnstableSimulation("soil body 3 vel 60 m/s")     # no exc.rollbacks
        return {}

    calls.clear()
    monkeypatch.setattr(sc, "_run_once", settling)
    res = sc.run(p, None)
    assert calls == [(1.0, 2), (0.5, 1)] and res["dt_retry_scale"] == 0.5


def test_loosened_depth_ignores_a_sliding_block_and_stray_grains():
    """A bed whose lower half slid 30 mm as a bonded block: the displacement rule calls the
    whole bed tilled, the bond rule only the loosened top; one stray loose grain at the bottom
    of a 40-grain slab is below the 5 % quantile."""
    z = np.linspace(0.01, 0.21, 11)                        # one column of 20 mm grains, H 0.22
    x = np.full_like(z, 0.05)
    p0 = np.column_stack([x, np.zeros_like(z), z])
    p1 = p0 + np.array([0.03, 0.0, 0.0])                    # everything moved 30 mm
    loose = z > 0.12                                        # bonds broken in the top 100 mm
    assert tm.tillage_depths(p0, p1, 0.01, 0.22, [0.0, 0.1])[0] == pytest.approx(0.22)
    assert tm.loosened_depths(p0, 0.01, loose, 0.22, [0.0, 0.1])[0] == pytest.approx(0.22 - 0.12, abs=0.011)
    zz = np.concatenate([np.linspace(0.13, 0.21, 39), [0.01]])
    pp = np.column_stack([np.full_like(zz, 0.05), np.zeros_like(zz), zz])
    d = tm.loosened_depths(pp, 0.01, np.ones(len(zz), bool), 0.22, [0.0, 0.1])[0]
    assert d < 0.11                                         # the stray grain does not count
    assert tm.loosened_depths(pp, 0.01, np.zeros(len(zz), bool), 0.22, [0.0, 0.1])[0] == 0.0
