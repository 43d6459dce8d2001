"""Assembly of the linear PRB model ``M z'' + C z' + K z = B f`` of a mechanism.

:func:`build` turns a :class:`flexdyn.mechanism.Mechanism` into a :class:`LinearModel`:

- ``hinge_model="prb"``: revolute joints with torsional springs and dampers; the body coordinates are reduced
  to the independent motions ``q = N z`` (null space of the joint constraints), with ``z`` chosen as hinge
  rotations (in file order) or the names in ``coordinates``.
- ``hinge_model="compliance"``: every hinge a 3-DOF elastic element (inverse of its full compliance matrix); no
  constraints, the coordinates are the body coordinates ``x[body], y[body], phi[body]``.
- ``hinge_model="fe-plane-stress"``, ``"fe-plane-strain"`` or ``"fe-3d"`` (:data:`FE_HINGE_MODELS`): the
  compliance model with each hinge's matrix from flexdyn's FE model of the hinge alone, which the hinges carry
  (``Hinge.compliance``, attached by :func:`flexdyn.compare.with_fe_hinges`: this package does not run the FE).
  The model's ``hinge_model`` is "compliance" (its elements), ``fe_hinges`` names the FE model.
- a lumped description (``Mechanism.lumped``): one coordinate, ``K_eq = sum c_i K_i``, ``J`` as given.

The model is linearised about the drawn configuration (small rotations). Hinge masses are neglected: the neck
material belongs to no body (it is small next to the links; see ``docs/prb.md``).

Examples
--------
>>> from flexdyn.prb.generators import lever
>>> model = build(lever(ratio=3.0))
>>> model.coordinates, model.dof
(('theta[H1]',), 1)
>>> float(model.ports["output"] @ [1.0] / (model.ports["input"] @ [1.0]))   # 1:3 lever
3.0
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from ..errors import InputError, lookup
from . import plots
from .bodies import point_map, point_mass_matrix, rigid_mass_matrix
from .elements import (
    FE_HINGE_MODELS,
    compliance_element,
    given_compliance,
    hinge_compliance,
    hinge_stiffness,
    revolute_rows,
    rotation_row,
)
from .kinematics import independent_coordinates, null_space

__all__ = ["HINGE_MODELS", "LinearModel", "LockedJoints", "MassPart", "SpringPart", "build"]

HINGE_MODELS = ("prb", "compliance")


class LockedJoints(InputError):
    """The joints leave no motion (0 degrees of freedom): a rotor on three radial pins, a leaf XY stage as pins.

    Raised by :func:`build`; a model of the hinges' compliance (hinge model "compliance") has the motion.

    Parameters
    ----------
    message : str
        What locks, and what to do.
    parameter : str, optional
        The Python parameter the value came in by (see :class:`~flexdyn.errors.InputError`).
    """


@dataclass(frozen=True, eq=False)
class MassPart:
    """One inertia contribution: ``matrix`` on the full body coordinates ``index`` (for the J_eq breakdown).

    Attributes
    ----------
    label : str
        What it is ("body lever", "sensor acc", "point mass m1", "actuator piezo").
    index : ndarray of int, shape (3,)
        The body's ``x, y, phi`` in the full body coordinates ``q``.
    matrix : ndarray, shape (3, 3)
        Its mass matrix on those coordinates (kg, kg m, kg m^2 entries).
    """

    label: str
    index: np.ndarray
    matrix: np.ndarray


@dataclass(frozen=True, eq=False)
class SpringPart:
    """One spring: energy ``stiffness (row . q)^2 / 2`` with ``row`` on the full body coordinates.

    Attributes
    ----------
    label : str
        What it is ("hinge H1", "actuator piezo").
    row : ndarray
        The spring's deflection per unit of each full body coordinate ``q`` (rad or m per m or rad).
    stiffness : float
        N m/rad for a hinge, N/m for an actuator.
    """

    label: str
    row: np.ndarray
    stiffness: float


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A linear model ``M z'' + C z' + K z = sum_p ports[p] F_p`` in independent coordinates ``z``.

    Attributes
    ----------
    M, C, K : (n, n) ndarray
        Mass, damping and stiffness matrices in the coordinates ``z``.
    coordinates, coordinate_units : tuple of str
        Name and unit ("rad", "m") of each coordinate.
    ports : dict of str to (n,) ndarray
        Row mapping ``z`` to the displacement along each port's direction; a force at the port enters the
        equations as ``row * F``. A lumped model has its coordinate as its only port (unit "rad").
    port_units : dict of str to str
    hinge_rotations : dict of str to (n,) ndarray
        Row mapping ``z`` to each hinge's relative rotation ``phi_B - phi_A``.
    hinge_stiffness : dict of str to float
        Rotational stiffness of each hinge used, N m/rad.
    hinge_model : str
        "prb", "compliance" or "lumped": the kind of hinge element ("compliance" for the FE hinge models too).
    fe_hinges : str or None
        The FE hinge model whose matrices the compliance elements hold ("fe-3d", ...); None otherwise.
    mechanism : Mechanism
    basis : (m, n) ndarray
        Full body coordinates ``q = basis @ z`` (identity for the compliance model).
    full_coordinates : tuple of str
        Names of the body coordinates ``x[body]``, ``y[body]``, ``phi[body]``.
    body_offsets : dict of str to int
        Index of ``x[body]`` in ``q`` for every moving body.
    mass_parts, spring_parts : tuples of MassPart, SpringPart
        The pieces of M and K on ``q`` (for the J_eq and K_eq breakdown).
    hinge_elements : dict
        Compliance model only: ``name -> (D, K_e, length)`` with ``D`` on ``z`` (element deformation).
    joint_rows : dict of str to (2, m) ndarray
        PRB model only: each hinge's revolute constraint on the full body coordinates ``q``, the gap opened at its
        neck centre (point on A minus point on B), m; the joint's force on A is ``lambda`` and on B ``-lambda``
        where ``K_full q - f = J^T lambda``.
    full_port_rows : dict of str to (m,) ndarray
        Each port's row on the full body coordinates ``q`` (``ports[p] = full_port_rows[p] @ basis``).
    damping : str
        How C was made.
    assumptions : tuple of str
    details : dict
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    coordinates: tuple[str, ...]
    coordinate_units: tuple[str, ...]
    ports: dict[str, np.ndarray]
    port_units: dict[str, str]
    hinge_rotations: dict[str, np.ndarray]
    hinge_stiffness: dict[str, float]
    hinge_model: str
    mechanism: Any
    basis: np.ndarray
    full_coordinates: tuple[str, ...] = ()
    body_offsets: dict[str, int] = field(default_factory=dict)
    mass_parts: tuple[MassPart, ...] = ()
    spring_parts: tuple[SpringPart, ...] = ()
    hinge_elements: dict[str, tuple[np.ndarray, np.ndarray, float]] = field(default_factory=dict)
    damping: str = ""
    assumptions: tuple[str, ...] = ()
    details: dict[str, Any] = field(default_factory=dict)
    fe_hinges: str | None = None
    joint_rows: dict[str, np.ndarray] = field(default_factory=dict)
    full_port_rows: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def dof(self) -> int:
        """Number of independent coordinates."""
        return self.M.shape[0]

    def plot_shape(self, z, **kwargs):
        """Draw the motion ``z`` of the coordinates on the mechanism (:func:`flexdyn.prb.plots.plot_shape`).

        Parameters
        ----------
        z : array_like
            One value per coordinate (a mode shape, a static deflection).
        **kwargs
            ``ax``, ``scale``, ``title``, ``unit``, ``legend``, as :func:`flexdyn.prb.plots.plot_shape` takes.

        Returns
        -------
        matplotlib.axes.Axes
        """
        return plots.plot_shape(self, z, **kwargs)

    def port(self, name: str, *, parameter: str = "name") -> np.ndarray:
        """The row of port ``name``: the displacement along the port's direction, per unit of each coordinate.

        Parameters
        ----------
        name : str
            The port.
        parameter : str
            The caller's parameter ``name`` came in by, carried by the error (``"input_port"``).

        Returns
        -------
        ndarray, shape (n,)
            The row of ``ports``.

        Raises
        ------
        InputError
            When the model has no such port: the message names the ports there are and the closest.
        """
        try:
            return lookup(self.ports, name, "port", parameter=parameter)
        except InputError as error:
            message = str(error).replace("no port ", "no port named ", 1)
            raise InputError(f"mechanism '{self.mechanism.name}': {message}", parameter=parameter) from None

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """``A`` (2n x 2n) and ``B`` (2n x n) of ``x' = A x + B g`` with ``x = [z, z']``, ``g`` generalised force."""
        n = self.dof
        Minv = np.linalg.inv(self.M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ self.C]])
        B = np.vstack([np.zeros((n, n)), Minv])
        return A, B


@dataclass(frozen=True, eq=False)
class _Layout:
    """The full body coordinates ``q``: ``x[body], y[body], phi[body]`` of each moving body from ``offsets``,
    and each body's reference point (its centroid, m) in ``refs``."""

    offsets: dict[str, int]
    refs: dict[str, np.ndarray]
    names: tuple[str, ...]

    @property
    def size(self) -> int:
        """Number of full body coordinates."""
        return 3 * len(self.offsets)

    def body_row(self, body_name: str, row3: np.ndarray) -> np.ndarray:
        """A row on one body's (x, y, phi) spread onto ``q`` (zero for a fixed body)."""
        full = np.zeros(self.size)
        if body_name in self.offsets:
            full[self.offsets[body_name]:self.offsets[body_name] + 3] = row3
        return full

    def pair_rows(self, a: str, b: str, rows6: np.ndarray) -> np.ndarray:
        """Rows on (x, y, phi) of body ``a`` then body ``b`` spread onto ``q``."""
        rows6 = np.atleast_2d(rows6)
        full = np.zeros((rows6.shape[0], self.size))
        for name, cols in ((a, rows6[:, :3]), (b, rows6[:, 3:])):
            if name in self.offsets:
                full[:, self.offsets[name]:self.offsets[name] + 3] += cols
        return full


