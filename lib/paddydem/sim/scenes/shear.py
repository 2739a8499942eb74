"""'shear' scene: split-box direct shear test under a servo-held normal stress (ASTM D3080-like).

Geometry: a square box of inner width L (``box_width``) split at mid height: the lower half (floor
= infinite wall, four side facets) moves in +x at ``shear_speed``; the upper half (four side facets)
is fixed; a top platen (infinite wall) is moved by a servo so that its force / L^2 is the target
``normal_stress``. The y-side walls of both halves are long enough for the whole displacement.

Phases
------
1. A seeded, cached packing filling both halves (:mod:`paddydem.sim.packing`) is rebuilt with the
   scene's Hertz-Mindlin contact and must be at rest.
2. Consolidation: the servo brings the platen down until the normal stress is within 2 % of the
   target for 200 steps and the sample is at rest; bonds (``bond_strength`` > 0) form then.
3. Shear: the lower box moves to ``max_disp_frac`` x L. Every ``record_every`` steps a row of
   ``shear.csv``: displacement u [m], shear stress tau = (sum of x forces on the upper box walls and
   platen) / L^2 [Pa], normal stress [Pa], platen height [m], tau's x-wall, y-wall and platen
   parts [Pa] and the mid-plane particle shear stress [Pa].

Results: ``tau_peak_Pa`` (maximum tau), ``tau_steady_Pa`` (mean tau over the last 25 % of the
displacement), ``tau_strength_Pa`` (the largest running mean of tau over 2 % of L of travel: the
peak, or the end value when tau still rises, as ASTM D3080 reads strength; the study calibrates on
it), ``tau_plane_strength_Pa`` (the same for the x-force across the mid-plane between particles,
without what the box edges put on pinched particles), ``sigma_mean_Pa`` and ``sigma_rel_err``
(servo quality during shear), ``overlap_rel_mean`` / ``overlap_rel_max`` (sphere-sphere overlap /
smaller radius after consolidation), ``sigma_plane_mean_Pa`` and ``sigma_floor_mean_Pa`` (the
normal stress that reaches the mid-plane and the floor during shear: the platen's minus what the
box walls carry by friction), ``upper_height_m`` / ``upper_height_min_m`` (platen height above the
split plane after consolidation / lowest during shear; a sample whose top is within one largest
particle diameter of the plane fails with :class:`DegenerateSample`), dilation [m], counts, steps, dt, throughput,
``packing_generated`` (0/1: this run generated its packing) and ``packing_wait_s`` [s] (spent waiting
for another job generating it). The Mohr-Coulomb line
over several runs is fitted outside YADE (:mod:`paddydem.calibration`).
"""
import math
import time

from paddydem.records import UnstableSimulation

SOIL, STEEL, STUBBLE = "soil_plough", "steel", "stubble"
#: time step factor cap for bonded soil (0.5 x P-wave blew up with CohFrictMat, 0.2 was stable)
BONDED_DT_FACTOR = 0.2
#: running-mean window of the strength, as a fraction of the box width [-] (1 mm in a 50 mm box)
STRENGTH_WINDOW = 0.02


class DegenerateSample(RuntimeError):
    """The consolidated sample's top is within one largest particle diameter of the split plane,
    so the upper box holds (almost) no soil and the 'shear' would be the platen sliding over the
    lower half. A soft soil under a high stress does this (seed 001's 1 MPa modulus at 150 kPa in
    a 25 mm sample: 26 -> 14 mm)."""


def material_set(params):
    from paddydem.sim import materials
    p = params
    mset = materials.load()
    scale = p["r_mean"] / p["r_reference"]
    over = materials.pair_overrides(p, SOIL, {"ss": SOIL, "sb": STUBBLE, "sw": STEEL})
    over[(SOIL, SOIL, "surface_energy")] = p["surface_energy"] * scale
    mset = mset.with_pairs(over, why="shear table")
    # the scaled particles carry the soil's moduli and density; only the size changes
    mset = mset.with_material(SOIL, why="shear: scaled particles", diameter=2 * p["r_mean"])
    if p["young_scale"] != 1.0:
        g = mset.material(SOIL)["shear_modulus"]
        mset = mset.with_material(SOIL, why="shear: young_scale", shear_modulus=g * p["young_scale"])
    if p["stubble_fraction"] > 0:
        mset = mset.with_material(STUBBLE, why="shear: density scaled to soil (quasi-static)",
                                  diameter=2 * p["r_mean"],
                                  density=mset.material(SOIL)["density"])
    return mset


