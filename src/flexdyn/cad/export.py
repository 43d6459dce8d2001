"""Export a described part: DXF and SVG of its cut outline, STEP of the plate, the CalculiX deck of its FE model.

The DXF holds the cut contour on the layer ``outline`` (one closed LWPOLYLINE per loop, notches as true arcs by
their bulges; LINE, ARC and ELLIPSE entities when an elliptical or a sampled notch needs them), and marks that
``flexdyn import`` reads back: the bodies' outlines and names on ``bodies``, a POINT in each fixed body on
``ground``, the hinges' outlines, axes and names on ``hinges``, each port as a POINT, a LINE along its direction
and its name on ``port``, and each sensor as a POINT with ``NAME (MASS)`` on ``sensor``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from . import curves as cv
from ._occ import occ_model
from .outline import cut_outline, hinge_flanks

__all__ = ["FORMATS", "SUFFIXES", "dropped", "export", "format_for", "plate_volume", "step_volume", "write_dxf",
           "write_inp", "write_step", "write_svg"]

#: The export formats and what each writes.
FORMATS = {"dxf": "the cut outline with true arcs, and layers for bodies, hinges, ports (wire EDM, CAD)",
           "svg": "a drawing of the cut outline, bodies and hinges named",
           "step": "the plate extruded to its thickness (gmsh's OpenCASCADE kernel)",
           "inp": "the CalculiX input deck of the FE model (modal)"}

#: The file name endings of each format (the first is the one to suggest).
SUFFIXES = {"dxf": (".dxf",), "svg": (".svg",), "step": (".step", ".stp"), "inp": (".inp",)}

_INSUNITS = {"mm": (4, 1e-3), "m": (6, 1.0), "in": (1, 0.0254), "um": (13, 1e-6), "cm": (5, 1e-2)}


def format_for(path: str | Path, format: str | None = None, option: str = "path") -> str:
    """The format to write ``path`` in: ``format`` when its suffix is that format's, else the format of the suffix.

    Parameters
    ----------
    path : str or Path
        The file to write.
    format : {"dxf", "svg", "step", "inp"}, optional
        The format asked for (default: the one the suffix names).
    option : str
        How the caller names ``path`` in messages (the command line: ``--out``).

    Returns
    -------
    str
        A key of :data:`FORMATS`.

    Raises
    ------
    InputError
        ``path`` is a folder, its suffix is another format's, or names none (and ``format`` is not given).

    Examples
    --------
    >>> format_for("lever.STP"), format_for("lever.dxf", "dxf")
    ('step', 'dxf')
    >>> format_for("lever.dxf", "svg", "--out")
    Traceback (most recent call last):
        ...
    flexdyn.errors.InputError: --out lever.dxf: ends in .dxf, a DXF file's name, but the format is svg (an SVG file, ...
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{option} {path}: is a folder; give the file to write (e.g. {path / 'part.dxf'})",
                         parameter="path")
    suffix = path.suffix.lower()
    named = next((f for f, ends in SUFFIXES.items() if suffix in ends), None)
    if format is not None and format not in FORMATS:
        raise InputError(f"format '{format}': must be one of {', '.join(FORMATS)}", parameter="format")
    if format is not None and named == format:
        return format
    if format is None and named is not None:
        return named
    ends = " or ".join(SUFFIXES[format]) if format else None
    flag = "--format" if option.startswith("--") else "format"
    what = f"ends in {suffix}, a{'n' if named in ('svg', 'inp') else ''} {named.upper()} file's name" if named \
        else (f"ends in {suffix}, no format's name" if suffix else "has no suffix")
    if format is None:
        raise InputError(f"{option} {path}: {what}; name the file for the format to write "
                         f"({', '.join(e for ends in SUFFIXES.values() for e in ends)})", parameter="format")
    kind = "a" + ("n" if format in ("svg", "inp") else "") + f" {format.upper()} file"
    raise InputError(f"{option} {path}: {what}, but the format is {format} ({kind}, whose name ends in {ends}): "
                     f"name it {path.with_suffix(SUFFIXES[format][0]).name}"
                     + (f" or give {flag} {named}" if named else ""), parameter="format")


