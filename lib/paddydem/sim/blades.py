"""Tiller in YADE: blade STL import, shafts with their helix, kinematics about moving axes, torque.

Frames and signs are those of :mod:`paddydem.bladegeom` (x forward, y along the shafts, z up;
forward rotation = +omega about +y, the down-cut sense). Facets are FrictMat (never CohFrictMat
with isCohesive: the soil would bond to the steel, ../shared/yade-notes.md).

Kinematics (yade-notes "Moving blades"): every KinematicEngine overwrites the velocity of its
bodies, so a blade's travel and spin are ONE CombinedKinematicEngine (TranslationEngine +
RotationEngine with rotateAroundZero) whose rotation ``zeroPoint`` is moved to the shaft's current
centre c(t) = c0 + v t by :meth:`Tiller.update` at the start of every step (a PyRunner placed
before the engines). RotationEngine gives each body the chord velocity of an exact rotation, so a
vertex keeps its radius about the moving axis to round-off (checked in tests/scenes).

Torque: ``utils.sumTorques(ids, axis, centre)`` = soil's torque on the shaft about +y through its
current centre; drive torque = -that, drive power = -T * omega (>= 0 when the soil resists).
"""
import math

import numpy as np

from paddydem import bladegeom, paths

STEEL = dict(young=2 * 7.9e10 * 1.3, poisson=0.3, density=7865.0)   # seed Table 4: G 79 GPa, nu 0.3


def load_blade_meshes(mesh_dir=None):
    """(right, left, dims, layout) from meshes/: triangles in metres in the shaft frame."""
    mesh_dir = paths.MESHES if mesh_dir is None else mesh_dir
    right = bladegeom.read_stl(f"{mesh_dir}/blade_right.stl", scale=1e-3)
    left = bladegeom.read_stl(f"{mesh_dir}/blade_left.stl", scale=1e-3)
    dims, layout = bladegeom.dims_from_json(f"{mesh_dir}/blade_params.json")
    return right, left, dims, layout


def _facets(tris, material, color, mask=None):
    from yade import utils
    out = []
    for tri in tris:
        out.append(utils.facet([tuple(v) for v in tri], material=material, color=color,
                               wire=False, fixed=True))
    return out


class Shaft:
    """One blade shaft: its bodies, engine and torque record.

    centre0 : shaft-axis point (x, y_mid, z) at t = 0 [m]; omega [rad/s] about +y; v [m/s] along +x.
    """

    def __init__(self, name, centre0, omega, v, ids, blade_ids, n_blades, engine, rot):
        self.name, self.centre0, self.omega, self.v = name, np.array(centre0, float), omega, v
        self.ids, self.blade_ids, self.n_blades = ids, blade_ids, n_blades
        self.engine, self.rot = engine, rot
        self.t_lift = None          # time after start at which the shaft leaves the soil
        self.lifted = False

    def lift_out(self):
        """Take the shaft out of the scene (it has left the bin): erase its facets, empty and
        kill its engine (a KinematicEngine must not keep ids of erased bodies)."""
        from yade import O
        for e in [self.engine] + list(getattr(self.engine, "comb", [])):
            e.dead = True
            e.ids = []
        for i in self.ids:
            O.bodies.erase(i)
        self.ids, self.blade_ids, self.lifted = [], [], True

    def centre(self, t):
        c = self.centre0.copy()
        c[0] += self.v * t
        return c

    def torque(self, t):
        """Soil's torque on the shaft about +y through its centre at time t [N m] (NaN once
        the shaft has been lifted out)."""
        from yade import utils
        if self.lifted:
            return float("nan")
        return utils.sumTorques(self.ids, (0, 1, 0), tuple(self.centre(t)))


