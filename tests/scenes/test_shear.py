"""Split-box direct shear (servo-held normal stress) shows Mohr-Coulomb physics.

Nine small real runs (scaled soil spheres, box 50 x 30 mm = 8.3 x the largest particle wide, one
seed, the soil modulus x4 as the calibration pins it), each at 50, 100 and 150 kPa: soil alone
(Hertz-Mindlin), and bonded soil with weak (1 Pa) and strong (300 kPa) bonds made after
consolidation (same bonded law, only the bond strength differs); one stiffer run and one
degenerate one.
* the peak shear strength of the soil (plain, weak bonds) rises linearly with the normal stress:
  R2 > 0.95 over the three (strong bonds bend the line: R2 0.94 measured, so only its rise is
  asserted);
* the servo holds the normal stress within 5 % during shearing;
* raising the cohesion (bond strength) raises the Mohr-Coulomb intercept much more than its
  slope: the intercept gains > 5 kPa, the relative change of the intercept is more than 3x the
  relative change of the slope, and the friction angle changes by < 10 deg. Measured on seeds
  1-4 (``tests/reference/shear_cohesion_seeds.py``, its output in ``shear_cohesion_seeds.txt``):
  dc 33-43 kPa, rel_c / rel_slope 5.6-10.3, dphi -4.0 to -7.2 deg. Strong bonds do lower phi
  by ~6 deg on every seed: the < 5 deg bound this test had until 2026-12-20 held on seed 1
  alone (the packings then, seeds 2-4: -5.5 to -6.3 deg);
* a 3x stiffer soil (``young_scale`` 12 against 4) overlaps less and is stronger at 150 kPa (why
  the calibration's shear stage pins the modulus);
* a sample consolidated to the split plane is refused (``DegenerateSample``), not measured.
"""
import json
import math

import pytest

from conftest import run_table
from paddydem import calibration

# one worker makes the module's YADE runs once (run_tests.sh: pytest-xdist --dist loadgroup)
pytestmark = pytest.mark.xdist_group("shear_runs")

# young_scale 4: near the modulus the calibration pins (3.93). At seed 001's 1 MPa a 25 mm sample
# consolidates under 150 kPa to 14 mm, its top 1.3 mm above the split plane (DegenerateSample)
BASE = {"seed": 1, "box_width": 0.05, "half_height": 0.015, "shear_speed": 0.08,
        "max_disp_frac": 0.08, "young_scale": 4.0}
