"""The fitted hinge models outside their fitted ranges stay physical (flexdyn.hinges.fitted.correction).

A 3D plate hinge lies between its plane-stress (narrow) and plane-strain (wide) stiffness; the anticlastic edge
zones are about t wide, so a wide plate approaches plane strain as 1 - O(t/b). fit-3d must respect that at every
b/t, and the 2D fits beyond their shape ratios must stay near beam theory (held at their range ends). The FE
checks of the extrapolation at b/t 64 and 128 are in bench/fit_extrapolation.py (docs/hinges.md quotes them);
here one cheap fe-plane-strain point bounds the wide limit.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexdyn import fem, prb
from flexdyn.cli import main
from flexdyn.hinges import FitRangeWarning, compliance, fitted, make_profile
from flexdyn.materials import Material
from flexdyn.mechanism import loads

E = 205e9
T = 0.1e-3

#: Every fitted contour made from a neck thickness and two free shape factors (each ratio well beyond its range).
MAKERS = {
    "circular": lambda s, _: make_profile("circular", R=T / s, t=T),
    "leaf": lambda s, _: make_profile("leaf", l=T / s, t=T),
    "elliptical": lambda s, r: make_profile("elliptical", c=T / s, a=r * T / s, t=T),
    "corner-filleted": lambda s, r: make_profile("corner-filleted", r=T / s, l=2 * T / s / min(r, 1.0), t=T),
    "parabolic": lambda s, r: make_profile("parabolic", H=T + T / s, l=r * T / s, t=T),
    "hyperbolic": lambda s, r: make_profile("hyperbolic", H=T + T / s, l=r * T / s, t=T),
}


def corrections(profile, nu, bt):
    """The plane-stress, plane-strain (both on the beam integral of E) and 3D corrections, warnings silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitRangeWarning)
        ps = float(fitted.correction(profile, nu, "plane-stress"))
        pe = float(fitted.correction(profile, nu, "plane-strain")) / (1 - nu**2)
        k3 = float(fitted.correction(profile, nu, "3d", bt * float(profile.t)))
    return ps, pe, k3


@settings(max_examples=150, deadline=None)
@given(kind=st.sampled_from(sorted(MAKERS)), log_s=st.floats(np.log(0.002), np.log(5.0)),
       r=st.floats(0.2, 8.0), nu=st.floats(0.15, 0.49), log_bt=st.floats(np.log(0.1), np.log(1e4)))
def test_every_fit_is_bounded_at_any_ratio_and_width(kind, log_s, r, nu, log_bt):
    ps, pe, k3 = corrections(MAKERS[kind](np.exp(log_s), r), nu, np.exp(log_bt))
    # beam theory is within a few % of an upper bound of the elastic neck (the fits' in-range corrections span
    # 0.70-1.02, docs/hinges.md), and the wide modulus adds 1/(1 - nu^2) <= 1.32
    assert 0.6 < ps < 1.05 and 0.6 < pe < 1.05 / (1 - nu**2)
    # the 3D plate between its two 2D idealisations (1e-12: round-off of the blend)
    assert min(ps, pe) * (1 - 1e-12) <= k3 <= max(ps, pe) * (1 + 1e-12)


@pytest.mark.parametrize("kind", sorted(MAKERS))
def test_fit_3d_tends_to_plane_strain_wide_and_plane_stress_narrow(kind):
    p = MAKERS[kind](0.2, 1.5)                                        # inside every shape range
    ps, pe, _ = corrections(p, 0.3, 10.0)
    gaps = [(pe - corrections(p, 0.3, bt)[2]) / (pe - ps) for bt in (64.0, 128.0, 1e6)]
    # plane strain less edge zones ~ t/b: the share off plane strain halves when b doubles, vanishes at b/t 1e6
    assert gaps[1] == pytest.approx(gaps[0] / 2, rel=1e-9) and 0 <= gaps[2] < 1e-3
    assert abs(corrections(p, 0.3, 1e-3)[2] / ps - 1) < 1e-6       # b/t 0.001: plane stress


@pytest.mark.parametrize("kind", sorted(MAKERS))
def test_the_extrapolation_is_continuous_at_the_range_ends(kind):
    f3 = fitted.fit(kind, "3d")
    _, _, lo, hi = next(v for v in f3.variables if v[0] == "b/t")
    p = MAKERS[kind](0.2, 1.5)
    for end in (lo, hi):
        inner, outer = corrections(p, 0.3, end * (1 + 1e-9))[2], corrections(p, 0.3, end * (1 - 1e-9))[2]
        assert outer == pytest.approx(inner, rel=1e-6)               # a value jump would be >> 1e-6
    f2 = fitted.fit("circular", "plane-stress")
    _, _, lo, hi = f2.variables[0]                                  # t/R
    for end in (lo, hi):
        a, b = (corrections(MAKERS["circular"](end * k, 1.0), 0.3, 10.0)[0] for k in (1 - 1e-9, 1 + 1e-9))
        assert a == pytest.approx(b, rel=1e-6)


