"""Figures of the report: the mechanism with its hinges, mode shapes, hinge stiffness, damped responses.

Every function takes results (numbers in, SI units) and returns a matplotlib Figure built without pyplot
(:func:`new_figure`): importing this module switches no backend, so a notebook keeps its inline one, and a
figure is registered nowhere (it displays in a notebook like any figure). Nothing is drawn twice:
:func:`render` lays a figure out once (inside the one drawing that gives its PNG, when a PNG is wanted) and
writes the SVG from that frozen layout; :func:`save_figure` writes both. Conventions every figure follows
(tested on the report's figures): constrained layout (no clipped title), every numeric axis labelled with its
unit in brackets at the end ("x (mm)", "K (N m/rad)", "(1)" for a ratio), legends outside the data, lengths in mm.

Examples
--------
>>> import numpy as np
>>> fig = velocity_figure({"zeta = 0.01": (np.linspace(0, 1, 50), np.sin(np.linspace(0, 20, 50)))})
>>> len(fig.axes)
1
>>> svg, png = render(fig)
>>> svg[:5] == b"<?xml" and png[:4] == b"\\x89PNG"
True
"""

from __future__ import annotations

import io
import sys
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = [
    "SOURCE_NAMES",
    "fem_mode_shape_figure",
    "frequency_figure",
    "hinge_stiffness_figure",
    "identification_figure",
    "mechanism_figure",
    "new_figure",
    "period_error_figure",
    "prb_mode_shape_figure",
    "render",
    "save_figure",
    "velocity_error_figure",
    "velocity_figure",
]

_MM = 1e3  # drawings in mm
#: display names of the sources of a mode comparison (the keys of ``flexdyn compare --json``)
SOURCE_NAMES = {"prb": "PRB (revolute + torsional spring)", "prb_compliance": "PRB (3-DOF compliance elements)",
                "fem": "FE plane stress", "fem_plane_strain": "FE plane strain", "fem_3d": "FE 3D solid",
                "prb_fe_plane_stress": "PRB (FE plane-stress hinges)",
                "prb_fe_plane_strain": "PRB (FE plane-strain hinges)", "prb_fe_3d": "PRB (FE 3D hinges)",
                "measured": "measured"}
_ACTUATOR = "#6c3483"


class _ReportFigure(Figure):
    """A figure made without pyplot: pyplot knows no number for it (matplotlib's announced ``None``)."""

    number = None


