"""'tillage' scene: biaxial (or single-shaft) deep rotary tillage of a two-layer bonded soil bin
with straw and root stubble (seed 001, Zhang et al. 2025). Parameters: :mod:`paddydem.specs.tillage`;
frames and signs: :mod:`paddydem.bladegeom`; indicators: :mod:`paddydem.tillage_metrics`;
documentation: docs/tillage.md.

Sequence: packing (cached) -> bodies (soil with stubble holes, walls, straw, stubble, tiller) ->
settle ``settle_time`` with the tiller at rest out of the soil -> "before" state -> tillage
(``duration``) with probes -> tiller stopped, settle -> "after" state -> indicators and files.

Files in the run folder: torque.csv (t, soil torque on each shaft about +y), stubble_traj.csv,
surface_before/after.csv (height grids), depths.csv, summary.csv, before.png, after.png,
vtk/ (on request). Among the results: ``packing_generated`` (0/1: this run generated its packing)
and ``packing_wait_s`` [s] (waited for another job generating the same one).
"""
import math
import time

import numpy as np

from paddydem import tillage_metrics as tm
from paddydem.specs.tillage import PROFILES, with_presets


def effective_params(params, param_source):
    """Apply the profile's presets to parameters the table left at their default."""
    return with_presets(params, {k for k, src in param_source.items() if src != "default"})


# the scene's materials, in the order materials.create makes them (soil first: the contact laws'
# global values are the first material's with itself)
MATERIALS = ("soil_plough", "soil_pan", "straw", "stubble", "steel", "side_wall", "bin_wall")
#: the walls and facets among them (a wall's pair radius is the particle's; no torque kind)
WALLS = ("steel", "side_wall", "bin_wall")


def material_set(p):
    """The scene's :class:`materials.MaterialSet`: the data files' values with the mechanism
    ``straw_soil_friction_extra`` [-] added to both soils' straw friction, the slice's
    ``side_wall`` (steel's stiffness, ``side_wall_friction``, no rolling resistance or adhesion:
    frictionless is a symmetry plane standing for the soil of a full-width shaft's neighbouring
    flanges) and ``bin_wall``, the bin's floor and end walls: steel in every value, but left out
    of ``blade_adhesion`` (the soil bin's box is no tiller part)."""
    from paddydem.sim import materials, soilbin
    mset = materials.load()
    if p["straw_soil_friction_extra"]:
        mset = mset.with_pairs({(s, "straw", "static_friction"):
                                mset.pair(s, "straw", "static_friction") + p["straw_soil_friction_extra"]
                                for s in soilbin.SOIL}, "straw_soil_friction_extra")
    mset = mset.with_copy("side_wall", "steel", "side_wall_friction",
                          static_friction=p["side_wall_friction"], rolling_friction=0.0,
                          surface_energy=0.0)
    return mset.with_copy("bin_wall", "steel", "bin floor and end walls")


def contact_engines(p, mset, mat, bonded):
    """(InteractionLoop, [PyRunner...]) of the scene: bonded soil (``bonded``, from
    ``soilbin.bond_strengths``), Hertz-Mindlin for every other pair with rolling resistance
    (``rolling``) and the mechanism ``blade_adhesion`` [J/m2] between soil (both layers) and the
    steel (blades, hood, board); straw and stubble keep their data value against steel (0), the
    side walls and the bin's floor and end walls (``bin_wall``) have none."""
    from paddydem.sim import materials, soilbin
    return materials.contact_engines(mset, mat, rolling=bool(p["rolling"]), adhesion=False,
                                     bonded=tuple(bonded), fixer_period=p["fixer_period"],
                                     wall_surface_energy=p["blade_adhesion"],
                                     wall_names=WALLS,
                                     adhesive_walls=("steel",),
                                     adhesive_particles=soilbin.SOIL)


