"""Scene tests of the tillage scene (real YADE runs in subprocesses, one at a time, 1 thread).

* kinematics: every blade vertex keeps its radius about the MOVING shaft axis through a quarter
  turn, and the control (rotation centre not moved) breaks it by centimetres;
* burial: in a settled bonded bin a straw clump under the surface counts as buried, one lying on
  top does not;
* torque rises with working depth (smoke profile at 0.12 m and 0.21 m).
Total < 4 min on the 2-core machine once the smoke packing is cached (first run generates it).
"""
import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
YADE = ROOT / "scripts" / "yade-quiet"


def _yade_script(tmp_path, body, timeout=300):
    """Run a YADE script (body) headless at 1 thread; return the JSON it writes to OUT."""
    out = tmp_path / "out.json"
    script = tmp_path / "script.py"
    script.write_text(f"import sys, json, math\nsys.path.insert(0, {str(ROOT / 'lib')!r})\n"
                      f"OUT = {str(out)!r}\n" + textwrap.dedent(body))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.run(["nice", str(YADE), "--threads=1", "-x", str(script)], cwd=tmp_path,
                          env=env, capture_output=True, text=True, timeout=timeout)
    if not out.exists():
        raise AssertionError(f"YADE script failed (rc {proc.returncode}):\n{proc.stdout[-3000:]}\n"
                             f"{proc.stderr[-3000:]}")
    return json.loads(out.read_text())


def run_scene(tmp_path, rows, timeout=400):
    """Run lines of a tillage table (list of dicts) with sim_tillage.py, all at once (one process
    a row, one thread each; rows on one packing seed wait for its cache lock while the first
    settles it); return their records in the rows' order. ``timeout`` [s] for all of them
    together (a run still going then is killed and the test errors)."""
    import time
    cols = sorted({k for r in rows for k in r} - {"description"})
    table = tmp_path / "t.table"
    lines = ["description " + " ".join(cols)]
    for r in rows:
        lines.append(r["description"] + " " + " ".join(repr(r[c]) for c in cols))
    table.write_text("\n".join(lines) + "\n")
    procs = []
    for k, r in enumerate(rows):
        env = dict(os.environ, YADE_BATCH=f"{table}:{k + 2}", PADDYDEM_RUN_ROOT=str(tmp_path / "runs"),
                   OMP_NUM_THREADS="1")
        log = open(tmp_path / f"{r['description']}.log", "w")
        procs.append((r, log, subprocess.Popen(
            ["nice", str(YADE), "--threads=1", "-x", str(ROOT / "scripts" / "sim_tillage.py")],
            cwd=tmp_path, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)))
    deadline = time.time() + timeout
    try:
        for _, _, proc in procs:
            proc.wait(timeout=max(1.0, deadline - time.time()))
    finally:
        for _, log, proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            log.close()
    recs = []
    for r, _, _ in procs:
        out = (tmp_path / f"{r['description']}.log").read_text()[-3000:]
        rec_path = tmp_path / "runs" / r["description"] / "record.json"
        assert rec_path.exists(), out
        rec = json.loads(rec_path.read_text())
        assert rec["status"] == "ok", rec["reason"] + "\n" + out
        recs.append(rec)
    return recs


KINEMATICS = """
from yade import *
from yade.wrapper import *
from paddydem.sim import blades
import numpy as np
out = {}
for control in (False, True):
    O.reset()
    steel = O.materials.append(FrictMat(young=2e11, poisson=0.3, density=7865, frictionAngle=0.5))
    omega, v = 270 * 2 * math.pi / 60, 0.6
    sh = blades.build_shaft("front", (0.3, 0.075, 0.255), omega, v, 0.0, 0.15, steel)
    til = blades.Tiller(); til.shafts.append(sh)
    import builtins; builtins.til = til
    upd = [] if control else [PyRunner(command="til.update(O.time)", iterPeriod=1)]
    O.engines = [ForceResetter()] + upd + til.engines() + [NewtonIntegrator(damping=0)]
    O.dt = 7e-5
    v0 = blades.facet_vertices(sh.blade_ids[0] if False else sh.ids)
    r0 = blades.vertex_radii(sh.ids, sh.centre(0.0))
    n = int(round((math.pi / 2) / omega / O.dt))
    O.dt = (math.pi / 2) / omega / n           # exactly a quarter turn in n steps
    O.run(n, True)
    c1 = sh.centre(O.time)
    v1 = blades.facet_vertices(sh.ids)
    r1 = blades.vertex_radii(sh.ids, c1)
    # phase of every vertex about the moving axis: psi = atan2(-z, x)
    a0 = np.arctan2(-(v0[..., 2] - 0.255), v0[..., 0] - 0.3)
    a1 = np.arctan2(-(v1[..., 2] - c1[2]), v1[..., 0] - c1[0])
    dpsi = np.mod(a1 - a0, 2 * math.pi)
    out["control" if control else "engine"] = {
        "n_vertices": int(v0.size // 3), "max_dr": float(np.abs(r1 - r0).max()),
        "dpsi_min": float(dpsi.min()), "dpsi_max": float(dpsi.max()),
        "dy_max": float(np.abs(v1[..., 1] - v0[..., 1]).max()),
        "travel": float(c1[0] - 0.3), "time": O.time, "n_blades": sh.n_blades}
json.dump(out, open(OUT, "w"))
"""


