"""``flexdyn tolerance``: the spread of the outputs under manufacturing tolerances.

Parse the options, one call of :func:`flexdyn.design.tolerance.tolerance`, render the statistics.
"""

from __future__ import annotations

import sys
from pathlib import Path

import typer
from rich.markup import escape

from ..units import format_number
from ._common import console, loaded, parse_set, print_json, set_option
from ._design import (
    check_chunk,
    chunk_option,
    force_option,
    force_value,
    hinge_model_option,
    outputs_option,
    progress_bar,
    quiet_interrupt,
    safety_factor_option,
    scheduler_option,
    workers_option,
)

__all__ = ["register", "tolerance"]


def _tolerances(data: dict, units: dict, texts: list[str]) -> list[str]:
    """What each tolerance was read as (a normal std or a uniform half-width), and what a bare ± means."""
    from ..design.plots import display_unit

    lines = []
    for name, t in data["parameters"].items():
        unit, factor = display_unit(units[name])
        shown = "" if unit in ("", "1") else f" {unit}"
        nominal, width, std = (format_number(v * factor, ".4g") + shown for v in (t["nominal"], t["width"], t["std"]))
        lines.append(f"{name}: normal about {nominal}, std {width}" if t["distribution"] == "normal" else
                     f"{name}: uniform on {nominal} ± {width} (std {std})")
    if any(("±" in x or "+-" in x or "+/-" in x) and "uniform" not in x.lower() for x in texts):
        lines.append("a ± outside uniform(...) is read as a normal std; a drawing's ± limits are "
                     "NAME=uniform(±HALF), or a std of a third of them for a process within ±3 std")
    return lines


def _print(result, texts: list[str]) -> None:
    from rich.table import Table

    from ..design.plots import display_unit

    data = result.to_dict()
    console.print(f"{data['source']}: {_designs(data)}; {data['failed']} of the Monte-Carlo designs invalid; "
                  f"{data['wall_time']:.3g} s")
    console.print(escape("tolerances: " + "; ".join(_tolerances(data, result.units, texts))))
    console.print(f"executed {data['executed']}")
    if data["first_error"]:
        console.print(f"the first invalid design: {escape(data['first_error'])}")
    table = Table(title="Outputs", show_edge=False)
    for column in ("output", "nominal", "mean", "std", "std, first order", "sampling error of std", "p05",
                   "p95"):
        table.add_column(column, justify="right")
    for out, stats in data["outputs"].items():
        unit, factor = display_unit(result.units[out])
        cells = [data["nominal"][out], stats["mean"], stats["std"], data["linear_std"][out],
                 data["sampling_error"][out], stats["p05"], stats["p95"]]
        table.add_row(f"{out} ({unit})", *(format_number(v * factor, ".5g") for v in cells))
    console.print(table)
    sens = Table(title=f"First-order sensitivities (central differences, step {data['step']:g} std)",
                 show_edge=False)
    sens.add_column("output")
    for name in result.parameters:
        sens.add_column(f"d/d {name} (per {display_unit(result.units[name])[0]})", justify="right")
        if data["sobol"]:
            sens.add_column(f"S1 / ST {name}", justify="right")
    for out in result.outputs:
        unit, factor = display_unit(result.units[out])
        cells = []
        for name in result.parameters:
            per = display_unit(result.units[name])[1]
            cells.append(format_number(data["sensitivity"][out][name] * factor / per, ".4g") + f" {unit}")
            if data["sobol"]:
                s = data["sobol"][out][name]
                cells.append(f"{s['S1']:.3f} / {s['ST']:.3f}")
        sens.add_row(out, *cells)
    console.print(sens)
    if data["sobol_note"]:
        note = data["sobol_note"].replace("(sobol_samples=0)", "(--sobol-samples 0)")  # the option's own name
        console.print(f"Sobol' indices: {escape(note)}")
    if data["files"]:
        console.print(f"wrote {len(data['files'])} files to {Path(data['files'][0]).parent}")


def _designs(data: dict) -> str:
    """Every design the study ran, by purpose, and how to leave the Sobol' ones out."""
    counts, d = data["designs"], len(data["parameters"])
    sobol = (f"{counts['sobol']} Sobol' ({data['sobol_samples']} base samples x (D + 2) = {d + 2}, for the "
             "first-order and total indices; --sobol-samples 0 leaves them out)" if counts["sobol"] else
             "no Sobol' designs (--sobol-samples 0)")
    return (f"{counts['total']} designs ({data['analysis']}): 1 nominal, {counts['differences']} central differences, "
            f"{counts['monte_carlo']} Monte-Carlo, {sobol}")


def tolerance(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    tol: list[str] = typer.Option(..., "--tol", help="NAME=STD (normal, e.g. 't=10 um') or "
                                  "NAME=uniform(+-HALF); repeat for more."),
    samples: int = typer.Option(1000, "--samples", help="Monte-Carlo designs."),
    sobol_samples: int = typer.Option(256, "--sobol-samples", help="SALib base samples, a power of 2; N (D + 2) "
                                      "designs besides the Monte-Carlo ones (0: no Sobol' indices, none of them)."),
    step: float = typer.Option(0.1, "--step", help="Central-difference step, a fraction of the std."),
    seed: int = typer.Option(0, "--seed", help="Seed of the samples."),
    analysis: str = typer.Option("prb", "--analysis", help="prb or fem (plane stress)."),
    outputs: str = outputs_option(),
    set_: list[str] = set_option(),
    hinge_model: str = hinge_model_option(),
    safety_factor: float = safety_factor_option(),
    force: str = force_option(),
    scheduler: str = scheduler_option(),
    workers: int = workers_option(),
    chunk: int = chunk_option(),
    out: Path = typer.Option(None, "--out", help="Folder: the Monte-Carlo designs (rows.parquet, rows.csv), "
                             "tolerance.json, histograms and tornado charts."),
    json_output: bool = typer.Option(False, "--json", help="Print machine-readable results (SI units)."),
) -> None:
    """Manufacturing tolerances: Monte-Carlo spread, first-order sensitivities and Sobol' indices."""
    from ..design.tolerance import tolerance as run
    from ..mechanism import resolve

    check_chunk(chunk)
    loaded.append(str(resolve(file)))
    with quiet_interrupt(), progress_bar(not json_output and sys.stderr.isatty()) as update:
        result = run(file, tol, samples=samples, outputs=outputs, analysis=analysis, sobol_samples=sobol_samples,
                     step=step, seed=seed, fixed=parse_set(set_),
                     options={"safety_factor": safety_factor, "force": force_value(force)}, hinge_model=hinge_model,
                     out=out, scheduler=scheduler, workers=workers, chunk=chunk, progress=update)
    if json_output:
        print_json(result.to_dict())
        return
    _print(result, list(tol))


def register(app: typer.Typer) -> None:
    """Add ``flexdyn tolerance`` to the app."""
    app.command()(tolerance)
