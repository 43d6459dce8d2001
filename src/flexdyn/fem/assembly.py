"""Stiffness and mass matrices of a meshed mechanism with scikit-fem.

Idealisations of the plate of thickness b:

``"plane-stress"``
    sigma_zz = 0: right for a plate thin compared with the neck (b << t), which flexures rarely are.
``"plane-strain"``
    eps_zz = 0: the limit of a hinge much wider than its neck (b >> t); wide notch hinges behave close to it.
``"3d"``
    the plate extruded to its thickness and meshed with quadratic tetrahedra (:mod:`flexdyn.fem.solid`) or
    20-node hexahedra in layers (:mod:`flexdyn.fem.hexmesh`).

In 2D the matrices are per unit width times b, so forces and masses are totals over the plate thickness.
Sensors (at their ports) and point masses are added as masses at their nodes, in every direction. An
actuator's moving mass moves along the actuator's axis only (the effective axial mass of a stack, as in the
PRB model): ``m d d^T`` on its port node's in-plane DOFs, ``d`` the port's unit direction.

Examples
--------
>>> import flexdyn as fd
>>> mech = fd.load_example("single-hinge-lever")
>>> model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2, body_size=5e-3), "plane-stress")
>>> model.idealization, model.K.shape == model.M.shape
('plane-stress', True)
>>> # ground 20 x 30 mm + notch zone 9.4 x 10 mm minus two half discs R 4.7 mm + lever 60 x 10 mm, steel, b 10 mm
>>> round(model.mesh_mass() * 1e3, 3)
96.131
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..errors import InputError, lookup
from ..materials import Material
from . import hexmesh, plots
from .mesh import FEMesh, extrude

__all__ = ["IDEALIZATIONS", "FEModel", "build", "elastic_constants"]

IDEALIZATIONS = ("plane-stress", "plane-strain", "3d")

_DESCRIPTION = {
    "plane-stress": "2D plane stress (sigma_zz = 0), thickness b",
    "plane-strain": "2D plane strain (eps_zz = 0), thickness b",
    "3d": "3D solid: the plate extruded to its thickness",
}


def elastic_constants(material: Material, idealization: str) -> tuple[float, float]:
    """Lame constants (lambda, mu) of the idealisation (plane stress uses the reduced lambda).

    Parameters
    ----------
    material : Material
        Young's modulus E (Pa) and Poisson's ratio nu.
    idealization : {"plane-stress", "plane-strain", "3d"}
        The idealisation.

    Returns
    -------
    lam : float
        ``E nu / (1 - nu^2)`` in plane stress, ``E nu / ((1 + nu)(1 - 2 nu))`` otherwise, Pa.
    mu : float
        The shear modulus ``E / (2 (1 + nu))``, Pa.
    """
    lookup(dict.fromkeys(IDEALIZATIONS), idealization, "idealization", parameter="idealization")
    E, nu = material.E, material.nu
    mu = E / (2 * (1 + nu))
    if idealization == "plane-stress":
        return E * nu / (1 - nu**2), mu
    return E * nu / ((1 + nu) * (1 - 2 * nu)), mu  # plane strain and 3D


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
    mass_directions : dict of str to ndarray
        For the lumped masses that move along one axis only (actuators' moving masses, keyed
        ``"actuator:<name>"`` as in ``lumped_masses``): the unit direction (3 components); the mass matrix holds
        ``m d d^T`` on the node's DOFs. The other lumped masses act in every direction.
    rotary_inertias : dict of str to (ndarray, ndarray, float)
        Every point mass with an inertia of its own: the DOFs (int) of the nodes of the largest element at its node,
        the row t of the least-squares rigid rotation of those nodes (theta = t . u, rad/m) and the inertia J
        (kg m^2); the mass matrix holds ``J t t^T`` on those DOFs.
    springs : dict of str to (int, ndarray, float)
        Actuators: node, unit direction (3 components) and stiffness (N/m) of a spring to ground.
    assumptions : tuple of str
        What the model assumes, in words (idealisation, material, clamp, masses, mesh).
    details : dict
        ``element`` (the element, in words) and ``intorder`` (the degree of the quadrature rule).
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
    mass_directions: dict[str, np.ndarray] = field(default_factory=dict)
    rotary_inertias: dict[str, tuple[np.ndarray, np.ndarray, float]] = field(default_factory=dict)

    @property
    def ndof(self) -> int:
        """Number of unknowns (free DOFs)."""
        return len(self.free)

    @property
    def dim(self) -> int:
        return self.mesh.dim

    def dof(self, node: int, component: int) -> int:
        return self.dim * int(node) + component

    def plot_shape(self, vector, **kwargs):
        """Draw a free-DOF vector on the 2D mesh, magnified (:func:`flexdyn.fem.plots.plot_shape`).

        Parameters
        ----------
        vector : array_like
            One value per free DOF (a mode shape, a static deflection).
        **kwargs
            ``ax``, ``scale``, ``title``, ``normalised``, as :func:`flexdyn.fem.plots.plot_shape` takes.

        Returns
        -------
        matplotlib.axes.Axes
        """
        return plots.plot_shape(self, vector, **kwargs)

    def port_vector(self, name: str, *, parameter: str = "name") -> np.ndarray:
        """The free-DOF vector g with u_port = g . u (the port's unit direction at the port's node).

        Parameters
        ----------
        name : str
            The port.
        parameter : str
            The caller's parameter ``name`` came in by, carried by the error (``"input_port"``).

        Returns
        -------
        ndarray, shape (ndof,)
            Dimensionless: the port's displacement, m, is ``g @ u`` for free-DOF displacements ``u``, m.

        Raises
        ------
        InputError
            When the mechanism has no such port: the message names the ports there are and the closest.
        """
        mech = self.mesh.mechanism
        if mech is None:
            raise InputError(f"port {name!r}: the mesh does not carry its mechanism, so it has no ports",
                             parameter=parameter)
        port = lookup(mech.ports, name, "port", parameter=parameter)
        node = _point_node(self.mesh, name)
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
        """Mass of the continuum plus the lumped masses, kg (from the mass matrix: sum over one direction; a mass
        along one axis only, ``m d d^T``, counted once as m)."""
        total = float(self.M.sum() / self.dim)
        for name, d in self.mass_directions.items():
            m = self.lumped_masses[name][1]
            total += m - m * float(np.sum(d[: self.dim])) ** 2 / self.dim
        return total


def _skfem_mesh(fmesh: FEMesh):
    from skfem import MeshTet2, MeshTri2

    cls = MeshTri2 if fmesh.cell_type == "triangle6" else MeshTet2
    return cls(np.ascontiguousarray(fmesh.nodes.T), np.ascontiguousarray(fmesh.cells.T))


def _node_pattern(cells: np.ndarray, n_nodes: int) -> sp.csr_matrix:
    """Which nodes share an element: the node graph as CSR, sorted indices, int32 index arrays.

    Formed as incidence times its transpose, so the only temporaries are the incidence (6 or 10 entries per
    element) and the product, never the 36 or 100 (row, col) pairs per element.
    """
    n_cells, n_local = cells.shape
    incidence = sp.csr_matrix((np.ones(cells.size, dtype=np.int32), cells.ravel().astype(np.int32, copy=False),
                               np.arange(0, cells.size + 1, n_local, dtype=np.int32)), shape=(n_cells, n_nodes))
    graph = (incidence.T.tocsr() @ incidence).tocsr()
    graph.sort_indices()
    return graph


def _assemble(fmesh: FEMesh, lam: float, mu: float, rho: float, report, chunk: int | None = None,
              intorder: int = 4):
    """Isotropic elasticity and consistent mass of quadratic isoparametric elements, per unit thickness in 2D.

    The element matrices of a chunk of elements come from :func:`_kernel` (scikit-fem's P2 triangles and
    tetrahedra, or :func:`flexdyn.fem.hexmesh.element_matrices` for 20-node hexahedra), straight in our DOF
    numbering dim * node + component:
    K_e[a i, b j] = sum_q dx (lam G_ai G_bj + mu (G_ak G_bk delta_ij + G_aj G_bi)),  M_e[a i, b j] = rho N_a N_b
    delta_ij.

    Memory: the node graph (which nodes share an element) is formed once; every chunk's element matrices are
    summed straight into the values of its dim x dim blocks (K) and of its scalar entries (M, the same on
    every component), so what is held is the final matrices plus one chunk, and K is expanded to CSR once.
    """
    dim = fmesh.dim
    n_nodes = fmesh.nodes.shape[0]
    n_dof = n_nodes * dim
    kernel = _kernel(fmesh, lam, mu, intorder)
    graph = _node_pattern(fmesh.cells, n_nodes)
    indptr, indices = graph.indptr, graph.indices
    nnz = len(indices)
    # sorted key row * n + col of every node-graph entry: a chunk's entries find their slot by bisection
    keys = np.repeat(np.arange(n_nodes, dtype=np.int64) * n_nodes, np.diff(indptr)) + indices
    del graph
    K_blocks = np.zeros((nnz, dim, dim))  # BSR layout, so the CSR expansion reads it without a copy
    M_scalar = np.zeros(nnz)
    n_cells = len(fmesh.cells)
    chunk = chunk or (20000 if dim == 2 else 4000 if fmesh.cell_type == "tetra10" else 1500)
    for start in range(0, n_cells, chunk):
        elements = np.arange(start, min(start + chunk, n_cells))
        Ke, Me = kernel(elements)  # (e, a, i, b, j), (e, a, b)
        cells = fmesh.cells[elements].astype(np.int64)
        slot = np.searchsorted(keys, (cells[:, :, None] * n_nodes + cells[:, None, :]).ravel())  # (e a b)
        for i in range(dim):
            for j in range(dim):
                K_blocks[:, i, j] += np.bincount(slot, weights=Ke[:, :, i, :, j].ravel(), minlength=nnz)
        M_scalar += np.bincount(slot, weights=Me.ravel(), minlength=nnz)
        del Ke, Me
        report("assembly", min(1.0, (start + len(elements)) / n_cells) * 0.9)
    del keys
    M_scalar *= rho
    K = sp.bsr_matrix((K_blocks, indices, indptr), shape=(n_dof, n_dof)).tocsr()
    del K_blocks
    K.eliminate_zeros()
    M = _expand_scalar(M_scalar, indptr, indices, dim)
    M.eliminate_zeros()
    return K, M


def _kernel(fmesh: FEMesh, lam: float, mu: float, intorder: int):
    """``kernel(elements) -> (K_e (e, a, i, b, j), M_e (e, a, b))``: the element stiffness (N/m, per m in 2D) and
    the scalar mass for unit density of the given elements.

    20-node hexahedra: :func:`flexdyn.fem.hexmesh.element_matrices` (Gauss rule of degree ``intorder``).
    P2 triangles and tetrahedra: scikit-fem gives the isoparametric mapping, the quadrature and the shape
    functions and their gradients; the matrices are formed with einsum (far faster than a per-DOF-pair form).
    """
    if fmesh.cell_type == "hexahedron20":
        def hexahedra(elements):
            return hexmesh.element_matrices(fmesh.nodes[fmesh.cells[elements]], "hexahedron20", lam, mu, 1.0,
                                            intorder, first=int(elements[0]))
        return hexahedra
    from skfem import Basis, ElementTetP2, ElementTriP2
    from skfem.assembly import Dofs

    smesh = _skfem_mesh(fmesh)
    element = ElementTriP2() if fmesh.dim == 2 else ElementTetP2()
    # a Basis otherwise numbers the DOFs and maps the DOF locations of the whole mesh again for every chunk
    # (time and memory of the whole mesh per chunk); we use neither, only the chunk's shape functions
    skfem_dofs = Dofs(smesh, element)
    n_local, dim = fmesh.cells.shape[1], fmesh.dim

    def simplices(elements):
        basis = Basis(smesh, element, elements=elements, intorder=intorder, dofs=skfem_dofs, disable_doflocs=True)
        dx = basis.dx  # (e, q): weights times |det J|
        G = np.stack([basis.basis[a][0].grad for a in range(n_local)], axis=1)  # (d, a, e, q)
        N = np.stack([np.asarray(basis.basis[a][0]) for a in range(n_local)], axis=0)  # (a, e, q)
        A = np.einsum("iaeq,jbeq,eq->eaibj", G, G, dx, optimize=True)  # int G_ai G_bj
        trace = np.einsum("eakbk->eab", A)
        K = lam * A + mu * A.transpose(0, 1, 4, 3, 2)
        K += mu * trace[:, :, None, :, None] * np.eye(dim)[None, None, :, None, :]
        return K, np.einsum("aeq,beq,eq->eab", N, N, dx, optimize=True)

    return simplices


def _expand_scalar(values: np.ndarray, indptr: np.ndarray, indices: np.ndarray, dim: int) -> sp.csr_matrix:
    """The CSR matrix of a node-level scalar matrix repeated on every component (``kron(S, I_dim)``), built
    in place: row dim r + i holds the entries of node row r at columns dim c + i.

    >>> S = sp.csr_matrix(np.array([[1.0, 2.0], [0.0, 3.0]]))
    >>> bool((_expand_scalar(S.data, S.indptr, S.indices, 2) != sp.kron(S, sp.identity(2))).nnz == 0)
    True
    """
    row_nnz = np.diff(indptr)
    nnz = len(indices)
    index_dtype = np.int32 if dim * nnz < 2**31 else np.int64
    out_indptr = np.zeros(dim * len(row_nnz) + 1, dtype=index_dtype)
    np.cumsum(np.repeat(row_nnz, dim), out=out_indptr[1:])
    first = np.repeat(indptr[:-1].astype(np.int64) * (dim - 1), row_nnz) + np.arange(nnz)  # slot of component 0
    row_nnz_of = np.repeat(row_nnz.astype(np.int64), row_nnz)
    out_indices = np.empty(dim * nnz, dtype=index_dtype)
    out_data = np.empty(dim * nnz)
    for i in range(dim):
        where = first + i * row_nnz_of
        out_indices[where] = dim * indices + i
        out_data[where] = values
    n = dim * len(row_nnz)
    return sp.csr_matrix((out_data, out_indices, out_indptr), shape=(n, n))


def build(mech, fmesh: FEMesh, idealization: str = "plane-stress",
          progress: Callable[[str, float | None], None] | None = None, intorder: int | None = None) -> FEModel:
    """Assemble the stiffness and mass matrices of the meshed mechanism.

    Isotropic elasticity and consistent mass of P2 isoparametric elements (scikit-fem), times the plate
    thickness in 2D; sensors and point masses lumped at their nodes, actuators as springs to ground with their
    moving mass along their axis; the fixed bodies clamped.

    Parameters
    ----------
    mech : Mechanism
        The description the mesh was made from (material, plate thickness, sensors, point masses).
    fmesh : FEMesh
        From :func:`flexdyn.fem.mesh` (2D) or :func:`flexdyn.fem.mesh.extrude` (3D).
    idealization : {"plane-stress", "plane-strain", "3d"}
        "3d" needs a 3D mesh; a 2D mesh is extruded to the plate thickness first.
    progress : callable, optional
        ``progress(stage, fraction)``.
    intorder : int, optional
        Degree of the quadrature rule: default 4 in 2D (6 points, exact for the straight-sided mass matrix),
        2 on tetrahedra (4 points, as CalculiX's C3D10, so the two solve the same discrete model), 4 on
        hexahedra (3 x 3 x 3 Gauss points, as C3D20).

    Returns
    -------
    FEModel
        ``K`` (N/m) and ``M`` (kg) over all node DOFs and restricted to the free ones, the lumped masses and
        springs, and the assumptions.

    Raises
    ------
    InputError
        For an unknown idealisation, or a 3D mesh with a 2D one.

    See Also
    --------
    flexdyn.fem.mesh : The mesh.
    flexdyn.fem.modal, flexdyn.fem.static : Modes and statics of the model.

    Examples
    --------
    >>> import flexdyn as fd
    >>> mech = fd.load_example("single-hinge-lever")
    >>> model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2, body_size=5e-3), "plane-strain")
    >>> model.idealization, model.ndof, model.K_free.shape
    ('plane-strain', 712, (712, 712))
    """
    fmesh = _mesh_for(mech, fmesh, idealization, progress)
    report = progress or (lambda stage, fraction: None)
    report("assembly", None)
    lam, mu = elastic_constants(mech.material, idealization)
    scale = mech.thickness if fmesh.dim == 2 else 1.0
    intorder = intorder or {"triangle6": 4, "tetra10": 2, "hexahedron20": 4}[fmesh.cell_type]
    K, M = _assemble(fmesh, lam, mu, mech.material.rho, report, intorder=intorder)
    K.data *= scale  # in place: K * scale would hold a second copy of the matrix for a moment
    M.data *= scale
    lumped = _lumped_masses(mech, fmesh)
    directions = _moving_mass_directions(mech, lumped)
    M = _with_lumped_masses(M, fmesh.dim, lumped, directions)
    inertias = _rotary_inertias(mech, fmesh)
    for dofs, t, inertia in inertias.values():
        M = _add_entries(M, np.repeat(dofs, dofs.size), np.tile(dofs, dofs.size), inertia * np.outer(t, t).ravel())
    springs = _actuator_springs(mech, fmesh)
    K = _with_springs(K, fmesh.dim, springs)
    held = np.zeros(K.shape[0], dtype=bool)
    for c in range(fmesh.dim):
        held[fmesh.dim * fmesh.clamped + c] = True
    free = np.flatnonzero(~held)
    K_free = _restrict(K, ~held)
    M_free = _restrict(M, ~held)
    report("assembly", 1.0)
    return FEModel(fmesh, K, M, free, K_free, M_free, idealization, mech.material, float(mech.thickness),
                   lumped, springs, _assumptions(mech, fmesh, idealization, intorder, springs, directions),
                   {"element": _ELEMENT_NAME[fmesh.cell_type], "intorder": intorder}, directions, inertias)


_ELEMENT_NAME = {"triangle6": "P2 isoparametric (scikit-fem)", "tetra10": "P2 isoparametric (scikit-fem)",
                 "hexahedron20": "20-node serendipity hexahedron (scikit-fem ElementHexS2), 3 x 3 x 3 Gauss points"}


def _mesh_for(mech, fmesh: FEMesh, idealization: str, progress) -> FEMesh:
    """The mesh the idealization needs: as given, or a 2D mesh extruded for "3d"."""
    lookup(dict.fromkeys(IDEALIZATIONS), idealization, "idealization", parameter="idealization")
    if idealization == "3d" and fmesh.dim == 2:
        return extrude(fmesh, mech.thickness, progress=progress)
    if idealization != "3d" and fmesh.dim == 3:
        raise InputError(f"idealization '{idealization}' needs a 2D mesh, got a 3D one", parameter="fmesh")
    return fmesh


def _with_lumped_masses(M: sp.csr_matrix, dim: int, lumped: dict[str, tuple[int, float]],
                        directions: dict[str, np.ndarray]) -> sp.csr_matrix:
    """M plus every lumped mass at its node: in every direction, or ``m d d^T`` along one axis."""
    for name, (node, m) in lumped.items():
        dofs = np.arange(dim * node, dim * node + dim)
        if name in directions:  # along the actuator's axis only: m d d^T
            d = directions[name][:dim]
            rows, cols, values = np.repeat(dofs, dofs.size), np.tile(dofs, dofs.size), m * np.outer(d, d).ravel()
            keep = values != 0  # an axis-aligned actuator adds to one diagonal entry, no x-y coupling
            M = _add_entries(M, rows[keep], cols[keep], values[keep])
        else:
            M = _add_entries(M, dofs, dofs, np.full(dim, m))
    return M


def _with_springs(K: sp.csr_matrix, dim: int, springs: dict[str, tuple[int, np.ndarray, float]]) -> sp.csr_matrix:
    """K plus every actuator spring to ground, ``k g g^T`` with g the direction on the node's DOFs."""
    for node, direction, k in springs.values():
        g = np.zeros(K.shape[0])
        g[dim * node: dim * node + dim] = direction[:dim]
        nz = np.flatnonzero(g)
        K = _add_entries(K, np.repeat(nz, nz.size), np.tile(nz, nz.size), k * np.outer(g[nz], g[nz]).ravel())
    return K


