"""Result types of the identification: modes with uncertainties, per-record results, summaries over records."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from . import _show
from ._relations import QUANTITY_ORDER, convert_amplitude, pole_from_modal
from .model import evaluate
from .record import Record

__all__ = ["DroppedMode", "IdentificationResult", "IdentifiedMode", "ModeSummary", "summarize"]


@dataclass(frozen=True, repr=False)
class IdentifiedMode:
    """One mode of a free decay ``A exp(-sigma t) cos(2 pi f t + phi)``, ``t`` from the result's time origin.

    ``frequency`` is the damped natural frequency in Hz (what a free decay oscillates at);
    :attr:`natural_frequency` is the undamped one, ``f / sqrt(1 - zeta^2)`` (viscous model).
    ``*_std`` are one standard deviation. For ``nls`` and ``pencil`` (``uncertainty == "crlb+onset"``) they combine
    two parts in quadrature, ``std = sqrt(std_crlb^2 + std_onset^2)``: the CRLB at the fitted noise
    (``*_std_crlb``) and the sensitivity to the onset of the free decay (``*_std_onset``: the spread of refits
    with the onset moved a quarter period either way, beyond what the noise alone explains). The other
    estimators give a parametric bootstrap (``*_std_crlb`` then holds it, ``*_std_onset`` is ``None``: not
    assessed).

    Parameters
    ----------
    frequency : float
        Damped natural frequency f_d, Hz.
    damping_ratio : float
        Viscous damping ratio zeta (1).
    frequency_std, damping_ratio_std : float
        One standard deviation of each (Hz; 1): CRLB and onset parts combined, or the bootstrap.
    amplitude : float
        Amplitude A at the result's time origin, in the record's unit.
    phase : float
        Phase phi at the time origin, rad.
    amplitude_std : float
        One standard deviation of the amplitude, in the record's unit.
    uncertainty : str
        How the stds were found: ``crlb``, ``crlb+onset`` or ``bootstrap(n)``.
    frequency_std_crlb, damping_ratio_std_crlb : float, optional
        The noise part alone (CRLB or bootstrap), Hz and 1; default the whole std.
    frequency_std_onset, damping_ratio_std_onset : float, optional
        The onset part (Hz; 1), ``None`` when not assessed.
    """

    frequency: float
    damping_ratio: float
    frequency_std: float
    damping_ratio_std: float
    amplitude: float
    phase: float
    amplitude_std: float = float("nan")
    uncertainty: str = "crlb"
    frequency_std_crlb: float | None = None
    damping_ratio_std_crlb: float | None = None
    frequency_std_onset: float | None = None
    damping_ratio_std_onset: float | None = None

    def __post_init__(self):
        # without separate parts, the whole std is the noise part (the CRLB or the bootstrap)
        if self.frequency_std_crlb is None:
            object.__setattr__(self, "frequency_std_crlb", self.frequency_std)
        if self.damping_ratio_std_crlb is None:
            object.__setattr__(self, "damping_ratio_std_crlb", self.damping_ratio_std)

    @property
    def natural_frequency(self) -> float:
        """Undamped natural frequency ``f_d / sqrt(1 - zeta^2)``, Hz."""
        return self.frequency / np.sqrt(1.0 - self.damping_ratio**2)

    @property
    def decay_rate(self) -> float:
        """sigma = zeta omega_n, 1/s."""
        return self.damping_ratio * 2.0 * np.pi * self.natural_frequency

    @property
    def loss_factor(self) -> float:
        """Loss factor ``eta = 2 zeta`` (1)."""
        return 2.0 * self.damping_ratio

    @property
    def pole(self) -> complex:
        """The pole ``-sigma + i omega_d``, 1/s."""
        sigma, omega = pole_from_modal(self.frequency, self.damping_ratio)
        return complex(-float(sigma), float(omega))

    def settling_time(self, fraction: float = 0.02) -> float:
        """Time for the envelope to fall to ``fraction`` of its start.

        Parameters
        ----------
        fraction : float
            What is left of the envelope (0.02: the 2 % settling time).

        Returns
        -------
        float
            ``ln(1 / fraction) / sigma``, s.
        """
        return float(np.log(1.0 / fraction) / self.decay_rate)

    def __repr__(self) -> str:
        return _show.mode_repr(self)

    def _repr_html_(self) -> str:
        return _show.mode_html(self)

    def plot(self, ax=None):
        """The mode's free decay from its onset to its 2 % settling time, with its envelope.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw (default: a new figure).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from . import plots

        return plots.plot_mode(self, ax=ax)

    def to_dict(self) -> dict:
        """The mode as JSON: every field, the natural frequency and the loss factor (SI units)."""
        return {
            "frequency": self.frequency,
            "damping_ratio": self.damping_ratio,
            "frequency_std": self.frequency_std,
            "damping_ratio_std": self.damping_ratio_std,
            "amplitude": self.amplitude,
            "amplitude_std": self.amplitude_std,
            "phase": self.phase,
            "natural_frequency": self.natural_frequency,
            "loss_factor": self.loss_factor,
            "uncertainty": self.uncertainty,
            "frequency_std_crlb": self.frequency_std_crlb,
            "frequency_std_onset": self.frequency_std_onset,
            "damping_ratio_std_crlb": self.damping_ratio_std_crlb,
            "damping_ratio_std_onset": self.damping_ratio_std_onset,
        }


