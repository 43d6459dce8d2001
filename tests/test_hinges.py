"""Notch hinges: closed forms against quadrature, quadrature against scipy.integrate.quad and an independent
beam-deflection integration, published check values, validation, broadcasting, strength."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp
from scipy.interpolate import PchipInterpolator

from flexdyn.errors import InputError
from flexdyn.hinges import (
    APPLICABLE_MODELS,
    MODELS,
    PROFILE_TYPES,
    compliance,
    make_profile,
    max_stress,
    moments,
    stiffness,
    stress_concentration,
    stress_limited_angle,
    torsion_constant,
)

E, B, NU = 205e9, 10e-3, 0.29
G = E / (2 * (1 + NU))
ALPHA = 6 / 5

# Closed forms and quadrature evaluate the same integrals; the closed forms lose at most ~1e-13 to cancellation
# (circular_integrals docstring) and the quadrature reaches ~5e-14 (bench/hinges.py), so 1e-10 leaves three
# orders of margin while still catching any wrong term (the known atan(1 + 4r/t) defect is a 2-5 % error).
RTOL_EXACT = 1e-10


def rel(a, b):
    return np.max(np.abs(np.asarray(a) / np.asarray(b) - 1.0))


# -- published check values (E 205 GPa, b 10 mm) ----------------------------------------------------------------
def test_circular_check_values():
    p = make_profile("circular", R=4.7e-3, t=0.6e-3)
    K = {m: float(stiffness(p, E=E, b=B, model=m)) * 1e3 for m in APPLICABLE_MODELS["circular"]}  # N mm/rad
    # the reference quotes two decimals: agreement to half a unit of the last digit
    for exact in ("quadrature", "lobontiu", "paros-weisbord", "wu-zhou"):
        assert abs(K[exact] - 18960.99) < 0.005, exact
    assert abs(K["paros-weisbord-simplified"] - 18651.80) < 0.005


def test_corner_filleted_check_values():
    p = make_profile("corner-filleted", l=np.array([10e-3, 5e-3]), r=np.array([1e-3, 2e-3]), t=0.6e-3)
    for model in ("lobontiu", "quadrature"):
        K = stiffness(p, E=E, b=B, model=model) * 1e3
        # quoted to one decimal: half a unit
        np.testing.assert_allclose(K, [4172.8, 16467.9], atol=0.05)


def test_elliptical_check_value_against_scipy_quad():
    # The reference quotes 11 980.6 N mm/rad; the exact Euler-Bernoulli value, from scipy's adaptive quad of
    # 12/(E b) int dx/h^3 below (and mpmath to 30 digits), is 11 980.547, so the quoted figure is off by 0.05 in
    # its last digit (a double rounding). We test against the independent integral, not the rounded quote.
    a, c, t = 6e-3, 3e-3, 0.6e-3
    p = make_profile("elliptical", a=a, c=c, t=t)

    def h(x):
        return t + 2 * c * (1 - math.sqrt(1 - (x / a) ** 2))

    integral = quad(lambda x: h(x) ** -3, -a, a, points=[0.0], epsabs=0, epsrel=1e-13, limit=200)[0]
    K_quad = 1 / (12 / (E * B) * integral) * 1e3
    assert abs(K_quad - 11980.547) < 5e-4
    for model in ("lobontiu", "quadrature"):
        assert abs(float(stiffness(p, E=E, b=B, model=model)) * 1e3 - K_quad) / K_quad < RTOL_EXACT


# -- closed forms against quadrature over 0.01 <= t/R <= 10 ---------------------------------------------------
log_ratio = st.floats(min_value=math.log10(0.01), max_value=1.0, allow_nan=False)
radius = st.floats(min_value=1e-4, max_value=5e-2, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(log_ratio, radius)
def test_circular_closed_forms_match_quadrature(log_tr, R):
    t = R * 10**log_tr
    p = make_profile("circular", R=R, t=t)
    q = compliance(p, E=E, b=B, nu=NU, model="quadrature")
    lob = compliance(p, E=E, b=B, nu=NU, model="lobontiu")
    for name in ("C_thz_Mz", "C_thz_Fy", "C_y_Fy", "C_x_Fx"):
        assert rel(getattr(lob, name), getattr(q, name)) < RTOL_EXACT, name
    for model in ("paros-weisbord", "wu-zhou"):
        assert rel(stiffness(p, E=E, b=B, model=model), q.stiffness) < RTOL_EXACT, model


@settings(max_examples=100, deadline=None)
@given(log_ratio, radius, st.floats(min_value=0.2, max_value=5.0))
def test_elliptical_closed_forms_match_quadrature(log_tr, c, aspect):
    t, a = c * 10**log_tr, c * aspect
    p = make_profile("elliptical", a=a, c=c, t=t)
    q = compliance(p, E=E, b=B, nu=NU, model="quadrature")
    lob = compliance(p, E=E, b=B, nu=NU, model="lobontiu")
    for name in ("C_thz_Mz", "C_thz_Fy", "C_y_Fy", "C_x_Fx"):
        assert rel(getattr(lob, name), getattr(q, name)) < RTOL_EXACT, name


@settings(max_examples=100, deadline=None)
@given(log_ratio, radius, st.floats(min_value=0.01, max_value=1.0))
def test_corner_filleted_closed_forms_match_quadrature(log_tr, r, fillet_fraction):
    # fillet_fraction = 2r/l, 1 being the circular notch
    t, l = r * 10**log_tr, 2 * r / fillet_fraction
    p = make_profile("corner-filleted", l=l, r=r, t=t)
    q = compliance(p, E=E, b=B, nu=NU, model="quadrature")
    lob = compliance(p, E=E, b=B, nu=NU, model="lobontiu")
    for name in ("C_thz_Mz", "C_thz_Fy", "C_y_Fy", "C_x_Fx"):
        assert rel(getattr(lob, name), getattr(q, name)) < RTOL_EXACT, name


def test_circular_closed_forms_dense_sweep():
    # a vectorised sweep of 10^4 ratios complements the random examples (and covers the chunked path)
    R = 2e-3
    t = R * np.geomspace(0.01, 10, 10_000)
    p = make_profile("circular", R=R, t=t)
    q = compliance(p, E=E, b=B, nu=NU)
    lob = compliance(p, E=E, b=B, nu=NU, model="lobontiu")
    for name in ("C_thz_Mz", "C_thz_Fy", "C_y_Fy", "C_x_Fx"):
        assert rel(getattr(lob, name), getattr(q, name)) < RTOL_EXACT, name
    # Lobontiu's published axial form, written out independently here
    axial = (2 * (2 * R + t) / np.sqrt(t * (4 * R + t)) * np.arctan(np.sqrt(1 + 4 * R / t)) - np.pi / 2) / (E * B)
    assert rel(q.C_x_Fx, axial) < RTOL_EXACT
    # Lobontiu: coupling = R C_thz,Mz
    assert rel(lob.C_thz_Fy, R * lob.C_thz_Mz) < 1e-14


def test_paros_weisbord_simplified_is_the_thin_limit():
    # K_simplified / K_exact -> 1 as t/R -> 0, and the error grows monotonically with t/R
    R = 1e-3
    t = R * np.geomspace(1e-4, 1, 50)
    p = make_profile("circular", R=R, t=t)
    ratio = stiffness(p, E=E, b=B, model="paros-weisbord-simplified") / stiffness(p, E=E, b=B)
    assert abs(ratio[0] - 1) < 2e-4
    assert np.all(np.diff(ratio) < 0)


# -- quadrature against adaptive scipy quad ---------------------------------------------------------------------
def _quad_moments(h, lo, hi, points, b=None):
    """The moments of flexdyn.hinges.moments by scipy's adaptive quad (independent of our nodes)."""
    half = (hi - lo) / 2
    centre = (hi + lo) / 2

    def integral(f):
        return quad(f, lo, hi, points=points, epsabs=0, epsrel=1e-13, limit=500)[0]

    out = {}
    for k in range(3):
        out[f"h3_{k}"] = integral(lambda x, k=k: (centre + half - x) ** k / h(x) ** 3)
        out[f"h1_{k}"] = integral(lambda x, k=k: (centre + half - x) ** k / h(x))
    if b is not None:
        out["torsion"] = integral(lambda x: 1 / float(torsion_constant(h(x), b)))
    return out


