"""Everything ``flexdyn compare`` computes for one mechanism: every model, measurement, and the free decays.

:func:`compare_mechanism` runs the PRB model with both hinge models, the FE model in plane stress and plane
strain (and 3D on request), identifies the measured records, lines the modes up (:func:`compare_modes`) and, at
each damping ratio, compares the velocity peaks of a free decay from the closed form, a numerical integration
of the PRB model and the FE transient (:func:`compare_free_decay`). A method that cannot run on this mechanism
(no drawing for FE, a hinge without profile for the compliance model) is listed in ``skipped`` with the reason,
never silently left out.

The free decay: the PRB mode that dominates the output (the smallest effective mass there; ``mode`` chooses
another), released from rest with the output displaced by ``-amplitude`` (so the first velocity peak is
positive, as in the paper's tables); the FE transient is the same experiment on the FE mode paired with it by
shape (modal superposition, exact in time). Modal damping: every mode gets the damping ratio of the decay, the
measured one only from a measured mode matched to the released mode.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from ..errors import InputError
from ..identify import stabilisation
from ..results import ModalResult
from .dynamic import DEFAULT_PERIODS, DynamicComparison, compare_free_decay, modal_damping_matrix
from .energy import ENERGY_THRESHOLDS, energy_study, with_energy
from .hinges import hinge_stiffness_table
from .modes import MATCH_RATIO, ModeComparison, combine_measured, compare_modes
from .responses import Integrator, modal_superposition
from .statics import output_frf, statics_study

__all__ = ["PRB_SOURCES", "MechanismComparison", "compare_mechanism", "free_decay_duration", "measured_modal_result",
           "output_channel", "prb_label"]

#: The PRB models in the order they may carry the study (output channel, released mode, free decays, statics):
#: the pin model when it builds, else the compliance model, else the first PRB model with FE hinges.
PRB_SOURCES = ("prb", "prb_compliance", "prb_fe_plane_stress", "prb_fe_plane_strain", "prb_fe_3d")


def prb_label(source: str) -> str:
    """The short name of a PRB source in sentences: "PRB" (pin hinges), "PRB compliance", "PRB fe-plane-stress".

    Parameters
    ----------
    source : str
        A key of :attr:`MechanismComparison.models` naming a PRB model ("prb", "prb_compliance", "prb_fe_3d", ...).

    Returns
    -------
    str
        The name used in the notes ("free decay of PRB compliance mode 1 ...").

    Examples
    --------
    >>> prb_label("prb"), prb_label("prb_compliance"), prb_label("prb_fe_plane_stress")
    ('PRB', 'PRB compliance', 'PRB fe-plane-stress')
    """
    if source == "prb":
        return "PRB"
    rest = source.removeprefix("prb_")
    return "PRB " + (rest if rest == "compliance" else rest.replace("_", "-"))


@dataclass(frozen=True, eq=False)
class MechanismComparison:
    """The comparison of methods on one mechanism.

    Attributes
    ----------
    mechanism : Mechanism
        The description compared.
    modes : ModeComparison
        Every source's modes lined up by shape (:func:`~flexdyn.compare.modes.compare_modes`).
    dynamics : tuple of DynamicComparison
        One per damping ratio and integrator: the free decay's velocity peaks by the closed form, the
        integration and the FE transient.
    models : dict
        The PRB ``LinearModel`` of each hinge model, the ``FEModel`` of each idealisation (``fem_mesh``: the
        mesh they share).
    modal : dict of str to ModalResult
        The modes of every source ("prb", "prb_compliance", "fem", "fem_plane_strain", "fem_3d", "measured").
    identification : list
        The identification result of each measured file.
    skipped : dict of str to str
        Methods that did not run, and why.
    output : str
        The port (or coordinate) the free decays are read at.
    assumptions : tuple of str
        Every model's and the study's assumptions.
    details : dict
        Further results: ``energy`` (per-mode shares), ``statics``, ``integrators``.
    prb_reference : str
        The PRB model the output channel, the released mode, the free decays, the statics' load case and the
        hinge table's "used by the PRB" column are taken from: "prb" (pin hinges) when it builds, else the
        first of :data:`PRB_SOURCES` that does (a mechanism whose joints lock as pins: the pin model is listed
        in ``skipped``).
    energy_thresholds : dict
        Class attribute: the shares above which the energy study warns (``body``, ``hinge``, ``bending``).
    """

    energy_thresholds = ENERGY_THRESHOLDS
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
    prb_reference: str = "prb"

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
            "modes": with_energy(self.modes.rows(), self.details.get("energy")),
            "unmatched": self.modes.unmatched,
            **self.modes.to_dict(),
            "output": self.output,
            "periods": periods,
            "dynamics": [d.to_dict() for d in self.dynamics],
            "identification": [r.to_dict() if hasattr(r, "to_dict") else r for r in self.identification],
            "skipped": dict(self.skipped),
            "statics": self.details.get("statics", {}),
            "assumptions": list(self.assumptions),
        }

    @property
    def reference_label(self) -> str:
        """The name of :attr:`prb_reference` in sentences ("PRB", "PRB compliance"; :func:`prb_label`)."""
        return prb_label(self.prb_reference)

    def hinge_stiffness(self) -> tuple[dict[str, dict[str, float]], list[str]]:
        """Every hinge by every stiffness model, beside the PRB's (:func:`.hinges.hinge_stiffness_table`).

        Returns
        -------
        table : dict
            ``{hinge: {model: K}}``, N m/rad.
        notes : list of str
            Models that do not apply, and why.
        """
        return hinge_stiffness_table(self.mechanism, self.models.get(self.prb_reference))

    def energy_rows(self) -> list[dict]:
        """The rows of :attr:`modes`, each with the energy shares of its FE mode and PRB mode (when computed).

        Returns
        -------
        list of dict
            As ``modes.rows()``, with an ``energy`` entry (:func:`~flexdyn.compare.energy.with_energy`).
        """
        return with_energy(self.modes.rows(), self.details.get("energy"))

    def output_frf(self) -> dict:
        """The receptance from the input port to :attr:`output` of every model (:func:`.statics.output_frf`).

        Returns
        -------
        dict
            ``input``, ``output``, ``f`` (Hz) and ``responses`` (name -> FrequencyResponse, m/N); empty when
            there is no port pair.
        """
        return output_frf(self.models, self.modal, self.output, reference=self.prb_reference)

    def stabilisation(self, index: int):
        """The stabilisation diagram of the ``index``-th measured record, in its identification band.

        Parameters
        ----------
        index : int
            Position in :attr:`identification`.

        Returns
        -------
        StabilisationDiagram
        """
        result = self.identification[index]
        return stabilisation(result.record, band=getattr(result, "band", None))


def output_channel(mechanism, model, output: str | None = None) -> str:
    """The port the free decay is read at: ``output`` if given, else a sensor's port, "output", the last port.

    Parameters
    ----------
    mechanism : Mechanism
        The description (its sensors).
    model : LinearModel
        The PRB model, whose ports (or lumped coordinate) can be read.
    output : str, optional
        The port asked for; checked against the model's ports.

    Returns
    -------
    str
        The port's name.

    Raises
    ------
    InputError
        When ``output`` is not a port (the message lists them), or the model has no port at all.

    Examples
    --------
    >>> import flexdyn as fd
    >>> mech = fd.load_example("lever-1-3")
    >>> output_channel(mech, fd.prb.build(mech))
    'output'
    """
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

    The envelope of a free decay at damping ratio zeta falls as exp(-2 pi f zeta t), so it reaches
    ``decay_to`` after ln(1 / decay_to) / (2 pi f zeta). With ``shortest_period`` (the model's fastest mode,
    which an integrator must resolve whether excited or not) the duration is also kept within
    ``fastest_periods`` of it, but never below ``minimum_periods``: a stiff model otherwise costs minutes of
    integration (a 6.7 kHz mode under an 11.6 Hz one: 1.7e5 steps).

    Parameters
    ----------
    frequency : float
        Natural frequency of the decaying mode, Hz.
    zeta : float
        Its damping ratio (1); 0 means no decay (the maximum duration).
    minimum_periods, maximum_periods : int
        Bounds of the duration, in periods of the decaying mode.
    decay_to : float
        Envelope at the end, relative to its start (1).
    shortest_period : float, optional
        The model's shortest period, s.
    fastest_periods : int
        Most periods of the shortest one the duration may span (still at least ``minimum_periods``).

    Returns
    -------
    float
        The duration, s.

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

    The frequencies are the undamped natural frequencies f_d / sqrt(1 - zeta^2) (viscous model), comparable
    with the models'.

    Parameters
    ----------
    result : IdentificationResult or ModalResult
        An object with ``modes`` (each with ``natural_frequency`` or ``frequency``, ``damping_ratio``,
        ``frequency_std``, ``damping_ratio_std``) and ``method``; a ModalResult is returned as is.

    Returns
    -------
    ModalResult
        Frequencies (Hz) and damping ratios of the modes; ``details`` hold ``frequency_std`` (Hz),
        ``damping_ratio_std``, ``source`` (the record's name) and ``damped_frequency`` (Hz).

    Examples
    --------
    >>> from flexdyn.identify import identify, synthetic
    >>> found = measured_modal_result(identify(synthetic.free_decay(82.1, 0.0088, noise=0.01, seed=0)))
    >>> found.model, round(float(found.frequencies[0]), 1), round(float(found.damping_ratios[0]), 4)
    ('measured', 82.1, 0.0088)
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


@dataclass(frozen=True, eq=False)
class _Release:
    """The free-decay experiment: the output read, the PRB mode released and how far, the FE mode paired.

    Attributes
    ----------
    source : str
        The PRB model released ("prb", or the compliance model when the pin model does not run).
    channel, unit : str
        The output port and its unit ("m" or "rad").
    amplitude : float
        The output's initial displacement is ``-amplitude`` (m or rad).
    row : ndarray
        The output port's row (reads the output from the PRB coordinates).
    x0 : ndarray
        The PRB initial displacement: the released mode scaled to ``-amplitude`` at the output.
    mode : int
        The released mode of ``source``, 0-based; ``reason`` says why.
    fem_mode : int or None
        The released FE mode, 0-based (None: no FE transient); ``fem_reason`` says why.
    shortest_period : float or None
        The PRB model's fastest period, s (bounds the default duration).
    """

    source: str
    channel: str
    unit: str
    amplitude: float
    row: np.ndarray
    x0: np.ndarray
    mode: int
    reason: str
    fem_mode: int | None
    fem_reason: str
    shortest_period: float | None


def compare_mechanism(mechanism, measured=(), *, fem: bool = True, fem_3d: bool = False,
                      fem_options: dict | None = None, zetas=None, output: str | None = None,
                      integrators=None, duration: float | None = None, amplitude: float | None = None,
                      periods=DEFAULT_PERIODS, modes: int = 4, fem_mesh=None, fem_idealizations=None,
                      progress=None, mode: int | None = None, hinge_model: str | None = None) -> MechanismComparison:
    """Compare every method on ``mechanism``.

    Parameters
    ----------
    mechanism : Mechanism
        The description (:func:`flexdyn.load`); FE needs every body's outline.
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
    periods : sequence
        The periods the dynamic comparisons report (1-based peak numbers and "last").
    mode : int, optional
        The PRB mode (1-based, among the ``modes`` compared) the free decay releases; default the mode that
        dominates the output port (smallest effective mass there). The FE transient releases the FE mode paired
        with it by shape.
    hinge_model : {"fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Also the PRB model with FE hinges (:func:`flexdyn.compare.with_fe_hinges`), as the source
        ``prb_fe_3d`` (``prb_fe_plane_stress``, ...); default the description's ``hinge_model`` when it is one
        of them. "prb" and "compliance" add nothing: both PRB models are always compared.

    Returns
    -------
    MechanismComparison
        Every model, its modes, the mode table, the free decays, the identification, the energy shares and
        statics (``details``), what did not run (``skipped``) and every assumption.
    """
    say = progress or (lambda message: None)
    say("PRB model")
    models, modal, skipped = _prb_models(mechanism, hinge_model, say)
    source = next(name for name in PRB_SOURCES if name in models)  # "prb" whenever the pin model builds
    model = models[source]
    channel = output_channel(mechanism, model, output)
    excited, reason = _decayed_mode(_first_modes(modal[source], modes), channel, model.port_units.get(channel, "m"),
                                    mode)  # a bad --mode fails here, before the FE
    if not any(name.startswith("prb_fe_") for name in [*models, *skipped]):
        _prb_fe_hinges(mechanism, hinge_model, models, modal, skipped, say)
    if not fem:
        skipped["fem"] = "FE not requested (--no-fem)"
    else:
        _run_fem(mechanism, fem_3d, fem_options or {}, modes, models, modal, skipped, say, fem_mesh,
                 fem_idealizations)
    identification = _identify_measured(measured, modal, say)
    modal = _trimmed(modal, modes)
    table = compare_modes(modal)

    say("free decays")
    notes = [*_reference_notes(source), f"free decay of {prb_label(source)} mode {excited + 1}: {reason}"]
    if zetas is None:
        zetas = _decay_zetas(table, modal, source, excited, model.damping, notes)
    release = _release(model, modal, table, source, channel, excited, reason, amplitude, notes)
    dynamics = _free_decays(model, modal, release, zetas, integrators or (Integrator(),), duration, periods)
    assumptions = _assumptions(notes, table, modal)
    say("energy shares and statics")
    extras = {"energy": energy_study(models, modal), "statics": statics_study(models, reference=source)}
    return MechanismComparison(mechanism, table, dynamics, models, modal, identification, skipped, channel,
                               assumptions, {"amplitude": release.amplitude, "zetas": list(zetas),
                                             "mode": excited + 1, "mode_reason": reason, **extras}, source)


def _prb_models(mechanism, hinge_model: str | None, say) -> tuple[dict, dict, dict]:
    """The PRB models with pin and compliance hinges and their modes: ``(models, modal, skipped)``.

    When the joints lock as pins (a rotor on three radial leaves, a leaf XY stage: the pin model has no motion),
    the pin model is skipped and the compliance model carries the study; without it, the PRB model with FE hinges
    (when asked for); with neither, the pin model's error is raised with the others' reasons. Any other error of
    the pin model is raised as it is."""
    from .. import prb

    models, modal, skipped = {}, {}, {}
    try:
        models["prb"] = prb.build(mechanism, hinge_model="prb")
    except prb.LockedJoints as error:
        pin_error = error
    else:
        modal["prb"], pin_error = prb.modal(models["prb"]), None
    _prb_compliance(mechanism, models, modal, skipped)
    if pin_error is None:
        return models, modal, skipped
    if not models:
        _prb_fe_hinges(mechanism, hinge_model, models, modal, skipped, say)
    if not models:
        others = "; ".join(f"{prb_label(name)}: {reason}" for name, reason in skipped.items())
        raise InputError(f"{pin_error}" + (f" (and no other PRB model builds: {others})" if others else ""),
                         parameter=pin_error.parameter)
    carrier = prb_label(next(iter(models)))
    reason = f"the joints lock as pins: a pin model has no motion; the {carrier} model carries it"
    return models, modal, {"prb": reason, **skipped}


def _reference_notes(source: str) -> list[str]:
    """The study's first note when the pin model did not run: which PRB model is the reference, and for what."""
    if source == "prb":
        return []
    return [f"reference PRB model: {prb_label(source)}, for the output channel, the released mode, the free decays, "
            "the energy shares and the statics (the pin model did not run)"]


def _prb_compliance(mechanism, models: dict, modal: dict, skipped: dict) -> None:
    """The PRB model with compliance-matrix hinges, or why it cannot run (lumped, a hinge without profile)."""
    from .. import prb

    if mechanism.lumped is not None:
        skipped["prb_compliance"] = "lumped description: one coordinate, no hinge compliance matrices"
        return
    try:
        models["prb_compliance"] = prb.build(mechanism, hinge_model="compliance")
        modal["prb_compliance"] = prb.modal(models["prb_compliance"])
    except InputError as error:
        skipped["prb_compliance"] = str(error)


def _prb_fe_hinges(mechanism, hinge_model: str | None, models: dict, modal: dict, skipped: dict, say) -> None:
    """The PRB model with FE hinges when an FE hinge model is asked for (or is the description's), as the source
    ``prb_`` + the model's name with underscores; or why it cannot run (lumped)."""
    from .. import prb
    from .fe_hinges import FE_HINGE_MODELS, with_fe_hinges

    chosen = hinge_model if hinge_model is not None else mechanism.hinge_model
    if chosen in ("prb", "compliance") or (hinge_model is None and chosen not in FE_HINGE_MODELS):
        return
    name = "prb_" + chosen.replace("-", "_")  # a bad name is refused below, before any key is made of it
    if mechanism.lumped is not None:
        with_fe_hinges(mechanism, chosen)  # checks the name
        skipped[name] = "lumped description: one coordinate, no hinge compliance matrices"
        return
    say(f"PRB with {chosen} hinges")
    models[name] = prb.build(with_fe_hinges(mechanism, chosen), hinge_model=chosen)
    modal[name] = prb.modal(models[name])


def _identify_measured(measured, modal: dict, say) -> list:
    """Identify each measured record (paths are identified, results taken as they are); their modes combined
    go to ``modal["measured"]``. Returns the identification results."""
    identification = []
    if not measured:
        return identification
    say("identification")
    results = []
    for item in measured:
        found = _identify_file(item) if isinstance(item, str | bytes) or hasattr(item, "__fspath__") else item
        identification.append(found)
        results.append(measured_modal_result(found))
    modal["measured"] = combine_measured(results)
    return identification


def _trimmed(modal: dict, modes: int) -> dict:
    """Every model's first ``modes`` modes (the measured ones all), in the same order."""
    return {name: result if name == "measured" or len(result.frequencies) <= modes else _first_modes(result, modes)
            for name, result in modal.items()}


def _assumptions(notes: list, table, modal: dict) -> tuple[str, ...]:
    """The comparison's notes, the mode table's, then each model's own assumptions, each once."""
    return tuple(dict.fromkeys(
        [*notes, *table.notes, *(f"{name}: {a}" for name, result in modal.items() for a in result.assumptions)]))


def _release(model, modal: dict, table, source: str, channel: str, excited: int, reason: str,
             amplitude: float | None, notes: list) -> _Release:
    """The free-decay experiment on mode ``excited`` of the PRB model ``source`` read at ``channel``; the FE choice
    is added to ``notes``."""
    unit = model.port_units.get(channel, "m")
    amplitude = amplitude if amplitude is not None else (1e-3 if unit == "rad" else 1e-4)
    row = np.asarray(model.ports[channel], dtype=float)
    shape = np.asarray(modal[source].shapes)[:, excited]
    x0 = -amplitude / float(row @ shape) * shape
    fem_index, fem_reason = _fem_partner(table, source, excited, modal.get("fem"), channel)
    if fem_reason:
        notes.append(f"FE transient: {fem_reason}")
    omega_max = float(np.sqrt(np.abs(scipy.linalg.eigvals(model.K, model.M)).max()))
    shortest = 2 * np.pi / omega_max if omega_max > 0 and np.isfinite(omega_max) else None
    return _Release(source, channel, unit, amplitude, row, x0, excited, reason, fem_index, fem_reason, shortest)


def _free_decays(model, modal: dict, release: _Release, zetas, integrators, duration: float | None,
                 periods) -> tuple[DynamicComparison, ...]:
    """One dynamic comparison per damping ratio and integrator: closed form, integration, FE transient."""
    r = release
    dynamics = []
    for zeta in zetas:
        f1 = float(modal[r.source].frequencies[r.mode])
        t_end = duration or free_decay_duration(f1, zeta, shortest_period=r.shortest_period)
        C = modal_damping_matrix(model.M, model.K, zeta)
        fem_response = None if r.fem_mode is None else _fem_transient(modal["fem"], r, zeta)
        for integrator in integrators:
            dynamics.append(compare_free_decay(
                model.M, C, model.K, r.x0, np.zeros_like(r.x0), r.row, t_end, integrator, fem_response, periods,
                f"{r.unit}/s",
                (f"free decay of {prb_label(r.source)} mode {r.mode + 1} released from rest, output {r.channel} at "
                 f"{-r.amplitude:g} {r.unit}",
                 f"modal damping zeta = {zeta:.6g} on every mode", f"duration {t_end:.4g} s"),
                mode=r.mode + 1, mode_reason=r.reason,
                fem_mode=None if r.fem_mode is None else r.fem_mode + 1, fem_mode_reason=r.fem_reason))
    return tuple(dynamics)


def _fem_transient(fem_result: ModalResult, release: _Release, zeta: float):
    """The FE free decay: the paired FE mode released to the same output displacement, exact in time."""
    index = release.fem_mode
    phi = float(fem_result.port_shapes[release.channel][index])
    f_fem = float(fem_result.frequencies[index])
    return modal_superposition([f_fem], [zeta], [phi], [-release.amplitude / phi],
                               method=f"modal superposition of FE mode {index + 1} ({f_fem:.5g} Hz), exact in time")


def _mass_text(value: float, unit: str) -> str:
    """An effective mass (port in m) or inertia (port in rad) with its unit, in a readable scale."""
    if not np.isfinite(value):
        return "infinite (the mode does not move it)"
    if unit == "rad":
        return f"{value:.4g} kg m^2"
    return f"{value * 1e3:.4g} g" if value < 1.0 else f"{value:.4g} kg"


def _decayed_mode(result: ModalResult, channel: str, unit: str, mode: int | None = None) -> tuple[int, str]:
    """The PRB mode the free decay releases (0-based) and why: ``mode`` (1-based) if given, else the mode that
    dominates the output, the smallest effective mass there."""
    mass = np.asarray(result.effective_mass[channel], dtype=float)
    count = mass.size
    if mode is not None:
        if not 1 <= mode <= count:
            raise InputError(f"mode {mode} (--mode): the free decay releases a PRB mode, numbered 1 to {count} "
                             f"here (the modes compared, see --modes)")
        if not np.isfinite(mass[mode - 1]):
            moving = [str(k + 1) for k in range(count) if np.isfinite(mass[k])]
            raise InputError(f"mode {mode} (--mode): PRB mode {mode} does not move the output {channel}; the "
                             f"modes that do: {', '.join(moving) or 'none'}")
        return mode - 1, (f"chosen with --mode {mode} (effective mass at {channel} "
                          f"{_mass_text(mass[mode - 1], unit)})")
    if not np.isfinite(mass).any():
        raise InputError(f"no PRB mode moves the output port {channel}: choose another --output")
    index = int(np.argmin(np.where(np.isfinite(mass), mass, np.inf)))
    others = [f"mode {k + 1} {_mass_text(mass[k], unit)}" for k in range(count) if k != index]
    reason = (f"it dominates the port {channel}, the smallest effective mass there "
              f"({_mass_text(mass[index], unit)}")
    return index, reason + (f"; {', '.join(others)})" if others else ")")


def _fem_partner(table, source: str, excited: int, fem_result: ModalResult | None,
                 channel: str) -> tuple[int | None, str]:
    """The FE mode the FE transient releases: the one paired by shape with the decayed mode of the PRB model
    ``source``, else (no pair) the FE mode dominating the output; None when there is no FE or it has no such
    port."""
    if fem_result is None or channel not in fem_result.port_shapes:
        return None, ""
    mass = np.asarray(fem_result.effective_mass.get(channel, []), dtype=float)
    label = prb_label(source)
    row = table.row_of(source, excited)
    index = int(table.matches["fem"][row]) if row is not None and "fem" in table.matches else -1
    if index >= 0 and np.isfinite(mass[index]) and abs(float(fem_result.port_shapes[channel][index])) > 0:
        mac = table.macs["fem"][row]
        how = f"MAC {mac:.2f}" if np.isfinite(mac) else "matched by order"
        return index, f"FE mode {index + 1}, the partner of {label} mode {excited + 1} ({how})"
    finite = np.isfinite(mass) & (np.abs(np.asarray(fem_result.port_shapes[channel], dtype=float)) > 0)
    if not finite.any():
        return None, f"no FE mode moves the output {channel}: no FE transient"
    index = int(np.argmin(np.where(finite, mass, np.inf)))
    return index, (f"{label} mode {excited + 1} has no FE partner (MAC below the threshold): FE mode {index + 1}, "
                   f"the smallest FE effective mass at {channel}")


def _decay_zetas(table, modal, source: str, excited: int, damping: str, notes: list) -> list[float]:
    """The damping ratio of the free decay: the measured mode on the row of the decayed mode (of the PRB model
    ``source``), else that model's ratio of the mode, else 0.01; the choice is added to ``notes``."""
    measured = modal.get("measured")
    label = prb_label(source)
    row = table.row_of(source, excited)
    if measured is not None:
        index = int(table.matches["measured"][row]) if row is not None else -1
        zeta = float(measured.damping_ratios[index]) if index >= 0 else float("nan")
        if np.isfinite(zeta):
            notes.append(f"free decay at the measured damping ratio of the measured mode at "
                         f"{float(measured.frequencies[index]):.5g} Hz, matched to {label} mode {excited + 1}")
            return [zeta]
        notes.append(f"no measured mode matches {label} mode {excited + 1} (within a factor of "
                     f"{MATCH_RATIO:g} in frequency): the measured damping is not used for the free decay")
    prb_zeta = float(modal[source].damping_ratios[excited])
    if prb_zeta > 0:
        notes.append(f"free decay at the {label} model's damping ratio of that mode ({damping})")
        return [prb_zeta]
    notes.append("no damping given: the free decay assumes zeta = 0.01")
    return [0.01]


def in_plane_modes(model, result: ModalResult, count: int) -> ModalResult:
    """The first ``count`` modes of a 3D FE result that move in the plane, comparable with the planar models.

    A mode is in-plane when most of its squared nodal motion is the mid-plane-symmetric in-plane part; the others
    (out-of-plane bending, torsion) are listed in ``details["out_of_plane_frequencies"]``.
    """
    import dataclasses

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
    return dataclasses.replace(reduced, assumptions=notes, details=details)


def _select_modes(result: ModalResult, index) -> ModalResult:
    """The modes ``index`` of ``result``, keeping the model it came from (for shapes by body) and the kinds."""
    import dataclasses

    index = np.asarray(index, dtype=int)
    kinds = tuple(result.kinds[i] for i in index if i < len(result.kinds)) if result.kinds else ()
    return dataclasses.replace(
        result, frequencies=np.asarray(result.frequencies)[index],
        damping_ratios=np.asarray(result.damping_ratios)[index],
        shapes=None if result.shapes is None else np.asarray(result.shapes)[:, index],
        port_shapes={k: np.asarray(v)[index] for k, v in result.port_shapes.items()},
        effective_mass={k: np.asarray(v)[index] for k, v in result.effective_mass.items()}, kinds=kinds)


def _first_modes(result: ModalResult, count: int) -> ModalResult:
    return _select_modes(result, np.arange(min(count, len(result.frequencies))))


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
            result = fem_modal(models[name], n_modes=modes if idealization != "3d" else 3 * modes)
        except (InputError, ImportError) as error:
            skipped[name] = f"FE {idealization} failed: {error}"
            continue
        if idealization == "3d":
            result = in_plane_modes(models[name], result, modes)
        modal[name] = result
