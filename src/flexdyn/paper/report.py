"""The reproduction as a list of registered sections, each a function returning a :class:`Section`.

A section is built from the sections before it (a :class:`Built` mapping from key to :class:`Section`, which
also carries the run's ``seed`` and ``say(stage)`` progress), so a later study is added by writing one function
and registering it::

    from flexdyn.paper import register_section, Section

    def prb_section(previous):
        lumped = previous["lumped"].result
        ...
        return Section(key="prb", title="...", tables=(...,), data={...})

    register_section("prb", prb_section)

The lumped level (:data:`LUMPED_KEYS`) is registered by :mod:`flexdyn.paper.sections`; the rest of the study
(the drawn lever by PRB and FE, the emulated experiment, Table 5 and the figures redone) by
:mod:`flexdyn.paper.lever`, :mod:`flexdyn.paper.experiment` and :mod:`flexdyn.paper.dynamics`.
:class:`Section`, :class:`Table` and :class:`FigureSpec` are the report layer's (:mod:`flexdyn.report.document`):
this package computes, ``report`` renders. The command line prints every section's summary and tables, merges
the ``data`` of every section into the JSON (at the top level for ``json_at_top`` sections, otherwise under the
section's key) and writes the figures as SVG (PNG on request) plus ``report.md`` and ``paper.json``.

Examples
--------
>>> report = reproduce(["lumped"])
>>> [section.key for section in report.sections]
['lumped']
>>> print(report["lumped"].tables[1].to_markdown().splitlines()[4])
| K_eq | 417.142 | N m/rad | K1 + 12 K2 + 9 K3 (Eq. 10) |
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError, lookup
from ..outputs import jsonable
from ..report.document import FigureSpec, Section, Table

__all__ = ["LUMPED_KEYS", "SECTIONS", "Built", "FigureSpec", "PaperReport", "Section", "Table", "register_section",
           "reproduce"]


class Built(Mapping):
    """The sections built so far (key -> :class:`Section`), and the settings of the run a builder may need.

    Parameters
    ----------
    sections : dict
        Key -> Section, in the order built.
    seed : int
        Seed of anything random (the emulated experiment's noise).
    progress : callable, optional
        ``progress(stage)``, called by a builder before each slow stage.
    """

    def __init__(self, sections: dict[str, Section] | None = None, seed: int = 0,
                 progress: Callable[[str], None] | None = None):
        self._sections = dict(sections or {})
        self.seed = seed
        self._progress = progress

    def say(self, stage: str) -> None:
        """Report a stage to ``progress`` (if any)."""
        if self._progress is not None:
            self._progress(stage)

    def __getitem__(self, key: str) -> Section:
        return self._sections[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._sections)

    def __len__(self) -> int:
        return len(self._sections)

    def _add(self, section: Section) -> None:
        self._sections[section.key] = section


SectionBuilder = Callable[[Mapping[str, Section]], Section]

#: The sections in order: (key, builder). Extend with :func:`register_section`.
SECTIONS: list[tuple[str, SectionBuilder]] = []


def register_section(key: str, builder: SectionBuilder, *, after: str | None = None) -> None:
    """Add (or replace) a section of the reproduction.

    Parameters
    ----------
    key : str
        The section's key (its ``Section.key``); a key already registered is replaced in place.
    builder : callable
        ``builder(previous) -> Section``, ``previous`` the :class:`Built` sections before it.
    after : str, optional
        Place the section right after this registered key; default at the end.

    Examples
    --------
    >>> def note_section(previous):
    ...     return Section("note", "A note", summary=(f"K_eq = {previous['lumped'].result.K_eq:.2f} N m/rad",))
    >>> try:
    ...     register_section("note", note_section, after="lumped")
    ...     summary = reproduce(["note"])["note"].summary      # builds "lumped", then "note"
    ... finally:
    ...     SECTIONS[:] = [(k, b) for k, b in SECTIONS if k != "note"]    # unregistered again
    >>> summary
    ('K_eq = 417.14 N m/rad',)
    """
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
    """Every section of the reproduction, in order; ``report[key]`` is a section by its key.

    Parameters
    ----------
    sections : tuple of Section
        The sections built (:func:`reproduce`).
    """

    sections: tuple[Section, ...]

    def __getitem__(self, key: str) -> Section:
        return lookup({section.key: section for section in self.sections}, key, "section")

    def __contains__(self, key: str) -> bool:
        return any(section.key == key for section in self.sections)

    def to_json(self) -> dict[str, Any]:
        """Every section's ``data`` (``json_at_top`` sections merged at the top, the others under their key).

        Returns
        -------
        dict
            JSON-ready (numpy arrays and scalars as lists and floats), SI units: what ``paper.json`` holds.
        """
        data: dict[str, Any] = {}
        for section in self.sections:
            if section.json_at_top:
                data.update(section.data)
            else:
                data[section.key] = section.data
        return jsonable(data)

    def to_markdown(self) -> str:
        """The reproduction in Markdown: a heading with the citation, then every section.

        Returns
        -------
        str
            What ``report.md`` holds.
        """
        from .inputs import CITATION

        head = ("# The seed paper reproduced by flexdyn\n\n"
                f"{CITATION}\n\nFigures are in this folder as SVG; `paper.json` holds the numbers.")
        return head + "\n\n" + "\n\n".join(s.to_markdown() for s in self.sections) + "\n"

    def write(self, folder: str | Path, rendered: dict[str, tuple[bytes, bytes | None]] | None = None,
              png: bool = False) -> list[Path]:
        """Write figures (SVG, and PNG with ``png``), ``report.md`` and ``paper.json`` into ``folder``.

        Each figure not in ``rendered`` is drawn and laid out once (:func:`flexdyn.report.figures.render`), the
        PNG at 150 dpi.

        Parameters
        ----------
        folder : str or Path
            An existing folder; best a staging folder (see :func:`flexdyn.outputs.output_folder`) so that a
            failure leaves nothing half-written.
        rendered : dict of str to (bytes, bytes or None), optional
            A figure's name -> its ``(svg, png)`` bytes when the caller has drawn it already (the HTML report):
            it is then written as it is, not drawn a second time (png None: no PNG).
        png : bool
            Also draw the PNG of each figure not in ``rendered``.

        Returns
        -------
        list of Path
            The files written: the figures, then ``report.md`` and ``paper.json``.
        """
        from ..report import figures  # matplotlib, imported when figures are written

        folder = Path(folder)
        rendered = rendered or {}
        written = []
        for section in self.sections:
            for spec in section.figures:
                svg_png = rendered.get(spec.name) or figures.render(spec.draw(), dpi=150, png=png)
                for suffix, data in zip(("svg", "png"), svg_png, strict=True):
                    if data is None:
                        continue
                    path = folder / f"{spec.name}.{suffix}"
                    path.write_bytes(data)
                    written.append(path)
        (folder / "report.md").write_text(self.to_markdown())
        (folder / "paper.json").write_text(json.dumps(self.to_json(), indent=2) + "\n")
        return [*written, folder / "report.md", folder / "paper.json"]


#: The lumped-level reproduction (seconds, no FE): what ``flexdyn paper --lumped-only`` builds.
LUMPED_KEYS = ("lumped", "accelerometer", "table5", "responses", "errata")


def reproduce(keys: list[str] | tuple[str, ...] | None = None, *, seed: int = 0,
              progress: Callable[[str], None] | None = None) -> PaperReport:
    """Build the sections: every registered one, or those in ``keys`` and the ones registered before them.

    Parameters
    ----------
    keys : list of str, optional
        The sections wanted (e.g. :data:`LUMPED_KEYS`); default: all of :data:`SECTIONS`, the whole study
        (the drawn lever by PRB and FE, the emulated experiment, Table 5 redone: about a minute).
    seed : int
        Seed of the emulated experiment's noise.
    progress : callable, optional
        ``progress(stage)`` before each slow stage.

    Returns
    -------
    PaperReport
        The sections asked for, in registration order.

    Raises
    ------
    InputError
        For a key that is not registered.
    """
    known = [k for k, _ in SECTIONS]
    for key in keys or ():
        if key not in known:
            raise InputError(f"paper section {key!r} does not exist; sections are: {', '.join(known)}",
                             parameter="keys")
    built = Built(seed=seed, progress=progress)
    for _key, builder in SECTIONS:
        built._add(builder(built))
        if keys is not None and all(k in built for k in keys):
            break
    chosen = list(built) if keys is None else list(dict.fromkeys(keys))
    return PaperReport(tuple(built[k] for k in chosen))
