"""Parameters of the 'tillage' scene: biaxial deep rotary tillage of a rice-stubble soil bin.

Seed 001 (Zhang et al. 2025, IJABE 18(5): 171-180, DOI 10.25165/ijabe.20251805.9300). SI units:
rotation speed in rad/s (270 r/min = 28.274 rad/s), lengths in m. ``rear_offset_z`` is the seed's
Ln (rear shaft height relative to the front shaft; negative = rear shaft lower, Table 5 levels
0, -0.04, -0.08 m). By default the rear shaft works at ``depth`` and the front one at
``depth + Ln``; the standard and paper profiles set ``front_depth`` 0.13 m, the seed's reading
(§3.1: the front shaft at a fixed depth, the rear one Ln below it), which gave Ln the seed's
effects in the third standard study (docs/tillage.md).

Profiles: ``profile`` presets the sizes of parameters that a table leaves at their default
(``PROFILES`` below; a table column always wins). 'standard' = a 0.15 m slice (two flanges per
shaft) of a 1.5 m bin, closed entry, a tenth of the straw load on x 0.2-1.1 m, measured zone and
torque windows from x = 0.4 m, the front shaft at 130 mm, the soil's time step for the clumps
with the straw's mass x4 and the jam guard's wedge rule at 20 ms (docs/tillage.md); 'smoke' = one
shaft in a 0.6 m bin, no straw (tests, < 60 s);
'paper' = the seed's full 4 m x 1 m bin with 0.9 m shafts, the seed's whole straw load, measured
zone and torque windows from x = 0.4 m (~5 days a run on one thread: built and stepped here,
not run through; data/tillage/paper_build_2026-12-21/).
"""
import json

from paddydem import paths
from paddydem.parameters import Param

#: data file of the soil bond strengths (value, unit, source per parameter)
SOIL_BONDS_FILE = paths.DATA / "tillage" / "soil_bonds.json"


