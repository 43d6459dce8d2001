"""Polygon mass properties and layout predicates of flexdyn.mechanism.geometry vs independent results."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexdyn.mechanism import geometry

# Shoelace sums of a few dozen terms: round-off is ~1e-15 relative; 1e-12 leaves room and still catches any
# wrong coefficient (those give errors of order 1).
RTOL = 1e-12


def rectangle(x0, y0, w, h):
    return np.array([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]], dtype=float)


def regular_polygon(n, radius, centre=(0.0, 0.0), phase=0.0):
    angles = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([radius * np.cos(angles), radius * np.sin(angles)]) + np.asarray(centre)


def ngon_closed_form(n, radius):
    """Area and polar moment about the centre of a regular n-gon: sum of n triangles (0, v_i, v_i+1),
    each with J = A/6 (|a|^2 + |b|^2 + a.b)."""
    theta = 2 * np.pi / n
    area = n * radius**2 * np.sin(theta) / 2
    polar = n * radius**4 * np.sin(theta) * (2 + np.cos(theta)) / 12
    return area, polar


def test_rectangle_closed_form():
    props = geometry.section_properties(rectangle(3.0, -2.0, 4.0, 1.5))
    assert props.area == pytest.approx(6.0, rel=RTOL)
    np.testing.assert_allclose(props.centroid, [5.0, -1.25], rtol=RTOL)
    assert props.Ixx == pytest.approx(4.0 * 1.5**3 / 12, rel=RTOL)
    assert props.Iyy == pytest.approx(1.5 * 4.0**3 / 12, rel=RTOL)
    assert props.Ixy == pytest.approx(0.0, abs=1e-12)
    assert props.polar_moment == pytest.approx(6.0 * (4.0**2 + 1.5**2) / 12, rel=RTOL)


def test_orientation_does_not_matter():
    ccw = rectangle(0, 0, 2, 1)
    a, b = geometry.section_properties(ccw), geometry.section_properties(ccw[::-1])
    assert a.area == pytest.approx(b.area, rel=RTOL)
    assert a.polar_moment == pytest.approx(b.polar_moment, rel=RTOL)


@pytest.mark.parametrize("n", [6, 17, 64])
def test_regular_polygon_exact(n):
    props = geometry.section_properties(regular_polygon(n, 2.0, centre=(10.0, -4.0), phase=0.3))
    area, polar = ngon_closed_form(n, 2.0)
    assert props.area == pytest.approx(area, rel=RTOL)
    assert props.polar_moment == pytest.approx(polar, rel=RTOL)
    np.testing.assert_allclose(props.centroid, [10.0, -4.0], rtol=RTOL)


def test_annulus_tends_to_circle():
    """An annulus drawn as 720-gons: exact n-gon values, and within the O(1/n^2) polygon error of
    pi (R^4 - r^4) / 2 (relative error of an inscribed n-gon ~ (2 pi / n)^2 / 3 ~ 2.5e-5 here)."""
    n, R, r = 720, 5.0, 3.0
    props = geometry.section_properties(regular_polygon(n, R), [regular_polygon(n, r, phase=0.1)])
    area = ngon_closed_form(n, R)[0] - ngon_closed_form(n, r)[0]
    polar = ngon_closed_form(n, R)[1] - ngon_closed_form(n, r)[1]
    assert props.area == pytest.approx(area, rel=RTOL)
    assert props.polar_moment == pytest.approx(polar, rel=RTOL)
    assert props.area == pytest.approx(np.pi * (R**2 - r**2), rel=3e-5)
    assert props.polar_moment == pytest.approx(np.pi * (R**4 - r**4) / 2, rel=3e-5)


def test_l_shape_equals_two_rectangles():
    """An L drawn as one polygon equals two rectangles combined with the parallel-axis theorem."""
    ell = np.array([[0, 0], [5, 0], [5, 1], [1, 1], [1, 4], [0, 4]], dtype=float)
    parts = [geometry.section_properties(rectangle(0, 0, 5, 1)),
             geometry.section_properties(rectangle(0, 1, 1, 3))]
    area = sum(p.area for p in parts)
    centroid = sum(p.area * p.centroid for p in parts) / area
    polar = sum(p.polar_moment + p.area * np.sum((p.centroid - centroid) ** 2) for p in parts)
    props = geometry.section_properties(ell)
    assert props.area == pytest.approx(area, rel=RTOL)
    np.testing.assert_allclose(props.centroid, centroid, rtol=RTOL)
    assert props.polar_moment == pytest.approx(polar, rel=RTOL)


def test_plate_with_offset_holes():
    """A plate with two square holes: outline minus holes by the parallel-axis theorem."""
    outline = rectangle(0, 0, 10, 6)
    holes = [rectangle(1, 1, 2, 2), rectangle(6, 2, 3, 3)]
    parts = [(1.0, geometry.section_properties(outline))]
    parts += [(-1.0, geometry.section_properties(h)) for h in holes]
    area = sum(s * p.area for s, p in parts)
    centroid = sum(s * p.area * p.centroid for s, p in parts) / area
    polar = sum(s * (p.polar_moment + p.area * np.sum((p.centroid - centroid) ** 2)) for s, p in parts)
    props = geometry.section_properties(outline, [h[::-1] for h in holes])  # holes clockwise: same result
    assert props.area == pytest.approx(area, rel=RTOL)
    np.testing.assert_allclose(props.centroid, centroid, rtol=RTOL)
    assert props.polar_moment == pytest.approx(polar, rel=RTOL)


def test_mass_properties_scale_with_thickness_and_density():
    mass, centroid, inertia = geometry.mass_properties(rectangle(0, 0, 0.06, 0.01), (), 0.01, 7850.0)
    assert mass == pytest.approx(7850 * 0.06 * 0.01 * 0.01, rel=RTOL)
    assert inertia == pytest.approx(mass * (0.06**2 + 0.01**2) / 12, rel=RTOL)
    np.testing.assert_allclose(centroid, [0.03, 0.005], rtol=RTOL)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.5, 3.0), min_size=3, max_size=24), st.floats(-np.pi, np.pi),
       st.tuples(st.floats(-50, 50), st.floats(-50, 50)))
def test_star_polygon_against_triangle_fan(radii, angle, shift):
    """A random star-shaped polygon: Green's theorem against a fan of triangles from the star centre
    (each triangle's area, centroid and polar moment in closed form), and invariance under a rigid motion."""
    n = len(radii)
    angles = 2 * np.pi * np.arange(n) / n
    poly = np.column_stack([np.cos(angles), np.sin(angles)]) * np.asarray(radii)[:, None]
    a, b = poly, np.roll(poly, -1, axis=0)
    tri_area = 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    tri_centroid = (a + b) / 3
    tri_polar_origin = tri_area / 6 * (np.sum(a * a, 1) + np.sum(b * b, 1) + np.sum(a * b, 1))
    area = tri_area.sum()
    centroid = (tri_area[:, None] * tri_centroid).sum(0) / area
    polar = tri_polar_origin.sum() - area * np.sum(centroid**2)

    c, s = math.cos(angle), math.sin(angle)
    moved = poly @ np.array([[c, s], [-s, c]]) + np.asarray(shift)
    props = geometry.section_properties(moved)
    assert props.area == pytest.approx(area, rel=1e-10)
    assert props.polar_moment == pytest.approx(polar, rel=1e-9)
    np.testing.assert_allclose(props.centroid, centroid @ np.array([[c, s], [-s, c]]) + shift, atol=1e-9)


# ---------------------------------------------------------------------------------------- predicates


@pytest.mark.parametrize("poly, words", [
    ([[0, 0], [1, 0]], "needs at least 3"),
    ([[0, 0], [1, 0], [1, 0], [0, 1]], "coincide"),
    ([[0, 0], [2, 0], [2, 2], [0, 2], [1, -1]], "cross or touch"),       # bow through the bottom edge
    ([[0, 0], [1, 1], [1, 0], [0, 1]], "cross or touch"),                # bow tie
    ([[0, 0], [2, 0], [1, 0], [1, 1]], "folds back"),                    # spike along the bottom
    ([[0, 0], [1, 0], [2, 0]], "zero area"),
])
def test_polygon_problems(poly, words):
    assert words in geometry.polygon_problem(poly, 1e-9)


def test_simple_polygons_pass():
    assert geometry.polygon_problem(regular_polygon(40, 1.0), 1e-9) is None
    assert geometry.polygon_problem([[0, 0], [5, 0], [5, 1], [1, 1], [1, 4], [0, 4]], 1e-9) is None


def test_locate_with_holes():
    outline, holes = rectangle(0, 0, 4, 4), [rectangle(1, 1, 2, 2)]
    assert geometry.locate([0.5, 0.5], outline, holes) == "inside"
    assert geometry.locate([2, 2], outline, holes) == "outside"            # in the hole
    assert geometry.locate([1, 2], outline, holes, tol=1e-12) == "boundary"  # on the hole's edge
    assert geometry.locate([4 + 1e-7, 2], outline, holes, tol=1e-6) == "boundary"
    assert geometry.locate([4 + 1e-5, 2], outline, holes, tol=1e-6) == "outside"


UNIT = (rectangle(0, 0, 1, 1), ())


@pytest.mark.parametrize("other, overlap", [
    ((rectangle(1, 0, 1, 1), ()), False),                  # abutting along an edge
    ((rectangle(1, 1, 1, 1), ()), False),                  # touching at a corner
    ((rectangle(1 + 1e-3, 0, 1, 1), ()), False),           # a gap
    ((rectangle(1 - 1e-7, 0, 1, 1), ()), False),           # overlap shallower than the tolerance 1e-6
    ((rectangle(0.9, 0.2, 1, 0.5), ()), True),             # partial overlap
    ((rectangle(0.25, 0.25, 0.5, 0.5), ()), True),         # contained, boundaries never cross
    ((rectangle(-1, -1, 3, 3), ()), True),                 # containing
    (UNIT, True),                                          # identical
    ((rectangle(-1, -1, 3, 3), (rectangle(-0.5, -0.5, 2, 2),)), False),  # sitting in a hole
    ((rectangle(-1, -1, 3, 3), (rectangle(0.2, 0.2, 0.5, 0.5),)), True),  # hole smaller than the square
])
def test_regions_overlap(other, overlap):
    assert geometry.regions_overlap(UNIT, other, 1e-6) is overlap
    assert geometry.regions_overlap(other, UNIT, 1e-6) is overlap


def test_shared_boundary_length():
    assert geometry.shared_boundary_length(UNIT, (rectangle(1, 0.25, 1, 2), ()), 1e-9) == pytest.approx(0.75)
    assert geometry.shared_boundary_length(UNIT, (rectangle(1, 1, 1, 1), ()), 1e-9) == pytest.approx(0.0)
    assert geometry.shared_boundary_length(UNIT, (rectangle(2, 0, 1, 1), ()), 1e-9) == 0.0


def test_segment_in_region():
    square = rectangle(0, 0, 1, 1)
    assert geometry.segment_in_region([0, 0], [0, 1], square, tol=1e-9)          # an edge
    assert geometry.segment_in_region([0.2, 0.5], [0.8, 0.5], square, tol=1e-9)  # inside
    assert not geometry.segment_in_region([0.5, 0.5], [1.5, 0.5], square, tol=1e-9)
    notched = np.array([[0, 0], [1, 0], [1, 1], [0.6, 1], [0.5, 0.5], [0.4, 1], [0, 1]], dtype=float)
    assert not geometry.segment_in_region([0.1, 0.9], [0.9, 0.9], notched, tol=1e-9)  # crosses the notch


def test_hinge_rectangle_frame():
    rect = geometry.hinge_rectangle([1.0, 2.0], np.pi / 2, length=0.4, height=0.2)
    np.testing.assert_allclose(rect.min(axis=0), [0.9, 1.8], atol=1e-15)
    np.testing.assert_allclose(rect.max(axis=0), [1.1, 2.2], atol=1e-15)
    assert geometry.signed_area(rect) == pytest.approx(0.08)


box = st.tuples(st.integers(0, 8), st.integers(0, 8), st.integers(1, 5), st.integers(1, 5))


@settings(max_examples=60, deadline=None)
@given(box, box, st.floats(0.0, 2 * np.pi))
def test_rectangles_overlap_and_share_like_intervals(a, b, angle):
    """Two rectangles on an integer grid, turned together by a random angle: they overlap iff both interval
    pairs overlap with positive length (depths are 0 or >= 1, so a tolerance 1e-6 cannot blur the answer); if
    they do not overlap, their shared boundary is the overlap of the touching sides."""
    (ax, ay, aw, ah), (bx, by, bw, bh) = a, b
    dx = min(ax + aw, bx + bw) - max(ax, bx)
    dy = min(ay + ah, by + bh) - max(ay, by)
    c, s = math.cos(angle), math.sin(angle)
    turn = np.array([[c, s], [-s, c]])
    ra, rb = rectangle(ax, ay, aw, ah) @ turn, rectangle(bx, by, bw, bh) @ turn
    overlap = dx > 0 and dy > 0
    assert geometry.regions_overlap((ra, ()), (rb, ()), 1e-6) is overlap
    if overlap:
        return
    shared = 0.0
    if dx == 0 and dy > 0:
        shared = dy
    elif dy == 0 and dx > 0:
        shared = dx
    assert geometry.shared_boundary_length((ra, ()), (rb, ()), 1e-6) == pytest.approx(shared, abs=1e-9)


# ------------------------------------------------------------------ against brute-force references (shapely)
#
# The predicates ask GEOS (shapely) for distances, point in polygon and overlays; the references below are
# plain Python over every pair of edges. Random polygons have integer vertices in [0, 6]: a distance between
# two of their edges, or from a vertex or a sample point (coordinates k / 64) to an edge, is 0 or at least
# 1 / (64 * 6 sqrt 2) > 1e-3, so the tolerances used (1e-9, 1e-6, 0.1 for vertices) never meet a
# round-off tie, and a positive overlap area is at least 1 / (2 * 72^2) > 1e-5.


def ref_point_segment(p, a, b):
    ab = (b[0] - a[0], b[1] - a[1])
    length2 = ab[0] ** 2 + ab[1] ** 2
    s = 0.0 if length2 == 0 else ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / length2
    s = min(max(s, 0.0), 1.0)
    return math.hypot(p[0] - a[0] - s * ab[0], p[1] - a[1] - s * ab[1])


def ref_orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def ref_segment_distance(a, b, c, d):
    """0 if the segments a-b and c-d cross or touch (orientation signs), else the least end-to-segment
    distance."""
    o1, o2, o3, o4 = ref_orient(a, b, c), ref_orient(a, b, d), ref_orient(c, d, a), ref_orient(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return 0.0
    return min(ref_point_segment(c, a, b), ref_point_segment(d, a, b), ref_point_segment(a, c, d),
               ref_point_segment(b, c, d))


def ref_edges(poly):
    poly = [tuple(map(float, p)) for p in poly]
    return list(zip(poly, poly[1:] + poly[:1], strict=True))


def ref_polygon_problem(poly, tol):
    """The rules of geometry.polygon_problem, scanning every pair of edges in order."""
    n = len(poly)
    if n < 3:
        return f"has {n} vertices, needs at least 3"
    edges = ref_edges(poly)
    lengths = [math.dist(a, b) for a, b in edges]
    for i, length in enumerate(lengths):
        if length <= tol:
            return f"vertices {i + 1} and {(i + 1) % n + 1} coincide"
    a, b = edges[0]
    if all(abs(ref_orient(a, b, p)) / lengths[0] <= tol for p in poly):
        return "has zero area (its vertices are collinear)"
    for i in range(n):
        (p, q), (r, s) = edges[i], edges[(i + 1) % n]
        d0, d1 = (q[0] - p[0], q[1] - p[1]), (s[0] - r[0], s[1] - r[1])
        if (abs(d0[0] * d1[1] - d0[1] * d1[0]) <= tol * (lengths[i] + lengths[(i + 1) % n]) * 1e-3
                and d0[0] * d1[0] + d0[1] * d1[1] < 0):
            return f"folds back on itself at vertex {(i + 1) % n + 1}"
        for j in range(i + 2, n - (i == 0)):
            if ref_segment_distance(*edges[i], *edges[j]) <= tol:
                return f"edges {i + 1} and {j + 1} cross or touch (the outline must be a simple polygon)"
    area = 0.5 * sum(p[0] * q[1] - q[0] * p[1] for p, q in edges)
    if abs(area) <= tol * float(np.ptp(np.asarray(poly, dtype=float), axis=0).max()):
        return "has zero area"
    return None


def ref_boundary_distance(p, rings):
    return min(ref_point_segment(p, a, b) for ring in rings for a, b in ref_edges(ring))


def ref_even_odd(p, ring):
    inside = False
    for a, b in ref_edges(ring):
        if (a[1] > p[1]) != (b[1] > p[1]) and p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]):
            inside = not inside
    return inside


