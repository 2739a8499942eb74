"""Straw and root-stubble clumps (seed 001 §2.2, §2.3, Tables 2-3).

Straw (Table 3, §2.3): a rigid clump of 21 spheres of radius 2.5 mm on a straight line, total
length 59 mm (centres 2.7 mm apart), lying on the soil surface in a random orientation (yaw
uniform in [0, pi), small random tilt 0), material ``straw`` of data/materials (241 kg/m3,
G 1 MPa, nu 0.4). Count: the seed's 20,650 pieces over 1 m x 3 m (§3.2), i.e. 6,883 per m2, times
the simulated straw area and ``straw_load_fraction``. Mass from ``appendClumped(discretization=10)``
(yade-notes: within 2 % for overlapping members).

Root stubble (Table 2, §2.2): the seed's root is 2,943 spheres of radius 1.3 mm (density 120
kg/m3, G 6.3 MPa) shaped from a CAD model (Figure 2, not reproducible here). The profile cannot
afford 2,943 spheres per root at a time step set by 1.3 mm spheres, so the root is **reduced** to
a clump of ~60 spheres of radius 5-7.5 mm that keeps (i) the outline: a stem bundle of 30 mm
diameter standing ``stem_height`` (0.10 m; §5.2: stubble under 15 cm) above the surface over a
root ball that narrows from 90 mm diameter at the surface to 20 mm at ``root_depth`` (0.08 m)
below it, and (ii) the mass: the clump's mass and inertia are rescaled to the seed root's mass
2,943 x 4/3 pi (1.3 mm)^3 x 120 kg/m3 = 3.25 g (the spheres' volume sum: EDEM counts overlaps
once, so this is an upper bound of the seed's mass). Placement: 36 per 3 m2 (12 per m2) on rows
0.30 m apart (y) with hills every 0.278 m along the row (x), the agronomic spacing of
machine-transplanted rice in Jiangsu (30 cm rows; the hill spacing follows from 12 per m2).
Soil spheres overlapping a root are removed before the root is added.

Flexible straw (mechanism ``straw_bending`` of the tillage scene, 0 = the rigid clump above): the
same 21 spheres as ``STRAW_SEGMENTS`` rigid clumps joined by elastic hinges
(:func:`add_segmented_straw`, :func:`bond_straw_joints`) of bending compliance c [rad/(N m)]. A
hinge between rigid segments of length l stands for a beam of flexural rigidity EI = l / c; for a
dry rice straw (E ~ 2 GPa, 4 mm outer / 3 mm inner diameter, EI ~ 0.02 N m2) and l = 19 mm that is
c ~ 1 rad/(N m): rigid under blade loads (1e-3 N m -> 1e-3 rad). Crushed or wet straw bends
orders of magnitude more (c 10-1000).
"""
import math
import random

import numpy as np

STRAW_N, STRAW_R, STRAW_L = 21, 0.0025, 0.059          # seed 001 §2.3
STRAW_PER_M2 = 20650 / 3.0                               # seed 001 §3.2 (1 m x 3 m)
STUBBLE_PER_M2 = 36 / 3.0                                # seed 001 §2.2
ROOT_SEED_N, ROOT_SEED_R, ROOT_SEED_RHO = 2943, 0.0013, 120.0
ROOT_MASS = ROOT_SEED_N * 4.0 / 3.0 * math.pi * ROOT_SEED_R ** 3 * ROOT_SEED_RHO   # 3.25e-3 kg
ROW_SPACING, HILL_SPACING = 0.30, 1.0 / (STUBBLE_PER_M2 * 0.30)


def straw_template():
    """Member centres (21, 3) of a straw along x, centred on the origin [m], and the radius."""
    dx = (STRAW_L - 2 * STRAW_R) / (STRAW_N - 1)
    xs = (np.arange(STRAW_N) - 0.5 * (STRAW_N - 1)) * dx
    return np.stack([xs, np.zeros(STRAW_N), np.zeros(STRAW_N)], axis=1), STRAW_R