def layout(p, R):
    """Shaft start centres, depths, the run's end time and each shaft's torque window.

    Returns (H, shafts, t_end, windows): ``shafts`` = [(name, x0, z0, depth)], ``windows`` =
    [(t0, t1)] per shaft [s after the tiller starts]. Every shaft works from x0 < 0 (blades clear
    of the soil) until its blades are 3 cm before the bin end; a front shaft that gets there
    before the last one is lifted out (:meth:`blades.Tiller.update`), so the rear shaft tills the
    whole bin the front shaft prepared and a bin only needs ~Lc + 2 R + the measured zone. A
    shaft's steady window runs from its centre at x = ``window_start_x`` (0.10 m: all its blades
    in the bin; 0.4 m past the soil piled at a closed entry) until its
    blades are ``window_end_margin`` from the end wall; ``window_start`` / ``window_end`` > 0
    override both ends for every shaft."""
    H = p["plough_thickness"] + (p["pan_thickness"] if p["pan_thickness"] > 0 else 0.0)
    ln = p["rear_offset_z"] if p["n_shafts"] == 2 else 0.0
    if p["front_depth"] > 0:
        # the front shaft at a fixed depth, Ln lowering the rear one below it
        depth_front = p["front_depth"]
        depth_rear = depth_front - ln
    else:
        # the rear (deepest) shaft at `depth`, Ln raising the front one above it
        depth_rear = p["depth"]
        depth_front = depth_rear + ln
    if depth_front <= 0:
        raise ValueError(f"front shaft depth {depth_front} m <= 0 (depth {depth_rear} + Ln {ln})")
    if max(depth_rear, depth_front) > H - 0.005:
        raise ValueError(f"depth {max(depth_rear, depth_front)} m leaves less than 5 mm of soil "
                         f"under the blades (H {H})")
    x_front0 = -R - 0.02
    shafts = [("front", x_front0, H - depth_front + R, depth_front)]
    if p["n_shafts"] == 2:
        shafts.append(("rear", x_front0 - p["rear_offset_x"], H - depth_rear + R, depth_rear))
    x_end = p["length"] - R - 0.03                 # shaft centre when its blades near the end wall
    v = p["forward_speed"]
    t_end = p["duration"] if p["duration"] > 0 else (x_end - shafts[-1][1]) / v
    windows = []
    for name, x0, _, _ in shafts:
        t_w0 = p["window_start"] if p["window_start"] > 0 else (p["window_start_x"] - x0) / v
        # the window closes window_end_margin before the end wall: soil the front blades throw
        # forward piles against that wall and raised the front torque 2-3x in the last 0.1 m
        x_w1 = p["length"] - R - p["window_end_margin"]
        t_w1 = p["window_end"] if p["window_end"] > 0 else min(t_end, (x_w1 - x0) / v)
        if t_w1 <= t_w0:
            raise ValueError(f"torque window of the {name} shaft [{t_w0:.3f}, {t_w1:.3f}] s is empty: "
                             f"the bin is too short for it to reach x = {p['window_start_x']} m (length {p['length']} m)")
        windows.append((t_w0, t_w1))
    return H, shafts, t_end, windows


def approach_length(shafts, R, board=0.5):
    """How far [m] the bin's side walls run before the entry: past the last shaft's start and
    its hood (cover 2 cm behind the circle, board reaching ~0.2 m further back), plus margin."""
    return -min(x0 for _, x0, _, _ in shafts) + R + board


def lift_times(p, shafts, R, t_end):
    """Time [s after start] at which each shaft leaves the soil (None = stays to the end)."""
    x_end = p["length"] - R - 0.03
    out = []
    for k, (_, x0, _, _) in enumerate(shafts):
        t_lift = (x_end - x0) / p["forward_speed"]
        out.append(t_lift if (k < len(shafts) - 1 and t_lift < t_end) else None)
    return out


def soften_clump_rolling(extra, mat, dt, clump_groups, loop=None, safety=0.01):
    """Adapter over materials.PairFixer: cap the rolling stiffness of straw/stubble pairs.

    materials.py sets k_r = alpha_kr E* R^3 per pair; a straw (r 2.5 mm) has a polar inertia of
    only ~8e-10 kg m2, so k_r ~ 0.4 N m/rad gives a rotational period below the time step and the
    run blows up (measured: straw under the blades blew up with rolling on, ran with it off).
    We cap k_r at ``safety * I_min / dt^2`` (I_min = the smallest principal inertia of the
    clumps; safety 0.01 because a straw has up to ~20 contacts at once) for every pair with straw
    or stubble, and the Ip2's global ``krot`` that new contacts carry until the next PairFixer
    pass; the plastic rolling limit mu_r |Fn| R of Tables 3-4 is kept (reached after a larger
    rotation)."""
    from yade import O
    import builtins
    fixer = getattr(builtins, "_paddydem_pair_fixer", None)
    if not extra or fixer is None:
        return None
    inert = [min(O.bodies[i].state.inertia) for g in clump_groups for i in g]
    if not inert:
        return None
    cap = safety * min(inert) / dt ** 2
    ids = {mat["straw"], mat["stubble"]}
    for key, t in fixer.table.items():
        if ids & set(key):
            t["kr"] = min(t["kr"], cap)
    if loop is not None:
        for f in loop.physDispatcher.functors:
            if hasattr(f, "krot") and f.krot > cap:
                f.krot = cap
    return cap


