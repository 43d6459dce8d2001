"""What ``flexdyn fem`` computes, callable from Python: the FE modes of a mechanism, optionally checked by CalculiX.

:func:`analyze` estimates the size of the model first and refuses one beyond ``max_dofs`` before gmsh is
started, then meshes the mechanism (:func:`~flexdyn.fem.mesh`), assembles it (:func:`~flexdyn.fem.build`),
solves for its lowest modes (:func:`~flexdyn.fem.modal`) and, if asked, runs the same modal analysis in
CalculiX. It returns an :class:`FEAnalysis`, whose ``to_dict()`` is the JSON of ``flexdyn fem --json``.

Examples
--------
>>> import flexdyn as fd
>>> mech = fd.load_example("single-hinge-lever")
>>> result = fd.fem.analyze(mech, n_modes=2, elements_across_neck=1, body_size=5e-3)
>>> len(result.modes.frequencies), 78 < result.to_dict()["modes"][0]["frequency"] < 82
(2, True)
"""

from __future__ import annotations

import dataclasses
import functools
import resource
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError, lookup
from .assembly import IDEALIZATIONS, build
from .calculix import ccx_path, cross_check_modal
from .estimate import DOF_FACTOR, MEMORY_FACTOR, SizeEstimate, default_max_dofs, physical_memory
from .estimate import estimate as estimate_size
from .mesh import ELEMENTS_3D, mesh
from .modal import modal

__all__ = ["EFFECTIVE_MASS_DEFINITION", "MAX_ELEMENTS_ACROSS_NECK", "NOT_MOVED", "FEAnalysis", "analyze"]

#: Beyond this the 2D mesh of the larger examples passes 10^6 DOFs (and gmsh's memory grows without bound as the
#: element size goes to zero); a converged hinge stiffness needs about 8.
MAX_ELEMENTS_ACROSS_NECK = 50.0

#: The numbers alone mislead: a mode that hardly moves a port shows a huge mass there (tonnes for a 20 g part).
EFFECTIVE_MASS_DEFINITION = ("effective mass at a port: 1 / phi^2, phi the port's motion along its direction in "
                             "the mass-normalised mode (the mass of a one-DOF oscillator at the port with that "
                             "mode's frequency); large when the mode hardly moves the port, and shown as - in the "
                             "table above 1e6 times the mass of the part (the mode does not move that port)")

#: An effective mass above this multiple of the part's mass means the mode does not move the port.
NOT_MOVED = 1e6

#: The unit of every quantity in ``to_dict()``.
_UNITS = {"frequency": "Hz", "damping_ratio": "1", "effective_mass": "kg", "mass": "kg", "memory": "B",
          "peak_memory": "B", "wall_time": "s"}

_Progress = Callable[[str, float | None], None]


