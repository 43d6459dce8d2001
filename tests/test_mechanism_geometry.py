"""Polygon mass properties and layout predicates of flexdyn.mechanism.geometry vs independent results."""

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
