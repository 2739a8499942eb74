"""The tillage scene's contact mechanisms act as their parameters say, on the scene's own
materials and contact laws (``scenes.tillage.material_set`` and ``contact_engines``, which the
scene builds its bin with): bonded two-layer soil, Hertz-Mindlin for the other pairs, the pair
fixer. One real YADE process, contacts between single bodies, about a minute.

* ``blade_adhesion`` [J/m2]: a soil sphere (either layer) resting on a steel facet is held by
  the DMT pull-off force 4 pi gamma R with gamma = 3/8 of the surface energy, i.e. the JKR
  pull-off 3/2 pi Gamma R of a sphere on a plane (Gamma read as EDEM's JKR surface energy, the
  work of adhesion); 0 without it. Straw and stubble do not stick to the steel, nor soil to the
  slice's side walls or the bin's floor and end walls (the mechanism is soil-blade adhesion); at
  the defaults no pair has any adhesion;
* ``straw_soil_friction_extra`` [-]: a straw sphere slipping on a soil sphere of either layer
  carries a tangential force of (Table 4's 0.5 + extra) x its normal force.
* the plough pan (``plow_pan`` 1, ``pan_bond_factor``) and ``rate_dependence`` [-]: a bond between
  two soil spheres breaks in tension at bond_normal x r^2 (YADE's CohFrictPhys), x pan_bond_factor
  in the pan (the plough layer's strength with ``plow_pan`` 0), x (1 + k log10(v_tip / 1 m/s)) at
  the blade tip speed w x 0.245 m with ``rate_dependence`` k; slid without opening, it breaks at
  bond_shear x r^2 (x pan_bond_factor in the pan) + the friction of its normal compression; a
  bond across the layers holds like the plough layer's; bond_shear leaves the tensile strength
  alone.
* ``newton_damping`` [-] (and the calibration scenes' ``local_damping``: the scenes share
  ``materials.integrator``): Cundall damping of the contact forces, not of gravity: a soil sphere
  falls at g at any damping and rebounds from the steel with the pair's restitution at 0, less
  with damping.

The calibration scenes' ``wall_surface_energy`` [J/m2] likewise (``scenes.repose`` and
``scenes.shear`` ``contact_engines``): soil on the steel (a facet: cylinder, box sides; a wall:
plate, floor, platen) is held by 3/2 pi Gamma R, with Gamma scaled by r_mean / r_reference on the
shear test's scaled particles; the stubble crumbs do not stick.
"""
import pytest

from test_tillage import _yade_script

# one worker makes the module's YADE runs once (run_tests.sh: pytest-xdist --dist loadgroup)
pytestmark = pytest.mark.xdist_group("switch_measurements")