# quad's own accuracy is ~1e-13 here; 1e-11 checks our nodes without depending on quad's last digits
RTOL_QUAD = 1e-11


@pytest.mark.parametrize("kind,params", [
    ("parabolic", dict(l=10e-3, t=0.5e-3, H=5e-3)),
    ("parabolic", dict(l=4e-3, t=1e-5, H=8e-3)),
    ("hyperbolic", dict(l=10e-3, t=0.5e-3, H=5e-3)),
    ("hyperbolic", dict(l=4e-3, t=1e-5, H=8e-3)),
    ("circular", dict(R=5e-3, t=0.05e-3)),
    ("corner-filleted", dict(l=12e-3, r=1.5e-3, t=0.3e-3)),
    ("elliptical", dict(a=8e-3, c=2e-3, t=0.2e-3)),
])
def test_quadrature_matches_scipy_quad(kind, params):
    p = make_profile(kind, **params)
    L = float(p.length) / 2
    points = [0.0]
    if kind == "corner-filleted":
        points += [-(L - params["r"]), L - params["r"]]
    ref = _quad_moments(lambda x: float(p.thickness(x)), -L, L, points, b=B)
    ours = moments(p, b=B)
    for key, value in ref.items():
        assert abs(float(ours[key]) / value - 1) < RTOL_QUAD, key


