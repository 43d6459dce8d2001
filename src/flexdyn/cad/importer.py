"""A mechanism description from a DXF drawing: outline, hinges recognised, bodies cut between them.

The steps: read the drawing (:mod:`flexdyn.cad.dxf`), join its curves into loops and the part's region
(:mod:`flexdyn.cad.loops`), recognise the notch hinges (:mod:`flexdyn.cad.recognise`), cut the region at each
hinge's end faces (the pieces are the bodies; a hinge's own region [-l/2, l/2] x [-height/2, height/2] belongs to
no body, as a description expects), pick the fixed bodies, place ports and sensors, and load the result through
:func:`flexdyn.mechanism.from_dict`, so that what is written is what ``flexdyn check`` accepts.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..mechanism import dumps, from_dict
from ..units import to_si
from .dxf import _GROUND, Drawing, read_dxf
from .loops import join_loops, part_region
from .recognise import Neck, find_necks

__all__ = ["DEFAULT_DIRECTION", "DxfImport", "import_dxf"]

#: A port's direction when no LINE on the port layer starts at its point: +y.
DEFAULT_DIRECTION = (0.0, 1.0)


@dataclass(frozen=True, eq=False)
class DxfImport:
    """What :func:`import_dxf` made of a drawing.

    Attributes
    ----------
    mechanism : Mechanism
        The description, loaded (so valid).
    necks : tuple of Neck
        The recognised hinges, in the order of ``mechanism.hinges``.
    drawing : Drawing
        The curves, markers and names read.
    text : str
        The commented TOML description (SI units).
    notes : tuple of str
        How the unit, the fixed bodies and the port directions were decided; first, one starting ``warning: ``
        when ``units`` overrode a different unit the drawing declares (:attr:`Drawing.unit_warning`).
    """

    mechanism: object
    necks: tuple
    drawing: Drawing
    text: str
    notes: tuple

    def __repr__(self) -> str:
        kinds = ", ".join(sorted({n.type for n in self.necks}))
        return (f"<DxfImport {Path(self.drawing.source).name}: {len(self.mechanism.bodies)} bodies, "
                f"{len(self.necks)} hinges ({kinds})>")

    def to_dict(self) -> dict:
        """The hinges recognised and the bodies cut (SI units), and the notes."""
        hinges = [{"name": h.name, "type": n.type, **n.params, "at": [float(v) for v in n.at],
                   "axis": n.axis, "between": list(h.between)}
                  for h, n in zip(self.mechanism.hinges, self.necks, strict=True)]
        bodies = [{"name": b.name, "fixed": b.fixed, "mass": b.mass} for b in self.mechanism.bodies]
        return {"drawing": self.drawing.source, "unit": self.drawing.unit, "hinges": hinges, "bodies": bodies,
                "notes": list(self.notes)}

    def plot(self, ax=None):
        """The description (bodies, hinge notches, ports) with the drawing's outline over it in black."""
        from ..report.figures import mechanism_figure
        from .curves import flatten

        fig = mechanism_figure(self.mechanism, ax=ax)
        ax = fig.axes[0]
        for curve in self.drawing.curves:
            xy = flatten(curve) * 1e3
            ax.plot(xy[:, 0], xy[:, 1], color="k", lw=0.7, zorder=6)
        ax.set_title(f"{self.mechanism.name}: {len(self.necks)} hinges recognised", fontsize=10)
        return fig


def _formatter(drawing: Drawing, extent: float):
    """Lengths and points in the drawing's unit to 6 digits for messages; a coordinate below 1e-9 of the drawing's
    extent (m) shown as 0: the round-off of an arc's end (sin 180 deg = 1.2e-16) is no position the drawing means
    (as :mod:`flexdyn.mechanism.validation` shows points)."""
    def fmt(value) -> str:
        if np.ndim(value) == 0:
            return f"{float(value) / drawing.scale:.6g} {drawing.unit}"
        x, y = (c / drawing.scale if abs(c) >= 1e-9 * extent else 0.0 for c in np.asarray(value, dtype=float))
        return f"({x:.6g}, {y:.6g}) {drawing.unit}"
    return fmt


def _named(error: InputError, source: str) -> InputError:
    """``error`` with the drawing's file in front, unless its message names it already."""
    message = str(error)
    return error if source in message else InputError(f"{source}: {message}", parameter=error.parameter)


