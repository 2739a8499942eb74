"""Cheap in-run probes of the tillage scene (inside YADE) and their CSV/PNG output.

* :class:`Probes` is called by one PyRunner every ``probe_period`` steps: shaft torques
  (``utils.sumTorques``, C++), and every ``traj_period`` the stubble clump positions; it also
  prints progress with an ETA every ~5 % of the run. All samples are kept in Python lists and
  written at the end (no I/O in the loop).
* :class:`ContactTrace` (a diagnostic, off by default) logs every step the contacts that carry
  a large share of a shaft's torque.
* :class:`TorqueByKind` (a diagnostic, off by default) splits each shaft's torque by the kind
  of body that exerts it.
* :class:`StubbleJam` takes a stubble wedged between the blades out of the run.
* :func:`soil_state`, :func:`straw_state` read positions/radii/masses once (before and after).
* :func:`snapshot` draws a PNG (side and top views) with straw buried / not buried coloured.
"""
import math
import sys
import time

import numpy as np

from paddydem.sim import checkpoint


class Probes:
    def __init__(self, tiller, stubble_ids, traj_period, total_steps, t_start, echo=print):
        self.tiller, self.stubble_ids = tiller, list(stubble_ids)
        self.traj_period, self.total, self.t_start = traj_period, total_steps, t_start
        self.t, self.torque = [], [[] for _ in tiller.shafts]
        self.traj = []          # (t, clump id, x, y, z)
        self.next_traj = t_start
        self.wall0 = time.time()
        self.step0 = None
        self.next_report = 0.05
        self.echo = echo
        self.cost = 0.0

    def __call__(self):
        from yade import O
        c0 = time.time()
        t = O.time + O.dt          # positions are already advanced by NewtonIntegrator
        tt = t - self.tiller.t0
        self.t.append(tt)
        for k, s in enumerate(self.tiller.shafts):
            self.torque[k].append(s.torque(tt))
        if t >= self.next_traj and self.stubble_ids:
            for i in self.stubble_ids:
                p = O.bodies[i].state.pos
                self.traj.append((tt, i, p[0], p[1], p[2]))
            self.next_traj += self.traj_period
        if self.step0 is None:
            self.step0 = O.iter
        done = (O.iter - self.step0) / max(1, self.total)
        if done >= self.next_report:
            el = time.time() - self.wall0
            eta = el * (1 - done) / max(done, 1e-9)
            self.echo(f"[tillage] {100 * done:5.1f} %  t={tt:.3f} s  wall {el:.0f} s  ETA {eta:.0f} s")
            sys.stdout.flush()
            self.next_report += 0.05
        self.cost += time.time() - c0

    def state(self):
        """For a checkpoint (sim.checkpoint): the series' lengths, the next sample times and
        the stubbles followed."""
        return (checkpoint.lengths(self.t, self.traj, *self.torque), self.next_traj,
                self.next_report, list(self.stubble_ids))

    def restore(self, state):
        n, self.next_traj, self.next_report, ids = state
        checkpoint.cut([self.t, self.traj] + self.torque, n)
        self.stubble_ids[:] = ids           # in place: the list is shared with the jam guard

    def write(self, torque_path, traj_path, names):
        with open(torque_path, "w") as fh:
            fh.write("t_s," + ",".join(f"soil_torque_{n}_Nm" for n in names) + "\n")
            for k, t in enumerate(self.t):
                fh.write(f"{t:.6f}," + ",".join(f"{self.torque[j][k]:.6g}" for j in range(len(names))) + "\n")
        with open(traj_path, "w") as fh:
            fh.write("t_s,stubble_id,x_m,y_m,z_m\n")
            for row in self.traj:
                fh.write("%.5f,%d,%.6f,%.6f,%.6f\n" % row)


def facet_contact_shares(facet, centre):
    """[(body id, body, interaction, torque share [N m])] of the real contacts of ``facet`` with
    spheres: each contact's share of the torque about +y through ``centre`` (x, z [m]) of its
    force on the facet, (contact point - centre) x force. A contact's rolling couple (mu_r
    |F_n| R, < 0.1 N m) is left out."""
    from yade import O
    out = []
    for j in O.interactions.withBody(facet):
        if not j.isReal:
            continue
        body = j.id2 if j.id1 == facet else j.id1
        b = O.bodies[body]
        if b.shape.__class__.__name__ != "Sphere":
            continue
        Fc = j.phys.normalForce + j.phys.shearForce
        Ff = -Fc if j.id1 == facet else Fc          # force on the facet (id1 gets -F)
        cp = j.geom.contactPoint
        out.append((body, b, j, (cp[2] - centre[2]) * Ff[0] - (cp[0] - centre[0]) * Ff[2]))
    return out


