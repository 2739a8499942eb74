"""Stubble trajectory scenarios and Spearman agreement (seed 000 part 3)."""
import numpy as np
import pandas as pd
import pytest

from paddydem import trajectories as tj

T = np.linspace(0, 0.4, 41)


def carried():
    # follows the blade backwards and down to the furrow bottom (0.15 m below the surface)
    return pd.DataFrame({"t": T, "x": 0.5 - 0.3 * T, "z": -0.15 * np.sin(np.pi / 2 * T / 0.4) + 0.01})


def thrown():
    # flies 0.2 m up on a parabola and lands 0.022 m deep
    return pd.DataFrame({"t": T, "x": 0.5 - 0.6 * T, "z": 0.01 + 2.0 * T - 5.2 * T ** 2})


def test_classify_the_two_burial_scenarios_and_not_buried():
    assert tj.classify(carried(), z_surface=0.0) == "carried"
    assert tj.classify(thrown(), z_surface=0.0) == "thrown"
    lying = pd.DataFrame({"t": T, "x": 0.5 + 0 * T, "z": 0.01 + 0 * T})
    assert tj.classify(lying, z_surface=0.0) == "not_buried"


def test_spearman_identical_shape_is_one_and_reversed_is_minus_one():
    rec = thrown()
    sim = rec.assign(t=rec["t"] + 1.0, z=rec["z"] * 1.3 + 0.002)   # other clock, other scale
    rho = tj.spearman(sim, rec)
    assert rho["rho_z"] == pytest.approx(1.0) and rho["rho_x"] == pytest.approx(1.0)
    rev = rec.assign(z=-rec["z"])
    assert tj.spearman(rev, rec)["rho_z"] == pytest.approx(-1.0)


def test_noisy_simulation_correlates_less():
    rng = np.random.default_rng(0)
    rec = carried()
    sim = rec.assign(z=rec["z"] + rng.normal(0, 0.05, len(rec)))
    rho = tj.spearman(sim, rec)["rho_z"]
    assert 0.2 < rho < 0.99


def test_compare_scenarios_matches_by_scenario():
    rec = {"video1": carried(), "video2": thrown()}
    sim = {"s_thrown": thrown().assign(z=lambda d: d["z"] * 0.9), "s_carried": carried()}
    table = tj.compare_scenarios(sim, rec, z_surface=0.0).set_index("recorded")
    assert table.loc["video1", "simulated"] == "s_carried"
    assert table.loc["video2", "simulated"] == "s_thrown"
    assert (table["rho_xz"] > 0.9).all()


def test_load_recording_converts_units_and_rejects_bad_input(tmp_path):
    p = tmp_path / "rec.csv"
    p.write_text("t_ms,x_mm,z_mm\n0,500,10\n10,497,12\n20,494,15\n")
    tr = tj.load_recording(p)
    assert tr["x"].iloc[1] == pytest.approx(0.497) and tr["t"].iloc[2] == pytest.approx(0.02)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,z\n0,0,0\n0.1,abc,0\n")
    with pytest.raises(ValueError, match=r"bad.csv:3: column 'x' = 'abc' is not a number"):
        tj.load_recording(bad)
    nox = tmp_path / "nox.csv"
    nox.write_text("t,z\n0,0\n")
    with pytest.raises(ValueError, match="no column for x"):
        tj.load_recording(nox)


def _fake_run(tmp_path):
    """A run folder as the tillage scene writes it: record.json + stubble_traj.csv (ids 11, 12)."""
    run = tmp_path / "run"
    run.mkdir()
    (run / "record.json").write_text('{"results": {"surface_height_m": 0.0}}')
    rows = []
    for sid, tr in ((11, carried()), (12, thrown())):
        for t, x, z in zip(tr["t"], tr["x"], tr["z"]):
            rows.append({"t_s": t + 0.3, "stubble_id": sid, "x_m": x, "y_m": 0.07, "z_m": z})
    pd.DataFrame(rows).to_csv(run / "stubble_traj.csv", index=False)
    return run