def _cut(region, necks: list[Neck], tol: float) -> list:
    """The region minus every hinge's region: the bodies' polygons.

    Where a hinge's rectangle runs along the outline to round-off (a leaf's sides are its flanks, a notch ends
    tangent to its end face), the difference leaves slivers and jogs of that size: slivers below tol^2 are
    dropped, and each piece loses the vertices within tol of their neighbours' line (never a drawn corner).
    """
    import shapely
    from shapely.geometry import Polygon

    # a leaf's rectangle grown across by 10 tol, so that its sides do not run along its flanks (the other
    # notches end on their rectangle's corners, and between the end faces no body can be clipped)
    cuts = [Polygon(n.rectangle(grow=10 * tol if n.type == "leaf" else 0.0)) for n in necks]
    rest = shapely.difference(region, shapely.union_all(cuts)) if necks else region
    pieces = [g for g in getattr(rest, "geoms", [rest]) if g.geom_type == "Polygon" and g.area > tol ** 2]
    cleaned = [shapely.remove_repeated_points(p, tol).simplify(tol, preserve_topology=True) for p in pieces]
    return [p for p in cleaned if p.geom_type == "Polygon" and p.area > tol ** 2]


def _unrecognised_neck(pieces, fmt) -> None:
    """Refuse a body with a constriction narrower than a quarter of its largest inscribed circle: a neck of a
    shape no rule knows (a V notch, a spline contour, a half-drawn hinge)."""
    import shapely

    for piece in pieces:
        radius = shapely.maximum_inscribed_circle(piece).length
        eroded = piece.buffer(-radius / 8)
        parts = sorted((g for g in getattr(eroded, "geoms", [eroded]) if g.area > (radius / 8) ** 2),
                       key=lambda g: -g.area)
        if len(parts) > 1:
            where = shapely.shortest_line(parts[0], parts[1]).interpolate(0.5, normalized=True)
            width = 2 * piece.boundary.distance(where)
            raise InputError(f"a neck at {fmt(np.array(where.coords[0]))}, {fmt(width)} wide, matches no hinge "
                             "type (circular: two facing half-circle arcs of one radius; elliptical: two facing "
                             "half ellipses; corner-filleted: two facing straight flanks between quarter-circle "
                             "fillets; leaf: two facing straight flanks ending in corners)", parameter="drawing")


def _nearest_piece(point, pieces, reach: float):
    from shapely.geometry import Point

    distances = [p.distance(Point(point)) for p in pieces]
    k = int(np.argmin(distances))
    return k if distances[k] <= reach else None


def _between(necks, pieces, reach: float, fmt) -> list[tuple[int, int]]:
    out = []
    for neck in necks:
        ends = [_nearest_piece(e, pieces, reach) for e in neck.ends()]
        if None in ends:
            raise InputError(f"the {neck.type} hinge at {fmt(neck.at)}: an end face touches no body",
                             parameter="drawing")
        if ends[0] == ends[1]:
            raise InputError(f"the {neck.type} hinge at {fmt(neck.at)} joins one body to itself (the material "
                             "around it closes a loop with no other hinge): the part does not move there",
                             parameter="drawing")
        out.append((ends[0], ends[1]))
    return out


def _fixed(drawing: Drawing, pieces, ground, reach: float, fmt) -> tuple[set[int], str]:
    """The fixed pieces and why: the ``ground`` points, else marks on the ground layer, else the largest."""
    if ground:
        fixed = set()
        for point in ground:
            k = _nearest_piece(np.asarray(point, dtype=float) * drawing.scale, pieces, reach)
            if k is None:
                raise InputError(f"--ground {fmt(np.asarray(point, dtype=float) * drawing.scale)}: the point is "
                                 "in no body (outside the part, or in a hinge)", parameter="ground")
            fixed.add(k)
        return fixed, "the bod" + ("y" if len(fixed) == 1 else "ies") + " containing the --ground point(s)"
    marks = list(drawing.points["ground"]) + [c.at(0.5)[0] for c in drawing.curves
                                              if c.layer.strip().lower() in _GROUND]
    fixed = {k for k in (_nearest_piece(m, pieces, reach) for m in marks) if k is not None}
    if fixed:
        return fixed, "marked on the layer 'ground'"
    return {int(np.argmax([p.area for p in pieces]))}, "the largest body (no --ground point, no layer 'ground')"


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        out.append(name if seen[name] == 1 else f"{name} {seen[name]}")
    return out