def ref_locate(p, outline, holes, tol):
    if ref_boundary_distance(p, [outline, *holes]) <= tol:
        return "boundary"
    inside = ref_even_odd(p, outline) and not any(ref_even_odd(p, h) for h in holes)
    return "inside" if inside else "outside"


def ref_clip_area(subject, convex):
    """Area of a simple polygon clipped by a counter-clockwise convex one (Sutherland-Hodgman)."""
    out = [tuple(map(float, p)) for p in geometry.orient_ccw(subject)]
    for a, b in ref_edges(convex):
        points, out = out, []
        for p, q in zip(points, points[1:] + points[:1], strict=True):
            sp, sq = ref_orient(a, b, p), ref_orient(a, b, q)
            if sp >= 0:
                out.append(p)
            if (sp >= 0) != (sq >= 0):
                t = sp / (sp - sq)
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        if not out:
            return 0.0
    return 0.5 * sum(p[0] * q[1] - q[0] * p[1] for p, q in ref_edges(out))


def ref_shared_length(poly_a, poly_b, tol):
    """Length of poly_a's boundary lying on poly_b's boundary: each edge of a cut at the projections of b's
    vertices, each piece tested at its midpoint."""
    total = 0.0
    for a, b in ref_edges(poly_a):
        d = (b[0] - a[0], b[1] - a[1])
        length2 = d[0] ** 2 + d[1] ** 2
        cuts = sorted({0.0, 1.0} | {min(max(((v[0] - a[0]) * d[0] + (v[1] - a[1]) * d[1]) / length2, 0.0), 1.0)
                                    for v in map(tuple, poly_b)})
        for s0, s1 in itertools.pairwise(cuts):
            mid = (a[0] + 0.5 * (s0 + s1) * d[0], a[1] + 0.5 * (s0 + s1) * d[1])
            if ref_boundary_distance(mid, [poly_b]) <= tol:
                total += (s1 - s0) * math.sqrt(length2)
    return total


