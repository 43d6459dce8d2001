"""One rule for a test whose tool or data is missing: skip it on a developer's machine, fail it under ``CI=true``.

CI installs everything the suite uses (``./setup.sh --test``: CalculiX, chromium) and has the data, so a skip
there would hide a lost check; a developer without them still gets a green run of everything else.

>>> missing("a tool", "install it", environ={"CI": "true"})
Traceback (most recent call last):
...
Failed: CI=true but a tool is missing: install it
"""

from __future__ import annotations

import os

import pytest

__all__ = ["missing", "on_ci"]


def on_ci(environ=os.environ) -> bool:
    """Is this the CI run (``CI=true``)?"""
    return environ.get("CI", "").strip().lower() == "true"


def missing(what: str, hint: str, environ=os.environ):
    """Skip the calling test because ``what`` is missing here; under ``CI=true`` fail it instead."""
    if on_ci(environ):
        pytest.fail(f"CI=true but {what} is missing: {hint}", pytrace=False)
    pytest.skip(f"{what} is missing ({hint})")
