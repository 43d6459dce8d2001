"""The time response at the ports of a PRB model under given excitations, with its summary: what
``flexdyn simulate`` computes, callable from Python.

:func:`simulate_ports` picks the duration (default :func:`default_duration`, 20 periods of the first mode),
checks that every force starts within it, runs the exact linear response (and, on request, the large-rotation
simulation), and returns a :class:`PortSimulation` whose ``to_dict()`` is the JSON of ``flexdyn simulate --json``;
the large-rotation response's difference from the linear one is :meth:`flexdyn.results.TimeResponse.difference`.

Messages name the Python parameters (``duration``, ``samples``, ``excitations[0]``) and carry them as
``InputError.parameter``; a front end passes its own names in ``names`` (the command line passes
``--duration``, ``--samples``, ``--excite '...'``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..materials import check_safety_factor

__all__ = ["MAX_SAMPLES", "PortSimulation", "check_samples", "default_duration", "peak_hinge_stresses",
           "simulate_ports"]

#: Most output times one run takes: the exact response keeps a few complex arrays of (state modes x samples).
MAX_SAMPLES = 10_000_000

_PYTHON_NAMES = {"duration": "duration", "samples": "samples", "hinge_model": "hinge_model"}


@dataclass(frozen=True, eq=False, repr=False)
class PortSimulation:
    """The responses of one model at its ports, and what they may miss.

    Attributes
    ----------
    model : LinearModel
        The model simulated (from :func:`flexdyn.prb.build`).
    excitations : tuple of Excitation
        The forces, initial displacements and velocities at the ports.
    duration : float
        Simulated time, s.
    samples : int
        Number of output times, uniform from 0.
    results : dict of str to TimeResponse
        ``"linear"`` (exact), and ``"nonlinear"`` (large rotations) when requested.
    warnings : tuple of str
        Output times too sparse for the first mode or a harmonic force; a hinge model that does not apply; a
        hinge stress above the allowable or the yield strength; redundant joints in the large-rotation model.
    hinge_stresses : dict of str to dict of str to float
        By response (``"linear"``, ``"nonlinear"``), the peak stress of each hinge over it, Pa
        (:func:`peak_hinge_stresses`; the large-rotation one from each hinge's peak rotation times its static
        stress per unit rotation); empty for a model without hinge profiles or a yield strength.
    stress_limits : dict of str to float
        ``yield`` strength and ``allowable`` stress (yield / ``safety_factor``), Pa, and ``safety_factor``;
        empty without a yield strength.
    """

    model: Any
    excitations: tuple
    duration: float
    samples: int
    results: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    hinge_stresses: dict[str, dict[str, float]] = field(default_factory=dict)
    stress_limits: dict[str, float] = field(default_factory=dict)

    def summary(self) -> list[dict]:
        """One row per model and channel: the peaks of |x|, |v|, |a| and x at the end.

        Returns
        -------
        list of dict
            ``model``, ``channel``, ``unit`` (of x: "m" or "rad"), ``max_abs_displacement``,
            ``max_abs_velocity``, ``max_abs_acceleration``, ``final_displacement`` (SI, in the channel's unit).
        """
        rows = []
        for label, r in self.results.items():
            for c in r.displacement:
                rows.append({"model": label, "channel": c, "unit": r.units.get(c, "m"),
                             "max_abs_displacement": float(np.abs(r.displacement[c]).max()),
                             "max_abs_velocity": float(np.abs(r.velocity[c]).max()),
                             "max_abs_acceleration": float(np.abs(r.acceleration[c]).max()),
                             "final_displacement": float(r.displacement[c][-1])})
        return rows

    @property
    def hinge_model(self) -> str:
        """The hinge model: "prb", "compliance", "lumped", or the FE hinge model ("fe-3d", ...)."""
        return self.model.fe_hinges or self.model.hinge_model

    def nonlinear_vs_linear(self) -> dict[str, float]:
        """Per channel, max |x_nonlinear - x_linear| over the linear peak (:meth:`TimeResponse.difference`).

        Returns
        -------
        dict of str to float
            Relative differences by channel; empty without a nonlinear run.
        """
        if "nonlinear" not in self.results:
            return {}
        return self.results["nonlinear"].difference(self.results["linear"])

    def to_dict(self) -> dict:
        """The documented JSON of ``flexdyn simulate --json`` (without ``files``, which the command adds).

        Returns
        -------
        dict
            ``mechanism``, ``hinge_model``, ``duration`` (s), ``samples``, ``excitations`` (descriptions with
            units), ``methods`` (model -> how it was computed), ``channels`` (:meth:`summary`), ``warnings``,
            ``hinge_stresses`` (per response, the peak per hinge, Pa), ``stress_limits`` (``yield``,
            ``allowable`` Pa, ``safety_factor``), and ``nonlinear_vs_linear`` after a nonlinear run.
        """
        model = self.model
        data = {"mechanism": model.mechanism.name, "hinge_model": self.hinge_model, "duration": self.duration,
                "samples": self.samples,
                "excitations": [e.describe(model.port_units[e.port]) for e in self.excitations],
                "methods": {k: r.method for k, r in self.results.items()}, "channels": self.summary(),
                "warnings": list(self.warnings), "hinge_stresses": {k: dict(v) for k, v in self.hinge_stresses.items()},
                "stress_limits": dict(self.stress_limits)}
        if "nonlinear" in self.results:
            data["nonlinear_vs_linear"] = self.nonlinear_vs_linear()
        return data

    def __repr__(self) -> str:
        head = (f"PortSimulation of '{self.model.mechanism.name}' ({self.hinge_model}): "
                f"{len(self.excitations)} excitation{'s' if len(self.excitations) != 1 else ''}, "
                f"{self.duration:.4g} s, {self.samples} samples, {' and '.join(self.results) or 'no'} response")
        lines = [head]
        for row in self.summary()[:5]:
            lines.append(f"  {row['model']} {row['channel']}: max |x| {row['max_abs_displacement']:.4g} "
                         f"{row['unit']}, x(end) {row['final_displacement']:.4g} {row['unit']}")
        for channel, value in self.nonlinear_vs_linear().items():
            lines.append(f"  nonlinear vs linear at {channel}: {100 * value:.3g} % of the linear peak")
        if self.warnings:
            lines.append(f"  warnings ({len(self.warnings)}): {self.warnings[0][:100]}")
        return "\n".join(lines)


def _named(label: str, value) -> str:
    """``--flag value`` for a command-line flag, ``name=value`` for a Python parameter."""
    return f"{label} {value}" if label.startswith("-") else f"{label}={value!r}"


def default_duration(model, name: str = "duration") -> float:
    """The default simulated time: 20 periods of the first mode.

    Parameters
    ----------
    model : LinearModel
        From :func:`flexdyn.prb.build`.
    name : str
        How the caller calls the duration, for the message.

    Returns
    -------
    float
        20 / f_1, s.

    Raises
    ------
    InputError
        When the first mode has zero frequency (a mechanism free to move): the duration must then be given.

    Examples
    --------
    >>> import flexdyn as fd
    >>> from flexdyn import prb
    >>> round(default_duration(prb.build(fd.load_example("single-hinge-lever"))), 4)   # s, f_1 = 82.11 Hz
    0.2436
    """
    from .modal import modal

    f1 = float(modal(model, n_modes=1).frequencies[0])
    if not f1 > 0:
        raise InputError(f"{name} is needed: the first mode has zero frequency", parameter="duration")
    return 20.0 / f1


def check_samples(samples: int, names: dict[str, str] | None = None) -> int:
    """``samples`` once it is a number of output times one run takes: 2 to :data:`MAX_SAMPLES`.

    Parameters
    ----------
    samples : int
        Number of output times.
    names : dict of str to str, optional
        How the caller calls ``samples`` and ``duration`` in messages (default: those names).

    Returns
    -------
    int
        ``samples``.

    Raises
    ------
    InputError
        Fewer than 2, or more than :data:`MAX_SAMPLES` (memory).
    """
    names = {**_PYTHON_NAMES, **(names or {})}
    if samples < 2:
        raise InputError(f"{_named(names['samples'], samples)}: need at least 2", parameter="samples")
    if samples > MAX_SAMPLES:
        raise InputError(f"{_named(names['samples'], samples)}: at most {MAX_SAMPLES} in one run (memory); "
                         f"simulate a shorter {names['duration']} or fewer samples", parameter="samples")
    return samples


def _sampling_warnings(model, excitations, total: float, samples: int, names: dict) -> list[str]:
    """What the sampled peaks may miss: output times too sparse for the first mode or for a harmonic force."""
    from .modal import modal

    dt = total / (samples - 1)
    warnings = []
    f1 = float(modal(model, n_modes=1).frequencies[0])
    if f1 > 0 and dt > 0.1 / f1:
        warnings.append(f"output every {dt:.3g} s, coarser than a tenth of the first period ({1 / f1:.3g} s): the "
                        "response is exact at the output times, but the peaks (max |x|, |v|, |a|) fall between "
                        f"them; raise {names['samples']} or shorten {names['duration']}")
    for e in excitations:
        if e.kind == "harmonic" and dt > 0.25 / e.frequency:
            warnings.append(f"harmonic force at {e.frequency:g} Hz sampled every {dt:.3g} s, fewer than 4 samples "
                            f"per period: the printed peaks under-estimate the response; raise {names['samples']}")
    return warnings


def _check(model, excitations, duration, samples: int, names: dict, labels) -> float:
    """The simulated time, s, once ``samples`` and every excitation's start are checked against it."""
    check_samples(samples, names)
    if duration is None:
        total = default_duration(model, names["duration"])
    else:
        total = float(duration)
        if not total > 0:
            raise InputError(f"{_named(names['duration'], duration)}: must be > 0", parameter="duration")
    for label, e in zip(labels, excitations, strict=True):
        begin = float(e.samples[0][0]) if e.kind == "signal" else e.start
        if not e.is_initial and begin >= total:
            raise InputError(f"{label}: starts at {begin:g} s, not before the end of the simulated time "
                             f"({total:.6g} s); give a longer {names['duration']}", parameter="excitations")
    return total


def peak_hinge_stresses(model, excitations, linear) -> dict[str, float]:
    """Peak stress of each hinge over a linear response, Pa, from the static stresses per unit load.

    The static loads at the excited ports that give the response's displacements there,
    ``f(t) = G_EE^-1 x_E(t)`` (``G`` the port compliance), load each hinge with the sum of its internal forces
    per unit load at each port (:func:`flexdyn.prb.static`, ``details["hinge_forces"]``, the pin model's with
    its shear and axial force); the stress is exact for one excited port (it scales with ``|f|``) and is taken
    at the 20 output times of the largest bound ``sum_k |f_k| sigma_k`` for several. Quasi-static: the
    hinges' load follows the deflection shape of the excited ports (inertia loads of higher modes are missed).

    Parameters
    ----------
    model : LinearModel
        From :func:`flexdyn.prb.build`.
    excitations : sequence of Excitation
        The excitations of the response (their ports are the loaded ones).
    linear : TimeResponse
        The linear response, with every excited port among its channels.

    Returns
    -------
    dict of str to float
        Peak stress by hinge, Pa; empty when no hinge has a profile and a yield strength, or the stiffness
        leaves a motion free.
    """
    from .strength import hinge_stress

    ports = list(dict.fromkeys(e.port for e in excitations))
    units = _unit_loads(model, ports)
    if not units:
        return {}
    G = np.array([[u.details["displacements"][r] for u in units] for r in ports])
    f = np.linalg.lstsq(G, np.array([linear.displacement[p] for p in ports]), rcond=1e-12)[0]
    mech, peaks = model.mechanism, {}
    for h in units[0].hinge_stresses:
        L = np.array([[u.details["hinge_forces"][h][k] for k in ("moment", "shear", "axial")] for u in units])
        bound = np.abs(f).T @ np.array([u.hinge_stresses[h] for u in units])
        moments = L.T @ f[:, np.argsort(bound)[-20:]]
        peaks[h] = max(hinge_stress(mech.hinge(h).profile, m, n, mech.thickness, shear=v) for m, v, n in moments.T)
    return peaks


def _unit_loads(model, ports: list[str]) -> list:
    """The static result of a unit load at each port (:func:`flexdyn.prb.static`); empty for a free motion."""
    from .static import static

    try:
        return [static(model, input_port=p, force=1.0) for p in ports]
    except InputError:  # a free motion: no static stresses
        return []


def _rotation_stresses(model, excitations, rotations: dict[str, float]) -> dict[str, float]:
    """Peak stress of each hinge from its peak large-rotation ``rotations``, rad: the static stress per unit
    rotation under a unit load at the first excited port (with its shear and axial share), Pa."""
    units = _unit_loads(model, [excitations[0].port]) if excitations else []
    if not units:
        return {}
    unit, out = units[0], {}
    for h, sigma in unit.hinge_stresses.items():
        theta = abs(unit.hinge_rotations[h])
        if h in rotations and theta > 0:
            out[h] = float(rotations[h] * sigma / theta)
    return out


def _stress_warnings(stresses: dict[str, dict[str, float]], limits: dict[str, float]) -> list[str]:
    """A warning for the hinges above the allowable stress, and one for those above the yield strength (the
    larger of the responses' peaks)."""
    if not limits or not stresses:
        return []
    peak = {h: max(s[h] for s in stresses.values() if h in s) for h in {h for s in stresses.values() for h in s}}
    peak = dict(sorted(peak.items()))

    def listed(level):
        return ", ".join(f"'{h}' {s / 1e6:.4g} MPa" for h, s in peak.items() if s > level)

    warnings = []
    if any(s > limits["allowable"] for s in peak.values()):
        warnings.append(f"peak hinge stress above the allowable {limits['allowable'] / 1e6:.4g} MPa (yield "
                        f"{limits['yield'] / 1e6:.4g} MPa / safety factor {limits['safety_factor']:g}): "
                        f"{listed(limits['allowable'])}")
    if any(s > limits["yield"] for s in peak.values()):
        warnings.append(f"peak hinge stress above the yield strength {limits['yield'] / 1e6:.4g} MPa: "
                        f"{listed(limits['yield'])}; the response leaves the elastic range: the linear model "
                        "no longer applies")
    return warnings


def _limits(model, safety_factor: float) -> dict[str, float]:
    """``yield``, ``allowable`` (Pa) and ``safety_factor``; empty without a yield strength."""
    material = model.mechanism.material
    if material is None or not material.yield_strength:
        return {}
    return {"yield": float(material.yield_strength), "allowable": float(material.yield_strength) / safety_factor,
            "safety_factor": float(safety_factor)}


def simulate_ports(model, excitations, duration: float | None = None, samples: int = 4001, *,
                   nonlinear: bool = False, hinge_model: str | None = None, safety_factor: float = 2.0,
                   names: dict[str, str] | None = None, labels=None,
                   progress: Callable[[str], None] | None = None) -> PortSimulation:
    """The time response of ``model`` at its ports: exact for the linear model, optionally with large rotations.

    Parameters
    ----------
    model : LinearModel
        From :func:`flexdyn.prb.build`.
    excitations : sequence of Excitation
        Forces (step, pulse, harmonic, sampled signal) and initial conditions at the ports
        (:class:`flexdyn.prb.Excitation`).
    duration : float, optional
        Simulated time, s (default 20 periods of the first mode).
    samples : int
        Number of output times, uniform from 0 (2 to :data:`MAX_SAMPLES`).
    nonlinear : bool
        Also run the large-rotation PRB simulation (:func:`flexdyn.prb.simulate_nonlinear`).
    hinge_model : str, optional
        The hinge model asked for when ``model`` was built: a warning says when it does not apply (a lumped
        description has no drawn hinges).
    safety_factor : float
        Allowable hinge stress = yield strength / ``safety_factor`` (a warning above it, another above yield).
    names : dict of str to str, optional
        How the caller calls ``duration``, ``samples`` and ``hinge_model`` in messages (default: those names).
    labels : sequence of str, optional
        How the caller calls each excitation in messages (default ``excitations[i]``).
    progress : callable, optional
        Called with the name of each stage as it begins (``"linear response"``, ``"large-rotation response"``),
        for a command to show; nothing is printed here.

    Returns
    -------
    PortSimulation

    Raises
    ------
    InputError
        ``samples`` out of range, ``duration`` not positive (or not given with a zero first frequency), a force
        starting after the simulated time, not enough memory for the output times.

    Examples
    --------
    >>> import flexdyn as fd
    >>> from flexdyn import prb
    >>> model = prb.build(fd.load_example("single-hinge-lever"))
    >>> run = simulate_ports(model, [prb.Excitation("step", "tip", 1.0)], samples=401)   # 1 N step at the tip
    >>> round(run.duration, 4), round(run.summary()[0]["max_abs_displacement"] * 1e3, 4)   # s, mm
    (0.2436, 0.4355)
    """
    from .nonlinear import _simulate
    from .response import response

    names = {**_PYTHON_NAMES, **(names or {})}
    excitations = tuple(excitations)
    labels = labels if labels is not None else [f"excitations[{k}]" for k in range(len(excitations))]
    total = _check(model, excitations, duration, samples, names, labels)
    check_safety_factor(safety_factor, (names or {}).get("safety_factor"))
    t = np.linspace(0.0, total, samples)
    warnings = _sampling_warnings(model, excitations, total, samples, names)
    if hinge_model is not None and model.hinge_model == "lumped":
        warnings.append(f"{_named(names['hinge_model'], hinge_model)} does not apply: a [lumped] description has "
                        "no drawn hinges, so its lumped model was used")
    progress = progress or (lambda stage: None)
    progress(f"linear response ({samples} samples)")
    try:
        results = {"linear": response(model, list(excitations), t)}
    except MemoryError:
        raise InputError(f"{_named(names['samples'], samples)}: not enough memory for {samples} output times of a "
                         f"{model.dof}-DOF model; use fewer samples", parameter="samples") from None
    limits = _limits(model, safety_factor)
    stresses = {"linear": peak_hinge_stresses(model, excitations, results["linear"])} if limits else {}
    if nonlinear:
        progress("large-rotation response")
        results["nonlinear"], rotations = _simulate(model, list(excitations), t, None, (1e-10, 1e-14), None)
        warnings += _redundancy_warning(model)
        if limits:
            stresses["nonlinear"] = _rotation_stresses(model, excitations, rotations)
    stresses = {k: v for k, v in stresses.items() if v}
    return PortSimulation(model, excitations, total, samples, results,
                          (*warnings, *_stress_warnings(stresses, limits)), stresses, limits)


def _redundancy_warning(model) -> list[str]:
    """A warning for redundant joints that still let the large-rotation model move (a locked one is refused)."""
    from .nonlinear import NonlinearPRB, mobility

    links = mobility(NonlinearPRB(model))
    if not links.redundant:
        return []
    return [f"{links.redundant} of the joints' {links.constraints} constraints are redundant: the large-rotation "
            "model moves only as far as the redundant links stay exactly compatible (as drawn), with no hinge "
            "stretching; a part whose links are not exactly parallel or equal binds sooner"]