def dropped(mech, format: str) -> tuple[str, ...]:
    """What of ``mech`` a file of ``format`` cannot carry, one line per kind (empty when it carries everything).

    Parameters
    ----------
    mech : Mechanism
        The description.
    format : {"dxf", "svg", "step", "inp"}
        The file written.

    Returns
    -------
    tuple of str
        E.g. "the actuator 'piezo' (stiffness 2e+07 N/m ...)": a description read back from the file lacks them.

    Examples
    --------
    >>> import flexdyn as fd
    >>> for line in dropped(fd.load_example("single-hinge-lever"), "svg"):
    ...     print(line)
    the material (AISI 1045) and the plate thickness (10 mm)
    the ports 'tip'
    the damping: modal damping ratios 0.0088
    """
    kinds = {"dxf": ("material", "point masses", "actuators", "damping"),
             "svg": ("material", "ports", "sensors", "point masses", "actuators", "damping"),
             "step": ("names", "material", "ports", "sensors", "point masses", "actuators", "damping"),
             "inp": ("damping",)}[format]
    lines = []
    for kind in kinds:
        line = _dropped_line(mech, kind, format)
        if line:
            lines.append(line)
    return tuple(lines)


def _dropped_line(mech, kind: str, format: str) -> str | None:
    """One line of :func:`dropped`, or None when ``mech`` has nothing of ``kind``."""
    names = lambda items: ", ".join(f"'{i.name}'" for i in items)  # noqa: E731
    if kind == "material":
        plate = "" if format == "step" else f" and the plate thickness ({mech.thickness * 1e3:.6g} mm)"
        hint = ": give them to flexdyn import as --material and --thickness" if format == "dxf" else ""
        return f"the material ({mech.material.name}){plate}{hint}"
    if kind == "names":
        return "the names of the bodies, hinges and ports, and which bodies are fixed (one solid)"
    if kind == "ports" and mech.ports:
        return f"the ports {names(mech.ports)}"
    if kind == "sensors" and mech.sensors:
        return f"the sensors {names(mech.sensors)} and their masses"
    if kind == "point masses" and mech.point_masses:
        return f"the point masses {names(mech.point_masses)} ({sum(p.mass for p in mech.point_masses) * 1e3:.6g} g)"
    if kind == "actuators" and mech.actuators:
        return f"the actuators {names(mech.actuators)} (" + ", ".join(
            f"{a.stiffness:.4g} N/m" for a in mech.actuators) + "): their stiffness and moving mass"
    if kind == "damping":
        hinges = [h for h in mech.hinges if h.damping]
        parts = ([mech.damping.description] if mech.damping.modal or mech.damping.rayleigh else []) + \
            ([f"the hinge dampers {names(hinges)}"] if hinges else []) + \
            ([f"the actuator damping of {names([a for a in mech.actuators if a.damping])}"]
             if any(a.damping for a in mech.actuators) else [])
        return f"the damping: {'; '.join(parts)}" if parts else None
    return None


def _unit(units: str) -> tuple[int, float]:
    if units not in _INSUNITS:
        raise InputError(f"units '{units}': must be one of {', '.join(_INSUNITS)}", parameter="units")
    return _INSUNITS[units]


def _bulge_points(loop, scale: float) -> list[tuple[float, float, float]] | None:
    """The loop as LWPOLYLINE vertices (x, y, bulge), or None when a curve is not a line or an arc."""
    if any(c.kind not in ("line", "arc") for c in loop):
        return None
    return [(float(c.start[0] / scale), float(c.start[1] / scale),
             math.tan(c.sweep / 4) if c.kind == "arc" else 0.0) for c in loop]


def _add_curve(msp, curve: cv.Curve, scale: float, layer: str) -> None:
    """One curve as a DXF entity (arcs and ellipses counter-clockwise, as DXF has them)."""
    attribs = {"layer": layer}
    if curve.kind == "line":
        msp.add_line(tuple(curve.start / scale), tuple(curve.end / scale), dxfattribs=attribs)
    elif curve.kind == "polyline":
        msp.add_lwpolyline([tuple(p) for p in curve.points / scale], dxfattribs=attribs)
    elif curve.kind == "arc":
        lo, hi = sorted((curve.theta, curve.theta + curve.sweep))
        msp.add_arc(tuple(curve.center / scale), curve.radius / scale, math.degrees(lo), math.degrees(hi),
                    dxfattribs=attribs)
    else:
        lo, hi = sorted((curve.theta, curve.theta + curve.sweep))
        radius, ratio, angle = curve.radius, curve.ratio, curve.angle
        if ratio > 1:  # DXF's major axis is the longer one: turn the frame by 90 deg
            radius, ratio, angle, lo, hi = radius * ratio, 1 / ratio, angle + math.pi / 2, lo - math.pi / 2, \
                hi - math.pi / 2
        major = (radius * math.cos(angle) / scale, radius * math.sin(angle) / scale, 0.0)
        msp.add_ellipse(tuple(curve.center / scale), major, ratio, lo, hi, dxfattribs=attribs)


