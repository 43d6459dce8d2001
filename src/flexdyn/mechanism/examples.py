"""The mechanism descriptions shipped with flexdyn, by name.

Each is a TOML file in ``flexdyn/mechanism/examples/`` whose comments state its design intent.

>>> EXAMPLES
('paper-lumped', 'single-hinge-lever', 'lever-1-3', 'parallelogram', 'bridge-amplifier')
>>> load_example("paper-lumped").lumped.inertia
0.00183
"""

from __future__ import annotations

import difflib
from pathlib import Path

from ..errors import InputError

__all__ = ["EXAMPLES", "example_path", "load_example"]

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


def load_example(name: str, *, hinge_model: str | None = None):
    """Load the shipped example ``name``; ``Mechanism.source`` is ``"example:NAME"``."""
    from .loader import load_file

    return load_file(example_path(name), source=f"example:{name}", hinge_model=hinge_model)
