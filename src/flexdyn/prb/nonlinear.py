"""Large-rotation simulation of the pseudo-rigid-body model (revolute joints and torsional springs).

Each moving body has absolute coordinates ``(X, Y, phi)`` of its centre of mass; the state integrated is their
change from the drawn configuration and its rate. The joints are exact (nonlinear) revolute constraints; the
equations of motion are solved at every instant in the null space of the constraint Jacobian (redundant
constraints, as in a parallelogram, are fine), with Baumgarte stabilisation of the constraint drift:

    Phi_q q'' = gamma - 2 a Phi' - a^2 Phi,    N^T M N w = N^T (Q + h - M q''_p),    q'' = q''_p + N w

Forces at ports act along the port's fixed (world) direction at the moving port point, and a port reads the
displacement of its point along that direction. Actuators are springs and dampers along their fixed axis; their
moving mass moves along the axis only. Modal or Rayleigh damping, defined on the linear model, acts as the
constant body-coordinate damping matrix that reproduces it at the drawn configuration. Integration:
``scipy.integrate.solve_ivp`` (DOP853). At small amplitude the result converges to the linear model's (see
``tests/test_prb_nonlinear.py``).

Examples
--------
>>> import numpy as np
>>> from flexdyn.prb import build, Excitation
>>> from flexdyn.prb.generators import lever
>>> model = build(lever(stiffness=417.14))
>>> r = simulate_nonlinear(model, [Excitation("initial-velocity", "output", 1e-3)], np.linspace(0, 0.01, 5))
>>> r.method.startswith("nonlinear")
True
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import InputError
from ..results import TimeResponse
from .assembly import LockedJoints, build
from .bodies import rotation
from .response import initial_state
from .validity import hinge_model_setting

__all__ = ["Mobility", "NonlinearPRB", "check_large_rotation", "evaluation_budget", "mobility", "simulate_nonlinear"]

#: Second-order residual, relative to the largest second-order term, above which a motion breaks the joints.
_LOCK_TOLERANCE = 1e-6


def _rot_prime(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[-s, -c], [c, -s]])


@dataclass
class _Point:
    body: int          # index of the moving body
    s: np.ndarray      # body-fixed offset from the centre of mass (drawn configuration)
    mass: float
    inertia: float
    direction: np.ndarray | None   # restrict the mass to motion along this world direction


def check_large_rotation(model, names: dict[str, str] | None = None) -> None:
    r"""Refuse a model that has no large-rotation form: a lumped description, a hinge model other than "prb".

    Parameters
    ----------
    model : LinearModel
        From :func:`flexdyn.prb.build`.
    names : dict of str to str, optional
        How the caller calls ``hinge_model`` and the nonlinear run (the command line: ``{"hinge_model":
        "--hinge-model", "nonlinear": "--nonlinear"}``); by default the Python names, and the message says
        to build the model with ``hinge_model='prb'``.

    Raises
    ------
    InputError
        Naming the model's hinge model and how to ask for the PRB one.

    Examples
    --------
    >>> import flexdyn as fd
    >>> from flexdyn.prb import build
    >>> model = build(fd.load_example("single-hinge-lever"), hinge_model="compliance")
    >>> try:
    ...     check_large_rotation(model, {"hinge_model": "--hinge-model", "nonlinear": "--nonlinear"})
    ... except InputError as error:
    ...     print(*str(error).split("; "), sep="\n")
    --nonlinear: the large-rotation simulation is of the PRB (revolute) model
    the compliance hinge model has no large-rotation form here: use --hinge-model prb
    """
    names = names or {}
    if model.hinge_model == "lumped":
        raise InputError(f"mechanism '{model.mechanism.name}': a lumped description has no geometry, so no "
                         "large-rotation simulation; describe the bodies and hinges to use it", parameter="model")
    if model.hinge_model == "prb" and not model.fe_hinges:
        return
    chosen = model.fe_hinges or model.hinge_model
    _refuse_locked_pins(model, chosen, names)
    if "hinge_model" not in names:
        raise InputError(f"the nonlinear simulation is of the PRB (revolute) model; the {chosen} model has no "
                         "large-rotation form here (build it with hinge_model='prb')", parameter="model")
    raise InputError(f"{names.get('nonlinear', 'nonlinear')}: the large-rotation simulation is of the PRB "
                     f"(revolute) model; the {chosen} hinge model has no large-rotation form here: use "
                     f"{hinge_model_setting(names['hinge_model'], 'prb')}", parameter="nonlinear")


def _refuse_locked_pins(model, chosen: str, names: dict[str, str]) -> None:
    """Refuse without pointing to the pin model when its joints lock: then no hinge model here has a
    large-rotation form (advising the pin model would send the user on to a refusal that advises this one)."""
    try:
        build(model.mechanism, hinge_model="prb")
    except LockedJoints:
        flag = names.get("nonlinear", "nonlinear")
        raise InputError(f"{flag}: the large-rotation simulation is of the PRB (revolute) model, and as pins the "
                         f"joints of '{model.mechanism.name}' lock (0 degrees of freedom): its motion is the "
                         f"hinges' compliance, which only the linear {chosen} model has; simulate without "
                         f"{flag}", parameter="nonlinear") from None


class NonlinearPRB:
    """The nonlinear PRB equations of a mechanism (built from a PRB :class:`~flexdyn.prb.LinearModel`).

    Parameters
    ----------
    model : LinearModel
        A ``hinge_model="prb"`` model of a drawn mechanism: its bodies, joints, springs, dampers and masses, and
        its modal or Rayleigh damping carried to the body coordinates.
    baumgarte : float, optional
        Baumgarte stabilisation rate ``a`` of the constraint drift, 1/s (default: the highest natural angular
        frequency of the linear model).

    Attributes
    ----------
    model : LinearModel
        As given.
    n : int
        Number of body coordinates (three per moving body).
    alpha : float
        The Baumgarte rate used, 1/s.
    """

    def __init__(self, model, baumgarte: float | None = None):
        check_large_rotation(model)
        mech = model.mechanism
        self.model = model
        self.names = list(model.body_offsets)
        self.index = {name: i for i, name in enumerate(self.names)}
        self.n = 3 * len(self.names)
        refs = {b.name: np.asarray(b.centroid, dtype=float) for b in mech.bodies}
        self.refs = refs
        ports = {p.name: p for p in mech.ports}
        self.points: list[_Point] = []
        for b in mech.moving_bodies:
            self.points.append(_Point(self.index[b.name], np.zeros(2), float(b.mass), float(b.inertia), None))
        for s in mech.sensors:
            p = ports[s.port]
            if p.body in self.index:
                self.points.append(_Point(self.index[p.body], p.at - refs[p.body], s.mass, 0.0, None))
        for pm in mech.point_masses:
            if pm.body in self.index:
                self.points.append(_Point(self.index[pm.body], pm.at - refs[pm.body], pm.mass, pm.inertia, None))
        for a in mech.actuators:
            p = ports[a.port]
            if a.moving_mass and p.body in self.index:
                self.points.append(_Point(self.index[p.body], p.at - refs[p.body], a.moving_mass, 0.0,
                                          np.asarray(p.direction, dtype=float)))
        self.hinges, self.hinge_names = [], []
        for h in mech.hinges:
            if h.name not in model.hinge_stiffness:
                continue
            ends = []
            for body in h.between:
                if body in self.index:
                    ends.append((self.index[body], np.asarray(h.at) - refs[body]))
                else:
                    ends.append((None, np.asarray(h.at, dtype=float)))
            self.hinges.append((ends, model.hinge_stiffness[h.name], float(h.damping)))
            self.hinge_names.append(h.name)
        self.ports = {}
        for p in mech.ports:
            i = self.index.get(p.body)
            self.ports[p.name] = (i, np.asarray(p.at, dtype=float) - refs[p.body],
                                  np.asarray(p.direction, dtype=float))
        self.actuators = [(a.port, float(a.stiffness), float(a.damping)) for a in mech.actuators]
        # Modal or Rayleigh damping is defined on the linear coordinates; carry it to the body coordinates so
        # that N^T C_extra N equals it at the drawn configuration (hinge and actuator dampers are explicit).
        extra = model.C - model.details.get("C_dampers", np.zeros_like(model.C))
        self.C_extra = None
        if np.any(extra):
            M_full = np.zeros((self.n, self.n))
            for part in model.mass_parts:
                M_full[np.ix_(part.index, part.index)] += part.matrix
            left = M_full @ model.basis @ np.linalg.inv(model.M)
            self.C_extra = left @ extra @ left.T
        self._vectorise()
        w2 = scipy.linalg.eigvalsh(model.K, model.M)
        self.alpha = float(baumgarte if baumgarte is not None else np.sqrt(max(w2.max(), 1.0)))

    def _vectorise(self) -> None:
        """Arrays over points and hinges, so that one evaluation of the equations has no Python loop."""
        free = [p for p in self.points if p.direction is None]
        self.directed = [p for p in self.points if p.direction is not None]
        self.p_body = np.array([p.body for p in free], dtype=int)
        self.p_s = np.array([p.s for p in free], dtype=float).reshape(-1, 2)
        self.p_mass = np.array([p.mass for p in free], dtype=float)
        self.p_inertia = np.array([p.inertia for p in free], dtype=float)
        nb = len(self.names)
        # Hinge sides: body index (nb = ground, a padded zero pose) and the offset (or the fixed point).
        self.h_body = np.array([[nb if i is None else i for i, _ in ends] for ends, _, _ in self.hinges],
                               dtype=int).reshape(-1, 2)
        self.h_s = np.array([[s for _, s in ends] for ends, _, _ in self.hinges], dtype=float).reshape(-1, 2, 2)
        self.h_k = np.array([k for _, k, _ in self.hinges], dtype=float)
        self.h_c = np.array([c for _, _, c in self.hinges], dtype=float)
        self.ref_pad = np.vstack([np.array([self.refs[n] for n in self.names]).reshape(-1, 2), np.zeros((1, 2))])
        blocks = 3 * np.arange(nb)
        self.block_rows = (blocks[:, None, None] + np.arange(3)[None, :, None]) + 0 * np.arange(3)[None, None, :]
        self.block_cols = (blocks[:, None, None] + 0 * np.arange(3)[None, :, None]) + np.arange(3)[None, None, :]

    def _padded(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(nb+1, 2) translations and (nb+1,) rotations, the last row the ground (zero)."""
        x3 = np.vstack([x.reshape(-1, 3), np.zeros((1, 3))])
        return x3[:, :2], x3[:, 2]

    # -- kinematics ---------------------------------------------------------------------------------------
    def _pose(self, dq: np.ndarray, i: int) -> tuple[np.ndarray, float]:
        return self.refs[self.names[i]] + dq[3 * i:3 * i + 2], dq[3 * i + 2]

    def point(self, dq, i, s):
        """World position of the body-fixed offset ``s`` of body ``i`` and its 2 x n Jacobian."""
        r, phi = self._pose(dq, i)
        J = np.zeros((2, self.n))
        J[:, 3 * i:3 * i + 2] = np.eye(2)
        J[:, 3 * i + 2] = _rot_prime(phi) @ s
        return r + rotation(phi) @ s, J

    def constraints(self, dq, dv):
        """Phi, Phi_q and gamma = -(Phi_q q')_q q' of all joints."""
        H = len(self.hinges)
        if H == 0:
            return np.zeros(0), np.zeros((0, self.n)), np.zeros(0)
        u, phi = self._padded(dq)
        _, w = self._padded(dv)
        nb = len(self.names)
        value = np.zeros((H, 2))
        gamma = np.zeros((H, 2))
        J = np.zeros((H, 2, self.n + 3))          # 3 spare columns absorb the ground side
        rows = np.arange(H)
        for side, sign in ((0, 1.0), (1, -1.0)):
            i = self.h_body[:, side]
            s_ = self.h_s[:, side]
            moving = i < nb
            c, sn = np.cos(phi[i]), np.sin(phi[i])
            Rs = np.column_stack([c * s_[:, 0] - sn * s_[:, 1], sn * s_[:, 0] + c * s_[:, 1]])
            Rs = np.where(moving[:, None], Rs, s_)       # the ground side: the fixed point itself
            value += sign * (self.ref_pad[i] * moving[:, None] + u[i] + Rs)
            gamma += sign * (Rs * (w[i] ** 2)[:, None]) * moving[:, None]
            col = 3 * i
            J[rows, 0, col] += sign
            J[rows, 1, col + 1] += sign
            J[rows, 0, col + 2] += sign * -Rs[:, 1]
            J[rows, 1, col + 2] += sign * Rs[:, 0]
        return value.ravel(), J[:, :, :self.n].reshape(2 * H, self.n), gamma.ravel()

    # -- dynamics -----------------------------------------------------------------------------------------
    def accelerations(self, t, dq, dv, forces):
        nb = len(self.names)
        _, phi = self._padded(dq)
        _, w = self._padded(dv)
        i = self.p_body
        c, sn = np.cos(phi[i]), np.sin(phi[i])
        Rs = np.column_stack([c * self.p_s[:, 0] - sn * self.p_s[:, 1], sn * self.p_s[:, 0] + c * self.p_s[:, 1]])
        a, b = -Rs[:, 1], Rs[:, 0]                       # R'(phi) s = e_z x R s
        m = self.p_mass
        blocks = np.zeros((len(i), 3, 3))
        blocks[:, 0, 0] = blocks[:, 1, 1] = m
        blocks[:, 0, 2] = blocks[:, 2, 0] = m * a
        blocks[:, 1, 2] = blocks[:, 2, 1] = m * b
        blocks[:, 2, 2] = m * (a**2 + b**2) + self.p_inertia
        M3 = np.zeros((nb, 3, 3))
        np.add.at(M3, i, blocks)
        M = np.zeros((self.n, self.n))
        M[self.block_rows, self.block_cols] = M3
        # Centripetal terms m J^T R s w^2; the rotation row vanishes since R's is normal to R s.
        Q3 = np.zeros((nb + 1, 3))
        np.add.at(Q3, (i, 0), m * Rs[:, 0] * w[i] ** 2)
        np.add.at(Q3, (i, 1), m * Rs[:, 1] * w[i] ** 2)
        if len(self.hinges):
            ia, ib = self.h_body[:, 0], self.h_body[:, 1]
            torque = self.h_k * (phi[ib] - phi[ia]) + self.h_c * (w[ib] - w[ia])
            np.add.at(Q3, (ib, 2), -torque)
            np.add.at(Q3, (ia, 2), torque)
        Q = Q3[:nb].ravel()
        for pt in self.directed:
            _p, J = self.point(dq, pt.body, pt.s)
            d = pt.direction
            Jd = d @ J
            M += pt.mass * np.outer(Jd, Jd)
            Q += pt.mass * Jd * (d @ (rotation(phi[pt.body]) @ pt.s * w[pt.body] ** 2))
        if self.C_extra is not None:
            Q -= self.C_extra @ dv
        for name, force in forces(t):
            Q += self._port_force(dq, name, force)
        for port, k, c in self.actuators:
            u, v, Jd = self._port_state(dq, dv, port)
            Q -= (k * u + c * v) * Jd
        phi_value, Jc, gamma = self.constraints(dq, dv)
        rhs = gamma - 2 * self.alpha * (Jc @ dv) - self.alpha**2 * phi_value
        if Jc.shape[0]:
            U, S, Vt = np.linalg.svd(Jc)
            rank = int(np.sum(S > 1e-10 * S[0]))
            particular = Vt[:rank].T @ ((U[:, :rank].T @ rhs) / S[:rank])
            N = Vt[rank:].T
        else:
            particular, N = np.zeros(self.n), np.eye(self.n)
        w = np.linalg.solve(N.T @ M @ N, N.T @ (Q - M @ particular))
        return particular + N @ w

    def _port_state(self, dq, dv, name):
        i, s, d = self.ports[name]
        if i is None:
            return 0.0, 0.0, np.zeros(self.n)
        p, J = self.point(dq, i, s)
        p0 = self.refs[self.names[i]] + s
        Jd = d @ J
        return float(d @ (p - p0)), float(Jd @ dv), Jd

    def _port_force(self, dq, name, force):
        i, s, d = self.ports[name]
        if i is None:
            return np.zeros(self.n)
        _, J = self.point(dq, i, s)
        return (d @ J) * force

    def port_readings(self, dq, dv, ddq, name):
        """Displacement, velocity, acceleration of a port along its direction."""
        i, s, d = self.ports[name]
        if i is None:
            return 0.0, 0.0, 0.0
        u, v, Jd = self._port_state(dq, dv, name)
        phi, w = dq[3 * i + 2], dv[3 * i + 2]
        a = float(Jd @ ddq - d @ (rotation(phi) @ s) * w**2)
        return u, v, a

    def consistent_state(self, dq, dv, iterations: int = 50):
        """Project positions onto the joints (Gauss-Newton, least change) and velocities onto their null space."""
        dq = dq.copy()
        for _ in range(iterations):
            value, J, _ = self.constraints(dq, dv)
            if value.size == 0 or np.abs(value).max() < 1e-15:
                break
            dq -= np.linalg.lstsq(J, value, rcond=1e-10)[0]
        _, J, _ = self.constraints(dq, dv)
        if J.shape[0]:
            dv = dv - np.linalg.pinv(J, rcond=1e-10) @ (J @ dv)
        return dq, dv


