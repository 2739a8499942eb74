"""paddydem.heap: the angle fit recovers known cone angles from synthetic particle surfaces."""
import math
import random

import pytest

from paddydem import heap


def cone(angle_deg, base_r=0.2, d=0.02, center=(0.1, -0.05), seed=1, noise=0.0, cap=None):
    """Spheres filling a cone of the given angle (a square lattice of diameter d)."""
    rng = random.Random(seed)
    t = math.tan(math.radians(angle_deg))
    h = base_r * t
    out = []
    r = d / 2
    n = int(base_r / d) + 1
    for i in range(-n, n + 1):
        for j in range(-n, n + 1):
            x, y = i * d, j * d
            rad = math.hypot(x, y)
            zs = h - t * rad
            if cap is not None:
                zs = min(zs, cap)
            z = r
            while z + r <= zs + 1e-12:
                out.append((center[0] + x, center[1] + y, z + rng.uniform(-noise, noise), r))
                z += d
    return out


@pytest.mark.parametrize("method", ["flank", "band"])
@pytest.mark.parametrize("angle", [20.0, 30.0, 40.0])
def test_cone_angle_recovered(angle, method):
    # a lattice cone's surface is a staircase of one-diameter steps; at 20 deg a 0.3 m base has
    # only 5 of them and any highest-top estimator reads ~2.5 deg low, so the base is 0.5 m here
    sph = cone(angle, base_r=0.5)
    fit = heap.fit_angle(sph, center=(0.1, -0.05), z0=0.0, method=method)
    assert fit["angle_deg"] == pytest.approx(angle, abs=2.0)
    assert fit["n_sectors"] == 8


def random_heap(angle, base_r=0.35, d=0.02, cap_frac=0.8, seed=1, solid_fraction=0.55):
    """Spheres at random (Poisson) centres filling a cone truncated at cap_frac of its height:
    like a settled heap, the surface is rough, the top is a plateau, and the bins near the axis
    (small area) hold few particle tops."""
    rng = random.Random(seed)
    t = math.tan(math.radians(angle))
    h = base_r * t
    cap = cap_frac * h
    n = int(solid_fraction * math.pi * base_r ** 2 * h / 3 / (4.0 / 3.0 * math.pi * (d / 2) ** 3))
    out = []
    while len(out) < n:
        x, y, z = rng.uniform(-base_r, base_r), rng.uniform(-base_r, base_r), rng.uniform(0, h)
        if d / 2 <= z and z + d / 2 <= min(h - t * math.hypot(x, y), cap):
            out.append((x, y, z, d / 2))
    return out


@pytest.mark.parametrize("angle", [25.0, 35.0])
def test_flank_fit_reads_a_rough_plateaued_heap(angle):
    # the 'band' rule fits the plateau edge and the sparse bins near the axis too and reads
    # 5-8 deg low on such a heap (measured 19.5 / 22.7 / 27.6 deg for 25 / 30 / 35 deg)
    sph = random_heap(angle)
    flank = heap.fit_angle(sph, method="flank")
    band = heap.fit_angle(sph, method="band")
    assert flank["angle_deg"] == pytest.approx(angle, abs=1.5)
    assert band["angle_deg"] < angle - 3.0
    assert flank["method"] == "flank" and flank["band_m"][1] < flank["height_m"]


def test_unknown_fit_method_raises():
    with pytest.raises(ValueError, match="method"):
        heap.fit_angle(cone(30.0), method="median")


def test_flat_top_is_excluded():
    # a truncated cone (the flat top left by the cylinder) still gives the flank angle
    sph = cone(30.0, base_r=0.3, cap=0.1)
    fit = heap.fit_angle(sph, center=(0.1, -0.05), z0=0.0)
    assert fit["angle_deg"] == pytest.approx(30.0, abs=3.0)


def test_steeper_cone_gives_larger_angle():
    a = heap.fit_angle(cone(25.0, base_r=0.3), center=(0.1, -0.05))["angle_deg"]
    b = heap.fit_angle(cone(35.0, base_r=0.3), center=(0.1, -0.05))["angle_deg"]
    assert b > a + 7


def test_standing_column_raises():
    col = [(0.0, 0.0, 0.01 + 0.02 * k, 0.01) for k in range(20)]
    with pytest.raises(ValueError, match="sectors"):
        heap.fit_angle(col)


def test_linear_fit_and_ci():
    a, b, r2 = heap.linear_fit([0, 1, 2, 3], [1, 3, 5, 7])
    assert (a, b, r2) == pytest.approx((1, 2, 1))
    m, half, sd = heap.mean_ci([30.0, 31.0, 32.0])
    assert m == pytest.approx(31.0)
    assert half == pytest.approx(4.303 * 1.0 / math.sqrt(3), rel=1e-3)
    assert heap.t975(1) == pytest.approx(12.706)


@pytest.mark.parametrize("angle", [25.0, 35.0])
def test_common_pooling_reads_a_rough_heap(angle):
    sph = random_heap(angle)
    fit = heap.fit_angle(sph, pooling="common")
    assert fit["angle_deg"] == pytest.approx(angle, abs=1.5)
    assert fit["pooling"] == "common" and fit["angle_deg"] == fit["angle_common_deg"]
    # the default is still the mean of the sector angles, and both are always reported
    mean = heap.fit_angle(sph)
    assert mean["angle_deg"] == mean["angle_mean_deg"]
    assert mean["angle_common_deg"] == pytest.approx(fit["angle_common_deg"])


def test_common_slope_weighs_sectors_by_their_points():
    # two sectors: a long flank at 30 deg (many bins) and a short one at 40 deg (3 bins); the
    # mean of the angles is 35, the common slope lies near the long flank's
    def sector(angle, n):
        b = -math.tan(math.radians(angle))
        return {"points": [(0.02 * j, 0.3 + b * 0.02 * j) for j in range(n)]}
    long_, short = sector(30.0, 12), sector(40.0, 3)
    common = heap._common_slope_angle([long_, short])
    assert 30.0 < common < 31.0
    # one sector alone: its own slope, whatever its intercept
    assert heap._common_slope_angle([short]) == pytest.approx(40.0)


def test_unknown_pooling_raises():
    with pytest.raises(ValueError, match="pooling"):
        heap.fit_angle(cone(30.0), pooling="median")


def test_pooled_within_sd():
    sd, df = heap.pooled_within_sd([[1.0, 3.0], [5.0, 5.0, 8.0]])
    assert df == 3
    assert sd == pytest.approx(math.sqrt((2.0 + 6.0) / 3))
    with pytest.raises(ValueError, match="two values"):
        heap.pooled_within_sd([[1.0], [2.0]])
