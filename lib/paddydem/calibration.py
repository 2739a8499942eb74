"""Plain-Python study logic of the calibration: Mohr-Coulomb fits, seed statistics, targets.

No YADE; numpy not required (usable on either side).
"""
import json
import math

from paddydem import heap, paths

__all__ = ["mohr_coulomb", "seed_summary", "load_targets", "percent_error", "next_root_step",
           "log_interpolate_root", "pooled_line", "next_pooled_step", "refine_order",
           "steepest_path_stop"]


def mohr_coulomb(sigmas, taus):
    """Least-squares Mohr-Coulomb line tau = c + sigma tan(phi).

    Parameters
    ----------
    sigmas : normal stresses [Pa]
    taus : shear strengths [Pa] (peak or steady) at those stresses

    Returns
    -------
    dict: ``c_Pa`` (intercept, cohesion), ``tan_phi`` [-], ``phi_deg`` [deg], ``r2`` [-]
    """
    a, b, r2 = heap.linear_fit(list(sigmas), list(taus))
    return {"c_Pa": a, "tan_phi": b, "phi_deg": math.degrees(math.atan(b)), "r2": r2}


def seed_summary(values):
    """Mean, 95 % CI half width (Student t), std and n of per-seed results."""
    m, half, sd = heap.mean_ci(list(values))
    return {"mean": m, "ci95": half, "std": sd, "n": len(values)}


def percent_error(value, target):
    """Signed relative error [%] of value versus target."""
    return 100.0 * (value - target) / target


def next_root_step(points, target, slope, guard=0.1, max_step=None):
    """Next value of one factor in the search for ``response(x) = target``.

    The response is a seed mean of DEM runs: monotone on the whole but jagged on the scale of a
    small tolerance, so an unguarded secant can jump far or oscillate. The rule:

    * once the points bracket the target (one below, one above), false position between the
      nearest bracket, kept ``guard`` x its width away from either end so that the bracket
      shrinks every round (it converges on a crossing even where the response is jagged);
    * otherwise a step from the last point along the least-squares slope of all the points when
      that has the sign of ``slope`` (the fitted model's), at most ``max_step`` long (the model
      is trusted about as far as its design reaches); when the points say the response goes the
      other way, None: the knob does not act as the model says, and the caller hands over to
      another.

    Parameters
    ----------
    points : [(x, y), ...] evaluated so far for this factor, in order (x in natural units, y the
        response, e.g. the seed-mean angle [deg])
    target : the wanted response
    slope : the model's dy/dx at the start [response per natural unit], not 0
    guard : smallest distance to a bracket end, as a fraction of the bracket width [-]
    max_step : longest step without a bracket [natural units], None = unlimited

    Returns
    -------
    float : the next x (unclipped; the caller applies the factor's bounds), or None (see above)

    >>> next_root_step([(1.0, 20.0)], 26.0, 3.0)        # no bracket, model slope: 1 + 6/3
    3.0
    >>> next_root_step([(1.0, 20.0), (3.0, 30.0)], 26.0, 3.0)   # bracket: false position
    2.2
    >>> next_root_step([(1.0, 20.0), (3.0, 30.0), (1.1, 29.0)], 26.0, 3.0)   # nearest bracket
    1.066666666667
    >>> next_root_step([(1.0, 20.0), (1.1, 29.0)], 20.1, 3.0)   # guarded: 0.1 x width from an end
    1.01
    >>> next_root_step([(1.0, 24.0), (2.0, 23.0)], 26.0, 3.0) is None   # contradicted
    True
    >>> next_root_step([(1.0, 20.0)], 26.0, 3.0, max_step=0.5)            # trust region
    1.5
    """
    if slope == 0:
        raise ValueError("slope must not be 0")
    below = [(x, y) for x, y in points if y < target]
    above = [(x, y) for x, y in points if y > target]
    if below and above:
        # the nearest bracket: the pair (one each side) closest in x
        xa, ya, xb, yb = min(((a[0], a[1], b[0], b[1]) for a in below for b in above),
                             key=lambda q: abs(q[2] - q[0]))
        w = xb - xa
        if w == 0:
            return xa
        x = xa + (target - ya) * w / (yb - ya)
        lo, hi = sorted((xa + guard * w, xb - guard * w))
        return round(min(max(x, lo), hi), 12)
    x0, y0 = points[-1]
    if len(points) >= 2 and len({x for x, _ in points}) >= 2:
        n = len(points)
        mx = sum(x for x, _ in points) / n
        my = sum(y for _, y in points) / n
        ls = (sum((x - mx) * (y - my) for x, y in points) /
              sum((x - mx) ** 2 for x, _ in points))
        if ls * slope <= 0:
            return None
        slope = ls
    step = (target - y0) / slope
    if max_step is not None and abs(step) > max_step:
        step = math.copysign(max_step, step)
    return round(x0 + step, 12)


