"""The FE stress of a leaf that meets its bodies at sharp re-entrant corners: a singular field, so a peak that grows
with every mesh refinement, must not be the hinge's stress or set the stroke (a new user's leaf parallelogram: the
FE stroke went 1603, 1300, 977, 776 um at 2, 4, 8, 16 elements across the neck).

Reference: the leaves' nominal root stress by statics, which the PRB pin model gives here (each leaf carries a
quarter of the shear and a moment K theta + V l / 2 at its root; 40.25 MPa per N by hand), and mesh convergence of
the FE's own section forces.
"""

from pathlib import Path

import pytest

import flexdyn as fd

PARALLELOGRAM = Path(__file__).parent / "mechanisms" / "leaf-parallelogram.toml"
CANTILEVER = Path(__file__).parent / "mechanisms" / "upright-leaf-cantilever.toml"


@pytest.fixture(scope="module")
def two_meshes():
    mech = fd.load(str(PARALLELOGRAM))
    return mech, [fd.fem.static(fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=n)), input_port="edge")
                  for n in (2, 6)]


def test_the_peak_at_a_sharp_corner_is_flagged_and_grows_with_the_mesh(two_meshes):
    _, (coarse, fine) = two_meshes
    for name in ("A1", "A2", "B1", "B2"):
        a, b = coarse.details["neck"][name], fine.details["neck"][name]
        assert a["singular"] and b["singular"]
        # measured +45 % (A2: 48.2 -> 69.8 MPa): a converging field would move by < 2 % between these meshes
        assert b["von_mises"] > 1.2 * a["von_mises"]
        assert "singular" in " ".join(fine.assumptions)


def test_the_hinge_stress_and_the_stroke_converge_to_the_nominal_root_stress(two_meshes):
    mech, (coarse, fine) = two_meshes
    pin = fd.prb.static(fd.prb.build(mech), input_port="edge")
    for name in ("A1", "A2", "B1", "B2"):
        # the section forces of two meshes (a slice average of the FE stresses): measured 0.6-2.7 % apart: 3 %
        assert fine.hinge_stresses[name] == pytest.approx(coarse.hinge_stresses[name], rel=0.03)
        # the nominal root stress by statics (rigid links; the FE's links bend a little and share the moment):
        # measured 2.3-2.7 % apart: 5 %
        assert fine.hinge_stresses[name] == pytest.approx(pin.hinge_stresses[name], rel=0.05)
        assert fine.hinge_stresses[name] == fine.details["neck"][name]["closed_form"]
    assert pin.hinge_stresses["A2"] == pytest.approx(40.25e6, rel=1e-9)  # by hand, see the module text
    # the stroke from it: 1903 and 1909 um (was 1603 and 1138 um from the singular peak)
    assert fine.stroke["edge"] == pytest.approx(coarse.stroke["edge"], rel=0.01)
    assert fine.stroke["edge"] == pytest.approx(pin.stroke["edge"], rel=0.08)  # measured +5.6 %: links' bending


def test_a_peak_away_from_a_sharp_corner_stays_the_fe_peak():
    # a leaf cantilever: its root corners touch the clamp (left out of the peak, as every clamp's), so the peak is
    # the FE's own near the root and converges; a circular notch has no sharp corner at all
    for path, name in ((CANTILEVER, "leaf"), (None, "H1")):
        mech = fd.load(str(path)) if path else fd.load_example("single-hinge-lever")
        st = fd.fem.static(fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2)))
        neck = st.details["neck"][name]
        assert not neck["singular"] and st.hinge_stresses[name] == neck["von_mises"] == neck["stress"]
