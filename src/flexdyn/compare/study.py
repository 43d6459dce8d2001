"""Everything ``flexdyn compare`` computes for one mechanism: every model, measurement, and the free decays.

:func:`compare_mechanism` runs the PRB model with both hinge models, the FE model in plane stress and plane
strain (and 3D on request), identifies the measured records, lines the modes up (:func:`compare_modes`) and, at
each damping ratio, compares the velocity peaks of a free decay from the closed form, a numerical integration
of the PRB model and the FE transient (:func:`compare_free_decay`). A method that cannot run on this mechanism
(no drawing for FE, a hinge without profile for the compliance model) is listed in ``skipped`` with the reason,
never silently left out.

The free decay: the lowest mode of the PRB model that moves the output, released from rest with the output
displaced by ``-amplitude`` (so the first velocity peak is positive, as in the paper's tables); the FE transient
is the same experiment on the lowest FE mode that moves the output (modal superposition, exact in time). Modal
damping: every mode gets the damping ratio of the decay.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from ..errors import InputError
from ..results import ModalResult
from .dynamic import DEFAULT_PERIODS, DynamicComparison, compare_free_decay, modal_damping_matrix
from .modes import ModeComparison, combine_measured, compare_modes
from .responses import Integrator, modal_superposition

__all__ = ["MechanismComparison", "compare_mechanism", "free_decay_duration", "measured_modal_result",
           "output_channel"]


@dataclass(frozen=True, eq=False)
class MechanismComparison:
    """The comparison of methods on one mechanism.

    Attributes
    ----------
    mechanism : Mechanism
    modes : ModeComparison
    dynamics : tuple of DynamicComparison
        One per damping ratio (and per extra integrator, see ``details["integrators"]``).
    models : dict
        The PRB ``LinearModel`` of each hinge model, the ``FEModel`` of each idealisation.
    modal : dict of str to ModalResult
    identification : list
        The identification result of each measured file.
    skipped : dict of str to str
        Methods that did not run, and why.
    output : str
        The port (or coordinate) the free decays are read at.
    assumptions : tuple of str
    """

    mechanism: Any
    modes: ModeComparison
    dynamics: tuple[DynamicComparison, ...]
    models: dict[str, Any] = field(default_factory=dict)
    modal: dict[str, ModalResult] = field(default_factory=dict)
    identification: list = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)
    output: str = ""
    assumptions: tuple[str, ...] = ()
    details: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict:
        """The documented JSON of ``flexdyn compare --json``: ``modes``, ``periods``, and the context."""
        periods = []
        for dyn in self.dynamics:
            for row in dyn.rows():
                periods.append({"zeta": dyn.zeta, "integrator": dyn.numerical.method, **row})
        return {
            "mechanism": self.mechanism.name,
            "source": self.mechanism.source,
            "reference": self.modes.reference,
            "modes": self.modes.rows(),
            "unmatched": self.modes.unmatched,
            "output": self.output,
            "periods": periods,
            "dynamics": [d.to_dict() for d in self.dynamics],
            "identification": [r.to_dict() if hasattr(r, "to_dict") else r for r in self.identification],
            "skipped": dict(self.skipped),
            "assumptions": list(self.assumptions),
        }


def output_channel(mechanism, model, output: str | None = None) -> str:
    """The port the free decay is read at: ``output`` if given, else a sensor's port, a port named "output",
    the last port, or the lumped coordinate."""
    if output is not None:
        model.port(output)  # InputError naming the ports that exist
        return output
    for sensor in mechanism.sensors:
        if sensor.port in model.ports:
            return sensor.port
    if "output" in model.ports:
        return "output"
    if not model.ports:
        raise InputError(f"mechanism '{mechanism.name}': no port to read the free decay at")
    return list(model.ports)[-1]


def free_decay_duration(frequency: float, zeta: float, minimum_periods: int = 40, maximum_periods: int = 300,
                        decay_to: float = 0.01, shortest_period: float | None = None,
                        fastest_periods: int = 10_000) -> float:
    """Duration of a free decay: until the envelope falls to ``decay_to``, within [minimum, maximum] periods.

    With ``shortest_period`` (the model's fastest mode, which an integrator must resolve whether excited or not)
    the duration is also kept within ``fastest_periods`` of it, but never below ``minimum_periods``: a stiff
    model otherwise costs minutes of integration (a 6.7 kHz mode under an 11.6 Hz one: 1.7e5 steps).

    Examples
    --------
    >>> round(free_decay_duration(75.99, 0.0088), 3)
    1.096
    >>> free_decay_duration(10.0, 0.001)                          # 300 periods: the envelope needs 73 s
    30.0
    >>> round(free_decay_duration(10.0, 0.001, shortest_period=1e-3), 6)   # 1e4 periods of a 1 kHz mode
    10.0
    """
    period = 1.0 / frequency
    decay = np.log(1.0 / decay_to) / (2 * np.pi * frequency * zeta) if zeta > 0 else np.inf
    duration = float(np.clip(decay, minimum_periods * period, maximum_periods * period))
    if shortest_period is not None and shortest_period > 0:
        duration = min(duration, max(minimum_periods * period, fastest_periods * shortest_period))
    return duration


def measured_modal_result(result) -> ModalResult:
    """An identification result (``flexdyn.identify``) as a ModalResult ``model="measured"`` with uncertainties.

    Accepts an object with ``modes`` (each with ``natural_frequency`` or ``frequency``, ``damping_ratio``,
    ``frequency_std``, ``damping_ratio_std``) or a ModalResult (returned as is).
    """
    if isinstance(result, ModalResult):
        return result
    modes = list(result.modes)
    natural = np.array([getattr(m, "natural_frequency", m.frequency) for m in modes], dtype=float)
    zeta = np.array([m.damping_ratio for m in modes], dtype=float)
    source = result.record.name if getattr(result, "record", None) is not None else ""
    assumptions = (f"identified by {result.method}", *getattr(result, "assumptions", ()),
                   "compared as the undamped natural frequency f_d / sqrt(1 - zeta^2) (viscous model), like the "
                   "models' frequencies")
    return ModalResult(natural, zeta, model="measured", assumptions=assumptions,
                       details={"frequency_std": np.array([m.frequency_std for m in modes], dtype=float),
                                "damping_ratio_std": np.array([m.damping_ratio_std for m in modes], dtype=float),
                                "source": source, "damped_frequency": [m.frequency for m in modes]})


def _identify_file(path):
    """Identify the modes of one measured record with flexdyn's default estimator (NLS, CRLB uncertainties)."""
    from ..identify import identify, read_record

    return identify(read_record(path))


def compare_mechanism(mechanism, measured=(), *, fem: bool = True, fem_3d: bool = False,
                      fem_options: dict | None = None, zetas=None, output: str | None = None,
                      integrators=None, duration: float | None = None, amplitude: float | None = None,
                      periods=DEFAULT_PERIODS, modes: int = 4, fem_mesh=None, fem_idealizations=None,
                      progress=None) -> MechanismComparison:
    """Compare every method on ``mechanism``.

    Parameters
    ----------
    mechanism : Mechanism
    measured : sequence
        Paths of measured free-decay records, or identification results, or measured ModalResults.
    fem, fem_3d : bool
        Run the FE model in plane stress and plane strain; also in 3D.
    fem_options : dict
        Passed to ``flexdyn.fem.mesh`` (``elements_across_neck``, ``body_size``).
    zetas : sequence of float, optional
        Damping ratios of the free decays; default the measured ones, else the description's modal ratio of the
        first mode, else 0.01 (stated as assumed).
    output : str, optional
        Port the decays are read at (see :func:`output_channel`).
    integrators : sequence of Integrator, optional
        Each gives one dynamic comparison per damping ratio (default: DOP853 at rtol 1e-12 only).
    duration : float, optional
        Free decay length, s (default :func:`free_decay_duration`).
    amplitude : float, optional
        Initial output displacement (default 0.1 mm, or 1 mrad for a rotational coordinate).
    modes : int
        Modes computed per model.
    fem_mesh : FEMesh, optional
        A mesh of the same drawing to reuse (sensors at ports are added as lumped masses on the port nodes).
    fem_idealizations : sequence of str, optional
        Which FE sources to run, e.g. ``("fem",)`` for plane stress only (default: plane stress and strain).
    progress : callable, optional
        ``progress(message)`` before each stage.
    """
    from .. import prb

    say = progress or (lambda message: None)
    integrators = integrators or (Integrator(),)
    models, modal, skipped, notes = {}, {}, {}, []
    say("PRB model")
    models["prb"] = prb.build(mechanism, hinge_model="prb")
    modal["prb"] = prb.modal(models["prb"])
    if mechanism.lumped is None:
        try:
            models["prb_compliance"] = prb.build(mechanism, hinge_model="compliance")
            modal["prb_compliance"] = prb.modal(models["prb_compliance"])
        except InputError as error:
            skipped["prb_compliance"] = str(error)
    else:
        skipped["prb_compliance"] = "lumped description: one coordinate, no hinge compliance matrices"
    if not fem:
        skipped["fem"] = "FE not requested (--no-fem)"
    else:
        _run_fem(mechanism, fem_3d, fem_options or {}, modes, models, modal, skipped, say, fem_mesh,
                 fem_idealizations)
    identification = []
    if measured:
        say("identification")
        results = []
        for item in measured:
            found = _identify_file(item) if isinstance(item, str | bytes) or hasattr(item, "__fspath__") else item
            identification.append(found)
            results.append(measured_modal_result(found))
        modal["measured"] = combine_measured(results)
    for name in list(modal):
        if name != "measured" and len(modal[name].frequencies) > modes:
            modal[name] = _first_modes(modal[name], modes)
    table = compare_modes(modal)

    say("free decays")
    model = models["prb"]
    channel = output_channel(mechanism, model, output)
    unit = model.port_units.get(channel, "m")
    amplitude = amplitude if amplitude is not None else (1e-3 if unit == "rad" else 1e-4)
    row = np.asarray(model.ports[channel], dtype=float)
    excited = _first_moving_mode(np.asarray(modal["prb"].port_shapes[channel]))
    if excited > 0:
        notes.append(f"free decay of PRB mode {excited + 1}: the lower modes do not move the output {channel}")
    if zetas is None:
        prb_zeta = float(modal["prb"].damping_ratios[excited])
        if "measured" in modal and np.isfinite(modal["measured"].damping_ratios).any():
            zetas = [float(modal["measured"].damping_ratios[0])]
            notes.append("free decay at the measured damping ratio of the first measured mode")
        elif prb_zeta > 0:
            zetas = [prb_zeta]
            notes.append(f"free decay at the PRB model's damping ratio of that mode ({model.damping})")
        else:
            zetas = [0.01]
            notes.append("no damping given: the free decay assumes zeta = 0.01")
    shape = np.asarray(modal["prb"].shapes)[:, excited]
    scale = -amplitude / float(row @ shape)
    x0 = scale * shape
    dynamics = []
    fem_mode = modal.get("fem")
    fem_index = None
    if fem_mode is not None and channel in fem_mode.port_shapes:
        fem_index = _first_moving_mode(np.asarray(fem_mode.port_shapes[channel]))
    omega_max = float(np.sqrt(np.abs(scipy.linalg.eigvals(model.K, model.M)).max()))
    shortest = 2 * np.pi / omega_max if omega_max > 0 and np.isfinite(omega_max) else None
    for zeta in zetas:
        f1 = float(modal["prb"].frequencies[excited])
        t_end = duration or free_decay_duration(f1, zeta, shortest_period=shortest)
        C = modal_damping_matrix(model.M, model.K, zeta)
        fem_response = None
        if fem_index is not None:
            phi = float(fem_mode.port_shapes[channel][fem_index])
            f_fem = float(fem_mode.frequencies[fem_index])
            fem_response = modal_superposition([f_fem], [zeta], [phi], [-amplitude / phi],
                                               method=f"FE transient: modal superposition of FE mode "
                                                      f"{fem_index + 1} ({f_fem:.5g} Hz), exact in time")
        for integrator in integrators:
            dynamics.append(compare_free_decay(
                model.M, C, model.K, x0, np.zeros_like(x0), row, t_end, integrator, fem_response, periods,
                f"{unit}/s",
                (f"free decay of PRB mode {excited + 1} released from rest, output {channel} at {-amplitude:g} {unit}",
                 f"modal damping zeta = {zeta:.6g} on every mode", f"duration {t_end:.4g} s")))
    assumptions = tuple(dict.fromkeys(
        [*notes, *(f"{name}: {a}" for name, result in modal.items() for a in result.assumptions)]))
    return MechanismComparison(mechanism, table, tuple(dynamics), models, modal, identification, skipped,
                               channel, assumptions, {"amplitude": amplitude, "zetas": list(zetas)})


def in_plane_modes(model, result: ModalResult, count: int) -> ModalResult:
    """The first ``count`` modes of a 3D FE result that move in the plane, comparable with the planar models.

    A mode is in-plane when most of its squared nodal motion is the mid-plane-symmetric in-plane part; the others
    (out-of-plane bending, torsion) are listed in ``details["out_of_plane_frequencies"]``.
    """
    from scipy.spatial import cKDTree

    shapes = np.asarray(model.expand(np.asarray(result.shapes)))  # (nodes, 3, modes)
    nodes = np.asarray(model.mesh.nodes, dtype=float)
    mirrored = nodes.copy()
    mirrored[:, 2] = nodes[:, 2].min() + nodes[:, 2].max() - nodes[:, 2]
    # a plane (membrane) mode of a plate is symmetric about its mid-plane (u_x, u_y even in z); out-of-plane
    # bending and torsion are not. The share of the squared motion in the symmetric in-plane part, with the
    # motion at the mirror point taken at the nearest node (one element size away at most: a small error next to
    # the 0-or-1 contrast between the two kinds of mode)
    _, partner = cKDTree(nodes).query(mirrored)
    planar = 0.5 * (shapes[:, :2] + shapes[partner, :2])
    share = np.sum(planar**2, axis=(0, 1)) / np.sum(shapes**2, axis=(0, 1))
    out_of_plane = share < 0.5
    keep = np.flatnonzero(~out_of_plane)[:count]
    reduced = _select_modes(result, keep)
    details = {**reduced.details, "out_of_plane_frequencies": [float(f) for f in
                                                               np.asarray(result.frequencies)[out_of_plane]]}
    notes = (*reduced.assumptions, "3D: out-of-plane modes set aside for the comparison with planar models "
             "(see out_of_plane_frequencies)")
    return ModalResult(reduced.frequencies, reduced.damping_ratios, reduced.shapes, reduced.port_shapes,
                       reduced.effective_mass, reduced.model, notes, details)


def _select_modes(result: ModalResult, index) -> ModalResult:
    index = np.asarray(index, dtype=int)
    return ModalResult(np.asarray(result.frequencies)[index], np.asarray(result.damping_ratios)[index],
                       None if result.shapes is None else np.asarray(result.shapes)[:, index],
                       {k: np.asarray(v)[index] for k, v in result.port_shapes.items()},
                       {k: np.asarray(v)[index] for k, v in result.effective_mass.items()},
                       result.model, result.assumptions, result.details)


#: A mode "moves" a port when its mass-normalised port motion is above this fraction of the largest among the
#: modes (an effective mass at most 10^6 times the smallest). In a symmetric FE mechanism a mode that should not
#: move the output still does so by mesh asymmetry, about 1e-5 of the others (the bridge amplifier's first mode);
#: the 1e-6 used before picked that mode for the FE free decay, a different mode from the PRB's.
MOVING_MODE_FRACTION = 1e-3


def _first_moving_mode(port_shape: np.ndarray, fraction: float = MOVING_MODE_FRACTION) -> int:
    """Index of the lowest mode that moves the port (more than ``fraction`` of the largest port motion)."""
    magnitude = np.abs(port_shape)
    if magnitude.size == 0 or not magnitude.max() > 0:
        raise InputError("no mode moves the output port: choose another --output")
    return int(np.flatnonzero(magnitude > fraction * magnitude.max())[0])


def _first_modes(result: ModalResult, count: int) -> ModalResult:
    return _select_modes(result, np.arange(count))


def _reuse_mesh(fmesh, mechanism):
    """The mesh of the same drawing for ``mechanism``, whose sensors sit at ports (nodes the mesh has)."""
    import dataclasses

    points = dict(fmesh.points)
    for sensor in mechanism.sensors:
        if sensor.name not in points:
            if sensor.port not in points:
                raise InputError(f"sensor '{sensor.name}': its port '{sensor.port}' is not a node of the mesh")
            points[sensor.name] = points[sensor.port]
    return dataclasses.replace(fmesh, points=points, mechanism=mechanism)


def _run_fem(mechanism, fem_3d, options, modes, models, modal, skipped, say, fem_mesh=None, only=None) -> None:
    names = {"fem": "plane-stress", "fem_plane_strain": "plane-strain"}
    if fem_3d:
        names["fem_3d"] = "3d"
    if only is not None:
        names = {k: v for k, v in names.items() if k in only}
    if mechanism.lumped is not None or not all(b.outline is not None for b in mechanism.bodies):
        for name in names:
            skipped[name] = "no drawing (lumped description): the FE model needs every body's outline"
        return
    try:
        from ..fem.assembly import build
        from ..fem.mesh import mesh
        from ..fem.modal import modal as fem_modal
    except ImportError as error:  # pragma: no cover - the FE module is part of the package
        for name in names:
            skipped[name] = f"FE module not available ({error})"
        return
    if fem_mesh is not None:
        fmesh = _reuse_mesh(fem_mesh, mechanism)
    else:
        say("FE mesh")
        try:
            fmesh = mesh(mechanism, **options)
        except InputError as error:
            for name in names:
                skipped[name] = f"FE mesh failed: {error}"
            return
    models["fem_mesh"] = fmesh
    for name, idealization in names.items():
        say(f"FE {idealization}")
        try:
            models[name] = build(mechanism, fmesh, idealization=idealization)
            # a 3D solid also has out-of-plane modes, which no planar model has: compute more, keep in-plane
            result = fem_modal(models[name], n=modes if idealization != "3d" else 3 * modes)
        except (InputError, ImportError) as error:
            skipped[name] = f"FE {idealization} failed: {error}"
            continue
        if idealization == "3d":
            result = in_plane_modes(models[name], result, modes)
        modal[name] = result
