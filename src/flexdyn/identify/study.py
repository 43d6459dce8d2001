"""A damping study: repeated records of one state identified and summarized, and a treatment compared.

:func:`damping_study` is the API of ``flexdyn damping``: each record (a repeated impact) is identified with the
same options (:func:`~.core.identify`), the modes are summarized across the records of each state
(:func:`~.results.summarize`: mean, scatter, confidence interval) and, when records after a treatment are given,
the damping of the dominant mode is compared before and after (:func:`~.compare.compare_treatments`).
Two records of one state with identical samples are one measurement, not two repeats (their scatter is zero and
its interval meaningless): they are refused.

:meth:`DampingStudy.to_dict` is what ``flexdyn damping --json`` prints (and writes as ``damping.json``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from . import _show
from .compare import TreatmentComparison, compare_treatments
from .core import identify
from .record import Record
from .results import IdentificationResult, ModeSummary, summarize
from .stabilisation import stabilisation

__all__ = ["INTERVALS", "DampingStudy", "damping_study"]

#: The intervals of the before/after damping ratio (see :func:`~.compare.compare_treatments`).
INTERVALS = ("welch", "bootstrap")


@dataclass(frozen=True, repr=False)
class DampingStudy:
    """Records identified, summarized per state, and compared before and after a treatment.

    Parameters
    ----------
    before : tuple of IdentificationResult
        One result per record of the first (untreated) state.
    after : tuple of IdentificationResult
        One result per record after the treatment; empty when there is none.
    summary_before : tuple of ModeSummary
        The modes across the ``before`` records (mean, scatter, confidence interval), by frequency.
    summary_after : tuple of ModeSummary
        The same across the ``after`` records; empty without them.
    comparison : TreatmentComparison or None
        The dominant mode before and after (damping ratio ratio with its interval, frequency shift, settling
        time); ``None`` without ``after`` records.
    band : (float, float) or None
        The band analysed, Hz (``None``: the whole record).

    Examples
    --------
    >>> import flexdyn as fd
    >>> before = fd.identify.synthetic.paper_record("before", seed=0)
    >>> after = fd.identify.synthetic.paper_record("after", seed=1)
    >>> study = fd.identify.damping_study([before], [after])
    >>> study  # doctest: +ELLIPSIS
    DampingStudy: 1 record before, 1 after; zeta ratio 1.6... [1.5..., 1.7...] (welch), 2 modes summarized
    >>> sorted(study.to_dict())
    ['after', 'comparison', 'records', 'summary']
    """

    before: tuple[IdentificationResult, ...]
    after: tuple[IdentificationResult, ...] = ()
    summary_before: tuple[ModeSummary, ...] = ()
    summary_after: tuple[ModeSummary, ...] = ()
    comparison: TreatmentComparison | None = None
    band: tuple[float, float] | None = None

    @property
    def results(self) -> tuple[IdentificationResult, ...]:
        """Every record's result, the ``before`` ones first."""
        return self.before + self.after

    def to_dict(self) -> dict:
        """What ``flexdyn damping --json`` prints: per state the records' results and the summary of their modes.

        Returns
        -------
        dict
            ``records`` and ``summary`` of the ``before`` state; with ``after`` records also ``after``
            (``records``, ``summary``) and ``comparison``. SI units (Hz, s; amplitudes in the record's unit).
        """
        data = {"records": [r.to_dict() for r in self.before], "summary": [s.to_dict() for s in self.summary_before]}
        if self.after:
            data["after"] = {"records": [r.to_dict() for r in self.after],
                             "summary": [s.to_dict() for s in self.summary_after]}
            data["comparison"] = self.comparison.to_dict()
        return data

    def summary(self) -> list[str]:
        """The study in lines of text: each record's modes, the summaries across records and the comparison.

        Returns
        -------
        list of str
            One line per record, per mode summarized across two records or more, and per line of the comparison.
        """
        return _show.study_lines(self)

    def __repr__(self) -> str:
        return _show.study_repr(self)

    def _repr_html_(self) -> str:
        return _show.study_html(self)

    def plot(self, quantity: str = "velocity"):
        """The overlaid decays before and after (with a treatment), else the first record's fit.

        Parameters
        ----------
        quantity : str
            What the fitted modes are drawn as in the before/after figure: ``displacement``, ``velocity`` or
            ``acceleration``.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        if self.comparison is not None:
            return self.comparison.plot(quantity=quantity)
        return self.before[0].plot("fit")

    def write_figures(self, folder, progress: Callable[[str], None] | None = None) -> list[Path]:
        """Write each record's fit, envelope and spectrum figures, for ``nls`` and ``pencil`` its stabilisation
        diagram (PNG, SVG, and its poles as CSV), and the before/after figure, into ``folder``.

        The figures are drawn with pyplot and closed; the caller chooses the backend (the command line: Agg).

        Parameters
        ----------
        folder : path
            An existing folder. Files are named after each record's source file (``impact_1_fit.png``, a ``_``
            appended when two records share a name) and ``before_after.png``.
        progress : callable, optional
            Called with the name of each stage as it begins (``"figures of impact_1"``), for a command to show.

        Returns
        -------
        list of Path
            The files written.
        """
        import matplotlib.pyplot as plt

        folder, written, used = Path(folder), [], set()
        progress = progress or (lambda stage: None)

        def save(fig, stem):
            for suffix in ("png", "svg"):
                fig.savefig(folder / f"{stem}.{suffix}", dpi=120)
                written.append(folder / f"{stem}.{suffix}")
            plt.close(fig)

        for result in self.results:
            stem = Path(result.record.source).stem
            while stem in used:
                stem += "_"
            used.add(stem)
            progress(f"figures of {stem}")
            for kind in ("fit", "envelope", "spectrum"):
                save(result.plot(kind), f"{stem}_{kind}")
            if result.method in ("nls", "pencil"):
                diagram = stabilisation(result.record, band=self.band)
                written.append(diagram.to_csv(folder / f"{stem}_stabilisation.csv"))
                save(diagram.plot(modes=result.modes), f"{stem}_stabilisation")
        if self.comparison is not None:
            progress("before/after figure")
            save(self.comparison.plot(), "before_after")
        return written


def damping_study(
    before,
    after=(),
    *,
    method: str = "auto",
    band: tuple[float, float] | None = None,
    modes: int | None = None,
    start: float | None = None,
    detrend: str = "auto",
    interval: str = "welch",
    progress: Callable[[str], None] | None = None,
) -> DampingStudy:
    """Identify repeated records of one state, summarize their modes and compare a treatment (see the module text).

    Parameters
    ----------
    before : Record or sequence of Record
        The records of the first (untreated) state, one per impact (from :func:`~.readers.read_record` or
        :mod:`.synthetic`).
    after : Record or sequence of Record
        The records after the treatment; empty (the default) for no comparison.
    method : str
        The estimator, as for :func:`~.core.identify` (``auto`` = ``nls``, ``pencil``, ``logdec`` ...).
    band : (float, float), optional
        Frequency band ``(lo, hi)`` in Hz: only modes in it are identified and reported.
    modes : int, optional
        Number of modes to fit (default: chosen by the BIC).
    start : float, optional
        Onset of each record's free decay (the release or impact), s from its first sample (see
        :func:`~.core.identify`); default: found from the force channel or the response.
    detrend : str
        ``auto``, ``constant``, ``linear`` or ``none``, as for :func:`~.core.identify`.
    interval : str
        Interval of the before/after damping ratio ratio: ``welch`` (delta method, Welch-Satterthwaite) or
        ``bootstrap`` (records resampled).
    progress : callable, optional
        Called with the name of each stage as it begins (``"identify impact_1.csv"`` for each record, then
        ``"summary and comparison"``), for a command to show; nothing is printed here.

    Returns
    -------
    DampingStudy
        Each record's result, the summaries per state and the comparison.

    Raises
    ------
    InputError
        For no record before, two records of one state with identical samples, a bad option or a record that
        cannot be identified (the message names it).

    Examples
    --------
    >>> import flexdyn as fd
    >>> records = [fd.identify.synthetic.paper_record("before", seed=s) for s in range(2)]
    >>> study = fd.identify.damping_study(records)
    >>> [round(s.frequency) for s in study.summary_before], study.comparison is None
    ([39, 180], True)
    """
    before, after = _records(before, "before"), _records(after, "after")
    if not before:
        raise InputError("before=(): give at least one record of the first state", parameter="before")
    if interval not in INTERVALS:
        raise InputError(f"interval={interval!r}: must be 'welch' or 'bootstrap'", parameter="interval")
    _refuse_duplicates(before, "")
    _refuse_duplicates(after, " (after)")
    options = {"method": method, "band": band, "modes": modes, "start": start, "detrend": detrend}
    say = progress or (lambda stage: None)

    def identified(records, side):
        results = []
        for record in records:
            say(f"identify {side}{record.name}")
            results.append(identify(record, **options))
        return tuple(results)

    results_before, results_after = identified(before, ""), identified(after, "after: ")
    say("summary and comparison" if after else "summary")
    return DampingStudy(
        before=results_before,
        after=results_after,
        summary_before=summarize(results_before),
        summary_after=summarize(results_after) if results_after else (),
        comparison=compare_treatments(results_before, results_after, interval=interval) if results_after else None,
        band=None if band is None else (float(band[0]), float(band[1])),
    )


def _records(records, side: str) -> tuple[Record, ...]:
    """``records`` (one Record or several) as a tuple, each checked to be a Record."""
    records = (records,) if isinstance(records, Record) else tuple(records if isinstance(records, Iterable) else
                                                                    (records,))
    for k, record in enumerate(records):
        if not isinstance(record, Record):
            raise InputError(f"{side}[{k}]: a {type(record).__name__}, not a Record (read files with read_record)",
                             parameter=side)
    return records


def _refuse_duplicates(records, side: str) -> None:
    """Identical samples in two records of one state are one measurement, not repeats (zero scatter)."""
    seen = {}
    for record in records:
        key = (record.dt, record.signal.tobytes())
        if key in seen:
            raise InputError(
                f"{seen[key].source} and {record.source}{side}: identical samples; repeated records must be "
                f"separate measurements (the scatter across copies is zero, its confidence interval meaningless)",
                parameter="after" if side else "before",
            )
        seen[key] = record
