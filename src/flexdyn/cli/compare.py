"""``flexdyn compare``: every method on one mechanism, per mode and per period, with relative differences."""

from __future__ import annotations

import math
from pathlib import Path

import typer
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from ..data import record_path
from ..errors import InputError
from ._common import console, load_mechanism, print_json, set_option
from .fem import check_elements_across_neck, check_out_folder, progress_console

__all__ = ["compare", "integrators_from_options", "print_energy", "print_static_energy", "print_statics", "register",
           "run_comparison", "stage_printer"]

_NAMES = {"prb": "PRB", "prb_compliance": "PRB compliance", "prb_fe_plane_stress": "PRB fe-plane-stress",
          "prb_fe_plane_strain": "PRB fe-plane-strain", "prb_fe_3d": "PRB fe-3d", "fem": "FE plane stress",
          "fem_plane_strain": "FE plane strain", "fem_3d": "FE 3D", "measured": "measured"}


def integrators_from_options(integrator: str, step: float | None, rtol: float, coarse_step: float | None):
    """The integrators a command asked for: the main one, plus a fixed-step Newmark one when ``coarse_step``."""
    from ..compare import Integrator

    chosen = [Integrator(integrator, rtol=rtol, atol=rtol * 1e-2, step=step)]
    if coarse_step is not None:
        chosen.append(Integrator("newmark", step=coarse_step))
    return tuple(chosen)


def stage_printer(json_output: bool):
    """``progress(stage)`` for :func:`run_comparison`: to the terminal, or with ``--json`` to standard error when it
    is a terminal (standard output carries the JSON; a log file gets no stage lines)."""
    target = progress_console(json_output)
    if json_output and not target.is_terminal:
        return None
    return lambda stage: target.print(f"[dim]{escape(stage)} ...[/dim]", markup=True)


def run_comparison(file: str, measured: list[str] | None, *, zeta: list[float] | None = None,
                   integrator: str = "DOP853", step: float | None = None, rtol: float = 1e-12,
                   coarse_step: float | None = None, duration: float | None = None, output: str | None = None,
                   fem: bool = True, fem_3d: bool = False, elements_across_neck: float | None = None,
                   modes: int = 4, progress=None, mode: int | None = None, hinge_model: str | None = None,
                   overrides: list[str] | None = None):
    """Load ``file`` (with the ``--set`` texts ``overrides``) and run :func:`flexdyn.compare.study.compare_mechanism`
    with command-line options."""
    from ..compare.study import compare_mechanism
    from .analyze import check_hinge_model

    for value, name in ((step, "--step"), (coarse_step, "--coarse-step"), (duration, "--duration")):
        if value is not None and not (value > 0 and math.isfinite(value)):
            raise InputError(f"{name} {value!r}: must be a number > 0")
    if not 0 < rtol < 1:
        raise InputError(f"--rtol {rtol!r}: must be between 0 and 1")
    for z in zeta or ():
        if not 0 <= z < 1:
            raise InputError(f"--zeta {z!r}: must be >= 0 and < 1 (an under-damped free decay)")
    if modes < 1:
        raise InputError(f"--modes {modes}: must be >= 1")
    # checked here: a bad value reaching the FE mesh would only mark FE "not run" and exit 0
    check_elements_across_neck(elements_across_neck)
    check_hinge_model(hinge_model)
    mech = load_mechanism(file, hinge_model=hinge_model, overrides=overrides)
    resolved = []
    for name in measured or ():
        try:
            path = record_path(name)  # an existing path, or the name of a shipped record (flexdyn examples --data)
        except InputError as error:
            raise InputError(f"--measured {error}") from None
        if not path.is_file():
            raise InputError(f"--measured {name}: is a folder, not a file")
        resolved.append(str(path))
    measured = resolved
    options = {} if elements_across_neck is None else {"elements_across_neck": elements_across_neck}
    return compare_mechanism(
        mech, [str(p) for p in measured or ()], fem=fem, fem_3d=fem_3d, fem_options=options,
        zetas=list(zeta) if zeta else None, output=output,
        integrators=integrators_from_options(integrator, step, rtol, coarse_step), duration=duration,
        modes=modes, progress=progress, mode=mode, hinge_model=hinge_model)


