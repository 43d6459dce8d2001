"""What ``flexdyn tolerance`` computes, callable from Python: how manufacturing tolerances spread the outputs.

Each toleranced parameter is a random variable about its nominal value: ``"t=10 um"`` a normal distribution with
that standard deviation, ``"R=uniform(+-10 um)"`` a uniform one on nominal -+ 10 um (std 10 um / sqrt 3). Three
estimates of the outputs' spread, all from designs run on dask.distributed (:mod:`flexdyn.design.engine`):

* Monte-Carlo: ``samples`` designs drawn independently (NumPy's generator, fixed seed); each output's mean, std
  (``ddof=1``) and 5 and 95 % points (invalid designs left out and counted).
* First order: the sensitivity ``d y / d p`` of each output to each parameter by central differences with the
  step ``step`` times the parameter's std, and the linear prediction of the std,
  ``sqrt(sum_p (d y / d p)^2 sigma_p^2)`` (independent parameters). It agrees with the Monte-Carlo std within
  the sampling error (about ``std / sqrt(2 (N - 1))`` for a normal output) while the output is linear over a few
  stds of the parameters, and parts from it when the tolerances reach the curvature.
* Variance-based: first-order and total Sobol' indices of each output from SALib (its Saltelli/Sobol' sampler,
  ``sobol_samples`` base samples, ``sobol_samples * (D + 2)`` designs, and its analyser), with their 95 %
  confidence half-widths. These designs are run besides the Monte-Carlo ones (by default 256 (D + 2): 768 for one
  parameter, more than the Monte-Carlo samples of a small study): ``sobol_samples=0`` leaves them out.

Every design is counted by purpose in :attr:`ToleranceResult.designs` (the nominal, the 2 D central differences,
the Monte-Carlo samples, the Sobol' designs).

Examples
--------
>>> from flexdyn.design.tolerance import parse_tolerance
>>> parse_tolerance("t=10 um", "m")
Tolerance(name='t', unit='m', distribution='normal', width=1e-05)
>>> round(parse_tolerance("R=uniform(+-10 um)", "m").std * 1e6, 3)     # um: 10 / sqrt(3)
5.774
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import InputError
from . import engine
from .outputs import OUTPUTS, check_outputs
from .space import check_units_written, quantity

__all__ = ["Tolerance", "ToleranceResult", "nominal_of", "parse_tolerance", "tolerance"]

_UNIFORM = re.compile(r"^uniform\(\s*(?:\+-|±|\+/-)?\s*(?P<width>[^()]+?)\s*\)$", re.IGNORECASE)


@dataclass(frozen=True)
class Tolerance:
    """One toleranced parameter.

    Parameters
    ----------
    name : str
        A parameter of the description or a dotted entry path.
    unit : str or None
        Its SI unit (None: the SI base unit of what was written).
    distribution : {"normal", "uniform"}
        Normal about the nominal with std ``width``, or uniform on nominal -+ ``width``.
    width : float
        The std (normal) or the half-width (uniform), SI, > 0.
    """

    name: str
    unit: str | None
    distribution: str
    width: float

    @property
    def std(self) -> float:
        """The standard deviation, SI (``width / sqrt(3)`` for a uniform tolerance)."""
        return self.width if self.distribution == "normal" else self.width / math.sqrt(3.0)

    def draw(self, nominal: float, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` values about ``nominal``, SI."""
        if self.distribution == "normal":
            return nominal + self.width * rng.standard_normal(n)
        return nominal + self.width * rng.uniform(-1.0, 1.0, n)