def _body_names(drawing: Drawing, pieces, fixed: set[int], reach: float) -> list[str]:
    from shapely.geometry import Point

    labels = [(text, p) for role, text, p in drawing.texts if role in ("bodies", "ground") and text]
    order = sorted(range(len(pieces)), key=lambda k: (pieces[k].centroid.x, pieces[k].centroid.y))
    names = {}
    grounds = [k for k in order if k in fixed]
    for n, k in enumerate(grounds):
        names[k] = "ground" if len(grounds) == 1 else f"ground {n + 1}"
    for n, k in enumerate([k for k in order if k not in fixed]):
        names[k] = f"body {n + 1}"
    for k, piece in enumerate(pieces):
        named = [text for text, p in labels if piece.distance(Point(p)) <= reach]
        if named:
            names[k] = named[0]
    return _unique([names[k] for k in range(len(pieces))])


def _hinge_labels(drawing: Drawing, necks) -> tuple[list[str | None], int]:
    """The text on the ``hinges`` layer inside each neck's rectangle (None where there is none), and how many
    such texts the drawing has."""
    from shapely.geometry import Point, Polygon

    labels = [(text, p) for role, text, p in drawing.texts if role == "hinges" and text]
    found = []
    for neck in necks:
        rect = Polygon(neck.rectangle())
        named = [text for text, p in labels if rect.covers(Point(p))]
        found.append(named[0] if named else None)
    return found, len(labels)


def _hinge_names(drawing: Drawing, necks) -> list[str]:
    labels, _ = _hinge_labels(drawing, necks)
    return _unique([label or f"H{n + 1}" for n, label in enumerate(labels)])


def _unlabelled_necks(drawing: Drawing, necks, fmt) -> list[str]:
    """A warning for each neck the outline's rules found where the drawing names its hinges on the ``hinges``
    layer (flexdyn's export does) but names none there: a body's narrow section read as a hinge (a stage as
    thick as a leaf is long, after a round trip)."""
    labels, count = _hinge_labels(drawing, necks)
    if not count:
        return []
    return [f"warning: the neck at {fmt(neck.at)} ({neck.type}, {_dims(neck)}) is read as hinge 'H{n + 1}', but "
            f"the drawing names its {count} hinge{'s' if count != 1 else ''} on the layer 'hinges' and none "
            "there: it may be a narrow section of a body, not a hinge; check it in the figure"
            for n, (neck, label) in enumerate(zip(necks, labels, strict=True)) if label is None]


def _label(drawing: Drawing, role: str, point, used: set, reach: float) -> str | None:
    """The text on the ``role`` layer nearest ``point`` (within ``reach``), each text used once."""
    best = None
    for i, (r, text, p) in enumerate(drawing.texts):
        d = float(np.hypot(*(p - point)))
        if r == role and text and i not in used and d <= reach and (best is None or d < best[0]):
            best = (d, i, text)
    if best is None:
        return None
    used.add(best[1])
    return best[2]


def _direction(drawing: Drawing, point, reach: float) -> tuple[list[float], bool]:
    """The direction of the port-layer LINE starting (or ending) at ``point``; else the default (False)."""
    for start, end in drawing.arrows:
        for a, b in ((start, end), (end, start)):
            if np.hypot(*(a - point)) <= reach and np.hypot(*(b - a)) > reach:
                d = (b - a) / np.hypot(*(b - a))
                return [float(d[0]), float(d[1])], True
    return list(DEFAULT_DIRECTION), False


def _sensor_mass(text: str | None) -> tuple[str | None, float]:
    """A sensor label ``NAME`` or ``NAME (MASS)``: the name and the mass in kg (0 when not given)."""
    if text is None:
        return None, 0.0
    match = re.fullmatch(r"(.*?)\s*\((.+)\)", text)
    if match is None:
        return text, 0.0
    return match[1] or None, float(to_si(match[2], "kg", name=f"sensor label '{text}'"))