def contact_engines(p, mset, ids, bonded=None):
    """(InteractionLoop, [PyRunner...]) of the scene's materials ``ids`` (``materials.create``):
    Hertz-Mindlin with rolling resistance when a rolling coefficient is > 0, soil-soil adhesion
    (``surface_energy``), soil-steel adhesion on the box and platens (``wall_surface_energy``
    x r_mean / r_reference [J/m2]; the stubble does not stick to the steel) and bonds
    (``bonded``: {soil: (normal, shear) [Pa]}, made after consolidation: ``bond_now`` False)."""
    from paddydem.sim import materials
    return materials.contact_engines(
        mset, ids, rolling=p["rolling_ss"] > 0 or p["rolling_sb"] > 0, adhesion=p["surface_energy"] > 0,
        bonded=tuple(bonded or ()), alpha_kr=p["alpha_kr"], bond_now=False,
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
    L, hh, r = p["box_width"], p["half_height"], p["r_mean"]
    umax = p["max_disp_frac"] * L
    A = L * L
    geom = packing.box((-L / 2, -L / 2, 0.0), (L / 2, L / 2, 2.0 * hh * 1.06))
    # one packing per seed and box for every modulus: it settles under gravity at the data file's
    # modulus (young_scale 1), and the consolidation below, at the scene's modulus, makes the
    # sample's fabric. Keyed on the scaled modulus, 26 of a study's 48 shear runs generated a
    # packing first (85 s against 25 s a run; docs/calibration.md). Read from the data, not
    # unscaled by division: the cache key is the exact float, and scaled / young_scale is off by
    # one ulp for ~6 % of young_scale values, each of which would settle a packing of its own
    settle_young = materials.load().material(SOIL)["young"]
    pk = packing.get(geom, r, p["seed"], p["size_min"], p["size_max"], young=settle_young,
                     density=soil["density"], settle_friction=0.3)
    O.reset()
    names = [SOIL, STEEL] + ([STUBBLE] if p["stubble_fraction"] > 0 else [])
    bonded = {SOIL: (p["bond_strength"], p["bond_strength"])} if p["bond_strength"] > 0 else None
    ids = materials.create(O, mset, names, bonded=bonded)
    steel = ids[STEEL]
    ztop_box = 2.0 * hh * 1.6
    ext = umax + 2 * r

    def quad(v, **kw):
        return [utils.facet((v[0], v[1], v[2]), material=steel, fixed=True, **kw),
                utils.facet((v[0], v[2], v[3]), material=steel, fixed=True, **kw)]

    def xwall(x, z0, z1, y0=-L / 2, y1=L / 2):
        return quad([(x, y0, z0), (x, y1, z0), (x, y1, z1), (x, y0, z1)])

    def ywall(y, z0, z1, x0, x1):
        return quad([(x0, y, z0), (x1, y, z0), (x1, y, z1), (x0, y, z1)])
    lower = (xwall(-L / 2, 0.0, hh) + xwall(L / 2, 0.0, hh) +
             ywall(-L / 2, 0.0, hh, -L / 2 - ext, L / 2 + ext) +
             ywall(L / 2, 0.0, hh, -L / 2 - ext, L / 2 + ext))
    upper = (xwall(-L / 2, hh, ztop_box) + xwall(L / 2, hh, ztop_box) +
             ywall(-L / 2, hh, ztop_box, -L / 2 - ext, L / 2 + ext) +
             ywall(L / 2, hh, ztop_box, -L / 2 - ext, L / 2 + ext))
    lower_ids = list(O.bodies.append(lower))
    upper_ids = list(O.bodies.append(upper))
    floor = O.bodies.append(utils.wall((0, 0, 0), axis=2, sense=1, material=steel))
    top0 = pk.top()
    platen = O.bodies.append(utils.wall((0, 0, top0 + 0.2 * r), axis=2, sense=-1, material=steel))
    soil_ids = pk.to_bodies(ids[SOIL], color=(0.7, 0.5, 0.3))
    n_stubble = 0
    if p["stubble_fraction"] > 0:
        import random
        rng = random.Random(p["seed"] * 7919 + 13)
        pick = rng.sample(soil_ids, int(round(p["stubble_fraction"] * len(soil_ids))))
        mat = O.materials[ids[STUBBLE]]
        for i in pick:
            b = O.bodies[i]
            b.material = mat
            b.shape.color = (0.2, 0.6, 0.2)
        n_stubble = len(pick)
    loop, extra = contact_engines(p, mset, ids, bonded)
    coh_ip2 = loop.physDispatcher.functors[0] if bonded else None
    mover = TranslationEngine(ids=lower_ids + [floor], translationAxis=(1, 0, 0), velocity=0.0)
    target = p["normal_stress"]
    state = {"sigma": 0.0, "active": False, "v_free": 0.5}

    def servo():
        # stiffness-adaptive servo: move the platen by a fraction of the displacement that would
        # cancel the force error at the current contact stiffness (sum of kn on the platen)
        f = O.forces.f(platen)[2]
        sigma = f / A
        state["sigma"] = sigma
        if state["active"]:
            k = 0.0
            for i in O.interactions.withBody(platen):
                if i.isReal:
                    k += i.phys.kn
            err = target * A - f
            if k > 0:
                v = -p["servo_gain"] * err / (k * O.dt)
            else:
                v = -state["v_free"]
            v = max(-state["v_free"], min(state["v_free"], v))
            O.bodies[platen].state.vel = (0, 0, v)
    import builtins
    builtins._paddydem_shear_servo = servo
    O.engines = [ForceResetter(),
                 InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()]),
                 loop, mover,
                 materials.integrator(p["local_damping"]),
                 PyRunner(command="_paddydem_shear_servo()", iterPeriod=1)] + extra
    # the linear bonded law with moment springs (alphaKr 2) is unstable above ~0.25 x P-wave;
    # dt_damping: a low restitution's stiff dashpot needs a smaller step (materials.damped_step_factor)
    step_factor = materials.scene_step_factor(p, materials.lowest_restitution(mset, names),
                                              bonded=bool(bonded), bonded_cap=BONDED_DT_FACTOR)
    O.dt = step_factor * utils.PWaveTimeStep()
    # 1. the rebuilt packing must be at rest before use (kinetic energy < 1e-5 m g d; unbalanced
    #    force < 0.2: with local damping a settled box kept 0.16 at zero kinetic energy). Numerical
    #    damping 0.3 for adhesive/bonded soil (its contacts ring for long without) and then for the
    #    consolidation of all samples; the table's local_damping applies during shear.
    newton = O.engines[4]
    if p["surface_energy"] > 0 or p["bond_strength"] > 0:
        newton.damping = max(0.3, p["local_damping"])
    info0 = packing.settle_in_scene(O, None, max_steps=int(1.0 / O.dt), chunk=200, unb_tol=0.2,
                                    ke_tol=1e-5, min_steps=200)
    newton.damping = max(0.3, p["local_damping"])
    # 2. consolidation (still damped; the table's local_damping applies during shear)
    state["active"] = True
    ok_steps, steps_cons = 0, 0
    max_cons = int(1.0 / O.dt)
    while steps_cons < max_cons:
        O.run(50, True)
        steps_cons += 50
        _check_finite(O)
        if abs(state["sigma"] - target) < 0.02 * target:
            ok_steps += 50
        else:
            ok_steps = 0
        if ok_steps >= 400:
            ok, info = packing.at_rest(O, None, unb_tol=0.05, ke_tol=1e-4)
            if ok:
                break
    else:
        raise RuntimeError(f"consolidation did not reach {target:.0f} Pa in {steps_cons} steps "
                           f"(sigma {state['sigma']:.0f} Pa)")
    newton.damping = p["local_damping"]
    if coh_ip2 is not None:
        coh_ip2.setCohesionNow = True       # bond the consolidated contacts (next step)
    z_cons = O.bodies[platen].state.pos[2]
    d_max = 2.0 * r * p["size_max"]
    if z_cons - hh < d_max:
        raise DegenerateSample(
            f"the consolidated sample's top is {1e3 * (z_cons - hh):.1f} mm above the split plane, "
            f"less than one largest particle diameter ({1e3 * d_max:.1f} mm): raise half_height or "
            f"the soil modulus (young_scale), or lower normal_stress")
    overlap_mean, overlap_max = overlap_ratio(O)
    # 3. shear
    mover.velocity = p["shear_speed"]
    n_shear = int(math.ceil(umax / p["shear_speed"] / O.dt))
    rows = []
    x0 = O.bodies[lower_ids[0]].state.pos[0]
    done = 0
    every = p["record_every"]
    while done < n_shear:
        n = min(every, n_shear - done)
        O.run(n, True)
        done += n
        fx_xw = sum(O.forces.f(i)[0] for i in upper_ids[:4])
        fx_yw = sum(O.forces.f(i)[0] for i in upper_ids[4:])
        fx_pl = O.forces.f(platen)[0]
        u = O.bodies[lower_ids[0]].state.pos[0] - x0
        f_plane = plane_forces(O, hh)
        # the plane's z force on the upper particles is upward (> 0): its magnitude / L^2 is the
        # normal stress on the shear plane; the floor's reaction / L^2 that at the bottom
        rows.append((u, (fx_xw + fx_yw + fx_pl) / A, state["sigma"], O.bodies[platen].state.pos[2],
                     fx_xw / A, fx_yw / A, fx_pl / A, f_plane[0] / A, f_plane[1] / A,
                     -O.forces.f(floor)[2] / A))
        if done % (every * 20) == 0:
            _check_finite(O)
    mover.velocity = 0.0
    with open(run.path("shear.csv"), "w") as fh:
        # tau_Pa = the x-force on the upper box and platen / L^2 (what a shear machine reads), split
        # into its x-wall, y-wall and platen parts; tau_plane_Pa = the x-force that particles
        # below the mid-plane put on particles above it / L^2 (the soil's own shear resistance,
        # without the force the box edges put on particles they pinch)
        # sigma_plane_Pa = the normal load that reaches the mid-plane / L^2 and sigma_floor_Pa the
        # floor's reaction / L^2: below the platen's sigma by what the box walls carry by friction
        fh.write("u_m,tau_Pa,sigma_Pa,platen_z_m,tau_xwalls_Pa,tau_ywalls_Pa,tau_platen_Pa,"
                 "tau_plane_Pa,sigma_plane_Pa,sigma_floor_Pa\n")
        for row in rows:
            fh.write(",".join("%.6g" % v for v in row) + "\n")
    taus = [row[1] for row in rows]
    tail = [row for row in rows if row[0] >= 0.75 * umax]
    strength, u_strength = smoothed_max(rows, 1, STRENGTH_WINDOW * L)
    plane_strength, _ = smoothed_max(rows, 7, STRENGTH_WINDOW * L)
    late = [row for row in rows if row[0] >= 0.1 * umax]
    sigma_mean = sum(row[2] for row in late) / len(late)
    sigma_plane_mean = sum(row[8] for row in late) / len(late)
    sigma_floor_mean = sum(row[9] for row in late) / len(late)
    steps = O.iter
    wall = time.time() - t_wall
    n_part = len(soil_ids)
    return {
        "tau_peak_Pa": max(taus), "u_peak_m": rows[taus.index(max(taus))][0],
        "tau_steady_Pa": sum(row[1] for row in tail) / len(tail),
        "tau_strength_Pa": strength, "u_strength_m": u_strength,
        "tau_plane_strength_Pa": plane_strength,
        "sigma_target_Pa": target, "sigma_mean_Pa": sigma_mean,
        "sigma_rel_err": (sigma_mean - target) / target,
        "sigma_plane_mean_Pa": sigma_plane_mean, "sigma_floor_mean_Pa": sigma_floor_mean,
        "dilation_m": rows[-1][3] - z_cons, "upper_height_m": z_cons - hh,
        "upper_height_min_m": min(row[3] for row in rows) - hh,
        "overlap_rel_mean": overlap_mean, "overlap_rel_max": overlap_max, "u_max_m": umax,
        "n_particles": n_part, "n_stubble": n_stubble,
        "box_to_particle": L / (2 * r * p["size_max"]),
        "presettle_steps": info0["steps"], "consolidation_steps": steps_cons,
        "shear_steps": n_shear, "steps": steps, "dt_s": O.dt, "dt_pwave_factor": step_factor,
        "sim_time_s": steps * O.dt,
        "wall_s": wall, "particle_steps_per_s": n_part * steps / wall if wall > 0 else None,
        "packing_file": pk.path.name if pk.path else "",
        "packing_solid_fraction": pk.meta.get("solid_fraction"),
        "packing_generated": int(pk.generated), "packing_wait_s": pk.wait_s,
    }


