"""Why the PRB statics disagree with the FE: the FE strain energy of each port's load case (compare.energy).

A 50 x 6 mm lever on a circular notch, held by a 20 N/um piezo stack 7 mm from the pivot, loaded at its tip
(the H28 user's file): the lever's own bending between the stack and the tip is as large as the whole PRB
compliance, so the rigid-link PRB is 4.3 x too stiff there, and compare must say so. Its body share is checked
against beam theory; a short deep lever (no stack) must not warn.
"""

import re

import numpy as np
import pytest

import flexdyn as fd
from flexdyn.compare.energy import BODY_SHARE, static_energy_warnings
from flexdyn.compare.statics import statics_study
from flexdyn.fem.energy import ModeEnergy

LEVER = """
name = "lever with stack"
length_unit = "mm"
material = "Al 7075-T6"

[plate]
thickness = "7.3 mm"

[[body]]
name = "base"
fixed = true
outline = [[-20, -10], [-2, -10], [-2, 10], [-20, 10]]

[[body]]
name = "lever"
outline = [[2, -3], [52, -3], [52, 3], [2, 3]]

[[hinge]]
name = "pivot"
between = ["base", "lever"]
at = [0, 0]
axis = "0 deg"
profile = { type = "circular", R = "2 mm", t = "0.4 mm" }

[[port]]
name = "drive"
body = "lever"
at = [7, 3]
direction = [0, 1]

[[port]]
name = "input"
body = "lever"
at = [52, 0]
direction = [0, 1]

[[actuator]]
name = "stack"
port = "drive"
stiffness = "20 N/um"
moving_mass = "5 g"
"""

#: A coarse mesh: the shares move by 0.3 % of the total from it to compare's default mesh (0.344 vs 0.342).
MESH = {"elements_across_neck": 2, "body_size": 2e-3}


def _statics(text: str) -> dict:
    mech = fd.mechanism.loads(text)
    models = {"prb": fd.prb.build(mech), "prb_compliance": fd.prb.build(mech, hinge_model="compliance"),
              "fem": fd.fem.build(mech, fd.fem.mesh(mech, **MESH))}
    return mech, statics_study(models)


@pytest.fixture(scope="module")
def lever():
    return _statics(LEVER)


def test_lever_bending_warns_with_the_consequence(lever):
    mech, study = lever
    e = study["energy"]["input"]
    assert e["body_threshold"] == BODY_SHARE
    # Beam theory of the lever body (x from its end at the pivot, x0 = 2 mm, to the tip at 52 mm): the moment
    # F (52 - x) beyond the stack, less the stack's force R (7 - x) before it; R from the FE's own stack spring
    # (its energy R^2 / (2 k)). Euler-Bernoulli bending plus Timoshenko shear (kappa = 5/6).
    E, nu, b, h, F = mech.material.E, mech.material.nu, mech.thickness, 6e-3, 1.0
    I, A, G = b * h**3 / 12, b * h, E / (2 * (1 + nu))
    W = e["strain_energy"]                       # the work F u / 2 of the FE deflection, J
    assert W == pytest.approx(F / (2 * study["sources"]["fem"]["port_stiffness"]["input"]), rel=1e-9)
    R = np.sqrt(2 * 20e6 * e["springs"]["stack"] * W)
    x = np.linspace(2e-3, 52e-3, 20001)
    M = F * (52e-3 - x) - R * np.clip(7e-3 - x, 0, None)
    V = np.where(x > 7e-3, F, F - R)
    beam = (np.trapezoid(M**2, x) / (2 * E * I) + np.trapezoid(V**2, x) / (2 * 5 / 6 * G * A)) / W
    overhang = F**2 * 0.045**3 / (6 * E * I) / W  # the brief's hand estimate: the 45 mm beyond the stack alone
    share = sum(e["bodies"].values())
    # 0.344 FE, 0.339 beam, 0.275 overhang: the beam leaves out the local fields at the stack's point force and at
    # the notch's root (1.5 % of the body's energy here); 5 % covers them and the coarse mesh. The overhang alone
    # is a lower bound.
    assert share == pytest.approx(beam, rel=0.05)
    assert overhang < share < 1.35 * overhang
    (line,) = [w for w in e["warnings"] if "the bodies hold" in w]
    assert "the links bend, which the PRB's rigid links leave out" in line
    assert sum(e["near_forces"].values()) < 0.1 * share  # the stack's and the tip's local fields: a small part
    k = {n: s["port_stiffness"]["input"] for n, s in study["sources"].items()}
    assert line.startswith(f"force at input: the bodies hold {100 * share:.2g} % of the strain energy (lever ")
    assert f"the PRB stiffness at input is {k['prb'] / k['fem']:.2g} x the FE's" in line
    assert f"(PRB compliance {k['prb_compliance'] / k['fem']:.2g} x)" in line
    assert k["prb"] / k["fem"] > 3                  # what the user saw: 3.63e5 against 8.48e4 N/m
    # the compliance model has the same rigid links: the pins' excess over it (4.3 against 1.6, > 1.5 x) is the
    # hinges' axial and shear compliance, and the sentence says so (it blamed the links alone, H38-2)
    assert k["prb"] / k["prb_compliance"] > 1.5 and "axial and shear compliance the pins leave out" in line
    # the numbers docs/report.md quotes (2 figures: the coarse mesh moves them by < 0.5 %)
    assert (f"{100 * share:.2g}", f"{k['prb'] / k['fem']:.2g}", f"{k['prb_compliance'] / k['fem']:.2g}") == \
        ("34", "4.3", "1.6")
    # the stack's own case: the stack takes the force, the lever neither bends nor warns
    assert study["energy"]["drive"]["springs"]["stack"] > 0.99 and not study["energy"]["drive"]["warnings"]