def new_figure(figsize: tuple[float, float], layout: str | None = "constrained") -> Figure:
    """An empty figure for a report, without pyplot: no backend is switched and pyplot does not hold it.

    It draws on an Agg canvas (so that text can be measured before it is saved, and it saves to any format);
    in a notebook it displays as any figure does, and it is freed when no longer referenced (no ``close``).

    Parameters
    ----------
    figsize : tuple of float
        Width and height, inches.
    layout : str or None
        The layout engine ("constrained": titles, labels and outside legends are given room).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = new_figure((4.0, 3.0))
    >>> ax = fig.subplots()
    >>> fig.get_size_inches().tolist(), type(fig.canvas).__name__
    ([4.0, 3.0], 'FigureCanvasAgg')
    """
    fig = _ReportFigure(figsize=figsize, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _png(fig, dpi: int) -> bytes:
    """The PNG of ``fig`` at ``dpi`` from one drawing on an Agg canvas; the layout engine runs inside it.

    ``savefig`` would first draw once without rendering to run the layout, then again to render; drawing on
    an Agg canvas directly does both in one pass. The figure's own canvas and dpi are restored afterwards.
    """
    canvas, original_dpi = fig.canvas, fig.dpi
    agg = FigureCanvasAgg(fig)  # a canvas of our own: no window to resize, whatever backend the figure had
    try:
        fig.dpi = dpi
        buffer = io.BytesIO()
        agg.print_png(buffer)
        return buffer.getvalue()
    finally:
        fig.dpi = original_dpi
        fig.set_canvas(canvas)


def _freeze_layout(fig) -> None:
    """Keep the placement the layout engine found: no engine any more (not even a placeholder, which would
    make ``savefig`` draw once more to lay out nothing)."""
    with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
        fig.set_layout_engine(None)


def _lay_out(fig) -> None:
    """Run the figure's layout engine once, on its own Agg renderer, and freeze the placement it found."""
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
    _freeze_layout(fig)


def render(fig, dpi: int = 110, *, png: bool = True) -> tuple[bytes, bytes | None]:
    """SVG and (optionally) PNG bytes of ``fig`` (or an Axes' figure), laid out once, then closed.

    With ``png`` the PNG is drawn first, on an Agg canvas, and the layout engine (constrained layout) runs inside
    that one drawing; without it the layout engine runs alone. Either way the layout is then frozen, so that the
    SVG shows the same placement and costs one drawing more, not a second layout. A figure held by pyplot is
    closed; one from :func:`new_figure` needs no closing.

    Parameters
    ----------
    fig : matplotlib.figure.Figure or matplotlib.axes.Axes
        The figure (an Axes stands for its figure); closed afterwards.
    dpi : int
        Resolution of the PNG, dots per inch.
    png : bool
        Also draw the PNG (an HTML report embeds the SVG only: it needs no PNG, which costs as much again).

    Returns
    -------
    svg : bytes
        The SVG document.
    png : bytes or None
        The PNG image; None without ``png``.

    Examples
    --------
    >>> fig = new_figure((4.0, 3.0))
    >>> _ = fig.subplots().plot([0.0, 1.0], [0.0, 1.0])
    >>> svg, image = render(fig, png=False)
    >>> svg[:5], image
    (b'<?xml', None)
    """
    fig = getattr(fig, "figure", fig)
    try:
        image = None
        if png:
            image = _png(fig, dpi)
            _freeze_layout(fig)
        else:
            _lay_out(fig)
        svg = io.BytesIO()
        fig.savefig(svg, format="svg")
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")  # a figure drawn by pyplot (another module's plot)
        if pyplot is not None:
            pyplot.close(fig)
    return svg.getvalue(), image


def save_figure(fig, stem: str | Path, dpi: int = 130) -> list[Path]:
    """Write ``stem.svg`` and ``stem.png`` from one layout of ``fig`` (see :func:`render`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure or matplotlib.axes.Axes
        The figure; closed afterwards.
    stem : str or Path
        The path without suffix; its folder must exist.
    dpi : int
        Resolution of the PNG, dots per inch.

    Returns
    -------
    list of Path
        The SVG and the PNG written.
    """
    stem = Path(stem)
    svg, png = render(fig, dpi=dpi)
    paths = [stem.with_name(f"{stem.name}.svg"), stem.with_name(f"{stem.name}.png")]
    paths[0].write_bytes(svg)
    paths[1].write_bytes(png)
    return paths


def _hz(value: float) -> str:
    """A frequency for a label: 5 significant figures, never an exponent below 1 MHz."""
    return f"{value:.5g}" if value < 1e5 else f"{value:,.0f}"


def _hinge_outline(hinge) -> np.ndarray | None:
    """Closed polygon of the notch (both flanks of the neck), m, or None without a profile."""
    profile = hinge.profile
    if profile is None or hinge.at is None:
        return None
    try:
        length = float(profile.length)
        x = np.linspace(-length / 2, length / 2, 81)
        half = 0.5 * np.asarray([profile.thickness(xi) for xi in x], dtype=float)
    except Exception:  # a custom profile without a usable thickness function: draw the marker only
        return None
    local = np.vstack([np.column_stack([x, half]), np.column_stack([x[::-1], -half[::-1]])])
    c, s = np.cos(hinge.axis), np.sin(hinge.axis)
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(hinge.at, dtype=float)


def _extent(mechanism) -> float:
    points = [b.outline for b in mechanism.bodies if b.outline is not None]
    if not points:
        return 1.0
    stacked = np.vstack(points)
    return float(np.ptp(stacked, axis=0).max()) or 1.0


def _aspect(mechanism) -> float:
    """Height over width of the drawn outlines, bounded to [0.25, 1.5]."""
    outlines = [np.asarray(b.outline) for b in mechanism.bodies if b.outline is not None]
    span = np.ptp(np.vstack(outlines), axis=0) if outlines else np.array([1.0, 1.0])
    return float(np.clip(span[1] / max(span[0], 1e-12), 0.25, 1.5))


def _label_point(outline: np.ndarray) -> np.ndarray:
    """A point inside a polygon (its centroid when inside, else shapely's point on the surface), m."""
    try:
        import shapely

        polygon = shapely.Polygon(outline)
        point = polygon.centroid if polygon.contains(polygon.centroid) else polygon.point_on_surface()
        return np.array([point.x, point.y])
    except Exception:  # a degenerate outline: its vertex mean
        return np.asarray(outline, dtype=float).mean(axis=0)


# candidate placements of a label around its point: offset (points) and alignment, tried in order
_PLACES = ((5, 5, "left", "bottom"), (5, -5, "left", "top"), (-5, 5, "right", "bottom"),
           (-5, -5, "right", "top"), (0, 9, "center", "bottom"), (0, -9, "center", "top"),
           (9, 0, "left", "center"), (-9, 0, "right", "center"), (14, 14, "left", "bottom"),
           (-14, -14, "right", "top"))
_CENTRED = ((0, 0, "center", "center"), (0, 8, "center", "center"), (0, -8, "center", "center"))


def _place_labels(ax, labels, obstacles=(), places=_PLACES) -> list:
    """Annotate ``labels`` (text, xy in data units, style) where they overlap no other label.

    ``obstacles`` are artists already drawn (labels, springs, arrows) that the labels must avoid. Each label
    takes the first of ``places`` whose box stays inside the axes and overlaps neither an obstacle nor a label
    placed before it (the first place when every one collides). Returns the annotations.
    """
    fig = ax.figure
    fig.draw_without_rendering()  # the layout as it will be, so that boxes are measured where they will sit
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    taken = [a.get_window_extent(renderer).padded(1) for a in obstacles]
    placed = []
    for text, xy, style in labels:
        best = None
        for dx, dy, ha, va in places:
            note = ax.annotate(text, xy, xytext=(dx, dy), textcoords="offset points", ha=ha, va=va, **style)
            box = note.get_window_extent(renderer).padded(1)
            inside = frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
            if inside and not any(box.overlaps(other) for other in taken):
                best = (note, box)
                break
            note.remove()
        if best is None:
            dx, dy, ha, va = places[0]
            note = ax.annotate(text, xy, xytext=(dx, dy), textcoords="offset points", ha=ha, va=va, **style)
            best = (note, note.get_window_extent(renderer).padded(1))
        taken.append(best[1])
        placed.append(best[0])
    return placed


def _spring(start: np.ndarray, end: np.ndarray, width: float, turns: int = 5) -> np.ndarray:
    """Points of a zigzag spring from ``start`` to ``end`` (straight leads at both ends), same units."""
    axis = end - start
    length = float(np.hypot(*axis)) or 1.0
    along, across = axis / length, np.array([-axis[1], axis[0]]) / length
    s = np.concatenate([[0.0, 0.2], 0.2 + 0.6 * (np.arange(1, 2 * turns) / (2 * turns)), [0.8, 1.0]])
    offset = np.zeros_like(s)
    offset[2:-2] = width * np.where(np.arange(2 * turns - 1) % 2 == 0, 1.0, -1.0)
    return start + np.outer(s * length, along) + np.outer(offset, across)


def _draw_actuators(ax, mechanism, size: float) -> tuple[list, list]:
    """Each actuator as a spring along its port's direction, pushing on the port from a grounded end (mm).

    Returns the labels to place (name, stiffness and moving mass) and the drawn lines (for labels to avoid).
    """
    ports = {p.name: p for p in mechanism.ports}
    labels, drawn = [], []
    for actuator in getattr(mechanism, "actuators", ()):
        port = ports.get(actuator.port)
        if port is None:
            continue
        at = np.asarray(port.at, dtype=float) * _MM
        d = np.asarray(port.direction, dtype=float)
        d = d / (np.hypot(*d) or 1.0)
        length = 0.16 * size * _MM
        base = at - length * d
        coil = _spring(base, at, 0.025 * size * _MM)
        drawn += ax.plot(coil[:, 0], coil[:, 1], color=_ACTUATOR, lw=1.2, zorder=8, solid_joinstyle="miter")
        across = np.array([-d[1], d[0]]) * 0.05 * size * _MM
        drawn += ax.plot(*np.column_stack([base - across, base + across]), color=_ACTUATOR, lw=2.0, zorder=8)
        for k in np.linspace(-1, 1, 5):  # the ground hatch behind the reacting end
            foot = base + k * across
            ax.plot(*np.column_stack([foot, foot - 0.3 * np.hypot(*across) * (d + np.array([-d[1], d[0]]))]),
                    color=_ACTUATOR, lw=0.7, zorder=8)
        text = f"{actuator.name}: k = {actuator.stiffness / 1e6:.3g} N/µm"
        if actuator.moving_mass:
            text += f", m = {actuator.moving_mass * 1e3:.3g} g"
        labels.append((text, base, {"fontsize": 7, "color": _ACTUATOR, "zorder": 9}))
    return labels, drawn


def _legend_handles(mechanism) -> list:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Patch(facecolor="0.82", edgecolor="0.35", hatch="///", label="ground"),
               Patch(facecolor="#9ec5e8", edgecolor="#1f4e79", label="moving body"),
               Patch(facecolor="#e07b39", edgecolor="#8a3b0f", label="hinge notch"),
               Line2D([], [], color="#27ae60", marker=">", lw=1.4, label="port (direction)")]
    if getattr(mechanism, "actuators", ()):
        handles.append(Line2D([], [], color=_ACTUATOR, lw=1.2, label="actuator (spring to ground)"))
    if mechanism.sensors:
        handles.append(Line2D([], [], ls="none", marker="s", mfc="#f1c40f", mec="k", label="sensor"))
    if mechanism.point_masses:
        handles.append(Line2D([], [], ls="none", marker="D", mfc="#8e44ad", mec="k", label="point mass"))
    return handles


