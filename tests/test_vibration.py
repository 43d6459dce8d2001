"""flexdyn.vibration against independent references: scipy's ODE solver, finite differences, the paper's
closed forms written out by hand, pole locations from numpy.roots, and round trips."""

import math

import matplotlib
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from flexdyn import vibration as vib
from flexdyn.errors import InputError

matplotlib.use("Agg")

CASES = [  # (omega_n rad/s, zeta, x0, v0): undamped, the paper's two, near-critical, critical, over-damped
    (477.44, 0.0, 1e-4, 0.0),
    (477.44, 0.0088, 1e-4, -0.02),
    (247.17, 0.0142, 0.0, 0.045),
    (50.0, 0.999, 2.0, 3.0),
    (50.0, 1.0, 2.0, -30.0),
    (50.0, 1.0001, -1.0, 10.0),
    (10.0, 3.5, 1.0, 0.0),
]


@pytest.mark.parametrize(("omega_n", "zeta", "x0", "v0"), CASES)
def test_free_response_matches_ode_solver(omega_n, zeta, x0, v0):
    t = np.linspace(0.0, 6 * 2 * np.pi / omega_n, 801)  # six undamped periods

    def rhs(_, y):
        return [y[1], -2 * zeta * omega_n * y[1] - omega_n**2 * y[0]]

    scale = abs(x0) + abs(v0) / omega_n
    ode = solve_ivp(rhs, (0.0, t[-1]), [x0, v0], method="DOP853", t_eval=t, rtol=1e-12,
                    atol=[1e-15 * scale, 1e-15 * scale * omega_n])
    r = vib.free_response(t, omega_n, zeta, x0, v0)
    # DOP853 at rtol 1e-12 over six periods is accurate to ~1e-10 of the amplitude; 1e-8 leaves margin for
    # its global error growth while still catching any wrong coefficient (which would be O(1) or O(zeta)).
    assert np.max(np.abs(r.x - ode.y[0])) < 1e-8 * scale
    assert np.max(np.abs(r.v - ode.y[1])) < 1e-8 * scale * omega_n
    # the acceleration must satisfy the equation of motion with the solver's state
    a_ode = -2 * zeta * omega_n * ode.y[1] - omega_n**2 * ode.y[0]
    assert np.max(np.abs(r.a - a_ode)) < 1e-8 * scale * omega_n**2
    assert r.x[0] == pytest.approx(x0, abs=1e-15) and r.v[0] == pytest.approx(v0, abs=1e-15)


@pytest.mark.parametrize(("omega_n", "zeta", "x0", "v0"), CASES)
def test_equation_of_motion_residual_by_finite_differences(omega_n, zeta, x0, v0):
    # J x'' + c x' + K x = 0 divided by J; derivatives by a fourth-order central difference of x alone
    J = 1.83e-3
    K, c = J * omega_n**2, 2 * zeta * J * omega_n
    t = np.linspace(0.0, 3 * 2 * np.pi / omega_n, 301)
    h = 1e-4 / omega_n
    x = {k: vib.free_response(t + k * h, omega_n, zeta, x0, v0).x for k in (-2, -1, 0, 1, 2)}
    xd = (x[-2] - 8 * x[-1] + 8 * x[1] - x[2]) / (12 * h)
    xdd = (-x[-2] + 16 * x[-1] - 30 * x[0] + 16 * x[1] - x[2]) / (12 * h**2)
    scale = abs(x0) + abs(v0) / omega_n
    residual = J * xdd + c * xd + K * x[0]
    # round-off of the second difference is ~1e-16 / (h omega_n)^2 = 1e-8 of K x; truncation ~(h omega_n)^4
    assert np.max(np.abs(residual)) < 1e-6 * K * scale
    r = vib.free_response(t, omega_n, zeta, x0, v0)
    assert np.max(np.abs(r.v - xd)) < 1e-8 * scale * omega_n
    assert np.max(np.abs(r.a - xdd)) < 1e-6 * scale * omega_n**2


def test_continuous_through_critical_damping():
    t = np.linspace(0, 0.5, 200)
    critical = vib.free_response(t, 40.0, 1.0, 1.0, 2.0)
    for zeta in (1 - 1e-9, 1 + 1e-9):
        near = vib.free_response(t, 40.0, zeta, 1.0, 2.0)
        # a 1e-9 change of zeta moves the response by O(1e-9); cancellation-prone forms would be off by 1e-4+
        assert np.max(np.abs(near.x - critical.x)) < 1e-8
        assert np.max(np.abs(near.v - critical.v)) < 1e-6


