"""Peak stress along a hinge, M(x) = M_c + V x (flexdyn.hinges.strength.peak_stress, flexdyn.prb.hinge_stress).

References: the cantilever leaf's root moment F (d + l/2) (statics), a dense 400 001-point evaluation of the beam
stress for every contour (brute force), and the plane-stress FE of tests/mechanisms/upright-leaf-cantilever.toml
(t/l = 0.05, a sideways 1 N at 16 mm from the leaf centre: root moment 20 mN m, 150 MPa on b t^2 = 5 x 0.4^2 mm^3).
"""

import dataclasses
import importlib
from pathlib import Path

import numpy as np
import pytest

import flexdyn as fd
from flexdyn.errors import InputError
from flexdyn.hinges.strength import max_stress, peak_stress
from flexdyn.prb.strength import hinge_stress

LEAF_FILE = Path(__file__).parent / "mechanisms" / "upright-leaf-cantilever.toml"
ROOT_STRESS = 6 * 1.0 * 20e-3 / (5e-3 * 0.4e-3**2)  # 6 F (d + l/2) / (b t^2) = 150 MPa
PROFILES = [("circular", {"R": 4.7e-3, "t": 0.6e-3}), ("elliptical", {"a": 4e-3, "c": 2e-3, "t": 0.5e-3}),
            ("corner-filleted", {"l": 6e-3, "r": 1e-3, "t": 0.5e-3}),
            ("hyperbolic", {"l": 6e-3, "t": 0.5e-3, "H": 5e-3}), ("parabolic", {"l": 6e-3, "t": 0.5e-3, "H": 5e-3}),
            ("leaf", {"l": 5e-3, "t": 0.5e-3})]


@pytest.mark.parametrize(("d", "force", "axial"), [(43e-3, 1.0, 0.0), (4e-3, -3.0, 2.0), (0.0, 1.0, 0.0)])
def test_leaf_cantilever_peaks_at_the_root(d, force, axial):
    # Tip force F at d from the leaf centre: M_c = F d, V = F, root moment F (d + l/2). Both ends are samples and
    # h is uniform, so the match is exact up to round-off (rtol 1e-12).
    leaf, b = fd.hinges.make_profile("leaf", l=6e-3, t=0.4e-3), 6e-3
    expected = 6 * abs(force) * (d + 3e-3) / (b * 0.4e-3**2) + abs(axial) / (b * 0.4e-3)
    got = float(peak_stress(leaf, b, moment=force * d, shear=force, axial=axial))
    assert got == pytest.approx(expected, rel=1e-12)
    assert hinge_stress(leaf, force * d, axial, b, shear=force) == pytest.approx(expected, rel=1e-12)
    # the centre moment alone (the old PRB number) is low by l / (2 d + l)
    assert float(max_stress(leaf, b, force * d)) < got


@pytest.mark.parametrize(("kind", "params"), PROFILES)
@pytest.mark.parametrize(("moment", "shear"), [(0.05, 1.0), (0.0, 1.0), (0.05, -20.0)])
def test_beam_stress_matches_a_dense_evaluation(kind, params, moment, shear):
    # Nominal stress (K_t 1) so that only the sampling differs from the 400 001-point maximum: the 2 x 401
    # abscissae miss the true peak by < 2e-4 on these contours (measured), so rtol 5e-4.
    profile, b, axial = fd.hinges.make_profile(kind, **params), 5e-3, 2.0
    x = np.linspace(-profile.length / 2, profile.length / 2, 400_001)
    h = profile.thickness(x)
    dense = np.max(6 * np.abs(moment + shear * x) / (b * h**2) + axial / (b * h))
    got = float(peak_stress(profile, b, moment, shear, axial, kt_model="nominal"))
    assert got == pytest.approx(dense, rel=5e-4)
    assert got <= dense * (1 + 1e-12)  # a sample of the same function can not exceed its maximum


def test_circular_notch_keeps_its_peak_at_the_neck():
    # single-hinge-lever's FE section forces for 1 N at the tip (M_c 63.9 mN m, V 0.925 N): the notch thickens
    # faster than M grows, so the K_t-raised neck stress stays the peak: unchanged to 1e-12.
    notch, b = fd.hinges.make_profile("circular", R=4.7e-3, t=0.6e-3), 10e-3
    centre = float(peak_stress(notch, b, 63.9e-3, 0.0, 1.2))
    assert float(peak_stress(notch, b, 63.9e-3, 0.925, 1.2)) == pytest.approx(centre, rel=1e-12)
    assert centre == pytest.approx(abs(float(max_stress(notch, b, 63.9e-3))) + 1.2 / (b * 0.6e-3), rel=1e-12)


