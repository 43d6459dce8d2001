"""The dynamic comparison: exact peak location, exact vs integrated responses, integrator phase error."""

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from flexdyn import vibration
from flexdyn.compare import (
    ExactLinearResponse,
    Integrator,
    SingleModeResponse,
    compare_free_decay,
    integrate,
    modal_damping_matrix,
    modal_superposition,
    velocity_peaks,
)
from flexdyn.errors import InputError

# The paper's lumped model: K_eq = 22 K (Lobontiu, 18.961 N m/rad per hinge), J_eq from CAD.
J_EQ, K_EQ = 1.83e-3, 417.14
OMEGA_N = np.sqrt(K_EQ / J_EQ)


def paper_model(zeta):
    M, K = np.array([[J_EQ]]), np.array([[K_EQ]])
    return M, modal_damping_matrix(M, K, zeta), K


# 34 periods at 76 Hz: enough for period 32 and a last one, short enough to integrate quickly.
T_END = 0.45


def test_closed_form_peaks_are_zeros_of_the_independent_closed_form_acceleration():
    # flexdyn.vibration is an independent implementation of the damped oscillator: at our analytic peak times
    # its acceleration must vanish and its velocity equal ours (to round-off relative to omega_n * v).
    zeta, x0 = 0.0142, -1e-4
    exact = SingleModeResponse(OMEGA_N, zeta, x0)
    t = exact.acceleration_zeros(T_END)
    other = vibration.free_response(t, OMEGA_N, zeta, x0=x0)
    scale = OMEGA_N * np.abs(other.v).max()
    assert np.abs(other.a).max() < 1e-11 * scale
    np.testing.assert_allclose(exact.velocity(t), other.v, rtol=1e-12, atol=1e-15 * np.abs(other.v).max())
    np.testing.assert_allclose(exact.displacement(t), other.x, rtol=1e-12, atol=1e-17)
    # consecutive extrema are half a damped period apart, exactly
    omega_d = OMEGA_N * np.sqrt(1 - zeta**2)
    np.testing.assert_allclose(np.diff(t), np.pi / omega_d, rtol=1e-12)


def test_peaks_are_not_sample_maxima_but_at_least_as_high_as_any_sample_nearby():
    # The located peak is the true local maximum: no sample on a fine grid around it exceeds it.
    exact = SingleModeResponse(OMEGA_N, 0.0088, -1e-4)
    peaks = velocity_peaks(exact, T_END)
    period = 2 * np.pi / exact.omega_d
    for tp, vp in zip(peaks.times[:5], peaks.velocities[:5], strict=True):
        grid = np.linspace(tp - period / 8, tp + period / 8, 2001)
        assert exact.velocity(grid).max() <= vp * (1 + 1e-14)


def test_eigen_solution_matches_the_matrix_exponential():
    # Independent oracle for the multi-DOF exact solution: z(t) = expm(A t) z0.
    M = np.diag([1.0, 2.0, 0.5])
    K = np.array([[300.0, -100.0, 0.0], [-100.0, 250.0, -80.0], [0.0, -80.0, 120.0]])
    C = 0.002 * K + 0.1 * M + np.diag([0.3, 0.0, 0.0])  # not proportional: complex modes
    x0, v0, out = np.array([1.0, 0.2, -0.4]), np.array([0.0, 1.0, 0.5]), np.array([0.3, -1.0, 2.0])
    exact = ExactLinearResponse.from_matrices(M, C, K, x0, v0, out)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    for t in (0.0, 0.37, 2.9, 11.3):
        z = scipy.linalg.expm(A * t) @ np.concatenate([x0, v0])
        a = A[3:] @ z
        # round-off of a few eigen-solves: 1e-10 of the state's size
        assert exact.displacement(t) == pytest.approx(out @ z[:3], abs=1e-10)
        assert exact.velocity(t) == pytest.approx(out @ z[3:], abs=1e-10)
        assert exact.acceleration(t) == pytest.approx(out @ a, abs=1e-9)


def test_one_dof_closed_form_and_eigen_solution_agree():
    M, C, K = paper_model(0.0088)
    a = SingleModeResponse(OMEGA_N, 0.0088, 2e-4, 0.01)
    b = ExactLinearResponse.from_matrices(M, C, K, [2e-4], [0.01], [1.0])
    # brentq to 1e-15 s on the analytic acceleration: agreement far below a nanosecond
    np.testing.assert_allclose(b.acceleration_zeros(T_END), a.acceleration_zeros(T_END), rtol=0, atol=1e-13)


