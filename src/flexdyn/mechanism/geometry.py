"""Plane polygon geometry for the mechanism description: mass properties and the checks of the layout.

A *region* is an outer boundary polygon with optional holes (material removed), as a body outline is. Polygons
are ``(n, 2)`` arrays of vertices, not closed (the last vertex is not a repeat of the first).

Mass properties follow from Green's theorem (the shoelace formulas); the checks (simple polygon, point in a
region, a segment lying in a region, two regions overlapping or sharing a boundary) work with an absolute
tolerance ``tol`` in the polygons' length unit.

Examples
--------
A 60 x 10 mm steel lever 10 mm thick:

>>> import numpy as np
>>> lever = np.array([[0, 0], [0.06, 0], [0.06, 0.01], [0, 0.01]])
>>> props = section_properties(lever)
>>> round(props.area * 1e6, 6), props.centroid
(600.0, array([0.03 , 0.005]))
>>> mass, centroid, inertia = mass_properties(lever, (), thickness=0.01, density=7850.0)
>>> round(mass, 5), round(inertia, 10)   # m (L^2 + w^2) / 12
(0.0471, 1.45225e-05)
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

__all__ = [
    "SectionProperties",
    "boundaries_meet",
    "distance_to_boundary",
    "hinge_frame_to_global",
    "hinge_rectangle",
    "locate",
    "mass_properties",
    "orient_ccw",
    "polygon_problem",
    "region_edges",
    "regions_overlap",
    "section_properties",
    "segment_in_region",
    "shared_boundary_length",
    "signed_area",
]


@dataclass(frozen=True)
class SectionProperties:
    """Area properties of a plane region.

    Attributes
    ----------
    area : float
        Net area (outline minus holes).
    centroid : ndarray, shape (2,)
    polar_moment : float
        Polar second moment of area about the centroid, int (x^2 + y^2) dA; times thickness and density it is
        the moment of inertia of the plate about z.
    Ixx, Iyy, Ixy : float
        Second moments about centroidal axes parallel to x and y: int y^2 dA, int x^2 dA, int x y dA.
    """

    area: float
    centroid: np.ndarray
    polar_moment: float
    Ixx: float
    Iyy: float
    Ixy: float


def _as_polygon(points) -> np.ndarray:
    poly = np.asarray(points, dtype=float)
    if poly.ndim != 2 or poly.shape[1] != 2:
        raise ValueError(f"a polygon is an (n, 2) array of vertices, got shape {poly.shape}")
    return poly


def signed_area(points) -> float:
    """Signed area by the shoelace formula: positive for counter-clockwise vertices.

    >>> signed_area([[0, 0], [1, 0], [1, 1], [0, 1]])
    1.0
    >>> signed_area([[0, 0], [0, 1], [1, 1], [1, 0]])
    -1.0
    """
    poly = _as_polygon(points)
    x, y = poly[:, 0] - poly[0, 0], poly[:, 1] - poly[0, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def orient_ccw(points) -> np.ndarray:
    """The polygon with its vertices in counter-clockwise order."""
    poly = _as_polygon(points)
    return poly if signed_area(poly) >= 0 else poly[::-1].copy()


def _raw_moments(poly: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """[A, Sx, Sy, Ixx, Iyy, Ixy] of a polygon about ``origin`` (signed by orientation; Green's theorem).

    Sx = int x dA, Sy = int y dA, Ixx = int y^2 dA, Iyy = int x^2 dA, Ixy = int x y dA.
    """
    x0, y0 = (poly - origin).T
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    cross = x0 * y1 - x1 * y0
    area = cross.sum() / 2.0
    sx = ((x0 + x1) * cross).sum() / 6.0
    sy = ((y0 + y1) * cross).sum() / 6.0
    ixx = ((y0 * y0 + y0 * y1 + y1 * y1) * cross).sum() / 12.0
    iyy = ((x0 * x0 + x0 * x1 + x1 * x1) * cross).sum() / 12.0
    ixy = ((x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * cross).sum() / 24.0
    return np.array([area, sx, sy, ixx, iyy, ixy])


def section_properties(outline, holes=()) -> SectionProperties:
    """Area, centroid and second moments of ``outline`` minus ``holes`` (any orientation for either).

    Holes are assumed to lie inside the outline and not to overlap each other (the loader checks this).

    >>> square_with_hole = section_properties([[-1, -1], [1, -1], [1, 1], [-1, 1]],
    ...                                       [[[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]])
    >>> square_with_hole.area, square_with_hole.polar_moment   # (2^4 - 1^4) / 6
    (3.0, 2.5)
    """
    outer = orient_ccw(outline)
    # Moments about a point of the outline keep round-off small for parts far from the origin.
    origin = outer.mean(axis=0)
    moments = _raw_moments(outer, origin)
    for hole in holes:
        moments = moments - _raw_moments(orient_ccw(hole), origin)
    area, sx, sy, ixx, iyy, ixy = moments
    if area <= 0:
        raise ValueError("the region has no area (holes at least as large as the outline?)")
    cx, cy = sx / area, sy / area
    ixx_c = ixx - area * cy * cy
    iyy_c = iyy - area * cx * cx
    ixy_c = ixy - area * cx * cy
    return SectionProperties(
        area=float(area),
        centroid=origin + np.array([cx, cy]),
        polar_moment=float(ixx_c + iyy_c),
        Ixx=float(ixx_c),
        Iyy=float(iyy_c),
        Ixy=float(ixy_c),
    )


def mass_properties(outline, holes, thickness: float, density: float) -> tuple[float, np.ndarray, float]:
    """Mass, centre of mass and moment of inertia about z (through the centre of mass) of a plate region.

    The plate has uniform ``thickness`` along z; its moment of inertia about z is density * thickness * J,
    with J the polar second moment of area of the region about its centroid (exact: the z extent does not
    enter).
    """
    props = section_properties(outline, holes)
    return (density * thickness * props.area, props.centroid, density * thickness * props.polar_moment)


# ---------------------------------------------------------------------------------------------- predicates


def _segments(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return poly, np.roll(poly, -1, axis=0)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from the point ``p`` to the segments a[i]-b[i]."""
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    s = np.einsum("ij,ij->i", p - a, ab) / np.where(length2 > 0, length2, 1.0)
    s = np.clip(s, 0.0, 1.0)
    closest = a + s[:, None] * ab
    return np.hypot(*(p - closest).T)


def region_edges(outline, holes=()) -> list[tuple[np.ndarray, np.ndarray]]:
    """Boundary edges (start points, end points) of a region, oriented with the material on their left."""
    edges = [_segments(orient_ccw(outline))]
    for hole in holes:
        edges.append(_segments(orient_ccw(hole)[::-1].copy()))
    return edges


def distance_to_boundary(point, outline, holes=()) -> float:
    """Distance from ``point`` to the nearest boundary edge of the region (outline or hole)."""
    p = np.asarray(point, dtype=float)
    return float(min(_point_segment_distance(p, a, b).min() for a, b in region_edges(outline, holes)))


def _inside_polygon(p: np.ndarray, poly: np.ndarray) -> bool:
    """Even-odd ray test (no tolerance); points on the boundary may go either way."""
    x, y = p
    xi, yi = poly[:, 0], poly[:, 1]
    xj, yj = np.roll(xi, -1), np.roll(yi, -1)
    straddles = (yi > y) != (yj > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = xi + (y - yi) * (xj - xi) / (yj - yi)
    return bool(np.count_nonzero(straddles & (x < x_cross)) % 2)


def _inside_region(p: np.ndarray, outline, holes) -> bool:
    outer = _as_polygon(outline)
    return _inside_polygon(p, outer) and not any(_inside_polygon(p, _as_polygon(h)) for h in holes)


def locate(point, outline, holes=(), tol: float = 0.0) -> str:
    """Where ``point`` is: ``"inside"`` the region, on its ``"boundary"`` (within ``tol``) or ``"outside"``.

    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> locate([0.5, 0.5], square), locate([1.0, 0.3], square, tol=1e-9), locate([2, 0], square)
    ('inside', 'boundary', 'outside')
    """
    p = np.asarray(point, dtype=float)
    if distance_to_boundary(p, outline, holes) <= tol:
        return "boundary"
    return "inside" if _inside_region(p, outline, holes) else "outside"


def _distances_to_edges(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (k,) from points (k, 2) to the nearest of the segments a[i]-b[i]."""
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    rel = points[:, None, :] - a[None, :, :]
    s = np.clip(np.einsum("kij,ij->ki", rel, ab) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    gap = rel - s[:, :, None] * ab[None, :, :]
    return np.sqrt(np.einsum("kij,kij->ki", gap, gap)).min(axis=1)


def _inside_many(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    x, y = points[:, 0:1], points[:, 1:2]
    xi, yi = poly[:, 0], poly[:, 1]
    xj, yj = np.roll(xi, -1), np.roll(yi, -1)
    straddles = (yi > y) != (yj > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = xi + (y - yi) * (xj - xi) / (yj - yi)
    return (np.count_nonzero(straddles & (x < x_cross), axis=1) % 2).astype(bool)


def segment_in_region(a, b, outline, holes=(), tol: float = 0.0, samples: int = 65) -> bool:
    """True if the segment a-b lies in the closed region (inside or on its boundary, within ``tol``).

    The segment is sampled at ``samples`` evenly spaced points (a slot narrower than the sample spacing could
    escape; end faces of hinges are checked this way, where that cannot matter).

    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> segment_in_region([1, 0.2], [1, 0.8], square), segment_in_region([1, 0.2], [1.5, 0.8], square)
    (True, False)
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    points = a + np.linspace(0.0, 1.0, samples)[:, None] * (b - a)
    outer = _as_polygon(outline)
    polys = [outer, *(_as_polygon(h) for h in holes)]
    starts = np.concatenate(polys)
    ends = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
    on_boundary = _distances_to_edges(points, starts, ends) <= tol
    inside = _inside_many(points, outer)
    for hole in polys[1:]:
        inside &= ~_inside_many(points, hole)
    return bool(np.all(on_boundary | inside))


def _unit_normal(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    return np.array([-d[1], d[0]]) / np.hypot(*d)


def _crossing_params(a, b, p, q, tol: float) -> list[float]:
    """Parameters s in [0, 1] along a-b where it meets the segment p-q (ends of a collinear overlap too)."""
    d, e = b - a, q - p
    length = np.hypot(*d)
    if length == 0:
        return []
    denom = d[0] * e[1] - d[1] * e[0]
    w = p - a
    if abs(denom) <= 1e-14 * length * max(np.hypot(*e), 1e-300):
        # Parallel: meet only if collinear (p within tol of the line a-b).
        if abs(d[0] * w[1] - d[1] * w[0]) / length > tol:
            return []
        s_p = float(np.dot(p - a, d) / length**2)
        s_q = float(np.dot(q - a, d) / length**2)
        lo, hi = max(0.0, min(s_p, s_q)), min(1.0, max(s_p, s_q))
        return [lo, hi] if hi >= lo else []
    s = (w[0] * e[1] - w[1] * e[0]) / denom
    u = (w[0] * d[1] - w[1] * d[0]) / denom
    e_len = np.hypot(*e)
    if -tol / length <= s <= 1 + tol / length and -tol / e_len <= u <= 1 + tol / e_len:
        return [float(min(max(s, 0.0), 1.0))]
    return []


def boundaries_meet(poly_a, poly_b, tol: float) -> bool:
    """True if an edge of one polygon crosses or touches (within ``tol``) an edge of the other.

    >>> boundaries_meet([[0, 0], [2, 0], [2, 2], [0, 2]], [[1, 1], [3, 1], [3, 3], [1, 3]], 1e-9)
    True
    >>> boundaries_meet([[0, 0], [4, 0], [4, 4], [0, 4]], [[1, 1], [2, 1], [2, 2], [1, 2]], 1e-9)
    False
    """
    a, b = _as_polygon(poly_a), _as_polygon(poly_b)
    if not _boxes_meet(a, b, tol):
        return False
    for p, q in zip(*_segments(a), strict=True):
        for r, s in zip(*_segments(b), strict=True):
            if _crossing_params(p, q, r, s, tol):
                return True
    return False


def polygon_problem(points, tol: float) -> str | None:
    """Why ``points`` is not a simple polygon with non-zero area, or None if it is one.

    >>> polygon_problem([[0, 0], [1, 0], [1, 1], [0, 1]], 1e-9) is None
    True
    >>> polygon_problem([[0, 0], [1, 1], [1, 0], [0, 1]], 1e-9)
    'edges 1 and 3 cross or touch (the outline must be a simple polygon)'
    """
    poly = np.asarray(points, dtype=float)
    n = len(poly)
    if n < 3:
        return f"has {n} vertices, needs at least 3"
    start, end = _segments(poly)
    lengths = np.hypot(*(end - start).T)
    for i in np.flatnonzero(lengths <= tol):
        return f"vertices {i + 1} and {(i + 1) % n + 1} coincide"
    direction = (poly[1] - poly[0]) / lengths[0]
    offsets = (poly - poly[0]) @ np.array([-direction[1], direction[0]])
    if np.all(np.abs(offsets) <= tol):
        return "has zero area (its vertices are collinear)"
    for i in range(n):
        # Consecutive edges folding back on each other make a zero-width spike.
        d0, d1 = end[i] - start[i], end[(i + 1) % n] - start[(i + 1) % n]
        if abs(d0[0] * d1[1] - d0[1] * d1[0]) <= tol * (lengths[i] + lengths[(i + 1) % n]) * 1e-3 \
                and np.dot(d0, d1) < 0:
            return f"folds back on itself at vertex {(i + 1) % n + 1}"
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # adjacent through the closing vertex
            if _crossing_params(start[i], end[i], start[j], end[j], tol):
                return f"edges {i + 1} and {j + 1} cross or touch (the outline must be a simple polygon)"
    if abs(signed_area(poly)) <= tol * float(np.ptp(poly, axis=0).max()):
        return "has zero area"
    return None


def _probes(outline, holes, splitters: list[np.ndarray], eps: float):
    """Points eps inside the region next to every piece of its boundary (pieces cut at the splitters)."""
    for start, end in region_edges(outline, holes):
        for a, b in zip(start, end, strict=True):
            length = np.hypot(*(b - a))
            cuts = {0.0, 1.0}
            for points in splitters:
                ps, qs = _segments(points)
                for p, q in zip(ps, qs, strict=True):
                    cuts.update(_crossing_params(a, b, p, q, 0.0))
            params = sorted(cuts)
            normal = _unit_normal(a, b)
            for s0, s1 in itertools.pairwise(params):
                if (s1 - s0) * length > 2 * eps:
                    yield a + 0.5 * (s0 + s1) * (b - a) + eps * normal


def _boxes_meet(poly_a, poly_b, margin: float) -> bool:
    """Do the bounding boxes of two polygons, grown by ``margin``, intersect (with area if margin < 0)?"""
    a, b = _as_polygon(poly_a), _as_polygon(poly_b)
    lo = np.maximum(a.min(axis=0), b.min(axis=0))
    hi = np.minimum(a.max(axis=0), b.max(axis=0))
    return bool(np.all(hi - lo > -2 * margin))


def regions_overlap(region_a, region_b, tol: float) -> bool:
    """True if the interiors of two regions ``(outline, holes)`` overlap by more than ``tol``.

    Regions that only share boundary (abutting along an edge or at a vertex) do not overlap.

    >>> unit = ([[0, 0], [1, 0], [1, 1], [0, 1]], ())
    >>> right = ([[1, 0], [2, 0], [2, 1], [1, 1]], ())
    >>> shifted = ([[0.5, 0.5], [2, 0.5], [2, 2], [0.5, 2]], ())
    >>> regions_overlap(unit, right, 1e-9), regions_overlap(unit, shifted, 1e-9)
    (False, True)
    >>> regions_overlap(unit, unit, 1e-9)
    True
    """
    def polygons(region):
        outline, holes = region
        return [_as_polygon(outline), *(_as_polygon(h) for h in holes)]

    if not _boxes_meet(region_a[0], region_b[0], -tol):
        return False

    for (outline, holes), other in ((region_a, region_b), (region_b, region_a)):
        o_outline, o_holes = other
        for probe in _probes(outline, holes, polygons(other), tol):
            if (_inside_region(probe, o_outline, o_holes)
                    and distance_to_boundary(probe, o_outline, o_holes) >= 0.5 * tol
                    and _inside_region(probe, outline, holes)):
                return True
    return False


def shared_boundary_length(region_a, region_b, tol: float) -> float:
    """Length of boundary that two regions ``(outline, holes)`` have in common (collinear edges within tol).

    >>> shared_boundary_length(([[0, 0], [1, 0], [1, 1], [0, 1]], ()),
    ...                        ([[1, 0.5], [2, 0.5], [2, 3], [1, 3]], ()), 1e-9)
    0.5
    """
    total = 0.0
    if not _boxes_meet(region_a[0], region_b[0], tol):
        return total
    edges_b = region_edges(*region_b)
    for start_a, end_a in region_edges(*region_a):
        for a, b in zip(start_a, end_a, strict=True):
            d = b - a
            length = np.hypot(*d)
            for start_b, end_b in edges_b:
                for p, q in zip(start_b, end_b, strict=True):
                    e = q - p
                    if abs(d[0] * e[1] - d[1] * e[0]) > 1e-9 * length * np.hypot(*e):
                        continue
                    params = _crossing_params(a, b, p, q, tol)
                    if len(params) == 2:
                        total += (params[1] - params[0]) * length
    return float(total)


# ----------------------------------------------------------------------------------------------- hinge frames


def hinge_frame_to_global(local, at, axis: float) -> np.ndarray:
    """Points in a hinge's local frame (x along the hinge axis, origin at the neck centre) to global points.

    >>> hinge_frame_to_global([[1.0, 0.0]], [0.0, 0.0], np.pi / 2).round(12)
    array([[0., 1.]])
    """
    c, s = np.cos(axis), np.sin(axis)
    local = np.atleast_2d(np.asarray(local, dtype=float))
    return np.asarray(at, dtype=float) + local @ np.array([[c, s], [-s, c]])


def hinge_rectangle(at, axis: float, length: float, height: float, shrink: float = 0.0) -> np.ndarray:
    """Corners (counter-clockwise) of the rectangle [-l/2, l/2] x [-height/2, height/2] a hinge occupies.

    ``shrink`` moves the two end faces inwards (along the axis) by that distance.
    """
    hl, hh = length / 2 - shrink, height / 2
    return hinge_frame_to_global([[-hl, -hh], [hl, -hh], [hl, hh], [-hl, hh]], at, axis)