def test_blade_vertices_keep_radius_about_moving_axis(tmp_path):
    res = _yade_script(tmp_path, KINEMATICS, timeout=120)
    e, c = res["engine"], res["control"]
    assert e["n_blades"] == 4 and e["n_vertices"] > 500
    assert e["max_dr"] < 1e-9                       # radius kept to round-off [m]
    assert e["dpsi_min"] == pytest.approx(math.pi / 2, abs=1e-6)
    assert e["dpsi_max"] == pytest.approx(math.pi / 2, abs=1e-6)
    assert e["dy_max"] < 1e-12                      # nothing moves along the axis
    assert e["travel"] == pytest.approx(0.6 * e["time"], rel=1e-9)
    # control: rotation about the start point while translating -> radii off by centimetres
    assert c["max_dr"] > 0.01


BURIAL = """
from yade import *
from yade.wrapper import *
import numpy as np
from paddydem.sim import materials, soilbin, clumps, probes
from paddydem import tillage_metrics as tm
L, W, H = 0.6, 0.15, 0.22
mset = materials.load()
pk = soilbin.get_packing(L, W, H, 1, mset, tile=0.15)
O.reset()
p = {"bond_normal": 6e4, "bond_shear": 6e4, "pan_bond_factor": 2.0, "plow_pan": 1,
     "rate_dependence": 0.0, "rotation_speed": 28.0}
bonded = soilbin.bond_strengths(p)
mat = materials.create(O, mset, ["soil_plough", "soil_pan", "straw", "stubble", "steel"], bonded=bonded)
tpl, rs = clumps.straw_template()
buried_c = np.array([0.30, 0.075, H - 0.06])    # 6 cm under the surface
top_xy = (0.15, 0.075)
hole = [(buried_c[0] + q[0], buried_c[1], buried_c[2], rs) for q in tpl]
soil = soilbin.build(pk, mat, H, 0.10, 1, mat["steel"], L, W, exclude=hole)
O.dt = 0.3 * utils.PWaveTimeStep()
_, sp, sr = probes.soil_state(soil["ids"])
xe, ye = np.arange(0, L + 1e-9, 0.02), np.linspace(0, W, 8)
g = tm.surface_grid(sp, sr, xe, ye)
# the top straw lies on the grains (exact non-overlap placement, as in the scene)
top = clumps.place_straw(1, (0.10, 0.20), (0.0, W), np.column_stack([sp, sr]), np.random.default_rng(3))
ids = clumps.add_straw([(buried_c, 0.0)] + top, mat["straw"])
loop, extra = materials.contact_engines(mset, mat, bonded=tuple(bonded), fixer_period=50)
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()]), loop,
             NewtonIntegrator(damping=0.2, dampGravity=False, gravity=(0, 0, -9.81))] + extra
O.run(int(0.05 / O.dt), True)
_, sp, sr = probes.soil_state(soil["ids"])
g = tm.surface_grid(sp, sr, xe, ye)
com, m = probes.straw_state(ids)
flags = tm.buried(com, rs, g, xe, ye)
inner = (xe[:-1] >= 0.1) & (xe[1:] <= 0.5)          # away from the open end and the end wall
K, Kj = tm.flatness(g[inner] * 1000.0)
json.dump({"buried": flags.tolist(), "flatness_mm": K, "Kj": Kj.tolist(),
           "rows": [[None if not np.isfinite(v) else v for v in row] for row in g.tolist()], "com_z": com[:, 2].tolist(),
           "surface_at": tm.height_at(g, xe, ye, com[:, 0], com[:, 1]).tolist(),
           "mass": m.tolist()}, open(OUT, "w"))
"""


def test_straw_below_surface_is_buried_and_on_top_is_not(tmp_path):
    res = _yade_script(tmp_path, BURIAL, timeout=400)
    assert res["buried"] == [True, False], res
    # Eq. (4) of the settled, untilled bed (reported, not asserted: tiled packing, grain scale)
    print("flatness of the settled bed [mm]:", res["flatness_mm"])
    assert res["com_z"][1] > res["surface_at"][1] - 0.0025      # the top one still lies on top
    # straw mass = 241 kg/m3 x exact volume of the union of 21 spheres (r 2.5 mm, centres
    # 2.7 mm apart): 19 inner slabs + 2 end caps; appendClumped(discretization=10) within 3 %
    r, h = 0.0025, 0.5 * (0.059 - 0.005) / 20
    slab = 2 * math.pi * (r * r * h - h ** 3 / 3)
    vol = 19 * slab + 2 * (2 / 3 * math.pi * r ** 3 + 0.5 * slab)
    assert res["mass"][0] == pytest.approx(241 * vol, rel=0.03)


