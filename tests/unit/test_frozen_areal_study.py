"""The standard study at the seed's stubble density, from its frozen records
(data/tillage/areal_study_2026-12-25/README.md; docs/tillage.md "Seventh run").

1. The nine runs resumed from earlier folders are those runs, unchanged.
2. Against the sixth run (same design, packings and profile, 5 stubbles a slice instead of 3) the
   power reads +2.3 % (p < 0.001), the burial rate no different.
3. The refit from the records keeps the seed's three PC main effects at p < 1e-5, M has none, and
   13 of 17 runs lie in the seed's power band.
4. The optimum (Ln 0, 240 r/min, 1.2 m/s) verified on three packings, both responses inside the
   reduced models' 95 % PI for a mean of 3.
"""
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from paddydem import paths, rsm
from paddydem.records import study_records

TIL = paths.DATA / "tillage"
STUDY = TIL / "areal_study_2026-12-25"
POINT = ("rear_offset_z", "rotation_speed", "forward_speed", "seed")
PC, M = "power_total_0.9m_kW", "straw_burial_rate_pct"


def test_the_resumed_runs_are_the_earlier_runs_and_every_run_has_the_seeds_density():
    runs = study_records(STUDY)
    assert len(runs) == 17
    # run05 ran in both folders; the study resumed the first (2026-12-24) one
    earlier = {**study_records(TIL / "stubble_areal_centre_2026-12-25"),
               **study_records(TIL / "stubble_areal_2026-12-24")}
    assert sorted(earlier) == ["run05", "run06", "run07", "run08", "run13", "run14", "run15",
                               "run16", "run17"]
    for run, r in runs.items():
        assert r["status"] == "ok" and r["params"]["stubble_areal"] == 1, run
        assert r["results"]["n_stubble"] == 3 and r["results"]["eff.straw_density_scale"] == 4.0
        if run in earlier:
            assert r == earlier[run], run
    assert {r["git_commit"][:7] for n, r in runs.items() if n not in earlier} == {"b4988f5"}


def test_the_seeds_stubble_density_raises_the_power_and_leaves_the_burial():
    new, base = study_records(STUDY), study_records(TIL / "wedge_study_2026-12-21")
    assert set(new) == set(base)
    shift, dm = [], []
    for run, r in new.items():
        assert all(r["params"][k] == base[run]["params"][k] for k in POINT), run
        shift.append(100 * (r["results"][PC] / base[run]["results"][PC] - 1))
        dm.append(r["results"][M] - base[run]["results"][M])
    shift = np.array(shift)
    assert shift.mean() == pytest.approx(2.29, abs=0.01) and shift.std(ddof=1) == pytest.approx(2.12, abs=0.01)
    assert stats.ttest_1samp(shift, 0.0).pvalue == pytest.approx(3.9e-4, rel=0.05)
    assert (shift < 0).sum() == 3
    assert stats.ttest_1samp(dm, 0.0).pvalue > 0.5


def test_the_refit_keeps_the_seeds_power_effects_and_finds_no_burial_effect():
    design = pd.read_csv(STUDY / "design_coded.csv")
    runs = study_records(STUDY)
    data = design.assign(PC=[runs[d]["results"][PC] for d in design["description"]],
                         M=[runs[d]["results"][M] for d in design["description"]])
    full = rsm.quadratic_terms("ABC")
    pc = rsm.fit(data, "PC", terms=full)
    for t, coef in (("A", 4.446), ("B", 2.259), ("C", 3.900)):
        assert pc.coefficients[t] == pytest.approx(coef, abs=1e-3)
        assert pc.anova.loc[t, "p"] < 1e-5
    assert pc.anova.loc["Lack of Fit", "p"] > 0.5
    m = rsm.fit(data, "M", terms=full)
    assert all(m.anova.loc[t, "p"] > 0.1 for t in "ABC")
    centre = data[(data[["A", "B", "C"]] == 0).all(axis=1)]
    assert len(centre) == 5 and centre["PC"].std(ddof=1) == pytest.approx(0.59, abs=0.005)
    inside = data["PC"].between(10.5, 22.6)
    assert inside.sum() == 13
    assert sorted(data.loc[~inside, "description"]) == ["run04", "run05", "run08", "run09"]


def test_the_optimum_verified_on_three_packings_inside_its_prediction_interval(frozen_verification):
    summary, runs = frozen_verification(STUDY, {"PC": PC, "M": M})
    assert summary["optimum"]["natural"] == {"rear_offset_z": 0.0, "forward_speed": 1.2,
                                             "rotation_speed": pytest.approx(240 * np.pi / 30)}
    for rec in runs.values():
        assert rec["params"]["stubble_areal"] == 1 and rec["results"]["n_stubble"] == 3
    assert summary["verification"]["PC"]["mean"] == pytest.approx(12.79, abs=0.005)
    assert summary["verification"]["M"]["mean"] == pytest.approx(91.91, abs=0.005)