@dataclass(frozen=True, eq=False)
class _HingeParts:
    """What the hinges put on ``q``, in hinge file order: springs (prb), dampers, rotation rows, stiffness used,
    joint constraints (prb), 3-DOF elements (compliance), compliance models used, and notes for the
    assumptions."""

    springs: tuple[SpringPart, ...]
    dampers: tuple[tuple[np.ndarray, float], ...]
    rotation_rows: dict[str, np.ndarray]
    stiffness: dict[str, float]
    constraints: dict[str, np.ndarray]
    elements: dict[str, tuple[np.ndarray, np.ndarray, float]]
    compliance_models: frozenset[str]
    notes: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class _Coordinates:
    """The independent coordinates ``z``: ``q = basis @ z``, their names and units, and the assumption that
    names the hinge model."""

    basis: np.ndarray
    names: tuple[str, ...]
    units: tuple[str, ...]
    assumption: str


def build(mechanism, hinge_model: str | None = None, coordinates: list[str] | None = None) -> LinearModel:
    """Assemble the linear model of ``mechanism``.

    The steps: the full body coordinates and the bodies' masses, the hinge elements (springs and joint
    constraints, or 3-DOF elements) and the actuators, the independent coordinates (null space of the
    constraints), the matrices on them with the damping, and the assumptions made.

    Parameters
    ----------
    mechanism : flexdyn.mechanism.Mechanism
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Defaults to ``mechanism.hinge_model``. Ignored for a lumped description. The FE models need every hinge
        to carry its FE compliance (:func:`flexdyn.compare.with_fe_hinges`).
    coordinates : list of str, optional
        PRB only: hinge or port names to use as independent coordinates (default: hinge rotations in file
        order, the first that are independent).

    Returns
    -------
    LinearModel
    """
    hinge_model = hinge_model or mechanism.hinge_model
    lookup(dict.fromkeys(HINGE_MODELS + FE_HINGE_MODELS), hinge_model, "hinge model", parameter="hinge_model")
    if mechanism.lumped is not None:
        return _build_lumped(mechanism)
    if not mechanism.moving_bodies:
        raise InputError(f"mechanism '{mechanism.name}': no moving body")

    layout = _layout(mechanism)
    port_rows = _port_rows(mechanism, layout)
    mass_parts = _mass_parts(mechanism, layout.offsets, layout.refs)
    hinges = _hinge_parts(mechanism, layout, hinge_model)
    springs, dampers = _actuator_parts(mechanism, port_rows, hinges)
    M_full, K_full, C_full = _full_matrices(layout.size, mass_parts, springs, hinges.elements, dampers)
    coords = (_prb_coordinates(mechanism, layout, hinges, port_rows, coordinates) if hinge_model == "prb"
              else _compliance_coordinates(layout, hinges, hinge_model))
    basis = coords.basis

    M = _symmetric(basis.T @ M_full @ basis)
    K = _symmetric(basis.T @ K_full @ basis)
    C_dampers = _symmetric(basis.T @ C_full @ basis)
    _check_mass(M, mechanism)
    C, damping_text = _damping(mechanism.damping, M, K, C_dampers, bool(dampers))
    assumptions = (coords.assumption, *_model_assumptions(mechanism), *hinges.notes, damping_text)

    return LinearModel(
        M=M, C=C, K=K, coordinates=coords.names, coordinate_units=coords.units,
        ports={p: r @ basis for p, r in port_rows.items()},
        port_units=dict.fromkeys(port_rows, "m"),
        hinge_rotations={h: r @ basis for h, r in hinges.rotation_rows.items()},
        hinge_stiffness=hinges.stiffness, hinge_model="prb" if hinge_model == "prb" else "compliance",
        fe_hinges=hinge_model if hinge_model in FE_HINGE_MODELS else None, mechanism=mechanism, basis=basis,
        full_coordinates=layout.names, body_offsets=layout.offsets, mass_parts=tuple(mass_parts),
        spring_parts=springs,
        hinge_elements={h: (D @ basis, K_e, length) for h, (D, K_e, length) in hinges.elements.items()},
        damping=damping_text, assumptions=assumptions, joint_rows=dict(hinges.constraints),
        full_port_rows=port_rows,
        details={"constraint_count": len(hinges.constraints) * 2, "full_dof": layout.size,
                 "C_dampers": C_dampers},
    )