@dataclass(frozen=True)
class Mobility:
    """How the joints of a PRB model constrain its large-rotation motion (:func:`mobility`).

    Attributes
    ----------
    constraints : int
        Revolute constraint rows (two per joint between bodies).
    redundant : int
        Rows beyond the rank of the constraint Jacobian at the drawn configuration.
    first_order : int
        Dimension of the first-order motions (the Jacobian's null space).
    locked : bool
        True when every first-order motion with rotation breaks a redundant constraint at second order: the
        rigid links cannot move at finite rotation (a stage guided from both sides on opposite arcs).
    lock_measure : float
        The smallest second-order residual of a unit first-order motion over the largest second-order term
        (0: some motion is compatible at second order).
    binding : float
        The largest second-order residual form of a unit first-order motion over the largest second-order term
        (0: every first-order motion is compatible, as with a third parallel link; above ``1e-6`` some motion
        breaks a redundant joint at second order although others may move).
    """

    constraints: int
    redundant: int
    first_order: int
    locked: bool
    lock_measure: float
    binding: float = 0.0

    @property
    def binds(self) -> bool:
        """True when some first-order motion breaks a redundant joint at second order."""
        return self.binding > _LOCK_TOLERANCE

    def message(self, name: str) -> str:
        """One line: why the large-rotation rigid-link model of mechanism ``name`` cannot move."""
        return (f"mechanism '{name}' is over-constrained for the large-rotation rigid-link PRB: {self.redundant} of "
                f"its joints' {self.constraints} constraints are redundant and its links cannot move at finite "
                "rotation (every motion breaks a joint at second order, as for a stage guided from both sides on "
                "arcs that curve opposite ways), so the model locks; the real part moves by its hinges' "
                "stretching, which the large-rotation PRB lacks: use the linear response (small motion; the "
                "compliance hinge model includes the stretching)")

    def binding_message(self, name: str) -> str:
        """One line: part of the links of mechanism ``name`` lock at finite rotation, which the rest drive."""
        return (f"mechanism '{name}' is over-constrained for the large-rotation rigid-link PRB: {self.redundant} of "
                f"its joints' {self.constraints} constraints are redundant and some of its {self.first_order} "
                "first-order motions break a joint at second order (part of the linkage is guided from two sides "
                "on arcs that curve opposite ways), so the model binds there and the motions that remain drive "
                "it, which stalls the integration; the real part moves by its hinges' stretching: use the linear "
                "response (the compliance hinge model includes the stretching)")


