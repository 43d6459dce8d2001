"""From a raw record to the free-decay segment: onset, offset and trend, end at the noise floor, force checks.

Onset. With a force channel the free decay starts when the (last) force pulse has ended: the first sample after
its peak where ``|F|`` falls below 2 % of the peak. Without one, the excitation is located from the signal: it is
where the response first rises out of the pre-trigger noise (6 robust standard deviations of the first 1 % of the
record, within 0.1-10 % of the largest ``|x|``; not at the largest ``|x|``, which close modes beating in phase
can put many periods later); a force pulse makes the response jump (acceleration) or kink, so
the free decay starts two samples after the last jump (a sample-to-sample step above half the largest and above
twice any step of the later oscillation) within half a dominant period of the rise; without such a jump, at the
largest ``|x|`` in that half period. ``onset_shift`` (samples) moves the onset found, for the onset-sensitivity
refits of :func:`~.core.identify`.

Offset and trend. Estimated from the pre-trigger samples when there are at least 64, else from the last 20 %
of the record (many cycles average a decaying oscillation out); ``detrend="linear"`` fits a line through both
ends (through the last 20 % alone without 64 pre-trigger samples). The model fits keep a constant term as well,
so a small residual offset does no harm.

Drift. A sensor's thermal or charge drift is a line under the decay, and a constant offset leaves it in: the ramp
then dominates the record, the onset search and the fit (a 0.01 Hz "mode" in place of a 50 Hz one). The record
drifts when lines fitted through its last 20 % and through four other windows of its last 60 % (the 20 % before
it, the 20 % before that, the last 40 %, the last 10 %) agree in slope within 25 % (a slow oscillation or a decay
does not give one slope over windows of three lengths) and the last line changes by more than twice the samples'
scatter about it over the record (:func:`find_drift`; no record of one mode of 1-30 Hz, zeta 0.001-0.05 over 2 s,
nor 3000 of noise after a decay, passes). ``detrend="auto"`` (the default) then removes the last line from the
whole record before the onset is sought (said in the assumptions), ``linear`` does too; ``constant`` keeps the
offset alone and warns.

End. The windowed RMS (windows of two periods of the dominant frequency, at least 32 samples) is compared with
the noise floor (its 5th percentile); the useful record ends one window after the last window above twice the
floor, when that removes at least 10 % of the record.

Force channel. Overload: the force trace is clipped (flat top). Double hit: a second force peak above 10 % of
the first after the force had dropped below 2 % in between; the free decay is then taken from after the last
hit, and a warning says so.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from .estimators._common import dominant_frequency
from .readers import detect_clipping
from .record import Record

__all__ = [
    "Drift",
    "ForceCheck",
    "Located",
    "Prepared",
    "check_force",
    "find_drift",
    "find_end",
    "find_onset",
    "locate",
    "prepare",
    "signal_scale",
]

MIN_DECAY_SAMPLES = 32
DETRENDS = ("auto", "constant", "linear", "none")
DRIFT_SCATTERS = 2.0  # a drift over the record above this many times the scatter about the tail's line is removed
DRIFT_SLOPE_AGREEMENT = 0.25  # relative slope difference of the last two fifths of a drifting record, at most


@dataclass(frozen=True)
class ForceCheck:
    """What a force channel says about the impact.

    Parameters
    ----------
    impact_index : int
        Sample of the (first) force peak.
    pulse_end_index : int
        First sample after the last pulse (the onset of the free decay).
    peak_force : float
        The largest ``|F|`` above the baseline, in the force channel's unit (N).
    hits : int
        How many impacts (a double hit: 2).
    overload : str or None
        How the force trace is clipped, or ``None``.
    warnings : tuple of str
        Double hits and overload, in words.
    """

    impact_index: int
    pulse_end_index: int
    peak_force: float
    hits: int
    overload: str | None
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True)
class Prepared:
    """The free-decay segment ``(signal[onset:end] - offset) / scale`` and how it was found.

    ``scale`` is the largest power of two not above the largest ``|signal|``: the segment is of order one whatever
    the record's unit (1e300 or 1e-300 overflow or underflow in squares and spectra otherwise), and dividing by
    a power of two is exact. ``offset`` and ``noise_rms`` are in the record's unit.

    Parameters
    ----------
    segment : ndarray
        The free decay, offset (and trend) removed, divided by ``scale``.
    dt : float
        Sample interval, s.
    onset, end : int
        Samples of the record where the segment starts and ends (exclusive).
    offset : float
        Mean offset (and trend) over the segment, in the record's unit.
    noise_rms : float
        RMS of the pre-trigger noise (or of the noise floor), in the record's unit; ``nan`` if unknown.
    time_origin : float
        Record time of ``segment[0]``, s.
    force : ForceCheck or None
        What the force channel says, if there is one.
    warnings : tuple of str
        Double hits, force overload.
    assumptions : tuple of str
        Onset, offset or trend, end of the useful record.
    scale : float
        The power of two the segment is divided by.
    """

    segment: np.ndarray
    dt: float
    onset: int
    end: int
    offset: float
    noise_rms: float
    time_origin: float
    force: ForceCheck | None = None
    warnings: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = field(default_factory=tuple)
    scale: float = 1.0


def check_force(force: np.ndarray, dt: float, source: str = "force") -> ForceCheck:
    """Impact instant, end of the pulse, overload and double hits from a hammer (or actuator) force channel.

    Parameters
    ----------
    force : array_like
        Force samples, N (any unit: only ratios matter).
    dt : float
        Sample interval, s.
    source : str
        Names the channel in messages.

    Returns
    -------
    ForceCheck
        The impact, the end of the last pulse, the number of hits and the overload.

    Raises
    ------
    InputError
        When the force is constant: no impact.

    Examples
    --------
    >>> import numpy as np
    >>> force = np.zeros(1000)
    >>> force[100:105] = 50.0
    >>> check = check_force(force, 1e-4)
    >>> check.impact_index, check.pulse_end_index, check.hits
    (100, 105, 1)
    """
    force = np.asarray(force, dtype=float)
    baseline = float(np.median(force))
    f = force - baseline
    peak_index = int(np.argmax(np.abs(f)))
    peak = float(abs(f[peak_index]))
    if peak == 0:
        state = "zero everywhere" if baseline == 0 else f"constant ({baseline:.6g}) everywhere"
        raise InputError(f"{source}: the force channel is {state}; no impact to start the decay from")
    low = np.abs(f) < 0.02 * peak
    warnings = []
    hits = 1
    last_peak = peak_index
    position = peak_index
    while True:
        after = np.nonzero(low[position:])[0]
        if after.size == 0:
            pulse_end = f.size
            break
        pulse_end = position + int(after[0])
        rest = np.abs(f[pulse_end:])
        above = np.nonzero(rest > 0.10 * peak)[0]
        if above.size == 0:
            break
        # a second hit: find its peak and continue from there
        start = pulse_end + int(above[0])
        stop = start + int(np.argmax(low[start:])) if np.any(low[start:]) else f.size
        last_peak = start + int(np.argmax(np.abs(f[start:stop])))
        hits += 1
        warnings.append(
            f"{source}: double hit: force peak {abs(f[last_peak]):.3g} ({abs(f[last_peak]) / peak:.0%} of the "
            f"first) at t = {last_peak * dt:.6g} s; the free decay is taken from after the last hit"
        )
        position = last_peak
    overload = detect_clipping(f)
    if overload:
        warnings.append(f"{source}: force channel overload (clipped): {overload}")
    return ForceCheck(
        impact_index=peak_index,
        pulse_end_index=int(min(pulse_end, f.size)),
        peak_force=peak,
        hits=hits,
        overload=overload,
        warnings=tuple(warnings),
    )


def _rise_threshold(x: np.ndarray, peak: float) -> float:
    """Level above which the response has left its pre-trigger: 6 x the robust noise std of the first samples
    (median absolute deviation of the first 1 %, 16-256 samples), within 0.1 % .. 10 % of the largest |x|."""
    head = x[: max(16, min(256, x.size // 100))]
    noise = 1.4826 * float(np.median(np.abs(head - np.median(head))))
    return float(np.clip(6.0 * noise, 1e-3 * peak, 0.1 * peak))


def find_onset(x: np.ndarray, force_check: ForceCheck | None = None, dt: float | None = None) -> int:
    """Index of the first sample of the free decay (see the module text).

    Parameters
    ----------
    x : array_like
        The response samples.
    force_check : ForceCheck, optional
        From the force channel: the onset is then the end of the pulse.
    dt : float, optional
        Sample interval, s (without it and without a force channel: the largest ``|x|``).

    Returns
    -------
    int
        The onset, a sample index.

    Examples
    --------
    >>> import numpy as np
    >>> held = np.r_[np.ones(200), np.cos(2 * np.pi * 120 * np.arange(800) / 5000)]  # held at 1, let go
    >>> find_onset(held, dt=1 / 5000)  # the first sample off the plateau
    201
    """
    if force_check is not None:
        return force_check.pulse_end_index
    x = np.asarray(x, dtype=float)
    return _onset_from_level(x, np.abs(x - np.median(x)), dt, _pre_level(x))


@dataclass(frozen=True)
class _PreLevel:
    """A quiet pre-trigger at another level than the decay's final one: its level and noise, the final level."""

    level: float
    noise: float
    final: float


