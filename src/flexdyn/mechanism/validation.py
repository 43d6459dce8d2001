"""Cross-reference and geometry rules of a mechanism, and its Grübler mobility.

:func:`check` runs every rule on a :class:`~flexdyn.mechanism.model.Mechanism` (loaded or built in Python) and
returns the problems as sentences; :func:`flexdyn.mechanism.load` raises them as one
:class:`~flexdyn.errors.InputError`. The rules:

- names are unique within each kind (bodies, hinges, ports, sensors, point masses, actuators);
- references exist: a hinge's two bodies, a port's body, a sensor's or actuator's port, a lumped spring's
  hinge;
- outlines are simple polygons with non-zero area, holes lie inside their outline and do not overlap;
- bodies do not overlap; two bodies share no boundary unless both are fixed (in a monolithic part they would
  be one piece: moving bodies are joined only through hinges);
- each end face of a hinge (the segments at x = -l/2 and x = +l/2 of its local frame, ``height`` long) lies on
  the boundary of (or inside) one of its two bodies, one end per body, within ``max(tol, 1e-3 l)`` where
  ``tol = min(1e-6 m, 1e-4 of the drawing's size)``, and
  ``between`` names them in that order (a file may give either order: the loader orders them);
- no body covers a hinge between its end faces (neck and notches stay free), hinges do not overlap each other;
- ports and point masses lie on their body's outline; actuators act on moving bodies;
- every moving body is connected to a fixed body through hinges, and has positive mass and inertia.

Examples
--------
>>> from flexdyn.mechanism import load_example
>>> mech = load_example("single-hinge-lever")
>>> check(mech)
[]
>>> grubler(mech)
1
"""

from __future__ import annotations

from collections import Counter, deque
from collections.abc import Callable

import numpy as np

from . import geometry
from .model import Body, Hinge, Mechanism

__all__ = ["LENGTH_TOL", "check", "grubler", "hinge_end_bodies", "hinge_tolerance", "length_tolerance"]

#: Tolerance of the geometry checks (vertex coincidence, abutting edges, overlap depth) for a part drawn at the
#: centimetre scale and above, m; a smaller drawing gets 1e-4 of its size (:func:`length_tolerance`).
LENGTH_TOL = 1e-6


def length_tolerance(mech_or_points) -> float:
    """The geometry tolerance of a drawing: min(1e-6 m, 1e-4 of its extent), so a MEMS device drawn in um is
    checked as finely, relative to its size, as a part drawn in mm.

    ``mech_or_points`` is a Mechanism or an (n, 2) array of its outline points.

    >>> length_tolerance([[0, 0], [0.1, 0.02]]), length_tolerance([[0, 0], [100e-6, 0]])
    (1e-06, 1e-08)
    """
    if isinstance(mech_or_points, Mechanism):
        outlines = [b.outline for b in mech_or_points.bodies if b.outline is not None]
        points = np.vstack(outlines) if outlines else np.zeros((0, 2))
    else:
        points = np.asarray(mech_or_points, dtype=float).reshape(-1, 2)
    extent = float(np.ptp(points, axis=0).max()) if len(points) else 0.0
    return min(LENGTH_TOL, 1e-4 * extent) if extent > 0 and np.isfinite(extent) else LENGTH_TOL


def hinge_tolerance(length: float, base: float = LENGTH_TOL) -> float:
    """Tolerance for a hinge's end faces to touch a body: max(base, 1e-3 l), base the drawing's tolerance."""
    return max(base, 1e-3 * length)


def grubler(mech: Mechanism) -> int:
    """Grübler-Kutzbach mobility 3 (n - 1) - 2 j of the PRB model (every hinge a revolute joint).

    All fixed bodies count as one ground link; n - 1 is the number of moving bodies, j the number of hinges
    joining two bodies. A lumped description has one coordinate by definition.
    """
    if mech.lumped is not None and not mech.bodies:
        return 1
    joints = sum(1 for h in mech.hinges if h.between is not None)
    return 3 * len(mech.moving_bodies) - 2 * joints