def test_shares_are_a_partition_and_plain_json(lever):
    import json

    _, study = lever
    for e in study["energy"].values():
        total = sum(e["hinges"].values()) + sum(e["bodies"].values()) + sum(e["springs"].values())
        assert total == pytest.approx(1.0, abs=1e-12)
        kinds = e["hinge_kinds"]["pivot"]
        assert sum(kinds.values()) == pytest.approx(1.0, abs=1e-9)
    assert json.loads(json.dumps(study["energy"])) == study["energy"]


def test_short_deep_lever_does_not_warn():
    # 15 x 16 mm lever, no stack: the pivot holds all but 0.1 % of the strain energy (the lever's bending,
    # F L^3 / (3 E I) = 1.9e-9 m/N, is 0.02 % of the FE compliance; the rest is the local field of the tip force)
    _, study = _statics(_short_deep(re.sub(r"\[\[actuator\]\][^\[]*", "", LEVER)))
    for port, e in study["energy"].items():
        assert sum(e["bodies"].values()) < 0.01, port
        assert not e["warnings"], port


def _short_deep(text: str) -> str:
    return (text.replace("[[2, -3], [52, -3], [52, 3], [2, 3]]", "[[2, -8], [17, -8], [17, 8], [2, 8]]")
            .replace("at = [7, 3]", "at = [7, 8]").replace("at = [52, 0]", "at = [17, 0]"))


def test_point_force_of_the_stack_on_a_short_deep_lever():
    # The same stack on the short deep lever: the lever's bending is negligible, but the stack acts on one node
    # of the FE mesh, whose local field puts 7 % (this mesh) to 9 % (0.5 mm elements) of the strain energy in
    # the lever, half or more of it within 3 mm of that node. The warning fires and its consequence is real:
    # the compliance model, which has everything but the bodies, is 1.13 x as stiff as the FE (docs/report.md).
    from flexdyn.fem.energy import element_energies
    from flexdyn.fem.modal import factorize

    mech, study = _statics(_short_deep(LEVER))
    e = study["energy"]["input"]
    share = sum(e["bodies"].values())
    assert 0.05 < share < 0.10
    (line,) = [w for w in e["warnings"] if "the bodies hold" in w]
    near = sum(e["near_forces"].values())     # within a quarter of the lever's 15 mm of the stack's node or the tip's
    assert share - near < BODY_SHARE < share
    assert f"{100 * near:.2g}" == "4.4"        # docs/report.md quotes it
    assert "next to the point forces (input, stack): mostly the local field of forces the FE applies" in line
    assert "the links bend" not in line
    k = {n: s["port_stiffness"]["input"] for n, s in study["sources"].items()}
    assert k["prb_compliance"] / k["fem"] == pytest.approx(1 / (1 - share), rel=0.06)  # the bodies' compliance
    model = fd.fem.build(mech, fd.fem.mesh(mech, **MESH))
    u = factorize(model.K_free)(model.port_vector("input"))
    strain, _ = element_energies(model, model.expand(u))
    mesh = model.mesh
    lever = mesh.region == mesh.region_names.index("body:lever")
    near = lever & (np.linalg.norm(mesh.nodes[mesh.cells].mean(axis=1) - [7e-3, 8e-3], axis=1) < 3e-3)
    assert strain[near].sum() >= 0.5 * strain[lever].sum()
    assert f"{k['prb_compliance'] / k['fem']:.3g}" == "1.13"


def test_warning_without_prb_stiffness_says_so():
    # a hostile case: no PRB model has a finite stiffness at the port (a port the PRB locks): the sentence says
    # so instead of printing inf or nan
    e = ModeEnergy({"pivot": 0.5}, {"lever": 0.5}, {}, {}, hinge_kinds={"pivot": {"bending": 1.0, "axial": 0.0,
                                                                                 "shear": 0.0, "other": 0.0}})
    sources = {"fem": {"port_stiffness": {"tip": 1e4}}, "prb": {"port_stiffness": {"tip": np.inf}}}
    (line,) = static_energy_warnings(e, "tip", sources)
    assert line.endswith("no PRB model has a stiffness at tip to set beside the FE's")
    assert static_energy_warnings(ModeEnergy({"pivot": 0.97}, {"lever": 0.03}, {}, {}), "tip", sources) == []
