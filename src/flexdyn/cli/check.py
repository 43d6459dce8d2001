"""``flexdyn check`` and ``flexdyn examples``: validate a description, list the shipped ones."""

from __future__ import annotations

import typer
from rich.markup import escape
from rich.table import Table

from ._common import console, load_mechanism, print_json, set_option
from ._stages import stage_clock

__all__ = ["check", "examples", "register"]


def _length_unit(file: str) -> tuple[str, float]:
    """The unit the description writes its coordinates in, and metres per unit (the file is valid: it loaded)."""
    import tomllib

    from ..mechanism import resolve
    from ..outputs import read_text
    from ..units import to_si

    text = read_text(resolve(file)).removeprefix("\ufeff")  # as the loader reads it (a byte-order mark is allowed)
    unit = tomllib.loads(text).get("length_unit", "mm")
    return unit, float(to_si(f"1 ({unit})", "m", name="length_unit"))


def _direction(unit_vector) -> str:
    """A unit vector's components, round-off of a zero (cos 90 deg = 6.1e-17) shown as 0.

    >>> import math
    >>> _direction((math.cos(math.pi / 2), math.sin(math.pi / 2)))
    '(0, 1)'
    """
    return "(" + ", ".join(f"{c if abs(c) > 1e-12 else 0.0:.4g}" for c in unit_vector) + ")"


def _point(xy, scale: float) -> str:
    return f"({xy[0] / scale:.4g}, {xy[1] / scale:.4g})"


def _table(title: str, *headers: str) -> Table:
    """A table whose columns after the first two (names) are numbers, right-aligned."""
    table = Table(title=title)
    for i, header in enumerate(headers):
        table.add_column(header, justify="left" if i < 2 else "right")
    return table


def _inertia(value: float) -> str:
    return "0" if value == 0 else f"{value:.4e}"


def _tables(mech, unit: str, scale: float) -> list[Table]:
    """The tables of ``check``: bodies, hinges, ports, actuators, sensors, point masses (those present)."""
    tables = []
    if mech.bodies:
        table = _table("Bodies", "body", "fixed", "mass (g)", f"centroid ({unit})", "J_G (kg m^2)")
        for b in mech.bodies:
            table.add_row(b.name, "yes" if b.fixed else "", f"{b.mass * 1e3:.4g}", _point(b.centroid, scale),
                          _inertia(b.inertia))
        tables.append(table)
    table = Table("hinge", "between", "profile", "model", "stiffness (N m/rad)", title="Hinges")
    for h in mech.hinges:
        profile = "given stiffness" if h.profile is None else h.profile.type
        given = "from the profile" if h.stiffness is None else f"{h.stiffness:.6g}"
        table.add_row(h.name, " - ".join(h.between) if h.between else "(lumped)", profile, h.model, given)
    tables.append(table)
    if mech.ports:
        table = _table("Ports", "port", "body", f"at ({unit})", "direction")
        for p in mech.ports:
            table.add_row(p.name, p.body, _point(p.at, scale), _direction(p.direction))
        tables.append(table)
    if mech.actuators:
        table = _table("Actuators (spring and damper from ground to the port, along its direction)", "actuator",
                       "port", "stiffness (N/um)", "moving mass (g)", "damping (N s/m)")
        for a in mech.actuators:
            table.add_row(a.name, a.port, f"{a.stiffness * 1e-6:.4g}", f"{a.moving_mass * 1e3:.4g}",
                          f"{a.damping:.4g}")
        tables.append(table)
    if mech.sensors:
        table = _table("Sensors (a point mass at the port)", "sensor", "port", "mass (g)")
        for s in mech.sensors:
            table.add_row(s.name, s.port, f"{s.mass * 1e3:.4g}")
        tables.append(table)
    if mech.point_masses:
        table = _table("Point masses", "point mass", "body", "mass (g)", "inertia (kg m^2)", f"at ({unit})")
        for m in mech.point_masses:
            table.add_row(m.name, m.body, f"{m.mass * 1e3:.4g}", _inertia(m.inertia), _point(m.at, scale))
        tables.append(table)
    return tables


def check(
    file: str = typer.Argument(..., help="Mechanism description (TOML) or a shipped example name."),
    json: bool = typer.Option(False, "--json", help="Print the summary as JSON (SI units)."),
    set_: list[str] = set_option(),
) -> None:
    """Validate a description and summarise it: bodies, hinges, ports, actuators, sensors, masses, mobility."""
    with stage_clock(json) as clock:
        clock(f"load and validate {file}")
        mech = load_mechanism(file, overrides=set_) if set_ else load_mechanism(file)
        from ..mechanism import summary

        clock("summary")
        data = summary(mech)
    if json:
        print_json(data)
        return
    unit, scale = _length_unit(file)
    console.print(f"[bold]{escape(mech.name)}[/] ({escape(mech.source)}): valid", markup=True)
    console.print(f"material {mech.material.name}, plate {mech.thickness * 1e3:g} mm, "
                  f"Grübler mobility {data['dof_grubler']}, {mech.damping.description}")
    for table in _tables(mech, unit, scale):
        console.print(table)


def examples(
    json: bool = typer.Option(False, "--json", help="Print the list as JSON (name, title, file)."),
    data: bool = typer.Option(False, "--data", help="List the shipped measured records instead (name, "
                              "file, licence); their names work wherever a record FILE is asked for."),
) -> None:
    """List the shipped mechanism descriptions (use their names wherever a FILE is asked for)."""
    from ..mechanism import EXAMPLES, example_path, load_example

    if data:
        _records(json)
        return
    if json:
        print_json([{"name": name, "title": load_example(name).name, "file": str(example_path(name))}
                    for name in EXAMPLES])
        return
    table = Table("name", "description", "file", title="Shipped examples")
    for name in EXAMPLES:
        table.add_row(name, load_example(name).name, str(example_path(name)))
    console.print(table)


def register(app: typer.Typer) -> None:
    """Add ``flexdyn check`` and ``flexdyn examples`` to the app."""
    app.command()(check)
    app.command()(examples)


def _records(as_json: bool) -> None:
    """``flexdyn examples --data``: the shipped records, their files and licence."""
    from ..data import DATA_FOLDER, DATA_SETS, records

    found = records()
    if as_json:
        print_json(found)
        return
    table = Table("name", "data set", "file", title="Shipped measured records (flexdyn damping NAME ...)")
    for record in found:
        table.add_row(record["name"], record["data_set"], record["file"])
    console.print(table)
    for name, data_set in DATA_SETS.items():
        console.print(f"{name}: {data_set['description']}; from the {data_set['origin']}, {data_set['licence']} "
                      f"licence ({DATA_FOLDER / name / 'LICENSE'})")
