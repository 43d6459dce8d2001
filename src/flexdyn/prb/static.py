"""Static stiffness, amplification, hinge rotations and stresses, and stroke of a linear model.

With ``G = A K^-1 A^T`` the port compliance matrix (``A`` the port rows), the stiffness at port p with every
other port free is ``1 / G_pp`` and the displacement amplification from input i to output o is ``G_oi / G_ii``.
Hinge stresses: each hinge's internal forces at its neck centre (bending moment M_c, shear V, axial N) through
the hinge library's stress function, which takes the largest stress along the hinge, M(x) = M_c + V x (the root
of a leaf, the ends of a hinge bent in an S). The compliance model has them from its elements' end forces; the
pin model has M_c = K theta from its spring and V, N from the joint's force, which the equilibrium of the rigid
bodies gives: ``K_full q - f = J^T lambda`` on the full body coordinates (``J`` the joints' rows).
The stroke at a port is the displacement there when the first hinge reaches its allowable stress
``yield / safety_factor``.

Examples
--------
>>> from flexdyn.prb import build
>>> from flexdyn.prb.generators import lever
>>> st = static(build(lever(stiffness=10.0)), input_port="input")
>>> round(st.port_stiffness["input"], 6), round(st.amplification[("input", "output")], 12)
(25000.0, 3.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..materials import check_safety_factor
from ..results import StaticResult
from .strength import hinge_stress

__all__ = ["static"]


def static(model, input_port: str | None = None, force: float = 1.0, safety_factor: float = 2.0,
           loads: dict[str, float] | None = None) -> StaticResult:
    """Port stiffness, amplification and stroke of a PRB model; hinge rotations and stresses under a load case.

    With ``G = A K^-1 A^T`` the port compliance matrix (``A`` the port rows), the stiffness at port p with every
    other port free is ``1 / G_pp`` and the amplification from the input i to port o is ``G_oi / G_ii``. The
    stroke at p is its displacement, loaded alone, when the first hinge reaches ``yield / safety_factor``.

    Parameters
    ----------
    model : LinearModel
        The PRB model (:func:`flexdyn.prb.build`).
    input_port : str, optional
        Port of the load case (default: an actuator's port, else the port named "input", else the first port).
    force : float
        Load at the input port along its direction, N (N m on a rotational channel).
    safety_factor : float
        Allowable stress = yield strength / ``safety_factor`` (for ``stroke``); a finite number >= 1.
    loads : dict of str to float, optional
        A load case on several ports at once (e.g. the two pushes of a bridge amplifier), N; it replaces
        ``force`` at ``input_port`` for the hinge rotations and stresses, and ``details["displacements"]`` gives
        every port's displacement under it. Stiffness, amplification and stroke stay single-port quantities.

    Returns
    -------
    StaticResult
        ``port_stiffness`` (N/m), ``amplification[(input, port)]``, ``hinge_rotations`` (rad) and
        ``hinge_stresses`` (Pa) under the load case, ``stroke`` (m) at every port, ``load``, and in ``details``
        every port's displacement (m), the port compliance matrix (m/N), the hinges' allowable rotations under a
        pure moment (rad) and ``hinge_forces``: each hinge's ``moment`` (N m), ``shear`` and ``axial`` force (N,
        tension positive) at its neck centre, in its frame (x along its axis from body A to body B), the loads
        body B puts on it, so that the moment along it is ``moment + shear x``.

    Raises
    ------
    InputError
        For a port that does not exist, a safety factor below 1, a model without ports, or a stiffness matrix
        that leaves a motion free.

    See Also
    --------
    flexdyn.fem.static : The same for the FE model.

    Examples
    --------
    >>> import flexdyn as fd
    >>> st = fd.prb.static(fd.prb.build(fd.load_example("lever-1-3")), input_port="input", force=1.0)
    >>> round(st.port_stiffness["input"] / 1e3, 2), round(st.amplification[("input", "output")], 6)   # kN/m
    (300.02, 3.0)
    >>> round(st.stroke["output"] * 1e6, 1)      # um at the output before a hinge reaches yield / 2
    231.5
    """
    check_safety_factor(safety_factor)
    input_port = _input_port(model, input_port)
    compliance = _Compliance.of(model)
    q = _deflection(model, compliance, input_port, force, loads)
    joints = _Joints.of(model)
    stresses, allowable, internal, notes = _hinge_stresses(model, joints, q, loads or {input_port: force},
                                                           safety_factor)
    assumptions = (*model.assumptions,
                   "stresses: the largest bending and axial stress along each hinge from its moment, shear and "
                   "axial force at the neck centre (stress concentration per the hinge library at the neck; "
                   "prb: K theta and the joint's force from the bodies' equilibrium)", *notes)
    return StaticResult(port_stiffness=compliance.port_stiffness(), amplification=compliance.amplification(input_port),
                        hinge_rotations={h: float(row @ q) for h, row in model.hinge_rotations.items()},
                        hinge_stresses=stresses, stroke=_stroke(model, compliance, joints, allowable),
                        load=_load_case(model, input_port, force, safety_factor, loads), model=model.hinge_model,
                        assumptions=assumptions,
                        details={"displacements": {p: float(model.ports[p] @ q) for p in compliance.ports},
                                 "port_compliance": compliance.table(),
                                 "allowable_rotation": _allowable_rotations(model, allowable),
                                 "hinge_forces": internal},
                        deflection=q, source_model=model)


def _input_port(model, input_port: str | None) -> str:
    """The port of the load case: as given (checked), else the description's rule (:meth:`Mechanism.input_port`:
    an actuator's port, else "input", else the first port)."""
    ports = list(model.ports)
    if not ports:
        raise InputError(f"mechanism '{model.mechanism.name}': no ports, so no port stiffness or amplification",
                         parameter="model")
    if input_port is None:
        input_port = model.mechanism.input_port(ports)
    model.port(input_port, parameter="input_port")
    return input_port