def _assumptions(mech, fmesh: FEMesh, idealization: str, intorder: int, springs, directions) -> tuple[str, ...]:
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
        assumptions += ("actuators: a spring to ground along the port direction at the port's node; actuator "
                        "damping is not in the FE matrices",
                        "a spring at one node is a point load on the elastic body, whose local compliance grows "
                        "slowly without bound as the mesh is refined: the frequencies of a mode the actuator "
                        "stiffens converge slowly (a new user's amplifier: -0.2 % per halving of the body size), "
                        "so compare two mesh sizes before trusting their last digits",)
    if any(pm.inertia > 0 for pm in mech.point_masses):
        assumptions += ("a point mass's own inertia J about its centre: J (t . u')^2 / 2 of kinetic energy, t . u "
                        "the least-squares rigid rotation of the nodes of the largest element at its node",)
    dampers = [f"'{h.name}' {h.damping:g} N m s/rad" for h in mech.hinges if h.damping]
    if dampers:
        assumptions += (f"hinge dampers ({', '.join(dampers)}) are not in the FE model: its damping ratios come "
                        "from the description's modal or Rayleigh damping alone (the PRB model adds the dampers)",)
    if directions:
        assumptions += ("actuators' moving mass: a stack's effective axial mass, moving along the actuator's axis "
                        "only (m d d^T at the port's node, as in the PRB model)",)
    return assumptions


