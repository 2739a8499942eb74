"""Materials and per-pair contact laws of every scene, from the data files in ``data/materials/``.

Two halves:

* **Loading (plain Python, no YADE)**: :func:`load` reads ``materials.csv`` (per material) and
  ``pairs.csv`` (per pair), optionally overlays override files or dicts (e.g. seed 000's calibrated
  values ``seed000_calibrated.csv``), and checks every value on load: a bad value raises
  :class:`MaterialDataError` whose message is one line naming file, line, field, value and range.
* **Building (inside YADE only; YADE is imported lazily)**: :func:`create` appends YADE materials
  to ``O.materials``; :func:`contact_engines` returns the InteractionLoop (Hertz-Mindlin for all
  pairs, optionally bonded CohFrictMat for soil-soil) with per-pair restitution and friction through
  ``MatchMaker`` and a :class:`PairFixer` for the per-pair rolling friction, rolling stiffness and
  adhesion that YADE's Ip2 only takes as one global value.

Public API (stable; the tillage scene imports it)
-------------------------------------------------
``load(materials=None, pairs=None, overrides=()) -> MaterialSet``
``MaterialSet.material(name) -> dict``  (density [kg/m3], poisson [-], shear_modulus [Pa],
    young [Pa] (derived E = 2G(1+nu)), diameter [m], size_min / size_max [-])
``MaterialSet.pair(a, b, prop) -> float``  (restitution [-], static_friction [-],
    rolling_friction [-], surface_energy [J/m2]; symmetric)
``MaterialSet.source(a, b, prop) -> str``; ``MaterialSet.with_pairs({(a, b, prop): value}, why)``
``MaterialSet.with_material(name, **props)`` (both re-check and return a new set)
``jkr_to_dmt_gamma(surface_energy) -> float``  [J/m2] mapping of the seed's surface energy
``create(O, mset, names, bonded=None) -> {name: material id}``
``contact_engines(mset, ids, rolling=True, adhesion=False, bonded=(), ...) -> (loop, extra_engines)``
``PairFixer``  (a callable for PyRunner; installed by :func:`install`)
``install(O, mset, ids, ...)``: one call that appends materials' engines to a standard engine list.

Contact model
-------------
Hertz-Mindlin (``Ip2_FrictMat_FrictMat_MindlinPhys`` + ``Law2_ScGeom_MindlinPhys_Mindlin``): the
model EDEM uses in both seeds. Normal and tangential restitution ``en = es`` per pair and the friction
angle ``atan(mu_s)`` per pair via MatchMaker. Rolling resistance: ``includeMoment=True``; the plastic
rolling moment limit is ``mu_r * |Fn| * R_mean`` (YADE's maxBendPl = eta * R_mean), the EDEM rolling
friction coefficient; rolling stiffness ``k_r = alpha_kr * E* * R^3`` [N m/rad] with the pair's
effective modulus E* and mean radius R (absolute stiffness in YADE; alpha_kr dimensionless).
Adhesion (surface energy): YADE 2023.02a has no JKR law; we use the DMT adhesion of the Mindlin law
(``gamma``, ``includeAdhesion=True``; pull-off force 4 pi gamma R*) with ``gamma`` chosen so that the
pull-off force equals the JKR pull-off force 3/2 pi Gamma R* of the EDEM surface energy Gamma:
``gamma = 3/8 Gamma`` (:func:`jkr_to_dmt_gamma`).

Bonded soil (``bonded={"soil_plough": (normal_strength, shear_strength)}`` [Pa]): that material
becomes a ``CohFrictMat``; every contact between two bonded materials (its self-contacts, and
e.g. plough layer - plow pan) goes to ``Ip2_CohFrictMat_CohFrictMat_CohFrictPhys``
+ ``Law2_ScGeom6D_CohFrictPhys_CohesionMoment`` (linear springs, bond strength normal_strength *
min(R1,R2)^2 [N], the weaker of the two materials' across two of them, rolling moment limit
etaRoll = mu_r). That law has no viscous damping: the soil-soil
restitution has no effect on bonded contacts (use NewtonIntegrator damping). Pairs with other
materials stay Hertz-Mindlin (CohFrictMat derives from FrictMat). Walls must not be CohFrictMat
(yade-notes: a cohesive facet glues itself to the soil); :func:`create` never makes steel cohesive.
"""
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

from paddydem import paths

__all__ = ["MaterialDataError", "MaterialSet", "load", "jkr_to_dmt_gamma", "create",
           "contact_engines", "pair_table", "integrator", "install", "PairFixer",
           "MATERIAL_PROPS", "PAIR_PROPS"]


