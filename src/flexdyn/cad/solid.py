"""3D FE modes of a solid part read from a STEP file: gmsh meshes it (10-node tetrahedra), flexdyn's FE solves.

For parts that are not a planar plate: the solid is imported by gmsh's OpenCASCADE kernel (in metres whatever the
file's unit), meshed with quadratic tetrahedra graded into its thin necks (:mod:`flexdyn.cad.necks`), clamped on
the faces a selector picks, and assembled and solved by :func:`flexdyn.fem.build` and :func:`flexdyn.fem.modal`,
the same model and result types a described mechanism gets, with the same port quantities (the displacement of
every port along its direction in each mass-normalised mode, and the effective mass 1 / phi^2 there); the
CalculiX cross-check is :func:`flexdyn.fem.calculix.cross_check_modal` on the same model.

Face selectors: ``x=min`` (and ``max``, for ``x``, ``y``, ``z``): the faces lying in the plane of the part's
least (greatest) coordinate; ``x<VALUE`` / ``x>VALUE`` (a length, ``"-20 mm"``; a bare number is metres): the
faces lying wholly below (above) it.

Ports: ``NAME=X,Y,Z,DIRECTION`` (:func:`parse_port`): a point of the solid (lengths; a bare number is metres, as
in the selectors) and a direction, an axis (``x``, ``+y``, ``-z``) or three components (``1,1,0``); the point
becomes a vertex of the mesh, so the port reads the displacement of a node exactly there.
"""

from __future__ import annotations

import dataclasses
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..mechanism.model import Mechanism, Port
from ..units import to_si
from ._occ import occ_model
from .necks import Neck, find_necks, grade_into_necks

__all__ = ["StepAnalysis", "analyze_step", "mesh_step", "parse_port"]

# gmsh numbers the 10-node tetrahedron's last two midside nodes the other way round from CalculiX (and flexdyn)
_TET10 = np.array([0, 1, 2, 3, 4, 5, 6, 7, 9, 8])
_AXES = {"x": 0, "y": 1, "z": 2}

#: The unit of every quantity in ``StepAnalysis.to_dict()``.
_UNITS = {"frequency": "Hz", "damping_ratio": "1", "effective_mass": "kg", "port_shape": "kg^-1/2", "mass": "kg",
          "at": "m", "thickness": "m", "size": "m"}


@dataclass(frozen=True, eq=False, repr=False)
class StepAnalysis:
    """The FE modes of a STEP part, with its ports' quantities.

    Parameters
    ----------
    model : FEModel
        The assembled model (its ``mesh`` is the tetrahedral mesh, its ``mesh.mechanism`` the part's
        description: name, material, ports).
    modes : ModalResult
        Its lowest modes, with ``port_shapes`` (the port's displacement along its direction per mass-normalised
        mode, kg^-1/2) and ``effective_mass`` (1 / port_shape^2, kg) at every port.
    calculix : dict or None
        The CalculiX cross-check (:func:`flexdyn.fem.calculix.cross_check_modal`), when asked for.
    clamped_faces : tuple of int
        The gmsh tags of the faces held.
    necks : tuple of Neck
        The necks the mesh was graded into (:func:`flexdyn.cad.necks.find_necks`).
    calculix_deck : str or None
        The text of the CalculiX deck that was run.
    """

    model: object
    modes: object
    calculix: dict | None
    clamped_faces: tuple
    necks: tuple = ()
    calculix_deck: str | None = None

    def __repr__(self) -> str:
        f = self.modes.frequencies
        return (f"<StepAnalysis {len(f)} modes, {f[0]:.5g}-{f[-1]:.5g} Hz, {self.model.mesh.nodes.shape[0]} nodes, "
                f"{len(self.model.mesh.mechanism.ports)} ports>")

    def to_dict(self) -> dict:
        """The JSON of ``flexdyn fem PART.step --json`` (SI units, each stated in ``units``; docs/cad.md).

        Returns
        -------
        dict
        """
        from ..fem.analysis import EFFECTIVE_MASS_DEFINITION

        model, modes, fmesh = self.model, self.modes, self.model.mesh
        mech = fmesh.mechanism
        data = {
            "part": mech.name, "idealization": "3d", "ndof": model.ndof,
            "frequencies": [float(v) for v in modes.frequencies],
            "nodes": int(fmesh.nodes.shape[0]), "elements": len(fmesh.cells),
            "mesh": {"cell_type": fmesh.cell_type, "size": fmesh.details["size"],
                     "elements_across_neck": fmesh.details["elements_across_neck"],
                     "necks": [n.to_dict() for n in self.necks]},
            "clamped_faces": list(self.clamped_faces),
            "ports": [{"name": p.name, "at": [float(c) for c in p.at], "direction": [float(c) for c in p.direction]}
                      for p in mech.ports],
            "modes": [{"mode": i + 1, "frequency": float(f), "damping_ratio": 0.0,
                       "port_shape": {p: float(v[i]) for p, v in modes.port_shapes.items()},
                       "effective_mass": {p: float(v[i]) for p, v in modes.effective_mass.items()}}
                      for i, f in enumerate(modes.frequencies)],
            "mass": model.mesh_mass(),
            "units": dict(_UNITS),
            "assumptions": [*modes.assumptions, *([EFFECTIVE_MASS_DEFINITION] if mech.ports else [])],
            "calculix": None if self.calculix is None else {k: v for k, v in self.calculix.items() if k != "deck"},
        }
        return data