def pooled_line(xs, ys, target):
    """Straight line through every run of a refinement, and where it meets the target.

    One refinement round is a seed mean of a few runs, so its 95 % CI is wide (+-2 deg for four
    807-sphere heaps); the rounds together hold many runs near the solution. This pools them:
    least squares ``y = a + b x`` over the single runs (not the round means), the knob value
    where the line meets the target, and the line's mean response at every round's x with its
    95 % CI (Student t, n - 2 degrees of freedom). It assumes the response is straight over the
    rounds' span (they lie inside one BBD half range).

    Parameters
    ----------
    xs : knob value of every run [natural units] (>= 3 runs on >= 2 distinct values)
    ys : response of every run (e.g. heap angle [deg])
    target : the wanted response

    Returns
    -------
    dict: ``intercept``, ``slope`` [response per unit], ``n`` runs, ``residual_sd``,
    ``x_target`` (None where the slope is 0), ``x_target_se`` (delta method; how far the
    root is known), ``mean_at(x)`` -> (line value, 95 % CI half width) as a function

    >>> xs = [1, 1, 2, 2, 3, 3]
    >>> ys = [10.5, 9.5, 12.5, 11.5, 14.5, 13.5]     # y = 8 + 2 x +- 0.5
    >>> fit = pooled_line(xs, ys, 13.0)
    >>> round(fit["slope"], 6), round(fit["intercept"], 6), round(fit["x_target"], 6)
    (2.0, 8.0, 2.5)
    >>> m, half = fit["mean_at"](2.0)
    >>> round(m, 6), round(half, 3)     # t(4) 2.776 x sd sqrt(1.5 / 4) / sqrt(6), at the mean x
    (12.0, 0.694)
    """
    n = len(xs)
    if n != len(ys) or n < 3 or len(set(xs)) < 2:
        raise ValueError("pooled_line needs >= 3 runs on >= 2 distinct knob values")
    a, b, _ = heap.linear_fit(list(xs), list(ys))
    mx = sum(xs) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sd = math.sqrt(sum((y - a - b * x) ** 2 for x, y in zip(xs, ys)) / (n - 2))
    t = heap.t975(n - 2)

    def mean_at(x):
        return a + b * x, t * sd * math.sqrt(1.0 / n + (x - mx) ** 2 / sxx)
    if b == 0:
        x_t = se = None
    else:
        x_t = (target - a) / b
        # delta method: var(x_t) = var(line at x_t) / b^2 + (x_t - mx)^2 var(b) / b^2
        se = sd / abs(b) * math.sqrt(1.0 / n + (x_t - mx) ** 2 / sxx)
    return {"intercept": a, "slope": b, "n": n, "residual_sd": sd, "x_target": x_t,
            "x_target_se": se, "mean_at": mean_at}


