"""The PRB pin model's hinge stress carries each hinge's shear and axial force, from the bodies' equilibrium.

``flexdyn.prb.static`` recovers the joint forces of the pin model from ``K_full q - f = J^T lambda`` and passes the
moment K theta, the shear and the axial force at each neck centre to ``flexdyn.prb.hinge_stress`` (the peak along
the hinge). References: statics by hand on a serial chain nobody designed the code around
(tests/mechanisms/elbow-filleted-offaxis.toml: an L arm, corner-filleted hinges along x and y, a tip load off both
axes), the output body's and the arms' equilibrium of the bridge amplifier, the compliance model (beam elements,
no joints, so no Lagrange multipliers: its forces come from the elements' deformation) on closed loops, and the
plane-stress FE's section forces and peak stress.
"""

from pathlib import Path

import numpy as np
import pytest

import flexdyn as fd
from flexdyn.hinges.strength import peak_stress
from flexdyn.prb.strength import hinge_stress

ELBOW_FILE = Path(__file__).parent / "mechanisms" / "elbow-filleted-offaxis.toml"
TIP = np.array([27e-3, 28e-3])  # the elbow arm's port, m, direction (0.8, -0.6)
CENTRES = {"root": (np.array([0.0, 0.0]), 0.0), "elbow": (np.array([23e-3, 22e-3]), np.pi / 2)}


def _by_hand(force: np.ndarray, name: str) -> tuple[float, float, float]:
    """Moment, shear and axial force of a hinge of the serial elbow arm under the tip force, by statics.

    Everything beyond the hinge is loaded by the tip force alone, so the section at x e from the neck centre
    carries M(x) = (tip - centre - x e) x F = M_c + V x: M_c the moment of F about the neck centre,
    V = -(e x F)_z, and the axial force N = F . e (tension positive)."""
    centre, axis = CENTRES[name]
    e = np.array([np.cos(axis), np.sin(axis)])
    arm = TIP - centre
    return (float(arm[0] * force[1] - arm[1] * force[0]), float(-(e[0] * force[1] - e[1] * force[0])),
            float(force @ e))


@pytest.fixture(scope="module")
def elbow():
    return fd.load(str(ELBOW_FILE))


def test_serial_chain_forces_and_stress_are_the_statics(elbow):
    # A serial chain is statically determinate: the joint forces follow from the tip force alone, so the pin
    # model's (least squares on J^T lambda) equal the hand statics up to round-off (1e-9), and so does its stress.
    force = 2.5 * np.array([0.8, -0.6])
    st = fd.prb.static(fd.prb.build(elbow), force=2.5)
    for name in CENTRES:
        moment, shear, axial = _by_hand(force, name)
        got = st.details["hinge_forces"][name]
        assert [got["moment"], got["shear"], got["axial"]] == pytest.approx([moment, shear, axial], rel=1e-9)
        expected = float(peak_stress(elbow.hinge(name).profile, elbow.thickness, moment, shear, axial))
        assert st.hinge_stresses[name] == pytest.approx(expected, rel=1e-9)
    # the elbow's shear times its flat half length (0.8 F x 2 mm) is 22 % of its centre moment (7.2 F N mm): the
    # stress is 13.2 % above the centre moment's K_t 6 M_c / (b t^2) alone (measured 55.27 vs 48.85 MPa per N)
    centre_only = hinge_stress(elbow.hinge("elbow").profile, st.details["hinge_forces"]["elbow"]["moment"], 0.0,
                               elbow.thickness)
    assert st.hinge_stresses["elbow"] > 1.10 * centre_only


def test_serial_chain_compliance_model_agrees(elbow):
    # Statics again: the compliance elements carry the same forces whatever their compliance (measured 2e-12; 1e-8
    # for the round-off of inverting the 3x3 compliance matrices, condition number ~1e7).
    pin = fd.prb.static(fd.prb.build(elbow), force=1.0)
    beam = fd.prb.static(fd.prb.build(elbow, hinge_model="compliance"), force=1.0)
    for name in CENTRES:
        assert pin.hinge_stresses[name] == pytest.approx(beam.hinge_stresses[name], rel=1e-8)
        for key in ("moment", "shear", "axial"):
            assert pin.details["hinge_forces"][name][key] == pytest.approx(beam.details["hinge_forces"][name][key],
                                                                           rel=1e-8, abs=1e-12)