def _loop_entities(msp, loop, scale: float, layer: str) -> None:
    points = _bulge_points(loop, scale)
    if points is not None:
        msp.add_lwpolyline(points, format="xyb", close=True, dxfattribs={"layer": layer})
    else:
        for curve in loop:
            _add_curve(msp, curve, scale, layer)


def _extent(mech) -> float:
    points = np.vstack([b.outline for b in mech.bodies if b.outline is not None])
    return float(np.hypot(*np.ptp(points, axis=0)))


def _label_point(body):
    from shapely.geometry import Polygon

    return np.array(Polygon(body.outline, body.holes).representative_point().coords[0])


def _marks(msp, mech, scale: float) -> None:
    """The layers flexdyn import reads back: body names, ground points, hinges, ports, sensors."""
    size = 0.02 * _extent(mech) / scale
    for body in mech.bodies:
        msp.add_lwpolyline([tuple(p) for p in body.outline / scale], close=True, dxfattribs={"layer": "bodies"})
        where = tuple(_label_point(body) / scale)
        msp.add_text(body.name, height=size, dxfattribs={"layer": "bodies", "insert": where})
        if body.fixed:
            msp.add_point(where, dxfattribs={"layer": "ground"})
    for hinge in mech.hinges:
        for side in hinge_flanks(hinge):
            for curve in side:
                _add_curve(msp, curve, scale, "hinges")
        d = np.array([math.cos(hinge.axis), math.sin(hinge.axis)]) * float(hinge.profile.length) / 2
        at = np.asarray(hinge.at)
        msp.add_line(tuple((at - d) / scale), tuple((at + d) / scale), dxfattribs={"layer": "hinges"})
        msp.add_text(hinge.name, height=size / 2, dxfattribs={"layer": "hinges", "insert": tuple(at / scale)})
    for port in mech.ports:
        at = np.asarray(port.at) / scale
        msp.add_point(tuple(at), dxfattribs={"layer": "port"})
        msp.add_line(tuple(at), tuple(at + 2.5 * size * np.asarray(port.direction)), dxfattribs={"layer": "port"})
        msp.add_text(port.name, height=size, dxfattribs={"layer": "port", "insert": tuple(at)})
    for sensor in mech.sensors:
        at = np.asarray(mech.port(sensor.port).at) / scale
        msp.add_point(tuple(at), dxfattribs={"layer": "sensor"})
        msp.add_text(f"{sensor.name} ({sensor.mass * 1e3:.12g} g)", height=size,
                     dxfattribs={"layer": "sensor", "insert": tuple(at)})


def write_dxf(mech, path: str | Path, units: str = "mm", marks: bool = True) -> Path:
    """Write the part's cut outline as a DXF drawing (and the marks ``flexdyn import`` reads back).

    Parameters
    ----------
    mech : Mechanism
        Every body drawn, every hinge with a profile and a placement.
    path : str or Path
        The ``.dxf`` file.
    units : {"mm", "m", "in", "um", "cm"}
        The drawing unit (``$INSUNITS`` says it).
    marks : bool
        Add the layers ``bodies``, ``ground``, ``hinges``, ``port``, ``sensor`` (names, fixed bodies, ports).

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile, ezdxf, flexdyn as fd
    >>> path = write_dxf(fd.load_example("single-hinge-lever"), tempfile.mkdtemp() + "/lever.dxf")
    >>> doc = ezdxf.readfile(path)
    >>> [(e.dxftype(), e.dxf.layer, sum(int(b != 0) for *_, b in e.get_points("xyb")))
    ...  for e in doc.modelspace().query("LWPOLYLINE[layer=='outline']")]
    [('LWPOLYLINE', 'outline', 2)]
    """
    import ezdxf

    code, scale = _unit(units)
    doc = ezdxf.new("R2010", units=code)
    for name, color in (("outline", 7), ("bodies", 8), ("ground", 3), ("hinges", 1), ("port", 5), ("sensor", 6)):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    for loop in cut_outline(mech).loops:
        _loop_entities(msp, loop, scale, "outline")
    if marks:
        _marks(msp, mech, scale)
    path = Path(path)
    doc.saveas(path)
    return path