grid_point = st.tuples(st.integers(0, 6), st.integers(0, 6))
any_polygon = st.lists(grid_point, min_size=3, max_size=8)


def star(points):
    """Distinct points sorted by angle about their mean: a polygon that is often simple."""
    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    centre = pts.mean(axis=0)
    return pts[np.argsort(np.arctan2(*(pts - centre).T[::-1]))]


simple_polygon = st.lists(grid_point, min_size=3, max_size=7).map(star).filter(
    lambda p: len(p) >= 3 and ref_polygon_problem(p.tolist(), 0.1) is None)


def convex(points):
    from scipy.spatial import ConvexHull

    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    return pts[ConvexHull(pts).vertices]   # counter-clockwise in 2-D


convex_polygon = st.lists(grid_point, min_size=3, max_size=8).filter(
    lambda p: abs(geometry.signed_area(np.unique(np.asarray(p, dtype=float), axis=0)[:3])) > 0
    or np.linalg.matrix_rank(np.asarray(p, dtype=float) - p[0]) == 2).map(convex)


@settings(max_examples=300, deadline=None)
@given(any_polygon, st.sampled_from([1e-9, 0.1]))
def test_polygon_problem_equals_pairwise_scan(poly, tol):
    assert geometry.polygon_problem(poly, tol) == ref_polygon_problem(poly, tol)


