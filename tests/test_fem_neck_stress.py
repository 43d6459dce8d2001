"""The FE peak stress of a notch hinge carrying shear converges to the neck, and the inputs the FE model leaves out
are said (H28 findings 1, 8 and 5a).

A circular or corner-filleted notch meets the cut that ends its hinge zone tangentially, so the mesh has an element
with a zero angle at the tangent point; the displacement gradient evaluated at that node (the element's own
polynomial at its corner) gave a peak two to four times the neck's, at the notch's end where the nominal stress is
near zero, and the FE stroke built on it did not converge (a new user's lever: 81.8 / 110.8 / 250.4 um at 2 / 4 / 8
elements across the neck). Reference: the closed form from the FE's own section forces (K_t on the bending, the
largest along the neck under the shear), which converges, and mesh convergence of the peak itself.
"""

import numpy as np
import pytest

import flexdyn as fd
from flexdyn.errors import InputError

# a lever on one notch hinge held by a stiff stack near it, loaded across at its tip: the hinge carries mostly
# shear (the moment changes sign along the neck);
# the lever is taller than the notch's end face, as a new user draws it
LEVER = """
name = "neck stress lever"
length_unit = "mm"
material = "AISI 1045"

[plate]
thickness = "5 mm"

[[body]]
name = "ground"
fixed = true
outline = [[-12, -8], [-{half}, -8], [-{half}, 8], [-12, 8]]

[[body]]
name = "arm"
outline = [[{half}, -2.5], [30, -2.5], [30, 2.5], [{half}, 2.5]]

[[hinge]]
name = "flexure"
between = ["ground", "arm"]
at = [0, 0]
axis = "0 deg"
profile = {profile}

[[port]]
name = "tip"
body = "arm"
at = [30, 0]
direction = [0, 1]
[[port]]
name = "drive"
body = "arm"
at = [5, 2.5]
direction = [0, 1]
[[actuator]]
name = "stack"
port = "drive"
stiffness = "20 N/um"
"""

PROFILES = {"circular": ('{ type = "circular", R = "1.5 mm", t = "0.3 mm" }', 1.5),
            "corner-filleted": ('{ type = "corner-filleted", l = "3 mm", r = "0.8 mm", t = "0.3 mm" }', 1.5)}


@pytest.fixture(scope="module", params=list(PROFILES))
def two_meshes(request):
    profile, half = PROFILES[request.param]
    mech = fd.mechanism.loads(LEVER.format(profile=profile, half=half), source=f"{request.param}.toml")
    return mech, [fd.fem.static(fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=n)), input_port="tip")
                  for n in (2, 4)]


def test_the_peak_under_shear_is_at_the_neck_converges_and_matches_the_closed_form(two_meshes):
    mech, (coarse, fine) = two_meshes
    zone = fd.fem.geometry.hinge_zone(mech.hinges[0])
    for st in (coarse, fine):
        neck = st.details["neck"]["flexure"]
        x, y = fd.fem.geometry.local_coordinates(zone, np.array([neck["at"]]))[0]
        h = float(zone.thickness(np.array([x]))[0])
        # at the neck, on its surface: where the profile is within 30 % of its thinnest (measured: x = 0.31-0.34 mm
        # on the circle, 0.77 mm at the start of the fillets of the flat neck, h < 1.03 t); the artefact sat at the
        # notch's end, x = 1.5 mm, where h = 3.3 mm (circle) or 1.9 mm
        assert h < 1.3 * zone.t_min and abs(abs(y) - h / 2) < 0.02 * h
        assert not neck["singular"] and st.hinge_stresses["flexure"] == neck["von_mises"]
        # FE over the closed form with K_t: measured 1.08-1.11 here and on the H28 levers (the closed
        # form's K_t is for pure bending; under shear the peak sits off-centre, where the flank's curvature and the
        # shear stress add to it); the artefact was 2.3-5.0 times the closed form
        assert 1.0 < neck["von_mises"] / neck["closed_form"] < 1.2
    # mesh convergence: measured 0.2-0.4 % between 2 and 4 across (stroke 1.4-1.7 %; the peak moves by 0.03-0.3 %
    # between 4 and 8, bench/fem_neck_stress.py); the artefact moved by 34-46 %
    assert fine.hinge_stresses["flexure"] == pytest.approx(coarse.hinge_stresses["flexure"], rel=0.03)
    assert fine.stroke["tip"] == pytest.approx(coarse.stroke["tip"], rel=0.03)


