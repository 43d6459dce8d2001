"""A new user's findings on the design loop's CLI (H29 items 7, 8, 10, 12): a constraint's limit without its unit,
a --set of a parameter to a name or a bare number, a --vary of a list entry, --force as a quantity, a sweep too
large to hold, and the wording of invalid designs, units and notes.
"""

from __future__ import annotations

import json

import pytest

from flexdyn.cli import main
from flexdyn.design.optimize import constraint
from flexdyn.errors import InputError


@pytest.mark.parametrize("text, words", [
    ("max_stress <= 300", ["300 has no unit", "max_stress is a stress", "'max_stress <= 300 MPa'"]),
    ("max_stress <= 2e8", ["'max_stress <= 200 MPa'"]),              # 2e8 meant in Pa: shown converted
    ("stroke >= 0.0001", ["stroke is a length", "'stroke >= 0.1 mm'"]),
    ("stroke_angle >= 1", ["stroke_angle is an angle", "'stroke_angle >= 1 deg'"]),   # 1 rad would be 57 deg
])
def test_a_bare_limit_with_a_dimension_is_refused(text, words):
    with pytest.raises(InputError) as info:
        constraint(text, yield_strength=503e6)
    for word in words:
        assert word in str(info.value), (word, str(info.value))


def test_a_frequency_and_a_ratio_keep_bare_numbers():
    # Hz is a frequency's one SI unit (update --measured reads a bare number as Hz too); a ratio has none
    assert constraint("f1 >= 60").limit == constraint("f1 >= 60 Hz").limit == 60.0
    assert constraint("amplification >= 3").limit == 3.0


def test_the_cli_refuses_a_bare_stress_limit_with_exit_2(capsys):
    argv = ["optimize", "single-hinge-lever", "--vary", "t=0.3 mm:1 mm", "--objective", "max stroke",
            "--constraint", "max_stress <= 300", "--no-fem"]
    assert main(argv) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "--constraint 'max_stress <= 300'" in err and "Traceback" not in err


LEVER = """
name = "leaf lever"
length_unit = "mm"
[material]
name = "7075"
E = "71.7 GPa"
nu = 0.33
rho = "2810 kg/m^3"
yield_strength = "503 MPa"
[parameters]
l = "10 mm"
t = "{t}"
L = "50 mm"
H = "10 mm"
[plate]
thickness = "8 mm"
[[body]]
name = "base"
fixed = true
outline = [["-l/2 - 20 mm", "-15 mm"], ["-l/2", "-15 mm"], ["-l/2", "15 mm"], ["-l/2 - 20 mm", "15 mm"]]
[[body]]
name = "arm"
outline = [["l/2", "-H/2"], ["l/2 + L", "-H/2"], ["l/2 + L", "H/2"], ["l/2", "H/2"]]
[[hinge]]
name = "leaf"
between = ["base", "arm"]
at = [0, 0]
axis = "0 deg"
profile = {{ type = "leaf", l = "l", t = "t" }}
[[port]]
name = "tip"
body = "arm"
at = ["l/2 + L", 0]
direction = [0, 1]
"""


@pytest.fixture()
def lever_file(tmp_path):
    path = tmp_path / "lever.toml"
    path.write_text(LEVER.format(t="0.5 mm"))
    return path


@pytest.mark.parametrize("value, words", [
    ("abc", ["--set t=abc: 'abc' is not a number, a quantity or a parameter of the file (H, L, l, t)"]),
    ("tt", ["'tt' is not a number", "(did you mean 't'?)"]),
])
def test_set_to_an_unknown_name_lists_the_files_parameters(lever_file, value, words, capsys):
    assert main(["analyze", str(lever_file), "--set", f"t={value}"]) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    for word in words:
        assert word in err, (word, err)
    assert "the parameters are: none" not in err


def test_a_bare_parameter_value_is_shown_as_a_number_with_no_unit(tmp_path, capsys):
    path = tmp_path / "t5.toml"
    path.write_text(LEVER.format(t="5").replace('t = "5"', "t = 5"))
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "is 5 (no unit), expected a length" in err and "(5 1)" not in err


def test_force_is_a_quantity_and_must_load_the_port(capsys):
    from flexdyn.cli._design import force_value

    assert force_value("2 N") == 2.0 and force_value("0.5 kN") == 500.0 and force_value("3") == 3.0
    for text, word in [("0", "must be a force > 0"), ("-1 N", "not negative"), ("nan", "not finite"),
                       ("2 m", "is a length, expected a force")]:
        with pytest.raises(InputError, match=word):
            force_value(text)
    argv = ["sweep", "single-hinge-lever", "--vary", "t=0.5 mm:0.6 mm:2", "--outputs", "max_stress", "--json"]
    assert main([*argv, "--force", "0"]) == 2
    assert "--force '0'" in capsys.readouterr().err
    # max_stress is linear in the force (PRB, small deflection): 2 N gives twice the stress of 1 N
    assert main([*argv, "--force", "2 N"]) == 0
    two = [r["outputs"]["max_stress"] for r in json.loads(capsys.readouterr().out)["rows"]]
    assert main(argv) == 0
    one = [r["outputs"]["max_stress"] for r in json.loads(capsys.readouterr().out)["rows"]]
    assert two == pytest.approx([2 * s for s in one], rel=1e-9)


