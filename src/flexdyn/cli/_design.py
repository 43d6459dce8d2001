"""What the design-loop commands (sweep, tolerance, optimize, update) share: their options and the progress bar.

Each option is declared once here, as :func:`flexdyn.cli._common.set_option` is, and used in a signature as
``outputs: str = outputs_option()``.
"""

from __future__ import annotations

import contextlib
import logging

import typer

from ..errors import InputError

__all__ = ["check_chunk", "chunk_option", "force_option", "force_value", "hinge_model_option", "outputs_option",
           "progress_bar", "quiet_interrupt", "safety_factor_option", "scheduler_option", "workers_option"]

OUTPUTS = "f1..f6, amplification, stroke, stroke_angle, max_stress, K_eq, J_eq"


def outputs_option():
    """``--outputs f1,stroke,...`` (default f1).

    >>> outputs_option().param_decls
    ('--outputs',)
    """
    return typer.Option("f1", "--outputs", help=f"Comma-separated outputs: {OUTPUTS}.")


def hinge_model_option():
    """``--hinge-model NAME``: overrides the description's hinge model."""
    return typer.Option(None, "--hinge-model", help="Overrides the description's hinge model.")


def safety_factor_option():
    """``--safety-factor`` (default 2): the allowable stress is the yield strength over it."""
    return typer.Option(2.0, "--safety-factor", help="Allowable stress = yield / this (stroke).")


def force_option():
    """``--force`` (default 1 N): the force at the input port for max_stress, a quantity (:func:`force_value`)."""
    return typer.Option("1 N", "--force", help="Force at the input port for max_stress: a quantity, "
                        "'2 N', '0.5 kN' (a bare number is N), > 0.")


def force_value(text: str) -> float:
    """``--force`` in N: a quantity (a bare number is N, the SI unit), finite and > 0 (0 N gives no stress).

    >>> force_value("0.5 kN")
    500.0
    >>> force_value("0")
    Traceback (most recent call last):
    ...
    flexdyn.errors.InputError: --force '0': must be a force > 0 (e.g. '1 N'); 0 N loads nothing, so max_stress \
would be 0
    """
    from ..units import to_si

    try:
        value = float(to_si(text, "N", name="--force"))
    except InputError as error:
        raise InputError(str(error), parameter="force") from None  # "--force = '2 m' is a length, expected..."
    if not value > 0:
        raise InputError(f"--force {text!r}: must be a force > 0 (e.g. '1 N'); {value:g} N loads nothing, so "
                         "max_stress would be 0" if value == 0 else f"--force {text!r}: must be a force > 0 "
                         "(e.g. '1 N'), not negative", parameter="force")
    return value


def scheduler_option():
    """``--scheduler tcp://HOST:8786``: a running dask scheduler instead of a local cluster."""
    return typer.Option(None, "--scheduler", help="A running dask scheduler, tcp://HOST:8786 (default: a local "
                        "cluster, one worker process per core, or this process for a run under about 5 s of work).")


def workers_option():
    """``--workers N``: local worker processes."""
    return typer.Option(None, "--workers", help="Local worker processes (default: one per core; given, a local "
                        "cluster even for a small run).")


def chunk_option():
    """``--chunk N``: designs per dask task."""
    return typer.Option(None, "--chunk", help="Designs per task (default: by the analysis).")


def check_chunk(chunk: int | None) -> None:
    """Refuse a ``--chunk`` below 1.

    >>> check_chunk(0)
    Traceback (most recent call last):
    ...
    flexdyn.errors.InputError: --chunk 0: must be >= 1
    """
    if chunk is not None and chunk < 1:
        raise InputError(f"--chunk {chunk}: must be >= 1", parameter="chunk")


@contextlib.contextmanager
def quiet_interrupt():
    """On Ctrl-C, hold back every log record from then on (dask's scheduler and comms log the cancelled run at
    ERROR while the process exits with status 130): the terminal shows only flexdyn's own line."""
    try:
        yield
    except KeyboardInterrupt:
        logging.disable(logging.CRITICAL)
        raise


class progress_bar:
    """A rich bar of designs done, failed, rate and time left on standard error; nothing when ``show`` is False."""

    def __init__(self, show: bool, what: str = "designs") -> None:
        self.show = show
        self.what = what
        self._progress = None
        self._task = None

    def __enter__(self):
        if self.show:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._progress = Progress(TextColumn(self.what), BarColumn(), MofNCompleteColumn(),
                                      TextColumn("{task.fields[failed]} failed"),
                                      TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TimeRemainingColumn(),
                                      console=Console(stderr=True), transient=True)
            self._progress.start()
        return self.update

    def update(self, done: int, failed: int, total: int) -> None:
        """Show ``done`` of ``total`` designs, ``failed`` of them invalid."""
        if self._progress is None:
            return
        if self._task is None:
            self._task = self._progress.add_task(self.what, total=total, completed=done, failed=failed, rate="",
                                                 start_done=done)
            return
        task = self._progress.tasks[0]
        elapsed = task.elapsed or 0.0
        new = done - task.fields["start_done"]
        rate = f"{new / elapsed:.3g}/s" if elapsed > 0 and new > 0 else ""
        self._progress.update(self._task, completed=done, failed=failed, rate=rate)

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.stop()
