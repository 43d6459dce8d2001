"""Constrained design optimisation on the PRB model, the optimum verified by finite elements.

:func:`optimize` maximises or minimises one output of :data:`flexdyn.design.outputs.OUTPUTS` (``"max f1"``)
over bounded design variables (``"t=0.3 mm:1 mm"``) subject to inequality constraints on others
(``"stroke_angle >= 1 deg"``, ``"max_stress <= 0.5 yield"``), with scipy's SLSQP on the PRB model; then it
evaluates the optimum by plane-stress FE and reports both, with which constraints hold in each.

The method:

- Variables are scaled to [0, 1] over their bounds; the objective is divided by its magnitude at the start and
  each constraint is written as a relative margin, ``(value - limit) / |limit|`` for ``>=`` (its negative for
  ``<=``), so that SLSQP sees numbers of order one whatever the units.
- Gradients are central finite differences of step :data:`STEP` in the scaled variables (one-sided at a bound):
  truncation of order STEP^2 relative, round-off of order 1e-16 / STEP. Every design is evaluated once (cached):
  the objective and all constraints come from one :func:`~flexdyn.design.outputs.evaluate` call.
- The search starts from the description's values (the middle of the bounds for a value outside them). It finds
  a local optimum; a constraint is said to hold within a relative :data:`TOLERANCE` of its limit.
- A limit is a quantity in the output's unit (``"1 deg"``, ``"250 MPa"``, ``"60 Hz"``) or a multiple of the
  material's yield strength (``"0.5 yield"``, for stresses).

Examples
--------
>>> from flexdyn.design.optimize import optimize
>>> result = optimize("single-hinge-lever", ["t=0.3 mm:1 mm"], "max stroke", ["f1 >= 60 Hz"], fem=False)
>>> print(f"t = {result.values[0] * 1e3:.4f} mm, f1 = {result.outputs['f1']:.6f} Hz")
t = 0.4650 mm, f1 = 60.000000 Hz
>>> [check["holds"] for check in result.checks(result.outputs)]
[True]
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..errors import InputError, lookup
from ._spec import Variable, invalid_design, quantity, template_of, variables
from .outputs import OUTPUTS, evaluate
from .space import check_units_written

__all__ = ["STEP", "TOLERANCE", "Constraint", "Objective", "OptimizeResult", "constraint", "objective", "optimize"]

#: Step of the central differences, in the variables scaled to [0, 1] over their bounds.
STEP = 1e-6

#: Relative margin within which a constraint counts as holding (SLSQP meets an active one to about its ftol).
TOLERANCE = 1e-6

_OBJECTIVE = re.compile(r"^\s*(max|min|maximi[sz]e|minimi[sz]e)\s+([A-Za-z_][A-Za-z0-9_]*)\s*$", re.IGNORECASE)
_CONSTRAINT = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(>=|<=|=>|=<|>|<|=)\s*(.*?)\s*$")
_YIELD = re.compile(r"^(?:([-+0-9.eE]+)\s*\*?\s*)?yield$")


@dataclass(frozen=True)
class Objective:
    """The output to maximise or minimise.

    Parameters
    ----------
    output : str
        A name of :data:`~flexdyn.design.outputs.OUTPUTS`.
    sense : {"max", "min"}
        Maximise or minimise.
    """

    output: str
    sense: str

    def __str__(self) -> str:
        return f"{self.sense} {self.output}"


@dataclass(frozen=True)
class Constraint:
    """An inequality on one output.

    Parameters
    ----------
    output : str
        A name of :data:`~flexdyn.design.outputs.OUTPUTS`.
    op : {">=", "<="}
        The inequality.
    limit : float
        The limit, in the output's SI unit.
    text : str
        As it was written (``"max_stress <= 0.5 yield"``).
    """

    output: str
    op: str
    limit: float
    text: str

    def margin(self, value: float) -> float:
        """How far ``value`` is inside the limit, relative to it (>= 0 holds; the form SLSQP is given)."""
        scale = abs(self.limit) if self.limit != 0 else 1.0
        return (value - self.limit) / scale if self.op == ">=" else (self.limit - value) / scale

    def holds(self, value: float | None) -> bool | None:
        """Whether ``value`` meets the constraint within :data:`TOLERANCE` (None for no value)."""
        return None if value is None or not math.isfinite(value) else bool(self.margin(value) >= -TOLERANCE)


def _output(name: str, parameter: str, text: str) -> str:
    try:
        return lookup(OUTPUTS, name, "output", parameter=parameter).name
    except InputError as error:
        raise InputError(f"{parameter}={text!r}: {error}", parameter=parameter) from None


def objective(text: str | Objective, parameter: str = "objective") -> Objective:
    """Read ``"max f1"`` or ``"min max_stress"``.

    Parameters
    ----------
    text : str or Objective
        ``max`` or ``min`` and an output name.
    parameter : str
        The parameter it came by, for messages.

    Returns
    -------
    Objective

    Examples
    --------
    >>> objective("max f1")
    Objective(output='f1', sense='max')
    """
    if isinstance(text, Objective):
        return text
    match = _OBJECTIVE.match(str(text))
    if match is None:
        raise InputError(f"{parameter}={text!r}: expected 'max OUTPUT' or 'min OUTPUT' (e.g. 'max f1'); outputs: "
                         f"{', '.join(OUTPUTS)}", parameter=parameter)
    return Objective(_output(match.group(2), parameter, text), match.group(1).lower()[:3])


def constraint(text: str | Constraint, yield_strength: float | None = None, parameter: str = "constraint"
               ) -> Constraint:
    """Read ``"OUTPUT >= LIMIT"`` or ``"OUTPUT <= LIMIT"``, the limit with units or as a multiple of yield.

    Parameters
    ----------
    text : str or Constraint
        ``"stroke_angle >= 1 deg"``, ``"f1 >= 60 Hz"``, ``"max_stress <= 0.5 yield"``. The limit carries its
        unit (:func:`~flexdyn.design.space.check_units_written`: ``max_stress <= 300`` would be 300 Pa and is
        refused); a bare number only for a frequency (Hz, its one SI unit, as ``--measured`` takes it) or a
        dimensionless output.
    yield_strength : float, optional
        The material's yield strength, Pa, for ``yield`` in the limit.
    parameter : str
        The parameter it came by, for messages.

    Returns
    -------
    Constraint

    Examples
    --------
    >>> constraint("max_stress <= 0.5 yield", yield_strength=530e6).limit
    265000000.0
    >>> round(constraint("stroke_angle >= 1 deg").limit, 12)      # rad
    0.017453292520
    """
    if isinstance(text, Constraint):
        return text
    match = _CONSTRAINT.match(str(text))
    if match is None or not match.group(3):
        raise InputError(f"{parameter}={text!r}: expected 'OUTPUT >= LIMIT' or 'OUTPUT <= LIMIT' (e.g. "
                         "'stroke_angle >= 1 deg', 'max_stress <= 0.5 yield')", parameter=parameter)
    name, op, limit = _output(match.group(1), parameter, text), match.group(2), match.group(3)
    op = {"=>": ">=", "=<": "<="}.get(op, op)
    if op not in (">=", "<="):
        raise InputError(f"{parameter}={text!r}: {op!r} is not an inequality an optimiser can keep; use >= or <=",
                         parameter=parameter)
    unit = OUTPUTS[name].unit
    unit = "" if unit == "1" else unit
    by_yield = _YIELD.match(limit.replace(" ", "") if "yield" in limit else "")
    if by_yield is not None:
        if unit != "Pa":
            raise InputError(f"{parameter}={text!r}: 'yield' is a stress, and {name} is in {unit or '1'}",
                             parameter=parameter)
        if not yield_strength:
            raise InputError(f"{parameter}={text!r}: the material has no yield strength; give the limit in Pa",
                             parameter=parameter)
        factor = quantity(by_yield.group(1) or "1", "", f"{name} limit", parameter)
        return Constraint(name, op, factor * yield_strength, str(text))
    check_units_written(str(text), [limit], "" if unit == "Hz" else unit, name, parameter)
    try:
        value = quantity(limit, unit, f"{name} limit", parameter)
    except InputError as error:
        hint = " (the rotation of the most rotated hinge at the stroke is stroke_angle)" if name == "stroke" else ""
        raise InputError(f"{error}{hint}", parameter=parameter) from None
    return Constraint(name, op, value, str(text))


@dataclass(frozen=True, eq=False, repr=False)
class OptimizeResult:
    """The optimum on the PRB model, its FE verification and the history of the search.

    Parameters
    ----------
    variables : tuple of Variable
        The design variables with their bounds (SI).
    values : ndarray
        Their values at the optimum, SI.
    objective : Objective
        What was maximised or minimised.
    constraints : tuple of Constraint
        The constraints (limits in SI).
    outputs : dict of str to float
        The PRB outputs at the optimum (objective and constrained outputs), SI.
    fem : dict or None
        The FE verification at the optimum: ``outputs`` (those the FE gives; SI), ``constraints`` (value,
        limit, holds), ``difference`` (FE / PRB - 1 per output) and ``options``; None when not asked for.
    history : dict of str to ndarray
        Per iteration (the start first): ``parameters`` (iterations x variables, SI), ``objective`` and each
        constrained output's value.
    success : bool
        SLSQP's verdict.
    message : str
        SLSQP's message.
    evaluations : int
        PRB evaluations (the finite differences included).
    warnings : tuple of str
        Not converged, a constraint that fails at the PRB optimum or by FE.
    assumptions : tuple of str
        The method (scaling, step, tolerance) and the analyses.
    """

    variables: tuple[Variable, ...]
    values: np.ndarray
    objective: Objective
    constraints: tuple[Constraint, ...]
    outputs: dict[str, float]
    fem: dict | None
    history: dict[str, np.ndarray]
    success: bool
    message: str
    evaluations: int
    warnings: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ()

    @property
    def parameters(self) -> dict[str, float]:
        """The optimum, {name: SI value}."""
        return {v.name: float(x) for v, x in zip(self.variables, self.values, strict=True)}

    def checks(self, outputs: Mapping[str, float | None]) -> list[dict]:
        """Each constraint against ``outputs``: its text, output, op, limit, value and whether it holds.

        Parameters
        ----------
        outputs : mapping of str to float or None
            Output values, SI (a constraint whose output is missing gets value and holds None).

        Returns
        -------
        list of dict
        """
        return [{"constraint": c.text, "output": c.output, "op": c.op, "limit": c.limit,
                 "value": outputs.get(c.output), "holds": c.holds(outputs.get(c.output))} for c in self.constraints]

    def to_dict(self) -> dict:
        """The JSON of ``flexdyn optimize --json`` (SI units).

        Returns
        -------
        dict
            ``parameters`` ({name: value}), ``outputs`` (PRB at the optimum), ``constraints`` (each with
            ``value``, ``limit`` and ``holds``, PRB), ``fem`` (the verification, or None), ``objective``,
            ``bounds``, ``history`` (per iteration: ``parameters``, ``objective`` and the constrained outputs),
            ``success``, ``message``, ``evaluations``, ``warnings``, ``assumptions``.
        """
        names = [v.name for v in self.variables]
        history = [{"parameters": dict(zip(names, map(float, row), strict=True)),
                    **{k: float(v[i]) for k, v in self.history.items() if k != "parameters"}}
                   for i, row in enumerate(self.history["parameters"])]
        return {"parameters": self.parameters, "outputs": dict(self.outputs),
                "constraints": self.checks(self.outputs), "fem": self.fem,
                "objective": {"output": self.objective.output, "sense": self.objective.sense,
                              "value": self.outputs[self.objective.output]},
                "bounds": {v.name: [v.lower, v.upper] for v in self.variables}, "history": history,
                "success": self.success, "message": self.message, "evaluations": self.evaluations,
                "warnings": list(self.warnings), "assumptions": list(self.assumptions)}

    def lines(self) -> list[str]:
        """The result in lines of text: the optimum, the outputs by PRB and FE, each constraint in each.

        Returns
        -------
        list of str
        """
        out = ["optimum: " + ", ".join(f"{n} = {x:.6g}" for n, x in self.parameters.items()) + " (SI)",
               f"{self.objective}: {len(self.history['objective']) - 1} iterations, {self.evaluations} PRB "
               f"evaluations; {self.message}"]
        fem = self.fem["outputs"] if self.fem else {}
        for name, value in self.outputs.items():
            unit = OUTPUTS[name].unit
            by_fe = fem.get(name)
            shown = "" if by_fe is None else f"   FE {by_fe:.6g} ({by_fe / value - 1:+.2%})" if value else ""
            out.append(f"  {name}: PRB {value:.6g} {unit}{shown}")
        fem_checks = {c["constraint"]: c for c in self.fem["constraints"]} if self.fem else {}
        for check in self.checks(self.outputs):
            by_fe = fem_checks.get(check["constraint"], {}).get("holds")
            fe = "" if not self.fem else f", FE: {'n/a' if by_fe is None else 'holds' if by_fe else 'FAILS'}"
            out.append(f"  {check['constraint']}: PRB {'holds' if check['holds'] else 'FAILS'}{fe}")
        return out + [f"warning: {w}" for w in self.warnings]

    def __repr__(self) -> str:
        at = ", ".join(f"{n} = {x:.5g}" for n, x in self.parameters.items())
        held = sum(bool(c["holds"]) for c in self.checks(self.outputs))
        return (f"<OptimizeResult {self.objective} = {self.outputs[self.objective.output]:.6g} at {at}; "
                f"{held}/{len(self.constraints)} constraints hold (PRB)"
                + ("" if self.fem is None else ", FE verified") + ">")

    def _repr_html_(self) -> str:
        import html

        items = "".join(f"<li>{html.escape(line)}</li>" for line in self.lines())
        return f"<b>OptimizeResult</b><ul>{items}</ul>"

    def plot(self, fig=None):
        """The history: the objective, and each constraint's relative margin (>= 0 holds), per iteration.

        Parameters
        ----------
        fig : matplotlib Figure, optional
            Where to draw (default: a new figure, :func:`flexdyn.report.figures.new_figure`).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..report.figures import new_figure  # matplotlib: only when a figure is drawn

        fig = fig if fig is not None else new_figure((6.0, 4.5))
        top, bottom = fig.subplots(2, 1, sharex=True)
        steps = np.arange(len(self.history["objective"]))
        top.plot(steps, self.history["objective"], "o-")
        top.set_ylabel(f"{self.objective.output} ({OUTPUTS[self.objective.output].unit})")
        top.set_title(f"{self.objective}", fontsize=9)
        for c in self.constraints:
            bottom.plot(steps, [c.margin(v) for v in self.history[c.output]], "o-", label=c.text)
        bottom.axhline(0.0, color="0.5", lw=0.8)
        bottom.set_ylabel("constraint margin")
        bottom.set_xlabel("iteration")
        if self.constraints:
            bottom.legend(fontsize=7)
        return fig


