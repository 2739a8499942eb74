"""Table validation: every bad-table case gets one line naming file, line, column and range,
and the batch driver writes nothing for it."""
import subprocess
import sys
import textwrap

import pytest

from paddydem import tables, parameters

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


def write(tmp_path, text, name="t.table"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text).lstrip())
    return p


GOOD = """
    # a comment line
    description seed restitution drop_height
    a1 1 0.3 0.1
    a2 2 = 0.2     # '=' repeats the line above
"""


def test_good_table_parses_with_defaults_and_repeats(tmp_path):
    rows = tables.validate(write(tmp_path, GOOD), "drop")
    assert [ln for ln, _ in rows] == [3, 4]          # editor line numbers, as yade-batch counts
    assert rows[1][1]["restitution"] == 0.3           # '=' resolved
    assert rows[1][1]["drop_height"] == 0.2
    assert rows[0][1]["radius"] == parameters.defaults("drop")["radius"]
    assert isinstance(rows[0][1]["seed"], int)


BAD = {
    "unknown column": ("description seed bogus\na 1 2\n", "unknown column 'bogus'"),
    "missing description": ("seed restitution\n1 0.3\n", "missing column 'description'"),
    "missing seed": ("description restitution\na 0.3\n", "missing column 'seed'"),
    "not a number": ("description seed restitution\na 1 0.3x\n", "column 'restitution' = '0.3x' is not a number"),
    "expression": ("description seed restitution\na 1 __import__('os')\n", "is not a number"),
    "out of range": ("description seed restitution\na 1 1.5\n", "outside [0.01, 1.0]"),
    "negative": ("description seed drop_height\na 1 -0.1\n", "outside [0.005, 2.0] m"),
    "not integer": ("description seed\na 1.5\n", "column 'seed' = '1.5' is not an integer"),
    "cell count": ("description seed\na 1 2\n", "3 cells but the header has 2"),
    "dangling repeat": ("description seed\na =\n", "'=' on the first data line"),
    "duplicate run": ("description seed\na 1\na 2\n", "repeats line 2"),
    "bad name": ("description seed\na/b 1\n", "not a folder-safe name"),
    "bang column": ("description seed !FOO\na 1 2\n", "only accepts"),
    "empty": ("# nothing\n", "no header line"),
    "no runs": ("description seed\n", "header but no runs"),
    # yade-batch drops every line's last character: '0.35' with no newline would run as '0.3'
    "no final newline": ("description seed restitution\na 1 0.35", "t.table:2: the last line has no newline"),
    "byte-order mark": ("\ufeffdescription seed\na 1\n", "starts with a byte-order mark"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_table_one_line(tmp_path, case):
    text, expected = BAD[case]
    p = write(tmp_path, text)
    with pytest.raises(tables.TableError) as info:
        tables.validate(p, "drop")
    problems = info.value.problems
    assert len(problems) == 1, problems
    line = problems[0]
    assert "\n" not in line and str(p) in line and expected in line


def test_out_of_range_message_names_line_column_and_range(tmp_path):
    p = write(tmp_path, "description seed restitution\nok 1 0.5\nbad 2 0\n")
    with pytest.raises(tables.TableError) as info:
        tables.validate(p, "drop")
    assert info.value.problems == [f"{p}:3: column 'restitution' = 0 is outside [0.01, 1.0] -"]


@pytest.mark.parametrize("case", ["unknown column", "out of range", "cell count"])
def test_cli_bad_table_exits_nonzero_and_writes_nothing(tmp_path, case):
    text, expected = BAD[case]
    p = write(tmp_path, text)
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "paddydem.batch", "drop", str(p), "--study", "s",
                           "--out", str(out)], capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT / "lib"), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0] and lines[0].startswith("error: ")
    assert not out.exists()


def test_unknown_scene_is_one_line(tmp_path):
    p = write(tmp_path, GOOD)
    proc = subprocess.run([sys.executable, "-m", "paddydem.batch", "nosuchscene", str(p), "--study", "s",
                           "--out", str(tmp_path / "o")], capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT / "lib"), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "unknown scene 'nosuchscene'" in proc.stderr


def test_write_roundtrip_and_no_silent_overwrite(tmp_path):
    p = tmp_path / "d.table"
    rows = [{"description": "r1", "seed": 1, "restitution": 0.1 + 0.2, "drop_height": 0.1}]
    cols = ["description", "seed", "restitution", "drop_height"]
    tables.write(p, cols, rows)
    back = tables.validate(p, "drop")[0][1]
    assert back["restitution"] == 0.1 + 0.2          # repr keeps floats exact
    tables.write(p, cols, rows)                        # identical: fine (resume)
    rows[0]["restitution"] = 0.5
    with pytest.raises(FileExistsError):
        tables.write(p, cols, rows)
    assert tables.validate(p, "drop")[0][1]["restitution"] == 0.1 + 0.2


def test_string_cells_are_quoted_tokens():
    p = parameters.Param("mode", "a", kind="str", choices=("a", "b"))
    assert tables.parse_cell("'b'", p) == "b"
    with pytest.raises(ValueError):
        tables.parse_cell("b", p)
    assert tables.format_cell("b") == "'b'"
    with pytest.raises(ValueError):
        tables.format_cell("a b")


def test_rule_across_columns_names_line_column_and_range(tmp_path):
    # a flat time step above 0.9 only with the damped rule (specs.repose.check_row)
    p = write(tmp_path, "description seed dt_factor dt_damping\nok 1 1.13 True\nbad 2 1.13 False\n"
                        "flat 3 0.5 False\n")
    with pytest.raises(tables.TableError) as info:
        tables.validate(p, "repose")
    assert len(info.value.problems) == 1
    msg = info.value.problems[0]
    assert f"{p}:3: column 'dt_factor' = 1.13 is above 0.9 without dt_damping" in msg
    assert "allowed [0.05, 0.9]" in msg
    assert len(tables.validate(write(tmp_path, "description seed dt_factor dt_damping\n"
                                               "ok 1 1.13 True\n", "g.table"), "repose")) == 1
    from paddydem import parameters
    with pytest.raises(ValueError, match="parameter 'dt_factor' = 1.0 is above 0.9"):
        parameters.validate_values("shear", {"dt_factor": 1.0})


@pytest.mark.parametrize("scene", ["repose.x", "../repose", "nosuch.scene"])
def test_a_scene_name_that_is_no_module_name_is_one_line_too(tmp_path, scene):
    p = write(tmp_path, GOOD)
    proc = subprocess.run([sys.executable, "-m", "paddydem.batch", scene, str(p), "--study", "s",
                           "--out", str(tmp_path / "o")], capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT / "lib"), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert f"unknown scene {scene!r}" in proc.stderr


def test_a_bug_inside_a_scene_spec_is_not_called_an_unknown_scene(monkeypatch):
    # a specs module whose own import fails must show its traceback, not "unknown scene"
    import importlib
    from paddydem import parameters

    def broken(name):
        raise ModuleNotFoundError("No module named 'numpyy'", name="numpyy")
    monkeypatch.setattr(importlib, "import_module", broken)
    with pytest.raises(ModuleNotFoundError) as err:
        parameters._spec("tillage")
    assert not isinstance(err.value, parameters.UnknownScene)
    monkeypatch.undo()
    with pytest.raises(parameters.UnknownScene):
        parameters._spec("nosuchscene")
