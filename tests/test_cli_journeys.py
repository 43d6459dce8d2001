"""User journeys through the finished commands: bad input gets one clear message and exit status 2, results
carry their units. Each test here failed before the fix it guards (traceback, silent wrong answer or missing unit).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.errors import InputError


def _error(capsys, argv) -> str:
    """Run a command that must fail as a user error: status 2, one message, no traceback."""
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return captured.err


def _json(capsys, argv) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


# ------------------------------------------------------------------------------------------------ analyze


@pytest.mark.parametrize("value", ["inf", "nan", "0.5", "0", "-1"])
def test_analyze_safety_factor_must_be_finite_and_at_least_one(capsys, value):
    # inf used to end in ZeroDivisionError (allowable stress 0); below 1 the allowable exceeds the yield strength.
    err = _error(capsys, ["analyze", "single-hinge-lever", "--safety-factor", value])
    assert "--safety-factor" in err and ">= 1" in err


def test_static_api_rejects_infinite_safety_factor():
    from flexdyn import prb
    from flexdyn.mechanism import load

    model = prb.build(load("single-hinge-lever"))
    with pytest.raises(InputError, match="safety factor = inf"):
        prb.static(model, safety_factor=float("inf"))


def test_analyze_tables_print_units(capsys):
    assert main(["analyze", "single-hinge-lever"]) == 0
    out = capsys.readouterr().out
    # K_i, its ratio and the contributions used to be bare numbers.
    assert "18.961 N m/rad" in out
    assert "1 rad/rad" in out
    assert "contribution (N m/rad)" in out and "contribution (kg m^2)" in out


def test_analyze_states_when_hinge_model_option_is_ignored(capsys):
    data = _json(capsys, ["analyze", "paper-lumped", "--hinge-model", "compliance", "--json"])
    assert data["hinge_model"] == "lumped"
    assert any("--hinge-model compliance does not apply" in a for a in data["assumptions"])


# ----------------------------------------------------------------------------------------------- simulate


def test_simulate_excitation_descriptions_carry_units(capsys):
    data = _json(capsys, ["simulate", "paper-lumped", "--excite", "step:theta_1:1 N m:1 ms",
                          "--excite", "initial-displacement:theta_1:1 deg", "--samples", "50", "--json"])
    assert data["excitations"] == ["step 1 N m from 0.001 s at 'theta_1'",
                                   "initial displacement 0.0174533 rad at 'theta_1'"]
    data = _json(capsys, ["simulate", "single-hinge-lever", "--excite", "pulse:tip:2 N:1 ms",
                          "--excite", "initial-velocity:tip:1 mm/s", "--samples", "400", "--json"])
    assert data["excitations"] == ["pulse 2 N for 0.001 s at 'tip'", "initial velocity 0.001 m/s at 'tip'"]
    assert data["warnings"] == []


def test_simulate_excitation_after_the_end_is_an_error(capsys):
    # A step at 5 s in a 0.24 s run (20 periods of 82 Hz) used to give an all-zero response and status 0.
    err = _error(capsys, ["simulate", "single-hinge-lever", "--excite", "step:tip:1 N:5 s", "--samples", "50"])
    assert "'step:tip:1 N:5 s'" in err and "starts at 5 s" in err and "--duration" in err


def test_simulate_signal_after_the_end_is_an_error(tmp_path, capsys):
    path = tmp_path / "late.csv"
    path.write_text("time,force\n10,0\n11,1\n")
    err = _error(capsys, ["simulate", "single-hinge-lever", "--excite", f"file:tip:{path}", "--samples", "50"])
    assert "starts at 10 s" in err


def test_simulate_huge_sample_count_is_a_user_error(capsys):
    # 10^9 samples used to end in numpy's MemoryError traceback.
    err = _error(capsys, ["simulate", "single-hinge-lever", "--excite", "step:tip:1 N",
                          "--samples", "1000000000"])
    assert "--samples 1000000000" in err and "at most" in err


def test_simulate_warns_when_sampling_misses_the_peaks(capsys):
    # 4001 samples over 1e6 s: one output per 250 s for a 12 ms period; the printed max |x| is then the static
    # deflection 1 N / 4529.5 N/m instead of twice it, so the result must say so.
    data = _json(capsys, ["simulate", "single-hinge-lever", "--excite", "step:tip:1 N", "--duration", "1e6 s",
                          "--json"])
    assert len(data["warnings"]) == 1 and "tenth of the first period" in data["warnings"][0]
    data = _json(capsys, ["simulate", "single-hinge-lever", "--excite", "harmonic:tip:1 N:1 MHz",
                          "--samples", "200", "--json"])
    assert any("fewer than 4 samples per period" in w for w in data["warnings"])


def test_simulate_binary_signal_file_is_a_user_error(tmp_path, capsys):
    path = tmp_path / "signal.csv"
    path.write_bytes(b"\x00\xff\xfe\x00")
    err = _error(capsys, ["simulate", "single-hinge-lever", "--excite", f"file:tip:{path}"])
    assert str(path) in err and "UTF-8" in err


@pytest.mark.parametrize(("text", "rule"), [("0,0\nnan,1\n", "sample 2 is not a finite number"),
                                            ("0,0\n1,inf\n", "sample 2 is not a finite number"),
                                            ("0,0\n0,1\n", "times must increase strictly; sample 2")])
def test_simulate_bad_signal_samples_name_the_file(tmp_path, capsys, text, rule):
    # The messages used to name only the port, and a nan time was reported as "must increase".
    path = tmp_path / "signal.csv"
    path.write_text(text)
    err = _error(capsys, ["simulate", "single-hinge-lever", "--excite", f"file:tip:{path}"])
    assert f"signal file {path}" in err and rule in err


def test_sampled_signal_check_reports_nan_before_ordering():
    from flexdyn.prb import Excitation

    with pytest.raises(InputError, match="finite"):
        Excitation("signal", "tip", samples=(np.array([0.0, np.nan]), np.array([0.0, 1.0])))


# ------------------------------------------------------------------------------------- hinge, check, examples


def test_hinge_warns_when_the_neck_is_not_a_slender_beam(capsys):
    # A leaf 5 mm long and 50 mm thick used to be reported with beam-theory stiffness and no caveat.
    data = _json(capsys, ["hinge", "leaf", "--l", "5 mm", "--t", "50 mm", "--b", "10 mm", "--E", "205 GPa",
                          "--json"])
    assert any(a.startswith("warning: not a slender beam") and "10 times" in a for a in data["assumptions"])
    data = _json(capsys, ["hinge", "circular", "--R", "4.7 mm", "--t", "0.6 mm", "--b", "10 mm", "--E", "205 GPa",
                          "--json"])
    assert not any("slender" in a for a in data["assumptions"])


@pytest.mark.parametrize(("edit", "expected"), [
    (("fixed = true", 'fixed = "yes"'), 'fixed = "yes", expected true or false'),
    (('between = ["ground", "lever"]', 'between = "ground"'), 'between = "ground", expected the names of two'),
    (("modal = [0.0088]", 'modal = "0.0088"'), 'modal = "0.0088", expected a list of damping ratios'),
])
def test_check_shows_a_misplaced_string_quoted(tmp_path, capsys, edit, expected):
    # "fixed = yes" read as if the user had written a bare word; the file has the string "yes".
    from flexdyn.mechanism import example_path

    text = example_path("single-hinge-lever").read_text()
    assert edit[0] in text
    path = tmp_path / "m.toml"
    path.write_text(text.replace(edit[0], edit[1], 1))
    err = _error(capsys, ["check", str(path)])
    assert f"{path}:" in err and expected in err


def test_examples_json(capsys):
    from flexdyn.mechanism import EXAMPLES

    data = _json(capsys, ["examples", "--json"])
    assert [e["name"] for e in data] == list(EXAMPLES)
    assert all(e["file"].endswith(".toml") and e["title"] for e in data)


# ------------------------------------------------------------------------------------------------ nonlinear


def test_nonlinear_bridge_steps_are_not_limited_by_round_off(monkeypatch):
    # With the velocity tolerance equal to the position tolerance (1e-14), the step control of the bridge
    # amplifier (7 kHz actuator mode) chased round-off: 4472 evaluations for 0.2 ms, and `flexdyn simulate
    # bridge-amplifier --nonlinear` ran for half an hour. The max-step bound alone needs about 230.
    import scipy.integrate

    from flexdyn import prb
    from flexdyn.mechanism import load

    model = prb.build(load("bridge-amplifier"))
    calls = []
    original = scipy.integrate.solve_ivp

    def counting(*args, **kwargs):
        solution = original(*args, **kwargs)
        calls.append(solution.nfev)
        return solution

    monkeypatch.setattr(scipy.integrate, "solve_ivp", counting)
    excitations = [prb.Excitation("step", p, 0.1) for p in ("push-left", "push-right")]
    t = np.linspace(0.0, 2e-4, 21)
    nonlinear = prb.simulate_nonlinear(model, excitations, t)
    linear = prb.response(model, excitations, t)
    assert sum(calls) < 1000
    # 0.1 N moves the output by about 50 nm, 3e-5 of the arms' 1.5 mm offset: the geometric nonlinearity is of
    # that relative order (it scales with the load: 0.05 % at 1 N, 0.5 % at 10 N), so 2e-4 bounds the
    # integration error as well.
    peak = np.abs(linear.displacement["output"]).max()
    assert np.abs(nonlinear.displacement["output"] - linear.displacement["output"]).max() < 2e-4 * peak


# ------------------------------------------------------------------------------------------- hinge library


def test_hinge_arrays_that_do_not_broadcast_get_an_input_error():
    # Used to surface as numpy's "shape mismatch ... arg 0 with shape (3,) and arg 2 with shape (2,)".
    from flexdyn.hinges import compliance, make_profile, stiffness

    p = make_profile("circular", R=np.array([4.7e-3, 5e-3]), t=np.array([[0.6e-3], [0.5e-3], [0.4e-3]]))
    with pytest.raises(InputError, match=r"do not broadcast.*geometry \(3, 2\), E \(3,\)"):
        stiffness(p, E=np.array([205e9, 70e9, 1e9]), b=10e-3)
    with pytest.raises(InputError, match=r"b \(4,\)"):
        compliance(p, E=205e9, b=np.full(4, 10e-3))
    # What does broadcast still works, column by column: E along the last axis.
    K = stiffness(p, E=np.array([205e9, 70e9]), b=10e-3, model="lobontiu")
    assert K[0, 0] == pytest.approx(18.96099, rel=1e-6)  # the seed paper's hinge (hinges.md check value)


def test_max_stress_rejects_a_non_finite_moment():
    # NaN in used to give NaN out, silently.
    from flexdyn.hinges import make_profile, max_stress

    p = make_profile("circular", R=4.7e-3, t=0.6e-3)
    with pytest.raises(InputError, match="moment"):
        max_stress(p, b=10e-3, moment=np.nan)
    with pytest.raises(InputError, match="b = "):
        max_stress(p, b=np.inf, moment=0.1)


_CLAMPED_CLAMPED = """
name = "lever clamped at both ends"
material = "AISI 1045"
hinge_model = "compliance"
[plate]
thickness = "10 mm"
[[body]]
name = "ground"
fixed = true
outline = [[-24.7, -15], [-4.7, -15], [-4.7, 15], [-24.7, 15]]
[[body]]
name = "ground2"
fixed = true
outline = [[74.1, -15], [94.1, -15], [94.1, 15], [74.1, 15]]
[[body]]
name = "lever"
outline = [[4.7, -5], [64.7, -5], [64.7, 5], [4.7, 5]]
[[hinge]]
name = "H1"
between = ["ground", "lever"]
at = [0, 0]
profile = { type = "circular", R = "4.7 mm", t = "0.6 mm" }
[[hinge]]
name = "H2"
between = ["lever", "ground2"]
at = [69.4, 0]
profile = { type = "circular", R = "4.7 mm", t = "0.6 mm" }
[[port]]
name = "mid"
body = "lever"
at = [34.7, 0]
direction = [0, 1]
"""


def test_compliance_stroke_of_an_s_bent_hinge_uses_the_stress_along_the_hinge():
    # A lever clamped through a hinge at each end and pushed at its middle translates without turning: each
    # hinge bends in an S, with zero moment at the neck centre. The stroke used to come from the neck-centre
    # stress alone: 2.1 mm, a force of 79 kN. Independent check: by symmetry each hinge carries F/2 and the
    # moment M(x) = (F/2) x about its neck centre, so the peak nominal stress is (F/2) max_x 6 |x| / (b h(x)^2),
    # maximised here continuously (the code samples 201 points).
    import scipy.optimize

    from flexdyn import prb
    from flexdyn.hinges import make_profile
    from flexdyn.mechanism import loads

    mech = loads(_CLAMPED_CLAMPED)
    st = prb.static(prb.build(mech), safety_factor=2.0)
    profile = make_profile("circular", R=4.7e-3, t=0.6e-3)
    b = 10e-3
    worst = scipy.optimize.minimize_scalar(lambda x: -6 * x / (b * float(profile.thickness(x)) ** 2),
                                           bounds=(0.0, 4.7e-3), method="bounded")
    per_newton = 0.5 * -worst.fun                      # Pa per N of the total force F
    F_allowed = mech.material.yield_strength / 2.0 / per_newton
    expected = F_allowed / st.port_stiffness["mid"]
    # 201 samples over 9.4 mm put a sample within 24 um of the flat maximum (x = sqrt(tR/3) = 0.97 mm); the
    # neck-centre K_t term is zero here. 0.1 % covers the sampling; the old value was 150 times too large.
    assert st.stroke["mid"] == pytest.approx(expected, rel=1e-3)
    assert st.stroke["mid"] < 20e-6


def test_out_pointing_at_a_file_fails_before_the_work(tmp_path, capsys, monkeypatch):
    # The check used to come after the (possibly long) computation; now nothing is computed.
    from flexdyn import prb

    target = tmp_path / "a-file"
    target.write_text("keep me")

    def must_not_run(*args, **kwargs):
        raise AssertionError("computed before checking --out")

    monkeypatch.setattr(prb, "response", must_not_run)
    monkeypatch.setattr(prb, "modal", must_not_run)
    for argv in (["analyze", "single-hinge-lever", "--out", str(target)],
                 ["simulate", "single-hinge-lever", "--excite", "step:tip:1 N", "--out", str(target)]):
        err = _error(capsys, argv)
        assert f"--out {target}: exists and is not a folder" in err
    assert target.read_text() == "keep me"