def log_interpolate_root(xs, ys, target):
    """x > 0 where the piecewise-linear curve of y over log(x) crosses ``target``; None if no
    pair of neighbouring points brackets it.

    For a response measured on a geometric grid (bond strengths 60 kPa, 300 kPa, 1 MPa, ...).
    The first crossing in ascending x is returned.

    >>> round(log_interpolate_root([1e4, 1e5, 1e6], [10.0, 20.0, 30.0], 25.0))
    316228
    >>> log_interpolate_root([1e4, 1e5], [10.0, 20.0], 40.0) is None
    True
    """
    pts = sorted(zip(xs, ys))
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= 0 or x1 <= 0:
            raise ValueError("log_interpolate_root: x must be > 0")
        if (y0 - target) * (y1 - target) <= 0 and y0 != y1:
            t = (target - y0) / (y1 - y0)
            return math.exp(math.log(x0) + t * (math.log(x1) - math.log(x0)))
    return None


#: the range a target angle of repose may take [deg] (a heap stands between flat and vertical;
#: below 5 deg no soil heaps, and an angle in radians lands there: 37.13 deg is 0.648 rad)
ANGLE_RANGE_DEG = (5.0, 90.0)


def check_angle_target(angle, where="--target-angle"):
    """The target angle [deg] if it lies strictly inside :data:`ANGLE_RANGE_DEG`, else a
    one-line ValueError naming ``where``.

    >>> check_angle_target(95.0)
    Traceback (most recent call last):
    ...
    ValueError: --target-angle 95 deg: outside the allowed range (5, 90) deg
    >>> check_angle_target(0.648)
    Traceback (most recent call last):
    ...
    ValueError: --target-angle 0.648 deg: outside the allowed range (5, 90) deg (in radians? 0.648 rad is 37.13 deg)
    """
    lo, hi = ANGLE_RANGE_DEG
    if isinstance(angle, bool) or not isinstance(angle, (int, float)):
        raise ValueError(f"{where} {angle!r}: not a number of degrees in ({lo:g}, {hi:g})")
    try:
        angle = float(angle)                 # a JSON integer of 400 digits overflows here
    except OverflowError:
        raise ValueError(f"{where}: {str(angle)[:12]}...: not a number of degrees in "
                         f"({lo:g}, {hi:g})") from None
    if not (math.isfinite(angle) and lo < angle < hi):
        rad = (f" (in radians? {angle:g} rad is {math.degrees(angle):.2f} deg)"
               if 0 < angle < math.pi / 2 and lo < math.degrees(angle) < hi else "")
        raise ValueError(f"{where} {angle:g} deg: outside the allowed range ({lo:g}, {hi:g}) deg{rad}")
    return angle


#: the ratio target shear stress / normal stress a soil's direct shear may give [-]: from a
#: loose sand at 1 deg short of frictionless to a strongly cohesive soil at low stress
SHEAR_RATIO_RANGE = (0.02, 10.0)
#: friction angle of the targets' Mohr-Coulomb line below which they are a soil's [deg]
MAX_FRICTION_ANGLE_DEG = 60.0