def test_serial_chain_against_the_fe(elbow):
    # Plane-stress FE of the whole part, 1 N at the tip. Its section forces through the same beam formula
    # ("closed_form") measured within 0.3 % of the pin model (root 170.11 vs 170.10 MPa, elbow 55.11 vs 55.27):
    # 2 % as for the section forces of tests/test_hinge_stress_along.py (2D mesh, slice average). The FE's own peak
    # (169.4, 58.3 MPa at 4 across; 171.1, 58.8 at 8) is -0.4 / +5.6 % from the pin model: 10 % for the fillets'
    # concentration beyond Roark's K_t. It is not below the beam value by more than its mesh error (the root's
    # peak moves +1.0 % from 4 to 8 across): 2 %. (The former 177.4 MPa at the root was a nodal artefact at the
    # fillet's end, where the notch meets its zone's cut tangentially; fem.static now extrapolates from the
    # quadrature points.)
    model = fd.fem.build(elbow, fd.fem.mesh(elbow))
    fe = fd.fem.static(model, force=1.0)
    pin = fd.prb.static(fd.prb.build(elbow), force=1.0)
    for name in CENTRES:
        assert pin.hinge_stresses[name] == pytest.approx(fe.details["neck"][name]["closed_form"], rel=0.02)
        assert pin.hinge_stresses[name] == pytest.approx(fe.hinge_stresses[name], rel=0.10)
        assert fe.hinge_stresses[name] > 0.98 * pin.hinge_stresses[name]
    # the stroke takes the same stress over a stiffness the pin model overestimates by 3.3 % (tip 589.8 vs 570.9
    # N/m: the notches' roots turn in the bodies): measured -3.6 % on the FE's (2506.9 vs 2600.6 um; -2.7 % at 8
    # across), 5 %
    assert pin.stroke["tip"] == pytest.approx(fe.stroke["tip"], rel=0.05)


def test_circular_notch_lever_is_unchanged():
    # single-hinge-lever (circular notch, 1 N at the tip): shear 1 N, no axial force; the notch thickens faster
    # than M_c + V x grows, so the peak stays the K_t-raised neck centre, K_t 6 K theta / (b t^2), to 1e-12.
    mech = fd.load_example("single-hinge-lever")
    st = fd.prb.static(fd.prb.build(mech), force=1.0)
    forces = st.details["hinge_forces"]["H1"]
    assert abs(forces["shear"]) == pytest.approx(1.0, rel=1e-9) and abs(forces["axial"]) < 1e-9
    centre_only = hinge_stress(mech.hinge("H1").profile, forces["moment"], 0.0, mech.thickness)
    assert st.hinge_stresses["H1"] == pytest.approx(centre_only, rel=1e-12)


def test_parallelogram_closed_loop_against_the_compliance_model():
    # Closed loop (4 joints, 9 body coordinates, 1 DOF). Each leg takes half the drive force as shear (symmetry)
    # and the legs' axial forces are equal and opposite. The compliance model (no joints) gives the same forces to
    # 1e-4 (its necks stretch and shear under them, measured 1.1e-4 on N): 1e-3; the stresses too (measured 2e-4).
    # Against the centre moment alone the axial stress N/(b t) adds 0.57 % (23.19 -> 23.32 MPa).
    mech = fd.load_example("parallelogram")
    pin = fd.prb.static(fd.prb.build(mech), force=1.0)
    beam = fd.prb.static(fd.prb.build(mech, hinge_model="compliance"), force=1.0)
    axial = [pin.details["hinge_forces"][h]["axial"] for h in pin.hinge_stresses]
    assert sum(axial) == pytest.approx(0.0, abs=1e-9)
    for name, stress in pin.hinge_stresses.items():
        got, ref = pin.details["hinge_forces"][name], beam.details["hinge_forces"][name]
        assert abs(got["shear"]) == pytest.approx(0.5, rel=1e-9)
        assert got["axial"] == pytest.approx(ref["axial"], rel=1e-3)
        assert got["moment"] == pytest.approx(ref["moment"], rel=1e-3)
        assert stress == pytest.approx(beam.hinge_stresses[name], rel=1e-3)
        centre_only = hinge_stress(mech.hinge(name).profile, got["moment"], 0.0, mech.thickness)
        assert stress - centre_only == pytest.approx(abs(got["axial"]) / (mech.thickness * mech.hinge(name).profile.t),
                                                       rel=1e-6)


