"""Reports: figures, tables, a self-contained HTML page and the JSON of every result.

:mod:`~flexdyn.report.html`
    the HTML writer (figures embedded, no network needed), tables and number formatting
:mod:`~flexdyn.report.figures`
    the mechanism drawn with its hinges, mode shapes, hinge stiffness, damped responses
:mod:`~flexdyn.report.mechanism`
    the report of one mechanism from :func:`flexdyn.compare.study.compare_mechanism`
:mod:`~flexdyn.report.paper_study`
    the whole study of the seed paper as one report (what ``flexdyn paper`` writes)
:mod:`~flexdyn.report.versions`
    the versions of flexdyn and its dependencies
"""

from .html import HtmlDocument, format_number, jsonable
from .mechanism import hinge_stiffness_table, mechanism_document, write_mechanism_report
from .paper_study import PaperStudy, paper_study
from .versions import versions

__all__ = [
    "HtmlDocument",
    "PaperStudy",
    "format_number",
    "hinge_stiffness_table",
    "jsonable",
    "mechanism_document",
    "paper_study",
    "versions",
    "write_mechanism_report",
]
