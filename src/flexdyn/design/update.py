"""Model updating: the parameters of a description that reproduce measured natural frequencies.

:func:`update` solves the weighted least-squares problem

    min_p  sum_k ((f_k(p) - f_k,measured) / s_k)^2

with :func:`scipy.optimize.least_squares` (trust-region reflective, bounds when given), where f_k(p) is the
model's k-th natural frequency with the design variables p set in the description and s_k the measurement's
standard deviation. The search runs in scaled variables (each parameter divided by its start value) on a Jacobian
by central differences (relative step :data:`STEP`).

Mode pairing: the measured ``fk`` is the model's k-th mode counted from the lowest (PRB or FE). Pairing by
closeness or by shape (MAC) is not done: a measurement that misses a mode (an in-plane mode the sensor does not
see) must be numbered as the model numbers it.

Uncertainty: the covariance of the parameters is the Gauss-Newton one, ``(J^T W J)^-1`` with ``W = diag(1 /
s_k^2)`` and J the Jacobian of the model frequencies at the solution: a linearisation, exact only as far as the
frequencies are linear in the parameters over a few standard deviations. Without a measurement std it is not
given, unless there are more modes than parameters, when the residuals' own scatter stands in for it
(``s^2 (J^T J)^-1``, s^2 = the weighted sum of squares over m - n). A Jacobian of lower rank than the parameters
(more parameters than modes, or parameters that move the frequencies alike) is warned of: those parameters are
not identifiable from frequencies, and the std given is the minimum-norm pseudo-inverse's.

Examples
--------
>>> import flexdyn as fd
>>> from flexdyn.design.update import update
>>> result = update("single-hinge-lever", ["f1=70 Hz +- 0.1 Hz"], ["t"])
>>> print(f"t = {result.values[0] * 1e3:.4f} mm +- {result.std[0] * 1e6:.3f} um")
t = 0.5270 mm +- 0.612 um
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ..errors import InputError
from ._spec import Variable, invalid_design, quantity, template_of, variables

__all__ = ["BOUND_FRACTION", "P_MIN", "RTOL", "STEP", "Measurement", "UpdateResult", "frequencies", "identified",
           "measurement", "update"]

#: Relative step of the central differences of the Jacobian (in the scaled variables); their truncation error is
#: of order STEP^2 relative, their round-off of 1e-16 / STEP.
STEP = 1e-5

#: Without a measurement std, the model reproduces the measurement when every |model - measured| is at most RTOL
#: of the measured frequency: 1e-3 is ten times a good modal test's frequency resolution (a few 1e-4) and far above
#: the fit's own accuracy on exact synthetic data (1e-9), so only a residual the parameters cannot remove trips it.
RTOL = 1e-3

#: With stds and more modes than parameters, the residuals' chi-square (m - n degrees of freedom) is significant
#: below this p-value: the measurement's scatter does not explain them (a 1 % test).
P_MIN = 0.01

#: A parameter within this fraction of its bound range (or of the bound, one-sided) of a bound ended on it; a
#: positive quantity below this fraction of its start (times 10) collapsed toward 0.
BOUND_FRACTION = 1e-3

_MEASURED = re.compile(r"^\s*f\s*(\d+)\s*=\s*(.+?)\s*(?:(?:\+-|±|\+/-)\s*(.+?)\s*)?$")


@dataclass(frozen=True)
class Measurement:
    """A measured natural frequency.

    Parameters
    ----------
    mode : int
        Which mode, counted from 1 at the lowest (paired with the model's mode of the same number).
    value : float
        The frequency, Hz.
    std : float or None
        Its standard deviation, Hz (None: not given).
    """

    mode: int
    value: float
    std: float | None = None

    @property
    def name(self) -> str:
        """``f1``, ``f2``, ..."""
        return f"f{self.mode}"


def measurement(text: str | Measurement, parameter: str = "measured") -> Measurement:
    """Read ``"f1=75 Hz +- 0.1 Hz"`` (the ``+- std`` part optional; ``±`` and ``+/-`` too).

    Parameters
    ----------
    text : str or Measurement
        The measurement as ``--measured`` takes it; a bare number is in Hz.
    parameter : str
        The parameter it came by, for messages.

    Returns
    -------
    Measurement

    Examples
    --------
    >>> measurement("f2 = 0.25 kHz +- 1 Hz")
    Measurement(mode=2, value=250.0, std=1.0)
    """
    if isinstance(text, Measurement):
        return text
    match = _MEASURED.match(str(text))
    if match is None:
        raise InputError(f"{parameter}={text!r}: expected fK=VALUE [+- STD], e.g. 'f1=75 Hz +- 0.1 Hz'",
                         parameter=parameter)
    mode = int(match.group(1))
    value = quantity(match.group(2), "Hz", f"f{mode}", parameter)
    std = None if match.group(3) is None else quantity(match.group(3), "Hz", f"f{mode} std", parameter)
    if mode < 1 or not value > 0:
        raise InputError(f"{parameter}={text!r}: need a mode number from 1 and a frequency > 0", parameter=parameter)
    if std is not None and not std > 0:
        raise InputError(f"{parameter}={text!r}: the std must be > 0", parameter=parameter)
    return Measurement(mode, value, std)


def _mode_entries(data: Mapping) -> list[tuple[float, float | None]]:
    """(undamped frequency, std) of each identified mode: a study's summary over 2+ records, else one record's."""
    summary = [m for m in data.get("summary", []) if (m.get("records") or 0) >= 2]
    if summary:  # the std of the mean over the records
        return [(m["frequency"] / math.sqrt(1.0 - min(m["damping_ratio"], 0.999) ** 2),
                 m["frequency_std"] / math.sqrt(m["records"])) for m in summary]
    record = data["records"][0] if data.get("records") else data
    return [(m["natural_frequency"], m.get("frequency_std")) for m in record.get("modes", [])]


def identified(data: Mapping[str, Any], parameter: str = "measured") -> tuple[Measurement, ...]:
    """The measured modes of an identification's JSON (``flexdyn damping --json``, or one record's result).

    The modes are numbered from the lowest identified frequency (f1, f2, ...), as the model's are: a mode the
    record missed shifts the numbering, so the identified band must hold every mode up to the highest one used.
    The frequency is the undamped one, f_d / sqrt(1 - zeta^2); its std the mean's over the records (summary of two
    records or more: sample std / sqrt(records)), else the record's own estimate.

    Parameters
    ----------
    data : mapping
        The parsed JSON.
    parameter : str
        The parameter it came by, for messages.

    Returns
    -------
    tuple of Measurement
    """
    try:
        entries = sorted(_mode_entries(data))
    except (KeyError, TypeError, IndexError, ValueError) as error:
        raise InputError(f"{parameter}: not the JSON of flexdyn damping or of an identification (no {error})",
                         parameter=parameter) from None
    if not entries:
        raise InputError(f"{parameter}: the identification holds no mode", parameter=parameter)
    usable = all(std is not None and math.isfinite(std) and std > 0 for _, std in entries)
    return tuple(Measurement(k + 1, float(f), float(std) if usable else None) for k, (f, std) in enumerate(entries))


def frequencies(mech, n_modes: int, analysis: str = "prb", **options) -> np.ndarray:
    """The lowest ``n_modes`` natural frequencies of ``mech``, Hz, by PRB or FE.

    Parameters
    ----------
    mech : Mechanism
        The design.
    n_modes : int
        How many, from the lowest.
    analysis : {"prb", "fem"}
        The PRB model (:func:`flexdyn.prb.build`, the description's hinge model) or plane-stress FE
        (:func:`flexdyn.fem.analyze`).
    **options
        Passed to :func:`flexdyn.fem.analyze` (``elements_across_neck``, ``idealization``, ...); none for PRB.

    Returns
    -------
    ndarray
        Hz, ascending.
    """
    if analysis == "prb":
        from .. import prb
        from .outputs import prb_model

        f = np.asarray(prb.modal(prb_model(mech)).frequencies, dtype=float)
    elif analysis == "fem":
        from .. import fem

        f = np.asarray(fem.analyze(mech, n_modes=n_modes, **options).modes.frequencies, dtype=float)
    else:
        raise InputError(f"analysis={analysis!r}: use prb or fem", parameter="analysis")
    if f.size < n_modes:
        have = ",".join(f"f{k + 1}" for k in range(f.size))
        raise InputError(f"measured=f{n_modes}: the {analysis.upper()} model of '{mech.name}' has only {f.size} "
                         f"mode{'s' if f.size != 1 else ''}; measure only {have} (from an identification's JSON: "
                         f"--measured FILE.json:{have})", parameter="measured")
    return f[:n_modes]


@dataclass(frozen=True, eq=False, repr=False)
class UpdateResult:
    """The parameters that reproduce the measured modes, their uncertainty and every mode's residual.

    Parameters
    ----------
    variables : tuple of Variable
        The parameters updated (name, SI unit, start, bounds).
    values : ndarray
        Their updated values, SI.
    std : ndarray or None
        Their standard deviations, SI (linearised, Gauss-Newton; None when no measurement std was given and
        there are no more modes than parameters).
    covariance : ndarray or None
        Their covariance, SI units squared.
    measured : tuple of Measurement
        The measurements, in the order given.
    model : ndarray
        The model's frequency of each measured mode at the updated values, Hz.
    start_model : ndarray
        The same at the start values, Hz.
    jacobian : ndarray
        d f_k / d p_j at the updated values, Hz per SI unit (one row per measurement).
    analysis : str
        ``prb`` or ``fem``.
    evaluations : int
        Model evaluations used (the Jacobians' included).
    converged : bool
        Whether least_squares met its tolerance (the least squares converged; not whether the model fits).
    warnings : tuple of str
        Identifiability (rank, more parameters than modes), bounds reached or a collapse toward 0, residuals the
        measurement cannot explain, no convergence.
    assumptions : tuple of str
        The pairing of modes, the weighting, the linearisation.
    reproduces : bool
        Whether the model at the updated values reproduces the measurement: the chi-square test at :data:`P_MIN`
        (stds, more modes than parameters), every residual within one std (stds, a fit exact by construction) or
        within :data:`RTOL` of the measured frequency (no std).
    chi2 : float
        The weighted sum of squared residuals (relative ones without a std).
    p_value : float or None
        The chi-square test's p-value over ``len(measured) - len(variables)`` degrees of freedom (None without
        stds or without a degree of freedom).
    """

    variables: tuple[Variable, ...]
    values: np.ndarray
    std: np.ndarray | None
    covariance: np.ndarray | None
    measured: tuple[Measurement, ...]
    model: np.ndarray
    start_model: np.ndarray
    jacobian: np.ndarray
    analysis: str
    evaluations: int
    converged: bool
    warnings: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = field(default=())
    reproduces: bool = True
    chi2: float = 0.0
    p_value: float | None = None

    @property
    def residuals(self) -> np.ndarray:
        """Model minus measured frequency of every measured mode, Hz."""
        return self.model - np.array([m.value for m in self.measured])

    def to_dict(self) -> dict:
        """The JSON of ``flexdyn update --json`` (SI units).

        Returns
        -------
        dict
            ``parameters`` ({name: {value, std, start, unit, lower, upper}}), ``residuals`` ({fk: {measured,
            std, model, start_model, residual, normalized}}, normalized = residual / std, None without a std),
            ``covariance``, ``analysis``, ``evaluations``, ``converged`` (the least squares), ``reproduces``
            (the model fits the measurement), ``chi2``, ``dof``, ``p_value``, ``warnings``, ``assumptions``.
        """
        std = [None] * len(self.variables) if self.std is None else [float(s) for s in self.std]
        parameters = {v.name: {"value": float(x), "std": s, "start": v.start, "unit": v.unit, "lower": v.lower,
                               "upper": v.upper}
                      for v, x, s in zip(self.variables, self.values, std, strict=True)}
        residuals = {m.name: {"measured": m.value, "std": m.std, "model": float(f), "start_model": float(f0),
                              "residual": float(r), "normalized": None if m.std is None else float(r / m.std)}
                     for m, f, f0, r in zip(self.measured, self.model, self.start_model, self.residuals, strict=True)}
        return {"parameters": parameters, "residuals": residuals,
                "covariance": None if self.covariance is None else self.covariance.tolist(),
                "analysis": self.analysis, "evaluations": self.evaluations, "converged": self.converged,
                "reproduces": self.reproduces, "chi2": self.chi2, "dof": len(self.measured) - len(self.variables),
                "p_value": self.p_value, "warnings": list(self.warnings), "assumptions": list(self.assumptions)}

    def lines(self) -> list[str]:
        """The result in lines of text: each parameter with its std and start, each mode with its residual.

        Returns
        -------
        list of str
        """
        data = self.to_dict()
        out = []
        for name, p in data["parameters"].items():
            unit = p["unit"] or "(SI)"
            std = "" if p["std"] is None else f" +- {p['std']:.4g}"
            out.append(f"{name} = {p['value']:.7g}{std} {unit}   (from {p['start']:.7g})")
        for name, r in data["residuals"].items():
            std = "" if r["std"] is None else f" +- {r['std']:.4g}"
            normal = "" if r["normalized"] is None else f" ({r['normalized']:+.3g} std)"
            out.append(f"{name}: measured {r['measured']:.6g}{std} Hz, model {r['model']:.6g} Hz (was "
                       f"{r['start_model']:.6g}), residual {r['residual']:+.3g} Hz{normal}")
        fit = "converged" if self.converged else "did not converge"
        out.append(f"least squares {fit}; the model {'reproduces' if self.reproduces else 'does NOT reproduce'} "
                   "the measurement")
        return out + [f"warning: {w}" for w in self.warnings]

    def __repr__(self) -> str:
        fit = ", ".join(f"{v.name} = {x:.6g}" for v, x in zip(self.variables, self.values, strict=True))
        worst = float(np.max(np.abs(self.residuals)))
        return (f"<UpdateResult ({self.analysis}): {fit}; {len(self.measured)} mode"
                f"{'s' if len(self.measured) != 1 else ''}, largest residual {worst:.3g} Hz, "
                f"{len(self.warnings)} warnings>")

    def _repr_html_(self) -> str:
        import html

        rows = "".join(f"<li>{html.escape(line)}</li>" for line in self.lines())
        notes = "".join(f"<li><i>{html.escape(a)}</i></li>" for a in self.assumptions)
        return f"<b>UpdateResult</b> ({self.analysis})<ul>{rows}</ul>assumptions:<ul>{notes}</ul>"


class _Frequencies:
    """The model frequencies of the measured modes as a function of the scaled variables, counted and cached."""

    def __init__(self, tpl, vs: tuple[Variable, ...], modes: Sequence[int], analysis: str, options: Mapping,
                 fixed: Mapping[str, Any]):
        self.tpl, self.vs, self.analysis, self.options, self.fixed = tpl, vs, analysis, dict(options), dict(fixed)
        self.index = np.array(modes) - 1
        self.scale = np.array([abs(v.start) for v in vs])
        self.evaluations = 0
        self._cache: dict[bytes, np.ndarray] = {}

    def values(self, x: np.ndarray) -> np.ndarray:
        """SI values of the variables at the scaled ``x``."""
        return np.asarray(x, dtype=float) * self.scale

    def __call__(self, x: np.ndarray) -> np.ndarray:
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._cache:
            p = self.values(x)
            try:
                mech = self.tpl.load(self.fixed | {v.name: float(value) for v, value in zip(self.vs, p, strict=True)})
            except InputError as error:
                raise invalid_design(self.tpl, self.vs, p, error, "bound the variables (NAME=LOW:HIGH) to keep the "
                                     "search among valid designs") from None
            self.evaluations += 1
            self._cache[key] = frequencies(mech, int(self.index.max()) + 1, self.analysis, **self.options)[self.index]
        return self._cache[key]

    def jacobian(self, x: np.ndarray, lower: np.ndarray, upper: np.ndarray, step: float) -> np.ndarray:
        """d f / d x by central differences of relative step ``step`` (one-sided at a bound)."""
        x = np.asarray(x, dtype=float)
        columns = []
        for j in range(x.size):
            h = step * max(abs(x[j]), 1.0)
            up, down = x.copy(), x.copy()
            up[j] = min(x[j] + h, upper[j])
            down[j] = max(x[j] - h, lower[j])
            columns.append((self(up) - self(down)) / (up[j] - down[j]))
        return np.column_stack(columns)


def _bounds(vs: tuple[Variable, ...], scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounds in the scaled variables: the given ones; without, the variable keeps its sign (|x| >= 1e-3)."""
    lower, upper = [], []
    for v, s in zip(vs, scale, strict=True):
        sign = math.copysign(1.0, v.start)
        lower.append(v.lower / s if v.lower is not None else (1e-3 if sign > 0 else -np.inf))
        upper.append(v.upper / s if v.upper is not None else (np.inf if sign > 0 else -1e-3))
    return np.array(lower), np.array(upper)


def _measurements(measured, parameter: str = "measured") -> tuple[Measurement, ...]:
    """The measurements, each mode once, all with a std or none."""
    if isinstance(measured, str | Measurement):
        measured = [measured]
    out = tuple(measurement(m, parameter) for m in measured)
    if not out:
        raise InputError(f"{parameter}: give at least one measured frequency (fK=VALUE [+- STD])", parameter=parameter)
    modes = [m.mode for m in out]
    twice = sorted({f"f{k}" for k in modes if modes.count(k) > 1})
    if twice:
        raise InputError(f"{parameter}: {', '.join(twice)} measured more than once", parameter=parameter)
    with_std = [m.std is not None for m in out]
    if any(with_std) and not all(with_std):
        raise InputError(f"{parameter}: give a std (+- STD) for every mode or for none; missing for "
                         + ", ".join(m.name for m in out if m.std is None), parameter=parameter)
    return out


def _covariance(jw: np.ndarray, chi2: float, weighted: bool) -> tuple[np.ndarray | None, list[str]]:
    """Gauss-Newton covariance from the weighted Jacobian ``jw`` (SI), and identifiability warnings."""
    m, n = jw.shape
    notes = []
    if n > m:
        notes.append(f"{n} parameters from {m} measured mode{'s' if m != 1 else ''}: not identifiable (more "
                     "parameters than modes); the values are one of many fits, and their std (the "
                     "pseudo-inverse's) says nothing along the combinations the modes do not see")
    norms = np.linalg.norm(jw, axis=0)
    singular = np.linalg.svd(jw / np.where(norms > 0, norms, 1.0), compute_uv=False)
    rank = int(np.sum(singular > 1e-8 * max(singular[0], 1e-300)))
    if rank < n and n <= m:
        notes.append(f"the Jacobian has rank {rank} < {n} parameters (singular values of its column-normalised "
                     f"form: {', '.join(f'{s:.2g}' for s in singular)}): the frequencies do not tell these "
                     "parameters apart")
    if not weighted and m <= n:
        return None, notes
    covariance = np.linalg.pinv(jw.T @ jw)
    return (covariance if weighted else covariance * chi2 / (m - n)), notes


def update(source: Any, measured: Sequence[str | Measurement] | str, vary: Sequence[str | Variable] | str, *,
           analysis: str = "prb", hinge_model: str | None = None, fixed: Mapping[str, Any] | None = None,
           step: float = STEP, progress: Callable[[str], None] | None = None, **options) -> UpdateResult:
    """The values of ``vary`` that reproduce the ``measured`` natural frequencies (weighted least squares).

    Parameters
    ----------
    source : Template, str or Path
        The parametrised description (:func:`flexdyn.mechanism.template`), a TOML file or an example's name.
    measured : sequence of str or Measurement
        ``"f1=75 Hz +- 0.1 Hz"`` per mode (the std optional, but for all modes or none); fk is paired with the
        model's k-th mode from the lowest.
    vary : sequence of str or Variable
        ``"t"`` (from the description's value), ``"t=0.6 mm"`` (from that start) or ``"t=0.3 mm:1 mm"`` (bounded).
    analysis : {"prb", "fem"}
        The model whose frequencies are fitted (FE: plane stress, ``options`` passed to :func:`flexdyn.fem.analyze`).
    hinge_model : str, optional
        Overrides the description's hinge model.
    fixed : mapping, optional
        Parameters or dotted entries held at a value (``{"plate.thickness": "8 mm"}``), as ``--set`` gives them.
    step : float
        Relative step of the central-difference Jacobian, in the scaled variables.
    progress : callable, optional
        Called with the name of each stage as it begins (each evaluation of the least squares with the smallest
        sum of squared residuals so far, each Jacobian, the covariance), for a command to show; nothing is
        printed here.
    **options
        Passed to :func:`flexdyn.fem.analyze` with ``analysis="fem"`` (``elements_across_neck``, ...).

    Returns
    -------
    UpdateResult

    Raises
    ------
    InputError
        Malformed measurements or variables, a mode the model does not have, an iterate that is not a valid design.
    """
    tpl = template_of(source, hinge_model)
    meas, vs = _measurements(measured), variables(tpl, vary)
    model = _Frequencies(tpl, vs, [m.mode for m in meas], analysis, options, fixed or {})
    target = np.array([m.value for m in meas])
    weighted = meas[0].std is not None
    sigma = np.array([m.std for m in meas]) if weighted else target  # without a std: relative residuals
    lower, upper = _bounds(vs, model.scale)
    x0 = np.clip(np.array([v.start for v in vs]) / model.scale, lower, upper)
    say = progress or (lambda stage: None)
    residuals, jacobian = _announced(model, target, sigma, say, lower, upper, step)
    fit = least_squares(residuals, x0, jac=jacobian, bounds=(lower, upper), method="trf", xtol=1e-12, ftol=1e-12,
                        gtol=1e-12, max_nfev=200)
    say("Jacobian and covariance at the solution")
    jac = model.jacobian(fit.x, lower, upper, step) / model.scale[None, :]   # Hz per SI unit
    residual = (model(fit.x) - target) / sigma
    covariance, notes = _covariance(jac / sigma[:, None], float(residual @ residual), weighted)
    notes += _bound_notes(vs, model.values(fit.x), fit.active_mask)
    reproduces, p_value, fit_notes = _fit_test(meas, model(fit.x), len(vs))
    notes += fit_notes
    if not fit.success:
        notes.append(f"least_squares did not converge: {fit.message}")
    std = None if covariance is None else np.sqrt(np.diag(covariance))
    return UpdateResult(vs, model.values(fit.x), std, covariance, meas, model(fit.x), model(x0), jac, analysis,
                        model.evaluations, bool(fit.success), tuple(notes),
                        _assumptions(weighted, len(meas), len(vs), step), reproduces,
                        float(residual @ residual), p_value)


def _announced(model, target: np.ndarray, sigma: np.ndarray, say: Callable[[str], None], lower, upper,
               step: float) -> tuple[Callable, Callable]:
    """The weighted residuals and their Jacobian for ``least_squares``, each call named by ``say`` first (the
    evaluation's number and the smallest sum of squared residuals so far): the same values as without it."""
    costs: list[float] = []

    def residuals(x):
        say(f"least squares, evaluation {len(costs) + 1}" + (f" (best sum of squares {min(costs):.4g})"
                                                              if costs else ""))
        r = (model(x) - target) / sigma
        costs.append(float(r @ r))
        return r

    def jacobian(x):
        say(f"least squares, Jacobian after evaluation {len(costs)} (central differences)")
        return model.jacobian(x, lower, upper, step) / sigma[:, None]

    return residuals, jacobian


def _shown(value: float, unit: str) -> str:
    """``value`` (SI ``unit``) in a readable prefix: 8e-07 m -> '0.8 um', 8e-4 m -> '0.8 mm'."""
    if not unit:
        return f"{value:.4g}"
    if unit == "m":
        return f"{value * 1e3:.4g} mm" if abs(value) >= 1e-4 else f"{value * 1e6:.4g} um"
    from ..units import registry

    q = registry().Quantity(value, unit.replace("^", "**")).to_compact()
    return f"{q.magnitude:.4g} {q.units:~}".replace("µ", "u")


def _bound_notes(vs: tuple[Variable, ...], values: np.ndarray, active: np.ndarray) -> list[str]:
    """A warning for each parameter that ended on (or within :data:`BOUND_FRACTION` of) a bound it was given,
    or that collapsed toward 0 (the search's floor for an unbounded quantity is 1e-3 of its start)."""
    notes = []
    for v, x, on in zip(vs, values, active, strict=True):
        given = [b for b in (v.lower, v.upper) if b is not None]
        span = (v.upper - v.lower) if len(given) == 2 else None
        near = [b for b in given if abs(x - b) <= BOUND_FRACTION * (span if span is not None else abs(b))]
        if near or (on != 0 and given):
            side = "lower" if (near[0] if near else x) == v.lower else "upper"
            notes.append(f"{v.name} ended at its {side} bound {_shown(x, v.unit)}: the measurement is outside what "
                         f"{v.name} can explain within its bounds, and the linearised std does not hold there")
        elif abs(x) <= 10 * BOUND_FRACTION * abs(v.start) or on != 0:
            notes.append(f"{v.name} ended at {_shown(x, v.unit)} from {_shown(v.start, v.unit)} (collapsed toward 0, "
                         f"the search's floor is 1e-3 of the start): the measurement is outside what {v.name} can "
                         "explain")
    return notes


def _fit_test(meas: tuple[Measurement, ...], model: np.ndarray, n: int) -> tuple[bool, float | None, list[str]]:
    """Whether the model reproduces the measurement, the chi-square p-value, and a warning when it does not."""
    from scipy.stats import chi2

    target = np.array([m.value for m in meas])
    r = model - target
    worst = int(np.argmax(np.abs(r) / target))
    said = f"{meas[worst].name}: model {model[worst]:.6g} Hz vs measured {target[worst]:.6g} Hz ({r[worst]:+.4g} Hz, " \
           f"{r[worst] / target[worst]:+.2%})"
    dof = len(meas) - n
    if meas[0].std is None:
        ok = bool(np.all(np.abs(r) <= RTOL * target))
        return ok, None, [] if ok else [f"the model does not reproduce the measurement: {said}, beyond {RTOL:g} of "
                                        "the measured frequency (no std given; give +- STD to test against the "
                                        "measurement's uncertainty)"]
    z = r / np.array([m.std for m in meas])
    if dof <= 0:
        ok, plural = bool(np.all(np.abs(z) <= 1.0)), ("s" if n != 1 else "", "s" if len(meas) != 1 else "")
        return ok, None, [] if ok else [f"the model does not reproduce the measurement: {said} = {z[worst]:+.3g} std; "
                                        f"with {n} parameter{plural[0]} for {len(meas)} mode{plural[1]} the "
                                        "fit is exact by construction when the model can reach the data, so the "
                                        "residual must be within one std and is not"]
    statistic = float(z @ z)
    p = float(chi2.sf(statistic, dof))
    ok = p >= P_MIN
    return ok, p, [] if ok else [f"the model does not reproduce the measurement: chi-square {statistic:.4g} over "
                                 f"{dof} degrees of freedom, p = {p:.3g} < {P_MIN:g} (the measurement std does not "
                                 f"explain the residuals; worst {said})"]


def _assumptions(weighted: bool, m: int, n: int, step: float) -> tuple[str, ...]:
    weights = ("residuals weighted by 1 / measurement std" if weighted else
               "no measurement std given: residuals relative to the measured frequency"
               + ("; std from the residuals' scatter, s^2 (J^T J)^-1 with s^2 = sum r^2 / (m - n)" if m > n else
                  "; no std (as many modes as parameters: nothing to estimate the scatter from)"))
    return ("measured fk paired with the model's k-th mode from the lowest (no MAC pairing)", weights,
            "std: Gauss-Newton covariance (J^T W J)^-1 at the solution, linearised",
            f"Jacobian by central differences, relative step {step:g} in variables scaled by their start")
