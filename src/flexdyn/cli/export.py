"""``flexdyn export``: a description as DXF (cut outline, wire EDM), SVG, STEP (the plate) or a CalculiX deck.

Example::

    flexdyn export lever-1-3 --format dxf --out lever.dxf
    flexdyn export lever-1-3 --format step --out lever.step
    flexdyn export lever-1-3 --format inp --out lever.inp --idealization 3d
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path

import typer

from ..errors import InputError
from ..outputs import check_file, output_file
from ._common import console, load_mechanism, print_json, set_option
from ._stages import stage_clock

__all__ = ["export", "register"]


class Format(StrEnum):
    dxf = "dxf"
    svg = "svg"
    step = "step"
    inp = "inp"


class Units(StrEnum):
    mm = "mm"
    m = "m"
    inch = "in"
    um = "um"
    cm = "cm"


#: What each format's stage computes, as the progress names it.
_WHAT = {Format.dxf: "DXF outline (ezdxf)", Format.svg: "SVG outline", Format.step: "STEP plate (gmsh/OpenCASCADE)",
         Format.inp: "CalculiX deck (mesh)"}


def export(
    file: str = typer.Argument(..., help="Mechanism description (TOML) or a shipped example name."),
    format: Format | None = typer.Option(None, "--format", help="dxf (cut outline, true arcs, layers for bodies, "
                                         "hinges, ports), svg, step (the plate, OpenCASCADE), inp (CalculiX deck, "
                                         "modal); default: the one --out's suffix names."),
    out: Path = typer.Option(..., "--out", help="The file to write; its suffix is the format's (.dxf, .svg, "
                             ".step or .stp, .inp). Missing folders are made."),
    units: Units = typer.Option(Units.mm, "--units", help="Drawing unit of the DXF."),
    idealization: str = typer.Option("plane-stress", "--idealization", help="inp: plane-stress, plane-strain "
                                     "or 3d."),
    modes: int = typer.Option(6, "--modes", min=1, help="inp: modes the deck asks for."),
    elements_across_neck: float = typer.Option(4.0, "--elements-across-neck", help="inp: elements across the "
                                               "thinnest section of each neck."),
    json_output: bool = typer.Option(False, "--json", help="Print what was written as JSON."),
    set_: list[str] = set_option(),
) -> None:
    """Write a description as DXF, SVG, STEP or a CalculiX input deck."""
    if idealization not in ("plane-stress", "plane-strain", "3d"):
        raise InputError(f"--idealization {idealization}: must be plane-stress, plane-strain or 3d",
                         parameter="idealization")
    with stage_clock(json_output) as clock:
        clock(f"load {file}")
        from ..cad.export import FORMATS, dropped, format_for  # shapely and the writers: part of the first stage
        from ..cad.export import export as write

        check_file(out, "--out")  # before the work: a file flexdyn did not write is never replaced
        format = Format(format_for(out, None if format is None else format.value, "--out"))
        options = {"idealization": idealization, "n_modes": modes, "elements_across_neck": elements_across_neck} \
            if format is Format.inp else {}
        mech = load_mechanism(file, overrides=set_)
        clock(f"{_WHAT[format]} of {file}")
        with output_file(out, format.value, "--out") as part:  # all or nothing, also when killed
            write(mech, format.value, part, units=units.value, **options)
    notes = [f"not in the {format.value.upper()}: {line}" for line in dropped(mech, format.value)]
    if json_output:
        print_json({"file": str(out), "format": format.value, "what": FORMATS[format.value], "notes": notes})
        return
    console.print(f"wrote {out}: {FORMATS[format.value]}", markup=False)
    for note in notes:
        console.print(f"note: {note}", markup=False)


def register(app: typer.Typer) -> None:
    """Add ``flexdyn export`` to the app."""
    app.command("export")(export)
