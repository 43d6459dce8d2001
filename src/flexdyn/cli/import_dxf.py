"""``flexdyn import``: a mechanism description from a DXF drawing, its notch hinges recognised.

Example::

    flexdyn import lever.dxf --thickness 10mm --material "AISI 1045" --ground -20,0 --out lever.toml

(The module cannot be called ``import.py``; it registers the command ``import``.)
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import typer
from rich.markup import escape
from rich.table import Table

from ..errors import InputError
from ..outputs import check_file, output_file
from ..units import to_si
from ._common import console, print_json
from ._stages import stage_clock

__all__ = ["import_drawing", "register"]

_OPTIONS = {"units": "--units", "ground": "--ground"}


def _point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.replace(" ", "").split(","))
    except ValueError:
        raise InputError(f"--ground '{text}': give a point as X,Y in the drawing's unit (e.g. --ground -20,0)",
                         parameter="ground") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InputError(f"--ground '{text}': the coordinates must be finite numbers", parameter="ground")
    return x, y


def _thickness(text: str) -> float:
    value = float(to_si(text, "m", name="--thickness"))
    try:
        bare = float(text)
    except ValueError:
        bare = None
    if bare is not None and bare > 1:
        raise InputError(f"--thickness {text} means {bare:g} m (a bare number is metres): write the unit, e.g. "
                         f"--thickness {text}mm", parameter="thickness")
    if not value > 0:
        raise InputError(f"--thickness {text}: must be > 0", parameter="thickness")
    return value


def _targets(out: Path, figure: bool) -> list[Path]:
    """The files to write (the description, and its figure's SVG and PNG), each checked and claimed before the
    work: one flexdyn did not write is never replaced."""
    if out.is_dir():
        raise InputError(f"--out {out}: is a folder; give the description file to write (e.g. mech.toml)",
                         parameter="out")
    if out.suffix.lower() != ".toml":
        raise InputError(f"--out {out}: flexdyn import writes a TOML description, whose name ends in .toml "
                         f"({out.suffix or 'no suffix'} given): name it {out.with_suffix('.toml').name}",
                         parameter="out")
    stem = out.with_name(f"{out.stem}-hinges")
    targets = [out, *([stem.with_name(f"{stem.name}.svg"), stem.with_name(f"{stem.name}.png")] if figure else [])]
    for target in targets:
        check_file(target, "--out")
    return targets


def _write(targets: list[Path], text: str, figure) -> None:
    """Each file in one step (a temporary file beside it, then a rename): complete or as it was, also when killed."""
    with output_file(targets[0], "toml", "--out") as part:
        part.write_text(text, encoding="utf-8")
    if figure is not None:
        from ..report.figures import render

        for target, data, kind in zip(targets[1:], render(figure, dpi=130), ("svg", "png"), strict=True):
            with output_file(target, kind, "--out") as part:
                part.write_bytes(data)


def _print(result, written: list[Path]) -> None:
    mech, unit, scale = result.mechanism, result.drawing.unit, result.drawing.scale
    table = Table("hinge", "type", "dimensions (mm)", f"at ({unit})", "axis (deg)", "between",
                  title=f"Hinges recognised in {escape(result.drawing.source)}")
    for hinge, neck in zip(mech.hinges, result.necks, strict=True):
        dims = ", ".join(f"{k} {v * 1e3:.6g}" for k, v in neck.params.items())
        table.add_row(hinge.name, neck.type, dims, f"({neck.at[0] / scale:.6g}, {neck.at[1] / scale:.6g})",
                      f"{math.degrees(neck.axis) + 0.0:.6g}", " - ".join(hinge.between))
    console.print(table)
    bodies = Table("body", "fixed", "mass (g)", "area (mm^2)", title="Bodies (the material between the hinges)")
    for body in mech.bodies:
        bodies.add_row(body.name, "yes" if body.fixed else "", f"{body.mass * 1e3:.6g}",
                       f"{body.mass / mech.material.rho / mech.thickness * 1e6:.6g}")
    console.print(bodies)
    for note in result.notes:
        if not note.startswith("warning: "):  # printed on standard error already
            console.print(f"note: {escape(note)}")
    console.print(f"unit {unit} ({result.drawing.unit_source}); wrote {', '.join(str(p) for p in written)}")


def import_drawing(
    drawing: Path = typer.Argument(..., help="The DXF drawing of the part's outline."),
    thickness: str = typer.Option(..., "--thickness", help="Plate thickness with its unit ('10mm')."),
    material: str = typer.Option(..., "--material", help="Material preset ('AISI 1045'; flexdyn check lists "
                                 "the presets in docs/mechanism.md)."),
    out: Path = typer.Option(..., "--out", help="The description to write (NAME.toml; missing folders are made)."),
    ground: list[str] = typer.Option(None, "--ground", help="X,Y in the drawing's unit: the body containing the "
                                     "point is fixed; repeat for several (default: the layer 'ground', else "
                                     "the largest body)."),
    layer: str | None = typer.Option(None, "--layer", help="Read the outline from this layer only."),
    units: str | None = typer.Option(None, "--units", help="The drawing's unit (mm, in, ...), overriding "
                                     "$INSUNITS."),
    tolerance: float | None = typer.Option(None, "--tolerance", help="Length tolerance in the drawing's unit "
                                           "(joining curve ends, equal radii; default 1e-6 of its diagonal)."),
    name: str | None = typer.Option(None, "--name", help="The mechanism's name (default: the file's stem)."),
    figure: bool = typer.Option(True, "--figure/--no-figure", help="Write OUT-hinges.svg/.png: the hinges "
                                "drawn over the outline."),
    json_output: bool = typer.Option(False, "--json", help="Print the hinges and bodies as JSON (SI units)."),
) -> None:
    """A mechanism description from a DXF drawing: notch hinges recognised, bodies cut between them."""
    written = _targets(out, figure)
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"--tolerance {tolerance:g}: must be a positive length in the drawing's unit",
                         parameter="tolerance")
    with stage_clock(json_output) as clock:
        clock(f"read {drawing.name}, recognise its hinges and bodies")
        from ..cad.importer import import_dxf  # ezdxf and shapely: part of the first stage, not before it

        result = import_dxf(drawing, thickness=_thickness(thickness), material=material,
                            ground=[_point(g) for g in ground or []], layer=layer, units=units,
                            tolerance=tolerance, name=name, options=_OPTIONS)
        for note in result.notes:
            if note.startswith("warning: "):  # a unit given against the drawing's: said, also with --json
                print(note, file=sys.stderr)
        drawn = None
        if figure:
            clock("figure: the hinges over the outline")
            drawn = result.plot()
        clock("description and figure files" if figure else "description file")
        _write(written, result.text, drawn)
    if json_output:
        print_json({**result.to_dict(), "written": [str(p) for p in written]})
        return
    _print(result, written)


def register(app: typer.Typer) -> None:
    """Add ``flexdyn import`` to the app."""
    app.command("import")(import_drawing)
