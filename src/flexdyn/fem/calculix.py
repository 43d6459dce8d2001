"""CalculiX cross-check: the same mesh and model as a ``.inp`` deck, ``ccx`` run, results parsed.

Element types are written explicitly (meshio's Abaqus defaults are wrong for CalculiX): CPS6 for plane stress,
CPE6 for plane strain, C3D10 in 3D; on serendipity meshes (:mod:`flexdyn.fem.hexmesh`) CPS8, CPE8 and C3D20, whose
node order is ours. CalculiX expands plane elements into one layer of 3D elements of the section
thickness, so a section as thick as the plate moves a "plane-stress" model toward plane strain. For a true plane
stress model the deck uses a thin section (the thinnest neck / 60) and scales loads and lumped masses by
section / b; displacements and frequencies are then those of the plate of thickness b.

Examples
--------
>>> import pathlib, tempfile
>>> import flexdyn as fd
>>> mech = fd.load_example("single-hinge-lever")
>>> model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2, body_size=5e-3))
>>> deck = fd.fem.calculix.write_deck(model, pathlib.Path(tempfile.mkdtemp()) / "lever.inp", n_modes=3)
>>> "*ELEMENT, TYPE=CPS6" in deck.read_text()
True
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .assembly import FEModel
from .geometry import hinge_zone

__all__ = ["CalculixResult", "ccx_path", "compare_frequencies", "parse_forces", "run", "section_thickness",
           "write_deck", "write_motion_deck"]

_ELEMENT = {("triangle6", "plane-stress"): "CPS6", ("triangle6", "plane-strain"): "CPE6",
            ("tetra10", "3d"): "C3D10", ("quad8", "plane-stress"): "CPS8", ("quad8", "plane-strain"): "CPE8",
            ("hexahedron20", "3d"): "C3D20"}
THIN_SECTION_DIVISOR = 60.0


@dataclass(frozen=True, eq=False)
class CalculixResult:
    """What ``ccx`` computed.

    Attributes
    ----------
    frequencies : ndarray
        Natural frequencies, Hz (modal analysis; empty otherwise).
    displacements : dict of int to ndarray
        Printed nodal displacements (static analysis): our 0-based node index -> (ux, uy[, uz]) of the plate of
        thickness b (the thin-section load scaling undone).
    wall_time : float
        Seconds ``ccx`` ran.
    deck : Path
        The deck that was run.
    version : str
        CalculiX's version, as it prints it.
    details : dict
        ``thickness_scale``: section / b of the deck.
    forces : tuple of dict
        Printed reaction forces, one dict per step (our 0-based node index -> (fx, fy[, fz]), N, of the plate
        of thickness b: the thin-section scaling undone); empty when the deck prints none.
    """

    frequencies: np.ndarray
    displacements: dict[int, np.ndarray] = field(default_factory=dict)
    wall_time: float = 0.0
    deck: Path | None = None
    version: str = ""
    details: dict[str, Any] = field(default_factory=dict)
    forces: tuple[dict[int, np.ndarray], ...] = ()


def ccx_path() -> str | None:
    """Path of the CalculiX executable: ``$FLEXDYN_CCX``, else ``ccx`` or ``ccx_2.20`` on PATH.

    Returns
    -------
    str or None
        The executable, or None when there is none.
    """
    env = os.environ.get("FLEXDYN_CCX")
    if env:
        return env if shutil.which(env) else None
    for name in ("ccx", "ccx_2.20"):
        found = shutil.which(name)
        if found:
            return found
    return None


def section_thickness(model: FEModel) -> float:
    """Section thickness written to the deck: b for plane strain, thinnest neck / 60 for plane stress.

    Parameters
    ----------
    model : FEModel
        A 2D model.

    Returns
    -------
    float
        The section thickness, m (the deck's loads and masses are scaled by it over b).
    """
    if model.idealization == "plane-stress":
        zones = [h for h in (model.mesh.mechanism.hinges if model.mesh.mechanism else ())]
        t_min = min((hinge_zone(h).t_min for h in zones), default=model.thickness)
        return min(t_min, model.thickness) / THIN_SECTION_DIVISOR
    return model.thickness


def _fmt(values) -> str:
    return ", ".join(f"{v:.12e}" for v in values)


@dataclass(frozen=True, eq=False)
class _Layout:
    """What every part of a deck reads: the model, its nodes padded to (x, y, z), the section and the scale.

    ``section`` is the thickness written to the deck in 2D (None in 3D), ``scale`` = section / b, the factor
    on loads, lumped masses and spring stiffnesses (1 in 3D).
    """

    model: FEModel
    pad: np.ndarray
    section: float | None
    scale: float

    @classmethod
    def of(cls, model: FEModel) -> _Layout:
        nodes = model.mesh.nodes
        pad = np.zeros((nodes.shape[0], 3))
        pad[:, : model.dim] = nodes
        section = section_thickness(model) if model.dim == 2 else None
        return cls(model, pad, section, section / model.thickness if model.dim == 2 else 1.0)

    @property
    def dim(self) -> int:
        return self.model.dim

    @property
    def n_nodes(self) -> int:
        return self.pad.shape[0]

    @property
    def n_elements(self) -> int:
        return len(self.model.mesh.cells)


@dataclass(frozen=True)
class _Block:
    """Lines of a deck and the extra nodes they add that ``*BOUNDARY`` holds.

    ``out_of_plane`` nodes are held along z (the in-plane carriers of 2D masses and springs), ``axial`` nodes
    along DOFs 2-3 (the carrier of a mass along one axis), ``ground`` nodes along all three (a spring's far end).
    """

    lines: tuple[str, ...]
    out_of_plane: tuple[int, ...] = ()
    axial: tuple[int, ...] = ()
    ground: tuple[int, ...] = ()

    def __add__(self, other: _Block) -> _Block:
        return _Block(self.lines + other.lines, self.out_of_plane + other.out_of_plane, self.axial + other.axial,
                      self.ground + other.ground)


def write_deck(model: FEModel, path: str | Path, analysis: str = "modal", n_modes: int = 6,
               loads: dict[int, np.ndarray] | None = None, print_nodes=None) -> Path:
    """Write the FE model as a CalculiX input deck.

    The deck holds the nodes and elements, the material and section, the lumped masses and actuator springs (each
    on a node of its own where CalculiX needs one), the clamp, and one step: a frequency or a static analysis.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    path : str or Path
        The ``.inp`` file to write; its stem names the CalculiX job.
    analysis : {"modal", "static"}
        The step: natural frequencies or a linear static solution.
    n_modes : int
        Modes of a modal analysis.
    loads : dict of int to ndarray, optional
        Nodal forces of a static analysis, N (0-based node -> force vector, totals over the plate thickness).
    print_nodes : array_like of int, optional
        Nodes (0-based) whose displacements a static analysis prints (default: the loaded nodes).

    Returns
    -------
    Path
        The deck written.

    Raises
    ------
    InputError
        When CalculiX has no element for the mesh and idealization, or ``analysis`` is neither.
    """
    element = _element_type(model)
    if analysis not in ("modal", "static"):
        raise InputError(f"CalculiX analysis '{analysis}': must be modal or static", parameter="analysis")
    layout = _Layout.of(model)
    extras = _mass_block(layout) + _spring_block(layout) + _inertia_block(layout)
    lines = [*_mesh_lines(layout, element), *_material_lines(layout), *extras.lines, *_boundary_lines(layout, extras),
             *_step_lines(layout, analysis, n_modes, loads, print_nodes)]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def write_motion_deck(model: FEModel, path: str | Path, nodes, motions, held=None) -> Path:
    """Write a static deck with one step per prescribed motion of a node set, printing that set's reactions.

    The model's clamp holds as in :func:`write_deck`; in step k every DOF of ``nodes`` is set to
    ``motions[k]`` and the reaction forces of ``nodes`` are printed (``*NODE PRINT ... RF``), which
    :func:`run` returns in :attr:`CalculixResult.forces`. A stiffness matrix of the set's motions follows from the
    reactions (the rigid end section of :func:`flexdyn.fem.hinge.section_stiffness`, for one).

    Parameters
    ----------
    model : FEModel
        The assembled model; its lumped masses and springs are written too.
    path : str or Path
        The ``.inp`` file to write.
    nodes : array_like of int
        The nodes (0-based) whose displacements are prescribed.
    motions : sequence of ndarray, shape (len(nodes), dim)
        The displacement of every node of the set in each step, m.
    held : dict of int to array_like of int, optional
        DOF component (0-based) -> nodes held in that component only (a symmetry plane: u_z = 0).

    Returns
    -------
    Path
        The deck written.

    Raises
    ------
    InputError
        When CalculiX has no element for the mesh and idealization, or a motion has the wrong shape.
    """
    element = _element_type(model)
    nodes = np.asarray(nodes, dtype=int)
    layout = _Layout.of(model)
    extras = _mass_block(layout) + _spring_block(layout) + _inertia_block(layout)
    lines = [*_mesh_lines(layout, element), *_material_lines(layout), *extras.lines, *_boundary_lines(layout, extras)]
    for component, held_nodes in (held or {}).items():
        lines += [f"{int(n) + 1}, {int(component) + 1}, {int(component) + 1}" for n in held_nodes]
    lines += ["*NSET, NSET=NMOVE", *_rows_of_16(nodes + 1)]
    for k, motion in enumerate(motions):
        motion = np.asarray(motion, dtype=float)
        if motion.shape != (len(nodes), layout.dim):
            raise InputError(f"motions[{k}]: shape {motion.shape}, need ({len(nodes)}, {layout.dim})",
                             parameter="motions")
        lines += ["*STEP", "*STATIC", "*BOUNDARY"]
        lines += [f"{n + 1}, {c + 1}, {c + 1}, {motion[i, c]:.12e}" for i, n in enumerate(nodes)
                  for c in range(layout.dim)]
        lines += ["*NODE PRINT, NSET=NMOVE", "RF", "*END STEP"]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def _element_type(model: FEModel) -> str:
    """The CalculiX element of the model's cells and idealization (CPS6, CPE6, C3D10; CPS8, CPE8, C3D20)."""
    key = (model.mesh.cell_type, model.idealization)
    if key not in _ELEMENT:
        raise InputError(f"CalculiX export: no element for {key[0]} in {key[1]}", parameter="model")
    return _ELEMENT[key]


def _rows_of_16(numbers) -> list[str]:
    """Node numbers as deck lines of at most 16 entries."""
    numbers = list(numbers)
    return [", ".join(map(str, numbers[i:i + 16])) for i in range(0, len(numbers), 16)]


def _mesh_lines(layout: _Layout, element: str) -> list[str]:
    """Heading, nodes (1-based, NSET=NALL) and elements (ELSET=EALL) of the deck."""
    model = layout.model
    lines = ["*HEADING", f"flexdyn {model.mesh.mechanism.name if model.mesh.mechanism else ''}: "
             f"{model.idealization}, {model.ndof} DOFs", "*NODE, NSET=NALL"]
    lines += [f"{i + 1}, {_fmt(p)}" for i, p in enumerate(layout.pad)]
    lines.append(f"*ELEMENT, TYPE={element}, ELSET=EALL")
    for e, c in enumerate(model.mesh.cells + 1):
        entries = [str(e + 1), *map(str, c)]
        # at most 16 entries per line: continue with a trailing comma
        chunks = [entries[i:i + 16] for i in range(0, len(entries), 16)]
        lines.append(",\n".join(", ".join(ch) for ch in chunks))
    return lines


def _material_lines(layout: _Layout) -> list[str]:
    """The elastic material, its density, and the solid section (with its thickness in 2D)."""
    mat = layout.model.material
    lines = ["*MATERIAL, NAME=MAT", "*ELASTIC", f"{mat.E:.12e}, {mat.nu:.12e}", "*DENSITY", f"{mat.rho:.12e}",
             *_section_comment(layout), "*SOLID SECTION, ELSET=EALL, MATERIAL=MAT"]
    if layout.dim == 2:
        lines.append(f"{layout.section:.12e}")
    return lines


def _section_comment(layout: _Layout) -> list[str]:
    """``**`` lines above a plane section: its thickness against the plate's, and how a load added to the deck is
    scaled (the thin-section recipe makes a true plane-stress model but scales every force by section / b)."""
    if layout.dim != 2:
        return []
    b = layout.model.thickness
    if layout.scale == 1.0:
        return [f"** The section is the plate thickness b = {b:.6e} m: forces are totals over the plate as they are."]
    return [f"** Thin-section recipe (flexdyn docs/fem.md, CalculiX cross-check): the plate is b = {b:.6e} m thick,",
            f"** the section below is {layout.section:.6e} m (the thinnest neck / {THIN_SECTION_DIVISOR:g}), so that",
            "** CalculiX's one layer of expanded elements solves plane stress. Every force, lumped mass and spring",
            f"** in this deck is the plate's times section / b = {layout.scale:.6e}: a force F on the plate",
            f"** is written as F * {layout.scale:.6e} (*CLOAD), a reaction ccx prints is divided by it.",
            "** Displacements, stresses and frequencies are the plate's (no scaling)."]


def _tied_in_plane(layout: _Layout, carrier: int, node: int) -> list[str]:
    """A new node ``carrier`` (1-based) at ``node`` (0-based), tied to it in x and y."""
    lines = ["*NODE", f"{carrier}, {_fmt(layout.pad[node])}", "*EQUATION"]
    return lines + [f"2\n{carrier}, {c + 1}, 1.0, {node + 1}, {c + 1}, -1.0" for c in range(2)]


def _mass_block(layout: _Layout) -> _Block:
    """Every lumped mass as a MASS element, on the part's node or on a carrier node of its own."""
    model = layout.model
    directions = getattr(model, "mass_directions", {})
    block = _Block(())
    for k, (name, (node, m)) in enumerate(model.lumped_masses.items()):
        carrier = layout.n_nodes + k + 1
        if name in directions:
            block += _axial_carrier(layout, carrier, node, directions[name])
        elif layout.dim == 2:
            # a MASS element on a node of an expanded plane element stops ccx (add_bo_st); put it on its own node,
            # tied in-plane to the part's node and held out of plane
            block += _Block(tuple(_tied_in_plane(layout, carrier, node)), out_of_plane=(carrier,))
        else:
            carrier = node + 1
        eid = layout.n_elements + k + 1
        block += _Block((f"*ELEMENT, TYPE=MASS, ELSET=EM{k + 1}", f"{eid}, {carrier}",
                         f"*MASS, ELSET=EM{k + 1}", f"{m * layout.scale:.12e}", f"** {name}"))
    return block


def _axial_carrier(layout: _Layout, carrier: int, node: int, direction) -> _Block:
    """The carrier of a mass along one axis only (m d d^T).

    It is a node of its own whose DOF 1 is d . u of the part's node, the other DOFs held, so its kinetic energy
    is m (d . u')^2 / 2.
    """
    d = np.asarray(direction, dtype=float)[: layout.dim]
    terms = [(node + 1, c + 1, -float(d[c])) for c in range(layout.dim) if d[c] != 0]
    lines = ("*NODE", f"{carrier}, {_fmt(layout.pad[node])}", "*EQUATION", str(len(terms) + 1),
             ", ".join([f"{carrier}, 1, 1.0", *(f"{n}, {c}, {v:.16g}" for n, c, v in terms)]))
    return _Block(lines, axial=(carrier,))


def _spring_block(layout: _Layout) -> _Block:
    """Every actuator spring as a SPRINGA element to a held node one length unit behind the port's node.

    SPRINGA acts along the line of its two nodes. In 2D the spring sits on a carrier node tied in-plane to the
    port's node (as the masses, a spring on a node of an expanded plane element stops ccx).
    """
    model = layout.model
    first_node = layout.n_nodes + len(model.lumped_masses) + 1
    first_elem = layout.n_elements + len(model.lumped_masses) + 1
    block = _Block(())
    for k, (name, (node, direction, stiffness)) in enumerate(model.springs.items()):
        carrier, ground = node + 1, first_node + 2 * k + 1
        if layout.dim == 2:
            carrier = first_node + 2 * k
            block += _Block(tuple(_tied_in_plane(layout, carrier, node)), out_of_plane=(carrier,))
        spot = layout.pad[node] - 1e-3 * np.asarray(direction)[:3]
        block += _Block(("*NODE", f"{ground}, {_fmt(spot)}",
                         f"*ELEMENT, TYPE=SPRINGA, ELSET=ES{k + 1}", f"{first_elem + k}, {ground}, {carrier}",
                         f"*SPRING, ELSET=ES{k + 1}", "", f"{stiffness * layout.scale:.12e}",
                         f"** actuator {name}"), ground=(ground,))
    return block


def _inertia_block(layout: _Layout) -> _Block:
    """Every point mass's own inertia J as a MASS element J on a carrier node whose DOF 1 is the rigid rotation
    t . u of the nodes around the point mass (an *EQUATION, 4 terms a line), its DOFs 2-3 held: kinetic energy
    J (t . u')^2 / 2, as ``J t t^T`` in flexdyn's mass matrix."""
    model = layout.model
    first_node = layout.n_nodes + len(model.lumped_masses) + 2 * len(model.springs) + 1
    first_elem = layout.n_elements + len(model.lumped_masses) + len(model.springs) + 1
    block = _Block(())
    for k, (name, (dofs, t, inertia)) in enumerate(getattr(model, "rotary_inertias", {}).items()):
        carrier, eid = first_node + k, first_elem + k
        terms = [(carrier, 1, 1.0)] + [(int(d) // layout.dim + 1, int(d) % layout.dim + 1, -float(c))
                                       for d, c in zip(dofs, t, strict=True) if abs(c) > 1e-9 * np.max(np.abs(t))]
        rows = [", ".join(f"{n}, {c}, {v:.16g}" for n, c, v in terms[i:i + 4]) for i in range(0, len(terms), 4)]
        at = layout.pad[model.mesh.points[name]]
        block += _Block(("*NODE", f"{carrier}, {_fmt(at)}", "*EQUATION", str(len(terms)), *rows,
                         f"*ELEMENT, TYPE=MASS, ELSET=EJ{k + 1}", f"{eid}, {carrier}", f"*MASS, ELSET=EJ{k + 1}",
                         f"{inertia * layout.scale:.12e}", f"** inertia of {name}"), axial=(carrier,))
    return block


def _boundary_lines(layout: _Layout, extras: _Block) -> list[str]:
    """The clamp (NSET=CLAMP, in-plane or all DOFs) and the held DOFs of the extra nodes."""
    lines = ["*NSET, NSET=CLAMP", *_rows_of_16(layout.model.mesh.clamped + 1), "*BOUNDARY",
             f"CLAMP, 1, {layout.dim}"]
    lines += [f"{n}, 3, 3" for n in extras.out_of_plane]
    lines += [f"{n}, 2, 3" for n in extras.axial]
    return lines + [f"{n}, 1, 3" for n in extras.ground]


def _step_lines(layout: _Layout, analysis: str, n_modes: int, loads, print_nodes) -> list[str]:
    """The one step: ``*FREQUENCY`` with ``n_modes``, or ``*STATIC`` with scaled nodal loads and a print set."""
    if analysis == "modal":
        return ["*STEP", "*FREQUENCY", f"{int(n_modes)}", "*END STEP"]
    loads = loads or {}
    lines = ["*STEP", "*STATIC", "*CLOAD"]
    for node, force in loads.items():
        lines += [f"{int(node) + 1}, {c + 1}, {force[c] * layout.scale:.12e}" for c in range(layout.dim)
                  if force[c] != 0]
    printed = np.asarray(list(loads) if print_nodes is None else print_nodes, dtype=int) + 1
    lines += ["*NSET, NSET=NOUT", *_rows_of_16(printed), "*NODE PRINT, NSET=NOUT", "U", "*END STEP"]
    return lines


def run(deck: str | Path, ccx: str | None = None, threads: int | None = None, timeout: float = 3600.0,
        dim: int = 2, thickness_scale: float = 1.0) -> CalculixResult:
    """Run ``ccx`` on a deck (in its folder) and parse the ``.dat`` file.

    Parameters
    ----------
    deck : str or Path
        The ``.inp`` file.
    ccx : str, optional
        The executable (default :func:`ccx_path`).
    threads : int, optional
        OMP_NUM_THREADS for ccx (default: all cores).
    timeout : float
        Seconds before ccx is stopped.
    dim : int
        Displacement components to keep.
    thickness_scale : float
        Section / b of the deck (the static displacements are already those of the plate, since the loads were
        scaled; kept for the record).

    Returns
    -------
    CalculixResult
        Frequencies (Hz) of a modal deck, printed displacements (m) of a static one, the wall time and version.

    Raises
    ------
    FileNotFoundError
        When CalculiX is not installed.
    RuntimeError
        When ccx fails (the message ends with its last lines of output).
    """
    exe = ccx or ccx_path()
    if exe is None:
        raise FileNotFoundError("CalculiX (ccx) is not installed; on Debian: apt-get install calculix-ccx")
    deck = Path(deck)
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = str(threads or os.cpu_count() or 1)
    env["CCX_NPROC_EQUATION_SOLVER"] = env["OMP_NUM_THREADS"]
    start = time.perf_counter()
    proc = subprocess.run([exe, "-i", deck.stem], cwd=deck.parent, env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)
    wall = time.perf_counter() - start
    dat = deck.with_suffix(".dat")
    text = dat.read_text() if dat.exists() else ""
    if proc.returncode != 0 or "*ERROR" in proc.stdout or not text:
        tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-8:])
        raise RuntimeError(f"ccx failed on {deck} (exit {proc.returncode}):\n{tail}")
    version = ""
    match = re.search(r"Version\s+([\d.]+)", proc.stdout)
    if match:
        version = match.group(1)
    forces = tuple({node: f / thickness_scale for node, f in step.items()} for step in parse_forces(text, dim))
    return CalculixResult(parse_frequencies(text), parse_displacements(text, dim), wall, deck, version,
                          {"thickness_scale": thickness_scale}, forces)


def parse_frequencies(dat_text: str) -> np.ndarray:
    """Natural frequencies (Hz, the cycles/time column) from a ``.dat`` eigenvalue table."""
    freqs = []
    for block in dat_text.split("E I G E N V A L U E   O U T P U T")[1:]:
        for line in block.splitlines():
            parts = line.split()
            if len(parts) == 5 and parts[0].isdigit():
                try:
                    freqs.append(float(parts[3]))
                except ValueError:
                    continue
            elif freqs and ("P A R T I C" in line or "E I G E N" in line):
                break
    return np.asarray(freqs)


def parse_displacements(dat_text: str, dim: int = 2) -> dict[int, np.ndarray]:
    """Printed displacements ``node ux uy uz`` (last step) as {0-based node: array(dim)}."""
    out: dict[int, np.ndarray] = {}
    in_block = False
    for line in dat_text.splitlines():
        if line.strip().startswith("displacements"):
            in_block, out = True, {}
            continue
        if in_block:
            parts = line.split()
            if len(parts) == 4 and parts[0].isdigit():
                out[int(parts[0]) - 1] = np.array([float(v) for v in parts[1:1 + dim]])
            elif parts:
                in_block = False
    return out


def parse_forces(dat_text: str, dim: int = 2) -> list[dict[int, np.ndarray]]:
    """Printed reaction forces ``node fx fy fz``, one {0-based node: array(dim)} per printed block (step).

    Parameters
    ----------
    dat_text : str
        The ``.dat`` file's text.
    dim : int
        Force components to keep.

    Returns
    -------
    list of dict
        One dict per ``forces`` block, in the order printed, N (as in the deck: not rescaled).
    """
    blocks: list[dict[int, np.ndarray]] = []
    current: dict[int, np.ndarray] | None = None
    for line in dat_text.splitlines():
        if line.strip().startswith("forces"):
            current = {}
            blocks.append(current)
            continue
        if current is not None:
            parts = line.split()
            if len(parts) == 4 and parts[0].isdigit():
                current[int(parts[0]) - 1] = np.array([float(v) for v in parts[1:1 + dim]])
            elif parts:
                current = None
    return blocks


def compare_frequencies(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """Relative differences (ours - ccx) / ccx, mode by mode, over the modes both have.

    Parameters
    ----------
    ours, theirs : array_like
        Frequencies, Hz (any unit, the same for both).

    Returns
    -------
    ndarray
        ``(ours - theirs) / theirs`` over the first ``min(len(ours), len(theirs))`` modes.
    """
    k = min(len(ours), len(theirs))
    ours, theirs = np.asarray(ours[:k]), np.asarray(theirs[:k])
    return (ours - theirs) / theirs


def cross_check_modal(model: FEModel, frequencies, workdir: str | Path, n_modes: int | None = None,
                      ccx: str | None = None, threads: int | None = None) -> dict[str, Any]:
    """Run the same modal analysis in CalculiX and compare, mode by mode.

    Returns a dict: ``frequencies`` (ccx, Hz), ``relative_differences`` ((ours - ccx) / ccx),
    ``max_relative_difference``, ``element``, ``section_thickness``, ``wall_time``, ``version``, ``deck``.
    """
    frequencies = np.asarray(frequencies)
    n = int(n_modes or len(frequencies))
    deck = write_deck(model, Path(workdir) / "modal.inp", analysis="modal", n_modes=n)
    result = run(deck, ccx=ccx, threads=threads, dim=model.dim)
    rel = compare_frequencies(frequencies, result.frequencies)
    return {"frequencies": result.frequencies, "relative_differences": rel,
            "max_relative_difference": float(np.max(np.abs(rel))) if rel.size else None,
            "element": _ELEMENT[(model.mesh.cell_type, model.idealization)],
            "section_thickness": section_thickness(model) if model.dim == 2 else None,
            "wall_time": result.wall_time, "version": result.version, "deck": str(deck)}
