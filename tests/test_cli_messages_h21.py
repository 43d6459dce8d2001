"""Five messages a new user found wrong or confusing (H21 findings 8, 9, 11, 12 and the closed pipe of 13).

1. ``[parameters]`` written before the top-level keys: TOML puts every later key into that table, so
   ``material = "Al 7075-T6"`` became a parameter; one message names the key and the fix (same for any table).
2. A coordinate written as text without a unit (``at = ["3.1", 0]`` in an inch file) was read as 3.1 m while the
   bare 0 beside it was inches: refused, naming the file's length_unit and both ways to write it.
3. compare's neck-stress table printed "4.025e+04 kPa" for 40.25 MPa: MPa from 1 MPa up, kPa below, plain numbers.
4. ``flexdyn damping`` on a CSV without a time column said "give fs ... (on the command line: give --fs ...)": now
   the flag once, and the file-header alternative, in CLI words; both pieces of advice are followed here and work.
5. ``flexdyn check FILE | head -1`` exited 1 (flexdyn's "internal error" status) when the reader closed the pipe:
   now 0, quietly.

References: the files as the user wrote them (in /tmp/h21 during the session, inlined here); the inch is 0.0254 m by
definition; a guided leaf's bending stress 6 M / (b t^2) by hand; a synthetic decay of known frequency.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import types

import numpy as np
import pytest

from flexdyn.cli import compare, main
from flexdyn.mechanism import loads

# The user's parallelogram (bad-param-order.toml, shortened to one leaf): [parameters] opens the file, so the
# material line below it belongs to the table.
PARAMS_FIRST = """name = "Leaf parallelogram"
length_unit = "mm"
[parameters]
t = "0.5 mm"
l = "4 mm"
material = "Al 7075-T6"
[plate]
thickness = "6 mm"
[[body]]
name = "ground"
fixed = true
outline = [[-30, -10], [30, -10], [30, 0], [-30, 0]]
[[body]]
name = "linkL"
outline = [[-22, 4], [-18, 4], [-18, 36], [-22, 36]]
[[hinge]]
name = "A1"
between = ["ground", "linkL"]
at = [-20, 2]
axis = "90 deg"
profile = { type = "leaf", l = "l", t = "t" }
"""

# The same file with the table where it belongs: it loads (so the refusal above is about the order alone).
PARAMS_LAST = PARAMS_FIRST.replace('[parameters]\nt = "0.5 mm"\nl = "4 mm"\nmaterial = "Al 7075-T6"\n',
                                   'material = "Al 7075-T6"\n') + '[parameters]\nt = "0.5 mm"\nl = "4 mm"\n'

# The user's inch lever (bad/strco.toml): the port's x is text without a unit.
INCH_LEVER = """# a lever drawn in inches
name = "Inch lever"
length_unit = "in"
material = "AISI 1045"
[plate]
thickness = "0.25 in"
[[body]]
name = "ground"
fixed = true
outline = [[-1, -0.6], [-0.1, -0.6], [-0.1, 0.6], [-1, 0.6]]
[[body]]
name = "arm"
outline = [[0.1, -0.2], [3.1, -0.2], [3.1, 0.2], [0.1, 0.2]]
[[hinge]]
name = "h"
between = ["ground", "arm"]
at = [0, 0]
profile = { type = "circular", R = "0.1 in", t = "0.02 in" }
[[port]]
name = "tip"
body = "arm"
at = ["3.1", 0]
direction = "90 deg"
"""

MISPLACED = ("is a top-level key, but it sits in", "in TOML every key after a [table] header belongs to that table")


def _check(tmp_path, text: str, capsys, name: str = "m.toml") -> tuple[int, str]:
    path = tmp_path / name
    path.write_text(text)
    status = main(["check", str(path)])
    return status, capsys.readouterr().err


def test_parameters_before_the_top_level_keys(tmp_path, capsys):
    status, err = _check(tmp_path, PARAMS_FIRST, capsys)
    assert status == 2 and err.count("\n") == 1, err  # one line
    assert "'material' is a top-level key, but it sits in [parameters]" in err
    assert all(words in err for words in MISPLACED) and "move [parameters] below the top-level keys" in err
    assert "'Al' is neither" not in err and "Traceback" not in err
    assert _check(tmp_path, PARAMS_LAST, capsys)[0] == 0


@pytest.mark.parametrize(("text", "expected"), [
    # [plate] first: material and hinge_model join it (they are not keys of [plate])
    ('length_unit = "mm"\n[plate]\nthickness = "6 mm"\nmaterial = "Al 7075-T6"\nhinge_model = "compliance"\n',
     ["'material' is a top-level key, but it sits in [plate]", "'hinge_model' is a top-level key, but it sits in "
      "[plate]", "move [plate] below"]),
    # after the last [[port]]: length_unit belongs to that port
    (INCH_LEVER.replace('at = ["3.1", 0]', "at = [3.1, 0]").replace('length_unit = "in"\n', "")
     + 'length_unit = "in"\n', ["'length_unit' is a top-level key, but it sits in [[port]] #1",
                                "move [[port]] below"]),
])
def test_top_level_keys_in_other_tables(tmp_path, capsys, text, expected):
    status, err = _check(tmp_path, text, capsys)
    assert status == 2 and all(e in err for e in expected), err
    assert "unknown key" not in err and "is required" not in err  # the one cause, not its consequences


def test_a_key_that_the_table_has_is_not_misplaced(tmp_path, capsys):
    # name is both a top-level key and a key of every [[body]]: the bodies' names stay theirs
    status, err = _check(tmp_path, INCH_LEVER.replace('at = ["3.1", 0]', "at = [3.1, 0]"), capsys)
    assert status == 0, err


def test_a_coordinate_as_text_without_a_unit(tmp_path, capsys):
    status, err = _check(tmp_path, INCH_LEVER, capsys)
    assert status == 2 and err.count("\n") == 1, err
    assert ("at[0] = '3.1' is text without a unit: a bare number is in the file's length_unit (in): write 3.1 "
            "without quotes, or '3.1 in'") in err
    # Both fixes the message offers put the port at 3.1 in = 0.07874 m (the inch is 0.0254 m by definition).
    for fixed in ("at = [3.1, 0]", 'at = ["3.1 in", 0]'):
        mech = loads(INCH_LEVER.replace('at = ["3.1", 0]', fixed))
        tip = next(p for p in mech.ports if p.name == "tip")
        assert tip.at[0] == pytest.approx(3.1 * 0.0254, rel=1e-12)  # exact up to float round-off


@pytest.mark.parametrize(("old", "new", "field"), [
    ("[0.1, -0.2], [3.1, -0.2]", '[0.1, -0.2], ["3.1", -0.2]', "outline vertex 2[0] = '3.1'"),
    ("at = [3.1, 0]\ndirection", 'at = [3.1, "0"]\ndirection', "at[1] = '0'"),
    ("[[port]]", '[[point_mass]]\nname = "screw"\nbody = "arm"\nat = ["2", 0]\nmass = "3 g"\n[[port]]',
     "at[0] = '2'"),
    ("[[hinge]]", 'holes = [{ center = [2, 0], radius = "0.05" }]\n[[hinge]]', "radius = '0.05'"),
])
def test_other_lengths_as_text_without_a_unit(tmp_path, capsys, old, new, field):
    text = INCH_LEVER.replace('at = ["3.1", 0]', "at = [3.1, 0]").replace(old, new, 1)
    status, err = _check(tmp_path, text, capsys)
    assert status == 2 and field in err and "is text without a unit" in err and "(in)" in err, err


def test_a_parameter_in_a_coordinate_is_not_text_without_a_unit(tmp_path, capsys):
    text = INCH_LEVER.replace('at = ["3.1", 0]', 'at = ["L", 0]') + '[parameters]\nL = "3.1 in"\n'
    status, err = _check(tmp_path, text, capsys)
    assert status == 0, err


def _statics(pa: float) -> types.SimpleNamespace:
    """A compare result whose PRB, FE and closed-form neck stresses are all ``pa`` Pa."""
    neck = {"A1": {"von_mises": pa, "principal": pa, "closed_form": pa, "kt": 1.0, "singular": False}}
    source = {"port_stiffness": {}, "amplification": {}, "stroke": {}, "hinge_stresses": {"A1": pa}}
    return types.SimpleNamespace(details={"statics": {"sources": {"prb": source, "fem": source},
                                                      "load": {"port": "edge", "force": 1}, "neck": neck}})


@pytest.mark.parametrize(("pa", "unit", "shown"), [
    # a guided leaf (b 6 mm, t 0.5 mm) whose link is 36 mm: M = F L / 4 = 9 mN m per leaf for 1 N,
    # sigma = 6 M / (b t^2) = 36 MPa
    (6 * (1.0 * 0.036 / 4) / (6e-3 * 0.5e-3**2), "MPa", "36.00"),
    (40.25e6, "MPa", "40.25"),
    (512.3e3, "kPa", "512.3"),  # below 1 MPa: kPa
])
def test_compare_stress_table_unit(capsys, pa, unit, shown):
    compare.print_statics(_statics(pa))
    out = capsys.readouterr().out
    title = next(line for line in out.splitlines() if "Peak stress per neck" in line)
    assert title.strip().endswith(f"({unit})"), title
    assert out.count(f" {shown}") == 4 and "e+" not in out and "e-" not in out, out  # PRB, FE x2, closed form


def test_damping_without_a_rate_says_what_to_do(tmp_path, capsys):
    fs, f, zeta = 25600.0, 800.0, 0.01  # a synthetic decay: f_d = f sqrt(1 - zeta^2)
    t = np.arange(2000) / fs
    x = np.exp(-zeta * 2 * np.pi * f * t) * np.sin(2 * np.pi * f * np.sqrt(1 - zeta**2) * t)
    path = tmp_path / "two_nt.csv"
    np.savetxt(path, x[:, None], header="acc [m/s^2]", comments="")
    assert main(["damping", str(path)]) == 2
    err = capsys.readouterr().err
    assert "give --fs 25600 (Hz, or '25.6 kHz'), or in a text file a comment line '# fs = 25.6 kHz'" in err, err
    assert err.count("--fs") == 1 and "on the command line" not in err and "give fs" not in err
    # The header line the message offers gives the decay's frequency and damping (0.1 % and 1 %: a noise-free
    # record of 62 periods, fitted to far better than that).
    header = tmp_path / "with_header.csv"
    header.write_text("# fs = 25.6 kHz\n" + path.read_text())
    assert main(["damping", str(header), "--json"]) == 0  # (--fs 25600: test_cli_journeys_damping.py)
    mode = json.loads(capsys.readouterr().out)["records"][0]["modes"][0]
    assert mode["frequency"] == pytest.approx(f * np.sqrt(1 - zeta**2), rel=1e-3)
    assert mode["damping_ratio"] == pytest.approx(zeta, rel=1e-2)


@pytest.mark.parametrize("reader", ["head -1", "true"])
def test_a_reader_that_closes_the_pipe(tmp_path, reader):
    path = tmp_path / "lever.toml"
    path.write_text(INCH_LEVER.replace('at = ["3.1", 0]', "at = [3.1, 0]"))
    flexdyn = f"'{sys.executable}' -c 'import sys; from flexdyn.cli import main; sys.exit(main())'"
    # "true" reads nothing and exits at once, long before Python has started: flexdyn's first write meets a
    # closed pipe (head -1 closes it after the first line, if flexdyn writes more in a later call)
    done = subprocess.run(["bash", "-c", f"set -o pipefail; {flexdyn} check '{path}' | {reader}"],
                          capture_output=True, text=True, timeout=60, env={**os.environ, "COLUMNS": "500"})
    assert done.returncode == 0 and done.stderr == "", done.stderr
    if reader == "head -1":
        assert done.stdout == f"Inch lever ({path}): valid\n"