def _pre_level(x: np.ndarray) -> _PreLevel | None:
    """The pre-trigger's level when the record starts quiet at another level than the one its decay ends at (the
    median of the last 20 %), by more than half the rise threshold (closer, the pre-trigger stays below the
    threshold about the whole record's median); ``None`` otherwise (the level is then judged from that median)."""
    if x.size < 64:
        return None
    head = x[: max(16, min(256, x.size // 100))]
    level = float(np.median(head))
    deviation = head - level
    noise = 1.4826 * float(np.median(np.abs(deviation)))
    final = float(np.median(x[int(0.8 * x.size) :]))
    peak = float(np.max(np.abs(x - final)))
    # quiet: the head's samples are uncorrelated from one to the next (noise, not the start of an oscillation)
    power = float(deviation @ deviation)
    quiet = power == 0 or float(deviation[1:] @ deviation[:-1]) < 0.5 * power
    step = abs(level - final)
    if not quiet or step <= 0.5 * _rise_threshold(x, peak):
        return None
    return _PreLevel(level, noise, final)


def _onset_from_level(x: np.ndarray, level: np.ndarray, dt: float | None, pre: _PreLevel | None = None) -> int:
    """:func:`find_onset` without a force channel, from ``level = |x - median(x)|`` (from the pre-trigger's and
    the final level when the pre-trigger is at another level, ``pre``)."""
    if pre is not None:
        level = np.abs(x - pre.final)
    peak = int(np.argmax(level))
    if dt is None or x.size < 8:
        return peak
    # the excitation is where the response first rises out of the pre-trigger; the largest |x| itself can come
    # many periods later, where close modes that start in opposite phase beat in phase
    start = _rise(x, level, pre)
    half_period = int(0.5 / (dominant_frequency(x[start:], dt) * dt)) if x.size - start > 8 else 1
    stop = min(x.size - 1, start + max(half_period, 2))
    steps = np.abs(np.diff(x[start : stop + 1]))
    later = np.abs(np.diff(x[stop:]))
    if steps.size == 0 or later.size == 0:
        return start
    # a jump is a step both near the rise and well above anything the free oscillation does later
    large = np.nonzero((steps > 0.5 * steps.max()) & (steps > 2.0 * later.max()))[0]
    if large.size:
        return int(min(start + int(large[-1]) + 2, x.size - 1))
    if pre is not None and _released(x, start, pre):
        return _plateau_end(x, start, pre)
    # no jump stands out (modes near the sampling rate move as fast as the pulse): the largest |x| in that
    # half period; the onset uncertainty (a quarter period either way) covers the choice
    return start + int(np.argmax(level[start : stop + 1]))


def _rise(x: np.ndarray, level: np.ndarray, pre: _PreLevel | None) -> int:
    """The first sample out of the pre-trigger: ``level`` above the rise threshold, or off the pre-trigger's own
    level by 6 of its noise std and by a tenth of the step (a slow drift of a plateau does not count)."""
    peak = float(np.max(level))
    if pre is None:
        return int(np.argmax(level > _rise_threshold(x, peak)))
    # 6 noise std, not capped at 10 % of the peak: the plateau's noise is known, and 10 % of a plateau at 5 %
    # noise is 2 std, which its noise crosses many times before it ends
    threshold = max(6.0 * pre.noise, 1e-3 * peak, 0.1 * abs(pre.level - pre.final))
    return int(np.argmax(np.abs(x - pre.level) > threshold))


def _released(x: np.ndarray, start: int, pre: _PreLevel) -> bool:
    """Whether the record is held at its pre-trigger level and let go: it leaves the plateau towards the final
    level, and the plateau is about the largest excursion from the final level (80 % of it, within the noise)."""
    held = pre.level - pre.final
    towards = np.sign(x[start] - pre.level) == -np.sign(held)
    largest = float(np.max(np.abs(x[start:] - pre.final)))
    return bool(towards and abs(held) >= 0.8 * largest - 6.0 * pre.noise)


def _plateau_end(x: np.ndarray, start: int, pre: _PreLevel) -> int:
    """The first sample off the plateau: back from where the signal leaves it by the rise threshold, while the
    samples before are more than 2 noise std off the plateau's level just before (zero velocity at the release;
    the plateau's level there, so that a drift does not count)."""
    before = x[max(0, start - 72) : max(0, start - 8)]
    plateau = float(np.median(before)) if before.size >= 16 else pre.level
    onset = start
    while onset > 0 and abs(x[onset - 1] - plateau) > 2.0 * pre.noise:
        onset -= 1
    return onset


def _windowed_rms(x: np.ndarray, window: int) -> np.ndarray:
    count = x.size // window
    return np.sqrt(np.mean(x[: count * window].reshape(count, window) ** 2, axis=1))


def find_end(x: np.ndarray, dt: float, frequency: float | None = None) -> tuple[int, float]:
    """Where the decay in ``x`` reaches the noise floor (see the module text).

    Parameters
    ----------
    x : ndarray
        The decay from its onset, offset removed.
    dt : float
        Sample interval, s.
    frequency : float, optional
        Dominant frequency, Hz (default: the largest spectral peak), for the window of two periods.

    Returns
    -------
    (int, float)
        The end (a sample index, ``x.size`` when the decay fills the record) and the noise-floor RMS, in the
        unit of ``x``.
    """
    frequency = dominant_frequency(x, dt) if frequency is None else frequency
    window = int(max(32, 2.0 / (max(frequency, 1e-12) * dt)))
    window = min(window, max(8, x.size // 8))
    rms = _windowed_rms(x, window)
    if rms.size < 4:
        return x.size, float(np.std(x[-window:]))
    floor = float(np.percentile(rms, 5))
    above = np.nonzero(rms > 2.0 * floor)[0]
    end = x.size if above.size == 0 else int(min(x.size, (above[-1] + 2) * window))
    if end > 0.9 * x.size:
        end = x.size
    return end, floor


def signal_scale(x: np.ndarray) -> float:
    """The largest power of two <= ``max |x|``; dividing by it is exact.

    Parameters
    ----------
    x : array_like
        Samples.

    Returns
    -------
    float
        The power of two (1 for an empty, all-zero or non-finite ``x``).

    Examples
    --------
    >>> signal_scale([0.3, -5.0]), signal_scale([0.0])
    (4.0, 1.0)
    """
    peak = float(np.max(np.abs(x))) if np.size(x) else 0.0
    if not (np.isfinite(peak) and peak > 0):
        return 1.0
    return float(np.ldexp(1.0, int(np.frexp(peak)[1]) - 1))


@dataclass(frozen=True)
class Drift:
    """A line under the whole record (a sensor's drift), found by :func:`find_drift`.

    Parameters
    ----------
    slope : float
        Drift rate, in units of the samples per s.
    intercept : float
        The line's value at the first sample, in units of the samples.
    change : float
        ``|slope|`` times the record's duration, in units of the samples.
    scatter : float
        Standard deviation of the last 20 % about the line, in units of the samples.
    """

    slope: float
    intercept: float
    change: float
    scatter: float

    def line(self, size: int, dt: float) -> np.ndarray:
        """The line at ``size`` samples every ``dt`` s from the first."""
        return self.intercept + self.slope * np.arange(size) * dt

    def describe(self, scale: float = 1.0) -> str:
        """The drift in words, in the record's unit (samples times ``scale``)."""
        return (f"a line through its last 20 % changes by {self.change * scale:.3g} over the record ("
                f"{self.slope * scale:.3g} per s, {self.change / max(self.scatter, 1e-300):.0f} times the "
                f"scatter about it; four other windows of the last 60 % give the same slope)")


def find_drift(x: np.ndarray, dt: float) -> Drift | None:
    """The drift of a record, or ``None`` when it does not drift (see the module text).

    Lines are fitted through the last 20 % of the record and through four other windows of its last 60 %; the
    record drifts when their slopes agree within :data:`DRIFT_SLOPE_AGREEMENT` of the last one's and the last line
    changes by more than :data:`DRIFT_SCATTERS` times the samples' scatter about it over the record.

    Parameters
    ----------
    x : array_like
        The record's samples.
    dt : float
        Sample interval, s.

    Returns
    -------
    Drift or None
        The last 20 %'s line, when the record drifts.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(4000) / 2000
    >>> x = np.exp(-3 * t) * np.cos(2 * np.pi * 50 * t) + 2.0 * t + 0.01 * np.random.default_rng(0).normal(size=t.size)
    >>> round(find_drift(x, 1 / 2000).slope, 2), find_drift(x - 2.0 * t, 1 / 2000)
    (2.0, None)
    """
    x = np.asarray(x, dtype=float)
    fifth = x.size // 5
    if fifth < 64:
        return None
    t, n = np.arange(x.size) * dt, x.size
    last = slice(n - fifth, n)
    slope, intercept = np.polyfit(t[last], x[last], 1)
    scatter = float(np.std(x[last] - (intercept + slope * t[last])))
    change = abs(float(slope)) * n * dt
    if change <= DRIFT_SCATTERS * scatter:
        return None
    # windows of three lengths: a slow oscillation whose period divides one length gives equal slopes in it
    others = (slice(n - 2 * fifth, n - fifth), slice(n - 3 * fifth, n - 2 * fifth), slice(n - 2 * fifth, n),
              slice(n - fifth // 2, n))
    for window in others:
        if abs(np.polyfit(t[window], x[window], 1)[0] - slope) > DRIFT_SLOPE_AGREEMENT * abs(slope):
            return None
    return Drift(float(slope), float(intercept), change, scatter)


def prepare(record: Record, detrend: str = "auto", trim: bool = True, onset_shift: int = 0,
            start: float | None = None) -> Prepared:
    """Find the free decay in ``record`` and remove offset (and trend); raise for records with no usable decay.

    Parameters
    ----------
    record : Record
        The record.
    detrend : str
        ``auto`` (the offset, and a drift when the record drifts: see the module text), ``constant`` (the offset
        alone), ``linear`` (offset and drift, from the pre-trigger and the last 20 %, or the last 20 % alone
        without 64 pre-trigger samples) or ``none``.
    trim : bool
        End the segment where the decay reaches the noise floor.
    onset_shift : int
        Samples the onset found is moved by (negative: earlier), never before sample 0.
    start : float, optional
        The onset given instead of found: the time of the release or impact, s from the record's first sample
        (rounded to the nearest sample); see :func:`locate`.

    Returns
    -------
    Prepared
        The free-decay segment and how it was found.

    Raises
    ------
    InputError
        A signal that grows instead of decaying, too few samples after the onset, a constant signal, a ``start``
        outside the record.

    Examples
    --------
    >>> import flexdyn as fd
    >>> prepared = prepare(fd.identify.synthetic.paper_record("before", seed=0))
    >>> round(prepared.time_origin, 3), prepared.assumptions[0]
    (0.052, "onset: after the response's jump where it first rises out of the pre-trigger noise (no force channel)")
    """
    return locate(record, start=start, detrend=detrend).prepare(detrend=detrend, trim=trim,
                                                                onset_shift=onset_shift)


@dataclass(frozen=True)
class _Start:
    """Where the free decay starts (sample), the force check it came from and what was assumed and warned."""

    onset: int
    force: ForceCheck | None
    assumption: str
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True)
class Located:
    """What :func:`prepare` finds before any onset shift: the record scaled, the onset, the pre-trigger samples.

    Made by :func:`locate`; :meth:`prepare` takes it on, so that the identification run again with the onset moved
    (:mod:`.onset`) does not search the record again.

    Parameters
    ----------
    record : Record
        The record.
    scale : float
        The power of two the samples are divided by (:func:`signal_scale`).
    x : ndarray
        The samples divided by ``scale``.
    start : _Start
        The onset found (sample), the force check and the assumption made.
    pre : ndarray
        The pre-trigger samples (divided by ``scale``).
    stepped : bool
        Whether the pre-trigger is at another level than the decay ends at: the offset (and trend) then come from
        the last 20 % of the record, the pre-trigger giving only the noise.
    earliest : int
        The sample an onset shift stops at: 0, or the first sample off a pre-trigger at another level (the
        samples before it are not part of any decay).
    drift : Drift or None
        The record's drift (:func:`find_drift`), found unless ``detrend="none"``.
    drift_removed : bool
        Whether that line is out of :attr:`x` (``detrend`` ``auto`` or ``linear``).
    """

    record: Record
    scale: float
    x: np.ndarray
    start: _Start
    pre: np.ndarray
    stepped: bool = False
    earliest: int = 0
    drift: Drift | None = None
    drift_removed: bool = False

    def prepare(self, detrend: str = "auto", trim: bool = True, onset_shift: int = 0) -> Prepared:
        """The free-decay segment from the onset found moved by ``onset_shift`` (see :func:`prepare`).

        Parameters
        ----------
        detrend : str
            ``auto``, ``constant``, ``linear`` or ``none`` (a drift :func:`locate` found is already out of
            :attr:`x` when :attr:`drift_removed`; ``auto`` is then ``constant``).
        trim : bool
            End the segment where the decay reaches the noise floor.
        onset_shift : int
            Samples the onset is moved by (negative: earlier), never before :attr:`earliest`.

        Returns
        -------
        Prepared
            The segment and how it was found.
        """
        record, x, scale, dt = self.record, self.x, self.scale, self.record.dt
        start = replace(self.start, onset=max(self.earliest, self.start.onset + int(onset_shift)))
        _refuse_short(record, x, start)
        tail = x[start.onset + int(0.8 * (x.size - start.onset)) :]
        _check_detrend(detrend)
        kind = "constant" if detrend == "auto" else detrend
        trend, trend_assumption = (_tail_trend(x, dt, tail, kind) if self.stepped
                                   else _trend(x, dt, self.pre, tail, kind))
        decay = (x - trend)[start.onset :]
        noise_rms = float(np.std(self.pre - trend[: self.pre.size])) if self.pre.size >= 64 else float("nan")
        end = _useful_end(record, decay, start.onset, trim, noise_rms, scale)
        onset = start.onset
        drift_assumptions, drift_warnings = self.drift_notes(detrend)
        if self.drift_removed:
            trend = trend + self.drift.line(x.size, dt)
        return Prepared(
            segment=decay[: end.samples].copy(),
            dt=dt,
            onset=onset,
            end=onset + end.samples,
            offset=float(np.mean(trend[onset : onset + end.samples])) * scale,
            noise_rms=end.noise_rms * scale,
            time_origin=record.t0 + onset * dt,
            force=start.force,
            warnings=(*start.warnings, *drift_warnings),
            assumptions=(start.assumption, *drift_assumptions, *trend_assumption, *end.assumptions),
            scale=scale,
        )

    def drift_notes(self, detrend: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """What is said about the drift :func:`locate` found: removed, or kept with ``constant``.

        Parameters
        ----------
        detrend : str
            The ``detrend`` asked of :meth:`prepare`.

        Returns
        -------
        (tuple of str, tuple of str)
            The assumptions and the warnings (none without a drift).
        """
        if self.drift is None:
            return (), ()
        what = f"{self.record.name} drifts: {self.drift.describe(self.scale)}"
        if self.drift_removed:
            chosen = "detrend='auto' removes a drift; detrend='constant' keeps it" if detrend == "auto" else (
                "detrend='linear'")
            return (f"drift: {what}; that line is removed from the whole record before the onset is sought "
                    f"({chosen})",), ()
        if detrend == "constant":
            return (), (f"{what}; with detrend='constant' (--detrend constant) the ramp stays in the decay and "
                        f"biases the onset and the fit: use detrend='linear' or 'auto' (--detrend linear)",)
        return (), ()


def locate(record: Record, start: float | None = None, detrend: str = "auto") -> Located:
    """Scale the record, remove a drift, find the onset of its free decay and its pre-trigger (module text).

    Parameters
    ----------
    record : Record
        The record.
    start : float, optional
        The onset given instead of found: the time of the release or impact in s from the record's first sample
        (not from ``record.t0``), rounded to the nearest sample.
    detrend : str
        ``auto`` or ``linear``: a drift (:func:`find_drift`) is removed from the record before the onset is
        sought; ``constant``: it is kept (and :meth:`Located.prepare` warns); ``none``: not looked for.

    Returns
    -------
    Located
        What :meth:`Located.prepare` cuts the segment from.

    Raises
    ------
    InputError
        A signal that grows instead of decaying, a constant force channel, a ``start`` outside the record.

    Examples
    --------
    >>> import flexdyn as fd
    >>> located = locate(fd.identify.synthetic.paper_record("before", seed=0))
    >>> located.prepare(onset_shift=-3).onset == located.prepare().onset - 3
    True
    >>> locate(fd.identify.synthetic.paper_record("before", seed=0), start=0.1).start.onset
    500
    """
    _check_detrend(detrend)
    scale = signal_scale(record.signal)
    x = np.asarray(record.signal, dtype=float) / scale
    drift = None if detrend == "none" else find_drift(x, record.dt)
    removed = drift is not None and detrend in ("auto", "linear")
    if removed:
        # before anything else: the ramp otherwise sets the median, the pre-trigger level and the dominant frequency
        x = x - drift.line(x.size, record.dt)
    # |x - median| once: the onset search, the growth check and the pre-trigger all read it
    level = np.abs(x - np.median(x))
    pre_level = _pre_level(x) if record.force is None else None
    if start is None:
        found = _start(record, x, level, pre_level)
        _refuse_growth(record, x, level, found)
    else:
        found = _given_start(record, start)
    pre = _pre_trigger(record, x, level, found.force, pre_level)
    earliest = 0
    if start is not None:
        pre = pre[: max(0, found.onset - 1)]
    elif pre_level is not None:
        earliest = min(found.onset, _rise(x, np.abs(x - pre_level.final), pre_level))
    return Located(record, scale, x, found, pre, stepped=pre_level is not None, earliest=earliest, drift=drift,
                   drift_removed=removed)


def _check_detrend(detrend) -> None:
    if detrend not in DETRENDS:
        raise InputError(f"detrend={detrend!r}: must be {', '.join(DETRENDS)} (on the command line: --detrend "
                         f"{detrend})", parameter="detrend")


def _given_start(record: Record, start) -> _Start:
    """The onset given as a time (s from the first sample): checked inside the record, rounded to a sample."""
    duration = record.signal.size * record.dt
    try:
        value = float(start)
    except (TypeError, ValueError):
        raise InputError(f"{record.name}: start = {start!r} is not a number (the onset, s from the record's first "
                         f"sample)", parameter="start") from None
    if not (np.isfinite(value) and 0 <= value < duration):
        raise InputError(f"{record.name}: start = {value:g} s is outside the record: the onset must be a time in s "
                         f"from its first sample, 0 <= start < {duration:g} s (its duration)", parameter="start")
    onset = min(round(value / record.dt), record.signal.size - 1)
    return _Start(onset, None, f"onset: given, start = {value:g} s from the record's first sample (sample {onset})")


def _start(record: Record, x: np.ndarray, level: np.ndarray, pre_level: _PreLevel | None = None) -> _Start:
    """The onset: the end of the force pulse, or found in the response (module text)."""
    force_check = None
    if record.force is not None:
        force_check = check_force(record.force, record.dt, source=f"{record.name} force")
        assumption = "onset: end of the force pulse (force below 2 % of its peak)"
        onset = force_check.pulse_end_index
    elif pre_level is not None:
        assumption = (f"onset: where the response leaves its pre-trigger level {pre_level.level:.4g} (the decay "
                      f"ends at {pre_level.final:.4g}; in units of the record / {signal_scale(record.signal):g}): "
                      f"after a jump there, or where a held plateau ends (no force channel)")
        onset = _onset_from_level(x, level, record.dt, pre_level)
    else:
        assumption = ("onset: after the response's jump where it first rises out of the pre-trigger noise "
                      "(no force channel)")
        onset = _onset_from_level(x, level, record.dt)
    warnings = force_check.warnings if force_check is not None else _unjudged(record, x, onset, pre_level)
    return _Start(onset, force_check, assumption, warnings)


def _unjudged(record: Record, x: np.ndarray, onset: int, pre_level: _PreLevel | None) -> tuple[str, ...]:
    """A warning when the record's start cannot be judged from the response: a pre-trigger at another level that
    it never leaves, or an onset found among first samples that are white noise of more than 1/60 of the largest
    response (its rise threshold, 6 std, is then capped at 10 % of the peak: the rise is lost in the noise)."""
    where = f"the onset taken (t = {record.t0 + onset * record.dt:.6g} s) may be wrong; give it (start=, s)"
    if pre_level is not None and onset == 0:
        return (f"{record.name}: the record's start cannot be judged: it starts at another level than its decay "
                f"ends at but does not leave it by 6 noise std; {where}",)
    head = x[: max(16, min(256, x.size // 100))]
    deviation = head - np.median(head)
    noise = 1.4826 * float(np.median(np.abs(deviation)))
    white = float(deviation[1:] @ deviation[:-1]) < 0.5 * float(deviation @ deviation)
    peak = float(np.max(np.abs(x - np.median(x))))
    if pre_level is None and white and onset < head.size and 6.0 * noise > 0.1 * peak:
        # the rise was found among samples that look like white noise, at 6 noise std above 10 % of the peak
        return (f"{record.name}: the record's start cannot be judged: its first samples are noise (std "
                f"{noise / peak:.0%} of the largest response), in which the rise is lost; {where}",)
    return ()


def _refuse_growth(record: Record, x: np.ndarray, level: np.ndarray, start: _Start) -> None:
    """Refuse a signal that grows towards its end instead of decaying."""
    peak = int(np.argmax(level))
    if start.force is None and peak > 0.5 * x.size and np.mean(level[:peak] > 0.1 * level.max()) > 0.1:
        # the largest |x| is late in the record, and the signal was already well above the noise long before it
        # (unlike a quiet pre-trigger): it grows towards the end instead of decaying after an impact
        raise InputError(
            f"{record.name}: no decay: the largest |x| is at t = {record.t0 + peak * record.dt:.6g} s, "
            f"{peak / x.size:.0%} into the record; the signal grows (or is stationary) instead of decaying "
            f"from an impact (cut the record to start at the impact)"
        )


def _refuse_short(record: Record, x: np.ndarray, start: _Start) -> None:
    """Refuse too few samples after the onset."""
    if x.size - start.onset < MIN_DECAY_SAMPLES:
        raise InputError(
            f"{record.name}: record too short: {x.size - start.onset} samples after the onset (sample "
            f"{start.onset}), need at least {MIN_DECAY_SAMPLES}"
        )


def _pre_trigger(record: Record, x: np.ndarray, level: np.ndarray, force_check: ForceCheck | None,
                 pre_level: _PreLevel | None = None) -> np.ndarray:
    """The samples before the force rises, or (no force) before the signal first exceeds 10 % of its peak (leaves
    its own level by that much, when it is another level than the decay's final one)."""
    if force_check is not None:
        rising = np.nonzero(np.abs(record.force - np.median(record.force)) > 0.02 * force_check.peak_force)[0]
        pre_end = int(rising[0]) if rising.size else 0
    elif pre_level is not None:
        away = np.abs(x - pre_level.level)
        pre_end = int(np.argmax(away > 0.1 * float(np.max(np.abs(x - pre_level.final)))))
    else:
        pre_end = int(np.argmax(level > 0.1 * level.max()))
    return x[: max(0, pre_end - 1)]


def _trend(x, dt, pre, tail, detrend) -> tuple[np.ndarray, tuple[str, ...]]:
    """(trend at every sample, the assumption made): none, a line through the pre-trigger and the tail (the tail
    alone when the pre-trigger has fewer than 64 samples), or the mean of the pre-trigger (of the tail when it has
    fewer than 64 samples)."""
    if detrend == "none":
        return np.zeros_like(x), ()
    if detrend == "linear":
        t = np.arange(x.size) * dt
        if pre.size < 64:
            slope, intercept = np.polyfit(t[x.size - tail.size :], tail, 1)
            return intercept + slope * t, (f"trend: line through the last 20 % of the record (detrend='linear'; "
                                           f"{pre.size} pre-trigger samples, fewer than the 64 it takes them from)",)
        points = np.concatenate([np.arange(pre.size), np.arange(x.size - tail.size, x.size)])
        slope, intercept = np.polyfit(t[points], x[points], 1)
        return intercept + slope * t, ("trend: line through the pre-trigger samples and the last 20 % of the record",)
    if pre.size >= 64:
        return np.full_like(x, float(np.mean(pre))), (f"offset: mean of the {pre.size} pre-trigger samples",)
    return np.full_like(x, float(np.mean(tail))), ("offset: mean of the last 20 % of the record",)


def _tail_trend(x, dt, tail, detrend) -> tuple[np.ndarray, tuple[str, ...]]:
    """(trend, assumption) when the pre-trigger is at another level than the decay ends at: from the last 20 % of
    the record alone (its mean; a line through it for ``linear``)."""
    if detrend == "none":
        return np.zeros_like(x), ()
    if detrend == "linear":
        t = np.arange(x.size) * dt
        slope, intercept = np.polyfit(t[x.size - tail.size :], tail, 1)
        return intercept + slope * t, ("trend: line through the last 20 % of the record (the pre-trigger is at "
                                       "another level)",)
    return np.full_like(x, float(np.mean(tail))), ("offset: mean of the last 20 % of the record (the pre-trigger "
                                                   "is at another level)",)


@dataclass(frozen=True)
class _End:
    """How many samples of the decay are useful, the noise RMS (segment units) and what was assumed."""

    samples: int
    noise_rms: float
    assumptions: tuple[str, ...] = ()


def _useful_end(record: Record, decay: np.ndarray, onset: int, trim: bool, noise_rms: float, scale: float) -> _End:
    """The end of the useful decay (at the noise floor when ``trim``); refuse a decay too short or constant."""
    dt = record.dt
    end, assumptions = decay.size, ()
    if trim:
        end, floor = find_end(decay, dt, dominant_frequency(decay, dt))
        if not np.isfinite(noise_rms):
            noise_rms = floor
        if end < decay.size:
            assumptions = (f"useful record ends at t = {(onset + end) * dt + record.t0:.6g} s (windowed RMS below "
                           f"twice the noise floor {floor * scale:.3g})",)
    if end < MIN_DECAY_SAMPLES:
        raise InputError(
            f"{record.name}: record too short: the decay reaches the noise floor after {end} samples, "
            f"need at least {MIN_DECAY_SAMPLES}"
        )
    if np.all(decay[:end] == 0):
        raise InputError(f"{record.name}: no decay: the signal is constant after the onset")
    return _End(end, noise_rms, assumptions)