def mobility(system: NonlinearPRB) -> Mobility:
    """The redundant constraints of ``system`` and whether its links lock at finite rotation.

    The second-order test: along a motion ``q(s) = v s + w s^2 / 2`` the joints need ``Phi_q w = gamma(v)``
    (:meth:`NonlinearPRB.constraints`), solvable only when ``gamma(v)`` has no part on the redundant directions
    ``P`` (the left null space of ``Phi_q``). ``gamma`` is linear in the squares of the bodies' rotation rates,
    so ``P^T gamma(N a)`` is a set of quadratic forms in the first-order coordinates ``a``; the links lock when
    none but ``a = 0`` (or a motion without rotation) zeroes them all, and part of them binds when some ``a``
    does not (:attr:`Mobility.binds`: an arm free to turn on a locked stage).

    Parameters
    ----------
    system : NonlinearPRB
        The large-rotation equations of a PRB model.

    Returns
    -------
    Mobility

    Examples
    --------
    >>> from flexdyn.prb import build
    >>> from flexdyn.prb.generators import lever
    >>> m = mobility(NonlinearPRB(build(lever(stiffness=417.14))))
    >>> m.redundant, m.locked
    (0, False)
    """
    zero = np.zeros(system.n)
    _, J, _ = system.constraints(zero, zero)
    if J.shape[0] == 0:
        return Mobility(0, 0, system.n, False, 0.0)
    U, S, Vt = np.linalg.svd(J)
    rank = int(np.sum(S > 1e-10 * S[0]))
    N = Vt[rank:].T
    redundant = J.shape[0] - rank
    if redundant == 0 or N.shape[1] == 0:
        return Mobility(J.shape[0], redundant, N.shape[1], False, 0.0)
    rates = [np.eye(system.n)[3 * i + 2] for i in range(len(system.names))]
    G = np.column_stack([system.constraints(zero, e)[2] for e in rates])  # gamma per unit squared rate
    C, R = U[:, rank:].T @ G, N[2::3]
    scale = np.linalg.norm(G, 2) * np.linalg.norm(R, 2) ** 2
    if not scale > 0:  # no first-order motion turns a body
        return Mobility(J.shape[0], redundant, N.shape[1], False, 0.0)
    binding = float(max(np.linalg.norm(R.T @ (c[:, None] * R), 2) for c in C) / scale)
    measure = _smallest_residual(C, R, scale) if binding > _LOCK_TOLERANCE else 0.0
    return Mobility(J.shape[0], redundant, N.shape[1], bool(measure > _LOCK_TOLERANCE), float(measure), binding)