def _add_entries(A: sp.csr_matrix, rows: np.ndarray, cols: np.ndarray, values: np.ndarray) -> sp.csr_matrix:
    """A + the few given entries: in place where A already stores them (sorted CSR), else by a sparse sum."""
    A.sort_indices()  # a no-op for the assembled matrices
    slots = []
    for r, c in zip(rows, cols, strict=True):
        lo, hi = A.indptr[r], A.indptr[r + 1]
        k = lo + np.searchsorted(A.indices[lo:hi], c)
        if k == hi or A.indices[k] != c:
            return (A + sp.csr_matrix((values, (rows, cols)), shape=A.shape)).tocsr()
        slots.append(k)
    for k, v in zip(slots, values, strict=True):
        A.data[k] += v
    return A


def _restrict(A: sp.csr_matrix, keep: np.ndarray) -> sp.csr_matrix:
    """``A[keep][:, keep]`` in one pass: the entries in kept rows and columns, renumbered (sorted order kept).

    Only the result and a byte per entry of A are allocated; the two-step fancy index holds ``A[keep]`` too.

    >>> A = sp.csr_matrix(np.arange(16.0).reshape(4, 4))
    >>> keep = np.array([True, False, True, True])
    >>> _restrict(A, keep).toarray()
    array([[ 0.,  2.,  3.],
           [ 8., 10., 11.],
           [12., 14., 15.]])
    """
    entry_kept = np.repeat(keep, np.diff(A.indptr))
    entry_kept &= keep[A.indices]
    new_index = np.cumsum(keep, dtype=A.indices.dtype) - 1
    # a trailing False makes every row start a valid index; reduceat gives one element for an empty row: zero it
    counts = np.add.reduceat(np.append(entry_kept, False), A.indptr[:-1], dtype=A.indptr.dtype)
    counts[np.diff(A.indptr) == 0] = 0
    indptr = np.zeros(int(keep.sum()) + 1, dtype=A.indptr.dtype)
    np.cumsum(counts[keep], out=indptr[1:])
    indices = new_index[A.indices[entry_kept]]
    data = A.data[entry_kept]
    n = len(indptr) - 1
    return sp.csr_matrix((data, indices, indptr), shape=(n, n))


