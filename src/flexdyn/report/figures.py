"""Figures of the report: the mechanism with its hinges, mode shapes, hinge stiffness, damped responses.

Every function takes results (numbers in, SI units) and returns a matplotlib Figure; nothing is written here.

Examples
--------
>>> import numpy as np
>>> fig = velocity_figure({"zeta = 0.01": (np.linspace(0, 1, 50), np.sin(np.linspace(0, 20, 50)))})
>>> len(fig.axes)
1
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

__all__ = [
    "fem_mode_shape_figure",
    "hinge_stiffness_figure",
    "identification_figure",
    "mechanism_figure",
    "period_error_figure",
    "prb_mode_shape_figure",
    "velocity_error_figure",
    "velocity_figure",
]

_MM = 1e3  # drawings in mm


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


def mechanism_figure(mechanism, ax=None, labels: bool = True):
    """The mechanism as drawn: bodies (ground hatched), hinge notches, ports (arrows), sensors and masses."""
    if ax is None:
        outlines = [np.asarray(b.outline) for b in mechanism.bodies if b.outline is not None]
        span = np.ptp(np.vstack(outlines), axis=0) if outlines else np.array([1.0, 1.0])
        aspect = float(np.clip(span[1] / max(span[0], 1e-12), 0.25, 1.5))
        _, ax = plt.subplots(figsize=(7.5, 1.2 + 6.0 * aspect), layout="constrained")
    fig = ax.figure
    if not any(b.outline is not None for b in mechanism.bodies):
        ax.axis("off")
        ax.text(0.5, 0.5, f"{mechanism.name}: lumped description, no drawing", ha="center", va="center",
                transform=ax.transAxes)
        return fig
    size = _extent(mechanism)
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
        if labels:
            cx, cy = np.asarray(body.centroid) * _MM
            ax.annotate(body.name, (cx, cy), ha="center", va="center", fontsize=8, color="0.15")
    for hinge in mechanism.hinges:
        if hinge.at is None:
            continue
        notch = _hinge_outline(hinge)
        at = np.asarray(hinge.at) * _MM
        if notch is not None:
            notch = notch * _MM
            ax.fill(notch[:, 0], notch[:, 1], facecolor="#e07b39", edgecolor="#8a3b0f", lw=0.6, zorder=3)
        ax.plot(*at, "o", ms=4, color="#c0392b", zorder=4)
        if labels:
            ax.annotate(hinge.name, at, xytext=(4, 6), textcoords="offset points", fontsize=8, color="#8a3b0f",
                        zorder=5)
    for port in mechanism.ports:
        at = np.asarray(port.at) * _MM
        d = np.asarray(port.direction, dtype=float) * 0.12 * size * _MM
        ax.annotate("", xy=at + d, xytext=at, arrowprops={"arrowstyle": "->", "color": "#27ae60", "lw": 1.4},
                    zorder=6)
        if labels:
            ax.annotate(port.name, at + d, xytext=(3, 3), textcoords="offset points", fontsize=8,
                        color="#1e8449", zorder=6)
    ports = {p.name: p for p in mechanism.ports}
    for sensor in mechanism.sensors:
        if sensor.port in ports:
            at = np.asarray(ports[sensor.port].at) * _MM
            ax.plot(*at, "s", ms=8, mfc="#f1c40f", mec="k", zorder=7)
            if labels:
                ax.annotate(f"{sensor.name} ({sensor.mass * 1e3:.3g} g)", at, xytext=(5, -12),
                            textcoords="offset points", fontsize=7, zorder=7)
    for mass in mechanism.point_masses:
        at = np.asarray(mass.at) * _MM
        ax.plot(*at, "D", ms=6, mfc="#8e44ad", mec="k", zorder=7)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(alpha=0.25)
    ax.set_title(f"{mechanism.name}: bodies, hinges (orange), ports (green)", fontsize=9)
    return fig


def prb_mode_shape_figure(model, modal, modes: int = 3, fig=None):
    """Mode shapes of a PRB model: every moving body displaced rigidly by the mode (scaled), one axes per mode.

    ``model`` is a :class:`flexdyn.prb.LinearModel` (its ``basis`` maps the coordinates to the body motions
    ``x, y, phi`` at each body's centroid), ``modal`` its :class:`~flexdyn.results.ModalResult`.
    """
    mechanism = model.mechanism
    count = min(modes, len(modal.frequencies))
    if fig is None:
        fig = plt.figure(figsize=(4.0 * count, 3.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, count, squeeze=False)[0])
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
        ax.set_aspect("equal")
        ax.set_title(f"mode {i + 1}: {modal.frequencies[i]:.4g} Hz", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"PRB mode shapes ({modal.model}; dashed: rest, blue: displaced, exaggerated)", fontsize=9)
    return fig


def hinge_stiffness_figure(stiffness: dict[str, dict[str, float]], ax=None):
    """Rotational stiffness of each hinge by every model: ``stiffness[hinge][model]`` in N m/rad."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    hinges = list(stiffness)
    models = list(dict.fromkeys(m for h in hinges for m in stiffness[h]))
    width = 0.8 / max(len(models), 1)
    for j, model in enumerate(models):
        x = np.arange(len(hinges)) + (j - (len(models) - 1) / 2) * width
        values = [stiffness[h].get(model, np.nan) for h in hinges]
        ax.bar(x, values, width, label=model)
    ax.set_xticks(np.arange(len(hinges)), hinges)
    ax.set_xlabel("hinge")
    ax.set_ylabel("K (N m/rad)")
    ax.legend(fontsize=7, ncols=3, loc="lower center", bbox_to_anchor=(0.5, 1.06))
    ax.grid(alpha=0.3, axis="y")
    return ax.figure


def velocity_figure(curves: dict[str, tuple[np.ndarray, np.ndarray]], unit: str = "mm/s", scale: float = 1e3,
                    title: str = "Free decay: velocity", ax=None):
    """Velocity against time for several free decays (the paper's Figure 16), ``curves[label] = (t, v)``."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 3.6), layout="constrained")
    for label, (t, v) in curves.items():
        ax.plot(t, np.asarray(v) * scale, lw=0.6, label=label, rasterized=len(t) > 2000)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"velocity ({unit})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title, fontsize=9)
    return ax.figure


def velocity_error_figure(t: np.ndarray, errors: dict[str, np.ndarray], ax=None,
                          title: str = "Velocity difference against the closed form"):
    """Percent error against time (the paper's Figure 15): ``errors[label]`` relative to the initial peak."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 3.2), layout="constrained")
    for label, e in errors.items():
        ax.plot(t, 100 * np.asarray(e), lw=0.7, label=label, rasterized=len(t) > 2000)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("error (% of the first peak)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return ax.figure


def fem_mode_shape_figure(model, modal, modes: int = 3, fig=None):
    """Mode shapes of an FE model: the deformed mesh coloured by the displacement magnitude, one axes per mode.

    ``model`` is a 2D :class:`flexdyn.fem.assembly.FEModel`, ``modal`` its ModalResult (shapes over the free
    DOFs, mass-normalised).
    """
    from matplotlib.tri import Triangulation

    mesh = model.mesh
    count = min(modes, len(modal.frequencies))
    if fig is None:
        fig = plt.figure(figsize=(4.0 * count, 3.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, count, squeeze=False)[0])
    nodes = np.asarray(mesh.nodes)[:, :2]
    size = float(np.ptp(nodes, axis=0).max())
    corners = np.asarray(mesh.cells)[:, :3]
    for i, ax in enumerate(axes):
        u = np.asarray(model.expand(np.asarray(modal.shapes)[:, i]))[:, :2]
        magnitude = np.hypot(u[:, 0], u[:, 1])
        scale = 0.1 * size / max(float(magnitude.max()), 1e-300)
        moved = (nodes + scale * u) * _MM
        # rasterized: an SVG of thousands of triangles is slow to write and to open
        rest = Triangulation(*(nodes * _MM).T, corners)
        ax.tripcolor(rest, np.ones(len(nodes)), cmap="Greys", vmin=0, vmax=5, rasterized=True)
        shading = ax.tripcolor(Triangulation(*moved.T, corners), magnitude / magnitude.max(), shading="gouraud",
                               cmap="viridis", rasterized=True)
        ax.set_aspect("equal")
        ax.set_title(f"mode {i + 1}: {modal.frequencies[i]:.4g} Hz", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.colorbar(shading, ax=list(axes), shrink=0.7, label="|u| / max")
    fig.suptitle(f"FE mode shapes ({model.idealization}, {modal.details.get('ndof', '?')} DOF; exaggerated)",
                 fontsize=9)
    return fig


def _log_axis(ax) -> None:
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    ax.yaxis.set_major_locator(LogLocator(base=10, numticks=7))
    ax.yaxis.set_minor_locator(NullLocator())
    # plain "1e-12" labels: mathtext superscripts cost more to lay out than the rest of the figure
    ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:.0e}".replace("e-0", "e-").replace(
        "e+0", "e+").replace("1e+0", "1")))


