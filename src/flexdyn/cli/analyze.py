"""``flexdyn analyze``: PRB model of a mechanism: degrees of freedom, modes, K_eq/J_eq, static behaviour."""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..errors import InputError
from ..materials import check_safety_factor
from ..outputs import check_target
from ..units import format_number, format_share
from ._common import console, load_mechanism, print_json, set_option
from ._stages import stage_clock

__all__ = ["HINGE_MODEL_CHOICES", "analysis", "analyze", "check_hinge_model", "register"]

#: Effective mass at a port: the name, the SI unit (as in --json) and how the table shows it, by the port's kind.
_EFFECTIVE = {"m": ("m_eff", "kg", "g", 1e3), "rad": ("J_eff", "kg m^2", "kg m^2", 1.0)}


#: The values of --hinge-model: the PRB engine's own, then flexdyn's FE hinge models (each hinge's compliance from
#: its FE model alone, :func:`flexdyn.compare.with_fe_hinges`).
HINGE_MODEL_CHOICES = ("prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d")


def check_hinge_model(hinge_model: str | None) -> None:
    """An InputError naming the choices for a --hinge-model that is not one of :data:`HINGE_MODEL_CHOICES`."""
    if hinge_model is not None and hinge_model not in HINGE_MODEL_CHOICES:
        raise InputError(f"--hinge-model {hinge_model!r}: use one of {', '.join(HINGE_MODEL_CHOICES)}")


def analysis(mech, hinge_model: str | None = None, safety_factor: float = 2.0,
             progress: Callable[[str], None] | None = None) -> tuple[dict, object, object]:
    """Everything ``analyze`` reports (:func:`flexdyn.compare.analyze_prb`: :func:`flexdyn.prb.analyze`, with the
    FE hinges computed for an FE hinge model), as its JSON, plus the model and the modes; ``progress(stage)`` names
    the FE hinge models and the PRB analysis as each begins."""
    from .. import prb
    from ..compare.fe_hinges import FE_HINGE_MODELS, with_fe_hinges

    say = progress or (lambda stage: None)
    chosen = hinge_model if hinge_model is not None else mech.hinge_model
    if chosen in FE_HINGE_MODELS and mech.lumped is None:  # analyze_prb's two steps, each a stage
        say(f"FE hinge models of {mech.name!r} ({chosen})")
        mech = with_fe_hinges(mech, chosen)
    say("PRB analysis")
    result = prb.analyze(mech, hinge_model, safety_factor, names={"hinge_model": "--hinge-model"})
    return result.to_dict(), result.model, result.modes


def _effective_columns(data: dict) -> list[tuple[str, str, float]]:
    """(port, column label, factor from SI) for each effective-mass column, labelled by the port's kind."""
    columns = []
    for port, unit in data["effective_mass_units"].items():
        name, _, shown, factor = _EFFECTIVE["rad" if unit == "kg m^2" else "m"]
        columns.append((port, f"{name}[{port}] ({shown})", factor))
    return columns


def _modes_table(data: dict) -> Table:
    table = Table(title="Modes", show_edge=False)
    table.add_column("mode", justify="right")
    table.add_column("f_n (Hz)", justify="right")
    table.add_column("zeta", justify="right")
    columns = _effective_columns(data)
    for _, label, _ in columns:
        table.add_column(label, justify="right")
    for i, mode in enumerate(data["modes"][:12]):
        cells = [str(i + 1), format_number(mode["frequency"], ".5g"), format_number(mode["damping_ratio"], ".4g")]
        cells += [format_number(mode["effective_mass"][p] * factor, ".4g") for p, _, factor in columns]
        table.add_row(*cells)
    return table


def _effective_note(data: dict) -> str:
    """What the effective-mass columns hold, in the units shown, and what a dash means (empty without ports)."""
    kinds = set(data["effective_mass_units"].values())
    if not kinds:
        return ""
    what = {"kg": "m_eff (g) at a translational port", "kg m^2": "J_eff (kg m^2) at a rotational port"}
    shown = [what[k] for k in ("kg", "kg m^2") if k in kinds]
    dash = any(not math.isfinite(v) for m in data["modes"][:12] for v in m["effective_mass"].values())
    return ("  " + " and ".join(shown) + ": 1 / u^2, u the port's motion in the mass-normalised mode"
            + ("; '-': the mode does not move that port (null in --json)" if dash else ""))


def _equivalent(data: dict) -> None:
    """K_eq, J_eq and their breakdowns (one-DOF models)."""
    rotational = data["unit"] == "rad"
    unit_k, unit_j, factor_j = ("N m/rad", "kg m^2", 1.0) if rotational else ("N/m", "g", 1e3)
    name_j = "J_eq" if rotational else "m_eq"
    console.print(f"K_eq = {data['K_eq']:.6g} {unit_k}   {name_j} = {data['J_eq'] * factor_j:.6g} {unit_j}   about "
                  f"{data['coordinate']};  f_n = {data['natural_frequency']:.5g} Hz")
    kt = Table(title="K_eq = sum K_i (d theta_i/dq)^2", show_edge=False)
    q_unit = data["unit"]
    for c in ("element", "K_i", "d theta_i/dq", "coefficient", f"contribution ({unit_k})", "share"):
        kt.add_column(c, justify="right")
    for name, part in data["K_eq_breakdown"].items():
        own = ("N/m", "m") if name.startswith("actuator ") else ("N m/rad", "rad")
        kt.add_row(name, f"{part['stiffness']:.6g} {own[0]}", f"{part['ratio']:.5g} {own[1]}/{q_unit}",
                   f"{part['coefficient']:.5g}", f"{part['contribution']:.6g}",
                   format_share(part["contribution"], data["K_eq"]))
    console.print(kt)
    jt = Table(title=f"{name_j} breakdown", show_edge=False)
    jt.add_column("element")
    jt.add_column(f"contribution ({unit_j})", justify="right")
    jt.add_column("share", justify="right")
    for name, value in data["J_eq_breakdown"].items():
        jt.add_row(name, f"{value * factor_j:.6g}", format_share(value, data["J_eq"]))
    console.print(jt)