def _point_node(fmesh: FEMesh, name: str) -> int:
    """The node of the port, sensor or point mass ``name``; an InputError when the mesh is of another
    mechanism."""
    return lookup(fmesh.points, name, "point of the mesh", parameter="fmesh")


def _lumped_masses(mech, fmesh: FEMesh) -> dict[str, tuple[int, float]]:
    """Node and mass, kg, of every sensor, point mass and actuator moving mass (those heavier than 0)."""
    out = {}
    for s in mech.sensors:
        if s.mass > 0:
            out[s.name] = (_point_node(fmesh, s.name), float(s.mass))
    for pm in mech.point_masses:
        if pm.mass > 0:
            out[pm.name] = (_point_node(fmesh, pm.name), float(pm.mass))
    for act in mech.actuators:
        if act.moving_mass > 0:
            out[f"actuator:{act.name}"] = (_port_node(mech, fmesh, act), float(act.moving_mass))
    return out


def _rotary_inertias(mech, fmesh: FEMesh) -> dict[str, tuple[np.ndarray, np.ndarray, float]]:
    """For every point mass with an inertia J > 0: the in-plane DOFs of the nodes of the largest element at its node,
    the row t of their least-squares rigid rotation about z (theta = t . u) and J, so that its kinetic energy is
    J (t . u')^2 / 2 (the mass itself stays lumped at the node)."""
    out = {}
    dim = fmesh.dim
    for pm in mech.point_masses:
        if not pm.inertia > 0:
            continue
        node = _point_node(fmesh, pm.name)
        # the largest element at the node: its nodes share it, so J t t^T stays in the pattern of K (CalculiX's
        # mass matrix must, and the sum of a few entries is in place)
        around = np.flatnonzero(np.any(fmesh.cells == node, axis=1))
        nodes = fmesh.cells[around[int(np.argmax([_extent(fmesh.nodes[fmesh.cells[e]]) for e in around]))]]
        r = fmesh.nodes[nodes, :2] - fmesh.nodes[nodes, :2].mean(axis=0)
        t = np.column_stack([-r[:, 1], r[:, 0]]) / float(np.sum(r * r))  # as fem.static.section_rotation
        dofs = (dim * nodes[:, None] + np.arange(2)).ravel()
        out[pm.name] = (dofs, t.ravel(), float(pm.inertia))
    return out


