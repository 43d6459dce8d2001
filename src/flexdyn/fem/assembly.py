"""Stiffness and mass matrices of a meshed mechanism with scikit-fem.

Idealisations of the plate of thickness b:

``"plane-stress"``
    sigma_zz = 0: right for a plate thin compared with the neck (b << t), which flexures rarely are.
``"plane-strain"``
    eps_zz = 0: the limit of a hinge much wider than its neck (b >> t); wide notch hinges behave close to it.
``"3d"``
    the plate extruded to its thickness and meshed with quadratic tetrahedra (:mod:`flexdyn.fem.solid`).

In 2D the matrices are per unit width times b, so forces and masses are totals over the plate thickness.
Sensors (at their ports) and point masses are added as masses at their nodes, in every direction.

Examples
--------
>>> from flexdyn.fem import build, mesh
>>> from flexdyn.fem._demo import single_hinge_lever
>>> mech = single_hinge_lever(sensor_mass=0.0)
>>> model = build(mech, mesh(mech, elements_across_neck=2, body_size=5e-3), idealization="plane-stress")
>>> model.idealization, model.K.shape == model.M.shape
('plane-stress', True)
>>> # ground 20 x 40 mm + notch zone 9.4 x 10 mm minus two half discs R 4.7 mm + lever 60 x 10 mm, steel, b 10 mm
>>> round(model.mesh_mass() * 1e3, 3)
111.831
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from ..materials import Material
from .mesh import FEMesh

__all__ = ["IDEALIZATIONS", "FEModel", "build", "elastic_constants"]

IDEALIZATIONS = ("plane-stress", "plane-strain", "3d")

_DESCRIPTION = {
    "plane-stress": "2D plane stress (sigma_zz = 0), thickness b",
    "plane-strain": "2D plane strain (eps_zz = 0), thickness b",
    "3d": "3D solid: the plate extruded to its thickness",
}


def elastic_constants(material: Material, idealization: str) -> tuple[float, float]:
    """Lame constants (lambda, mu) of the idealisation (plane stress uses the reduced lambda)."""
    E, nu = material.E, material.nu
    mu = E / (2 * (1 + nu))
    if idealization == "plane-stress":
        return E * nu / (1 - nu**2), mu
    if idealization in ("plane-strain", "3d"):
        return E * nu / ((1 + nu) * (1 - 2 * nu)), mu
    raise InputError(f"idealization '{idealization}': must be one of {', '.join(IDEALIZATIONS)}")


@dataclass(frozen=True, eq=False)
class FEModel:
    """Assembled finite-element model of a mechanism.

    Attributes
    ----------
    mesh : FEMesh
    K, M : scipy.sparse.csr_matrix, shape (ndof_all, ndof_all)
        Stiffness (N/m) and mass (kg) over all node DOFs, numbered ``dim * node + component``; M includes the
        lumped sensor and point masses.
    free : ndarray
        DOFs not held by the clamp.
    K_free, M_free : scipy.sparse.csr_matrix
        The matrices restricted to ``free``.
    idealization : str
    material : Material
    thickness : float
        Plate thickness b, m.
    lumped_masses : dict of str to (int, float)
        Node and mass of every sensor, point mass and actuator moving mass.
    springs : dict of str to (int, ndarray, float)
        Actuators: node, unit direction (3 components) and stiffness (N/m) of a spring to ground.
    assumptions : tuple of str
    """

    mesh: FEMesh
    K: sp.csr_matrix
    M: sp.csr_matrix
    free: np.ndarray
    K_free: sp.csr_matrix
    M_free: sp.csr_matrix
    idealization: str
    material: Material
    thickness: float
    lumped_masses: dict[str, tuple[int, float]] = field(default_factory=dict)
    springs: dict[str, tuple[int, np.ndarray, float]] = field(default_factory=dict)
    assumptions: tuple[str, ...] = ()
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def ndof(self) -> int:
        """Number of unknowns (free DOFs)."""
        return len(self.free)

    @property
    def dim(self) -> int:
        return self.mesh.dim

    def dof(self, node: int, component: int) -> int:
        return self.dim * int(node) + component

    def port_vector(self, name: str) -> np.ndarray:
        """The free-DOF vector g with u_port = g . u (port direction at the port's node)."""
        mech = self.mesh.mechanism
        port = mech.port(name)
        node = self.mesh.points[name]
        g = np.zeros(self.K.shape[0])
        d = np.asarray(port.direction, dtype=float)
        d = d / np.linalg.norm(d)
        for c in range(min(len(d), self.dim)):
            g[self.dof(node, c)] = d[c]
        return g[self.free]

    def expand(self, u_free: np.ndarray) -> np.ndarray:
        """Free-DOF vectors (..., ndof) or (ndof, m) to nodal displacements (n_nodes, dim[, m])."""
        u_free = np.asarray(u_free)
        full = np.zeros((self.K.shape[0], *u_free.shape[1:]))
        full[self.free] = u_free
        return full.reshape((self.mesh.nodes.shape[0], self.dim, *u_free.shape[1:]))

    def mesh_mass(self) -> float:
        """Mass of the continuum plus the lumped masses, kg (from the mass matrix: sum over one direction)."""
        return float(self.M.sum() / self.dim)


def _skfem_mesh(fmesh: FEMesh):
    from skfem import MeshTet2, MeshTri2

    cls = MeshTri2 if fmesh.cell_type == "triangle6" else MeshTet2
    return cls(np.ascontiguousarray(fmesh.nodes.T), np.ascontiguousarray(fmesh.cells.T))


def _assemble(fmesh: FEMesh, lam: float, mu: float, rho: float, report, chunk: int | None = None,
              intorder: int = 4):
    """Isotropic elasticity and consistent mass of P2 isoparametric elements, per unit thickness in 2D.

    scikit-fem gives the isoparametric mapping, the quadrature and the scalar shape functions and their
    gradients; the element matrices are formed with einsum in chunks of elements (far faster than a
    per-DOF-pair weak form, and bounded in memory), straight in our DOF numbering dim * node + component:
    K_e[a i, b j] = sum_q dx (lam G_ai G_bj + mu (G_ak G_bk delta_ij + G_aj G_bi)),  M_e[a i, b j] = rho N_a N_b
    delta_ij.
    """
    from skfem import Basis, ElementTetP2, ElementTriP2

    smesh = _skfem_mesh(fmesh)
    element = ElementTriP2() if fmesh.dim == 2 else ElementTetP2()
    dim = fmesh.dim
    n_local = fmesh.cells.shape[1]
    n_dof = fmesh.nodes.shape[0] * dim
    K = sp.csr_matrix((n_dof, n_dof))
    M = sp.csr_matrix((n_dof, n_dof))
    eye = np.eye(dim)
    n_cells = len(fmesh.cells)
    chunk = chunk or (20000 if dim == 2 else 4000)
    size = n_local * dim
    for start in range(0, n_cells, chunk):
        elements = np.arange(start, min(start + chunk, n_cells))
        basis = Basis(smesh, element, elements=elements, intorder=intorder)
        dx = basis.dx  # (e, q): weights times |det J|
        G = np.stack([basis.basis[a][0].grad for a in range(n_local)], axis=1)  # (d, a, e, q)
        N = np.stack([np.asarray(basis.basis[a][0]) for a in range(n_local)], axis=0)  # (a, e, q)
        A = np.einsum("iaeq,jbeq,eq->eaibj", G, G, dx, optimize=True)
        trace = np.einsum("eakbk->eab", A)
        Ke = lam * A + mu * np.einsum("eab,ij->eaibj", trace, eye) + mu * A.transpose(0, 1, 4, 3, 2)
        Me = rho * np.einsum("aeq,beq,eq->eab", N, N, dx, optimize=True)
        cells = fmesh.cells[elements]
        dofs = (dim * cells[:, :, None] + np.arange(dim)).reshape(len(elements), -1)  # (e, a i)
        rows = np.repeat(dofs, size, axis=1).ravel()
        cols = np.tile(dofs, (1, size)).ravel()
        # summing chunk by chunk keeps the memory at the final CSR plus one chunk (1e6 DOFs in 2D fit)
        K = K + sp.csr_matrix((Ke.reshape(-1), (rows, cols)), shape=(n_dof, n_dof))
        Mfull = np.einsum("eab,ij->eaibj", Me, eye)  # the scalar block on every component
        M = M + sp.csr_matrix((Mfull.reshape(-1), (rows, cols)), shape=(n_dof, n_dof))
        report("assembly", min(1.0, (start + len(elements)) / n_cells) * 0.9)
    M.eliminate_zeros()
    return K, M


def build(mech, fmesh: FEMesh, idealization: str = "plane-stress",
          progress: Callable[[str, float | None], None] | None = None, intorder: int | None = None) -> FEModel:
    """Assemble K and M of the meshed mechanism.

    Parameters
    ----------
    mech : Mechanism
        The description the mesh was made from (material, plate thickness, sensors, point masses).
    fmesh : FEMesh
        From :func:`flexdyn.fem.mesh` (2D) or :func:`flexdyn.fem.solid.extrude` (3D).
    idealization : {"plane-stress", "plane-strain", "3d"}
        "3d" needs a 3D mesh; a 2D mesh is extruded to the plate thickness first.
    progress : callable, optional
        ``progress(stage, fraction)``.
    intorder : int, optional
        Degree of the quadrature rule: default 4 in 2D (6 points, exact for the straight-sided mass matrix),
        2 in 3D (4 points per tetrahedron, as CalculiX's C3D10, so the two solve the same discrete model).
    """
    if idealization not in IDEALIZATIONS:
        raise InputError(f"idealization '{idealization}': must be one of {', '.join(IDEALIZATIONS)}")
    if idealization == "3d" and fmesh.dim == 2:
        from .solid import extrude

        fmesh = extrude(fmesh, mech.thickness, progress=progress)
    if idealization != "3d" and fmesh.dim == 3:
        raise InputError(f"idealization '{idealization}' needs a 2D mesh, got a 3D one")
    report = progress or (lambda stage, fraction: None)
    report("assembly", None)
    lam, mu = elastic_constants(mech.material, idealization)
    scale = mech.thickness if fmesh.dim == 2 else 1.0
    intorder = intorder or (4 if fmesh.dim == 2 else 2)
    K, M = _assemble(fmesh, lam, mu, mech.material.rho, report, intorder=intorder)
    K, M = K * scale, M * scale
    lumped = _lumped_masses(mech, fmesh)
    if lumped:
        extra = np.zeros(K.shape[0])
        for node, m in lumped.values():
            extra[fmesh.dim * node: fmesh.dim * node + fmesh.dim] += m
        M = (M + sp.diags(extra)).tocsr()
    springs = _actuator_springs(mech, fmesh)
    for node, direction, k in springs.values():
        g = np.zeros(K.shape[0])
        g[fmesh.dim * node: fmesh.dim * node + fmesh.dim] = direction[: fmesh.dim]
        nz = np.flatnonzero(g)
        K = (K + sp.csr_matrix((k * np.outer(g[nz], g[nz]).ravel(), (np.repeat(nz, nz.size), np.tile(nz, nz.size))),
                               shape=K.shape)).tocsr()
    held = np.zeros(K.shape[0], dtype=bool)
    for c in range(fmesh.dim):
        held[fmesh.dim * fmesh.clamped + c] = True
    free = np.flatnonzero(~held)
    K_free = K[free][:, free].tocsr()
    M_free = M[free][:, free].tocsr()
    report("assembly", 1.0)
    assumptions = (
        f"idealization: {_DESCRIPTION[idealization]} = {mech.thickness * 1e3:.4g} mm",
        f"material: {mech.material.name}, E = {mech.material.E / 1e9:.4g} GPa, nu = {mech.material.nu:g}, "
        f"rho = {mech.material.rho:g} kg/m^3",
        "fixed bodies clamped (all their nodes held)",
        f"consistent mass matrix, quadrature of degree {intorder}; sensors and point masses lumped at their "
        "nodes",
        *fmesh.assumptions,
    )
    if springs:
        assumptions += ("actuators: a spring to ground along the port direction at the port's node, their moving "
                        "mass lumped there (in every direction); actuator damping is not in the FE matrices",)
    return FEModel(fmesh, K, M, free, K_free, M_free, idealization, mech.material, float(mech.thickness),
                   lumped, springs, assumptions, {"element": "P2 isoparametric (scikit-fem)", "intorder": intorder})


def _lumped_masses(mech, fmesh: FEMesh) -> dict[str, tuple[int, float]]:
    out = {}
    for s in mech.sensors:
        if s.mass > 0:
            out[s.name] = (fmesh.points[s.name], float(s.mass))
    for pm in mech.point_masses:
        if pm.mass > 0:
            out[pm.name] = (fmesh.points[pm.name], float(pm.mass))
    for act in mech.actuators:
        if act.moving_mass > 0:
            out[f"actuator:{act.name}"] = (_port_node(mech, fmesh, act), float(act.moving_mass))
    return out


def _port_node(mech, fmesh: FEMesh, actuator) -> int:
    if actuator.port not in fmesh.points:
        raise InputError(f"actuator '{actuator.name}': port '{actuator.port}' does not exist")
    return fmesh.points[actuator.port]


def _actuator_springs(mech, fmesh: FEMesh) -> dict[str, tuple[int, np.ndarray, float]]:
    """Actuators as springs to ground along their port's direction: {name: (node, unit direction, N/m)}."""
    out = {}
    for act in mech.actuators:
        if act.stiffness > 0:
            d = np.asarray(mech.port(act.port).direction, dtype=float)
            d = np.concatenate([d / np.linalg.norm(d), np.zeros(3 - len(d))])
            out[act.name] = (_port_node(mech, fmesh, act), d, float(act.stiffness))
    return out