def _layout(mechanism) -> _Layout:
    """Moving bodies in file order, three coordinates each; every body's centroid as its reference point."""
    offsets = {b.name: 3 * i for i, b in enumerate(mechanism.moving_bodies)}
    refs = {b.name: np.asarray(b.centroid, dtype=float) for b in mechanism.bodies}
    names = tuple(f"{axis}[{name}]" for name in offsets for axis in ("x", "y", "phi"))
    return _Layout(offsets=offsets, refs=refs, names=names)


def _port_rows(mechanism, layout: _Layout) -> dict[str, np.ndarray]:
    """Each port's row on ``q``: the displacement of its point along its direction."""
    rows = {}
    for port in mechanism.ports:
        direction = np.asarray(port.direction, dtype=float)
        rows[port.name] = layout.body_row(port.body, direction @ point_map(port.at, layout.refs[port.body]))
    return rows


def _hinge_parts(mechanism, layout: _Layout, hinge_model: str) -> _HingeParts:
    """Each hinge as a torsional spring and revolute joint (prb) or a 3-DOF elastic element (compliance)."""
    springs: list[SpringPart] = []
    dampers: list[tuple[np.ndarray, float]] = []
    rotation_rows: dict[str, np.ndarray] = {}
    stiffness: dict[str, float] = {}
    constraints: dict[str, np.ndarray] = {}
    elements: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
    models: set[str] = set()
    notes: list[str] = []
    refs = layout.refs
    for hinge in mechanism.hinges:
        a, b = hinge.between
        if a not in layout.offsets and b not in layout.offsets:
            notes.append(f"hinge '{hinge.name}' joins two fixed bodies and is ignored")
            continue
        row = layout.pair_rows(a, b, rotation_row())[0]
        rotation_rows[hinge.name] = row
        if hinge.damping:
            dampers.append((row, float(hinge.damping)))
        if hinge_model == "prb":
            k = hinge_stiffness(hinge, mechanism)
            stiffness[hinge.name] = k
            springs.append(SpringPart(f"hinge {hinge.name}", row, k))
            constraints[hinge.name] = layout.pair_rows(a, b, revolute_rows(hinge.at, refs[a], refs[b]))
        else:
            if hinge_model in FE_HINGE_MODELS:
                matrix, length, used = given_compliance(hinge, hinge_model)
                notes.extend(f"{used} hinges: {a}" for a in getattr(hinge.compliance, "assumptions", ()))
            else:
                matrix, length, used = hinge_compliance(hinge, mechanism)
            if hinge.stiffness is not None:
                notes.append(f"hinge '{hinge.name}': its given stiffness is used by the prb model only; "
                             "the compliance model takes the full matrix of its profile")
            models.add(used)
            stiffness[hinge.name] = 1.0 / matrix[2, 2]
            D, K_e = compliance_element(matrix, length, hinge.axis, hinge.at, refs[a], refs[b])
            elements[hinge.name] = (layout.pair_rows(a, b, D), K_e, length)
    return _HingeParts(springs=tuple(springs), dampers=tuple(dampers), rotation_rows=rotation_rows,
                       stiffness=stiffness, constraints=constraints, elements=elements,
                       compliance_models=frozenset(models), notes=tuple(dict.fromkeys(notes)))


