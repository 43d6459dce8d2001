"""``flexdyn check`` and ``flexdyn examples``: validate a description, list the shipped ones."""

from __future__ import annotations

import typer
from rich.markup import escape
from rich.table import Table

from ._common import console, load_mechanism, print_json

__all__ = ["register"]


def _summary(mech) -> dict:
    from ..mechanism import grubler

    return {
        "name": mech.name,
        "source": mech.source,
        "material": {"name": mech.material.name, "E": mech.material.E, "nu": mech.material.nu,
                     "rho": mech.material.rho},
        "thickness": mech.thickness,
        "dof_grubler": grubler(mech),
        "bodies": [{"name": b.name, "fixed": b.fixed, "mass": b.mass, "centroid": b.centroid,
                    "inertia": b.inertia} for b in mech.bodies],
        "hinges": [{"name": h.name, "between": h.between, "type": None if h.profile is None else h.profile.type,
                    "model": h.model, "stiffness": h.stiffness} for h in mech.hinges],
        "ports": [p.name for p in mech.ports],
        "sensors": [s.name for s in mech.sensors],
        "actuators": [a.name for a in mech.actuators],
        "damping": mech.damping.description,
    }


def register(app: typer.Typer) -> None:
    @app.command()
    def check(
        file: str = typer.Argument(..., help="Mechanism description (TOML) or a shipped example name."),
        json: bool = typer.Option(False, "--json", help="Print the summary as JSON (SI units)."),
    ) -> None:
        """Validate a mechanism description and summarise it: bodies, hinges, ports, degrees of freedom."""

        mech = load_mechanism(file)
        summary = _summary(mech)
        if json:
            print_json(summary)
            return
        console.print(f"[bold]{escape(mech.name)}[/] ({escape(mech.source)}): valid", markup=True)
        console.print(f"material {mech.material.name}, plate {mech.thickness * 1e3:g} mm, "
                      f"Grübler mobility {summary['dof_grubler']}, {mech.damping.description}")
        if mech.bodies:
            table = Table("body", "fixed", "mass (g)", "centroid (mm)", "J_G (kg m^2)", title="Bodies")
            for b in mech.bodies:
                table.add_row(b.name, "yes" if b.fixed else "", f"{b.mass * 1e3:.4g}",
                              f"({b.centroid[0] * 1e3:.4g}, {b.centroid[1] * 1e3:.4g})", f"{b.inertia:.4e}")
            console.print(table)
        table = Table("hinge", "between", "profile", "model", title="Hinges")
        for h in mech.hinges:
            profile = "given stiffness" if h.profile is None else h.profile.type
            table.add_row(h.name, " - ".join(h.between) if h.between else "(lumped)", profile, h.model)
        console.print(table)
        if mech.ports:
            console.print("ports: " + ", ".join(p.name for p in mech.ports))

    @app.command()
    def examples(
        json: bool = typer.Option(False, "--json", help="Print the list as JSON (name, title, file)."),
    ) -> None:
        """List the shipped mechanism descriptions (use their names wherever a FILE is asked for)."""
        from ..mechanism import EXAMPLES, example_path, load_example

        if json:
            print_json([{"name": name, "title": load_example(name).name, "file": str(example_path(name))}
                        for name in EXAMPLES])
            return
        table = Table("name", "description", "file", title="Shipped examples")
        for name in EXAMPLES:
            table.add_row(name, load_example(name).name, str(example_path(name)))
        console.print(table)