def stubble_template(stem_height=0.10, root_depth=0.08):
    """(centres (n, 3), radii (n,)) of the reduced root stubble; z = 0 is the soil surface."""
    pts, rad = [], []
    # stem bundle: a column of 7.5 mm spheres from the surface up to stem_height
    r_s = 0.0075
    for z in np.arange(r_s, stem_height - r_s + 1e-9, r_s):
        pts.append((0.0, 0.0, z)); rad.append(r_s)
    # root ball: rings of 6 mm spheres, radius shrinking linearly with depth
    r_r = 0.006
    nlay = max(2, int(round(root_depth / (1.5 * r_r))))
    for k in range(nlay):
        z = -r_r - k * (root_depth - 2 * r_r) / (nlay - 1)
        ring = 0.045 - (0.045 - 0.010) * k / (nlay - 1) - r_r
        n = max(1, int(2 * math.pi * ring / (2.2 * r_r)))
        pts.append((0.0, 0.0, z)); rad.append(r_r)
        for j in range(n):
            a = 2 * math.pi * (j + 0.5 * (k % 2)) / n
            pts.append((ring * math.cos(a), ring * math.sin(a), z)); rad.append(r_r)
    return np.array(pts), np.array(rad)


def straw_count(area_m2, fraction):
    return int(round(STRAW_PER_M2 * area_m2 * fraction))