def check_shear_targets(targets, where="--target-shear", sigma_range=None):
    """{normal stress [Pa]: target shear stress [Pa]} (or (stress, target) pairs) checked: at
    least two stresses (a Mohr-Coulomb line), each stress inside ``sigma_range`` (by default the
    shear scene's servo range, ``specs/shear.py`` normal_stress), each target > 0 and within
    :data:`SHEAR_RATIO_RANGE` of its stress, the targets not falling as the stress rises, and
    their Mohr-Coulomb friction angle below :data:`MAX_FRICTION_ANGLE_DEG`. Returns it with
    float keys, sorted; raises a one-line ValueError naming ``where``.

    >>> check_shear_targets({50e3: 59.0, 100e3: 85.0})
    Traceback (most recent call last):
    ...
    ValueError: --target-shear: the target at 50000 Pa is 59 Pa, 0.00118 x the normal stress; allowed 0.02-10 x (both in Pa?)

    >>> check_shear_targets({"50000": 59210.0, "100000": 85361.0})
    {50000.0: 59210.0, 100000.0: 85361.0}
    >>> check_shear_targets({50e3: -1.0, 100e3: 85e3})
    Traceback (most recent call last):
    ...
    ValueError: --target-shear: the target at 50000 Pa is -1 Pa; it must be > 0
    """
    if sigma_range is None:
        from paddydem import parameters
        p = parameters.scene_params("shear")["normal_stress"]
        sigma_range = (p.lo, p.hi)
    out = {}
    # pairs as well as a mapping: a text's doubled stress must reach the check below
    for k, v in (targets.items() if isinstance(targets, dict) else targets):
        try:
            sigma, tau = float(k), float(v)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"{where}: {k!r}: {v!r} is not a number pair [Pa]") from None
        if not math.isfinite(sigma) or not sigma_range[0] <= sigma <= sigma_range[1]:
            raise ValueError(f"{where}: normal stress {sigma:g} Pa outside the allowed range "
                             f"[{sigma_range[0]:g}, {sigma_range[1]:g}] Pa")
        if not math.isfinite(tau) or tau <= 0:
            raise ValueError(f"{where}: the target at {sigma:g} Pa is {tau:g} Pa; it must be > 0")
        if sigma in out:
            raise ValueError(f"{where}: normal stress {sigma:g} Pa given twice")
        out[sigma] = tau
    if len(out) < 2:
        raise ValueError(f"{where}: {len(out)} normal stress(es); at least 2 are needed (a "
                         "Mohr-Coulomb line)")
    out = dict(sorted(out.items()))
    lo, hi = SHEAR_RATIO_RANGE
    for sigma, tau in out.items():
        # a kPa target among Pa stresses (59 for 59e3) reads as a soil of 0.07 deg friction
        if not lo <= tau / sigma <= hi:
            raise ValueError(f"{where}: the target at {sigma:g} Pa is {tau:g} Pa, {tau / sigma:.3g} "
                             f"x the normal stress; allowed {lo:g}-{hi:g} x (both in Pa?)")
    taus = list(out.values())
    if any(b < a for a, b in zip(taus, taus[1:])):
        raise ValueError(f"{where}: the targets fall as the normal stress rises "
                         f"({', '.join(f'{t:g}' for t in taus)} Pa): a strength rises or stays")
    mc = mohr_coulomb(list(out), taus)
    if mc["phi_deg"] >= MAX_FRICTION_ANGLE_DEG:
        raise ValueError(f"{where}: the targets' Mohr-Coulomb line has a friction angle of "
                         f"{mc['phi_deg']:.1f} deg; allowed below {MAX_FRICTION_ANGLE_DEG:g} deg")
    # a soil's cohesion is >= 0; a measured line may cross a little below (its scatter)
    if mc["c_Pa"] < -0.05 * max(taus):
        raise ValueError(f"{where}: the targets' Mohr-Coulomb line has a cohesion of "
                         f"{mc['c_Pa']:.4g} Pa; a soil's is >= 0 (allowed down to -5 % of the "
                         "largest target, for scatter)")
    return out


def off_line_warning(targets, r2_min=0.9):
    """A warning (text) when three or more shear targets {normal stress: shear stress} [Pa]
    lie off a Mohr-Coulomb line (R2 below ``r2_min``), else None. A curved envelope is a soil's
    right, but the calibration's knobs move a straight line: it cannot meet them all.

    >>> off_line_warning({50e3: 60e3, 100e3: 62e3, 150e3: 120e3})
    "the shear targets lie off a Mohr-Coulomb line (R2 0.775): the calibration's straight line cannot meet them all"
    >>> off_line_warning({50e3: 59e3, 100e3: 85e3, 150e3: 111e3}) is None
    True
    """
    if targets is None or len(targets) < 3:
        return None
    r2 = mohr_coulomb(list(targets), list(targets.values()))["r2"]
    if r2 >= r2_min:
        return None
    return (f"the shear targets lie off a Mohr-Coulomb line (R2 {r2:.3f}): the calibration's "
            "straight line cannot meet them all")


