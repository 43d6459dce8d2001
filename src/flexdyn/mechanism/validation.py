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
- ports and point masses lie on their body's outline; ports (with the actuators and sensors at them) are on
  moving bodies;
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
from dataclasses import dataclass

import numpy as np

from . import geometry
from .model import Body, Hinge, Mechanism, Port

__all__ = ["LENGTH_TOL", "check", "grubler", "hinge_end_bodies", "hinge_tolerance", "length_tolerance",
           "polygon_problem"]

#: Tolerance of the geometry checks (vertex coincidence, abutting edges, overlap depth) for a part drawn at the
#: centimetre scale and above, m; a smaller drawing gets 1e-4 of its size (:func:`length_tolerance`).
LENGTH_TOL = 1e-6


def length_tolerance(mech_or_points) -> float:
    """The geometry tolerance of a drawing: min(1e-6 m, 1e-4 of its extent).

    So a MEMS device drawn in um is checked as finely, relative to its size, as a part drawn in mm.

    Parameters
    ----------
    mech_or_points : Mechanism or array_like, shape (n, 2)
        A mechanism (its outlines are measured), or outline points, m.

    Returns
    -------
    float
        The tolerance, m (1e-6 m for a drawing without outlines).

    Examples
    --------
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
    """Tolerance for a hinge's end faces to touch a body: max(base, 1e-3 l), base the drawing's tolerance.

    Parameters
    ----------
    length : float
        The hinge's length l, m.
    base : float
        The drawing's tolerance (:func:`length_tolerance`), m.

    Returns
    -------
    float
        The tolerance, m.

    Examples
    --------
    >>> hinge_tolerance(9.4e-3)
    9.4e-06
    """
    return max(base, 1e-3 * length)


def grubler(mech: Mechanism) -> int:
    """Grübler-Kutzbach mobility 3 (n - 1) - 2 j of the PRB model (every hinge a revolute joint).

    All fixed bodies count as one ground link; n - 1 is the number of moving bodies, j the number of hinges
    joining two bodies. A lumped description has one coordinate by definition.

    Parameters
    ----------
    mech : Mechanism
        The mechanism.

    Returns
    -------
    int
        The mobility (degrees of freedom of the rigid-link model; < 1 for an over-constrained layout).

    Examples
    --------
    >>> import flexdyn as fd
    >>> fd.mechanism.grubler(fd.load_example("lever-1-3")), fd.mechanism.grubler(fd.load_example("paper-lumped"))
    (1, 1)
    """
    if mech.lumped is not None and not mech.bodies:
        return 1
    joints = sum(1 for h in mech.hinges if h.between is not None)
    return 3 * len(mech.moving_bodies) - 2 * joints


def _fmt_point(p, unit: str, scale: float) -> str:
    """``[x, y] unit`` to 6 digits, a coordinate below 1e-9 of the point's size (or of the unit) shown as 0: the
    round-off of a rotation (cos 90 deg = 6.1e-17) is no position the drawing means."""
    size = max([abs(float(c)) for c in p] + [scale])
    return "[" + ", ".join(f"{(c / scale if abs(c) >= 1e-9 * size else 0.0):.6g}" for c in p) + f"] {unit}"


def _region(body: Body):
    return (body.outline, body.holes)


def hinge_end_bodies(hinge: Hinge, bodies: dict[str, Body],
                     base: float = LENGTH_TOL) -> tuple[tuple[str, str] | None, list[str]]:
    """Which of the hinge's two bodies holds its -l/2 end face and which its +l/2 end face.

    Needs a profile and two outlines.

    Parameters
    ----------
    hinge : Hinge
        A drawn hinge (profile, ``between``, ``at`` and ``axis`` set).
    bodies : dict of str to Body
        The mechanism's bodies by name (both of ``hinge.between`` with outlines).
    base : float
        The drawing's tolerance (:func:`length_tolerance`), m.

    Returns
    -------
    order : tuple of two str, or None
        (body at -l/2, body at +l/2), or None when the end faces do not each lie on one of the bodies.
    reasons : list of str
        When ``order`` is None: the end faces ("-l/2", "+l/2") that lie on neither body.
    """
    profile = hinge.profile
    length, height = float(profile.length), float(profile.height)
    key = _end_bodies_key(hinge, bodies, length, height, base)
    found = _END_BODIES.get(key)
    if found is None:
        found = _end_bodies(hinge, bodies, length, height, hinge_tolerance(length, base))
        _remember(_END_BODIES, key, found)
    return found[0], list(found[1])


def _end_bodies(hinge: Hinge, bodies: dict[str, Body], length: float, height: float,
                tol: float) -> tuple[tuple[str, str] | None, tuple[str, ...]]:
    """:func:`hinge_end_bodies` computed: each end face tested on a body only when the answer needs it."""
    ends = {sign: geometry.hinge_frame_to_global([[sign * length / 2, -height / 2], [sign * length / 2, height / 2]],
                                                 hinge.at, hinge.axis) for sign in (-1, 1)}
    tested: dict[tuple[int, str], bool] = {}

    def on(sign: int, name: str) -> bool:
        if (sign, name) not in tested:
            face = ends[sign]
            tested[(sign, name)] = geometry.segment_in_region(face[0], face[1], *_region(bodies[name]), tol)
        return tested[(sign, name)]

    first, second = hinge.between
    if on(-1, first) and on(1, second):
        return (first, second), ()
    if on(-1, second) and on(1, first):
        return (second, first), ()
    return None, tuple(word for sign, word in ((-1, "-l/2"), (1, "+l/2"))
                       if not any(on(sign, name) for name in hinge.between))


#: Results of the geometry rules kept by their inputs' values (vertices, placement, tolerance), so that a rule
#: asked twice about the same geometry (the loader orders the hinges after checking them; the designs of a sweep
#: share the blocks they do not change) computes once. Keys hold the values themselves: a changed input is a new
#: key, never a stale answer.
_END_BODIES: dict = {}
_VALID_POLYGONS: dict = {}
_MEMO_SIZE = 4096


def _remember(memo: dict, key, value) -> None:
    if len(memo) >= _MEMO_SIZE:
        memo.clear()  # bounded; a sweep refills what it uses
    memo[key] = value


def _array_key(points) -> tuple:
    array = np.asarray(points, dtype=float)
    return (array.shape, array.tobytes())


def _region_key(body: Body) -> tuple:
    return (None if body.outline is None else _array_key(body.outline), tuple(_array_key(h) for h in body.holes))


def _end_bodies_key(hinge: Hinge, bodies: dict[str, Body], length: float, height: float, base: float) -> tuple:
    return (_array_key(hinge.at), float(hinge.axis), length, height, base, tuple(hinge.between),
            tuple(_region_key(bodies[name]) for name in hinge.between))


def polygon_problem(points, tol: float, point_format: Callable[[np.ndarray], str] | None = None) -> str | None:
    """:func:`flexdyn.mechanism.geometry.polygon_problem`, remembering the polygons found valid.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The polygon's vertices, m.
    tol : float
        The drawing's tolerance, m.
    point_format : callable, optional
        How a vertex is written in the message.

    Returns
    -------
    str or None
        Why the polygon is not a simple polygon of non-zero area, or None.

    Examples
    --------
    >>> polygon_problem([[0, 0], [1, 0], [1, 1], [0, 1]], 1e-6) is None
    True
    """
    key = (_array_key(points), tol)
    if key in _VALID_POLYGONS:
        return None
    reason = geometry.polygon_problem(points, tol, point_format)
    if reason is None:
        _remember(_VALID_POLYGONS, key, True)
    return reason


def _duplicates(kind: str, items, label) -> list[str]:
    counts = Counter(item.name for item in items)
    return [f"{label(kind, name)}: the name {name!r} is used by {n} {kind} entries; names must be unique"
            for name, n in counts.items() if n > 1]


def _default_label(kind: str, name: str) -> str:
    return f"{kind} '{name}'"


@dataclass(frozen=True, eq=False)
class _Context:
    """What every rule of :func:`check` reads: the mechanism, its entries by name, the drawing's tolerance and
    how messages name entries and coordinates."""

    mech: Mechanism
    label: Callable[[str, str], str]
    unit: str
    scale: float
    tol: float
    bodies: dict[str, Body]
    hinges: dict[str, Hinge]
    ports: dict[str, Port]

    def at(self, p) -> str:
        """A point in the messages' unit."""
        return _fmt_point(p, self.unit, self.scale)