def mechanism_figure(mechanism, ax=None, labels: bool = True):
    """The mechanism as drawn: bodies, hinge notches, ports, actuators, sensors and point masses, in mm.

    Bodies are filled (the ground hatched), each hinge's notch drawn from its profile, ports as arrows along
    their direction, actuators as springs along their port's direction pushing from a grounded end, sensors and
    point masses as markers with their mass; a legend sits below the drawing. Labels (names, stiffness, masses)
    are placed where they overlap neither each other nor the springs and arrows. A lumped description (no
    outline) gives an empty axes that says so.

    Parameters
    ----------
    mechanism : Mechanism
        The description (:func:`flexdyn.load`), lengths in m.
    ax : matplotlib.axes.Axes, optional
        Draw into this axes; default a new figure sized to the drawing's aspect.
    labels : bool
        Write the names of bodies, hinges, ports, actuators, sensors and masses.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the drawing (``ax``'s figure when given).

    Examples
    --------
    >>> import flexdyn as fd
    >>> fig = mechanism_figure(fd.load_example("lever-1-3"))
    >>> ax = fig.axes[0]
    >>> ax.get_title(), ax.get_xlabel(), ax.get_ylabel()
    ('Lever amplifier 1:3', 'x (mm)', 'y (mm)')
    >>> svg, png = render(fig)                       # laid out once, both formats, figure closed
    """
    if ax is None:
        ax = new_figure((7.5, 1.9 + 5.6 * _aspect(mechanism))).subplots()
    fig = ax.figure
    if not any(b.outline is not None for b in mechanism.bodies):
        ax.axis("off")
        ax.text(0.5, 0.5, f"{mechanism.name}: lumped description, no drawing", ha="center", va="center",
                transform=ax.transAxes)
        return fig
    size = _extent(mechanism)
    names = _draw_bodies(ax, mechanism)
    notes = _draw_hinges(ax, mechanism)
    port_labels, obstacles = _draw_ports(ax, mechanism, size)
    notes += port_labels
    actuator_labels, springs = _draw_actuators(ax, mechanism, size)
    notes += actuator_labels
    obstacles += springs
    notes += _draw_masses(ax, mechanism)
    ax.set_aspect("equal")
    ax.margins(0.06)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(alpha=0.25)
    ax.set_title(mechanism.name, fontsize=10)
    handles = _legend_handles(mechanism)
    _legend_below(ax, len(handles), handles, columns=4)
    if labels:
        for note in names + notes:
            note[2]["bbox"] = {"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7}
        # body names first, centred where they can be; then hinges, ports, actuators, sensors, masses around
        # their points, clear of the names, of each other, of the springs and of the port arrows
        bodies = _place_labels(ax, names, obstacles, places=_CENTRED + _PLACES)
        _place_labels(ax, notes, [*obstacles, *bodies])
    return fig


def _draw_bodies(ax, mechanism) -> list:
    """Each drawn body filled (the ground hatched, holes white), mm; returns the labels of their names."""
    names = []
    for body in mechanism.bodies:
        if body.outline is None:
            continue
        outline = np.asarray(body.outline) * _MM
        style = {"facecolor": "0.82", "hatch": "///", "edgecolor": "0.35"} if body.fixed else \
            {"facecolor": "#9ec5e8", "edgecolor": "#1f4e79"}
        ax.fill(outline[:, 0], outline[:, 1], lw=0.8, **style)
        for hole in body.holes:
            hole = np.asarray(hole) * _MM
            ax.fill(hole[:, 0], hole[:, 1], facecolor="white", edgecolor=style["edgecolor"], lw=0.6)
        names.append((body.name, _label_point(outline), {"fontsize": 8, "color": "0.1"}))
    return names


def _draw_hinges(ax, mechanism) -> list:
    """Each hinge's notch (from its profile) and a dot at its centre, mm; returns the labels of their names."""
    notes = []
    for hinge in mechanism.hinges:
        if hinge.at is None:
            continue
        notch = _hinge_outline(hinge)
        at = np.asarray(hinge.at) * _MM
        if notch is not None:
            notch = notch * _MM
            ax.fill(notch[:, 0], notch[:, 1], facecolor="#e07b39", edgecolor="#8a3b0f", lw=0.6, zorder=3)
        ax.plot(*at, "o", ms=4, color="#c0392b", zorder=4)
        notes.append((hinge.name, at, {"fontsize": 8, "color": "#8a3b0f", "zorder": 5}))
    return notes


def _draw_ports(ax, mechanism, size: float) -> tuple[list, list]:
    """Each port as an arrow along its direction (0.12 of the drawing's size), mm; returns the labels and the
    arrows (for labels to avoid)."""
    notes, arrows = [], []
    for port in mechanism.ports:
        at = np.asarray(port.at) * _MM
        d = np.asarray(port.direction, dtype=float) * 0.12 * size * _MM
        arrow = ax.annotate("", xy=at + d, xytext=at, zorder=6,
                            arrowprops={"arrowstyle": "->", "color": "#27ae60", "lw": 1.4})
        arrows.append(arrow.arrow_patch)
        notes.append((port.name, at + d, {"fontsize": 8, "color": "#1e8449", "zorder": 6}))
    return notes, arrows


def _draw_masses(ax, mechanism) -> list:
    """Sensors (squares at their ports) and point masses (diamonds), mm; returns their labels with the mass."""
    notes = []
    ports = {p.name: p for p in mechanism.ports}
    for sensor in mechanism.sensors:
        if sensor.port in ports:
            at = np.asarray(ports[sensor.port].at) * _MM
            ax.plot(*at, "s", ms=8, mfc="#f1c40f", mec="k", zorder=7)
            notes.append((f"{sensor.name} ({sensor.mass * 1e3:.3g} g)", at, {"fontsize": 7, "zorder": 7}))
    for mass in mechanism.point_masses:
        at = np.asarray(mass.at) * _MM
        ax.plot(*at, "D", ms=6, mfc="#8e44ad", mec="k", zorder=7)
        notes.append((f"{mass.name} ({mass.mass * 1e3:.3g} g)", at, {"fontsize": 7, "zorder": 7}))
    return notes


def _shape_axes(mechanism, count: int, fig=None, colorbar: bool = False):
    """A row of ``count`` equal-aspect axes sized to the drawing (no empty bands above and below)."""
    if fig is None:
        width = 3.8 if count > 1 else 6.0
        height = 1.5 + 0.85 * width * _aspect(mechanism)
        fig = new_figure((width * count + (0.9 if colorbar else 0.0), height))
    return fig, np.atleast_1d(fig.subplots(1, count, squeeze=False)[0])


def _label_shape_axes(ax, first: bool) -> None:
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)", fontsize=8)
    ax.set_ylabel("y (mm)", fontsize=8)
    ax.tick_params(labelsize=7)


