"""Run records: one folder per run, appearing atomically, and the collector of a study.

Layout of a study::

    out/<study>/runs/<description>/record.json   # parameters, seed, provenance, status, results
    out/<study>/runs/<description>/*.csv|png     # the run's series and pictures
    out/<study>/runs/.tmp/                       # runs in progress (never read as results)
    out/<study>/runs/.superseded/                # earlier failed attempts, kept, never overwritten

A run is built in ``.tmp/<description>.<pid>/`` and renamed to ``<description>/`` when its record is
complete, so a run killed at any moment (kill -9, reboot) leaves either nothing or a stale tmp folder,
never a folder that looks finished. ``record.json`` fields:

``schema``         record format version (int)
``scene``          scene name (``paddydem.specs.<scene>``)
``description``    the run's name (table column ``description``)
``status``         'ok' or 'failed'
``reason``         why a run failed ('' when ok); unstable simulations say 'unstable: ...'
``params``         every parameter value used, from the table or its default [SI units]
``param_source``   'table' or 'default' for each parameter
``seed``           random seed of the run
``yade_version``   YADE version string of the process that ran it
``git_commit``     commit of this repository when the run started ('unknown' outside git), ``git_dirty``
                   True if the work tree had uncommitted changes then
``table``          'path:line' of the yade-batch table line, or '' for a direct run
``host``, ``python``  where and with which interpreter it ran
``started_utc``    ISO time the run started; ``wall_time_s`` its duration [s]
``results``        scalar results of the run (names carry units, e.g. ``angle_deg``)
``files``          result files written beside the record
"""
import contextlib
import datetime as _dt
import json
import math
import os
import platform
import shutil
import socket
import subprocess
import sys
import time
import traceback
from pathlib import Path

from paddydem import paths

RECORD = "record.json"
SCHEMA = 1
TMP = ".tmp"
SUPERSEDED = ".superseded"


class UnstableSimulation(RuntimeError):
    """Raised by a scene whose state blew up (NaN, runaway energy, particles escaping)."""


class IncompleteStudy(RuntimeError):
    """Raised by :func:`collect` when runs are missing or failed; ``missing``/``failed`` list them."""

    def __init__(self, message, missing=(), failed=()):
        super().__init__(message)
        self.missing, self.failed = list(missing), list(failed)


def git_commit():
    """(commit, dirty) of the repository, or ('unknown', None) outside a git work tree."""
    try:
        commit = subprocess.run(["git", "-C", str(paths.ROOT), "rev-parse", "HEAD"],
                                capture_output=True, text=True, timeout=10)
        if commit.returncode != 0:
            return "unknown", None
        status = subprocess.run(["git", "-C", str(paths.ROOT), "status", "--porcelain",
                                 "--untracked-files=no"], capture_output=True, text=True, timeout=10)
        return commit.stdout.strip(), bool(status.stdout.strip())
    except (OSError, subprocess.SubprocessError):
        return "unknown", None


def _json_default(obj):
    if hasattr(obj, "item"):
        return obj.item()
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _clean(obj):
    """Replace NaN/inf by None so record.json is strict JSON."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def write_json_atomic(path, data):
    """Write JSON via a temporary file and os.replace (readers never see half a file)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as fh:
        json.dump(_clean(data), fh, indent=1, default=_json_default, allow_nan=False)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


@contextlib.contextmanager
def new_dir_whole(dest):
    """A new folder ``dest`` that appears whole or not at all (frozen studies): yields a hidden
    ``.<name>.partial`` sibling to fill, renamed to ``dest`` when the block ends without error.
    An existing ``dest`` is never overwritten (FileExistsError); a partial left by a crash is
    removed first, and so is the partial of a block that raised (the error goes on).

    >>> import tempfile
    >>> root = Path(tempfile.mkdtemp())
    >>> try:
    ...     with new_dir_whole(root / "out") as d:
    ...         _ = (d / "report.md").write_text("half")
    ...         raise RuntimeError("a figure failed")
    ... except RuntimeError:
    ...     pass
    >>> sorted(p.name for p in root.iterdir())
    []
    """
    dest = Path(dest)
    if dest.exists():
        raise FileExistsError(f"{dest}: exists; freezing never overwrites (choose another name)")
    tmp = dest.with_name(f".{dest.name}.partial")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    tmp.rename(dest)


def read_record(run_dir):
    """The record of a finished run folder, or None if it has none (or it is unreadable)."""
    try:
        with open(Path(run_dir) / RECORD) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def run_file(run_dir, name):
    """Path of a run's file ``name``, or of ``name.gz`` where a frozen study keeps it compressed
    (pandas reads either); None if the run has neither.

    >>> import tempfile, gzip
    >>> d = Path(tempfile.mkdtemp())
    >>> run_file(d, "torque.csv") is None
    True
    >>> with gzip.open(d / "torque.csv.gz", "wt") as fh:
    ...     _ = fh.write("t_s\\n0.0\\n")
    >>> run_file(d, "torque.csv").name
    'torque.csv.gz'
    >>> _ = (d / "torque.csv").write_text("t_s\\n0.0\\n")
    >>> run_file(d, "torque.csv").name          # the plain file first
    'torque.csv'
    """
    for f in (Path(run_dir) / name, Path(run_dir) / f"{name}.gz"):
        if f.is_file():
            return f
    return None


