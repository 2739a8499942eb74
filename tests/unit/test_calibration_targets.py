"""Targets are inputs: the command line's and the file's are checked before a study starts, with
one-line errors naming the option or the file and field, exit 2, and no study folder made."""
import json

import pytest

from paddydem import calibration, paths


@pytest.mark.parametrize("argv, message", [
    (["--target-angle", "95"], "--target-angle 95 deg: outside the allowed range (0, 90) deg"),
    (["--target-angle", "0"], "outside the allowed range (0, 90)"),
    (["--target-shear", "50e3:60e3,100e3"], "expected sigma:tau pairs [Pa]"),
    (["--target-shear", "50e3:60e3,100e3:x"], "100e3:x is not a pair of numbers"),
    (["--target-shear", "50e3:-5,100e3:80e3"], "the target at 50000 Pa is -5 Pa; it must be > 0"),
    (["--target-shear", "50e3:6e4"], "at least 2 are needed"),
    (["--target-shear", "5e7:1,1e5:2"], "normal stress 5e+07 Pa outside the allowed range [1000, 1e+06]"),
    (["--target-shear", "5e4:1,5e4:2"], "normal stress 50000 Pa given twice"),
])
def test_a_bad_target_stops_the_study_before_it_starts(argv, message, refused):
    assert message in refused("study_calibration", argv + ["--profile", "smoke"])


def test_the_targets_file_is_checked_field_by_field(tmp_path):
    good = json.loads((paths.TARGETS / "calibration_targets.json").read_text())
    assert calibration.load_targets()["angle_of_repose_deg"]["value"] == good["angle_of_repose_deg"]["value"]
    bad = dict(good, angle_of_repose_deg={"value": 120.0, "unit": "deg"})
    p = tmp_path / "targets.json"
    p.write_text(json.dumps(bad))
    with pytest.raises(ValueError, match=r"targets.json: angle_of_repose_deg.value 120 deg: "
                                         r"outside the allowed range \(0, 90\) deg"):
        calibration.load_targets(p)
    shear = dict(good, direct_shear={"targets_Pa": {"50000": 59210.0}})
    p.write_text(json.dumps(shear))
    with pytest.raises(ValueError, match="direct_shear.targets_Pa: 1 normal stress"):
        calibration.load_targets(p)
    p.write_text(json.dumps({"direct_shear": good["direct_shear"]}))
    with pytest.raises(ValueError, match="no field angle_of_repose_deg"):
        calibration.load_targets(p)
