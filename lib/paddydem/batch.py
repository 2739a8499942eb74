"""Run a study: validate its yade-batch table, run what is not finished, collect the records.

    python3 -m paddydem.batch SCENE TABLE --study NAME [-j 2] [--allow-missing] [--keep-failed]
        [--plan]    (run nothing: what is done, what would run, and its forecast wall time)

1. The table is validated against the scene's declared parameters (:mod:`paddydem.tables`); a bad
   table stops here with one line per problem and nothing is written.
2. Runs whose record says ``ok`` are skipped, unless their recorded parameters differ from what
   their line gives now (a changed value or scene default): that stops the study with one line
   (``--redo-stale`` redoes them); failed ones are redone (their folder is kept in
   ``runs/.superseded``) unless ``--keep-failed``; stale in-progress folders of dead processes are
   removed. This is how a study resumes after a crash, a ``kill -9`` or a reboot.
3. The pending lines go to ``out/<study>/pending.table``, longest expected run first
   (:func:`longest_first`, from the scene's ``relative_cost``) and one line of each cached packing
   before the rest (:func:`packing_first`), and yade-batch runs them in that order, one job per core
   at one OpenMP thread each (``-j`` jobs, ``--job-threads 1``: on this 2-core machine kind a
   ``-j2`` job beside a busy process ran 8x slower, see README "Parallel runs"). Each job runs
   ``scripts/yade-quiet`` (no TCP prompt / XMLRPC server in jobs) and yade-batch's own status page
   is bound to 127.0.0.1 (:mod:`paddydem.batchboot`).
4. The records are collected into ``out/<study>/responses.csv``; missing or failed runs are named
   and the command exits 1, unless ``--allow-missing``.

On a cluster the same table runs under the scheduler (one array task per line, each calling
``scripts/yade-quiet -x scripts/sim_<scene>.py`` with ``YADE_BATCH=table:line`` and
``PADDYDEM_RUN_ROOT``); the records and the collector are the same (see README "Beyond one machine").
"""
import argparse
import os
import subprocess
import threading
import sys
from pathlib import Path

from paddydem import parameters, paths, records, tables

YADE_QUIET = paths.SCRIPTS / "yade-quiet"


def scene_script(scene):
    return paths.SCRIPTS / f"sim_{scene}.py"


class StaleRuns(Exception):
    """Finished runs whose recorded parameters differ from what their table line gives now."""


def _same(a, b):
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b or abs(a - b) <= 1e-12 * max(abs(a), abs(b))
    return a == b