def test_bridge_output_load_goes_through_the_arms():
    # Bridge amplifier loaded at its output (1 N): the output body's equilibrium gives each of its two hinges half
    # the force as shear (symmetry, 1e-9; the hinges' axes are along x). Each arm (11 mm along x, 1.5 mm along y)
    # is nearly a two-force member: axial force (F/2) 11/1.5 = 3.667 N, less the springs' moments' share
    # (M1 + M2) / 1.5 mm, 2.3 %: 3 %. The centre moment alone gave 0.47 MPa; with the shear and the axial force
    # 5.00 MPa, against 5.23 MPa for the compliance model (its necks' axial stretch lets the arms turn more, which
    # raises the moments: 1.0e-4 vs 0.64e-4 N m) and 5.45 MPa from the FE's section forces: 8 % for both.
    mech = fd.load_example("bridge-amplifier")
    pin = fd.prb.static(fd.prb.build(mech), input_port="output", force=1.0)
    beam = fd.prb.static(fd.prb.build(mech, hinge_model="compliance"), input_port="output", force=1.0)
    for name, stress in pin.hinge_stresses.items():
        forces = pin.details["hinge_forces"][name]
        assert abs(forces["shear"]) == pytest.approx(0.5, rel=1e-9)
        assert abs(forces["axial"]) == pytest.approx(0.5 * 11 / 1.5, rel=0.03)
        assert stress == pytest.approx(beam.hinge_stresses[name], rel=0.08)
        assert stress > 5 * hinge_stress(mech.hinge(name).profile, forces["moment"], 0.0, mech.thickness)


def test_stroke_uses_the_full_stress_and_allowable_rotation_the_pure_moment():
    # Stroke: the port's displacement when the worst hinge reaches yield / safety factor under the full stress, so
    # stroke x (worst stress per N) / allowable = the port compliance (exact, 1e-9). The allowable rotation stays
    # the pure-moment number sigma_allow / (K_t 6 K / (b t^2)).
    mech = fd.load(str(Path(__file__).parent / "mechanisms" / "upright-leaf-cantilever.toml"))
    model = fd.prb.build(mech)
    st = fd.prb.static(model, force=1.0, safety_factor=2.0)
    allowable = mech.material.yield_strength / 2.0
    compliance = st.details["port_compliance"]["top"]["top"]
    assert st.stroke["top"] == pytest.approx(compliance * allowable / st.hinge_stresses["leaf"], rel=1e-9)
    profile = mech.hinge("leaf").profile
    per_rad = 6.0 * model.hinge_stiffness["leaf"] / (mech.thickness * profile.t**2)  # a leaf: K_t = 1
    assert st.details["allowable_rotation"]["leaf"] == pytest.approx(allowable / per_rad, rel=1e-9)


def test_several_port_loads_and_the_lumped_model():
    # A load case on two ports is the sum of the single-port ones (linear statics: the forces add, 1e-9), and
    # a lumped description (no joints) keeps the moment alone.
    mech = fd.load_example("bridge-amplifier")
    model = fd.prb.build(mech)
    both = fd.prb.static(model, loads={"push-left": 2.0, "output": -1.0}).details["hinge_forces"]
    left = fd.prb.static(model, input_port="push-left", force=2.0).details["hinge_forces"]
    out = fd.prb.static(model, input_port="output", force=-1.0).details["hinge_forces"]
    for name, forces in both.items():
        for key, value in forces.items():
            assert value == pytest.approx(left[name][key] + out[name][key], rel=1e-9, abs=1e-12)
    lumped = fd.prb.static(fd.prb.build(fd.load_example("paper-lumped")))
    assert all(f["shear"] == 0.0 and f["axial"] == 0.0 for f in lumped.details["hinge_forces"].values())


