"""Order-2 curved meshes of a mechanism (gmsh, OpenCASCADE kernel, headless): triangles, or tetrahedra of the
extruded plate.

The element size follows the local ligament thickness: inside a neck it is ``h(x) / elements_across_neck``, and
it grows with the distance from the neck (``grading``) up to ``body_size`` in the bodies. Midside nodes lie on
the notch arcs (isoparametric P2), which matters: straight-sided P2 adds material on the chords.

Examples
--------
>>> import flexdyn as fd
>>> m = fd.fem.mesh(fd.load_example("single-hinge-lever"), elements_across_neck=2, body_size=5e-3)
>>> m.cell_type, m.cells.shape[1]
('triangle6', 6)
>>> sorted(m.points)
['tip']
"""

from __future__ import annotations

import bisect
import contextlib
import math
import signal
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import InputError, lookup
from ..mechanism.model import Mechanism
from . import geometry as geo
from . import hexmesh
from .plots import plot_mesh
from .solid import RETRIES_QUADS, extrude_geometry, generate

__all__ = ["ELEMENTS_3D", "FEMesh", "extrude", "mesh"]

#: The 3D elements :func:`mesh` makes: quadratic tetrahedra of the extruded solid (gmsh 3D), or 20-node
#: hexahedra extruded in layers from a recombined quadrilateral mesh of the outline
ELEMENTS_3D = ("tet", "hex")

_GMSH_LOCK = threading.Lock()  # gmsh is one global session per process


@dataclass(frozen=True, eq=False)
class FEMesh:
    """A mesh of a mechanism with the node sets the models need.

    Attributes
    ----------
    nodes : ndarray, shape (n, d)
        Node coordinates, m (d = 2, or 3 for a 3D extrusion).
    cells : ndarray, shape (e, k)
        Element connectivity, 0-based, in gmsh/CalculiX node order ("triangle6": 3 corners then the midside
        nodes of edges 0-1, 1-2, 2-0; "tetra10": 4 corners then 6 midside nodes).
    cell_type : str
    region : ndarray, shape (e,)
        Index into ``region_names`` for every element ("hinge:H1", "body:lever", ...).
    region_names : tuple of str
    clamped : ndarray
        Nodes of the fixed bodies (all their DOFs are held).
    points : dict of str to int
        Node of every port, sensor and point mass, by name (the node sits exactly at the point).
    hinge_sections : dict of str to tuple of two ndarrays
        For every hinge, the nodes on the cut at each end of its zone (-l/2 - strip and +l/2 + strip).
    elements_across_neck : float
    body_size : float
        Largest element size in the bodies, m.
    mechanism : Mechanism
        The description that was meshed.
    assumptions : tuple of str
        What the mesh assumes, in words (element count and kind, sizes, retries, lumped point masses).
    details : dict
        ``grading``: the growth of the element size with the distance from a neck (m per m).
    """

    nodes: np.ndarray
    cells: np.ndarray
    cell_type: str
    region: np.ndarray
    region_names: tuple[str, ...]
    clamped: np.ndarray
    points: dict[str, int]
    hinge_sections: dict[str, tuple[np.ndarray, np.ndarray]]
    elements_across_neck: float
    body_size: float
    mechanism: Mechanism | None = None
    assumptions: tuple[str, ...] = ()
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def dim(self) -> int:
        return self.nodes.shape[1]

    @property
    def ndof(self) -> int:
        """Unknowns before the clamp is applied (dim per node)."""
        return self.nodes.shape[0] * self.dim

    @property
    def free_ndof(self) -> int:
        return (self.nodes.shape[0] - len(self.clamped)) * self.dim

    def plot(self, ax=None):
        """Draw the mesh (element edges through the midside nodes, regions coloured); returns the Axes."""
        return plot_mesh(self, ax=ax)


