"""Time of the polygon checks of a mechanism description: the old pairwise scan against the shapely (GEOS) one.

Run:  .venv/bin/python bench/geometry.py          (about 5 minutes on 2 cores; --quick: about 1 minute)

Two tables, each entry the median of 5 runs, wall-clock and CPU time (CPU below wall means the machine is
shared):

1. ``polygon_problem`` (simple polygon, tolerance 1e-6 m) on a wavy star of n vertices, n = 10^2 .. 10^5, by
   the pairwise scan flexdyn used before (every pair of edges in Python, copied below; run for n <= 2000 only,
   --old-max to change) and by flexdyn.mechanism.geometry (an R-tree of the edges queried for pairs within the
   tolerance), with ``section_properties`` of the same polygon (Green's theorem, vectorised) for scale. The
   star's radius grows with n so that its edges stay 20 um long, well above the tolerance.
2. ``flexdyn check FILE`` in this process (TOML reading, schema, mass properties, every rule of validation) on
   a ground block whose outline has n vertices (its back a half circle large enough to keep vertices
   10 um apart) with a circular hole of min(n, 10^4) segments (the most a file may ask for), and a
   lever on one hinge. The target is under a second for n = 10^4.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from flexdyn.cli import main
from flexdyn.mechanism import geometry

TOL = 1e-6
RUNS = 5


# ------------------------------------------------------------------ the pairwise scan used before (reference)


def _old_crossing_params(a, b, p, q, tol: float) -> list[float]:
    d, e = b - a, q - p
    length = np.hypot(*d)
    if length == 0:
        return []
    denom = d[0] * e[1] - d[1] * e[0]
    w = p - a
    if abs(denom) <= 1e-14 * length * max(np.hypot(*e), 1e-300):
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


def old_polygon_problem(points, tol: float) -> str | None:
    """flexdyn's polygon_problem before shapely: every pair of edges in Python, O(n^2)."""
    poly = np.asarray(points, dtype=float)
    n = len(poly)
    if n < 3:
        return f"has {n} vertices, needs at least 3"
    start, end = poly, np.roll(poly, -1, axis=0)
    lengths = np.hypot(*(end - start).T)
    for i in np.flatnonzero(lengths <= tol):
        return f"vertices {i + 1} and {(i + 1) % n + 1} coincide"
    direction = (poly[1] - poly[0]) / lengths[0]
    offsets = (poly - poly[0]) @ np.array([-direction[1], direction[0]])
    if np.all(np.abs(offsets) <= tol):
        return "has zero area (its vertices are collinear)"
    for i in range(n):
        d0, d1 = end[i] - start[i], end[(i + 1) % n] - start[(i + 1) % n]
        if abs(d0[0] * d1[1] - d0[1] * d1[0]) <= tol * (lengths[i] + lengths[(i + 1) % n]) * 1e-3 \
                and np.dot(d0, d1) < 0:
            return f"folds back on itself at vertex {(i + 1) % n + 1}"
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if _old_crossing_params(start[i], end[i], start[j], end[j], tol):
                return f"edges {i + 1} and {j + 1} cross or touch (the outline must be a simple polygon)"
    if abs(geometry.signed_area(poly)) <= tol * float(np.ptp(poly, axis=0).max()):
        return "has zero area"
    return None


# ---------------------------------------------------------------------------------------------- inputs


def wavy_star(n: int) -> np.ndarray:
    """n vertices on r = R (1 + 0.1 sin 20 theta), m, with R such that edges are about 20 um long."""
    radius = max(3e-3, n * 20e-6 / (2 * np.pi))
    theta = 2 * np.pi * np.arange(n) / n
    r = radius * (1 + 0.1 * np.sin(20 * theta))
    return np.column_stack([r * np.cos(theta), r * np.sin(theta)])