@settings(max_examples=150, deadline=None)
@given(any_polygon, any_polygon, st.sampled_from([1e-9, 0.1]))
def test_boundaries_meet_equals_pairwise_scan(a, b, tol):
    expected = any(ref_segment_distance(*e, *f) <= tol for e in ref_edges(a) for f in ref_edges(b))
    assert geometry.boundaries_meet(a, b, tol) is expected


@settings(max_examples=100, deadline=None)
@given(simple_polygon, st.lists(simple_polygon, max_size=2),
       st.lists(st.tuples(st.integers(-2, 14), st.integers(-2, 14)), min_size=1, max_size=10))
def test_locate_equals_even_odd_and_distances(poly, holes, halves):
    """Points on a half-integer grid against any outline and holes (inside: in the outline, in no hole)."""
    for point in (np.asarray(halves, dtype=float) / 2):
        assert geometry.locate(point, poly, holes, tol=1e-9) == ref_locate(point, poly, holes, 1e-9)
        assert geometry.distance_to_boundary(point, poly, holes) == pytest.approx(
            ref_boundary_distance(point, [poly, *holes]), rel=1e-12, abs=1e-15)


@settings(max_examples=100, deadline=None)
@given(simple_polygon, grid_point, grid_point)
def test_segment_in_region_equals_sampled_reference(poly, a, b):
    samples = np.asarray(a, dtype=float) + np.linspace(0, 1, 65)[:, None] * (np.subtract(b, a))
    expected = all(ref_locate(p, poly, [], 1e-9) != "outside" for p in samples)
    assert geometry.segment_in_region(a, b, poly, tol=1e-9) is expected