def _compare_script():
    """scripts/compare_stubble_trajectories.py as a module."""
    import importlib.util
    from paddydem import paths
    spec = importlib.util.spec_from_file_location("cmp", paths.SCRIPTS / "compare_stubble_trajectories.py")
    cmp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cmp)
    return cmp


def test_compare_script_pairs_a_recording_with_its_scenario(tmp_path, capsys):
    cmp = _compare_script()
    run = _fake_run(tmp_path)
    rng = np.random.default_rng(1)
    tr = thrown()
    rec = tmp_path / "video_1.csv"      # a video tracking in mm and ms, its own clock
    pd.DataFrame({"t_ms": tr["t"] * 1000, "x_mm": tr["x"] * 1000 + rng.normal(0, 2, len(tr)),
                  "z_mm": tr["z"] * 1000 + rng.normal(0, 2, len(tr))}).to_csv(rec, index=False)
    assert cmp.main([str(run), str(rec)]) == 0
    comp = pd.read_csv(run / "trajectory_comparison.csv")
    assert comp.loc[0, "scenario"] == "thrown" and comp.loc[0, "simulated"] == "stubble_12"
    assert comp.loc[0, "rho_xz"] > 0.95
    scen = pd.read_csv(run / "trajectory_scenarios.csv").set_index("stubble")["scenario"]
    assert scen.to_dict() == {"stubble_11": "carried", "stubble_12": "thrown"}
    assert (run / "fig_trajectories.png").exists()
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,1\n")
    assert cmp.main([str(run), str(bad)]) == 2
    assert "no column for z" in capsys.readouterr().err


def test_compare_script_leaves_out_a_stubble_the_run_took_out_jammed(tmp_path, capsys):
    """A stubble the scene removed jammed between the blades (results stubble_jammed) rode the
    rotor: it is neither classified nor paired with a recording, even when it would rank best."""
    import json
    cmp = _compare_script()
    run = _fake_run(tmp_path)
    (run / "record.json").write_text(json.dumps({"results": {
        "surface_height_m": 0.0, "stubble_jammed": [{"t_s": 0.5, "stubble": 12, "against": "front"}]}}))
    tr = thrown()
    rec = tmp_path / "video_1.csv"
    pd.DataFrame({"t": tr["t"], "x": tr["x"], "z": tr["z"]}).to_csv(rec, index=False)
    assert cmp.main([str(run), str(rec)]) == 1          # the only thrown stubble is left out
    scen = pd.read_csv(run / "trajectory_scenarios.csv")["stubble"].tolist()
    assert scen == ["stubble_11"]
    comp = pd.read_csv(run / "trajectory_comparison.csv")
    assert comp.loc[0, "simulated"] != "stubble_12"
    assert "1 jammed between the blades, left out" in capsys.readouterr().out