def parse_tolerance(text: str, unit: str | None = None, *, parameter: str = "tol", described: float | None = None,
                    check_unit: str | None = None) -> Tolerance:
    """A tolerance from ``"NAME=STD"`` (normal) or ``"NAME=uniform(+-HALF)"``.

    Parameters
    ----------
    text : str
        ``"t=10 um"``, ``"R=uniform(+-10 um)"``.
    unit : str or None
        The parameter's SI unit (None: the SI base unit of what was written).
    parameter : str
        The Python parameter the text came in by.
    described : float, optional
        The description's value, SI, quoted when the std of a dimensional parameter has no unit.
    check_unit : str, optional
        The SI unit the std's unit is checked against (default ``unit``; a dotted entry's).

    Returns
    -------
    Tolerance

    Raises
    ------
    InputError
        For text not of that shape, a std of a dimensional parameter without a unit
        (:func:`flexdyn.design.space.check_units_written`), a quantity of the wrong dimension or a width that is
        not > 0.
    """
    name, sep, value = str(text).partition("=")
    name, value = name.strip(), value.strip()
    if not sep or not name or not value:
        raise InputError(f"{parameter} {text!r}: write NAME=STD (normal) or NAME=uniform(+-HALF), e.g. 't=10 um'",
                         parameter=parameter)
    match = _UNIFORM.match(value)
    distribution, width_text = ("uniform", match["width"]) if match else ("normal", value)
    if value.lower().startswith("uniform") and not match:
        raise InputError(f"{parameter} {text!r}: write uniform(+-HALF), e.g. 'R=uniform(+-10 um)'",
                         parameter=parameter)
    check_units_written(str(text), [width_text.strip()], unit if check_unit is None else check_unit, name, parameter,
                        described)
    width = quantity(width_text, unit, f"{name} tolerance", parameter)
    if not width > 0:
        raise InputError(f"{parameter} {text!r}: the tolerance must be > 0", parameter=parameter)
    return Tolerance(name, unit, distribution, width)


def nominal_of(template, name: str, fixed: Mapping[str, Any] | None = None) -> float:
    """The nominal value of a parameter (the description's default) or of an entry path, SI.

    An entry path (``plate.thickness``, ``hinge.H1.profile.t``) is read from the nominal design written back
    in SI units (:func:`flexdyn.mechanism.to_dict`), so it is the value the loader made of the entry.

    Parameters
    ----------
    template : Template
        The parametrised description.
    name : str
        A parameter or a dotted entry path.
    fixed : mapping, optional
        Overrides of the nominal design (``--set``).

    Returns
    -------
    float

    Raises
    ------
    InputError
        When the description has no such parameter or scalar entry.
    """
    from ..mechanism import to_dict

    parameters = dict(getattr(template, "parameters", {}) or {})
    if name in (fixed or {}):
        raise InputError(f"tol: {name!r} is also fixed by set; tolerance it or fix it", parameter="tol")
    if name in parameters:
        return float(parameters[name])
    node: Any = to_dict(template.load(dict(fixed or {}))) if "." in name else None
    for key in name.split(".") if node is not None else ():
        if isinstance(node, list):
            node = next((e for e in node if isinstance(e, dict) and e.get("name") == key), None)
        else:
            node = node.get(key) if isinstance(node, dict) else None
    if isinstance(node, int | float) and not isinstance(node, bool):
        return float(node)
    known = ", ".join(parameters) or "none"
    raise InputError(f"tol: {name!r} is not a parameter of the description (its parameters: {known}) nor a "
                     "scalar entry path (e.g. hinge.H1.profile.t)", parameter="tol")


