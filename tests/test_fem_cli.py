"""``flexdyn fem``: JSON keys, outputs, CalculiX cross-check from the command line, bad input."""

from __future__ import annotations

import json

import pytest
from _require import missing

from flexdyn.cli import main
from flexdyn.fem import calculix as cx


def run_json(capsys, *args):
    status = main(["fem", "single-hinge-lever", "--elements-across-neck", "2", "--json", *args])
    out = capsys.readouterr().out
    assert status == 0, out
    return json.loads(out)


def test_json_keys_and_first_frequency(capsys):
    data = run_json(capsys, "--modes", "3")
    assert data["idealization"] == "plane-stress"
    assert isinstance(data["ndof"], int) and data["ndof"] > 500
    assert len(data["modes"]) == 3
    # the example's lever rotates on its hinge at about 80 Hz in plane stress (82 Hz PRB with beam theory)
    assert 78.0 < data["modes"][0]["frequency"] < 82.0
    assert any("plane stress" in a for a in data["assumptions"])


def test_plane_strain_is_higher(capsys):
    stress = run_json(capsys, "--modes", "1")["modes"][0]["frequency"]
    strain = run_json(capsys, "--modes", "1", "--idealization", "plane-strain")["modes"][0]["frequency"]
    # sqrt(1 / (1 - nu^2)) = 1.045 for a hinge-dominated mode
    assert strain / stress == pytest.approx((1 / (1 - 0.29**2)) ** 0.5, rel=2e-3)


@pytest.mark.calculix
def test_calculix_object(capsys):
    if cx.ccx_path() is None:
        missing("CalculiX (ccx)", "./setup.sh --test installs calculix-ccx")
    data = run_json(capsys, "--modes", "3", "--calculix")
    check = data["calculix"]
    assert len(check["frequencies"]) == 3
    assert max(abs(d) for d in check["relative_differences"]) < 1e-4
    assert check["element"] == "CPS6"


def test_out_folder(tmp_path, capsys):
    out = tmp_path / "fe"
    status = main(["fem", "single-hinge-lever", "--elements-across-neck", "1", "--modes", "2", "--out", str(out)])
    text = capsys.readouterr().out
    assert status == 0
    assert "Hz" in text or "frequency" in text
    names = {p.name for p in out.iterdir()}
    assert {"modes.vtu", "mesh.png", "mesh.svg", "mode_1.png", "mode_2.svg", "fem.json"} <= names
    import meshio

    vtu = meshio.read(out / "modes.vtu")
    assert "mode_1" in vtu.point_data and vtu.cells[0].type == "triangle6"


def test_bad_input_exits_2(capsys):
    assert main(["fem", "no-such-mechanism.toml"]) == 2
    assert "no-such-mechanism" in capsys.readouterr().err
    assert main(["fem", "single-hinge-lever", "--elements-across-neck", "0"]) == 2
