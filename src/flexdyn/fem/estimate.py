"""How big a mesh will be, before gmsh is asked for it: DOFs and peak memory from the size field.

gmsh has no budget: a 3D request for a shipped example once ran past 15 minutes at 8.5 GB without a word. The
size field of :func:`flexdyn.fem.mesh` is known in closed form (``h(x) / elements_across_neck`` in a neck,
growing by ``grading`` per unit distance, capped at ``body_size``), so the element count is its density
integrated over the part: a triangle of size h covers about sqrt(3)/4 h^2, a tetrahedron about h^3 / (6 sqrt 2),
so the counts follow the integral of h^-2 over the area (2D) and of h^-3 over the volume (3D, the field does
not depend on z; a plate thinner than the local size still has one layer of elements): DOFs = c I^alpha, with
alpha 0.94 in 2D and 0.75 in 3D as measured (gmsh's tetrahedra come out smaller than asked where the field is
coarse). The integral
is taken over the moving part only (the clamped nodes carry no DOF) on a quadtree refined until every cell is
at most twice the local size, so its cost follows the answer, not the bounding box, and is capped.

The constants turning the integrals into DOFs, and the DOFs into peak memory (the process's peak resident set,
``resource.getrusage``, for mesh + assembly + a shift-invert eigen-solve with SuperLU), were fitted to measured
runs (``bench/fem_size_estimate.py``, which prints the measured against the estimated values); with CHOLMOD
(the default when installed) the 3D peak has constants of its own per element, and hexahedra count their
layers. The stated accuracy (``DOF_FACTOR``, ``MEMORY_FACTOR``) is the largest ratio seen there, with margin.

Examples
--------
>>> import flexdyn as fd
>>> e = estimate(fd.load_example("single-hinge-lever"), elements_across_neck=2, body_size=5e-3)
>>> e.dim, 500 < e.dofs < 5000
(2, True)
"""

from __future__ import annotations

import functools
import importlib.util
import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mechanism.model import Mechanism
from . import geometry as geo

__all__ = ["DOF_FACTOR", "MEMORY_FACTOR", "SizeEstimate", "default_max_dofs", "estimate", "memory_for",
           "physical_memory", "size_at"]

#: free DOFs = c I^alpha of the size-field integral I, fitted to measured meshes (bench/fem_size_estimate.py;
#: measured / estimated from 0.8 to 1.33 in 3D, 12 700 to 457 000 DOFs, and 0.98 to 1.01 in 2D). The power is
#: below 1: gmsh's elements come out smaller than the size field asks where the field is coarse (bodies,
#: sizes close to the plate thickness), closer to it in the fine necks
_DOF_MODEL = {2: (17.84, 0.940), 3: (261.5, 0.749)}
#: the estimated DOFs are within this factor of gmsh's (either way), measured on the bench's cases
DOF_FACTOR = 1.5
#: peak resident memory = base + k DOFs^q, bytes. 3D: the SuperLU factor dominates, about 35 B per entry of
#: L + U, and its fill grew as DOFs^1.5 (2.6 DOFs^1.5 entries, 4.3e6 to 7.3e7 entries measured); 2D: fitted
#: to peaks of 2 000 to 987 000 DOFs (bench/fem_memory.py and bench/fem_size_estimate.py)
_MEMORY_MODEL = {2: (2.0e8, 1270.0, 1.078), 3: (2.0e8, 91.0, 1.5)}
#: 20-node hexahedra: free DOFs = 3 n2 (L + 1 + L/3) for L layers through the plate, n2 = c I^alpha the nodes of
#: the moving part's 8-node quadrangles (about a third of a quad8 mesh's nodes are corners, which the extrusion
#: repeats at mid-layer), fitted to 7 meshes of 5 mechanisms, 11 000 to 38 000 DOFs (bench/fem_size_estimate.py):
#: measured / estimated 0.74 to 1.16
_QUAD_NODES = (12.06, 0.94)
#: peak resident memory with CHOLMOD (the default when installed), base + k DOFs^q, bytes, per 3D element, fitted
#: to measured runs (bench/fem_size_estimate.py; tetrahedra 63 000-212 000 DOFs, hexahedra 11 000-76 000, measured
#: / modelled 0.83 to 1.0): the supernodal factor fills far less than SuperLU's, and the hexahedra's 60 x 60
#: element blocks weigh as much
_CHOLMOD_MEMORY = {"tet": (2.0e8, 188.0, 1.33), "hex": (2.0e8, 2284.0, 1.16)}
#: the estimated peak memory is within this factor of the measured one (0.77 to 1.46 measured in 3D)
MEMORY_FACTOR = 2.0
_MAX_CELLS = 150_000


