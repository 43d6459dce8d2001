"""Every command that can run longer than about a second shows its stages with their times on a terminal only
(issue 13): on standard output, or with ``--json`` on standard error (standard output stays the JSON alone), and
nothing at all when that stream is not a terminal. The results do not depend on it: the JSON on a terminal is the
JSON off one.

``TTY_COMPATIBLE`` is rich's switch for "this stream is a terminal" (1) or not (0), as in
tests/test_report_speed.py. Inputs are small so that the whole file stays within a few seconds of work.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from flexdyn.cli import main


def _decay_csv(path) -> str:
    """A free decay with a known mode (120 Hz, zeta 0.01) as a CSV with a time column: what ``damping`` reads."""
    t = np.arange(2000) / 4000.0
    x = np.exp(-0.01 * 2 * np.pi * 120 * t) * np.cos(2 * np.pi * 120 * np.sqrt(1 - 0.01**2) * t)
    x += 1e-3 * np.random.default_rng(1).standard_normal(t.size)
    np.savetxt(path, np.column_stack([t, x]), delimiter=",", header="time,acc", comments="")
    return str(path)


def _lever_dxf(path) -> str:
    """A 60 x 10 lever on a 20 x 30 block joined by one circular notch (R 4.7, t 0.6 mm), in mm."""
    import ezdxf

    doc = ezdxf.new(units=4)
    points = [(-24.7, -15, 0), (-4.7, -15, 0), (-4.7, -5, -1), (4.7, -5, 0), (64.7, -5, 0), (64.7, 5, 0),
              (4.7, 5, -1), (-4.7, 5, 0), (-4.7, 15, 0), (-24.7, 15, 0)]
    doc.modelspace().add_lwpolyline(points, format="xyb", close=True)
    doc.saveas(path)
    return str(path)


#: Each command: its arguments (``{out}`` a fresh path per run, ``{tmp}`` the test's folder) and the stages it shows.
CASES = {
    "check": (["check", "lever-1-3"], ["load and validate lever-1-3: "]),
    "analyze": (["analyze", "single-hinge-lever"], ["load single-hinge-lever: ", "PRB analysis: "]),
    "simulate": (["simulate", "single-hinge-lever", "--excite", "step:tip:1 N", "--samples", "201"],
                 ["PRB model: ", "linear response (201 samples): "]),
    "hinge": (["hinge", "circular", "--R", "2 mm", "--t", "0.3 mm", "--b", "10 mm", "--E", "205 GPa",
               "--model", "fe-plane-stress"], ["FE hinge model of the circular hinge (plane-stress): "]),
    "export": (["export", "single-hinge-lever", "--format", "dxf", "--out", "{out}.dxf"],
               ["load single-hinge-lever: ", "DXF outline (ezdxf) of single-hinge-lever: "]),
    "import": (["import", "{tmp}/lever.dxf", "--thickness", "10mm", "--material", "AISI 1045", "--no-figure",
                "--out", "{out}.toml"], ["read lever.dxf, recognise its hinges and bodies: ", "description file: "]),
    "optimize": (["optimize", "single-hinge-lever", "--vary", "t=0.3 mm:1 mm", "--objective", "max stroke",
                  "--constraint", "f1 >= 60 Hz", "--no-fem"],
                 ["PRB model of the start design: ", "SLSQP iteration 1 (start: stroke = ", "SLSQP iteration 2 ("]),
    "update": (["update", "single-hinge-lever", "--measured", "f1=70 Hz +- 0.1 Hz", "--vary", "t"],
               ["least squares, evaluation 1: ", "least squares, evaluation 2 (best sum of squares ",
                "Jacobian and covariance at the solution: "]),
    "damping": (["damping", "{tmp}/decay.csv", "--modes", "1"], ["read records: ", "decay.csv[acc]: ",
                                                                  "summary: "]),
}

#: A finished stage as the clock prints it: ``  name: 1.23 s`` on a line of its own (after the terminal's control
#: codes that hide the cursor while the status line runs).
STAGE_LINE = re.compile(r"^(?:\x1b\[[^a-zA-Z]*[a-zA-Z])*  \S.*: \d+\.\d\d s$", re.MULTILINE)

#: Entries of the JSON that name the files a run wrote (a fresh path per run) or where a result came from (an FE
#: hinge "computed" on the first run, from the "cache" on the next), left out of the comparison.
_PATHS = ("file", "written", "files", "source", "record")


def _stripped(data):
    """``data`` without the paths of the files written or read, which differ between runs by design."""
    if isinstance(data, dict):
        return {k: _stripped(v) for k, v in data.items() if k not in _PATHS}
    if isinstance(data, list):
        return [_stripped(v) for v in data]
    return data


@pytest.mark.parametrize("command", list(CASES))
def test_stages_with_times_on_a_terminal_only(command, tmp_path, monkeypatch, capsys):
    arguments, stages = CASES[command]
    _decay_csv(tmp_path / "decay.csv")
    _lever_dxf(tmp_path / "lever.dxf")
    runs = iter(range(4))

    def run(terminal: bool, *extra: str):
        monkeypatch.setenv("TTY_COMPATIBLE", "1" if terminal else "0")
        out = tmp_path / f"run{next(runs)}"
        args = [a.format(out=out, tmp=tmp_path) for a in arguments]
        assert main([*args, *extra]) == 0, capsys.readouterr()
        return capsys.readouterr()

    for terminal in (True, False):
        shown = run(terminal).out
        # each stage and its time ("name: 0.12 s") on a terminal; not one of them anywhere else
        assert all(stage in shown for stage in stages) is terminal, shown
        assert bool(STAGE_LINE.search(shown)) is terminal
    with_json = {terminal: run(terminal, "--json") for terminal in (True, False)}
    for terminal, captured in with_json.items():
        # standard output is the JSON alone; the stages on standard error, and only on a terminal
        data = json.loads(captured.out)
        assert not STAGE_LINE.search(captured.out)
        assert all(stage in captured.err for stage in stages) is terminal, captured.err
        assert (captured.err == "") is not terminal
    # the same results whether progress is shown or not
    assert _stripped(json.loads(with_json[True].out)) == _stripped(json.loads(with_json[False].out))
    assert data  # a JSON that says something