def _actuator_parts(mechanism, port_rows: dict[str, np.ndarray], hinges: _HingeParts):
    """All springs and dampers: the hinges' first, then each actuator's axial spring and damper to ground."""
    springs, dampers = list(hinges.springs), list(hinges.dampers)
    for actuator in mechanism.actuators:
        row = port_rows[actuator.port]
        springs.append(SpringPart(f"actuator {actuator.name}", row, float(actuator.stiffness)))
        if actuator.damping:
            dampers.append((row, float(actuator.damping)))
    return tuple(springs), tuple(dampers)


def _full_matrices(n_full: int, mass_parts, springs, elements, dampers):
    """M, K and C on the full body coordinates, summed in the order given."""
    M_full = np.zeros((n_full, n_full))
    for part in mass_parts:
        M_full[np.ix_(part.index, part.index)] += part.matrix
    K_full = np.zeros((n_full, n_full))
    for spring in springs:
        K_full += spring.stiffness * np.outer(spring.row, spring.row)
    for D, K_e, _ in elements.values():
        K_full += D.T @ K_e @ D
    C_full = np.zeros((n_full, n_full))
    for row, c in dampers:
        C_full += c * np.outer(row, row)
    return M_full, K_full, C_full


def _prb_coordinates(mechanism, layout: _Layout, hinges: _HingeParts, port_rows: dict[str, np.ndarray],
                     coordinates: list[str] | None) -> _Coordinates:
    """The null space of the joint constraints, expressed in hinge rotations and port motions that span it
    (``coordinates`` when given), else in anonymous ``z1, z2, ...``."""
    jacobian = np.vstack(list(hinges.constraints.values())) if hinges.constraints else np.zeros((0, layout.size))
    N = null_space(jacobian)
    if N.shape[1] == 0:
        raise LockedJoints(f"mechanism '{mechanism.name}': the joints lock every body as pins (0 degrees of "
                         "freedom): a pin model has no motion; model the hinges' compliance instead "
                         "(--hinge-model compliance, or hinge_model = \"compliance\" in the file)")
    names = [h.name for h in mechanism.hinges if h.name in hinges.rotation_rows]
    candidates = [(f"theta[{n}]", "rad", hinges.rotation_rows[n]) for n in names]
    candidates += [(f"u[{p}]", "m", r) for p, r in port_rows.items()]
    if coordinates:
        by_key = {c[0][c[0].index("[") + 1:-1]: c for c in candidates}
        candidates = [lookup(by_key, c, "coordinate", parameter="coordinates") for c in coordinates]
    basis, chosen = independent_coordinates(N, np.array([c[2] for c in candidates]))
    if len(chosen) == N.shape[1]:
        coord_names = tuple(candidates[i][0] for i in chosen)
        coord_units = tuple(candidates[i][1] for i in chosen)
    elif coordinates:
        raise InputError(f"coordinates={coordinates}: they do not describe the {N.shape[1]} independent motions "
                         f"of '{mechanism.name}'", parameter="coordinates")
    else:
        coord_names = tuple(f"z{i + 1}" for i in range(N.shape[1]))
        coord_units = ("-",) * N.shape[1]
    return _Coordinates(basis=basis, names=coord_names, units=coord_units,
                        assumption="hinge model prb: revolute joint and torsional spring at each neck centre")