@dataclass(frozen=True)
class SizeEstimate:
    """The expected size of a mesh and of its modal solve.

    Attributes
    ----------
    dim : int
        2 (triangles) or 3 (tetrahedra).
    dofs : int
        Free DOFs (after the clamp), within a factor ``DOF_FACTOR`` of the real count.
    memory : float
        Peak resident memory of mesh, assembly and eigen-solve, bytes, within a factor ``MEMORY_FACTOR``.
    elements_across_neck, body_size : float
        The mesh controls the estimate is for (body_size in m).
    """

    dim: int
    dofs: int
    memory: float
    elements_across_neck: float
    body_size: float

    def describe(self) -> str:
        """One line: "about 120 000 DOFs (3D, within a factor 1.5), peak memory about 2.1 GB (within ...)"."""
        return (f"about {_group(self.dofs)} DOFs ({self.dim}D, within a factor {DOF_FACTOR:g}), peak memory "
                f"about {_bytes(self.memory)} (within a factor {MEMORY_FACTOR:g})")


def _group(n: int) -> str:
    return f"{int(n):,}".replace(",", " ")


def _bytes(b: float) -> str:
    return f"{b / 2**30:.3g} GB" if b >= 2**30 else f"{b / 2**20:.0f} MB"


def size_at(zones, n_across: float, body_size: float, grading: float, xy: np.ndarray) -> np.ndarray:
    """The mesh size field of :func:`flexdyn.fem.mesh` at points ``xy`` (vectorised, the same formula).

    Parameters
    ----------
    zones : sequence of HingeZone
        The hinges' zones (:func:`flexdyn.fem.geometry.hinge_zone`).
    n_across : float
        Elements across the neck.
    body_size : float
        Largest element size, m.
    grading : float
        Growth of the size with the distance from a neck zone, m per m.
    xy : array_like, shape (k, 2)
        The points, m.

    Returns
    -------
    ndarray, shape (k,)
        The element size asked for at each point, m.
    """
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    best = np.full(len(xy), float(body_size))
    for z in zones:
        loc = geo.local_coordinates(z, xy)
        half, hh = z.length / 2, z.height / 2
        d = np.maximum(np.abs(loc[:, 0]) - half, 0.0) + np.maximum(np.abs(loc[:, 1]) - hh, 0.0)
        xc = np.clip(loc[:, 0], -half, half)
        np.minimum(best, np.interp(xc, z.x, z.h / n_across) + grading * d, out=best)
    return best


def _inside_moving(mech: Mechanism, zones, xy: np.ndarray) -> np.ndarray:
    """Points of the part that carry DOFs: moving bodies (minus holes) and hinge zones."""
    from matplotlib.path import Path

    inside = np.zeros(len(xy), dtype=bool)
    for body in mech.bodies:
        if body.fixed or body.outline is None:
            continue
        here = Path(np.asarray(body.outline)).contains_points(xy)
        for hole in body.holes:
            here &= ~Path(np.asarray(hole)).contains_points(xy)
        inside |= here
    for z in zones:
        loc = geo.local_coordinates(z, xy)
        inside |= (np.abs(loc[:, 0]) <= z.length / 2 + z.strip) & (np.abs(loc[:, 1]) <= z.thickness(loc[:, 0]) / 2)
    return inside


def _grid_cells(extent: np.ndarray, s: float) -> float:
    """Cells of side ``s`` (m) of the grid over a bounding box of sides ``extent`` (m)."""
    return float(np.prod(np.ceil(extent / s) + 1))


def _integrals(mech: Mechanism, zones, n_across, body_size, grading, thickness) -> tuple[float, float]:
    """The integrals of h^-2 dA and of h^-2 max(b/h, 1) dA over the moving part (b the plate thickness).

    A quadtree over the bounding box of the part: a cell is split while it is larger than twice the size field
    at its centre (the integrand is then nearly constant over it), within ``_MAX_CELLS`` cells.
    """
    pts = np.vstack([b.outline for b in mech.bodies if b.outline is not None])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    side = float(max(hi - lo)) or body_size
    s = side
    # the starting grid: cells of at most the body size, or as many as _MAX_CELLS allows (a body size far below
    # the part's, 1 um on a 70 mm lever, would ask for 1e10 cells: coarser cells still sum area / h^2)
    while s > body_size and _grid_cells(hi - lo, s / 2) <= _MAX_CELLS:
        s /= 2
    nx, ny = (np.ceil((hi - lo) / s) + 1).astype(int)
    gx, gy = np.meshgrid(lo[0] + s * (np.arange(nx) + 0.5), lo[1] + s * (np.arange(ny) + 0.5))
    centres = np.column_stack([gx.ravel(), gy.ravel()])
    sizes = np.full(len(centres), s)
    done_c, done_s = [], []
    while len(centres):
        h = size_at(zones, n_across, body_size, grading, centres)
        split = sizes > 2 * h
        if len(centres) + 3 * int(split.sum()) > _MAX_CELLS:
            split[:] = False
        done_c.append(centres[~split])
        done_s.append(sizes[~split])
        c, q = centres[split], sizes[split] / 4
        centres = np.vstack([np.column_stack([c[:, 0] + dx * q, c[:, 1] + dy * q])
                             for dx in (-1, 1) for dy in (-1, 1)])
        sizes = np.tile(sizes[split] / 2, 4)
    centres, sizes = np.vstack(done_c), np.concatenate(done_s)
    h = size_at(zones, n_across, body_size, grading, centres)
    area = sizes**2
    moving = _inside_moving(mech, zones, centres)
    density2 = area[moving] / h[moving] ** 2
    density3 = density2 * np.maximum(thickness / h[moving], 1.0)
    return float(density2.sum()), float(density3.sum())


