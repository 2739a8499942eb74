"""Parameters of the 'repose' scene: accumulation (repose) angle by a lifted cylinder.

Soil spheres (seed 001 §2.1: 20 mm x 0.8-1.2, plough layer 2400 kg/m3, G 1.0 MPa, nu 0.3) settled
in a steel cylinder standing on a steel plate; the cylinder is lifted at constant speed, the heap
comes to rest, its angle is fitted on ``n_azimuth`` sectors (:mod:`paddydem.heap`). Contact values
default to seed 001 Tables 1 and 4 (``data/materials/pairs.csv``); the calibration factors of seed
000 (soil-soil restitution, friction, rolling friction, surface energy; soil-stubble friction) are
table columns. Hertz-Mindlin contact (see :mod:`paddydem.sim.materials`).
"""
from paddydem.heap import POOLINGS
from paddydem.parameters import Param

# The parameters that choose a run's cached packing (the cylinder and the scaled soil modulus the
# packing settles with; packing.get). The batch starts one run of each packing first
# (batch.packing_first), so that two jobs do not wait for the same packing while another could be
# generated beside it.
PACKING_PARAMS = ("seed", "r_mean", "size_min", "size_max", "cyl_radius", "fill_height", "young_scale")

#: the time-step parameters of the Hertz-Mindlin calibration scenes (repose and shear)
TIME_STEP_PARAMS = [
    Param("dt_factor", 0.5, "-", 0.05, 1.3, "time step / P-wave time step; with dt_damping, "
          "the step / (P-wave step x the damped-oscillator factor of the lowest restitution; "
          "1.27 failed 4 of 6 heaps at restitution 0.2, data/calibration/"
          "dt_damping_standard_2026-12-21/dt_pb3). "
          "Above 0.9 only with dt_damping (check_row): a flat 0.8 left heaps at restitution 0.2 "
          "unsettled (docs/calibration.md)", "numerical"),
    Param("dt_damping", False, "-", doc="time-step rule: False, dt = dt_factor x the P-wave step "
          "(the rule of every study frozen before 2026-12-21); True, that x sqrt(1 + zeta^2) - "
          "zeta, the explicit integration's critical-step factor of a dashpot damped to the "
          "lowest restitution of the scene's contact pairs (sim.materials.damped_step_factor: "
          "0.63 at e 0.4, 0.49 at e 0.2)",
          source="numerical (central-difference stability of a damped spring)", kind="bool"),
]