def _fmt_point(p, unit: str, scale: float) -> str:
    return "[" + ", ".join(f"{c / scale:.6g}" for c in p) + f"] {unit}"


def _region(body: Body):
    return (body.outline, body.holes)


def hinge_end_bodies(hinge: Hinge, bodies: dict[str, Body],
                     base: float = LENGTH_TOL) -> tuple[tuple[str, str] | None, list[str]]:
    """Which of the hinge's two bodies holds its -l/2 end face and which its +l/2 end face.

    Returns ``((body at -l/2, body at +l/2), [])`` or ``(None, [reasons])``. Needs a profile and two outlines;
    ``base`` is the drawing's tolerance (:func:`length_tolerance`).
    """
    profile = hinge.profile
    length, height = float(profile.length), float(profile.height)
    tol = hinge_tolerance(length, base)
    faces = {}
    for sign in (-1, 1):
        ends = geometry.hinge_frame_to_global(
            [[sign * length / 2, -height / 2], [sign * length / 2, height / 2]], hinge.at, hinge.axis)
        faces[sign] = [name for name in hinge.between
                       if geometry.segment_in_region(ends[0], ends[1], *_region(bodies[name]), tol)]
    first, second = hinge.between
    if first in faces[-1] and second in faces[1]:
        return (first, second), []
    if second in faces[-1] and first in faces[1]:
        return (second, first), []
    reasons = []
    for sign, word in ((-1, "-l/2"), (1, "+l/2")):
        if not faces[sign]:
            reasons.append(word)
    return None, reasons


def _duplicates(kind: str, items, label) -> list[str]:
    counts = Counter(item.name for item in items)
    return [f"{label(kind, name)}: the name {name!r} is used by {n} {kind} entries; names must be unique"
            for name, n in counts.items() if n > 1]


def _default_label(kind: str, name: str) -> str:
    return f"{kind} '{name}'"