def _smallest_residual(C: np.ndarray, R: np.ndarray, scale: float) -> float:
    """min over unit ``a`` of ``|C (R a)^2| / scale``: exact for one first-order motion, else least squares from
    several starts on ``[C (R a)^2 / scale, |a|^2 - 1]`` (a compatible motion's residual falls to round-off)."""
    C = C / scale
    d = R.shape[1]
    if d == 1:
        return float(np.linalg.norm(C @ R[:, 0] ** 2))
    from scipy.optimize import least_squares  # only for a redundant linkage with several first-order motions

    def residuals(a):
        return np.append(C @ (R @ a) ** 2, a @ a - 1.0)

    def jacobian(a):
        return np.vstack([2.0 * C @ ((R @ a)[:, None] * R), 2.0 * a])

    best = np.inf
    for a0 in [*np.eye(d), *np.random.default_rng(0).standard_normal((d, d))]:
        a = least_squares(residuals, a0 / np.linalg.norm(a0), jac=jacobian, xtol=1e-12, ftol=1e-12, gtol=1e-12,
                          max_nfev=200).x
        best = min(best, float(np.linalg.norm(C @ (R @ (a / np.linalg.norm(a))) ** 2)))
        if best < 1e-3 * _LOCK_TOLERANCE:
            break
    return best


