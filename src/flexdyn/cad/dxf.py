"""Read a DXF drawing (ezdxf) into curves, marker points and texts, in metres.

What is read from the model space (blocks inserted there are exploded):

- the outline: LINE, ARC, CIRCLE, ELLIPSE, LWPOLYLINE and POLYLINE (their bulges become true arcs), SPLINE
  (flattened to within ``spline_tolerance``), on every layer but the annotation layers, or on ``layer`` only;
- markers: POINT entities on the layers ``port``, ``sensor`` and ``ground`` (plural names work too), LINE
  entities on ``port`` starting at a port point (its direction);
- names: TEXT and MTEXT on the layers ``bodies``, ``ground``, ``hinges``, ``port`` and ``sensor``.

The drawing unit is ``$INSUNITS`` unless ``units`` is given; a unitless drawing needs ``units``. A ``units``
that contradicts the unit the drawing declares is taken, with a warning (``Drawing.unit_warning``).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..units import to_si
from . import curves as cv

__all__ = ["ANNOTATION_LAYERS", "Drawing", "read_dxf"]

#: Layers whose entities are marks and names, never part of the outline (lower case; plurals too).
ANNOTATION_LAYERS = {"port": "port", "ports": "port", "sensor": "sensor", "sensors": "sensor", "bodies": "bodies",
                     "body": "bodies", "hinges": "hinges", "hinge": "hinges"}
_GROUND = {"ground", "grounds", "fixed"}
#: $INSUNITS codes of lengths: (name, metres per unit), exact (ezdxf's factors are rounded to 10 digits).
_INSUNITS = {1: ("in", 0.0254), 2: ("ft", 0.3048), 4: ("mm", 1e-3), 5: ("cm", 1e-2), 6: ("m", 1.0),
             8: ("uin", 2.54e-8), 9: ("mil", 2.54e-5), 13: ("um", 1e-6), 14: ("dm", 0.1)}
_OUTLINE_TYPES = {"LINE", "ARC", "CIRCLE", "ELLIPSE", "LWPOLYLINE", "POLYLINE", "SPLINE"}


@dataclass(frozen=True)
class Drawing:
    """The outline curves, marker points and texts of a DXF file, m.

    Attributes
    ----------
    source : str
        The file read.
    curves : tuple of Curve
        The outline's pieces, in the order drawn.
    points : dict of str to list of ndarray
        POINT markers by role: ``"port"``, ``"sensor"``, ``"ground"``, m.
    arrows : tuple of (ndarray, ndarray)
        LINE entities on the port layer (start, end), m.
    texts : tuple of (str, str, ndarray)
        (role, text, insertion point): role ``"bodies"``, ``"ground"``, ``"hinges"``, ``"port"``, ``"sensor"``.
    unit : str
        The drawing unit (``"mm"``, ``"in"``, ...).
    scale : float
        Metres per drawing unit.
    unit_source : str
        Where the unit came from (``$INSUNITS = 4`` or ``--units``).
    ignored : dict of str to int
        Entity types skipped, with their counts.
    unit_warning : str or None
        When ``units`` overrode a different unit the drawing declares: what it declares and by what factor every
        length is read differently (None otherwise).
    """

    source: str
    curves: tuple
    points: dict
    arrows: tuple
    texts: tuple
    unit: str
    scale: float
    unit_source: str
    ignored: dict = field(default_factory=dict)
    unit_warning: str | None = None

    def __repr__(self) -> str:
        return f"<Drawing {self.source}: {len(self.curves)} curves, unit {self.unit}>"


def _units(doc, units: str | None, option: str, path: Path) -> tuple[str, float, str]:
    """The drawing unit: ``units`` if given, else ``$INSUNITS``; (name, metres per unit, where it came from)."""
    code = int(doc.header.get("$INSUNITS", 0))
    if units is not None:
        return units, float(to_si(f"1 ({units})", "m", name=option)), option
    if code not in _INSUNITS:
        raise InputError(f"{path}: the drawing states no length unit flexdyn knows ($INSUNITS = {code}): give its unit "
                         f"with {option} (mm, in, ...)", parameter="units")
    name, scale = _INSUNITS[code]
    return name, scale, f"$INSUNITS = {code}"


def _override(doc, path: Path, unit: str, scale: float, option: str) -> str | None:
    """The warning when ``option`` gives a unit other than the one the drawing declares (None when they agree or
    the drawing declares none): the user's word is taken, and told what it changes."""
    code = int(doc.header.get("$INSUNITS", 0))
    if code not in _INSUNITS or math.isclose(_INSUNITS[code][1], scale, rel_tol=1e-12):
        return None
    declared, factor = _INSUNITS[code][0], scale / _INSUNITS[code][1]
    return (f"{path.name} declares its unit as {declared} ($INSUNITS = {code}); {option} {unit} overrides it: "
            f"every length is read {factor:.6g} times what the drawing says (drop {option} to use {declared})")


def _xy(vec, scale: float) -> np.ndarray:
    return np.array([vec[0], vec[1]], dtype=float) * scale