def _print(data: dict) -> None:
    console.print(f"[bold]{escape(data['mechanism'])}[/bold]  ({escape(data['source'])})", markup=True)
    coordinates = ", ".join(data["coordinates"][:6]) + (" ..." if data["dof"] > 6 else "")
    console.print(f"hinge model: {data['hinge_model']}   degrees of freedom: {data['dof']}   "
                  f"coordinates: {coordinates}")
    console.print(_modes_table(data))
    if len(data["modes"]) > 12:
        console.print(f"... {len(data['modes']) - 12} more modes (see --json)")
    note = _effective_note(data)
    if note:
        console.print(note)
    if "K_eq" in data:
        _equivalent(data)
    if "static" in data:
        st = data["static"]
        console.print("[bold]Static[/bold] (every other port free)", markup=True)
        for p, k in st["port_stiffness"].items():
            stroke = st["stroke"].get(p)
            extra = f"   stroke {stroke * 1e6:.4g} um (safety factor {st['load']['safety_factor']:g})" \
                if stroke else ""
            console.print(f"  port {p}: stiffness {k:.6g} N/m{extra}")
        for key, value in st["amplification"].items():
            console.print(f"  amplification {key}: {value:.6g}")
    console.print("assumptions: " + "; ".join(data["assumptions"]))
    for warning in data.get("warnings", ()):
        console.print(f"warning: {warning}", style="yellow")


def _figures(folder: Path, model, modes, progress: Callable[[str], None]) -> list[str]:
    """The figures of ``--out`` (PNG and SVG each), each a stage of ``progress``; the file names written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..prb.plots import draw_mechanism, draw_modes

    written = []

    def save(fig, name: str) -> None:
        for ext in ("png", "svg"):
            fig.savefig(folder / f"{name}.{ext}", dpi=150)
            written.append(f"{name}.{ext}")
        plt.close(fig)

    if model.hinge_model != "lumped":
        progress("figure mechanism")
        save(draw_mechanism(model.mechanism).figure, "mechanism")
        progress("figure modes")
        save(draw_modes(model, modes), "modes")
    real_ports = [p for p in model.ports if model.port_units[p] == "m"]
    positive = modes.frequencies[modes.frequencies > 0]
    if real_ports and positive.size:
        from .. import prb

        progress("figure frf")
        source = "input" if "input" in real_ports else real_ports[0]
        f = np.geomspace(positive[0] / 10, positive[-1] * 3, 800)
        fig = prb.frf(model, f, [source], real_ports).plot()
        fig.suptitle(f"{model.mechanism.name}: receptance from '{source}'", fontsize=9)
        save(fig, "frf")
    progress("figure frequencies")
    save(modes.plot().figure, "frequencies")
    return written


def _write_outputs(out: Path, data: dict, model, modes, progress: Callable[[str], None]) -> list[str]:
    """Figures, analysis.json and mode_shapes.csv in the folder ``out``, a stage each; the paths written."""
    from ..outputs import output_folder, write_json

    with output_folder(out, "--out") as staging:
        files = _figures(staging, model, modes, progress)
        progress("files")
        write_json(staging / "analysis.json", data)
        with open(staging / "mode_shapes.csv", "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["coordinate"] + [f"mode {i + 1} ({f:.6g} Hz)" for i, f in enumerate(modes.frequencies)])
            for name, row in zip(model.coordinates, modes.shapes, strict=True):
                writer.writerow([name, *(f"{v:.12g}" for v in row)])
    return [str(Path(out) / f) for f in [*files, "analysis.json", "mode_shapes.csv"]]


def analyze(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    hinge_model: str = typer.Option(None, "--hinge-model", help="prb (revolute + torsional spring), "
                                    "compliance (3-DOF elastic hinge, beam compliance) or fe-plane-stress, "
                                    "fe-plane-strain, fe-3d (3-DOF elastic hinge, compliance from flexdyn's FE "
                                    "model of each hinge alone); default: the file's."),
    json_output: bool = typer.Option(False, "--json", help="Print machine-readable results (SI units)."),
    set_: list[str] = set_option(),
    out: Path = typer.Option(None, "--out", help="Folder for figures (mechanism, mode shapes) and JSON."),
    safety_factor: float = typer.Option(2.0, "--safety-factor",
                                        help="Allowable stress = yield / this (for the stroke)."),
) -> None:
    """PRB analysis: degrees of freedom, natural frequencies, K_eq and J_eq with breakdown, statics."""

    check_hinge_model(hinge_model)
    check_safety_factor(safety_factor, "--safety-factor")
    check_target(out, "--out")  # before the work, not after
    with stage_clock(json_output) as clock:
        clock(f"load {file}")
        mech = load_mechanism(file, hinge_model=hinge_model, overrides=set_)
        data, model, modes = analysis(mech, hinge_model, safety_factor, progress=clock)
        if out is not None:
            data["files"] = _write_outputs(out, data, model, modes, clock)
    if json_output:
        print_json(data)
        return
    _print(data)
    if out is not None:
        console.print(f"wrote {len(data['files'])} files to {out}")


def register(app: typer.Typer) -> None:
    """Add ``flexdyn analyze`` to the app."""
    app.command()(analyze)
