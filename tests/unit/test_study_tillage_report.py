"""scripts/study_tillage.py's report on the frozen standard study of 2026-12-15 (data/tillage/):
the main effects are set beside the seed's signs, with those that differ or are not significant
named, and the power band is checked."""
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FROZEN = ROOT / "data" / "tillage" / "standard_study_2026-12-15"


def test_report_names_differing_signs_and_the_power_band(tmp_path, load_script):
    mod = load_script("study_tillage")
    summary = json.loads((FROZEN / "summary.json").read_text())
    shutil.copy(FROZEN / "responses.csv", tmp_path / "responses.csv")
    mod.report(summary, tmp_path, "standard")
    text = (tmp_path / "report.md").read_text()
    pc = next(l for l in text.splitlines() if l.startswith("Main effects") and "C +" in l and "p 0.00147" in l)
    # PC: A came out negative (seed +) and not significant; C positive and significant
    assert "A - (p 0.699; seed +, DIFFERS, not significant at 0.05)" in pc
    assert "C + (p 0.00147; seed +)" in pc
    m = [l for l in text.splitlines() if l.startswith("Main effects")][1]
    assert "B - (p 0.456; seed +, DIFFERS, not significant at 0.05)" in m
    assert "C - (p 0.158; seed -, not significant at 0.05)" in m
    # frozen PC 15.2-36.3 kW: outside the seed's 10.5-22.6 kW band
    assert "OUTSIDE the seed's 10.5-22.6 kW band" in text
    assert "| run01 |" in text and "| run17 |" in text
