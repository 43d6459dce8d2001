"""``flexdyn report``: the self-contained HTML report of a mechanism (figures embedded) and the JSON of it all."""

from __future__ import annotations

from pathlib import Path

import typer

from ._common import console, print_json, set_option
from ._stages import stage_clock

__all__ = ["register", "report"]


def report(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    out: Path = typer.Option(..., "--out", help="Folder for report.html, results.json and figures/."),
    measured: list[str] = typer.Option(None, "--measured", help="Measured free-decay record; repeat for "
                                       "several."),
    zeta: list[float] = typer.Option(None, "--zeta", help="Damping ratio of a free decay; repeat for "
                                     "several (default: measured, else the file's modal ratio)."),
    coarse_step: float = typer.Option(None, "--coarse-step", help="Also integrate with fixed-step Newmark "
                                      "at this step, s, to show its phase error."),
    duration: float = typer.Option(None, "--duration", help="Length of the free decay, s."),
    output: str = typer.Option(None, "--output", help="Port the free decay is read at."),
    no_fem: bool = typer.Option(False, "--no-fem", help="Skip the FE model."),
    fem_3d: bool = typer.Option(False, "--fem-3d", help="Also run the FE model as a 3D solid (slow)."),
    elements_across_neck: float = typer.Option(None, "--elements-across-neck",
                                               help="FE mesh density in the hinge necks."),
    json_output: bool = typer.Option(False, "--json", help="Print the written files and the summary as "
                                     "JSON."),
    mode: int = typer.Option(None, "--mode", help="PRB mode (1-based) the free decay releases (default: "
                             "the one that dominates the output, smallest effective mass there)."),
    hinge_model: str = typer.Option(None, "--hinge-model", help="fe-plane-stress, fe-plane-strain or fe-3d: "
                                    "also the PRB with each hinge's compliance from its FE model (default: the "
                                    "file's, when it is one of them)."),
    png: bool = typer.Option(False, "--png", help="Also write every figure as PNG beside its SVG (a second "
                             "rendering of each; the page embeds the SVG)."),
    set_: list[str] = set_option(),
) -> None:
    """Write an HTML report comparing every method on a mechanism, with figures, tables and assumptions."""
    from ..outputs import output_folder
    from ..report import write_mechanism_report
    from .compare import run_comparison
    from .fem import check_out_folder

    check_out_folder(out)

    with stage_clock(json_output) as clock:
        result = run_comparison(file, measured, zeta=zeta, coarse_step=coarse_step, duration=duration,
                                output=output, fem=not no_fem, fem_3d=fem_3d,
                                elements_across_neck=elements_across_neck, progress=clock, mode=mode,
                                hinge_model=hinge_model, overrides=set_)
        with output_folder(out, "--out") as staging:
            write_mechanism_report(result, staging, progress=clock, png=png)  # a stage per figure, then the files
            files = sorted(str(p.relative_to(staging)) for p in staging.rglob("*") if p.is_file())
    html = Path(out) / "report.html"
    if json_output:
        print_json({"report": str(html), "files": [str(Path(out) / f) for f in files],
                    "modes": result.modes.rows(), "skipped": result.skipped})
    else:
        console.print(f"wrote {html} and {len(files) - 1} more files "
                      f"(results.json, figures/); open the HTML in any browser, no network needed")


def register(app: typer.Typer) -> None:
    """Add ``flexdyn report`` to the app."""
    app.command()(report)
