"""What ``flexdyn sweep`` computes, callable from Python: the outputs of every design of a design space.

:func:`sweep` makes the design points (:mod:`flexdyn.design.space`), runs them on dask.distributed
(:mod:`flexdyn.design.engine`: a local cluster by default, or an existing scheduler; a run of under
about 5 s of serial work in this process, where a cluster would take longer to start) and returns a
:class:`SweepResult`, one row per design with its parameters, its outputs and, for an invalid design, the reason
(never an abort). With ``out`` the rows stream into partial results beside the folder as they finish, a rerun
with the same arguments computes only the designs missing, and the folder is published complete at the end
(:mod:`flexdyn.design.store`).

Examples
--------
>>> import flexdyn as fd
>>> from flexdyn.design.sweep import sweep
>>> with fd.design.engine.cluster(workers=1) as client:            # doctest: +SKIP
...     result = sweep("single-hinge-lever", ["hinge.H1.profile.t=0.4 mm:0.8 mm:3"], outputs="f1",
...                    client=client)
>>> [round(row["outputs"]["f1"], 1) for row in result.to_dict()["rows"]]   # doctest: +SKIP
[49.3, 65.3, 82.1]
"""

from __future__ import annotations

import contextlib
import hashlib
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import InputError
from . import engine
from ._spec import described
from .outputs import OUTPUTS, check_outputs, evaluate
from .space import Vary, design_points, parse_vary

__all__ = ["SweepResult", "parse_varies", "sweep"]

#: Parameters of the option check that are about the study, not about one design.
_STUDY_PARAMETERS = frozenset({"outputs", "output_port", "input_port", "analysis", "hinge_model", "force",
                               "safety_factor", "idealization", "elements_across_neck", "body_size"})


