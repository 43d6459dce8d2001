"""Report sections of the design loop (:class:`flexdyn.report.document.Section`): a sweep, a tolerance study and an
optimisation.

Each section holds the numbers as tables (display units), the figures as :class:`~flexdyn.report.document.FigureSpec`
drawn on demand, the JSON as ``data``, and the result itself; ``--out`` writes it as ``report.md`` beside the
figures it links.
"""

from __future__ import annotations

import numpy as np

from ..report.document import FigureSpec, Section, Table
from .plots import display_unit

__all__ = ["optimize_section", "sweep_section", "tolerance_section"]


def _shown(value: float, unit: str) -> float:
    return float(value) * display_unit(unit)[1]


def sweep_section(result) -> Section:
    """The report section of a sweep: the range of every output over the valid designs and where its extremes are.

    Parameters
    ----------
    result : SweepResult
        From :func:`flexdyn.design.sweep.sweep`.

    Returns
    -------
    Section
    """
    rows = []
    for out in result.outputs:
        values = result.column(out)
        ok = np.isfinite(values)
        if not ok.any():
            continue
        lo, hi = int(np.nanargmin(values)), int(np.nanargmax(values))
        at = [", ".join(f"{p} = {_shown(result.points[i, k], result.units[p]):.4g} {display_unit(result.units[p])[0]}"
                        for k, p in enumerate(result.parameters)) for i in (lo, hi)]
        rows.append((f"{out} ({display_unit(result.units[out])[0]})", _shown(values[lo], result.units[out]), at[0],
                     _shown(values[hi], result.units[out]), at[1]))
    table = Table("Outputs over the valid designs", ("output", "min", "at", "max", "at"), tuple(rows))
    summary = (f"{len(result.results)} designs ({result.design}) of {', '.join(result.parameters)} by "
               f"{result.analysis}; {result.failed} invalid (the reason is in each row's error).",
               *((f"executed: {result.executed}",) if result.executed else ()))
    figures = (FigureSpec("outputs", "Each output against each parameter", lambda: result.plot("outputs")),
               FigureSpec("scatter_matrix", "Scatter matrix of parameters and outputs", lambda: result.plot("matrix")))
    return Section("sweep", f"Sweep of {result.source}", summary=summary, tables=(table,),
                   data={k: v for k, v in result.to_dict().items() if k != "rows"}, figures=figures, result=result)


def tolerance_section(result) -> Section:
    """The report section of a tolerance study: the spread of every output, its first-order prediction, the
    sensitivities and Sobol' indices.

    Parameters
    ----------
    result : ToleranceResult
        From :func:`flexdyn.design.tolerance.tolerance`.

    Returns
    -------
    Section
    """
    stats_rows = []
    for out in result.outputs:
        unit, s = result.units[out], result.stats[out]
        stats_rows.append((f"{out} ({display_unit(unit)[0]})", *(_shown(v, unit) for v in (
            result.nominal[out], s["mean"], s["std"], result.linear_std[out], result.sampling_error(out),
            s["p05"], s["p95"]))))
    stats = Table(f"Monte-Carlo ({result.samples.shape[0]} designs) against the first order",
                  ("output", "nominal", "mean", "std", "std, first order", "sampling error of std", "p05", "p95"),
                  tuple(stats_rows))
    sens_rows = []
    for out in result.outputs:
        for p in result.parameters:
            sobol = (result.sobol or {}).get(out, {}).get(p)
            sens_rows.append((out, p, result.sensitivity[out][p], result.sensitivity[out][p] * result.sigmas[p],
                              sobol["S1"] if sobol else "-", sobol["ST"] if sobol else "-"))
    sens = Table("Sensitivities (SI) and Sobol' indices",
                 ("output", "parameter", "d output / d parameter", "times the std", "S1", "ST"), tuple(sens_rows),
                 notes=(f"central differences, step {result.step:g} std; Sobol' from SALib, "
                        f"{result.sobol_samples} base samples" + (f" ({result.sobol_note})" if result.sobol_note
                                                                  else ""),))
    tols = ", ".join(f"{t.name} {t.distribution} {t.width:.3g}" for t in result.tolerances)
    figures = (FigureSpec("histograms", "Monte-Carlo histograms and the first-order normal density",
                          lambda: result.plot("histograms")),
               *(FigureSpec(f"tornado_{out}", f"First-order contributions to the std of {out}",
                            lambda out=out: result.plot("tornado", out)) for out in result.outputs))
    executed = (f"executed: {result.executed}",) if result.executed else ()
    return Section("tolerance", f"Tolerances of {result.source}", summary=(f"tolerances (SI): {tols}", *executed),
                   tables=(stats, sens), data=result.to_dict(), figures=figures, result=result)


def _with_unit(value: float | None, unit: str) -> str:
    if value is None:
        return "-"
    shown, factor = display_unit(unit)
    number = f"{float(value) * factor:.6g}"
    return number if shown == "1" else f"{number} {shown}"


def _verdict(holds: bool | None) -> str:
    return "-" if holds is None else "holds" if holds else "FAILS"


def optimize_section(result) -> Section:
    """The report section of an optimisation: the optimum against its bounds, the outputs and constraints by PRB
    and by the FE verification, and the history.

    Parameters
    ----------
    result : OptimizeResult
        From :func:`flexdyn.design.optimize.optimize`.

    Returns
    -------
    Section
    """
    from .outputs import OUTPUTS

    span = [(v, float(x)) for v, x in zip(result.variables, result.values, strict=True)]
    optimum = Table("The optimum", ("variable", "value", "lower bound", "upper bound", "start"), tuple(
        (v.name, _with_unit(x, v.unit), _with_unit(v.lower, v.unit), _with_unit(v.upper, v.unit),
         _with_unit(v.start, v.unit)) for v, x in span))
    fe = (result.fem or {}).get("outputs", {})
    outputs = Table("Outputs at the optimum", ("output", "PRB", "FE", "FE / PRB - 1"), tuple(
        (name, _with_unit(value, OUTPUTS[name].unit), _with_unit(fe.get(name), OUTPUTS[name].unit),
         f"{fe[name] / value - 1:+.2%}" if fe.get(name) is not None and value else "-")
        for name, value in result.outputs.items()))
    fe_checks = {c["constraint"]: c for c in (result.fem or {}).get("constraints", [])}
    checks = Table("Constraints", ("constraint", "limit", "PRB", "PRB holds", "FE", "FE holds"), tuple(
        (c["constraint"], _with_unit(c["limit"], OUTPUTS[c["output"]].unit),
         _with_unit(c["value"], OUTPUTS[c["output"]].unit), _verdict(c["holds"]),
         _with_unit(fe_checks.get(c["constraint"], {}).get("value"), OUTPUTS[c["output"]].unit),
         _verdict(fe_checks.get(c["constraint"], {}).get("holds"))) for c in result.checks(result.outputs)))
    summary = (f"{result.objective} over {', '.join(v.name for v in result.variables)}: "
               f"{len(result.history['objective']) - 1} iterations, {result.evaluations} PRB evaluations; "
               f"SLSQP: {result.message}" + ("" if result.success else " (not a converged optimum)"),
               *(f"warning: {w}" for w in result.warnings))
    figures = (FigureSpec("history", "The objective and each constraint's margin per iteration", result.plot),)
    tables = (optimum, outputs) + ((checks,) if result.constraints else ())
    return Section("optimize", f"Optimisation of {result.objective.output}", summary=summary, tables=tables,
                   data=result.to_dict(), figures=figures, assumptions=tuple(result.assumptions), result=result)