def parse_port(text: str) -> Port:
    """A port of a STEP part from ``NAME=X,Y,Z,DIRECTION``.

    Parameters
    ----------
    text : str
        ``X, Y, Z`` are lengths (``"64.7 mm"``, ``64.7mm``; a bare number is metres); ``DIRECTION`` an axis
        (``x``, ``+y``, ``-z``) or three components ``DX,DY,DZ`` (normalised).

    Returns
    -------
    Port
        On the body ``"part"``, ``at`` (3,) in m and a unit ``direction`` (3,).

    Examples
    --------
    >>> p = parse_port("tip=64.7mm,0,5 mm,-y")
    >>> p.name, (p.at * 1e3).round(3).tolist(), p.direction.tolist()
    ('tip', [64.7, 0.0, 5.0], [0.0, -1.0, 0.0])
    """
    name, sep, rest = str(text).partition("=")
    fields = [f.strip() for f in rest.split(",")]
    if not sep or not name.strip() or len(fields) not in (4, 6):
        raise InputError(f"port '{text}': write NAME=X,Y,Z,DIRECTION, e.g. tip=64.7mm,0,5mm,+y (the direction an "
                         "axis x, +y, -z or three components DX,DY,DZ)", parameter="port")
    name = name.strip()
    at = np.array([float(to_si(v, "m", name=f"port '{name}' coordinate {c}"))
                   for v, c in zip(fields[:3], "xyz", strict=True)])
    if not np.all(np.isfinite(at)):
        raise InputError(f"port '{name}': the point {fields[:3]} must be finite", parameter="port")
    return Port(name, "part", at, _direction(name, fields[3:]))


def _direction(name: str, fields: list[str]) -> np.ndarray:
    """The unit direction of a port from an axis (``+x``) or three components."""
    if len(fields) == 1:
        axis = re.fullmatch(r"([+-]?)([xyz])", fields[0].lower())
        if axis is None:
            raise InputError(f"port '{name}': direction '{fields[0]}' is not an axis (x, +y, -z) or three "
                             "components DX,DY,DZ", parameter="port")
        d = np.zeros(3)
        d[_AXES[axis[2]]] = -1.0 if axis[1] == "-" else 1.0
        return d
    try:
        d = np.array([float(v) for v in fields])
    except ValueError:
        raise InputError(f"port '{name}': direction {','.join(fields)} must be three numbers DX,DY,DZ",
                         parameter="port") from None
    norm = float(np.linalg.norm(d))
    if not np.isfinite(norm) or norm == 0:
        raise InputError(f"port '{name}': direction {','.join(fields)} must be finite and non-zero",
                         parameter="port")
    return d / norm