def _print(result) -> None:
    mech = result.mechanism
    console.print(f"[bold]{escape(mech.name)}[/bold]  ({escape(mech.source)})", markup=True)
    _print_modes(result.modes)
    for name, reason in result.skipped.items():
        console.print(f"[yellow]not run[/yellow] {escape(_NAMES.get(name, name))}: {escape(reason)}", markup=True)
    source = result.prb_reference  # the pin model, or the compliance model when the joints lock as pins
    for dyn in result.dynamics:
        if dyn.mode is not None:
            f = float(result.modal[source].frequencies[dyn.mode - 1])
            console.print(Text(f"free decay of {_NAMES[source]} mode {dyn.mode} ({f:.5g} Hz): {dyn.mode_reason}"
                               + (f"; FE transient: {dyn.fem_mode_reason}" if dyn.fem_mode_reason else "")))
        has_fem = dyn.fem is not None
        title = (f"Free decay at {result.output}, ζ = {dyn.zeta:.4g}, T_d = {dyn.damped_period:.6g} s: "
                 f"{dyn.label} and {'FE' if has_fem else 'no FE'} against the closed form")
        peaks = Table(title=title, show_edge=False)
        for column in ["k", "t (s)", f"v ({dyn.velocity_unit})", "Δt/T_d", "Δv/v",
                       *(["FE Δt/T_d", "FE Δv/v"] if has_fem else [])]:
            peaks.add_column(column, justify="right")
        for row in dyn.rows():
            peaks.add_row(str(row["period"]), f"{row['time_closed_form']:.6f}",
                          f"{row['velocity_closed_form']:.5g}", f"{row['time_error']:.2e}",
                          f"{row['velocity_error']:.2e}",
                          *([f"{row['time_error_fem']:.3g}", f"{row['velocity_error_fem']:.3g}"] if has_fem else []))
        console.print(peaks)
        console.print(f"  numerical: {dyn.numerical.method}; drift {dyn.drift():.2e} of a period per "
                      "period")
        if has_fem:
            console.print(f"  FE: {dyn.fem.method}; drift {dyn.drift('fem'):.3g} of a period per period "
                          "(a different natural frequency, not an integration error)")


def _print_modes(table) -> None:
    """The frequency table: one row per mode paired by shape, each cell the frequency, the difference against
    the reference, and which mode of that method it is with its MAC; then the modes with no partner."""
    reference = _NAMES.get(table.reference, table.reference)
    columns = table.columns
    modes = Table(title=f"Natural frequencies (Hz), difference against {reference}; modes paired by shape",
                  show_edge=False)
    modes.add_column("row", justify="right")
    for name in columns:
        modes.add_column(_NAMES.get(name, name), justify="right")
    rows = table.rows()
    for row, entry in enumerate(rows):
        cells = [str(entry["mode"])]
        for name in columns:
            item = entry.get(name)
            cells.append("-" if item is None else Text.assemble(
                table.frequency_text(name, item), "\n", (table.pairing_text(name, item, row), "dim")))
        modes.add_row(*cells)
    console.print(modes)
    for note in table.notes:
        console.print(Text(f"  {note}", style="dim"))
    for line in table.unpaired_lines(lambda name: _NAMES.get(name, name)):
        console.print(Text(f"  {line}"))
    if rows:
        damping = [f"{_NAMES.get(k, k)} {v['damping_ratio']:.4g}"
                   + (f" ± {v['damping_ratio_std']:.2g}" if v.get("damping_ratio_std") is not None else "")
                   for k, v in table.methods(rows[0])]
        console.print("damping ratio of row 1: " + ", ".join(damping))


def _shares(shares: dict, minimum: float = 0.005) -> str:
    shown = sorted(((k, v) for k, v in shares.items() if v >= minimum), key=lambda item: -item[1])
    return ", ".join(f"{k} {100 * v:.3g} %" for k, v in shown) or "-"


def print_energy(result) -> None:
    """Where every FE mode (and its PRB partner) stores its energy, and what that says about the PRB premises."""
    from ..compare.energy import with_energy

    source = result.prb_reference  # the pin model, or the compliance model when the joints lock as pins
    rows = [r for r in with_energy(result.modes.rows(), result.details.get("energy")) if r.get("energy")]
    if not rows:
        return
    table = Table(title="Energy shares per mode: FE strain energy (hinges, bodies, actuator springs), kinetic energy "
                        "in lumped masses, and the PRB mode on the same row", show_edge=False)
    for column in ("row", "FE mode", "hinges", "hinge bending", "bodies", "springs", "lumped masses", "PRB strain"):
        table.add_column(column, justify="right" if column in ("row", "FE mode") else "left")
    for entry in rows:
        e = entry["energy"]
        bending = {h: k["bending"] for h, k in e["hinge_kinds"].items() if e["hinges"].get(h, 0) >= 0.01}
        prb = e.get(source)
        table.add_row(str(entry["mode"]), f"{e['fem_mode']} ({entry[e['source']]['frequency']:.5g} Hz)",
                      _shares(e["hinges"]), _shares(bending, 0.0), _shares(e["bodies"]), _shares(e["springs"]),
                      _shares(e["masses"]),
                      "-" if prb is None else f"mode {prb['mode']}: " + _shares({**prb["hinges"], **prb["springs"]}))
    console.print(table)
    for entry in rows:
        for line in entry["energy"]["warnings"]:
            console.print(Text(f"  {line}", style="yellow"))


