"""A real yade-batch study of the tiny 'drop' scene, killed with SIGKILL mid-way and restarted:
every run ends up finished exactly once, finished runs are not redone, no half record appears."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "lib"), OMP_NUM_THREADS="1")
N = 6


def start(table, out):
    return subprocess.Popen([sys.executable, "-m", "paddydem.batch", "drop", str(table), "--study", "kill",
                             "-j", "2", "--out", str(out)], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def finished(run_root):
    return sorted(d.name for d in run_root.glob("d*") if (d / "record.json").exists())


def processes_mentioning(text):
    """PIDs of live processes whose command line contains ``text`` (from /proc)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and d.name != str(os.getpid()):
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
            except OSError:
                continue
            if text in cmd and state != "Z":
                pids.append(int(d.name))
    return pids


def test_kill9_and_resume(tmp_path):
    table = tmp_path / "drop.table"
    lines = ["description seed restitution extra_wall_s"]
    lines += [f"d{i} {i} {0.2 + 0.1 * i} 2.0" for i in range(N)]
    table.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    run_root = out / "kill" / "runs"
    proc = start(table, out)
    deadline = time.time() + 120
    while time.time() < deadline and len(finished(run_root)) < 2:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)          # the driver's group (yade-batch has its own)
    proc.wait()
    # yade-batch and its jobs die with the driver (batchboot); orphans would redo runs
    deadline = time.time() + 20
    while time.time() < deadline and processes_mentioning(str(out)):
        time.sleep(0.2)
    assert not processes_mentioning(str(out)), "yade-batch or its jobs outlived the killed driver"
    done_before = finished(run_root)
    assert 2 <= len(done_before) < N, "kill came too late to test resumption"
    # every folder that looks finished is complete and ok; no other run folder exists
    for d in run_root.iterdir():
        if d.name.startswith("."):
            continue
        assert json.load(open(d / "record.json"))["status"] == "ok"
    stamps = {d: (run_root / d / "record.json").read_text() for d in done_before}
    time.sleep(1.0)
    proc = start(table, out)
    log, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0, log
    assert f"{len(done_before)} done, {N - len(done_before)} to run" in log
    assert finished(run_root) == [f"d{i}" for i in range(N)]
    for d, text in stamps.items():                 # finished runs were not run again
        assert (run_root / d / "record.json").read_text() == text
    assert not (run_root / ".superseded").exists()
    assert not any((run_root / ".tmp").iterdir())
    import pandas as pd
    df = pd.read_csv(out / "kill" / "responses.csv")
    assert sorted(df["description"]) == [f"d{i}" for i in range(N)]
    # third run: nothing left to do
    proc = start(table, out)
    log, _ = proc.communicate(timeout=120)
    assert proc.returncode == 0 and f"{N} done, 0 to run" in log


def test_drop_restitution_physics(tmp_path):
    """Apex of the first bounce follows e^2 h (Hertz-Mindlin restitution) and rises with e."""
    table = tmp_path / "e.table"
    table.write_text("description seed restitution\nlow 1 0.3\nhigh 1 0.8\n")
    proc = subprocess.run([sys.executable, "-m", "paddydem.batch", "drop", str(table), "--study", "e",
                           "-j", "2", "--out", str(tmp_path / "o")], env=ENV, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    import pandas as pd
    df = pd.read_csv(tmp_path / "o" / "e" / "responses.csv").set_index("description")
    assert df.loc["high", "r.apex_m"] > 3 * df.loc["low", "r.apex_m"]
    for name in ("low", "high"):
        assert df.loc[name, "r.apex_ratio"] == pytest.approx(df.loc[name, "r.expected_ratio"], rel=0.12)


LISTEN_PROBE = r'''
import os, sys
inodes = set()
for fd in os.listdir('/proc/self/fd'):
    try:
        t = os.readlink('/proc/self/fd/' + fd)
    except OSError:
        continue
    if t.startswith('socket:['):
        inodes.add(t[8:-1])
listening = 0
for f in ('/proc/net/tcp', '/proc/net/tcp6'):
    for line in open(f).readlines()[1:]:
        parts = line.split()
        if parts[3] == '0A' and parts[9] in inodes:
            listening += 1
print('LISTENING', listening)
sys.stdout.flush()
os._exit(0)
'''


def _listening(cmd, tmp_path):
    script = tmp_path / "probe.py"
    script.write_text(LISTEN_PROBE)
    out = subprocess.run(cmd + ["-x", str(script)], capture_output=True, text=True, env=ENV, timeout=60,
                         cwd=tmp_path).stdout
    return int(out.split("LISTENING")[1].split()[0])


def test_quiet_launcher_opens_no_ports(tmp_path):
    assert _listening([str(ROOT / "scripts" / "yade-quiet")], tmp_path) == 0
    # the check can fail: plain yade does open its prompt and XMLRPC ports
    assert _listening(["yade", "-n"], tmp_path) >= 2


def test_defaults_stay_defaults_in_batch_jobs(tmp_path):
    """A parameter the table leaves out is recorded as 'default', not as a table value."""
    table = tmp_path / "d.table"
    table.write_text("description seed restitution\nr1 1 0.5\n")
    proc = subprocess.run([sys.executable, "-m", "paddydem.batch", "drop", str(table), "--study", "dflt",
                           "-j", "1", "--out", str(tmp_path / "o")], env=ENV, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rec = json.loads((tmp_path / "o" / "dflt" / "runs" / "r1" / "record.json").read_text())
    assert rec["param_source"]["restitution"] == "table" and rec["param_source"]["seed"] == "table"
    assert rec["param_source"]["drop_height"] == "default"


def test_finished_runs_with_other_parameters_are_not_reused(tmp_path):
    """A finished run is skipped on resume only if it was made with the parameters its line gives
    now: a changed value (or a changed scene default) stops the study with one line, and
    --redo-stale redoes the run, keeping the old one."""
    table = tmp_path / "d.table"
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "paddydem.batch", "drop", str(table), "--study", "st", "-j", "1",
           "--out", str(out)]
    table.write_text("description seed restitution\nr1 1 0.5\n")
    first = subprocess.run(cmd, env=ENV, capture_output=True, text=True)
    assert first.returncode == 0, first.stdout + first.stderr
    table.write_text("description seed restitution\nr1 1 0.7\n")
    again = subprocess.run(cmd, env=ENV, capture_output=True, text=True)
    assert again.returncode == 1
    err = again.stderr.strip().splitlines()
    assert len(err) == 1 and "restitution 0.5 -> 0.7" in err[0] and "--redo-stale" in err[0], err
    rec = json.loads((out / "st" / "runs" / "r1" / "record.json").read_text())
    assert rec["params"]["restitution"] == 0.5                    # untouched
    redo = subprocess.run(cmd + ["--redo-stale"], env=ENV, capture_output=True, text=True)
    assert redo.returncode == 0, redo.stdout + redo.stderr
    assert "redoing 1 run(s) made with other parameters: r1" in redo.stdout
    rec = json.loads((out / "st" / "runs" / "r1" / "record.json").read_text())
    assert rec["params"]["restitution"] == 0.7
    old = list((out / "st" / "runs" / ".superseded").glob("r1.*/record.json"))
    assert len(old) == 1 and json.loads(old[0].read_text())["params"]["restitution"] == 0.5
