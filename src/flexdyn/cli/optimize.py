"""``flexdyn optimize``: constrained design optimisation on the PRB model, the optimum verified by FE.

Parse the options -> :func:`flexdyn.design.optimize.optimize` -> print its lines (and draw its history with
``--out``), or its ``to_dict()`` with ``--json``.
"""

from __future__ import annotations

from pathlib import Path

import typer

from ..outputs import check_target
from ._common import console, loaded, parse_set, print_json, set_option
from ._design import force_option, force_value, hinge_model_option, safety_factor_option
from ._stages import stage_clock

__all__ = ["optimize", "register"]


def _write(out: Path, result, data: dict) -> list[str]:
    """The report section (report.md), its history figure and optimize.json in the folder ``out``; the paths."""
    from ..design.report import optimize_section
    from ..outputs import output_folder, write_json
    from ..report.figures import save_figure

    section = optimize_section(result)
    files = []
    with output_folder(out, "--out") as staging:
        for spec in section.figures:
            save_figure(spec.draw(), staging / spec.name)
            files += [f"{spec.name}.png", f"{spec.name}.svg"]
        (staging / "report.md").write_text(section.to_markdown() + "\n")
        write_json(staging / "optimize.json", data)
    return [str(Path(out) / f) for f in (*files, "report.md", "optimize.json")]


def optimize(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    vary: list[str] = typer.Option(..., "--vary", help="A design variable with its bounds, 't=0.3 mm:1 mm'; "
                                   "repeat."),
    objective: str = typer.Option(..., "--objective", help="'max OUTPUT' or 'min OUTPUT', e.g. 'max f1' (outputs: "
                                  "f1..f6, amplification, stroke, stroke_angle, max_stress, K_eq, J_eq)."),
    constraint: list[str] = typer.Option(None, "--constraint", help="'OUTPUT >= LIMIT' or 'OUTPUT <= LIMIT' with "
                                         "units ('stroke_angle >= 1 deg', 'max_stress <= 0.5 yield'); repeat."),
    hinge_model: str = hinge_model_option(),
    safety_factor: float = safety_factor_option(),
    force: str = force_option(),
    no_fem: bool = typer.Option(False, "--no-fem", help="Skip the FE verification of the optimum."),
    elements_across_neck: float = typer.Option(4.0, "--elements-across-neck", help="FE verification: elements "
                                               "across each neck."),
    sets: list[str] = set_option(),
    json_output: bool = typer.Option(False, "--json", help="Print machine-readable results (SI units)."),
    out: Path = typer.Option(None, "--out", help="Folder: report.md, the history figure, optimize.json."),
) -> None:
    """Constrained optimisation (SLSQP on the PRB model), the optimum verified by plane-stress FE."""
    from ..mechanism import resolve

    check_target(out, "--out")
    force_value(force)                                  # a bad --force is refused before the file is loaded
    loaded.append(str(resolve(file)))
    fem = False if no_fem else {"elements_across_neck": elements_across_neck}
    with stage_clock(json_output) as clock:
        clock(f"load {file}")
        from ..design._spec import template_of  # scipy and pint: when the command runs, in its first stage
        from ..design.optimize import optimize as run

        tpl = template_of(file, hinge_model)
        result = run(tpl, vary, objective, constraint or [], hinge_model=hinge_model, fixed=parse_set(sets),
                     fem=fem, safety_factor=safety_factor, force=force_value(force), progress=clock)
        data = result.to_dict()
        if out is not None:
            clock("report, figure and files")
            data["files"] = _write(out, result, data)
    if json_output:
        print_json(data)
        return
    for line in result.lines():
        console.print(line)
    if out is not None:
        console.print(f"wrote {len(data['files'])} files to {out}")


def register(app: typer.Typer) -> None:
    """Add ``flexdyn optimize`` to the app."""
    app.command()(optimize)
