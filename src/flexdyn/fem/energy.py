"""Where an FE displacement field stores its energy: per hinge zone, per body, in the springs and lumped masses.

For a displacement field ``u`` (a mode shape, a static deflection) the strain energy of every element is
``U_e = b/2 int (lambda (tr eps)^2 + 2 mu eps:eps) dA`` (2D, per unit width times the plate thickness b; in 3D
the volume integral) and its kinetic energy per omega^2 ``T_e = b/2 int rho |u|^2 dA``, with the quadrature of
the assembly, so the element sums plus the actuator springs ``k (d . u)^2 / 2`` and the lumped masses add up
to ``u^T K u / 2`` and ``u^T M u / 2`` exactly. The elements belong to regions (``FEMesh.region``): one zone per
hinge (the neck with its two short end strips, where the mesh cuts it from the bodies) and one per body.

A hinge's strain energy is split further in its own frame (x along the neck): the shear part ``tau_xy^2 /
(2 mu)`` (exact), and, per slice across the neck, the least-squares fit of the axial stress ``sigma_xx = a +
c (y - y_mean)``: its mean part (axial force) and its linear part (bending), each ``sigma^2 / (2 E')`` with
``E' = E`` (plane stress, 3D) or ``E / (1 - nu^2)`` (plane strain); the rest (transverse stress, the
nonlinear part of sigma_xx near the notch) is ``other``. A revolute PRB hinge (``prb``) stores only bending.

Examples
--------
>>> import flexdyn as fd
>>> mech = fd.load_example("single-hinge-lever")
>>> model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2, body_size=5e-3))
>>> shares = mode_energy(model, fd.fem.modal(model, n_modes=1).shapes[:, 0])
>>> round(sum(shares.hinges.values()) + sum(shares.bodies.values()) + sum(shares.springs.values()), 12)
1.0
>>> shares.hinges["H1"] > 0.95, shares.hinge_kinds["H1"]["bending"] > 0.9
(True, True)
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .assembly import FEModel, _skfem_mesh, elastic_constants
from .geometry import hinge_zone, local_coordinates
from .modal import factorize

__all__ = ["BENDING_SHARE", "NEAR_FORCE", "ModeEnergy", "element_energies", "element_fields", "energy_near",
           "hinge_energy_kinds", "modal_energies", "mode_energy", "port_deflections", "port_energies",
           "stress_tensor"]

#: "Next to a point force": within this fraction of the body's smaller extent (the smaller side of its bounding
#: box) of the node a port's force or an actuator spring acts on, where the FE's concentrated force has a local
#: field of its own (its energy grows as the mesh is refined), not the body's bending.
NEAR_FORCE = 0.25

#: A hinge whose strain energy is less than this share bending is "mostly axial/shear": the revolute PRB
#: hinge (pure rotation, rigid along and across the neck) does not describe it.
BENDING_SHARE = 0.5


@dataclass(frozen=True)
class ModeEnergy:
    """Shares of the strain and kinetic energy of one displacement field.

    Attributes
    ----------
    hinges, bodies, springs : dict of str to float
        Share of the strain energy in each hinge zone, each body and each actuator spring (they sum to 1).
    masses : dict of str to float
        Share of the kinetic energy in each lumped mass (sensors, point masses, actuators' moving masses, keyed
        by the lumped mass's name, ``actuator:<name>`` for an actuator).
    kinetic_bodies, kinetic_hinges : dict of str to float
        Share of the kinetic energy in the continuum of each body and hinge zone (with ``masses``: sum 1).
    hinge_kinds : dict of str to dict of str to float
        For each hinge, the split of its strain energy into ``bending``, ``axial``, ``shear`` and ``other``.
    strain_energy, kinetic_energy : float
        ``u^T K u / 2`` (J for u in m) and ``u^T M u / 2`` (kg m^2, the kinetic energy per omega^2).
    """

    hinges: dict[str, float]
    bodies: dict[str, float]
    springs: dict[str, float]
    masses: dict[str, float]
    kinetic_bodies: dict[str, float] = field(default_factory=dict)
    kinetic_hinges: dict[str, float] = field(default_factory=dict)
    hinge_kinds: dict[str, dict[str, float]] = field(default_factory=dict)
    strain_energy: float = 0.0
    kinetic_energy: float = 0.0

    def to_dict(self) -> dict:
        """Plain JSON: every field."""
        return {"hinges": dict(self.hinges), "bodies": dict(self.bodies), "springs": dict(self.springs),
                "masses": dict(self.masses), "kinetic_bodies": dict(self.kinetic_bodies),
                "kinetic_hinges": dict(self.kinetic_hinges),
                "hinge_kinds": {h: dict(v) for h, v in self.hinge_kinds.items()},
                "strain_energy": self.strain_energy, "kinetic_energy": self.kinetic_energy}


def _reference_nodes(smesh, element, dofs, n_local: int, dim: int) -> np.ndarray:
    """Reference coordinates (dim, n_local) of the element's nodes, in the order of the mesh cells' columns: the
    vertices and edge midpoints of the reference simplex, each assigned to the shape function that is 1 there."""
    from skfem import Basis

    vertices = np.vstack([np.zeros(dim), np.eye(dim)])
    pairs = [(i, j) for i in range(dim + 1) for j in range(i + 1, dim + 1)]
    candidates = np.vstack([vertices, [(vertices[i] + vertices[j]) / 2 for i, j in pairs]]).T
    basis = Basis(smesh, element, elements=np.array([0]), dofs=dofs, disable_doflocs=True,
                  quadrature=(candidates, np.zeros(candidates.shape[1])))
    values = np.array([np.asarray(basis.basis[a][0])[0] for a in range(n_local)])  # (a, candidate)
    return candidates[:, np.argmax(values, axis=1)]


# What depends on one object alone and costs more to make than to use, kept while the object lives (by id; an
# entry goes with its object): scikit-fem's mesh, element and DOF numbering of a FEMesh (facets, edges, DOF
# tables), and a hinge's zone (its thickness table). A report evaluates the fields of one mesh a hundred times
# (modes, hinges, neck stresses) and splits every hinge's energy for every mode.
_KEPT: dict[tuple[str, int], tuple] = {}


def _kept(kind: str, owner, make: Callable[[], Any]):
    """``make()``, made once per live ``owner`` (frozen: what it is made of does not change)."""
    key = (kind, id(owner))
    found = _KEPT.get(key)
    if found is None or found[0]() is not owner:
        found = (weakref.ref(owner), make())
        _KEPT[key] = found
        weakref.finalize(owner, _KEPT.pop, key, None)
    return found[1]


def _skfem_setup(fmesh) -> tuple:
    """scikit-fem's mesh, P2 element and DOFs of ``fmesh``, made once per mesh."""
    def make():
        from skfem import ElementTetP2, ElementTriP2
        from skfem.assembly import Dofs

        smesh = _skfem_mesh(fmesh)
        element = ElementTriP2() if fmesh.dim == 2 else ElementTetP2()
        return smesh, element, Dofs(smesh, element)

    return _kept("skfem", fmesh, make)


def element_fields(model: FEModel, u_nodal: np.ndarray, elements: np.ndarray | None = None, at: str = "quadrature",
                   chunk: int = 20000) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                                        np.ndarray]]:
    """Displacement, gradient and points of ``u_nodal`` (n_nodes, dim) over elements, chunk by chunk.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    u_nodal : ndarray, shape (n_nodes, dim)
        Nodal displacements, m (``model.expand`` of a free-DOF vector).
    elements : ndarray of int, optional
        The elements to evaluate (default: all).
    at : {"quadrature", "nodes"}
        The points: the quadrature points, or the element's own nodes (for peak values on the boundary).
    chunk : int
        Elements per chunk (bounds the memory of the arrays yielded).

    Yields
    ------
    elements : ndarray of int, shape (e,)
        The elements of the chunk.
    u : ndarray, shape (e, q, dim)
        Displacements at the points, m.
    grad : ndarray, shape (e, q, dim, dim)
        ``grad[e, q, i, j] = du_i / dx_j``, dimensionless.
    dx : ndarray, shape (e, q)
        Quadrature weights times |det J|, m^2 in 2D (per unit thickness) or m^3 in 3D; zero at ``at="nodes"``.
    x : ndarray, shape (e, q, dim)
        The points, m.
    """
    fmesh = model.mesh
    elements = np.arange(len(fmesh.cells)) if elements is None else np.asarray(elements, dtype=int)
    intorder = model.details.get("intorder", 4 if fmesh.dim == 2 else 2)
    u_nodal = np.asarray(u_nodal, dtype=float)
    for start in range(0, len(elements), chunk):
        part = elements[start:start + chunk]
        if part.size == 0:
            continue
        N, G, dx, x = _part_geometry(fmesh, part, at, intorder)
        ue = u_nodal[fmesh.cells[part]]  # (e, a, i)
        u = np.einsum("aeq,eai->eqi", N, ue)
        grad = np.einsum("jaeq,eai->eqij", G, ue)
        yield part, u, grad, dx, x