@settings(max_examples=150, deadline=None)
@given(simple_polygon, convex_polygon)
def test_overlap_and_shared_boundary_equal_clipping(a, b):
    """Overlap iff the Sutherland-Hodgman intersection has area; shared boundary by cutting and probing."""
    overlap = ref_clip_area(a, b) > 1e-9
    assert geometry.regions_overlap((a, ()), (b, ()), 1e-6) is overlap
    assert geometry.regions_overlap((b, ()), (a, ()), 1e-6) is overlap
    if not overlap:
        shared = ref_shared_length(a, b, 1e-9)
        assert geometry.shared_boundary_length((a, ()), (b, ()), 1e-6) == pytest.approx(shared, abs=1e-9)
        assert geometry.shared_boundary_length((b, ()), (a, ()), 1e-6) == pytest.approx(shared, abs=1e-9)


def mm(p):
    return f"[{p[0]:.6g}, {p[1]:.6g}] mm"


@pytest.mark.parametrize("poly, message", [
    # bow tie: the two diagonals cross at the centre
    ([[0, 0], [2, 2], [2, 0], [0, 2]], "edges 1 and 3 cross or touch at [1, 1] mm"),
    # far from the origin: the place is given in the caller's coordinates
    ([[1000, 500], [1002, 502], [1002, 500], [1000, 502]], "edges 1 and 3 cross or touch at [1001, 501] mm"),
    # figure eight: vertices 3 and 6 coincide, edges 2 and 5 touch there
    ([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 1]], "edges 2 and 5 cross or touch at [1, 1] mm"),
    # a vertex on an edge
    ([[0, 0], [4, 0], [4, 3], [2, 0], [0, 3]], "edges 1 and 3 cross or touch at [2, 0] mm"),
    # collinear overlapping edges: edge 5 runs back along edge 1 (edge 4 already touches it at [2, 0])
    ([[0, 0], [4, 0], [4, 2], [2, 2], [2, 0], [1, 0], [1, 3], [0, 3]], "edges 1 and 4 cross or touch at [2, 0] mm"),
    # folds back at vertex 3 before any crossing
    ([[0, 0], [2, 0], [1, 0], [1, 1]], "folds back on itself at vertex 2 ([2, 0] mm)"),
    ([[0, 0], [1, 0], [1, 0], [0, 1]], "vertices 2 and 3 coincide at [1, 0] mm"),
])
def test_polygon_problem_says_where(poly, message):
    assert geometry.polygon_problem(poly, 1e-9, point_format=mm).startswith(message)
    assert geometry.polygon_problem(poly, 1e-9) == ref_polygon_problem(poly, 1e-9)