def test_overdamped_does_not_overflow_and_decays():
    r = vib.free_response([0.0, 10.0, 1e3], 100.0, 50.0, x0=1.0)
    assert np.all(np.isfinite(r.x)) and np.all(np.isfinite(r.a))
    assert abs(r.x[-1]) < abs(r.x[1]) < 1.0


def test_paper_closed_forms_eq15_17_and_the_eq16_erratum():
    omega_n, zeta, Y0, phi0 = 477.44, 0.0142, 1e-4, 0.3
    t = np.linspace(0, 0.1, 1001)
    r = vib.free_response_from_amplitude(t, omega_n, zeta, Y0, phi0)
    s = math.sqrt(1 - zeta**2)
    theta = omega_n * s * t - phi0
    decay = Y0 * np.exp(-zeta * omega_n * t)
    eq15 = decay * np.cos(theta)
    eq16_corrected = -omega_n * decay * (zeta * np.cos(theta) + s * np.sin(theta))
    eq16_printed = -omega_n * decay * (zeta * np.cos(theta) + 2 * zeta * s * np.sin(theta))
    eq17 = omega_n**2 * decay * ((2 * zeta**2 - 1) * np.cos(theta) + 2 * zeta * s * np.sin(theta))
    assert np.max(np.abs(r.x - eq15)) < 1e-12 * Y0
    assert np.max(np.abs(r.v - eq16_corrected)) < 1e-12 * Y0 * omega_n
    assert np.max(np.abs(r.a - eq17)) < 1e-12 * Y0 * omega_n**2
    # the printed Eq. 16 is not the derivative of Eq. 15: off by about the whole amplitude
    assert np.max(np.abs(r.v - eq16_printed)) > 0.9 * Y0 * omega_n
    assert r.amplitude_phase() == pytest.approx((Y0, phi0), rel=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.floats(0.0, 0.999))
def test_log_decrement_and_zeta_invert_each_other(zeta):
    delta = vib.log_decrement(zeta)
    assert vib.damping_ratio_from_log_decrement(delta) == pytest.approx(zeta, rel=1e-12, abs=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.floats(0.0, 50.0))
def test_zeta_from_log_decrement_inverts_back(delta):
    zeta = vib.damping_ratio_from_log_decrement(delta)
    assert zeta < 1
    assert vib.log_decrement(zeta) == pytest.approx(delta, rel=1e-9, abs=1e-15)


def test_log_decrement_from_the_response_peaks():
    # Eq. 14 on the exact response: successive maxima one damped period apart
    omega_n, zeta = 247.17, 0.0142
    r = vib.free_response(np.linspace(0, 1, 10), omega_n, zeta, x0=1e-4, v0=0.01)
    times, values = r.extrema("x")
    maxima_t, maxima = times[values > 0], values[values > 0]
    assert np.diff(maxima_t) == pytest.approx(r.period, rel=1e-12)
    delta = vib.log_decrement_from_peaks(maxima[0], maxima[10], periods=10)
    assert delta == pytest.approx(vib.log_decrement(zeta), rel=1e-10)
    assert vib.damping_ratio_from_log_decrement(delta) == pytest.approx(zeta, rel=1e-10)


@pytest.mark.parametrize("quantity", ["x", "v", "a"])
def test_extrema_are_stationary_points_and_the_largest_samples(quantity):
    omega_n, zeta = 477.44, 0.0088
    t = np.linspace(0, 0.05, 200001)  # dense: 0.25 us step against a 13 ms period
    r = vib.free_response(t, omega_n, zeta, x0=1e-4, v0=0.03)
    times, values = r.extrema(quantity)
    next_derivative = {"x": "v", "v": "a"}.get(quantity)
    at = vib.free_response(times, omega_n, zeta, x0=1e-4, v0=0.03)
    if next_derivative:
        amplitude = np.max(np.abs(getattr(r, next_derivative)))
        assert np.max(np.abs(getattr(at, next_derivative))) < 1e-12 * amplitude
    assert np.diff(times) == pytest.approx(r.period / 2, rel=1e-10)
    samples = getattr(r, quantity)
    # the sampled maximum is within the quadratic error (omega dt)^2 / 2 ~ 7e-9 of the exact extremum
    assert np.max(np.abs(samples)) == pytest.approx(np.max(np.abs(values)), rel=1e-7)
    assert times[0] >= 0 and times[-1] <= t[-1]