def _selected(gmsh, selector: str) -> list[int]:
    """The faces a selector picks (see the module docstring)."""
    match = re.fullmatch(r"\s*([xyz])\s*(=|<|>)\s*(.+?)\s*", selector)
    if match is None:
        raise InputError(f"face selector '{selector}': write x=min, y=max, z<0.01, x>\"20 mm\" ...",
                         parameter="fix")
    axis, op, value = _AXES[match[1]], match[2], match[3]
    lo, hi = np.array(gmsh.model.getBoundingBox(-1, -1)).reshape(2, 3)
    tol = 1e-5 * float(np.max(hi - lo)) + 1e-6  # OpenCASCADE pads bounding boxes by its tolerance
    if op == "=":
        if value not in ("min", "max"):
            raise InputError(f"face selector '{selector}': '=' takes min or max", parameter="fix")
        level = lo[axis] if value == "min" else hi[axis]
        keep = lambda b: abs(b[axis] - level) <= tol and abs(b[axis + 3] - level) <= tol  # noqa: E731
    else:
        level = float(to_si(value, "m", name=f"face selector '{selector}'"))
        keep = (lambda b: b[axis + 3] <= level + tol) if op == "<" else (lambda b: b[axis] >= level - tol)
    faces = [tag for _, tag in gmsh.model.getEntities(2) if keep(gmsh.model.getBoundingBox(2, tag))]
    if not faces:
        raise InputError(f"face selector '{selector}': picks no face of the part (it spans {lo.round(6).tolist()} "
                         f"to {hi.round(6).tolist()} m)", parameter="fix")
    return faces


def _place_ports(gmsh, ports: tuple[Port, ...]) -> dict[str, int]:
    """Make every port's point a vertex of the solid (one OCC fragment); a point off the solid is refused with
    its distance to it. Returns the vertex tag of every port."""
    if not ports:
        return {}
    occ = gmsh.model.occ
    volumes = [t for _, t in gmsh.model.getEntities(3)]
    tags = []
    for port in ports:
        xyz = [float(c) for c in port.at]
        if not any(gmsh.model.isInside(3, v, xyz) for v in volumes):  # the boundary counts as inside
            _refuse_outside(gmsh, port, volumes)
        tags.append(occ.addPoint(*xyz))
    _, children = occ.fragment([(3, v) for v in volumes], [(0, t) for t in tags])
    occ.synchronize()
    vertices = {}
    for port, kids in zip(ports, children[len(volumes):], strict=True):
        found = [t for d, t in kids if d == 0]
        if not found:
            raise InputError(f"port '{port.name}': its point could not be made a vertex of the solid",
                             parameter="port")
        vertices[port.name] = found[0]
    return vertices


def _refuse_outside(gmsh, port: Port, volumes: list[int]) -> None:
    """The InputError for a port whose point lies off the solid: the point, its distance and the nearest point."""
    probe = gmsh.model.occ.addPoint(*[float(c) for c in port.at])
    gmsh.model.occ.synchronize()
    found = min(gmsh.model.occ.getDistance(0, probe, 3, v) for v in volumes)
    at, near = np.asarray(port.at) * 1e3, np.array(found[4:]) * 1e3
    raise InputError(f"port '{port.name}': the point ({', '.join(f'{c:.6g}' for c in at)}) mm lies off the "
                     f"part, {found[0] * 1e3:.4g} mm from it (its nearest point of the part is "
                     f"({', '.join(f'{c:.6g}' for c in near)}) mm; a bare number is metres: write 64.7mm)",
                     parameter="port")