def study_records(study_dir):
    """{run name: record} of every ``runs/<run>/record.json`` under a (frozen) study folder, in
    name order; a folder with an unreadable record raises (a frozen study is whole).

    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> for name, v in (("run02", 2), ("run01", 1)):
    ...     (d / "runs" / name).mkdir(parents=True)
    ...     write_json_atomic(d / "runs" / name / RECORD, {"status": "ok", "v": v})
    >>> [(k, r["v"]) for k, r in study_records(d).items()]
    [('run01', 1), ('run02', 2)]
    """
    out = {}
    for f in sorted((Path(study_dir) / "runs").glob(f"*/{RECORD}")):
        rec = read_record(f.parent)
        if rec is None:
            raise ValueError(f"{f}: unreadable record")
        out[f.parent.name] = rec
    return out


def run_status(run_root, description):
    """'ok', 'failed' or 'missing' for one run of a study."""
    rec = read_record(Path(run_root) / description)
    if rec is None:
        return "missing"
    return "ok" if rec.get("status") == "ok" else "failed"


def supersede(run_root, description):
    """Move a finished (failed) run folder aside into .superseded/ (kept, never deleted)."""
    src = Path(run_root) / description
    if not src.exists():
        return None
    stamp = _dt.datetime.utcnow().strftime("%Y%m%dT%H%M%S")
    dst = Path(run_root) / SUPERSEDED / f"{description}.{stamp}.{os.getpid()}"
    dst.parent.mkdir(parents=True, exist_ok=True)
    os.rename(src, dst)
    return dst


def clean_stale_tmp(run_root):
    """Remove in-progress folders of runs whose process is gone (after a crash); return them."""
    tmp_root = Path(run_root) / TMP
    removed = []
    if not tmp_root.is_dir():
        return removed
    for d in tmp_root.iterdir():
        try:
            pid = int(d.name.rsplit(".", 1)[1])
        except (IndexError, ValueError):
            pid = None
        if pid is not None and _pid_alive(pid):
            continue
        shutil.rmtree(d, ignore_errors=True)
        removed.append(d.name)
    return removed


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RunRecorder:
    """Context manager that owns one run's folder and record.

    >>> import tempfile, json, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> with RunRecorder(root, "demo", "drop", {"seed": 3}, seed=3, yade_version="none") as run:
    ...     run.results["apex_m"] = 0.036
    >>> json.load(open(root / "demo" / "record.json"))["status"]
    'ok'
    """

    def __init__(self, run_root, description, scene, params, seed, yade_version,
                 param_source=None, table=""):
        self.run_root = Path(run_root)
        self.description = description
        self.scene = scene
        self.params = dict(params)
        self.seed = seed
        self.yade_version = yade_version
        self.param_source = dict(param_source or {})
        self.table = table
        self.results = {}
        self.files = []
        self.dir = None
        self.record = None

    def __enter__(self):
        self.final = self.run_root / self.description
        self.started = time.time()
        # the code a run ran is the code at its start (a commit made while it runs is not its)
        self.commit, self.dirty = git_commit()
        self.dir = self.run_root / TMP / f"{self.description}.{os.getpid()}"
        if self.dir.exists():
            shutil.rmtree(self.dir)
        self.dir.mkdir(parents=True)
        return self

    def path(self, name):
        """Path of a result file in the run folder (registered in the record's ``files``)."""
        self.files.append(name)
        return self.dir / name

    def __exit__(self, exc_type, exc, tb):
        status, reason = "ok", ""
        if exc_type is not None:
            status = "failed"
            if issubclass(exc_type, UnstableSimulation):
                reason = f"unstable: {exc}"
            elif issubclass(exc_type, KeyboardInterrupt):
                reason = "interrupted"
            else:
                reason = f"{exc_type.__name__}: {exc}"
            (self.dir / "traceback.txt").write_text("".join(traceback.format_exception(exc_type, exc, tb)))
        self.record = {
            "schema": SCHEMA, "scene": self.scene, "description": self.description,
            "status": status, "reason": reason,
            "params": self.params, "param_source": self.param_source, "seed": self.seed,
            "yade_version": self.yade_version, "git_commit": self.commit, "git_dirty": self.dirty,
            "table": self.table, "host": socket.gethostname(),
            "python": f"{platform.python_implementation()} {platform.python_version()} {sys.executable}",
            "started_utc": _dt.datetime.utcfromtimestamp(self.started).isoformat(timespec="seconds") + "Z",
            "wall_time_s": round(time.time() - self.started, 3),
            "results": self.results, "files": sorted(set(self.files)),
        }
        write_json_atomic(self.dir / RECORD, self.record)
        if self.final.exists():
            previous = read_record(self.final)
            if previous is not None and previous.get("status") == "ok":
                # never overwrite a finished good run: keep ours aside
                self.final = self.run_root / SUPERSEDED / f"{self.description}.duplicate.{os.getpid()}"
                self.final.parent.mkdir(parents=True, exist_ok=True)
            else:
                supersede(self.run_root, self.description)
        os.rename(self.dir, self.final)   # the atomic step: the run appears complete or not at all
        self.dir = self.final
        return False  # re-raise: the job exits non-zero and yade-batch reports it FAILED