def place_straw(n, x_range, y_range, obstacles, rng, gap=0.0005, max_layers=6, attempts=50):
    """Non-overlapping straw poses [(centre (3,), yaw)] lying on the soil: all ``n`` of them.

    ``obstacles``: array (m, 4) of spheres (x, y, z, r) already in the scene (soil, stubble).
    Each straw gets the lowest height at which none of its 21 members overlaps an obstacle
    (exact sphere-sphere test over the obstacles within reach) plus ``gap``; a straw that would
    overlap an earlier straw is lifted one straw diameter (up to ``max_layers``): straw piles up
    as it does under a heavy load. A straw that finds no free layer in ``attempts`` draws of its
    place is laid on the pile at the draw where it rests lowest: on the highest member of an
    earlier straw under it, in exact sphere contact plus ``gap``. Before 2026-12-21 h such a
    straw was left out: at the seed's full load (the paper profile) a quarter of the straw was
    missing, silently. Below ~0.3 of that load no straw gets there, and the poses are those of
    the code before, bit for bit (tests/unit/test_straw_placement.py).

    >>> rng = np.random.default_rng(1)
    >>> soil = np.array([[x, y, 0.0, 0.01] for x in np.arange(0.0, 0.1, 0.02)
    ...                  for y in np.arange(0.0, 0.1, 0.02)])
    >>> poses = place_straw(40, (0.0, 0.1), (0.0, 0.1), soil, rng)   # ~8 straw layers' worth
    >>> len(poses), bool(straw_clearance(poses) >= 2 * STRAW_R)
    (40, True)
    """
    from scipy.spatial import cKDTree
    tpl, r = straw_template()
    half = 0.5 * STRAW_L
    obs = np.asarray(obstacles, float).reshape(-1, 4)
    tree = cKDTree(obs[:, :2])
    reach = float(obs[:, 3].max()) + r
    placed, out = [], []
    cell = STRAW_L
    grid = {}
    clear = 2 * r + gap
    for _ in range(n):
        ok, lowest = False, None
        for attempt in range(attempts):
            yaw = rng.uniform(0, math.pi)
            c, s = math.cos(yaw), math.sin(yaw)
            ex, ey = abs(c) * (half - r) + r, abs(s) * (half - r) + r
            x = rng.uniform(x_range[0] + ex, x_range[1] - ex)
            y = rng.uniform(y_range[0] + ey + 1e-4, y_range[1] - ey - 1e-4)
            mem = np.stack([x + c * tpl[:, 0], y + s * tpl[:, 0]], axis=1)
            z0 = 0.0
            for k, nb in enumerate(tree.query_ball_point(mem, reach)):
                for j in nb:
                    d2 = (obs[j, 0] - mem[k, 0]) ** 2 + (obs[j, 1] - mem[k, 1]) ** 2
                    rr = (obs[j, 3] + r) ** 2
                    if d2 < rr:
                        z0 = max(z0, obs[j, 2] + math.sqrt(rr - d2))
            z0 += gap
            key = (int(x // cell), int(y // cell))
            near = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for j in grid.get((key[0] + dx, key[1] + dy), ())]
            # straws lie level, so a neighbour j is cleared at height z iff its nearest member
            # pair in plan (squared distance m_j) has sqrt(m_j + (z - z_j)^2) >= clear: the
            # decision of the 3-D distance of every member pair (dx^2 + dy^2 + dz^2, and rounding
            # is monotonic, so taking the minimum before adding dz^2 changes nothing), made once
            # per draw instead of once per layer and neighbour
            if near:
                others = np.concatenate([placed[j] for j in near])
                ddx = mem[:, None, 0] - others[None, :, 0]
                ddy = mem[:, None, 1] - others[None, :, 1]
                m = (ddx * ddx + ddy * ddy).reshape(len(mem), len(near), -1).min(axis=(0, 2))
                zj = np.array([placed[j][0, 2] for j in near])     # each lies level
            for layer in range(max_layers):
                z = z0 + layer * clear
                dz = z - zj if near else None
                if not near or np.sqrt(np.min(m + dz * dz)) >= clear:
                    ok = True
                    break
            if ok:
                break
            # no free layer here: where would it rest on the pile (highest member under it)?
            # (1e-9 m above the contact: rounding cannot leave an overlap)
            under = m < clear * clear
            rest = max(z0, float(np.max(zj[under] + np.sqrt(clear * clear - m[under]))) + 1e-9)
            if lowest is None or rest < lowest[0]:
                lowest = (rest, x, y, yaw, mem, key)
        if not ok:
            z, x, y, yaw, mem, key = lowest
        grid.setdefault(key, []).append(len(placed))
        placed.append(np.column_stack([mem, np.full(len(mem), z)]))
        out.append((np.array([x, y, z]), yaw))
    return out


def straw_clearance(poses):
    """Smallest distance [m] between member centres of two different straws of ``poses``
    (:func:`place_straw`'s output): >= 2 STRAW_R means no two straws overlap."""
    tpl, _ = straw_template()
    pts = [np.column_stack([c[0] + math.cos(yaw) * tpl[:, 0], c[1] + math.sin(yaw) * tpl[:, 0],
                            np.full(len(tpl), c[2])]) for c, yaw in poses]
    best = math.inf
    for i in range(len(pts)):
        for j in range(i + 1, len(pts)):
            best = min(best, float(np.min(np.linalg.norm(pts[i][:, None, :] - pts[j][None, :, :],
                                                         axis=2))))
    return best


def add_straw(poses, material, color=(0.9, 0.8, 0.1), inertia_floor=0.0):
    """Append straw clumps; returns list of clump ids.

    ``inertia_floor`` [-]: raise every principal inertia of a clump to at least this fraction of
    its largest one (0 = the rigid clump's own inertia). A 21-sphere straw's inertia about its
    long axis is ~100x smaller than across it (7e-10 vs 7e-8 kg m2); measured in a tillage run,
    a straw flying free with no contact spun up from 1.9e4 to 2.0e4 rad/s in 2.5 ms (the
    integration of a torque-free body that anisotropic is not energy-stable at 0.37 rad/step),
    and that axis sets the shortest contact period (tangential forces at the 2.5 mm radius). The
    spin about the straw's own axis carries nothing we measure; the centre-of-mass motion and the
    tumbling (transverse inertia) are unchanged."""
    groups, _ = add_segmented_straw(poses, material, segments=1, inertia_floor=inertia_floor,
                                    color=color)
    return [g[0] for g in groups]


def _floor_inertia(state, floor):
    """Raise every principal inertia of a clump's ``state`` to >= ``floor`` x its largest."""
    if floor > 0:
        from yade import Vector3
        top = max(state.inertia)
        state.inertia = Vector3(*[max(x, floor * top) for x in state.inertia])


STRAW_SEGMENTS = 3      # flexible straw: rigid segments of 7 spheres (19 mm) joined by hinges


def segment_members(n=STRAW_N, segments=STRAW_SEGMENTS):
    """Member index ranges of a straw's segments, e.g. [(0, 7), (7, 14), (14, 21)].

    >>> segment_members()
    [(0, 7), (7, 14), (14, 21)]
    """
    if not 1 <= segments <= n:
        raise ValueError(f"a straw of {n} spheres cannot have {segments} segments")
    edges = [round(k * n / segments) for k in range(segments + 1)]
    return list(zip(edges[:-1], edges[1:]))


def chain_volume(n, r, dx):
    """Exact volume [m3] of the union of ``n`` spheres of radius ``r`` [m] on a line ``dx`` [m]
    apart, r < dx < 2 r (only neighbours overlap): n spheres minus (n - 1) lenses.

    >>> round(chain_volume(2, 1.0, 1.0) / (4 / 3 * math.pi), 4)   # two unit spheres 1 apart
    1.6875
    """
    if not r <= dx < 2 * r:
        raise ValueError(f"chain_volume needs r <= dx < 2 r (got r {r}, dx {dx})")
    lens = math.pi * (4 * r + dx) * (2 * r - dx) ** 2 / 12.0
    return n * 4.0 / 3.0 * math.pi * r ** 3 - (n - 1) * lens


def add_segmented_straw(poses, material, segments=STRAW_SEGMENTS, inertia_floor=0.0,
                       color=(0.9, 0.8, 0.1)):
    """Append straws made of ``segments`` rigid clumps each; returns (groups, joints).

    ``segments`` 1 is the rigid straw of :func:`add_straw` (no joints, mass scale 1).

    ``groups``: per straw, its segments' clump ids (base to tip); ``joints``: per hinge, the ids
    of the two member spheres that meet there (the last sphere of one segment and the first of
    the next, 2.7 mm apart: they overlap, and :func:`bond_straw_joints` turns that overlap into
    an elastic hinge). Same member positions and material for any ``segments``, and the same
    total mass: each segment's mass and inertia are scaled by the ratio of the straw's union
    volume to the sum of its segments' (:func:`chain_volume`: 0.967 for 3 segments; the hinge
    overlaps would otherwise count twice); ``inertia_floor`` as there, per segment."""
    from yade import O, utils
    tpl, r = straw_template()
    dx = float(tpl[1, 0] - tpl[0, 0])
    ranges = segment_members(len(tpl), segments)
    # union volumes of chains of spheres (overlap lenses between neighbours only: dx > r)
    mass_scale = (chain_volume(len(tpl), r, dx)
                  / sum(chain_volume(b - a, r, dx) for a, b in ranges))
    groups, joints = [], []
    for centre, yaw in poses:
        c, s = math.cos(yaw), math.sin(yaw)
        seg_ids, last_member = [], None
        for a, b in ranges:
            sph = [utils.sphere((centre[0] + c * q[0], centre[1] + s * q[0], centre[2]), r,
                                material=material, color=color) for q in tpl[a:b]]
            cid, mids = O.bodies.appendClumped(sph, discretization=10)
            # the two spheres of a hinge overlap, and the segments on both sides count that
            # lens: scale them to the rigid straw's mass (the union counts each overlap once)
            st = O.bodies[cid].state
            st.mass *= mass_scale
            st.inertia = st.inertia * mass_scale
            _floor_inertia(st, inertia_floor)
            if last_member is not None:
                joints.append((last_member, mids[0]))
            last_member = mids[-1]
            seg_ids.append(cid)
        groups.append(seg_ids)
    return groups, joints


def straw_joint_stiffness(compliance, young, radius=STRAW_R):
    """(kn [N/m], ks [N/m], kr [N m/rad]) of a straw hinge of bending ``compliance`` [rad/(N m)].

    kr = 1 / compliance (the hinge's bending moment per radian of relative rotation); kn = ks =
    young x radius, the linear contact stiffness YADE gives two such spheres (only keeps the
    segments together: its deflection under a blade's load is ~1e-5 m)."""
    if compliance <= 0:
        raise ValueError("a straw hinge needs a compliance > 0 (0 = rigid straw: no hinges)")
    k = young * radius
    return k, k, 1.0 / compliance


def hinge_time_step(groups, compliance, young, safety=0.5, radius=STRAW_R):
    """Largest time step [s] that integrates the straw hinges of ``compliance`` stably.

    A hinge of bending stiffness kr between two free segments of transverse inertia I
    oscillates at sqrt(2 kr / I), its normal spring kn at sqrt(2 kn / m) (m the segment mass);
    leapfrog is stable to omega dt < 2, and we keep omega dt <= ``safety`` (a straw has soil
    contacts too). For the 19 mm segments (I ~ 3e-9 kg m2) and compliance 1 rad/(N m) that is
    1.9e-5 s; the normal springs (young x radius) allow ~4e-5 s."""
    from yade import O
    if compliance <= 0 or not groups:
        return math.inf
    kn, _, kr = straw_joint_stiffness(compliance, young, radius)
    states = [O.bodies[i].state for g in groups for i in g]
    inertia = min(sorted(st.inertia)[-1] for st in states)
    mass = min(st.mass for st in states)
    omega = max(math.sqrt(2.0 * kr / inertia), math.sqrt(2.0 * kn / mass))
    return safety / omega


def bond_straw_joints(joints, compliance, young, radius=STRAW_R):
    """Make every hinge of ``joints`` an elastic, unbreakable bond; returns the interactions.

    Each hinge is a ``CohFrictPhys`` interaction between the two overlapping member spheres
    (handled by ``Law2_ScGeom6D_CohFrictPhys_CohesionMoment``, which the bonded soil installs),
    with kr = 1 / compliance [N m/rad] against bending, no twist stiffness (the spin of a straw
    about its own axis carries nothing we measure and is the least inert motion), no strength
    limit, and its rest overlap as the zero of the normal force (``unp``). Call after
    ``O.engines`` is set (``utils.createInteraction`` uses its dispatchers) and before the first
    step (else the overlap has already been met by a Hertz contact)."""
    kn, ks, kr = straw_joint_stiffness(compliance, young, radius)
    return _cohesive_pairs(joints, young, lambda a, b: dict(
        kn=kn, ks=ks, kr=kr, ktw=0.0, momentRotationLaw=True, normalAdhesion=1e30,
        shearAdhesion=1e30, maxRollPl=-1.0, maxTwistPl=-1.0, fragile=False))


def _cohesive_pairs(pairs, young, props):
    """Bond each member pair (a, b) of ``pairs`` by a ``CohFrictPhys`` made by YADE's own Ip2,
    then set ``props(a, b)`` (a dict of its attributes) on it, with the pair's present distance
    as the rest position (``unp``: no force at creation); returns the interactions."""
    from yade import O, utils
    from yade.wrapper import CohFrictMat
    _bond_soil_as_new_contacts()
    # the CohFrictPhys must be made by YADE's own Ip2 (so C++ owns it): one made in Python is
    # freed by C++ without the GIL when its interaction goes, which aborts the process
    # (measured: "PyThreadState_Get ... GIL is released" in a tillage run). The two spheres
    # borrow a CohFrictMat for the creation only; the Ip2 is not run again on a live contact.
    tmp = O.materials[O.materials.append(CohFrictMat(young=young, poisson=0.3, density=1.0,
                                                     isCohesive=False, momentRotationLaw=True,
                                                     label="bond_tmp"))]
    out = []
    for a, b in pairs:
        mats = (O.bodies[a].material, O.bodies[b].material)
        O.bodies[a].material = O.bodies[b].material = tmp
        if O.interactions.has(a, b):
            O.interactions.erase(a, b)
        i = utils.createInteraction(a, b)
        O.bodies[a].material, O.bodies[b].material = mats
        ph = i.phys
        values = dict(cohesionBroken=False, initCohesion=False, tangensOfFrictionAngle=0.0,
                      unp=i.geom.penetrationDepth)
        values.update(props(a, b))
        for name, value in values.items():
            setattr(ph, name, value)
        out.append(i)
    return out


def _bond_soil_as_new_contacts():
    """Keep a pending ``setCohesionNow`` of the bonded soil off the straw hinges.

    With ``setCohesionNow`` the cohesive Ip2 re-initialises every live CohFrictPhys at its first
    step from the two bodies' materials, cast to CohFrictMat. A hinge's spheres are straw
    (FrictMat), so that read went past the material: it set normalAdhesion ~ 0 and fragile, and
    every hinge broke at the second step (measured: 412 of 412 in a tillage run; 2 of 2 in a
    two-sphere check). The soil is bonded the same way by ``setCohesionOnNewContacts`` on the
    first step instead (every soil contact is new then, and a live hinge is not re-initialised
    by it), and a one-shot PyRunner switches that off after the step."""
    from yade import O
    from yade.wrapper import InteractionLoop, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, PyRunner
    pending = [f for e in O.engines if isinstance(e, InteractionLoop)
               for f in e.physDispatcher.functors
               if isinstance(f, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys) and f.setCohesionNow]
    if not pending or O.iter > 0:
        return
    import builtins
    builtins._paddydem_bond_ip2s = pending
    for f in pending:
        f.setCohesionNow, f.setCohesionOnNewContacts = False, True
    O.engines = O.engines + [PyRunner(iterPeriod=1, label="soilBondOnce", command=(
        "for _f in _paddydem_bond_ip2s: _f.setCohesionOnNewContacts = False\n"
        "soilBondOnce.dead = True"))]


def stubble_positions(x_range, y_range, areal=False):
    """Hill positions (x, y) on rows 0.30 m apart (rows along x) inside the ranges [m].

    A bin narrower than the row spacing (a slice) gets one row along its centre. With the
    row's own hill spacing (0.278 m) that row puts 12 / 0.30 x 1 / width stubbles per m2 on
    the slice: 24 per m2 in a 0.15 m slice, twice the seed's 12 (between mirror side walls the
    slice stands for rows 0.15 m apart); a width that is no multiple of 0.30 m gets the wrong
    density too (0.45 m: one row, 8 per m2). ``areal`` True spaces the hills n_rows / (12 x
    width) apart instead, so any bin holds the seed's stubble per m2 (to the whole count:
    the rows then stand for the rows a full-width field has, at the seed's density).

    >>> len(stubble_positions((0.05, 1.45), (0.0, 0.15)))          # 0.278 m apart: 24 per m2
    5
    >>> p = stubble_positions((0.05, 1.45), (0.0, 0.15), areal=True)
    >>> [round(x, 3) for x, _ in p], round(len(p) / (1.4 * 0.15), 1)   # 0.556 m apart
    ([0.328, 0.883, 1.439], 14.3)
    >>> len(stubble_positions((0.0, 3.0), (0.0, 0.9), areal=True))   # full rows: unchanged
    33
    """
    out = []
    width = y_range[1] - y_range[0]
    y0 = y_range[0] + 0.5 * (width % ROW_SPACING)
    if width < ROW_SPACING:
        ys = [0.5 * (y_range[0] + y_range[1])]
    else:
        ys = list(np.arange(y0 + 0.5 * ROW_SPACING, y_range[1], ROW_SPACING))
    hill = len(ys) / (STUBBLE_PER_M2 * width) if areal else HILL_SPACING
    for y in ys:
        for x in np.arange(x_range[0] + 0.5 * hill, x_range[1], hill):
            out.append((float(x), float(y)))
    return out


def stubble_spheres(xy, surface_z):
    """Member spheres [(x, y, z, r)] of a stubble at hill xy with the surface at surface_z."""
    pts, rad = stubble_template()
    return [(xy[0] + p[0], xy[1] + p[1], surface_z + p[2], r) for p, r in zip(pts, rad)]


def add_stubble(spheres, material, color=(0.2, 0.7, 0.2), mass_scale=1.0):
    """Append one stubble clump and rescale its mass/inertia to the seed root's mass times
    ``mass_scale`` [-] (mass scaling, the tillage scene's ``stubble_density_scale``); id."""
    from yade import O, utils
    sph = [utils.sphere((x, y, z), r, material=material, color=color) for x, y, z, r in spheres]
    cid, _ = O.bodies.appendClumped(sph, discretization=10)
    b = O.bodies[cid]
    f = ROOT_MASS * mass_scale / b.state.mass
    b.state.mass = ROOT_MASS * mass_scale
    b.state.inertia = b.state.inertia * f
    return cid


# ---- cuttable stubble (mechanism ``stubble_break_force`` of the tillage scene) ----------------
# 0 = the rigid clump of add_stubble. Seed 001 keeps the root whole (§4 leaves breakage out);
# in the field the blades cut stems and tear roots. A rigid stubble wedges between the blades of
# two flanges (docs/tillage.md "Torque rattle"); with this split it is the stem piece, a rigid
# 100 mm column, that still wedges there (traced: data/tillage/cut_stubble_2026-12-18/).
STUBBLE_AXIS_R = 0.003       # members nearer the stem axis than this belong to the stem piece [m]
STUBBLE_BOND_REACH = 1.25    # members of two pieces closer than this x (r1 + r2) are bonded [-]
STUBBLE_QUADRANTS = 4        # the root ball's pieces by azimuth, the last pieces of a stubble


def stubble_pieces(centres, axis_radius=STUBBLE_AXIS_R, stem_piece_length=0.0):
    """Piece of each member of a stubble (centres relative to its stem axis [m], member 0 the
    stem's base): the stem and the root's axis (members within ``axis_radius`` of it) are piece 0,
    or, with ``stem_piece_length`` [m] > 0, pieces of that length along the axis (piece 0 the
    one around member 0, the crown, whose trajectory is followed); then the root ball's four
    quadrants by azimuth. A quadrant is at most 45 mm across, half the root ball: narrower than
    the 75 mm between two flanges' blades, which the whole root wedges between. (Measured in a
    study run: with the stem whole the pieces still jam, the 100 mm stem piece as the wedge.
    data/tillage/cut_stubble_2026-12-18/)

    >>> pts, _ = stubble_template()
    >>> [int(n) for n in np.bincount(stubble_pieces(pts))]
    [21, 25, 19, 24, 20]
    >>> [int(n) for n in np.bincount(stubble_pieces(pts, stem_piece_length=0.025))]
    [4, 4, 4, 3, 3, 3, 25, 19, 24, 20]
    """
    p = np.asarray(centres, float)
    axial = np.hypot(p[:, 0], p[:, 1]) < axis_radius
    axial_piece = np.zeros(len(p), int)
    n_axial = 1
    if stem_piece_length > 0:
        # the stem (above the crown's level) from the crown up, then the root's axis from the
        # crown down, each cut into its length / stem_piece_length pieces of equal member count
        n_axial = 0
        above = p[:, 2] >= p[0, 2] - 1e-9
        for column, sign in ((axial & above, 1.0), (axial & ~above, -1.0)):
            idx = np.flatnonzero(column)
            if not len(idx):
                continue
            idx = idx[np.argsort(sign * p[idx, 2])]
            extent = np.ptp(p[idx, 2])
            n = max(1, int(round(extent / stem_piece_length)))
            for chunk in np.array_split(idx, min(n, len(idx))):
                axial_piece[chunk] = n_axial
                n_axial += 1
    quadrant = n_axial + np.minimum((np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * math.pi)
                                     // (2 * math.pi / STUBBLE_QUADRANTS)).astype(int),
                                    STUBBLE_QUADRANTS - 1)
    return np.where(axial, axial_piece, quadrant)


def stubble_bond_pairs(centres, radii, pieces, reach=STUBBLE_BOND_REACH):
    """[(i, j)] member pairs (i < j) of different pieces whose centres are closer than
    ``reach`` x (r_i + r_j): every overlapping pair (else its Hertz contact would push the
    pieces apart at the first step) and the near neighbours across a gap."""
    p, r = np.asarray(centres, float), np.asarray(radii, float)
    d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    near = (d < reach * (r[:, None] + r[None, :])) & (pieces[:, None] != pieces[None, :])
    return [(int(i), int(j)) for i, j in zip(*np.nonzero(np.triu(near, 1)))]


def add_cuttable_stubble(spheres, material, color=(0.2, 0.7, 0.2), stem_piece_length=0.0,
                         mass_scale=1.0):
    """Append one stubble as the pieces of :func:`stubble_pieces` (``stem_piece_length`` [m]
    there), each a rigid clump (a one-member piece a plain sphere), their masses and inertias
    scaled together to the seed root's mass times ``mass_scale`` (as :func:`add_stubble` does);
    returns (piece body ids, the crown's first; bonds [(member id, member id, piece, piece)]),
    the bonds for :func:`bond_stubble_pieces`."""
    from yade import O, utils
    sph = np.asarray(spheres, float)
    rel = sph[:, :3] - np.array([sph[0, 0], sph[0, 1], 0.0])     # member 0 is on the stem axis
    piece = stubble_pieces(rel, stem_piece_length=stem_piece_length)
    cids, member = [], {}
    for k in range(int(piece.max()) + 1):
        idx = np.flatnonzero(piece == k)
        spheres_k = [utils.sphere(tuple(sph[i, :3]), float(sph[i, 3]), material=material,
                                  color=color) for i in idx]
        if len(idx) == 1:               # YADE will not clump a single sphere
            cid = O.bodies.append(spheres_k[0])
            mids = [cid]
        else:
            cid, mids = O.bodies.appendClumped(spheres_k, discretization=10)
        cids.append(cid)
        member.update(zip(idx.tolist(), mids))
    f = ROOT_MASS * mass_scale / sum(O.bodies[c].state.mass for c in cids)
    for c in cids:
        st = O.bodies[c].state
        st.mass *= f
        st.inertia = st.inertia * f
    pairs = stubble_bond_pairs(sph[:, :3], sph[:, 3], piece)
    # two pieces of the stem or the root's axis meet end to end in one joint: their nearest
    # pair only (bonds in a line share a load unevenly: the nearest pair took half of a side
    # blow, and its bond broke at 0.5x break_force); bond_stubble_pieces gives it a bending
    # spring
    n_axial = int(piece.max()) + 1 - STUBBLE_QUADRANTS
    joint = {}
    for i, j in pairs:
        if max(piece[i], piece[j]) < n_axial:
            key = (min(piece[i], piece[j]), max(piece[i], piece[j]))
            d = np.linalg.norm(sph[i, :3] - sph[j, :3])
            if key not in joint or d < joint[key][0]:
                joint[key] = (d, (i, j))
    keep = {ij for _, ij in joint.values()}
    bonds = [(member[i], member[j], int(piece[i]), int(piece[j])) for i, j in pairs
             if (i, j) in keep or max(piece[i], piece[j]) >= n_axial]
    return cids, bonds


def stubble_bond_stiffness(n_bonds, mass, dt, safety=0.5):
    """Normal and shear stiffness [N/m] of a bond of a stubble piece of ``mass`` [kg] held by
    ``n_bonds`` bonds: the piece's bond oscillation sqrt(2 n k / m) (two free pieces: the
    reduced mass is at least half the lighter one) kept at ``safety`` / ``dt``, the margin of
    the straw hinges. A bond between two pieces takes the smaller of their two values, so that
    no piece's bonds together exceed its own. The bonds hold the pieces together until they
    break; their stiffness (~2e3 N/m per bond at dt 3.65e-5 s) only sets how far a piece gives
    (a root quadrant, 32 bonds: 0.33 mm under 10 N, measured in the pull test).

    >>> round(stubble_bond_stiffness(20, 5e-4, 3.65e-5))
    2346
    """
    return safety ** 2 * mass / (2.0 * n_bonds * dt ** 2)


def bond_stubble_pieces(pieces, bonds, break_force, young, dt):
    """Bond the pieces of each stubble; returns the interactions.

    ``pieces``: per stubble, its piece clump ids; ``bonds``: per stubble, the list that
    :func:`add_cuttable_stubble` returned. Two pieces part at ``break_force`` [N]: the bonds
    between them share it (each a ``CohFrictPhys`` of tensile and shear strength break_force /
    their number, fragile). A bond broken in tension is deleted at once (the spheres then meet
    in a Hertz contact if they touch again); one broken in shear stays a frictionless contact
    of the bond's stiffness in compression, deleted once the pair is stretched past its rest
    distance. Stiffness: :func:`stubble_bond_stiffness`, the smaller of its two pieces' values;
    between two pieces of the stem (``stem_piece_length``) also a bending spring by the same
    rule on their transverse inertia (elastic: the joint breaks by its shear or tension)."""
    from yade import O
    if break_force <= 0:
        raise ValueError("a cuttable stubble needs break_force > 0 (0 = the rigid clump)")
    out = []
    for cids, bl in zip(pieces, bonds):
        if not bl:
            continue
        per_interface, per_piece = {}, {}
        for _, _, pa, pb in bl:
            key = (min(pa, pb), max(pa, pb))
            per_interface[key] = per_interface.get(key, 0) + 1
            per_piece[pa] = per_piece.get(pa, 0) + 1
            per_piece[pb] = per_piece.get(pb, 0) + 1
        k_piece = {q: stubble_bond_stiffness(n, O.bodies[cids[q]].state.mass, dt)
                   for q, n in per_piece.items()}
        # bending stiffness [N m/rad] by the same rule on the piece's transverse inertia
        kr_piece = {q: stubble_bond_stiffness(n, sorted(O.bodies[cids[q]].state.inertia)[1], dt)
                    for q, n in per_piece.items()}
        n_axial = len(cids) - STUBBLE_QUADRANTS
        props = {}
        for a, b, pa, pb in bl:
            f = break_force / per_interface[(min(pa, pb), max(pa, pb))]
            k = min(k_piece[pa], k_piece[pb])
            # two pieces of the stem (or the root's axis) meet end to end in one bond: without
            # a bending spring it is a hinge about which a struck piece swings freely
            # (measured with the bonds of a joint in a line: it flew off at half its break
            # force)
            kr = min(kr_piece[pa], kr_piece[pb]) if max(pa, pb) < n_axial else 0.0
            props[(a, b)] = dict(kn=k, ks=k, kr=kr, ktw=0.0, momentRotationLaw=kr > 0,
                                 maxRollPl=-1.0, normalAdhesion=f, shearAdhesion=f,
                                 fragile=True)
        out += _cohesive_pairs([(a, b) for a, b, _, _ in bl], young, lambda a, b: props[(a, b)])
    return out
