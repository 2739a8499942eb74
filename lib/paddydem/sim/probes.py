"""Cheap in-run probes of the tillage scene (inside YADE) and their CSV/PNG output.

* :class:`Probes` is called by one PyRunner every ``probe_period`` steps: shaft torques
  (``utils.sumTorques``, C++), and every ``traj_period`` the stubble clump positions; it also
  prints progress with an ETA every ~5 % of the run. All samples are kept in Python lists and
  written at the end (no I/O in the loop).
* :func:`soil_state`, :func:`straw_state` read positions/radii/masses once (before and after).
* :func:`snapshot` draws a PNG (side and top views) with straw buried / not buried coloured.
"""
import math
import sys
import time

import numpy as np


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

    def write(self, torque_path, traj_path, names):
        with open(torque_path, "w") as fh:
            fh.write("t_s," + ",".join(f"soil_torque_{n}_Nm" for n in names) + "\n")
            for k, t in enumerate(self.t):
                fh.write(f"{t:.6f}," + ",".join(f"{self.torque[j][k]:.6g}" for j in range(len(names))) + "\n")
        with open(traj_path, "w") as fh:
            fh.write("t_s,stubble_id,x_m,y_m,z_m\n")
            for row in self.traj:
                fh.write("%.5f,%d,%.6f,%.6f,%.6f\n" % row)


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
    whose cohesion is not broken)."""
    from yade import O
    return sum(1 for a, b in pairs if O.interactions.has(a, b) and _intact(O.interactions[a, b]))


def check_finite(ids, what="soil"):
    from yade import O
    from paddydem.records import UnstableSimulation
    for i in ids:
        b = O.bodies[i]
        if not all(math.isfinite(v) for v in b.state.pos) or b.state.vel.norm() > 50.0:
            raise UnstableSimulation(f"{what} body {i} at {tuple(b.state.pos)} vel {b.state.vel.norm():.3g} m/s")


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
