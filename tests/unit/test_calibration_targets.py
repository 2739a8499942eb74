"""Targets are inputs: the command line's and the file's are checked before a study starts, with
one-line errors naming the option or the file and field, exit 2, and no study folder made."""
import json

import pytest

from paddydem import calibration, paths


@pytest.mark.parametrize("argv, message", [
    (["--target-angle", "95"], "--target-angle 95 deg: outside the allowed range (5, 90) deg"),
    (["--target-angle", "0"], "outside the allowed range (5, 90)"),
    (["--target-angle", "0.648"], "(in radians? 0.648 rad is 37.13 deg)"),
    (["--target-shear", "50e3:10e3,100e3:60e3"], "Mohr-Coulomb line has a cohesion of -4e+04 Pa"),
    (["--skip-shear", "--target-shear", "50e3:60e3,100e3:85e3"], "--skip-shear with --target-shear"),
    (["--target-shear", "50e3:60e3,100e3"], "expected sigma:tau pairs [Pa]"),
    (["--target-shear", "50e3:60e3,100e3:x"], "100e3:x is not a pair of numbers"),
    (["--target-shear", "50e3:-5,100e3:80e3"], "the target at 50000 Pa is -5 Pa; it must be > 0"),
    (["--target-shear", "50e3:6e4"], "at least 2 are needed"),
    (["--target-shear", "5e7:1,1e5:2"], "normal stress 5e+07 Pa outside the allowed range [1000, 1e+06]"),
    (["--target-shear", "5e4:1,5e4:2"], "normal stress 50000 Pa given twice"),
    (["--target-shear", " "], "--target-shear '': give sigma:tau pairs [Pa]"),
    (["--target-shear", "50e3:59e3,50e3+1e-9:59e3,100e3:85e3"], "not a pair of numbers"),
    (["--target-shear", "50000:59e3,50000.0000001:59.1e3,100e3:85e3"],
     "shear targets at 50000 and 50000.0000001 Pa: normal stresses must differ in their first 6 digits"),
    (["--study", "../elsewhere"], "--study '../elsewhere': a name of letters, digits and _.+-"),
    (["-j", "0"], "-j 0: at least 1 job"),
    (["--targets", "no_such_targets.json"], "no_such_targets.json: cannot read"),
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
                                         r"outside the allowed range \(5, 90\) deg"):
        calibration.load_targets(p)
    shear = dict(good, direct_shear={"targets_Pa": {"50000": 59210.0}})
    p.write_text(json.dumps(shear))
    with pytest.raises(ValueError, match="direct_shear.targets_Pa: 1 normal stress"):
        calibration.load_targets(p)
    p.write_text(json.dumps({"direct_shear": good["direct_shear"]}))
    with pytest.raises(ValueError, match="no field angle_of_repose_deg"):
        calibration.load_targets(p)


@pytest.mark.parametrize("text, message", [
    # kPa among Pa: 59 Pa at 50 kPa is a soil of 0.07 deg friction, not a target
    ("50e3:59,100e3:85,150e3:111", "the target at 50000 Pa is 59 Pa, 0.00118 x the normal stress"),
    ("50e3:59e3,100e3:85,150e3:111e3", "the target at 100000 Pa is 85 Pa"),
    ("50e3:90e3,100e3:80e3,150e3:70e3", "the targets fall as the normal stress rises"),
    ("50e3:50e3,100e3:150e3", "friction angle of 63.4 deg; allowed below 60 deg"),
])
def test_shear_targets_a_soil_cannot_have_are_refused(text, message):
    with pytest.raises(ValueError) as exc:
        calibration.parse_shear_targets(text)
    assert message in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["angle_of_repose_deg"].update(unit="rad"), "angle_of_repose_deg.unit 'rad': must be 'deg'"),
    (lambda d: d["angle_of_repose_deg"].pop("source"), "no field angle_of_repose_deg.source"),
    (lambda d: d["direct_shear"].update(source=" "), "direct_shear.source: a citation"),
    (lambda d: d["direct_shear"]["cohesion_Pa"].update(unit="kPa"), "direct_shear.cohesion_Pa.unit 'kPa'"),
    (lambda d: d["direct_shear"]["cohesion_Pa"].update(value=40e3),
     "direct_shear.targets_Pa at 50000 Pa is 59210 Pa, but cohesion_Pa and friction_angle_deg give"),
])
def test_the_targets_files_units_sources_and_line_are_checked(tmp_path, edit, message):
    data = json.loads((paths.TARGETS / "calibration_targets.json").read_text())
    edit(data)
    p = tmp_path / "targets.json"
    p.write_text(json.dumps(data))
    with pytest.raises(ValueError) as exc:
        calibration.load_targets(p)
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_duplicate_keys_and_targets_that_are_not_numbers_are_refused(tmp_path):
    """A JSON reader keeps the last of two equal keys and float() reads "59210": both would
    calibrate against something the file does not plainly say."""
    text = (paths.TARGETS / "calibration_targets.json").read_text()
    data = json.loads(text)
    p = tmp_path / "targets.json"
    p.write_text(text.replace('"targets_Pa": {', '"targets_Pa": {"50000": 1.0, ', 1))
    with pytest.raises(ValueError, match="targets.json: key '50000' given twice"):
        calibration.load_targets(p)
    for bad in ("59210", True):
        d = json.loads(text)
        d["direct_shear"]["targets_Pa"]["50000"] = bad
        p.write_text(json.dumps(d))
        with pytest.raises(ValueError, match=r"direct_shear.targets_Pa\['50000'\] = .*: must be a number"):
            calibration.load_targets(p)
    # an angle-only file: refused for a calibration with the shear, read for one without
    p.write_text(json.dumps({"angle_of_repose_deg": data["angle_of_repose_deg"]}))
    with pytest.raises(ValueError, match="no field direct_shear"):
        calibration.load_targets(p)
    assert "direct_shear" not in calibration.load_targets(p, shear=False)


