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
    with pytest.raises(InputError, match="DOFs"):
        fd.fem.analysis.analyze(mech, n_modes=1, body_size=1e-6)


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