@dataclass(frozen=True, eq=False, repr=False)
class SweepResult:
    """The outputs of every design of a sweep.

    Parameters
    ----------
    source : str
        The description swept.
    analysis : {"prb", "fem"}
        The analysis of every design.
    design : str
        The kind of design space ("grid", "lhs", "sobol", or "points" for points given directly).
    parameters : tuple of str
        The varied parameters.
    outputs : tuple of str
        The outputs of every design.
    units : dict of str to str
        The SI unit of every parameter and output ("SI" for an entry whose unit the description leaves open).
    points : ndarray
        The designs' parameter values, one row per design, SI.
    results : tuple of PointResult
        Each design's outputs or reason, by index.
    key : str
        The study's hash (what a rerun must match to resume).
    computed, reused : int
        Designs computed by this run and taken from an earlier one.
    wall_time : float
        Wall time of the run, s.
    files : tuple of str
        The files written into ``out``.
    executed : str
        Where the designs ran and why (in this process for a small run, a local cluster, a scheduler).
    """

    source: str
    analysis: str
    design: str
    parameters: tuple[str, ...]
    outputs: tuple[str, ...]
    units: dict[str, str]
    points: np.ndarray
    results: tuple[engine.PointResult, ...]
    key: str
    computed: int
    reused: int
    wall_time: float
    files: tuple[str, ...] = field(default=())
    executed: str = ""

    @property
    def failed(self) -> int:
        """How many designs are invalid."""
        return sum(r.error is not None for r in self.results)

    def column(self, name: str) -> np.ndarray:
        """A parameter's or an output's values, one per design (NaN for an invalid design's outputs), SI."""
        if name in self.parameters:
            return self.points[:, self.parameters.index(name)].copy()
        if name not in self.outputs:
            raise InputError(f"name={name!r}: not a parameter or output of this sweep (those are "
                             f"{', '.join((*self.parameters, *self.outputs))})", parameter="name")
        k = self.outputs.index(name)
        return np.array([np.nan if r.values is None else r.values[k] for r in self.results])

    def rows(self) -> list[dict]:
        """One ``{"parameters", "outputs", "error"}`` per design, SI (the ``rows`` of :meth:`to_dict`)."""
        return [{"parameters": dict(zip(self.parameters, map(float, self.points[r.index]), strict=True)),
                 "outputs": {} if r.values is None else dict(zip(self.outputs, r.values, strict=True)),
                 "error": r.error} for r in self.results]

    def to_dict(self) -> dict:
        """The JSON of ``flexdyn sweep --json``: ``rows`` and what the sweep was (SI units).

        Returns
        -------
        dict
        """
        return {"source": self.source, "analysis": self.analysis, "design": self.design,
                "parameters": list(self.parameters), "outputs": list(self.outputs), "units": dict(self.units),
                "designs": len(self.results), "failed": self.failed, "computed": self.computed,
                "reused": self.reused, "wall_time": self.wall_time, "executed": self.executed, "key": self.key,
                "version": __version__, "files": list(self.files), "rows": self.rows()}

    def __repr__(self) -> str:
        return (f"<SweepResult of '{self.source}' ({self.analysis}, {self.design}): {len(self.results)} designs "
                f"of {', '.join(self.parameters)}, {self.failed} invalid; outputs {', '.join(self.outputs)}>")

    def plot(self, kind: str = "outputs"):
        """A figure of the sweep: each output against each parameter (``"outputs"``) or a scatter matrix.

        Parameters
        ----------
        kind : {"outputs", "matrix"}
            Which figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from . import plots

        if kind not in ("outputs", "matrix"):
            raise InputError(f"kind={kind!r}: use outputs or matrix", parameter="kind")
        return plots.outputs_figure(self) if kind == "outputs" else plots.scatter_matrix(self)


def parse_varies(template, varies: Sequence[str | Vary], parameter: str = "vary") -> list[Vary]:
    """The varied parameters of ``varies`` (text ``NAME=LOW:HIGH[:COUNT]`` or :class:`Vary`), each read in its
    parameter's SI unit (the description's ``units``).

    Parameters
    ----------
    template : Template
        The parametrised description.
    varies : sequence of str or Vary
        The varied parameters.
    parameter : str
        The Python parameter they came in by.

    Returns
    -------
    list of Vary
    """
    if isinstance(varies, str | Vary):
        varies = [varies]
    units = dict(getattr(template, "units", {}) or {})
    found = []
    for item in varies:
        if isinstance(item, Vary):
            found.append(item)
            continue
        name = str(item).partition("=")[0].strip()
        _check_name(template, name, parameter)
        value, unit = described(template, name)
        vary = parse_vary(item, units.get(name), parameter=parameter, described=value, check_unit=unit)
        _check_entry(template, vary, parameter)
        found.append(vary)
    return found


def _check_entry(template, vary: Vary, parameter: str) -> None:
    """A dotted entry must take one value: the description's own override check, up front, in the option's
    words (``damping.modal`` is a list: every design would be invalid with the same reason)."""
    description = getattr(template, "description", None)
    if "." in vary.name and description is not None:
        description.parse_overrides({vary.name: vary.low}, f"--{parameter}")


def _check_name(template, name: str, parameter: str) -> None:
    """A name must be a parameter of the description or a dotted path (checked by loading the nominal)."""
    parameters = dict(getattr(template, "parameters", {}) or {})
    if "." not in name and name and name not in parameters:
        known = ", ".join(parameters) or "none"
        raise InputError(f"{parameter}: {name!r} is not a parameter of the description (its parameters: {known}; "
                         "an entry is named by its dotted path, e.g. hinge.H1.profile.t)", parameter=parameter)


def _check_study(template, fixed: Mapping[str, Any], outputs: tuple[str, ...], analysis: str,
                 options: Mapping[str, Any]) -> None:
    """The nominal PRB design must give the outputs with these options (else no design can): one line, exit 2."""
    if analysis != "prb":
        from .outputs import _options

        _options(analysis, options)
        return
    try:
        evaluate(template.load(dict(fixed)), outputs, analysis, **options)
    except InputError as error:
        if error.parameter in _STUDY_PARAMETERS or error.parameter in options:
            raise InputError(f"the nominal design: {error}", parameter=error.parameter) from None


def _units(template, varies: Sequence[Vary], outputs: Sequence[str]) -> dict[str, str]:
    # a dotted entry's unit from the description's value ("SI" where it states none, e.g. a coordinate)
    units = {v.name: (v.unit if v.unit is not None else described(template, v.name)[1] or "SI") for v in varies}
    return units | {name: OUTPUTS[name].unit for name in outputs}


def sweep(source, vary: Sequence[str | Vary], *, design: str = "grid", samples: int | None = None, seed: int = 0,
          analysis: str = "prb", outputs: str | Sequence[str] = ("f1",), fixed: Mapping[str, Any] | None = None,
          options: Mapping[str, Any] | None = None, hinge_model: str | None = None, out: str | Path | None = None,
          client=None, scheduler: str | None = None, workers: int | None = None, chunk: int | None = None,
          progress: Callable[[int, int, int], None] | None = None, figures: bool = True) -> SweepResult:
    """The outputs of every design of a design space, run on dask.distributed.

    Parameters
    ----------
    source : Template, str or Path
        The description (a TOML file, a shipped example's name, or a :func:`flexdyn.mechanism.template`).
    vary : sequence of str or Vary
        The varied parameters, ``"t=0.4 mm:0.8 mm:5"`` (:func:`flexdyn.design.space.parse_vary`).
    design : {"grid", "lhs", "sobol"}
        Full grid of the counts, or ``samples`` Latin-hypercube or Sobol' points in the ranges.
    samples : int, optional
        Points of ``lhs`` and ``sobol``.
    seed : int
        Seed of the sampled designs.
    analysis : {"prb", "fem"}
        The analysis of every design.
    outputs : str or sequence of str
        Output names (:data:`flexdyn.design.outputs.OUTPUTS`).
    fixed : mapping, optional
        Overrides common to every design (``--set``): name or dotted path to a quantity.
    options : mapping, optional
        Options of :func:`flexdyn.design.outputs.evaluate` (``safety_factor``, ``force``, ...).
    hinge_model : str, optional
        Overrides the description's hinge model.
    out : path, optional
        Results folder: ``rows.parquet``, ``rows.csv``, ``sweep.json`` and the figures, published complete; the
        partial results beside it let a rerun resume.
    client : distributed.Client, optional
        The cluster to use (else one is made: of ``scheduler``, or local with ``workers`` processes; with none of
        the three, a run whose designs take under about 5 s serially, :func:`flexdyn.design.engine.in_process`,
        runs in this process, through the code a worker runs).
    scheduler : str, optional
        Address of a running scheduler, ``tcp://HOST:8786``.
    workers : int, optional
        Local worker processes (default one per core).
    chunk : int, optional
        Designs per task (default :func:`flexdyn.design.engine.chunk_size`).
    progress : callable, optional
        Called as ``progress(done, failed, total)`` after each finished chunk (and once at the start).
    figures : bool
        Write the figures into ``out``.

    Returns
    -------
    SweepResult

    Raises
    ------
    InputError
        For a bad design space, output or option, an output the nominal design does not define, or an ``out``
        folder that cannot be written; an invalid design is a row with its reason instead.
    """
    started = time.perf_counter()
    template = engine.template_of(source, hinge_model)
    varies = parse_varies(template, vary)
    analysis = analysis if analysis in ("prb", "fem") else _bad_analysis(analysis)
    outputs = check_outputs(outputs, analysis)
    names = tuple(v.name for v in varies)
    clash = sorted(set(names) & set(outputs) | ({"index", "error"} & set(names)))
    if clash:
        raise InputError(f"vary: {', '.join(clash)} is also an output or a column name", parameter="vary")
    points = np.array([[p[n] for n in names] for p in design_points(varies, design, samples, seed)])
    fixed, options = dict(fixed or {}), dict(options or {})
    _check_study(template, fixed, outputs, analysis, options)
    key = engine.study_key(template, fixed=fixed, names=names, outputs=outputs, analysis=analysis, options=options,
                           points=hashlib.sha256(points.tobytes()).hexdigest())
    run = _Run(template, fixed, names, points, outputs, analysis, options, key, out)
    done, computed = run.execute(client, scheduler, workers, chunk, progress)
    result = SweepResult(str(getattr(template, "source", source)), analysis, design, names, outputs,
                         _units(template, varies, outputs), points, tuple(done[i] for i in range(len(points))), key,
                         computed, len(points) - computed, time.perf_counter() - started, executed=run.executed)
    return run.publish(result, figures) if out is not None else result


def _bad_analysis(analysis: str) -> str:
    raise InputError(f"analysis={analysis!r}: use prb or fem", parameter="analysis")


@dataclass
class _Run:
    """One run of a study: what it evaluates, and (with ``out``) where its partial results live."""

    template: Any
    fixed: dict
    names: tuple[str, ...]
    points: np.ndarray
    outputs: tuple[str, ...]
    analysis: str
    options: dict
    key: str
    out: str | Path | None
    executed: str = field(default="", init=False)

    def execute(self, client, scheduler, workers, chunk, progress) -> tuple[dict, int]:
        """Every design's result (finished ones from earlier runs, the rest computed) and how many were computed."""
        from . import store

        partial, done = None, {}
        if self.out is not None:
            from ..outputs import check_target

            check_target(self.out)
            partial = store.Partial(self.out, self.key, {"parameters": list(self.names),
                                                         "outputs": list(self.outputs), "analysis": self.analysis})
            done = store.read_published(self.out, self.key, len(self.outputs)) or partial.load()
        missing = {i: self.points[i] for i in range(len(self.points)) if i not in done}
        counts = [len(done), sum(r.error is not None for r in done.values())]
        if progress is not None:
            progress(counts[0], counts[1], len(self.points))

        def finished(results: list) -> None:
            done.update({r.index: r for r in results})
            if partial is not None:
                partial.append(results)
            counts[0] += len(results)
            counts[1] += sum(r.error is not None for r in results)
            if progress is not None:
                progress(counts[0], counts[1], len(self.points))

        self.executed = _executed(len(missing), len(self.points), self.analysis, client, scheduler, workers)
        if missing:
            try:
                self._compute(missing, client, scheduler, workers, chunk, finished)
            finally:
                if partial is not None:
                    partial.close()
        self._partial = partial
        return done, len(missing)

    def _compute(self, missing: dict, client, scheduler, workers, chunk, finished: Callable) -> None:
        """The missing designs: in this process when :func:`_executed` said so, else on the cluster."""
        arguments = (self.template, self.fixed, self.names, missing, self.outputs, self.analysis, self.options)
        if self.executed.startswith("in-process"):
            engine.run_in_process(*arguments, chunk=chunk, on_results=finished)
            return
        with contextlib.ExitStack() as stack:
            if client is None:
                client = stack.enter_context(engine.cluster(scheduler, workers))
            engine.run_points(client, *arguments, chunk=chunk, on_results=finished)

    def publish(self, result: SweepResult, figures: bool) -> SweepResult:
        """Write ``out`` complete (tables, ``sweep.json``, figures) and drop the partial results."""
        import dataclasses

        from ..outputs import output_folder, write_json
        from . import store

        with output_folder(self.out) as staging:
            files = store.write_tables(staging, self.names, self.outputs, self.points, result.results)
            if figures:
                files += _figures(staging, result)
            files.append("sweep.json")
            result = dataclasses.replace(result, files=tuple(str(Path(self.out) / f) for f in files))
            meta = {k: v for k, v in result.to_dict().items() if k != "rows"}
            write_json(staging / "sweep.json", meta)
        if self._partial is not None:
            self._partial.remove()
        return result


def _executed(missing: int, total: int, analysis: str, client, scheduler, workers) -> str:
    """Where the ``missing`` designs run and why: this process when no cluster was asked for and their estimated
    serial time is under what a local cluster takes to start (:func:`flexdyn.design.engine.in_process`)."""
    if missing == 0:
        return f"nothing computed: all {total} designs from an earlier run"
    if client is not None:
        return f"on the given dask client, {missing} designs"
    if scheduler is not None:
        return f"on the scheduler {scheduler}, {missing} designs"
    if workers is not None:
        return f"on a local cluster of {workers} workers (asked for), {missing} designs"
    estimate = engine.estimated_serial_time(missing, analysis)
    if engine.in_process(missing, analysis):
        return (f"in-process, {missing} designs (about {estimate:.2g} s serially): a local cluster's start and "
                "shutdown would cost more than its workers save")
    return (f"on a local cluster, one worker per core, {missing} designs (about {estimate:.2g} s serially, over "
            f"the {engine.IN_PROCESS_BUDGET:g} s below which they run in-process)")


def _figures(folder: Path, result: SweepResult) -> list[str]:
    """The figures and ``report.md`` (the report section) in ``folder``; the file names written."""
    from ..report.figures import save_figure
    from .report import sweep_section

    section = sweep_section(result)
    written = []
    if any(r.values is not None for r in result.results):
        for spec in section.figures:
            save_figure(spec.draw(), folder / spec.name)
            written += [f"{spec.name}.svg", f"{spec.name}.png"]
    (folder / "report.md").write_text(section.to_markdown() + "\n")
    return [*written, "report.md"]
