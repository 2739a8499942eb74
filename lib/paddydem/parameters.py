"""Scene parameters: one declared list per scene, the single source of defaults, units and ranges.

Every YADE scene (``paddydem.sim.scenes.<name>``) takes its parameters from the list declared in
the plain module ``paddydem.specs.<name>`` (``PARAMS``). That list is used three times:

* by :mod:`paddydem.tables` to validate a yade-batch table *before* it is handed to yade-batch
  (which evaluates cells as Python: we never do);
* by the job script, as the defaults of ``yade.utils.readParamsFromTable``;
* in every run record, so that a record holds all values, given or defaulted.

A parameter flagged ``mechanism=True`` switches a physical mechanism on (cohesion, rolling
resistance, plough pan, blade adhesion, straw bending, ...): its zero value is the plain model,
so the diagnosis can add physics by moving one number away from zero.

Values are SI inside the code; ``unit`` says which SI unit ([-] for dimensionless).
"""
from dataclasses import dataclass, field
import importlib
import math

KINDS = ("float", "int", "str", "bool")


@dataclass(frozen=True)
class Param:
    """One scene parameter.

    Attributes
    ----------
    name : column name in tables (a Python identifier)
    default : value used when the table has no such column
    unit : SI unit in brackets style, e.g. 'Pa', 'kg/m3', '-' (dimensionless)
    lo, hi : allowed closed range (None = unbounded on that side); for 'str' unused
    doc : one line of meaning
    source : where the default comes from (seed table number, cited measurement, or 'numerical')
    kind : 'float' | 'int' | 'str' | 'bool'
    choices : allowed values for 'str' parameters (empty = any safe token)
    mechanism : True if zero (or False/'none') is the plain model and non-zero adds a mechanism
    required : must appear as a column in study tables (e.g. 'seed', so every run's seed is explicit)
    """
    name: str
    default: object
    unit: str = "-"
    lo: float = None
    hi: float = None
    doc: str = ""
    source: str = ""
    kind: str = "float"
    choices: tuple = field(default_factory=tuple)
    mechanism: bool = False
    required: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"parameter {self.name}: kind {self.kind!r} not in {KINDS}")
        problem = self.check(self.default)
        if problem:
            raise ValueError(f"parameter {self.name}: default {self.default!r} {problem}")

    def range_text(self):
        """Human-readable allowed range, used in error messages."""
        if self.kind == "str":
            return "one of " + ", ".join(self.choices) if self.choices else "a quoted token [A-Za-z0-9_.-]"
        if self.kind == "bool":
            return "True/False (or 1/0)"
        lo = "-inf" if self.lo is None else repr(self.lo)
        hi = "inf" if self.hi is None else repr(self.hi)
        return f"[{lo}, {hi}] {self.unit}"

    def check(self, value):
        """Return None if ``value`` (already typed) is allowed, else a short reason."""
        if self.kind == "str":
            if not isinstance(value, str):
                return "is not a string"
            if self.choices and value not in self.choices:
                return f"is not {self.range_text()}"
            return None
        if self.kind == "bool":
            return None if isinstance(value, bool) or value in (0, 1) else "is not True/False"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return "is not a number"
        if self.kind == "int" and not float(value).is_integer():
            return "is not an integer"
        if not math.isfinite(float(value)):
            return "is not finite"
        if (self.lo is not None and value < self.lo) or (self.hi is not None and value > self.hi):
            return f"is outside {self.range_text()}"
        return None


# every scene has these: the seed drives packing generation and any random placement
COMMON = [
    Param("seed", 1, "-", 0, 2**31 - 1, "random seed of packing and placements", "numerical",
          kind="int", required=True),
    Param("threads", 1, "-", 1, 64, "OpenMP threads inside the job (yade-batch --job-threads)",
          "numerical", kind="int"),
]


class UnknownScene(KeyError):
    """A scene name with no ``paddydem.specs`` module (a user's typo, not a bug)."""


def _spec(scene):
    name = f"paddydem.specs.{scene}"
    if not str(scene).isidentifier():
        raise UnknownScene(f"unknown scene {scene!r} (scene names are Python identifiers)")
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name != name:
            raise                   # the module exists and an import inside it failed: a bug
        raise UnknownScene(f"unknown scene {scene!r} (no module {name})") from exc


