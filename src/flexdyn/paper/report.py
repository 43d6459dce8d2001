"""The reproduction as a list of sections, each a function returning a :class:`Section`.

A section is built from the sections before it (a mapping from key to :class:`Section`), so a later study
(PRB and FE of a drawn lever, identification) is added by writing one function and registering it::

    from flexdyn.paper import register_section, Section

    def prb_section(previous):
        lumped = previous["lumped"].result
        ...
        return Section(key="prb", title="...", tables=(...,), data={...})

    register_section("prb", prb_section)

The command line prints every section's summary and tables, merges the ``data`` of every section into the JSON
(at the top level for ``json_at_top`` sections, otherwise under the section's key) and writes the figures as
PNG
and SVG plus ``report.md`` and ``paper.json`` into the output folder.

Examples
--------
>>> t = Table("demo", ("a", "b"), (("1", "2"),))
>>> print(t.to_markdown())
**demo**
<BLANKLINE>
| a | b |
|---|---|
| 1 | 2 |
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..outputs import jsonable

__all__ = ["SECTIONS", "FigureSpec", "PaperReport", "Section", "Table", "register_section", "reproduce"]


@dataclass(frozen=True)
class Table:
    """A printable table: already formatted cells (strings), one tuple per row."""

    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    notes: tuple[str, ...] = ()

    def to_markdown(self) -> str:
        def cell(text: str) -> str:
            return str(text).replace("|", "\\|")

        lines = [f"**{self.title}**", "", "| " + " | ".join(cell(c) for c in self.columns) + " |",
                 "|" + "---|" * len(self.columns)]
        lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in self.rows]
        if self.notes:
            lines += [""] + [f"- {note}" for note in self.notes]
        return "\n".join(lines)

    def to_records(self) -> list[dict[str, str]]:
        return [dict(zip(self.columns, row, strict=True)) for row in self.rows]


@dataclass(frozen=True)
class FigureSpec:
    """A figure to write: ``draw()`` returns a matplotlib Figure (called only when files are written)."""

    name: str
    caption: str
    draw: Callable[[], Any]


@dataclass(frozen=True, eq=False)
class Section:
    """One part of the reproduction.

    Attributes
    ----------
    key : str
        Identifier, the JSON key of ``data`` unless ``json_at_top``.
    title : str
    summary : tuple of str
        Findings in sentences.
    tables : tuple of Table
    data : dict
        Machine-readable results, SI units.
    json_at_top : bool
        Merge ``data`` into the top level of the JSON instead of nesting it under ``key``.
    figures : tuple of FigureSpec
    assumptions : tuple of str
    result : object
        The typed result object the section was made from (e.g. a ``LumpedModel``), for later sections.
    """

    key: str
    title: str
    summary: tuple[str, ...] = ()
    tables: tuple[Table, ...] = ()
    data: dict[str, Any] = field(default_factory=dict)
    json_at_top: bool = False
    figures: tuple[FigureSpec, ...] = ()
    assumptions: tuple[str, ...] = ()
    result: Any = None

    def to_markdown(self) -> str:
        parts = [f"## {self.title}"]
        if self.summary:
            parts.append("\n".join(f"- {line}" for line in self.summary))
        parts += [table.to_markdown() for table in self.tables]
        if self.figures:
            parts.append("\n".join(f"![{f.caption}]({f.name}.svg)" for f in self.figures))
        if self.assumptions:
            parts.append("Assumptions:\n" + "\n".join(f"- {a}" for a in self.assumptions))
        return "\n\n".join(parts)


SectionBuilder = Callable[[Mapping[str, Section]], Section]

#: The sections in order: (key, builder). Extend with :func:`register_section`.
SECTIONS: list[tuple[str, SectionBuilder]] = []


def register_section(key: str, builder: SectionBuilder, *, after: str | None = None) -> None:
    """Add (or replace) a section; ``after`` places it after an existing key (default: at the end)."""
    existing = [k for k, _ in SECTIONS]
    if key in existing:
        SECTIONS[existing.index(key)] = (key, builder)
        return
    if after is None:
        SECTIONS.append((key, builder))
    else:
        SECTIONS.insert(existing.index(after) + 1, (key, builder))


@dataclass(frozen=True, eq=False)
class PaperReport:
    """Every section of the reproduction, in order."""

    sections: tuple[Section, ...]

    def __getitem__(self, key: str) -> Section:
        for section in self.sections:
            if section.key == key:
                return section
        raise KeyError(key)

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {}
        for section in self.sections:
            if section.json_at_top:
                data.update(section.data)
            else:
                data[section.key] = section.data
        return jsonable(data)

    def to_markdown(self) -> str:
        from .inputs import CITATION

        head = ("# The seed paper reproduced by flexdyn\n\n"
                f"{CITATION}\n\nFigures are in this folder as PNG and SVG; `paper.json` holds the numbers.")
        return head + "\n\n" + "\n\n".join(s.to_markdown() for s in self.sections) + "\n"

    def write(self, folder: str | Path, rendered: dict[str, tuple[bytes, bytes]] | None = None) -> list[Path]:
        """Write figures (PNG and SVG), ``report.md`` and ``paper.json`` into ``folder``; returns the paths.

        ``folder`` should be a staging folder (see :func:`flexdyn.outputs.output_folder`) so that a failure
        leaves nothing half-written. ``rendered`` maps a figure's name to its ``(svg, png)`` bytes when the
        caller has drawn it already (the HTML report): it is then written as it is, not drawn a second time.
        Otherwise each figure is laid out once (constrained layout), the layout frozen, and both formats saved.
        """
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        folder = Path(folder)
        rendered = rendered or {}
        written = []
        for section in self.sections:
            for spec in section.figures:
                svg_png = rendered.get(spec.name)
                if svg_png is not None:
                    for suffix, data in zip(("svg", "png"), svg_png, strict=True):
                        path = folder / f"{spec.name}.{suffix}"
                        path.write_bytes(data)
                        written.append(path)
                    continue
                fig = spec.draw()
                try:
                    fig.draw_without_rendering()
                    fig.set_layout_engine("none")  # the PNG and the SVG share one layout
                    for suffix in ("png", "svg"):
                        path = folder / f"{spec.name}.{suffix}"
                        fig.savefig(path, dpi=150)
                        written.append(path)
                finally:
                    plt.close(fig)
        (folder / "report.md").write_text(self.to_markdown())
        (folder / "paper.json").write_text(json.dumps(self.to_json(), indent=2) + "\n")
        return [*written, folder / "report.md", folder / "paper.json"]


def reproduce(keys: list[str] | None = None) -> PaperReport:
    """Build the sections (all registered ones, or those in ``keys`` and what they need before them)."""
    known = [k for k, _ in SECTIONS]
    for key in keys or ():
        if key not in known:
            raise InputError(f"paper section {key!r} does not exist; sections are: {', '.join(known)}")
    built: dict[str, Section] = {}
    for key, builder in SECTIONS:
        built[key] = builder(built)
        if keys is not None and all(k in built for k in keys):
            break
    chosen = built if keys is None else {k: built[k] for k in keys}
    return PaperReport(tuple(chosen.values()))