def test_custom_callable_matches_scipy_quad():
    # an asymmetric contour: a circular notch of radius 3 mm whose neck sits 1 mm off centre, plus a taper
    l, t0 = 10e-3, 0.4e-3

    def h(x):
        x = np.asarray(x, float)
        return t0 + (x - 1e-3) ** 2 / 3e-3 + 0.05 * (x + l / 2)

    p = make_profile("custom", l=l, h=h)
    assert abs(p.x_min - 1e-3) < 1e-4
    ref = _quad_moments(lambda x: float(h(x)), -l / 2, l / 2, [1e-3], b=B)
    ours = moments(p, b=B)
    for key, value in ref.items():
        assert abs(float(ours[key]) / value - 1) < RTOL_QUAD, key


def test_custom_samples_match_scipy_quad_of_the_interpolant():
    x = np.linspace(-4e-3, 4e-3, 17)
    hs = 0.5e-3 + 2e-3 * (x / 4e-3) ** 2 + 0.2e-3 * np.sin(3 * x / 4e-3)
    p = make_profile("custom", l=8e-3, h=(x, hs))
    spline = PchipInterpolator(x, hs)
    ref = _quad_moments(lambda v: float(spline(v)), -4e-3, 4e-3, list(x[1:-1]))
    ours = moments(p)
    for key, value in ref.items():
        assert abs(float(ours[key]) / value - 1) < RTOL_QUAD, key


def test_custom_copy_of_circular_agrees_through_the_general_path():
    # the custom path integrates s = l/2 - x directly (no symmetry used): it must reproduce the circular
    # hinge's matrix, including coupling = (l/2) C_thz,Mz for this symmetric contour
    R, t = 3e-3, 0.3e-3
    circ = make_profile("circular", R=R, t=t)
    cust = make_profile("custom", l=2 * R, h=circ.thickness)
    a = compliance(circ, E=E, b=B, nu=NU)
    c = compliance(cust, E=E, b=B, nu=NU)
    # the custom rule integrates a sqrt end point with graded panels: 1e-9 is what doubling reaches here
    for name in ("C_thz_Mz", "C_thz_Fy", "C_y_Fy", "C_x_Fx"):
        assert rel(getattr(c, name), getattr(a, name)) < 1e-9, name
    assert rel(c.C_thz_Fy, R * c.C_thz_Mz) < 1e-9


