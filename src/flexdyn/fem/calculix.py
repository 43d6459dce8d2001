"""CalculiX cross-check: the same mesh and model as a ``.inp`` deck, ``ccx`` run, results parsed.

Element types are written explicitly (meshio's Abaqus defaults are wrong for CalculiX): CPS6 for plane stress,
CPE6 for plane strain, C3D10 in 3D. CalculiX expands plane elements into one layer of 3D elements of the section
thickness, so a section as thick as the plate moves a "plane-stress" model toward plane strain. For a true plane
stress model the deck uses a thin section (the thinnest neck / 60) and scales loads and lumped masses by
section / b; displacements and frequencies are then those of the plate of thickness b.

Examples
--------
>>> import pathlib, tempfile
>>> from flexdyn.fem import build, mesh
>>> from flexdyn.fem._demo import single_hinge_lever
>>> mech = single_hinge_lever()
>>> model = build(mech, mesh(mech, elements_across_neck=2, body_size=5e-3))
>>> deck = write_deck(model, pathlib.Path(tempfile.mkdtemp()) / "lever.inp", n_modes=3)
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

__all__ = ["CalculixResult", "ccx_path", "compare_frequencies", "run", "section_thickness", "write_deck"]

_ELEMENT = {("triangle6", "plane-stress"): "CPS6", ("triangle6", "plane-strain"): "CPE6",
            ("tetra10", "3d"): "C3D10"}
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
    version : str
    details : dict
    """

    frequencies: np.ndarray
    displacements: dict[int, np.ndarray] = field(default_factory=dict)
    wall_time: float = 0.0
    deck: Path | None = None
    version: str = ""
    details: dict[str, Any] = field(default_factory=dict)


def ccx_path() -> str | None:
    """Path of the CalculiX executable (``$FLEXDYN_CCX``, ``ccx`` or ``ccx_2.20`` on PATH), or None."""
    env = os.environ.get("FLEXDYN_CCX")
    if env:
        return env if shutil.which(env) else None
    for name in ("ccx", "ccx_2.20"):
        found = shutil.which(name)
        if found:
            return found
    return None


def section_thickness(model: FEModel) -> float:
    """Section thickness written to the deck, m: b for plane strain, thinnest neck / 60 for plane stress."""
    if model.idealization == "plane-stress":
        zones = [h for h in (model.mesh.mechanism.hinges if model.mesh.mechanism else ())]
        from .geometry import hinge_zone

        t_min = min((hinge_zone(h).t_min for h in zones), default=model.thickness)
        return min(t_min, model.thickness) / THIN_SECTION_DIVISOR
    return model.thickness


def _fmt(values) -> str:
    return ", ".join(f"{v:.12e}" for v in values)