def period_error_figure(dynamics, fig=None, prefixes=None):
    """|time error| / T_d and |velocity error| against the period number for several dynamic comparisons.

    ``prefixes`` (one per comparison) name the model in the legend, e.g. "lumped", "lever".
    """
    if fig is None:
        fig = plt.figure(figsize=(7.5, 4.6), layout="constrained")
    ax_t, ax_v = fig.subplots(2, 1, sharex=True)
    floor = 1e-16
    prefixes = prefixes or [""] * len(dynamics)
    fem_drawn = set()
    for dyn, prefix in zip(dynamics, prefixes, strict=True):
        k = np.arange(1, dyn.count + 1)
        sources = [("numerical", dyn.label)]
        if dyn.fem is not None and (prefix, round(dyn.zeta, 12)) not in fem_drawn:
            fem_drawn.add((prefix, round(dyn.zeta, 12)))  # the same FE transient for every integrator
            sources.append(("fem", "FE transient"))
        for which, label in sources:
            name = f"{prefix}, " if prefix else ""
            line, = ax_t.semilogy(k, np.maximum(np.abs(dyn.time_errors(which)), floor), lw=0.9,
                                  label=f"{name}zeta {dyn.zeta:.4g}: {label}")
            ax_v.semilogy(k, np.maximum(np.abs(dyn.velocity_errors(which)), floor), lw=0.9, color=line.get_color())
    for ax in (ax_t, ax_v):
        _log_axis(ax)
        ax.grid(alpha=0.3)
    ax_t.set_ylabel("|time error| / T_d")
    ax_v.set_ylabel("|velocity error|")
    ax_v.set_xlabel("period k (k-th velocity peak)")
    ax_t.legend(fontsize=6, loc="best")
    ax_t.set_title("Errors against the closed form, every period", fontsize=9)
    return fig