def check(mech: Mechanism, *, label: Callable[[str, str], str] = _default_label,
          unit: str = "mm", scale: float = 1e-3, ordered: bool = True) -> list[str]:
    """Every rule of the module docstring, as a list of problems (empty when the mechanism is valid).

    Parameters
    ----------
    mech : Mechanism
    label : callable (kind, name) -> str
        How an entry is named in messages (the loader adds the entry's position in the file).
    unit, scale : str, float
        Length unit for coordinates in messages and its size in m.
    ordered : bool
        Also require every drawn hinge's ``between`` in the order (body at -l/2, body at +l/2), as
        :func:`~flexdyn.mechanism.load` produces it (a file may give either order).
    """
    problems: list[str] = []
    tol = length_tolerance(mech)
    for kind, items in (("body", mech.bodies), ("hinge", mech.hinges), ("port", mech.ports),
                        ("sensor", mech.sensors), ("point_mass", mech.point_masses),
                        ("actuator", mech.actuators)):
        problems += _duplicates(kind, items, label)

    bodies = {b.name: b for b in mech.bodies}
    hinges = {h.name: h for h in mech.hinges}
    ports = {p.name: p for p in mech.ports}
    at = lambda p: _fmt_point(p, unit, scale)  # noqa: E731

    if mech.lumped is None:
        if not mech.bodies:
            problems.append("nothing to analyze: give [[body]] entries (with [[hinge]] entries joining them) "
                            "or a [lumped] table")
        elif not any(b.fixed for b in mech.bodies):
            problems.append("no body is fixed: mark the ground with fixed = true")
        elif not mech.moving_bodies:
            problems.append("every body is fixed: nothing can move")
    else:
        for i, spring in enumerate(mech.lumped.springs):
            if spring.hinge not in hinges:
                problems.append(f"[lumped]: springs #{i + 1}: hinge = {spring.hinge!r} is not a hinge of this "
                                f"file (hinges: {', '.join(hinges) or 'none'})")

    # Outlines.
    good_outline: set[str] = set()
    for body in mech.bodies:
        if body.outline is None:
            continue
        ok = True
        reason = geometry.polygon_problem(body.outline, tol, at)
        if reason:
            problems.append(f"{label('body', body.name)}: outline {reason}")
            ok = False
        for k, hole in enumerate(body.holes):
            reason = geometry.polygon_problem(hole, tol, at)
            if reason:
                problems.append(f"{label('body', body.name)}: hole #{k + 1} {reason}")
                ok = False
            # Boundaries that do not meet leave the hole wholly inside or wholly outside: one vertex tells.
            elif ok and (geometry.boundaries_meet(hole, body.outline, tol)
                         or geometry.locate(hole[0], body.outline, (), tol) != "inside"):
                problems.append(f"{label('body', body.name)}: hole #{k + 1} is not inside the outline "
                                "(a hole must lie strictly inside it)")
                ok = False
        for k in range(len(body.holes)):
            for m in range(k + 1, len(body.holes)):
                a, b = (body.holes[k], ()), (body.holes[m], ())
                if ok and (geometry.regions_overlap(a, b, tol)
                           or geometry.boundaries_meet(a[0], b[0], tol)):
                    problems.append(f"{label('body', body.name)}: holes #{k + 1} and #{m + 1} overlap or "
                                    "touch")
                    ok = False
        if ok:
            good_outline.add(body.name)
    for body in mech.moving_bodies:
        measurable = body.outline is None or body.name in good_outline
        if measurable and not (body.mass > 0 and body.inertia > 0):
            problems.append(f"{label('body', body.name)}: a moving body needs mass > 0 and inertia > 0 "
                            f"(mass = {body.mass:g} kg, inertia = {body.inertia:g} kg m^2)")

    drawn = [b for b in mech.bodies if b.name in good_outline]
    for i, a in enumerate(drawn):
        for b in drawn[i + 1:]:
            if geometry.regions_overlap(_region(a), _region(b), tol):
                problems.append(f"{label('body', a.name)}: overlaps {label('body', b.name)}")
                continue
            shared = geometry.shared_boundary_length(_region(a), _region(b), tol)
            if shared > tol and not (a.fixed and b.fixed):
                problems.append(
                    f"{label('body', a.name)}: shares {shared / scale:.6g} {unit} of boundary with "
                    f"{label('body', b.name)}; in a monolithic part they would be one piece (join them by a "
                    "hinge with a gap between them, or merge them into one body)")

    # Hinges.
    placed: list[tuple[Hinge, np.ndarray]] = []
    for hinge in mech.hinges:
        name = label("hinge", hinge.name)
        if hinge.between is None:
            if mech.lumped is None:
                problems.append(f"{name}: between is required (the two bodies the hinge joins)")
            continue
        missing = [b for b in hinge.between if b not in bodies]
        for b in missing:
            problems.append(f"{name}: between names {b!r}, which is not a body of this file "
                            f"(bodies: {', '.join(bodies) or 'none'})")
        if missing:
            continue
        if all(bodies[b].fixed for b in hinge.between):
            problems.append(f"{name}: joins two fixed bodies ({hinge.between[0]!r} and "
                            f"{hinge.between[1]!r}); a hinge must carry at least one moving body")
        if hinge.at is None:
            problems.append(f"{name}: at is required (the centre of the neck)")
            continue
        if hinge.profile is None:
            continue
        length, height = float(hinge.profile.length), float(hinge.profile.height)
        end_tol = hinge_tolerance(length, tol)
        rect = geometry.hinge_rectangle(hinge.at, hinge.axis, length, height, shrink=end_tol)
        placed.append((hinge, rect))
        if all(b in good_outline for b in hinge.between):
            order, ends = hinge_end_bodies(hinge, bodies, tol)
            if order is not None and ordered and order != tuple(hinge.between):
                problems.append(f"{name}: between = {tuple(hinge.between)} is not ordered as (body at the "
                                f"-l/2 end, body at the +l/2 end); it should be {order}")
            if order is None:
                for word in ends:
                    sign = -1 if word.startswith("-") else 1
                    centre = geometry.hinge_frame_to_global([[sign * length / 2, 0.0]], hinge.at,
                                                            hinge.axis)[0]
                    gaps = ", ".join(
                        f"{geometry.distance_to_boundary(centre, *_region(bodies[b])) / scale:.3g} {unit} "
                        f"from {b!r}" for b in hinge.between)
                    problems.append(
                        f"{name}: its end face at x = {word} (centre {at(centre)}, {height / scale:.6g} "
                        f"{unit} long, across the axis) does not lie on the boundary of body "
                        f"{hinge.between[0]!r} or {hinge.between[1]!r} (within {end_tol / scale:.3g} {unit}; "
                        f"its centre is {gaps}); check at, axis and the outlines")
                if not ends:
                    problems.append(f"{name}: both end faces lie on the same body; each of "
                                    f"{hinge.between[0]!r} and {hinge.between[1]!r} must hold one end")
        for body in drawn:
            if geometry.regions_overlap(_region(body), (rect, ()), tol):
                problems.append(f"{label('body', body.name)}: covers part of {name} between its end faces "
                                f"(the hinge spans {length / scale:.6g} x {height / scale:.6g} {unit} around "
                                f"{at(hinge.at)}; bodies abut a hinge at its end faces and leave its neck "
                                "and notches free)")
    for i, (h1, r1) in enumerate(placed):
        for h2, r2 in placed[i + 1:]:
            if geometry.regions_overlap((r1, ()), (r2, ()), tol):
                problems.append(f"{label('hinge', h1.name)}: overlaps {label('hinge', h2.name)}")

    # Connectivity through hinges.
    if mech.bodies and any(b.fixed for b in mech.bodies):
        neighbours: dict[str, set[str]] = {b.name: set() for b in mech.bodies}
        for hinge in mech.hinges:
            if hinge.between is not None and all(b in bodies for b in hinge.between):
                neighbours[hinge.between[0]].add(hinge.between[1])
                neighbours[hinge.between[1]].add(hinge.between[0])
        reached = {b.name for b in mech.bodies if b.fixed}
        queue = deque(reached)
        while queue:
            for nxt in neighbours[queue.popleft()] - reached:
                reached.add(nxt)
                queue.append(nxt)
        for body in mech.moving_bodies:
            if body.name not in reached:
                problems.append(f"{label('body', body.name)}: is not connected to a fixed body through "
                                "hinges")

    # Ports, point masses, sensors, actuators.
    for kind, items in (("port", mech.ports), ("point_mass", mech.point_masses)):
        for item in items:
            if item.body not in bodies:
                problems.append(f"{label(kind, item.name)}: body = {item.body!r} is not a body of this file "
                                f"(bodies: {', '.join(bodies) or 'none'})")
                continue
            body = bodies[item.body]
            if body.name in good_outline and geometry.locate(item.at, body.outline, body.holes,
                                                             tol) == "outside":
                problems.append(f"{label(kind, item.name)}: at = {at(item.at)} is not on body {body.name!r} "
                                "(it must lie inside or on the body's outline)")
    for kind, items in (("sensor", mech.sensors), ("actuator", mech.actuators)):
        for item in items:
            if item.port not in ports:
                problems.append(f"{label(kind, item.name)}: port = {item.port!r} is not a port of this file "
                                f"(ports: {', '.join(ports) or 'none'})")
    for actuator in mech.actuators:
        port = ports.get(actuator.port)
        if port is not None and port.body in bodies and bodies[port.body].fixed:
            problems.append(f"{label('actuator', actuator.name)}: acts at port {port.name!r} on the fixed "
                            f"body {port.body!r}, where it can do nothing (actuators react on ground and "
                            "drive a moving body)")
    return problems