SIGMAS = (50e3, 100e3, 150e3)
KINDS = {"plain": {}, "weak": {"bond_strength": 1.0}, "strong": {"bond_strength": 3e5}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    rows = []
    for kind, extra in KINDS.items():
        for s in SIGMAS:
            rows.append(dict(BASE, description=f"{kind}_{int(s / 1e3)}", normal_stress=s, **extra))
    # the soil modulus the calibration's shear stage pins: a 3x stiffer soil at 150 kPa
    rows.append(dict(BASE, description="stiff_150", normal_stress=150e3, young_scale=12.0))
    return run_table("shear", rows, tmp_path_factory.mktemp("shear"))


def line(runs, kind, which="tau_peak_Pa"):
    sig = [runs[f"{kind}_{int(s / 1e3)}"]["results"]["sigma_mean_Pa"] for s in SIGMAS]
    tau = [runs[f"{kind}_{int(s / 1e3)}"]["results"][which] for s in SIGMAS]
    return calibration.mohr_coulomb(sig, tau), tau


def test_strength_is_a_smoothed_peak(runs):
    # tau_strength_Pa: the largest 1 mm running mean of tau, so at most the raw peak and not far
    # under the end-of-travel mean; the mid-plane share of it is positive and below the total
    for d, rec in runs.items():
        r = rec["results"]
        assert r["tau_strength_Pa"] <= r["tau_peak_Pa"] + 1e-9, (d, r)
        assert r["tau_strength_Pa"] >= 0.9 * r["tau_steady_Pa"], (d, r)
        assert 0.0 < r["tau_plane_strength_Pa"] <= 1.2 * r["tau_strength_Pa"], (d, r)


def test_servo_holds_normal_stress(runs):
    for d, rec in runs.items():
        assert abs(rec["results"]["sigma_rel_err"]) < 0.05, (d, rec["results"]["sigma_rel_err"])


def test_load_path_to_the_plane_and_floor(runs):
    # the platen's load reaches the mid-plane less what the upper walls hold by friction (plus the
    # upper half's weight, ~0.2 kPa; bonded samples read up to 6 % above the platen, measured),
    # and the floor less again what the lower walls hold; the contacts overlap more under more
    # stress
    for d, rec in runs.items():
        r = rec["results"]
        assert 0.7 * r["sigma_mean_Pa"] < r["sigma_plane_mean_Pa"] < 1.1 * r["sigma_mean_Pa"], (d, r)
        assert 0.5 * r["sigma_mean_Pa"] < r["sigma_floor_mean_Pa"] < 1.02 * r["sigma_plane_mean_Pa"], (d, r)
        assert 0.0 < r["overlap_rel_mean"] < r["overlap_rel_max"], (d, r)
    for kind in KINDS:
        ov = [runs[f"{kind}_{int(s / 1e3)}"]["results"]["overlap_rel_mean"] for s in SIGMAS]
        assert ov[0] < ov[-1], (kind, ov)


@pytest.mark.parametrize("kind", ["plain", "weak", "strong"])
def test_strength_linear_in_normal_stress(runs, kind):
    mc, tau = line(runs, kind)
    assert tau[0] < tau[1] < tau[2], tau
    if kind != "strong":
        assert mc["r2"] > 0.95, mc
    assert 5.0 < mc["phi_deg"] < 45.0, mc


def test_cohesion_raises_intercept_not_slope(runs):
    weak, _ = line(runs, "weak")
    strong, _ = line(runs, "strong")
    dc = strong["c_Pa"] - weak["c_Pa"]
    rel_c = dc / abs(weak["c_Pa"])
    rel_slope = abs(strong["tan_phi"] - weak["tan_phi"]) / weak["tan_phi"]
    assert dc > 5e3, (weak, strong)
    # relative change of the intercept > 3 x relative change of the slope (measured at
    # young_scale 4 on seeds 1-4: 5.6-10.3 x; seed 1 1.60 vs 0.28)
    assert rel_c > 3.0 * rel_slope, (weak, strong)
    # the bonds lower phi a little (seeds 1-4: -4.0 to -7.2 deg), they do not remake the line
    assert abs(strong["phi_deg"] - weak["phi_deg"]) < 10.0, (weak, strong)


# ---------------------------------------------------------------- surface energy -> pull-off force
PULL_OFF = r'''
import json, math, sys
from yade import O, utils
from yade.wrapper import ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, NewtonIntegrator
from paddydem.sim import materials
out = {}
for se in (0.0, 1.86, 3.72, 7.44):
    O.reset()
    # restitution 1: no viscous force while pulling (it would add to the adhesion)
    mset = materials.load().with_pairs({("soil_plough", "soil_plough", "surface_energy"): se,
                                        ("soil_plough", "soil_plough", "restitution"): 1.0})
    ids = materials.create(O, mset, ["soil_plough", "steel"])
    loop, extra = materials.contact_engines(mset, ids, rolling=False, adhesion=se > 0)
    r = 0.01
    a = O.bodies.append(utils.sphere((0, 0, 0), r, material=ids["soil_plough"], fixed=True))
    b = O.bodies.append(utils.sphere((0, 0, 2 * r - 2e-5), r, material=ids["soil_plough"],
                                     fixed=True))
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]), loop,
                 NewtonIntegrator(gravity=(0, 0, 0))] + extra
    O.dt = 1e-6
    O.bodies[b].state.vel = (0, 0, 1e-2)          # pull apart at 10 mm/s: separated after 2 ms
    # (quasi-static for the contact: the pull takes ~100 contact oscillation periods)
    fmin = 0.0
    for k in range(2500):
        O.step()
        i = O.interactions[a, b] if O.interactions.has(a, b) else None
        if i is not None and i.isReal:
            fn = i.phys.normalForce.dot(i.geom.normal)   # > 0 compressive
            fmin = min(fmin, fn)
    out[se] = -fmin
print("PULLOFF " + json.dumps(out))
'''


def test_pull_off_force_follows_surface_energy(tmp_path):
    """Two 20 mm soil spheres pulled apart: the largest tensile force is the DMT pull-off
    4 pi gamma R* with gamma = 3/8 of the JKR-equivalent surface energy, i.e. the JKR pull-off
    3/2 pi Gamma R*; zero without surface energy; proportional to it."""
    import os
    import subprocess
    import sys as _sys
    from conftest import ROOT
    script = tmp_path / "pulloff.py"
    script.write_text(PULL_OFF)
    env = dict(os.environ, OMP_NUM_THREADS="1",
               PYTHONPATH=f"{ROOT / 'lib'}:/usr/lib/x86_64-linux-gnu/yade-double/py")
    proc = subprocess.run(["/usr/bin/python3", str(script)], env=env, capture_output=True,
                          text=True, timeout=120)
    line = [l for l in proc.stdout.splitlines() if l.startswith("PULLOFF ")]
    assert line, proc.stdout[-2000:] + proc.stderr[-2000:]
    import json
    forces = {float(k): v for k, v in json.loads(line[0][8:]).items()}
    rstar = 0.01 / 2
    assert forces[0.0] < 1e-6
    for se in (1.86, 3.72, 7.44):
        assert forces[se] == pytest.approx(1.5 * math.pi * se * rstar, rel=0.03), forces
    assert forces[7.44] / forces[1.86] == pytest.approx(4.0, rel=0.02)


def test_stiffer_soil_overlaps_less_and_is_stronger(runs):
    soft, stiff = runs["plain_150"]["results"], runs["stiff_150"]["results"]
    # Hertz: overlap ~ (sigma / E*)^(2/3), so 3x the modulus gives ~0.5x the overlap
    assert stiff["overlap_rel_mean"] < 0.7 * soft["overlap_rel_mean"], (soft, stiff)
    assert stiff["tau_strength_Pa"] > 1.1 * soft["tau_strength_Pa"], (soft, stiff)


def test_sample_consolidated_to_the_split_plane_is_refused(tmp_path):
    # seed 001's modulus (young_scale 1) in a thin box at 150 kPa: the top ends ~1 mm above the plane
    rows = [dict(BASE, description="flat", normal_stress=150e3, young_scale=1.0, half_height=0.0125)]
    rec = run_table("shear", rows, tmp_path, allow_fail=True)["flat"]
    assert rec is not None and rec["status"] == "failed", rec
    assert "split plane" in json.dumps(rec), rec
