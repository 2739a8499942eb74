"""Every folder of the project, computed from this file's location; nothing absolute.

``PADDYDEM_OUT`` (environment) may move the generated-output root elsewhere (e.g. a scratch disk
on a cluster); everything else is fixed relative to the repository.
"""
import os
from pathlib import Path

LIB = Path(__file__).resolve().parent            # lib/paddydem
ROOT = LIB.parent.parent                          # repository root
SCRIPTS = ROOT / "scripts"
DATA = ROOT / "data"
PAPER = DATA / "paper"
MATERIALS = DATA / "materials"
TARGETS = DATA / "targets"
DESIGNS = DATA / "designs"
RECORDINGS = DATA / "recordings"
MESHES = ROOT / "meshes"
TESTS = ROOT / "tests"
OUT = Path(os.environ.get("PADDYDEM_OUT", ROOT / "out")).resolve()

#: Debian's YADE python package (used when YADE is imported from a plain /usr/bin/python3).
YADE_PY = Path("/usr/lib/x86_64-linux-gnu/yade-double/py")


def out(*parts):
    """Path under the generated-output root ``out/`` (created on demand for the parent)."""
    p = OUT.joinpath(*parts)
    p.parent.mkdir(parents=True, exist_ok=True)
    return p


def new_out_dir(given, default):
    """The output folder of a one-off analysis: ``given`` (the ``--out`` option, or None) or
    ``default``. Raises ValueError if it exists (nothing is overwritten) or if a given one's
    folder does not (a mistyped path is not made silently)."""
    out = Path(given) if given else Path(default)
    if out.exists():
        raise ValueError(f"{out}: exists; choose another --out (nothing is overwritten)")
    if given and not out.absolute().parent.is_dir():
        raise ValueError(f"--out {given}: its folder {out.absolute().parent} does not exist")
    return out


def study_dir(study):
    """``out/<study>/`` for a named study (created)."""
    p = OUT / study
    p.mkdir(parents=True, exist_ok=True)
    return p


def file_stems(names):
    """{name: a file-safe stem} for output files named after user columns: characters other
    than letters, digits, '.', '_' and '-' become '_', and two names that come out alike get
    '_2', '_3', ... (so 'y z' and 'y_z' never overwrite each other's files).

    >>> file_stems(["PC (kW)", "PC_kW", "M"])
    {'PC (kW)': 'PC_kW', 'PC_kW': 'PC_kW_2', 'M': 'M'}
    """
    import re
    out = {}
    for name in names:
        base = stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)).strip("_") or "column"
        k = 2
        while stem in out.values():
            stem, k = f"{base}_{k}", k + 1
        out[name] = stem
    return out
