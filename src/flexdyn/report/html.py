"""A self-contained HTML report: sections of text, tables and figures, one file that needs no network.

Figures are laid out once and rendered to SVG (embedded in the page as a ``data:`` URI, and written beside it
under ``figures/``) and, when the document is asked for them (``png=True``), PNG (written under ``figures/``
from the same layout: a second rendering of every figure, so off by default); the page has no external style
sheet, font or script. A tiny inline script marks
``<body data-rendered="N" data-images="M">`` with the number of images that decoded (naturalWidth > 0) out of
the number on the page, which is how the browser test checks what a reader sees.

Examples
--------
>>> import tempfile, pathlib
>>> doc = HtmlDocument("Demo")
>>> section = doc.section("Numbers")
>>> section.paragraph("Two rows.")
>>> _ = section.table(["x", "y"], [[1, 2.5], [2, 3.25]], caption="A table")
>>> out = pathlib.Path(tempfile.mkdtemp())
>>> path = doc.write(out, data={"x": [1, 2]})
>>> "<table" in path.read_text(), (out / "results.json").exists()
(True, True)
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..outputs import jsonable, write_json
from .document import Section, Table, format_number

__all__ = ["Figure", "HtmlDocument", "HtmlSection", "format_number", "jsonable", "table_html"]


_NUMERIC = re.compile(r"^[-+]?(\d[\d.]*|\.\d+)(e[-+]?\d+)?( ?%)?( ± [\d.e+-]+)?( \([-+][\d.]+ ?%\))?$")


def _cell(value, digits: int) -> str:
    text = format_number(value, digits)
    numeric = not isinstance(value, str) or _NUMERIC.match(text) is not None
    return f"<td class='n'>{html.escape(text)}</td>" if numeric else f"<td>{html.escape(text)}</td>"


def table_html(table: Table) -> str:
    """A :class:`~flexdyn.report.document.Table` as an HTML table (numbers right-aligned), notes below it.

    Parameters
    ----------
    table : Table
        The table.

    Returns
    -------
    str
        The HTML fragment.
    """
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in table.columns)
    body = "\n".join("<tr>" + "".join(_cell(c, table.digits) for c in row) + "</tr>" for row in table.rows)
    caption = f"<caption>{html.escape(table.title)}</caption>" if table.title else ""
    notes = "".join(f"<p class='note'>{html.escape(n)}</p>" for n in table.notes)
    return f"<table>{caption}<thead><tr>{head}</tr></thead><tbody>\n{body}\n</tbody></table>{notes}"


@dataclass
class Figure:
    """A rendered matplotlib figure: SVG (embedded, and written to ``figures/NAME.svg``) and PNG (``NAME.png``).

    Parameters
    ----------
    name : str
        File stem under ``figures/`` and the anchor ``fig-NAME`` on the page.
    png : bytes or None
        The PNG image, if one was drawn.
    svg : bytes
        The SVG document, embedded in the page as a ``data:`` URI.
    caption : str
        What the figure shows (also the image's alt text).
    """

    name: str
    png: bytes | None
    svg: bytes
    caption: str = ""

    @classmethod
    def from_matplotlib(cls, fig, name: str, caption: str = "", dpi: int = 110, png: bool = True) -> Figure:
        from .figures import render

        svg, image = render(fig, dpi=dpi, png=png)  # one layout for both formats; closes the figure
        return cls(name, image, svg, caption)

    def html(self) -> str:
        data = base64.b64encode(self.svg).decode("ascii")
        caption = html.escape(self.caption)
        name = html.escape(self.name)
        png = f" <a href='figures/{name}.png'>(PNG)</a>" if self.png is not None else ""
        return (f"<figure id='fig-{name}'><img alt='{caption or name}' "
                f"src='data:image/svg+xml;base64,{data}'><figcaption>{caption} "
                f"<a href='figures/{name}.svg'>(SVG)</a>{png}</figcaption></figure>")


@dataclass
class HtmlSection:
    """A titled part of the page being built; blocks appear in the order they are added.

    Parameters
    ----------
    title : str
        The heading.
    blocks : list
        Paragraphs, lists, tables and figures, in order.
    progress : callable, optional
        ``progress(stage)`` before each figure is drawn ("figure NAME").
    png : bool
        Also draw each figure as PNG.
    """

    title: str
    blocks: list[Any] = field(default_factory=list)
    progress: Callable[[str], None] | None = field(default=None, repr=False, compare=False)
    png: bool = False

    def paragraph(self, text: str) -> None:
        self.blocks.append(("p", text))

    def items(self, items, title: str = "") -> None:
        """A bulleted list (for assumptions, notes)."""
        self.blocks.append(("ul", (title, [str(i) for i in items])))

    def table(self, headers, rows, caption: str = "", notes=(), digits: int = 5) -> Table:
        """Add a table: cells are text or numbers (shown with ``digits`` significant figures)."""
        table = Table(caption, tuple(headers), tuple(tuple(r) for r in rows), tuple(notes), digits)
        self.blocks.append(table)
        return table

    def add(self, section: Section, figure_prefix: str = "") -> None:
        """Add the blocks of a :class:`~flexdyn.report.document.Section`, drawing its figures now.

        Parameters
        ----------
        section : Section
            Paragraphs, summary, tables, figures and assumptions, in that order.
        figure_prefix : str
            Put before each figure's name (its file stem under ``figures/``).
        """
        for text in section.paragraphs:
            self.paragraph(text)
        if section.summary:
            self.items(section.summary)
        self.blocks.extend(section.tables)
        for spec in section.figures:
            self.figure(spec.draw, f"{figure_prefix}{spec.name}", spec.caption)
        if section.assumptions:
            self.items(section.assumptions, "Assumptions")

    def figure(self, fig, name: str, caption: str = "") -> Figure:
        """Add a figure, rendered now (SVG, and PNG if the document wants it: :func:`flexdyn.report.figures.render`).

        Parameters
        ----------
        fig : matplotlib.figure.Figure, matplotlib.axes.Axes or callable
            The figure, or a function of no argument that draws it (then drawn after ``progress`` is told).
        name : str
            File stem under ``figures/`` and the anchor.
        caption : str
            What the figure shows.

        Returns
        -------
        Figure
        """
        if self.progress is not None:
            self.progress(f"figure {name}")
        figure = Figure.from_matplotlib(fig() if callable(fig) else fig, name, caption, png=self.png)
        self.blocks.append(figure)
        return figure

    def preformatted(self, text: str) -> None:
        self.blocks.append(("pre", text))

    def html(self, anchor: str) -> str:
        parts = [f"<section id='{anchor}'><h2>{html.escape(self.title)}</h2>"]
        for block in self.blocks:
            if isinstance(block, Table):
                parts.append(table_html(block))
            elif isinstance(block, Figure):
                parts.append(block.html())
            elif block[0] == "p":
                parts.append(f"<p>{html.escape(block[1])}</p>")
            elif block[0] == "pre":
                parts.append(f"<pre>{html.escape(block[1])}</pre>")
            else:
                title, items = block[1]
                head = f"<p class='list-title'>{html.escape(title)}</p>" if title else ""
                parts.append(head + "<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in items) + "</ul>")
        parts.append("</section>")
        return "\n".join(parts)

    @property
    def figures(self) -> list[Figure]:
        return [b for b in self.blocks if isinstance(b, Figure)]


_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; max-width: 1100px; margin: 2em auto;
       padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.7em; margin-bottom: 0.2em; } h2 { border-bottom: 2px solid #ccd; padding-bottom: 0.2em;
margin-top: 2em; } .subtitle { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.88em; }
th, td { border: 1px solid #bbc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #eef; } td.n { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
caption { caption-side: top; text-align: left; font-weight: 600; padding-bottom: 0.3em; }
figure { margin: 1.2em 0; } img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.88em; color: #444; } .note { font-size: 0.85em; color: #555; margin: 0.2em 0; }
pre { background: #f6f6f8; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
nav ol { columns: 2; font-size: 0.92em; } .list-title { font-weight: 600; margin-bottom: 0; }
"""

_RENDER_CHECK = """
<script>
(function () {
  function mark() {
    var images = document.images, decoded = 0;
    for (var i = 0; i < images.length; i++) { if (images[i].complete && images[i].naturalWidth > 0) decoded++; }
    document.body.setAttribute("data-rendered", String(decoded));
    document.body.setAttribute("data-images", String(images.length));
    document.body.setAttribute("data-tables", String(document.getElementsByTagName("table").length));
  }
  if (document.readyState === "complete") { mark(); } else { window.addEventListener("load", mark); }
})();
</script>
"""


class HtmlDocument:
    """Build a report section by section, then :meth:`write` it with its JSON results and figure files.

    Parameters
    ----------
    title : str
        The page's title and heading.
    subtitle : str
        A line under the heading (the source, the citation).
    progress : callable, optional
        ``progress(stage)`` before each figure is drawn ("figure NAME"), for a command's stages.
    png : bool
        Also draw every figure as PNG (``figures/NAME.png``) from the same layout; the page embeds the SVG, so
        by default no PNG is drawn (it would cost each figure a second rendering).

    Attributes
    ----------
    sections : list of HtmlSection
        The sections added with :meth:`section`, in order (the table of contents).
    """

    def __init__(self, title: str, subtitle: str = "", progress: Callable[[str], None] | None = None,
                 png: bool = False):
        self.title = title
        self.subtitle = subtitle
        self.progress = progress
        self.png = png
        self.sections: list[HtmlSection] = []

    def section(self, title: str) -> HtmlSection:
        section = HtmlSection(title, progress=self.progress, png=self.png)
        self.sections.append(section)
        return section

    def html(self) -> str:
        toc = "".join(f"<li><a href='#s{i + 1}'>{html.escape(s.title)}</a></li>"
                      for i, s in enumerate(self.sections))
        body = "\n".join(s.html(f"s{i + 1}") for i, s in enumerate(self.sections))
        subtitle = f"<p class='subtitle'>{html.escape(self.subtitle)}</p>" if self.subtitle else ""
        return (f"<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
                f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
                f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head>\n"
                f"<body data-rendered='0'>\n<h1>{html.escape(self.title)}</h1>{subtitle}\n"
                f"<nav><ol>{toc}</ol></nav>\n{body}\n{_RENDER_CHECK}</body></html>\n")

    @property
    def figures(self) -> list[Figure]:
        return [f for s in self.sections for f in s.figures]

    def write(self, folder: str | Path, data: dict | None = None, name: str = "report.html") -> Path:
        """Write ``name``, ``results.json`` (when ``data`` is given) and ``figures/*.svg`` (and ``.png``, if drawn)
        into ``folder``."""
        folder = Path(folder)
        (folder / "figures").mkdir(parents=True, exist_ok=True)
        for figure in self.figures:
            (folder / "figures" / f"{figure.name}.svg").write_bytes(figure.svg)
            if figure.png is not None:
                (folder / "figures" / f"{figure.name}.png").write_bytes(figure.png)
        if data is not None:
            write_json(folder / "results.json", data)
        path = folder / name
        path.write_text(self.html(), encoding="utf-8")
        return path