@dataclass(frozen=True, eq=False, repr=False)
class FEAnalysis:
    """The FE model of a mechanism with its lowest modes, the size estimated beforehand and what the run cost.

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism analysed.
    idealization : {"plane-stress", "plane-strain", "3d"}
        How the plate was modelled.
    elements_across_neck : float
        Elements across the thinnest section of every neck.
    estimate : SizeEstimate
        The DOFs and peak memory expected before meshing (:func:`flexdyn.fem.estimate.estimate`).
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`); its ``mesh`` is the mesh.
    modes : ModalResult
        Its lowest modes (:func:`flexdyn.fem.modal`).
    calculix : dict or None
        The CalculiX cross-check (:func:`flexdyn.fem.calculix.cross_check_modal`: frequencies in Hz, relative
        differences, element, version, ``wall_time`` in s), or None when it was not asked for. Its ``deck``
        path was in a temporary folder, gone since; the deck is ``calculix_deck``.
    calculix_deck : str or None
        The text of the CalculiX input deck that was run.
    wall_time : float
        Wall-clock time of the whole analysis, s.
    peak_memory : float
        Peak resident memory of the process so far, B (``resource.getrusage``; it includes what ran before).
    """

    mechanism: Any
    idealization: str
    elements_across_neck: float
    estimate: SizeEstimate
    model: Any
    modes: Any
    calculix: dict | None
    calculix_deck: str | None
    wall_time: float
    peak_memory: float

    def __repr__(self) -> str:
        f = self.modes.frequencies
        check = "" if self.calculix is None else \
            f", CalculiX within {self.calculix['max_relative_difference']:.1e}"
        return (f"<FEAnalysis of '{self.mechanism.name}' ({self.idealization}): {self.model.ndof} DOFs, "
                f"{len(f)} modes from {f[0]:.4g} Hz{check}, {self.wall_time:.3g} s>")

    def to_dict(self) -> dict:
        """The JSON of ``flexdyn fem --json`` (SI units, each stated in ``units``).

        Returns
        -------
        dict
        """
        model, modes, fmesh = self.model, self.modes, self.model.mesh
        data = {
            "mechanism": self.mechanism.name,
            "idealization": self.idealization,
            "ndof": model.ndof,
            "mesh": {"nodes": int(fmesh.nodes.shape[0]), "elements": len(fmesh.cells), "cell_type": fmesh.cell_type,
                     "elements_across_neck": self.elements_across_neck,
                     **({"layers": int(fmesh.details["layers"])} if "layers" in fmesh.details else {})},
            "modes": [{"mode": i + 1, "frequency": float(f), "damping_ratio": float(z), "kind": modes.kinds[i],
                       "effective_mass": {p: float(v[i]) for p, v in modes.effective_mass.items()}}
                      for i, (f, z) in enumerate(zip(modes.frequencies, modes.damping_ratios, strict=True))],
            "mass": model.mesh_mass(),
            "estimate": {"dofs": self.estimate.dofs, "memory": self.estimate.memory, "dof_factor": DOF_FACTOR,
                         "memory_factor": MEMORY_FACTOR},
            "run": {"wall_time": self.wall_time, "peak_memory": self.peak_memory},
            "units": dict(_UNITS),
            "assumptions": [*modes.assumptions, EFFECTIVE_MASS_DEFINITION],
        }
        if self.calculix is not None:
            data["calculix"] = {k: v for k, v in self.calculix.items() if k != "deck"}
        return data


