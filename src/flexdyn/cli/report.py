"""``flexdyn report``: the self-contained HTML report of a mechanism (figures embedded) and the JSON of it all."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from ._common import console, print_json, set_option

__all__ = ["StageClock", "register", "report", "stage_clock"]


class StageClock:
    """``progress(stage)`` for a long command: each stage and its time on a terminal, nothing elsewhere.

    While a stage runs, a status line names it; when the next one begins (or the command ends) the finished
    stage is printed with its wall time. A target that is not a terminal (a file, a pipe, a log) gets nothing:
    progress is for a person waiting. Use it as a context manager; :attr:`times` keeps every stage's time.

    Parameters
    ----------
    target : rich.console.Console or None
        Where to show progress; None (or a console that is not a terminal) shows nothing.

    Attributes
    ----------
    times : dict of str to float
        Wall time of each finished stage, s (a stage run twice: the sum).
    """

    def __init__(self, target=None):
        self.target = target if target is not None and target.is_terminal else None
        self.times: dict[str, float] = {}
        self._stage: str | None = None
        self._start = 0.0
        self._status = None

    def __enter__(self) -> StageClock:
        if self.target is not None:
            self._status = self.target.status("starting")
            self._status.__enter__()
        return self

    def __call__(self, stage: str) -> None:
        self._finish()
        self._stage, self._start = stage, time.perf_counter()
        if self._status is not None:
            self._status.update(f"{stage} ...")

    def _finish(self) -> None:
        if self._stage is None:
            return
        seconds = time.perf_counter() - self._start
        self.times[self._stage] = self.times.get(self._stage, 0.0) + seconds
        if self.target is not None:
            self.target.print(f"  {self._stage}: {seconds:.2f} s", markup=False, highlight=False)
        self._stage = None

    def __exit__(self, kind, error, traceback) -> None:
        if kind is None:
            self._finish()
        if self._status is not None:
            self._status.__exit__(kind, error, traceback)


def stage_clock(json_output: bool) -> StageClock:
    """The :class:`StageClock` of a command: standard output, or with ``--json`` standard error (standard output
    carries the JSON); shown only when that stream is a terminal.

    Parameters
    ----------
    json_output : bool
        Whether the command prints JSON on standard output.

    Returns
    -------
    StageClock
    """
    from .fem import progress_console

    return StageClock(progress_console(json_output))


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