class MaterialDataError(ValueError):
    """A material data file has a bad, missing or unknown value (message: one line)."""


def _rng(lo, hi, lo_open=False, hi_open=False):
    return (lo, hi, lo_open, hi_open)


#: property -> (unit, (lo, hi, lo_open, hi_open), meaning)
MATERIAL_PROPS = {
    "density": ("kg/m3", _rng(1.0, 30000.0, True), "particle (solid) density"),
    "poisson": ("-", _rng(0.0, 0.5, False, True), "Poisson's ratio"),
    "shear_modulus": ("Pa", _rng(0.0, 1e12, True), "shear modulus G"),
    "diameter": ("m", _rng(0.0, 1.0, True), "nominal particle (or element sphere) diameter"),
    "size_min": ("-", _rng(0.0, 1.0, True), "smallest diameter / nominal diameter"),
    "size_max": ("-", _rng(1.0, 10.0), "largest diameter / nominal diameter"),
}
PAIR_PROPS = {
    "restitution": ("-", _rng(0.0, 1.0, True, False), "normal coefficient of restitution"),
    "static_friction": ("-", _rng(0.0, 10.0), "static (Coulomb) friction coefficient"),
    "rolling_friction": ("-", _rng(0.0, 1.0), "rolling friction coefficient mu_r"),
    "surface_energy": ("J/m2", _rng(0.0, 1000.0), "JKR surface energy (0 = no adhesion)"),
}
REQUIRED_PAIR = ("restitution", "static_friction", "rolling_friction")


def _range_text(r, unit):
    lo, hi, lo_open, hi_open = r
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'} {unit}"


def _check(where, what, prop, raw, unit, rules):
    """Typed value of one cell, or MaterialDataError with a one-line message."""
    if prop not in rules:
        raise MaterialDataError(f"{where}: unknown field '{prop}' for {what} "
                                f"(known: {', '.join(rules)})")
    want_unit, r, _ = rules[prop]
    if unit != want_unit:
        raise MaterialDataError(f"{where}: field '{prop}' of {what} has unit '{unit}', "
                                f"expected '{want_unit}'")
    try:
        value = float(raw)
    except (TypeError, ValueError):
        raise MaterialDataError(f"{where}: field '{prop}' of {what} = {raw!r} is not a number "
                                f"(range {_range_text(r, want_unit)})") from None
    lo, hi, lo_open, hi_open = r
    bad = (not math.isfinite(value) or value < lo or value > hi or (lo_open and value == lo)
           or (hi_open and value == hi))
    if bad:
        raise MaterialDataError(f"{where}: field '{prop}' of {what} = {raw} is outside "
                                f"{_range_text(r, want_unit)}")
    return value