def test_torque_rises_with_working_depth(tmp_path):
    # a 1.0 m bin (the smoke preset is 0.6 m) leaves a measured zone (x 0.05-0.43 m) for depth
    # torque_split_period: the torque split by the kind of soil that exerts it, sampled at the
    # torque probe's steps (probe_period 5)
    rows = [{"description": "smoke_d12", "profile": "smoke", "depth": 0.12, "seed": 1, "length": 1.0,
             "torque_split_period": 5},
            {"description": "smoke_d21", "profile": "smoke", "depth": 0.21, "seed": 1, "length": 1.0,
             "torque_split_period": 5}]
    # 2400 s for the two runs side by side: on a slow VM a clean clone first settles the packing,
    # and the other test worker's runs share the two cores (one after the other, alone, they took
    # 9 and 7 min on 2026-12-25; 400 s a run timed out once)
    shallow, deep = [r["results"] for r in run_scene(tmp_path, rows, timeout=2400)]
    print("torque front: 0.12 m", shallow["torque_front_Nm"], "0.21 m", deep["torque_front_Nm"],
          "soil escaped:", shallow.get("soil_escaped"), deep.get("soil_escaped"))
    assert shallow["torque_front_Nm"] > 0 and deep["torque_front_Nm"] > 0
    assert deep["torque_front_Nm"] > 1.3 * shallow["torque_front_Nm"]
    assert deep["power_front_W"] > shallow["power_front_W"]
    for r in (shallow, deep):
        assert r["n_soil"] > 1000 and r["blades_front"] == 4   # the smoke preset was applied
        # the rattle index of the window is recorded (tillage_metrics.torque_rattle), and a
        # shaft above the limit is listed
        assert r["torque_rattle_front"] >= 0
        assert r["rattling_shafts"] == (["front"] if r["torque_rattle_front"] > 2.0 else [])
    # tilled depth by the bonds lost: at least the working depth, and deeper for the deeper
    # blades (measured: 168 / 218 mm; the any-displacement rule reads the whole 220 mm bed in both)
    print("tilled depth (bonds lost) [mm]:", shallow["tillage_depth_loosened_mm"],
          deep["tillage_depth_loosened_mm"], "moved > 20 mm:", shallow["tillage_depth_mm"],
          deep["tillage_depth_mm"])
    assert shallow["tillage_depth_loosened_mm"] >= 120 - 20
    assert deep["tillage_depth_loosened_mm"] >= 210 - 20
    assert deep["tillage_depth_loosened_mm"] > shallow["tillage_depth_loosened_mm"] + 30
    # probes.TorqueByKind: the kinds add up to the shaft's torque (same samples; up to the
    # rolling couples), and the plow pan (below 120 mm) carries torque only when the blades
    # reach into it
    for r in (shallow, deep):
        kinds = {k: v for k, v in r.items() if k.startswith("torque_front_") and k.endswith("_Nm")
                 and k != "torque_front_Nm"}
        print("torque by kind [N m]:", kinds, "of", r["torque_front_Nm"])
        assert set(kinds) == {f"torque_front_{k}_Nm" for k in
                              ("soil_plough", "soil_pan", "straw", "stubble", "other")}
        assert abs(sum(kinds.values()) - r["torque_front_Nm"]) <= 0.01 * r["torque_front_Nm"]
        for k in ("straw", "stubble", "other"):         # none in the smoke bin
            assert kinds[f"torque_front_{k}_Nm"] == 0.0
    assert deep["torque_front_soil_pan_Nm"] > 0.1 * deep["torque_front_Nm"]
    assert abs(shallow["torque_front_soil_pan_Nm"]) < 0.05 * shallow["torque_front_Nm"]


CANTILEVER = """
from yade import *
from yade.wrapper import *
import numpy as np
from paddydem.sim import materials, clumps
mset = materials.load()
res = {}
for c in COMPLIANCES:
    O.reset()
    mat = materials.create(O, mset, ["straw"])
    # one flexible straw along +x, clamped at its first segment, bending under its own weight
    groups, joints = clumps.add_segmented_straw([(np.array([0.0, 0.0, 0.1]), 0.0)], mat["straw"])
    segs = groups[0]
    O.bodies[segs[0]].state.blockedDOFs = "xyzXYZ"
    young = O.materials[mat["straw"]].young
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()],
                                 [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(), Ip2_FrictMat_FrictMat_MindlinPhys()],
                                 [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True,
                                                                            always_use_moment_law=True),
                                  Law2_ScGeom_MindlinPhys_Mindlin()]),
                 NewtonIntegrator(damping=0.5, gravity=(0, 0, -9.81))]
    O.dt = min(1e-5, clumps.hinge_time_step(groups, c, young))
    hinges = clumps.bond_straw_joints(joints, c, young)
    O.run(int(0.3 / O.dt), True)
    st = [O.bodies[i].state for i in segs]
    # segment axis angles (pitch) and the hinge points (mid-way between the two joint spheres)
    ang = []
    for i in segs:
        mem = sorted(O.bodies[i].shape.members.keys())
        d = O.bodies[mem[-1]].state.pos - O.bodies[mem[0]].state.pos
        ang.append(math.atan2(-d[2], d[0]))
    hinge_x = [0.5 * (O.bodies[a].state.pos[0] + O.bodies[b].state.pos[0]) for a, b in joints]
    # static moment of the segments beyond each hinge about it (gravity only)
    moments = [sum(s.mass * 9.81 * (s.pos[0] - hx) for s in st[k + 1:]) for k, hx in enumerate(hinge_x)]
    gap = max((O.bodies[a].state.pos - O.bodies[b].state.pos).norm() for a, b in joints)
    res[str(c)] = {"rel_rot": [ang[k + 1] - ang[k] for k in range(len(st) - 1)], "moments": moments,
                   "gap": gap, "n_hinges": len(hinges), "n_inter": len([i for i in O.interactions if i.isReal])}
# mass: the segments of a flexible straw weigh what the rigid straw does
O.reset()
mat = materials.create(O, mset, ["straw"])
rigid = clumps.add_straw([(np.array([0.0, 0.0, 0.1]), 0.0)], mat["straw"])
groups, _ = clumps.add_segmented_straw([(np.array([0.0, 0.1, 0.1]), 0.0)], mat["straw"])
res["mass_rigid"] = O.bodies[rigid[0]].state.mass
res["mass_flexible"] = sum(O.bodies[i].state.mass for i in groups[0])
json.dump(res, open(OUT, "w"))
"""