class _Designs:
    """The PRB outputs as a function of the scaled variables u in [0, 1]: evaluated once per design, counted."""

    def __init__(self, tpl, vs: tuple[Variable, ...], names: tuple[str, ...], options: Mapping[str, Any],
                 fixed: Mapping[str, Any]):
        self.tpl, self.vs, self.names, self.options, self.fixed = tpl, vs, names, dict(options), dict(fixed)
        self.lower = np.array([v.lower for v in vs])
        self.span = np.array([v.upper - v.lower for v in vs])
        self.evaluations = 0
        self._cache: dict[bytes, dict[str, float]] = {}

    def values(self, u: np.ndarray) -> np.ndarray:
        """SI values of the variables at the scaled ``u``."""
        return self.lower + np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * self.span

    def mechanism(self, u: np.ndarray):
        """The design at ``u``; an InputError naming it when it is not valid."""
        p = self.values(u)
        try:
            return self.tpl.load(self.fixed | {v.name: float(x) for v, x in zip(self.vs, p, strict=True)})
        except InputError as error:
            raise invalid_design(self.tpl, self.vs, p, error, "narrow the bounds to valid designs") from None

    def __call__(self, u: np.ndarray) -> dict[str, float]:
        key = np.clip(np.asarray(u, dtype=float), 0.0, 1.0).tobytes()
        if key not in self._cache:
            self.evaluations += 1
            self._cache[key] = evaluate(self.mechanism(u), self.names, "prb", **self.options)
        return self._cache[key]

    def gradient(self, u: np.ndarray, scalar) -> np.ndarray:
        """d scalar(outputs) / d u by central differences of step STEP (one-sided at a bound)."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        out = np.empty(u.size)
        for j in range(u.size):
            up, down = u.copy(), u.copy()
            up[j], down[j] = min(u[j] + STEP, 1.0), max(u[j] - STEP, 0.0)
            out[j] = (scalar(self(up)) - scalar(self(down))) / (up[j] - down[j])
        return out


def _step(path: list[np.ndarray], u: np.ndarray, say: Callable[[str], None] | None = None, designs=None,
          output: str = "") -> None:
    """Append the iterate ``u`` to ``path`` unless it repeats the last one (SLSQP's final callback); then name the
    next iteration with the objective reached (``say``, the progress; the design is cached, no new evaluation)."""
    if not np.array_equal(path[-1], u):
        path.append(np.array(u))
        if say is not None:
            say(f"SLSQP iteration {len(path)} (after {len(path) - 1}: {_value(output, designs(u))})")


def _value(output: str, outputs: Mapping[str, float]) -> str:
    """``f1 = 62.3`` (SI), how the progress shows an objective."""
    return f"{output} = {outputs[output]:.6g}"


def _fe_check(mech, result_names: tuple[str, ...], prb_outputs: Mapping[str, float], checks, options: Mapping,
              fem_options: Mapping) -> dict:
    """The FE outputs at the optimum (those the FE gives), each constraint by them, and FE / PRB - 1."""
    names = tuple(n for n in result_names if "fem" in OUTPUTS[n].analyses)
    shared = {k: v for k, v in options.items() if k != "hinge_model"}
    opts = {"idealization": "plane-stress", **shared, **dict(fem_options)}
    values = evaluate(mech, names, "fem", **opts) if names else {}
    return {"outputs": values, "constraints": checks(values),
            "difference": {n: (values[n] / prb_outputs[n] - 1.0 if prb_outputs[n] else None) for n in values},
            "options": opts}


def _warnings(fit, checks: list[dict], fe: dict | None) -> tuple[str, ...]:
    """No convergence, a constraint failing at the PRB optimum, one holding by PRB and failing by FE."""
    notes = [] if fit.success else [f"SLSQP did not converge: {fit.message}"]
    notes += [f"{c['constraint']} fails at the PRB optimum ({c['value']:.6g} against {c['limit']:.6g}): no design "
              "in the bounds meets every constraint, or the search stopped short" for c in checks if not c["holds"]]
    notes += [f"{c['constraint']} fails by FE ({c['value']:.6g} against {c['limit']:.6g}) though it holds by PRB"
              for c in (fe["constraints"] if fe else []) if c["holds"] is False]
    return tuple(notes)


def _assumptions(options: Mapping, fem: bool) -> tuple[str, ...]:
    return ("PRB model optimised by scipy SLSQP on variables scaled to [0, 1] over their bounds, the objective "
            "divided by its start value, constraints as relative margins",
            f"gradients by central differences, step {STEP:g} of each variable's range (one-sided at a bound)",
            f"a constraint holds within a relative {TOLERANCE:g} of its limit; a local optimum from the start point",
            f"outputs by flexdyn.design.outputs.evaluate (options {dict(options) or 'default'})",
            *(["optimum verified by FE (plane stress unless told otherwise): what the PRB model leaves out shows "
               "as FE / PRB - 1"] if fem else []))


def optimize(source: Any, vary: Sequence[str | Variable] | str, objective_: str | Objective,
             constraints: Sequence[str | Constraint] | str = (), *, hinge_model: str | None = None,
             fixed: Mapping[str, Any] | None = None, fem: bool | Mapping[str, Any] = True, maxiter: int = 100,
             progress: Callable[[str], None] | None = None, **options) -> OptimizeResult:
    """The bounded design that maximises or minimises one output subject to constraints (PRB), verified by FE.

    Parameters
    ----------
    source : Template, str or Path
        The parametrised description (:func:`flexdyn.mechanism.template`), a TOML file or an example's name.
    vary : sequence of str or Variable
        The variables with their bounds, ``"t=0.3 mm:1 mm"``.
    objective_ : str or Objective
        ``"max f1"``, ``"min max_stress"``.
    constraints : sequence of str or Constraint
        ``"stroke_angle >= 1 deg"``, ``"max_stress <= 0.5 yield"`` (:func:`constraint`).
    hinge_model : str, optional
        Overrides the description's hinge model (PRB).
    fixed : mapping, optional
        Parameters or dotted entries held at a value (``{"plate.thickness": "8 mm"}``), as ``--set`` gives them.
    fem : bool or mapping
        Verify the optimum by FE (plane stress); a mapping gives FE options of
        :func:`flexdyn.design.outputs.evaluate` (``elements_across_neck``, ``idealization``, ...). False: no FE.
    maxiter : int
        SLSQP's iteration limit.
    progress : callable, optional
        Called with the name of each stage as it begins (the start design, each SLSQP iteration with the
        objective reached so far, the FE verification), for a command to show; nothing is printed here.
    **options
        PRB options of :func:`flexdyn.design.outputs.evaluate` shared with the FE: ``safety_factor``,
        ``force`` (N), ``input_port``, ``output_port``.

    Returns
    -------
    OptimizeResult

    Raises
    ------
    InputError
        Malformed objective, constraints or variables, an unknown output, a design in the bounds that is not
        valid, an output the model does not define.
    """
    say = progress or (lambda stage: None)
    say("PRB model of the start design")
    tpl = template_of(source, hinge_model)
    vs = variables(tpl, vary, bounded=True)
    goal = objective(objective_)
    start = np.array([(v.start - v.lower) / (v.upper - v.lower) for v in vs])
    prb_options = dict(options) | ({"hinge_model": hinge_model} if hinge_model else {})
    first = _Designs(tpl, vs, (goal.output,), prb_options, fixed or {}).mechanism(start)
    cons = tuple(constraint(c, first.material.yield_strength) for c in
                 ([constraints] if isinstance(constraints, str | Constraint) else constraints))
    names = tuple(dict.fromkeys([goal.output, *(c.output for c in cons)]))
    designs = _Designs(tpl, vs, names, prb_options, fixed or {})
    sign = -1.0 if goal.sense == "max" else 1.0
    scale = abs(designs(start)[goal.output]) or 1.0
    goal_of = lambda out: sign * out[goal.output] / scale  # noqa: E731
    margins = [lambda out, c=c: c.margin(out[c.output]) for c in cons]
    path = [start]
    say(f"SLSQP iteration 1 (start: {_value(goal.output, designs(start))})")
    fit = minimize(lambda u: goal_of(designs(u)), start, jac=lambda u: designs.gradient(u, goal_of), method="SLSQP",
                   bounds=[(0.0, 1.0)] * len(vs), callback=lambda u: _step(path, u, say, designs, goal.output),
                   constraints=[{"type": "ineq", "fun": lambda u, m=m: m(designs(u)),
                                 "jac": lambda u, m=m: designs.gradient(u, m)} for m in margins],
                   options={"maxiter": maxiter, "ftol": 1e-10})
    u = np.clip(fit.x, 0.0, 1.0)
    outputs = dict(designs(u))
    history = {"parameters": np.array([designs.values(p) for p in path]),
               "objective": np.array([designs(p)[goal.output] for p in path]),
               **{n: np.array([designs(p)[n] for p in path]) for n in names}}  # cached: no new evaluations
    result = OptimizeResult(vs, designs.values(u), goal, cons, outputs, None, history, bool(fit.success),
                            str(fit.message), designs.evaluations, (), _assumptions(options, bool(fem)))
    fe = None
    if fem is not False:
        say("FE verification of the optimum")
        fe = _fe_check(designs.mechanism(u), names, outputs, result.checks, options,
                       fem if isinstance(fem, Mapping) else {})
    return OptimizeResult(vs, result.values, goal, cons, outputs, fe, history, result.success, result.message,
                          designs.evaluations, _warnings(fit, result.checks(outputs), fe), result.assumptions)
