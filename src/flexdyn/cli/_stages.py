"""Progress of a long command on a terminal: each stage and its wall time (:class:`StageClock`).

Every long command's clock, in a module that imports no command (so ``analyze``, which ``compare`` imports, has
it without an import cycle through ``report`` -> ``compare`` -> ``analyze``).
"""

from __future__ import annotations

import time

__all__ = ["StageClock", "stage_clock"]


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