def test_a_body_size_far_below_the_part_is_refused_before_any_allocation():
    """1 um on a 42 mm part asks for about 1e9 DOFs: refused as too large (an InputError naming the size), not a
    MemoryError from the estimator's own grid (it allocated 35.6 GiB)."""
    mech = fd.mechanism.loads(LEVER.format(profile=PROFILES["circular"][0], half=1.5), source="lever.toml")
    est = fd.fem.estimate.estimate(mech, elements_across_neck=4, body_size=1e-6)
    assert est.dofs > 1e8  # about 2 (42 mm x 16 mm / 1 um^2) / 0.94 ... : far above any limit
    with pytest.raises(InputError, match="DOFs") as refused:
        fd.fem.analysis.analyze(mech, n_modes=1, body_size=1e-6)
    # the ways out offered: a coarser body size; not fewer elements across the neck, which the bodies' size
    # outweighs here (it was offered with the same count)
    ways = str(refused.value).split("Make it smaller")[1]
    assert "body_size" in ways and "elements_across_neck" not in ways


def test_hinge_dampers_left_out_of_the_fe_model_are_said():
    text = LEVER.format(profile=PROFILES["circular"][0], half=1.5).replace(
        'axis = "0 deg"', 'axis = "0 deg"\ndamping = "2e-4 N m s/rad"')
    mech = fd.mechanism.loads(text, source="damped.toml")
    model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2))
    said = [a for a in model.assumptions if "hinge dampers" in a]
    assert len(said) == 1 and "'flexure' 0.0002 N m s/rad" in said[0]
    undamped = fd.mechanism.loads(LEVER.format(profile=PROFILES["circular"][0], half=1.5), source="plain.toml")
    assert not [a for a in fd.fem.build(undamped, fd.fem.mesh(undamped, elements_across_neck=2)).assumptions
                if "hinge dampers" in a]


# a stiff lever (10 mm tall) on one circular hinge, with a point mass at its tip that has an inertia of its own
STIFF_LEVER = """
name = "stiff lever with a rotating payload"
length_unit = "mm"
material = "Al 7075-T6"

[plate]
thickness = "5 mm"

[[body]]
name = "ground"
fixed = true
outline = [[-12, -8], [-1.5, -8], [-1.5, 8], [-12, 8]]

[[body]]
name = "arm"
outline = [[1.5, -5], [30, -5], [30, 5], [1.5, 5]]

[[hinge]]
name = "flexure"
between = ["ground", "arm"]
at = [0, 0]
axis = "0 deg"
profile = { type = "circular", R = "1.5 mm", t = "0.3 mm" }

[[point_mass]]
name = "payload"
body = "arm"
at = [25, 0]
mass = "2 g"
inertia = "{inertia} kg m^2"
"""