def _rows(path):
    """(line number, row dict) of a '#'-commented CSV file."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise MaterialDataError(f"{path}: cannot read ({exc.strerror})") from None
    header, out = None, []
    for lineno, line in enumerate(lines, start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = next(csv.reader([line]))
        cells = [c.strip() for c in cells]
        if header is None:
            header = cells
            continue
        if len(cells) != len(header):
            raise MaterialDataError(f"{path}:{lineno}: {len(cells)} cells, header has "
                                    f"{len(header)} ({','.join(header)})")
        out.append((lineno, dict(zip(header, cells))))
    if header is None:
        raise MaterialDataError(f"{path}: no header line")
    return header, out


def _rel(path):
    try:
        return Path(path).resolve().relative_to(paths.ROOT)
    except ValueError:
        return Path(path)


def _key(a, b):
    return tuple(sorted((a, b)))


@dataclass(frozen=True)
class MaterialSet:
    """Checked material and pair values (all SI). Build with :func:`load`."""
    materials: dict = field(default_factory=dict)   # name -> {prop: value}
    pairs: dict = field(default_factory=dict)       # (a, b) sorted -> {prop: value}
    sources: dict = field(default_factory=dict)     # (name,) + prop or (a, b, prop) -> text

    def names(self):
        return sorted(self.materials)

    def material(self, name):
        """Properties of one material (with derived ``young`` = 2 G (1 + nu) [Pa])."""
        if name not in self.materials:
            raise KeyError(f"unknown material {name!r} (known: {', '.join(self.names())})")
        m = dict(self.materials[name])
        m["young"] = 2.0 * m["shear_modulus"] * (1.0 + m["poisson"])
        m["radius"] = 0.5 * m["diameter"]
        return m

    def pair(self, a, b, prop):
        """Contact value of a pair (symmetric). KeyError naming the data file if absent."""
        if prop not in PAIR_PROPS:
            raise KeyError(f"unknown pair property {prop!r} (known: {', '.join(PAIR_PROPS)})")
        values = self.pairs.get(_key(a, b), {})
        if prop not in values:
            if prop == "surface_energy":
                return 0.0
            raise KeyError(f"pair {a}-{b} has no {prop} in data/materials/pairs.csv")
        return values[prop]

    def source(self, a, b=None, prop=None):
        if b is None:
            return self.sources.get((a, prop), "")
        return self.sources.get(_key(a, b) + (prop,), "")

    def with_pairs(self, values, why="override"):
        """New set with pair values replaced: ``{(a, b, prop): value}``; values re-checked."""
        pairs = {k: dict(v) for k, v in self.pairs.items()}
        sources = dict(self.sources)
        for (a, b, prop), value in values.items():
            for n in (a, b):
                if n not in self.materials:
                    raise MaterialDataError(f"{why}: pair {a}-{b}: unknown material {n!r}")
            v = _check(why, f"{a}-{b}", prop, value, PAIR_PROPS.get(prop, ("-",))[0], PAIR_PROPS)
            pairs.setdefault(_key(a, b), {})[prop] = v
            sources[_key(a, b) + (prop,)] = why
        return MaterialSet(dict(self.materials), pairs, sources)

    def with_copy(self, name, base, why="copy", **pair_values):
        """New set with material ``name`` copied from ``base``, pairs included; then every pair of
        ``name`` gets ``pair_values`` (e.g. ``static_friction=0.0``), re-checked.

        Used for the frictionless side walls of a tillage slice: steel's stiffness, no friction.
        """
        if base not in self.materials:
            raise MaterialDataError(f"{why}: unknown base material {base!r}")
        if name in self.materials:
            raise MaterialDataError(f"{why}: material {name!r} exists already")
        mats = {k: dict(v) for k, v in self.materials.items()}
        mats[name] = dict(mats[base])
        pairs = {k: dict(v) for k, v in self.pairs.items()}
        sources = dict(self.sources)
        for (a, b), vals in self.pairs.items():
            if base not in (a, b):
                continue
            other = b if a == base else a
            for partner in ([name, base] if other == base else [other]):
                pairs[_key(name, partner)] = dict(vals)
        for (a, b), vals in list(pairs.items()):
            if name in (a, b):
                for prop, value in pair_values.items():
                    vals[prop] = _check(why, f"{a}-{b}", prop, value,
                                        PAIR_PROPS.get(prop, ("-",))[0], PAIR_PROPS)
                    sources[(a, b, prop)] = why
        return MaterialSet(mats, pairs, sources)

    def with_material(self, name, why="override", **props):
        """New set with some properties of one material replaced (re-checked)."""
        mats = {k: dict(v) for k, v in self.materials.items()}
        sources = dict(self.sources)
        if name not in mats:
            raise MaterialDataError(f"{why}: unknown material {name!r}")
        for prop, value in props.items():
            unit = MATERIAL_PROPS.get(prop, ("-",))[0]
            mats[name][prop] = _check(why, name, prop, value, unit, MATERIAL_PROPS)
            sources[(name, prop)] = why
        out = MaterialSet(mats, {k: dict(v) for k, v in self.pairs.items()}, sources)
        _check_sizes(out, why)
        return out


def _check_sizes(mset, where):
    for name, m in mset.materials.items():
        if m.get("size_min", 1.0) > m.get("size_max", 1.0):
            raise MaterialDataError(f"{where}: {name}: size_min {m['size_min']} > size_max "
                                    f"{m['size_max']}")


def _once(seen, key, lineno, where, what, prop):
    """Within one data file a value is given once (a later file, an override, may replace it):
    MaterialDataError naming both lines if ``key`` was met before (``seen``: key -> line)."""
    first = seen.setdefault(key, lineno)
    if first != lineno:
        raise MaterialDataError(f"{where}: field '{prop}' of {what} given twice (first at line {first})")


def _read_pairs(path, known, pairs, sources):
    header, rows = _rows(path)
    need = {"a", "b", "property", "value", "unit", "source"}
    if not need <= set(header):
        raise MaterialDataError(f"{_rel(path)}: header must have columns {', '.join(sorted(need))}")
    seen = {}
    for lineno, row in rows:
        where = f"{_rel(path)}:{lineno}"
        a, b = row["a"], row["b"]
        _once(seen, _key(a, b) + (row["property"],), lineno, where, f"{a}-{b}", row["property"])
        for n in (a, b):
            if n not in known:
                raise MaterialDataError(f"{where}: unknown material '{n}' (known: {', '.join(sorted(known))})")
        if not row["source"]:
            raise MaterialDataError(f"{where}: field '{row['property']}' of {a}-{b} has no source")
        v = _check(where, f"{a}-{b}", row["property"], row["value"], row["unit"], PAIR_PROPS)
        pairs.setdefault(_key(a, b), {})[row["property"]] = v
        sources[_key(a, b) + (row["property"],)] = row["source"]


def load(materials=None, pairs=None, overrides=()):
    """Read and check the material data files.

    Parameters
    ----------
    materials : path of the per-material CSV [default ``data/materials/materials.csv``]
    pairs : path of the per-pair CSV [default ``data/materials/pairs.csv``]
    overrides : names (stem in ``data/materials/``, e.g. ``"seed000_calibrated"``) or paths of
        further pair CSV files applied in order, or a dict ``{(a, b, prop): value}``.

    Returns
    -------
    MaterialSet

    Raises
    ------
    MaterialDataError : one line ``file:line: field 'x' of what = v is outside [lo, hi] unit``.
    """
    mpath = Path(materials) if materials else paths.MATERIALS / "materials.csv"
    ppath = Path(pairs) if pairs else paths.MATERIALS / "pairs.csv"
    header, rows = _rows(mpath)
    need = {"material", "property", "value", "unit", "source"}
    if not need <= set(header):
        raise MaterialDataError(f"{_rel(mpath)}: header must have columns {', '.join(sorted(need))}")
    mats, sources = {}, {}
    seen = {}
    for lineno, row in rows:
        where = f"{_rel(mpath)}:{lineno}"
        name = row["material"]
        _once(seen, (name, row["property"]), lineno, where, name, row["property"])
        if not name.replace("_", "").isalnum():
            raise MaterialDataError(f"{where}: bad material name {name!r}")
        if not row["source"]:
            raise MaterialDataError(f"{where}: field '{row['property']}' of {name} has no source")
        v = _check(where, name, row["property"], row["value"], row["unit"], MATERIAL_PROPS)
        mats.setdefault(name, {})[row["property"]] = v
        sources[(name, row["property"])] = row["source"]
    for name, m in mats.items():
        for prop in ("density", "poisson", "shear_modulus"):
            if prop not in m:
                raise MaterialDataError(f"{_rel(mpath)}: material {name} has no field '{prop}'")
        m.setdefault("diameter", 0.02)
    pairs_d = {}
    _read_pairs(ppath, mats, pairs_d, sources)
    # every pair of materials needs its contact values before a scene asks for them (else
    # the run fails inside YADE, at the engines)
    names = sorted(mats)
    for i, a in enumerate(names):
        for b in names[i:]:
            missing = [q for q in REQUIRED_PAIR if q not in pairs_d.get(_key(a, b), {})]
            if missing:
                raise MaterialDataError(f"{_rel(ppath)}: pair {a}-{b} has no {', '.join(missing)} "
                                        f"(required: {', '.join(REQUIRED_PAIR)})")
    if isinstance(overrides, (str, Path, dict)):
        overrides = [overrides]
    mset = MaterialSet(mats, pairs_d, sources)
    _check_sizes(mset, _rel(mpath))
    for ov in overrides:
        if isinstance(ov, dict):
            mset = mset.with_pairs(ov, "override")
            continue
        p = Path(ov)
        if not p.suffix:
            p = paths.MATERIALS / f"{ov}.csv"
        pd_, src = {k: dict(v) for k, v in mset.pairs.items()}, dict(mset.sources)
        _read_pairs(p, mset.materials, pd_, src)
        mset = MaterialSet(dict(mset.materials), pd_, src)
    return mset


#: scene table column prefix -> pair property it sets (columns are named <prefix>_<pair suffix>)
PAIR_PARAM_PREFIX = {"restitution": "restitution", "friction": "static_friction",
                     "rolling": "rolling_friction"}


def pair_overrides(params, subject, partners):
    """Per-pair overrides from scene parameters, for :meth:`MaterialSet.with_pairs`.

    ``partners``: {column suffix: partner material}, e.g. {'ss': 'soil_plough', 'sw': 'steel'};
    every column ``<prefix>_<suffix>`` of :data:`PAIR_PARAM_PREFIX` that ``params`` holds gives
    ``(subject, partner, property): value``; columns a scene does not declare are left out.
    """
    return {(subject, partner, prop): params[f"{prefix}_{suffix}"]
            for suffix, partner in partners.items()
            for prefix, prop in PAIR_PARAM_PREFIX.items() if f"{prefix}_{suffix}" in params}


def jkr_to_dmt_gamma(surface_energy):
    """YADE Hertz-Mindlin (DMT) ``gamma`` [J/m2] standing for an EDEM/JKR surface energy [J/m2].

    Equal pull-off force: JKR 3/2 pi Gamma R* = DMT 4 pi gamma R*  ->  gamma = 3/8 Gamma.

    >>> round(jkr_to_dmt_gamma(1.86), 4)
    0.6975
    """
    if surface_energy < 0:
        raise ValueError(f"surface energy {surface_energy} J/m2 < 0")
    return 0.375 * surface_energy


def damped_step_factor(restitution):
    """Critical-step factor sqrt(1 + zeta^2) - zeta of a contact damped to ``restitution`` [-].

    The explicit (leapfrog) integration of a spring of angular frequency w with a dashpot of
    damping ratio zeta is stable for dt < (2 / w) (sqrt(1 + zeta^2) - zeta): a low restitution's
    stiffer dashpot needs a smaller step than the spring alone. The mode that limits is the
    tangential one of a sphere free to roll: its effective mass is m / (1 + m R^2 / I) = m / 3.5,
    so the same dashpot damps it sqrt(3.5) x more than the normal mode. zeta = sqrt(3.5) x
    YADE's Hertz-Mindlin normal damping ratio sqrt(5/6) beta (Tsuji 1992 / Antypov & Elliott
    2011), beta = -ln e / sqrt(ln^2 e + pi^2). The normal mode alone (zeta = sqrt(5/6) beta)
    predicted a stable heap at e 0.2 and 0.667 x the P-wave step; all 6 such heaps of a
    screening failed the rest check there (docs/calibration.md). 1 for an elastic contact
    (e = 1), falling to 0 as e -> 0. Used by the scenes' ``dt_damping`` rule.

    >>> round(damped_step_factor(1.0), 3), round(damped_step_factor(0.4), 3), round(damped_step_factor(0.2), 3)
    (1.0, 0.63, 0.489)
    """
    e = float(restitution)
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution {restitution!r} not in (0, 1]")
    log_e = math.log(e)
    zeta = math.sqrt(3.5 * 5.0 / 6.0) * -log_e / math.sqrt(log_e ** 2 + math.pi ** 2)
    return math.sqrt(1.0 + zeta ** 2) - zeta


def scene_step_factor(params, restitution, bonded=False, bonded_cap=0.2):
    """Time step / P-wave time step [-] of a scene run with ``params``.

    ``dt_factor``, times (rule ``dt_damping``) :func:`damped_step_factor` of ``restitution``, the
    lowest restitution of the contact pairs the scene has (:func:`lowest_restitution`); bonded
    soil is capped at ``bonded_cap`` (the linear bonded law with moment springs is unstable above
    ~0.25 x P-wave).

    >>> scene_step_factor({"dt_factor": 0.5, "dt_damping": False}, 0.2)
    0.5
    >>> round(scene_step_factor({"dt_factor": 1.0, "dt_damping": True}, 0.2), 3)
    0.489
    """
    f = float(params["dt_factor"])
    if params.get("dt_damping"):
        f *= damped_step_factor(restitution)
    return min(f, bonded_cap) if bonded else f


def lowest_restitution(mset, names, wall_names=("steel",)):
    """Lowest restitution [-] over the contact pairs of materials ``names`` (walls with walls
    excluded: facets and walls do not touch each other)."""
    import itertools
    return min(mset.pair(a, b, "restitution")
               for a, b in itertools.combinations_with_replacement(names, 2)
               if not (a in wall_names and b in wall_names))


def dmt_pull_off(gamma, r1, r2=None):
    """Pull-off force 4 pi gamma R* [N] of YADE's DMT adhesion; r2=None for a flat wall [m]."""
    rstar = r1 if r2 is None else r1 * r2 / (r1 + r2)
    return 4.0 * math.pi * gamma * rstar