@dataclass(frozen=True, eq=False)
class _Compliance:
    """The port compliance ``G = A K^-1 A^T`` (``A`` the port rows) and the deflections ``K^-1 A^T``.

    Column k of ``flex`` is the deflection under a unit load at port ``ports[k]``.
    """

    ports: list[str]
    flex: np.ndarray
    G: np.ndarray

    @classmethod
    def of(cls, model) -> _Compliance:
        w = np.linalg.eigvalsh(model.K)
        if w.min() <= 1e-12 * max(abs(w).max(), 1e-300):
            raise InputError(f"mechanism '{model.mechanism.name}': the stiffness matrix is singular (a motion "
                             "without any spring); no static solution", parameter="model")
        ports = list(model.ports)
        A = np.array([model.ports[p] for p in ports])
        flex = np.linalg.solve(model.K, A.T)
        return cls(ports, flex, A @ flex)

    def port_stiffness(self) -> dict[str, float]:
        """Stiffness at each port with every other port free, ``1 / G_pp`` (inf where the port cannot move)."""
        with np.errstate(divide="ignore"):
            return {p: float(1.0 / self.G[k, k]) if self.G[k, k] > 0 else float("inf")
                    for k, p in enumerate(self.ports)}

    def amplification(self, input_port: str) -> dict[tuple[str, str], float]:
        """Displacement amplification ``G_oi / G_ii`` from ``input_port`` to every other port."""
        i = self.ports.index(input_port)
        return {(input_port, p): float(self.G[k, i] / self.G[i, i]) for k, p in enumerate(self.ports) if k != i}

    def table(self) -> dict[str, dict[str, float]]:
        """The compliance matrix as ``{port: {port: G}}``."""
        return {p: {r: float(self.G[a, b]) for b, r in enumerate(self.ports)} for a, p in enumerate(self.ports)}


def _deflection(model, compliance: _Compliance, input_port: str, force: float, loads) -> np.ndarray:
    """Coordinates under the load case: ``force`` at ``input_port``, or the several port ``loads``."""
    if not loads:
        return compliance.flex[:, compliance.ports.index(input_port)] * force
    for p in loads:
        model.port(p, parameter="loads")
    return sum(compliance.flex[:, compliance.ports.index(p)] * float(f) for p, f in loads.items())


def _hinge_stresses(model, joints: _Joints, q: np.ndarray, forces: dict[str, float], safety_factor: float):
    """Stress of every hinge under ``q`` (the port ``forces``), Pa, its allowable stress, Pa, its internal
    forces at the neck centre, and a note for each hinge without a stress."""
    stresses, allowable, internal, notes = {}, {}, {}, []
    if joints.redundant:
        notes.append(f"prb: {joints.redundant} of the joints' {2 * len(joints.names)} constraints are redundant (a "
                     "closed loop with a link more than it needs), so the joint forces are statically "
                     "indeterminate; the least-norm split is used (the compliance hinge model shares them by the "
                     "hinges' stiffness)")
    for name in model.hinge_rotations:
        loads = _loads(model, name, q, joints.forces(q, forces))
        internal[name] = dict(zip(("moment", "shear", "axial"), loads, strict=True))
        stress = _stress(model, name, loads)
        if stress is None:
            notes.append(f"hinge '{name}': no profile or no yield strength, so no stress or stroke limit")
            continue
        stresses[name] = stress
        allowable[name] = model.mechanism.material.yield_strength / safety_factor
    return stresses, allowable, internal, notes


def _stroke(model, compliance: _Compliance, joints: _Joints, allowable: dict[str, float]) -> dict[str, float]:
    """Displacement at each port, loaded alone, when the first hinge reaches its allowable stress, m.

    The stress is the full one (bending with the hinge's shear, and the axial stress) under a unit load at the
    port, so the stroke scales it to the allowable."""
    stroke = {}
    if not allowable:
        return stroke
    for k, p in enumerate(compliance.ports):
        unit = compliance.flex[:, k]
        reactions = joints.forces(unit, {p: 1.0})
        worst = max(_stress(model, h, _loads(model, h, unit, reactions)) / allowable[h] for h in allowable)
        if worst > 0:
            stroke[p] = float(compliance.G[k, k] / worst)
    return stroke


