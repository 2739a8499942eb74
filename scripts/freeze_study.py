"""Freeze a study's results into data/ (git-tracked), finished or not.

    /usr/bin/python3 scripts/freeze_study.py out/STUDY data/tillage/NAME [--records]

Copies the study's tables and analysis (design.table, pending.table, responses.csv, summary.json,
report.md, anova_*.md; compare.table and comparison.csv of CK vs DT; verify.table of a
study's verification runs) when they exist and, with ``--records``, every finished run's
``record.json`` (parameters, results, provenance; not its large files) under ``runs/<run>/``.
A study cut short can be resumed from such a freeze on another checkout: copy ``runs/`` back to
``out/STUDY/runs/`` and run the study's command again (finished runs are not redone,
:mod:`paddydem.batch`). Refuses to overwrite an existing destination (nothing is overwritten
silently); writes a MANIFEST listing what was copied.
"""
import argparse
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))
from paddydem import records  # noqa: E402

TABLES = ("design.table", "design_coded.csv", "pending.table", "responses.csv", "summary.json",
          "report.md", "compare.table", "comparison.csv",      # these two: study_ck_vs_dt.py
          "verify.table")                                       # a <study>_verify sub-study


def freeze(study_dir, dest, with_records=False):
    """Copy the study in ``study_dir`` to ``dest`` (must not exist); return the copied paths."""
    study_dir, dest = Path(study_dir), Path(dest)
    if not study_dir.is_dir():
        raise FileNotFoundError(f"{study_dir}: no such study folder")
    copied = []
    with records.new_dir_whole(dest) as tmp:        # the freeze appears whole or not at all
        for name in list(TABLES) + sorted(p.name for p in study_dir.glob("anova_*.md")):
            src = study_dir / name
            if src.is_file():
                shutil.copy2(src, tmp / name)
                copied.append(name)
        if with_records:
            for run in sorted((study_dir / "runs").glob("*")):
                if run.name.startswith(".") or records.read_record(run) is None:
                    continue        # unfinished (no record) or superseded attempts stay behind
                (tmp / "runs" / run.name).mkdir(parents=True)
                shutil.copy2(run / records.RECORD, tmp / "runs" / run.name / records.RECORD)
                copied.append(f"runs/{run.name}/{records.RECORD}")
        (tmp / "MANIFEST").write_text(f"frozen from {study_dir}\n" + "\n".join(copied) + "\n")
    return copied


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study_dir")
    ap.add_argument("dest")
    ap.add_argument("--records", action="store_true", help="also each finished run's record.json")
    args = ap.parse_args(argv)
    try:
        copied = freeze(args.study_dir, args.dest, args.records)
    except (FileNotFoundError, FileExistsError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"[freeze] {len(copied)} files -> {args.dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