def _compliance_coordinates(layout: _Layout, hinges: _HingeParts, hinge_model: str) -> _Coordinates:
    """The full body coordinates themselves (no constraints)."""
    source = (f"flexdyn's {hinge_model} FE model of each hinge alone, between rigid end sections at -l/2 "
              "(clamped) and +l/2 (the element's end points)" if hinge_model in FE_HINGE_MODELS
              else ", ".join(sorted(hinges.compliance_models)))
    return _Coordinates(
        basis=np.eye(layout.size), names=layout.names,
        units=tuple("rad" if n.startswith("phi") else "m" for n in layout.names),
        assumption=f"hinge model {hinge_model}: each hinge a 3-DOF elastic element from its full "
                   f"compliance matrix ({source}), no constraints")


def _model_assumptions(mechanism) -> list[str]:
    """What every drawn model assumes, and the actuators' model when there are actuators."""
    assumptions = [
        "linearised about the drawn configuration (small rotations)",
        "rigid links; hinge masses neglected (the neck material belongs to no body)",
        "sensors are point masses at their ports",
    ]
    if mechanism.actuators:
        assumptions.append("actuators: axial spring and damper to ground; moving mass along the actuator axis")
    return assumptions


def _mass_parts(mechanism, offsets, refs) -> list[MassPart]:
    parts = []
    ports = {p.name: p for p in mechanism.ports}

    def index(body: str) -> np.ndarray:
        return np.arange(offsets[body], offsets[body] + 3)

    for body in mechanism.moving_bodies:
        parts.append(MassPart(f"body {body.name}", index(body.name),
                              rigid_mass_matrix(float(body.mass), float(body.inertia))))
    for sensor in mechanism.sensors:
        port = ports[sensor.port]
        if port.body in offsets:
            parts.append(MassPart(f"sensor {sensor.name}", index(port.body),
                                  point_mass_matrix(sensor.mass, port.at, refs[port.body])))
    for point in mechanism.point_masses:
        if point.body in offsets:
            parts.append(MassPart(f"point mass {point.name}", index(point.body),
                                  point_mass_matrix(point.mass, point.at, refs[point.body], point.inertia)))
    for actuator in mechanism.actuators:
        port = ports[actuator.port]
        if actuator.moving_mass and port.body in offsets:
            parts.append(MassPart(f"actuator {actuator.name}", index(port.body),
                                  point_mass_matrix(actuator.moving_mass, port.at, refs[port.body],
                                                    direction=port.direction)))
    return parts


