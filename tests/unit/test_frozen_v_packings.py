"""The forward speed's effect on two more packings (data/tillage/v_packings_2026-12-25/README.md),
recomputed from the frozen records: at Ln -40 mm, 270 r/min the areal study's reduced PC model
predicts v 0.6 and 1.2 m/s on packings 2 and 3 within its 95 % PI, and v adds 7.2-7.6 kW on each
(the model's 7.8); M's count of straws left on the surface does not move with v on either,
against packing 1's within-layout +4.8 points."""
import importlib.util
import math

import pytest

from paddydem import paths, rsmstudy
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
W270 = 28.2743338823081


def _study_tillage():
    spec = importlib.util.spec_from_file_location("study_tillage", paths.ROOT / "scripts" / "study_tillage.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_pc_at_two_off_design_points_on_new_packings_is_inside_the_models_pi():
    st = _study_tillage()
    data = rsmstudy.load(TIL / "areal_study_2026-12-25", st.RESPONSES)
    _, fits = rsmstudy.analyse(data, st.FACTORS, st.RESPONSES)
    runs = study_records(TIL / "v_packings_2026-12-25")
    assert sorted(runs) == ["v06_s2", "v06_s3", "v12_s2", "v12_s3"]
    for rec in runs.values():
        p = rec["params"]
        assert rec["status"] == "ok" and p["rear_offset_z"] == -0.04 and p["stubble_areal"] == 1
        assert p["rotation_speed"] == pytest.approx(W270) and p["seed"] in (2, 3)
    for c, tag in ((-1, "06"), (1, "12")):
        sims = [runs[f"v{tag}_s{s}"]["results"]["power_total_0.9m_kW"] for s in (2, 3)]
        conf = fits["PC"].confirmation([0, 0, c], n=2)
        assert conf["pi_low"] <= sum(sims) / 2 <= conf["pi_high"], (c, sims, conf)
    assert fits["PC"].confirmation([0, 0, -1])["predicted"] == pytest.approx(11.482, abs=1e-3)


def test_the_v_effect_on_power_holds_per_packing_and_on_burial_it_does_not():
    runs = study_records(TIL / "v_packings_2026-12-25")
    areal = study_records(TIL / "areal_study_2026-12-25")
    centre = {areal[r]["params"]["seed"]: areal[r]["results"] for r in ("run14", "run15")}
    assert sorted(centre) == [2, 3]
    for s, dpc, b_v in ((2, 7.633, 0.687), (3, 7.229, 0.712)):
        lo, hi = (runs[f"v{t}_s{s}"]["results"] for t in ("06", "12"))
        assert hi["power_total_0.9m_kW"] - lo["power_total_0.9m_kW"] == pytest.approx(dpc, abs=1e-3)
        assert math.log(hi["power_total_0.9m_kW"] / lo["power_total_0.9m_kW"]) / math.log(2) == \
            pytest.approx(b_v, abs=1e-3)
        # the centre run on the same packing lies between the two speeds
        assert lo["power_total_0.9m_kW"] < centre[s]["power_total_0.9m_kW"] < hi["power_total_0.9m_kW"]
        # M = 1 - k / N: the same straws (k of N) stay on the zone's surface at both speeds
        m_straw = 2.4816e-4
        n = lo["straw_surface_mass_before_kg"] / m_straw
        assert hi["straw_surface_mass_before_kg"] == lo["straw_surface_mass_before_kg"]
        k_lo, k_hi = (r["straw_surface_mass_after_kg"] / m_straw for r in (lo, hi))
        assert round(k_lo) == round(k_hi) and abs(k_lo - round(k_lo)) < 0.01
        assert abs(hi["straw_burial_rate_pct"] - lo["straw_burial_rate_pct"]) < 0.01
        assert round(n) == {2: 54, 3: 62}[s]
        # which straws are buried does change
        assert hi["straw_burial_rate_tracked_pct"] != lo["straw_burial_rate_tracked_pct"]