def _extent(points: np.ndarray) -> float:
    """Sum of the squared distances of ``points`` from their centroid (m^2): the conditioning of their fitted
    rotation."""
    return float(np.sum((points[:, :2] - points[:, :2].mean(axis=0)) ** 2))


def _moving_mass_directions(mech, lumped: dict[str, tuple[int, float]]) -> dict[str, np.ndarray]:
    """Unit direction (3 components) of every actuator's moving mass in ``lumped``: its port's direction."""
    out = {}
    for act in mech.actuators:
        if f"actuator:{act.name}" in lumped:
            d = np.asarray(mech.port(act.port).direction, dtype=float)
            out[f"actuator:{act.name}"] = np.concatenate([d / np.linalg.norm(d), np.zeros(3 - len(d))])
    return out


def _port_node(mech, fmesh: FEMesh, actuator) -> int:
    """The node of an actuator's port."""
    try:
        lookup(mech.ports, actuator.port, "port")
    except InputError as error:
        raise InputError(f"actuator '{actuator.name}': port '{actuator.port}' does not exist ({error})") from None
    return _point_node(fmesh, actuator.port)


def _actuator_springs(mech, fmesh: FEMesh) -> dict[str, tuple[int, np.ndarray, float]]:
    """Actuators as springs to ground along their port's direction: {name: (node, unit direction, N/m)}."""
    out = {}
    for act in mech.actuators:
        if act.stiffness > 0:
            d = np.asarray(mech.port(act.port).direction, dtype=float)
            d = np.concatenate([d / np.linalg.norm(d), np.zeros(3 - len(d))])
            out[act.name] = (_port_node(mech, fmesh, act), d, float(act.stiffness))
    return out
