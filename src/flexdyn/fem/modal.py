"""Natural frequencies and mode shapes: K x = omega^2 M x by shift-invert Lanczos (scipy ``eigsh``).

The factorisation of K (shift 0) is done once, by SuperLU (scipy) by default. PARDISO (``pypardiso``, MKL) can
be chosen with ``solver="pardiso"``; on the shared 2-core test machine its solves were 4-10 times slower than
SuperLU's (MKL threads contend with other processes), so it is not the default.

Examples
--------
>>> from flexdyn.fem import build, mesh, modal
>>> from flexdyn.fem._demo import single_hinge_lever
>>> mech = single_hinge_lever(sensor_mass=0.0)
>>> modes = modal(build(mech, mesh(mech, elements_across_neck=2, body_size=5e-3)), n=2)
>>> modes.model, len(modes.frequencies)
('fem', 2)
>>> bool(75 < modes.frequencies[0] < 85)      # rotation of the lever about the hinge
True
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from ..errors import InputError
from ..results import ModalResult
from .assembly import FEModel

__all__ = ["factorize", "modal", "solver_name"]


def solver_name(solver: str = "auto") -> str:
    """The sparse direct solver ``solver`` resolves to: "pardiso" or "superlu"."""
    if solver not in ("auto", "pardiso", "superlu"):
        raise InputError(f"solver '{solver}': must be auto, pardiso or superlu")
    if solver == "pardiso":
        try:
            import pypardiso  # noqa: F401
        except ImportError:
            raise InputError("solver 'pardiso': pypardiso is not installed") from None
        return "pardiso"
    return "superlu"


def factorize(A: sp.spmatrix, solver: str = "auto") -> Callable[[np.ndarray], np.ndarray]:
    """A function solving A x = b for a symmetric positive definite sparse A, factorised once."""
    name = solver_name(solver)
    if name == "pardiso":
        import pypardiso

        pardiso = pypardiso.PyPardisoSolver(mtype=2)  # real symmetric positive definite: upper triangle only
        upper = sp.triu(A, format="csr")
        upper.sort_indices()
        pardiso.factorize(upper)

        def solve(b):
            return pardiso.solve(upper, np.asarray(b, dtype=float))

        return solve
    # A is symmetric, so the CSC view of a CSR A is its transpose, i.e. A itself: no copy of the matrix
    csc = A.T if A.format == "csr" else sp.csc_matrix(A)
    lu = sla.splu(csc, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    return lu.solve


def modal(model: FEModel, n: int = 6, solver: str = "auto",
          progress: Callable[[str, float | None], None] | None = None) -> ModalResult:
    """The first ``n`` modes of the FE model.

    Parameters
    ----------
    model : FEModel
    n : int
        Number of modes (lowest frequencies).
    solver : {"auto", "pardiso", "superlu"}
        Sparse direct solver for the shift-invert factorisation.
    progress : callable, optional
        ``progress("eigen-solve", fraction)``.

    Returns
    -------
    ModalResult
        ``model="fem"``; ``shapes`` are mass-normalised over the free DOFs (``model.expand`` gives nodal
        displacements); ``port_shapes`` and ``effective_mass`` at every port; ``details`` has ``ndof``,
        ``idealization`` and ``solver``.
    """
    if not 1 <= n < model.ndof - 1:
        raise InputError(f"modes = {n}: must be between 1 and {model.ndof - 2}")
    report = progress or (lambda stage, fraction: None)
    report("eigen-solve", None)
    name = solver_name(solver)
    solve = factorize(model.K_free, name)
    ndof = model.ndof
    op = sla.LinearOperator((ndof, ndof), matvec=solve, dtype=float)
    v0 = np.ones(ndof)  # deterministic start: the same modes, in the same sign, on every run
    lam, vec = sla.eigsh(model.K_free, k=n, M=model.M_free, sigma=0.0, which="LM", OPinv=op, v0=v0)
    report("eigen-solve", 1.0)
    order = np.argsort(lam)
    lam, vec = lam[order], vec[:, order]
    norms = np.sqrt(np.einsum("ij,ij->j", vec, model.M_free @ vec))
    vec = vec / norms
    freqs = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    port_shapes, effective = _port_quantities(model, vec)
    return ModalResult(
        frequencies=freqs,
        damping_ratios=_damping_ratios(model, freqs),
        shapes=vec,
        port_shapes=port_shapes,
        effective_mass=effective,
        model="fem",
        assumptions=(*model.assumptions, f"modal: shift-invert Lanczos (eigsh), {name} factorisation"),
        details={"ndof": ndof, "idealization": model.idealization, "solver": name,
                 "eigenvalues": lam, "n_nodes": model.mesh.nodes.shape[0]},
        source_model=model,
    )


def _port_quantities(model: FEModel, vec: np.ndarray):
    port_shapes, effective = {}, {}
    mech = model.mesh.mechanism
    for port in mech.ports if mech is not None else ():
        g = model.port_vector(port.name)
        phi = g @ vec
        port_shapes[port.name] = phi
        with np.errstate(divide="ignore"):
            effective[port.name] = np.where(np.abs(phi) > 0, 1.0 / phi**2, np.inf)
    return port_shapes, effective


def _damping_ratios(model: FEModel, freqs: np.ndarray) -> np.ndarray:
    """Modal damping ratios from the description (modal ratios, or Rayleigh alpha + beta omega^2 over 2 omega)."""
    mech = model.mesh.mechanism
    damping = mech.damping if mech is not None else None
    zeta = np.zeros(len(freqs))
    if damping is None:
        return zeta
    if damping.modal:
        given = list(damping.modal)
        zeta = np.array([given[min(i, len(given) - 1)] for i in range(len(freqs))], dtype=float)
    elif damping.rayleigh:
        alpha, beta = damping.rayleigh
        w = 2 * np.pi * freqs
        with np.errstate(divide="ignore", invalid="ignore"):
            zeta = np.where(w > 0, alpha / (2 * w) + beta * w / 2, 0.0)
    return zeta