def prb_mode_shape_figure(model, modal, modes: int = 3, fig=None):
    """Mode shapes of a PRB model: every moving body displaced rigidly by the mode (scaled), one axes per mode.

    Each body's outline at rest is dashed; displaced, it is moved by the mode's ``x, y, phi`` at its centroid,
    scaled so that the largest displacement of any outline point is a tenth of the drawing's size.

    Parameters
    ----------
    model : LinearModel
        The PRB model (:func:`flexdyn.prb.build`; its ``basis`` maps the coordinates to the body motions
        ``x, y, phi`` at each body's centroid); not a lumped one.
    modal : ModalResult
        Its modes (:func:`flexdyn.prb.modal`).
    modes : int
        How many modes to draw, the lowest first.
    fig : matplotlib.figure.Figure, optional
        Draw into this (empty) figure; default a new one sized to the drawing.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per mode, titled with its frequency (Hz).
    """
    mechanism = model.mechanism
    count = min(modes, len(modal.frequencies))
    fig, axes = _shape_axes(mechanism, count, fig)
    size = _extent(mechanism)
    for i, ax in enumerate(axes):
        q = np.asarray(model.basis) @ np.asarray(modal.shapes)[:, i]
        motion = {}
        for body in mechanism.moving_bodies:
            o = model.body_offsets.get(body.name)
            if o is not None:
                motion[body.name] = q[o:o + 3]
        extremes = []
        for body in mechanism.moving_bodies:
            if body.outline is None or body.name not in motion:
                continue
            dx, dy, dphi = motion[body.name]
            r = np.asarray(body.outline) - np.asarray(body.centroid)
            extremes.append(np.hypot(dx - dphi * r[:, 1], dy + dphi * r[:, 0]).max())
        scale = 0.1 * size / max(max(extremes, default=0.0), 1e-300)
        for body in mechanism.bodies:
            if body.outline is None:
                continue
            outline = np.asarray(body.outline)
            ax.fill(*(outline * _MM).T, facecolor="none", edgecolor="0.6", lw=0.6, ls="--")
            if body.name in motion:
                dx, dy, dphi = scale * motion[body.name]
                r = outline - np.asarray(body.centroid)
                moved = outline + np.column_stack([dx - dphi * r[:, 1], dy + dphi * r[:, 0]])
                ax.fill(*(moved * _MM).T, facecolor="#9ec5e8", edgecolor="#1f4e79", lw=0.8, alpha=0.9)
            elif body.fixed:
                ax.fill(*(outline * _MM).T, facecolor="0.85", edgecolor="0.4", hatch="///", lw=0.6)
        _label_shape_axes(ax, i == 0)
        ax.set_title(f"mode {i + 1}: {_hz(modal.frequencies[i])} Hz", fontsize=9)
    source = SOURCE_NAMES.get(modal.model.replace("-", "_"), f"PRB ({modal.model})")  # "prb-compliance"
    fig.suptitle(f"Mode shapes, {source}\ndashed at rest, blue displaced (exaggerated)", fontsize=9)
    return fig


