"""What every command shares: the console, JSON output, quantity options."""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import asdict, is_dataclass
from typing import Any

import numpy as np
from rich.console import Console

__all__ = ["console", "print_json", "to_jsonable"]

# Piped or captured output has no terminal width; 120 columns keeps the wide tables (errata, comparisons) readable.
console = Console(highlight=False, width=None if sys.stdout.isatty() or "COLUMNS" in os.environ else 120)


def to_jsonable(value: Any) -> Any:
    """Numpy arrays, numpy scalars, dataclasses and tuples to plain JSON types; NaN and inf to None."""
    if is_dataclass(value) and not isinstance(value, type):
        return to_jsonable(asdict(value))
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(data: Any) -> None:
    """Print ``data`` as JSON on standard output (no rich markup, so it pipes cleanly)."""
    print(json.dumps(to_jsonable(data), indent=2))