def run(params, run_rec):
    """One tillage run; an unstable attempt is redone with half the time step, up to
    ``unstable_retries`` times (every failed attempt is listed in the results)."""
    from paddydem.records import UnstableSimulation
    p = effective_params(params, getattr(run_rec, "param_source", {}))
    attempts, dt_scale = [], 1.0
    while True:
        try:
            res = _run_once(params, run_rec, dt_scale, p["unstable_retries"] - len(attempts))
            break
        except UnstableSimulation as exc:
            attempts.append({"dt_scale": dt_scale, "reason": str(exc)})
            # a run that rolled back within its attempt has spent its retries there
            n_back = getattr(exc, "rollbacks", 0)
            if len(attempts) + n_back > p["unstable_retries"]:
                raise UnstableSimulation(f"{exc} (after {len(attempts)} attempts"
                                         f"{f' and {n_back} rollbacks' if n_back else ''}, the "
                                         f"last at {dt_scale:g} x the time step)") from exc
            print(f"[tillage] unstable at {dt_scale:g} x the time step ({exc}); redoing the run "
                  f"at {0.5 * dt_scale:g} x")
            dt_scale *= 0.5
    res["unstable_attempts"] = attempts
    # the step the run ended with, relative to its first attempt's (rollbacks halve it too)
    res["dt_retry_scale"] = dt_scale * 0.5 ** len(res.get("unstable_rollbacks", []))
    return res


