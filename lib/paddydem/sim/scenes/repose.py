"""'repose' scene: lifted-cylinder accumulation angle (seed 000's evaluation index).

1. A seeded packing of soil spheres settled in a vertical cylinder of radius ``cyl_radius`` on
   the floor (cached, :mod:`paddydem.sim.packing`) is rebuilt with the scene's Hertz-Mindlin
   contact (:mod:`paddydem.sim.materials`) and run until at rest (checked before use).
2. The steel cylinder (facets) is lifted at ``lift_speed`` [m/s]; the soil runs out onto the
   steel plate (an infinite wall at z = 0; particles farther than 5 cylinder radii from the axis
   are taken off: they have left a plate of that size).
3. When the cylinder bottom is one particle radius above every particle top (checked every 250
   steps; at most the initial column top + 2 r_mean) it is removed; the heap runs until at rest
   (or ``settle_max_s`` of simulated time, then ``at_rest`` is False in the record).
4. The angle is fitted on ``n_azimuth`` sectors of the free surface (:func:`paddydem.heap.fit_angle`).

Results: ``angle_deg`` (mean over sectors), ``angle_std_deg`` (spread over sectors), per-sector
angles, heap height [m], particle counts, steps (``lift_steps`` and ``lift_height_m`` [m] of the
lift), dt [s], simulated and wall time [s] (wall includes generating an uncached packing, or
waiting for another job generating it: ``packing_generated`` 0/1, ``packing_wait_s`` [s]),
throughput [particle-steps/s]. Files: ``heap.csv`` (x, y, z, r [m]), ``fit.json``.
"""
import json
import math
import time

from paddydem import heap
from paddydem.records import UnstableSimulation

SOIL, STEEL, STUBBLE = "soil_plough", "steel", "stubble"
#: time step factor cap for bonded soil (0.5 x P-wave blew up with CohFrictMat, 0.2 was stable)
BONDED_DT_FACTOR = 0.2


def material_set(params):
    """MaterialSet with the scene's table values for the soil pairs (plain Python).

    Scaled particles (``r_mean`` != ``r_reference``) keep the dimensionless contact values
    (restitution, friction, rolling friction coefficient mu_r), moduli and density; the surface
    energies are given at the reference size and multiplied by r_mean / r_reference (the rule of
    the shear scene: the adhesion stress gamma / R is kept). The adhesion Bond number, pull-off
    force / weight ~ gamma / (rho g R^2), then grows as r_reference / r_mean (docs/calibration.md,
    "Scale" in the repose section); at r_mean = r_reference (the standard profile) nothing is
    scaled.
    """
    from paddydem.sim import materials
    mset = materials.load()
    p = params
    scale = p["r_mean"] / p["r_reference"]
    over = materials.pair_overrides(p, SOIL, {"ss": SOIL, "sb": STUBBLE, "sw": STEEL})
    over[(SOIL, SOIL, "surface_energy")] = p["surface_energy"] * scale
    mset = mset.with_pairs(over, why="repose table")
    # the material's diameter sets the rolling stiffness k_r = alpha_kr E* R^3 of the pair table
    mset = mset.with_material(SOIL, why="repose: particle size", diameter=2 * p["r_mean"])
    if p["young_scale"] != 1.0:
        # a softer soil for a longer time step (E* and k_r scale with G; dt with 1/sqrt(G))
        g = mset.material(SOIL)["shear_modulus"]
        mset = mset.with_material(SOIL, why="repose: young_scale",
                                  shear_modulus=g * p["young_scale"])
    return mset


def contact_engines(p, mset, ids, bonded=None):
    """(InteractionLoop, [PyRunner...]) of the scene's materials ``ids`` (``materials.create``):
    Hertz-Mindlin with rolling resistance when any rolling coefficient is > 0, soil-soil adhesion
    (``surface_energy``), soil-steel adhesion (``wall_surface_energy``, scaled like it by
    r_mean / r_reference [J/m2]; the stubble does not stick to the steel) and bonds (``bonded``:
    {soil: (normal, shear) [Pa]}, made at the first step)."""
    from paddydem.sim import materials
    return materials.contact_engines(
        mset, ids, rolling=p["rolling_ss"] > 0 or p["rolling_sw"] > 0 or p["rolling_sb"] > 0,
        adhesion=p["surface_energy"] > 0, bonded=tuple(bonded or ()), alpha_kr=p["alpha_kr"],
        wall_surface_energy=p["wall_surface_energy"] * p["r_mean"] / p["r_reference"],
        adhesive_particles=(SOIL,))


