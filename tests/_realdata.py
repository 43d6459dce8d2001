"""The shared real measurements (``../shared/data`` next to the repository), found by one rule for every test.

A test that needs them calls :func:`shared_data`: it skips when the data are absent on a developer's machine,
and fails when ``CI=true``, because the CI run always has them and a silent skip there would hide a lost check.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

__all__ = ["DATA_ROOT", "shared_data"]

#: ``../shared/data`` beside the repository root
DATA_ROOT = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def shared_data(name: str) -> Path:
    """The path of ``DATA_ROOT / name`` (a file or a folder, e.g. ``"pyfrf-impacts/measurements_1.npy"``); skip
    the calling test if it is absent, fail it instead under ``CI=true``."""
    path = DATA_ROOT / name
    if path.exists():
        return path
    reason = f"shared data {name!r} not found at {path}"
    if os.environ.get("CI", "").strip().lower() == "true":
        pytest.fail(f"{reason}; CI=true and the CI run always has the shared data", pytrace=False)
    pytest.skip(reason)