PARAMS = [
    # geometry and particles
    Param("r_mean", 0.010, "m", 0.001, 0.05, "nominal soil particle radius (seed 001 §2.1: 20 mm "
          "diameter)", "seed 001 §2.1"),
    Param("r_reference", 0.010, "m", 0.001, 0.05, "radius of the tillage particles that scaled "
          "heap particles stand for (surface energies are given at this size and scaled by "
          "r_mean / r_reference: same adhesion stress gamma/R as the shear scene; the Bond "
          "number changes by r_reference / r_mean, docs/calibration.md)", "seed 001 §2.1 (20 mm)"),
    Param("size_min", 0.8, "-", 0.5, 1.0, "smallest diameter / nominal", "seed 001 §2.1"),
    Param("size_max", 1.2, "-", 1.0, 2.0, "largest diameter / nominal", "seed 001 §2.1"),
    Param("cyl_radius", 0.07, "m", 0.02, 1.0, "inner radius of the lifted cylinder", "numerical "
          "(>= 7 particle diameters)"),
    Param("fill_height", 0.16, "m", 0.02, 2.0, "height of the settled soil column", "numerical"),
    Param("lift_speed", 0.10, "m/s", 0.005, 2.0, "cylinder lifting speed", "numerical (lifted-"
          "cylinder tests use 0.01-0.1 m/s)"),
    Param("stubble_fraction", 0.0, "-", 0.0, 0.5, "fraction of the settled particles replaced by "
          "stubble crumbs (stubble material, same size); 0 = soil heap", "numerical"),
    # contact parameters: the calibration factors
    Param("restitution_ss", 0.4, "-", 0.05, 1.0, "soil-soil coefficient of restitution",
          "seed 001 Table 1 (seed 000 optimum 0.407)"),
    Param("friction_ss", 0.3, "-", 0.0, 2.0, "soil-soil static friction coefficient",
          "seed 001 Table 1"),
    Param("rolling_ss", 0.1, "-", 0.0, 0.5, "soil-soil rolling friction coefficient mu_r "
          "(moment limit mu_r Fn R); 0 = no rolling resistance", "seed 001 Table 1 (seed 000: "
          "0.123)", mechanism=True),
    Param("restitution_sb", 0.5, "-", 0.05, 1.0, "soil-stubble restitution", "seed 001 Table 4"),
    Param("friction_sb", 0.5, "-", 0.0, 2.0, "soil-stubble static friction", "seed 001 Table 4 "
          "(seed 000 optimum 0.596)"),
    Param("rolling_sb", 0.05, "-", 0.0, 0.5, "soil-stubble rolling friction", "seed 001 Table 4"),
    Param("restitution_sw", 0.6, "-", 0.05, 1.0, "soil-steel (plate, cylinder) restitution",
          "seed 001 Table 4"),
    Param("friction_sw", 0.6, "-", 0.0, 2.0, "soil-steel static friction", "seed 001 Table 4"),
    Param("rolling_sw", 0.05, "-", 0.0, 0.5, "soil-steel rolling friction", "seed 001 Table 4"),
    # mechanisms (zero = plain model)
    Param("surface_energy", 0.0, "J/m2", 0.0, 100.0, "soil-soil surface energy, JKR-equivalent "
          "(YADE DMT gamma = 3/8 of it, equal pull-off force), given at the r_reference size and "
          "scaled by r_mean/r_reference on scaled particles; stands for moisture (capillary) "
          "cohesion; 0 = no adhesion", "seed 000 optimum 1.860 J/m2", mechanism=True),
    Param("wall_surface_energy", 0.0, "J/m2", 0.0, 100.0, "soil-steel surface energy (wall "
          "adhesion), JKR-equivalent, at the r_reference size (scaled as surface_energy); the "
          "stubble does not stick; 0 = none", "numerical", mechanism=True),
    Param("bond_strength", 0.0, "Pa", 0.0, 1e8, "soil-soil bond strength (normal and shear) of "
          "bonds made between touching particles at the start (CohFrictMat); 0 = no bonds",
          "numerical (seed 001 uses Hertz-Mindlin with bonding; values not given)",
          mechanism=True),
    Param("local_damping", 0.0, "-", 0.0, 0.9, "Cundall non-viscous damping of NewtonIntegrator "
          "(dampGravity=False); 0 = none (dissipation only by restitution)", "numerical",
          mechanism=True),
    # numerics
    Param("young_scale", 1.0, "-", 0.001, 100.0, "multiplies the soil's shear (so Young's) "
          "modulus (1 = seed 001 §2.1, 1.0 MPa). Below 1: a softer soil for a longer time step "
          "dt ~ 1/sqrt(G), a numerical device that moved the angle by a few degrees "
          "(docs/calibration.md). Above 1: the soil modulus that the direct-shear test pins "
          "(calibration standard profile, 'shear_knobs'); the heap then uses the same soil",
          "seed 001 §2.1; direct-shear calibration (docs/calibration.md)"),
    *TIME_STEP_PARAMS,
    Param("alpha_kr", 1.0, "-", 0.01, 100.0, "rolling stiffness k_r = alpha_kr E* R^3 [N m/rad]",
          "numerical"),
    Param("settle_max_s", 3.0, "s", 0.1, 60.0, "max simulated time for the heap to come to rest "
          "after the lift", "numerical"),
    Param("fit_method", "flank", "-", doc="free-surface fit rule of paddydem.heap.fit_angle: "
          "'flank' (outward of the plateau, above the toe) or 'band' (the rule before December "
          "2026; reads 5-8 deg low on a rough heap with a plateau)", source="numerical",
          kind="str", choices=("flank", "band")),
    Param("fit_pooling", "mean", "-", doc="how paddydem.heap.fit_angle makes the heap angle "
          "from its sectors: 'mean' of the sector angles, or 'common', one slope common to all "
          "sectors (each with its own intercept; 11 % less seed-to-seed scatter and 1.0 deg lower "
          "on 134 standard heaps, unevenly: docs/calibration.md). Both are in every record",
          source="numerical", kind="str", choices=POOLINGS),
    Param("n_azimuth", 8, "-", 2, 36, "sectors of the angle fit", "numerical", kind="int"),
    Param("save_particles", True, "-", doc="write heap.csv (x, y, z, r) for the figure",
          source="numerical", kind="bool"),
]