class Tiller:
    """Front (and rear) shafts plus the translating frame (cover, levelling board, side panels).

    ``t0`` is the simulation time at which the tiller starts moving (after settling); shaft
    centres are c0 + v (t - t0). :meth:`start` / :meth:`stop` switch the engines on and off
    (a dead engine leaves its bodies at their last velocity, so :meth:`stop` zeroes them)."""

    def __init__(self):
        self.shafts, self.frame_ids, self.frame_engine = [], [], None
        self.t0 = 0.0

    def engines(self):
        eng = [s.engine for s in self.shafts]
        if self.frame_engine is not None:
            eng.append(self.frame_engine)
        return eng

    def update(self, t):
        """Move every rotation centre to the shaft's position at absolute time t (call every step
        before the kinematic engines)."""
        from yade import Vector3
        for s in self.shafts:
            if s.lifted:
                continue
            if s.t_lift is not None and t - self.t0 >= s.t_lift:
                s.lift_out()
                continue
            s.rot.zeroPoint = Vector3(*s.centre(t - self.t0))

    def all_ids(self):
        return [i for s in self.shafts for i in s.ids] + list(self.frame_ids)

    def state(self):
        """The shafts' bookkeeping (lifted or not, facet ids) for a checkpoint (sim.checkpoint)."""
        return [(s.lifted, list(s.ids), [list(b) for b in s.blade_ids]) for s in self.shafts]

    def restore(self, state):
        for s, (lifted, ids, blade_ids) in zip(self.shafts, state):
            s.lifted, s.ids, s.blade_ids = lifted, list(ids), [list(b) for b in blade_ids]

    def rebind(self):
        """After ``O.loadTmp`` the engines are new objects: point each shaft at its loaded
        engine and rotation (labels ``<shaft>_tr`` / ``<shaft>_rot``), and the frame at
        ``frame_tr``."""
        from yade import O
        for s in self.shafts:
            for e in O.engines:
                subs = list(getattr(e, "comb", []))
                if any(c.label == f"{s.name}_tr" for c in subs):
                    s.engine = e
                    s.rot = next(c for c in subs if c.label == f"{s.name}_rot")
                    break
            else:
                raise RuntimeError(f"shaft {s.name}: its engine is not in O.engines")
        if self.frame_engine is not None:
            self.frame_engine = next(e for e in O.engines if e.label == "frame_tr")

    def set_dead(self, dead):
        lifted = [s.engine for s in self.shafts if s.lifted]
        for e in self.engines():
            if any(e is x for x in lifted):
                continue                      # a lifted shaft's engine stays dead
            e.dead = dead
            if hasattr(e, "comb"):
                for sub in e.comb:
                    sub.dead = dead

    def start(self, t):
        self.t0 = t
        self.set_dead(False)

    def stop(self):
        from yade import O
        from yade import Vector3
        self.set_dead(True)
        for i in self.all_ids():
            O.bodies[i].state.vel = Vector3(0, 0, 0)
            O.bodies[i].state.angVel = Vector3(0, 0, 0)


def build_shaft(name, centre0, omega, v, y_lo, y_hi, material, mesh_dir=None, phase_offset=0.0,
                tube_radius=0.0445, color=(0.55, 0.55, 0.6)):
    """Append one shaft's blades whose flange lies in [y_lo, y_hi] (+ its tube) and its engine.

    The helix of the 0.9 m shaft (meshes/blade_params.json) is centred on y = centre0[1]; a slice
    keeps the flanges inside [y_lo, y_hi]. Returns a :class:`Shaft`.
    """
    from yade import O
    from yade.wrapper import RotationEngine, TranslationEngine
    right, left, dims, layout = load_blade_meshes(mesh_dir)
    c0 = np.array(centre0, float)
    ids, blade_ids, n = [], [], 0
    for b in layout.blades(y_centre=c0[1]):
        if not (y_lo - 1e-9 <= b["y"] <= y_hi + 1e-9):
            continue
        t = bladegeom.rotate_y(right if b["side"] > 0 else left, b["phase"] + phase_offset)
        t[:, :, 1] += b["y"]
        t[:, :, 0] += c0[0]
        t[:, :, 2] += c0[2]
        bid = O.bodies.append(_facets(t, material, color))
        ids += bid
        blade_ids.append(bid)
        n += 1
    if n == 0:
        raise ValueError(f"shaft {name}: no flange inside y [{y_lo}, {y_hi}] (pitch {layout.flange_pitch} m)")
    if tube_radius > 0:
        tube = bladegeom.tube_triangles(tube_radius, y_lo, y_hi)
        tube[:, :, 0] += c0[0]
        tube[:, :, 2] += c0[2]
        ids += O.bodies.append(_facets(tube, material, (0.3, 0.3, 0.3)))
    tr = TranslationEngine(translationAxis=(1, 0, 0), velocity=v, ids=ids, label=f"{name}_tr")
    rot = RotationEngine(rotationAxis=(0, 1, 0), angularVelocity=omega, rotateAroundZero=True,
                         zeroPoint=tuple(c0), ids=ids, label=f"{name}_rot")
    return Shaft(name, c0, omega, v, ids, blade_ids, n, tr + rot, rot)