def fem_mode_shape_figure(model, modal, modes: int = 3, fig=None):
    """Mode shapes of an FE model: the deformed mesh coloured by the displacement magnitude, one axes per mode.

    The mesh at rest is grey; displaced (scaled so that the largest nodal displacement is a tenth of the mesh's
    size) it is coloured by |u| / max |u|. The triangles are rasterized, so the SVG stays small.

    Parameters
    ----------
    model : FEModel
        A 2D FE model (:func:`flexdyn.fem.build`, plane stress or plane strain).
    modal : ModalResult
        Its modes (:func:`flexdyn.fem.modal`; shapes over the free DOFs, mass-normalised).
    modes : int
        How many modes to draw, the lowest first.
    fig : matplotlib.figure.Figure, optional
        Draw into this (empty) figure; default a new one sized to the mesh.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per mode, titled with its frequency (Hz), and a colour bar.
    """
    from matplotlib.tri import Triangulation

    mesh = model.mesh
    count = min(modes, len(modal.frequencies))
    nodes = np.asarray(mesh.nodes)[:, :2]
    span = np.ptp(nodes, axis=0)
    if fig is None:
        width = 3.8 if count > 1 else 6.0
        aspect = float(np.clip(span[1] / max(span[0], 1e-12), 0.25, 1.5))
        fig = new_figure((width * count + 0.9, 1.5 + 0.85 * width * aspect))
    axes = np.atleast_1d(fig.subplots(1, count, squeeze=False)[0])
    size = float(span.max())
    corners = np.asarray(mesh.cells)[:, :3]
    for i, ax in enumerate(axes):
        u = np.asarray(model.expand(np.asarray(modal.shapes)[:, i]))[:, :2]
        magnitude = np.hypot(u[:, 0], u[:, 1])
        scale = 0.1 * size / max(float(magnitude.max()), 1e-300)
        moved = (nodes + scale * u) * _MM
        # rasterized: an SVG of thousands of triangles is slow to write and to open
        rest = Triangulation(*(nodes * _MM).T, corners)
        ax.tripcolor(rest, np.ones(len(nodes)), cmap="Greys", vmin=0, vmax=5, rasterized=True)
        shading = ax.tripcolor(Triangulation(*moved.T, corners), magnitude / max(magnitude.max(), 1e-300),
                               shading="gouraud", cmap="viridis", vmin=0.0, vmax=1.0, rasterized=True)
        _label_shape_axes(ax, i == 0)
        ax.set_title(f"mode {i + 1}: {_hz(modal.frequencies[i])} Hz", fontsize=9)
    fig.colorbar(shading, ax=list(axes), shrink=0.8, label="|u| / max |u| (1)")
    fig.suptitle(f"FE mode shapes ({model.idealization}, {modal.details.get('ndof', '?')} DOF)\ngrey at rest, "
                 "coloured displaced (exaggerated)", fontsize=9)
    return fig


