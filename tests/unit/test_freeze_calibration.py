"""scripts/freeze_calibration.py: every stage's runs in one file per group, the shared stages of
the profile included and another target's stages left out; nothing overwritten."""
import json

import pandas as pd
import pytest


def _sub(root, name, n):
    d = root / name
    d.mkdir()
    pd.DataFrame({"description": [f"{name}_r{i}" for i in range(n)], "r.x": range(n)}).to_csv(
        d / "responses.csv", index=False)


def test_freeze_collects_the_study_and_its_shared_stages(tmp_path, load_script):
    mod = load_script("freeze_calibration")
    out = tmp_path / "out"
    out.mkdir()
    (out / "calib_standard_a26").mkdir()
    (out / "calib_standard_a26" / "summary.json").write_text(json.dumps({"profile": "standard"}))
    (out / "calib_standard_a26" / "bbd_anova.md").write_text("| x |")
    (out / "calib_standard_a26" / "heap.png").write_bytes(b"png")
    for name, n in [("calib_standard_pb", 12), ("calib_standard_shear_f", 12),
                    ("calib_standard_shear_v0", 4), ("calib_standard_a26_sa_centre", 2),
                    ("calib_standard_a26_sa", 6), ("calib_standard_a26_bbd", 16),
                    ("calib_standard_a26_verify0", 4), ("calib_standard_a26_verify1", 4),
                    ("calib_standard_a26_shear_check", 4), ("calib_standard_a28_sa", 6),
                    ("calib_standard_a28_verify0", 4)]:
        _sub(out, name, n)
    dest = tmp_path / "frozen"
    mod.freeze(out, "calib_standard_a26", dest)
    shear = pd.read_csv(dest / "shear_responses.csv")
    assert shear.groupby("stage").size().to_dict() == {"shear_check": 4, "shear_f": 12, "shear_v0": 4}
    sa = pd.read_csv(dest / "sa_responses.csv")
    assert sa.groupby("stage").size().to_dict() == {"sa": 6, "sa_centre": 2}     # not a28's
    assert len(pd.read_csv(dest / "verify_responses.csv")) == 8
    assert len(pd.read_csv(dest / "pb_responses.csv")) == 12
    assert (dest / "heap.png").read_bytes() == b"png" and (dest / "summary.json").is_file()
    assert not (dest / "pb_anova.md").exists()          # not written by this fake study
    # nothing overwritten, and no half-written folder
    with pytest.raises(SystemExit, match="exists"):
        mod.freeze(out, "calib_standard_a26", dest)
    with pytest.raises(SystemExit, match="no such file"):
        mod.freeze(out, "calib_standard_a30", tmp_path / "other")
    assert not (tmp_path / "other").exists()