# ------------------------------------------------------------------ inside YADE only below

def create(O, mset, names, bonded=None, young_scale=1.0):
    """Append YADE materials for ``names`` to ``O.materials``; return ``{name: id}``.

    Parameters
    ----------
    O : the YADE Omega
    mset : MaterialSet
    names : material names (e.g. ``["soil_plough", "steel"]``)
    bonded : ``{name: (normal_strength [Pa], shear_strength [Pa])}`` -> CohFrictMat with bonds
        and moment law (rolling limit etaRoll = self-pair rolling friction). Never for steel.
    young_scale : multiply every Young's modulus [-] (1 = seed values; a numerical device only)
    """
    from yade.wrapper import FrictMat, CohFrictMat
    bonded = dict(bonded or {})
    ids = {}
    for name in names:
        m = mset.material(name)
        mu = mset.pair(name, name, "static_friction")
        kw = dict(young=m["young"] * young_scale, poisson=m["poisson"], density=m["density"],
                  frictionAngle=math.atan(mu), label=name)
        if name in bonded:
            if name == "steel":
                raise ValueError("steel cannot be bonded (a cohesive wall glues itself to the soil)")
            cn, cs = bonded[name]
            mat = CohFrictMat(isCohesive=True, normalCohesion=float(cn), shearCohesion=float(cs),
                              momentRotationLaw=True,
                              etaRoll=mset.pair(name, name, "rolling_friction"),
                              etaTwist=-1.0, alphaKr=2.0, alphaKtw=2.0, fragile=True, **kw)
        else:
            mat = FrictMat(**kw)
        ids[name] = O.materials.append(mat)
    return ids