def _deviation_text(percent: float) -> str:
    return "0 (round-off)" if abs(percent) < 1e-9 else f"{percent:+.3g} %"


def hinge_stiffness_figure(stiffness: dict[str, dict[str, float]], ax=None):
    """Rotational stiffness of each hinge by every model as its difference from quadrature, in percent.

    One row per model, one marker per group of hinges of equal stiffness with its value written beside it; the
    quadrature value of each hinge is in the legend. Hinges without a quadrature value (given stiffness only)
    are drawn by value instead, on their own axis.

    Parameters
    ----------
    stiffness : dict of str to dict of str to float
        ``stiffness[hinge][model]``, N m/rad (:func:`flexdyn.compare.hinges.hinge_stiffness_table`).
    ax : matplotlib.axes.Axes, optional
        Draw into this axes; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.

    Examples
    --------
    >>> table = {"pivot": {"quadrature": 18.961, "lobontiu": 18.961, "paros-weisbord-simplified": 18.652}}
    >>> fig = hinge_stiffness_figure(table)      # the lever-1-3 hinge, N m/rad
    >>> fig.axes[0].get_xlabel(), [t.get_text() for t in fig.axes[0].get_yticklabels()]
    ('(K_model - K_quadrature) / K_quadrature (%)', ['lobontiu', 'paros-weisbord-simplified'])
    """
    exact = {h: row["quadrature"] for h, row in stiffness.items() if row.get("quadrature")}
    models = [m for m in dict.fromkeys(m for h in exact for m in stiffness[h]) if m != "quadrature"]
    if ax is None:
        ax = new_figure((7.5, 1.6 + 0.42 * max(len(models), 2))).subplots()
    if not exact or not models:
        return _stiffness_values_figure(stiffness, ax)
    groups = _same_stiffness(stiffness, list(exact))
    step = 0.6 / max(len(groups), 1)
    for j, hinges in enumerate(groups):
        first = hinges[0]
        y = np.arange(len(models)) + (j - (len(groups) - 1) / 2) * step
        percent = np.array([100 * (stiffness[first].get(m, np.nan) / exact[first] - 1) for m in models])
        named = ", ".join(hinges) if len(hinges) <= 4 else f"{len(hinges)} hinges ({hinges[0]}, ..., {hinges[-1]})"
        ax.plot(percent, y, "o", ms=5, label=f"{named}: quadrature {exact[first]:.5g} N m/rad")
        for value, yy in zip(percent, y, strict=True):
            if np.isfinite(value):
                ax.annotate(_deviation_text(value), (value, yy), xytext=(5, 0), textcoords="offset points",
                            va="center", fontsize=6.5)
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.set_yticks(np.arange(len(models)), models, fontsize=8)
    ax.invert_yaxis()
    low, high = ax.get_xlim()
    ax.set_xlim(min(low, -0.5), max(high, 0.5) + 0.25 * (max(high, 0.5) - min(low, -0.5)))  # room for values
    ax.set_xlabel("(K_model - K_quadrature) / K_quadrature (%)")
    ax.set_ylabel("model")
    ax.grid(alpha=0.3, axis="x")
    _legend_below(ax, len(groups), columns=2)
    ax.set_title("Hinge rotational stiffness: difference of each model from exact quadrature", fontsize=9)
    return ax.figure


def _same_stiffness(stiffness: dict[str, dict[str, float]], hinges: list[str]) -> list[list[str]]:
    """Hinges grouped by equal stiffness under every model (to 1e-9 relative): one marker per group."""
    groups: dict[tuple, list[str]] = {}
    for hinge in hinges:
        row = stiffness[hinge]
        key = tuple(sorted((m, float(f"{v:.9e}")) for m, v in row.items() if np.isfinite(v)))
        groups.setdefault(key, []).append(hinge)
    return list(groups.values())


