"""compare and report on a mechanism whose joints lock as pins: a rotor on three radial leaves.

Pinned, three radial hinges leave the rotor no motion (0 degrees of freedom), so the pin PRB model cannot run; the
compliance PRB model (each leaf a 3-DOF elastic element) carries the study instead, and says so. The physics is
checked against the leaves' beam theory by hand: each leaf is clamped in the ground and clamped in the rotor at the
radius r of its inner end; a rotor rotation theta moves that end by r theta across the leaf and turns it by theta,
so with the Timoshenko beam stiffness (shear parameter Phi = 12 E I / (kappa G A l^2) = E / (kappa G) (t / l)^2)

    k_theta = sum over the leaves of (E I / l) (4 + Phi + 12 r / l + 12 r^2 / l^2) / (1 + Phi),

the Euler-Bernoulli value (E I / l) (4 + 12 r / l + 12 r^2 / l^2) at Phi = 0. A translation of the rotor stretches
the leaves along their axes and bends them across: K_xx = K_yy = (3 / 2) (E A / l + 12 E I / (l^3 (1 + Phi))).
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import flexdyn as fd
from flexdyn.cli import main
from flexdyn.compare.study import compare_mechanism
from flexdyn.errors import InputError
from flexdyn.report import write_mechanism_report

R_IN, L, T, B = 6.0e-3, 5.0e-3, 0.3e-3, 5.0e-3  # m: rotor flats at 6 mm, leaves 5 mm x 0.3 mm, plate 5 mm
ANGLES = (90.0, 210.0, 330.0)  # the leaves' axes, deg
KAPPA = 5.0 / 6.0  # Timoshenko shear coefficient of a rectangular section


def _rotor_toml(hinge: str | None = None) -> str:
    """A hexagonal rotor (flats at R_IN facing the leaves) on three radial leaves to three ground blocks; a port
    on the rim, tangential. ``hinge`` replaces each leaf's profile line (e.g. a stiffness only)."""
    circum = R_IN / math.cos(math.pi / 6) * 1e3  # mm
    corners = [[round(circum * math.cos(math.radians(ANGLES[0] + 30 + 60 * k)), 6),
                round(circum * math.sin(math.radians(ANGLES[0] + 30 + 60 * k)), 6)] for k in range(6)]
    parts = ['name = "test rotor on three radial leaves"\nlength_unit = "mm"\nmaterial = "AISI 1045"',
             f'[plate]\nthickness = "{B * 1e3:g} mm"', f'[[body]]\nname = "rotor"\noutline = {corners}']
    line = hinge or f'profile = {{ type = "leaf", l = "{L * 1e3:g} mm", t = "{T * 1e3:g} mm" }}'
    for i, angle in enumerate(ANGLES):
        c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        r0, r1, w = (R_IN + L) * 1e3, (R_IN + L) * 1e3 + 4.0, 3.0  # mm: the ground block beyond the leaf
        block = [[round(x * c - y * s, 6), round(x * s + y * c, 6)] for x, y in ((r0, -w), (r1, -w), (r1, w), (r0, w))]
        mid = (R_IN + L / 2) * 1e3
        parts += [f'[[body]]\nname = "g{i}"\nfixed = true\noutline = {block}',
                  f'[[hinge]]\nname = "leaf{i}"\nbetween = ["rotor", "g{i}"]\nat = [{mid * c:.6f}, {mid * s:.6f}]\n'
                  f'axis = "{angle:g} deg"\n{line}']
    parts.append(f'[[port]]\nname = "rim"\nbody = "rotor"\nat = [0, {-R_IN * 1e3:g}]\ndirection = [1, 0]')
    parts.append("[damping]\nmodal = [0.01]")  # every mode: the free decay's ratio, and finite FE receptances
    return "\n\n".join(parts) + "\n"