@dataclass(frozen=True, eq=False, repr=False)
class ToleranceResult:
    """The spread of a design's outputs under manufacturing tolerances.

    Parameters
    ----------
    source : str
        The description.
    analysis : {"prb", "fem"}
        The analysis of every design.
    tolerances : tuple of Tolerance
        The toleranced parameters.
    outputs : tuple of str
        The outputs.
    units : dict of str to str
        SI unit of every parameter and output.
    nominal_parameters : dict of str to float
        The parameters' nominal values, SI.
    nominal : dict of str to float
        The outputs of the nominal design, SI.
    samples : ndarray
        The Monte-Carlo designs' parameter values, (N, D), SI.
    values : ndarray
        Their outputs, (N, K), SI, NaN for an invalid design.
    stats : dict
        ``{output: {"mean", "std", "p05", "p95"}}``, SI.
    sensitivity : dict
        ``{output: {parameter: d output / d parameter}}``, SI.
    linear_std : dict of str to float
        The first-order prediction of each output's std, SI.
    sobol : dict or None
        ``{output: {parameter: {"S1", "S1_conf", "ST", "ST_conf"}}}`` (None when not computed; ``sobol_note``
        says why).
    step : float
        The central-difference step as a fraction of each parameter's std.
    sobol_samples : int
        SALib base samples (0: not computed).
    failed : int
        Invalid Monte-Carlo designs.
    sobol_note : str or None
        Why there are no Sobol' indices.
    wall_time : float
        s.
    files : tuple of str
        Files written.
    first_error : str or None
        Why the first invalid Monte-Carlo design is invalid (None: all valid).
    sobol_designs : int
        The Sobol' designs run (``sobol_samples * (D + 2)``, 0 when not computed).
    executed : str
        Where the designs ran and why (in this process for a small run, a local cluster, a scheduler).
    """

    source: str
    analysis: str
    tolerances: tuple[Tolerance, ...]
    outputs: tuple[str, ...]
    units: dict[str, str]
    nominal_parameters: dict[str, float]
    nominal: dict[str, float]
    samples: np.ndarray
    values: np.ndarray
    stats: dict
    sensitivity: dict
    linear_std: dict
    sobol: dict | None
    step: float
    sobol_samples: int
    failed: int
    sobol_note: str | None = None
    wall_time: float = 0.0
    files: tuple[str, ...] = field(default=())
    first_error: str | None = None
    sobol_designs: int = 0
    executed: str = ""

    @property
    def designs(self) -> dict[str, int]:
        """Every design the study ran, by purpose: ``nominal`` (1), ``differences`` (2 D, the central differences),
        ``monte_carlo`` (N), ``sobol`` (``sobol_samples * (D + 2)``) and their ``total``."""
        counts = {"nominal": 1, "differences": 2 * len(self.tolerances), "monte_carlo": int(self.samples.shape[0]),
                  "sobol": self.sobol_designs}
        return counts | {"total": sum(counts.values())}

    @property
    def parameters(self) -> tuple[str, ...]:
        """The toleranced parameters' names."""
        return tuple(t.name for t in self.tolerances)

    @property
    def sigmas(self) -> dict[str, float]:
        """Each parameter's std, SI."""
        return {t.name: t.std for t in self.tolerances}

    def samples_of(self, output: str) -> np.ndarray:
        """The Monte-Carlo values of ``output`` (NaN for an invalid design), SI."""
        return self.values[:, self.outputs.index(output)]

    def sampling_error(self, output: str) -> float:
        """The standard error of the Monte-Carlo std of ``output``, ``std / sqrt(2 (N - 1))`` (normal output), SI."""
        n = int(np.isfinite(self.samples_of(output)).sum())
        return self.stats[output]["std"] / math.sqrt(2.0 * max(n - 1, 1))

    def to_dict(self) -> dict:
        """The JSON of ``flexdyn tolerance --json`` (SI units).

        Returns
        -------
        dict
            ``outputs`` ({name: {"mean", "std", "p05", "p95"}}), ``sensitivity``, ``sobol``, with the nominal
            design, the first-order std, the tolerances and how they were computed; ``failed`` and
            ``first_error`` (why the first invalid Monte-Carlo design is invalid); ``designs`` (every design run,
            by purpose: :attr:`designs`) and ``executed`` (where they ran).
        """
        return {"source": self.source, "analysis": self.analysis, "version": __version__,
                "parameters": {t.name: {"nominal": self.nominal_parameters[t.name], "distribution": t.distribution,
                                        "width": t.width, "std": t.std} for t in self.tolerances},
                "units": dict(self.units), "samples": int(self.samples.shape[0]), "failed": self.failed,
                "nominal": dict(self.nominal), "outputs": self.stats, "sensitivity": self.sensitivity,
                "linear_std": self.linear_std,
                "sampling_error": {o: self.sampling_error(o) for o in self.outputs},
                "step": self.step, "sobol_samples": self.sobol_samples, "sobol": self.sobol,
                "sobol_note": self.sobol_note, "first_error": self.first_error, "wall_time": self.wall_time,
                "designs": self.designs, "executed": self.executed, "files": list(self.files)}

    def __repr__(self) -> str:
        first = self.outputs[0]
        return (f"<ToleranceResult of '{self.source}' ({self.analysis}): {self.samples.shape[0]} samples of "
                f"{', '.join(self.parameters)}; {first} std {self.stats[first]['std']:.4g} (first order "
                f"{self.linear_std[first]:.4g}) {self.units[first]}>")

    def plot(self, kind: str = "histograms", output: str | None = None):
        """The histograms with the linear prediction (``"histograms"``) or a tornado chart of one output.

        Parameters
        ----------
        kind : {"histograms", "tornado"}
            Which figure.
        output : str, optional
            The tornado chart's output (default the first).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from . import plots

        if kind not in ("histograms", "tornado"):
            raise InputError(f"kind={kind!r}: use histograms or tornado", parameter="kind")
        return plots.histogram_figure(self) if kind == "histograms" else plots.tornado_figure(self, output)


@dataclass(frozen=True)
class _Plan:
    """Every design of a tolerance study in one array: the nominal, the difference stencil, MC, Sobol'."""

    points: np.ndarray
    n_mc: int
    n_sobol: int
    problem: dict | None

    @property
    def mc(self) -> slice:
        d = self.points.shape[1]
        return slice(1 + 2 * d, 1 + 2 * d + self.n_mc)

    @property
    def sobol(self) -> slice:
        return slice(self.mc.stop, self.points.shape[0])