@dataclass(frozen=True, eq=False)
class _Drawn:
    """The bodies whose outline and holes passed the outline rules (``names``; ``bodies`` in file order)."""

    names: frozenset[str]
    bodies: tuple[Body, ...]


def check(mech: Mechanism, *, label: Callable[[str, str], str] = _default_label,
          unit: str = "mm", scale: float = 1e-3, ordered: bool = True) -> list[str]:
    """Every rule of the module docstring, as a list of problems (empty when the mechanism is valid).

    The rules run in this order (when names repeat, only that is reported): unique names, what the file
    describes (bodies or a lumped table), outlines and holes, masses of moving bodies, body contacts, hinges,
    connectivity, then ports, point masses, sensors and actuators.

    Parameters
    ----------
    mech : Mechanism
        The mechanism to check (loaded, or built or changed in Python).
    label : callable (kind, name) -> str
        How an entry is named in messages (the loader adds the entry's position in the file).
    unit : str
        Length unit for coordinates in messages.
    scale : float
        The size of ``unit``, m.
    ordered : bool
        Also require every drawn hinge's ``between`` in the order (body at -l/2, body at +l/2), as
        :func:`~flexdyn.mechanism.load` produces it (a file may give either order).

    Returns
    -------
    list of str
        One message per problem, ``entry: rule``; empty when the mechanism is valid.

    Examples
    --------
    >>> import dataclasses
    >>> import flexdyn as fd
    >>> mech = fd.load_example("lever-1-3")
    >>> fd.mechanism.check(mech)
    []
    >>> fd.mechanism.check(dataclasses.replace(mech, sensors=(fd.mechanism.Sensor("acc", "tip", 0.005),)))
    ["sensor 'acc': port = 'tip' is not a port of this file (ports: input, output)"]
    """
    ctx = _Context(mech=mech, label=label, unit=unit, scale=scale, tol=length_tolerance(mech),
                   bodies={b.name: b for b in mech.bodies}, hinges={h.name: h for h in mech.hinges},
                   ports={p.name: p for p in mech.ports})
    problems = _check_names(ctx)
    if problems:  # a reference to a duplicated name means two entries: the rules that follow the names stop here
        return problems
    problems += _check_contents(ctx)
    outline_problems, drawn = _check_outlines(ctx)
    problems += outline_problems
    problems += _check_masses(ctx, drawn)
    problems += _check_body_contacts(ctx, drawn)
    problems += _check_hinges(ctx, drawn, ordered)
    problems += _check_connectivity(ctx)
    problems += _check_points(ctx, drawn)
    return problems


