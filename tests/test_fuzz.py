"""Property tests: the command line on generated mechanism descriptions and measurement records (issue 9).

Every run goes through the public entry point ``flexdyn.cli.main`` in this process (see
``strategies.run_command``) and must satisfy ``strategies.outcome_problems``: no traceback, exit status 0 or
2, with 2 exactly one ``flexdyn: error:`` message naming the file; a description built valid is accepted by
``check`` and one broken by a documented rule is refused. The FE commands run on a handful of valid drawings
with the coarsest mesh. ``bench/fuzz.py`` runs the same generators on 10^4 inputs.
"""

from __future__ import annotations

import tomllib

from hypothesis import HealthCheck, given, settings
from strategies import descriptions, outcome_problems, records, run_command, to_toml, valid_descriptions

_QUIET = [HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.function_scoped_fixture,
          HealthCheck.data_too_large]


def examples(count: int) -> settings:
    """``count`` examples, no deadline (a run of the command line takes ~0.1 s to a few s)."""
    return settings(max_examples=count, deadline=None, suppress_health_check=_QUIET)



def _write(tmp_path_factory, text: str, name: str = "mech.toml"):
    path = tmp_path_factory.mktemp("fuzz") / name
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    return path


def _assert_ok(argv: list[str], name: str, expect: str, text: str) -> None:
    outcome = run_command(argv)
    problems = outcome_problems(outcome, name, expect)
    assert not problems, f"{argv[0]}: {problems}\n--- input:\n{text[:3000]}\n--- stderr:\n{outcome.err[:2000]}" \
        + (f"\n{outcome.traceback}" if outcome.traceback else "")


def _simulate(path, desc) -> list[str]:
    port = desc.ports[0] if desc.ports else "no-such-port"
    force = "1 mN m" if desc.lumped else "1 mN"
    return ["simulate", str(path), "--excite", f"pulse:{port}:{force}:1 ms", "--samples", "101"]


# ------------------------------------------------------------------------------------------- the generator
def test_the_toml_writer_round_trips_awkward_names():
    doc = {"name": "[/]\"x\"\\ \u6760\t", "plate": {"thickness": "1 mm"},
           "body": [{"name": "[bold]x", "outline": [[0, 0], [1, 0.5]]}]}
    assert tomllib.loads(to_toml(doc)) == {**doc, "body": [{"name": "[bold]x", "outline": [[0, 0], [1, 0.5]]}]}


@examples(15)
@given(descriptions("valid"))
def test_generated_valid_descriptions_parse_as_toml(desc):
    # the generator's own writer, checked by an independent TOML parser
    data = tomllib.loads(desc.text)
    assert "material" in data and "plate" in data


# ------------------------------------------------------------------------------------------------ check
@examples(40)
@given(valid_descriptions())
def test_check_accepts_every_description_built_valid(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["check", str(path)], str(path), "valid", desc.text)


@examples(60)
@given(descriptions("broken"))
def test_check_refuses_every_broken_rule_with_one_message(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["check", str(path)], str(path), desc.expect, desc.text)


@examples(30)
@given(descriptions("text"))
def test_check_on_broken_text(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["check", str(path)], str(path), desc.expect, desc.text)


@examples(30)
@given(descriptions("edge"))
def test_check_at_the_edge_of_sense_never_fails_badly(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["check", str(path)], str(path), desc.expect, desc.text)


# ---------------------------------------------------------------------------------------- analyze, simulate
@examples(25)
@given(descriptions("valid"))
def test_analyze_json_on_valid_descriptions(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["analyze", str(path), "--json"], str(path), "either", desc.text)


@examples(15)
@given(descriptions("edge"))
def test_analyze_at_the_edge_of_sense(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["analyze", str(path), "--json"], str(path), "either", desc.text)