def _mesh_arrays(gmsh, faces: list[int], vertices: dict[str, int]):
    """Nodes (m), 10-node tetrahedra (0-based, CalculiX order), the clamped nodes and every port's node."""
    types, _, conn = gmsh.model.mesh.getElements(3)
    tets = [c for ty, c in zip(types, conn, strict=True) if ty == 11]
    if not tets:
        raise InputError("the STEP part has no volume to mesh (a surface or a wire?)", parameter="path")
    conn = np.asarray(tets[0], dtype=np.int64).reshape(-1, 10)[:, _TET10]
    used, inverse = np.unique(conn, return_inverse=True)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    order = np.argsort(tags)
    nodes = coords.reshape(-1, 3)[order][np.searchsorted(tags[order], used)]
    held = np.concatenate([gmsh.model.mesh.getNodes(2, f, includeBoundary=True)[0] for f in faces])
    clamped = np.unique(np.searchsorted(used, held[np.isin(held, used)]))
    points = {}
    for name, vertex in vertices.items():
        node = gmsh.model.mesh.getNodes(0, vertex)[0]
        if len(node) == 0 or not np.isin(node[0], used):
            raise InputError(f"port '{name}': its point is not on the meshed solid", parameter="port")
        points[name] = int(np.searchsorted(used, node[0]))
    return nodes, inverse.reshape(conn.shape), clamped, points


def mesh_step(path: str | Path, fix, material, size: float | None = None, name: str | None = None,
              ports=(), elements_across_neck: float | None = 4.0):
    """Mesh the solid of a STEP file with 10-node tetrahedra graded into its necks, the faces ``fix`` picks
    clamped, a node at every port.

    Parameters
    ----------
    path : str or Path
        The STEP file (``.step`` or ``.stp``).
    fix : str or sequence of str
        Face selector(s) (module docstring); the faces of all are clamped.
    material : Material
        The part's material, stored on the description the mesh carries (a STEP file has none).
    size : float, optional
        Largest element size, m (default a quarter of the part's smallest extent); gmsh refines curved faces
        to 16 elements per circle.
    name : str, optional
        The part's name (default the file's stem).
    ports : sequence of str or Port
        Ports, as :func:`parse_port` reads them or made already (``at`` and ``direction`` of 3 components).
    elements_across_neck : float or None
        Elements across the thinnest section of every neck thinner than ``size`` (:mod:`flexdyn.cad.necks`);
        None for a uniform mesh.

    Returns
    -------
    FEMesh
        ``mechanism`` is a description of the part with no bodies (its material, its ports; ``thickness`` the
        z extent); ``points`` the node of every port; ``details`` the ``size``, ``elements_across_neck``,
        ``necks`` and ``clamped_faces``.
    """
    from ..fem.mesh import FEMesh

    path = Path(path)
    if not path.is_file() or path.suffix.lower() not in (".step", ".stp"):
        raise InputError(f"{path}: not a STEP file (.step or .stp) that exists", parameter="path")
    ports = _checked_ports(ports)
    _check_across(elements_across_neck)
    selectors = [fix] if isinstance(fix, str) else list(fix)
    with occ_model(f"flexdyn-step-{id(path)}") as gmsh:
        _import(gmsh, path)
        lo, hi = np.array(gmsh.model.getBoundingBox(-1, -1)).reshape(2, 3)
        size = float(size or np.min(hi - lo) / 4)
        vertices = _place_ports(gmsh, ports)
        faces = sorted({f for selector in selectors for f in _selected(gmsh, selector)})
        necks = tuple(find_necks(gmsh, size)) if elements_across_neck else ()
        grade_into_necks(gmsh, list(necks), elements_across_neck or 1.0)
        _generate(gmsh, path, size)
        nodes, cells, clamped, points = _mesh_arrays(gmsh, faces, vertices)
    mech = Mechanism(name or path.stem, str(path), material, float(hi[2] - lo[2]), ports=ports)
    notes = (f"mesh: {len(cells)} 10-node tetrahedra (gmsh), largest size {size * 1e3:.4g} mm, 16 per circle "
             f"on curved faces; clamped: the {len(faces)} face(s) of {', '.join(selectors)} ({len(clamped)} "
             "nodes, all their DOFs held)",
             _neck_note(necks, elements_across_neck))
    details = {"clamped_faces": tuple(faces), "size": size, "necks": necks,
               "elements_across_neck": float(elements_across_neck) if elements_across_neck else None}
    return FEMesh(nodes, cells, "tetra10", np.zeros(len(cells), dtype=int), ("body:part",), clamped, points, {},
                  float(elements_across_neck or 0.0), size, mech, notes, details)