def _svg_path(loop, flip) -> str:
    """An SVG path of a loop (y up in the part, down in SVG: arcs change their sense), mm."""
    x0, y0 = flip(loop[0].start)
    parts = [f"M {x0:.6f} {y0:.6f}"]
    for c in loop:
        x, y = flip(c.end)
        if c.kind in ("arc", "ellipse"):
            rx, ry = c.radius * 1e3, c.radius * c.ratio * 1e3
            large = int(abs(c.sweep) > math.pi)
            sweep = int(c.sweep < 0)  # counter-clockwise in the part is clockwise on the screen
            parts.append(f"A {rx:.6f} {ry:.6f} {-math.degrees(c.angle):.6f} {large} {sweep} {x:.6f} {y:.6f}")
        elif c.kind == "polyline":
            parts += [f"L {px:.6f} {py:.6f}" for px, py in (flip(p) for p in c.points[1:])]
        else:
            parts.append(f"L {x:.6f} {y:.6f}")
    return " ".join(parts) + " Z"


def write_svg(mech, path: str | Path) -> Path:
    """Write an SVG drawing of the part's cut outline (true arcs), mm, with the bodies and hinges named.

    Parameters
    ----------
    mech : Mechanism
        Every body drawn, every hinge with a profile and a placement.
    path : str or Path
        The ``.svg`` file.

    Returns
    -------
    Path
    """
    from xml.sax.saxutils import escape

    cut = cut_outline(mech)
    x0, y0, x1, y1 = (v * 1e3 for v in cut.region.bounds)
    pad = 0.05 * max(x1 - x0, y1 - y0)
    flip = lambda p: (float(p[0]) * 1e3, -float(p[1]) * 1e3)  # noqa: E731
    size = 0.025 * max(x1 - x0, y1 - y0)
    rows = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{x1 - x0 + 2 * pad:.3f}mm" '
            f'height="{y1 - y0 + 2 * pad:.3f}mm" viewBox="{x0 - pad:.6f} {-y1 - pad:.6f} {x1 - x0 + 2 * pad:.6f} '
            f'{y1 - y0 + 2 * pad:.6f}">', f"<title>{escape(mech.name)}: cut outline</title>",
            '<path fill="#9ec5e8" fill-rule="evenodd" stroke="black" stroke-width="0.1" d="'
            + " ".join(_svg_path(loop, flip) for loop in cut.loops) + '"/>']
    for body in mech.bodies:
        x, y = flip(_label_point(body))
        rows.append(f'<text x="{x:.4f}" y="{y:.4f}" font-size="{size:.3f}" text-anchor="middle">'
                    f'{escape(body.name)}{" (fixed)" if body.fixed else ""}</text>')
    for hinge in mech.hinges:
        x, y = flip(hinge.at)
        rows.append(f'<circle cx="{x:.4f}" cy="{y:.4f}" r="{size / 5:.4f}" fill="#c0392b"/>')
        rows.append(f'<text x="{x:.4f}" y="{y - size / 2:.4f}" font-size="{size * 0.7:.3f}" fill="#8a3b0f" '
                    f'text-anchor="middle">{escape(hinge.name)}</text>')
    path = Path(path)
    path.write_text("\n".join([*rows, "</svg>"]) + "\n")
    return path


def plate_volume(mech) -> float:
    """The part's volume from its description: the bodies' areas and the hinges' necks, times the thickness.

    Parameters
    ----------
    mech : Mechanism
        Every body drawn, every hinge with a profile.

    Returns
    -------
    float
        m^3; the integral of each neck's thickness h(x) over its length by adaptive quadrature (1e-13 relative).
    """
    from scipy.integrate import quad

    from ..mechanism import section_properties

    area = sum(section_properties(b.outline, b.holes).area for b in mech.bodies)
    for hinge in mech.hinges:
        half = float(hinge.profile.length) / 2
        area += quad(lambda x, p=hinge.profile: float(p.thickness(x)), -half, half, epsabs=0, epsrel=1e-13,
                     limit=200)[0]
    return area * mech.thickness