class TorqueByKind:
    """Every ``period`` steps, each shaft's torque about its axis split by the kind of body that
    exerts it (the body's material name: soil_plough, soil_pan, straw, stubble, ...; results
    ``torque_<shaft>_<kind>_Nm`` over the shaft's steady window, series torque_by_kind.csv;
    parameter ``torque_split_period``). A diagnostic: it says which bodies carry a change of
    power (a time step, a mass scale or a mechanism switched on), where the contact trace
    names single contacts above a threshold.

    The kinds' shares of a sample add up to ``utils.sumTorques`` over the shaft's facets up to
    the contacts' rolling couples and the facets' move within the step (1e-3 of the torque,
    tests/scenes/test_tillage.py). Cost: every contact of every shaft facet, in Python, once a
    sample: 1.5-1.7 % of a standard run's wall time at period 10 (two shafts, measured in
    data/tillage/step_mass_ab_2026-12-21/)."""

    def __init__(self, tiller, kinds):
        self.tiller = tiller
        self.kinds = dict(kinds)            # material id -> name
        # a body of a material not in ``kinds`` counts as "other" (0 when every kind is named)
        self.names = sorted(set(self.kinds.values())) + ["other"]
        self.column = {m: self.names.index(n) for m, n in self.kinds.items()}   # material -> column
        self.t = []
        self.samples = [[] for _ in tiller.shafts]    # per shaft: per sample, one value per name
        self.cost = 0.0

    def __call__(self):
        from yade import O
        c0 = time.time()
        tt = O.time + O.dt - self.tiller.t0
        self.t.append(tt)
        other = len(self.names) - 1
        for k, s in enumerate(self.tiller.shafts):
            if s.lifted:
                self.samples[k].append([float("nan")] * len(self.names))
                continue
            c = s.centre(tt)
            acc = [0.0] * len(self.names)
            for f in s.ids:
                for _, b, _, sh in facet_contact_shares(f, c):
                    acc[self.column.get(b.material.id, other)] += sh
            self.samples[k].append(acc)
        self.cost += time.time() - c0

    def state(self):
        return checkpoint.lengths(self.t, *self.samples)

    def restore(self, state):
        checkpoint.cut([self.t] + self.samples, state)

    def series(self, k):
        """{kind: array of shaft k's torque shares [N m]} over the samples (times: ``t``)."""
        a = np.array(self.samples[k], dtype=float).reshape(len(self.t), len(self.names))
        return {n: a[:, i] for i, n in enumerate(self.names)}

    def write(self, path, shaft_names):
        with open(path, "w") as fh:
            fh.write("t_s," + ",".join(f"torque_{s}_{n}_Nm" for s in shaft_names
                                       for n in self.names) + "\n")
            for i, t in enumerate(self.t):
                fh.write(f"{t:.6f}," + ",".join(f"{self.samples[k][i][j]:.6g}"
                                                for k in range(len(shaft_names))
                                                for j in range(len(self.names))) + "\n")