def _estar(ma, mb):
    return 1.0 / ((1 - ma["poisson"] ** 2) / ma["young"] + (1 - mb["poisson"] ** 2) / mb["young"])


def pair_table(mset, ids, rolling=True, adhesion_scale=1.0, alpha_kr=1.0, wall_names=("steel",),
               young_scale=1.0, wall_surface_energy=0.0, adhesive_walls=None,
               adhesive_particles=None):
    """Per-pair numbers used by the engines: {(idA, idB): dict(en, mu, eta, kr, gamma)}.

    ``kr`` = alpha_kr * E* * R^3 [N m/rad] with R the pair's mean (sphere) radius (walls count as
    the particle's radius), 0 for a pair with mu_r = 0 (YADE's Mindlin law reads a zero moment
    limit as *unlimited*, so mu_r = 0 must mean no rolling stiffness); ``gamma`` = DMT gamma [J/m2] from the pair surface energy (JKR, 3/8),
    times adhesion_scale; a pair of a wall of ``adhesive_walls`` (default: every wall) and a
    particle of ``adhesive_particles`` (default: every particle) uses ``wall_surface_energy``
    [J/m2] instead, other wall pairs their data value.
    """
    adhesive_walls = tuple(wall_names if adhesive_walls is None else adhesive_walls)
    names = list(ids)
    adhesive_particles = tuple(n for n in names if n not in wall_names) \
        if adhesive_particles is None else tuple(adhesive_particles)
    out = {}
    for i, a in enumerate(names):
        for b in names[i:]:
            ma, mb = mset.material(a), mset.material(b)
            ma["young"] *= young_scale
            mb["young"] *= young_scale
            if a in wall_names and b in wall_names:
                radius = max(ma["radius"], mb["radius"])
            elif a in wall_names:
                radius = mb["radius"]
            elif b in wall_names:
                radius = ma["radius"]
            else:
                radius = 0.5 * (ma["radius"] + mb["radius"])
            wall = a in wall_names or b in wall_names
            if (a in adhesive_walls and b in adhesive_particles) or \
                    (b in adhesive_walls and a in adhesive_particles):
                se = wall_surface_energy
            elif wall:
                se = mset.pair(a, b, "surface_energy")
            else:
                se = mset.pair(a, b, "surface_energy") * adhesion_scale
            out[_key(ids[a], ids[b])] = dict(
                en=mset.pair(a, b, "restitution"),
                mu=mset.pair(a, b, "static_friction"),
                eta=mset.pair(a, b, "rolling_friction") if rolling else 0.0,
                # mu_r = 0 means no rolling moment: YADE reads maxBendPl = 0 as "no limit"
                kr=alpha_kr * _estar(ma, mb) * radius ** 3
                if (rolling and mset.pair(a, b, "rolling_friction") > 0) else 0.0,
                gamma=jkr_to_dmt_gamma(se),
                names=(a, b))
    return out


