"""User journeys through ``flexdyn fem``, ``flexdyn compare`` and ``flexdyn report`` that once went wrong.

Each test stubs the expensive stage it must never reach with a function that fails the test, so a regression
shows as a failure in milliseconds rather than as a long run (or, for an unbounded mesh, an out-of-memory kill).
"""

from __future__ import annotations

import importlib
import json
import math

import numpy as np
import pytest

import flexdyn.cli.compare as cli_compare
import flexdyn.cli.fem as cli_fem
import flexdyn.fem as fe
from flexdyn.cli import main
from flexdyn.errors import InputError

fe_mesh = importlib.import_module("flexdyn.fem.mesh")  # the module: ``flexdyn.fem.mesh`` the attribute is the function


def _never(*args, **kwargs):
    raise AssertionError("this stage must not run for bad input")


@pytest.mark.parametrize("value", ["inf", "1e9", "51", "0", "-1", "nan"])
def test_fem_refuses_an_unbounded_neck_mesh_before_meshing(value, monkeypatch, capsys):
    # --elements-across-neck inf or 1e9 once went to gmsh, which ran until the kernel killed it (exit 137)
    monkeypatch.setattr(fe, "mesh", _never)
    assert main(["fem", "single-hinge-lever", "--elements-across-neck", value]) == 2
    assert f"--elements-across-neck {float(value):g}: must be a number from 1 to 50" in capsys.readouterr().err


@pytest.mark.parametrize("value", [math.inf, math.nan])
def test_mesh_refuses_a_non_finite_neck_density(value, monkeypatch):
    # checked before the geometry: the stub fails the test if the mesher gets that far with an infinite density
    monkeypatch.setattr(fe_mesh.geo, "check_meshable", _never)
    with pytest.raises(InputError, match=r"elements across the neck = (inf|nan), must be a finite number >= 1"):
        fe_mesh.mesh(None, elements_across_neck=value)


@pytest.mark.parametrize("value", ["0", "-1", "nan", "1e9"])
@pytest.mark.parametrize("command", ["compare", "report"])
def test_compare_and_report_refuse_a_bad_neck_density(command, value, monkeypatch, capsys, tmp_path):
    # it once reached the FE mesh, which failed, and the FE was listed as "not run" with exit status 0
    monkeypatch.setattr("flexdyn.compare.study.compare_mechanism", _never)
    extra = ["--out", str(tmp_path / "out")] if command == "report" else []
    assert main([command, "single-hinge-lever", "--elements-across-neck", value, *extra]) == 2
    err = capsys.readouterr().err
    assert f"--elements-across-neck {float(value):g}: must be a number from 1 to 50" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["fem", "compare", "report"])
def test_out_on_an_existing_file_is_refused_before_computing(command, monkeypatch, capsys, tmp_path):
    # the check once came after the whole computation (minutes with FE) and only then refused the folder
    monkeypatch.setattr(cli_fem, "resolve_mechanism", _never)
    monkeypatch.setattr(cli_compare, "run_comparison", _never)
    target = tmp_path / "results.txt"
    target.write_text("keep me")
    assert main([command, "single-hinge-lever", "--out", str(target)]) == 2
    captured = capsys.readouterr()
    assert f"--out {target}: exists and is not a folder" in captured.err
    assert "Traceback" not in captured.err
    assert target.read_text() == "keep me"  # the user's file is untouched


def test_fem_json_states_its_units_and_the_effective_mass_definition(capsys):
    # effective masses of 10^4 kg at the ports of a 0.1 kg bridge amplifier came with no unit and no definition
    assert main(["fem", "single-hinge-lever", "--elements-across-neck", "1", "--modes", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    # every quantity of the JSON states its unit; the run's size and cost (mass, memory, time) came later
    assert data["units"].items() >= {"frequency": "Hz", "damping_ratio": "1", "effective_mass": "kg"}.items()
    assert data["units"]["peak_memory"] == "B" and data["units"]["wall_time"] == "s"
    assert any(a.startswith("effective mass at a port: 1 / phi^2") for a in data["assumptions"])
    # independent check of the definition: the first mode is the lever (60 x 10 x 10 mm steel, x from 4.7 to
    # 64.7 mm) turning rigidly about the hinge centre, so 1 / phi_tip^2 = J / L_tip^2 with J its moment of inertia
    # about the hinge. 1e-3: the rotation centre moves a little inside the hinge and the neck has mass (5e-5 seen)
    rho, a, b, h, depth = 7850.0, 4.7e-3, 64.7e-3, 10e-3, 10e-3
    mass = rho * (b - a) * h * depth
    inertia = mass * ((a**2 + a * b + b**2) / 3 + h**2 / 12)
    assert data["modes"][0]["effective_mass"]["tip"] == pytest.approx(inertia / b**2, rel=1e-3)


@pytest.mark.parametrize("terminal", [True, False])
def test_json_runs_show_progress_on_a_terminal_stderr_only(terminal, monkeypatch, capsys):
    # with --json a 3D FE run (90 s) once showed nothing at all; progress now goes to standard error when that is
    # a terminal (TTY_COMPATIBLE is rich's switch for "treat as a terminal"), and standard output stays pure JSON
    monkeypatch.setenv("TTY_COMPATIBLE", "1" if terminal else "0")
    assert main(["fem", "single-hinge-lever", "--elements-across-neck", "1", "--modes", "1", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["modes"][0]["frequency"] > 0
    assert ("eigen-solve" in captured.err) is terminal
    assert main(["compare", "paper-lumped", "--json", "--duration", "0.2"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["modes"][0]["prb"]["frequency"] > 0
    assert ("PRB model ..." in captured.err) is terminal


def test_free_decay_mode_ignores_mesh_noise_at_the_output():
    from flexdyn.compare.study import _decayed_mode
    from flexdyn.results import ModalResult

    # the bridge amplifier's FE port motions at the output (mass-normalised, kg^-1/2): modes 1, 3 and 5 move the
    # output only by mesh asymmetry; the FE decay once ran on mode 1 (306.8 Hz against the PRB's 416 Hz mode 2),
    # a time "error" of 46 periods that was the comparison of two different modes. The decay releases the mode
    # that dominates the output (smallest effective mass 1 / phi^2): the working mode 4, never a noise mode
    phi = np.array([2.1e-5, 2.25, 7.6e-4, 15.6, 9.8e-5, 1.03])
    noisy = ModalResult(np.arange(1.0, 7.0), np.zeros(6), effective_mass={"output": 1 / phi**2})
    assert _decayed_mode(noisy, "output", "m")[0] == 3
    exact_zero = ModalResult(np.arange(1.0, 4.0), np.zeros(3), effective_mass={"output": np.array([np.inf, 11.1, 1.0])})
    assert _decayed_mode(exact_zero, "output", "m")[0] == 2  # the PRB's exact zero is an infinite mass