def test_near_touching_vertex_uses_the_tolerance():
    """A vertex 5e-7 from a non-neighbouring edge touches it within 1e-6, not within 1e-7; 2e-6 away it is
    clear of both."""
    near = [[0, 0], [4, 0], [4, 3], [2, 5e-7], [0, 3]]
    assert "edges 1 and 3 cross or touch" in geometry.polygon_problem(near, 1e-6)
    assert geometry.polygon_problem(near, 1e-7) is None
    assert geometry.polygon_problem([[0, 0], [4, 0], [4, 3], [2, 2e-6], [0, 3]], 1e-6) is None


@pytest.mark.parametrize("poly, tol, words", [
    ([[0, 0], [1, 0], [0.5, 1e-10]], 1e-9, "has zero area (its vertices are collinear)"),
    ([[0, 0], [1, 0], [2, 1.5e-9]], 1e-9, "has zero area"),       # off the line by more than tol, no area
    ([[0, 0], [1, 0], [0.5, 1e-8]], 1e-9, None),                   # a sliver, but a polygon
    ([[0, 0], [1, 0], [1, 3e-9], [0.5, 1.5e-9], [0, 3e-9]], 1e-9, None),
    ([[0, 0], [1, 0], [1, 3e-9], [0.5, 0.5e-9], [0, 3e-9]], 1e-9, "edges 1 and 3 cross or touch"),  # vertex 4
])
def test_slivers(poly, tol, words):
    problem = geometry.polygon_problem(poly, tol)
    assert problem == ref_polygon_problem(poly, tol)
    assert (problem is None) if words is None else words in problem


