"""The ``flexdyn`` command line: a thin layer over the Python API.

Each module in this package adds one command to the app through its ``register(app)`` function. User errors
(:class:`flexdyn.errors.InputError`, bad options) print one message and exit with status 2, never a traceback.
"""

from __future__ import annotations

import functools
import importlib
import os
import pkgutil
import sys
import warnings

import typer
import typer.main

from ..errors import InputError
from . import _common

__all__ = ["app", "main"]

app = typer.Typer(
    name="flexdyn",
    help="Static and dynamic analysis of flexure-hinge mechanisms with damping.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)



def _version(value: bool) -> None:
    if value:
        from .. import __version__

        print(f"flexdyn {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
) -> None:
    """Static and dynamic analysis of flexure-hinge mechanisms with damping."""


for _module in sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_")):
    importlib.import_module(f"{__name__}.{_module}").register(app)


def _command(argv: list[str]) -> tuple[str | None, set[str] | None]:
    """The command ``argv`` runs and its flags (to name a Python parameter by its flag); (None, None) if unknown."""
    name = next((a for a in argv if not a.startswith("-")), None)
    command = typer.main.get_command(app).commands.get(name) if name else None
    if command is None:
        return None, None
    return name, {flag for param in command.params for flag in param.opts if flag.startswith("-")}


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    0 success; 2 bad input or bad options (one message naming the file, the entry, the value and the rule);
    130 interrupted; 1 an internal error, which is a bug in flexdyn: one line saying so (``FLEXDYN_DEBUG=1`` shows the
    traceback). NumPy's floating-point RuntimeWarnings are not printed: flexdyn checks its results and reports in its
    own words; flexdyn's own Python warnings (a fitted hinge model outside its range) print as one ``warning: ...``
    line on standard error (:func:`flexdyn.cli._common.show_warning`). A reader that closes the pipe early
    (``flexdyn check FILE | head -1``) ends the command quietly with status 0: it has the output it wanted.
    """
    try:
        status = _run(argv)
        sys.stdout.flush()  # output still buffered meets a closed pipe here, not in the interpreter's exit
    except BrokenPipeError:
        return _reader_gone()
    return status


def _reader_gone() -> int:
    """Status 0 after the reader of standard output closed the pipe, with the rest of the output discarded.

    What https://docs.python.org/3/library/signal.html#note-on-sigpipe recommends (standard output pointed at
    the null device, so that the flush at exit does not fail again), without setting SIGPIPE to SIG_DFL, which
    would also kill the process on a closed socket (the Dask workers of sweep and tolerance)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # standard output is not a file descriptor (captured): nothing to flush later
        pass
    return 0


def _run(argv: list[str] | None) -> int:
    """:func:`main` without the closed pipe (a :class:`BrokenPipeError` goes up to it)."""
    _common.loaded.clear()
    _common.warned.clear()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            # flexdyn's warnings about the model (a fit outside its range): one "warning: ..." line each, once
            warnings.showwarning = functools.partial(_common.show_warning, fallback=warnings.showwarning)
            # a name in a script the figure font lacks is drawn as boxes; matplotlib's warning per glyph says no more
            warnings.filterwarnings("ignore", message=r"Glyph \d+ .*missing from", category=UserWarning)
            # Standalone mode: typer reports bad options itself (usage message, status 2) and ends in SystemExit.
            app(args=argv, prog_name="flexdyn")
    except InputError as error:
        command, options = _command(sys.argv[1:] if argv is None else argv)
        print(f"flexdyn: error: {_common.user_message(error, command, options)}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise
    except SystemExit as done:
        if isinstance(done.__context__, BrokenPipeError):  # rich's console exits 1 when the pipe is closed
            raise done.__context__ from None
        if done.code is None or isinstance(done.code, int):
            return done.code or 0
        print(done.code, file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("flexdyn: interrupted", file=sys.stderr)
        return 130
    except Exception as error:
        if os.environ.get("FLEXDYN_DEBUG"):
            raise
        where = f" on {_common.loaded[-1]}" if _common.loaded else ""
        print(f"flexdyn: internal error{where}: {type(error).__name__}: {error}. This is a bug in flexdyn, not in "
              "your input: please report it with the command and the file (FLEXDYN_DEBUG=1 shows the traceback).",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