def test_flexible_straw_bends_as_its_hinge_compliance_says(tmp_path):
    """straw_bending: a clamped flexible straw sags under its own weight; each hinge's rotation is
    its compliance x the static moment of the segments beyond it (rigid segments + linear
    hinges), and ten times the compliance bends it ten times more."""
    res = _yade_script(tmp_path, "COMPLIANCES = [100.0, 1000.0]\n" + CANTILEVER, timeout=200)
    for c, r in ((100.0, res["100.0"]), (1000.0, res["1000.0"])):
        assert r["n_hinges"] == 2 and r["n_inter"] == 2          # only the two hinges interact
        for rot, m in zip(r["rel_rot"], r["moments"]):
            assert rot > 0                                       # the tip sags (rotates down)
            assert rot == pytest.approx(c * m, rel=0.03)
        assert r["gap"] == pytest.approx((0.059 - 0.005) / 20, rel=0.01)   # hinges hold together
    ratio = res["1000.0"]["rel_rot"][0] / res["100.0"]["rel_rot"][0]
    assert ratio == pytest.approx(10.0, rel=0.05)
    # without the overlap correction the segments would weigh 3.4 % more
    assert res["mass_flexible"] == pytest.approx(res["mass_rigid"], rel=0.01)


HINGES_BESIDE_BONDED_SOIL = """
from yade import *
from yade.wrapper import *
import numpy as np
from paddydem.sim import materials, clumps
mset = materials.load()
mat = materials.create(O, mset, ["soil_plough", "straw", "steel"], bonded={"soil_plough": (6e4, 6e4)})
O.bodies.append([utils.sphere((0.5, 0, 0.01), 0.01, material=mat["soil_plough"]),
                 utils.sphere((0.5195, 0, 0.01), 0.01, material=mat["soil_plough"])])
groups, joints = clumps.add_segmented_straw([(np.array([0.0, 0.0, 0.1]), 0.0)], mat["straw"])
# the tillage scene's engines: the bonded soil's Ip2 bonds the touching soil at the first step
loop, extra = materials.contact_engines(mset, mat, bonded=("soil_plough",), wall_names=("steel",))
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]), loop,
             NewtonIntegrator(damping=0.0, gravity=(0, 0, -9.81))] + extra
O.dt = 1e-6
clumps.bond_straw_joints(joints, 10.0, O.materials[mat["straw"]].young)
O.run(20, True)
hinges = [O.interactions[a, b] for a, b in joints if O.interactions.has(a, b)]
soil = O.interactions[0, 1]
json.dump({"hinges_intact": sum(1 for i in hinges if i.isReal and not i.phys.cohesionBroken),
           "n_joints": len(joints), "hinge_adhesion": min(i.phys.normalAdhesion for i in hinges),
           "soil_bonded": (not soil.phys.cohesionBroken), "soil_adhesion": soil.phys.normalAdhesion,
           "soil_fragile": soil.phys.fragile}, open(OUT, "w"))
"""


def test_straw_hinges_survive_the_soil_bonding_step(tmp_path):
    """The bonded soil's first-step bonding does not touch the straw hinges (it used to read the
    straw's FrictMat as a CohFrictMat and broke every hinge), and the soil still bonds with its
    own strength: 6e4 Pa x r^2 = 6 N."""
    res = _yade_script(tmp_path, HINGES_BESIDE_BONDED_SOIL, timeout=120)
    assert res["n_joints"] == 2 and res["hinges_intact"] == 2
    assert res["hinge_adhesion"] > 1e20
    assert res["soil_bonded"] and res["soil_fragile"]
    assert res["soil_adhesion"] == pytest.approx(6.0, rel=1e-6)


VISE = """
from yade import *
from yade.wrapper import *
from types import SimpleNamespace
from paddydem.sim import blades, clumps, probes
def vise(jaws, overlap_frac, wedge_time=0.0):
    \"\"\"A stubble in a vise of two tiller facets 0.12 m apart (the stubble is 90 mm wide), both
    closing at 0.5 m/s: the jaws are frame plates ("frame"), two blades of one shaft ("blades"),
    or one blade pushing alone ("one_blade"). Returns (stubble id, tiller, jam guard).\"\"\"
    O.reset()
    stub_mat = O.materials.append(FrictMat(young=1.6e7, poisson=0.3, density=120, frictionAngle=0.5))
    steel = O.materials.append(FrictMat(young=2e11, poisson=0.3, density=7865, frictionAngle=0.3))
    cid = clumps.add_stubble(clumps.stubble_spheres((0.0, 0.0), 0.2), stub_mat)
    def plate(x):
        return utils.facet([(x, -0.5, -0.5), (x, 0.5, -0.5), (x, 0.0, 1.0)], material=steel, fixed=True)
    ids = [O.bodies.append(plate(-0.06))] + ([] if jaws == "one_blade" else [O.bodies.append(plate(0.06))])
    til = blades.Tiller()
    if jaws == "frame":
        til.frame_ids = ids
    else:
        til.shafts.append(SimpleNamespace(name="front", ids=ids, blade_ids=[[i] for i in ids], lifted=False))
    jam = probes.StubbleJam(til, [cid], overlap_frac, echo=lambda *a: None, wedge_time=wedge_time)
    import builtins; builtins.jam = jam
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
                 InteractionLoop([Ig2_Facet_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()])] + [
                 TranslationEngine(translationAxis=(1 - 2 * k, 0, 0), velocity=0.5, ids=[i])
                 for k, i in enumerate(ids)] + [
                 NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
                 PyRunner(command="jam()", iterPeriod=5)]
    O.dt = 1e-5
    return cid, til, jam
"""

STUBBLE_VISE = VISE + """
cid, til, jam = vise("frame", 0.5)
out = {}
O.run(2500, True)                       # t = 0.025 s: the plates 20 mm from the outline
out["free_at_25ms"] = probes.jammed_members([cid], til.all_ids(), 0.5)
out["alive_at_25ms"] = O.bodies[cid] is not None
O.run(3500, True)                       # t = 0.06 s: the gap (0 mm) is far narrower than 90 mm
out["alive_at_60ms"] = O.bodies[cid] is not None
out["ids_left"] = jam.ids
out["events"] = jam.events
json.dump(out, open(OUT, "w"))
"""