def _load_case(model, input_port: str, force: float, safety_factor: float, loads) -> dict:
    """The load case as recorded in ``StaticResult.load``."""
    load = {"port": input_port, "force": float(force)} if not loads else {"ports": {p: float(f) for p, f in
                                                                                  loads.items()}}
    yield_strength = model.mechanism.material.yield_strength
    return load | {"safety_factor": float(safety_factor),
                   "allowable_stress": yield_strength / safety_factor if yield_strength else None}


@dataclass(frozen=True, eq=False)
class _Joints:
    """The PRB's joint forces from the equilibrium of its rigid bodies, ``K_full q_full - f = J^T lambda``.

    ``q_full = basis @ q`` are the body coordinates, ``K_full`` the springs on them, ``f`` the port forces and
    ``J`` the revolute rows of every joint (:attr:`LinearModel.joint_rows`): ``lambda`` is the force of each
    joint on body A, ``-lambda`` on body B. Least squares: the residual is in the range of ``J^T`` because ``q``
    solves the reduced equations; with redundant joints (``J`` rank deficient) the split is the least-norm one.
    Empty for the compliance and lumped models (no joints).
    """

    names: tuple[str, ...]
    solve: np.ndarray  # pinv(J^T): lambda = solve @ (K_full q_full - f)
    K_full: np.ndarray
    model: object
    redundant: int = 0  # constraint rows minus the rank of J

    @classmethod
    def of(cls, model) -> _Joints:
        names = tuple(h for h in model.joint_rows if h in model.hinge_rotations)
        if model.hinge_model != "prb" or not names:
            return cls((), np.zeros((0, 0)), np.zeros((0, 0)), model)
        J = np.vstack([model.joint_rows[h] for h in names])
        K_full = sum(p.stiffness * np.outer(p.row, p.row) for p in model.spring_parts)
        return cls(names, np.linalg.pinv(J.T), K_full, model, J.shape[0] - int(np.linalg.matrix_rank(J)))

    def forces(self, q: np.ndarray, port_forces: dict[str, float]) -> dict[str, np.ndarray]:
        """Force (F_x, F_y) of each joint on its body B (the hinge's ``+l/2`` end), global frame, N."""
        if not self.names:
            return {}
        residual = self.K_full @ (self.model.basis @ q)
        for port, force in port_forces.items():
            residual = residual - self.model.full_port_rows[port] * float(force)
        lam = self.solve @ residual
        return {h: -lam[2 * i:2 * i + 2] for i, h in enumerate(self.names)}


def _loads(model, name: str, q: np.ndarray, reactions: dict[str, np.ndarray]) -> tuple[float, float, float]:
    """Bending moment M_c, shear force V = dM/dx and axial force N of hinge ``name`` at its neck centre.

    x runs along the hinge axis from the neck centre, so the moment along the hinge is M(x) = M_c + V x. The
    compliance elements give them from their end forces; the pin model from its spring (M_c = K theta) and the
    joint's force on body B (``reactions``, :class:`_Joints`) turned into the hinge frame."""
    if model.hinge_elements:  # compliance elements (beam or FE matrices)
        D, K_e, length = model.hinge_elements[name]
        fx, fy, mz = K_e @ (D @ q)
        # The free-end loads (F_x, F_y, M_z) carried back to the neck centre, l/2 towards the clamp.
        return float(mz + fy * length / 2), float(-fy), float(fx)
    moment = float(model.hinge_stiffness[name] * (model.hinge_rotations[name] @ q))
    if name not in reactions:
        return moment, 0.0, 0.0
    # As for the compliance element, the loads body B puts on the hinge (its +l/2 end): the spring's K theta and
    # -F at the centre, F the joint's force on B, carried to the section at x e: M(x) = K theta + x (e x F)_z;
    # the axial force -F . e, tension positive.
    axis = float(model.mechanism.hinge(name).axis)
    e = np.array([np.cos(axis), np.sin(axis)])
    force = reactions[name]
    return moment, float(e[0] * force[1] - e[1] * force[0]), float(-(force @ e))


def _stress(model, name: str, loads: tuple[float, float, float]) -> float | None:
    """Peak stress along hinge ``name`` under its internal ``loads`` (:func:`_loads`), Pa; None without a
    profile or a yield strength."""
    mech = model.mechanism
    hinge = mech.hinge(name)
    if hinge.profile is None or mech.material.yield_strength is None:
        return None
    moment, shear, axial = loads
    return hinge_stress(hinge.profile, moment, axial, mech.thickness, shear=shear)


def _allowable_rotations(model, allowable: dict[str, float]) -> dict[str, float]:
    """Hinge rotation at which the allowable stress is reached under a pure moment (PRB), rad."""
    out = {}
    mech = model.mechanism
    for name, sigma in allowable.items():
        if model.hinge_elements:  # compliance elements (beam or FE matrices)
            continue
        per_rad = hinge_stress(mech.hinge(name).profile, model.hinge_stiffness[name], 0.0, mech.thickness)
        out[name] = float(sigma / per_rad)
    return out