def _stiffness_values_figure(stiffness: dict[str, dict[str, float]], ax):
    """Stiffness values as dots (no quadrature to compare with): one row per hinge."""
    hinges = list(stiffness)
    for i, hinge in enumerate(hinges):
        for model, value in stiffness[hinge].items():
            ax.plot(value, i, "o", ms=5)
            ax.annotate(f"{model}: {value:.5g}", (value, i), xytext=(5, 0), textcoords="offset points",
                        va="center", fontsize=7)
    ax.set_yticks(np.arange(len(hinges)), hinges)
    ax.set_xlabel("K (N m/rad)")
    ax.set_ylabel("hinge")
    ax.grid(alpha=0.3, axis="x")
    ax.set_title("Hinge rotational stiffness", fontsize=9)
    return ax.figure


def frequency_figure(table, ax=None, names: dict[str, str] | None = None):
    """Natural frequencies of every source, mode by mode, as dots on a log axis with their values written.

    Each dot is labelled with its frequency and its difference from the reference source.

    Parameters
    ----------
    table : ModeComparison
        The modes lined up (:func:`flexdyn.compare.compare_modes`).
    ax : matplotlib.axes.Axes, optional
        Draw into this axes; default a new figure.
    names : dict of str to str, optional
        Display names of the sources, over :data:`SOURCE_NAMES`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes (frequency axis in Hz).
    """
    names = {**SOURCE_NAMES, **(names or {})}
    sources = list(getattr(table, "columns", table.sources))  # a measurement that matched nothing: no entry
    count = table.count
    if ax is None:
        ax = new_figure((7.5, 1.7 + 0.22 * count * len(sources))).subplots()
    rows = table.rows()
    step = 0.7 / max(len(sources), 1)
    found = []
    for j, name in enumerate(sources):
        y, f, text = [], [], []
        for row, entry in enumerate(rows):
            item = entry.get(name)
            if item is None or not np.isfinite(item["frequency"]):
                continue
            y.append(row + 1 + (j - (len(sources) - 1) / 2) * step)
            f.append(item["frequency"])
            difference = item.get("relative_difference")
            text.append(f"{_hz(item['frequency'])} Hz" + (
                f" ({100 * difference:+.2f} %)" if name != table.reference and difference is not None else ""))
        label = names.get(name, name.replace("_", " ")) + (" (reference)" if name == table.reference else "")
        ax.plot(f, y, "o", ms=5, label=label)
        for value, yy, words in zip(f, y, text, strict=True):
            ax.annotate(words, (value, yy), xytext=(5, 0), textcoords="offset points", va="center", fontsize=6.5)
        found += f
    ax.set_xscale("log")
    if found:
        ax.set_xlim(min(found) / 1.4, max(found) * 4.0)  # room for the values to the right
    ax.set_yticks(np.arange(1, count + 1), [f"mode {k}" for k in range(1, count + 1)])
    ax.set_ylim(count + 0.6, 0.4)
    ax.set_xlabel("natural frequency (Hz)")
    ax.set_ylabel("mode")
    ax.grid(alpha=0.3, axis="x", which="both")
    _legend_below(ax, len(sources))
    reference = names.get(table.reference, table.reference.replace("_", " "))
    ax.set_title(f"Natural frequencies of every method (in brackets: difference from {reference})", fontsize=9)
    return ax.figure


def _legend_below(ax, count: int, handles=None, columns: int = 3) -> None:
    """A legend under the axes, outside the data (constrained layout makes room for it), in up to ``columns``."""
    if handles is None:
        handles, _ = ax.get_legend_handles_labels()
    ax.figure.legend(handles=handles, fontsize=7, loc="outside lower center", ncols=min(max(count, 1), columns),
                     frameon=False)


def velocity_figure(curves: dict[str, tuple[np.ndarray, np.ndarray]], unit: str = "mm/s", scale: float = 1e3,
                    title: str = "Free decay: velocity", ax=None):
    """Velocity against time for several free decays (the paper's Figure 16).

    Parameters
    ----------
    curves : dict of str to (ndarray, ndarray)
        ``curves[label] = (t, v)``: times (s) and velocities (SI: m/s or rad/s), one curve per label.
    unit : str
        The unit shown on the axis.
    scale : float
        Factor from the SI velocities to ``unit`` (1e3 for mm/s).
    title : str
        The axes' title.
    ax : matplotlib.axes.Axes, optional
        Draw into this axes; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.
    """
    if ax is None:
        ax = new_figure((7.5, 3.8)).subplots()
    for label, (t, v) in curves.items():
        ax.plot(t, np.asarray(v) * scale, lw=0.6, label=label, rasterized=len(t) > 2000)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"velocity ({unit})")
    ax.grid(alpha=0.3)
    _legend_below(ax, len(curves))
    ax.set_title(title, fontsize=9)
    return ax.figure


