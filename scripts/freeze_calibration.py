"""Freeze a finished (or cut-off) calibration study into data/ (git-tracked).

    PYTHONPATH=lib /usr/bin/python3 scripts/freeze_calibration.py STUDY DEST [--out OUT_ROOT]

``STUDY``: the study name (``out/<STUDY>/summary.json``, e.g. ``calib_standard_a26``); ``OUT_ROOT``
the output root it ran in (default ``paths.OUT``, i.e. ``$PADDYDEM_OUT`` or ``out/``). Writes to
``DEST`` (refused if it exists: nothing is overwritten):

* ``summary.json``, ``pb_anova.md``, ``bbd_anova.md`` and the PNG figures of the study;
* one ``<stage>_responses.csv`` per stage group -- ``pb``, ``shear``, ``sa``, ``bbd``, ``verify``
  -- with every run's parameters, results and provenance (``batch.collect``'s columns) and a
  first column ``stage``: the sub-study, without the study's prefix (``pb``, ``shear_f``,
  ``shear_v0``, ``sa_centre``, ``verify3``, ``shear_check``; the coupling rounds'
  ``shear_c1v0``, ``verify_c1r2``, ``shear_check_c1``, ...; the joint rule's ``joint_d`` (its
  design's heaps, under verify), ``shear_jd``, ``joint_v1``, ``shear_check_j1``, ...).

Stages shared by the studies of a profile (the PB; the shear with ``shear_pins_first``) live in
``calib_<profile>_*`` and are frozen with each study that used them: the PB of another heap
protocol in ``calib_<profile>_lift<v>_pb``, the shear of other shear targets in
``calib_<profile>_t<hash>_shear_*`` (the summary's ``shared_prefixes``).
"""
import argparse
import json
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))

import pandas as pd           # noqa: E402

from paddydem import calibration, paths, records    # noqa: E402

#: stage group -> pattern of the sub-study's stage name (after "<study>_" or "calib_<profile>_")
GROUPS = {"pb": r"pb", "shear": r"shear_(f|v\d+|check|c\d+v\d+|check_c\d+|jd|check_j\d+)",
          "sa": r"sa(_centre)?", "bbd": r"bbd",
          "verify": r"(verify|joint)\d+|verify_c\d+r\d+|shear_joint|joint_d|joint_v\d+"}
#: the stages shared by the studies of a profile (calib_<profile>_<stage>), by group
SHARED = {"pb": r"pb", "shear": r"shear_(f|v\d+)"}
FILES = ("summary.json", "pb_anova.md", "bbd_anova.md")


def stage_dirs(out_root, study, profile, shared=None):
    """{group: [(stage name, sub-study dir)]} of the study's sub-studies and the shared ones of
    its profile, each in name order. ``shared``: {group: prefix} of the shared sub-studies it
    used (summary ``shared_prefixes``; default ``calib_<profile>`` for both, as in the studies
    before them).

    >>> import tempfile, os
    >>> root = Path(tempfile.mkdtemp())
    >>> for n in ["calib_standard_pb", "calib_standard_shear_f", "calib_standard_a28_sa",
    ...           "calib_standard_a26_sa", "calib_standard_a26_sa_centre", "calib_standard_a26_verify0",
    ...           "calib_standard_a26_shear_check", "calib_standard_a26", "calib_standard_a26_shear_c1v0",
    ...           "calib_standard_a26_verify_c1r0", "calib_standard_a26_shear_check_c1",
    ...           "calib_standard_t0badc0de_shear_f", "calib_standard_a26_t0badc0de_sa"]:
    ...     os.mkdir(root / n)
    >>> {g: [s for s, _ in v] for g, v in stage_dirs(root, "calib_standard_a26", "standard").items()}  # doctest: +NORMALIZE_WHITESPACE
    {'pb': ['pb'], 'shear': ['shear_c1v0', 'shear_check', 'shear_check_c1', 'shear_f'],
     'sa': ['sa', 'sa_centre'], 'bbd': [], 'verify': ['verify0', 'verify_c1r0']}

    Another soil's study (its own shear targets) takes the PB and its own soil's shear stage:

    >>> soil = {"pb": "calib_standard", "shear": "calib_standard_t0badc0de"}
    >>> got = stage_dirs(root, "calib_standard_a26_t0badc0de", "standard", soil)
    >>> [(s, d.name) for s, d in got["shear"]], [s for s, _ in got["pb"]], [s for s, _ in got["sa"]]
    ([('shear_f', 'calib_standard_t0badc0de_shear_f')], ['pb'], ['sa'])
    """
    import re
    shared = shared or {g: f"calib_{profile}" for g in SHARED}
    found = {g: [] for g in GROUPS}
    for d in sorted(Path(out_root).iterdir()):
        if not d.is_dir():
            continue
        if d.name.startswith(f"{study}_"):
            stage = d.name[len(study) + 1:]
        else:
            # a shared stage of this study's prefixes; another study's (calib_standard_a28_sa)
            # or another soil's (calib_standard_t<hash>_shear_f) is not
            stage = next((d.name[len(p) + 1:] for g, p in shared.items()
                          if d.name.startswith(f"{p}_")
                          and re.fullmatch(SHARED[g], d.name[len(p) + 1:])), None)
            if stage is None:
                continue
        for g, pat in GROUPS.items():
            if re.fullmatch(pat, stage):
                found[g].append((stage, d))
                break
    return found


