"""Drawings of a mechanism and of its mode shapes (matplotlib; the caller saves the figures).

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from flexdyn.prb import build, modal
>>> from flexdyn.prb.generators import parallelogram
>>> model = build(parallelogram())
>>> ax = draw_mechanism(model.mechanism)
>>> fig = draw_modes(model, modal(model))
>>> len(fig.axes)
1
"""

from __future__ import annotations

import numpy as np

from .bodies import rotation

__all__ = ["draw_mechanism", "draw_mode", "draw_modes"]


def _axes(ax, size=(6, 5)):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=size, layout="constrained")
    return ax


def _moved(points: np.ndarray, centroid: np.ndarray, q3) -> np.ndarray:
    """Points of a body displaced rigidly by ``q3 = [u_x, u_y, phi]`` (exact rotation, for drawing)."""
    if q3 is None:
        return points
    return centroid + (points - centroid) @ rotation(q3[2]).T + q3[:2]


def _extent(mech) -> float:
    points = [b.outline for b in mech.bodies if b.outline is not None]
    points += [np.atleast_2d(h.at) for h in mech.hinges if h.at is not None]
    if not points:
        return 1.0
    allp = np.vstack(points)
    return float(np.ptp(allp, axis=0).max()) or 1.0


def draw_mechanism(mech, ax=None, displacement: dict | None = None, color: str = "tab:blue",
                   ports: bool = True, alpha: float = 0.8, labels: bool = True):
    """Draw bodies (ground hatched), hinges and ports; ``displacement`` maps body names to ``[u_x, u_y, phi]``.

    Returns the Axes.
    """
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    displacement = displacement or {}
    for body in mech.bodies:
        q3 = displacement.get(body.name)
        if body.outline is None:
            c = _moved(np.atleast_2d(body.centroid), body.centroid, q3)[0]
            ax.plot(*c, "o", color="0.4" if body.fixed else color, ms=6)
            continue
        outline = _moved(np.asarray(body.outline), body.centroid, q3)
        ax.add_patch(Polygon(outline, closed=True, facecolor="0.85" if body.fixed else color,
                             edgecolor="0.3", hatch="///" if body.fixed else None, alpha=alpha, lw=0.8))
        for hole in body.holes:
            ax.add_patch(Polygon(_moved(np.asarray(hole), body.centroid, q3), closed=True, facecolor="white",
                                 edgecolor="0.3", lw=0.6))
    size = _extent(mech)
    for hinge in mech.hinges:
        if hinge.at is None:
            continue
        at = np.asarray(hinge.at, dtype=float)
        moving = [displacement.get(b) for b in (hinge.between or ()) if displacement.get(b) is not None]
        if moving:
            body = mech.body(next(b for b in hinge.between if displacement.get(b) is not None))
            at = _moved(at[None, :], body.centroid, displacement[body.name])[0]
        length = float(hinge.profile.length) if hinge.profile is not None else 0.02 * size
        e = np.array([np.cos(hinge.axis), np.sin(hinge.axis)]) * length / 2
        ax.plot([at[0] - e[0], at[0] + e[0]], [at[1] - e[1], at[1] + e[1]], color="tab:red", lw=2)
        ax.plot(*at, "o", color="tab:red", ms=3)
        if labels and not displacement:
            ax.annotate(hinge.name, at, xytext=(3, 3), textcoords="offset points", fontsize=7, color="tab:red")
    if ports:
        for port in mech.ports:
            body = mech.body(port.body)
            at = _moved(np.atleast_2d(port.at), body.centroid, displacement.get(body.name))[0]
            d = np.asarray(port.direction) * 0.08 * size
            ax.annotate("", xy=at + d, xytext=at, arrowprops={"arrowstyle": "->", "color": "tab:green"})
            if labels and not displacement:
                ax.annotate(port.name, at + d, fontsize=7, color="tab:green")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if not displacement:
        ax.set_title(mech.name)
    return ax


def draw_mode(model, modes, index: int = 0, ax=None, scale: float | None = None):
    """Undeformed mechanism (grey) and mode ``index`` (coloured), scaled so the largest motion is visible."""
    ax = _axes(ax)
    mech = model.mechanism
    q = model.basis @ modes.shapes[:, index]
    offsets = model.body_offsets
    size = _extent(mech)
    motion = 0.0
    for name, i in offsets.items():
        body = mech.body(name)
        pts = body.outline if body.outline is not None else np.atleast_2d(body.centroid)
        rel = np.asarray(pts) - body.centroid
        u = q[i:i + 2] + np.column_stack([-q[i + 2] * rel[:, 1], q[i + 2] * rel[:, 0]])
        motion = max(motion, float(np.abs(u).max()))
    if scale is None:
        scale = 0.1 * size / motion if motion > 0 else 1.0
    displaced = {name: scale * q[i:i + 3] for name, i in offsets.items()}
    draw_mechanism(mech, ax=ax, color="0.8", ports=False, alpha=0.4, labels=False)
    draw_mechanism(mech, ax=ax, displacement=displaced, color="tab:orange", ports=False, alpha=0.8)
    ax.set_title(f"mode {index + 1}: {modes.frequencies[index]:.4g} Hz", fontsize=9)
    return ax


def draw_modes(model, modes, count: int | None = None):
    """A figure with the first ``count`` mode shapes (default: up to 6); returns the Figure."""
    import matplotlib.pyplot as plt

    count = min(len(modes.frequencies), 6 if count is None else count)
    cols = min(count, 3)
    rows = int(np.ceil(count / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.8 * rows), layout="constrained", squeeze=False)
    for k, ax in enumerate(axes.ravel()):
        if k < count:
            draw_mode(model, modes, k, ax=ax)
        else:
            ax.set_visible(False)
    fig.suptitle(f"{model.mechanism.name}: mode shapes ({modes.model})", fontsize=10)
    return fig