def _check_names(ctx: _Context) -> list[str]:
    """Names are unique within each kind."""
    mech = ctx.mech
    problems: list[str] = []
    for kind, items in (("body", mech.bodies), ("hinge", mech.hinges), ("port", mech.ports),
                        ("sensor", mech.sensors), ("point_mass", mech.point_masses),
                        ("actuator", mech.actuators)):
        problems += _duplicates(kind, items, ctx.label)
    return problems


def _check_contents(ctx: _Context) -> list[str]:
    """Something to analyze: a fixed and a moving body, or a lumped table whose springs name hinges."""
    mech = ctx.mech
    problems: list[str] = []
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
            if spring.hinge not in ctx.hinges:
                problems.append(f"[lumped]: springs #{i + 1}: hinge = {spring.hinge!r} is not a hinge of this "
                                f"file (hinges: {', '.join(ctx.hinges) or 'none'})")
    return problems


def _check_outlines(ctx: _Context) -> tuple[list[str], _Drawn]:
    """Outlines and holes are simple polygons, holes lie inside the outline and apart; and the bodies that
    passed."""
    problems: list[str] = []
    good: list[Body] = []
    for body in ctx.mech.bodies:
        if body.outline is None:
            continue
        found = _outline_problems(ctx, body)
        problems += found
        if not found:
            good.append(body)
    return problems, _Drawn(frozenset(b.name for b in good), tuple(good))


def _outline_problems(ctx: _Context, body: Body) -> list[str]:
    """The outline rules of one drawn body; after its first problem only polygon problems of holes follow."""
    tol, name = ctx.tol, ctx.label("body", body.name)
    problems: list[str] = []
    reason = polygon_problem(body.outline, tol, ctx.at)
    if reason:
        problems.append(f"{name}: outline {reason}")
    for k, hole in enumerate(body.holes):
        reason = polygon_problem(hole, tol, ctx.at)
        if reason:
            problems.append(f"{name}: hole #{k + 1} {reason}")
        # Boundaries that do not meet leave the hole wholly inside or wholly outside: one vertex tells.
        elif not problems and (geometry.boundaries_meet(hole, body.outline, tol)
                               or geometry.locate(hole[0], body.outline, (), tol) != "inside"):
            problems.append(f"{name}: hole #{k + 1} is not inside the outline "
                            "(a hole must lie strictly inside it)")
    for k in range(len(body.holes)):
        for m in range(k + 1, len(body.holes)):
            a, b = (body.holes[k], ()), (body.holes[m], ())
            if not problems and (geometry.regions_overlap(a, b, tol)
                                 or geometry.boundaries_meet(a[0], b[0], tol)):
                problems.append(f"{name}: holes #{k + 1} and #{m + 1} overlap or touch")
    return problems