def simulate_nonlinear(model, excitations, t, channels: list[str] | None = None, rtol: float = 1e-10,
                       atol: float = 1e-14, max_evaluations: int | None = None) -> TimeResponse:
    """Large-rotation response of a PRB model to ``excitations`` (same kinds as :func:`~flexdyn.prb.response`).

    Initial displacements use the linear static shape, projected onto the joint constraints (so the port starts
    at the requested value to first order in the amplitude).

    Parameters
    ----------
    model : LinearModel
        A ``hinge_model="prb"`` model of a drawn mechanism.
    excitations : iterable of Excitation
        Forces and initial conditions at the ports.
    t : array_like
        Output times, s, increasing strictly from >= 0.
    channels : list of str, optional
        Ports to report (default: all).
    rtol : float
        Relative tolerance of the integrator (DOP853).
    atol : float
        Absolute tolerance on the coordinates, m or rad; the velocities get ``atol`` times the highest natural
        angular frequency of the linear model.
    max_evaluations : int, optional
        Most evaluations of the equations of motion before the run stops with a message (default
        :func:`evaluation_budget`: 2000 per period of the highest linear mode over ``t``, at least 50 000).

    Returns
    -------
    TimeResponse
        Displacement (m), velocity (m/s) and acceleration (m/s^2) along each port's direction; the largest
        constraint violation is in ``method``.

    Raises
    ------
    InputError
        For a model that is not a drawn PRB one, bad output times, links that lock at finite rotation
        (:func:`mobility`: refused before any integration), and an integration that runs out of
        ``max_evaluations`` (its step size collapsed) or fails.
    """
    return _simulate(model, excitations, t, channels, (rtol, atol), max_evaluations)[0]