# -- beam physics, independent of the integrals -----------------------------------------------------------------
def test_maxwell_reciprocity_by_integrating_the_deflection_equation():
    # Integrate EI(x) u'' = M(x) from the clamp for an asymmetric hinge: the tip deflection per unit end moment
    # must equal the tip rotation per unit end force (Maxwell-Betti), and both must match C_y,Mz = C_thz,Fy.
    l = 8e-3

    def h(x):
        return 0.3e-3 + (np.asarray(x, float) + 1.5e-3) ** 2 / 4e-3

    p = make_profile("custom", l=l, h=h)
    c = compliance(p, E=E, b=B, nu=NU)

    def tip(load):
        def rhs(x, y):
            inertia = B * float(h(x)) ** 3 / 12
            moment = 1.0 if load == "M" else (l / 2 - x)  # unit end moment, or unit end force at s = l/2 - x
            return [y[1], moment / (E * inertia)]

        sol = solve_ivp(rhs, (-l / 2, l / 2), [0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-20)
        return sol.y[0, -1], sol.y[1, -1]   # deflection, rotation at the free end

    u_M, theta_M = tip("M")
    u_F, theta_F = tip("F")
    # DOP853 at rtol 1e-12 over a peaked integrand: 1e-8 relative
    assert abs(u_M / theta_F - 1) < 1e-8
    assert abs(u_M / float(c.C_y_Mz) - 1) < 1e-8
    assert abs(theta_M / float(c.C_thz_Mz) - 1) < 1e-8
    # bending part of C_y,Fy (the shear term is not in the Euler-Bernoulli ODE)
    shear = ALPHA / (G * B) * float(moments(p)["h1_0"])
    assert abs(u_F / (float(c.C_y_Fy) - shear) - 1) < 1e-8
    np.testing.assert_array_equal(c.matrix, np.swapaxes(c.matrix, -1, -2))


def test_leaf_is_the_exact_cantilever():
    l, t = 12e-3, 0.5e-3
    p = make_profile("leaf", l=l, t=t)
    for model in ("quadrature", "lobontiu"):
        c = compliance(p, E=E, b=B, nu=NU, model=model)
        EI = E * B * t**3 / 12
        np.testing.assert_allclose(c.C_thz_Mz, l / EI, rtol=1e-14)
        np.testing.assert_allclose(c.C_thz_Fy, l**2 / (2 * EI), rtol=1e-14)
        np.testing.assert_allclose(c.C_y_Fy, l**3 / (3 * EI) + ALPHA * l / (G * B * t), rtol=1e-14)
        np.testing.assert_allclose(c.C_x_Fx, l / (E * B * t), rtol=1e-14)
    o = compliance(p, E=E, b=B, nu=NU).out_of_plane
    EIy = E * t * B**3 / 12
    np.testing.assert_allclose(o.C_thy_My, l / EIy, rtol=1e-14)
    np.testing.assert_allclose(o.C_z_My, -(l**2) / (2 * EIy), rtol=1e-14)
    np.testing.assert_allclose(o.C_z_Fz, l**3 / (3 * EIy) + ALPHA * l / (G * B * t), rtol=1e-14)
    np.testing.assert_allclose(o.C_thx_Mx, l / (G * torsion_constant(t, B)), rtol=1e-14)
    assert o.matrix.shape == (3, 3) and o.matrix[0, 2] == o.matrix[2, 0]


def test_torsion_constant_against_timoshenko_table():
    # Timoshenko & Goodier, Theory of Elasticity, table of k1 in J = k1 a c^3 (three digits)
    table = {1.0: 0.141, 1.5: 0.196, 2.0: 0.229, 3.0: 0.263, 5.0: 0.291, 10.0: 0.312}
    for ratio, k1 in table.items():
        assert abs(float(torsion_constant(ratio, 1.0)) / ratio - k1) <= 0.0006, ratio
        assert float(torsion_constant(ratio, 1.0)) == float(torsion_constant(1.0, ratio))
    # thin strip: J / (a c^3 / 3) -> 1 - 0.630 c/a
    assert abs(float(torsion_constant(1000.0, 1.0)) / (1000 / 3) - (1 - 0.630 / 1000)) < 1e-5


@pytest.mark.parametrize("kind,params", [("parabolic", dict(l=9e-3, t=0.4e-3, H=3e-3)),
                                         ("hyperbolic", dict(l=9e-3, t=0.4e-3, H=3e-3)),
                                         ("elliptical", dict(a=4e-3, c=1e-3, t=0.2e-3))])
def test_symmetric_coupling_is_half_length_times_angular(kind, params):
    # Built-in profiles use the symmetry in their nodes, so check it through the general (custom) path, which
    # integrates s = l/2 - x over the whole hinge, and against the built-in result.
    built_in = make_profile(kind, **params)
    general = make_profile("custom", l=float(built_in.length), h=built_in.thickness)
    c = compliance(general, E=E, b=B, nu=NU)
    # the general rule converges to ~1e-12 on these smooth contours (1e-9 with the elliptical end point)
    assert rel(c.C_thz_Fy, float(built_in.length) / 2 * c.C_thz_Mz) < 1e-9
    ref = compliance(built_in, E=E, b=B, nu=NU)
    for name in ("C_thz_Mz", "C_thz_Fy", "C_y_Fy", "C_x_Fx"):
        assert rel(getattr(c, name), getattr(ref, name)) < 1e-9, name


def test_wide_modulus_scales_bending_not_shear():
    p = make_profile("circular", R=4.7e-3, t=0.6e-3)
    ps = compliance(p, E=E, b=B, nu=NU)
    wide = compliance(p, E=E, b=B, nu=NU, modulus="wide")
    factor = 1 - NU**2
    for name in ("C_thz_Mz", "C_thz_Fy", "C_x_Fx"):
        assert rel(getattr(wide, name), factor * getattr(ps, name)) < 1e-14
    shear = ALPHA / (G * B) * float(moments(p)["h1_0"])
    assert rel(wide.C_y_Fy - shear, factor * (ps.C_y_Fy - shear)) < 1e-12
    assert any("E/(1 - nu^2)" in a for a in wide.assumptions)
    assert any("plane stress" in a for a in ps.assumptions)
    assert rel(stiffness(p, E=E, b=B, nu=NU, modulus="wide", model="lobontiu"), 1 / (factor * ps.C_thz_Mz)) < 1e-13


def test_assumptions_say_where_terms_come_from():
    p = make_profile("circular", R=4.7e-3, t=0.6e-3)
    c = compliance(p, E=E, b=B, model="paros-weisbord-simplified")
    assert any("from quadrature" in a for a in c.assumptions)
    assert any("default" in a and "nu" in a for a in c.assumptions)
    q = compliance(p, E=E, b=B)
    # the model changes C_thz,Mz only; the other terms are quadrature's
    assert c.C_thz_Mz != q.C_thz_Mz and c.C_y_Fy == q.C_y_Fy and c.C_thz_Fy == q.C_thz_Fy


# -- broadcasting and sweeps ------------------------------------------------------------------------------------
def test_broadcast_sweep_equals_scalar_loop():
    R = np.array([2e-3, 4e-3, 6e-3])[:, None]
    t = np.array([0.1e-3, 0.5e-3])[None, :]
    b = np.array([5e-3, 10e-3])  # broadcasts over the last axis
    p = make_profile("circular", R=R, t=t)
    for model in ("quadrature", "lobontiu"):
        c = compliance(p, E=E, b=b, nu=NU, model=model)
        assert c.matrix.shape == (3, 2, 3, 3)
        oop = c.out_of_plane
        for i in range(3):
            for j in range(2):
                one = compliance(make_profile("circular", R=float(R[i, 0]), t=float(t[0, j])), E=E,
                                 b=float(b[j]), nu=NU, model=model)
                np.testing.assert_allclose(c.matrix[i, j], one.matrix, rtol=1e-14, atol=0)
                np.testing.assert_allclose(oop.C_thx_Mx[i, j], one.out_of_plane.C_thx_Mx, rtol=1e-14)


def test_large_sweep_uses_chunks_consistently():
    rng = np.random.default_rng(1)
    n = 20_000  # larger than the quadrature chunk and the closed-form block
    R = rng.uniform(1e-3, 1e-2, n)
    t = R * 10 ** rng.uniform(-2, 1, n)
    p = make_profile("circular", R=R, t=t)
    K = stiffness(p, E=E, b=B)
    assert rel(K, stiffness(p, E=E, b=B, model="lobontiu")) < RTOL_EXACT
    idx = [0, 2047, 2048, 9999, n - 1]
    for i in idx:
        assert K[i] == pytest.approx(float(stiffness(make_profile("circular", R=R[i], t=t[i]), E=E, b=B)),
                                     rel=1e-14)


# -- validation -------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind,params,fragment", [
    ("circular", dict(R=4.7e-3, t=0.0), "t = 0 m"),
    ("circular", dict(R=-1e-3, t=1e-3), "R = -0.001 m"),
    ("circular", dict(R=np.array([1e-3, np.nan]), t=1e-3), "index (1,)"),
    ("corner-filleted", dict(l=2e-3, r=1.5e-3, t=1e-4), "fillet radius must be <= l/2"),
    ("parabolic", dict(l=2e-3, t=1e-3, H=1e-3), "H must exceed"),
    ("hyperbolic", dict(l=2e-3, t=2e-3, H=1e-3), "H must exceed"),
    ("elliptical", dict(a=1e-3, t=1e-4), "missing c"),
    ("leaf", dict(l=1e-3, t=1e-4, R=1e-3), "unknown parameter"),
    ("triangle", dict(l=1e-3), "unknown hinge profile"),
    ("custom", dict(l=1e-3, h=lambda x: -np.ones_like(x)), "positive"),
    ("custom", dict(l=1e-3, h=(np.array([0, 1e-3]), np.array([1e-4, 1e-4]))), "must span"),
])
def test_invalid_geometry_raises_input_error(kind, params, fragment):
    with pytest.raises(InputError, match=None) as info:
        make_profile(kind, **params)
    assert fragment in str(info.value)