def big_mechanism(n: int) -> str:
    """A ground block (outline of n vertices, a hole of min(n, 10^4) segments) and a lever, mm."""
    radius = max(20.0, n * 0.01 / np.pi * 1.5)
    angle = np.linspace(np.pi / 2, 3 * np.pi / 2, n - 1)[1:]
    back = np.column_stack([-4.7 + radius * np.cos(angle), radius * np.sin(angle)])
    ground = np.vstack([[[-4.7, -15], [-4.7, 15]], back])
    points = ", ".join(f"[{x:.12g}, {y:.12g}]" for x, y in ground)
    return f"""name = "big"
length_unit = "mm"
material = "AISI 1045"
[plate]
thickness = "10 mm"
[[body]]
name = "ground"
fixed = true
outline = [{points}]
holes = [{{ center = [{-4.7 - radius / 2:.12g}, 0], radius = 3, segments = {min(n, 10_000)} }}]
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


# ---------------------------------------------------------------------------------------------- timing


def median_times(function, runs: int = RUNS) -> tuple[float, float, object]:
    """Median wall-clock and CPU seconds of ``runs`` calls, and the last result."""
    walls, cpus = [], []
    for _ in range(runs):
        wall, cpu = time.perf_counter(), time.process_time()
        result = function()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return statistics.median(walls), statistics.median(cpus), result


def fmt(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    return f"{seconds * 1e3:.3g} ms" if seconds < 1 else f"{seconds:.3g} s"


def polygon_table(sizes: list[int], old_max: int) -> None:
    print("polygon_problem (tol 1e-6 m) on a wavy n-gon; median of 5 runs, wall / CPU")
    print(f"{'n':>7} | {'old pairwise':>21} | {'shapely':>21} | {'old / new':>9} | {'section_properties':>18}")
    for n in sizes:
        poly = wavy_star(n)
        new_wall, new_cpu, new = median_times(lambda p=poly: geometry.polygon_problem(p, TOL))
        assert new is None, new
        old_wall = old_cpu = None
        if n <= old_max:
            old_wall, old_cpu, old = median_times(lambda p=poly: old_polygon_problem(p, TOL))
            assert old is None, old
        props_wall, _, _ = median_times(lambda p=poly: geometry.section_properties(p))
        ratio = f"{old_wall / new_wall:9.0f}" if old_wall else f"{'-':>9}"
        print(f"{n:>7} | {fmt(old_wall):>10} / {fmt(old_cpu):>8} | {fmt(new_wall):>10} / {fmt(new_cpu):>8} | "
              f"{ratio} | {fmt(props_wall):>18}")


def check_table(sizes: list[int]) -> None:
    print("\nflexdyn check FILE in this process (outline of n vertices, hole of min(n, 10^4) segments); "
          "median of 5 runs")
    print(f"{'n':>7} | {'wall':>9} | {'CPU':>9}")
    with tempfile.TemporaryDirectory() as folder:
        for n in sizes:
            path = Path(folder) / f"big{n}.toml"
            path.write_text(big_mechanism(n))

            def check(path=path):
                with contextlib.redirect_stdout(io.StringIO()) as out:
                    status = main(["check", str(path)])
                assert status == 0 and "valid" in out.getvalue(), out.getvalue()

            check()  # imports and first-use costs out of the timing
            wall, cpu, _ = median_times(check)
            print(f"{n:>7} | {fmt(wall):>9} | {fmt(cpu):>9}")


def run() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="n up to 10^4 and the old scan up to 1000")
    parser.add_argument("--old-max", type=int, default=2000, help="largest n for the old pairwise scan")
    args = parser.parse_args()
    sizes = [100, 300, 1000, 2000, 10_000, 30_000, 100_000]
    old_max = args.old_max
    if args.quick:
        sizes, old_max = [n for n in sizes if n <= 10_000], min(old_max, 1000)
    polygon_table(sizes, old_max)
    check_table([n for n in (1000, 10_000, 100_000) if n in sizes or n <= max(sizes)])


if __name__ == "__main__":
    run()