def build_frame(x_front, x_rear, y_lo, y_hi, z_surface, z_cover, v, material, board_gap=0.0,
                board_angle=30.0, z_panel=None, color=(0.7, 0.6, 0.3), panel_material=None):
    """Hood (flat cover plate), rear levelling board and side panels, moving at v along +x.

    The board hangs from the cover's rear edge, inclined backwards ``board_angle`` [deg] from the
    vertical, down to ``board_gap`` above the original surface, and the side panels close the
    sides from ``z_panel`` (default the original surface; give the top of the bin's side walls:
    a panel coplanar with a wall would double the contact force) up to the cover over the whole
    hood, board included: soil the
    blades throw (tip speed ~7 m/s, a ballistic range of ~5 m) is caught and dropped behind the
    tiller, as a rotary tiller's hood does. (Measured before: a 12 cm board under an open back and
    panels starting 5 cm above the surface let 40 % of a 0.9 m bin's soil fly out of it.)
    Returns (ids, engine)."""
    from yade import O, utils
    from yade.wrapper import TranslationEngine

    def quad(a, b, c, d, mat=material):
        return [utils.facet([a, b, c], material=mat, color=color, fixed=True, wire=True),
                utils.facet([a, c, d], material=mat, color=color, fixed=True, wire=True)]
    ids = []
    panel_material = material if panel_material is None else panel_material
    zb = z_surface + board_gap
    x_board = x_rear - (z_cover - zb) * math.tan(math.radians(board_angle))   # lower edge
    # cover
    ids += O.bodies.append(quad((x_rear, y_lo, z_cover), (x_front, y_lo, z_cover),
                                (x_front, y_hi, z_cover), (x_rear, y_hi, z_cover)))
    # rear levelling board, from the cover's rear edge down and backwards to the gap
    ids += O.bodies.append(quad((x_board, y_lo, zb), (x_board, y_hi, zb), (x_rear, y_hi, z_cover),
                                (x_rear, y_lo, z_cover)))
    # side panels: up to the cover, board included (they do not dig)
    zp = z_surface if z_panel is None else z_panel
    if zp < z_cover:
        for y in (y_lo, y_hi):
            ids += O.bodies.append(quad((x_board, y, zp), (x_front, y, zp),
                                        (x_front, y, z_cover), (x_board, y, z_cover),
                                        mat=panel_material))
    eng = TranslationEngine(translationAxis=(1, 0, 0), velocity=v, ids=ids, label="frame_tr")
    return ids, eng


def facet_vertices(ids):
    """Global vertex coordinates (n, 3, 3) of facet bodies."""
    from yade import O
    out = []
    for i in ids:
        b = O.bodies[i]
        out.append([tuple(b.state.pos + b.state.ori * v) for v in b.shape.vertices])
    return np.array(out)


def vertex_radii(ids, centre):
    """Distance of every facet vertex from the y-parallel axis through ``centre``."""
    v = facet_vertices(ids)
    return np.hypot(v[..., 0] - centre[0], v[..., 2] - centre[2])
