"""What every command shares: the console, JSON on standard output, and the description files a command read.

Messages from the model layers (PRB, FE, comparison) name the entry but not the file, which they never see; the
command line loads every description through :func:`load_mechanism`, and :func:`name_the_file` puts the file in
front of such a message before it is printed.
"""

from __future__ import annotations

import json
import os
import sys
from typing import Any

from rich.console import Console

from ..outputs import jsonable

__all__ = ["console", "load_mechanism", "name_the_file", "print_json"]

# Piped or captured output has no terminal width; 120 columns keeps the wide tables (errata, comparisons) readable.
console = Console(highlight=False, markup=False, width=None if sys.stdout.isatty() or "COLUMNS" in os.environ else 120)


#: The description files the running command has loaded (reset by ``flexdyn.cli.main`` for every command).
loaded: list[str] = []


def load_mechanism(file: str, hinge_model: str | None = None):
    """The Mechanism of a file path or a shipped example name; the file is remembered to name it in errors."""
    from ..mechanism import load, resolve

    loaded.append(str(resolve(file)))
    return load(file, hinge_model=hinge_model)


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
    print(json.dumps(jsonable(data), indent=2))
