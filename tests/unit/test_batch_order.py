"""The batch's start order (paddydem.batch.longest_first + packing_first) on frozen tillage studies.

The recorded wall time of every run of a frozen study says how long a 2-core batch takes in a
given start order (batch.makespan: each worker takes the next line when free, as yade-batch does).
The order the batch writes from the scene's relative_cost must not be slower than table order, and
on these studies it is faster (numbers in batch.longest_first's docstring).
"""
import json

import pytest

from paddydem import batch, parameters, paths, tables

STUDIES = ["standard_study_2026-12-18_jam", "soft_straw_study_2026-12-18_partial"]


def _walls(study_dir):
    return {p.parent.name: json.loads(p.read_text())["wall_time_s"]
            for p in study_dir.glob("runs/*/record.json")}


def _orders(study_dir):
    rows = [r for _, r in tables.validate(study_dir / "design.table", "tillage")]
    walls = _walls(study_dir)
    rows = [r for r in rows if r["description"] in walls]      # a partial study: what ran
    header = tables.read_raw(study_dir / "design.table")[0]
    keys = parameters.packing_params("tillage")
    table_order = batch.packing_first(rows, keys)
    costs = [parameters.relative_cost("tillage", r, header) for r in rows]
    lpt = batch.packing_first(batch.longest_first(rows, costs), keys)
    return walls, table_order, lpt, costs, rows


@pytest.mark.parametrize("study", STUDIES)
def test_longest_first_shortens_a_frozen_study_on_two_cores(study):
    walls, table_order, lpt, _, _ = _orders(paths.DATA / "tillage" / study)
    before = batch.makespan([walls[r["description"]] for r in table_order], jobs=2)
    after = batch.makespan([walls[r["description"]] for r in lpt], jobs=2)
    ideal = sum(walls.values()) / 2.0
    assert after < before
    assert after <= 1.05 * ideal          # within 5 % of perfect balance
    print(f"{study}: table order {before / 60:.1f} min, longest first {after / 60:.1f} min, "
          f"ideal {ideal / 60:.1f} min")


def test_relative_cost_ranks_runs_as_their_recorded_wall_times_do():
    # the estimate is a ranking: slower forward speed = longer travel = more steps
    from scipy.stats import spearmanr
    walls, _, _, costs, rows = _orders(paths.DATA / "tillage" / STUDIES[0])
    rho = spearmanr(costs, [walls[r["description"]] for r in rows]).correlation
    assert rho > 0.7


def test_the_forecast_of_a_frozen_studys_second_half_from_its_first(tmp_path):
    """Six finished runs of the jam study scale the scene's relative cost to seconds; the
    forecast of the other eleven on 2 cores lies within 25 % of what they took."""
    study = paths.DATA / "tillage" / "standard_study_2026-12-18_jam"
    walls, table_order, _, _, rows = _orders(study)
    header = tables.read_raw(study / "design.table")[0]
    done = [(r, {"wall_time_s": walls[r["description"]]}) for r in rows[:6]]
    todo = rows[6:]
    f = batch.forecast("tillage", todo, done, header, jobs=2)
    costs = [parameters.relative_cost("tillage", r, header) for r in todo]
    actual = batch.makespan([walls[r["description"]] for r in batch.longest_first(todo, costs)], 2)
    assert f["basis_runs"] == 6 and len(f["run_walls_s"]) == 11
    assert f["makespan_s"] == pytest.approx(actual, rel=0.25), (f["makespan_s"], actual)
    assert batch.forecast("tillage", todo, [], header) is None


def _plan_on_frozen(tmp_path, capsys, name):
    """``--plan`` on a copy of a frozen study's table and 6 of its records: (rc, text, unchanged)."""
    import shutil
    study = paths.DATA / "tillage" / name
    out = tmp_path / name
    rows = [r for _, r in tables.validate(study / "design.table", "tillage")]
    for r in rows[:6]:
        dest = out / "s" / "runs" / r["description"]
        dest.mkdir(parents=True)
        shutil.copy(study / "runs" / r["description"] / "record.json", dest / "record.json")
    before = sorted(p for p in out.rglob("*"))
    rc = batch.main(["tillage", str(study / "design.table"), "--study", "s", "--out", str(out),
                     "--plan"])
    return rc, capsys.readouterr().out, sorted(p for p in out.rglob("*")) == before


