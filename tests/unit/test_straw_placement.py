"""clumps.place_straw (plain numpy/scipy, no YADE): every straw asked for is placed, none overlaps
another, and the standard profile's poses are those of the code before 2026-12-21 h (reference
values: tests/reference/straw_poses_before_2026-12-21h.py, which runs the old code from git)."""
import importlib.util

import numpy as np
import pytest

from paddydem import paths
from paddydem.sim import clumps

# the reference script's bed (importing it runs nothing: its old code is loaded from git only
# when it runs as a script)
_spec = importlib.util.spec_from_file_location(
    "straw_reference", paths.ROOT / "tests" / "reference" / "straw_poses_before_2026-12-21h.py")
_reference = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_reference)
soil = _reference.soil


def test_the_standard_load_is_placed_as_before():
    n = clumps.straw_count(0.9 * 0.15, 0.1)
    poses = clumps.place_straw(n, (0.2, 1.1), (0, 0.15), soil(1.2, 0.15), np.random.default_rng(1))
    assert n == len(poses) == 93
    # bit for bit the old code's poses (printed by the reference script)
    assert float(sum(p[0].sum() + p[1] for p in poses)) == 238.01565793258013
    assert poses[-1][0].tolist() == [0.7530393923496265, 0.024217147159490485, 0.22818922140674466]
    assert poses[-1][1] == 2.911644415038536


def test_the_full_load_is_placed_whole_without_overlaps():
    """At the seed's full load the old code placed 68 of 99 straws on 0.12 m x 0.12 m (reference
    script); now all are placed, and none overlaps another or the soil."""
    bed = soil(0.12, 0.12)
    n = clumps.straw_count(0.12 * 0.12, 1.0)
    poses = clumps.place_straw(n, (0, 0.12), (0, 0.12), bed, np.random.default_rng(1))
    assert n == len(poses) == 99
    assert clumps.straw_clearance(poses) >= 2 * clumps.STRAW_R
    tpl, r = clumps.straw_template()
    for c, yaw in poses:
        m = np.column_stack([c[0] + np.cos(yaw) * tpl[:, 0], c[1] + np.sin(yaw) * tpl[:, 0],
                             np.full(len(tpl), c[2])])
        d = np.linalg.norm(m[:, None, :] - bed[None, :, :3], axis=2)
        assert (d >= bed[None, :, 3] + r).all()
    z = np.array([c[2] for c, _ in poses]) - 0.235        # above the bed's highest tops [m]
    assert np.median(z) < 4 * 2 * r and z.max() < 12 * 2 * r


def test_a_straw_with_no_free_layer_rests_on_the_pile_in_contact():
    """One layer and 3 draws allowed: the straws that find no free place are laid on the pile,
    touching the straw under them (the gap apart), none overlapping."""
    bed = np.array([[0.05, 0.05, -1.0, 0.001]])        # no soil within reach: z0 is the gap
    poses = clumps.place_straw(30, (0, 0.1), (0, 0.1), bed, np.random.default_rng(5),
                               max_layers=1, attempts=3)
    z = np.array([c[2] for c, _ in poses])
    assert len(poses) == 30 and (z > 0.0005 + 1e-6).sum() >= 10        # many on the pile
    gap = clumps.straw_clearance(poses) - 2 * clumps.STRAW_R
    assert 0.0005 - 1e-8 <= gap <= 0.0005 + 1e-6


def test_the_paper_profile_was_built_with_the_seeds_whole_straw_load():
    """The frozen build of the paper profile (data/tillage/paper_build_2026-12-21/): every straw
    of the seed's load on the 4 m x 0.9 m bin was placed."""
    from paddydem.records import study_records
    rec = study_records(paths.DATA / "tillage" / "paper_build_2026-12-21")["paper_build"]
    res = rec["results"]
    assert rec["status"] == "ok" and res["eff.length"] == 4.0 and res["eff.width"] == 0.9
    assert res["n_straw"] == clumps.straw_count(4.0 * 0.9, 1.0) == 24780
    # every sphere accounted for: soil, 21 per straw, the reduced root stubble's members
    stubble_members = len(clumps.stubble_template()[0])
    assert res["n_spheres"] == (res["n_soil"] + clumps.STRAW_N * res["n_straw"]
                                + stubble_members * res["n_stubble"]) == 613023


def test_a_slice_keeps_the_seeds_stubble_per_m2_only_with_areal_spacing():
    # seed 001 §2.2: 36 stubbles per 3 m2. A 0.15 m slice holds one row; at the row's own hill
    # spacing that is twice the seed's density, with stubble_areal it is the seed's
    import doctest
    runner = doctest.DocTestRunner()
    for test in doctest.DocTestFinder().find(clumps.stubble_positions, globs=vars(clumps)):
        runner.run(test)
    assert runner.summarize(verbose=False).failed == 0 and runner.tries >= 1
    for width in (0.075, 0.15, 0.225):
        plain = clumps.stubble_positions((0.0, 30.0), (0.0, width))
        areal = clumps.stubble_positions((0.0, 30.0), (0.0, width), areal=True)
        assert len(plain) / (30.0 * width) == pytest.approx(12.0 * 0.30 / width, rel=0.01)
        assert len(areal) / (30.0 * width) == pytest.approx(12.0, rel=0.01)
        assert {y for _, y in areal} == {width / 2}
    for width in (0.45, 0.9):              # one row in 0.45 m (8 per m2 at the row's spacing)
        areal = clumps.stubble_positions((0.0, 30.0), (0.0, width), areal=True)
        assert len(areal) / (30.0 * width) == pytest.approx(12.0, rel=0.01)
    assert len(clumps.stubble_positions((0.0, 30.0), (0.0, 0.45))) / 13.5 == pytest.approx(8.0, rel=0.01)
    # full rows: the same hills either way (to round-off)
    assert np.allclose(clumps.stubble_positions((0, 3), (0, 0.9), True),
                       clumps.stubble_positions((0, 3), (0, 0.9)), atol=1e-12)