def collect(run_root, descriptions=None, allow_missing=False, results_only=False):
    """Gather a study's runs into one DataFrame (one row per run).

    Columns: ``description``, ``status``, ``reason``, one column per parameter (prefix ``p.``),
    one per scalar result (prefix ``r.``), ``wall_time_s``, ``git_commit``, ``yade_version``.
    With ``descriptions`` (the study's table), runs not finished or failed raise IncompleteStudy
    naming them, unless ``allow_missing`` (then they are left out and listed in ``df.attrs``).
    """
    import pandas as pd
    run_root = Path(run_root)
    if descriptions is None:
        descriptions = sorted(d.name for d in run_root.iterdir()
                              if d.is_dir() and not d.name.startswith(".")) if run_root.is_dir() else []
    rows, missing, failed = [], [], []
    for desc in descriptions:
        rec = read_record(run_root / desc)
        if rec is None:
            # a record that exists but cannot be read (cut off, not JSON) is not a missing run
            missing.append(f"{desc} (unreadable record)" if (run_root / desc / RECORD).exists()
                           else desc)
            continue
        if not isinstance(rec, dict):
            failed.append(f"{desc} (record is not an object)")
            continue
        if rec.get("status") != "ok":
            failed.append(f"{desc} ({rec.get('reason', '')})")
            continue
        row = {"description": desc, "status": rec["status"], "reason": rec.get("reason", "")}
        row.update({f"p.{k}": v for k, v in rec.get("params", {}).items()})
        for k, v in rec.get("results", {}).items():
            if v is None or isinstance(v, (int, float, str, bool)):
                row[f"r.{k}"] = v
        row.update(wall_time_s=rec.get("wall_time_s"), git_commit=rec.get("git_commit"),
                   yade_version=rec.get("yade_version"), seed=rec.get("seed"))
        rows.append(row)
    if (missing or failed) and not allow_missing:
        parts = []
        if missing:
            parts.append(f"{len(missing)} missing: {', '.join(missing)}")
        if failed:
            parts.append(f"{len(failed)} failed: {', '.join(failed)}")
        raise IncompleteStudy(f"{run_root}: study incomplete — " + "; ".join(parts) +
                              " (re-run the study to redo them, or pass --allow-missing)",
                              missing, failed)
    df = pd.DataFrame(rows)
    df.attrs["missing"], df.attrs["failed"] = missing, failed
    return df


def main(argv=None):
    """``python3 -m paddydem.records STUDY_DIR [--table T] [--allow-missing]``: collect a study
    (e.g. one run on a cluster) into STUDY_DIR/responses.csv; exit 1 naming missing/failed runs."""
    import argparse
    from paddydem import tables
    ap = argparse.ArgumentParser(prog="python3 -m paddydem.records", description=main.__doc__)
    ap.add_argument("study_dir")
    ap.add_argument("--table", help="the study's table (default: every run folder found)")
    ap.add_argument("--allow-missing", action="store_true")
    args = ap.parse_args(argv)
    study = Path(args.study_dir)
    if not (study / "runs").is_dir():
        print(f"error: {study}: no runs/ folder (give a study folder: out/<study>)", file=sys.stderr)
        return 2
    descriptions = None
    try:
        if args.table:
            header, rows = tables.read_raw(args.table)
            if "description" not in header:
                raise tables.TableError([f"{args.table}:1: no 'description' column"])
            descriptions = [row.get("description") for _, row in rows]
        df = collect(study / "runs", descriptions, allow_missing=args.allow_missing)
    except IncompleteStudy as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except tables.TableError as exc:
        print("\n".join(f"error: {p}" for p in exc.problems), file=sys.stderr)
        return 2
    text = df.to_csv(index=False)
    tables.atomic_write_text(study / "responses.csv", text)
    print(f"{len(df)} runs -> {study / 'responses.csv'}")
    print_left_out(df, print)
    return 0


def print_left_out(df, echo):
    """Name the runs a collection with ``allow_missing`` left out (:func:`collect`'s
    ``df.attrs``): an unstable or failed run is never dropped without a word."""
    for kind in ("missing", "failed"):
        names = df.attrs.get(kind) or []
        if names:
            echo(f"  left out, {kind} ({len(names)}): {', '.join(names)}")


if __name__ == "__main__":
    sys.exit(main())