STUBBLE_WEDGE = VISE + """
out = {}
for case in ("blades", "one_blade"):
    # the overlap rule at a full radius (not reached here): only the wedge can take it out
    cid, til, jam = vise(case, 1.0, wedge_time=0.002)
    O.run(6000, True)                       # t = 0.06 s
    out[case] = {"alive": O.bodies[cid] is not None, "events": jam.events,
                 "longest": {str(k): v for k, v in jam.longest_wedge.items()}}
json.dump(out, open(OUT, "w"))
"""


def test_a_stubble_squeezed_between_tiller_facets_is_taken_out(tmp_path):
    """The jam guard (probes.StubbleJam): a stubble closed in a vise of two tiller facets stays
    while it is free and is removed once a member is pushed half its radius into a facet, at the
    time the geometry says (contact at 30 ms, half a 6 mm radius 3 ms later at 1 m/s closing);
    the scene's list of stubbles loses it."""
    res = _yade_script(tmp_path, STUBBLE_VISE, timeout=120)
    assert res["free_at_25ms"] == [] and res["alive_at_25ms"]
    assert not res["alive_at_60ms"] and res["ids_left"] == []
    assert len(res["events"]) == 1
    ev = res["events"][0]
    assert ev["against"] == "frame" and ev["overlap_mm"] >= 3.0
    assert 0.035 <= ev["t_s"] <= 0.038


def test_a_stubble_wedged_between_two_blades_is_taken_out_after_the_wedge_time(tmp_path):
    """The wedge rule (probes.StubbleJam, ``stubble_wedge_time``): the vise's jaws as two blades
    of one shaft close on the stubble at 30 ms; with the overlap rule at a full radius (never
    reached) it is taken out 2 ms later as wedged, its overlap still under half a radius. One
    blade pushing it alone never wedges it."""
    res = _yade_script(tmp_path, STUBBLE_WEDGE, timeout=120)
    two, one = res["blades"], res["one_blade"]
    assert not two["alive"] and len(two["events"]) == 1
    ev = two["events"][0]
    print(ev)
    assert ev["rule"] == "wedged" and ev["against"] == "front"
    assert 0.002 <= ev["wedged_s"] <= 0.0022
    assert 0.030 <= ev["t_s"] <= 0.034 and ev["overlap_mm"] < 3.0
    assert one["alive"] and one["events"] == [] and one["longest"] == {}


TRACE_SUMS = """
from yade import *
from yade.wrapper import *
from paddydem.sim import blades, probes
import numpy as np
O.reset()
steel = O.materials.append(FrictMat(young=2e11, poisson=0.3, density=7865, frictionAngle=0.3))
soil = O.materials.append(FrictMat(young=5e6, poisson=0.3, density=2400, frictionAngle=0.5))
omega = 270 * 2 * math.pi / 60
sh = blades.build_shaft("front", (0.0, 0.075, 0.0), omega, 0.0, 0.0, 0.15, steel)
til = blades.Tiller(); til.shafts.append(sh)
# loose grains on a grid in the lower half of the blade circle (none touching a blade at t = 0:
# spheres too near a facet are dropped)
grains = []
for x in np.arange(-0.22, 0.221, 0.025):
    for y in np.arange(0.012, 0.14, 0.025):
        for z in np.arange(-0.24, -0.05, 0.025):
            if math.hypot(x, z) > 0.08:
                grains.append(utils.sphere((x, y, z), 0.01, material=soil))
ids = O.bodies.append(grains)
O.engines = [ForceResetter(), PyRunner(command="til.update(O.time)", iterPeriod=1),
             InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
             # the scene's law for grain-blade contacts. (Cundall-Strack puts the torque of a
             # facet contact at 2 sphere radii from the contact point, not at the facet: there
             # utils.sumTorques over facets is not the torque about the shaft; measured)
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()],
                             [Ip2_FrictMat_FrictMat_MindlinPhys()], [Law2_ScGeom_MindlinPhys_Mindlin()])
             ] + til.engines() + [NewtonIntegrator(damping=0.2, gravity=(0, 0, 0)),
             PyRunner(command="trace(); record()", iterPeriod=1)]
# grains overlapping a blade at the start would be thrown hard; take them out first
O.dt = 2e-5
O.step()
hit = {i.id2 if i.id1 in sh.ids else i.id1 for i in O.interactions if i.isReal and (i.id1 in sh.ids or i.id2 in sh.ids)}
for b in hit:
    O.bodies.erase(b)
trace = probes.ContactTrace(til, 1e-9, {soil: "soil"})
torque = {}
def record():
    torque[O.iter] = sh.torque(O.time + O.dt - til.t0)
import builtins; builtins.til = til; builtins.trace = trace; builtins.record = record
O.run(1500, True)
sums = {}
for row in trace.rows:
    sums[row[1]] = sums.get(row[1], 0.0) + row[8]
steps = sorted(k for k in sums if abs(torque.get(k, 0.0)) > 1e-3)
json.dump({"n_steps": len(steps), "n_rows": len(trace.rows),
           "pairs": [(sums[k], torque[k]) for k in steps]}, open(OUT, "w"))
"""