def smoothed_max(rows, col, window):
    """Largest running mean of ``rows[.][col]`` over ``window`` [m] of travel, and its travel [m].

    The shear strength of ASTM D3080: the peak of the curve, or the stress at the end of the
    travel when the curve still rises; the running mean keeps one noisy row from being the peak.
    """
    best, u_best = -math.inf, 0.0
    j = 0
    acc = 0.0
    for i, row in enumerate(rows):
        acc += row[col]
        while rows[j][0] < row[0] - window:
            acc -= rows[j][col]
            j += 1
        m = acc / (i - j + 1)
        if m > best:
            best, u_best = m, row[0]
    return best, u_best


def plane_forces(O, z_plane):
    """(x, z) force [N] on the particles whose centre is above ``z_plane`` [m] from those below it.

    The z part is the normal load that reaches the shear plane: the platen load plus the upper
    half's weight minus what the upper box walls carry by friction (a Janssen arch). YADE applies
    ``-(normalForce + shearForce)`` to ``id1`` and ``+`` to ``id2``.
    """
    from yade.wrapper import Sphere
    fx, fz = 0.0, 0.0
    for i in O.interactions:
        if not i.isReal:
            continue
        b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
        if not (isinstance(b1.shape, Sphere) and isinstance(b2.shape, Sphere)):
            continue
        z1, z2 = b1.state.pos[2], b2.state.pos[2]
        if (z1 > z_plane) == (z2 > z_plane):
            continue
        f = i.phys.normalForce + i.phys.shearForce
        sign = 1.0 if z2 > z_plane else -1.0
        fx += sign * f[0]
        fz += sign * f[2]
    return fx, fz


def overlap_ratio(O):
    """Mean and largest overlap / smaller radius [-] over the sphere-sphere contacts.

    Hertz theory holds for overlaps of a few % of the radius; a soft soil under 50-150 kPa goes
    far beyond that, and its strength then depends on its modulus (docs/calibration.md).
    """
    from yade.wrapper import Sphere
    vals = []
    for i in O.interactions:
        if not i.isReal:
            continue
        b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
        if isinstance(b1.shape, Sphere) and isinstance(b2.shape, Sphere):
            vals.append(i.geom.penetrationDepth / min(b1.shape.radius, b2.shape.radius))
    if not vals:
        return 0.0, 0.0
    return sum(vals) / len(vals), max(vals)


def _check_finite(O):
    for b in O.bodies:
        if b is not None and b.dynamic:
            v = b.state.vel
            if not (math.isfinite(v[0]) and math.isfinite(v[1]) and math.isfinite(v[2])) or \
                    v.norm() > 50.0:
                raise UnstableSimulation(f"body {b.id} velocity {v} at iter {O.iter}")