def _plan(tols: Sequence[Tolerance], nominal: np.ndarray, samples: int, sobol_samples: int, step: float,
          seed: int) -> _Plan:
    d = len(tols)
    stencil = [nominal]
    for k, tol in enumerate(tols):
        for sign in (1.0, -1.0):
            p = nominal.copy()
            p[k] += sign * step * tol.std
            stencil.append(p)
    rng = np.random.default_rng(seed)
    mc = np.column_stack([tol.draw(nominal[k], rng, samples) for k, tol in enumerate(tols)])
    problem, sob = None, np.empty((0, d))
    if sobol_samples:
        from SALib.sample import sobol as sobol_sample

        problem = {"num_vars": d, "names": [t.name for t in tols],
                   "bounds": [[nominal[k], t.width] if t.distribution == "normal" else
                              [nominal[k] - t.width, nominal[k] + t.width] for k, t in enumerate(tols)],
                   "dists": ["norm" if t.distribution == "normal" else "unif" for t in tols]}
        sob = sobol_sample.sample(problem, sobol_samples, calc_second_order=False, seed=seed)
    return _Plan(np.vstack([np.array(stencil), mc, sob]), samples, sob.shape[0], problem)


def _stats(values: np.ndarray) -> dict[str, float]:
    ok = values[np.isfinite(values)]
    if ok.size < 2:
        return {"mean": math.nan, "std": math.nan, "p05": math.nan, "p95": math.nan}
    p05, p95 = np.percentile(ok, [5.0, 95.0])
    return {"mean": float(ok.mean()), "std": float(ok.std(ddof=1)), "p05": float(p05), "p95": float(p95)}


def _sensitivities(table: np.ndarray, tols: Sequence[Tolerance], outputs: Sequence[str], step: float):
    """Central differences from the stencil rows 1..2D of ``table`` and the linear std of each output."""
    sens, linear = {}, {}
    for j, out in enumerate(outputs):
        sens[out] = {t.name: float((table[1 + 2 * k, j] - table[2 + 2 * k, j]) / (2.0 * step * t.std))
                     for k, t in enumerate(tols)}
        linear[out] = float(math.sqrt(sum((sens[out][t.name] * t.std) ** 2 for t in tols)))
    return sens, linear


