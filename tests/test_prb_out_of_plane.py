"""A plate not much thicker than a neck: the planar models' first mode may not be the part's first mode.

A new user's inch-drawn lever on a circular notch (t 0.508 mm) cut from a 0.3 mm plate: `analyze` gave 57.8 Hz,
in the plane, with no warning, while the part's first mode is out of the plane (3D FE: 20.4 Hz, the in-plane
one 55.8 Hz). The warning's estimate is the Euler-Bernoulli ratio of the neck's out-of-plane to in-plane bending
stiffness, b^2 int h^-3 / int h^-1, whose square root scales the frequency.
"""

from pathlib import Path

import pytest

import flexdyn as fd
from flexdyn.hinges import make_profile
from flexdyn.hinges.quadrature import moments
from flexdyn.prb.analysis import analyze

LEVER = Path(__file__).parent / "mechanisms" / "inch-lever.toml"


def _warning(mech) -> str:
    found = [w for w in analyze(mech).warnings if "out of the plane" in w]
    assert len(found) <= 1
    return found[0] if found else ""


def test_a_plate_thinner_than_the_neck_warns_and_the_3d_fe_agrees():
    mech = fd.load(str(LEVER), overrides={"plate.thickness": "0.3 mm"})
    text = _warning(mech)
    assert "b/t = 0.59" in text and "0.43 times its in-plane frequency" in text
    # the 3D FE (one element across the neck: measured 20.41 / 55.79 Hz, 20.27 / 55.62 at four): the first
    # mode is out of the plane, at 0.366 of the first in-plane one; the warning's 0.43 neglects the body's
    # out-of-plane inertia and the neck's torsion: 25 %
    fe = fd.fem.analyze(mech, idealization="3d", n_modes=2, elements_across_neck=1)
    kinds = list(fe.modes.kinds)
    assert kinds[0] == "out-of-plane" and "in-plane" in kinds
    ratio = fe.modes.frequencies[0] / fe.modes.frequencies[kinds.index("in-plane")]
    assert ratio == pytest.approx(0.43, rel=0.25)


def test_a_plate_much_thicker_than_the_neck_does_not_warn():
    assert _warning(fd.load(str(LEVER))) == ""  # 6.35 mm on 0.508 mm: b/t = 12.5
    assert _warning(fd.load_example("lever-1-3")) == ""


def test_the_stiffness_ratio_of_a_leaf_is_b_over_t_squared():
    # a prismatic neck: the two integrals are l / t^3 and l / t, so the ratio is (b/t)^2 exactly
    leaf = make_profile("leaf", l=4e-3, t=0.5e-3)
    m = moments(leaf)
    assert 0.75e-3**2 * m["h3_0"] / m["h1_0"] == pytest.approx((0.75 / 0.5) ** 2, rel=1e-12)