def run(params, run):
    from yade import O, utils
    from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Facet_Aabb,
                              Bo1_Wall_Aabb, TranslationEngine, PyRunner)
    from paddydem.sim import materials, packing
    p = params
    t_wall = time.time()
    mset = material_set(p)
    soil = mset.material(SOIL)
    R, H, r = p["cyl_radius"], p["fill_height"], p["r_mean"]
    geom = packing.cylinder((0.0, 0.0), 0.0, R, H)
    pk = packing.get(geom, r, p["seed"], p["size_min"], p["size_max"], young=soil["young"],
                     density=soil["density"], settle_friction=0.3)
    O.reset()
    names = [SOIL, STEEL] + ([STUBBLE] if p["stubble_fraction"] > 0 else [])
    bonded = {SOIL: (p["bond_strength"], p["bond_strength"])} if p["bond_strength"] > 0 else None
    ids = materials.create(O, mset, names, bonded=bonded)
    plate = O.bodies.append(utils.wall((0, 0, 0), axis=2, sense=1, material=ids[STEEL]))
    cyl = list(packing.cylinder_facets((0.0, 0.0), 0.0, 1.25 * H, R, ids[STEEL]))
    soil_ids = pk.to_bodies(ids[SOIL], color=(0.7, 0.5, 0.3))
    n_stubble = 0
    if p["stubble_fraction"] > 0:
        import random
        rng = random.Random(p["seed"] * 7919 + 11)
        pick = rng.sample(soil_ids, int(round(p["stubble_fraction"] * len(soil_ids))))
        mat = O.materials[ids[STUBBLE]]
        for i in pick:
            b = O.bodies[i]
            rad = b.shape.radius
            b.material = mat
            b.state.mass = mat.density * 4.0 / 3.0 * math.pi * rad ** 3
            b.state.inertia = (0.4 * b.state.mass * rad ** 2,) * 3
            b.shape.color = (0.2, 0.6, 0.2)
        n_stubble = len(pick)
    loop, extra = contact_engines(p, mset, ids, bonded)
    lift = TranslationEngine(ids=cyl, translationAxis=(0, 0, 1), velocity=0.0, label="lift")
    plate_r = 5.0 * R
    lost = {"n": 0}

    def cull():
        for b in O.bodies:
            if b is not None and b.dynamic and math.hypot(b.state.pos[0], b.state.pos[1]) > plate_r:
                O.bodies.erase(b.id)
                lost["n"] += 1
    import builtins
    builtins._paddydem_repose_cull = cull
    O.engines = [ForceResetter(),
                 InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()]),
                 loop, lift,
                 materials.integrator(p["local_damping"])] + extra + [
                 PyRunner(command="_paddydem_repose_cull()", iterPeriod=200)]
    # the linear bonded law with moment springs (alphaKr 2) is unstable above ~0.25 x P-wave;
    # dt_damping: a low restitution's stiff dashpot needs a smaller step (materials.damped_step_factor)
    step_factor = materials.scene_step_factor(p, materials.lowest_restitution(mset, names),
                                              bonded=bool(bonded), bonded_cap=BONDED_DT_FACTOR)
    O.dt = step_factor * utils.PWaveTimeStep()
    # 1. the rebuilt column must be at rest before the lift (its law differs from the packing's)
    info0 = packing.settle_in_scene(O, None, max_steps=int(2.0 / O.dt), chunk=200, unb_tol=0.05,
                                    ke_tol=1e-5, min_steps=400)
    # 2. lift until the cylinder bottom clears the column top
    top0 = max(O.bodies[i].state.pos[2] + O.bodies[i].shape.radius for i in soil_ids
               if O.bodies[i] is not None)
    lift.velocity = p["lift_speed"]
    z_clear = top0 + 2.0 * r
    steps_lift = int(math.ceil(z_clear / p["lift_speed"] / O.dt))
    chunk = 250
    done = 0
    while done < steps_lift:
        n = min(chunk, steps_lift - done)
        O.run(n, True)
        done += n
        _check_finite(O)
        # the column drains while the cylinder rises: it is clear once its bottom edge is one
        # radius above every particle top (no contact possible any more)
        bottom = done * O.dt * p["lift_speed"]
        if bottom > _top(O) + r:
            break
    for i in cyl:
        O.bodies.erase(i)
    lift.dead = True
    # 3. heap at rest
    max_steps = int(p["settle_max_s"] / O.dt)
    steps_settle, ok, info = 0, False, {}
    while steps_settle < max_steps:
        O.run(chunk, True)
        steps_settle += chunk
        _check_finite(O)
        ok, info = packing.at_rest(O, None, unb_tol=0.05, ke_tol=1e-6)
        if ok:
            break
    cull()
    spheres = [(b.state.pos[0], b.state.pos[1], b.state.pos[2], b.shape.radius)
               for b in O.bodies if b is not None and b.dynamic and hasattr(b.shape, "radius")]
    fit = heap.fit_angle(spheres, center=(0.0, 0.0), z0=0.0, n_azimuth=p["n_azimuth"],
                         method=p["fit_method"], pooling=p["fit_pooling"])
    if fit["height_m"] > 0.85 * H or fit["angle_deg"] < -2.0:
        # a column that stood (cohesive) has no free-surface angle: not a heap
        raise RuntimeError(f"the column did not collapse into a heap (height {fit['height_m']:.3f} m"
                           f" of {H:.3f} m, fitted {fit['angle_deg']:.1f} deg)")
    if p["save_particles"]:
        with open(run.path("heap.csv"), "w") as fh:
            fh.write("x_m,y_m,z_m,r_m\n")
            for s in spheres:
                fh.write("%.6g,%.6g,%.6g,%.6g\n" % s)
    with open(run.path("fit.json"), "w") as fh:
        json.dump(fit, fh, indent=1)
    steps = O.iter
    steps_lifted = done
    wall = time.time() - t_wall
    res = {
        "angle_deg": fit["angle_deg"], "angle_std_deg": fit["angle_std_deg"],
        "n_sectors": fit["n_sectors"], "heap_height_m": fit["height_m"],
        "angle_mean_deg": fit["angle_mean_deg"], "angle_common_deg": fit["angle_common_deg"],
        "fit_pooling": fit["pooling"],
        "fit_method": fit["method"], "fit_band_m": fit["band_m"],
        "sector_angles_deg": [s.get("angle_deg") for s in fit["sectors"]],
        "n_particles": len(pk), "n_stubble": n_stubble, "n_lost": lost["n"],
        "at_rest": bool(ok), "final_unbalanced": info.get("unbalanced"),
        "final_ke_ratio": info.get("ke_ratio"), "presettle_steps": info0["steps"],
        "lift_steps": steps_lifted, "lift_height_m": steps_lifted * O.dt * p["lift_speed"],
        "steps": steps, "dt_s": O.dt, "dt_pwave_factor": step_factor, "sim_time_s": steps * O.dt,
        "wall_s": wall,
        "particle_steps_per_s": len(pk) * steps / wall if wall > 0 else None,
        "packing_file": pk.path.name if pk.path else "",
        "packing_solid_fraction": pk.meta.get("solid_fraction"),
        "packing_generated": int(pk.generated), "packing_wait_s": pk.wait_s,
    }
    return res


def _top(O):
    """Highest particle top z + r [m] of the dynamic spheres."""
    return max((b.state.pos[2] + b.shape.radius for b in O.bodies
                if b is not None and b.dynamic and hasattr(b.shape, "radius")), default=0.0)


def _check_finite(O):
    for b in O.bodies:
        if b is not None and b.dynamic:
            v = b.state.vel
            if not (math.isfinite(v[0]) and math.isfinite(v[1]) and math.isfinite(v[2])) or \
                    v.norm() > 50.0:
                raise UnstableSimulation(f"body {b.id} velocity {v} at iter {O.iter}")
