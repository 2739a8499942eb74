"""The per-pair contact values (materials.PairFixer) in a real YADE scene.

The fixer sets each interaction's rolling limit, rolling stiffness and DMT adhesion from its
material pair. It visits only the interactions made real since its last call; this checks that
this is the same, bitwise, as visiting every interaction on every call, and that no interaction
is left with the global values.
"""
import json
import os
import subprocess
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import sys, json, random
sys.path.insert(0, {lib!r})
from yade import O, utils
from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Wall_Aabb,
                          NewtonIntegrator)
from paddydem import parameters
from paddydem.sim import materials
from paddydem.sim.scenes import repose

p = dict(parameters.defaults("repose"), surface_energy=3.0, rolling_ss=0.25, rolling_sb=0.1,
         young_scale=4.0)
mset = repose.material_set(p)


def scene(full):
    O.reset()
    ids = materials.create(O, mset, ["soil_plough", "steel", "stubble"])
    O.bodies.append(utils.wall((0, 0, 0), axis=2, sense=1, material=ids["steel"]))
    rng = random.Random(5)
    for k in range(160):
        # a loose column of two materials falling onto the floor: contacts form all the time
        pos = ((k % 4) * 0.021 + rng.uniform(-1e-3, 1e-3), ((k // 4) % 4) * 0.021,
               0.012 + (k // 16) * 0.021)
        mat = ids["stubble"] if k % 5 == 0 else ids["soil_plough"]
        O.bodies.append(utils.sphere(pos, rng.uniform(0.008, 0.010), material=mat))
    loop, extra = materials.contact_engines(mset, ids, rolling=True, adhesion=True,
                                            fixer_period=10)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
                 loop, NewtonIntegrator(damping=0.0, gravity=(0, 0, -9.81))] + extra
    import builtins
    fixer = builtins._paddydem_pair_fixer
    if full:

        class Full(type(fixer)):
            def __call__(self):
                self.last_iter = -1         # every interaction, every call (the old pass)
                materials.PairFixer.__call__(self)
        fixer.__class__ = Full
    O.dt = 0.5 * utils.PWaveTimeStep()
    O.run(10000, True)
    pos = [list(b.state.pos) + list(b.state.angVel) for b in O.bodies]
    # every real Mindlin interaction carries its pair's values after a last pass
    fixer.last_iter = -1
    wrong = 0
    before = {{}}
    for i in O.interactions:
        if i.isReal and hasattr(i.phys, "maxBendPl"):
            before[(i.id1, i.id2)] = (i.phys.maxBendPl, i.phys.kr, i.phys.adhesionForce)
    n_before = fixer.n_set
    fixer()
    for i in O.interactions:
        key = (i.id1, i.id2)
        if key in before and before[key] != (i.phys.maxBendPl, i.phys.kr, i.phys.adhesionForce):
            wrong += 1
    return {{"pos": pos, "n_set": n_before, "calls": fixer.calls, "n_real": len(before),
            "wrong": wrong}}


inc = scene(False)
full = scene(True)
json.dump({{"inc": inc, "full": full}}, open({out!r}, "w"))
"""


def test_incremental_pair_fixer_is_the_full_pass(tmp_path):
    out = tmp_path / "out.json"
    script = tmp_path / "script.py"
    script.write_text(textwrap.dedent(SCRIPT.format(lib=str(ROOT / "lib"), out=str(out))))
    proc = subprocess.run(["nice", "yade", "-n", "--threads=1", "-x", str(script)], cwd=tmp_path,
                          env=dict(os.environ, OMP_NUM_THREADS="1"), capture_output=True,
                          text=True, timeout=300)
    assert out.exists(), proc.stdout[-3000:] + proc.stderr[-3000:]
    res = json.loads(out.read_text())
    inc, full = res["inc"], res["full"]
    assert inc["n_real"] > 50, inc["n_real"]           # a real pile with many contacts
    # the same trajectory, bit for bit
    assert inc["pos"] == full["pos"]
    # and no interaction had a value that a full pass changes
    assert inc["wrong"] == 0 and full["wrong"] == 0
    # while visiting far fewer interactions
    assert inc["calls"] == full["calls"]
    assert inc["n_set"] < 0.5 * full["n_set"], (inc["n_set"], full["n_set"])