def test_contact_trace_shares_add_up_to_the_shaft_torque(tmp_path):
    """probes.ContactTrace at a threshold of ~0 logs every blade contact; in each step the
    logged torque shares add up to the shaft's torque from utils.sumTorques (the sign of the
    force on a facet, id1 or id2, included), so the trace names the bodies that make it. Up to
    1e-3: sumTorques takes each facet's force about its position after the step's move, the
    trace about the contact point (omega R dt / R ~ 6e-4 of the torque)."""
    res = _yade_script(tmp_path, TRACE_SUMS, timeout=200)
    assert res["n_steps"] > 100, res["n_steps"]
    err = [abs(a - b) for a, b in res["pairs"]]
    scale = max(abs(b) for _, b in res["pairs"])
    assert scale > 0.1
    assert max(err) <= 1e-3 * scale


STUBBLE_PULL = """
from yade import *
from yade.wrapper import *
from paddydem.sim import clumps, probes
import numpy as np
res = {}
for case, break_force, pull, stem in (("hold", 20.0, 10.0, 0.0), ("part", 20.0, 100.0, 0.0),
                                     ("part_strong", 200.0, 100.0, 0.0),
                                     ("stem_hold", 20.0, 10.0, 0.025), ("stem_part", 20.0, 100.0, 0.025)):
    O.reset()
    stub = O.materials.append(FrictMat(young=1.76e7, poisson=0.4, density=120, frictionAngle=0.5))
    cids, bonds = clumps.add_cuttable_stubble(clumps.stubble_spheres((0.0, 0.0), 0.0), stub,
                                              stem_piece_length=stem)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()],
                                 [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(), Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(), Law2_ScGeom_FrictPhys_CundallStrack()]),
                 NewtonIntegrator(damping=0.3, gravity=(0, 0, 0))]
    O.dt = 3.65e-5
    inter = clumps.bond_stubble_pieces([cids], [bonds], break_force, O.materials[stub].young, O.dt)
    pairs = [(min(a, b), max(a, b)) for a, b, _, _ in bonds]
    # a root quadrant pulled outwards, or the stem's top piece pushed sideways (a blade's blow)
    k = len(cids) - 4 if stem == 0 else max(range(len(cids)), key=lambda q: O.bodies[cids[q]].state.pos[2])
    pulled = [tuple(sorted(b[:2])) for b in bonds if k in (b[2], b[3])]
    for c in cids[:k] + cids[k + 1:]:
        O.bodies[c].state.blockedDOFs = "xyzXYZ"      # every piece but piece k held
    x0 = O.bodies[cids[k]].state.pos
    O.forces.setPermF(cids[k], Vector3(pull / math.sqrt(2), pull / math.sqrt(2), 0))
    O.run(3000, True)                                 # 0.11 s
    res[case] = {"n_bonds": len(pairs), "intact": probes.intact_pairs(pairs),
                 "pulled_bonds": len(pulled), "pulled_intact": probes.intact_pairs(pulled),
                 "moved_mm": 1e3 * (O.bodies[cids[k]].state.pos - x0).norm(),
                 "mass": sum(O.bodies[c].state.mass for c in cids), "n_pieces": len(cids),
                 "speed": max(O.bodies[c].state.vel.norm() for c in cids)}
    if case == "hold":
        # the jam guard erases pieces: their bonds count as broken, without a crash
        O.bodies.erase(cids[0], True)
        res[case]["intact_after_erase"] = probes.intact_pairs(pairs)
        res[case]["bonds_of_erased"] = sum(1 for b in bonds if 0 in (b[2], b[3]))
json.dump(res, open(OUT, "w"))
"""


def test_a_cuttable_stubble_holds_below_its_break_force_and_parts_above(tmp_path):
    """stubble_break_force (clumps.add_cuttable_stubble, bond_stubble_pieces): a stubble of 5
    bonded pieces weighs the seed root's 3.25 g; a root quadrant pulled outwards (the other
    pieces held) with half the break force stays bonded and moves < 1 mm; pulled with 5x it (more
    than its 4 interfaces of break_force each can hold) it parts and flies off; a 10x stronger
    stubble holds that pull and gives 10x as far as under the 10x smaller one (linear bonds).
    Bonds of an erased piece count as broken. The bonds' stiffness is stable at the scene's step
    (no body runs away). With the stem cut into pieces (stubble_stem_piece_length) the stem's
    top piece holds and snaps the same way."""
    res = _yade_script(tmp_path, STUBBLE_PULL, timeout=200)
    hold, part, strong = res["hold"], res["part"], res["part_strong"]
    for name, r in res.items():
        assert r["n_pieces"] == (10 if name.startswith("stem") else 5)
        assert r["mass"] == pytest.approx(3.25e-3, rel=0.01)
        assert r["n_bonds"] > 40 and r["pulled_bonds"] >= (1 if name.startswith("stem") else 10)
        assert r["speed"] < 50.0 or name.endswith("part")
    assert hold["intact"] == hold["n_bonds"] and hold["moved_mm"] < 1.0 and hold["speed"] < 0.5
    assert hold["intact_after_erase"] == hold["n_bonds"] - hold["bonds_of_erased"] > 0
    assert part["pulled_intact"] == 0 and part["moved_mm"] > 50.0
    assert part["intact"] == part["n_bonds"] - part["pulled_bonds"]   # only piece 1's bonds broke
    # held by the same elastic bonds: 10x the pull, 10x the give
    assert strong["intact"] == strong["n_bonds"]
    assert strong["moved_mm"] == pytest.approx(10.0 * hold["moved_mm"], rel=0.2)
    # stubble_stem_piece_length: the stem's top piece, struck sideways, bends back at half the
    # break force and snaps off at 5x it; only its own bonds break
    stem_hold, stem_part = res["stem_hold"], res["stem_part"]
    assert stem_hold["intact"] == stem_hold["n_bonds"] and stem_hold["moved_mm"] < 5.0
    assert stem_part["pulled_intact"] == 0 and stem_part["moved_mm"] > 50.0
    assert stem_part["intact"] == stem_part["n_bonds"] - stem_part["pulled_bonds"]