def _ports(drawing: Drawing, pieces, names, reach: float, label_reach: float, fmt):
    """[[port]] and [[sensor]] entries from the POINT marks, and notes on their directions."""
    ports, sensors, notes, used = [], [], [], set()
    marks = [("port", p) for p in drawing.points["port"]] + [("sensor", p) for p in drawing.points["sensor"]]
    for role, point in marks:
        on = next((q for q in ports if np.hypot(*(np.asarray(q["at"]) - point)) <= reach), None)
        if on is None:
            k = _nearest_piece(point, pieces, reach)
            if k is None:
                raise InputError(f"the {role} point at {fmt(point)} is on no body (outside the part, or on a "
                                 "hinge)", parameter="drawing")
            name = _label(drawing, "port", point, used, label_reach) if role == "port" else None
            direction, given = _direction(drawing, point, reach)
            on = {"name": name or f"{role} {len(ports) + 1}", "body": names[k],
                  "at": [float(point[0]), float(point[1])], "direction": direction}
            ports.append(on)
            if not given:
                notes.append(f"port '{on['name']}': direction +y by default (no LINE on the layer 'port' "
                             "starts at its point); check it")
        if role == "sensor":
            name, mass = _sensor_mass(_label(drawing, "sensor", point, used, label_reach))
            sensors.append({"name": name or f"sensor {len(sensors) + 1}", "port": on["name"], "mass": mass})
            if mass == 0:
                notes.append(f"sensor '{sensors[-1]['name']}': mass 0 (label it 'NAME (5 g)' in the drawing, "
                             "or set it here)")
    for entries in (ports, sensors):
        for entry, unique in zip(entries, _unique([e["name"] for e in entries]), strict=True):
            entry["name"] = unique
    return ports, sensors, notes


def _hinge_entry(name: str, neck: Neck, ends, names) -> dict:
    return {"name": name, "between": [names[ends[0]], names[ends[1]]],
            "at": [float(neck.at[0]), float(neck.at[1])], "axis": float(neck.axis),
            "profile": {"type": neck.type, **{k: float(v) for k, v in neck.params.items()}}}


def _body_entry(name: str, piece, fixed: bool) -> dict:
    from shapely.geometry.polygon import orient

    piece = orient(piece)
    entry = {"name": name, "fixed": fixed, "outline": [list(p) for p in piece.exterior.coords[:-1]]}
    if piece.interiors:
        entry["holes"] = [[list(p) for p in ring.coords[:-1]] for ring in piece.interiors]
    return entry


def _dims(neck: Neck) -> str:
    return ", ".join(f"{k} {v * 1e3:.6g} mm" for k, v in neck.params.items())


def _commented(mech, drawing: Drawing, necks, notes, fmt) -> str:
    """The writer's TOML with a header and a line of provenance above each body and hinge."""
    header = [f"# Imported by `flexdyn import` from {Path(drawing.source).name} (drawing unit {drawing.unit}, from "
              f"{drawing.unit_source}). Everything below is in SI (length_unit = \"m\").",
              f"# {len(necks)} hinge(s) recognised from the outline's notches; {len(mech.bodies)} bodies: the "
              "material between them. Not in a drawing, so not here:", "# damping, actuators, point masses "
              "(add them: docs/mechanism.md).", *[f"# {note}" for note in notes]]
    comments = {"body": [f"# {b.name}: {'fixed, ' if b.fixed else ''}{b.mass * 1e3:.6g} g" for b in mech.bodies],
                "hinge": [f"# {h.name}: {n.type} notch at {fmt(n.at)}, axis {math.degrees(n.axis):.6g} deg, "
                          f"{_dims(n)}" for h, n in zip(mech.hinges, necks, strict=True)]}
    lines, seen = [], {"body": 0, "hinge": 0}
    for row in dumps(mech).splitlines():
        kind = row[2:-2] if row.startswith("[[") else None
        if kind in seen and seen[kind] < len(comments[kind]):
            lines.append(comments[kind][seen[kind]])
            seen[kind] += 1
        lines.append(row)
    return "\n".join([*header, *lines]) + "\n"


def _extent(drawing: Drawing) -> float:
    from .curves import flatten

    points = np.vstack([flatten(c) for c in drawing.curves])
    return float(np.hypot(*np.ptp(points, axis=0))) or 1.0