def test_a_targets_file_and_an_angle_only_study(load_script, tmp_path):
    """--targets FILE: the study's targets and their sources come from it (sha256 recorded); an
    angle-only file serves --skip-shear; with both targets on the command line the repository's
    file is not read at all (a broken one stops nothing)."""
    mod = load_script("study_calibration")
    data = json.loads((paths.TARGETS / "calibration_targets.json").read_text())
    own = dict(data, angle_of_repose_deg=dict(data["angle_of_repose_deg"], value=31.5,
                                              source="our own heap, 2026"),
               direct_shear={"targets_Pa": {"50000": 40e3, "100000": 65e3},
                             "source": "our own shear box, 2026"})
    f = tmp_path / "soil.json"
    f.write_text(json.dumps(own))

    def args(*argv):
        ap = mod.argparse.Namespace(targets=None, target_angle=None, target_shear=None,
                                    skip_shear=False)
        for k, v in zip(argv[::2], argv[1::2]):
            setattr(ap, k, v)
        return ap
    target, shear, src = mod.read_targets(args("targets", str(f)))
    assert target == 31.5 and shear == {50e3: 40e3, 100e3: 65e3}
    assert src["angle"] == "our own heap, 2026" and src["shear"] == "our own shear box, 2026"
    assert src["file"]["path"] == str(f) and len(src["file"]["sha256"]) == 64
    # a soil of its own: its own study and shared shear stage names
    assert mod.shear_tag(shear).startswith("_t") and mod.shear_tag(shear, skip_shear=True) == "_noshear"
    assert mod.shear_tag(calibration.check_shear_targets(data["direct_shear"]["targets_Pa"])) == ""
    angle_only = tmp_path / "angle.json"
    angle_only.write_text(json.dumps({"angle_of_repose_deg": own["angle_of_repose_deg"]}))
    target, shear, src = mod.read_targets(args("targets", str(angle_only), "skip_shear", True))
    assert target == 31.5 and shear is None and src["shear"] is None
    with pytest.raises(ValueError, match="no field direct_shear"):
        mod.read_targets(args("targets", str(angle_only)))
    # both on the command line: no file read
    mod.calibration.TARGETS_FILE, keep = tmp_path / "missing.json", mod.calibration.TARGETS_FILE
    try:
        target, shear, src = mod.read_targets(args("target_angle", 28.0, "target_shear", "50e3:40e3,100e3:65e3"))
        assert (target, src["file"], src["angle"], src["shear"]) == (28.0, None, "command line", "command line")
        with pytest.raises(ValueError, match="missing.json: cannot read"):
            mod.read_targets(args("target_angle", 28.0))
    finally:
        mod.calibration.TARGETS_FILE = keep


def test_a_targets_file_says_every_field_it_has_and_reads_as_a_researcher_writes_it(load_script, tmp_path):
    """Keys outside the layout (a lift speed, a section-wide unit, a misspelt angle key beside
    the right one) are refused, not dropped; a BOM is read; a 400-digit number is a one-line
    error, not a traceback; a shear-only file serves a study given --target-angle; --skip-shear
    leaves the file's shear targets out of the study (helper review 2026-12-25 c)."""
    mod = load_script("study_calibration")
    data = json.loads((paths.TARGETS / "calibration_targets.json").read_text())
    p = tmp_path / "targets.json"
    for edit, where in ((lambda d: d["angle_of_repose_deg"].update(lift_speed=0.02),
                         "angle_of_repose_deg.lift_speed: not a field of the targets layout"),
                        (lambda d: d["direct_shear"].update(unit="kPa"), "direct_shear.unit: not a field"),
                        (lambda d: d.update(angle_of_repose={"value": 30}), ": angle_of_repose: not a field")):
        d = json.loads(json.dumps(data))
        edit(d)
        p.write_text(json.dumps(d))
        with pytest.raises(ValueError, match=where):
            calibration.load_targets(p)
    d = dict(data, _moisture_note="23 % vwc")                    # a note: allowed
    p.write_bytes(b"\xef\xbb\xbf" + json.dumps(d).encode())     # with a BOM
    assert calibration.load_targets(p)["angle_of_repose_deg"]["value"] == 37.13
    p.write_text(json.dumps(data).replace("37.13", "1" + "0" * 400))
    with pytest.raises(ValueError, match="angle_of_repose_deg.value: 100000000000...: not a number"):
        calibration.load_targets(p)

    def args(**kw):
        return mod.argparse.Namespace(**dict(dict(targets=None, target_angle=None, target_shear=None,
                                                  skip_shear=False), **kw))
    shear_only = tmp_path / "shear.json"
    shear_only.write_text(json.dumps({"direct_shear": data["direct_shear"]}))
    target, shear, src = mod.read_targets(args(targets=str(shear_only), target_angle=30.0))
    assert target == 30.0 and src["angle"] == "command line" and shear[50e3] == 59210.0
    with pytest.raises(ValueError, match="no field angle_of_repose_deg"):
        mod.read_targets(args(targets=str(shear_only)))
    angle_only = tmp_path / "angle.json"
    angle_only.write_text(json.dumps({"angle_of_repose_deg": data["angle_of_repose_deg"]}))
    with pytest.raises(ValueError, match=r"no field direct_shear \(an angle-only calibration: --skip-shear\)"):
        mod.read_targets(args(targets=str(angle_only)))
    target, shear, src = mod.read_targets(args(skip_shear=True))
    assert shear is None and src["shear"] is None and src["file"]["path"].startswith("/")
