"""The real measurements the tests use, found by one rule for every test.

The five pyFRF impact records ship inside the package (``src/flexdyn/data/pyfrf-impacts/``, MIT licence), so
:func:`shared_data` finds them in every checkout and never skips. A name that is not shipped is looked for in
``../shared/data`` beside the repository: absent there, the calling test skips on a developer's machine and
fails under ``CI=true`` (the CI run always has the shared data, and a silent skip would hide a lost check).
"""

from __future__ import annotations

from pathlib import Path

from _require import missing

from flexdyn.data import DATA_FOLDER

__all__ = ["DATA_ROOT", "SHIPPED_ROOT", "shared_data"]

#: the data sets shipped with the package
SHIPPED_ROOT = DATA_FOLDER
#: ``../shared/data`` beside the repository root, for data that are not shipped
DATA_ROOT = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def shared_data(name: str) -> Path:
    """The path of ``name`` (a file or a folder, e.g. ``"pyfrf-impacts/measurements_1.npy"``): the shipped copy
    when there is one, else ``DATA_ROOT / name``; skip the calling test if that is absent too, fail it instead
    under ``CI=true``."""
    for root in (SHIPPED_ROOT, DATA_ROOT):
        if (root / name).exists():
            return root / name
    missing(f"data {name!r}", f"not shipped (in {SHIPPED_ROOT}) and not found at {DATA_ROOT / name}; the CI run "
            "always has the shared data")
