"""The seed paper (Nguyen, Nguyen & Pham 2020) reproduced, corrected and explained.

The reproduction is a list of sections (:data:`SECTIONS`), each a function of the sections before it returning
a
:class:`Section` with a summary, tables, JSON data, figures and assumptions. :func:`reproduce` builds them;
``flexdyn paper`` prints them and writes their figures. The lumped-level sections are ``lumped`` (hinge
stiffness,
K_eq, J_eq, omega_n, f_n, c_c, c), ``accelerometer`` (the added inertia behind the measured 39.4 Hz),
``table5``
(the paper's Table 5 next to the exact closed form), ``responses`` (figures) and ``errata`` (every printed
number
with flexdyn's value and a note). Later studies register further sections with :func:`register_section`.

Examples
--------
>>> report = reproduce(["lumped"])
>>> data = report.to_json()
>>> round(data["K_eq"], 2), round(data["f_n"], 2)
(417.14, 75.99)
"""

from . import sections as _sections  # noqa: F401  (registers the lumped-level sections)
from .accelerometer import AccelerometerEffect, accelerometer_effect
from .inputs import CITATION, HINGES, INPUTS, TABLE5
from .lumped import DampingCase, LumpedModel, lumped_model
from .report import SECTIONS, FigureSpec, PaperReport, Section, Table, register_section, reproduce
from .table5 import PeakSystem, Table5Recomputation, implied_by_printed, recompute_table5

__all__ = [
    "CITATION",
    "HINGES",
    "INPUTS",
    "SECTIONS",
    "TABLE5",
    "AccelerometerEffect",
    "DampingCase",
    "FigureSpec",
    "LumpedModel",
    "PaperReport",
    "PeakSystem",
    "Section",
    "Table",
    "Table5Recomputation",
    "accelerometer_effect",
    "implied_by_printed",
    "lumped_model",
    "recompute_table5",
    "register_section",
    "reproduce",
]
