"""Figures of FE meshes and mode shapes (matplotlib, no screen needed).

Quadratic triangles are drawn through their midside nodes (each edge as a parabola), so the curved notch
boundaries look as the solver sees them. 3D meshes are drawn by their mid-plane projection of the edges.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_deformed", "plot_mesh", "plot_mode"]

_EDGES6 = ((0, 3, 1), (1, 4, 2), (2, 5, 0))
_SUB6 = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])  # a tri6 split into four linear triangles


def _curved_edges(nodes, cells, samples: int = 5) -> np.ndarray:
    """Unique tri6 edges as (k, samples, 2) polylines along the quadratic edge."""
    edges = np.vstack([cells[:, list(e)] for e in _EDGES6])
    key = np.sort(edges[:, [0, 2]], axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    edges = edges[first]
    s = np.linspace(-1.0, 1.0, samples)
    shape = np.column_stack([s * (s - 1) / 2, 1 - s**2, s * (s + 1) / 2])  # end, middle, end
    return np.einsum("sk,ekd->esd", shape, nodes[edges][:, :, :2])


def _tri6(fmesh):
    if fmesh.cell_type == "triangle6":
        return fmesh.nodes[:, :2], fmesh.cells
    raise ValueError("plots draw 2D triangle6 meshes")


def plot_mesh(fmesh, ax=None, edges: bool = True):
    """The mesh, regions shaded (bodies grey, hinges blue, clamped dark); returns the Axes."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4), layout="constrained")
    nodes, cells = _tri6(fmesh)
    sub = cells[:, _SUB6].reshape(-1, 3)
    kind = np.array([2.0 if n.startswith("hinge:") else 0.0 for n in fmesh.region_names])[fmesh.region]
    clamped = np.isin(cells[:, 0], fmesh.clamped) & np.isin(cells[:, 1], fmesh.clamped) \
        & np.isin(cells[:, 2], fmesh.clamped)
    kind = np.where(clamped, 1.0, kind)
    colours = np.repeat(kind, 4)
    ax.tripcolor(nodes[:, 0] * 1e3, nodes[:, 1] * 1e3, sub, facecolors=colours, cmap="Pastel1_r",
                 vmin=0, vmax=8, edgecolors="none", rasterized=True)
    if edges:
        lines = _curved_edges(nodes, cells) * 1e3
        ax.add_collection(LineCollection(lines, colors="k", linewidths=0.15))
    for name, node in fmesh.points.items():
        ax.plot(*(nodes[node] * 1e3), "o", color="tab:red", ms=3)
        ax.annotate(name, nodes[node] * 1e3, fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    title = fmesh.mechanism.name if fmesh.mechanism is not None else "mesh"
    ax.set_title(f"{title}: {len(cells)} quadratic triangles, {fmesh.elements_across_neck:g} across the neck",
                 fontsize=9)
    return ax


def plot_mode(model, modes, k: int = 0, ax=None, scale: float | None = None):
    """Mode ``k`` (0-based): deformed mesh coloured by displacement magnitude over the undeformed outline."""
    u = model.expand(modes.shapes[:, k])
    title = f"mode {k + 1}: {modes.frequencies[k]:.5g} Hz ({model.idealization})"
    return plot_deformed(model.mesh, u, ax=ax, scale=scale, title=title)


def plot_deformed(fmesh, u, ax=None, scale: float | None = None, title: str = ""):
    """Nodal displacements ``u`` (n, 2) drawn on the mesh, magnified to 10 % of the part size by default."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4), layout="constrained")
    nodes, cells = _tri6(fmesh)
    u = np.asarray(u)[:, :2]
    mag = np.linalg.norm(u, axis=1)
    size = np.ptp(nodes, axis=0).max()
    if scale is None:
        scale = 0.1 * size / max(mag.max(), 1e-300)
    deformed = nodes + scale * u
    boundary = _curved_edges(nodes, cells, samples=3) * 1e3
    ax.add_collection(LineCollection(boundary, colors="0.8", linewidths=0.1, rasterized=True))
    sub = cells[:, _SUB6].reshape(-1, 3)
    tpc = ax.tripcolor(deformed[:, 0] * 1e3, deformed[:, 1] * 1e3, sub, mag / max(mag.max(), 1e-300),
                       shading="gouraud", cmap="viridis", rasterized=True)
    ax.figure.colorbar(tpc, ax=ax, label="|u| (normalised)", shrink=0.8)
    ax.set_aspect("equal")
    ax.autoscale()
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{title} (displacements x {scale:.3g})" if title else f"displacements x {scale:.3g}", fontsize=9)
    return ax