def _hand(mech) -> dict:
    """The leaves' beam theory (module docstring): rotational and translational stiffness of the rotor."""
    mat = mech.material
    EI, EA = mat.E * B * T**3 / 12, mat.E * B * T
    G = mat.E / (2 * (1 + mat.nu))
    phi = mat.E / (KAPPA * G) * (T / L) ** 2
    rl = R_IN / L
    return {"euler_bernoulli": 3 * EI / L * (4 + 12 * rl + 12 * rl**2),
            "timoshenko": 3 * EI / L * (4 + phi + 12 * rl + 12 * rl**2) / (1 + phi),
            "translation": 1.5 * (EA / L + 12 * EI / (L**3 * (1 + phi))), "phi": phi}


@pytest.fixture(scope="module")
def rotor(tmp_path_factory):
    path = tmp_path_factory.mktemp("rotor") / "rotor.toml"
    path.write_text(_rotor_toml())
    mech = fd.load(path)
    # a coarse FE mesh (2 elements across each neck) keeps the test short; plane stress only
    comparison = compare_mechanism(mech, fem_options={"elements_across_neck": 2}, fem_idealizations=("fem",),
                                   modes=3)
    return path, mech, comparison


def test_the_pin_model_is_skipped_and_the_compliance_model_carries_the_study(rotor):
    _, _, c = rotor
    assert c.prb_reference == "prb_compliance" and c.reference_label == "PRB compliance"
    assert c.skipped["prb"].startswith("the joints lock as pins: a pin model has no motion")
    assert "prb" not in c.models and "prb" not in c.modes.columns  # no empty column for the skipped pin model
    assert c.modes.base == "prb_compliance" and c.modes.reference == "fem"
    assert c.assumptions[0].startswith("reference PRB model: PRB compliance, for the output channel")
    assert c.output == "rim" and c.details["mode"] == 1  # the rotation dominates the tangential rim port
    assert any(a.startswith("free decay of PRB compliance mode 1 released") for a in c.dynamics[0].assumptions)
    notes = " ".join(c.assumptions)
    assert "free decay at the PRB compliance model's damping ratio of that mode (damping: modal" in notes
    assert c.dynamics[0].zeta == pytest.approx(0.01)
    assert c.dynamics[0].fem is not None and c.dynamics[0].fem_mode == 1
    assert list(c.details["statics"]["sources"]) == ["prb_compliance", "fem"]
    assert c.details["energy"]["prb_compliance"]  # the compliance modes' energy shares beside the FE ones
    # the translation modes stretch the leaves (FE: almost all axial), which the compliance elements have: no
    # warning about the pin model's rigid necks, as it is not compared; the bodies' rule still applies
    warnings = [w for lines in c.details["energy"]["warnings"] for w in lines]
    assert warnings and not any("pin model" in w for w in warnings), warnings
    assert c.modes.rows()[0]["mac"] > 0.95  # the compliance-FE pair of the rotation mode, by shape


def test_rotational_stiffness_against_the_leaves_beam_theory(rotor):
    _, mech, c = rotor
    model, hand = c.models["prb_compliance"], _hand(mech)
    assert model.coordinates == ("x[rotor]", "y[rotor]", "phi[rotor]")  # the rotor's centroid is the centre
    k_theta = float(model.K[2, 2])
    # the compliance element of a uniform leaf is Timoshenko's beam: equal to round-off of its quadrature
    assert k_theta == pytest.approx(hand["timoshenko"], rel=1e-6)
    # against Euler-Bernoulli, the shear correction: softer by about Phi (1.1 % here), never stiffer
    assert 0 < 1 - k_theta / hand["euler_bernoulli"] < 1.5 * hand["phi"]
    assert float(model.K[0, 0]) == pytest.approx(hand["translation"], rel=1e-6)
    # the statics ran on the compliance model: the rim port's stiffness from the same hand values (the tiny
    # x-phi coupling of the element, 4e-3 N/rad against K_xx 9e7 N/m, is below the tolerance)
    k_rim = 1 / (1 / hand["translation"] + R_IN**2 / hand["timoshenko"])
    assert c.details["statics"]["sources"]["prb_compliance"]["port_stiffness"]["rim"] == pytest.approx(k_rim, rel=1e-4)
    # the rotation mode: sqrt(k_theta / J) with J the hexagon's polar inertia rho b (5 sqrt(3) / 8) a^4
    side = R_IN / math.cos(math.pi / 6)
    J = mech.material.rho * B * 5 * math.sqrt(3) / 8 * side**4
    f_hand = math.sqrt(hand["timoshenko"] / J) / (2 * math.pi)
    assert float(c.modal["prb_compliance"].frequencies[0]) == pytest.approx(f_hand, rel=1e-6)