def _check_masses(ctx: _Context, drawn: _Drawn) -> list[str]:
    """Moving bodies have positive mass and inertia (unless a bad outline leaves them unmeasured)."""
    problems: list[str] = []
    for body in ctx.mech.moving_bodies:
        measurable = body.outline is None or body.name in drawn.names
        if measurable and not (body.mass > 0 and body.inertia > 0):
            problems.append(f"{ctx.label('body', body.name)}: a moving body needs mass > 0 and inertia > 0 "
                            f"(mass = {body.mass:g} kg, inertia = {body.inertia:g} kg m^2)")
    return problems


def _check_body_contacts(ctx: _Context, drawn: _Drawn) -> list[str]:
    """Bodies do not overlap, and share no boundary unless both are fixed."""
    tol, label = ctx.tol, ctx.label
    problems: list[str] = []
    for i, a in enumerate(drawn.bodies):
        for b in drawn.bodies[i + 1:]:
            if geometry.regions_overlap(_region(a), _region(b), tol):
                problems.append(f"{label('body', a.name)}: overlaps {label('body', b.name)}")
                continue
            shared = geometry.shared_boundary_length(_region(a), _region(b), tol)
            if shared > tol and not (a.fixed and b.fixed):
                problems.append(
                    f"{label('body', a.name)}: shares {shared / ctx.scale:.6g} {ctx.unit} of boundary with "
                    f"{label('body', b.name)}; in a monolithic part they would be one piece (join them by a "
                    "hinge with a gap between them, or merge them into one body)")
    return problems


def _check_hinges(ctx: _Context, drawn: _Drawn, ordered: bool) -> list[str]:
    """Every hinge's own rules in file order, then hinges do not overlap each other."""
    problems: list[str] = []
    placed: list[tuple[Hinge, np.ndarray]] = []
    for hinge in ctx.mech.hinges:
        found, rect = _hinge_problems(ctx, drawn, hinge, ordered)
        problems += found
        if rect is not None:
            placed.append((hinge, rect))
    for i, (h1, r1) in enumerate(placed):
        for h2, r2 in placed[i + 1:]:
            if geometry.regions_overlap((r1, ()), (r2, ()), ctx.tol):
                problems.append(f"{ctx.label('hinge', h1.name)}: overlaps {ctx.label('hinge', h2.name)}")
    return problems


def _hinge_problems(ctx: _Context, drawn: _Drawn, hinge: Hinge,
                    ordered: bool) -> tuple[list[str], np.ndarray | None]:
    """One hinge's references, end faces and free neck; and its neck rectangle when it has a profile."""
    name, bodies = ctx.label("hinge", hinge.name), ctx.bodies
    problems: list[str] = []
    if hinge.between is None:
        if ctx.mech.lumped is None:
            problems.append(f"{name}: between is required (the two bodies the hinge joins)")
        return problems, None
    missing = [b for b in hinge.between if b not in bodies]
    for b in missing:
        problems.append(f"{name}: between names {b!r}, which is not a body of this file "
                        f"(bodies: {', '.join(bodies) or 'none'})")
    if missing:
        return problems, None
    if all(bodies[b].fixed for b in hinge.between):
        problems.append(f"{name}: joins two fixed bodies ({hinge.between[0]!r} and "
                        f"{hinge.between[1]!r}); a hinge must carry at least one moving body")
    if hinge.at is None:
        problems.append(f"{name}: at is required (the centre of the neck)")
        return problems, None
    if hinge.profile is None:
        return problems, None
    length, height = float(hinge.profile.length), float(hinge.profile.height)
    rect = geometry.hinge_rectangle(hinge.at, hinge.axis, length, height,
                                    shrink=hinge_tolerance(length, ctx.tol))
    if all(b in drawn.names for b in hinge.between):
        problems += _hinge_end_problems(ctx, hinge, ordered)
    for body in drawn.bodies:
        if geometry.regions_overlap(_region(body), (rect, ()), ctx.tol):
            problems.append(f"{ctx.label('body', body.name)}: covers part of {name} between its end faces "
                            f"(the hinge spans {length / ctx.scale:.6g} x {height / ctx.scale:.6g} {ctx.unit} "
                            f"around {ctx.at(hinge.at)}; bodies abut a hinge at its end faces and leave its neck "
                            "and notches free)")
    return problems, rect


