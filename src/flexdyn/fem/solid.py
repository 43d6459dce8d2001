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
    """Extrude the classified 2D surfaces along z by the plate thickness; embed the mass points at z = b/2."""
    occ = gmsh.model.occ
    b = float(mech.thickness)
    surfaces = sorted(built["region_of"])
    out = occ.extrude([(2, s) for s in surfaces], 0.0, 0.0, b)
    volumes = [t for d, t in out if d == 3]
    if len(volumes) != len(surfaces):
        raise InputError("3D extrusion: the part could not be extruded")
    occ.synchronize()
    # extruded neighbours do not share their side faces yet: fragment makes the solid conformal
    _, children = occ.fragment([(3, v) for v in volumes], [])
    occ.synchronize()
    region_of = {}
    for s, kids in zip(surfaces, children, strict=True):
        for d, t in kids:
            if d == 3:
                region_of[t] = built["region_of"][s]
    point_entities: dict[str, int] = {}
    placed: dict[tuple[float, float], int] = {}
    for name, xy in built["points"].items():
        xyz = [float(xy[0]), float(xy[1]), b / 2]
        key = (round(xyz[0] / b, 9), round(xyz[1] / b, 9))
        if key in placed:  # a sensor sits on its port: one node for both
            point_entities[name] = placed[key]
            continue
        tag = occ.addPoint(*xyz)
        placed[key] = tag
        occ.synchronize()
        host = None
        for _, face in gmsh.model.getEntities(2):
            closest, _ = gmsh.model.getClosestPoint(2, face, xyz)
            if sum((closest[i] - xyz[i]) ** 2 for i in range(3)) < (1e-9 * b) ** 2:
                host = (2, face)
                break
        if host is None:
            for vol in region_of:
                if gmsh.model.isInside(3, vol, xyz):
                    host = (3, vol)
                    break
        if host is None:
            raise InputError(f"'{name}': point ({xy[0] * 1e3:.4g}, {xy[1] * 1e3:.4g}) mm lies outside the part")
        gmsh.model.mesh.embed(0, [tag], host[0], host[1])
        point_entities[name] = tag
    return {"region_of": region_of, "point_entities": point_entities, "points": built["points"]}