def test_model_not_applicable_names_model_type_and_alternatives():
    p = make_profile("parabolic", l=5e-3, t=0.5e-3, H=3e-3)
    with pytest.raises(InputError) as info:
        stiffness(p, E=E, b=B, model="lobontiu")
    message = str(info.value)
    assert "lobontiu" in message and "parabolic" in message and "quadrature" in message
    with pytest.raises(InputError, match="unknown hinge model"):
        compliance(p, E=E, b=B, model="castigliano")
    with pytest.raises(InputError, match="modulus"):
        compliance(p, E=E, b=B, modulus="plane-strainish")
    with pytest.raises(InputError, match="nu"):
        compliance(p, E=E, b=B, nu=0.5)
    with pytest.raises(InputError, match="b"):
        compliance(p, E=E, b=0.0)
    assert set(MODELS) == set(APPLICABLE_MODELS["circular"])
    assert set(APPLICABLE_MODELS) == set(PROFILE_TYPES)


# -- strength ---------------------------------------------------------------------------------------------------
def test_stress_limited_angle_reaches_the_allowable_stress():
    p = make_profile("elliptical", a=np.array([4e-3, 6e-3]), c=3e-3, t=0.6e-3)
    allowable = 400e6
    for kt_model in ("roark", "tseytlin", "nominal"):
        theta = stress_limited_angle(p, E, B, allowable, model="lobontiu", kt_model=kt_model)
        moment = theta * stiffness(p, E=E, b=B)
        np.testing.assert_allclose(max_stress(p, B, moment, kt_model=kt_model), allowable, rtol=1e-12)
    nominal = max_stress(p, B, 1.0, kt_model="nominal")
    np.testing.assert_allclose(nominal, 6 / (B * 0.6e-3**2), rtol=1e-15)