def test_redundant_joints_split_like_equal_legs():
    # Three legs under one stage (tests/mechanisms/three-leg-stage.toml): the joints' 12 rows have rank 11, the
    # legs' axial forces are indeterminate in the pin model, and the least-norm split removes the self-stress
    # (1 : -2 : 1), which for three equal legs is the split of equal axial stiffness: the middle leg carries none,
    # the outer ones N = (F h - |sum of the feet's moments|) / (2 x 25 mm) (moment balance about the feet,
    # h = 53 mm), to 1e-9. The compliance model shares them by the hinges' stiffness: 1e-3 (measured 6e-5 on N, 1e-4 on
    # the stresses). The assumptions say so.
    mech = fd.load(str(Path(__file__).parent / "mechanisms" / "three-leg-stage.toml"))
    pin = fd.prb.static(fd.prb.build(mech), force=1.0)
    beam = fd.prb.static(fd.prb.build(mech, hinge_model="compliance"), force=1.0)
    forces = pin.details["hinge_forces"]
    feet = sum(forces[f"{leg} foot"]["moment"] for leg in ("left", "middle", "right"))
    expected = (1.0 * 53e-3 + feet) / 50e-3  # the feet's moments (< 0 here) act against the overturning one
    assert forces["left foot"]["axial"] == pytest.approx(expected, rel=1e-9)
    assert forces["right head"]["axial"] == pytest.approx(-expected, rel=1e-9)
    assert abs(forces["middle foot"]["axial"]) < 1e-9 * expected
    for name, stress in pin.hinge_stresses.items():
        assert abs(forces[name]["shear"]) == pytest.approx(1 / 3, rel=1e-9)  # 2 K theta / L per equal leg
        assert forces[name]["axial"] == pytest.approx(beam.details["hinge_forces"][name]["axial"], rel=1e-3,
                                                      abs=1e-9)
        assert stress == pytest.approx(beam.hinge_stresses[name], rel=1e-3)
    assert any("1 of the joints' 12 constraints are redundant" in a for a in pin.assumptions)
    assert not any("redundant" in a for a in fd.prb.static(fd.prb.build(fd.load_example("parallelogram"))).assumptions)


DOCS = Path(__file__).parents[1] / "docs" / "prb.md"
SOURCES = {"upright-leaf-cantilever": Path(__file__).parent / "mechanisms" / "upright-leaf-cantilever.toml",
           "elbow-filleted-offaxis": ELBOW_FILE}


def _docs_rows():
    """The rows of docs/prb.md's pin-stress table (bench/prb_pin_stress.py --docs): case, port, hinge, numbers."""
    lines = DOCS.read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| case, 1 N at | hinge | centre moment"))
    for line in lines[start + 2:]:
        if not line.startswith("| `"):
            return
        cells = [c.strip() for c in line.strip("|").split("|")]
        name, port = cells[0].split(", ")
        yield name.strip("`"), port, cells[1], [float(c) for c in cells[2:5]], cells[7].split(" / ")


def test_docs_table_matches_the_pin_and_compliance_models():
    # The PRB columns of the table docs/prb.md quotes, recomputed (the FE columns are bench/prb_pin_stress.py's):
    # printed to 4 significant digits, so rel 5e-4.
    rows = list(_docs_rows())
    assert len(rows) >= 7
    for name, port, hinge, (centre, pin, beam), strokes in rows:
        source = SOURCES.get(name)
        mech = fd.load(str(source)) if source else fd.load_example(name)
        st = fd.prb.static(fd.prb.build(mech), input_port=port, force=1.0)
        compliance = fd.prb.static(fd.prb.build(mech, hinge_model="compliance"), input_port=port, force=1.0)
        moment = st.details["hinge_forces"][hinge]["moment"]
        got = [hinge_stress(mech.hinge(hinge).profile, moment, 0.0, mech.thickness), st.hinge_stresses[hinge],
               compliance.hinge_stresses[hinge]]
        assert [g / 1e6 for g in got] == pytest.approx([centre, pin, beam], rel=5e-4), (name, port)
        assert st.stroke[port] * 1e6 == pytest.approx(float(strokes[1]), rel=5e-4), (name, port)
        assert compliance.stroke[port] * 1e6 == pytest.approx(float(strokes[2]), rel=5e-4), (name, port)