class ContactTrace:
    """Every step, the contacts that carry a large share of a shaft's torque (a diagnosis of
    torque rattle, docs/tillage.md). For each shaft, the facets whose own contribution to the
    soil torque about the shaft axis exceeds ``threshold`` [N m] are opened and each of their
    contacts with a dynamic body is logged: its contribution, normal force, overlap, the body's
    kind, radius, distance from the shaft axis and speed, and how many facets of this shaft,
    of other shafts and of the frame the body touches in that step (a body squeezed between two
    blades, a blade and the tube or a blade and the hood shows it there).

    A contact's share is (contact point - shaft axis) x (its force on the facet), about +y; the
    contact's rolling couple (mu_r |F_n| R, < 0.1 N m) is left out. The shares of one step add
    up to ``utils.sumTorques`` over the shaft's facets within 1e-3 under the scene's Hertz-Mindlin
    law (tests/scenes/test_tillage.py).

    Cost: one force read per facet per step, plus the interactions of the facets that pass the
    threshold; a diagnostic, off by default (``contact_trace`` 0)."""

    COLUMNS = ("t_s", "step", "shaft", "facet", "facet_part", "body", "body_kind", "clump",
               "torque_share_Nm", "normal_force_N", "overlap_m", "radius_m", "axis_distance_m",
               "speed_m_s", "facets_this_shaft", "facets_other_shafts", "facets_frame")

    def __init__(self, tiller, threshold, kinds):
        self.tiller, self.threshold = tiller, float(threshold)
        self.kinds = dict(kinds)            # material id -> name
        self.rows = []
        self.cost = 0.0
        self.owner = {}                     # facet id -> shaft index, -1 for the frame
        self.part_of = {}                   # facet id -> "blade<k>" (of its shaft) / "tube"
        for k, s in enumerate(tiller.shafts):
            for i in s.ids:
                self.owner[i] = k
                self.part_of[i] = "tube"
            for kb, bids in enumerate(s.blade_ids):
                for i in bids:
                    self.part_of[i] = f"blade{kb}"
        for i in tiller.frame_ids:
            self.owner[i] = -1

    def _facet_counts(self, body, shaft_k):
        from yade import O
        this = other = frame = 0
        for j in O.interactions.withBody(body):
            if not j.isReal:
                continue
            o = j.id2 if j.id1 == body else j.id1
            k = self.owner.get(o)
            if k is None:
                continue
            if k == shaft_k:
                this += 1
            elif k == -1:
                frame += 1
            else:
                other += 1
        return this, other, frame

    def __call__(self):
        from yade import O
        c0 = time.time()
        tt = O.time + O.dt - self.tiller.t0
        for k, s in enumerate(self.tiller.shafts):
            if s.lifted:
                continue
            c = s.centre(tt)
            for f in s.ids:
                fb = O.bodies[f]
                F, T = O.forces.f(f), O.forces.t(f)
                r = fb.state.pos
                share = T[1] + (r[2] - c[2]) * F[0] - (r[0] - c[0]) * F[2]
                if abs(share) < self.threshold:
                    continue
                for body, b, j, sh in facet_contact_shares(f, c):
                    this, other, frame = self._facet_counts(body, k)
                    p = b.state.pos
                    self.rows.append((tt, O.iter, s.name, f, self.part_of.get(f, "?"), body,
                                      self.kinds.get(b.material.id, "?"), b.clumpId if b.isClumpMember else -1,
                                      sh, j.phys.normalForce.norm(), j.geom.penetrationDepth,
                                      b.shape.radius, math.hypot(p[0] - c[0], p[2] - c[2]),
                                      b.state.vel.norm(), this, other, frame))
        self.cost += time.time() - c0

    def state(self):
        return checkpoint.lengths(self.rows)

    def restore(self, state):
        checkpoint.cut([self.rows], state)

    def write(self, path):
        with open(path, "w") as fh:
            fh.write(",".join(self.COLUMNS) + "\n")
            for row in self.rows:
                fh.write("%.6f,%d,%s,%d,%s,%d,%s,%d,%.5g,%.5g,%.4g,%.4g,%.5f,%.4g,%d,%d,%d\n" % row)


def tiller_contacts(body_id, facets):
    """[(member id, facet id, overlap [m], member radius [m])] of the real contacts of the
    members of body ``body_id`` (a clump; a plain sphere is its own member) with ``facets`` (a
    set or dict of facet ids)."""
    from yade import O
    c = O.bodies[body_id]
    out = []
    for m in (c.shape.members.keys() if c.isClump else [body_id]):     # a one-sphere piece
        r = O.bodies[m].shape.radius
        for j in O.interactions.withBody(m):
            if not j.isReal:
                continue
            other = j.id2 if j.id1 == m else j.id1
            if other in facets:
                out.append((m, other, j.geom.penetrationDepth, r))
    return out


def deepest_jammed(contacts, overlap_frac):
    """(member id, facet id, overlap [m]) of the deepest of ``contacts``
    (:func:`tiller_contacts`) pushed deeper than ``overlap_frac`` x its member's radius, or
    None."""
    deepest = None
    for m, f, ov, r in contacts:
        if ov > overlap_frac * r and (deepest is None or ov > deepest[2]):
            deepest = (m, f, ov)
    return deepest