def _stress_unit(largest: float) -> tuple[str, float, int]:
    """The stress table's unit (MPa from 1 MPa up, else kPa), its size in Pa, and the decimals that give the
    largest value, ``largest`` Pa, four significant figures (plain numbers, no exponent)."""
    unit, per = ("MPa", 1e6) if abs(largest) >= 1e6 else ("kPa", 1e3)
    scaled = abs(largest) / per
    return unit, per, max(0, 3 - math.floor(math.log10(scaled))) if scaled > 0 and math.isfinite(scaled) else 3


def print_static_energy(energy: dict) -> None:
    """Where the FE strain energy of each port's load case is, and the warnings (``statics_study``'s
    ``energy``)."""
    if not energy:
        return
    table = Table(title="FE strain energy per load case (force at one port, every other port free)", show_edge=False)
    for column in ("force at", "hinges", "hinge: bending / axial / shear", "bodies", "springs"):
        table.add_column(column)
    for port, e in energy.items():
        kinds = "; ".join(f"{h} {100 * k['bending']:.1f} / {100 * k['axial']:.1f} / {100 * k['shear']:.1f} %"
                          for h, k in e["hinge_kinds"].items() if e["hinges"].get(h, 0) >= 0.01)
        table.add_row(port, _shares(e["hinges"]), kinds or "-", _shares(e["bodies"]), _shares(e["springs"]))
    console.print(table)
    for e in energy.values():
        for line in e["warnings"]:
            console.print(Text(f"  {line}", style="yellow"))


def print_statics(result) -> None:
    """Amplification, port stiffness and stroke of every model, and the FE neck stresses beside the closed form."""
    study = result.details.get("statics") or {}
    if not study.get("sources"):
        return
    names = list(study["sources"])
    load = study["load"]
    table = Table(title=f"Statics: force at {load['port']}, every other port free; stroke at safety factor "
                        f"{load.get('safety_factor', '-')}", show_edge=False)
    table.add_column("quantity")
    for name in names:
        table.add_column(_NAMES.get(name, name), justify="right")
    ports = list(dict.fromkeys(p for src in study["sources"].values() for p in src["port_stiffness"]))
    for p in ports:
        table.add_row(f"stiffness at {p} (N/m)", *[f"{study['sources'][n]['port_stiffness'].get(p, math.nan):.5g}"
                                                   for n in names])
    for key in dict.fromkeys(k for src in study["sources"].values() for k in src["amplification"]):
        if key.startswith(f"{load['port']} ->"):
            table.add_row(f"amplification {key}", *[f"{study['sources'][n]['amplification'].get(key, math.nan):.5g}"
                                                    for n in names])
    for p in ports:
        table.add_row(f"stroke at {p} (um)", *[f"{study['sources'][n]['stroke'].get(p, math.nan) * 1e6:.5g}"
                                               for n in names])
    console.print(table)
    print_static_energy(study.get("energy") or {})
    neck = study.get("neck") or {}
    if neck:
        largest = max([v for src in study["sources"].values() for v in src["hinge_stresses"].values()] or [0.0])
        unit, per, decimals = _stress_unit(max([largest, *[fe[k] for fe in neck.values()
                                                          for k in ("von_mises", "principal", "closed_form")]]))
        stresses = Table(title=f"Peak stress per neck for {load.get('force', 1):g} N at {load['port']} ({unit})",
                         show_edge=False)
        for column in ("hinge", *[_NAMES.get(n, n) for n in names if n != "fem"], "FE von Mises", "FE principal",
                       "closed form (FE forces)", "K_t"):
            stresses.add_column(column, justify="right")
        for h, fe in neck.items():
            prb = [study["sources"][n]["hinge_stresses"].get(h, math.nan) for n in names if n != "fem"]
            prb = [0.0 if abs(v) < 1e-9 * largest else v for v in prb]  # round-off of a zero moment
            mark = " *" if fe.get("singular") else ""
            stresses.add_row(h, *[f"{v / per:.{decimals}f}" for v in prb],
                             f"{fe['von_mises'] / per:.{decimals}f}{mark}",
                             f"{fe['principal'] / per:.{decimals}f}{mark}",
                             f"{fe['closed_form'] / per:.{decimals}f}", f"{fe['kt']:.4g}")
        console.print(stresses)
        console.print(Text("  FE: largest stress over the notch at the elements' nodes; closed form: the largest "
                           "|N| / (b h) + 6 |M + V x| / (b h^2) along the neck (K_t on the bending at the thinnest "
                           "section) from the FE section forces N, V, M at its centre", style="dim"))
        if any(fe.get("singular") for fe in neck.values()):
            console.print(Text("  * at a sharp corner where a leaf meets a body: the elastic stress there is "
                               "singular, so this FE peak grows with every mesh refinement; the FE stroke uses the "
                               "closed form (a fillet's K_t raises it: model the corner with a corner-filleted "
                               "profile)", style="dim"))