def _simulate(model, excitations, t, channels, tolerance, max_evaluations) -> tuple[TimeResponse, dict[str, float]]:
    """:func:`simulate_nonlinear`'s response and the peak |relative rotation| of each hinge over it, rad."""
    rtol, atol = tolerance
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 1 or t[0] < 0 or np.any(np.diff(t) <= 0):
        raise InputError("t: the output times must increase strictly from >= 0", parameter="t")
    system = NonlinearPRB(model)
    excitations = list(excitations)
    _check_mobility(system)
    channels = list(model.ports) if channels is None else channels
    for c in channels:
        model.port(c, parameter="channels")
    x0 = initial_state(model, excitations)
    y0 = np.concatenate(system.consistent_state(model.basis @ x0[:model.dof], model.basis @ x0[model.dof:]))
    drives = [e for e in excitations if not e.is_initial]

    def forces(time):
        return [(e.port, float(e.force(np.array([time]))[0])) for e in drives]

    budget = max_evaluations if max_evaluations is not None else evaluation_budget(model, float(t[-1] - t[0]))
    states = _integrate(system, forces, y0, t, _break_times(drives), (rtol, atol), budget)
    readings, violation = _port_readings(system, forces, states, t, channels)
    return TimeResponse(
        t=t, displacement={c: readings[c][0] for c in channels}, velocity={c: readings[c][1] for c in channels},
        acceleration={c: readings[c][2] for c in channels}, units={c: "m" for c in channels},
        model="prb-nonlinear",
        method=f"nonlinear PRB, solve_ivp DOP853 rtol={rtol:g}, Baumgarte {system.alpha:.4g} 1/s, "
               f"max constraint violation {violation:.2e} m",
        assumptions=(*model.assumptions[1:], "large rotations: exact revolute joints, torsional springs on the "
                     "relative rotation", *(f"excitation: {e.describe()}" for e in excitations)),
    ), _peak_rotations(system, states)