_ZERO = None


class PairFixer:
    """Callable for a PyRunner: sets per-pair rolling limit, rolling stiffness and DMT adhesion.

    YADE's Mindlin Ip2 takes ``eta``, ``krot`` and ``gamma`` as single global values; this sets each
    real Mindlin interaction's ``maxBendPl = eta_pair * R_mean``, ``kr = kr_pair`` and
    ``adhesionForce = 4 pi gamma_pair R*``. Between two calls a new contact carries the global
    (safe, smallest) values.

    Each call sets only the interactions made real since the previous call
    (``Interaction.iterMadeReal``): the values are constants of the pair and the laws do not
    change them, and a contact that comes back gets a new physics object and a new
    ``iterMadeReal``, so this is what setting every interaction on every call did (bitwise:
    tests/scenes/test_pair_fixer.py compares two runs) for less (measured: the all-interaction
    pass took 29 % of a shear run's wall time, 12.8 ms per call over 5,750 interactions; small
    heap and shear runs then ran 22-32 % faster, a study's PB heaps 5 %: docs/calibration.md).
    """

    def __init__(self, table):
        self.table = table
        self.calls = 0
        self.last_iter = -1          # O.iter at the previous call (-1: set every interaction)
        self.n_set = 0               # interactions set so far (for tests and timing)

    def state(self):
        """For a checkpoint (sim.checkpoint): after going back, the contacts made real since
        the checkpoint's step must be set again."""
        return (self.calls, self.last_iter, self.n_set)

    def restore(self, state):
        self.calls, self.last_iter, self.n_set = state

    def __call__(self):
        from yade import O
        global _ZERO
        if _ZERO is None:
            from yade import Vector3
            _ZERO = Vector3(0, 0, 0)
        table = self.table
        self.calls += 1
        since = self.last_iter
        self.last_iter = O.iter
        for i in O.interactions:
            # "<" and not "<=": one made real in the step of the previous call is set again
            # (harmless) rather than risk missing it if engines ran in another order
            if not i.isReal or i.iterMadeReal < since:
                continue
            self.n_set += 1
            b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
            t = table.get(_key(b1.material.id, b2.material.id))
            ph = i.phys
            if t is None or not hasattr(ph, "maxBendPl"):
                continue
            r1 = getattr(b1.shape, "radius", None)
            r2 = getattr(b2.shape, "radius", None)
            rs = [r for r in (r1, r2) if r]
            rmean = sum(rs) / len(rs)
            rstar = (r1 * r2 / (r1 + r2)) if (r1 and r2) else rs[0]
            ph.maxBendPl = t["eta"] * rmean
            ph.kr = t["kr"]
            if t["kr"] == 0.0:
                ph.momentBend = _ZERO
            if t["gamma"] > 0 or ph.adhesionForce > 0:
                ph.adhesionForce = 4.0 * math.pi * t["gamma"] * rstar