def load_soil_bonds(path=SOIL_BONDS_FILE):
    """{name: (value, source)} for bond_normal, bond_shear, pan_bond_factor from ``path``."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot read the soil bond strengths ({exc})") from None
    out = {}
    for name, unit, lo, hi in (("bond_normal", "Pa", 0.0, 1e7), ("bond_shear", "Pa", 0.0, 1e7),
                               ("pan_bond_factor", "-", 1.0, 20.0)):
        entry = data.get(name)
        if not isinstance(entry, dict) or "value" not in entry or "source" not in entry:
            raise ValueError(f"{path}: field {name}: needs 'value', 'unit' and 'source'")
        v = entry["value"]
        if not isinstance(v, (int, float)) or not lo <= v <= hi or entry.get("unit") != unit:
            raise ValueError(f"{path}: field {name}: value {v!r} {entry.get('unit')!r} must be a "
                             f"number in [{lo}, {hi}] {unit}")
        out[name] = (float(v), entry["source"])
    return out


SOIL_BONDS = load_soil_bonds()

RPM = 2 * 3.141592653589793 / 60.0

PROFILES = {
    # clump_dt_scale 1.0 with straw_density_scale 4 and the wedge rule since 2026-12-21 g
    # (data/tillage/wedge_study_2026-12-21/: the same PC effects at 1.9x less work; before: 0.5);
    # stubble_areal 1 since 2026-12-25 b: the seed's 12 stubbles per m2, not the slice's one
    # row at 0.278 m hills, 24 per m2 (data/tillage/areal_study_2026-12-25/)
    "standard": {"length": 1.5, "zone_start": 0.4, "straw_start": 0.2, "straw_length": 0.9,
                 "straw_load_fraction": 0.1, "clump_dt_scale": 1.0, "straw_density_scale": 4.0,
                 "stubble_wedge_time": 0.02, "stubble_areal": 1, "entry_wall": 1,
                 "window_start_x": 0.4, "front_depth": 0.13},
    "smoke": {"n_shafts": 1, "length": 0.6, "width": 0.15, "straw_load_fraction": 0.0,
              "stubble": 0, "frame": 0, "snapshots": 0},
    # zone_start 0.4 as in the standard bin (the closed entry's first 0.4 m is not steady;
    # missing here before 2026-12-21 h, when no paper run had been made)
    "paper": {"length": 4.0, "width": 0.9, "straw_load_fraction": 1.0, "stubble": 1,
              "entry_wall": 1, "window_start_x": 0.4, "zone_start": 0.4, "front_depth": 0.13},
}


def with_presets(row, given):
    """``row`` with its profile's presets (``PROFILES``) for the parameters not in ``given``
    (the columns its table sets): what the scene runs with."""
    p = dict(row)
    for k, v in PROFILES.get(row.get("profile"), {}).items():
        if k not in given:
            p[k] = v
    return p


def relative_cost(row, given):
    """Expected wall time of a run relative to the others of its study [arbitrary units]:
    spheres x steps ~ bin area x simulated time / time step. The simulated time is ``duration``,
    or the travel of both shafts over the bin (length + Lc) at ``forward_speed``; the time step
    scales with ``dt_factor`` x ``clump_dt_scale``. ``given``: the columns the table sets (the
    profile presets the rest, as the scene does). Used only to order a batch (longest first).

    >>> fast = {"profile": "standard", "forward_speed": 1.2, "duration": 0.0}
    >>> slow = dict(fast, forward_speed=0.6)
    >>> from paddydem import parameters
    >>> full = lambda r: dict(parameters.defaults("tillage"), **r)
    >>> relative_cost(full(slow), set(slow)) / relative_cost(full(fast), set(fast))
    2.0
    """
    p = with_presets(row, given)
    t = p["duration"] if p["duration"] > 0 else (p["length"] + p["rear_offset_x"]) / p["forward_speed"]
    return p["length"] * p["width"] * t / (p["dt_factor"] * p["clump_dt_scale"])


# The parameters that choose a run's cached packing (the bin (its tile) and the layers' height;
# packing.get). The batch starts one run of each packing first (batch.packing_first), so that two
# jobs do not wait for the same packing while another could be generated beside it.
PACKING_PARAMS = ("seed", "profile", "length", "width", "packing_tile", "plough_thickness", "pan_thickness")

PARAMS = [
    Param("profile", "standard", "-", doc="size preset for parameters left at default "
          "(smoke | standard | paper)", source="numerical", kind="str",
          choices=("smoke", "standard", "paper")),
    # --- machine (seed 001 §3.1-3.2, Table 5) ---
    Param("n_shafts", 2, "-", 1, 2, "1 = single-shaft rotary tiller (seed CK), 2 = biaxial (DT)",
          "seed 001 §5.2 (CK vs DT)", kind="int"),
    Param("depth", 0.21, "m", 0.03, 0.30, "working depth of the rear (deepest) shaft's blade tips",
          "seed 001 §3.2 (210 mm)"),
    Param("front_depth", 0.0, "m", 0.0, 0.30, "working depth of the front shaft's blade tips; "
          "0 = depth + Ln (the rear shaft at `depth`, Ln raising the front one); > 0 = the front "
          "shaft here and the rear one at front_depth - Ln (Ln lowering the rear one; `depth` "
          "unused)", "seed 001 §3.1 (the front shaft tills 10-15 cm, the rear one 10-15 cm more, "
          "total > 20 cm) and §5.2 (prototype: Ln -75 mm, depth 200-220 mm): front ~0.13 m"),
    Param("rear_offset_z", -0.04, "m", -0.15, 0.0, "Ln: rear shaft height minus front shaft height",
          "seed 001 Table 5 centre level (-40 mm); optimum -73.3 mm (§4.2.3)"),
    Param("rear_offset_x", 0.50, "m", 0.2, 1.0, "Lc: horizontal distance rear shaft behind front "
          "shaft", "seed 001 §5.2 (45-50 cm on the prototype)"),
    Param("rotation_speed", 270 * RPM, "rad/s", 0.0, 60.0, "forward (down-cut) rotation of both "
          "shafts about +y", "seed 001 §3.2 (270 r/min)"),
    Param("forward_speed", 0.6, "m/s", 0.05, 2.0, "forward speed of the unit along +x",
          "seed 001 §3.2 (0.6 m/s)"),
    Param("frame", 1, "-", 0, 1, "add cover, rear levelling board and side panels (translating)",
          "seed 001 §3.2", kind="int"),
    Param("board_gap", 0.02, "m", -0.05, 0.2, "height of the levelling board's lower edge above "
          "the original surface", "assumed"),
    # --- bin (seed 001 §2.1) ---
    Param("length", 1.5, "m", 0.3, 4.0, "soil bin length along travel", "numerical (seed: 4.0 m)"),
    Param("width", 0.15, "m", 0.075, 1.0, "slice width = bin width (side walls); a multiple of "
          "the 75 mm flange pitch", "numerical (seed: 1.0 m bin, 0.9 m shafts)"),
    Param("side_wall_friction", 0.0, "-", 0.0, 1.0, "friction of the slice's side walls and "
          "hood side panels (0 = frictionless symmetry planes standing for the neighbouring "
          "flanges of a full-width shaft; 0.6 = steel, Table 4)",
          "numerical (measured at the centre point, damping 0.2: 0.6 -> 42.4 kW, 0 -> 31.5 kW "
          "scaled to 0.9 m; docs/tillage.md)"),
    Param("packing_tile", 0.15, "m", 0.0, 4.0, "settled packing tile repeated along x/y "
          "(0 = settle the whole bin at once)", "numerical (speed; joints are weak planes)"),
    Param("plough_thickness", 0.12, "m", 0.02, 0.3, "plough layer thickness", "seed 001 §2.1"),
    Param("pan_thickness", 0.10, "m", 0.0, 0.3, "plow pan thickness (below the plough layer)",
          "seed 001 §2.1"),
    Param("plow_pan", 1, "-", 0, 1, "two layers (pan denser, Table 1 pan values, stronger bonds); "
          "0 = one plough-layer soil", "seed 001 §2.1", kind="int", mechanism=True),
    Param("entry_wall", 0, "-", 0, 1, "close the bin at x = 0, where the tiller enters (blades "
          "and hood pass through the wall; soil thrown backwards piles against it); 0 = open entry",
          "numerical boundary condition (EDEM soil bins are closed boxes; docs/tillage.md, 'Soil "
          "leaves the bin')", kind="int"),
    Param("subsoil_anchor", 0.0, "m", 0.0, 0.1, "soil spheres whose centre lies below this "
          "height are held fixed: the bin's bottom stands for the subsoil the pan continues into "
          "(0 = a free bed on a frictional floor, which the blades can shove as a block)",
          "numerical boundary condition (docs/tillage.md, 'Soil leaves the bin')"),
    Param("bond_normal", SOIL_BONDS["bond_normal"][0], "Pa", 0.0, 1e7, "soil bond normal "
          "strength (bond breaks at bond_normal * min(R1,R2)^2); default from "
          "data/tillage/soil_bonds.json", SOIL_BONDS["bond_normal"][1]),
    Param("bond_shear", SOIL_BONDS["bond_shear"][0], "Pa", 0.0, 1e7, "soil bond shear strength "
          "(x min(R1,R2)^2); default from data/tillage/soil_bonds.json",
          SOIL_BONDS["bond_shear"][1]),
    Param("pan_bond_factor", SOIL_BONDS["pan_bond_factor"][0], "-", 1.0, 20.0, "pan bond "
          "strength / plough bond strength; default from data/tillage/soil_bonds.json",
          SOIL_BONDS["pan_bond_factor"][1]),
    Param("newton_damping", 0.0, "-", 0.0, 0.9, "Cundall non-viscous damping (gravity undamped; "
          "0 = none: the soil then dissipates by friction and bond breakage only). It is a drag on "
          "every accelerated grain, so it raises the blade torque", "calibrated to the seed's "
          "centre-point power (Table 6, 15.6 kW): 1.0 m bin without straw 0.2 -> 31.5 kW, 0.05 -> "
          "16.2 kW; standard profile (1.5 m, straw) 0.05 -> 24.8 +- 3.4 kW (5 seeds), 0 -> 16.5 / "
          "17.5 kW (seeds 1, 2; docs/tillage.md)"),
    Param("dt_factor", 0.3, "-", 0.01, 0.9, "time step / P-wave time step of the soil spheres",
          "numerical"),
    Param("clump_dt_scale", 0.25, "-", 0.01, 1.0, "extra time-step factor when straw or stubble "
          "is present (measured: 0.5 blew up when a blade pinched a straw against a soil sphere "
          "before straw_inertia_floor existed, 0.25 ran; with the floor 0.5 ran 3 of 3 straw runs "
          "and is the standard profile's value; docs/tillage.md)", "numerical"),
    Param("straw_young_scale", 1.0, "-", 0.1, 1000.0, "multiplies the straw's Young's modulus "
          "(contact stiffness only; 1 = Table 3)", "numerical (see docs: straw pushed through facets)"),
    Param("straw_density_scale", 1.0, "-", 1.0, 100.0, "multiplies the straw's density: mass "
          "scaling (its mass and inertia, not its contact stiffness; 1 = Table 3). A straw "
          "contact's step limit goes as sqrt(mass / stiffness), so x4 buys the doubled step "
          "(clump_dt_scale 1.0) that straw_young_scale 0.25 buys by softening the contacts. "
          "Masses in the record and straw_*.csv are Table 3's (divided back)",
          "numerical (docs/tillage.md \"Mass-scaled straw\")"),
    Param("stubble_density_scale", 1.0, "-", 1.0, 100.0, "multiplies the root stubble's mass "
          "and inertia (mass scaling, as straw_density_scale does for the straw; contact "
          "stiffness Table 2's; 1 = the seed root's 3.25 g, clumps.ROOT_MASS). Tried with the "
          "doubled step (clump_dt_scale 1.0) to see whether the step's bias goes with the "
          "stubble's contacts", "numerical (docs/tillage.md \"Mass-scaled straw\")"),
    Param("straw_inertia_floor", 0.1, "-", 0.0, 1.0, "every principal inertia of a straw clump "
          "raised to >= this fraction of its largest (the spin about the straw's own axis, 100x "
          "less inert, is not energy-stable; 0 = the rigid clump's inertia)",
          "numerical (measured: free straw spun up to 2e4 rad/s; docs/tillage.md)"),
    Param("rolling", 1, "-", 0, 1, "rolling resistance (Tables 1, 3, 4 rolling friction) on",
          "seed 001 Tables 1, 3, 4", kind="int"),
    Param("fixer_period", 50, "-", 1, 10000, "steps between per-pair rolling/adhesion fixes",
          "numerical (materials.PairFixer)", kind="int"),
    # --- straw and stubble (seed 001 §2.2-2.3) ---
    Param("straw_load_fraction", 1.0, "-", 0.0, 2.0, "straw count / seed's load (20,650 per 3 m2)",
          "seed 001 §3.2"),
    Param("straw_start", 0.0, "m", 0.0, 4.0, "straw is laid from this x on", "numerical"),
    Param("straw_length", 0.0, "m", 0.0, 4.0, "straw is laid on x in [straw_start, straw_start + "
          "straw_length) (0 = to the bin end); straw far from the measured zone changes no "
          "indicator", "numerical"),
    Param("stubble", 1, "-", 0, 1, "add root stubbles (on 0.30 m rows; 12 per m2 with "
          "stubble_areal 1 or in full rows)",
          "seed 001 §2.2 (36 per 3 m2)", kind="int"),
    Param("stubble_areal", 0, "-", 0, 1, "1 = the rows' hills n_rows / (12 per m2 x width) "
          "apart, the seed's stubble per m2 in any bin; 0 = the row's own 0.278 m, which puts "
          "twice that in a 0.15 m slice (its one row; every study before 2026-12-24); the "
          "standard profile presets 1 since 2026-12-25 b",
          "seed 001 §2.2 (36 per 3 m2)", kind="int"),
    Param("stubble_jam_overlap", 0.5, "-", 0.0, 1.0, "a stubble with a member pushed deeper "
          "than this fraction of its radius into a blade, the tube or the frame is jammed "
          "(pinched by the blades, between two of them or against soil piled at a bin wall: "
          "it vibrates at the integrator's limit and the shaft torque rattles) and is taken out of the run (results stubble_jammed); 0 = "
          "never (the studies frozen before 2026-12-18)", "numerical (traced: docs/tillage.md "
          "\"Torque rattle\"; ~300 N on the 3.25 g clump for half a radius)"),
    Param("stubble_wedge_time", 0.0, "s", 0.0, 1.0, "a stubble touching two parts of the "
          "tiller at once (two blades, a blade and the tube, a shaft and the frame) without a "
          "break for this long is wedged and taken out of the run (results stubble_jammed, rule "
          "'wedged'), whatever its overlap: a rule that, unlike stubble_jam_overlap, does not "
          "depend on the time step or the clump's mass; 0 = off (the studies frozen before "
          "2026-12-21 f)", "numerical (traced: a wedged stubble asks up to 190 N m of a shaft "
          "for 0.05-0.2 s; data/tillage/step_mass_ab_2026-12-21/)"),
    # --- mechanisms (zero = plain model) ---
    Param("blade_adhesion", 0.0, "J/m2", 0.0, 100.0, "soil-steel surface energy (JKR-equivalent, "
          "DMT gamma = 3/8 of it): both soil layers stick to the blades, hood and board with the "
          "pull-off 3/2 pi x it x R; straw, stubble, the side walls and the bin's floor and end walls "
          "do not; a new contact sticks "
          "from the pair fixer's next pass (fixer_period)", "mechanism switch; seed 001 gives none",
          mechanism=True),
    Param("straw_soil_friction_extra", 0.0, "-", -0.5, 1.0, "added to the straw-soil friction "
          "coefficient of Table 4 (0.5)", "mechanism switch", mechanism=True),
    Param("straw_bending", 0.0, "rad/(N m)", 0.0, 1e4, "flexible straw: bending compliance of "
          "the hinges joining each straw's 3 rigid segments (19 mm; a beam of flexural rigidity "
          "EI = 0.019 m / compliance); 0 = rigid 21-sphere clump. Dry rice straw ~1 (EI ~ 0.02 "
          "N m2), crushed or wet straw 10-1000. Stiff hinges shorten the time step "
          "(clumps.hinge_time_step: 1.9e-5 s at 1)", "mechanism switch (clumps.py)",
          mechanism=True),
    Param("stubble_break_force", 0.0, "N", 0.0, 1e4, "cuttable root stubble: each stubble is "
          "5 rigid pieces (the stem with the root's axis, the root ball's 4 quadrants) bonded "
          "together, and two pieces part when the force between them passes this (tension or "
          "shear; clumps.bond_stubble_pieces); 0 = the rigid clump. A rigid stubble jams between "
          "two flanges' blades (stubble_jam_overlap); in one study run the pieces jammed too, "
          "the rigid 100 mm stem piece as the wedge (data/tillage/cut_stubble_2026-12-18/)", "mechanism "
          "switch (seed 001 §4 leaves stubble breakage out; no measured value adopted)",
          mechanism=True),
    Param("stubble_stem_piece_length", 0.0, "m", 0.0, 0.1, "with stubble_break_force > 0: the "
          "stem and the root's axis are cut into rigid pieces about this long, bonded end to end "
          "and parting at stubble_break_force like the root's pieces (clumps.stubble_pieces; "
          "0.025: 3 stem pieces of 4 members, 3 of the axis); 0 = the stem is one piece with "
          "the root's axis, the wedge traced in data/tillage/cut_stubble_2026-12-18/. In run12 "
          "0.025 went unstable and 0.05 still jammed (data/tillage/cut_stem_2026-12-18/)",
          "mechanism switch (seed 001 §4 leaves stubble breakage out)", mechanism=True),
    Param("rate_dependence", 0.0, "-", 0.0, 1.0, "bond strength gain per decade of blade-tip "
          "speed above 1 m/s", "mechanism switch (clay strength ~ log strain rate)", mechanism=True),
    # --- run and probes ---
    Param("duration", 0.0, "s", 0.0, 60.0, "simulated tillage time; 0 = until the last shaft's "
          "blades reach the bin end (a front shaft is lifted out when its blades get there)", "numerical"),
    Param("window_start", 0.0, "s", 0.0, 60.0, "start of every shaft's steady torque window; 0 = "
          "auto (that shaft's centre at x = 0.10 m)", "seed 001 §3.3.1 uses 1.8-3.8 s"),
    Param("window_start_x", 0.10, "m", 0.0, 4.0, "auto torque windows open when a shaft's centre "
          "reaches this x (all its blades in the bin at 0.10 m; past the soil piled at a closed "
          "entry at 0.4 m)", "numerical (measured with entry_wall: the front shaft's power 2-3x "
          "its steady value until x ~ 0.35 m; docs/tillage.md)"),
    Param("window_end", 0.0, "s", 0.0, 60.0, "end of every shaft's torque window; 0 = auto "
          "(that shaft's blades window_end_margin before the bin end)",
          "seed 001 §3.3.1"),
    Param("window_end_margin", 0.15, "m", 0.0, 1.0, "auto torque windows close when a shaft's "
          "blade circle is this far from the end wall",
          "numerical (measured: soil piled against the end wall doubled the front torque in the "
          "last 0.1 m; docs/tillage.md)"),
    Param("unstable_retries", 1, "-", 0, 3, "an unstable run (NaN or a body faster than 50 m/s) "
          "is redone this many times, each with half the time step; the results record every "
          "attempt (unstable_attempts, dt_retry_scale)", "numerical (measured: 1 of 17 standard "
          "runs blew up at clump_dt_scale 0.5; docs/tillage.md)", kind="int"),
    Param("unstable_rollback", 8, "-", 0, 40, "checkpoints per run (in memory, "
          "sim.checkpoint): a blow-up during tillage goes back to the newest one taken at least "
          "a check interval (2.5 % of the run) before the stretch in which it was seen and goes "
          "on from there at half the time step (results unstable_rollbacks); each rollback "
          "counts against unstable_retries. 0: the whole run is redone at half the step. Off "
          "with vtk_period > 0 (files of a redone stretch would stay)",
          "numerical (2 of 17 runs of the heavy-straw study blew up, at ~75 and ~55 % of the "
          "run; redoing them whole cost 2,460 of its 13,445 core s; docs/tillage.md)", kind="int"),
    Param("settle_time", 0.03, "s", 0.0, 2.0, "settling before the blades move and after",
          "numerical"),
    Param("probe_period", 5, "-", 1, 1000, "steps between torque samples", "numerical", kind="int"),
    Param("contact_trace", 0.0, "N m", 0.0, 1e6, "diagnostic: every step, log the blade "
          "contacts of each facet whose share of its shaft's torque exceeds this "
          "(contact_trace.csv, probes.ContactTrace); 0 = off", "numerical (torque rattle, "
          "docs/tillage.md)"),
    Param("torque_split_period", 0, "-", 0, 1000, "diagnostic: every this many steps, split "
          "each shaft's torque by the kind of body that exerts it (soil_plough, soil_pan, straw, "
          "stubble, ...: results torque_<shaft>_<kind>_Nm over the shaft's steady window, "
          "torque_by_kind.csv; probes.TorqueByKind); 0 = off", "numerical (which bodies carry a "
          "change of power; docs/tillage.md)", kind="int"),
    Param("traj_period", 0.01, "s", 0.001, 1.0, "interval of stubble trajectory samples",
          "numerical"),
    Param("grid_cell", 0.02, "m", 0.005, 0.2, "cell of the surface-height grid (flatness, burial)",
          "numerical (one particle diameter)"),
    Param("zone_start", 0.05, "m", 0.0, 4.0, "start of the measured zone (burial, flatness, depth); "
          "it ends 5 cm behind the last shaft's blade circle at the end of the run",
          "numerical (the entry is not steady: straw and soil thrown backwards from the first "
          "~0.4 m land before the bin; docs/tillage.md)"),
    Param("burial_margin", 0.0, "m", 0.0, 0.05, "extra depth below the local surface (cell's "
          "highest grain top) for a straw to count as buried", "numerical (0 = plain definition)"),
    Param("snapshots", 1, "-", 0, 1, "write PNG snapshots before/after", "numerical", kind="int"),
    Param("vtk_period", 0.0, "s", 0.0, 10.0, "VTK output interval for ParaView; 0 = none",
          "numerical"),
]
