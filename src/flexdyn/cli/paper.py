"""``flexdyn paper``: the seed paper's whole study, reproduced, corrected and explained."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.text import Text

from ._common import console, print_json

__all__ = ["register"]


def _print_report(report, out: Path | None = None) -> None:
    """The lumped reproduction's sections as tables on the terminal."""
    from rich.table import Table as RichTable

    from ..paper import CITATION

    console.print(f"[bold]The seed paper reproduced[/bold]: {escape(CITATION)}", markup=True)
    for section in report.sections:
        console.rule(Text(section.title, style="bold"))
        for line in section.summary:
            console.print(f"  {line}")
        for table in section.tables:
            rich_table = RichTable(title=table.title, show_lines=len(table.columns) > 3)
            for column in table.columns:
                rich_table.add_column(column, overflow="fold")
            for row in table.cells():
                rich_table.add_row(*row)
            console.print(rich_table)
            for note in table.notes:
                console.print(f"  note: {note}")
        if section.assumptions:
            console.print("  assumptions:")
            for line in section.assumptions:
                console.print(f"    - {line}")
    if out is not None:
        console.print(f"figures, report.md and paper.json written to {out}/")


def _print_study(study, out: Path) -> None:
    _print_report(study.paper)
    console.rule(Text("The whole study: drawn lever, PRB and FE, emulated experiment, Table 5 redone", style="bold"))
    for line in study.summary():
        console.print(f"  {line}")
    console.print(f"report: {out / 'report.html'} (self-contained HTML), with results.json, figures/, "
                  f"the lumped figures, report.md and paper.json; {study.seconds:.0f} s")


def register(app: typer.Typer) -> None:
    @app.command()
    def paper(
        out: Annotated[Path, typer.Option("--out", help="Folder for the HTML report, its JSON and figures.")
                       ] = Path("paper-report"),
        as_json: Annotated[bool, typer.Option("--json", help="Print the results as JSON (SI units).")] = False,
        lumped_only: Annotated[bool, typer.Option(
            "--lumped-only", help="Only the lumped reproduction with its errata (a few seconds; no FE).")] = False,
        png: Annotated[bool, typer.Option(
            "--png", help="Also write every figure as PNG beside its SVG (a second rendering of each, about 2 s; "
            "the HTML embeds the SVG).")] = False,
    ) -> None:
        """Reproduce the seed paper (Nguyen et al. 2020): lumped model with errata, drawn lever by PRB and FE,
        emulated damping test, Table 5 redone; an HTML report in --out.

        JSON keys: hinge_stiffness (N m/rad), K_eq (N m/rad), J_eq (kg m^2), omega_n (rad/s), f_n (Hz),
        c_c (N m s/rad), cases (zeta, c, omega_d, f_d, ...), one object per further lumped section
        (accelerometer, table5, responses, errata), and `study` (lever, loaded_lever, accelerometer,
        experiment, lumped_dynamics, versions) unless --lumped-only.
        """
        from ..outputs import output_folder
        from ._stages import stage_clock

        if lumped_only:
            from ..paper import LUMPED_KEYS, reproduce

            # the folder first: a bad --out fails before any work
            with output_folder(out, "--out") as staging, stage_clock(as_json) as clock:
                clock("lumped reproduction")
                report = reproduce(LUMPED_KEYS, progress=clock)
                clock("figures, report.md and paper.json")
                report.write(staging, png=png)
            if as_json:
                print_json(report.to_json())
            else:
                _print_report(report, out)
            return

        from ..paper import paper_study

        with output_folder(out, "--out") as staging, stage_clock(as_json) as clock:
            study = paper_study(staging, progress=clock, png=png)
        if as_json:
            data = study.paper.to_json()
            data["study"] = {key: value for key, value in study.data.items() if key != "paper"}
            print_json(data)
        else:
            _print_study(study, out)