@pytest.mark.parametrize("zeta", [0.0088, 0.0142])
def test_exact_and_tight_integration_agree_to_round_off_at_period_32(zeta):
    # The verification: below 1e-6 of a period and 1e-6 relative in velocity at period 32. DOP853 at
    # rtol 1e-12 over 32 periods should in fact be near 1e-10, so also check 1e-9: a sloppy dense-output or
    # peak location (e.g. a sample maximum) fails that by orders of magnitude.
    M, C, K = paper_model(zeta)
    result = compare_free_decay(M, C, K, [-1e-4], [0.0], [1.0], T_END)
    row = {r["period"]: r for r in result.rows()}[32]
    assert abs(row["time_error"]) < 1e-6 and abs(row["velocity_error"]) < 1e-6
    assert abs(row["time_error"]) < 1e-9 and abs(row["velocity_error"]) < 1e-9
    assert row["velocity_closed_form"] > 0  # released from -Y0: the first velocity peak is positive
    assert [r["period"] for r in result.rows()] == [1, 10, 32, result.count]


def _newmark_damped_frequency(omega_n, zeta, h):
    """omega_d of the Newmark average-acceleration recurrence: arg of its amplification matrix eigenvalue / h."""
    k, c = omega_n**2, 2 * zeta * omega_n
    left = np.array([[1 + h * h / 4 * k, h * h / 4 * c], [h / 2 * k, 1 + h / 2 * c]])
    right = np.array([[1 - h * h / 4 * k, h - h * h / 4 * c], [-h / 2 * k, 1 - h / 2 * c]])
    lam = np.linalg.eigvals(np.linalg.solve(left, right))
    return np.abs(np.angle(lam)).max() / h


def test_coarse_newmark_step_shows_a_growing_time_error_equal_to_its_period_elongation():
    zeta, h = 0.0088, 1e-3  # omega h = 0.48: a coarse step, 13 steps per period
    M, C, K = paper_model(zeta)
    result = compare_free_decay(M, C, K, [-1e-4], [0.0], [1.0], T_END, Integrator("newmark", step=h))
    errors = {r["period"]: r["time_error"] for r in result.rows()}
    # it grows, period after period
    assert 0 < errors[1] < errors[10] < errors[32]
    assert errors[32] > 0.1  # a tenth of a period lost by period 32
    steps = np.diff(result.time_errors())
    assert np.all(steps > 0)
    # and the drift per period is the scheme's period elongation, omega_d / omega_d_numerical - 1 (exact
    # for the recurrence; the Hermite interpolation between steps adds far less than 0.1 %)
    omega_d = OMEGA_N * np.sqrt(1 - zeta**2)
    expected = omega_d / _newmark_damped_frequency(OMEGA_N, zeta, h) - 1
    assert result.drift() == pytest.approx(expected, rel=1e-3)


def test_rk4_fixed_step_phase_and_amplitude_errors_match_its_amplification_matrix():
    zeta, h = 0.0088, 1e-3
    M, C, K = paper_model(zeta)
    result = compare_free_decay(M, C, K, [-1e-4], [0.0], [1.0], T_END, Integrator("rk4", step=h))
    A = h * np.array([[0.0, 1.0], [-OMEGA_N**2, -2 * zeta * OMEGA_N]])
    G = sum(np.linalg.matrix_power(A, j) / math.factorial(j) for j in range(5))  # RK4 on a linear system
    lam = np.linalg.eigvals(G)
    lam = lam[np.argmax(lam.imag)]
    omega_d = OMEGA_N * np.sqrt(1 - zeta**2)
    assert result.drift() == pytest.approx(omega_d / (np.angle(lam) / h) - 1, rel=0.02)
    # amplitude: per period the scheme's modulus over the exact decay, compounded, and the exact envelope's
    # decay over the extra time the numerical peak is late by (sigma T_d per period of drift)
    period = 2 * np.pi / omega_d
    per_period = np.log((abs(lam) / np.exp(-zeta * OMEGA_N * h)) ** (period / h))
    ratio = np.log(1 + result.velocity_errors())
    slope = np.polyfit(np.arange(1, ratio.size + 1), ratio, 1)[0]
    assert slope == pytest.approx(per_period - zeta * OMEGA_N * period * result.drift(), rel=0.01)


def test_loose_adaptive_tolerance_error_grows_and_tight_one_does_not():
    M, C, K = paper_model(0.0088)
    loose = compare_free_decay(M, C, K, [-1e-4], [0.0], [1.0], T_END, Integrator("RK45", rtol=1e-5, atol=1e-8))
    tight = compare_free_decay(M, C, K, [-1e-4], [0.0], [1.0], T_END)
    e_loose, e_tight = np.abs(loose.time_errors()), np.abs(tight.time_errors())
    assert e_loose[31] > 10 * e_loose[0] and e_loose[31] > 1e-7
    assert e_tight.max() < 1e-9


def test_a_second_model_with_another_frequency_drifts_by_the_frequency_ratio():
    # The paper's "accumulative time error": two models with different natural frequencies. The FE transient
    # (modal superposition, exact) at 76.6 Hz against the PRB closed form at 75.99 Hz drifts by f_prb/f_fe - 1
    # of a period per period, to round-off (same damping ratio, so the damped periods scale alike).
    zeta = 0.0142
    M, C, K = paper_model(zeta)
    f_prb, f_fe = OMEGA_N / (2 * np.pi), 76.6
    phi = 3.0  # port displacement per modal coordinate
    fe = modal_superposition([f_fe], [zeta], [phi], [-1e-4 / phi])
    result = compare_free_decay(M, C, K, [-1e-4], [0.0], [1.0], T_END, fem_response=fe)
    assert result.drift("fem") == pytest.approx(f_prb / f_fe - 1, rel=1e-9)
    rows = {r["period"]: r for r in result.rows()}
    assert rows[32]["time_error_fem"] < rows[10]["time_error_fem"] < rows[1]["time_error_fem"] < 0


