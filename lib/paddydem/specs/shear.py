"""Parameters of the 'shear' scene: split-box direct shear under a servo-held normal stress.

ASTM D3080 asks for a box width >= 10 x the largest particle. With the tillage particles (20 mm x
1.2 = 24 mm) that is a 0.24 m box of ~15,000 spheres per run; the scene therefore uses *scaled*
particles (default nominal diameter 5 mm, largest 6 mm, box 60 mm: ratio 10) with the same
dimensionless contact values (restitution, friction, rolling friction) and the same elastic moduli
and density. How that maps back to the 20 mm particles (see docs/calibration.md):

* Mohr-Coulomb friction angle: set by the dimensionless contact values and the packing, which do
  not depend on the particle scale in the quasi-static regime (inertial number < 1e-3);
* Hertz overlap / radius depends on sigma / E* only: the same at any scale;
* bond cohesion: bond strength is a stress [Pa] (force = strength x min(R1,R2)^2), so the
  macroscopic cohesion is scale-free: the same ``bond_strength`` at 5 mm and 20 mm;
* adhesion (surface energy): the pull-off force ~ gamma R and the contact density ~ 1/R^2, so the
  cohesion ~ gamma / R. ``surface_energy`` is given *at the reference (tillage) size*
  ``r_reference``; the scene uses surface_energy x r_mean / r_reference on its scaled particles,
  which gives the cohesion the 20 mm particles would have.
"""
from paddydem.parameters import Param
from paddydem.specs.repose import TIME_STEP_PARAMS, check_row  # noqa: F401 (the rule across columns)

# The parameters that choose a run's cached packing (the box and the scaled soil modulus the
# packing settles with; packing.get). The batch starts one run of each packing first
# (batch.packing_first), so that two jobs do not wait for the same packing while another could be
# generated beside it.
PACKING_PARAMS = ("seed", "r_mean", "size_min", "size_max", "box_width", "half_height")

PARAMS = [
    Param("normal_stress", 100e3, "Pa", 1e3, 1e6, "normal stress held by the top-platen servo "
          "(seed 000: 50, 100, 150 kPa)", "seed 000 abstract"),
    Param("r_mean", 0.0025, "m", 0.0005, 0.02, "nominal radius of the scaled soil particles",
          "numerical (ASTM D3080 box >= 10 x largest particle)"),
    Param("r_reference", 0.010, "m", 0.001, 0.05, "radius of the tillage particles that the scaled "
          "ones stand for (seed 001 §2.1: 20 mm)", "seed 001 §2.1"),
    Param("size_min", 0.8, "-", 0.5, 1.0, "smallest diameter / nominal", "seed 001 §2.1"),
    Param("size_max", 1.2, "-", 1.0, 2.0, "largest diameter / nominal", "seed 001 §2.1"),
    Param("box_width", 0.060, "m", 0.01, 1.0, "inner width (and length) of the square box",
          "ASTM D3080 (60 mm boxes are common)"),
    Param("half_height", 0.015, "m", 0.005, 0.5, "height of each box half (sample ~ 2x this)",
          "ASTM D3080 (sample thickness >= 6 x largest particle)"),
    Param("shear_speed", 0.02, "m/s", 1e-4, 1.0, "speed of the lower box (inertial number "
          "~0.02 v[m/s]; measured at the standard box: 0.08 -> 0.32 m/s raises the strength by "
          "0.84 +- 0.45 %, data/calibration/shear_rate_standard_2026-12-18)", "numerical"),
    Param("max_disp_frac", 0.12, "-", 0.02, 0.3, "shear displacement / box width at the end",
          "ASTM D3080 (shear to ~10-20 % of the width)"),
    Param("stubble_fraction", 0.0, "-", 0.0, 0.5, "fraction of particles that are stubble crumbs "
          "(stubble material, same size; density scaled to soil for the time step: inertia "
          "plays no role in a quasi-static test); 0 = soil alone", "numerical"),
    Param("restitution_ss", 0.4, "-", 0.05, 1.0, "soil-soil restitution", "seed 001 Table 1"),
    Param("friction_ss", 0.3, "-", 0.0, 2.0, "soil-soil static friction", "seed 001 Table 1"),
    Param("rolling_ss", 0.1, "-", 0.0, 0.5, "soil-soil rolling friction (0 = no rolling "
          "resistance)", "seed 001 Table 1", mechanism=True),
    Param("restitution_sb", 0.5, "-", 0.05, 1.0, "soil-stubble restitution", "seed 001 Table 4"),
    Param("friction_sb", 0.5, "-", 0.0, 2.0, "soil-stubble static friction", "seed 001 Table 4 "
          "(seed 000: 0.596)"),
    Param("rolling_sb", 0.05, "-", 0.0, 0.5, "soil-stubble rolling friction", "seed 001 Table 4"),
    Param("friction_sw", 0.6, "-", 0.0, 2.0, "soil-steel (box) friction", "seed 001 Table 4"),
    Param("surface_energy", 0.0, "J/m2", 0.0, 4000.0, "soil-soil surface energy at the reference "
          "particle size, JKR-equivalent (DMT gamma = 3/8 of it x r_mean/r_reference); stands for "
          "moisture (capillary) cohesion; 0 = none", "seed 000 optimum 1.860 J/m2",
          mechanism=True),
    Param("wall_surface_energy", 0.0, "J/m2", 0.0, 1000.0, "soil-steel surface energy (wall "
          "adhesion) at the reference size (x r_mean / r_reference); the stubble does not stick; "
          "0 = none", "numerical", mechanism=True),
    Param("bond_strength", 0.0, "Pa", 0.0, 1e8, "soil-soil bond strength (normal = shear) of the "
          "bonds made between touching particles after consolidation (CohFrictMat); 0 = none",
          "numerical (seed 001: Hertz-Mindlin with bonding, values not given)", mechanism=True),
    Param("local_damping", 0.0, "-", 0.0, 0.9, "Cundall non-viscous damping (dampGravity=False); "
          "0 = none", "numerical", mechanism=True),
    Param("young_scale", 1.0, "-", 0.001, 100.0, "multiplies the soil's shear (so Young's) "
          "modulus (1 = seed 001 §2.1, 1.0 MPa). With the seed's modulus the Hertz overlap is 22 % "
          "of the radius on average at 150 kPa (measured) and the strength rises with the "
          "modulus (x3: 64 -> 94 kPa at 150 kPa); the calibration's shear stage pins it "
          "(docs/calibration.md)",
          "seed 001 §2.1; direct-shear calibration"),
    *TIME_STEP_PARAMS,
    Param("alpha_kr", 1.0, "-", 0.01, 100.0, "rolling stiffness factor (k_r = alpha_kr E* R^3)",
          "numerical"),
    Param("servo_gain", 0.05, "-", 1e-4, 1.0, "fraction of the force error corrected per step "
          "(so a longer time step, e.g. dt_damping's, makes the servo slower per second of shear) "
          "(platen step = gain x (F_target - F) / sum of platen contact stiffnesses)",
          "numerical"),
    Param("record_every", 50, "-", 1, 10000, "steps between rows of shear.csv", "numerical",
          kind="int"),
]