def identification_figure(result, fig=None, title: str | None = None):
    """A record with the free decay identified from it (top) and the residual (bottom).

    ``result`` is an identification result of :mod:`flexdyn.identify` (with its ``record``).
    """
    record = result.record
    if fig is None:
        fig = plt.figure(figsize=(7.5, 4.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    t = record.time
    fitted = result.model(t)
    unit = record.unit or "record units"
    # rasterized: a record has thousands of samples, which as SVG paths are slow to write and to draw
    top.plot(t, record.signal, lw=0.5, color="0.55", label=f"record ({record.name})", rasterized=True)
    top.plot(t, fitted + result.offset, lw=0.8, color="tab:red", label=f"identified ({result.method})",
             rasterized=True)
    fitted_part = np.isfinite(fitted)
    bottom.plot(t[fitted_part], (record.signal - result.offset - fitted)[fitted_part], lw=0.4, color="tab:green",
                rasterized=True)
    top.set_ylabel(f"{record.quantity} ({unit})")
    bottom.set_ylabel("residual")
    bottom.set_xlabel("time (s)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    top.legend(fontsize=7, loc="upper right")
    modes = ", ".join(f"{m.frequency:.4g} Hz, zeta {m.damping_ratio:.4g} ± {m.damping_ratio_std:.1g}"
                      for m in result.modes[:3])
    top.set_title(title or f"Identified: {modes}", fontsize=9)
    return fig