def contact_engines(mset, ids, rolling=True, adhesion=False, bonded=(), alpha_kr=1.0,
                    adhesion_scale=1.0, wall_surface_energy=0.0, fixer_period=10,
                    young_scale=1.0, wall_names=("steel",), bond_now=True, adhesive_walls=None,
                    adhesive_particles=None):
    """(InteractionLoop, [PyRunner...]) for spheres, facets and walls of the given materials.

    Parameters
    ----------
    mset, ids : the MaterialSet and ``{name: material id}`` from :func:`create`
    rolling : rolling resistance on (mechanism): moment law with per-pair mu_r [-]
    adhesion : DMT adhesion on (mechanism) with per-pair gamma = 3/8 surface energy [J/m2]
    bonded : names of materials created bonded (CohFrictMat); their self-pairs use the cohesive law
    alpha_kr : rolling stiffness factor [-], k_r = alpha_kr E* R^3
    adhesion_scale : multiplies every pair's surface energy [-] (1 = data values)
    wall_surface_energy : JKR-equivalent surface energy of particle-wall pairs [J/m2] (mechanism)
    wall_names : materials that are walls or facets (pair radius = the particle's)
    adhesive_walls : the walls that get ``wall_surface_energy`` (default: all of ``wall_names``)
    adhesive_particles : the particle materials that stick to them (default: every non-wall)
    fixer_period : iterations between PairFixer passes [-]
    bond_now : bond the touching contacts of bonded materials at the first step (else set
        ``O.engines`` InteractionLoop's Ip2 labelled ``cohIp2``: ``cohIp2.setCohesionNow = True``
        when the bonds should form, e.g. after consolidation)

    The global Ip2 values (for a contact younger than one fixer period) are those of the first
    material of ``ids`` with itself (rolling limit, adhesion) and the smallest rolling stiffness.
    """
    from yade.wrapper import (InteractionLoop, Ig2_Sphere_Sphere_ScGeom6D, Ig2_Facet_Sphere_ScGeom6D,
                              Ig2_Wall_Sphere_ScGeom, Ip2_FrictMat_FrictMat_MindlinPhys,
                              Law2_ScGeom_MindlinPhys_Mindlin, MatchMaker, PyRunner,
                              Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                              Law2_ScGeom6D_CohFrictPhys_CohesionMoment)
    table = pair_table(mset, ids, rolling, adhesion_scale if adhesion else 0.0, alpha_kr,
                       wall_names, young_scale, wall_surface_energy, adhesive_walls,
                       adhesive_particles)
    en = tuple((a, b, t["en"]) for (a, b), t in table.items())
    fr = tuple((a, b, math.atan(t["mu"])) for (a, b), t in table.items())
    etas = [t["eta"] for t in table.values()]
    krs = [t["kr"] for t in table.values()
           if not (t["names"][0] in wall_names and t["names"][1] in wall_names)]
    # a pair without rolling resistance (kr 0) is set by the fixer; it must not zero the global
    krs = [k for k in krs if k > 0] or krs
    gammas = [t["gamma"] for t in table.values()]
    uniform = len(set(etas)) <= 1 and len(set(krs)) <= 1 and len(set(gammas)) <= 1
    # global values (used by a new contact until the next PairFixer pass): the rolling limit and
    # adhesion of the dominant pair (first material with itself), the smallest (safe) stiffness
    first = list(ids.values())[0]
    dom = table[(first, first)]
    ip2 = Ip2_FrictMat_FrictMat_MindlinPhys(
        en=MatchMaker(matches=en, algo="avg"), es=MatchMaker(matches=en, algo="avg"),
        frictAngle=MatchMaker(matches=fr, algo="avg"),
        eta=dom["eta"] if rolling else 0.0, krot=min(krs) if (rolling and krs) else 0.0,
        gamma=dom["gamma"] if adhesion else 0.0)
    ip2s = [ip2]
    law2s = [Law2_ScGeom_MindlinPhys_Mindlin(includeMoment=bool(rolling),
                                            includeAdhesion=bool(adhesion or wall_surface_energy > 0))]
    if bonded:
        ip2s.insert(0, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(
            setCohesionNow=bool(bond_now), setCohesionOnNewContacts=False,
            frictAngle=MatchMaker(matches=fr, algo="avg"), label="cohIp2"))
        law2s.insert(0, Law2_ScGeom6D_CohFrictPhys_CohesionMoment(
            always_use_moment_law=True, useIncrementalForm=True, label="cohLaw"))
    loop = InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(), Ig2_Facet_Sphere_ScGeom6D(),
                            Ig2_Wall_Sphere_ScGeom()], ip2s, law2s)
    extra = []
    if not uniform:
        fixer = PairFixer(table)
        import builtins
        builtins._paddydem_pair_fixer = fixer
        extra.append(PyRunner(command="_paddydem_pair_fixer()", iterPeriod=int(fixer_period),
                              label="pairFixer"))
    return loop, extra