def velocity_error_figure(t: np.ndarray, errors: dict[str, np.ndarray], ax=None,
                          title: str = "Velocity difference against the closed form"):
    """Percent error against time (the paper's Figure 15): each velocity difference relative to the first peak.

    Parameters
    ----------
    t : ndarray
        Times, s.
    errors : dict of str to ndarray
        ``errors[label]``: the velocity difference at ``t`` divided by the first velocity peak (1); drawn in %.
    ax : matplotlib.axes.Axes, optional
        Draw into this axes; default a new figure.
    title : str
        The axes' title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.
    """
    if ax is None:
        ax = new_figure((7.5, 3.6)).subplots()
    for label, e in errors.items():
        ax.plot(t, 100 * np.asarray(e), lw=0.7, label=label, rasterized=len(t) > 2000)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("velocity error (% of the first peak)")
    ax.grid(alpha=0.3)
    _legend_below(ax, len(errors))
    ax.set_title(title, fontsize=9)
    return ax.figure


def _log_axis(ax) -> None:
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    ax.yaxis.set_major_locator(LogLocator(base=10, numticks=7))
    ax.yaxis.set_minor_locator(NullLocator())
    # plain "1e-12" labels: mathtext superscripts cost more to lay out than the rest of the figure
    ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:.0e}".replace("e-0", "e-").replace(
        "e+0", "e+").replace("1e+0", "1")))


#: errors below this are round-off of double precision: drawn at the floor, and the y range stops there
_ROUND_OFF = 1e-16


def _meaningful_range(ax, values: list[np.ndarray], decades: float = 16.0) -> None:
    """Limit a log axis to the data: from the largest value down at most ``decades``, never below round-off."""
    finite = np.concatenate([v[np.isfinite(v) & (v > 0)] for v in values]) if values else np.array([])
    if finite.size == 0:
        return
    top = float(finite.max())
    bottom = max(float(finite.min()), top * 10 ** -decades, _ROUND_OFF)
    ax.set_ylim(bottom / 3, top * 3)


def period_error_figure(dynamics, fig=None, prefixes=None):
    """|time error| / T_d and |velocity error| against the period number for several dynamic comparisons.

    The legend sits below both panels, the y range spans the data's decades down to round-off (1e-16), never
    further; an FE transient shared by several integrators is drawn once.

    Parameters
    ----------
    dynamics : sequence of DynamicComparison
        The comparisons (:func:`flexdyn.compare.compare_free_decay`).
    fig : matplotlib.figure.Figure, optional
        Draw into this (empty) figure; default a new one.
    prefixes : sequence of str, optional
        One per comparison: names the model in the legend, e.g. "lumped", "lever".

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: time error (fraction of T_d) and velocity error (fraction of the closed form's), log scale.
    """
    if fig is None:
        fig = new_figure((7.5, 5.2))
    ax_t, ax_v = fig.subplots(2, 1, sharex=True)
    prefixes = prefixes or [""] * len(dynamics)
    fem_drawn = set()
    drawn_t, drawn_v = [], []
    for dyn, prefix in zip(dynamics, prefixes, strict=True):
        k = np.arange(1, dyn.count + 1)
        sources = [("numerical", dyn.label)]
        if dyn.fem is not None and (prefix, round(dyn.zeta, 12)) not in fem_drawn:
            fem_drawn.add((prefix, round(dyn.zeta, 12)))  # the same FE transient for every integrator
            sources.append(("fem", "FE transient"))
        for which, label in sources:
            name = f"{prefix}, " if prefix else ""
            e_t = np.maximum(np.abs(dyn.time_errors(which)), _ROUND_OFF)
            e_v = np.maximum(np.abs(dyn.velocity_errors(which)), _ROUND_OFF)
            line, = ax_t.semilogy(k, e_t, lw=0.9, label=f"{name}zeta {dyn.zeta:.4g}: {label}")
            ax_v.semilogy(k, e_v, lw=0.9, color=line.get_color())
            drawn_t.append(e_t)
            drawn_v.append(e_v)
    for ax, drawn in ((ax_t, drawn_t), (ax_v, drawn_v)):
        _meaningful_range(ax, drawn)
        _log_axis(ax)
        ax.grid(alpha=0.3)
    ax_t.set_ylabel("|time error| / T_d (1)")
    ax_v.set_ylabel("|velocity error| / |v| (1)")
    ax_v.set_xlabel("period k (k-th velocity peak)")
    handles, labels = ax_t.get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="outside lower center", ncols=2, frameon=False)
    ax_t.set_title("Errors against the closed form, every period", fontsize=9)
    return fig


def identification_figure(result, title: str | None = None):
    """A record with the free decay identified from it (top) and the residual (bottom), titled with the modes.

    The result's own fit figure (``result.plot("fit")``): the model is the sum of the reported modes over the
    samples the fit used; where the identification filtered the record to a band, the record and the model are
    both shown through that filter (like with like), so the residual is the in-band misfit.

    Parameters
    ----------
    result : IdentificationResult
        An identification result of :mod:`flexdyn.identify` (with its ``record``).
    title : str, optional
        Title of the upper panel; default the first three modes (frequency in Hz, damping ratio ± std).

    Returns
    -------
    matplotlib.figure.Figure
        The fit figure.
    """
    fig = result.plot("fit")
    modes = ", ".join(f"{_hz(m.frequency)} Hz, zeta {m.damping_ratio:.4g} ± {m.damping_ratio_std:.1g}"
                      for m in result.modes[:3])
    fig.axes[0].set_title(title or f"Identified: {modes}", fontsize=9)
    return fig