def test_varying_a_list_entry_is_refused_up_front(lever_file, capsys):
    # every design was invalid with "overrides['damping.modal'] = 0.01: ..." and exit 0; --set refuses it
    with_damping = lever_file.read_text() + "\n[damping]\nmodal = [0.01]\n"
    lever_file.write_text(with_damping)
    assert main(["sweep", str(lever_file), "--vary", "damping.modal=0.01:0.02:2"]) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "--vary damping.modal=0.01: damping.modal is a list, not a single value" in err
    assert "overrides[" not in err
    assert main(["sweep", str(lever_file), "--vary", "damping.modal.0=0.01:0.02:2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["failed"] == 0


def test_an_entrys_unit_is_the_si_name_of_its_dimension(lever_file):
    from flexdyn.design._spec import described
    from flexdyn.mechanism import template

    tpl = template(str(lever_file))
    assert described(tpl, "material.E") == (71.7e9, "Pa")              # not "kg / m / s ** 2"
    assert described(tpl, "material.rho") == (2810.0, "kg/m^3")
    assert described(tpl, "hinge.leaf.axis")[1] == "rad"               # an angle: a bare bound is refused
    from flexdyn.design.sweep import parse_varies

    with pytest.raises(InputError, match=r"hinge\.leaf\.axis is an angle"):
        parse_varies(tpl, ["hinge.leaf.axis=0:10:2"])


def test_a_space_too_large_to_hold_is_refused_before_it_is_built(capsys):
    # 10 million designs took 2.4 GB within 12 s with nothing printed; refused at once now (exit 2)
    assert main(["sweep", "single-hinge-lever", "--vary", "t=0.4 mm:0.6 mm:10000000"]) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "10,000,000 points (t 10000000)" in err and "1,000,000" in err and "about 30 GB" in err
    with pytest.raises(InputError, match="t 2000 x R 1000"):
        from flexdyn.design.space import design_points, parse_vary

        design_points([parse_vary("t=0.4 mm:0.6 mm:2000", "m"), parse_vary("R=1 mm:2 mm:1000", "m")])


def test_an_invalid_design_met_by_optimize_is_said_once(lever_file):
    # a 40 mm neck fails both end faces (and the loader says each); the message names the first and counts the rest
    from flexdyn.design.optimize import optimize
    from flexdyn.mechanism import template

    with pytest.raises(InputError) as info:
        optimize(template(str(lever_file)), ["t=0.3 mm:40 mm"], "max f1", fem=False)
    message = str(info.value)
    assert message.count("does not lie on the boundary") == 1, message
    assert "(and 1 more problem: flexdyn check" in message and "--set 't=0.04 m'" in message


def test_tolerance_says_what_each_tol_was_read_as(capsys):
    argv = ["tolerance", "single-hinge-lever", "--tol", "t=±10 um", "--tol", "R=uniform(±0.1 mm)", "--samples", "8",
            "--sobol-samples", "0"]
    assert main(argv) == 0
    out = " ".join(capsys.readouterr().out.split())           # rich wraps the lines at the terminal's width
    assert "t: normal about 0.6 mm, std 0.01 mm" in out
    assert "R: uniform on 4.7 mm ± 0.1 mm (std 0.05774 mm)" in out          # 0.1 / sqrt(3)
    assert "a ± outside uniform(...) is read as a normal std" in out
    assert "not computed (--sobol-samples 0)" in out and "sobol_samples=0" not in out


def test_update_takes_the_modes_it_names_from_an_identification(tmp_path, capsys):
    # three identified modes for a 1-DOF lever: the file's f1 alone is taken with FILE.json:f1
    record = {"modes": [{"natural_frequency": f, "frequency_std": 0.05} for f in (82.0, 400.0, 900.0)]}
    path = tmp_path / "damping.json"
    path.write_text(json.dumps(record))
    from flexdyn.cli.update import _measured

    modes = _measured([str(path)])
    assert [m.name for m in modes] == ["f1", "f2", "f3"]
    assert [m.name for m in _measured([f"{path}:f1"])] == ["f1"]
    with pytest.raises(InputError, match="the file holds f1, f2, f3"):
        _measured([f"{path}:f7"])
    assert main(["update", "single-hinge-lever", "--measured", str(path), "--vary", "t"]) == 2
    assert "measure only f1" in capsys.readouterr().err.replace("\n", " ")