def _sobol(plan: _Plan, table: np.ndarray, outputs: Sequence[str], seed: int) -> tuple[dict | None, str | None]:
    if plan.problem is None:
        return None, "not computed (sobol_samples=0)"
    from SALib.analyze import sobol as sobol_analyze

    y = table[plan.sobol]
    if not np.all(np.isfinite(y)):
        return None, f"{int((~np.isfinite(y).all(axis=1)).sum())} of the Sobol' designs are invalid"
    indices = {}
    for j, out in enumerate(outputs):
        if np.ptp(y[:, j]) == 0:
            return None, f"{out} does not vary over the Sobol' designs"
        # SALib seeds its bootstrap only for a seed that is true: seed + 1, so that the default seed 0 gives the
        # same confidence half-widths on every run too
        si = sobol_analyze.analyze(plan.problem, y[:, j], calc_second_order=False, seed=seed + 1)
        indices[out] = {name: {"S1": float(si["S1"][k]), "S1_conf": float(si["S1_conf"][k]),
                               "ST": float(si["ST"][k]), "ST_conf": float(si["ST_conf"][k])}
                        for k, name in enumerate(plan.problem["names"])}
    return indices, None


def _check(tols: Sequence[Tolerance], samples: int, sobol_samples: int, step: float) -> None:
    if not tols:
        raise InputError("tol: no tolerance; give at least one NAME=STD, e.g. 't=10 um'", parameter="tol")
    names = [t.name for t in tols]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise InputError(f"tol: {', '.join(repeated)} toleranced twice", parameter="tol")
    if samples < 2:
        raise InputError(f"samples={samples}: need >= 2 Monte-Carlo samples", parameter="samples")
    if sobol_samples < 0 or (sobol_samples and sobol_samples & (sobol_samples - 1)):
        raise InputError(f"sobol_samples={sobol_samples}: must be 0 (none) or a power of 2 (Sobol' sequence "
                         "balance)", parameter="sobol_samples")
    if not 0 < step <= 1:
        raise InputError(f"step={step}: the difference step is a fraction of the std, 0 < step <= 1",
                         parameter="step")


def tolerance(source, tol: Sequence[str | Tolerance], *, samples: int = 1000, outputs: str | Sequence[str] = ("f1",),
              analysis: str = "prb", sobol_samples: int = 256, step: float = 0.1, seed: int = 0,
              fixed: Mapping[str, Any] | None = None, options: Mapping[str, Any] | None = None,
              hinge_model: str | None = None, out: str | Path | None = None, client=None,
              scheduler: str | None = None, workers: int | None = None, chunk: int | None = None,
              progress: Callable[[int, int, int], None] | None = None, figures: bool = True) -> ToleranceResult:
    """Monte-Carlo, first-order and Sobol' spread of the outputs under manufacturing tolerances.

    Parameters
    ----------
    source : Template, str or Path
        The description (a TOML file, a shipped example's name, or a :func:`flexdyn.mechanism.template`).
    tol : sequence of str or Tolerance
        ``"t=10 um"`` (normal, that std) or ``"R=uniform(+-10 um)"``.
    samples : int
        Monte-Carlo designs.
    outputs : str or sequence of str
        Output names (:data:`flexdyn.design.outputs.OUTPUTS`).
    analysis : {"prb", "fem"}
        The analysis of every design.
    sobol_samples : int
        SALib base samples (a power of 2; 0: no Sobol' indices); ``sobol_samples * (D + 2)`` designs.
    step : float
        Central-difference step as a fraction of each parameter's std.
    seed : int
        Seed of the Monte-Carlo and Sobol' samples.
    fixed, options, hinge_model, out, client, scheduler, workers, chunk, progress, figures
        As for :func:`flexdyn.design.sweep.sweep`.

    Returns
    -------
    ToleranceResult

    Raises
    ------
    InputError
        For a bad tolerance, count, output or option, or an invalid nominal design.
    """
    from .sweep import _check_study, _Run

    started = time.perf_counter()
    template = engine.template_of(source, hinge_model)
    units = dict(getattr(template, "units", {}) or {})
    tols = [t if isinstance(t, Tolerance) else _parsed(template, units, t)
            for t in ([tol] if isinstance(tol, str | Tolerance) else tol)]
    _check(tols, samples, sobol_samples, step)
    outputs = check_outputs(outputs, analysis)
    fixed, options = dict(fixed or {}), dict(options or {})
    nominal = np.array([nominal_of(template, t.name, fixed) for t in tols])
    _check_study(template, fixed, outputs, analysis, options)
    plan = _plan(tols, nominal, samples, sobol_samples, step, seed)
    names = tuple(t.name for t in tols)
    key = engine.study_key(template, kind="tolerance", fixed=fixed, names=names, outputs=outputs, analysis=analysis,
                           options=options, points=hashlib.sha256(plan.points.tobytes()).hexdigest())
    run = _Run(template, fixed, names, plan.points, outputs, analysis, options, key, out)
    done, _ = run.execute(client, scheduler, workers, chunk, progress)
    table = np.array([[np.nan] * len(outputs) if done[i].values is None else done[i].values
                      for i in range(plan.points.shape[0])], float)
    if done[0].error is not None:
        raise InputError(f"the nominal design is invalid: {done[0].error}", parameter="tol")
    errors = tuple(done[i].error for i in range(plan.points.shape[0]))
    result = dataclasses.replace(_result(template, source, analysis, tols, outputs, units, nominal, plan, table,
                                         step, sobol_samples, seed, started, errors),
                                 sobol_designs=plan.n_sobol, executed=run.executed)
    return _publish(run, result, plan, done, figures) if out is not None else result


