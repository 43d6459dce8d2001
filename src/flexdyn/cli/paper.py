"""``flexdyn paper``: the seed paper reproduced, corrected and explained."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._common import console, print_json

__all__ = ["register"]


def _print_report(report, out: Path) -> None:
    from rich.table import Table as RichTable

    from ..paper import CITATION

    console.print(f"[bold]The seed paper reproduced[/bold]: {CITATION}")
    for section in report.sections:
        console.rule(f"[bold]{section.title}")
        for line in section.summary:
            console.print(f"  {line}")
        for table in section.tables:
            rich_table = RichTable(title=table.title, show_lines=len(table.columns) > 3)
            for column in table.columns:
                rich_table.add_column(column, overflow="fold")
            for row in table.rows:
                rich_table.add_row(*row)
            console.print(rich_table)
            for note in table.notes:
                console.print(f"  note: {note}")
        if section.assumptions:
            console.print("  assumptions:")
            for line in section.assumptions:
                console.print(f"    - {line}")
    console.print(f"figures, report.md and paper.json written to {out}/")


def register(app: typer.Typer) -> None:
    @app.command()
    def paper(
        out: Annotated[Path, typer.Option("--out", help="Folder for the figures (PNG, SVG), report.md and "
                                          "paper.json.")] = Path("paper-report"),
        as_json: Annotated[bool, typer.Option("--json", help="Print the results as JSON (SI units).")
                           ] = False,
    ) -> None:
        """Reproduce the seed paper (Nguyen et al. 2020) at the lumped level, with its errata.

        JSON keys: hinge_stiffness (N m/rad), K_eq (N m/rad), J_eq (kg m^2), omega_n (rad/s), f_n (Hz),
        c_c (N m s/rad), cases (zeta, c, omega_d, f_d, ...), and one object per further section
        (accelerometer, table5, responses, errata).
        """
        from ..outputs import output_folder
        from ..paper import reproduce

        with output_folder(out) as staging:  # entered first: a bad --out fails before any work
            report = reproduce()
            report.write(staging)
        if as_json:
            print_json(report.to_json())
        else:
            _print_report(report, out)
