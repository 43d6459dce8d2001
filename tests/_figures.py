"""What every figure of a report must satisfy, checked on the matplotlib Figure before it is saved.

:func:`figure_problems` lists, in words, what is wrong with one figure: a numeric axis without a label ending in
its unit in brackets ("x (mm)", "(1)" for a ratio), a title or legend entry with a doubled word ("output
output", "FE transient: FE transient:"), a title cut off by the figure's edge. :func:`checking_figures` wraps
:func:`flexdyn.report.figures.render` (which every report figure goes through, once) so that a whole report
run collects the problems of all its figures.
"""

from __future__ import annotations

import contextlib
import re

import pytest

__all__ = ["checking_figures", "doubled", "figure_problems"]

_UNIT = re.compile(r"\([^()]+\)\s*$")  # a label ends with its unit in brackets
_DOUBLED_WORD = re.compile(r"\b([A-Za-z]{2,})\b[\s:,;]+\1\b", re.IGNORECASE)
_DOUBLED_PHRASE = re.compile(r"(\b[A-Za-z][\w ]{2,}:)\s*\1", re.IGNORECASE)


def doubled(text: str) -> str | None:
    """The doubled word or phrase in ``text`` ("output output", "FE transient: FE transient:"), or None."""
    found = _DOUBLED_PHRASE.search(text) or _DOUBLED_WORD.search(text)
    return found.group(0) if found else None


def _numeric_ticks(axis) -> bool:
    """Whether an axis shows numeric tick labels (not hidden by a shared axis, not category names)."""
    labels = [t.get_text() for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
    if not labels:
        return False
    return all(re.fullmatch(r"[−\-+0-9.,e ×^{}$\\mathrtimes]+", text) for text in labels)


def figure_problems(fig, name: str = "") -> list[str]:
    """What is wrong with ``fig`` (an empty list when nothing is)."""
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    frame = fig.bbox
    problems = []
    titles = [fig._suptitle] if fig._suptitle is not None else []
    for ax in fig.axes:
        titles += [ax.title]
        if not ax.axison:
            continue
        for which, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            label = axis.get_label().get_text()
            if _numeric_ticks(axis) and not _UNIT.search(label):
                problems.append(f"{name}: {which} axis labelled {label!r}, no unit in brackets")
        legend = ax.get_legend()
        for text in legend.get_texts() if legend is not None else ():
            if doubled(text.get_text()):
                problems.append(f"{name}: legend entry {text.get_text()!r} repeats {doubled(text.get_text())!r}")
    for legend in fig.legends:
        for text in legend.get_texts():
            if doubled(text.get_text()):
                problems.append(f"{name}: legend entry {text.get_text()!r} repeats {doubled(text.get_text())!r}")
    for title in titles:
        text = title.get_text()
        if not text:
            continue
        if doubled(text):
            problems.append(f"{name}: title {text!r} repeats {doubled(text)!r}")
        box = title.get_window_extent(renderer)
        if box.x0 < frame.x0 - 1 or box.x1 > frame.x1 + 1 or box.y1 > frame.y1 + 1:
            problems.append(f"{name}: title {text!r} is cut off by the figure's edge")
    return problems


@contextlib.contextmanager
def checking_figures():
    """Collect ``{figure name: problems}`` of every figure rendered through ``flexdyn.report.figures.render``.

    The name is the order of rendering plus the first title found (the report's file names are given later).
    """
    from flexdyn.report import figures

    found: dict[str, list[str]] = {}
    original = figures.render

    def checked(fig, *args, **kwargs):
        fig = getattr(fig, "figure", fig)
        title = next((t for t in [fig._suptitle, *(ax.title for ax in fig.axes)] if t is not None
                      and t.get_text()), None)
        name = f"#{len(found) + 1} {title.get_text() if title is not None else '(untitled)'}"
        found[name] = figure_problems(fig, name)
        return original(fig, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(figures, "render", checked)
        yield found