PULL_AND_SLIP = """
from yade import *
from yade.wrapper import *
from yade import utils
from paddydem import parameters
from paddydem.sim import materials, soilbin
from paddydem.sim.scenes import tillage

R_SOIL, R_STRAW = 0.01, 0.0025


def scene(**mech):
    O.reset()
    p = dict(parameters.defaults("tillage"), **mech)
    mset = tillage.material_set(p)
    bonded = soilbin.bond_strengths(p)
    mat = materials.create(O, mset, tillage.MATERIALS, bonded=bonded)
    return p, mset, mat, bonded


def compression(i):
    # the contact's normal force [N], > 0 in compression, < 0 in tension (the normal's sign
    # follows the body order, so it is read against the z axis both contacts here lie along)
    return i.phys.normalForce.dot(i.geom.normal) * (1 if i.geom.normal[2] > 0 else -1)


def engines(p, mset, mat, bonded, newton=None):
    loop, extra = tillage.contact_engines(p, mset, mat, bonded)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(),
                                                         Bo1_Wall_Aabb()]),
                 loop, newton or NewtonIntegrator(gravity=(0, 0, 0))] + extra
    O.dt = 1e-6


def pull_off(blade_adhesion, particle, wall, radius, kind="facet"):
    p, mset, mat, bonded = scene(blade_adhesion=blade_adhesion)
    return pull(lambda: engines(p, mset, mat, bonded), mat[particle], mat[wall], radius,
                3 * p["fixer_period"], kind)


def pull(install, particle_id, wall_id, radius, hold, kind="facet"):
    # a sphere resting on a fixed horizontal facet or wall (overlap 20 um), held still past the
    # pair fixer's passes (the per-pair adhesion is set by the fixer), then pulled up at 10 mm/s
    # (10 nm a 1e-6 s step: quasi-static for the contact). Returns the largest tensile normal
    # force [N] (>= 0).
    a = 0.05
    if kind == "facet":
        f = O.bodies.append(utils.facet([(-a, -a, 0), (a, -a, 0), (0, a, 0)], material=wall_id,
                                        fixed=True))
    else:
        f = O.bodies.append(utils.wall((0, 0, 0), axis=2, sense=1, material=wall_id))
    s = O.bodies.append(utils.sphere((0, 0, radius - 2e-5), radius, material=particle_id,
                                     fixed=True))
    install()
    O.dt = 1e-6
    O.run(hold, True)
    O.bodies[s].state.vel = (0, 0, 1e-2)
    fmin = 0.0
    for k in range(3000):
        O.step()
        if O.interactions.has(f, s) and O.interactions[f, s].isReal:
            i = O.interactions[f, s]
            fmin = min(fmin, compression(i))
    return -fmin


def slip(extra, soil):
    # a straw sphere pressed onto a fixed soil sphere (overlap 10 um) and spun about its own
    # centre: the contact slips without the overlap changing. Returns |Ft| / |Fn| once sliding.
    p, mset, mat, bonded = scene(straw_soil_friction_extra=extra)
    a = O.bodies.append(utils.sphere((0, 0, 0), R_SOIL, material=mat[soil], fixed=True))
    b = O.bodies.append(utils.sphere((0, 0, R_SOIL + R_STRAW - 1e-5), R_STRAW,
                                     material=mat["straw"], fixed=True))
    engines(p, mset, mat, bonded)
    O.bodies[b].state.angVel = (0, 20.0, 0)          # 50 mm/s slip at the contact
    O.run(2000, True)
    i = O.interactions[a, b]
    return i.phys.shearForce.norm() / abs(i.phys.normalForce.norm())


def calibration_pull_off(name, wall_surface_energy, particle, kind):
    # the calibration scene's materials at its defaults (repose: 10 mm soil, shear: 2.5 mm scaled
    # soil with a 10 mm reference), stubble crumbs included
    import importlib
    sc = importlib.import_module(f"paddydem.sim.scenes.{name}")
    O.reset()
    p = dict(parameters.defaults(name), wall_surface_energy=wall_surface_energy,
             stubble_fraction=0.2)
    mset = sc.material_set(p)
    ids = materials.create(O, mset, [sc.SOIL, sc.STEEL, sc.STUBBLE])

    def install():
        loop, extra = sc.contact_engines(p, mset, ids)
        O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(),
                                                             Bo1_Wall_Aabb()]),
                     loop, NewtonIntegrator(gravity=(0, 0, 0))] + extra
    return pull(install, ids[particle], ids[sc.STEEL], p["r_mean"], 30, kind)


def bond_break(soil, other=None, mode="normal", **mech):
    # two soil spheres (``soil`` and ``other``, default the same layer), touching (overlap 10 um)
    # when the scene's law bonds them at its first step, both held. "normal": pulled apart at
    # 0.1 m/s. "shear": the upper one slides round the lower at 0.1 m/s on a circle that keeps
    # their distance (no rotation of either; the 10 um overlap's compression, ~0.1-0.3 N, adds
    # its friction to the bond's shear strength, and is returned as "friction"). Returns the
    # largest tensile normal force / shear force [N] while bonded, whether the bond broke, and
    # the gap (normal: > 0 once apart).
    p, mset, mat, bonded = scene(**mech)
    a = O.bodies.append(utils.sphere((0, 0, 0), R_SOIL, material=mat[soil], fixed=True))
    b = O.bodies.append(utils.sphere((0, 0, 2 * R_SOIL - 1e-5), R_SOIL,
                                     material=mat[other or soil], fixed=True))
    engines(p, mset, mat, bonded)
    O.run(2, True)
    fmax, bonded_at_start = 0.0, bool(O.interactions[a, b].phys.cohesionBroken is False)
    O.bodies[b].state.vel = (0, 0, 0.1) if mode == "normal" else (0.1, 0, 0)
    broke, friction = False, 0.0
    for k in range(100000):
        if mode == "shear":
            d = O.bodies[b].state.pos - O.bodies[a].state.pos
            O.bodies[b].state.vel = Vector3(d[2], 0, -d[0]) * (0.1 / d.norm())
        O.step()
        if not (O.interactions.has(a, b) and O.interactions[a, b].isReal) or \
                O.interactions[a, b].phys.cohesionBroken:
            broke = True
            break
        i = O.interactions[a, b]
        if mode == "normal":
            fmax = max(fmax, -compression(i))
        elif i.phys.shearForce.norm() > fmax:
            # the law's shear limit adds the friction of any normal compression: keep both
            fmax = i.phys.shearForce.norm()
            friction = compression(i) * i.phys.tangensOfFrictionAngle
    return {"force": fmax, "bonded": bonded_at_start, "broke": broke,
            "gap": (O.bodies[b].state.pos - O.bodies[a].state.pos).norm() - 2 * R_SOIL,
            "friction": friction}


def fall_and_bounce(newton_damping, soil="soil_plough"):
    # a soil sphere under the scene's integrator (materials.integrator: gravity, Cundall damping
    # of the contact forces only) falls 50 mm onto a steel facet (~1 m/s). Returns its speed at
    # 90 ms (still in free fall: g t at any damping), and the rebound's vz / the impact's -vz.
    p, mset, mat, bonded = scene(newton_damping=newton_damping)
    a = 0.05
    f = O.bodies.append(utils.facet([(-a, -a, 0), (a, -a, 0), (0, a, 0)], material=mat["steel"],
                                    fixed=True))
    s = O.bodies.append(utils.sphere((0, 0, R_SOIL + 0.05), R_SOIL, material=mat[soil]))
    engines(p, mset, mat, bonded, newton=materials.integrator(p["newton_damping"]))
    O.run(90000, True)
    v90 = -O.bodies[s].state.vel[2]
    v_in, touched = 0.0, False
    for k in range(4000):
        O.run(25, True)
        real = O.interactions.has(f, s) and O.interactions[f, s].isReal
        if not touched:
            v_in = max(v_in, -O.bodies[s].state.vel[2])
        if real:
            touched = True
        elif touched:
            break
    return {"t": 0.09, "v90": v90, "rebound": O.bodies[s].state.vel[2] / v_in}


out = {"pull": {}, "slip": {}, "calibration": {}, "bonds": {}, "bounce": {}}
for d in (0.0, 0.3):
    out["bounce"][str(d)] = fall_and_bounce(d)
p, mset, mat, bonded = scene()
out["bounce"]["en"] = [t["en"] for k, t in materials.pair_table(
    mset, mat, wall_names=tillage.WALLS).items() if set(k) == {mat["soil_plough"], mat["steel"]}]
out["bonds"]["interface_plain"] = bond_break("soil_plough", "soil_pan")
out["bonds"]["interface_shear"] = bond_break("soil_plough", "soil_pan", "shear",
                                             bond_shear=50e3)
for soil in ("soil_plough", "soil_pan"):
    out["bonds"][f"{soil}_plain"] = bond_break(soil)
    out["bonds"][f"{soil}_no_pan"] = bond_break(soil, plow_pan=0)
    out["bonds"][f"{soil}_rate0.5"] = bond_break(soil, rate_dependence=0.5)
    out["bonds"][f"{soil}_shear"] = bond_break(soil, mode="shear", bond_shear=50e3)
out["bonds"]["soil_plough_bond_shear50_tension"] = bond_break("soil_plough", bond_shear=50e3)
out["bonds"]["defaults"] = {k: parameters.defaults("tillage")[k] for k in
                            ("bond_normal", "bond_shear", "pan_bond_factor", "rotation_speed")}
# the plain model has no adhesion anywhere: every pair's DMT gamma at the defaults (it rests on
# the data files' surface energies, which blade_adhesion 0 does not override)
p, mset, mat, bonded = scene()
out["plain_gammas"] = [t["gamma"] for t in materials.pair_table(
    mset, mat, wall_names=tillage.WALLS, adhesive_walls=("steel",),
    adhesive_particles=soilbin.SOIL, wall_surface_energy=p["blade_adhesion"]).values()]
for name in ("repose", "shear"):
    for se in (0.0, 4.0):
        for kind in ("facet", "wall"):
            for particle in ("soil_plough", "stubble"):
                out["calibration"][f"{name}_{particle}_{kind}_{se}"] = calibration_pull_off(
                    name, se, particle, kind)
for ba in (0.0, 2.0, 8.0):
    for particle in ("soil_plough", "soil_pan"):
        out["pull"][f"{particle}_steel_{ba}"] = pull_off(ba, particle, "steel", R_SOIL)
    out["pull"][f"soil_plough_side_wall_{ba}"] = pull_off(ba, "soil_plough", "side_wall", R_SOIL)
    for kind in ("facet", "wall"):          # the bin's end walls and its floor plane
        out["pull"][f"soil_pan_bin_wall_{kind}_{ba}"] = pull_off(ba, "soil_pan", "bin_wall", R_SOIL,
                                                                 kind)
    out["pull"][f"straw_steel_{ba}"] = pull_off(ba, "straw", "steel", R_STRAW)
    out["pull"][f"stubble_steel_{ba}"] = pull_off(ba, "stubble", "steel", R_STRAW)
for extra in (0.0, 0.3):
    for soil in ("soil_plough", "soil_pan"):
        out["slip"][f"{soil}_{extra}"] = slip(extra, soil)
json.dump(out, open(OUT, "w"))
"""


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    return _yade_script(tmp_path_factory.mktemp("switches"), PULL_AND_SLIP, timeout=300)