def jammed_members(clump_ids, facet_ids, overlap_frac):
    """[(clump id, member id, facet id, overlap [m])] of the members of ``clump_ids`` (a plain
    sphere is its own member) pushed deeper than ``overlap_frac`` x their radius into any facet
    of ``facet_ids``, at most one entry per clump (its deepest member)."""
    from yade import O
    facets = facet_ids if isinstance(facet_ids, (set, frozenset)) else set(facet_ids)
    out = []
    for cid in clump_ids:
        if O.bodies[cid] is None:
            continue
        deepest = deepest_jammed(tiller_contacts(cid, facets), overlap_frac)
        if deepest is not None:
            out.append((cid,) + deepest)
    return out


class StubbleJam:
    """Takes a jammed stubble out of the run (``stubble_jam_overlap``, docs/tillage.md
    "Torque rattle").

    A stubble is a rigid clump 90 mm wide (seed 001 §2.2 keeps it uncut); the blades of two
    flanges 75 mm apart can wedge it between them. Rigid, it cannot yield, so the blades push
    its spheres into their facets until a centre crosses a facet plane: the contact normal
    then flips every step, the clump vibrates at the integrator's limit (period 2 steps) at
    up to 500 m/s, and the shaft's torque flips by +-300-1000 N m on a 25-120 N m mean (traced:
    ``contact_trace``, scripts/contact_trace_report.py). In the field such a stubble wraps the
    rotor. Called every few steps, this removes every stubble with a member pushed deeper than
    ``overlap_frac`` x its radius into a tiller facet, and records when and where. A Hertz
    contact of the stubble on steel needs ~300 N (9,000 g on the 3.25 g clump) for half a
    radius, so no stubble that is only struck gets there.

    ``wedge_time`` [s] > 0 (``stubble_wedge_time``) takes out, too, a stubble that touches two
    parts of the tiller at once (two blades, a blade and the tube, or a shaft and the frame)
    without a break for that long: wedged, whatever its overlap. Unlike the overlap, which a
    heavier clump or a longer time step reaches sooner, the time a stubble stays wedged does
    not depend on the integrator. Traced (data/tillage/step_mass_ab_2026-12-21/): a wedged
    stubble asks up to 190 N m of the shaft for 0.05-0.2 s before its overlap reaches half a
    radius. ``overlap_frac`` 0 leaves the overlap rule off. Every call also keeps each
    stubble's longest wedge so far (``longest_wedge``: id -> s), with or without the rule.

    ``stubble_ids``: the stubble bodies (a cuttable stubble's pieces each); a removed body
    leaves this list, and ``tracked`` (the trajectory probe's list) if it is there. The tiller's
    facets are read once, here: build the tiller (frame included) first."""

    def __init__(self, tiller, stubble_ids, overlap_frac, reach=None, echo=print, tracked=None,
                 wedge_time=0.0):
        self.tiller, self.ids = tiller, stubble_ids      # the scene's list: removed in place
        self.tracked = tracked if tracked is not None else []
        self.overlap_frac = float(overlap_frac)
        self.wedge_time = float(wedge_time)
        self.wedged_since = {}              # stubble id -> time its current wedge began [s]
        self.longest_wedge = {}             # stubble id -> its longest wedge so far [s]
        # only clumps whose centre is within `reach` [m] of a shaft axis are opened (a jam
        # needs the blades; most of the time the stubbles lie in the soil far from them)
        self.reach = reach
        self.events = []
        self.echo = echo
        self.cost = 0.0
        # the tiller's facets, once (a lifted shaft keeps its facets: they move out of the
        # soil), each -> the part it belongs to: (shaft, blade k), (shaft, "tube") or ("frame",)
        self.part_of = {f: ("frame",) for f in tiller.frame_ids}
        for s in tiller.shafts:
            for f in s.ids:
                self.part_of[f] = (s.name, "tube")
            for k, bids in enumerate(s.blade_ids):
                for f in bids:
                    self.part_of[f] = (s.name, k)

    def __call__(self):
        from yade import O
        c0 = time.time()
        tt = O.time - self.tiller.t0
        near = self.ids
        if self.reach is not None:
            centres = [s.centre(tt) for s in self.tiller.shafts if not s.lifted]
            near = [cid for cid in self.ids
                    if any(math.hypot(O.bodies[cid].state.pos[0] - c[0],
                                      O.bodies[cid].state.pos[2] - c[2]) < self.reach
                           for c in centres)]
        jammed, wedged = {}, {}
        for cid in near:
            # one pass over the stubble's tiller contacts serves both rules
            contacts = tiller_contacts(cid, self.part_of)
            if self.overlap_frac > 0:
                deepest = deepest_jammed(contacts, self.overlap_frac)
                if deepest is not None:
                    jammed[cid] = (deepest[1], deepest[2], "overlap")
            parts = {}          # part -> (a facet of it, the deepest overlap on it [m])
            for _, f, ov, _ in contacts:
                part = self.part_of[f]
                if part not in parts or ov > parts[part][1]:
                    parts[part] = (f, ov)
            if len(parts) < 2:
                self.wedged_since.pop(cid, None)
                continue
            t0 = self.wedged_since.setdefault(cid, tt)
            self.longest_wedge[cid] = max(self.longest_wedge.get(cid, 0.0), tt - t0)
            if self.wedge_time > 0 and tt - t0 >= self.wedge_time:
                f, ov = max(parts.values(), key=lambda fo: fo[1])     # its deepest contact
                wedged[cid] = (f, ov, "wedged")
        # the overlap rule's stubbles first, as the guard took them out before the wedge rule
        out = {**jammed, **{cid: w for cid, w in wedged.items() if cid not in jammed}}
        for cid, (f, ov, rule) in out.items():
            pos = O.bodies[cid].state.pos
            part = next((s.name for s in self.tiller.shafts if f in s.ids), "frame")
            wedged = self.longest_wedge.get(cid, 0.0)
            self.events.append({"t_s": tt, "stubble": cid, "x_m": pos[0], "z_m": pos[2],
                                "overlap_mm": 1e3 * ov, "against": part, "rule": rule,
                                "wedged_s": wedged})
            how = (f"a member {1e3 * ov:.1f} mm into a facet" if rule == "overlap" else
                   f"wedged between two tiller parts for {1e3 * wedged:.0f} ms")
            self.echo(f"[tillage] t={tt:.3f} s: stubble {cid} jammed against the {part} "
                      f"({how}); taken out of the run")
            O.bodies.erase(cid, True)
            self.ids.remove(cid)
            self.wedged_since.pop(cid, None)
            if cid in self.tracked and self.tracked is not self.ids:
                self.tracked.remove(cid)
        self.cost += time.time() - c0

    def state(self):
        """For a checkpoint: events so far, the wedge clocks and the stubbles still in."""
        return (len(self.events), dict(self.wedged_since), dict(self.longest_wedge),
                list(self.ids), list(self.tracked))

    def restore(self, state):
        n, wedged_since, longest, ids, tracked = state
        del self.events[n:]
        self.wedged_since, self.longest_wedge = dict(wedged_since), dict(longest)
        # in place: the lists are the scene's (and the trajectory probe's)
        self.ids[:] = ids
        self.tracked[:] = tracked