def _checked_ports(ports) -> tuple[Port, ...]:
    """The ports as Port objects with 3-component points and directions, their names unique."""
    out = tuple(parse_port(p) if isinstance(p, str) else p for p in ports)
    for p in out:
        if np.shape(p.at) != (3,) or np.shape(p.direction) != (3,):
            raise InputError(f"port '{p.name}': a STEP part's port needs a point and a direction of three "
                             "components", parameter="port")
    names = [p.name for p in out]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(f"port '{twice[0]}' is given twice: port names must be unique", parameter="port")
    return out


def _check_across(elements_across_neck: float | None) -> None:
    from ..fem.analysis import MAX_ELEMENTS_ACROSS_NECK

    if elements_across_neck is not None and not 1 <= elements_across_neck <= MAX_ELEMENTS_ACROSS_NECK:
        raise InputError(f"elements_across_neck={elements_across_neck:g}: must be a number from 1 to "
                         f"{MAX_ELEMENTS_ACROSS_NECK:g} (or None for a uniform mesh)", parameter="elements_across_neck")


def _import(gmsh, path: Path) -> None:
    """The file's shapes into the model; OpenCASCADE's own report (``**** ERR StepFile``, on file descriptor 1)
    kept off the terminal: one InputError says what is wrong."""
    from ..fem.solid import quiet_stdout

    try:
        with quiet_stdout():
            gmsh.model.occ.importShapes(str(path))
    except Exception as error:  # gmsh raises a bare Exception with OpenCASCADE's words
        raise InputError(f"{path}: gmsh cannot read it as STEP ({error})", parameter="path") from None
    gmsh.model.occ.synchronize()
    if not gmsh.model.getEntities(3):
        raise InputError(f"{path}: the STEP file holds no solid (a surface or a wire, or a syntax error "
                         "OpenCASCADE skipped)", parameter="path")


def _generate(gmsh, path: Path, size: float) -> None:
    """The quadratic tetrahedral mesh, largest size ``size``; a failure of gmsh as an InputError."""
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 16)
    gmsh.option.setNumber("Mesh.ElementOrder", 2)
    try:
        gmsh.model.mesh.generate(3)
    except Exception as error:
        raise InputError(f"{path}: gmsh could not mesh the solid ({error})", parameter="path") from None


def _neck_note(necks: tuple[Neck, ...], across: float | None) -> str:
    if not across:
        return "mesh: uniform (no grading into necks)"
    if not necks:
        return f"mesh: no neck thinner than the largest size, so uniform ({across:g} elements across a neck)"
    thinnest = ", ".join(f"{n.thickness * 1e3:.4g}" for n in necks[:4])
    return (f"mesh: graded into {len(necks)} neck(s) ({thinnest}{' ...' if len(necks) > 4 else ''} mm thin): "
            f"element size (d1 + d2) / {across:g} there, d1 and d2 the distances to the two faces (gmsh "
            "Distance and MathEval fields)")