def parse_shear_targets(text):
    """``'sigma:tau,sigma:tau,...'`` [Pa] (the command line's --target-shear) -> checked dict.

    >>> parse_shear_targets("50e3:59e3,100e3:85e3,150e3:111e3")[150e3]
    111000.0
    >>> parse_shear_targets("50e3:60e3,100e3")
    Traceback (most recent call last):
    ...
    ValueError: --target-shear '50e3:60e3,100e3': expected sigma:tau pairs [Pa] separated by commas, e.g. 50e3:59e3,100e3:85e3
    """
    pairs = []
    for part in text.split(","):
        bits = part.split(":")
        if len(bits) != 2:
            raise ValueError(f"--target-shear {text!r}: expected sigma:tau pairs [Pa] separated "
                             "by commas, e.g. 50e3:59e3,100e3:85e3")
        pairs.append(bits)
    out = []
    for s, t in pairs:
        try:
            out.append((float(s), float(t)))
        except ValueError:
            raise ValueError(f"--target-shear {text!r}: {s.strip()}:{t.strip()} is not a pair of "
                             "numbers [Pa]") from None
    return check_shear_targets(out)


def lift_protocol(lift_speed, profile_lift_speed):
    """The end of a calibration's study and screening names for its heap protocol: ``''`` at
    the profile's lifting speed [m/s] (or none given), else ``'_lift<v>'``.

    >>> lift_protocol(0.025, 0.05), lift_protocol(0.05, 0.05)
    ('_lift0p025', '')
    """
    if lift_speed is None or lift_speed == profile_lift_speed:
        return ""
    return f"_lift{lift_speed:g}".replace(".", "p")


#: the repository's targets (a study may give its own file, ``--targets``)
TARGETS_FILE = paths.TARGETS / "calibration_targets.json"


def _no_duplicate_keys(pairs):
    keys = [k for k, _ in pairs]
    for k in keys:
        if keys.count(k) > 1:
            raise ValueError(f"key {k!r} given twice")
    return dict(pairs)