def shared_prefixes(meta):
    """{group: prefix} of the shared sub-studies a study used: its summary's
    ``shared_prefixes``; for a summary from before them (2026-12-25), the PB of its heap
    protocol (``calib_<profile>_lift<v>`` when its lifting speed is not the profile's) and the
    repository's shear (``calib_<profile>``), as the driver named them then.

    >>> shared_prefixes({"profile": "standard", "lift_speed_m_s": 0.1})["pb"]
    'calib_standard_lift0p1'
    """
    if meta.get("shared_prefixes"):
        return meta["shared_prefixes"]
    base = f"calib_{meta['profile']}"
    profiles = json.loads((paths.DATA / "calibration" / "profiles.json").read_text())
    default = profiles.get(meta["profile"], {}).get("repose", {}).get("lift_speed")
    return {"pb": base + calibration.lift_protocol(meta.get("lift_speed_m_s"), default),
            "shear": base}


def freeze(out_root, study, dest):
    out_root, dest = Path(out_root), Path(dest)
    src = out_root / study
    summary = src / "summary.json"
    if not summary.is_file():
        raise SystemExit(f"error: {summary}: no such file (is {study!r} a study in {out_root}?)")
    meta = json.loads(summary.read_text())
    groups = stage_dirs(out_root, study, meta["profile"], shared_prefixes(meta))
    try:
        with records.new_dir_whole(dest) as tmp:    # all or nothing: no half-written freeze
            return _write(src, groups, tmp)
    except FileExistsError as exc:
        raise SystemExit(f"error: {exc}") from None


def _write(src, groups, tmp):
    written = []
    for g, dirs in groups.items():
        frames = []
        for stage, d in dirs:
            f = d / "responses.csv"
            if f.is_file():
                x = pd.read_csv(f)
                x.insert(0, "stage", stage)
                frames.append(x)
        if frames:
            pd.concat(frames, ignore_index=True).to_csv(tmp / f"{g}_responses.csv", index=False)
            written.append(f"{g}_responses.csv ({sum(len(x) for x in frames)} runs)")
    for name in FILES + tuple(p.name for p in sorted(src.glob("*.png"))):
        if (src / name).is_file():
            shutil.copy2(src / name, tmp / name)
            written.append(name)
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study")
    ap.add_argument("dest")
    ap.add_argument("--out", default=None, help="output root the study ran in (default: paths.OUT)")
    a = ap.parse_args(argv)
    written = freeze(a.out or paths.OUT, a.study, a.dest)
    print(f"[freeze] {a.study} -> {a.dest}: " + ", ".join(written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