def _assumptions(fmesh, intorder: int) -> tuple[str, ...]:
    """What the model of a STEP part assumes (in place of a description's: no plate, no fixed bodies)."""
    m = fmesh.mechanism.material
    return (f"3D solid from the STEP file {Path(fmesh.mechanism.source).name} (gmsh OpenCASCADE import, metres)",
            f"material: {m.name}, E = {m.E / 1e9:.4g} GPa, nu = {m.nu:g}, rho = {m.rho:g} kg/m^3",
            f"consistent mass matrix, quadrature of degree {intorder}",
            *fmesh.assumptions,
            *(["ports: the node at each port's point (a vertex of the mesh), read along the port's direction"]
              if fmesh.mechanism.ports else []))


def analyze_step(path: str | Path, material, fix, n_modes: int = 6, size: float | None = None,
                 calculix: bool = False, ports=(), elements_across_neck: float | None = 4.0) -> StepAnalysis:
    """The lowest 3D FE modes of a solid part in a STEP file, with the quantities at its ports.

    Parameters
    ----------
    path : str or Path
        The STEP file.
    material : Material
        Its material (:func:`flexdyn.materials.material`).
    fix : str or sequence of str
        Face selector(s) of the clamped faces (module docstring).
    n_modes : int
        Modes wanted.
    size : float, optional
        Largest element size, m.
    calculix : bool
        Cross-check the frequencies with CalculiX on the same mesh.
    ports : sequence of str or Port
        Ports, ``"NAME=X,Y,Z,DIRECTION"`` (:func:`parse_port`).
    elements_across_neck : float or None
        Elements across every neck thinner than ``size`` (None: a uniform mesh).

    Returns
    -------
    StepAnalysis

    Examples
    --------
    >>> import gmsh, tempfile, pathlib
    >>> from flexdyn.materials import material
    >>> from flexdyn.cad._occ import occ_model
    >>> from flexdyn.fem.solid import quiet_stdout
    >>> bar = pathlib.Path(tempfile.mkdtemp()) / "bar.step"
    >>> with occ_model("bar") as g, quiet_stdout():       # a 100 x 10 x 5 mm bar
    ...     _ = g.model.occ.addBox(0, 0, 0, 0.1, 0.01, 0.005); g.model.occ.synchronize(); g.write(str(bar))
    >>> r = analyze_step(bar, material("AISI 1045"), "x=min", n_modes=1, size=5e-3,
    ...                  ports=["tip=0.1,0.005,0.0025,z"])
    >>> f1, m_tip = r.modes.frequencies[0], r.modes.effective_mass["tip"][0]
    >>> round(float(f1)), round(float(m_tip / r.model.mesh_mass()), 2)  # Hz (Euler-Bernoulli 412.8); m / 4
    (415, 0.25)
    """
    from ..fem import build, modal

    fmesh = mesh_step(path, fix, material, size=size, ports=ports, elements_across_neck=elements_across_neck)
    model = build(fmesh.mechanism, fmesh, idealization="3d")
    model = dataclasses.replace(model, assumptions=_assumptions(fmesh, model.details["intorder"]))
    if not 1 <= n_modes < len(model.free) - 1:
        raise InputError(f"n_modes={n_modes}: must be at least 1 and below the model's {len(model.free)} free "
                         "DOFs less one", parameter="n_modes")
    # the in-plane / out-of-plane kinds assume a plate symmetric about z = b/2: not known for a solid part
    modes = dataclasses.replace(modal(model, n_modes=n_modes), kinds=())
    check, deck = _cross_check(model, modes) if calculix else (None, None)
    return StepAnalysis(model, modes, check, tuple(fmesh.details["clamped_faces"]), fmesh.details["necks"], deck)


def _cross_check(model, modes) -> tuple[dict, str]:
    """The CalculiX cross-check of the modes, and the text of the deck it ran (its folder is temporary)."""
    from ..fem.calculix import cross_check_modal

    with tempfile.TemporaryDirectory(prefix="flexdyn-step-ccx-") as work:
        check = cross_check_modal(model, modes.frequencies, work)
        return check, Path(check["deck"]).read_text()