#: Largest geometry (floats: shape functions, gradients, weights and points) kept per mesh, so that the fields of
#: a 2D mesh's hinge zones are not set up again for every mode and load case, and a large 3D mesh keeps little.
_KEPT_FLOATS = 4_000_000


def _part_geometry(fmesh, part: np.ndarray, at: str, intorder: int) -> tuple[np.ndarray, ...]:
    """Shape functions N (a, e, q), their gradients G (d, a, e, q), the weights dx (e, q) and the points x (e, q,
    d) of the elements ``part`` (read-only; kept per mesh within :data:`_KEPT_FLOATS`)."""
    from skfem import Basis

    kept = _kept("geometry", fmesh, lambda: {"floats": 0})
    key = (at, intorder, part.tobytes())
    if key in kept:
        return kept[key]
    smesh, element, dofs = _skfem_setup(fmesh)
    n_local, dim = fmesh.cells.shape[1], fmesh.dim
    options = {"intorder": intorder}
    if at == "nodes":
        points = _reference_nodes(smesh, element, dofs, n_local, dim)
        options = {"quadrature": (points, np.zeros(points.shape[1]))}
    basis = Basis(smesh, element, elements=part, dofs=dofs, disable_doflocs=True, **options)
    G = np.stack([basis.basis[a][0].grad for a in range(n_local)], axis=1)  # (d, a, e, q)
    N = np.stack([np.asarray(basis.basis[a][0]) for a in range(n_local)], axis=0)  # (a, e, q)
    x = np.einsum("aeq,eaj->eqj", N, fmesh.nodes[fmesh.cells[part]])
    dx = np.asarray(basis.dx) if at != "nodes" else np.zeros(N.shape[1:])
    found = (N, G, dx, x)
    size = sum(a.size for a in found)
    if kept["floats"] + size <= _KEPT_FLOATS:
        for a in found:
            a.setflags(write=False)
        kept[key] = found
        kept["floats"] += size
    return found


