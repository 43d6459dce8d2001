"""The whole study of the seed paper, as one HTML report: what ``flexdyn paper`` writes.

:func:`paper_study` builds every registered section (:func:`flexdyn.paper.reproduce`):

1. the lumped-level reproduction with its errata (:data:`~flexdyn.paper.LUMPED_KEYS`: hinge stiffness, K_eq,
   omega_n, the accelerometer's added inertia, Table 5 recomputed, the responses);
2. ``lever``: the fully drawn 1:3 lever with the paper's hinges by PRB and FE, and the accelerometer mass at the
   output that turns it into the paper's measured 39.4 Hz (:mod:`flexdyn.paper.lever`);
3. ``experiment``: synthetic accelerometer decays at zeta_1 and zeta_2 identified back with the paper's
   single-period log decrement and with flexdyn's estimator (:mod:`flexdyn.paper.experiment`);
4. ``dynamics`` and ``figures``: Table 5 and the paper's figures redone (:mod:`flexdyn.paper.dynamics`),

and renders them with :mod:`flexdyn.report` (which only renders) into ``report.html``, ``results.json`` and
``figures/``, beside the lumped reproduction's own files (``report.md``, ``paper.json`` and its figures).

Examples
--------
>>> import tempfile
>>> study = paper_study(tempfile.mkdtemp() + "/paper")      # doctest: +SKIP
>>> study.html.name                                          # doctest: +SKIP
'report.html'
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from ..outputs import output_folder
from ..report.html import HtmlDocument
from ..report.mechanism import pretty, versions_section
from .inputs import CITATION
from .report import LUMPED_KEYS, PaperReport, reproduce

__all__ = ["PaperStudy", "paper_study"]


@dataclass(frozen=True, eq=False)
class PaperStudy:
    """Everything the paper study computed, the report it wrote and a terminal summary.

    Parameters
    ----------
    paper : PaperReport
        The lumped-level reproduction (:data:`~flexdyn.paper.LUMPED_KEYS`).
    lever, loaded : MechanismComparison
        The drawn lever without sensor, and with the accelerometer mass that gives 39.4 Hz.
    accelerometer : dict
        The mass (kg), its arm (m), and the frequencies with it (PRB and FE, Hz).
    lumped_dynamics : tuple of DynamicComparison
        The lumped model loaded to 39.4 Hz: DOP853 and coarse Newmark at zeta_2 and zeta_1.
    experiment : list of dict
        The emulated test per state: truth and each estimator's result.
    html : Path or None
        The report written, if any.
    data : dict
        The JSON written as ``results.json``.
    seconds : float
        Wall time of the study, s.
    report : PaperReport or None
        Every section, the lumped ones and the study's.
    """

    paper: Any
    lever: Any
    loaded: Any
    accelerometer: dict
    lumped_dynamics: tuple
    experiment: list
    html: Path | None = None
    data: dict = field(default_factory=dict)
    seconds: float = 0.0
    report: Any = None

    def summary(self) -> list[str]:
        """The findings in a few lines, for the terminal.

        Returns
        -------
        list of str
        """
        lines = []
        lumped = self.paper["lumped"].data if "lumped" in self.paper else {}
        if lumped:
            lines.append(f"lumped model: K_eq = {lumped.get('K_eq', float('nan')):.5g} N m/rad, "
                         f"f_n = {lumped.get('f_n', float('nan')):.4g} Hz (the paper's 247.17 rad/s is the "
                         "accelerometer-loaded frequency)")
        rows = self.lever.modes.rows()[0]
        lines.append("lever 1:3, mode 1: " + ", ".join(f"{pretty(k)} {v['frequency']:.5g} Hz"
                                                       for k, v in rows.items() if isinstance(v, dict)))
        acc = self.accelerometer
        lines.append(f"accelerometer mass for {acc['target_frequency']:g} Hz at the output: "
                     f"{acc['mass'] * 1e3:.4g} g (PRB {acc['frequency_prb']:.4g} Hz, FE "
                     f"{acc.get('frequency_fem', float('nan')):.4g} Hz with it)")
        for state in self.experiment:
            parts = [f"{m['method']} {m['damping_ratio']:.5f} ± {m['damping_ratio_std']:.1g} "
                     f"({100 * m['relative_error']:+.1f} %)" for m in state["methods"]]
            lines.append(f"emulated test, zeta = {state['zeta']:g}: " + "; ".join(parts))
        for dyn in self.lumped_dynamics:
            last = dyn.rows()[-1]
            lines.append(f"Table 5 redone, zeta {dyn.zeta:g}, {dyn.label}: time error "
                         f"at period {last['period']} = {last['time_error']:.2e} of a period")
        for dyn in self.loaded.dynamics:
            if dyn.fem is not None:
                last = dyn.rows()[-1]
                lines.append(f"loaded lever, zeta {dyn.zeta:g}: FE vs PRB drift {dyn.drift('fem'):.3g} of a period "
                             f"per period (a frequency difference of the models), {last['time_error_fem']:.3g} at "
                             f"period {last['period']}")
        return lines


def _study(report: PaperReport, **extra) -> PaperStudy:
    lever = report["lever"].result
    lumped = PaperReport(tuple(s for s in report.sections if s.key in LUMPED_KEYS))
    return PaperStudy(lumped, lever.lever, lever.loaded, lever.accelerometer, report["dynamics"].result,
                      report["experiment"].data["experiment"], report=report, **extra)


def _assumptions(doc: HtmlDocument, study: PaperStudy) -> None:
    section = doc.section("Every assumption")
    for name, comparison in (("lever", study.lever), ("loaded lever", study.loaded)):
        section.items(comparison.assumptions, f"{name}: models")
    section.items(list(dict.fromkeys(a for d in [*study.lumped_dynamics, *study.loaded.dynamics]
                                     for a in d.assumptions)), "dynamic comparisons")


def study_document(study: PaperStudy, progress=None, png: bool = False) -> tuple[HtmlDocument, dict]:
    """The HTML report of the study and the JSON written beside it.

    Parameters
    ----------
    study : PaperStudy
        With its ``report`` (every section).
    progress : callable, optional
        ``progress(stage)`` before each figure is drawn ("figure NAME").
    png : bool
        Also draw every figure as PNG (the page embeds the SVG).

    Returns
    -------
    document : HtmlDocument
    data : dict
        ``paper`` (the lumped sections' JSON), ``lever``, ``loaded_lever``, ``accelerometer``, ``experiment``,
        ``lumped_dynamics`` and ``versions``.
    """
    doc = HtmlDocument("flexdyn: the seed paper's study, reproduced and corrected",
                       f"{CITATION} Everything below is recomputed by flexdyn; no input beyond the paper.",
                       progress=progress, png=png)
    doc.section("Summary").items(study.summary())
    for section in study.report.sections:
        if section.key in LUMPED_KEYS:
            doc.section(f"Lumped level: {section.title}").add(section, figure_prefix="paper-")
        else:
            doc.section(section.title).add(section)
    _assumptions(doc, study)
    found = versions_section(doc)
    further = PaperReport(tuple(s for s in study.report.sections if s.key not in LUMPED_KEYS)).to_json()
    return doc, {"paper": study.paper.to_json(), **further, "versions": found}


def paper_study(out_dir: str | Path | None = "paper-report", *, seed: int = 0, progress=None,
                png: bool = False) -> PaperStudy:
    """Run the whole study of the paper and write its HTML report and JSON into ``out_dir``.

    Parameters
    ----------
    out_dir : path or None
        Folder for ``report.html``, ``results.json`` and ``figures/``, and for the lumped reproduction's own
        files (``fig16_velocity``, ``displacement``, ``acceleration`` as SVG, ``report.md``,
        ``paper.json``), written completely or not at all; None computes without writing.
    seed : int
        Seed of the emulated experiment's noise.
    progress : callable, optional
        ``progress(stage)`` before each stage.
    png : bool
        Also write every figure as PNG, from the same layout as its SVG (about 2 s more).

    Returns
    -------
    PaperStudy

    Notes
    -----
    The study runs with one BLAS thread (``threadpoolctl``): its matrices are small.
    """
    start = time.perf_counter()
    say = progress or (lambda stage: None)
    # every matrix here is small (a few thousand FE DOFs at most): a second BLAS thread only spins, 15 % more
    # CPU for no shorter wait (measured, bench/paper_speed.py), and the results are the same
    with threadpool_limits(limits=1, user_api="blas"):
        say("lumped reproduction")
        study = _study(reproduce(seed=seed, progress=say))
        doc, data = study_document(study, say, png=png)  # a stage per figure
    html = None
    if out_dir is not None:
        say("report.html, results.json, figures/, report.md and paper.json")
        with output_folder(out_dir, parameter="out_dir") as staging:
            drawn = {f.name.removeprefix("paper-"): (f.svg, f.png) for f in doc.figures
                     if f.name.startswith("paper-")}
            study.paper.write(staging, rendered=drawn)  # the lumped figures as the HTML report drew them
            doc.write(staging, data)
        html = Path(out_dir) / "report.html"
    seconds = time.perf_counter() - start
    return _study(study.report, html=html, data=data, seconds=seconds)