def _peak_rotations(system: NonlinearPRB, states: np.ndarray) -> dict[str, float]:
    """Largest |relative rotation| of each hinge over the states (2 n, len(t)), rad."""
    if not system.hinges:
        return {}
    nb = len(system.names)
    phi = np.vstack([states[:system.n].reshape(nb, 3, -1)[:, 2, :], np.zeros((1, states.shape[1]))])
    theta = phi[system.h_body[:, 1]] - phi[system.h_body[:, 0]]
    return {name: float(np.abs(row).max()) for name, row in zip(system.hinge_names, theta, strict=True)}


def _check_mobility(system: NonlinearPRB) -> None:
    """Refuse, before integrating, links that lock at finite rotation, or of which a part locks (the motions
    that remain drive it, and the integrator's step collapses)."""
    links = mobility(system)
    if links.locked:
        raise InputError(links.message(system.model.mechanism.name), parameter="model")
    if links.binds:
        raise InputError(links.binding_message(system.model.mechanism.name), parameter="model")


def _break_times(drives) -> list[float]:
    """Times where a force jumps or kinks, s, sorted: the integrator restarts there."""
    breaks = {e.start for e in drives} | {e.start + e.duration for e in drives if e.kind == "pulse"}
    for e in drives:
        # The kinks of a sampled force: the integrator restarts there instead of shrinking its step at each.
        if e.kind == "signal" and len(e.samples[0]) <= 2000:
            breaks |= {float(x) for x in e.samples[0]}
    return sorted(breaks)