def changed_params(record, row, scene=None, given=None):
    """{name: (recorded, now)} for the parameters a finished run was made with that its table
    line (defaults filled in) now gives differently: a changed table value or a changed scene
    default. A parameter the record does not know (declared since) ran at what is now its
    default (a new parameter's default is the rule before it, a new mechanism's the plain
    model): with ``scene`` it is changed if the line gives another value (an old study resumed
    with ``--set stubble_areal=1`` must redo its runs, not count them), unchanged otherwise.

    With ``scene`` (and ``given``, the columns the table sets), a changed profile preset too
    (``parameters.presets``): the record's ``eff.<name>`` result, or for a record from before
    that name was a preset its recorded parameter, against what the profile gives now. Without
    this a study resumed after a profile changed its presets (e.g. the time step) would mix runs
    of both. ``given`` None: every column of ``row`` counts as set by its table (a preset is
    then compared by the row's value). An ``eff.<name>`` of a parameter the profile no longer
    presets is compared with the row's value too. A record with no ``eff.*`` at all (from
    before presets were recorded) is judged by its raw parameters: it errs towards stale.

    >>> from paddydem.specs import tillage as spec
    >>> row = dict(parameters.defaults("tillage"), profile="smoke", seed=1)
    >>> ran = {f"eff.{k}": v for k, v in spec.PROFILES["smoke"].items()}   # what the scene records
    >>> rec = {"params": dict(row), "results": dict(ran)}   # length 1.5: its default, ran at 0.6
    >>> changed_params(rec, row, "tillage", {"profile", "seed"})
    {}
    >>> rec["results"]["eff.length"] = 1.0          # made when the smoke bin was 1.0 m
    >>> changed_params(rec, row, "tillage", {"profile", "seed"})
    {'length': (1.0, 0.6)}
    >>> rec["results"]["eff.length"] = 0.6
    >>> del rec["params"]["stubble_areal"]          # the record knows no stubble_areal: ran at 0
    >>> changed_params(rec, dict(row, stubble_areal=1), "tillage", {"profile", "seed"})
    {'stubble_areal': (0, 1)}

    A preset is compared by the value the run ran at, whether its table gave it or the profile
    did: a run whose table set ``length`` to the smoke preset's 0.6 is the same run as one that
    left it to the profile.

    >>> rec = {"params": dict(row, length=0.6), "results": dict(ran)}     # set by its table
    >>> changed_params(rec, row, "tillage", {"profile", "seed"})
    {}

    A profile that gains a preset of a parameter its old runs did not know (they ran at its
    default) does not count them as done:

    >>> from unittest import mock
    >>> old = {"params": dict(row), "results": dict(ran)}
    >>> del old["params"]["stubble_areal"]
    >>> with mock.patch.dict(spec.PROFILES["smoke"], stubble_areal=1):
    ...     changed_params(old, row, "tillage", {"profile", "seed"})
    {'stubble_areal': (0, 1)}

    ... and one that drops a preset does not either (here the smoke bin's 0.6 m ``length``):

    >>> with mock.patch.dict(spec.PROFILES["smoke"]):
    ...     del spec.PROFILES["smoke"]["length"]
    ...     changed_params(old, dict(row, stubble_areal=0), "tillage", {"profile", "seed"})
    {'length': (0.6, 1.5)}
    >>> as_run = dict(row, **spec.PROFILES["smoke"], stubble_areal=0)   # every column given
    >>> changed_params(old, as_run, "tillage"), changed_params(old, dict(as_run, length=1.0), "tillage")
    ({}, {'length': (0.6, 1.0)})
    """
    got = record.get("params") or {}
    if scene is not None and given is None:
        given = set(row)
    # presets are compared below by their effective values, not by the raw column
    preset_now = parameters.presets(scene, row, given) if scene is not None else {}
    diff = {k: (got[k], v) for k, v in row.items()
            if k != "description" and k in got and k not in preset_now and not _same(got[k], v)}
    if scene is not None:
        defaults = parameters.defaults(scene)
        for k, v in row.items():
            if k not in got and k in defaults and not _same(defaults[k], v):
                diff[k] = (defaults[k], v)
        res = record.get("results") or {}
        for k, v in preset_now.items():
            # a record that knows neither the preset nor the parameter ran at its default
            was = res.get(f"eff.{k}", got.get(k, defaults.get(k)))
            if k not in diff and was is not None and not _same(was, v):
                diff[k] = (was, v)
        for key, was in res.items():
            k = key[4:] if key.startswith("eff.") else None
            # a preset the profile has dropped: the run ran at it, the row now gives its own
            if k and k not in preset_now and k in row and k not in diff and not _same(was, row[k]):
                diff[k] = (was, row[k])
    return diff


def packing_first(rows, keys):
    """``rows`` reordered so that the first row of each packing (the values of ``keys``, a
    scene's ``PACKING_PARAMS``) comes first, the rest after, each part in table order.

    yade-batch starts its lines in order. A shear round's 50 and 100 kPa runs on one seed share a
    packing: started together, the second job waits while the first generates it (a packing
    costs 2-3 runs), although the round's other seed could be generating its own beside it.
    The order changes no result (each run is deterministic), only when it starts.

    >>> rows = [{"seed": 1, "s": 50}, {"seed": 1, "s": 100}, {"seed": 1, "s": 150}, {"seed": 2, "s": 50}]
    >>> [(r["seed"], r["s"]) for r in packing_first(rows, ("seed",))]
    [(1, 50), (2, 50), (1, 100), (1, 150)]
    >>> packing_first(rows, ()) == rows     # no packing keys: one packing, table order
    True
    """
    seen, first, rest = set(), [], []
    for row in rows:
        key = tuple(repr(row.get(k)) for k in keys)
        (rest if key in seen else first).append(row)
        seen.add(key)
    return first + rest


def longest_first(rows, costs):
    """``rows`` sorted by ``costs`` (one expected wall time per row), longest first; equal costs
    keep table order.

    yade-batch starts its lines in order on ``-j`` workers. Started last, one long run holds the
    study on one core while the other idles; longest first (LPT) keeps the tail short. On the
    frozen tillage studies' recorded wall times it cuts the 2-core makespan from 169.4 to 163.9
    min (2026-12-18 jam study; perfect balance 158.9) and from 46.9 to 45.7 min (the soft-straw
    study's 14 runs; 44.5), by :func:`makespan` in tests/unit/test_batch_order.py.
    :func:`packing_first` is applied after it, so one run of each packing still starts first.

    >>> longest_first(["a", "b", "c", "d"], [1.0, 2.0, 1.0, 3.0])
    ['d', 'b', 'a', 'c']
    """
    order = sorted(range(len(rows)), key=lambda i: -costs[i])     # sorted() is stable
    return [rows[i] for i in order]