def load_targets(path=None, shear=True, angle=True):
    """Targets of the calibration (``path``, default :data:`TARGETS_FILE`): dict name -> value,
    the angle and the shear targets checked (:func:`check_angle_target`,
    :func:`check_shear_targets`; errors name the file and the field). ``shear`` False: a file
    without ``direct_shear`` is accepted (an angle-only calibration); ``angle`` False: one
    without ``angle_of_repose_deg`` is (the angle given on the command line); a section that is
    there is checked all the same. A key outside the layout is refused (keys starting with '_'
    are notes). A key given twice in one object, or a target that is not a JSON
    number, is refused (a JSON reader would keep the last or convert it silently)."""
    p = path or TARGETS_FILE
    try:
        with open(p, encoding="utf-8-sig") as fh:
            data = json.load(fh, object_pairs_hook=_no_duplicate_keys)
    except OSError as exc:
        raise ValueError(f"{p}: cannot read ({exc.strerror or exc})") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{p}: not JSON ({exc})") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start}): save it as "
                         "UTF-8") from None
    except ValueError as exc:
        raise ValueError(f"{p}: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{p}: must hold a JSON object (angle_of_repose_deg, direct_shear)")
    # a key outside the layout is a misspelling or a setting the study would not read (a lift
    # speed, a unit for the whole section): refused, so that nothing is silently ignored
    layout = {"": {"angle_of_repose_deg", "direct_shear"},
              "angle_of_repose_deg": {"value", "unit", "source"},
              "direct_shear": {"targets_Pa", "source", "cohesion_Pa", "friction_angle_deg"},
              "direct_shear.cohesion_Pa": {"value", "unit"},
              "direct_shear.friction_angle_deg": {"value", "unit"}}
    for where_, allowed in layout.items():
        node = data
        for k in where_.split(".") if where_ else []:
            node = node.get(k) if isinstance(node, dict) else None
        if not isinstance(node, dict):
            continue
        extra = [k for k in node if k not in allowed and not str(k).startswith("_")]
        if extra:
            raise ValueError(f"{p}: {(where_ + '.') if where_ else ''}{extra[0]}: not a field of "
                             f"the targets layout (allowed: {', '.join(sorted(allowed))}; "
                             "notes in keys starting with '_')")

    def field(*keys):
        node = data
        for i, k in enumerate(keys):
            if not isinstance(node, dict) or k not in node:
                raise ValueError(f"{p}: no field {'.'.join(keys[:i + 1])}")
            node = node[k]
        return node

    def unit(keys, expected):
        u = field(*keys, "unit")
        if u != expected:
            raise ValueError(f"{p}: {'.'.join(keys)}.unit {u!r}: must be {expected!r}")

    def source(*keys):
        text = field(*keys, "source")
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"{p}: {'.'.join(keys)}.source: a citation of the measurement "
                             "is needed")

    if angle or "angle_of_repose_deg" in data:
        check_angle_target(field("angle_of_repose_deg", "value"),
                           where=f"{p}: angle_of_repose_deg.value")
        unit(("angle_of_repose_deg",), "deg")
        source("angle_of_repose_deg")
    if not shear and "direct_shear" not in data:
        return data
    if "direct_shear" not in data:
        raise ValueError(f"{p}: no field direct_shear (an angle-only calibration: --skip-shear)")
    shear = field("direct_shear", "targets_Pa")
    if not isinstance(shear, dict):
        raise ValueError(f"{p}: direct_shear.targets_Pa must map normal stress [Pa] to target "
                         "shear stress [Pa]")
    for sigma, tau in shear.items():
        if isinstance(tau, bool) or not isinstance(tau, (int, float)):
            raise ValueError(f"{p}: direct_shear.targets_Pa[{sigma!r}] = {tau!r}: must be a "
                             "number [Pa]")
    shear = check_shear_targets(shear, where=f"{p}: direct_shear.targets_Pa")
    source("direct_shear")
    # the cited cohesion and friction angle, where given, must be the line the targets lie on
    if "cohesion_Pa" in data["direct_shear"] or "friction_angle_deg" in data["direct_shear"]:
        unit(("direct_shear", "cohesion_Pa"), "Pa")
        unit(("direct_shear", "friction_angle_deg"), "deg")
        c, phi = field("direct_shear", "cohesion_Pa", "value"), field("direct_shear", "friction_angle_deg", "value")
        for name, v, lo, hi in (("cohesion_Pa", c, 0.0, 1e7),
                                ("friction_angle_deg", phi, 0.0, MAX_FRICTION_ANGLE_DEG)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
                raise ValueError(f"{p}: direct_shear.{name}.value {v!r}: must be a number in "
                                 f"[{lo:g}, {hi:g}]")
        for sigma, tau in shear.items():
            line = c + sigma * math.tan(math.radians(phi))
            if abs(tau - line) > 0.01 * line:
                raise ValueError(f"{p}: direct_shear.targets_Pa at {sigma:g} Pa is {tau:g} Pa, "
                                 f"but cohesion_Pa and friction_angle_deg give {line:.0f} Pa "
                                 "(allowed 1 % apart)")
    return data


def next_pooled_step(xs, ys, target, slope, x_last=None, max_step=None, t_min=2.0,
                     slope_sd_frac=0.5):
    """Next value of one factor in a noisy root search, from every run so far (not round means).

    A line through the runs' centroid whose slope combines the model's ``slope`` (a prior of
    relative sd ``slope_sd_frac``) with the runs' least-squares slope (weighted by its standard
    error): the runs take over as they span more of x. The next x is where that line meets
    ``target``, at most ``max_step`` from ``x_last`` (the last round's x; default the last
    run's). Where the runs identify a slope of the other sign (``|t| >= t_min``), None: the
    knob does not act as the model says, and the caller hands over to another. Unlike a secant
    or a bracket on
    round means, it does not chase one round's noise: each round moves the estimate of the root
    by less as the runs pile up (a stochastic-approximation step).

    Parameters
    ----------
    xs, ys : every run's factor value [natural units] and response (e.g. heap angle [deg])
    target : the wanted response
    slope : the model's dy/dx [response per natural unit], not 0
    x_last : where the step starts [natural units]
    max_step : longest step [natural units], None = unlimited
    t_min : |slope / se| of a runs' slope against the model's that gives the knob up [-]
    slope_sd_frac : the model slope's relative sd as a prior [-] (0.5: on synthetic refinements
        with the standard heap's scatter, 0.3-1 did about as well; tests/unit/
        test_calibration_refine.py)

    Returns
    -------
    float : the next x (unclipped; the caller applies the factor's bounds), or None (see above)

    >>> next_pooled_step([1, 1], [20.0, 22.0], 26.0, 2.5)           # one x: the model slope
    3.0
    >>> xs = [1, 1, 3, 3]; ys = [19.9, 20.1, 25.9, 26.1]    # the runs' 3 per unit outweighs 2
    >>> round(next_pooled_step(xs, ys, 29.0, 2.0), 2)
    4.0
    >>> next_pooled_step([1, 1, 2, 2], [20, 26, 26, 20], 23.0, 2.0, max_step=0.25)  # flat, noisy
    1.75
    >>> next_pooled_step(xs, ys, 29.0, -2.0) is None                 # contradicted
    True
    """
    if slope == 0:
        raise ValueError("slope must not be 0")
    n = len(xs)
    if n == 0 or n != len(ys):
        raise ValueError("next_pooled_step needs one y per x (and at least one)")
    mx, my = sum(xs) / n, sum(ys) / n
    b = slope
    sxx = sum((x - mx) ** 2 for x in xs)
    if n >= 3 and sxx > 0:
        a_ls, b_ls, _ = heap.linear_fit(list(xs), list(ys))
        ss = sum((y - a_ls - b_ls * x) ** 2 for x, y in zip(xs, ys))
        se = math.sqrt(ss / (n - 2) / sxx)
        if (se == 0 or abs(b_ls) / se >= t_min) and b_ls * slope < 0:
            return None
        if se == 0:
            b = b_ls
        else:
            # the model's slope is a prior of relative sd slope_sd_frac, the runs' slope the data
            wm, wd = 1.0 / (slope_sd_frac * slope) ** 2, 1.0 / se ** 2
            b = (wm * slope + wd * b_ls) / (wm + wd)
            if b * slope <= 0:
                b = slope
    x_new = mx + (target - my) / b
    x0 = xs[-1] if x_last is None else x_last
    if max_step is not None and abs(x_new - x0) > max_step:
        x_new = x0 + math.copysign(max_step, x_new - x0)
    return round(x_new, 12)


def refine_order(bbd_factors, bbd_coefs, bbd_p, pb_effects, pb_factors, alpha=0.05):
    """The knobs along which the angle's verification is refined, strongest first, and where
    their order came from.

    ``bbd_factors`` / ``pb_factors``: the designs' ``designs.Factor`` (natural ranges);
    ``bbd_coefs``: {symbol: coded coefficient [deg]} of the BBD's quadratic fit, ``bbd_p`` its
    model p-value; ``pb_effects``: the screening's effects (dicts with ``symbol`` and ``coef``
    [deg per coded unit of the PB range]). Returns ([(name, slope [deg per natural unit],
    longest step [natural unit])], "bbd" or "pb"): the longest step is always the BBD's half
    range (the model's reach).

    With a significant BBD (p < ``alpha``) the order and slopes are its coded coefficients. A
    BBD without signal orders its knobs by noise: at 30 deg (data/calibration/
    standard_2026-12-20c_a30_partial) its largest coefficient was rolling friction (+1.16 deg,
    model p 0.93), along which the angle did not rise, while surface energy was the screening's
    one significant factor. Then the PB's coefficients (over the PB's ranges) decide.

    >>> from paddydem.designs import Factor
    >>> bbd = [Factor("surface_energy", 4.5, 7.5, symbol="D"), Factor("rolling_ss", 0.246, 0.338, symbol="C")]
    >>> pb = [Factor("surface_energy", 0.0, 6.0, symbol="D"), Factor("rolling_ss", 0.05, 0.35, symbol="C")]
    >>> eff = [{"symbol": "D", "coef": 7.41}, {"symbol": "C", "coef": 4.53}]
    >>> order, src = refine_order(bbd, {"D": -0.33, "C": 1.16}, 0.93, eff, pb)
    >>> src, [(n, round(s, 2), round(r, 3)) for n, s, r in order]
    ('pb', [('surface_energy', 2.47, 1.5), ('rolling_ss', 30.2, 0.046)])
    >>> refine_order(bbd, {"D": -0.33, "C": 1.16}, 0.01, eff, pb)[1]
    'bbd'
    """
    # the coded coefficients [deg] that rank the knobs and the half ranges they are coded over
    if bbd_p < alpha:
        coded, design, source = bbd_coefs, bbd_factors, "bbd"
    else:
        coded, design, source = {e["symbol"]: e["coef"] for e in pb_effects}, pb_factors, "pb"
    half = {f.symbol: f.half_range for f in design}
    return ([(f.name, coded[f.symbol] / half[f.symbol], abs(f.half_range))
             for f in sorted(bbd_factors, key=lambda f: -abs(coded[f.symbol]))], source)


def steepest_path_stop(start, target, angles, rising=None):
    """Whether a steepest-ascent (or descent) path toward ``target`` can stop, and why.

    ``start``: the response at step 0 on the path's own seed [deg]; ``angles``: the responses of
    the steps 1, 2, ... run so far, in path order [deg]; ``rising``: whether the path was sent
    up toward the target (default: ``start`` below it). The direction may come from another
    reading of the centre than ``start`` (the study's seed mean at step 0), so it is passed
    apart. The path stops as soon as (Montgomery §11.2: "until no further increase in the
    response is observed"):

    * ``"crossed"``: a step lies at or beyond the target in the direction of travel; the point
      nearest the target is then one of the two about the crossing, and the steps beyond it
      only move away;
    * ``"turned"``: the last two steps are both farther from the target than the nearest point
      before them, step 0 included (one step farther may be a heap's scatter, 1.5-2.4 deg; two
      in a row is the path leaving the target behind).

    Returns ``(stop, reason)``, reason ``""`` while the path goes on. The study runs the path in
    batches of as many steps as the profile has cores and asks this after each batch, so the
    steps run do not depend on ``-j``. On the 14 distinct paths of the frozen standard studies
    it keeps the same centre in 13 (tests/unit/test_steepest_stop.py).

    >>> steepest_path_stop(28.82, 28.0, [22.79, 22.82])       # descending, past the target
    (True, 'crossed')
    >>> steepest_path_stop(24.03, 30.0, [27.93, 29.43])       # still below: go on
    (False, '')
    >>> steepest_path_stop(26.0, 30.0, [28.0, 25.5, 24.0])    # rose, then fell twice
    (True, 'turned')
    >>> steepest_path_stop(24.77, 28.0, [26.17, 25.91], rising=True)   # nearer than step 0
    (False, '')
    """
    if rising is None:
        rising = start < target
    side = -1.0 if rising else 1.0          # the side of the target the path starts from
    for a in angles:
        if (a - target) * side <= 0:
            return True, "crossed"
    dist = [abs(start - target)] + [abs(a - target) for a in angles]
    if len(dist) >= 3 and min(dist[-2:]) > min(dist[:-2]):
        return True, "turned"
    return False, ""
