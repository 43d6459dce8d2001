"""``flexdyn sweep``: the outputs of every design of a design space, on dask.distributed.

Parse the options, one call of :func:`flexdyn.design.sweep.sweep`, render the rows.
"""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from ..errors import InputError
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

__all__ = ["register", "sweep"]


def _options(safety_factor: float, force: str, elements_across_neck: float | None, analysis: str) -> dict:
    options = {"safety_factor": safety_factor, "force": force_value(force)}
    if elements_across_neck is not None:
        if analysis != "fem":
            raise InputError("--elements-across-neck: only with --analysis fem")
        options["elements_across_neck"] = elements_across_neck
    return options


def _print(result) -> None:
    from rich.table import Table

    from ..design.plots import display_unit

    data = result.to_dict()
    console.print(f"{data['source']}: {data['designs']} designs ({data['design']}, {data['analysis']}), "
                  f"{data['failed']} invalid; {data['computed']} computed, {data['reused']} from an earlier run, "
                  f"{data['wall_time']:.3g} s")
    console.print(f"executed {data['executed']}")
    table = Table(show_edge=False)
    columns = [*result.parameters, *result.outputs]
    for name in columns:
        table.add_column(f"{name} ({display_unit(result.units[name])[0]})", justify="right")
    table.add_column("error")
    for row in data["rows"][:20]:
        values = {**row["parameters"], **row["outputs"]}
        cells = [format_number(values[n] * display_unit(result.units[n])[1], ".5g") if n in values else "-"
                 for n in columns]
        table.add_row(*cells, (row["error"] or "").split("\n")[0][:80])
    console.print(table)
    if len(data["rows"]) > 20:
        console.print(f"... {len(data['rows']) - 20} more designs (see --out or --json)")
    if data["files"]:
        console.print(f"wrote {len(data['files'])} files to {Path(data['files'][0]).parent}")


def sweep(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    vary: list[str] = typer.Option(..., "--vary", help="NAME=LOW:HIGH[:COUNT], e.g. 't=0.4 mm:0.8 mm:5' "
                                   "(a parameter or a dotted entry path); repeat for more."),
    design: str = typer.Option("grid", "--design", help="grid (every COUNT combination), lhs or sobol."),
    samples: int = typer.Option(None, "--samples", help="Designs of lhs and sobol."),
    seed: int = typer.Option(0, "--seed", help="Seed of lhs and sobol."),
    analysis: str = typer.Option("prb", "--analysis", help="prb or fem (plane stress)."),
    outputs: str = outputs_option(),
    set_: list[str] = set_option(),
    hinge_model: str = hinge_model_option(),
    safety_factor: float = safety_factor_option(),
    force: str = force_option(),
    elements_across_neck: float = typer.Option(None, "--elements-across-neck", help="FE mesh (default 4)."),
    scheduler: str = scheduler_option(),
    workers: int = workers_option(),
    chunk: int = chunk_option(),
    out: Path = typer.Option(None, "--out", help="Folder: rows.parquet, rows.csv, sweep.json, figures; a rerun "
                             "with the same arguments computes only the missing designs."),
    json_output: bool = typer.Option(False, "--json", help="Print machine-readable results (SI units)."),
) -> None:
    """Sweep a design space: one row per design with its parameters, its outputs or why it is invalid."""
    from ..design.sweep import sweep as run
    from ..mechanism import resolve

    check_chunk(chunk)
    options = _options(safety_factor, force, elements_across_neck, analysis)
    loaded.append(str(resolve(file)))
    with quiet_interrupt(), progress_bar(not json_output and sys.stderr.isatty()) as update:
        result = run(file, vary, design=design, samples=samples, seed=seed, analysis=analysis, outputs=outputs,
                     fixed=parse_set(set_), options=options, hinge_model=hinge_model, out=out,
                     scheduler=scheduler, workers=workers, chunk=chunk, progress=update)
    if json_output:
        print_json(result.to_dict())
        return
    _print(result)


def register(app: typer.Typer) -> None:
    """Add ``flexdyn sweep`` to the app."""
    app.command()(sweep)