def _parsed(template, units: Mapping[str, str], text: str) -> Tolerance:
    """``--tol`` text in its parameter's SI unit, checked against the description's dimension of it."""
    from ._spec import described

    name = str(text).partition("=")[0].strip()
    value, unit = described(template, name)
    return parse_tolerance(text, units.get(name), described=value, check_unit=unit)


def _first_error(errors: Sequence[str | None], where: slice) -> str | None:
    """The reason of the first invalid design in ``where`` (the sweep rows' error text)."""
    return next((e for e in errors[where] if e is not None), None)


def _result(template, source, analysis, tols, outputs, units, nominal, plan, table, step, sobol_samples, seed,
            started, errors: Sequence[str | None] = ()) -> ToleranceResult:
    mc = table[plan.mc]
    sens, linear = _sensitivities(table, tols, outputs, step)
    sobol, note = _sobol(plan, table, outputs, seed)
    first = _first_error(errors, plan.sobol) if sobol is None and plan.problem is not None else None
    if note is not None and first is not None and "invalid" in note:
        note = f"{note} (the first: {first})"
    all_units = {t.name: (units.get(t.name) or "SI") for t in tols} | {o: OUTPUTS[o].unit for o in outputs}
    return ToleranceResult(
        str(getattr(template, "source", source)), analysis, tuple(tols), tuple(outputs), all_units,
        {t.name: float(nominal[k]) for k, t in enumerate(tols)}, dict(zip(outputs, map(float, table[0]), strict=True)),
        plan.points[plan.mc], mc, {o: _stats(mc[:, j]) for j, o in enumerate(outputs)}, sens, linear, sobol, step,
        sobol_samples, int((~np.isfinite(mc).all(axis=1)).sum()), note, time.perf_counter() - started,
        first_error=_first_error(errors, plan.mc) if errors else None)


def _publish(run, result: ToleranceResult, plan: _Plan, done: dict, figures: bool) -> ToleranceResult:
    """``out``: the Monte-Carlo designs as tables, ``tolerance.json`` and the figures, published complete."""
    from ..outputs import output_folder, write_json
    from ..report.figures import save_figure
    from . import store
    from .report import tolerance_section

    with output_folder(run.out) as staging:
        rows = [dataclasses.replace(done[i], index=i - plan.mc.start) for i in range(plan.mc.start, plan.mc.stop)]
        files = store.write_tables(staging, result.parameters, result.outputs, plan.points[plan.mc], rows)
        if figures:
            section = tolerance_section(result)
            for spec in section.figures if np.isfinite(result.values).any() else ():
                save_figure(spec.draw(), staging / spec.name)
                files += [f"{spec.name}.svg", f"{spec.name}.png"]
            (staging / "report.md").write_text(section.to_markdown() + "\n")
            files.append("report.md")
        files.append("tolerance.json")
        result = dataclasses.replace(result, files=tuple(str(Path(run.out) / f) for f in files))
        write_json(staging / "tolerance.json", result.to_dict() | {"key": run.key})
    if run._partial is not None:
        run._partial.remove()
    return result