STUBBLE_MASS = """
from yade import *
from yade.wrapper import *
from paddydem.sim import clumps
res = {}
for scale in (1.0, 4.0):
    O.reset()
    stub = O.materials.append(FrictMat(young=1.76e7, poisson=0.4, density=120, frictionAngle=0.5))
    rigid = clumps.add_stubble(clumps.stubble_spheres((0.0, 0.0), 0.0), stub, mass_scale=scale)
    pieces, _ = clumps.add_cuttable_stubble(clumps.stubble_spheres((0.5, 0.0), 0.0), stub,
                                            mass_scale=scale)
    O.engines = [ForceResetter(), NewtonIntegrator(damping=0.0, gravity=(0, 0, 0))]
    O.dt = 1e-4
    O.forces.setPermF(rigid, Vector3(0.01, 0, 0))      # 10 mN pushes the rigid stubble along x
    x0 = O.bodies[rigid].state.pos[0]
    O.run(1000, True)                                  # 0.1 s
    st = O.bodies[rigid].state
    res[str(scale)] = {"mass": st.mass, "inertia": list(st.inertia),
                       "pieces_mass": sum(O.bodies[c].state.mass for c in pieces),
                       "travel": st.pos[0] - x0}
json.dump(res, open(OUT, "w"))
"""


def test_stubble_density_scale_scales_its_mass_and_inertia(tmp_path):
    """stubble_density_scale (clumps.add_stubble / add_cuttable_stubble mass_scale): x4 makes the
    rigid stubble and the 5 pieces of a cuttable one weigh 4 x the seed root's 3.25 g, with 4 x
    each principal inertia, and a steady force then accelerates the stubble 4 x less."""
    res = _yade_script(tmp_path, STUBBLE_MASS, timeout=120)
    plain, heavy = res["1.0"], res["4.0"]
    assert plain["mass"] == pytest.approx(3.25e-3, rel=0.01)
    assert plain["pieces_mass"] == pytest.approx(3.25e-3, rel=0.01)
    assert heavy["mass"] == pytest.approx(4 * plain["mass"], rel=1e-9)
    assert heavy["pieces_mass"] == pytest.approx(4 * plain["pieces_mass"], rel=1e-9)
    for a, b in zip(heavy["inertia"], plain["inertia"]):
        assert a == pytest.approx(4 * b, rel=1e-9)
    # F t^2 / (2 m): 10 mN for 0.1 s moves 3.25 g by 15 mm
    assert plain["travel"] == pytest.approx(0.01 * 0.1 ** 2 / 2 / 3.25e-3, rel=0.02)
    assert heavy["travel"] == pytest.approx(plain["travel"] / 4, rel=0.02)


ROLLBACK = """
import csv, builtins
from pathlib import Path
from yade import O
from paddydem import parameters
from paddydem.records import UnstableSimulation
from paddydem.sim import probes
from paddydem.sim.scenes import tillage as sc

class Rec:
    # what the scene needs of a run record: a folder and where each parameter came from
    def __init__(self, d, given):
        self.dir = Path(d); self.dir.mkdir(parents=True, exist_ok=True)
        self.param_source = {k: "table" for k in given}
    def path(self, name):
        return str(self.dir / name)

check = probes.check_finite
fault = {"at": None, "fired": 0}

def faulty(ids, what="soil"):
    # a blow-up seen once, in the middle of the tillage (the scene's own check runs as well)
    if fault["at"] is not None and not fault["fired"] and O.time > fault["at"]:
        fault["fired"] += 1
        raise UnstableSimulation("test: a body seen at 99 m/s")
    return check(ids, what)

probes.check_finite = faulty
GIVEN = dict(profile="smoke", stubble=1, straw_load_fraction=0.05, straw_start=0.05,
             clump_dt_scale=1.0, stubble_wedge_time=0.02, torque_split_period=10,
             duration=0.2, window_start=0.05, window_end=0.2, seed=1)
out = {}
# rollback None: the default (8 checkpoints a run)
for name, rollback, at in (("off", 0, None), ("on", None, None), ("fault", None, 0.15)):
    fault.update(at=at, fired=0)
    given = dict(GIVEN, **({} if rollback is None else {"unstable_rollback": rollback}))
    p = parameters.validate_values("tillage", dict(parameters.defaults("tillage"), **given))
    rec = Rec(f"runs/{name}", given)
    res = sc.run(p, rec)
    with open(rec.path("torque.csv")) as fh:
        rows = list(csv.reader(fh))[1:]
    with open(rec.path("torque_by_kind.csv")) as fh:
        kinds_t = [float(r[0]) for r in list(csv.reader(fh))[1:]]
    with open(rec.path("stubble_traj.csv")) as fh:
        traj = [(float(r[0]), int(r[1])) for r in list(csv.reader(fh))[1:]]
    out[name] = {"t": [float(r[0]) for r in rows], "torque": [float(r[1]) for r in rows],
                 "kinds_t": kinds_t, "traj": traj, "time_end": O.time,
                 "results": {k: v for k, v in res.items() if isinstance(v, (int, float, str, list))}}
json.dump(out, open(OUT, "w"))
"""