def _arc_curve(e, scale: float, layer: str) -> cv.Curve:
    """An ARC or CIRCLE as a curve in world coordinates (an arc seen from below, extrusion -z, runs clockwise)."""
    ocs = e.ocs()
    center = _xy(ocs.to_wcs(e.dxf.center), scale)
    radius = float(e.dxf.radius) * scale
    if e.dxftype() == "CIRCLE":
        return cv.arc(center, radius, 0.0, 2 * math.pi, layer)
    sweep = math.radians((e.dxf.end_angle - e.dxf.start_angle) % 360.0) or 2 * math.pi
    start = _xy(e.start_point, scale) - center
    theta = math.atan2(start[1], start[0])
    return cv.arc(center, radius, theta, sweep if e.dxf.extrusion[2] >= 0 else -sweep, layer)


def _ellipse_curve(e, scale: float, layer: str) -> cv.Curve:
    center = _xy(e.dxf.center, scale)
    major = _xy(e.dxf.major_axis, scale)
    t0, t1 = float(e.dxf.start_param), float(e.dxf.end_param)
    sweep = (t1 - t0) % (2 * math.pi) or 2 * math.pi
    if e.dxf.extrusion[2] < 0:  # seen from below: the parameter runs clockwise in the plane
        t0, sweep = -t0, -sweep
    return cv.ellipse(center, float(np.hypot(*major)), float(e.dxf.ratio), math.atan2(major[1], major[0]), t0,
                      sweep, layer)


def _entity_curves(e, scale: float, layer: str, spline_tolerance: float) -> list[cv.Curve]:
    kind = e.dxftype()
    if kind == "LINE":
        start, end = _xy(e.dxf.start, scale), _xy(e.dxf.end, scale)
        return [cv.line(start, end, layer)] if np.hypot(*(end - start)) > 0 else []
    if kind in ("ARC", "CIRCLE"):
        return [_arc_curve(e, scale, layer)]
    if kind == "ELLIPSE":
        return [_ellipse_curve(e, scale, layer)]
    if kind == "SPLINE":
        points = np.array([[p[0], p[1]] for p in e.flattening(spline_tolerance / scale)]) * scale
        return [cv.polyline(points, layer)] if len(points) > 1 else []
    out = []  # LWPOLYLINE, POLYLINE: their segments, bulges as arcs
    for part in e.virtual_entities():
        out += _entity_curves(part, scale, layer, spline_tolerance)
    return out


def _entities(msp):
    """The model space's entities with the layer each counts on, blocks exploded (an entity on layer 0 inside
    a block takes the block reference's layer, as CAD programs draw it)."""
    for e in msp:
        if e.dxftype() == "INSERT":
            for part in e.virtual_entities():
                layer = part.dxf.layer if part.dxf.layer != "0" else e.dxf.layer
                yield part, layer
        else:
            yield e, e.dxf.layer


def _open(path: Path):
    import ezdxf

    if not path.is_file():
        raise InputError(f"{path}: no such file", parameter="drawing")
    try:
        return ezdxf.readfile(path)
    except (OSError, UnicodeDecodeError, ValueError, ezdxf.DXFError) as error:
        raise InputError(f"{path}: not a readable DXF file ({type(error).__name__}: {error})",
                         parameter="drawing") from None


def read_dxf(path: str | Path, *, units: str | None = None, layer: str | None = None,
             spline_tolerance: float = 1e-6, units_option: str = "units") -> Drawing:
    """Read the outline, markers and names of a DXF drawing, in metres.

    Parameters
    ----------
    path : str or Path
        The DXF file.
    units : str, optional
        The drawing unit (``"mm"``, ``"in"``); default ``$INSUNITS``.
    layer : str, optional
        Read the outline from this layer only (default: every layer but the annotation layers).
    spline_tolerance : float
        Largest distance between a SPLINE and its flattened polygon, m.
    units_option : str
        How the caller names ``units`` in messages (the command line: ``--units``).

    Returns
    -------
    Drawing

    Raises
    ------
    InputError
        The file is missing or not a DXF, states no unit (and ``units`` is not given), or has no outline.
    """
    path = Path(path)
    doc = _open(path)
    unit, scale, unit_source = _units(doc, units, units_option, path)
    unit_warning = _override(doc, path, unit, scale, units_option) if units is not None else None
    curves, points, arrows, texts, ignored = [], {"port": [], "sensor": [], "ground": []}, [], [], Counter()
    for e, on in _entities(doc.modelspace()):
        kind, key = e.dxftype(), on.strip().lower()
        role = ANNOTATION_LAYERS.get(key, "ground" if key in _GROUND else None)
        if kind == "POINT" and role in points:
            points[role].append(_xy(e.dxf.location, scale))
        elif kind in ("TEXT", "MTEXT") and role is not None:
            text = e.plain_text() if kind == "MTEXT" else e.dxf.text
            texts.append((role, " ".join(str(text).split()), _xy(e.dxf.insert, scale)))
        elif kind == "LINE" and role == "port":
            arrows.append((_xy(e.dxf.start, scale), _xy(e.dxf.end, scale)))
        elif kind in _OUTLINE_TYPES and role not in ANNOTATION_LAYERS.values() and \
                (layer is None or key == layer.strip().lower()):
            curves += _entity_curves(e, scale, on, spline_tolerance)
        else:
            ignored[kind] += 1
    if not curves:
        where = f" on layer '{layer}'" if layer is not None else ""
        raise InputError(f"{path}: no outline{where} (no LINE, ARC, CIRCLE, ELLIPSE, polyline or SPLINE in the "
                         "model space)", parameter="drawing")
    return Drawing(str(path), tuple(curves), points, tuple(arrows), tuple(texts), unit, scale, unit_source,
                   dict(ignored), unit_warning)
