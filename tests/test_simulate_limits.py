"""``flexdyn simulate``'s limits: a linkage whose rigid links lock at finite rotation is refused before the
large-rotation integration (it ground for 6 min 37 s), an integration whose step collapses stops on a budget, and
a response beyond the hinges' strength says so (a new user's findings)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import flexdyn as fd
from flexdyn import prb
from flexdyn.cli import main
from flexdyn.prb.nonlinear import NonlinearPRB, mobility, simulate_nonlinear
from flexdyn.prb.simulation import simulate_ports

MECHANISMS = Path(__file__).parent / "mechanisms"
LOCKED = MECHANISMS / "double-parallelogram-locked.toml"   # a stage guided by a parallelogram below and one above
THREE = MECHANISMS / "parallelogram-three-links.toml"      # a parallelogram with a third parallel link
ARM = MECHANISMS / "double-parallelogram-arm.toml"      # the same with an arm hinged to the stage
SINGLE = MECHANISMS / "leaf-parallelogram.toml"            # four leaves l 4 mm, t 0.5 mm, b 6 mm; links 36 mm


def _model(path):
    return prb.build(fd.load(str(path)))


def _projected_travel(path, s: float) -> float:
    """Port travel after projecting a first-order motion of size ``s`` (m at the port) onto the exact joints,
    over ``s``: ~1 when the links can move that far, ~0 when the joints only close at the drawn configuration."""
    model = _model(path)
    system = NonlinearPRB(model)
    v = model.basis[:, 0] * s / model.ports["edge"][0]      # one PRB coordinate: s at the port to first order
    dq, _ = system.consistent_state(v, np.zeros_like(v), iterations=200)
    return system.port_readings(dq, np.zeros_like(dq), np.zeros_like(dq), "edge")[0] / s


def test_the_stage_guided_from_both_sides_locks_and_is_refused_before_integrating():
    model = _model(LOCKED)
    links = mobility(NonlinearPRB(model))
    # 5 moving bodies (15 coordinates), 8 joints (16 rows), one first-order motion: 16 - (15 - 1) redundant rows.
    assert (links.constraints, links.redundant, links.first_order, links.locked) == (16, 2, 1, True)
    # Independent: the exact joints admit no finite motion, so projecting a 1 mm first-order motion onto them
    # comes back to the drawn configuration (Gauss-Newton, least change); the free parallelogram keeps it all.
    assert abs(_projected_travel(LOCKED, 1e-3)) < 0.05
    assert _projected_travel(SINGLE, 1e-3) == pytest.approx(1.0, abs=0.01)
    # Refused before any integration: with a budget of one evaluation the message is the refusal, not the budget.
    with pytest.raises(fd.InputError, match=r"over-constrained .* 2 of its joints' 16 constraints are redundant"
                                            r".*use the linear response") as err:
        simulate_nonlinear(model, [prb.Excitation("step", "edge", 12.0)], np.linspace(0, 0.05, 11),
                           max_evaluations=1)
    assert err.value.parameter == "model"


def test_a_locked_part_driven_by_a_free_one_is_refused_too():
    # The arm turns on its own hinge (a compatible motion), the stage cannot: the arm's inertia drives the stage
    # at second order, so the integration stalled (50 000 evaluations in 0.4 ms of 10 ms before the check).
    links = mobility(NonlinearPRB(_model(ARM)))
    assert (links.redundant, links.first_order, links.locked, links.binds) == (2, 2, False, True)
    assert links.lock_measure < 1e-9      # the arm's rotation alone: second-order compatible to round-off
    with pytest.raises(fd.InputError, match=r"some of its 2 first-order motions break a joint") as err:
        simulate_nonlinear(_model(ARM), [prb.Excitation("step", "tip", 1.0)], np.linspace(0, 0.01, 11),
                           max_evaluations=1)
    assert err.value.parameter == "model"


def test_the_command_refuses_the_locked_stage_in_one_line_with_exit_2(capsys):
    assert main(["simulate", str(LOCKED), "--excite", "step:edge:12 N", "--duration", "0.05 s",
                 "--nonlinear"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("flexdyn: error: ") and "\n" not in err
    assert "over-constrained for the large-rotation rigid-link PRB" in err


def test_a_third_parallel_link_is_redundant_but_moves_with_a_warning():
    model = _model(THREE)
    links = mobility(NonlinearPRB(model))
    assert (links.redundant, links.locked, links.binds) == (1, False, False)
    assert _projected_travel(THREE, 1e-3) == pytest.approx(1.0, abs=0.01)
    # 0.1 N: rotations ~1e-3 rad, so the large-rotation response is the linear one to ~0.1 % (second order);
    # 1 % leaves room for the integrator and is far below a locked response (100 %).
    run = simulate_ports(model, [prb.Excitation("step", "edge", 0.1)], 0.01, 201, nonlinear=True)
    assert run.nonlinear_vs_linear()["edge"] < 0.01
    # The large-rotation stresses (peak rotation x static stress per radian) match the linear ones to the same 1 %.
    for h, stress in run.hinge_stresses["linear"].items():
        assert run.hinge_stresses["nonlinear"][h] == pytest.approx(stress, rel=0.01)
    assert any("1 of the joints' 12 constraints are redundant" in w for w in run.warnings)


def test_the_single_parallelogram_still_runs_without_a_redundancy_warning():
    model = _model(SINGLE)
    assert mobility(NonlinearPRB(model)).redundant == 0
    # Half a period of the 12 N step (f1 116.75 Hz): the peak at 6.9 mm, a rotation of 0.19 rad of the links.
    run = simulate_ports(model, [prb.Excitation("step", "edge", 12.0)], 0.0045, 101, nonlinear=True)
    assert not any("redundant" in w for w in run.warnings)
    difference = run.nonlinear_vs_linear()["edge"]
    # 5.8 % over 0.05 s (the user's run); over the first half period the large-rotation response is already
    # off the linear one by a few percent (0.19 rad), never by the 100 % of a locked model.
    assert 0.001 < difference < 0.15


def test_the_budget_stops_a_long_integration_with_a_message():
    with pytest.raises(fd.InputError, match=r"stopped at t = .* after 200 evaluations") as err:
        simulate_nonlinear(_model(SINGLE), [prb.Excitation("step", "edge", 12.0)], np.linspace(0, 0.05, 11),
                           max_evaluations=200)
    assert err.value.parameter == "max_evaluations"


# Stress per unit load at the stage's port of each leaf, by hand: the leaf carries the moment F L / 4 at its
# centre (four springs K on links L = 36 mm) and the shear F / 2, so F (L + l) / 4 at its root (l = 4 mm); the
# axial force from the moment of F about the links' midspan, F (50 - 20) mm / (2 x 20 mm); b = 6 mm, t = 0.5 mm.
_L, _LEAF, _B, _T = 36e-3, 4e-3, 6e-3, 0.5e-3
SIGMA_PER_N = 6 * (_L + _LEAF) / 4 / (_B * _T**2) + (30e-3 / 40e-3) / (_B * _T)   # 40.25 MPa/N
YIELD = 503e6   # Al 7075-T6


def test_hand_stress_per_newton():
    assert SIGMA_PER_N == pytest.approx(40.25e6, rel=1e-12)


@pytest.mark.parametrize("force, warned", [(12.0, ("allowable", "yield")), (4.0, ("allowable",)), (1.0, ())])
def test_peak_hinge_stress_of_a_step_and_its_warnings(force, warned):
    run = simulate_ports(_model(SINGLE), [prb.Excitation("step", "edge", force)], samples=4001)
    # An undamped step peaks at twice the static deflection, so each leaf at 2 F sigma_1; the output times
    # (4001 over 20 periods, 200 per period) catch the peak to 1 - cos(pi / 200) = 1.2e-4.
    for stress in run.hinge_stresses["linear"].values():
        assert stress == pytest.approx(2 * force * SIGMA_PER_N, rel=2e-4)
    assert set(run.hinge_stresses) == {"linear"} and set(run.hinge_stresses["linear"]) == {"A1", "A2", "B1", "B2"}
    assert run.stress_limits == {"yield": YIELD, "allowable": YIELD / 2, "safety_factor": 2.0}
    stress_warnings = [w for w in run.warnings if "peak hinge stress" in w]
    assert len(stress_warnings) == len(warned)
    if "yield" in warned:
        assert "966 MPa" in stress_warnings[1]
        assert "the linear model no longer applies" in stress_warnings[1]
    data = json.loads(json.dumps(run.to_dict()))
    assert data["hinge_stresses"]["linear"]["A1"] == pytest.approx(2 * force * SIGMA_PER_N, rel=2e-4)
    assert data["stress_limits"]["allowable"] == YIELD / 2


def test_the_command_takes_the_safety_factor_and_refuses_one_below_1(capsys):
    # a 2 N step: 2 x 2 N x 40.25 MPa/N = 161 MPa, under yield / 2 (251.5 MPa) and over yield / 4 (125.75 MPa)
    for factor, warns in (("2", False), ("4", True)):
        assert main(["simulate", str(SINGLE), "--excite", "step:edge:2 N", "--safety-factor", factor, "--json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["stress_limits"] == {"yield": YIELD, "allowable": YIELD / float(factor),
                                         "safety_factor": float(factor)}
        assert any("above the allowable" in w for w in data["warnings"]) is warns
    for bad in ("0.5", "nan"):
        assert main(["simulate", str(SINGLE), "--excite", "step:edge:2 N", "--safety-factor", bad]) == 2
        assert f"--safety-factor {bad}: must be a finite number >= 1" in capsys.readouterr().err
