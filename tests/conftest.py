"""Markers of the suite, registered under ``--strict-markers`` (a misspelt marker is an error, not a new one).

- ``calculix``: needs Debian's ``ccx`` (the independent FE reference);
- ``browser``: needs chromium (the report opened in a real browser);
- ``realdata``: reads measured records;
- ``slow``: takes more than a few seconds (FE in 3D, notebooks, whole reports, fuzzing, kill tests).

The fast loop while working is ``.venv/bin/python -m pytest -q -m "not slow"``; CI runs everything. A missing
tool or data set skips on a developer's machine and fails under ``CI=true`` (``tests/_require.py``). Whole modules
are marked here by what they need, so the rule lives in one place.

Property tests (hypothesis) draw the same examples on every run (``derandomize``): a suite must pass or fail the
same way on every machine and every run. Exploring new examples at random is ``bench/fuzz.py``'s job (10^4 of
each kind per run), and what it finds becomes a regression test.
"""

from __future__ import annotations

import pytest
from hypothesis import settings

settings.register_profile("flexdyn", derandomize=True, database=None)
settings.load_profile("flexdyn")

MARKERS = {
    "calculix": "needs CalculiX (ccx): skipped without it, failed under CI=true",
    "browser": "needs chromium: skipped without it, failed under CI=true",
    "realdata": "reads measured records (shipped in the package)",
    "slow": "takes more than a few seconds; deselect with -m 'not slow' for the fast loop",
}

#: Modules marked whole, by what all (or nearly all) of their tests need or cost.
MODULE_MARKERS = {
    "test_fem_calculix.py": ("calculix", "slow"),
    "test_identify_real.py": ("realdata", "slow"),
    "test_identify_cli.py": ("realdata",),
    "test_fem_3d.py": ("slow",),
    "test_notebooks.py": ("slow",),
    "test_fuzz.py": ("slow",),
    "test_outputs.py": ("slow",),
    "test_identify_montecarlo.py": ("slow",),
    "test_examples_prb_vs_fe.py": ("slow",),
    "test_report_paper_study.py": ("slow",),
    "test_paper.py": ("slow",),
    "test_docs.py": ("slow",),
}


def pytest_configure(config):
    for name, text in MARKERS.items():
        config.addinivalue_line("markers", f"{name}: {text}")


def pytest_collection_modifyitems(config, items):
    for item in items:
        for name in MODULE_MARKERS.get(item.path.name, ()):
            item.add_marker(getattr(pytest.mark, name))