def test_frequencies_and_damping_coefficients():
    K, J = 417.14, 1.83e-3
    wn = vib.natural_frequency(K, J)
    assert vib.critical_damping(K, J) == pytest.approx(2 * J * wn, rel=1e-14)
    assert vib.critical_damping(K, J) == pytest.approx(2 * K / wn, rel=1e-14)
    c = vib.damping_coefficient([0.0088, 0.0142], K, J)
    assert vib.damping_ratio(c, K, J) == pytest.approx([0.0088, 0.0142], rel=1e-14)
    # omega_d against the imaginary part of the roots of J s^2 + c s + K
    roots = np.roots([J, c[1], K])
    assert vib.damped_frequency(wn, 0.0142) == pytest.approx(abs(roots[0].imag), rel=1e-12)


@pytest.mark.parametrize("zeta", [0.0088, 0.5, 1.0, 4.0])
def test_settling_time_is_the_slowest_pole_envelope(zeta):
    omega_n = 100.0
    slowest = max(np.roots([1.0, 2 * zeta * omega_n, omega_n**2]).real)
    ts = vib.settling_time(omega_n, zeta, tolerance=0.05)
    assert math.exp(slowest * ts) == pytest.approx(0.05, rel=1e-6)  # np.roots is accurate to ~1e-8 here


@settings(max_examples=200, deadline=None)
@given(st.floats(1e-6, 1.0), st.floats(0.0, 1.0), st.floats(-0.5, 0.5).filter(lambda r: abs(r) > 1e-3),
       st.floats(1.0, 1e4))
def test_added_mass_forward_and_inverse_round_trip(J, mass, arm, f):
    f_loaded = vib.frequency_with_added_mass(f, J, mass, arm)
    # independent: the natural frequency with the summed inertia, in Hz
    K = J * (2 * np.pi * f) ** 2
    assert f_loaded == pytest.approx(vib.natural_frequency(K, J + mass * arm**2) / (2 * np.pi), rel=1e-12)
    dJ = vib.added_inertia_for_frequency(J, f, f_loaded)
    assert dJ == pytest.approx(mass * arm**2, rel=1e-9, abs=1e-15 * J)
    m_back = vib.added_mass_for_frequency(J, f, f_loaded, arm)
    assert m_back == pytest.approx(mass, rel=1e-9, abs=1e-12 * J / arm**2)


def test_paper_accelerometer_inertia_ratio():
    dJ = vib.added_inertia_for_frequency(1.83e-3, 75.9865, 39.4)
    assert (1.83e-3 + dJ) / 1.83e-3 == pytest.approx(3.72, abs=0.005)


def test_vectorised_in_t_and_result_object():
    t = np.linspace(0, 0.1, 12).reshape(3, 4)
    r = vib.free_response(t, 477.44, 0.0088, 1e-4)
    assert r.x.shape == r.v.shape == r.a.shape == (3, 4)
    assert any("viscous" in a for a in r.assumptions)
    tr = r.to_time_response("output")
    assert tr.displacement["output"].shape == (12,)
    fig = r.plot()
    assert len(fig.axes) == 3 and len(fig.axes[1].lines) == 1
    import matplotlib.pyplot as plt

    plt.close(fig)


@pytest.mark.parametrize(("call", "word"), [
    (lambda: vib.natural_frequency(0.0, 1.0), "K = 0.0, must be > 0"),
    (lambda: vib.natural_frequency(1.0, -1.0), "J = -1.0"),
    (lambda: vib.free_response([0.0], 10.0, -0.1), "zeta = -0.1"),
    (lambda: vib.free_response([np.nan], 10.0, 0.1), "must be finite"),
    (lambda: vib.free_response([0.0], [1.0, 2.0], 0.1), "single number"),
    (lambda: vib.log_decrement(1.0), "must be < 1"),
    (lambda: vib.added_inertia_for_frequency(1.0, 10.0, 20.0), "can only lower"),
    (lambda: vib.added_mass_for_frequency(1.0, 10.0, 5.0, 0.0), "lever arm = 0.0"),
    (lambda: vib.initial_conditions_from_amplitude(1.0, 0.0, 10.0, 1.0), "must be < 1"),
    (lambda: vib.free_response([0.0], 10.0, 2.0, 1.0).amplitude_phase(), "underdamped"),
    (lambda: vib.settling_time(10.0, 0.1, tolerance=2.0), "tolerance = 2.0"),
])
def test_bad_input_raises_input_error(call, word):
    with pytest.raises(InputError, match=word.replace("(", r"\(")):
        call()