def test_compliance_model_against_fe_first_frequency(rotor):
    _, _, c = rotor
    row = c.modes.rows()[0]
    compliance, fem = row["prb_compliance"]["frequency"], row["fem"]["frequency"]
    # the compliance model clamps each leaf rigidly in the rotor and in the ground; in the FE model the leaf's
    # ends turn a little into the bodies they meet (root compliance: about 5 % of the strain energy in the rotor),
    # which softens it. Physics, not the mesh: FE 3367.9 / 3350.8 / 3343.9 Hz at 2 / 4 / 8 elements across the
    # neck (`flexdyn fem --modes 1`), so the compliance model is +5.6 / +6.1 / +6.3 % above it. Stiffer, by < 8 %
    assert 0 < compliance / fem - 1 < 0.08


def test_report_names_the_compliance_model_as_the_reference(rotor, tmp_path):
    _, _, c = rotor
    html = write_mechanism_report(c, tmp_path).read_text()
    text = re.sub(r"<[^>]+>", " ", re.sub(r"<img[^>]*>|<svg.*?</svg>", "", html, flags=re.S))
    assert "reference PRB model: PRB (3-DOF compliance elements)" in text
    assert "PRB (revolute + torsional spring): the joints lock as pins: a pin model has no motion" in text
    assert "PRB compliance mode 1 (" in text  # the mode released, named by its model
    assert "revolute + torsional spring) (Hz)" not in text and "revolute + torsional spring) (MPa)" not in text
    assert not re.search(r"<td[^>]*>\s*nan\s*</td>", html)  # no cell of a model that did not run
    for name in ("frequencies", "prb-modes", "fem-modes", "frf", "velocity", "dynamic-errors"):
        assert (tmp_path / "figures" / f"{name}.svg").is_file(), name
    assert "Mode shapes, PRB (3-DOF compliance elements)" in (tmp_path / "figures" / "prb-modes.svg").read_text()
    data = json.loads((tmp_path / "results.json").read_text())
    assert set(data["skipped"]) == {"prb"} and data["statics"]["load"]["port"] == "rim"
    assert np.all(np.isfinite(data["frf"]["magnitude"]["prb_compliance"]))


def test_compare_command_runs_on_the_locked_rotor(rotor, capsys):
    path, _, _ = rotor
    assert main(["compare", str(path), "--no-fem"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "not run PRB: the joints lock as pins: a pin model has no motion; the PRB compliance model carries it" in out
    assert "free decay of PRB compliance mode 1 (" in out and "stiffness at rim (N/m)" in out


def test_a_locked_mechanism_no_prb_model_can_carry_is_refused(tmp_path):
    # hinges known only by their stiffness: no compliance matrix, so nothing can stand in for the pin model
    path = tmp_path / "stiffness-only.toml"
    path.write_text(_rotor_toml(hinge='stiffness = "2 N m/rad"'))
    with pytest.raises(InputError, match=r"the joints lock.*no other PRB model builds: PRB compliance: "):
        compare_mechanism(fd.load(path), fem=False)


def test_a_large_rotation_run_is_refused_without_sending_the_user_to_the_pin_model(tmp_path, capsys):
    # simulate --nonlinear said "use --hinge-model prb", and the pin model then said the joints lock and to use
    # --hinge-model compliance (a new user's rotary stage, H38): with the joints locked as pins no hinge model has
    # a large-rotation form here, and the message says so once
    path = tmp_path / "rotor.toml"
    path.write_text(_rotor_toml())
    port = fd.load(path).ports[0].name
    code = main(["simulate", str(path), "--hinge-model", "compliance", "--excite", f"step:{port}:1 N", "--nonlinear"])
    err = capsys.readouterr().err
    assert code == 2 and "as pins the joints of" in err and "lock (0 degrees of freedom)" in err
    assert "simulate without --nonlinear" in err and "--hinge-model prb" not in err