@dataclass(frozen=True)
class DroppedMode:
    """A candidate that was found and not reported, and why.

    Parameters
    ----------
    frequency : float
        Its damped frequency, Hz.
    damping_ratio : float
        Its damping ratio (1).
    amplitude : float
        Its amplitude, in the record's unit (``nan`` when not estimated).
    reason : str
        Why it is not reported.
    category : str
        ``"out-of-band fitted"`` (outside the band, fitted jointly as a nuisance term), ``"out-of-band"``
        (outside the band, not fitted: too weak or too damped to leak into it), ``"stationary tone"`` (a term
        that does not decay, fitted jointly as a nuisance term), ``"trend"`` (such a term with fewer than 2 cycles
        in the fit) or ``"other"``.
    """

    frequency: float
    damping_ratio: float
    amplitude: float
    reason: str
    category: str = "other"

    def to_dict(self) -> dict:
        """The candidate as JSON (every field)."""
        return {
            "frequency": self.frequency,
            "damping_ratio": self.damping_ratio,
            "amplitude": self.amplitude,
            "reason": self.reason,
            "category": self.category,
        }


@dataclass(frozen=True, repr=False)
class IdentificationResult:
    """Modes identified from one record, how, and with what assumptions.

    Parameters
    ----------
    modes : tuple of IdentifiedMode
        The modes reported, by frequency.
    method : str
        The estimator used (``nls``, ``pencil``, ``logdec`` ...).
    residual_std : float
        Standard deviation of the fit's residual, in the record's unit.
    assumptions : tuple of str
        What was assumed (reading, onset, offset, model, band, uncertainty).
    record : Record or None
        The record identified.
    dropped : tuple of DroppedMode
        The candidates not reported, with the reason.
    warnings : tuple of str
        What may make the result wrong (double hit, a damping not distinguishable from zero ...).
    time_origin : float
        Record time at which the modes' amplitudes and phases are given (the onset of the free decay), s.
    quantity : str
        What the amplitudes measure: ``acceleration``, ``velocity`` or ``displacement``.
    offset : float
        The record's offset (removed before the fit), in its unit.
    noise_std : float
        White-noise standard deviation of the full band, in the record's unit (the CRLB's noise).
    fit_start, fit_stop : float
        Record times bounding the samples used, s.
    criterion : str
        How the model order was chosen.
    details : dict
        What the estimator's estimate was based on (peaks, half-power points ...).
    band : (float, float) or None
        The band analysed, Hz (``None``: the whole record).
    """

    modes: tuple[IdentifiedMode, ...]
    method: str
    residual_std: float
    assumptions: tuple[str, ...]
    record: Record | None
    dropped: tuple[DroppedMode, ...] = ()
    warnings: tuple[str, ...] = ()
    time_origin: float = 0.0
    quantity: str = "acceleration"
    offset: float = 0.0
    noise_std: float = float("nan")
    fit_start: float = 0.0
    fit_stop: float = float("nan")
    criterion: str = ""
    details: dict = field(default_factory=dict)
    band: tuple[float, float] | None = None

    @property
    def out_of_band(self) -> dict:
        """How many candidates outside the band were fitted jointly (nuisance terms) and how many were not
        fitted; none of them is reported."""
        fitted = sum(d.category == "out-of-band fitted" for d in self.dropped)
        return {"fitted": fitted, "not_fitted": sum(d.category == "out-of-band" for d in self.dropped)}

    def model(self, t: np.ndarray, quantity: str | None = None) -> np.ndarray:
        """The fitted free decay at record times ``t`` (without offset), optionally as another quantity.

        Differentiation/integration is exact per mode (``s^k`` on each complex amplitude).

        Parameters
        ----------
        t : array_like
            Record times, s (``nan`` before the time origin).
        quantity : str, optional
            ``displacement``, ``velocity`` or ``acceleration`` (default: what the record measures).

        Returns
        -------
        ndarray
            The model at ``t``, in the record's unit times s^k for another quantity.
        """
        t = np.asarray(t, dtype=float)
        modes = self.modes_as(quantity or self.quantity)
        sigma = np.array([m.decay_rate for m in modes])
        omega = np.array([2 * np.pi * m.frequency for m in modes])
        a = np.array([m.amplitude * np.cos(m.phase) for m in modes])
        b = np.array([-m.amplitude * np.sin(m.phase) for m in modes])
        tau = t - self.time_origin
        y = evaluate(np.clip(tau, 0, None), sigma, omega, a, b)
        return np.where(tau >= 0, y, np.nan)

    def modes_as(self, quantity: str) -> tuple[IdentifiedMode, ...]:
        """The modes with amplitude and phase converted to another quantity.

        Parameters
        ----------
        quantity : str
            ``displacement``, ``velocity`` or ``acceleration``.

        Returns
        -------
        tuple of IdentifiedMode
            The modes, amplitude and phase of ``quantity`` (frequencies and damping unchanged).
        """
        if quantity not in QUANTITY_ORDER:
            raise ValueError(f"quantity {quantity!r}: must be one of {', '.join(QUANTITY_ORDER)}")
        if quantity == self.quantity:
            return self.modes
        converted = []
        for m in self.modes:
            sigma, omega = pole_from_modal(m.frequency, m.damping_ratio)
            c = convert_amplitude(m.amplitude * np.exp(1j * m.phase), sigma, omega, self.quantity, quantity)
            ratio = abs(c) / m.amplitude if m.amplitude else 1.0
            converted.append(
                IdentifiedMode(
                    frequency=m.frequency,
                    damping_ratio=m.damping_ratio,
                    frequency_std=m.frequency_std,
                    damping_ratio_std=m.damping_ratio_std,
                    amplitude=float(abs(c)),
                    phase=float(np.angle(c)),
                    amplitude_std=m.amplitude_std * ratio,
                    uncertainty=m.uncertainty,
                    frequency_std_crlb=m.frequency_std_crlb,
                    damping_ratio_std_crlb=m.damping_ratio_std_crlb,
                    frequency_std_onset=m.frequency_std_onset,
                    damping_ratio_std_onset=m.damping_ratio_std_onset,
                )
            )
        return tuple(converted)

    def to_dict(self) -> dict:
        """The result as JSON (``flexdyn damping --json``'s per-record entry), SI units."""
        return {
            "source": self.record.name if self.record is not None else None,
            "method": self.method,
            "quantity": self.quantity,
            "unit": self.record.unit if self.record is not None else "",
            "time_origin": self.time_origin,
            "fit_start": self.fit_start,
            "fit_stop": self.fit_stop,
            "residual_std": self.residual_std,
            "noise_std": self.noise_std,
            "band": None if self.band is None else list(self.band),
            "modes": [m.to_dict() for m in self.modes],
            "dropped": [d.to_dict() for d in self.dropped],
            "out_of_band": self.out_of_band,
            "criterion": self.criterion,
            "assumptions": list(self.assumptions),
            "warnings": list(self.warnings),
        }

    def __repr__(self) -> str:
        return _show.result_repr(self)

    def _repr_html_(self) -> str:
        return _show.result_html(self)

    def plot(self, kind: str = "fit", ax=None):
        """Figure of the record with the fitted model and residual (``fit``), ``envelope`` or ``spectrum``.

        With a band, the fit figure sets the record band-passed by the filter the identification applied beside
        the model passed through the same filter (like with like).

        Parameters
        ----------
        kind : str
            ``fit``, ``envelope`` or ``spectrum``.
        ax : matplotlib.axes.Axes, optional
            Where to draw (default: a new figure; ``fit`` then has a residual panel too).

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        from . import plots

        return plots.plot_result(self, kind=kind, ax=ax)


@dataclass(frozen=True, repr=False)
class ModeSummary:
    """One mode across several records (repeated impacts): mean, scatter, confidence interval.

    Parameters
    ----------
    frequency : float
        Mean damped frequency, Hz.
    frequency_std : float
        Its sample standard deviation across records, Hz (``nan`` for one record).
    damping_ratio : float
        Mean damping ratio (1).
    damping_ratio_std : float
        Its sample standard deviation across records (``nan`` for one record).
    damping_ratio_ci, frequency_ci : (float, float)
        Confidence intervals of the means (Student t; the record's own std for one record); 1 and Hz.
    records : int
        How many records hold the mode.
    values : tuple of (float, float)
        ``(frequency, damping ratio)`` per record, Hz and 1.
    damping_ratio_crlb : float
        Bound on the std of the mean damping ratio from the per-record CRLBs (the CRLB part only).
    confidence : float
        Confidence level of the intervals.
    damping_ratio_ci_clipped : bool
        The lower limit fell below 0 and was clipped there.
    """

    frequency: float
    frequency_std: float
    damping_ratio: float
    damping_ratio_std: float
    damping_ratio_ci: tuple[float, float]
    frequency_ci: tuple[float, float]
    records: int
    values: tuple[tuple[float, float], ...]
    damping_ratio_crlb: float
    confidence: float = 0.95
    damping_ratio_ci_clipped: bool = False

    @property
    def scatter_over_bound(self) -> float:
        """How far the record-to-record scatter of the mean exceeds the CRLB of the mean."""
        if self.records < 2 or not self.damping_ratio_crlb > 0:
            return float("nan")
        return float(self.damping_ratio_std / np.sqrt(self.records) / self.damping_ratio_crlb)

    def __repr__(self) -> str:
        return _show.summary_repr(self)

    def _repr_html_(self) -> str:
        return _show.summary_html(self)

    def plot(self, ax=None):
        """The damping ratio of each record, their mean and its confidence interval.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw (default: a new figure).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from . import plots

        return plots.plot_summary(self, ax=ax)

    def to_dict(self) -> dict:
        """The summary as JSON (``flexdyn damping --json``'s ``summary`` entries)."""
        return {
            "frequency": self.frequency,
            "frequency_std": self.frequency_std,
            "frequency_ci": list(self.frequency_ci),
            "damping_ratio": self.damping_ratio,
            "damping_ratio_std": self.damping_ratio_std,
            "damping_ratio_ci": list(self.damping_ratio_ci),
            "damping_ratio_ci_clipped": self.damping_ratio_ci_clipped,
            "damping_ratio_relative_std": self.damping_ratio_std / self.damping_ratio if self.damping_ratio else None,
            "damping_ratio_crlb_of_mean": self.damping_ratio_crlb,
            "scatter_over_bound": self.scatter_over_bound,
            "records": self.records,
            "confidence": self.confidence,
            "values": [list(v) for v in self.values],
        }


def _std_of_mean(stds) -> float:
    """Standard deviation of the mean of independent estimates with these standard deviations."""
    return float(np.sqrt(np.sum(np.square(stds))) / len(stds))


def _interval(values: np.ndarray, bound_std: float, confidence: float) -> tuple[float, float, float]:
    """(mean, std, half-width): Student t across records, or the CRLB for a single record."""
    mean = float(np.mean(values))
    if values.size >= 2:
        std = float(np.std(values, ddof=1))
        half = float(stats.t.ppf(0.5 + confidence / 2, values.size - 1) * std / np.sqrt(values.size))
    else:
        std = float("nan")
        half = float(stats.norm.ppf(0.5 + confidence / 2) * bound_std)
    return mean, std, half


def summarize(results, confidence: float = 0.95, tolerance: float = 0.005) -> tuple[ModeSummary, ...]:
    """Match modes across records and summarize each (mean, std, t-interval).

    Modes are matched to those of the record with the most modes by nearest frequency, within ``tolerance``
    (relative) and within half the distance to the neighbouring mode, so a close pair stays two modes. A mode
    found in fewer than half the records is left out of the summary. With one record the interval uses its
    whole std (CRLB and onset parts); ``damping_ratio_crlb`` (and ``scatter_over_bound``) the CRLB part alone.
    A damping ratio is positive: a lower confidence limit below 0 is clipped at 0
    (``damping_ratio_ci_clipped``).

    Parameters
    ----------
    results : iterable of IdentificationResult
        One result per record of one state.
    confidence : float
        Confidence level of the intervals.
    tolerance : float
        Relative frequency distance within which modes of two records are one mode.

    Returns
    -------
    tuple of ModeSummary
        One per mode found in at least half the records, by frequency; empty without results or modes.

    Examples
    --------
    >>> import flexdyn as fd
    >>> records = [fd.identify.synthetic.paper_record("after", seed=s) for s in range(3)]
    >>> summary = fd.identify.summarize([fd.identify.identify(r) for r in records])
    >>> [(round(s.frequency), s.records) for s in summary]
    [(39, 3), (180, 3)]
    """
    results = list(results)
    if not results:
        return ()
    reference = max(results, key=lambda r: len(r.modes))
    ref_f = np.array([m.frequency for m in reference.modes])
    gaps = _neighbour_gaps(ref_f)
    summaries = []
    for k, f0 in enumerate(ref_f):
        matched = _matched(results, f0, min(tolerance * f0, 0.5 * gaps[k]))
        if len(matched) >= max(1, int(np.ceil(len(results) / 2))):
            summaries.append(_summary(matched, confidence))
    return tuple(sorted(summaries, key=lambda s: s.frequency))


def _neighbour_gaps(frequency: np.ndarray) -> np.ndarray:
    """The distance of each frequency to its nearest other one (``inf`` when alone), Hz."""
    gaps = np.full(frequency.size, np.inf)
    if frequency.size > 1:
        order = np.argsort(frequency)
        d = np.diff(frequency[order])
        gaps[order] = np.minimum(np.concatenate([[np.inf], d]), np.concatenate([d, [np.inf]]))
    return gaps


def _matched(results, f0: float, limit: float) -> list[IdentifiedMode]:
    """In each result, the mode nearest ``f0`` when it lies within ``limit`` (Hz)."""
    matched = []
    for result in results:
        if not result.modes:
            continue
        freqs = np.array([m.frequency for m in result.modes])
        j = int(np.argmin(np.abs(freqs - f0)))
        if abs(freqs[j] - f0) <= limit:
            matched.append(result.modes[j])
    return matched


def _summary(matched, confidence: float) -> ModeSummary:
    """Mean, scatter and intervals of one mode matched across records."""
    f = np.array([m.frequency for m in matched])
    z = np.array([m.damping_ratio for m in matched])
    fm, fs, fh = _interval(f, _std_of_mean([m.frequency_std for m in matched]), confidence)
    zm, zs, zh = _interval(z, _std_of_mean([m.damping_ratio_std for m in matched]), confidence)
    return ModeSummary(
        frequency=fm,
        frequency_std=fs,
        damping_ratio=zm,
        damping_ratio_std=zs,
        damping_ratio_ci=(max(zm - zh, 0.0), zm + zh),
        frequency_ci=(fm - fh, fm + fh),
        records=len(matched),
        values=tuple((float(a), float(b)) for a, b in zip(f, z, strict=True)),
        damping_ratio_crlb=_std_of_mean([m.damping_ratio_std_crlb for m in matched]),
        confidence=confidence,
        damping_ratio_ci_clipped=bool(zm - zh < 0),
    )