def relative_cost(row, given):
    """Expected wall time of a heap relative to the others of its study [arbitrary units]:
    spheres x steps ~ (cyl_radius^2 fill_height / r_mean^3) x (fill_height / lift_speed) / dt,
    with the time step dt ~ dt_factor r_mean / sqrt(young_scale) (P-wave; times the damped
    factor with ``dt_damping``). On the 58 heaps of
    data/calibration/standard_2026-12-20d_a30_blocks the steps follow it with correlation 0.92
    (the PB's at x1 modulus against the rest at x3.4-3.7: twice the steps). ``given`` is not
    needed (no presets). Used to order a batch and to forecast it (paddydem.batch).

    >>> base = {"cyl_radius": 0.1, "fill_height": 0.22, "r_mean": 0.003, "lift_speed": 0.05,
    ...         "dt_factor": 0.5, "young_scale": 1.0}
    >>> round(relative_cost(dict(base, young_scale=4.0), set()) / relative_cost(base, set()), 6)
    2.0
    """
    from paddydem.sim.materials import scene_step_factor
    p = {q.name: q.default for q in PARAMS}
    p.update(row)
    spheres = p["cyl_radius"] ** 2 * p["fill_height"] / p["r_mean"] ** 3
    dt = scene_step_factor(p, min(p[n] for n in restitution_names(p)))
    steps = (p["fill_height"] / p["lift_speed"]) * p["young_scale"] ** 0.5 / (dt * p["r_mean"])
    return spheres * steps


def restitution_names(params):
    """The restitution columns of the contact pairs a heap has: soil-soil, soil-steel, and
    soil-stubble when there is stubble (the cost model's reading of the time-step rule; the scene
    takes the lowest over all its pairs, data values included: materials.lowest_restitution)."""
    return ["restitution_ss", "restitution_sw"] + (
        ["restitution_sb"] if params["stubble_fraction"] > 0 else [])


#: the largest pair surface energy the material data allow [J/m2] (sim.materials.PAIR_PROPS;
#: kept here too: a spec module is read by processes that never import the scene library)
SURFACE_ENERGY_MAX = 1000.0

#: the largest flat step (no dt_damping) allowed: a flat 0.8 failed heaps at restitution 0.2
PLAIN_DT_FACTOR_MAX = 0.9


def check_row(p):
    """Rules across parameters (:func:`paddydem.parameters.row_problems`): a ``dt_factor`` above
    0.9 only with ``dt_damping`` (which scales it down by the damping factor, <= 1).

    >>> check_row({"dt_factor": 1.13, "dt_damping": False})
    [('dt_factor', 'is above 0.9 without dt_damping (allowed [0.05, 0.9]; up to 1.3 with dt_damping True)')]
    >>> check_row({"dt_factor": 1.13, "dt_damping": True})
    []
    """
    out = []
    if not p["dt_damping"] and p["dt_factor"] > PLAIN_DT_FACTOR_MAX:
        declared = TIME_STEP_PARAMS[0]          # dt_factor's own range
        out.append(("dt_factor", f"is above {PLAIN_DT_FACTOR_MAX} without dt_damping (allowed "
                                 f"[{declared.lo}, {PLAIN_DT_FACTOR_MAX}]; up to {declared.hi} with "
                                 "dt_damping True)"))
    # the scene sets the pair's surface energy at its own particle size: the material data's
    # range (data/materials) applies to that, and failed inside YADE before this rule
    scale = p.get("r_mean", 1.0) / p.get("r_reference", 1.0)
    for name in ("surface_energy", "wall_surface_energy"):
        if name in p and p[name] * scale > SURFACE_ENERGY_MAX:
            out.append((name, f"x r_mean / r_reference = {p[name] * scale:g} J/m2 is above the "
                              f"material data's {SURFACE_ENERGY_MAX:g} J/m2 (allowed up to "
                              f"{SURFACE_ENERGY_MAX / scale:g} J/m2 at this r_mean)"))
    return out