def makespan(walls, jobs=2):
    """Wall time [s] of running ``walls`` (per run, in start order) on ``jobs`` workers that
    each take the next run when free, as yade-batch does.

    >>> makespan([3.0, 1.0, 1.0, 1.0], jobs=2), makespan([1.0, 1.0, 1.0, 3.0], jobs=2)
    (3.0, 4.0)
    """
    import heapq
    free = [0.0] * max(1, int(jobs))
    for w in walls:
        heapq.heappush(free, heapq.heappop(free) + float(w))
    return max(free)


def forecast(scene, todo_rows, done, header=None, jobs=2):
    """Expected wall time of a study's pending runs, scaled from its finished ones.

    ``todo_rows``: the pending table rows; ``done``: (row, record) of finished runs (their
    ``wall_time_s``); ``header``: the table's columns (what the rows set, for the scene's
    ``relative_cost``). The seconds per unit of relative cost is the median over the finished
    runs of wall time / cost; each pending run is expected to take its cost times that, and
    :func:`makespan` lays them out on ``jobs`` workers in the order the batch starts them
    (:func:`longest_first`). A run that generated its packing (``results.packing_generated``)
    or waited for another job's (``packing_wait_s``) says more about that packing than about
    its own cost, so the basis leaves it out, or, when every finished run is such a run, counts
    its wall time less the wait. Returns None when no finished run has a wall time, else
    {"s_per_cost", "basis_runs", "run_walls_s" (start order), "core_s", "makespan_s"}.

    >>> done = [({"x": 1}, {"wall_time_s": 10.0}), ({"x": 2}, {"wall_time_s": 12.0})]
    >>> f = forecast("drop", [{"x": 3}] * 3, done, jobs=2)
    >>> f["s_per_cost"], f["makespan_s"]
    (11.0, 22.0)
    >>> gen = ({"x": 4}, {"wall_time_s": 300.0, "results": {"packing_generated": 1}})
    >>> forecast("drop", [{"x": 3}], done + [gen])["s_per_cost"]
    11.0
    >>> wait = ({"x": 5}, {"wall_time_s": 90.0, "results": {"packing_wait_s": 80.0}})
    >>> forecast("drop", [{"x": 3}], [wait])["s_per_cost"]
    10.0
    """
    def cost(row):
        return parameters.relative_cost(scene, row, header)

    def packing_time(rec):
        res = rec.get("results") or {}
        return bool(res.get("packing_generated")), float(res.get("packing_wait_s") or 0.0)

    timed = [(row, rec) for row, rec in done
             if rec and rec.get("wall_time_s") and cost(row) > 0]
    plain = [(row, rec) for row, rec in timed if packing_time(rec) == (False, 0.0)]
    ratios = [(float(rec["wall_time_s"]) - packing_time(rec)[1]) / cost(row)
              for row, rec in (plain or timed)]
    if not ratios:
        return None
    import statistics
    k = statistics.median(ratios)
    walls = sorted((cost(r) * k for r in todo_rows), reverse=True)
    return {"s_per_cost": k, "basis_runs": len(ratios), "run_walls_s": walls,
            "core_s": float(sum(walls)), "makespan_s": makespan(walls, jobs) if walls else 0.0}


def plan(table_path, scene, run_root, keep_failed=False, redo_stale=False):
    """Validate and split a study's lines into (done, todo, failed_kept); nothing is run.

    A finished run whose parameters differ from its line's (:func:`changed_params`) is not
    reused silently: it raises StaleRuns, or with ``redo_stale`` it is redone (the old folder is
    kept in ``runs/.superseded``)."""
    rows = tables.validate(table_path, scene)
    given = set(tables.read_raw(table_path)[0]) - {"description"}
    done, todo, kept, stale = [], [], [], []
    for lineno, row in rows:
        status = records.run_status(run_root, row["description"])
        if status == "ok":
            diff = changed_params(records.read_record(Path(run_root) / row["description"]), row,
                                  scene, given)
            if diff:
                stale.append((row["description"], diff))
                if redo_stale:
                    todo.append((lineno, row))
                continue
            done.append((lineno, row))
        elif status == "failed" and keep_failed:
            kept.append((lineno, row))
        else:
            todo.append((lineno, row))
    if stale and not redo_stale:
        name, diff = stale[0]
        what = ", ".join(f"{k} {old!r} -> {new!r}" for k, (old, new) in list(diff.items())[:3])
        raise StaleRuns(f"{Path(run_root) / name}: finished with other parameters than its table "
                        f"line gives now ({what}; {len(stale)} run(s) like this): use a new "
                        f"--study, or --redo-stale to redo them (the old runs are kept)")
    return rows, done, todo, kept, stale