def _check_mass(M, mechanism) -> None:
    scale = max(np.abs(np.diag(M)).max(), np.finfo(float).tiny)
    if np.linalg.eigvalsh(M).min() > 1e-12 * scale:
        return
    massless = [b.name for b in mechanism.moving_bodies if b.mass <= 0 or b.inertia <= 0]
    hint = f" (bodies without mass or inertia: {', '.join(massless)})" if massless else ""
    raise InputError(f"mechanism '{mechanism.name}': a motion of the mechanism carries no mass{hint}; give every "
                     "moving body a mass and an inertia")


def _symmetric(A: np.ndarray) -> np.ndarray:
    return 0.5 * (A + A.T)


def _damping(damping, M, K, C_dampers, has_dampers: bool) -> tuple[np.ndarray, str]:
    """C from hinge/actuator dampers plus the description's modal or Rayleigh damping."""
    parts = ["hinge and actuator dampers"] if has_dampers else []
    C = C_dampers.copy()
    if damping.rayleigh is not None:
        alpha, beta = damping.rayleigh
        C += alpha * M + beta * K
        parts.append(f"Rayleigh damping C = {alpha:g} M + {beta:g} K")
    elif damping.modal is not None:
        w2, Phi = scipy.linalg.eigh(K, M)
        omega = np.sqrt(np.clip(w2, 0.0, None))
        ratios = np.array([damping.modal[min(i, len(damping.modal) - 1)] for i in range(len(omega))])
        MPhi = M @ Phi
        C += MPhi @ np.diag(2.0 * ratios * omega) @ MPhi.T
        parts.append("modal damping ratios " + ", ".join(f"{z:g}" for z in damping.modal)
                     + " (the last for every higher mode)")
    if not parts:
        return C, "undamped (no damping given)"
    return _symmetric(C), "damping: " + " + ".join(parts)