def test_blade_adhesion_holds_soil_on_the_steel_with_the_jkr_pull_off(measured):
    import math
    pull = measured["pull"]
    for soil in ("soil_plough", "soil_pan"):
        assert pull[f"{soil}_steel_0.0"] < 1e-6, pull
        for gamma_jkr in (2.0, 8.0):
            # sphere on a plane: R* = the sphere's radius (10 mm)
            assert pull[f"{soil}_steel_{gamma_jkr}"] == pytest.approx(
                1.5 * math.pi * gamma_jkr * 0.01, rel=0.03), pull
        assert pull[f"{soil}_steel_8.0"] / pull[f"{soil}_steel_2.0"] == pytest.approx(4.0, rel=0.02)


def test_blade_adhesion_leaves_straw_stubble_and_the_bin_alone(measured):
    pull = measured["pull"]
    for ba in (0.0, 2.0, 8.0):
        for k in ("straw_steel", "stubble_steel", "soil_plough_side_wall",
                  "soil_pan_bin_wall_facet", "soil_pan_bin_wall_wall"):
            assert pull[f"{k}_{ba}"] < 1e-6, (k, pull)
    assert measured["plain_gammas"] and not any(measured["plain_gammas"])


def test_straw_soil_friction_extra_adds_to_the_sliding_friction(measured):
    slip = measured["slip"]
    for soil in ("soil_plough", "soil_pan"):
        assert slip[f"{soil}_0.0"] == pytest.approx(0.5, rel=0.01), slip      # Table 4
        assert slip[f"{soil}_0.3"] == pytest.approx(0.8, rel=0.01), slip