def test_stress_concentration_models_agree_for_circular_notches():
    # Two independent published fits (Roark's tabulated U-notch polynomial and Tseytlin's power law) for the
    # same circular notch: they agree within 3 % over 0.02 <= t/R <= 2 (at t/R = 1: 1.17 vs 1.20), which also
    # guards the transcription of Roark's 12 coefficients. Both -> 1 for a thin neck.
    R = 1e-3
    t = R * np.geomspace(0.02, 2, 40)
    p = make_profile("circular", R=R, t=t)
    roark, tseytlin = stress_concentration(p, "roark"), stress_concentration(p, "tseytlin")
    assert roark.in_range and tseytlin.in_range
    assert np.max(np.abs(roark.kt / tseytlin.kt - 1)) < 0.03
    thin = make_profile("circular", R=R, t=1e-4 * R)
    assert abs(float(stress_concentration(thin, "roark").kt) - 1) < 0.01
    assert float(stress_concentration(make_profile("leaf", l=1e-2, t=1e-3)).kt) == 1.0
    with pytest.raises(InputError, match="stress-concentration"):
        stress_concentration(p, "peterson")


def test_hyperbolic_angular_compliance_has_an_exact_antiderivative():
    # int dx / (t^2 + B x^2)^(3/2) = x / (t^2 sqrt(t^2 + B x^2)), so C_thz,Mz = 12 l / (E b t^2 H) exactly
    l = 9.4e-3
    t = np.geomspace(1e-6, 5e-3, 30)
    H = 10e-3
    p = make_profile("hyperbolic", l=l, t=t, H=H)
    # the sinh-mapped rule reaches ~1e-13 even at H/t = 10^4 (bench/hinges.py); 1e-12 is its bound here
    assert rel(1 / stiffness(p, E=E, b=B), 12 * l / (E * B * t**2 * H)) < 1e-12


def test_plots_draw(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweep = make_profile("corner-filleted", l=10e-3, r=np.array([1e-3, 2e-3]), t=0.6e-3)
    ax = sweep.plot(index=1)
    line = ax.get_lines()[0]
    # upper surface: t/2 at the centre, t/2 + r at the ends (in mm)
    assert line.get_ydata()[400] == pytest.approx(0.3) and line.get_ydata()[0] == pytest.approx(2.3)
    ax = compliance(sweep, E=E, b=B).plot(x=[1, 2], xlabel="r (mm)")
    # one unit per quantity across flexdyn (issue 10): a hinge stiffness in N m/rad, as hinge and analyze print it
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), stiffness(sweep, E=E, b=B))
    assert ax.get_ylabel() == "K (N m/rad)"
    ax.figure.savefig(tmp_path / "k.png")
    plt.close("all")