def _write(result, folder: Path) -> list[str]:
    import csv

    from ..outputs import write_json
    from ..report.figures import frequency_figure, period_error_figure, save_figure

    written = ["comparison.json"]
    write_json(folder / "comparison.json", result.to_json())
    rows = result.to_json()["periods"]
    if rows:
        keys = list(dict.fromkeys(k for row in rows for k in row))
        with open(folder / "periods.csv", "w", newline="") as handle:
            writer = csv.DictWriter(handle, keys)
            writer.writeheader()
            writer.writerows(rows)
        written.append("periods.csv")
    figures = [(frequency_figure(result.modes), "frequencies")]
    if result.dynamics:
        figures.append((period_error_figure(result.dynamics), "period-errors"))
    for fig, name in figures:
        written += [path.name for path in save_figure(fig, folder / name)]  # one layout, SVG and PNG
    return written


def compare(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    measured: list[str] = typer.Option(None, "--measured", help="Measured free-decay record (CSV, NPY, UFF "
                                       "58, WAV); repeat for several records."),
    json_output: bool = typer.Option(False, "--json", help="Print machine-readable results (SI units)."),
    set_: list[str] = set_option(),
    out: Path = typer.Option(None, "--out", help="Folder for comparison.json, periods.csv and figures."),
    zeta: list[float] = typer.Option(None, "--zeta", help="Damping ratio of a free decay; repeat for "
                                     "several (default: measured, else the file's modal ratio)."),
    integrator: str = typer.Option("DOP853", "--integrator", help="DOP853, RK45, Radau, LSODA (adaptive), "
                                   "newmark or rk4 (fixed step, needs --step)."),
    step: float = typer.Option(None, "--step", help="Fixed step (newmark, rk4) or largest step, s."),
    rtol: float = typer.Option(1e-12, "--rtol", help="Relative tolerance of an adaptive integrator."),
    coarse_step: float = typer.Option(None, "--coarse-step", help="Also integrate with fixed-step Newmark "
                                      "at this step, s, to show its phase error."),
    duration: float = typer.Option(None, "--duration", help="Length of the free decay, s (default: until "
                                   "the envelope falls to 1 %, 40 to 300 periods)."),
    output: str = typer.Option(None, "--output", help="Port the free decay is read at."),
    no_fem: bool = typer.Option(False, "--no-fem", help="Skip the FE model."),
    fem_3d: bool = typer.Option(False, "--fem-3d", help="Also run the FE model as a 3D solid (slow)."),
    elements_across_neck: float = typer.Option(None, "--elements-across-neck",
                                               help="FE mesh density in the hinge necks."),
    modes: int = typer.Option(4, "--modes", help="Modes per model."),
    mode: int = typer.Option(None, "--mode", help="PRB mode (1-based) the free decay releases (default: "
                             "the one that dominates the output, smallest effective mass there)."),
    hinge_model: str = typer.Option(None, "--hinge-model", help="fe-plane-stress, fe-plane-strain or fe-3d: "
                                    "also the PRB with each hinge's compliance from its FE model (default: the "
                                    "file's, when it is one of them)."),
) -> None:
    """Compare PRB (both hinge models), FE and measurement per mode, and free decays per period."""
    check_out_folder(out)
    result = run_comparison(file, measured, zeta=zeta, integrator=integrator, step=step, rtol=rtol,
                            coarse_step=coarse_step, duration=duration, output=output, fem=not no_fem,
                            fem_3d=fem_3d, elements_across_neck=elements_across_neck, modes=modes,
                            progress=stage_printer(json_output), mode=mode, hinge_model=hinge_model,
                            overrides=set_)
    files = _write_folder(result, out) if out is not None else []
    if json_output:
        data = result.to_json()
        if files:
            data["files"] = [str(Path(out) / f) for f in files]
        print_json(data)
        return
    _print(result)
    print_energy(result)
    print_statics(result)
    if files:
        console.print(f"wrote {len(files)} files to {out}")


def _write_folder(result, out: Path) -> list[str]:
    """comparison.json, periods.csv and the figures in the folder ``out``; the file names written."""
    from ..outputs import output_folder

    with output_folder(out, "--out") as staging:
        return _write(result, staging)


def register(app: typer.Typer) -> None:
    """Add ``flexdyn compare`` to the app."""
    app.command()(compare)