def test_one_file_with_two_tracks_from_the_soil_surface_pairs_each_by_scenario(tmp_path, capsys):
    """A video tracking of two stubbles in one file (a track column), heights from the soil
    surface in cm, x in mm, time in ms with a lost frame; the run's surface at 0.22 m."""
    import json
    cmp = _compare_script()
    run = _fake_run(tmp_path)
    sim = pd.read_csv(run / "stubble_traj.csv")
    sim["z_m"] += 0.22                                  # the bin frame: surface at 0.22 m
    sim.to_csv(run / "stubble_traj.csv", index=False)
    (run / "record.json").write_text(json.dumps({"results": {"surface_height_m": 0.22}}))
    rows = []
    for track, tr in (("a", carried()), ("b", thrown())):
        for t, x, z in zip(tr["t"], tr["x"], tr["z"]):
            rows.append({"track": track, "time [ms]": 1000 * t, "x (mm)": 1000 * x,
                         "z [cm]": 100 * z})
    df = pd.DataFrame(rows)
    df.loc[5, "z [cm]"] = np.nan                        # the tracking lost one frame
    rec = tmp_path / "video.csv"
    df.to_csv(rec, index=False)
    assert cmp.main([str(run), str(rec), "--recorded-z-origin", "surface"]) == 0
    comp = pd.read_csv(run / "trajectory_comparison.csv").set_index("recorded")
    assert comp.loc["video_a", "scenario"] == "carried"
    assert comp.loc["video_a", "simulated"] == "stubble_11"
    assert comp.loc["video_b", "simulated"] == "stubble_12"
    assert comp.loc["video_a", "lost_frames"] == 1 and comp.loc["video_b", "lost_frames"] == 0
    assert (comp["rho_xz"] > 0.99).all()
    summary = pd.read_csv(run / "trajectory_scenario_summary.csv").set_index("scenario")
    assert summary.loc["thrown", "recordings"] == 1 and summary.loc["carried", "paired"] == 1
    assert "1 lost frames left out" in capsys.readouterr().out
    # read in the bin frame instead, the heights lie 0.22 m lower, under the simulated
    # stubbles' start: refused, naming the flag
    capsys.readouterr()
    assert cmp.main([str(run), str(rec), "--out", str(tmp_path / "binframe")]) == 2
    err = capsys.readouterr().err
    assert "first height 0.01 m, the simulated stubbles start at 0.23 m" in err
    assert "give --recorded-z-origin surface" in err and err.count("\n") == 1
    assert not (tmp_path / "binframe").exists()
    # allowed so far from the start, the ranks (rho) are the same, the burial depths are not
    # (the carried track ends 0.36 m deep, not 0.14)
    assert cmp.main([str(run), str(rec), "--out", str(tmp_path / "binframe"),
                     "--start-tolerance", "1"]) == 0
    binframe = pd.read_csv(tmp_path / "binframe" / "trajectory_comparison.csv").set_index("recorded")
    assert binframe["rho_xz"].to_numpy() == pytest.approx(comp["rho_xz"].to_numpy())
    rec_bin = tj.load_recordings(rec)["video_a"]
    rec_surface = tj.load_recordings(rec, z_origin=0.22)["video_a"]
    assert (rec_surface["z"] - rec_bin["z"]).to_numpy() == pytest.approx(0.22)


@pytest.mark.parametrize("text, message", [
    ("t,x,z\n0,0,0\n0.1,1,0\n0.1,2,0\n", "bad.csv:4: column 't' must increase strictly (0.1 after 0.1)"),
    ("t_ms,x,z\n0,0,0\n20,1,0\n\n10,2,0\n", "bad.csv:5: column 't_ms' must increase strictly (10 after 20)"),
    ("t,x,x_mm,z\n0,0,0,0\n0.1,1,1,0\n", "two columns for x"),
    ("t,x,z\n0,0,0\n,1,0\n", "bad.csv:3: column 't' is empty"),
    ("t,x,z\n0,0,0\n\n0.1,abc,0\n", "bad.csv:4: column 'x' = 'abc' is not a number"),
    ("t,x [px],z\n0,0,0\n0.1,1,0\n", "unknown unit 'px' for x"),
    ("track,t,x,z\n1,0,0,0\n1,0.1,0,0\n2,0,0,0\n", "track 2 has 1 frame(s)"),
    # a decimal comma in a comma-separated file: pandas read the extra field as an index
    # and shifted every column (t read the x values) without a word
    ("t_ms,x_mm,z_cm\n0,500,23,0\n10,506,24,9\n", "bad.csv:2: 4 fields, the header has 3"),
    ("t;x;z\n0;0,5;0\n", "bad.csv:1: the header is one column 't;x;z'"),
    ("t\tx\tz\n0\t0.5\t0\n", "not tabs"),
])
def test_bad_recordings_are_one_line_errors(tmp_path, text, message):
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    with pytest.raises(ValueError) as exc:
        tj.load_recordings(bad)
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_a_stubble_that_does_not_move_along_x_does_not_win_the_pairing():
    """rho_x of a trajectory constant in x is NaN; the pairing must still pick the stubble that
    moves like the recording (a NaN compared as larger never loses)."""
    rec = carried()
    still = rec.assign(x=0.5)                        # same heights, no travel
    moving = rec.assign(x=rec["x"] * 1.1)            # same shape
    table = tj.compare_scenarios({"still": still, "moving": moving}, {"video": rec},
                                 z_surface=0.0).set_index("recorded")
    assert table.loc["video", "simulated"] == "moving"
    rho = tj.spearman(still, rec)
    assert np.isnan(rho["rho_x"]) and rho["rho_xz"] == pytest.approx(0.5 * rho["rho_z"])
    # neither moving along x: z alone
    both = tj.spearman(still, rec.assign(x=0.2))
    assert both["rho_xz"] == pytest.approx(both["rho_z"])