@examples(20)
@given(descriptions("valid"))
def test_simulate_on_valid_descriptions(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(_simulate(path, desc), str(path), "either", desc.text)


# ------------------------------------------------------------------------------------------------ damping
@examples(60)
@given(records())
def test_damping_on_generated_records(tmp_path_factory, record):
    path = _write(tmp_path_factory, "", record.name)
    path.write_bytes(record.data)
    _assert_ok(["damping", str(path)], path.name, record.expect, repr(record.data[:800]))


# -------------------------------------------------------------------------------------- the FE commands
@examples(3)
@given(valid_descriptions(drawn_only=True))
def test_fem_on_a_few_valid_drawings(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["fem", str(path), "--modes", "1", "--elements-across-neck", "1"], str(path), "either", desc.text)


@examples(1)
@given(valid_descriptions(drawn_only=True))
def test_compare_on_a_few_valid_drawings(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    _assert_ok(["compare", str(path), "--modes", "1", "--elements-across-neck", "1"], str(path), "either",
               desc.text)


@examples(1)
@given(valid_descriptions(drawn_only=True))
def test_report_on_a_valid_drawing(tmp_path_factory, desc):
    path = _write(tmp_path_factory, desc.text)
    out = path.parent / "report"
    _assert_ok(["report", str(path), "--out", str(out), "--elements-across-neck", "1"], str(path), "either",
               desc.text)


# ------------------------------------------------------------------------------- regressions found by fuzzing
def test_a_free_decay_too_long_for_the_fastest_mode_is_refused_before_integrating(monkeypatch):
    # Found by bench/fuzz.py: a 4-DOF drawing with modes at 1.5 Hz and 6.7 kHz spent 60 s in DOP853 over 40 slow
    # periods (1.7e5 fast ones) before the peak search refused the duration. Two decoupled modes, 1 Hz and
    # 10 kHz: 40 s is 4e5 fast periods, 1.3e7 search points, more than the 5e6 the search takes.
    import numpy as np
    import scipy.integrate

    from flexdyn.compare import dynamic
    from flexdyn.errors import InputError

    def must_not_run(*args, **kwargs):
        raise AssertionError("integrated before refusing the duration")

    monkeypatch.setattr(scipy.integrate, "solve_ivp", must_not_run)
    w1, w2 = 2 * np.pi * 1.0, 2 * np.pi * 1e4
    M, K = np.eye(2), np.diag([w1**2, w2**2])
    C = np.diag([2 * 0.01 * w1, 2 * 0.01 * w2])
    try:
        dynamic.compare_free_decay(M, C, K, [1.0, 0.0], [0.0, 0.0], [1.0, 0.0], 40.0)
    except InputError as error:
        assert "too long for the model's shortest period" in str(error)
    else:
        raise AssertionError("a 1.3e7-point peak search was accepted")


def test_the_default_free_decay_is_kept_within_1e4_periods_of_the_fastest_mode():
    from flexdyn.compare.study import free_decay_duration

    # 10 Hz at zeta 0.001: the envelope needs ln(100) / (2 pi 10 0.001) = 73 s, capped at 300 periods = 30 s
    assert free_decay_duration(10.0, 0.001) == 30.0
    # with a 1 kHz mode beside it, 1e4 of its periods = 10 s; with a 100 kHz one, 0.1 s, but never below
    # 40 periods of the decay's own mode (4 s)
    assert abs(free_decay_duration(10.0, 0.001, shortest_period=1e-3) - 10.0) < 1e-12
    assert abs(free_decay_duration(10.0, 0.001, shortest_period=1e-5) - 4.0) < 1e-12


HINGE_ON_AXIS_PORT = """
length_unit = "mm"
material = "AISI 1045"
plate = { thickness = "10 mm" }
[[body]]
name = "ground"
fixed = true
outline = [[-10, -20], [10, -20], [10, -4.7], [-10, -4.7]]
[[body]]
name = "arm"
outline = [[-5, 4.7], [5, 4.7], [5, 40], [-5, 40]]
[[hinge]]
name = "H"
between = ["ground", "arm"]
at = [0, 0]
axis = "90 deg"
profile = { type = "circular", R = "4.7 mm", t = "0.6 mm" }
[[port]]
name = "radial"
body = "arm"
at = [4e-14, 30]
direction = [0, 1]
[[port]]
name = "tip"
body = "arm"
at = [0, 40]
direction = [1, 0]
"""


def test_an_initial_displacement_of_a_port_that_cannot_move_is_refused(tmp_path):
    # Found by bench/fuzz.py: a port on the hinge's axis line pointing at the hinge moves 4e-14 m per rad (the
    # drawing's round-off), so "1 um there" meant a rotation of ~1e10 rad; the nonlinear simulation then ran for
    # hours. The port along the arm (r = 0, radial direction) cannot be displaced; the tip (r = 40 mm,
    # tangential) can.
    path = tmp_path / "radial.toml"
    path.write_text(HINGE_ON_AXIS_PORT)
    for extra in ([], ["--nonlinear", "--duration", "5 ms"]):
        outcome = run_command(["simulate", str(path), "--excite", "initial-displacement:radial:1 um", "--samples",
                               "11", *extra])
        assert outcome.code == 2 and "'radial': the port cannot move" in outcome.err, outcome.err
    outcome = run_command(["simulate", str(path), "--excite", "initial-displacement:tip:1 um", "--samples", "11",
                           "--json"])
    assert outcome.code == 0, outcome.err
