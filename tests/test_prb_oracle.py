"""The PRB engine against sympy.physics.mechanics (LagrangesMethod with loop constraints) on a closed four-bar.

An independent derivation of the same physics: absolute link angles as coordinates, the loop closure as holonomic
constraints, torsional springs on the relative rotations and viscous dampers as torques on the link frames. Its
exact linearisation must give the same eigenvalues as the null-space PRB model of flexdyn.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import sympy as sm
import sympy.physics.mechanics as me

from flexdyn import prb
from flexdyn.prb.generators import four_bar

POINTS = ((0.0, 0.0), (0.01, 0.04), (0.05, 0.05), (0.06, 0.0))
STIFFNESS = (18.961, 12.0, 25.0, 9.5)        # N m/rad, all different so every ratio matters
DAMPING = (2e-3, 1e-3, 4e-3, 0.5e-3)          # N m s/rad, unequal: not proportional to K


def _oracle_matrices(mech):
    """Linearised Lagrange equations ``M q'' + C q' + K q = Phi_q^T lambda`` and the loop Jacobian ``Phi_q``."""
    q = me.dynamicsymbols("q1:4")
    qd = [me.dynamicsymbols(f"q{i}", 1) for i in range(1, 4)]
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    pts = [np.array(p) for p in POINTS]
    frames, bodies = [], []
    joint = O.locatenew("O1", pts[0][0] * N.x + pts[0][1] * N.y)
    for i, name in enumerate(("crank", "coupler", "rocker")):
        link, d = mech.body(name), pts[i + 1] - pts[i]
        length, alpha = np.hypot(*d), np.arctan2(d[1], d[0])
        F = N.orientnew(f"F{i}", "Axis", [q[i], N.z])
        F.set_ang_vel(N, qd[i] * N.z)
        direction = sm.cos(alpha + q[i]) * N.x + sm.sin(alpha + q[i]) * N.y
        G = joint.locatenew(f"G{i}", length / 2 * direction)
        G.set_vel(N, G.pos_from(O).dt(N))
        bodies.append(me.RigidBody(f"link{i}", G, F, link.mass, (me.inertia(F, 0, 0, link.inertia), G)))
        frames.append(F)
        joint = joint.locatenew(f"J{i}", length * direction)
    closure = joint.pos_from(O) - (pts[3][0] * N.x + pts[3][1] * N.y)
    constraints = [closure.dot(N.x), closure.dot(N.y)]
    # Hinges H1 (ground-crank), H2 (crank-coupler), H3 (coupler-rocker), H4 (rocker-ground): phi_B - phi_A.
    rel = [q[0], q[1] - q[0], q[2] - q[1], -q[2]]
    rel_rate = [qd[0], qd[1] - qd[0], qd[2] - qd[1], -qd[2]]
    V = sum(k * r**2 / 2 for k, r in zip(STIFFNESS, rel, strict=True))
    torques = [0, 0, 0]
    for h, (a, b) in enumerate([(None, 0), (0, 1), (1, 2), (2, None)]):
        if b is not None:
            torques[b] += -DAMPING[h] * rel_rate[h]
        if a is not None:
            torques[a] += DAMPING[h] * rel_rate[h]
    forces = [(frames[i], torques[i] * N.z) for i in range(3)]
    lm = me.LagrangesMethod(me.Lagrangian(N, *bodies) - V, q, hol_coneqs=constraints, forcelist=forces, frame=N)
    eom = lm.form_lagranges_equations()
    qdd = [x.diff() for x in qd]
    # Linearise about the drawn configuration at rest with no constraint force (no static load). The
    # derivatives are taken numerically by complex step, exact to round-off (no subtractive cancellation),
    # which is much faster than differentiating the symbolic trigonometric expressions.
    variables = [*q, *qd, *qdd, *lm.lam_vec]
    f_eom = sm.lambdify(variables, eom, "numpy")
    f_con = sm.lambdify(variables, sm.Matrix(constraints), "numpy")

    def jac(function, start: int, count: int) -> np.ndarray:
        h = 1e-30
        columns = []
        for j in range(start, start + count):
            x = np.zeros(len(variables), dtype=complex)
            x[j] = 1j * h
            columns.append(np.asarray(function(*x), dtype=complex).ravel().imag / h)
        return np.array(columns).T

    return jac(f_eom, 6, 3), jac(f_eom, 3, 3), jac(f_eom, 0, 3), jac(f_con, 0, 3)


def test_four_bar_matches_lagrange_oracle():
    mech = four_bar(POINTS, stiffness=STIFFNESS, damping=DAMPING)
    model = prb.build(mech)
    assert model.dof == 1
    M, C, K, Phi = _oracle_matrices(mech)
    # Independent motion of the oracle's angles: the null space of its loop Jacobian (1 column).
    n = scipy.linalg.null_space(Phi)
    A = np.array([[0.0, 1.0], [-(n.T @ K @ n).item(), -(n.T @ C @ n).item()]]) / [[1.0], [(n.T @ M @ n).item()]]
    lam = np.linalg.eigvals(A)
    lam_oracle = lam[np.argmax(lam.imag)]
    modes = prb.modal(model)
    omega_n = abs(lam_oracle)
    # Both are exact linearisations of the same equations; only round-off separates them.
    assert modes.omega[0] == pytest.approx(omega_n, rel=1e-9)
    assert modes.damping_ratios[0] == pytest.approx(-lam_oracle.real / omega_n, rel=1e-8)
