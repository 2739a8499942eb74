"""scripts/calibrate_tillage_bonds.py: the Mohr-Coulomb fit per bond strength and the bond that gives
the target cohesion, on made-up shear strengths (the shear physics is tested in tests/scenes)."""
import math

import pandas as pd
import pytest


def made_up(bond, sigma):
    # [Pa] cohesion rising with log bond strength (10 kPa per decade above 10 kPa), slope 0.3
    return 10e3 * math.log10(bond / 1e4) + 0.3 * sigma


@pytest.fixture
def mod(load_script):
    return load_script("calibrate_tillage_bonds")


def test_bond_for_target_cohesion(mod):
    bonds, sigmas = [6e4, 3e5, 1e6], [50e3, 100e3, 150e3]
    rows = mod.rows_for({"box_width": 0.06}, bonds, sigmas)
    assert len(rows) == 9 and len({r["description"] for r in rows}) == 9
    df = pd.DataFrame([{"description": r["description"],
                        "r.tau_strength_Pa": made_up(r["bond_strength"], r["normal_stress"])}
                       for r in rows])
    per_bond, solution = mod.analyse(df, bonds, sigmas, 20e3)
    for e in per_bond:
        assert e["c_Pa"] == pytest.approx(10e3 * math.log10(e["bond_strength_Pa"] / 1e4), abs=1)
        assert e["tan_phi"] == pytest.approx(0.3)
    # c = 20 kPa at 10^(2) x 1e4 = 1 MPa: on the grid's last point
    assert solution == pytest.approx(1e6, rel=1e-6)
    _, none = mod.analyse(df, bonds, sigmas, 50e3)
    assert none is None


def test_a_missing_run_leaves_its_bond_unfitted(mod):
    bonds, sigmas = [6e4, 3e5], [50e3, 150e3]
    rows = mod.rows_for({}, bonds, sigmas)[:-1]
    df = pd.DataFrame([{"description": r["description"],
                        "r.tau_strength_Pa": made_up(r["bond_strength"], r["normal_stress"])}
                       for r in rows])
    per_bond, solution = mod.analyse(df, bonds, sigmas, 15e3)
    assert "c_Pa" in per_bond[0] and "c_Pa" not in per_bond[1]
    assert solution is None


def test_bad_bond_list_is_one_line(mod):
    with pytest.raises(SystemExit, match="--bonds"):
        mod.parse_list("6e4,abc", "--bonds")
    with pytest.raises(SystemExit, match="> 0"):
        mod.parse_list("0,1e5", "--bonds")