@pytest.mark.parametrize(("kwargs", "parameter"), [({"shear": float("nan")}, "shear"),
                                                   ({"axial": float("inf")}, "axial"),
                                                   ({"moment": float("nan")}, "moment"), ({"b": -1e-3}, "b"),
                                                   ({"samples": 1}, "samples")])
def test_hostile_input_names_the_entry(kwargs, parameter):
    leaf = fd.hinges.make_profile("leaf", l=6e-3, t=0.4e-3)
    args = {"b": 6e-3, "moment": 0.01} | kwargs
    with pytest.raises(InputError) as error:
        peak_stress(leaf, **args)
    assert error.value.parameter == parameter


@pytest.fixture(scope="module")
def leaf_fe():
    mech = fd.load(str(LEAF_FILE))
    model = fd.fem.build(mech, fd.fem.mesh(mech))
    return mech, model, fd.fem.static(model, force=1.0)


def _centre_section_forces(mech, model, result):
    """FE section forces over a slice one neck thickness long at the leaf's centre (x = 0)."""
    fem_static = importlib.import_module("flexdyn.fem.static")
    geometry = importlib.import_module("flexdyn.fem.geometry")
    zone = geometry.hinge_zone(mech.hinge("leaf"))
    centred = dataclasses.replace(zone, x=np.array([0.0]), h=np.array([zone.t_min]))
    elements = np.flatnonzero(model.mesh.region == model.mesh.region_names.index("hinge:leaf"))
    return fem_static._section_forces(model, model.expand(result.deflection), elements, centred)


def test_fe_forces_at_the_centre_give_the_root_stress(leaf_fe):
    # FE: M_c = 15.90 mN m, V = 0.992 N (hand 16 mN m, 1 N) -> 150.8 MPa; the FE's own peak (von Mises over the
    # leaf away from the clamp) 146.6 MPa. 2 % on the section forces (2D mesh, slice average) and 4 % FE vs beam.
    mech, model, result = leaf_fe
    moment, axial, shear = _centre_section_forces(mech, model, result)
    assert abs(moment) == pytest.approx(16e-3, rel=0.02)
    assert abs(shear) == pytest.approx(1.0, rel=0.02)
    profile = mech.hinge("leaf").profile
    assert float(peak_stress(profile, mech.thickness, moment, shear, axial)) == pytest.approx(ROOT_STRESS, rel=0.02)
    assert result.hinge_stresses["leaf"] == pytest.approx(ROOT_STRESS, rel=0.04)


def test_compliance_model_stress_is_the_root_stress():
    # The compliance element's end forces carried along the leaf: Euler-Bernoulli statics, so within 1e-6.
    mech = fd.load(str(LEAF_FILE), hinge_model="compliance")
    st = fd.prb.static(fd.prb.build(mech), force=1.0)
    assert st.hinge_stresses["leaf"] == pytest.approx(ROOT_STRESS, rel=1e-6)
    # the centre moment alone, F d = 16 mN m, would give 6 x 16 mN m / (b t^2) = 120 MPa, low by l / (2 d + l)
    forces = st.details["hinge_forces"]["leaf"]
    assert abs(forces["moment"]) == pytest.approx(16e-3, rel=1e-6)
    assert abs(forces["shear"]) == pytest.approx(1.0, rel=1e-6)


def test_prb_pin_stress_is_the_root_stress():
    # The pin carries the joint's force (here F sideways: shear V = F, no axial force) besides K theta = F d, so
    # the leaf's stress is the root's 6 F (d + l/2) / (b t^2): rigid-body statics, exact up to round-off (1e-9).
    st = fd.prb.static(fd.prb.build(fd.load(str(LEAF_FILE))), force=1.0)
    assert st.hinge_stresses["leaf"] == pytest.approx(ROOT_STRESS, rel=1e-9)
    forces = st.details["hinge_forces"]["leaf"]
    assert abs(forces["moment"]) == pytest.approx(16e-3, rel=1e-9)  # K theta = F d, d = l/2 + P = 16 mm
    assert abs(forces["shear"]) == pytest.approx(1.0, rel=1e-9) and abs(forces["axial"]) < 1e-9


def test_fe_closed_form_column_is_the_root_stress(leaf_fe):
    # compare's "closed form (FE forces)": 89.3 MPa before (the section at x = -l/2, half its slice off the
    # leaf), 150.8 MPa now; 2 % as for the section forces above.
    _, _, result = leaf_fe
    assert result.details["neck"]["leaf"]["closed_form"] == pytest.approx(ROOT_STRESS, rel=0.02)