def _run_once(params, run_rec, dt_scale=1.0, rollbacks_allowed=0):
    """One attempt at ``dt_scale`` x the time step. With ``unstable_rollback`` on, a blow-up
    during tillage goes back to a checkpoint and on at half the step, at most
    ``rollbacks_allowed`` times (then it raises, with ``exc.rollbacks`` the number used)."""
    from yade import O, utils
    from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb,
                              Bo1_Facet_Aabb, Bo1_Wall_Aabb, PyRunner, VTKRecorder)
    from paddydem.sim import materials, soilbin, clumps, blades, probes, checkpoint
    from paddydem.records import UnstableSimulation
    import builtins

    p = effective_params(params, getattr(run_rec, "param_source", {}))
    t_wall0 = time.time()
    echo = print
    right, left, dims, lay = blades.load_blade_meshes()
    R = dims.rotary_radius
    H, shaft_specs, t_end, windows = layout(p, R)
    L, W = p["length"], p["width"]

    # ---- materials -----------------------------------------------------------------------
    mset = material_set(p)
    pk = soilbin.get_packing(L, W, H, p["seed"], mset, tile=p["packing_tile"], echo=echo)
    O.reset()
    bonded = soilbin.bond_strengths(p)
    mat = materials.create(O, mset, MATERIALS, bonded=bonded)
    if p["straw_young_scale"] != 1.0:
        O.materials[mat["straw"]].young *= p["straw_young_scale"]
    if p["straw_density_scale"] != 1.0:
        # before any straw exists: the clumps take their mass and inertia from it
        O.materials[mat["straw"]].density *= p["straw_density_scale"]

    # ---- stubble holes, soil, walls ------------------------------------------------------
    rng = np.random.default_rng(p["seed"] + 7)
    stub_sph = []
    if p["stubble"]:
        for xy in clumps.stubble_positions((0.05, L - 0.05), (0.0, W), bool(p["stubble_areal"])):
            stub_sph.append(clumps.stubble_spheres(xy, H))
    approach = approach_length(shaft_specs, R)
    soil = soilbin.build(pk, mat, H, p["pan_thickness"], p["plow_pan"], mat["bin_wall"], L, W,
                         exclude=[s for st in stub_sph for s in st], side_material=mat["side_wall"],
                         approach=approach, entry_wall=bool(p["entry_wall"]))
    O.dt = dt_scale * p["dt_factor"] * utils.PWaveTimeStep()   # soil spheres only (before straw)
    anchored = []
    if p["subsoil_anchor"] > 0:
        # the subsoil: the lowest spheres do not move (their bonds hold the pan above in place)
        for i in soil["ids"]:
            b = O.bodies[i]
            if b.state.pos[2] < p["subsoil_anchor"]:
                b.state.blockedDOFs = "xyzXYZ"
                b.state.vel = b.state.angVel = (0, 0, 0)
                anchored.append(i)

    # ---- straw on the surface ------------------------------------------------------------
    ce = p["grid_cell"]
    xe, ye = np.arange(0.0, L + 1e-9, ce), np.linspace(0.0, W, max(2, int(round(W / ce))) + 1)
    _, sp0, sr0 = probes.soil_state(soil["ids"])
    grid0 = tm.surface_grid(sp0, sr0, xe, ye)
    obstacles = np.column_stack([sp0, sr0])
    if stub_sph:
        obstacles = np.vstack([obstacles, np.array([s for st in stub_sph for s in st])])
    # straw far from the measured zone changes nothing we measure: it is laid on
    # [straw_start, straw_start + straw_length) only
    straw_x0 = min(L, p["straw_start"])
    straw_x1 = min(L, straw_x0 + p["straw_length"]) if p["straw_length"] > 0 else L
    if straw_x1 <= straw_x0:
        raise ValueError(f"straw_start {straw_x0} m leaves no straw zone in a {L} m bin")
    n_straw = clumps.straw_count((straw_x1 - straw_x0) * W, p["straw_load_fraction"])
    poses = clumps.place_straw(n_straw, (straw_x0, straw_x1), (0.0, W), obstacles,
                               np.random.default_rng(p["seed"]))
    bending = p["straw_bending"]
    # flexible straw: rigid segments joined by elastic hinges; rigid straw: one clump, no hinges
    straw_groups, straw_joints = clumps.add_segmented_straw(
        poses, mat["straw"], segments=clumps.STRAW_SEGMENTS if bending > 0 else 1,
        inertia_floor=p["straw_inertia_floor"])
    # every straw body (segments of a flexible straw): escape counts, rolling-stiffness cap
    straw_ids = [cid for g in straw_groups for cid in g]
    # stub_ids: one body per stubble, the one its trajectory follows (a cuttable stubble's crown
    # piece); stub_bodies: every stubble body (checks, escapes, the jam guard)
    stub_pieces, stub_bonds = [], []
    if p["stubble_stem_piece_length"] > 0 and p["stubble_break_force"] <= 0:
        raise ValueError("stubble_stem_piece_length > 0 needs stubble_break_force > 0 (the "
                         "stem's pieces part at that force)")
    if p["stubble_break_force"] > 0:
        for st in stub_sph:
            cids, bl = clumps.add_cuttable_stubble(
                st, mat["stubble"], stem_piece_length=p["stubble_stem_piece_length"],
                mass_scale=p["stubble_density_scale"])
            stub_pieces.append(cids)
            stub_bonds.append(bl)
        stub_ids = [c[0] for c in stub_pieces]
        stub_bodies = [c for cs in stub_pieces for c in cs]
    else:
        stub_ids = [clumps.add_stubble(st, mat["stubble"], mass_scale=p["stubble_density_scale"])
                    for st in stub_sph]
        stub_bodies = list(stub_ids)
    if straw_ids or stub_ids:
        O.dt *= p["clump_dt_scale"]
    if straw_joints:
        dt_hinge = dt_scale * clumps.hinge_time_step(straw_groups, bending,
                                                        O.materials[mat["straw"]].young)
        if O.dt > dt_hinge:
            echo(f"[tillage] straw hinges (compliance {bending:g} rad/(N m)) need dt <= "
                 f"{dt_hinge:.3g} s: time step {O.dt:.3g} -> {dt_hinge:.3g} s")
            O.dt = dt_hinge

    # ---- tiller ----------------------------------------------------------------------------
    omega, v = p["rotation_speed"], p["forward_speed"]
    til = blades.Tiller()
    for k, (name, x0, z0, d) in enumerate(shaft_specs):
        til.shafts.append(blades.build_shaft(name, (x0, 0.5 * W, z0), omega, v, 0.0, W, mat["steel"],
                                             phase_offset=0.5 * k * lay.phase_step))
    for s_, t_lift in zip(til.shafts, lift_times(p, shaft_specs, R, t_end)):
        s_.t_lift = t_lift
    if p["frame"]:
        x_rear = shaft_specs[-1][1] - R - 0.02
        z_cover = max(s[2] for s in shaft_specs) + R + 0.03
        til.frame_ids, til.frame_engine = blades.build_frame(shaft_specs[0][1] + R + 0.02, x_rear, 0.0, W,
                                                             H, z_cover, v, mat["steel"], p["board_gap"],
                                                             z_panel=H + soilbin.WALL_HEADROOM,
                                                             panel_material=mat["side_wall"])

    # ---- engines ---------------------------------------------------------------------------
    loop, extra = contact_engines(p, mset, mat, bonded)
    kr_cap = soften_clump_rolling(extra, mat, O.dt, [straw_ids, stub_bodies], loop)
    builtins._paddydem_tiller = til
    n_steps = int(math.ceil(t_end / O.dt))
    prb = probes.Probes(til, stub_ids, p["traj_period"], n_steps, 0.0, echo=echo)
    builtins._paddydem_probes = prb
    O.engines = ([ForceResetter(),
                  PyRunner(command="_paddydem_tiller.update(O.time)", iterPeriod=1, label="axes"),
                  InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()], verletDist=0.002),
                  loop] + til.engines() +
                 [materials.integrator(p["newton_damping"]),
                  PyRunner(command="_paddydem_probes()", iterPeriod=p["probe_period"], dead=True,
                           label="probes")] + extra)
    # the PyRunners switched on for tillage, by label (re-read after a rollback's load)
    runners = {"probes": O.engines[-1 - len(extra)]}
    jam = None
    if (p["stubble_jam_overlap"] > 0 or p["stubble_wedge_time"] > 0) and stub_ids:
        # the lists are shared: a jammed stubble body leaves stub_bodies, and stub_ids (the
        # trajectory probe's list) if it is one
        prb.stubble_ids = stub_ids
        # reach: the blade circle plus the stubble's own size (0.10 m stem, 0.08 m root)
        jam = probes.StubbleJam(til, stub_bodies, p["stubble_jam_overlap"], reach=R + 0.15,
                                echo=echo, tracked=stub_ids, wedge_time=p["stubble_wedge_time"])
        builtins._paddydem_jam = jam
        O.engines = O.engines + [PyRunner(command="_paddydem_jam()", iterPeriod=p["probe_period"],
                                          dead=True, label="stubble_jam")]
        runners["stubble_jam"] = O.engines[-1]
    trace = None
    if p["contact_trace"] > 0:
        trace = probes.ContactTrace(til, p["contact_trace"], {v_: k_ for k_, v_ in mat.items()})
        builtins._paddydem_trace = trace
        O.engines = O.engines + [PyRunner(command="_paddydem_trace()", iterPeriod=1, dead=True,
                                          label="contact_trace")]
        runners["contact_trace"] = O.engines[-1]
    split = None
    if p["torque_split_period"] > 0:
        split = probes.TorqueByKind(til, {v_: k_ for k_, v_ in mat.items()
                                          if k_ not in WALLS})
        builtins._paddydem_split = split
        O.engines = O.engines + [PyRunner(command="_paddydem_split()",
                                          iterPeriod=p["torque_split_period"], dead=True,
                                          label="torque_split")]
        runners["torque_split"] = O.engines[-1]
    if p["vtk_period"] > 0:
        import os
        os.makedirs(run_rec.path("vtk"), exist_ok=True)
        O.engines = O.engines + [VTKRecorder(fileName=str(run_rec.dir / "vtk" / "tillage-"),
                                             recorders=["spheres", "facets", "velocity"],
                                             virtPeriod=p["vtk_period"])]
    if straw_joints or stub_bonds:
        if not any(f.__class__.__name__ == "Law2_ScGeom6D_CohFrictPhys_CohesionMoment"
                   for f in loop.lawDispatcher.functors):
            # unbonded soil installs no cohesive law: the hinges and stubble bonds need it
            from yade.wrapper import (Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                                      Ip2_CohFrictMat_CohFrictMat_CohFrictPhys)
            loop.lawDispatcher.functors = list(loop.lawDispatcher.functors) + [
                Law2_ScGeom6D_CohFrictPhys_CohesionMoment(always_use_moment_law=True,
                                                          useIncrementalForm=True)]
            loop.physDispatcher.functors = [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()] + list(
                loop.physDispatcher.functors)
    if straw_joints:
        clumps.bond_straw_joints(straw_joints, bending, O.materials[mat["straw"]].young)
    stub_pairs = set()
    if stub_bonds:
        clumps.bond_stubble_pieces(stub_pieces, stub_bonds, p["stubble_break_force"],
                                   O.materials[mat["stubble"]].young, O.dt)
        stub_pairs = {tuple(sorted(b[:2])) for bl in stub_bonds for b in bl}
    til.set_dead(True)
    n_settle = max(2, int(p["settle_time"] / O.dt))
    O.run(n_settle, True)
    probes.check_finite(soil["ids"])
    # soil bonds only: the straw hinges and stubble bonds are intact CohFrictPhys bonds too
    hinge_pairs = {tuple(sorted(j)) for j in straw_joints}
    bonds_b = probes.intact_bonds()
    stub_bonds0 = len(bonds_b & stub_pairs)
    bonds_b -= stub_pairs
    bonds0 = len(bonds_b - hinge_pairs)
    hinges0 = len(bonds_b & hinge_pairs)
    if hinge_pairs and hinges0 < len(hinge_pairs):
        echo(f"[tillage] warning: {len(hinge_pairs) - hinges0} of {len(hinge_pairs)} straw hinges "
             "broke while settling")
    bonded_before = {i for pair in bonds_b for i in pair}

    # ---- before ----------------------------------------------------------------------------
    _, spb, srb = probes.soil_state(soil["ids"])
    grid_b = tm.surface_grid(spb, srb, xe, ye)
    com_b, m_straw = probes.straw_state(straw_groups)
    m_straw = m_straw / p["straw_density_scale"]     # Table 3's masses, not the scaled ones
    bur_b = tm.buried(com_b, clumps.STRAW_R, grid_b, xe, ye, p["burial_margin"])
    # snapshot view: the bin and its approach (grains thrown metres away are counted, not drawn)
    view = dict(x_lim=(-approach, L + 0.3), y_lim=(-0.1, W + 0.1),
                z_lim=(0.0, H + 0.7))
    if p["snapshots"]:
        probes.snapshot(run_rec.path("before.png"), spb, srb, com_b, bur_b, "before tillage",
                        blades.facet_vertices(til.all_ids()), **view)

    # ---- tillage ---------------------------------------------------------------------------
    til.start(O.time)
    for r_ in runners.values():
        r_.dead = False
    ckpt = None
    if p["unstable_rollback"] and not p["vtk_period"] > 0:
        fixer = (getattr(builtins, "_paddydem_pair_fixer", None)
                 if any(e.label == "pairFixer" for e in extra) else None)

        def rebind():
            til.rebind()
            loaded = {e.label: e for e in O.engines if e.label}
            runners.update({k: loaded[k] for k in runners})

        ckpt = checkpoint.Checkpoints([til, prb, jam, split, trace, fixer], rebind)
    t_run0 = time.time()
    echo(f"[tillage] {len(soil['ids'])} soil spheres, {len(straw_groups)} straws, {len(stub_ids)} stubbles"
         f"{f' ({len(stub_bodies)} pieces)' if stub_pieces else ''}, "
         f"{len(til.all_ids())} facets, dt {O.dt:.3g} s, {n_steps} steps ({t_end:.3f} s)")
    chunk = max(100, n_steps // 40)        # steps between checks (2.5 % of the run)
    every = max(1, int(round(40 / p["unstable_rollback"]))) if ckpt is not None else 0
    remaining, steps_run, rollbacks, n_chunk = n_steps, 0, [], 0
    while remaining > 0:
        if ckpt is not None and n_chunk % every == 0:
            ckpt.save((remaining, O.dt))
        k = min(chunk, remaining)
        it_chunk = O.iter
        O.run(k, True)
        steps_run += k
        remaining -= k
        n_chunk += 1
        try:
            probes.check_finite(soil["ids"])
            # clumps too: a jammed stubble reached 500 m/s while every soil sphere stayed below 50
            probes.check_finite(straw_ids + stub_bodies, "straw or stubble")
        except UnstableSimulation as exc:
            if ckpt is None:
                raise
            if len(rollbacks) >= rollbacks_allowed:
                exc.rollbacks = len(rollbacks)
                raise
            t_bad, dt_new = O.time - til.t0, 0.5 * O.dt
            # a margin of one clean check interval before the stretch the blow-up was seen in
            t_back, it_back, (rem_back, dt_back) = ckpt.restore(max_iter=it_chunk - chunk)
            O.dt = dt_new
            remaining = int(round(rem_back * dt_back / dt_new))
            prb.total = (it_back - (prb.step0 if prb.step0 is not None else it_back)) + remaining
            rollbacks.append({"t_unstable_s": t_bad, "t_back_s": t_back - til.t0, "dt_s": dt_new,
                              "reason": str(exc)})
            echo(f"[tillage] t={t_bad:.3f} s: unstable ({exc}); back to t={t_back - til.t0:.3f} s "
                 f"and on at dt {dt_new:.3g} s")
            continue
        if hinge_pairs:
            n_h = probes.intact_pairs(hinge_pairs)
            if n_h < len(hinge_pairs):
                echo(f"[tillage] t={O.time:.3f} s: {n_h} of {len(hinge_pairs)} straw hinges intact")
    wall_run = time.time() - t_run0
    escaped = probes.escaped(straw_ids + stub_bodies, (-1.0, L + 1.0), (-0.5, W + 0.5), (-0.5, 2.0))
    # soil that left the bin: before x = 0 (an open entry), over the walls or through the floor
    soil_out = probes.escaped(soil["ids"], (-0.0, L + 0.05), (-0.03, W + 0.03), (-0.03, 1.5))
    n_bodies_dyn = len(soil["ids"]) + len(straw_ids) + len(stub_bodies)
    n_spheres = sum(1 for b in O.bodies if b.shape.__class__.__name__ == "Sphere")
    til.stop()
    for r_ in runners.values():
        r_.dead = True
    if trace is not None:
        trace.write(run_rec.path("contact_trace.csv"))
    # settle_time again, at the step the run ended with (a rollback halved it)
    O.run(max(2, int(p["settle_time"] / O.dt)), True)
    probes.check_finite(soil["ids"])

    # ---- after -----------------------------------------------------------------------------
    _, spa, sra = probes.soil_state(soil["ids"])
    grid_a = tm.surface_grid(spa, sra, xe, ye)
    com_a, _ = probes.straw_state(straw_groups)
    bur_a = tm.buried(com_a, clumps.STRAW_R, grid_a, xe, ye, p["burial_margin"])
    # measured zone: soil the last shaft and the board have passed, away from the bin ends
    x_last_end = shaft_specs[-1][1] + v * t_end
    zone = (p["zone_start"], min(L - 0.05, x_last_end - R - 0.05))
    if zone[1] - zone[0] <= 0.1:
        echo(f"[tillage] warning: measured zone from x = {zone[0]:.2f} to {zone[1]:.2f} m is shorter than 0.1 m: "
             "no burial, flatness or depth (longer bin or smaller zone_start)")
    res = {"n_soil": len(soil["ids"]), "n_pan": len(soil["pan_ids"]), "n_straw": len(straw_groups),
           "n_straw_hinges": len(straw_joints),
           "n_stubble": len(stub_sph), "n_stubble_pieces": sum(len(c) for c in stub_pieces),
           "stubble_bonds_initial": stub_bonds0,
           "stubble_jammed": jam.events if jam is not None else [],
           "stubble_jammed_n": len(jam.events) if jam is not None else 0,
           # each stubble's longest time touching two tiller parts at once [s] (taken out or not)
           "stubble_wedge_longest_s": ({str(k): v for k, v in sorted(jam.longest_wedge.items())}
                                       if jam is not None else {}),
           "n_facets": len(til.all_ids()), "dt_s": O.dt,
           "steps": n_steps, "steps_run": steps_run, "duration_s": t_end, "bonds_initial": bonds0,
           "unstable_rollbacks": rollbacks,
           "checkpoint_cost_s": ckpt.cost if ckpt is not None else 0.0,
           "checkpoints_n": ckpt.n_saved if ckpt is not None else 0,
           "straw_hinges_initial": hinges0,
           "wall_tillage_s": wall_run, "probe_cost_s": prb.cost,
           "contact_trace_cost_s": trace.cost if trace is not None else 0.0,
           "torque_split_cost_s": split.cost if split is not None else 0.0,
           "stubble_jam_cost_s": jam.cost if jam is not None else 0.0,
           "particle_steps_per_s": n_bodies_dyn * steps_run / max(wall_run, 1e-9),
           "n_spheres": n_spheres, "clumps_escaped": escaped, "soil_escaped": soil_out,
           "n_soil_anchored": len(anchored),
           "sphere_steps_per_s": n_spheres * steps_run / max(wall_run, 1e-9),
           "zone_x0_m": zone[0], "zone_x1_m": zone[1], "omega_rad_s": omega,
           "rotary_radius_m": R, "surface_height_m": H,
           "packing_generated": int(pk.generated), "packing_wait_s": pk.wait_s}
    res.update({f"eff.{k}": p[k] for k in PROFILES[p["profile"]]})
    bonds_a = probes.intact_bonds()
    res["stubble_bonds_final"] = len(bonds_a & stub_pairs)
    bonds_a -= stub_pairs
    hinges1 = len(bonds_a & hinge_pairs)
    res["bonds_final"] = len(bonds_a) - hinges1
    res["straw_hinges_final"] = hinges1

    # torque and power
    names_sh = [s.name for s in til.shafts]
    prb.write(run_rec.path("torque.csv"), run_rec.path("stubble_traj.csv"), names_sh)
    if split is not None:
        split.write(run_rec.path("torque_by_kind.csv"), names_sh)
    P_tot, P_full = 0.0, 0.0
    n_full = len(lay.blades())
    for k, s in enumerate(til.shafts):
        T, P = tm.mean_power(prb.t, prb.torque[k], omega, windows[k])
        res[f"window_{s.name}_s"] = list(windows[k])
        res[f"torque_{s.name}_Nm"] = T
        # a body trapped and vibrating against a blade inflates the mean torque: flagged, and
        # reported by the studies (tillage_metrics.torque_rattle)
        res[f"torque_rattle_{s.name}"] = tm.torque_rattle(prb.t, prb.torque[k], windows[k])
        res[f"power_{s.name}_W"] = P
        res[f"blades_{s.name}"] = s.n_blades
        Pf = tm.scale_to_shaft(P, s.n_blades, n_full)
        res[f"power_{s.name}_0.9m_kW"] = Pf / 1000.0
        P_tot += P
        P_full += Pf
        if split is not None:
            # the drive torque each kind of body asks of the shaft over the same window (the
            # kinds add up to torque_<shaft>_Nm up to the rolling couples and the sampling)
            for kind, x in split.series(k).items():
                res[f"torque_{s.name}_{kind}_Nm"] = tm.mean_power(split.t, x, omega, windows[k])[0]
    res["rattling_shafts"] = [s.name for s in til.shafts
                              if res[f"torque_rattle_{s.name}"] > tm.RATTLE_LIMIT]
    if res["rattling_shafts"]:
        print(f"[tillage] WARNING: torque rattle on {', '.join(res['rattling_shafts'])} (index > "
              f"{tm.RATTLE_LIMIT}): a body vibrating against the blades inflates the power")
    res["power_total_W"] = P_tot
    res["power_total_0.9m_kW"] = P_full / 1000.0
    res["shaft_depths_m"] = [s[3] for s in shaft_specs]

    # burial, flatness, depth (zone only)
    in_zone_b = (com_b[:, 0] >= zone[0]) & (com_b[:, 0] < zone[1]) if len(com_b) else np.zeros(0, bool)
    if zone[1] - zone[0] > 0.1:
        nbx = max(1, int(round((zone[1] - zone[0]) / 0.5)))
        bx = np.linspace(zone[0], zone[1], nbx + 1)
        by = np.array([0.0, W])
        if len(com_b) and in_zone_b.any():
            mb = tm.bin_masses(com_b, m_straw, ~bur_b, bx, by)
            ma = tm.bin_masses(com_a, m_straw, ~bur_a, bx, by)
            pooled, per = tm.burial_rate(mb, ma)
            res["straw_burial_rate_pct"] = pooled
            res["straw_surface_mass_before_kg"] = float(mb.sum())
            res["straw_surface_mass_after_kg"] = float(ma.sum())
            rate_t, n_t, n_left = tm.tracked_burial(com_b, ~bur_b, com_a, bur_a, zone, (0.0, L), (0.0, W))
            res["straw_burial_rate_tracked_pct"] = rate_t if n_t else None
            res["straw_tracked_n"] = n_t
            res["straw_left_bin_n"] = n_left
        zx = (xe[:-1] >= zone[0]) & (xe[1:] <= zone[1])
        K, Kj = tm.flatness(grid_a[zx] * 1000.0)
        res["flatness_mm"] = K
        K0, _ = tm.flatness(grid_b[zx] * 1000.0)
        res["flatness_before_mm"] = K0
        sx = np.arange(zone[0], zone[1] + 1e-9, 0.05)
        # two rules: any sphere moved > 20 mm (also counts a bonded block that slid: reads the
        # whole bin in every run), and the bonds a sphere lost (tillage_metrics.loosened_depths)
        depths = tm.tillage_depths(spb, spa, srb, H, sx, disturb=0.02)
        bonded_after = {i for pair in bonds_a for i in pair}
        loosened = np.array([i in bonded_before and i not in bonded_after for i in soil["ids"]])
        depths_l = tm.loosened_depths(spb, srb, loosened, H, sx)
        for tag, dd in (("", depths), ("_loosened", depths_l)):
            res[f"tillage_depth{tag}_mm"] = float(np.mean(dd[dd > 0]) * 1000) if (dd > 0).any() else 0.0
            try:
                res[f"depth_stability{tag}_pct"] = tm.depth_stability(dd)
            except ValueError:
                res[f"depth_stability{tag}_pct"] = None
        with open(run_rec.path("depths.csv"), "w") as fh:
            fh.write("x0_m,x1_m,depth_moved_m,depth_loosened_m\n")
            for a, b, d, dl in zip(sx[:-1], sx[1:], depths, depths_l):
                fh.write(f"{a:.4f},{b:.4f},{d:.5f},{dl:.5f}\n")
    # where the soil went (the short bin loses soil thrown backwards: docs/tillage.md)
    res.update({f"soil_{k}": v for k, v in tm.soil_fate(spb, spa, (0.0, L), zone).items()})
    np.savez_compressed(run_rec.path("soil_positions.npz"), before=spb.astype(np.float32),
                        after=spa.astype(np.float32), radius=srb.astype(np.float32))
    for tag, com, bur in (("before", com_b, bur_b), ("after", com_a, bur_a)):
        with open(run_rec.path(f"straw_{tag}.csv"), "w") as fh:
            fh.write("x_m,y_m,z_m,mass_kg,buried\n")
            for c, m_, b_ in zip(com, m_straw, bur):
                fh.write(f"{c[0]:.5f},{c[1]:.5f},{c[2]:.5f},{m_:.4e},{int(b_)}\n")
    for tag, g in (("before", grid_b), ("after", grid_a)):
        np.savetxt(run_rec.path(f"surface_{tag}.csv"), g, delimiter=",",
                   header=f"surface height z [m]; rows x cells from 0 step {ce} m, columns y cells (width {W} m)")
    if p["snapshots"]:
        probes.snapshot(run_rec.path("after.png"), spa, sra, com_a, bur_a, "after tillage",
                        blades.facet_vertices(til.all_ids()), **view)
    with open(run_rec.path("summary.csv"), "w") as fh:
        fh.write("quantity,value\n")
        for k, val in res.items():
            fh.write(f"{k},{val}\n")
    res["wall_total_s"] = time.time() - t_wall0
    echo(f"[tillage] done: torques " + ", ".join(f"{s.name} {res[f'torque_{s.name}_Nm']:.2f} N m"
                                                 for s in til.shafts)
         + f", {res['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s")
    return res