def test_a_recording_from_the_carriage_is_put_in_the_bin_frame(tmp_path):
    """A camera on the tiller sees x - v t; --recorded-x-frame machine adds v t back (v from
    the run's params) and pairs it as the bin-frame recording would."""
    import json
    cmp = _compare_script()
    run = _fake_run(tmp_path)
    v = 0.9
    (run / "record.json").write_text(json.dumps({"params": {"forward_speed": v},
                                                 "results": {"surface_height_m": 0.0}}))
    # the carried stubble rocks along x in the bin (blade strikes), which the carriage sees
    # superposed on its own travel
    sim = pd.read_csv(run / "stubble_traj.csv")
    rows = sim["stubble_id"] == 11
    sim.loc[rows, "x_m"] = 0.5 + 0.05 * np.sin(20 * (sim.loc[rows, "t_s"] - 0.3))
    sim.to_csv(run / "stubble_traj.csv", index=False)
    tr = carried().assign(x=lambda d: 0.5 + 0.05 * np.sin(20 * d["t"]))
    rec = tmp_path / "carriage.csv"
    pd.DataFrame({"t": tr["t"], "x": tr["x"] - v * tr["t"], "z": tr["z"]}).to_csv(rec, index=False)
    assert cmp.main([str(run), str(rec), "--recorded-x-frame", "machine",
                     "--out", str(tmp_path / "m")]) == 0
    m = pd.read_csv(tmp_path / "m" / "trajectory_comparison.csv")
    assert m.loc[0, "simulated"] == "stubble_11" and m.loc[0, "rho_x"] == pytest.approx(1.0)
    assert cmp.main([str(run), str(rec), "--out", str(tmp_path / "b")]) == 0
    b = pd.read_csv(tmp_path / "b" / "trajectory_comparison.csv")
    assert b.loc[0, "rho_x"] < 0.9                     # read as bin frame, the travel is in x
    (run / "record.json").write_text(json.dumps({"results": {"surface_height_m": 0.0}}))
    assert cmp.main([str(run), str(rec), "--recorded-x-frame", "machine",
                     "--out", str(tmp_path / "n")]) == 2


def test_trailing_commas_and_nan_cells_read_as_the_plain_file(tmp_path):
    """Rows ending in an empty field (spreadsheet exports) keep their columns; NaN / NA / -
    cells of x or z are lost frames like empty ones."""
    tr = thrown()
    plain = tmp_path / "plain.csv"
    tr.to_csv(plain, index=False)
    trailing = tmp_path / "trailing.csv"
    trailing.write_text("t,x,z\n" + "".join(f"{t},{x},{z},\n" for t, x, z in tr.to_numpy()))
    pd.testing.assert_frame_equal(tj.load_recording(trailing), tj.load_recording(plain))
    lost = tr.astype(object)
    lost.loc[3, "z"], lost.loc[7, "x"], lost.loc[9, "z"] = "NaN", "NA", "-"
    p = tmp_path / "lost.csv"
    lost.to_csv(p, index=False)
    rec = tj.load_recording(p)
    assert rec.attrs["lost_frames"] == 3 and len(rec) == len(tr) - 3


def test_frames_lost_at_the_start_keep_the_recording_on_its_clock(tmp_path):
    """The clock of a recording starts at its first row even if the tracking lost it: aligned
    on the first kept row instead, the whole trajectory slid by the lost frames' time."""
    tr = thrown()
    sim = tr.assign(t=tr["t"] + 0.7)                     # the run's clock
    rec = tr.astype(object)
    rec.loc[:2, ["x", "z"]] = ""                         # three frames lost at the start
    p = tmp_path / "video.csv"
    rec.to_csv(p, index=False)
    video = tj.load_recording(p)
    rho = tj.spearman(sim, video)
    assert rho["rho_x"] == pytest.approx(1.0) and rho["rho_z"] == pytest.approx(1.0)
    assert rho["t_shift_s"] == pytest.approx(0.7) and rho["n"] == len(tr) - 3