def _run_process_group(cmd, **kw):
    """Run ``cmd`` in its own process group and wait; if we are interrupted (Ctrl-C, SIGTERM)
    the whole group goes with us. yade-batch does not stop its running jobs when it is killed:
    without this a stopped study left its YADE jobs running (measured, 2026-12-15)."""
    import signal
    proc = subprocess.Popen(cmd, start_new_session=True, **kw)
    previous = None
    if threading.current_thread() is threading.main_thread():
        def _term(signum, frame):
            raise SystemExit(128 + signum)
        previous = signal.signal(signal.SIGTERM, _term)
    try:
        return proc.wait()
    except BaseException:
        for sig, grace in ((signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                proc.wait(timeout=grace)
                break
            except subprocess.TimeoutExpired:
                continue
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def run_study(scene, table_path, study, jobs=2, keep_failed=False, allow_missing=False,
              out_root=None, echo=print, extra_env=None, redo_stale=False):
    """Run (or resume) a study; return the collected DataFrame. See the module docstring."""
    table_path = Path(table_path)
    # absolute: yade-batch runs with the study folder as its working directory
    study_dir = ((Path(out_root) if out_root else paths.OUT) / study).resolve()
    run_root = study_dir / "runs"
    # validate before creating anything: a bad table leaves no trace
    rows, done, todo, kept, changed = plan(table_path, scene, run_root, keep_failed, redo_stale)
    run_root.mkdir(parents=True, exist_ok=True)
    stale = records.clean_stale_tmp(run_root)
    if stale:
        echo(f"[batch] removed {len(stale)} unfinished run folder(s) of dead processes: {', '.join(stale)}")
    echo(f"[batch] {study}: {len(rows)} runs in {table_path.name}; {len(done)} done, "
         f"{len(todo)} to run" + (f", {len(kept)} failed kept" if kept else ""))
    if changed:
        echo(f"[batch] redoing {len(changed)} run(s) made with other parameters: "
             + ", ".join(name for name, _ in changed))
    for _, row in todo:
        if records.run_status(run_root, row["description"]) != "missing":
            records.supersede(run_root, row["description"])
    if todo:
        # only the original table's columns: a parameter the table left out stays a default in
        # the job too (scenes may treat defaults specially, e.g. the tillage profile presets)
        header = tables.read_raw(table_path)[0]
        columns = ["description"] + [c for c in header if c != "description" and not c.startswith("!")]
        bang = [c for c in header if c.startswith("!")]
        if bang:
            echo(f"[batch] {table_path.name}: column(s) {', '.join(bang)} not passed to yade-batch "
                 "(the batch sets each job's threads from the 'threads' column)")
        pending = study_dir / "pending.table"
        todo_rows = [row for _, row in todo]
        if "threads" in header:
            # yade-batch starts a job at its !THREADS (else --job-threads 1): the threads a
            # record says are the threads the job ran at
            columns.append("!THREADS")
            todo_rows = [dict(r, **{"!THREADS": int(r["threads"])}) for r in todo_rows]
        todo_rows = longest_first(todo_rows, [parameters.relative_cost(scene, r, header) for r in todo_rows])
        tables.write(pending, columns, packing_first(todo_rows, parameters.packing_params(scene)),
                     comment=f"pending runs of {table_path} (written by paddydem.batch; '=' resolved)",
                     overwrite=True)
        logs = study_dir / "logs"
        logs.mkdir(exist_ok=True)
        env = dict(os.environ)
        env["PYTHONPATH"] = str(paths.LIB.parent) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        env["PADDYDEM_RUN_ROOT"] = str(run_root)
        env["OMP_NUM_THREADS"] = "1"
        env["PADDYDEM_BATCH_PARENT"] = str(os.getpid())    # yade-batch dies with us (batchboot)
        env.update(extra_env or {})
        cmd = ["yade-batch", "-L", "paddydem.batchboot", "-j", str(jobs), "--job-threads", "1",
               "--executable", str(YADE_QUIET), "--disable-pynotify",
               "--log", str(logs / "@.log"), str(pending), str(scene_script(scene))]
        echo("[batch] " + " ".join(cmd))
        with open(study_dir / "yade-batch.log", "a") as log:
            returncode = _run_process_group(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                                            cwd=str(study_dir))
        echo(f"[batch] yade-batch exited {returncode} (log: {study_dir / 'yade-batch.log'})")
    df = collect_study(study_dir, [row["description"] for _, row in rows], allow_missing)
    echo(f"[batch] {len(df)} runs collected -> {study_dir / 'responses.csv'}")
    records.print_left_out(df, echo)
    return df


def collect_study(study_dir, descriptions, allow_missing=False):
    """Collect the runs ``descriptions`` of ``study_dir/runs`` into ``study_dir/responses.csv``
    (:func:`paddydem.records.collect`); return the DataFrame."""
    study_dir = Path(study_dir)
    df = records.collect(study_dir / "runs", descriptions, allow_missing=allow_missing)
    tables.atomic_write_text(study_dir / "responses.csv", df.to_csv(index=False))
    return df


#: errors of a study's input or outcome that a command reports in one line each, not as a traceback
STUDY_ERRORS = (tables.TableError, records.IncompleteStudy, StaleRuns)


def report_error(exc):
    """Print a STUDY_ERRORS exception as 'error: ...' lines on stderr; return the exit status
    (2 for a bad table, 1 for missing or failed runs)."""
    if isinstance(exc, tables.TableError):
        for line in exc.problems:
            print(f"error: {line}", file=sys.stderr)
        return 2
    print(f"error: {exc}", file=sys.stderr)
    return 1


def print_plan(args):
    """``--plan``: the study's state and forecast on stdout; nothing is run or written."""
    run_root = ((Path(args.out) if args.out else paths.OUT) / args.study / "runs")
    # stale runs are counted as to run here, and said: the study itself would stop on them
    rows, done, todo, kept, stale = plan(args.table, args.scene, run_root, args.keep_failed,
                                         redo_stale=True)
    print(f"{args.study}: {len(rows)} runs in {Path(args.table).name}; {len(done)} done, "
          f"{len(todo)} to run" + (f", {len(kept)} failed kept" if kept else "")
          + (f" ({len(stale)} of them finished with other parameters: the study stops on them "
             "unless --redo-stale)" if stale and not args.redo_stale else "")
          + (f" ({len(stale)} of them redone for other parameters)" if stale and args.redo_stale
             else ""))
    if not todo:
        return 0
    header = tables.read_raw(args.table)[0]
    # the machine's speed from every finished run of the table, a stale one too (made with
    # other parameters: its time per unit of cost still says how fast this machine runs)
    finished = [(r, records.read_record(run_root / r["description"])) for _, r in rows]
    f = forecast(args.scene, [r for _, r in todo],
                 [(r, rec) for r, rec in finished if rec and rec.get("status") == "ok"],
                 header, args.jobs)
    if f is None:
        print("forecast: no finished run to scale the time from (run a few first, or see the "
              "scene's relative_cost)")
    else:
        print(f"forecast: {f['core_s'] / 60:.1f} core min; {f['makespan_s'] / 60:.1f} min on "
              f"{args.jobs} job(s) (from {f['basis_runs']} finished run(s), "
              f"{f['s_per_cost']:.4g} s per unit of relative cost; the machine's speed varies "
              "by +-50 % between hours)")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m paddydem.batch", description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("table")
    ap.add_argument("--study", required=True, help="study name: output in out/<study>/")
    ap.add_argument("-j", "--jobs", type=int, default=2, help="parallel jobs (default 2: one per core)")
    ap.add_argument("--keep-failed", action="store_true", help="do not redo failed runs")
    ap.add_argument("--redo-stale", action="store_true", help="redo finished runs whose recorded "
                    "parameters differ from their table line (changed table or defaults)")
    ap.add_argument("--allow-missing", action="store_true", help="collect even if runs are missing/failed")
    ap.add_argument("--out", default=None, help="output root (default out/)")
    ap.add_argument("--plan", action="store_true", help="run nothing, write nothing: say what is "
                    "done and what would run, and the expected wall time scaled from the finished "
                    "runs (forecast)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        print(f"error: -j {args.jobs}: must be >= 1", file=sys.stderr)
        return 2
    try:
        if args.plan:
            return print_plan(args)
        run_study(args.scene, args.table, args.study, jobs=args.jobs, keep_failed=args.keep_failed,
                  allow_missing=args.allow_missing, out_root=args.out, redo_stale=args.redo_stale)
    except STUDY_ERRORS as exc:
        return report_error(exc)
    except parameters.UnknownScene as exc:   # any other KeyError is a bug: its traceback shows
        print(f"error: {exc.args[0]}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