@functools.lru_cache(maxsize=8)
def _zones(mech: Mechanism) -> tuple:
    """The checked hinge zones of a mechanism (cached: a refusal estimates the same mechanism several times)."""
    geo.check_meshable(mech)
    return tuple(geo.hinge_zone(h) for h in mech.hinges)


def estimate(mech: Mechanism, elements_across_neck: float = 4, body_size: float | None = None,
             grading: float = 0.25, dim: int = 2, element: str = "tet", layers: int | None = None) -> SizeEstimate:
    """The free DOFs and the peak memory of :func:`flexdyn.fem.mesh` with these controls, without meshing.

    Parameters
    ----------
    mech : Mechanism
    elements_across_neck, body_size, grading : float
        As for :func:`flexdyn.fem.mesh` (body_size in m; default as there).
    dim : {2, 3}
        Dimension of the mesh.
    element : {"tet", "hex"}
        The 3D element (as :func:`flexdyn.fem.mesh`).
    layers : int, optional
        Hexahedra: layers per half thickness (default as :func:`flexdyn.fem.mesh`: ceil(elements_across_neck)).

    Returns
    -------
    SizeEstimate
    """
    if dim not in (2, 3):
        raise InputError(f"dim={dim}: must be 2 or 3", parameter="dim")
    zones = _zones(mech)
    body_size = float(body_size) if body_size is not None else geo.default_body_size(mech)
    n_across = float(elements_across_neck)
    if dim == 3 and element == "hex":  # as flexdyn.fem.mesh makes the quadrangles: 2 across a neck at least
        n_across = max(n_across, 2.0)
    moving2, moving3 = _integrals(mech, zones, n_across, body_size, grading, float(mech.thickness))
    if dim == 3 and element == "hex":
        n_layers = 2 * (int(layers) if layers is not None else math.ceil(elements_across_neck))
        c, alpha = _QUAD_NODES
        dofs = max(round(3 * c * moving2**alpha * (n_layers + 1 + n_layers / 3)), 1)
    else:
        c, alpha = _DOF_MODEL[dim]
        dofs = max(round(c * (moving2 if dim == 2 else moving3)**alpha), 1)
    return SizeEstimate(dim, dofs, memory_for(dofs, dim, element), float(elements_across_neck), body_size)


def memory_for(dofs: float, dim: int, element: str = "tet", solver: str | None = None) -> float:
    """Peak resident memory of a modal run of ``dofs`` free DOFs (the fitted model).

    Parameters
    ----------
    dofs : float
        Free degrees of freedom.
    dim : {2, 3}
        Dimension of the mesh.
    element : {"tet", "hex"}
        The 3D element.
    solver : {"cholmod", "superlu"}, optional
        The factorisation (default: CHOLMOD when scikit-sparse is installed, as :func:`flexdyn.fem.modal`).

    Returns
    -------
    float
        Bytes, within :data:`MEMORY_FACTOR` of the measured peaks.
    """
    if solver is None:
        solver = "cholmod" if importlib.util.find_spec("sksparse") is not None else "superlu"
    base, k, q = _CHOLMOD_MEMORY[element] if dim == 3 and solver == "cholmod" else _MEMORY_MODEL[dim]
    return base + k * max(float(dofs), 0.0) ** q


def physical_memory() -> float | None:
    """Physical memory of the machine (``os.sysconf``).

    Returns
    -------
    float or None
        Bytes, or None where it cannot be read.
    """
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def default_max_dofs(dim: int, memory: float | None = None, element: str = "tet", solver: str | None = None) -> int:
    """The largest model whose estimated peak memory fits in half the memory.

    Parameters
    ----------
    dim : {2, 3}
        Dimension of the mesh.
    memory : float, optional
        Memory to fit in, bytes (default: the physical memory, 16 GiB where it cannot be read).
    element : {"tet", "hex"}
        The 3D element.
    solver : {"cholmod", "superlu"}, optional
        The factorisation (default as :func:`memory_for`).

    Returns
    -------
    int
        Free degrees of freedom.
    """
    budget = 0.5 * (memory if memory is not None else (physical_memory() or 16 * 2**30))
    lo, hi = 1.0, 1e10
    for _ in range(100):  # bisection on the monotone memory model
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if memory_for(mid, dim, element, solver) <= budget else (lo, mid)
    return int(lo)
