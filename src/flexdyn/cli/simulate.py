"""``flexdyn simulate``: exact linear (and optionally large-rotation) time response at the ports.

Excitation syntax (``--excite``, repeatable; quantities with units, bare numbers are SI; on a rotational
channel such as a lumped model's coordinate, forces are torques in N m and displacements in rad)::

    step:PORT:F[:START]                  force F from START (default 0) on
    pulse:PORT:F:DURATION[:START]        rectangular pulse, e.g. "pulse:input:10 N:2 ms"
    harmonic:PORT:F:FREQUENCY[:START]    F sin(2 pi f (t - START)), e.g. "harmonic:input:1 N:50 Hz"
    initial-displacement:PORT:X          released from the static shape with X at the port
    initial-velocity:PORT:V              started by an impulse giving V at the port
    file:PORT:PATH                       sampled force: CSV with columns time (s), force (N); header allowed
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..errors import InputError
from ..hinges.evaluation import FE_MODELS
from ..outputs import check_target, read_text
from ..units import to_si
from ._common import console, load_mechanism, print_json, set_option
from ._stages import stage_clock
from .analyze import check_hinge_model

__all__ = ["parse_excitation", "read_signal", "register", "simulate"]

#: How ``simulate_ports`` names its parameters here.
_FLAGS = {"duration": "--duration", "samples": "--samples", "hinge_model": "--hinge-model",
          "safety_factor": "--safety-factor"}

_KINDS = {"step": 1, "pulse": 2, "harmonic": 2, "initial-displacement": 1, "initial-velocity": 1, "file": 1}


def read_signal(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Two numeric columns (time in s, force in N) from a CSV file; a header line is skipped."""
    path = Path(path)
    text = read_text(path, f"signal file {path}")
    rows = []
    for number, line in enumerate(csv.reader(text.splitlines()), start=1):
        if not line or not "".join(line).strip() or line[0].lstrip().startswith("#"):
            continue
        try:
            rows.append([float(line[0]), float(line[1])])
        except (ValueError, IndexError):
            if rows or number > 1:
                raise InputError(f"signal file {path}, line {number}: expected two numbers (time s, force N), "
                                 f"got {','.join(line)!r}") from None
    if len(rows) < 2:
        raise InputError(f"signal file {path}: needs at least two samples")
    data = np.array(rows)
    if not np.all(np.isfinite(data)):
        raise InputError(f"signal file {path}: sample {int(np.argmin(np.all(np.isfinite(data), axis=1))) + 1} is "
                         "not a finite number (nan or inf)")
    steps = np.diff(data[:, 0])
    if not np.all(steps > 0):
        k = int(np.argmin(steps > 0))
        raise InputError(f"signal file {path}: times must increase strictly; sample {k + 2} "
                         f"(t = {data[k + 1, 0]:g} s) follows t = {data[k, 0]:g} s")
    return data[:, 0], data[:, 1]


def parse_excitation(spec: str, units: dict[str, str]):
    """An :class:`~flexdyn.prb.Excitation` from ``KIND:PORT:ARGS`` (see the module docstring)."""
    from ..prb import Excitation

    head = spec.split(":", 2)
    if len(head) < 3:
        raise InputError(f"--excite {spec!r}: expected KIND:PORT:VALUE..., e.g. 'pulse:input:10 N:2 ms'")
    kind, port = head[0].strip().lower(), head[1].strip()
    if kind not in _KINDS:
        raise InputError(f"--excite {spec!r}: unknown kind {kind!r}; use one of {', '.join(_KINDS)}")
    if port not in units:
        raise InputError(f"--excite {spec!r}: no port {port!r} (ports: {', '.join(units) or 'none'})")
    rotational = units[port] == "rad"
    force_unit, length_unit = ("N*m", "rad") if rotational else ("N", "m")
    if kind == "file":
        t, f = read_signal(head[2].strip())
        return Excitation("signal", port, samples=(t, f))
    args = [a.strip() for a in head[2].split(":")]
    need = _KINDS[kind]
    if not need <= len(args) <= need + (0 if kind.startswith("initial") else 1):
        raise InputError(f"--excite {spec!r}: {kind} takes {need} value(s)"
                         + ("" if kind.startswith("initial") else " and an optional start time"))
    where = f"--excite {spec!r}"
    if kind == "initial-displacement":
        return Excitation(kind, port, float(to_si(args[0], length_unit, name=f"{where} displacement")))
    if kind == "initial-velocity":
        return Excitation(kind, port, float(to_si(args[0], f"{length_unit}/s", name=f"{where} velocity")))
    amplitude = float(to_si(args[0], force_unit, name=f"{where} force"))
    start = float(to_si(args[need], "s", name=f"{where} start")) if len(args) > need else 0.0
    if kind == "step":
        return Excitation("step", port, amplitude, start=start)
    if kind == "pulse":
        return Excitation("pulse", port, amplitude, duration=float(to_si(args[1], "s", name=f"{where} duration")),
                          start=start)
    return Excitation("harmonic", port, amplitude, frequency=float(to_si(args[1], "Hz", name=f"{where} frequency")),
                      start=start)


