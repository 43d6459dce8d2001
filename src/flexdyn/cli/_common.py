"""What every command shares: the console, JSON on standard output, the description files a command read, and
the flags of the Python parameters.

Messages from the model layers (PRB, FE, comparison) name the entry but not the file, which they never see; the
command line loads every description through :func:`load_mechanism`, and :func:`name_the_file` puts the file in
front of such a message before it is printed.

Messages from the Python API name the Python parameter (``band=(10, 5): need 0 <= lo < hi``) and carry it as
:attr:`flexdyn.errors.InputError.parameter`; :func:`user_message` shows it as the command's flag (``--band (10,
5): need 0 <= lo < hi``): the flag in :data:`FLAGS` for that command, else ``--`` and the parameter with dashes
for underscores, when the command has that flag.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from collections.abc import Collection
from typing import Any

import typer
from rich.console import Console

from ..errors import InputError

__all__ = ["FLAGS", "SET_HELP", "console", "flag_of", "load_mechanism", "name_the_file", "parse_set", "print_json",
           "set_option", "show_warning", "user_message"]

# Piped or captured output has no terminal width; 120 columns keeps the wide tables (errata, comparisons) readable.
console = Console(highlight=False, markup=False, width=None if sys.stdout.isatty() or "COLUMNS" in os.environ else 120)


#: Per command, the flag of each Python parameter whose flag is not ``--`` + the parameter with ``-`` for ``_``;
#: ``"*"``: of every command.
FLAGS: dict[str, dict[str, str]] = {
    "*": {"target": "--out"},
    "compare": {"n_modes": "--modes"},
    "fem": {"n_modes": "--modes"},
    "report": {"n_modes": "--modes"},
    "simulate": {"excitations": "--excite"},
}

#: The description files the running command has loaded (reset by ``flexdyn.cli.main`` for every command).
loaded: list[str] = []

#: The warnings in flexdyn's own words the running command has printed (reset by ``flexdyn.cli.main``).
warned: set[str] = set()

#: The Python warnings shown as one ``warning: ...`` line: flexdyn's statements about the user's model.
OWN_WARNINGS = ("FitRangeWarning",)

_PYTHON_SHOWWARNING = warnings.showwarning


#: The help of ``--set``, the same on every command (``\\[`` : rich would take ``[parameters]`` for markup).
SET_HELP = ("Override a parameter of the file's \\[parameters] table, or any single value by its path: NAME=VALUE, "
            "e.g. --set t=0.5mm, --set hinge.H1.profile.t=0.55mm, --set plate.thickness=8mm (repeatable; bare "
            "numbers are SI).")


def set_option():
    """The ``--set NAME=VALUE`` option (repeatable) for a command's signature: ``set_: list[str] = set_option()``.

    >>> set_option().param_decls
    ('--set',)
    """
    return typer.Option(None, "--set", help=SET_HELP, metavar="NAME=VALUE")


def parse_set(values: Collection[str] | None) -> dict[str, str]:
    """The ``--set`` values as overrides (name or path -> value text), refusing malformed ones (exit status 2).

    >>> parse_set(["t=0.5 mm", "hinge.H1.profile.R = 4 mm"])
    {'t': '0.5 mm', 'hinge.H1.profile.R': '4 mm'}
    >>> parse_set(["t"])
    Traceback (most recent call last):
    ...
    flexdyn.errors.InputError: --set 't': expected NAME=VALUE, e.g. --set t=0.5mm or --set hinge.H1.profile.t=0.5mm
    """
    overrides: dict[str, str] = {}
    for text in values or ():
        name, sep, value = text.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name or not value:
            raise InputError(f"--set {text!r}: expected NAME=VALUE, e.g. --set t=0.5mm or --set "
                             "hinge.H1.profile.t=0.5mm", parameter="overrides")
        if name in overrides:
            raise InputError(f"--set {text!r}: {name} is set twice (--set {name}={overrides[name]} before)",
                             parameter="overrides")
        overrides[name] = value
    return overrides


def load_mechanism(file: str, hinge_model: str | None = None, overrides: Collection[str] | None = None):
    """The Mechanism of a file path or a shipped example name, with the ``--set`` values ``overrides``
    (``NAME=VALUE`` texts); the file is remembered to name it in errors."""
    from ..mechanism import load, resolve

    loaded.append(str(resolve(file)))
    parsed = parse_set(overrides)
    given = {"overrides": parsed, "override_option": "--set"} if parsed else {}
    return load(file, hinge_model=hinge_model, hinge_model_option="--hinge-model", **given)


def show_warning(message, category, filename, lineno, file=None, line=None, *, fallback=None) -> None:
    """Show a Python warning the command line's way (for ``warnings.showwarning``).

    flexdyn's own warnings about the model (:data:`OWN_WARNINGS`, e.g. a fitted hinge model outside its range)
    print as one ``warning: ...`` line on standard error, once per command however many times the model is
    evaluated, without Python's source line; any other warning goes to ``fallback`` (Python's default display).

    >>> import sys
    >>> from flexdyn.hinges.fitted import FitRangeWarning
    >>> warned.clear()
    >>> for _ in range(2):
    ...     show_warning(FitRangeWarning("warning: fit-3d (leaf): b/t = 64 outside 1-32"), FitRangeWarning,
    ...                  "assembly.py", 377, file=sys.stdout)
    warning: fit-3d (leaf): b/t = 64 outside 1-32
    >>> warned.clear()
    """
    if category.__name__ not in OWN_WARNINGS or not category.__module__.startswith("flexdyn."):
        (fallback or _PYTHON_SHOWWARNING)(message, category, filename, lineno, file, line)
        return
    text = str(message)
    text = text if text.startswith("warning: ") else f"warning: {text}"
    if text in warned:
        return
    warned.add(text)
    print(text, file=sys.stderr if file is None else file)


def name_the_file(message: str) -> str:
    """``message`` with the last loaded description in front, unless it names that file already.

    >>> loaded[:] = ["lever.toml"]
    >>> name_the_file("hinge 'H1': no profile"), name_the_file("lever.toml: hinge 'H1': t = 0 mm")
    ("lever.toml: hinge 'H1': no profile", "lever.toml: hinge 'H1': t = 0 mm")
    >>> loaded.clear()
    """
    if not loaded or message.startswith(loaded[-1]):
        return message
    return f"{loaded[-1]}: {message}"


def print_json(data: Any) -> None:
    """Print ``data`` as JSON on standard output (no rich markup, so it pipes cleanly)."""
    from ..outputs import jsonable  # numpy: not at start-up

    print(json.dumps(jsonable(data), indent=2))


def flag_of(parameter: str, command: str | None = None, options: Collection[str] | None = None) -> str | None:
    """The flag of the Python parameter ``parameter`` in ``command``, or None when the command has no such flag.

    ``options`` are the command's flags (all of them when None is given): a parameter whose default flag is not
    among them (a parameter of a function the command calls inside) keeps its Python name.

    >>> flag_of("band"), flag_of("hinge_model"), flag_of("n_modes", "fem"), flag_of("seed", "fem", ["--modes"])
    ('--band', '--hinge-model', '--modes', None)
    >>> flag_of("target", "simulate", ["--out"]), flag_of("target", "check", ["--json"])
    ('--out', None)
    """
    explicit = FLAGS.get(command or "", {}).get(parameter) or FLAGS["*"].get(parameter)
    if explicit is not None and (options is None or explicit in options):
        return explicit
    flag = "--" + parameter.replace("_", "-")
    return flag if options is None or flag in options else None


def _with_flag(message: str, parameter: str, flag: str) -> str:
    """``message`` with its leading Python parameter (``name=value``, ``name = value``, ``name:``) as ``flag``."""
    if message.startswith(parameter + "="):
        return f"{flag} {message[len(parameter) + 1:]}"
    rest = message[len(parameter):]
    if message.startswith(parameter) and not (rest[:1].isalnum() or rest[:1] == "_"):
        return flag + rest
    return message


def user_message(error: InputError, command: str | None = None, options: Collection[str] | None = None) -> str:
    """The message of ``error`` as the command line prints it: the Python parameter it begins with shown as the
    command's flag (:func:`flag_of`), and the file in front (:func:`name_the_file`).

    A message that does not begin with its parameter (or names the flag already) is printed as it is.

    >>> error = InputError("band=(10, 5): need 0 <= lo < hi", parameter="band")
    >>> user_message(error, "damping")
    '--band (10, 5): need 0 <= lo < hi'
    >>> user_message(InputError("n_modes=7: must be between 1 and 5", parameter="n_modes"), "fem", ["--modes"])
    '--modes 7: must be between 1 and 5'
    >>> user_message(InputError("safety_factor = 0.5, must be >= 1", parameter="safety_factor"))
    '--safety-factor = 0.5, must be >= 1'
    """
    message = str(error)
    parameter = getattr(error, "parameter", None)
    flag = flag_of(parameter, command, options) if parameter else None
    if flag is not None and not message.startswith(flag):
        message = _with_flag(message, parameter, flag)
    return name_the_file(message)