def _build_lumped(mechanism) -> LinearModel:
    lumped = mechanism.lumped
    springs, rotations, stiffness, damping_sum = [], {}, {}, 0.0
    for term in lumped.springs:
        try:
            hinge = lookup(mechanism.hinges, term.hinge, "hinge")
        except InputError as error:
            raise InputError(f"mechanism '{mechanism.name}': lumped spring refers to hinge {term.hinge!r}, "
                             f"which is not described ({error})") from None
        k = hinge_stiffness(hinge, mechanism)
        ratio = np.sqrt(term.coefficient)
        springs.append(SpringPart(f"hinge {hinge.name}", np.array([ratio]), k))
        rotations[hinge.name] = np.array([ratio])
        stiffness[hinge.name] = k
        damping_sum += term.coefficient * hinge.damping
    M = np.array([[float(lumped.inertia)]])
    K = np.array([[sum(s.stiffness * s.row[0] ** 2 for s in springs)]])
    C, damping_text = _damping(mechanism.damping, M, K, np.array([[damping_sum]]), damping_sum > 0)
    name = lumped.coordinate
    return LinearModel(
        M=M, C=C, K=K, coordinates=(name,), coordinate_units=("rad",), ports={name: np.array([1.0])},
        port_units={name: "rad"}, hinge_rotations=rotations, hinge_stiffness=stiffness, hinge_model="lumped",
        mechanism=mechanism, basis=np.eye(1), full_coordinates=(name,),
        mass_parts=(MassPart("inertia (given)", np.array([0]), M.copy()),), spring_parts=tuple(springs),
        damping=damping_text,
        assumptions=("lumped model: K_eq = sum c_i K_i about the coordinate, J_eq as given, 1 DOF",
                     "hinge transmission ratios are sqrt(c_i) (sign not given by the description)",
                     damping_text),
    )