def analyze(mech, idealization: str = "plane-stress", n_modes: int = 6, elements_across_neck: float = 4.0,
            body_size: float | None = None, *, element: str = "hex", layers: int | None = None,
            max_dofs: int | None = None, calculix: bool = False,
            progress: _Progress | None = None, log: Callable[[str], Any] | None = None,
            names: Mapping[str, str] | None = None) -> FEAnalysis:
    """The lowest FE modes of ``mech``: estimate the size, mesh, assemble, solve (and cross-check with CalculiX).

    Parameters
    ----------
    mech : Mechanism
        From :func:`flexdyn.load` or :func:`flexdyn.load_example`; every body drawn, every hinge with a profile.
    idealization : {"plane-stress", "plane-strain", "3d"}
        Plane stress or plane strain on triangles, or the plate extruded to its thickness (3D).
    n_modes : int
        Number of modes, at least 1 and fewer than the model's DOFs less one.
    elements_across_neck : float
        Elements across the thinnest section of every neck, from 1 to :data:`MAX_ELEMENTS_ACROSS_NECK`.
    body_size : float, optional
        Largest element size in the bodies, m, at most 1 m (default: a third of the smallest side of the moving
        bodies' bounding boxes).
    element : {"hex", "tet"}
        The 3D element: 20-node hexahedra in layers (the default: f1 of the single-hinge lever within 0.05 % of
        the converged value at 25 000 DOFs and 0.02 % at 50 000, where tetrahedra at 73 500 DOFs are 0.17 % high;
        docs/fem.md, bench/fem_3d_hex.py) or quadratic tetrahedra (:func:`flexdyn.fem.mesh`). Ignored in 2D.
        Where gmsh cannot make the quadrangles of the hexahedra (every retry folded some), the tetrahedra are
        used, and the assumptions say so.
    layers : int, optional
        Hexahedra: layers per half thickness (default ``ceil(elements_across_neck)``).
    max_dofs : int, optional
        Refuse, before meshing, a model estimated larger than this many free DOFs (default: the largest whose
        estimated peak memory fits in half of the machine's physical memory).
    calculix : bool
        Run the same modal analysis in CalculiX (``ccx`` must be installed) and compare the frequencies.
    progress : callable, optional
        Called as ``progress(stage, fraction)`` (stages geometry, mesh, assembly, eigen-solve, calculix);
        ``fraction`` is None while a stage runs.
    log : callable, optional
        Called with each line of news: the size estimate and its limit before meshing, the mesh once made.
    names : mapping of str to str, optional
        How the caller calls ``elements_across_neck``, ``body_size``, ``idealization`` and ``max_dofs`` in the
        messages (the command line: their flags).

    Returns
    -------
    FEAnalysis

    Raises
    ------
    InputError
        For a bad option, a model estimated beyond ``max_dofs`` (the message gives the ways to shrink it, each
        with its estimate), or a description that cannot be meshed.
    """
    started = time.perf_counter()
    _check_options(idealization, n_modes, elements_across_neck, body_size, calculix)
    lookup(dict.fromkeys(ELEMENTS_3D), element, "3D element", parameter="element")
    say = log if log is not None else (lambda line: None)
    shape = _Shape(element if idealization == "3d" else "tet", layers if idealization == "3d" else None)
    sized = functools.partial(_checked_size, mech, idealization, elements_across_neck, body_size, max_dofs, say,
                              names or {})
    estimate = sized(shape)
    try:
        fmesh = mesh(mech, elements_across_neck=elements_across_neck, body_size=body_size, progress=progress,
                     dim=estimate.dim, element=shape.element, layers=shape.layers)
    except InputError as error:
        if shape.element != "hex":
            raise
        # gmsh's subdivided quadrangles can fold where a notch arc runs tangent into a straight edge: the
        # tetrahedra need no quadrangles
        say(f"hexahedra: {error}; meshing with tetrahedra instead")
        estimate = sized(_Shape("tet", None))
        fmesh = mesh(mech, elements_across_neck=elements_across_neck, body_size=body_size, progress=progress,
                     dim=3, element="tet")
        fmesh = dataclasses.replace(fmesh, assumptions=(*fmesh.assumptions, "3D element: quadratic tetrahedra, "
                                                        f"as the quadrangles for hexahedra failed ({error})"))
    say(f"mesh: {fmesh.nodes.shape[0]} nodes, {len(fmesh.cells)} {fmesh.cell_type} elements, "
        f"{fmesh.free_ndof} free DOFs (estimated {estimate.dofs})")
    model = build(mech, fmesh, idealization=idealization, progress=progress)
    if n_modes >= model.ndof - 1:
        raise InputError(f"n_modes={n_modes}: the model has only {model.ndof} DOFs", parameter="n_modes")
    modes = modal(model, n_modes=n_modes, progress=progress)
    check, deck = _cross_check(model, modes, progress) if calculix else (None, None)
    return FEAnalysis(mech, idealization, float(elements_across_neck), estimate, model, modes, check, deck,
                      time.perf_counter() - started, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0)


def _check_options(idealization: str, n_modes: int, elements_across_neck: float, body_size: float | None,
                   calculix: bool) -> None:
    """Refuse a bad option before any computation, naming its parameter."""
    lookup(dict.fromkeys(IDEALIZATIONS), idealization, "idealization", parameter="idealization")
    if not n_modes >= 1:
        raise InputError(f"n_modes={n_modes}: must be at least 1", parameter="n_modes")
    if not 1 <= elements_across_neck <= MAX_ELEMENTS_ACROSS_NECK:  # NaN and inf too
        raise InputError(f"elements_across_neck={elements_across_neck:g}: must be a number from 1 to "
                         f"{MAX_ELEMENTS_ACROSS_NECK:g}", parameter="elements_across_neck")
    if body_size is not None and not 0 < body_size <= 1.0:
        raise InputError(f"body_size={body_size:g}: must be a length above 0 and at most 1 m",
                         parameter="body_size")
    if calculix and ccx_path() is None:
        raise InputError("calculix: CalculiX (ccx) is not installed (Debian: apt-get install calculix-ccx)",
                         parameter="calculix")


