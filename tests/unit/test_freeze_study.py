"""scripts/freeze_study.py: a study's tables and finished records are copied, unfinished runs are
left behind, an existing freeze is never overwritten, and a freeze resumes: the batch planner
counts its runs as done."""
import json

import pytest


def test_freeze_copies_finished_records_and_never_overwrites(tmp_path, load_script):
    from paddydem import batch, records
    mod = load_script("freeze_study")
    study = tmp_path / "out" / "s"
    (study / "runs" / ".tmp" / "b.123").mkdir(parents=True)          # b: still running
    (study / "design.table").write_text("description seed restitution\na 1 0.5\nb 2 0.5\n")
    with records.RunRecorder(
            study / "runs", "a", "drop", {"seed": 1, "restitution": 0.5}, seed=1, yade_version="x") as run:
        run.results["apex_m"] = 0.01
    copied = mod.freeze(study, tmp_path / "frozen", with_records=True)
    assert copied == ["design.table", "runs/a/record.json"]
    rec = json.loads((tmp_path / "frozen" / "runs" / "a" / "record.json").read_text())
    assert rec["status"] == "ok" and rec["results"]["apex_m"] == 0.01
    assert not (tmp_path / "frozen" / "runs" / "b").exists()
    with pytest.raises(FileExistsError):
        mod.freeze(study, tmp_path / "frozen")
    assert mod.main([str(study), str(tmp_path / "frozen")]) == 2
    # resuming from the freeze: its finished run counts as done, the other is to run
    _, done, todo, _, _ = batch.plan(tmp_path / "frozen" / "design.table", "drop",
                                     tmp_path / "frozen" / "runs")
    assert [r["description"] for _, r in done] == ["a"] and [r["description"] for _, r in todo] == ["b"]