def scene_params(scene):
    """Ordered dict name -> Param for a scene (COMMON first, then ``paddydem.specs.<scene>.PARAMS``)."""
    out = {}
    for p in COMMON + list(_spec(scene).PARAMS):
        if p.name in out:
            raise ValueError(f"scene {scene}: parameter {p.name} declared twice")
        out[p.name] = p
    return out


def packing_params(scene):
    """The parameters that choose a scene's cached packing (``paddydem.specs.<scene>.PACKING_PARAMS``;
    empty for a scene without one).

    >>> packing_params("shear")[:2], packing_params("drop")
    (('seed', 'r_mean'), ())
    """
    return tuple(getattr(_spec(scene), "PACKING_PARAMS", ()))


def relative_cost(scene, row, given=None):
    """A run's expected wall time relative to the other runs of its study [arbitrary units]:
    ``paddydem.specs.<scene>.relative_cost(row, given)`` (``given``: the columns its table sets),
    or 1.0 for a scene without an estimate (all runs alike). Only the order matters: the batch
    starts the longest runs first (:func:`paddydem.batch.longest_first`).

    >>> relative_cost("drop", {})
    1.0
    """
    fn = getattr(_spec(scene), "relative_cost", None)
    return 1.0 if fn is None else float(fn(row, set(given if given is not None else row)))


def presets(scene, row, given=None):
    """{name: value} of the profile presets a run of ``scene`` runs with (``row``: every
    parameter, defaults filled in; ``given``: the columns its table sets, which win over a
    preset): ``paddydem.specs.<scene>.PROFILES[row['profile']]`` through its ``with_presets``.
    Empty for a scene without profiles. The scene records these as ``eff.<name>`` results.

    >>> presets("drop", {"seed": 1})
    {}
    >>> full = defaults("tillage")
    >>> presets("tillage", dict(full, profile="smoke"))["length"]
    0.6
    >>> presets("tillage", dict(full, profile="smoke", length=1.0), {"length"})["length"]
    1.0
    """
    spec = _spec(scene)
    profiles, apply = getattr(spec, "PROFILES", None), getattr(spec, "with_presets", None)
    if not profiles or apply is None:
        return {}
    eff = apply(row, set(given if given is not None else ()))
    return {k: eff[k] for k in profiles.get(row.get("profile"), {})}


def row_problems(scene, values):
    """Problems that involve several parameters of one run (``values``: every parameter, defaults
    filled in), from ``paddydem.specs.<scene>.check_row(values)``: a list of (name, reason) pairs,
    empty when the run is fine or the scene declares no such rule."""
    fn = getattr(_spec(scene), "check_row", None)
    return [] if fn is None else list(fn(values))


def defaults(scene):
    """name -> default value for every parameter of a scene."""
    return {name: p.default for name, p in scene_params(scene).items()}


def mechanisms(scene):
    """Parameters of a scene that switch a physical mechanism on (zero = plain model)."""
    return {name: p for name, p in scene_params(scene).items() if p.mechanism}


def validate_values(scene, values, where="parameters"):
    """Check typed values against a scene's declaration; return the full dict (defaults filled in).

    Raises ValueError with one line per problem, each naming ``where``, the name and the range.
    """
    spec = scene_params(scene)
    problems = []
    for name in values:
        if name not in spec:
            problems.append(f"{where}: unknown parameter '{name}' for scene {scene} "
                            f"(known: {', '.join(spec)})")
    for name, p in spec.items():
        if name in values:
            reason = p.check(values[name])
            if reason:
                problems.append(f"{where}: parameter '{name}' = {values[name]!r} {reason}")
    if problems:
        raise ValueError("\n".join(problems))
    full = defaults(scene)
    full.update(values)
    bad = row_problems(scene, full)
    if bad:
        raise ValueError("\n".join(f"{where}: parameter '{n}' = {full[n]!r} {why}" for n, why in bad))
    return full


def describe(scene):
    """Markdown table of a scene's parameters (README and `scripts/list_params.py`)."""
    rows = ["| name | default | unit | range | mechanism | meaning | source |",
            "|---|---|---|---|---|---|---|"]
    for p in scene_params(scene).values():
        rows.append(f"| {p.name} | {p.default!r} | {p.unit} | {p.range_text()} | "
                    f"{'yes' if p.mechanism else ''} | {p.doc} | {p.source} |")
    return "\n".join(rows)