def mesh(mech: Mechanism, elements_across_neck: float = 4, body_size: float | None = None,
         grading: float = 0.25, progress: Callable[[str, float | None], None] | None = None,
         algorithm: int = 6, dim: int = 2, element: str = "tet", layers: int | None = None) -> FEMesh:
    """Mesh the 2D part of a mechanism with curved quadratic triangles (or its extruded plate, 3D).

    The element size follows the local ligament thickness: ``h(x) / elements_across_neck`` inside a neck,
    growing with the distance from it (``grading``) up to ``body_size`` in the bodies. Midside nodes lie on the
    notch contours. Every port, sensor and point mass gets a node of its own at its point.

    Parameters
    ----------
    mech : Mechanism
        Every body must have an outline; every hinge a profile and a placement.
    elements_across_neck : float
        Elements across the thinnest section of every neck (the size inside a neck is h(x) / this).
    body_size : float, optional
        Largest element size, m (default: a third of the smallest side of the moving bodies' bounding boxes).
    grading : float
        Growth of the element size with the distance from a neck (size per distance).
    progress : callable, optional
        Called as ``progress(stage, fraction)``; ``fraction`` is None while a stage runs.
    algorithm : int
        gmsh 2D algorithm (6 Frontal-Delaunay, 5 Delaunay).
    dim : {2, 3}
        3 extrudes the part to the plate thickness (z from 0 to b) and meshes it with quadratic tetrahedra
        (same size field, isotropic) or hexahedra (``element``); ports, sensors and point masses sit on the
        mid-plane z = b/2.
    element : {"tet", "hex"}
        The 3D element: "tet", quadratic tetrahedra of the extruded solid; "hex", 20-node serendipity
        hexahedra, the outline meshed with 8-node quadrilaterals (gmsh's Frontal-Delaunay for quads,
        recombined and subdivided, so every cell is a quadrangle, with the same size field but at least 2
        across every neck; a tangled mesh is made again twice as fine) and extruded in ``2 layers`` layers
        graded toward the free faces (:func:`flexdyn.fem.hexmesh.plate_planes`).
    layers : int, optional
        Hexahedra: layers per half thickness (default: ``ceil(elements_across_neck)``, as the isolated hinge
        of :func:`flexdyn.fem.hinge_mesh`); the first layer is about t / layers thick, t the thinnest neck.

    Returns
    -------
    FEMesh
        Nodes (m), six-node triangles (ten-node tetrahedra or 20-node hexahedra in 3D), the region of every
        element, the clamped nodes, the node of every named point and the cuts at the ends of every hinge zone.

    Raises
    ------
    InputError
        For bad mesh controls, a description that cannot be meshed (lumped, no outlines, no fixed body,
        overlapping parts, a point outside the part), or a part gmsh cannot mesh (the message says where).

    See Also
    --------
    flexdyn.fem.estimate.estimate : The size and memory of a mesh, without meshing.
    flexdyn.fem.build : The FE model on the mesh.

    Examples
    --------
    >>> import flexdyn as fd
    >>> m = fd.fem.mesh(fd.load_example("single-hinge-lever"), elements_across_neck=2, body_size=5e-3)
    >>> m.cell_type, m.region_names
    ('triangle6', ('body:ground', 'hinge:H1', 'body:lever'))
    >>> m.nodes.shape[1], round(m.body_size * 1e3, 1)     # 2D, m; largest element size, mm
    (2, 5.0)
    """
    # inf would ask gmsh for zero-size elements: it never finishes and exhausts the memory
    if not (elements_across_neck >= 1 and np.isfinite(elements_across_neck)):
        raise InputError(f"elements across the neck = {elements_across_neck}, must be a finite number >= 1",
                         parameter="elements_across_neck")
    geo.check_meshable(mech)
    zones = [geo.hinge_zone(h) for h in mech.hinges]
    body_size = float(body_size) if body_size is not None else geo.default_body_size(mech)
    if not body_size > 0:
        raise InputError(f"body element size = {body_size} m, must be > 0", parameter="body_size")
    lookup(dict.fromkeys(ELEMENTS_3D), element, "3D element", parameter="element")
    if layers is not None and not (isinstance(layers, int | np.integer) and 1 <= layers <= 64):
        raise InputError(f"layers={layers}: layers per half thickness, a whole number from 1 to 64",
                         parameter="layers")
    hexes = dim == 3 and element == "hex"  # quadrangles split triangles twice as large: 2 across a neck at least
    sizes = _Sizes(max(elements_across_neck, 2.0) if hexes else elements_across_neck, body_size, grading)
    report = progress or (lambda stage, fraction: None)
    result, retried = _gmsh_session(mech, zones, sizes, report, algorithm if not hexes else 8, dim, hexes)
    details: dict[str, Any] = {"grading": grading}
    cell_type = {2: "triangle6", 3: "tetra10"}[dim]
    if hexes:
        n_half = int(layers) if layers is not None else math.ceil(elements_across_neck)
        t_min = min(float(z.h.min()) for z in zones) if zones else float(mech.thickness)
        planes = hexmesh.plate_planes(float(mech.thickness), t_min, n_half)
        result, cell_type = _extruded(result, planes), "hexahedron20"
        details |= {"layers": len(planes) - 1, "planes": planes,
                    "quads": int(len(result["cells"]) // (len(planes) - 1))}
    return FEMesh(result["nodes"], result["cells"], cell_type, result["region"], result["region_names"],
                  result["clamped"], result["points"], result["sections"], float(sizes.elements_across_neck),
                  body_size, mech, _mesh_assumptions(mech, len(result["cells"]), sizes, dim, retried, details),
                  details)


@dataclass(frozen=True)
class _Sizes:
    """The mesh controls: elements across every neck, the body element size (m) and the grading."""

    elements_across_neck: float
    body_size: float
    grading: float


def _gmsh_session(mech: Mechanism, zones, sizes: _Sizes, report, algorithm: int, dim: int,
                  quads: bool = False) -> tuple[dict, list[str]]:
    """One gmsh session: the geometry (extruded for ``dim`` 3), the order-2 mesh, and its arrays and node sets.

    ``quads``: the 2D outline with 8-node quadrangles (to be extruded to hexahedra), not the 3D solid.
    Returns the extracted mesh and the failed attempts that were retried.
    """
    import gmsh  # gmsh (a large C++ library) only when a mesh is made: `import flexdyn.fem` does not load it

    with _GMSH_LOCK:
        gmsh.initialize(interruptible=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.model.add("flexdyn")
            report("geometry", None)
            built = _build(gmsh, mech, zones, with_points=dim == 2 or quads)
            if dim == 3 and not quads:
                built = extrude_geometry(gmsh, mech, built)
            report("mesh", 0.0)
            gmsh.option.setNumber("Mesh.ElementOrder", 2)
            gmsh.option.setNumber("Mesh.SecondOrderLinear", 0)
            # quadrangles: every triangle of a mesh twice as coarse recombined or split into quadrangles
            # (subdivision), so the size after it is the size asked for; 8-node (incomplete) quadrangles
            split = 2.0 if quads else 1.0
            for name, value in (("Mesh.RecombineAll", quads), ("Mesh.SubdivisionAlgorithm", quads),
                                ("Mesh.SecondOrderIncomplete", quads)):
                gmsh.option.setNumber(name, int(value))

            interrupted: list[bool] = []  # Ctrl-C while gmsh meshes (see _interrupt_noted)

            def set_sizes(scale: float) -> None:
                _size_field(gmsh, zones, sizes.elements_across_neck / scale / split, sizes.body_size * scale * split,
                            sizes.grading * split, interrupted)

            with _interrupt_noted(interrupted):
                retried = generate(gmsh, mech, zones, built, 2 if quads else dim, algorithm, set_sizes, report,
                                   RETRIES_QUADS if quads else None)
            result = _extract(gmsh, mech, zones, built, 2, "quad8") if quads else _extract(gmsh, mech, zones, built,
                                                                                              dim)
            report("mesh", 1.0)
        finally:
            gmsh.finalize()
    return result, retried


@contextlib.contextmanager
def _interrupt_noted(interrupted: list[bool]):
    """Ctrl-C while gmsh meshes is noted in ``interrupted`` and raised as KeyboardInterrupt when the block ends.

    Python runs its SIGINT handler in whatever Python frame is current, which during meshing is gmsh's size
    callback (or gmsh's own wrapper of it): gmsh prints what is raised there and goes on, and the mesh it then
    returns had one point sized wrong. So Python's default handler is replaced for the block by one that only
    notes the interrupt (the callback then answers the body size, and the mesh finishes coarse, at once); a
    handler of the caller's own, or an ignored SIGINT, is left as it is.
    """
    replace = (threading.current_thread() is threading.main_thread()
               and signal.getsignal(signal.SIGINT) is signal.default_int_handler)
    if replace:
        signal.signal(signal.SIGINT, lambda signum, frame: interrupted.append(True))
    try:
        yield
    finally:
        if replace:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        if interrupted:  # the mesh gmsh finished is not the one asked for: it is never returned
            raise KeyboardInterrupt


def _mesh_assumptions(mech: Mechanism, n_cells: int, sizes: _Sizes, dim: int, retried,
                      details: dict | None = None) -> tuple[str, ...]:
    kind = "curved quadratic triangles" if dim == 2 else "curved quadratic tetrahedra (plate extruded)"
    if details and "layers" in details:
        kind = (f"20-node hexahedra (the outline in {details['quads']} curved 8-node quadrangles, extruded in "
                f"{details['layers']} layers graded toward the faces)")
    assumptions = (
        f"mesh: {n_cells} {kind} (gmsh OpenCASCADE, midside nodes on the notch "
        f"contours), {sizes.elements_across_neck:g} elements across every neck, body element size "
        f"{sizes.body_size * 1e3:.3g} mm",
    )
    if retried:
        assumptions += (f"mesh: gmsh failed first ({'; '.join(retried)}); the next option worked",)
    return assumptions


def extrude(fmesh: FEMesh, thickness: float | None = None,
            progress: Callable[[str, float | None], None] | None = None, element: str = "tet",
            layers: int | None = None) -> FEMesh:
    """The 3D mesh of the mechanism of a 2D mesh, with the same mesh controls.

    Parameters
    ----------
    fmesh : FEMesh
        A 2D mesh that carries its mechanism.
    thickness : float, optional
        The extrusion, m: the mechanism's plate thickness (the only one allowed; default).
    progress : callable, optional
        ``progress(stage, fraction)``.
    element : {"tet", "hex"}
        Quadratic tetrahedra, or 20-node hexahedra in layers (as :func:`mesh`).
    layers : int, optional
        Hexahedra: layers per half thickness (as :func:`mesh`).

    Returns
    -------
    FEMesh
        The plate extruded from z = 0 to b and meshed with quadratic tetrahedra or hexahedra; ports, sensors and
        point masses on the mid-plane z = b/2.

    Raises
    ------
    InputError
        When the mesh does not carry its mechanism, or ``thickness`` is not the plate's.
    """
    if fmesh.mechanism is None:
        raise InputError("3D extrusion: the mesh does not carry its mechanism", parameter="fmesh")
    if thickness is not None and abs(thickness - fmesh.mechanism.thickness) > 1e-12:
        raise InputError(f"thickness={thickness}: a 3D extrusion is to the mechanism's plate thickness, "
                         f"{fmesh.mechanism.thickness} m", parameter="thickness")
    return mesh(fmesh.mechanism, elements_across_neck=fmesh.elements_across_neck, body_size=fmesh.body_size,
                grading=fmesh.details.get("grading", 0.25), progress=progress, dim=3, element=element,
                layers=layers)


def _mass_points(mech: Mechanism) -> dict[str, np.ndarray]:
    points = {p.name: np.asarray(p.at, dtype=float) for p in mech.ports}
    for s in mech.sensors:
        try:
            points[s.name] = np.asarray(lookup(mech.ports, s.port, "port").at, dtype=float)
        except InputError as error:
            raise InputError(f"sensor '{s.name}': port '{s.port}' does not exist ({error})") from None
    for pm in mech.point_masses:
        points[pm.name] = np.asarray(pm.at, dtype=float)
    return points


def _build(gmsh, mech: Mechanism, zones, with_points: bool = True) -> dict:
    occ = gmsh.model.occ
    body_tags = [geo.add_body(gmsh, b) for b in mech.bodies]
    zone_tags = [geo.add_hinge_zone(gmsh, z, h.profile) for z, h in zip(zones, mech.hinges, strict=True)]
    points = _mass_points(mech)
    point_tags = {name: occ.addPoint(float(p[0]), float(p[1]), 0.0) for name, p in points.items()} \
        if with_points else {}
    occ.synchronize()
    areas_body = [occ.getMass(2, t) for t in body_tags]
    areas_zone = [occ.getMass(2, t) for t in zone_tags]
    inputs = [(2, t) for t in body_tags] + [(2, t) for t in zone_tags] + [(0, t) for t in point_tags.values()]
    try:
        _, children = occ.fragment(inputs, [])
    except Exception as error:  # gmsh raises a bare Exception with its log text
        raise InputError(f"{mech.source or mech.name}: the geometry could not be built ({error})") from None
    occ.synchronize()
    nb, nz = len(body_tags), len(zone_tags)
    owners: dict[int, list[int]] = {}
    for i, kids in enumerate(children[: nb + nz]):
        for d, t in kids:
            if d == 2:
                owners.setdefault(t, []).append(i)
    _check_overlaps(gmsh, mech, zones, owners, nb, areas_body, areas_zone)
    surfaces = gmsh.model.getEntities(2)
    covered = {t for _, t in surfaces}
    region_of = {}
    for t in covered:
        own = owners.get(t, [])
        zone_owner = [i - nb for i in own if i >= nb]
        if zone_owner:
            region_of[t] = ("hinge", zone_owner[0])
        elif own:
            region_of[t] = ("body", own[0])
    point_entities = {}
    for (name, _), kids in zip(point_tags.items(), children[nb + nz:], strict=True):
        pts = [t for d, t in kids if d == 0]
        if not pts:
            raise InputError(f"'{name}': its point could not be placed in the part")
        point_entities[name] = pts[0]
    # the point must lie on the part: not embedded (isolated) points have no adjacent curve or surface
    for name, t in point_entities.items():
        up, _ = gmsh.model.getAdjacencies(0, t)
        if len(up) == 0:
            inside = any(gmsh.model.isInside(2, s, [*points[name], 0.0]) for s in covered)
            if not inside:
                xy = points[name] * 1e3
                raise InputError(f"'{name}': point ({xy[0]:.4g}, {xy[1]:.4g}) mm lies outside the part")
            for s in covered:
                if gmsh.model.isInside(2, s, [*points[name], 0.0]):
                    gmsh.model.mesh.embed(0, [t], 2, s)
                    break
    return {"region_of": region_of, "point_entities": point_entities, "points": points}


def _check_overlaps(gmsh, mech, zones, owners, nb, areas_body, areas_zone) -> None:
    occ = gmsh.model.occ
    shared: dict[tuple[int, ...], float] = {}
    for t, own in owners.items():
        if len(own) > 1:
            key = tuple(sorted(own))
            shared[key] = shared.get(key, 0.0) + occ.getMass(2, t)
    scale = max(areas_body)
    for key, area in shared.items():
        bodies = [mech.bodies[i].name for i in key if i < nb]
        hinges = [mech.hinges[i - nb] for i in key if i >= nb]
        if area < 1e-9 * scale:
            continue
        if len(bodies) > 1:
            raise InputError(f"bodies {' and '.join(repr(b) for b in bodies)} overlap "
                             f"({area * 1e6:.3g} mm^2)")
        # The end strips of two hinges on one body may cross inside that body (a drive hinge close to a pivot):
        # there they are both that body's material, and the part is their union.
        in_one_body = len(bodies) == 1 and all(bodies[0] in h.between for h in hinges)
        if len(hinges) > 1 and not in_one_body:
            raise InputError(f"hinges {' and '.join(repr(h.name) for h in hinges)} overlap "
                             f"({area * 1e6:.3g} mm^2)")
    for j, (zone, hinge) in enumerate(zip(zones, mech.hinges, strict=True)):
        strip_area = [zone.strip * float(zone.thickness(-zone.length / 2)),
                      zone.strip * float(zone.thickness(zone.length / 2))]
        for i, body in enumerate(mech.bodies):
            area = sum(a for key, a in shared.items() if i in key and nb + j in key)
            if body.name in hinge.between:
                end = hinge.between.index(body.name)
                if hinge.between[0] == hinge.between[1]:
                    raise InputError(f"hinge '{hinge.name}': joins body '{body.name}' to itself")
                if abs(area - strip_area[end]) > 0.02 * strip_area[end]:
                    xy = zone.end_points()[end] * 1e3
                    raise InputError(
                        f"hinge '{hinge.name}': its end face at ({xy[0]:.4g}, {xy[1]:.4g}) mm does not abut "
                        f"body '{body.name}' (between[{end}]); the body must cover the whole end face")
            elif area > 1e-6 * areas_zone[j]:
                raise InputError(f"hinge '{hinge.name}' overlaps body '{body.name}' ({area * 1e6:.3g} mm^2)")


def _size_field(gmsh, zones, n_across, body_size, grading, interrupted: list[bool]) -> None:
    for name in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature"):
        gmsh.option.setNumber(name, 0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", body_size)
    gmsh.model.mesh.setSizeCallback(_size_function(zones, n_across, body_size, grading, interrupted))


def _size_function(zones, n_across, body_size, grading,
                   interrupted: list[bool] | None = None) -> Callable[[int, int, float, float, float, float], float]:
    """gmsh's size callback ``size(dim, tag, x, y, z, lc)``, m: the smallest over the hinges of the neck's
    thickness / ``n_across`` at the nearest abscissa along it, plus ``grading`` times the distance (|.|_1 in the
    hinge's frame) from its zone, and at most ``body_size``.

    Ctrl-C arrives in Python while gmsh runs this callback; gmsh would print the KeyboardInterrupt and go on
    meshing with whatever size came back. So the callback notes it in ``interrupted`` and answers ``body_size``
    from then on (the interrupted mesh finishes coarse, at once), and the caller raises it when gmsh returns.

    gmsh calls it for every point it samples, some 300 000 times for the bridge amplifier (most on the notch
    curves, whose 1D mesh integrates the size to 1e-9): so plain floats and lists, comparisons in place of
    ``min``/``max`` calls (the same values: the smaller, or the first on a tie), and the hinges bucketed on a
    coarse grid so that a call looks at one or two of them.
    """
    # (centre x, y, cos, sin, half length, half height, abscissae, sizes, last index, smallest size) per hinge
    tables = [(float(z.at[0]), float(z.at[1]), math.cos(z.axis), math.sin(z.axis), z.length / 2, z.height / 2,
               z.x.tolist(), (z.h / n_across).tolist(), len(z.x) - 1, float(z.h.min()) / n_across) for z in zones]
    # a hinge matters only within its reach, where its size is still below body_size
    reach = [(body_size - t[-1]) / grading + math.hypot(t[4], t[5]) for t in tables]
    cell = max(body_size * 4, 1e-9)
    buckets: dict[tuple[int, int], list] = {}
    for table, r in zip(tables, reach, strict=True):
        for i in range(math.floor((table[0] - r) / cell), math.floor((table[0] + r) / cell) + 1):
            for j in range(math.floor((table[1] - r) / cell), math.floor((table[1] + r) / cell) + 1):
                buckets.setdefault((i, j), []).append(table)
    empty: list = []
    floor, bisect_right = math.floor, bisect.bisect_right
    interrupted = [] if interrupted is None else interrupted

    def size(dim, tag, x, y, z, lc):
        if interrupted:
            return body_size
        try:
            best = body_size
            for ax, ay, c, s, half, hh, xs, hs, last, h_min in buckets.get((floor(x / cell), floor(y / cell)), empty):
                dx, dy = x - ax, y - ay
                xl, yl = c * dx + s * dy, -s * dx + c * dy
                out_x = (xl if xl >= 0 else -xl) - half
                out_y = (yl if yl >= 0 else -yl) - hh
                d = (out_x if out_x > 0.0 else 0.0) + (out_y if out_y > 0.0 else 0.0)
                if h_min + grading * d >= best:
                    continue
                xc = -half if xl < -half else (half if xl > half else xl)
                i = bisect_right(xs, xc)
                i = 1 if i < 1 else (last if i > last else i)
                w = (xc - xs[i - 1]) / (xs[i] - xs[i - 1])
                value = hs[i - 1] + w * (hs[i] - hs[i - 1]) + grading * d
                if value < best:
                    best = value
            return best
        except KeyboardInterrupt:
            interrupted.append(True)
            return body_size

    return size


_GMSH_TYPE = {"triangle6": (9, 6), "tetra10": (11, 10), "quad8": (16, 8)}  # gmsh type, nodes
# gmsh tet10 swaps 8 and 9; gmsh's quad8 has CalculiX's order
_GMSH_TO_CCX = {"triangle6": np.arange(6), "tetra10": np.array([0, 1, 2, 3, 4, 5, 6, 7, 9, 8]),
                "quad8": np.arange(8)}


def _extract(gmsh, mech, zones, built, dim: int = 2, cell_type: str | None = None) -> dict:
    """Nodes renumbered 0..n-1 over the used nodes, quadratic cells per region (counter-clockwise), node sets."""
    region_names: list[str] = []
    cells, region = [], []
    clamped_tags = []
    cell_type = cell_type or {2: "triangle6", 3: "tetra10"}[dim]
    etype, nper = _GMSH_TYPE[cell_type]
    for s, (kind, idx) in sorted(built["region_of"].items()):
        types, _, conn = gmsh.model.mesh.getElements(dim, s)
        tri = [c for ty, c in zip(types, conn, strict=True) if ty == etype]
        if not tri:
            continue
        c = np.asarray(tri[0], dtype=np.int64).reshape(-1, nper)[:, _GMSH_TO_CCX[cell_type]]
        name = f"hinge:{mech.hinges[idx].name}" if kind == "hinge" else f"body:{mech.bodies[idx].name}"
        if name not in region_names:
            region_names.append(name)
        cells.append(c)
        region.append(np.full(len(c), region_names.index(name)))
        if kind == "body" and mech.bodies[idx].fixed:
            clamped_tags.append(c.ravel())
    conn = np.vstack(cells)
    used, inverse = np.unique(conn, return_inverse=True)
    cells = inverse.reshape(conn.shape)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    order = np.argsort(tags)
    xyz = coords.reshape(-1, 3)[order][np.searchsorted(tags[order], used)]
    nodes = xyz[:, :dim].copy()
    if cell_type == "quad8":
        cells = _counter_clockwise(nodes, cells)
    local = {int(t): i for i, t in enumerate(used)}
    clamped = np.unique([local[int(t)] for t in np.concatenate(clamped_tags)]) if clamped_tags else np.array([], int)
    points = {}
    for name, ent in built["point_entities"].items():
        ptags, _, _ = gmsh.model.mesh.getNodes(0, ent)
        if len(ptags) == 0 or int(ptags[0]) not in local:
            raise InputError(f"'{name}': its point is not on the meshed part")
        points[name] = local[int(ptags[0])]
    sections = {}
    tol = 1e-6 * max(z.height for z in zones) if zones else 0.0
    for z in zones:
        ends = []
        loc = geo.local_coordinates(z, nodes[:, :2])
        for sign in (-1, 1):
            xcut = sign * (z.length / 2 + z.strip)
            hh = float(z.thickness(sign * z.length / 2)) / 2
            ends.append(np.flatnonzero((np.abs(loc[:, 0] - xcut) < tol) & (np.abs(loc[:, 1]) <= hh + tol)))
        sections[z.name] = (ends[0], ends[1])
    region = np.concatenate(region)
    _check_connected(mech, cells, region, region_names, clamped, nodes.shape[0])
    return {"nodes": nodes, "cells": cells, "region": region, "region_names": tuple(region_names),
            "clamped": clamped, "points": points, "sections": sections}


def _counter_clockwise(nodes: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """8-node quadrangles turned counter-clockwise where gmsh gave them clockwise (a surface facing -z)."""
    corners = nodes[cells[:, :4]]
    d1, d2 = corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1]
    clockwise = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] < 0
    cells = cells.copy()
    cells[clockwise] = cells[clockwise][:, [0, 3, 2, 1, 7, 6, 5, 4]]
    return cells


def _extruded(flat: dict, planes: np.ndarray) -> dict:
    """The quadrangle mesh ``flat`` (as :func:`_extract` gives it) extruded to 20-node hexahedra through
    ``planes``: every node set carried to 3D (clamped and the hinge cuts through the whole thickness, the named
    points on the mid-plane, which is plane ``len(planes) // 2``)."""
    solid = hexmesh.extrude(flat["nodes"], flat["cells"], planes)
    layers = len(planes) - 1
    middle = 2 * (layers // 2)
    points = {}
    for name, node in flat["points"].items():
        found = solid.nodes_of([node], [middle])
        points[name] = int(found[0])
    sections = {name: (solid.nodes_of(a), solid.nodes_of(b)) for name, (a, b) in flat["sections"].items()}
    return {"nodes": solid.nodes, "cells": solid.cells, "region": np.tile(flat["region"], layers),
            "region_names": flat["region_names"], "clamped": solid.nodes_of(flat["clamped"]), "points": points,
            "sections": sections}


def _check_connected(mech, cells, region, region_names, clamped, n_nodes) -> None:
    """Every element must be tied to the clamp through the mesh, or the stiffness is singular."""
    e = np.repeat(np.arange(len(cells)), cells.shape[1])
    incidence = sp.coo_matrix((np.ones(e.size), (e, cells.ravel())), shape=(len(cells), n_nodes)).tocsr()
    graph = incidence.T @ incidence
    _, label = connected_components(graph, directed=False)
    grounded = set(label[clamped].tolist())
    loose = ~np.isin(label[cells[:, 0]], list(grounded))
    if np.any(loose):
        names = sorted({region_names[r] for r in region[loose]})
        raise InputError(f"{', '.join(n.split(':', 1)[1] for n in names)}: not connected to a fixed body "
                         "through the hinges (the part falls apart)")