def test_a_blow_up_goes_back_to_a_checkpoint_and_on_at_half_the_step(tmp_path):
    """unstable_rollback (sim.checkpoint): a smoke bin with stubbles and a little straw, 0.2 s
    of tillage, three times. Taking checkpoints changes nothing (bit for bit the run without
    them). A blow-up seen mid-run (injected into the scene's check) sends the run back to a
    checkpoint before it and on at half the step: it ends at the same time (the settling after
    included), its series have no repeated or missing stretch, it is the plain run up to the
    checkpoint, and its torque after it, and its window's mean over time, stay those of the run (measured: 4.54
    against 4.50 N m after it, 7.29 against 7.30 N m over the window)."""
    import numpy as np
    res = _yade_script(tmp_path, ROLLBACK, timeout=600)
    off, on, fault = res["off"], res["on"], res["fault"]
    # checkpoints alone: the same run
    assert on["torque"] == off["torque"] and on["t"] == off["t"] and on["traj"] == off["traj"]
    for k in ("torque_front_Nm", "dt_s", "steps", "n_soil", "stubble_jammed_n"):
        assert on["results"][k] == off["results"][k], k
    assert on["results"]["unstable_rollbacks"] == [] and on["results"]["steps_run"] == on["results"]["steps"]
    # the rollback
    rb = fault["results"]["unstable_rollbacks"]
    assert len(rb) == 1 and fault["results"]["unstable_attempts"] == []
    dt0 = off["results"]["dt_s"]
    assert rb[0]["dt_s"] == pytest.approx(0.5 * dt0, rel=1e-12)
    assert fault["results"]["dt_s"] == pytest.approx(0.5 * dt0, rel=1e-12)
    assert fault["results"]["dt_retry_scale"] == 0.5
    chunk = max(100, off["results"]["steps"] // 40) * dt0      # the check interval [s]
    every = 40 // 8                                              # 8 checkpoints a run (default)
    n_chunks = math.ceil(on["results"]["steps"] / max(100, on["results"]["steps"] // 40))
    assert on["results"]["checkpoints_n"] == math.ceil(n_chunks / every)
    # back to the newest checkpoint taken one clean check interval before the stretch in which
    # the blow-up was seen: 2 to every + 1 intervals back
    back = rb[0]["t_unstable_s"] - rb[0]["t_back_s"]
    assert 2 * chunk - 1e-9 <= back <= (every + 1) * chunk + 1e-9
    assert fault["results"]["checkpoint_cost_s"] > 0 and on["results"]["checkpoint_cost_s"] > 0
    # it ends when the plain run ends, having run the redone stretch twice as finely
    assert fault["time_end"] == pytest.approx(off["time_end"], abs=dt0)
    # steps: up to the blow-up at the old step, from the checkpoint on at half of it
    assert fault["results"]["steps_run"] == pytest.approx(
        rb[0]["t_unstable_s"] / dt0 + 2 * (0.2 - rb[0]["t_back_s"]) / dt0, abs=3)
    # the series: strictly increasing times (the discarded stretch cut out), no gap wider than
    # a probe period at the old step
    for t in (fault["t"], fault["kinds_t"]):
        d = np.diff(t)
        assert (d > 0).all()
        assert d.max() < 11 * dt0
    for sid in {i for _, i in fault["traj"]}:
        ts = [t for t, i in fault["traj"] if i == sid]
        assert (np.diff(ts) > 0).all()
    # the torque before the checkpoint is the plain run's; after it the half step's, close to it
    t_back = rb[0]["t_back_s"]
    n_same = sum(1 for t in off["t"] if t < t_back - 1e-9)
    assert fault["torque"][:n_same] == off["torque"][:n_same] and n_same > 100
    tail_off = np.mean([q for t, q in zip(off["t"], off["torque"]) if t > t_back])
    tail_fault = np.mean([q for t, q in zip(fault["t"], fault["torque"]) if t > t_back])
    print("torque after the rollback point [N m]: plain", tail_off, "rolled back", tail_fault)
    assert tail_fault == pytest.approx(tail_off, rel=0.2)
    # the window's mean is over time: the half step's twice as many samples weigh half as much
    # each (tillage_metrics.mean_power; an unweighted mean read 6.24 against 7.30 N m here)
    print("window torque [N m]: plain", off["results"]["torque_front_Nm"], "rolled back",
          fault["results"]["torque_front_Nm"])
    assert fault["results"]["torque_front_Nm"] == pytest.approx(off["results"]["torque_front_Nm"], rel=0.1)


def test_stubble_areal_spaces_the_slices_hills_for_the_seeds_density(tmp_path):
    """stubble_areal (clumps.stubble_positions, doctested there) reaches the scene: in a 0.15 m
    slice the row's own hill spacing (0.278 m) puts 3 stubbles on a 1.0 m bin (x 0.05-0.95 m),
    24 per m2; stubble_areal 1 spaces them 1 / (12 x 0.15) = 0.556 m apart for the seed's 12 per
    m2 (2 stubbles), and the soil fills the missing root ball's place (the standard runs: 3 vs 5
    stubbles, +83 soil spheres, data/tillage/stubble_areal_2026-12-24/). A few milliseconds of
    tillage and no settling: the count is fixed when the bin is built."""
    rows = [{"description": f"areal{a}", "profile": "smoke", "seed": 1, "length": 1.0,
             "stubble": 1, "stubble_areal": a, "settle_time": 0.0, "duration": 0.004,
             "window_start": 0.001, "window_end": 0.004} for a in (0, 1)]
    plain, areal = [r["results"] for r in run_scene(tmp_path, rows)]
    assert plain["n_stubble"] == 3 and areal["n_stubble"] == 2
    # the same packing: one root ball fewer leaves more soil
    assert areal["n_soil"] > plain["n_soil"]
