"""3D idealisation: the part extruded to the plate thickness, meshed with quadratic tetrahedra.

A 2D model cannot show out-of-plane or torsion modes and has to choose between plane stress and plane strain;
the extruded solid needs neither choice. The same size field is used as in 2D and applied isotropically, so the
neck is resolved through the width as well (the DOF count grows accordingly).
"""

from __future__ import annotations

from collections.abc import Callable

from ..errors import InputError
from .mesh import FEMesh, mesh

__all__ = ["extrude", "extrude_geometry"]


def extrude(fmesh: FEMesh, thickness: float | None = None,
            progress: Callable[[str, float | None], None] | None = None) -> FEMesh:
    """The 3D (tetra10) mesh of the mechanism of a 2D mesh, with the same mesh controls."""
    if fmesh.mechanism is None:
        raise InputError("3D extrusion: the mesh does not carry its mechanism")
    if thickness is not None and abs(thickness - fmesh.mechanism.thickness) > 1e-12:
        raise InputError("3D extrusion: the thickness is the mechanism's plate thickness")
    return mesh(fmesh.mechanism, elements_across_neck=fmesh.elements_across_neck, body_size=fmesh.body_size,
                grading=fmesh.details.get("grading", 0.25), progress=progress, dim=3)


def extrude_geometry(gmsh, mech, built: dict) -> dict:
    """Extrude the classified 2D surfaces along z by the plate thickness; mass points on the mid-plane z = b/2.

    The points go into the same OCC fragment as the volumes, which makes each one a vertex of the solid wherever
    it lies: inside a volume, on a face (a port on the outline edge), on an edge (a port at an outline corner).
    Embedding them afterwards needs the host entity, and gmsh's closest point is on the untrimmed surface: a port
    at (-30, -5) mm was embedded in the plane x = -30 of another body's face, 50 mm away, and folded its mesh.
    """
    occ = gmsh.model.occ
    b = float(mech.thickness)
    surfaces = sorted(built["region_of"])
    out = occ.extrude([(2, s) for s in surfaces], 0.0, 0.0, b)
    volumes = [t for d, t in out if d == 3]
    if len(volumes) != len(surfaces):
        raise InputError("3D extrusion: the part could not be extruded")
    occ.synchronize()
    names, point_tags = [], []
    placed: dict[tuple[float, float], int] = {}
    for name, xy in built["points"].items():
        xyz = [float(xy[0]), float(xy[1]), b / 2]
        if not any(gmsh.model.isInside(3, v, xyz) for v in volumes):  # the boundary counts as inside
            raise InputError(f"'{name}': point ({xy[0] * 1e3:.4g}, {xy[1] * 1e3:.4g}) mm lies outside the part")
        key = (round(xyz[0] / b, 9), round(xyz[1] / b, 9))
        if key not in placed:  # a sensor sits on its port: one vertex for both
            placed[key] = occ.addPoint(*xyz)
        names.append(name)
        point_tags.append(placed[key])
    unique = list(dict.fromkeys(point_tags))
    # extruded neighbours do not share their side faces yet: fragment makes the solid conformal
    _, children = occ.fragment([(3, v) for v in volumes] + [(0, p) for p in unique], [])
    occ.synchronize()
    region_of = {}
    for s, kids in zip(surfaces, children[: len(volumes)], strict=True):
        for d, t in kids:
            if d == 3:
                region_of[t] = built["region_of"][s]
    vertex = {}
    for p, kids in zip(unique, children[len(volumes):], strict=True):
        tags = [t for d, t in kids if d == 0]
        if not tags:
            raise InputError("3D extrusion: a port, sensor or point mass could not be placed in the solid")
        vertex[p] = tags[0]
    point_entities = {name: vertex[p] for name, p in zip(names, point_tags, strict=True)}
    return {"region_of": region_of, "point_entities": point_entities, "points": built["points"]}