@pytest.mark.parametrize("depth, overlap", [(0.5e-6, False), (0.9e-6, False), (1.1e-6, True), (3e-6, True)])
def test_sliver_overlap_depth(depth, overlap):
    """A strip of common area `depth` wide overlaps by more than tol = 1e-6 iff it is more than 1e-6 wide."""
    a = (rectangle(0, 0, 1, 1), ())
    b = (rectangle(1 - depth, 0.3, 1, 0.4), ())
    assert geometry.regions_overlap(a, b, 1e-6) is overlap


def test_shared_boundary_of_one_edge_against_many():
    """One long edge against a 1000-edge polyline along it: their common length is exact."""
    n = 1000
    x = np.linspace(1.0, 3.0, n)
    comb = np.vstack([np.column_stack([x, np.zeros(n)]), [[3.0, -1.0], [1.0, -1.0]]])[::-1]
    assert geometry.regions_overlap((rectangle(0, 0, 4, 1), ()), (comb, ()), 1e-9) is False
    assert geometry.shared_boundary_length((rectangle(0, 0, 4, 1), ()), (comb, ()), 1e-9) == pytest.approx(
        2.0, rel=1e-12)
    assert geometry.boundaries_meet(rectangle(0, 0, 4, 1), comb, 1e-9)


def test_kept_geometry_follows_changes_in_place():
    """Large regions' geometries are kept between calls; changing the array in place must not give stale
    answers."""
    outline = regular_polygon(500, 1.0)
    assert geometry.locate([1.5, 0.0], outline) == "outside"
    outline *= 2.0
    assert geometry.locate([1.5, 0.0], outline) == "inside"
    outline[:] = regular_polygon(500, 1.0, centre=(10.0, 0.0))
    assert geometry.locate([1.5, 0.0], outline) == "outside"
    assert geometry.locate([10.0, 0.0], outline) == "inside"