def write_step(mech, path: str | Path) -> Path:
    """Write the plate, extruded to its thickness, as STEP through gmsh's OpenCASCADE kernel.

    The plane part is built as the FE mesher builds it (:mod:`flexdyn.fem.geometry`: the bodies and each hinge's
    zone, notches as true arcs), fused into one face and extruded along z.

    Parameters
    ----------
    mech : Mechanism
        Every body drawn, every hinge with a profile and a placement.
    path : str or Path
        The ``.step`` file.

    Returns
    -------
    Path
    """
    from ..fem.geometry import add_body, add_hinge_zone, check_meshable, hinge_zone
    from ..fem.solid import quiet_stdout  # OpenCASCADE's STEP writer prints on file descriptor 1

    check_meshable(mech)
    path = Path(path)
    if path.suffix.lower() not in (".step", ".stp"):
        raise InputError(f"{path}: a STEP file's name ends in .step or .stp (gmsh picks the format by it)",
                         parameter="path")
    with occ_model(f"flexdyn-export-{id(mech)}") as gmsh:
        occ = gmsh.model.occ
        faces = [(2, add_body(gmsh, b)) for b in mech.bodies]
        faces += [(2, add_hinge_zone(gmsh, hinge_zone(h), h.profile)) for h in mech.hinges]
        fused, _ = occ.fuse(faces[:1], faces[1:]) if len(faces) > 1 else (faces, None)
        occ.extrude(fused, 0.0, 0.0, float(mech.thickness))
        occ.synchronize()
        with quiet_stdout():
            gmsh.write(str(path))
    return path


def step_volume(path: str | Path) -> float:
    """The volume of the solids in a STEP file, as gmsh's OpenCASCADE kernel reads it, m^3 (the file's unit).

    Parameters
    ----------
    path : str or Path
        A STEP file.

    Returns
    -------
    float

    Raises
    ------
    InputError
        The file is missing, OpenCASCADE cannot read it, or it holds no solid (its own report is kept off the
        terminal: one message says it).
    """
    from ..fem.solid import quiet_stdout  # OpenCASCADE's STEP reader prints its errors on file descriptor 1

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file", parameter="path")
    with occ_model(f"flexdyn-read-{id(path)}") as gmsh:
        try:
            with quiet_stdout():
                entities = gmsh.model.occ.importShapes(str(path))
        except Exception as error:  # gmsh raises a bare Exception with OpenCASCADE's last error
            raise InputError(f"{path}: not a STEP file OpenCASCADE reads ({error})", parameter="path") from None
        gmsh.model.occ.synchronize()
        solids = [(d, t) for d, t in entities if d == 3]
        if not solids:
            raise InputError(f"{path}: no solid in the STEP file (OpenCASCADE read {len(entities)} shapes: not a "
                             "STEP file of a part, or a syntax error in it)", parameter="path")
        return float(sum(gmsh.model.occ.getMass(d, t) for d, t in solids))


def write_inp(mech, path: str | Path, idealization: str = "plane-stress", n_modes: int = 6,
              elements_across_neck: float = 4.0) -> Path:
    """Write the CalculiX input deck of the part's FE model (:func:`flexdyn.fem.calculix.write_deck`, modal).

    Parameters
    ----------
    mech : Mechanism
        The description.
    path : str or Path
        The ``.inp`` file (its stem names the CalculiX job).
    idealization : {"plane-stress", "plane-strain", "3d"}
        As for ``flexdyn fem``.
    n_modes : int
        Modes the deck asks for.
    elements_across_neck : float
        Mesh density, as for ``flexdyn fem``.

    Returns
    -------
    Path
    """
    from ..fem import build, mesh
    from ..fem.calculix import write_deck

    fmesh = mesh(mech, elements_across_neck=elements_across_neck, dim=3 if idealization == "3d" else 2)
    model = build(mech, fmesh, idealization=idealization)
    return write_deck(model, path, analysis="modal", n_modes=n_modes)


def export(mech, format: str | None, path: str | Path, units: str = "mm", **options) -> Path:
    """Write ``mech`` in one of :data:`FORMATS`.

    Parameters
    ----------
    mech : Mechanism
        The description.
    format : {"dxf", "svg", "step", "inp"} or None
        What to write (None: the format ``path``'s suffix names).
    path : str or Path
        The file; its suffix is the format's (:data:`SUFFIXES`).
    units : str
        The DXF's drawing unit.
    **options
        For ``inp``: ``idealization``, ``n_modes``, ``elements_across_neck``.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        ``format`` is none of :data:`FORMATS`, or ``path``'s suffix is another format's (:func:`format_for`).
    """
    format = format_for(path, format)
    if format == "dxf":
        return write_dxf(mech, path, units=units)
    if format == "svg":
        return write_svg(mech, path)
    if format == "step":
        return write_step(mech, path)
    return write_inp(mech, path, **options)