def integrator(damping, gravity=None):
    """The scenes' NewtonIntegrator: gravity [m/s2] along -z (default ``packing.GRAVITY``, the
    settling's) and Cundall's non-viscous damping ``damping`` [-] (the mechanism
    ``local_damping`` / ``newton_damping``; 0 = none) on the contact forces only (``dampGravity=False``: a free grain falls at g, a bouncing one loses
    energy at each contact; tested in ``tests/scenes/test_mechanism_switches.py``)."""
    from yade.wrapper import NewtonIntegrator
    from paddydem.sim.packing import GRAVITY
    g = GRAVITY if gravity is None else gravity
    return NewtonIntegrator(damping=damping, gravity=(0, 0, -g), dampGravity=False)


def install(O, mset, names, engines_before, engines_after, bonded=None, **kw):
    """Create materials and set ``O.engines = before + [loop] + after + fixer``; return ids.

    ``engines_before`` typically ``[ForceResetter(), InsertionSortCollider([...])]`` and
    ``engines_after`` ``[integrator(damping)]``; ``kw`` go to :func:`contact_engines`.
    """
    ids = create(O, mset, names, bonded=bonded, young_scale=kw.get("young_scale", 1.0))
    loop, extra = contact_engines(mset, ids, bonded=tuple(bonded or ()), **kw)
    O.engines = list(engines_before) + [loop] + list(engines_after) + extra
    return ids