def test_large_annulus_mass_properties_exact():
    """10^4-gon minus a 10^4-gon hole: the exact n-gon closed forms to round-off (sums of 2 10^4 terms)."""
    n = 10_000
    props = geometry.section_properties(regular_polygon(n, 5.0), [regular_polygon(n, 3.0, phase=0.1)])
    assert props.area == pytest.approx(ngon_closed_form(n, 5.0)[0] - ngon_closed_form(n, 3.0)[0], rel=1e-11)
    assert props.polar_moment == pytest.approx(ngon_closed_form(n, 5.0)[1] - ngon_closed_form(n, 3.0)[1],
                                               rel=1e-11)


def big_mechanism(n):
    """A ground block with an n-vertex wavy back edge and an n-segment circular hole, and a plain lever."""
    t = np.linspace(0.0, 1.0, n - 2)[1:-1]
    back = np.column_stack([-24.7 + 0.5 * np.sin(40 * np.pi * t), 15 - 30 * t])
    ground = np.vstack([[[-24.7, -15], [-4.7, -15], [-4.7, 15], [-24.7, 15]], back]).round(9)
    points = ", ".join(f"[{float(x)!r}, {float(y)!r}]" for x, y in ground)
    text = f"""name = "big"
length_unit = "mm"
material = "AISI 1045"
[plate]
thickness = "10 mm"
[[body]]
name = "ground"
fixed = true
outline = [{points}]
holes = [{{ center = [-15, 0], radius = 3, segments = {n} }}]
[[body]]
name = "lever"
outline = [[4.7, -5], [64.7, -5], [64.7, 5], [4.7, 5]]
[[hinge]]
name = "H1"
between = ["ground", "lever"]
at = [0, 0]
profile = {{ type = "circular", R = "4.7 mm", t = "0.6 mm" }}
[[port]]
name = "tip"
body = "lever"
at = [64.7, 0]
direction = [0, 1]
"""
    return text, ground


def test_ten_thousand_vertices_check_fast(tmp_path, capsys):
    """`flexdyn check` of a 10^4-vertex outline with a 10^4-segment hole: valid, the ground's mass is the
    area by GEOS (an independent shoelace) minus the hole's (an n-gon of the circle's area), and it takes far less than
    the pairwise tests did (minutes). 10 s is a generous bound for a loaded machine; bench/geometry.py
    prints the time."""
    import time

    from shapely import Polygon

    from flexdyn.cli import main
    from flexdyn.mechanism import load

    n = 10_000
    text, ground = big_mechanism(n)
    path = tmp_path / "big.toml"
    path.write_text(text)
    start = time.perf_counter()
    assert main(["check", str(path)]) == 0
    elapsed = time.perf_counter() - start
    assert "valid" in capsys.readouterr().out
    assert elapsed < 10.0
    mech = load(path)
    area = Polygon(ground * 1e-3).area - np.pi * 3e-3**2
    assert mech.body("ground").mass == pytest.approx(7850 * 0.01 * area, rel=1e-9)