def stress_tensor(model: FEModel, grad: np.ndarray) -> np.ndarray:
    """Cauchy stress from displacement gradients, in the model's idealisation.

    Plane stress has sigma_zz = 0; plane strain sigma_zz = lambda tr(eps).

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    grad : ndarray, shape (..., dim, dim)
        Displacement gradients ``du_i / dx_j`` (:func:`element_fields`).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The stress tensors, Pa.
    """
    lam, mu = elastic_constants(model.material, model.idealization)
    dim = grad.shape[-1]
    eps = 0.5 * (grad + np.swapaxes(grad, -1, -2))
    trace = np.trace(eps, axis1=-2, axis2=-1)
    sigma = np.zeros((*grad.shape[:-2], 3, 3))
    sigma[..., :dim, :dim] = 2 * mu * eps + lam * trace[..., None, None] * np.eye(dim)
    if model.idealization == "plane-strain":
        sigma[..., 2, 2] = lam * trace
    return sigma


def element_energies(model: FEModel, u_nodal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Strain energy and kinetic energy per omega^2 of every element for a displacement field.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    u_nodal : ndarray, shape (n_nodes, dim)
        Nodal displacements, m (``model.expand`` of a free-DOF vector).

    Returns
    -------
    strain : ndarray, shape (n_elements,)
        Strain energy, J.
    kinetic : ndarray, shape (n_elements,)
        Kinetic energy per omega^2 (``rho u.u / 2`` integrated), kg m^2.
    """
    lam, mu = elastic_constants(model.material, model.idealization)
    scale = model.thickness if model.dim == 2 else 1.0
    n_cells = len(model.mesh.cells)
    strain, kinetic = np.zeros(n_cells), np.zeros(n_cells)
    for part, u, grad, dx, _ in element_fields(model, u_nodal):
        eps = 0.5 * (grad + np.swapaxes(grad, -1, -2))
        density = 0.5 * lam * np.trace(eps, axis1=-2, axis2=-1) ** 2 + mu * np.sum(eps * eps, axis=(-2, -1))
        strain[part] = scale * np.sum(density * dx, axis=1)
        kinetic[part] = scale * 0.5 * model.material.rho * np.sum(np.sum(u * u, axis=-1) * dx, axis=1)
    return strain, kinetic


def _lumped_energies(model: FEModel, u_nodal: np.ndarray) -> tuple[dict[str, float], dict[str, float]]:
    """Strain energy of every actuator spring and kinetic energy (per omega^2) of every lumped mass."""
    springs = {}
    for name, (node, d, k) in model.springs.items():
        springs[name] = 0.5 * k * float(d[: model.dim] @ u_nodal[node]) ** 2
    masses = {}
    for name, (node, m) in model.lumped_masses.items():
        d = model.mass_directions.get(name)
        moved = float(u_nodal[node] @ u_nodal[node]) if d is None else float(d[: model.dim] @ u_nodal[node]) ** 2
        masses[name] = 0.5 * m * moved
    flat = np.asarray(u_nodal).reshape(-1)
    for name, (dofs, t, inertia) in getattr(model, "rotary_inertias", {}).items():  # a point mass's own J
        masses[name] = masses.get(name, 0.0) + 0.5 * inertia * float(t @ flat[dofs]) ** 2
    return springs, masses


def _shares(values: dict[str, float], total: float) -> dict[str, float]:
    return {k: (v / total if total > 0 else 0.0) for k, v in values.items()}


def mode_energy(model: FEModel, u_free: np.ndarray) -> ModeEnergy:
    """Energy shares of a free-DOF displacement ``u_free`` (a mode shape, a static deflection).

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    u_free : ndarray, shape (ndof,)
        Free-DOF displacements, m.

    Returns
    -------
    ModeEnergy
        The shares of the strain and kinetic energy in every hinge zone, moving body, actuator spring and lumped
        mass, and the split of each hinge zone's strain energy by kind.
    """
    u = model.expand(np.asarray(u_free, dtype=float))
    strain, kinetic = element_energies(model, u)
    springs, masses = _lumped_energies(model, u)
    mesh = model.mesh
    by_region_u = np.bincount(mesh.region, weights=strain, minlength=len(mesh.region_names))
    by_region_t = np.bincount(mesh.region, weights=kinetic, minlength=len(mesh.region_names))
    fixed = {b.name for b in mesh.mechanism.bodies if b.fixed} if mesh.mechanism is not None else set()
    hinges_u, bodies_u, hinges_t, bodies_t = {}, {}, {}, {}
    for r, name in enumerate(mesh.region_names):
        kind, label = name.split(":", 1)
        if kind == "hinge":
            hinges_u[label], hinges_t[label] = float(by_region_u[r]), float(by_region_t[r])
        elif label not in fixed:  # a clamped body neither deforms nor moves
            bodies_u[label], bodies_t[label] = float(by_region_u[r]), float(by_region_t[r])
    total_u = sum(hinges_u.values()) + sum(bodies_u.values()) + sum(springs.values())
    total_t = sum(hinges_t.values()) + sum(bodies_t.values()) + sum(masses.values())
    kinds = hinge_energy_kinds(model, u, strain)
    return ModeEnergy(_shares(hinges_u, total_u), _shares(bodies_u, total_u), _shares(springs, total_u),
                      _shares(masses, total_t), _shares(bodies_t, total_t), _shares(hinges_t, total_t), kinds,
                      float(total_u), float(total_t))


def modal_energies(model: FEModel, modes, count: int | None = None) -> list[ModeEnergy]:
    """:func:`mode_energy` of each of the first ``count`` modes of a ``fem.modal`` result.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    modes : ModalResult
        From :func:`flexdyn.fem.modal`.
    count : int, optional
        How many modes (default: all).

    Returns
    -------
    list of ModeEnergy
        One per mode, in order.
    """
    shapes = np.asarray(modes.shapes)
    count = shapes.shape[1] if count is None else min(count, shapes.shape[1])
    return [mode_energy(model, shapes[:, k]) for k in range(count)]


def port_energies(model: FEModel, ports: list[str] | None = None, force: float = 1.0, solver: str = "auto"
                  ) -> dict[str, ModeEnergy]:
    """:func:`mode_energy` of the static deflection under a force at each port, every other port free.

    The load cases of :func:`flexdyn.fem.static`'s port stiffness: ``force`` along the port's direction at its
    node, the actuators' springs in place, one factorisation of the stiffness for all of them. The deflection's
    strain energy (``ModeEnergy.strain_energy``) is the work of the force, ``force u_p / 2``.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`), its mesh carrying the mechanism with its ports.
    ports : list of str, optional
        The ports to load (default: every port of the mechanism).
    force : float
        The force at each port, N.
    solver : {"auto", "cholmod", "pardiso", "superlu"}
        Sparse direct solver (:func:`flexdyn.fem.modal.factorize`).

    Returns
    -------
    dict of str to ModeEnergy
        By port, the shares of the strain energy in every hinge zone, moving body and actuator spring, and the
        split of each hinge's by kind; empty when the mechanism has no port.

    Examples
    --------
    >>> import flexdyn as fd
    >>> mech = fd.load_example("single-hinge-lever")
    >>> model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2, body_size=5e-3))
    >>> e = port_energies(model)["tip"]
    >>> e.hinges["H1"] > 0.9, round(2 * e.strain_energy * 4327, 2)      # the work F u / 2, F = 1 N, k 4327 N/m
    (True, 1.0)
    """
    return {name: mode_energy(model, u) for name, u in port_deflections(model, ports, force, solver).items()}


def port_deflections(model: FEModel, ports: list[str] | None = None, force: float = 1.0, solver: str = "auto"
                     ) -> dict[str, np.ndarray]:
    """Free-DOF deflections under ``force`` at each port (every other port free), one factorisation for all.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`), its mesh carrying the mechanism with its ports.
    ports : list of str, optional
        The ports to load (default: every port of the mechanism).
    force : float
        The force at each port along its direction, N.
    solver : {"auto", "cholmod", "pardiso", "superlu"}
        Sparse direct solver (:func:`flexdyn.fem.modal.factorize`).

    Returns
    -------
    dict of str to ndarray
        By port, the free-DOF displacements, m (the columns of :func:`flexdyn.fem.static`'s load cases).
    """
    mech = model.mesh.mechanism
    names = [p.name for p in mech.ports] if mech is not None and ports is None else list(ports or [])
    if not names:
        return {}
    solve_k = factorize(model.K_free, solver)
    return {name: solve_k(force * model.port_vector(name, parameter="ports")) for name in names}


def energy_near(model: FEModel, u_free: np.ndarray, points, fraction: float = NEAR_FORCE) -> dict[str, float]:
    """Share of the strain energy of ``u_free`` in each moving body's elements next to ``points``.

    An element is next to a point when its centroid lies within ``fraction`` of the body's smaller extent (the
    smaller side of the bounding box of its mesh region) of it: where a force the FE applies on one node has a
    local field of its own.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    u_free : ndarray, shape (ndof,)
        Free-DOF displacements, m.
    points : array_like, shape (k, dim)
        Where the concentrated forces act, m.
    fraction : float
        The radius as a fraction of each body's smaller extent (1).

    Returns
    -------
    dict of str to float
        By moving body, the share of the total strain energy (elements and actuator springs, as
        :func:`mode_energy`) in its elements next to a point; a body with none is left out.
    """
    u = model.expand(np.asarray(u_free, dtype=float))
    strain, _ = element_energies(model, u)
    springs, _ = _lumped_energies(model, u)
    total = float(strain.sum()) + sum(springs.values())
    mesh = model.mesh
    points = np.asarray(points, dtype=float).reshape(-1, mesh.dim)
    fixed = {b.name for b in mesh.mechanism.bodies if b.fixed} if mesh.mechanism is not None else set()
    out = {}
    for r, name in enumerate(mesh.region_names):
        kind, label = name.split(":", 1)
        if kind != "body" or label in fixed or not total > 0 or points.size == 0:
            continue
        cells = np.flatnonzero(mesh.region == r)
        radius = fraction * float(np.ptp(mesh.nodes[mesh.cells[cells]].reshape(-1, mesh.dim), axis=0).min())
        centres = mesh.nodes[mesh.cells[cells]].mean(axis=1)
        near = np.min(np.linalg.norm(centres[:, None, :] - points[None, :, :], axis=2), axis=1) < radius
        if near.any():
            out[label] = float(strain[cells[near]].sum()) / total
    return out


def hinge_energy_kinds(model: FEModel, u_nodal: np.ndarray, strain: np.ndarray | None = None
                       ) -> dict[str, dict[str, float]]:
    """Split of each hinge zone's strain energy into ``bending``, ``axial``, ``shear`` and ``other`` (module text).

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    u_nodal : ndarray, shape (n_nodes, dim)
        Nodal displacements, m (``model.expand`` of a free-DOF vector).
    strain : ndarray, optional
        The element strain energies, J (:func:`element_energies`), the total the shares are taken of (default:
        computed).

    Returns
    -------
    dict of str to dict of str to float
        ``{hinge: {"bending": share, "axial": share, "shear": share, "other": share}}``, fractions of the zone's
        strain energy (empty when the mesh carries no mechanism).
    """
    mesh, mech = model.mesh, model.mesh.mechanism
    if mech is None:
        return {}
    if strain is None:
        strain, _ = element_energies(model, u_nodal)
    _, mu = elastic_constants(model.material, model.idealization)
    modulus = model.material.E / (1 - model.material.nu**2) if model.idealization == "plane-strain" \
        else model.material.E
    scale = model.thickness if model.dim == 2 else 1.0
    out = {}
    for hinge in mech.hinges:
        region = f"hinge:{hinge.name}"
        if region not in mesh.region_names:
            continue
        elements = np.flatnonzero(mesh.region == mesh.region_names.index(region))
        total = float(strain[elements].sum())
        zone = _kept("zone", hinge, lambda hinge=hinge: hinge_zone(hinge))
        xs, ys, sxx, txy, weights = [], [], [], [], []
        for _, _, grad, dx, x in element_fields(model, u_nodal, elements):
            sigma = _in_frame(stress_tensor(model, grad), zone.axis)
            local = local_coordinates(zone, x.reshape(-1, x.shape[-1]))
            xs.append(local[:, 0])
            ys.append(local[:, 1])
            sxx.append(sigma[..., 0, 0].ravel())
            txy.append(sigma[..., 0, 1].ravel())
            weights.append(scale * dx.ravel())
        xs, ys, sxx, txy, w = (np.concatenate(a) for a in (xs, ys, sxx, txy, weights))
        shear = float(np.sum(w * txy**2) / (2 * mu))
        axial, bending = _slice_split(zone, xs, ys, sxx, w, modulus)
        if not total > 0:
            out[hinge.name] = {"bending": 0.0, "axial": 0.0, "shear": 0.0, "other": 0.0}
            continue
        parts = {"bending": bending / total, "axial": axial / total, "shear": shear / total}
        parts["other"] = max(0.0, 1.0 - sum(parts.values()))
        out[hinge.name] = parts
    return out


def _in_frame(sigma: np.ndarray, axis: float) -> np.ndarray:
    """In-plane stress components in a frame turned by ``axis`` (x along the neck)."""
    c, s = np.cos(axis), np.sin(axis)
    R = np.array([[c, s], [-s, c]])
    return np.einsum("ij,...jk,lk->...il", R, sigma[..., :2, :2], R)


def _slice_edges(zone) -> np.ndarray:
    """Slices across the zone, each a quarter of the local thickness wide (finest at the neck)."""
    start, end = -zone.length / 2 - zone.strip, zone.length / 2 + zone.strip
    edges = [start]
    while edges[-1] < end:
        edges.append(edges[-1] + max(float(zone.thickness(edges[-1])) / 4, (end - start) * 1e-4))
    edges[-1] = end
    return np.asarray(edges)


def _slice_split(zone, xs, ys, sxx, w, modulus) -> tuple[float, float]:
    """Axial and bending energy of sigma_xx: per slice, its weighted mean and its linear part in y."""
    edges = _slice_edges(zone)
    index = np.clip(np.searchsorted(edges, xs, side="right") - 1, 0, len(edges) - 2)
    axial = bending = 0.0
    for k in np.unique(index):
        sel = index == k
        ws, y, s = w[sel], ys[sel], sxx[sel]
        if sel.sum() < 3 or not ws.sum() > 0:
            continue
        y0 = np.sum(ws * y) / ws.sum()
        mean = np.sum(ws * s) / ws.sum()
        spread = np.sum(ws * (y - y0) ** 2)
        slope = np.sum(ws * s * (y - y0)) / spread if spread > 0 else 0.0
        axial += mean**2 * ws.sum() / (2 * modulus)
        bending += slope**2 * spread / (2 * modulus)
    return float(axial), float(bending)
