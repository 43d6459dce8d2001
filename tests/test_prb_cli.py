"""``flexdyn analyze`` and ``flexdyn simulate`` in-process."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexdyn.cli import main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_analyze_paper_lumped_json(capsys):
    data = _json(capsys, ["analyze", "paper-lumped", "--json"])
    assert data["dof"] == 1
    # paper-numbers.md: K_eq = 22 K = 417.14 N m/rad, f_n = 75.99 Hz, zeta_1 = 0.0088.
    assert data["K_eq"] == pytest.approx(417.14, abs=0.005)
    assert data["modes"][0]["frequency"] == pytest.approx(75.99, abs=0.005)
    assert data["modes"][0]["damping_ratio"] == pytest.approx(0.0088, rel=1e-12)
    assert data["J_eq"] == pytest.approx(1.83e-3, rel=1e-12)
    coefficients = {k: v["coefficient"] for k, v in data["K_eq_breakdown"].items()}
    assert coefficients == pytest.approx({"hinge 1": 1, "hinge 2-1": 6, "hinge 2-2": 6, "hinge 3": 9})


def test_analyze_paper_lumped_labels_its_inertia_in_kg_m2(capsys):
    # theta_1 is a rotation: its effective "mass" is an inertia, J_eq = 1.83e-3 kg m^2 (a column once said "(kg)")
    assert main(["analyze", "paper-lumped"]) == 0
    out = capsys.readouterr().out
    assert "J_eff[theta_1] (kg m^2)" in out and "(kg)" not in out
    assert "K_eq = 417.142 N m/rad" in out


def test_analyze_lever_with_figures(tmp_path, capsys):
    out = tmp_path / "lever"
    data = _json(capsys, ["analyze", "lever-1-3", "--json", "--out", str(out)])
    assert data["static"]["amplification"]["input->output"] == pytest.approx(3.0, rel=1e-9)
    assert sum(p["contribution"] for p in data["K_eq_breakdown"].values()) == pytest.approx(data["K_eq"])
    for name in ("mechanism.png", "mechanism.svg", "modes.png", "modes.svg", "analysis.json"):
        assert (out / name).stat().st_size > 0
    assert main(["analyze", "lever-1-3", "--hinge-model", "compliance"]) == 0
    assert "compliance" in capsys.readouterr().out


def test_simulate_pulse_csv(tmp_path, capsys):
    out = tmp_path / "sim"
    data = _json(capsys, ["simulate", "single-hinge-lever", "--excite", "pulse:tip:10 N:2 ms", "--duration",
                          "50 ms", "--samples", "501", "--out", str(out), "--json"])
    table = np.genfromtxt(out / "response.csv", delimiter=",", skip_header=1)
    assert table.shape == (501, 4)
    assert table[-1, 0] == pytest.approx(0.05)
    peak = next(r for r in data["channels"] if r["channel"] == "tip")["max_abs_displacement"]
    assert peak == pytest.approx(np.abs(table[:, 1]).max(), rel=1e-12)
    assert (out / "response.png").exists()


def test_simulate_signal_file_and_nonlinear(tmp_path, capsys):
    signal = tmp_path / "force.csv"
    t = np.linspace(0, 0.004, 41)
    np.savetxt(signal, np.column_stack([t, np.sin(np.pi * t / 0.004)]), delimiter=",", header="t,F",
               comments="")
    data = _json(capsys, ["simulate", "single-hinge-lever", "--excite", f"file:tip:{signal}", "--duration",
                          "20 ms", "--samples", "101", "--nonlinear", "--json"])
    # 1 N on a 60 mm lever turns it by micro-radians: the large-rotation result is the linear one.
    assert data["nonlinear_vs_linear"]["tip"] < 1e-5


@pytest.mark.parametrize("argv, message", [
    (["simulate", "single-hinge-lever", "--excite", "pulse:nope:1 N:1 ms"], "no port 'nope'"),
    (["simulate", "single-hinge-lever", "--excite", "pulse:tip:1 kg:1 ms"], "is a mass"),
    (["simulate", "single-hinge-lever", "--excite", "kick:tip:1 N"], "unknown kind"),
    (["simulate", "single-hinge-lever", "--excite", "pulse:tip:1 N"], "pulse takes 2"),
    (["analyze", "paper-lumped", "--hinge-model", "beam"], "--hinge-model"),
    (["analyze", "no-such-example"], "no such file"),
])
def test_bad_input_exits_2(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