def soil_state(ids):
    """(ids array, positions (n, 3), radii (n,)) of soil spheres."""
    from yade import O
    pos = np.array([tuple(O.bodies[i].state.pos) for i in ids])
    rad = np.array([O.bodies[i].shape.radius for i in ids])
    return np.array(ids), pos, rad


def straw_state(straws):
    """(centres of mass (n, 3) [m], masses (n,) [kg]) of n straws.

    ``straws``: clump ids (one rigid clump per straw) or, per straw, the list of its segments'
    clump ids (flexible straw): the straw's centre of mass is then its segments' mass-weighted
    mean."""
    from yade import O
    if not straws:
        return np.zeros((0, 3)), np.zeros(0)
    pos, m = [], []
    for s in straws:
        ids = s if isinstance(s, (list, tuple)) else [s]
        ms = np.array([O.bodies[i].state.mass for i in ids])
        ps = np.array([tuple(O.bodies[i].state.pos) for i in ids])
        pos.append(ms @ ps / ms.sum())
        m.append(ms.sum())
    return np.array(pos), np.array(m)


def intact_bonds():
    """Set of (id1, id2), id1 < id2, of the intact bonds: CohFrictPhys interactions whose
    cohesion is not broken (soil bonds, and straw hinges)."""
    from yade import O
    return {(min(i.id1, i.id2), max(i.id1, i.id2)) for i in O.interactions if _intact(i)}