def _hinge_end_problems(ctx: _Context, hinge: Hinge, ordered: bool) -> list[str]:
    """Each end face of a drawn hinge lies on one of its bodies, one end per body, in ``between``'s order."""
    name, unit, scale = ctx.label("hinge", hinge.name), ctx.unit, ctx.scale
    length, height = float(hinge.profile.length), float(hinge.profile.height)
    end_tol = hinge_tolerance(length, ctx.tol)
    problems: list[str] = []
    order, ends = hinge_end_bodies(hinge, ctx.bodies, ctx.tol)
    if order is not None and ordered and order != tuple(hinge.between):
        problems.append(f"{name}: between = {tuple(hinge.between)} is not ordered as (body at the "
                        f"-l/2 end, body at the +l/2 end); it should be {order}")
    if order is None:
        for word in ends:
            sign = -1 if word.startswith("-") else 1
            centre = geometry.hinge_frame_to_global([[sign * length / 2, 0.0]], hinge.at, hinge.axis)[0]
            gaps = ", ".join(
                f"{geometry.distance_to_boundary(centre, *_region(ctx.bodies[b])) / scale:.3g} {unit} "
                f"from {b!r}" for b in hinge.between)
            problems.append(
                f"{name}: its end face at x = {word} (centre {ctx.at(centre)}, {height / scale:.6g} "
                f"{unit} long, across the axis) does not lie on the boundary of body "
                f"{hinge.between[0]!r} or {hinge.between[1]!r} (within {end_tol / scale:.3g} {unit}; "
                f"its centre is {gaps}); check at, axis and the outlines")
        if not ends:
            problems.append(f"{name}: both end faces lie on the same body; each of "
                            f"{hinge.between[0]!r} and {hinge.between[1]!r} must hold one end")
    return problems


def _check_connectivity(ctx: _Context) -> list[str]:
    """Every moving body is reached from a fixed body through hinges (checked when some body is fixed)."""
    mech, bodies = ctx.mech, ctx.bodies
    if not (mech.bodies and any(b.fixed for b in mech.bodies)):
        return []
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
    return [f"{ctx.label('body', body.name)}: is not connected to a fixed body through hinges"
            for body in mech.moving_bodies if body.name not in reached]


def _check_points(ctx: _Context, drawn: _Drawn) -> list[str]:
    """Ports and point masses lie on their body; sensors and actuators name ports; actuators drive moving
    bodies."""
    mech, label, bodies, ports = ctx.mech, ctx.label, ctx.bodies, ctx.ports
    problems: list[str] = []
    for kind, items in (("port", mech.ports), ("point_mass", mech.point_masses)):
        for item in items:
            if item.body not in bodies:
                problems.append(f"{label(kind, item.name)}: body = {item.body!r} is not a body of this file "
                                f"(bodies: {', '.join(bodies) or 'none'})")
                continue
            body = bodies[item.body]
            if kind == "port" and body.fixed:
                problems.append(_grounded_port(ctx, item))
                continue
            if body.name in drawn.names and geometry.locate(item.at, body.outline, body.holes,
                                                            ctx.tol) == "outside":
                problems.append(f"{label(kind, item.name)}: at = {ctx.at(item.at)} is not on body "
                                f"{body.name!r} (it must lie inside or on the body's outline)")
    for kind, items in (("sensor", mech.sensors), ("actuator", mech.actuators)):
        for item in items:
            if item.port not in ports:
                problems.append(f"{label(kind, item.name)}: port = {item.port!r} is not a port of this file "
                                f"(ports: {', '.join(ports) or 'none'})")
    return problems


def _grounded_port(ctx: _Context, port) -> str:
    """A port on a fixed body: a force there goes into the ground, its motion is zero (analyze printed a stiffness
    of inf N/m, simulate zeros); the actuators and sensors at it are named."""
    mech = ctx.mech
    at_it = [f"{kind} {item.name!r}" for kind, items in (("actuator", mech.actuators), ("sensor", mech.sensors))
             for item in items if item.port == port.name]
    also = f"; {' and '.join(at_it)} at it would act on nothing" if at_it else ""
    moving = ", ".join(b.name for b in mech.moving_bodies) or "none"
    return (f"{ctx.label('port', port.name)}: is on the fixed body {port.body!r}: a force there goes into the "
            f"ground and moves nothing, and the motion read there is zero{also}; put it on a moving body "
            f"(moving bodies: {moving})")