@pytest.mark.parametrize("name, r_mean", [("repose", 0.01), ("shear", 0.0025)])
def test_calibration_wall_adhesion_holds_soil_not_stubble(measured, name, r_mean):
    import math
    cal = measured["calibration"]
    for kind in ("facet", "wall"):
        for particle in ("soil_plough", "stubble"):
            assert cal[f"{name}_{particle}_{kind}_0.0"] < 1e-9, cal
        assert cal[f"{name}_stubble_{kind}_4.0"] < 1e-9, cal
        # Gamma at the reference size (10 mm) x r_mean / r_reference, on a sphere of r_mean
        assert cal[f"{name}_soil_plough_{kind}_4.0"] == pytest.approx(
            1.5 * math.pi * 4.0 * (r_mean / 0.01) * r_mean, rel=0.03), cal


def test_bonds_break_at_the_pan_and_rate_scaled_strength(measured):
    import math
    bonds = measured["bonds"]
    d = bonds["defaults"]
    plain = d["bond_normal"] * 0.01 ** 2                        # [N], 10 mm spheres
    rate = 1.0 + 0.5 * math.log10(d["rotation_speed"] * 0.245 / 1.0)
    expected = {"soil_plough_plain": plain, "soil_plough_no_pan": plain,
                "soil_plough_rate0.5": plain * rate,
                "soil_pan_plain": plain * d["pan_bond_factor"], "soil_pan_no_pan": plain,
                "soil_pan_rate0.5": plain * d["pan_bond_factor"] * rate}
    for k, f in expected.items():
        assert bonds[k]["bonded"], (k, bonds[k])
        assert bonds[k]["force"] == pytest.approx(f, rel=1e-3), (k, bonds[k], f)
        assert bonds[k]["broke"] and bonds[k]["gap"] > 0, bonds[k]   # and the spheres parted
    assert d["pan_bond_factor"] > 1.0 and rate > 1.3