def evaluation_budget(model, duration: float) -> int:
    """Default most evaluations of the large-rotation equations over ``duration``, s: 2000 per period of the
    highest linear mode, at least 100 000 (a smooth run takes tens per period; DOP853 makes 12 per step).

    Parameters
    ----------
    model : LinearModel
        The PRB model.
    duration : float
        Simulated time, s.

    Returns
    -------
    int
    """
    highest = np.sqrt(max(scipy.linalg.eigvalsh(model.K, model.M).max(), 1.0)) / (2 * np.pi)
    return int(max(50_000, 2000 * highest * duration))


class _OutOfBudget(Exception):
    """Raised inside the right-hand side when the evaluation budget is spent."""


def _integrate(system: NonlinearPRB, forces, y0: np.ndarray, t: np.ndarray, breaks: list[float], tolerance,
               budget: int) -> np.ndarray:
    """States ``[dq, dv]`` at the output times ``t``, shape (2 n, len(t)): DOP853 from break to break, within
    ``budget`` evaluations of the equations (``tolerance``: rtol, atol)."""
    n, model = system.n, system.model
    rtol, atol = tolerance
    spent = [0, 0.0]

    def rhs(time, y):
        spent[0] += 1
        spent[1] = max(spent[1], time)
        if spent[0] > budget:
            raise _OutOfBudget
        return np.concatenate([y[n:], system.accelerations(time, y[:n], y[n:], forces)])

    edges = [0.0, *(b for b in breaks if 0.0 < b < t[-1]), t[-1]]
    y = y0
    states = np.zeros((2 * n, len(t)))
    states[:, t == 0.0] = y[:, None]
    highest = np.sqrt(max(scipy.linalg.eigvalsh(model.K, model.M).max(), 1.0)) / (2 * np.pi)
    # atol is a length (or angle); velocities get it times the highest angular frequency, the same accuracy in
    # position terms. A velocity tolerance of atol itself sits at the round-off noise of stiff mechanisms (the
    # bridge amplifier's 7 kHz actuator mode) and made the step control crawl, 50 to 100 times slower.
    from scipy.integrate import solve_ivp  # heavy (0.3 s): only for a nonlinear simulation, not every PRB model

    tolerances = np.concatenate([np.full(n, atol), np.full(n, atol * 2 * np.pi * highest)])
    for lo, hi in itertools.pairwise(edges):
        if hi <= lo:
            continue
        inside = (t > lo) & (t <= hi)
        t_eval = t[inside]
        if not (t_eval.size and t_eval[-1] == hi):
            t_eval = np.append(t_eval, hi)
        try:
            sol = solve_ivp(rhs, (lo, hi), y, method="DOP853", rtol=rtol, atol=tolerances,
                            t_eval=t_eval, max_step=0.1 / highest)
        except _OutOfBudget:
            raise InputError(f"nonlinear simulation stopped at t = {spent[1]:.3g} s of {t[-1]:.3g} s after {budget} "
                             "evaluations of the equations (max_evaluations): the integrator's step collapsed, as "
                             "when the links bind at finite rotation or the model is stiff; use the linear "
                             "response, a shorter duration, or a larger budget", parameter="max_evaluations") from None
        if not sol.success:
            raise InputError(f"nonlinear simulation failed at t = {sol.t[-1]:g} s: {sol.message}")
        states[:, inside] = sol.y[:, :int(inside.sum())]
        y = sol.y[:, -1]
    return states


def _port_readings(system: NonlinearPRB, forces, states: np.ndarray, t: np.ndarray, channels: list[str]):
    """Displacement, velocity and acceleration rows (3, len(t)) of every channel, and the largest joint
    violation, m."""
    n = system.n
    out = {c: np.zeros((3, len(t))) for c in channels}
    violation = 0.0
    for k, time in enumerate(t):
        dq, dv = states[:n, k], states[n:, k]
        ddq = system.accelerations(time, dq, dv, forces)
        value, _, _ = system.constraints(dq, dv)
        if value.size:
            violation = max(violation, float(np.abs(value).max()))
        for c in channels:
            out[c][:, k] = system.port_readings(dq, dv, ddq, c)
    return out, violation
