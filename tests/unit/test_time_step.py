"""The damped time-step rule (``dt_damping``): its factor is the stability limit of YADE's
integration of a damped contact, and the heap's cost model follows the step it gives."""
import math

import numpy as np
import pytest

from paddydem.sim import materials
from paddydem.specs import repose


def spectral_radius(dt, zeta, omega=1.0):
    """Amplification of one step of a spring-dashpot x'' = -w^2 x - 2 zeta w v integrated as
    YADE's NewtonIntegrator does (leapfrog: the force from x_n and the half-step velocity
    v_{n-1/2}, then v_{n+1/2}, then x_{n+1})."""
    a, b = -omega ** 2, -2.0 * zeta * omega
    m = np.array([[1.0 + dt * dt * a, dt * (1.0 + dt * b)], [dt * a, 1.0 + dt * b]])
    return max(abs(np.linalg.eigvals(m)))


@pytest.mark.parametrize("e", [1.0, 0.8, 0.6, 0.4, 0.2, 0.05])
def test_factor_is_the_leapfrog_stability_limit(e):
    log_e = math.log(e)
    zeta = math.sqrt(3.5 * 5.0 / 6.0) * -log_e / math.sqrt(log_e ** 2 + math.pi ** 2)
    limit = 2.0 * materials.damped_step_factor(e)          # [1/omega]
    assert spectral_radius(0.99 * limit, zeta) <= 1.0 + 1e-12
    assert spectral_radius(1.01 * limit, zeta) > 1.0


def test_factor_falls_with_restitution_and_rejects_bad_values():
    es = [1.0, 0.8, 0.6, 0.4, 0.2, 0.05]
    f = [materials.damped_step_factor(e) for e in es]
    assert f[0] == 1.0 and all(a > b for a, b in zip(f, f[1:]))
    for bad in (0.0, -0.1, 1.2):
        with pytest.raises(ValueError, match="restitution"):
            materials.damped_step_factor(bad)


def test_scene_step_reads_the_lowest_restitution_of_the_pairs_present():
    mset = materials.load().with_pairs({("soil_plough", "soil_plough", "restitution"): 0.4,
                                        ("soil_plough", "steel", "restitution"): 0.6,
                                        ("soil_plough", "stubble", "restitution"): 0.1,
                                        ("steel", "steel", "restitution"): 0.01}, why="test")
    low = materials.lowest_restitution(mset, ["soil_plough", "steel"])
    assert low == 0.4                    # no stubble; steel-steel pairs never touch
    assert materials.lowest_restitution(mset, ["soil_plough", "steel", "stubble"]) <= 0.1
    p = {"dt_factor": 1.0, "dt_damping": True}
    assert materials.scene_step_factor(p, low) == pytest.approx(materials.damped_step_factor(0.4))
    # the plain rule ignores restitution; bonded soil keeps its cap
    assert materials.scene_step_factor(dict(p, dt_damping=False), low) == 1.0
    assert materials.scene_step_factor(p, low, bonded=True, bonded_cap=0.2) == 0.2
    # the cost model reads the heap's restitution columns, stubble's only with stubble
    assert repose.restitution_names({"stubble_fraction": 0.0}) == ["restitution_ss", "restitution_sw"]
    assert "restitution_sb" in repose.restitution_names({"stubble_fraction": 0.1})


def test_heap_cost_follows_the_step():
    base = {"dt_factor": 1.0, "restitution_ss": 0.4, "restitution_sw": 0.6}
    plain = repose.relative_cost(dict(base, dt_damping=False), set())
    damped = repose.relative_cost(dict(base, dt_damping=True), set())
    assert damped / plain == pytest.approx(1.0 / materials.damped_step_factor(0.4))
