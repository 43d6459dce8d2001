"""The mechanism descriptions shipped with flexdyn, by name.

Each is a TOML file in ``flexdyn/mechanism/examples/`` whose comments state its design intent. This module
knows only the names and the paths (it imports nothing of the package but the input error);
:func:`flexdyn.mechanism.load_example` (in :mod:`~flexdyn.mechanism.loader`) loads one.

>>> EXAMPLES
('paper-lumped', 'single-hinge-lever', 'lever-1-3', 'parallelogram', 'bridge-amplifier')
>>> example_path("paper-lumped").name
'paper-lumped.toml'
"""

from __future__ import annotations

import difflib
from pathlib import Path

from ..errors import InputError

__all__ = ["EXAMPLES", "example_path"]

#: Names of the shipped examples, simplest first.
EXAMPLES = ("paper-lumped", "single-hinge-lever", "lever-1-3", "parallelogram", "bridge-amplifier")

_FOLDER = Path(__file__).with_name("examples")


def example_path(name: str) -> Path:
    """Path of the shipped example ``name`` (InputError for an unknown name)."""
    if name not in EXAMPLES:
        close = difflib.get_close_matches(name, EXAMPLES, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise InputError(f"unknown example {name!r}{hint}; examples are: {', '.join(EXAMPLES)}")
    return _FOLDER / f"{name}.toml"