def test_a_video_started_late_pairs_by_motion_onset():
    """A video that starts shortly before the strike, on its own clock: counted from the
    first sample it would be compared with the run's first second, in which the simulated
    stubble still stands; 'onset' matches the times at which both first move 1 cm."""
    t = np.linspace(0.0, 2.0, 201)
    struck = 1.2
    fly = np.clip(t - struck, 0.0, None)
    sim = pd.DataFrame({"t": t, "x": 0.5 - 0.6 * fly, "z": 0.22 + 2.0 * fly - 5.2 * fly ** 2})
    video = sim[t >= 1.1].reset_index(drop=True)
    video = video.assign(t=video["t"] - 1.1 + 5.0)       # its own clock, from 5 s
    start = tj.spearman(sim, video)
    onset = tj.spearman(sim, video, align="onset")
    assert onset["rho_xz"] > 0.99 and onset["t_shift_s"] == pytest.approx(1.1 - 5.0, abs=0.011)
    assert not start["rho_xz"] > 0.5
    table = tj.compare_scenarios({"stubble_1": sim}, {"video": video}, 0.22, align="onset")
    assert table.loc[0, "simulated"] == "stubble_1" and table.loc[0, "note"] == ""
    with pytest.raises(ValueError, match="never moves"):
        tj.onset_time(sim.assign(x=0.5, z=0.22))