def test_a_point_mass_inertia_enters_the_fe_as_in_the_prb():
    """The first mode is the arm rotating on its hinge: f^2 = K / (2 pi)^2 / (J_0 + J), so
    (f(0) / f(J))^2 - 1 = J / J_0, whatever K is. The FE's ratio must be the PRB's (J_0: the rigid arm and the
    payload's m d^2 about the hinge) within 2 %: the arm is not quite rigid and turns about a point near, not at,
    the notch centre (measured 0.04 % at 2 and 4 across). Before, the FE dropped J: ratio 0."""
    mechs = {j: fd.mechanism.loads(STIFF_LEVER.replace("{inertia}", j), source=f"J{j}.toml") for j in ("0", "1e-5")}
    fmesh = fd.fem.mesh(mechs["0"], elements_across_neck=2)  # the inertia does not change the mesh
    models = {j: fd.fem.build(mech, fmesh) for j, mech in mechs.items()}
    fe = {j: fd.fem.modal(model, n_modes=1).frequencies[0] for j, model in models.items()}
    pin = {j: fd.prb.modal(fd.prb.build(mech), n_modes=1).frequencies[0] for j, mech in mechs.items()}
    j0 = fd.prb.build(mechs["0"]).M[0, 0]  # kg m^2 about the hinge
    assert (pin["0"] / pin["1e-5"]) ** 2 - 1 == pytest.approx(1e-5 / j0, rel=1e-6)  # the PRB: exactly J / J_0
    assert (fe["0"] / fe["1e-5"]) ** 2 - 1 == pytest.approx(1e-5 / j0, rel=0.02)
    assert any("own inertia" in a for a in models["1e-5"].assumptions)
    assert not any("own inertia" in a for a in models["0"].assumptions)
    assert not any("inertia is neglected" in a for a in models["1e-5"].assumptions)


@pytest.mark.skipif(fd.fem.calculix.ccx_path() is None, reason="CalculiX (ccx) not installed")
def test_the_point_mass_inertia_matches_calculix_on_the_same_mesh(tmp_path):
    """The deck carries J as a mass on a node tied (*EQUATION) to the same fitted rotation: CalculiX's first
    frequencies on the same mesh within 1e-3 (measured 1e-4 to 4e-4, as without J, tests/test_fem_calculix.py)."""
    mech = fd.mechanism.loads(STIFF_LEVER.replace("{inertia}", "1e-5"), source="J.toml")
    model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2))
    ours = fd.fem.modal(model, n_modes=2).frequencies
    check = fd.fem.calculix.cross_check_modal(model, ours, tmp_path, n_modes=2)
    assert check["max_relative_difference"] < 1e-3
    without = fd.mechanism.loads(STIFF_LEVER.replace("{inertia}", "0"), source="J0.toml")
    assert ours[0] < 0.5 * fd.fem.modal(fd.fem.build(without, model.mesh), n_modes=1).frequencies[0]  # J acts


def test_a_neck_thinnest_at_its_end_gets_its_section_forces_and_its_corner_flagged():
    # a tapered custom contour (0.6 mm at the ground's end face, 0.4 mm at the arm's): the section forces were
    # averaged over a slice symmetric about the thinnest section inside the neck, empty here, and divided by its
    # length, 0 (a ZeroDivisionError tests/test_fuzz.py found). Averaged over the whole neck they are the tip
    # force's: V = 1 N and M_c = 1 N x 30 mm at the neck's centre, the forces peak_stress takes, measured to 1e-8
    # at 2 across (the FE's section integrals over whole cuts are in equilibrium); the closed form is the PRB's
    # (the same formula on the same forces). The contour meets the arm, 5 mm tall, at a sharp re-entrant corner
    # at its thin end, where the FE peak is singular (257 / 332 / 413 MPa at 2 / 4 / 8 across): flagged, and the
    # hinge's stress is the closed form.
    profile = '{ type = "custom", l = "4 mm", h = [["-2 mm", "0.6 mm"], ["2 mm", "0.4 mm"]] }'
    mech = fd.mechanism.loads(LEVER.format(profile=profile, half=2.0).split("[[actuator]]")[0], source="taper.toml")
    st = fd.fem.static(fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2)), input_port="tip")
    neck = st.details["neck"]["flexure"]
    assert neck["shear"] == pytest.approx(1.0, rel=1e-6) and neck["moment"] == pytest.approx(0.030, rel=1e-6)
    pin = fd.prb.static(fd.prb.build(mech), input_port="tip")
    assert neck["closed_form"] == pytest.approx(pin.hinge_stresses["flexure"], rel=1e-6)
    assert neck["singular"] and neck["von_mises"] > neck["closed_form"]
    assert st.hinge_stresses["flexure"] == neck["closed_form"]