def test_wide_fit_3d_lies_just_below_the_plane_strain_fe():
    # fe-plane-strain of circular t/R 0.1 at b/t 128 (a 2D point, < 1 s); the bench's fe-3d there is 0.26 % below it
    p = make_profile("circular", R=1e-3, t=T)
    b = 128 * T
    fe = fem.hinge_compliance(p, Material("steel", E, 0.3, 7850.0), b, "plane-strain", cache=False).stiffness
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitRangeWarning)
        k3 = float(fitted.fit_stiffness(p, E, b, 0.3, "3d"))
    # edge zones ~ t/b: below plane strain by about 32/128 of the range end's 1 %, i.e. 0.1-0.5 %
    assert 0.001 < 1 - k3 / fe < 0.005


#: The new user's wire-EDM lever (/tmp/h21/fit3d-neg.toml): t 40 um, R 0.1 in, b 10 mm (b/t 250), fit-3d.
LEVER = """
name = "Inch lever"
length_unit = "in"
material = "AISI 1045"
[plate]
thickness = "10 mm"
[[body]]
name = "ground"
fixed = true
outline = [[-1, -0.6], [-0.1, -0.6], [-0.1, 0.6], [-1, 0.6]]
[[body]]
name = "arm"
outline = [[0.1, -0.2], [3.1, -0.2], [3.1, 0.2], [0.1, 0.2]]
[[hinge]]
name = "h"
between = ["ground", "arm"]
at = [0, 0]
profile = { type = "circular", R = "0.1 in", t = "0.04 mm" }
model = "MODEL"
"""


def test_the_wire_edm_lever_is_near_plane_strain():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitRangeWarning)
        f = {m: prb.analyze(loads(LEVER.replace("MODEL", m))).modes.frequencies[0]
             for m in ("fit-3d", "fit-plane-strain", "quadrature")}
    # b/t 250: within 2 % below the plane-strain value (edge zones ~ t/b); it was 1.82 Hz, 0.76 of it, before
    assert 0.98 < f["fit-3d"] / f["fit-plane-strain"] <= 1.0
    assert f["fit-3d"] > f["quadrature"]                             # the wide plate is stiffer than plane stress


def test_the_cli_shows_the_range_warning_as_one_line(tmp_path, capsys):
    path = tmp_path / "lever.toml"
    path.write_text(LEVER.replace("MODEL", "fit-3d"))
    assert main(["analyze", str(path), "--json"]) == 0
    err = capsys.readouterr().err
    lines = [a for a in err.splitlines() if "fit-3d (circular)" in a]
    assert len(lines) == 1 and lines[0].startswith("warning: fit-3d (circular): t/R = 0.01575 outside 0.02-1")
    assert "plane strain less edge zones" in lines[0]                 # says how it extrapolated
    assert "FitRangeWarning" not in err and ".py:" not in err           # no Python source line


@pytest.mark.filterwarnings("ignore::flexdyn.hinges.FitRangeWarning")
@pytest.mark.parametrize("model", ["fit-plane-stress", "fit-plane-strain", "fit-3d"])
@pytest.mark.parametrize("t, b", [(40e-6, 10e-3), (0.6e-3, 10e-3), (0.3e-3, 0.5e-3)])
def test_a_fitted_hinge_s_compliance_matrix_stays_positive_definite(model, t, b):
    # The fit scales the whole bending block with its C_thz,Mz. Replacing C_thz,Mz alone by a value stiffer than
    # beam theory made the [y, theta] block indefinite (the wire-EDM neck: det -5.3e-4 with fit-3d), and the
    # compliance hinge model a singular stiffness.
    profile = make_profile("circular", R=2.54e-3, t=t)
    fitted = compliance(profile, E=71.7e9, b=b, nu=0.33, model=model)
    beam = compliance(profile, E=71.7e9, b=b, nu=0.33, model="quadrature")
    assert np.linalg.eigvalsh(np.asarray(fitted.matrix, float)).min() > 0
    ratio = float(fitted.C_thz_Mz / beam.C_thz_Mz)
    assert float(fitted.C_thz_Fy / beam.C_thz_Fy) == pytest.approx(ratio, rel=1e-12)
    assert float(fitted.C_x_Fx) == pytest.approx(float(beam.C_x_Fx), rel=1e-12)