def import_dxf(path: str | Path, *, thickness: float, material: str, ground=(), layer: str | None = None,
               units: str | None = None, tolerance: float | None = None, name: str | None = None,
               options: dict | None = None) -> DxfImport:
    """A mechanism description from a DXF drawing of the part's outline.

    Parameters
    ----------
    path : str or Path
        The DXF file.
    thickness : float
        Plate thickness, m.
    material : str
        A material preset (:data:`flexdyn.materials.PRESETS`).
    ground : sequence of (float, float)
        Points in the drawing's unit; the bodies containing them are fixed (default: the bodies marked on the
        layer ``ground``, else the largest).
    layer : str, optional
        Read the outline from this layer only.
    units : str, optional
        The drawing unit, overriding ``$INSUNITS``.
    tolerance : float, optional
        Length tolerance in the drawing's unit: curve ends closer than this are joined, and radii, alignments
        and widths are compared to it (default 1e-6 of the drawing's diagonal).
    name : str, optional
        The mechanism's name (default: the file's stem).
    options : dict, optional
        How the caller names ``units``, ``ground`` in messages (the command line: its flags).

    Returns
    -------
    DxfImport

    Raises
    ------
    InputError
        An unreadable or empty drawing, an open or self-crossing outline, a neck of no known type, a hinge
        whose ends touch one body, a marker on no body, or a description the loader refuses.

    Examples
    --------
    >>> import tempfile, ezdxf
    >>> doc = ezdxf.new(units=4)          # mm; a 60 x 10 lever on a 20 x 30 block, joined by a circular notch
    >>> pts = [(-24.7, -15, 0), (-4.7, -15, 0), (-4.7, -5, -1), (4.7, -5, 0), (64.7, -5, 0), (64.7, 5, 0),
    ...        (4.7, 5, -1), (-4.7, 5, 0), (-4.7, 15, 0), (-24.7, 15, 0)]
    >>> _ = doc.modelspace().add_lwpolyline(pts, format="xyb", close=True)
    >>> path = tempfile.mkdtemp() + "/lever.dxf"; doc.saveas(path)
    >>> result = import_dxf(path, thickness=10e-3, material="AISI 1045")
    >>> [(h.profile.type, round(h.profile.params["R"] * 1e3, 9), round(h.profile.params["t"] * 1e3, 9))
    ...  for h in result.mechanism.hinges]
    [('circular', 4.7, 0.6)]
    >>> [b.name for b in result.mechanism.bodies if b.fixed]
    ['ground']
    """
    options = {"units": "units", "ground": "ground", **(options or {})}
    drawing = read_dxf(path, units=units, layer=layer, units_option=options["units"])
    try:
        return _recognised(drawing, path, thickness=thickness, material=material, ground=ground,
                           tolerance=tolerance, name=name)
    except InputError as error:
        raise _named(error, drawing.source) from None


def _recognised(drawing: Drawing, path, *, thickness: float, material: str, ground, tolerance, name) -> DxfImport:
    """:func:`import_dxf` after reading: the outline's loops, necks, bodies, marks, and the description."""
    extent = _extent(drawing)
    fmt = _formatter(drawing, extent)
    tol = 1e-6 * extent if tolerance is None else float(tolerance) * drawing.scale
    loops, region = part_region(join_loops(drawing.curves, tol, fmt), fmt)
    necks = find_necks(loops, region, tol, fmt)
    pieces = _cut(region, necks, tol)
    _unrecognised_neck(pieces, fmt)
    if not necks:
        raise InputError(f"{drawing.source}: no hinge recognised in the outline (a notch hinge is two facing "
                         "notch flanks across a thin neck; docs/cad.md lists the rules)", parameter="drawing")
    reach = 10 * tol
    ends = _between(necks, pieces, reach, fmt)
    fixed, why = _fixed(drawing, pieces, ground, reach, fmt)
    names = _body_names(drawing, pieces, fixed, reach)
    ports, sensors, notes = _ports(drawing, pieces, names, reach, 0.05 * extent, fmt)
    notes = [*([f"warning: {drawing.unit_warning}"] if drawing.unit_warning else []),
             *_unlabelled_necks(drawing, necks, fmt), f"fixed: {', '.join(names[k] for k in sorted(fixed))}, {why}",
             *notes]
    data = {"name": name or Path(path).stem, "description": f"imported from the drawing {Path(path).name}",
            "length_unit": "m", "material": material, "plate": {"thickness": float(thickness)},
            "body": [_body_entry(names[k], p, k in fixed) for k, p in enumerate(pieces)],
            "hinge": [_hinge_entry(n, neck, e, names)
                      for n, neck, e in zip(_hinge_names(drawing, necks), necks, ends, strict=True)]}
    if ports:
        data["port"] = ports
    if sensors:
        data["sensor"] = sensors
    mech = from_dict(data, source=str(path))
    return DxfImport(mech, tuple(necks), drawing, _commented(mech, drawing, necks, notes, fmt), tuple(notes))