def _intact(i):
    """A real interaction with a CohFrictPhys whose cohesion is not broken."""
    return i.isReal and not getattr(i.phys, "cohesionBroken", True)


def intact_pairs(pairs):
    """How many of the (id1, id2) pairs still have an intact bond (a CohFrictPhys interaction
    whose cohesion is not broken). A pair with an erased body (a jammed stubble piece taken out)
    counts as broken: ``O.interactions.has`` is not asked, it does not check that the bodies
    still exist."""
    from yade import O
    return sum(1 for a, b in pairs if O.bodies[a] is not None and O.bodies[b] is not None
               and O.interactions.has(a, b) and _intact(O.interactions[a, b]))


def check_finite(ids, what="soil"):
    from yade import O
    from paddydem.records import UnstableSimulation
    for i in ids:
        b = O.bodies[i]
        if not all(math.isfinite(v) for v in b.state.pos) or b.state.vel.norm() > 50.0:
            # mass and size say which kind of body it is (a light stubble piece, a straw, ...)
            size = f", {len(b.shape.members)} members" if b.isClump else ""
            raise UnstableSimulation(f"{what} body {i} at {tuple(b.state.pos)} vel "
                                     f"{b.state.vel.norm():.3g} m/s (mass {b.state.mass:.3g} kg"
                                     f"{size}; scene time {O.time:.4g} s)")


def escaped(ids, xr, yr, zr):
    """Number of clumps outside the box (x, y, z ranges) or with a non-finite position."""
    from yade import O
    n = 0
    for i in ids:
        p = O.bodies[i].state.pos
        if not all(math.isfinite(v) for v in p) or not (xr[0] <= p[0] <= xr[1] and yr[0] <= p[1] <= yr[1]
                                                         and zr[0] <= p[2] <= zr[1]):
            n += 1
    return n


def snapshot(path, soil_pos, soil_r, straw_com, straw_buried, title, blade_vertices=None,
             y_slab=None, x_lim=None, y_lim=None, z_lim=None):
    """Side view (x-z) and top view (x-y) PNG; straw green = buried, red = on the surface.

    ``x_lim``, ``y_lim``, ``z_lim`` [m]: view limits (e.g. the bin and its approach); a few
    grains thrown metres away would otherwise shrink the bin to a line. The title counts the
    soil spheres and straws outside the view."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    sp = soil_pos
    ax[0].scatter(sp[:, 0], sp[:, 2], s=2, c="#8b6b4a", lw=0)
    ax[1].scatter(sp[:, 0], sp[:, 1], s=2, c=sp[:, 2], cmap="copper", lw=0)
    if len(straw_com):
        col = np.where(straw_buried, "green", "red")
        ax[0].scatter(straw_com[:, 0], straw_com[:, 2], s=4, c=col, lw=0)
        ax[1].scatter(straw_com[:, 0], straw_com[:, 1], s=4, c=col, lw=0)
    if blade_vertices is not None and len(blade_vertices):
        v = blade_vertices.reshape(-1, 3)
        ax[0].scatter(v[:, 0], v[:, 2], s=1, c="k", lw=0)
    ax[0].set_ylabel("z [m]")
    ax[1].set_ylabel("y [m]")
    ax[1].set_xlabel("x [m] (travel)")
    ax[0].set_aspect("equal")
    ax[1].set_aspect("equal")
    out_txt = ""
    if x_lim is not None:
        ax[0].set_xlim(*x_lim)
        lims = [(0, x_lim), (1, y_lim), (2, z_lim)]

        def outside(p):
            p = np.asarray(p).reshape(-1, 3)
            bad = np.zeros(len(p), bool)
            for k, lim in lims:
                if lim is not None:
                    bad |= (p[:, k] < lim[0]) | (p[:, k] > lim[1])
            return int(bad.sum())
        out_txt = f"; outside the view: {outside(sp)} soil, {outside(straw_com) if len(straw_com) else 0} straw"
    if y_lim is not None:
        ax[1].set_ylim(*y_lim)
    if z_lim is not None:
        ax[0].set_ylim(*z_lim)
    nb = int(np.sum(straw_buried)) if len(straw_com) else 0
    ax[0].set_title(f"{title}  (straw: {nb} buried green / {len(straw_com) - nb} on surface red{out_txt})")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