def test_compare_script_names_unpaired_recordings_and_bad_run_folders(tmp_path, capsys):
    import json
    cmp = _compare_script()
    run = _fake_run(tmp_path)
    lying = tmp_path / "lying.csv"                       # never buried: no such stubble in the run
    pd.DataFrame({"t": T, "x": 0.5 + 0 * T, "z": 0.05 + 0 * T}).to_csv(lying, index=False)
    # written, but nothing paired: exit 1
    assert cmp.main([str(run), str(lying), "--out", str(tmp_path / "o")]) == 1
    comp = pd.read_csv(tmp_path / "o" / "trajectory_comparison.csv")
    assert comp.loc[0, "n"] == 0 and comp.loc[0, "note"].startswith("no simulated stubble is not_buried")
    err = capsys.readouterr().err
    assert "warning: lying: not paired: no simulated stubble is not_buried" in err
    assert "error: none of the 1 recording(s) pairs with a simulated stubble" in err
    for args, message in (
            (["--bury-depth", "-0.01"], "--bury-depth -0.01: must be in (0, 1) m"),
            (["--recorded-t0", "0.3", "--align", "onset"], "cannot go with --align onset"),
            (["--out", str(lying)], "is a file, not a folder")):
        assert cmp.main([str(run), str(lying)] + args) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
    (run / "record.json").write_text("{\n")
    assert cmp.main([str(run), str(lying), "--out", str(tmp_path / "x")]) == 2
    assert "record.json: not a run record" in capsys.readouterr().err
    (run / "record.json").write_text(json.dumps({"status": "failed"}))
    assert cmp.main([str(run), str(lying), "--out", str(tmp_path / "x")]) == 2
    assert "no 'results'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_recordings_a_researcher_gets_wrong_are_named_not_scored(tmp_path, capsys):
    """Lengths in mm with no unit in the header, a clock in ms with none, an x axis pointing
    against the travel and a recording that stops in flight: before 2026-12-25 c each gave a
    scenario and a rho with exit 0 and no word (helper review, /tmp/h_traj.md)."""
    cmp = _compare_script()
    run = _fake_run(tmp_path)
    tr = thrown()
    mm = tmp_path / "mm.csv"
    pd.DataFrame({"t": tr["t"], "x": 1000 * tr["x"], "z": 1000 * tr["z"]}).to_csv(mm, index=False)
    assert cmp.main([str(run), str(mm), "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err
    assert "mm.csv: mm: first height 10 m" in err and "name the unit in the header" in err
    assert not (tmp_path / "a").exists()
    ms = tmp_path / "ms.csv"
    pd.DataFrame({"t": 1000 * tr["t"], "x": tr["x"], "z": tr["z"]}).to_csv(ms, index=False)
    assert cmp.main([str(run), str(ms), "--out", str(tmp_path / "b")]) == 1
    note = pd.read_csv(tmp_path / "b" / "trajectory_comparison.csv").loc[0, "note"]
    assert "fewer than 5 common time points" in note and "t in ms?" in note
    mirrored = tmp_path / "mirrored.csv"
    pd.DataFrame({"t": tr["t"], "x": -tr["x"], "z": tr["z"]}).to_csv(mirrored, index=False)
    assert cmp.main([str(run), str(mirrored), "--out", str(tmp_path / "c")]) == 0
    c = pd.read_csv(tmp_path / "c" / "trajectory_comparison.csv").loc[0]
    assert c["rho_x"] == pytest.approx(-1.0) and "x runs against the run's travel" in c["caveat"]
    assert "--recorded-x-sign -1" in capsys.readouterr().err
    assert cmp.main([str(run), str(mirrored), "--out", str(tmp_path / "d"),
                     "--recorded-x-sign", "-1"]) == 0
    d = pd.read_csv(tmp_path / "d" / "trajectory_comparison.csv").loc[0]
    assert d["rho_x"] == pytest.approx(1.0) and d["simulated"] == "stubble_12"
    assert "x runs against" not in d["caveat"]               # (the fixture lands in motion)
    flight = tmp_path / "flight.csv"                         # the tracking stops in the air
    tr.iloc[:12].to_csv(flight, index=False)
    assert cmp.main([str(run), str(flight), "--out", str(tmp_path / "e")]) == 1
    e = pd.read_csv(tmp_path / "e" / "trajectory_comparison.csv").loc[0]
    assert e["scenario"] == "not_buried" and e["caveat"].startswith("ends moving at")


def test_start_height_check_names_the_likely_cause():
    """The hint follows the flag given (helper review 2026-12-25 c: it said 'leave out
    --recorded-z-origin surface' when the flag was never given); a recording on the run's clock
    is checked at its own first time, and one whose first frames were lost is not checked."""
    z_surface = 0.22
    sim = {"s1": thrown().assign(z=lambda d: d["z"] + z_surface)}     # starts at 0.23 m
    rec = thrown().assign(z=lambda d: d["z"] + z_surface)
    assert tj.start_height_problem(sim, rec, z_surface) is None
    assert "give --recorded-z-origin surface" in tj.start_height_problem(sim, thrown(), z_surface)
    assert "leave out --recorded-z-origin" in tj.start_height_problem(
        sim, rec.assign(z=rec["z"] + z_surface), z_surface, from_surface=True)
    # the stem tip 0.3 m above the start: no unit or origin explains it
    tip = tj.start_height_problem(sim, rec.assign(z=rec["z"] + 0.3), z_surface)
    assert "check the recording's unit and z origin" in tip and "leave out" not in tip
    # cm from the surface with the flag given: the unit, not the flag
    cm = thrown().assign(z=lambda d: d["z"] * 100 + z_surface)
    assert "in cm? name the unit" in tj.start_height_problem(sim, cm, z_surface, from_surface=True)
    assert "in mm? name the unit" in tj.start_height_problem(sim, rec.assign(z=rec["z"] * 1000),
                                                             z_surface)
    assert tj.start_height_problem(sim, thrown(), z_surface, tolerance=0.3) is None
    # tracked from mid-flight, on the run's clock: checked against the simulation then
    late = rec.iloc[15:].reset_index(drop=True)       # 0.18 m up
    assert tj.start_height_problem(sim, late, z_surface) is not None
    assert tj.start_height_problem(sim, late, z_surface, at_time=float(late["t"].iloc[0])) is None
    late.attrs["t_first"] = 0.0                       # its first 15 frames were lost
    assert tj.start_height_problem(sim, late, z_surface) is None
