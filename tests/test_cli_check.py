"""``flexdyn check`` and ``flexdyn examples`` as a user runs them."""

import json

import pytest

from flexdyn.cli import main
from flexdyn.mechanism import EXAMPLES


@pytest.mark.parametrize("name", EXAMPLES)
def test_check_accepts_every_example(name, capsys):
    assert main(["check", name, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    # Each shipped example is a one-degree-of-freedom mechanism by design except the bridge, whose PRB (every
    # hinge a revolute joint) has one closed eight-link loop with mobility 5 (its symmetric input is one of them).
    assert summary["dof_grubler"] == (5 if name == "bridge-amplifier" else 1)
    assert all(body["mass"] > 0 for body in summary["bodies"])


def test_check_lists_the_bridge_actuators_and_point_masses(capsys):
    # bridge-amplifier.toml: two actuators of 50 N/um, point masses of 1.17 g at (+-20, 0) mm
    assert main(["check", "bridge-amplifier", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert [a["stiffness"] for a in summary["actuators"]] == pytest.approx([50e6, 50e6])
    assert [m["mass"] for m in summary["point_masses"]] == pytest.approx([1.17e-3, 1.17e-3])
    assert [c for m in summary["point_masses"] for c in m["at"]] == pytest.approx([-0.02, 0.0, 0.02, 0.0])
    assert main(["check", "bridge-amplifier"]) == 0
    out = capsys.readouterr().out
    assert "stiffness (N/um)" in out and "Point masses" in out and "at (mm)" in out


def test_check_reports_a_bad_file_with_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'name = "bad"\n[material]\nname = "AISI 1045"\n[plate]\nthickness = "10 mm"\n'
        '[lumped]\ncoordinate = "q"\ninertia = "-1 kg m^2"\nsprings = []\n'
    )
    before = bad.read_text()
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "inertia" in err and "Traceback" not in err
    assert bad.read_text() == before  # input files are never modified


def test_examples_lists_every_name(capsys):
    assert main(["examples"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in EXAMPLES)


def test_version_and_help(capsys):
    import flexdyn

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"flexdyn {flexdyn.__version__}"
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    # every command of the README's tour is on the app
    for command in ("paper", "hinge", "check", "examples", "analyze", "simulate", "fem", "damping", "compare",
                    "report"):
        assert command in out