def test_bond_shear_breaks_at_its_strength_and_the_layers_bond_at_the_weaker(measured):
    # a bond slid without opening breaks at bond_shear r^2 (x pan_bond_factor in the pan) plus
    # the friction of the little normal compression the law adds to its limit; a bond across the
    # plough-pan interface holds like the plough layer's (YADE takes the weaker material's
    # cohesion), in tension and in shear
    bonds = measured["bonds"]
    d = bonds["defaults"]
    shear = 50e3 * 0.01 ** 2                                  # [N], bond_shear 50 kPa
    expected = {"soil_plough_shear": shear, "soil_pan_shear": shear * d["pan_bond_factor"],
                "interface_shear": shear}
    for k, f in expected.items():
        b = bonds[k]
        assert b["bonded"] and b["broke"], (k, b)
        assert 0 <= b["friction"] < 0.05 * f, (k, b)
        assert b["force"] - b["friction"] == pytest.approx(f, rel=2e-3), (k, b, f)
    # bond_shear at 50 kPa leaves the tensile strength at bond_normal r^2
    assert d["bond_shear"] != 50e3
    tension = bonds["soil_plough_bond_shear50_tension"]
    assert tension["broke"] and tension["force"] == pytest.approx(
        d["bond_normal"] * 0.01 ** 2, rel=1e-3), tension
    inter = bonds["interface_plain"]
    assert inter["bonded"] and inter["broke"] and inter["gap"] > 0, inter
    assert inter["force"] == pytest.approx(d["bond_normal"] * 0.01 ** 2, rel=1e-3), inter


def test_newton_damping_damps_the_contacts_not_the_fall(measured):
    # the scenes' integrator (materials.integrator: local_damping in the calibration scenes,
    # newton_damping in the tillage scene): at 0 a soil sphere falls at g and rebounds from the
    # steel with the pair's restitution (Table 4's soil-steel value, through Hertz-Mindlin's
    # damping); Cundall damping 0.3 leaves the free fall at g and slows the rebound as its law says
    bounce = measured["bounce"]
    (en,) = bounce["en"]
    plain, damped = bounce["0.0"], bounce["0.3"]
    for b in (plain, damped):
        assert b["v90"] == pytest.approx(9.81 * b["t"], rel=1e-6), b
    assert plain["rebound"] == pytest.approx(en, rel=0.03), (plain, en)
    # Cundall's damping d of a linear contact keeps sqrt((1 - d) / (1 + d)) of the rebound speed
    # (0.734 at 0.3; measured on this Hertz contact: 0.431 / 0.593 = 0.727)
    assert damped["rebound"] / plain["rebound"] == pytest.approx((0.7 / 1.3) ** 0.5, rel=0.03), \
        (plain, damped)
