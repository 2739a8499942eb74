"""scripts/calibration_cost.py on frozen calibration studies (the numbers of docs/calibration.md
"Where a study's time goes" come from it)."""
import importlib.util

import pandas as pd
import pytest

from paddydem import paths

FROZEN = paths.ROOT / "data" / "calibration" / "standard_2026-12-17e_a28_coupling"


def _load():
    spec = importlib.util.spec_from_file_location("calibration_cost",
                                                  paths.ROOT / "scripts" / "calibration_cost.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_stage_costs_add_up_to_every_run_of_the_study():
    cost = _load()
    df = cost.stage_costs(FROZEN)
    runs = pd.concat([pd.read_csv(f) for f in sorted(FROZEN.glob("*_responses.csv"))])
    total = df.iloc[-1]
    assert total["group"] == "all" and total["runs"] == len(runs) == 114
    assert df.iloc[:-1]["runs"].sum() == total["runs"]
    assert df.iloc[:-1]["core_s"].sum() == pytest.approx(total["core_s"])
    assert total["core_s"] == pytest.approx(runs["wall_time_s"].sum())
    # the table of docs/calibration.md: 48 shear runs, 3,001 core s, 43 % of 6,977
    shear = df[df["group"] == "shear"].iloc[0]
    assert shear["runs"] == 48 and shear["core_s"] == pytest.approx(3001.0, abs=1.0)
    assert shear["core_s"] / total["core_s"] == pytest.approx(0.43, abs=0.005)


def test_a_folder_without_responses_is_a_one_line_error(tmp_path, capsys):
    cost = _load()
    assert cost.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no *_responses.csv" in err[0]
