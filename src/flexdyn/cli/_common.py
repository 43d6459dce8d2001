"""What every command shares: the console and JSON on standard output."""

from __future__ import annotations

import json
import os
import sys
from typing import Any

from rich.console import Console

from ..outputs import jsonable

__all__ = ["console", "print_json"]

# Piped or captured output has no terminal width; 120 columns keeps the wide tables (errata, comparisons) readable.
console = Console(highlight=False, markup=False, width=None if sys.stdout.isatty() or "COLUMNS" in os.environ else 120)


def print_json(data: Any) -> None:
    """Print ``data`` as JSON on standard output (no rich markup, so it pipes cleanly)."""
    print(json.dumps(jsonable(data), indent=2))