def simulate(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    excite: list[str] = typer.Option(..., "--excite", help="KIND:PORT:VALUES, e.g. 'pulse:input:10 N:2 ms' "
                                     "(repeatable; see the command's docs)."),
    duration: str = typer.Option(None, "--duration", help="Simulated time, e.g. '0.5 s' (default: 20 periods "
                                 "of the first mode)."),
    samples: int = typer.Option(4001, "--samples", help="Number of output times (uniform from 0)."),
    hinge_model: str = typer.Option(None, "--hinge-model", help="prb, compliance, or flexdyn's FE of each hinge "
                                    "(fe-plane-stress, fe-plane-strain, fe-3d); default: the file's."),
    nonlinear: bool = typer.Option(False, "--nonlinear", help="Also run the large-rotation PRB simulation."),
    safety_factor: float = typer.Option(2.0, "--safety-factor", help="Allowable stress = yield / this, for the "
                                        "warning on the peak hinge stress."),
    out: Path = typer.Option(None, "--out", help="Folder for response.csv and figures of x, v, a."),
    json_output: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    set_: list[str] = set_option(),
) -> None:
    """Time response at the ports: exact for the linear model; --nonlinear adds large rotations."""
    from .. import prb
    from ..prb.nonlinear import check_large_rotation
    from ..prb.simulation import check_samples, simulate_ports

    check_hinge_model(hinge_model)
    check_samples(samples, _FLAGS)
    check_target(out, "--out")  # before the work, not after
    with stage_clock(json_output) as clock:
        clock(f"load {file}")
        mech = load_mechanism(file, hinge_model=hinge_model, overrides=set_)
        chosen = hinge_model if hinge_model is not None else mech.hinge_model
        if chosen in FE_MODELS and mech.lumped is None:
            from ..compare import with_fe_hinges  # the FE: only for an FE hinge model

            clock(f"FE hinge models of {mech.name!r} ({chosen})")
            mech = with_fe_hinges(mech, chosen)
        clock("PRB model")
        model = prb.build(mech, hinge_model=hinge_model)
        if nonlinear:  # the large-rotation model's refusal, in the command line's words, before the linear run
            check_large_rotation(model, {**_FLAGS, "nonlinear": "--nonlinear"})
        excitations = [parse_excitation(s, model.port_units) for s in excite]
        result = simulate_ports(model, excitations, _duration(duration), samples, nonlinear=nonlinear,
                                hinge_model=hinge_model, safety_factor=safety_factor, names=_FLAGS,
                                labels=[f"--excite {s!r}" for s in excite], progress=clock)
        data = result.to_dict()
        if out is not None:
            clock("files (CSV, figures)")
            data["files"] = [str(Path(out) / f) for f in _write_files(result, out)]
    if json_output:
        print_json(data)
        return
    _render(data, out)


def register(app: typer.Typer) -> None:
    """Add ``flexdyn simulate`` to the app."""
    app.command()(simulate)


def _duration(text: str | None) -> float | None:
    """``--duration`` in s (None: the API's default), refusing a time that is not positive."""
    if text is None:
        return None
    total = float(to_si(text, "s", name="--duration"))
    if not total > 0:
        raise InputError(f"--duration {text!r}: must be > 0")
    return total


def _write_files(result, out: Path) -> list[str]:
    """Each response as CSV and figures (PNG, SVG) in the folder ``out``; the file names written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..outputs import output_folder

    with output_folder(out, "--out") as staging:
        files = []
        for label, r in result.results.items():
            name = "response" if label == "linear" else f"response_{label}"
            r.to_csv(staging / f"{name}.csv")
            fig = r.plot()
            for ext in ("png", "svg"):
                fig.savefig(staging / f"{name}.{ext}", dpi=150)
            plt.close(fig)
            files += [f"{name}.csv", f"{name}.png", f"{name}.svg"]
    return files


def _render(data: dict, out: Path | None) -> None:
    """The summary of ``flexdyn simulate`` as text: methods, warnings, the table of peaks, the differences."""
    console.print(f"[bold]{escape(data['mechanism'])}[/bold]: {escape(', '.join(data['excitations']))}; "
                  f"{data['duration']:.4g} s, {data['samples']} samples", markup=True)
    for label, method in data["methods"].items():
        console.print(f"  {label}: {method}")
    for warning in data["warnings"]:
        console.print(f"  [bold]warning[/bold]: {escape(warning)}", markup=True)
    limits = data["stress_limits"]
    for label, stresses in data["hinge_stresses"].items():
        peaks = ", ".join(f"{escape(h)} {s / 1e6:.4g} MPa" for h, s in stresses.items())
        console.print(f"  peak hinge stress ({label}): {peaks} (allowable {limits['allowable'] / 1e6:.4g} MPa, "
                      f"yield {limits['yield'] / 1e6:.4g} MPa)")
    table = Table(show_edge=False)
    for c in ("model", "channel", "max |x|", "max |v|", "max |a|", "x(end)"):
        table.add_column(c, justify="right")
    for row in data["channels"]:
        u = row["unit"]
        table.add_row(row["model"], row["channel"], f"{row['max_abs_displacement']:.5g} {u}",
                      f"{row['max_abs_velocity']:.5g} {u}/s", f"{row['max_abs_acceleration']:.5g} {u}/s^2",
                      f"{row['final_displacement']:.5g} {u}")
    console.print(table)
    for c, v in data.get("nonlinear_vs_linear", {}).items():
        console.print(f"  nonlinear vs linear at {c}: max difference {100 * v:.3g} % of the "
                      "linear peak")
    if out is not None:
        console.print(f"wrote {len(data['files'])} files to {out}")
