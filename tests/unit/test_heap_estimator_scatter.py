"""scripts/heap_estimator_scatter.py on synthetic repose records: settings are grouped by their
parameters without the seed, and the scatter is the pooled within-setting sd of each estimator."""
import importlib.util
import json

import pytest

from paddydem import paths

from test_heap import random_heap

spec = importlib.util.spec_from_file_location("hes", paths.SCRIPTS / "heap_estimator_scatter.py")
hes = importlib.util.module_from_spec(spec)
spec.loader.exec_module(hes)


def write_run(root, name, params, spheres, scene="repose", status="ok"):
    d = root / "runs" / name
    d.mkdir(parents=True)
    (d / "record.json").write_text(json.dumps({"scene": scene, "status": status,
                                               "params": params}))
    with open(d / "heap.csv", "w") as fh:
        fh.write("x_m,y_m,z_m,r_m\n")
        for s in spheres:
            fh.write("%.6g,%.6g,%.6g,%.6g\n" % s)


def test_groups_by_setting_and_pools(tmp_path):
    # two settings (25 and 35 deg heaps), two seeds each, plus a failed run and a shear run that
    # must be skipped
    for ang in (25.0, 35.0):
        for seed in (1, 2):
            write_run(tmp_path, f"a{int(ang)}_s{seed}", {"friction_ss": ang / 50, "seed": seed},
                      random_heap(ang, seed=seed))
    write_run(tmp_path, "bad", {"friction_ss": 0.5, "seed": 3}, random_heap(25.0), status="failed")
    write_run(tmp_path, "sh", {"friction_ss": 0.5, "seed": 4}, random_heap(25.0), scene="shear")
    heaps = hes.load_heaps([tmp_path])
    assert len(heaps) == 4
    rows = {r["estimator"]: r for r in hes.scatter_table(heaps)}
    for r in rows.values():
        assert r["n_settings"] == 2 and r["n_heaps"] == 4 and r["df"] == 2
        # the two settings are 10 deg apart; the within-setting sd knows nothing of that
        assert r["sd_deg"] < 2.0
        assert r["mean_deg"] == pytest.approx(30.0, abs=1.5)


def test_no_repeats_is_a_clear_error(tmp_path, capsys):
    write_run(tmp_path, "a_s1", {"friction_ss": 0.5, "seed": 1}, random_heap(30.0))
    with pytest.raises(SystemExit, match="2 seeds"):
        hes.main([str(tmp_path)])
    with pytest.raises(SystemExit, match="no runs/"):
        hes.main([str(tmp_path / "nothing")])


def test_a_run_shared_by_two_studies_counts_once(tmp_path):
    # studies that share stages hold the same (setting, seed) run twice: a zero difference that
    # would shrink every estimator's sd
    a, b = tmp_path / "study_a", tmp_path / "study_b"
    for root in (a, b):
        for seed in (1, 2):
            write_run(root, f"c_s{seed}", {"friction_ss": 0.6, "seed": seed},
                      random_heap(30.0, seed=seed))
    assert len(hes.load_heaps([a, b])) == 2
    one = hes.scatter_table(hes.load_heaps([a]))
    both = hes.scatter_table(hes.load_heaps([a, b]))
    assert [r["sd_deg"] for r in both] == [r["sd_deg"] for r in one]