def test_multi_dof_model_first_mode_decay_exact_vs_integrated():
    M = np.diag([1e-3, 2e-3])
    K = np.array([[900.0, -300.0], [-300.0, 600.0]])
    C = modal_damping_matrix(M, K, 0.01)
    w2, phi = scipy.linalg.eigh(K, M)
    x0 = -1e-4 * phi[:, 0] / phi[0, 0]
    result = compare_free_decay(M, C, K, x0, np.zeros(2), [1.0, 0.0], 0.5)
    assert result.count >= 32
    assert result.damped_period == pytest.approx(2 * np.pi / np.sqrt(w2[0] * (1 - 0.01**2)), rel=1e-12)
    assert np.abs(result.time_errors()).max() < 1e-9
    assert result.zeta == pytest.approx(0.01, rel=1e-9)


def test_the_released_mode_and_why_are_carried_into_the_json():
    # a 2-DOF model released in its second mode: the record says which mode (1-based) and why, and which FE
    # mode the FE transient released; the closed form's damped period is that mode's
    M = np.diag([1e-3, 2e-3])
    K = np.array([[900.0, -300.0], [-300.0, 600.0]])
    C = modal_damping_matrix(M, K, 0.01)
    w2, phi = scipy.linalg.eigh(K, M)
    x0 = -1e-4 * phi[:, 1] / phi[0, 1]
    fe = modal_superposition([np.sqrt(w2[1]) / (2 * np.pi) * 1.01], [0.01], [1.0], [-1e-4])
    result = compare_free_decay(M, C, K, x0, np.zeros(2), [1.0, 0.0], 0.1, fem_response=fe, mode=2,
                                mode_reason="chosen with --mode 2", fem_mode=3, fem_mode_reason="its partner")
    assert result.damped_period == pytest.approx(2 * np.pi / np.sqrt(w2[1] * (1 - 0.01**2)), rel=1e-9)
    data = result.to_dict()
    assert (data["mode"], data["mode_reason"]) == (2, "chosen with --mode 2")
    assert (data["fem_mode"], data["fem_mode_reason"]) == (3, "its partner")
    # without an FE transient there is no FE mode to name; without a chosen mode the keys are there, empty
    bare = compare_free_decay(M, C, K, x0, np.zeros(2), [1.0, 0.0], 0.1, fem_mode=3).to_dict()
    assert bare["mode"] is None and bare["mode_reason"] == "" and "fem_mode" not in bare


def test_modal_damping_matrix_gives_every_mode_its_ratio():
    M = np.diag([1.0, 3.0, 2.0])
    K = np.array([[5.0, -2.0, 0.0], [-2.0, 6.0, -1.0], [0.0, -1.0, 4.0]]) * 1e3
    C = modal_damping_matrix(M, K, [0.01, 0.02, 0.05])
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = np.sort_complex(lam[lam.imag > 0])
    np.testing.assert_allclose(sorted(-lam.real / np.abs(lam)), [0.01, 0.02, 0.05], rtol=1e-10)


@settings(max_examples=40, deadline=None)
@given(omega=st.floats(1.0, 5e3), zeta=st.floats(0.0, 0.3), x0=st.floats(-1.0, 1.0), v0=st.floats(-1.0, 1.0))
def test_analytic_extrema_are_zeros_of_the_acceleration(omega, zeta, x0, v0):
    if abs(x0) + abs(v0) < 1e-3:
        return
    exact = SingleModeResponse(omega, zeta, x0, v0)
    t_end = 10 * 2 * np.pi / exact.omega_d
    t = exact.acceleration_zeros(t_end)
    assert t.size in (19, 20, 21)
    assert np.all(t > 0) and np.all(np.diff(t) > 0)
    scale = omega * np.hypot(v0, omega * x0)  # |a| of the undamped oscillator of the same energy
    assert np.abs(exact.acceleration(t)).max() < 1e-9 * scale
    v = exact.velocity(t)
    assert np.all(np.sign(v[:-1]) != np.sign(v[1:]))  # maxima and minima alternate


def test_integrate_validates_input():
    with pytest.raises(InputError, match="fixed step"):
        Integrator("newmark")
    with pytest.raises(InputError, match="unknown"):
        Integrator("euler")
    with pytest.raises(InputError, match="duration"):
        integrate([[1.0]], [[0.0]], [[1.0]], [1.0], [0.0], [1.0], 0.0)
    with pytest.raises(InputError, match="under-damped"):
        SingleModeResponse(10.0, 1.5, 1.0)