def _setting(names: Mapping[str, str], parameter: str, value: str, shown: str) -> str:
    """A setting as the caller writes it: ``--flag shown`` when ``names`` has the parameter, else ``name=value``."""
    return f"{names[parameter]} {shown}" if parameter in names else f"{parameter}={value}"


@dataclass(frozen=True)
class _Shape:
    """The 3D element ("tet" in 2D, where it does not matter) and the hexahedra's layers per half thickness."""

    element: str
    layers: int | None


def _checked_size(mech, idealization: str, elements_across_neck: float, body_size: float | None,
                  max_dofs: int | None, say: Callable[[str], Any], names: Mapping[str, str],
                  shape: _Shape = _Shape("tet", None)) -> SizeEstimate:
    """Estimate the model before meshing, tell ``say``, and refuse one beyond the limit, with ways to shrink it.

    The default limit is the largest model whose estimated peak memory fits in half of the machine's physical
    memory. The refusal gives the estimate and, for each way to shrink the model, its estimate too.
    """
    dim = 3 if idealization == "3d" else 2
    shaped = {"element": shape.element, "layers": shape.layers} if dim == 3 else {}
    est = estimate_size(mech, elements_across_neck=elements_across_neck, body_size=body_size, dim=dim, **shaped)
    memory = physical_memory()
    limit = max_dofs if max_dofs is not None else default_max_dofs(dim, memory, shape.element)
    flag = names.get("max_dofs", "max_dofs")
    origin = flag if max_dofs is not None else \
        f"the default {flag}, half of this machine's {memory / 2**30:.3g} GB" if memory else "the default"
    say(f"{mech.name}: {idealization} model of {est.describe()}; limit {limit} DOFs ({origin})")
    if est.dofs <= limit:
        return est
    options = []
    if elements_across_neck >= 2:
        fewer = max(1.0, elements_across_neck / 2)
        e = estimate_size(mech, elements_across_neck=fewer, body_size=body_size, dim=dim, **shaped)
        if e.dofs < 0.95 * est.dofs:  # not where the bodies' size sets the count (a body size of 1 um)
            options.append(f"{_setting(names, 'elements_across_neck', f'{fewer:g}', f'{fewer:g}')} "
                           f"(about {e.dofs} DOFs)")
    coarser = 2 * est.body_size
    e = estimate_size(mech, elements_across_neck=elements_across_neck, body_size=coarser, dim=dim, **shaped)
    shown = repr(f"{coarser * 1e3:.3g} mm")
    options.append(f"{_setting(names, 'body_size', f'{coarser:.3g}', shown)} (about {e.dofs} DOFs)")
    if dim == 3:
        e = estimate_size(mech, elements_across_neck=elements_across_neck, body_size=body_size, dim=2)
        options.append(f"{_setting(names, 'idealization', repr('plane-strain'), 'plane-strain')} "
                       f"(2D, about {e.dofs} DOFs)")
    raise InputError(f"the {idealization} model with {elements_across_neck:g} "
                     f"elements across the neck would have {est.describe()}, above the limit of {limit} DOFs "
                     f"({origin}). Make it smaller: {'; '.join(options)}; or raise {flag}", parameter="max_dofs")


def _cross_check(model, modes, progress: _Progress | None) -> tuple[dict, str]:
    """The CalculiX cross-check of the modes, and the text of the deck it ran (its folder is temporary)."""
    if progress is not None:
        progress("calculix", None)
    with tempfile.TemporaryDirectory(prefix="flexdyn-ccx-") as work:
        check = cross_check_modal(model, modes.frequencies, work)
        return check, Path(check["deck"]).read_text()