def write_deck(model: FEModel, path: str | Path, analysis: str = "modal", n_modes: int = 6,
               loads: dict[int, np.ndarray] | None = None, print_nodes=None) -> Path:
    """Write the FE model as a CalculiX input deck.

    Parameters
    ----------
    model : FEModel
    path : path of the ``.inp`` file (its stem names the job)
    analysis : {"modal", "static"}
    n_modes : int
        Modes of a modal analysis.
    loads : dict of node to force vector, N
        Nodal forces of a static analysis (totals over the plate thickness).
    print_nodes : array of node indices
        Nodes whose displacements a static analysis prints (default: the loaded nodes).
    """
    key = (model.mesh.cell_type, model.idealization)
    if key not in _ELEMENT:
        raise InputError(f"CalculiX export: no element for {key[0]} in {key[1]}")
    if analysis not in ("modal", "static"):
        raise InputError(f"CalculiX analysis '{analysis}': must be modal or static")
    path = Path(path)
    dim = model.dim
    section = section_thickness(model) if dim == 2 else None
    scale = section / model.thickness if dim == 2 else 1.0
    nodes = model.mesh.nodes
    lines = ["*HEADING", f"flexdyn {model.mesh.mechanism.name if model.mesh.mechanism else ''}: "
             f"{model.idealization}, {model.ndof} DOFs", "*NODE, NSET=NALL"]
    pad = np.zeros((nodes.shape[0], 3))
    pad[:, :dim] = nodes
    lines += [f"{i + 1}, {_fmt(p)}" for i, p in enumerate(pad)]
    lines.append(f"*ELEMENT, TYPE={_ELEMENT[key]}, ELSET=EALL")
    for e, c in enumerate(model.mesh.cells + 1):
        entries = [str(e + 1), *map(str, c)]
        # at most 16 entries per line: continue with a trailing comma
        chunks = [entries[i:i + 16] for i in range(0, len(entries), 16)]
        lines.append(",\n".join(", ".join(ch) for ch in chunks))
    n_elem = len(model.mesh.cells)
    mat = model.material
    lines += ["*MATERIAL, NAME=MAT", "*ELASTIC", f"{mat.E:.12e}, {mat.nu:.12e}", "*DENSITY", f"{mat.rho:.12e}"]
    lines.append("*SOLID SECTION, ELSET=EALL, MATERIAL=MAT")
    if dim == 2:
        lines.append(f"{section:.12e}")
    mass_nodes, axial_nodes = [], []
    directions = getattr(model, "mass_directions", {})
    for k, (name, (node, m)) in enumerate(model.lumped_masses.items()):
        eid = n_elem + k + 1
        carrier = node + 1
        if name in directions:
            # a mass along one axis only (m d d^T): its own node whose DOF 1 is d . u of the part's node, the
            # other DOFs held, so its kinetic energy is m (d . u')^2 / 2
            carrier = nodes.shape[0] + k + 1
            axial_nodes.append(carrier)
            d = np.asarray(directions[name], dtype=float)[:dim]
            terms = [(node + 1, c + 1, -float(d[c])) for c in range(dim) if d[c] != 0]
            lines += ["*NODE", f"{carrier}, {_fmt(pad[node])}", "*EQUATION", str(len(terms) + 1),
                      ", ".join([f"{carrier}, 1, 1.0", *(f"{n}, {c}, {v:.16g}" for n, c, v in terms)])]
        elif dim == 2:
            # a MASS element on a node of an expanded plane element stops ccx (add_bo_st); put it on its own node,
            # tied in-plane to the part's node and held out of plane
            carrier = nodes.shape[0] + k + 1
            mass_nodes.append(carrier)
            lines += ["*NODE", f"{carrier}, {_fmt(pad[node])}", "*EQUATION"]
            lines += [f"2\n{carrier}, {c + 1}, 1.0, {node + 1}, {c + 1}, -1.0" for c in range(2)]
        lines += [f"*ELEMENT, TYPE=MASS, ELSET=EM{k + 1}", f"{eid}, {carrier}",
                  f"*MASS, ELSET=EM{k + 1}", f"{m * scale:.12e}", f"** {name}"]
    ground_nodes = []
    next_node = nodes.shape[0] + len(model.lumped_masses) + 1
    next_elem = n_elem + len(model.lumped_masses) + 1
    for k, (name, (node, direction, stiffness)) in enumerate(model.springs.items()):
        # SPRINGA acts along the line of its two nodes: a held node one length unit behind the port's node
        carrier, ground = node + 1, next_node + 1
        if dim == 2:
            carrier = next_node
            mass_nodes.append(carrier)
            lines += ["*NODE", f"{carrier}, {_fmt(pad[node])}", "*EQUATION"]
            lines += [f"2\n{carrier}, {c + 1}, 1.0, {node + 1}, {c + 1}, -1.0" for c in range(2)]
        spot = pad[node] - 1e-3 * np.asarray(direction)[:3]
        lines += ["*NODE", f"{ground}, {_fmt(spot)}"]
        ground_nodes.append(ground)
        lines += [f"*ELEMENT, TYPE=SPRINGA, ELSET=ES{k + 1}", f"{next_elem}, {ground}, {carrier}",
                  f"*SPRING, ELSET=ES{k + 1}", "", f"{stiffness * scale:.12e}", f"** actuator {name}"]
        next_node += 2
        next_elem += 1
    lines.append("*NSET, NSET=CLAMP")
    clamped = model.mesh.clamped + 1
    lines += [", ".join(map(str, clamped[i:i + 16])) for i in range(0, len(clamped), 16)]
    lines += ["*BOUNDARY", f"CLAMP, 1, {dim}"]
    lines += [f"{n}, 3, 3" for n in mass_nodes]
    lines += [f"{n}, 2, 3" for n in axial_nodes]
    lines += [f"{n}, 1, 3" for n in ground_nodes]
    lines.append("*STEP")
    if analysis == "modal":
        lines += ["*FREQUENCY", f"{int(n_modes)}"]
    else:
        loads = loads or {}
        lines += ["*STATIC", "*CLOAD"]
        for node, force in loads.items():
            for c in range(dim):
                if force[c] != 0:
                    lines.append(f"{int(node) + 1}, {c + 1}, {force[c] * scale:.12e}")
        printed = np.asarray(list(loads) if print_nodes is None else print_nodes, dtype=int) + 1
        lines.append("*NSET, NSET=NOUT")
        lines += [", ".join(map(str, printed[i:i + 16])) for i in range(0, len(printed), 16)]
        lines += ["*NODE PRINT, NSET=NOUT", "U"]
    lines.append("*END STEP")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def run(deck: str | Path, ccx: str | None = None, threads: int | None = None, timeout: float = 3600.0,
        dim: int = 2, thickness_scale: float = 1.0) -> CalculixResult:
    """Run ``ccx`` on a deck (in its folder) and parse the ``.dat`` file.

    Parameters
    ----------
    deck : path of the ``.inp``
    ccx : executable (default :func:`ccx_path`)
    threads : OMP_NUM_THREADS for ccx (default: all cores)
    dim : displacement components to keep
    thickness_scale : section / b of the deck (the static displacements are already those of the plate, since
        the loads were scaled; kept for the record)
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
    return CalculixResult(parse_frequencies(text), parse_displacements(text, dim), wall, deck, version,
                          {"thickness_scale": thickness_scale})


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


def compare_frequencies(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """Relative differences (ours - ccx) / ccx, mode by mode, over the modes both have."""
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