def test_plan_writes_nothing_and_forecasts(tmp_path, capsys):
    """The study of today's standard profile: 6 runs done, the rest forecast."""
    rc, text, unchanged = _plan_on_frozen(tmp_path, capsys, "areal_study_2026-12-25")
    assert rc == 0 and "17 runs in design.table; 6 done, 11 to run" in text
    # run05 (made on 2026-12-24) generated the packing (packing_generated) and run06 waited for
    # it (packing_wait_s): both left out of the forecast's basis
    assert "forecast:" in text and "min on 2 job(s) (from 4 finished run(s)" in text
    assert unchanged


def test_plan_finds_the_runs_before_the_profile_preset_the_seeds_stubble_density(tmp_path, capsys):
    """The sixth run's records (2026-12-21) know no stubble_areal: they ran at its default 0,
    and the standard profile presets 1 since 2026-12-25 b, so none of them counts as done."""
    rc, text, unchanged = _plan_on_frozen(tmp_path, capsys, "wedge_study_2026-12-21")
    assert rc == 0 and "0 done, 17 to run (6 of them finished with other parameters" in text
    assert unchanged


def test_plan_finds_runs_made_with_another_profile_preset(tmp_path, capsys):
    """The jam study ran the standard profile's presets before 2026-12-21 g (the clumps at half
    the step, Table 3 straw, no wedge rule): its table lines are the same, its defaults too,
    only the profile's presets changed (batch.changed_params with the scene), so its runs are
    not reused under today's profile."""
    rc, text, unchanged = _plan_on_frozen(tmp_path, capsys, "standard_study_2026-12-18_jam")
    assert rc == 0 and "0 done, 17 to run (6 of them finished with other parameters" in text
    assert unchanged


@pytest.mark.parametrize("table, done", [
    ("stubble_areal_2026-12-24/areal.table", (5, 1)),           # its five lines: run05-08, run13
    ("stubble_areal_centre_2026-12-25/design.table", (5, 5))])  # the whole study's 17
def test_plan_counts_runs_whose_table_gave_the_profiles_own_presets(tmp_path, capsys, table, done):
    """The runs at stubble_areal 1 of 2026-12-24 were made from a table that gave three of the
    standard profile's presets as columns (clump_dt_scale 1.0, straw_density_scale 4,
    stubble_wedge_time 0.02); those of 2026-12-25 left them to the profile. Both ran the same
    scene (run05 of both reads the same power to the bit), so each folder's five records count
    as done under either folder's table (before 2026-12-25 b the 2026-12-24 runs were called
    stale under the study's own table)."""
    import shutil
    til = paths.DATA / "tillage"
    table = til / table
    for name, n_done in zip(("stubble_areal_2026-12-24", "stubble_areal_centre_2026-12-25"), done):
        runs = tmp_path / name / "runs"
        for rec in (til / name / "runs").glob("*/record.json"):
            (runs / rec.parent.name).mkdir(parents=True)
            shutil.copy(rec, runs / rec.parent.name / "record.json")
        rc = batch.main(["tillage", str(table), "--study", name, "--out", str(tmp_path), "--plan"])
        text = capsys.readouterr().out
        n = len(tables.validate(table, "tillage"))
        assert rc == 0 and f"{n} runs in {table.name}; {n_done} done, {n - n_done} to run" in text, (name, text)


def test_the_heaps_relative_cost_follows_their_steps():
    """The 58 heaps of the frozen 30 deg calibration (PB at x1 modulus, the rest at x3.4-3.7)."""
    import numpy as np
    import pandas as pd
    d = pd.concat([pd.read_csv(paths.DATA / "calibration" / "standard_2026-12-20d_a30_blocks"
                               / f"{stage}_responses.csv") for stage in ("pb", "sa", "bbd", "verify")])
    costs = [parameters.relative_cost("repose", {k[2:]: v for k, v in row.items() if k.startswith("p.")})
             for _, row in d.iterrows()]
    assert len(costs) == 58
    assert np.corrcoef(costs, d["r.steps"])[0, 1] > 0.9
