"""``identify``: frequency and damping of the modes of a free decay, with uncertainties.

Pipeline: :func:`~.preprocess.prepare` (onset, offset, end) -> optional band-pass (``band``, :mod:`.band`) ->
strategy -> result. The default estimator (``auto`` = ``nls``) is variable-projection least squares of a sum of
damped sinusoids (:mod:`.estimators.varpro`), started from the matrix pencil (:mod:`.estimators.pencil`), with
every candidate mode fitted jointly (close modes included) and the model order chosen by the Bayesian information
criterion: a mode stays when removing it raises ``N ln(RSS) + 4 ln(N)`` per mode (:mod:`.multi`). Candidates that
are rejected (growing, too slow to be a mode, too heavily damped, outside the band, beyond ``modes``, not
significant) are reported in ``dropped`` with the reason. Uncertainties are the CRLB at the fitted residual noise
(:mod:`.crlb`), with the onset uncertainty added in quadrature (:mod:`.onset`).

Band-pass. With ``band=(lo, hi)`` the decay is filtered (4th-order Butterworth, forwards and backwards, so
zero phase) and the filter's transients at both ends are left out (8 time constants of its slowest pole each,
:mod:`.band`). Filtering
keeps the poles of every mode; amplitudes are divided by the filter gain and carried back to the onset. Modes
found outside the band are fitted as nuisance terms and not reported. The noise of the filtered residual is
converted to the white-noise level of the full band (``s sqrt((fs/2) / B_eff)``, ``B_eff`` the filter's noise
bandwidth) before the CRLB is taken.

Single-mode estimators (``logdec``, ``logdec-regression``, ``hilbert``, ``half-power``) work on the strongest
mode in the band (:mod:`.single`); when no band is given, the mode is isolated by a band-pass half-way to its
neighbours and at most up to 3 f0 (wide-band noise biases every sampled peak upwards), stated in the assumptions.
``logdec-paper`` reads the raw trace, as the paper did.
Their uncertainties come from a parametric bootstrap: their own estimate plus white noise at the measured level,
through the same processing.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import InputError
from ._fit import MAX_CANDIDATES, _Fit, _Options, refusal_reasons
from .band import BandPass, band_hint, fit_samples
from .multi import TONE, TREND, multi_mode, refit_from
from .onset import with_onset_uncertainty
from .preprocess import locate
from .readers import check_sample_interval, record_from_array
from .record import Record
from .results import IdentificationResult
from .single import SINGLE_MODE, single_mode

__all__ = ["METHODS", "identify", "refusal_reasons"]

METHODS = ("auto", "nls", "pencil", "logdec", "logdec-paper", "logdec-regression", "hilbert", "half-power")


def identify(
    data,
    dt: float | None = None,
    method: str = "auto",
    band: tuple[float, float] | None = None,
    modes: int | None = None,
    quantity: str | None = None,
    detrend: str = "auto",
    trim: bool = True,
    bootstrap: int = 40,
    seed: int = 0,
    min_relative_energy: float = 1e-4,
    force=None,
    onset_uncertainty: bool = True,
    start: float | None = None,
) -> IdentificationResult:
    """Identify frequency and damping of the modes in a free-decay record.

    Parameters
    ----------
    data : Record or array_like
        A :class:`~.record.Record` (from :func:`~.readers.read_record` or :mod:`.synthetic`), or samples read by
        :func:`~.readers.record_from_array` as a file of them: 1-D, the response (``dt`` required); 2-D, like the
        same array saved as NPY (time, force and response channels).
    dt : float, optional
        Sample interval of 1-D samples, s (a 2-D array with a time row and a Record carry their own).
    method : str
        ``auto`` (= ``nls``), ``nls``, ``pencil``, ``logdec`` (n periods), ``logdec-paper`` (single period,
        the paper's Eq. 13-14), ``logdec-regression``, ``hilbert`` or ``half-power``.
    band : (float, float), optional
        ``(lo, hi)`` in Hz: only modes in the band are reported (see the module text).
    modes : int, optional
        Number of modes to fit (1 to 40) instead of the order the BIC chooses.
    quantity : str, optional
        What raw samples measure: ``acceleration`` (default), ``velocity`` or ``displacement``.
    detrend : str
        ``auto`` (the offset, and a sensor's drift when the record drifts), ``constant`` (the offset alone),
        ``linear`` (offset and drift) or ``none``; see :func:`~.preprocess.prepare`.
    trim : bool
        End the record where it reaches the noise floor (the peak and envelope estimators only).
    bootstrap : int
        Replicates for the uncertainty of the single-mode estimators (0: none).
    seed : int
        Seed of the bootstrap's noise.
    min_relative_energy : float
        Modes whose decay energy ``A^2 / 4 sigma`` is below this share of the strongest are fitted but listed
        in ``dropped`` rather than reported (model-mismatch terms of real structures).
    force : array_like, optional
        Force samples beside 1-D response samples (the onset is then the end of the force pulse), N.
    onset_uncertainty : bool
        For ``nls`` and ``pencil``: add the spread of refits with the onset moved a quarter period either way to
        the CRLB in quadrature (:mod:`.onset`).
    start : float, optional
        The onset of the free decay (the time of the release or impact), s from the record's first sample (not
        from its first time stamp), rounded to the nearest sample, instead of the onset found (and instead of a
        force channel's); the onset-uncertainty refits still move it a quarter period either way.

    Returns
    -------
    IdentificationResult
        The modes (damped frequency in Hz, damping ratio, amplitude at the onset in the record's unit, with one
        standard deviation each), the candidates not reported and why, the assumptions and warnings.

    Raises
    ------
    InputError
        For a bad option, a ``start`` outside the record or a record with no identifiable decay; the message
        names the record.

    Examples
    --------
    >>> import flexdyn as fd
    >>> record = fd.identify.synthetic.free_decay(39.4, 0.0088, fs=5000, duration=2.0, noise=0.01, seed=1)
    >>> mode = fd.identify.identify(record).modes[0]
    >>> round(mode.frequency, 1), abs(mode.damping_ratio - 0.0088) < 4 * mode.damping_ratio_std
    (39.4, True)
    """
    # Every matrix here is small or tall and thin: BLAS threads do not speed it up, and on a busy machine they
    # contend and make it several times slower (a 251 x 251 eigh: 0.9 s threaded on a loaded 2-core machine, 17 ms
    # on one thread).
    request = _Request(method=method, band=band, modes=modes, detrend=detrend, trim=trim, bootstrap=bootstrap,
                       seed=seed, min_relative_energy=min_relative_energy, onset_uncertainty=onset_uncertainty,
                       start=start)
    with threadpool_limits(limits=1, user_api="blas"):
        return _identify(data, dt, quantity, force, request)


@dataclass(frozen=True)
class _Request:
    """The options of :func:`identify` that the identification of a record takes (see there)."""

    method: str
    band: tuple[float, float] | None
    modes: int | None
    detrend: str
    trim: bool
    bootstrap: int
    seed: int
    min_relative_energy: float
    onset_uncertainty: bool
    start: float | None = None

    @property
    def method_used(self) -> str:
        return "nls" if self.method == "auto" else self.method

    def options(self, band_filter: BandPass | None) -> _Options:
        """What the strategy takes, with the band-pass made for the prepared segment."""
        return _Options(self.method_used, band_filter, self.modes, self.min_relative_energy, self.bootstrap,
                        self.seed)


def _sample_interval(dt) -> float:
    """``dt`` of raw samples as a float, checked finite and > 0."""
    if dt is None:
        raise InputError("identify: raw samples need dt (the sample interval in s)", parameter="dt")
    try:
        value = float(dt)
    except (TypeError, ValueError):
        raise InputError(f"identify: dt = {dt!r} is not a number (the sample interval in s)",
                         parameter="dt") from None
    if not (np.isfinite(value) and value > 0):
        raise InputError(f"identify: dt = {value:g} s: the sample interval must be a finite number > 0",
                         parameter="dt")
    return value


def _identify(data, dt, quantity, force, request: _Request) -> IdentificationResult:
    """Check the options, read the data as a record and identify it; errors name the record."""
    method, modes = request.method, request.modes
    if method not in METHODS:
        raise InputError(f"method={method!r}: must be one of {', '.join(METHODS)}"
                         f" (on the command line: --method {method})",
                         parameter="method")
    if modes is not None and not 1 <= modes <= MAX_CANDIDATES:
        raise InputError(f"modes={modes}: must be between 1 and {MAX_CANDIDATES}, the modes one fit takes"
                         f" (on the command line: --modes {modes})", parameter="modes")
    record = _as_record(data, dt, quantity, force)
    try:
        return _identify_record(record, request)
    except InputError as error:
        # the estimators do not know the file: name it, so that a batch of records says which one failed
        if str(error).startswith(record.name):
            raise
        raise InputError(f"{record.name}: {error}", parameter=error.parameter) from None


def _as_record(data, dt, quantity, force) -> Record:
    """``data`` as a checked :class:`Record`: itself, or samples read like a file of them."""
    if isinstance(data, Record):
        check_sample_interval(data.dt, data.name)
        if force is not None:
            raise InputError(f"{data.name}: force= is for raw samples; a Record carries its own force channel",
                             parameter="force")
        return data
    two_d = np.ndim(data) == 2 or getattr(np.asarray(data).dtype, "names", None)
    return record_from_array(data, dt=None if (two_d and dt is None) else _sample_interval(dt), force=force,
                             quantity=quantity, source="identify")


def _identify_record(record, request: _Request) -> IdentificationResult:
    """Prepare the record, band-pass it if asked, run the strategy, check the decay, add the onset uncertainty."""
    method_used = request.method_used
    # Model fits use every sample after the onset (noise-only samples cost time, not accuracy); the
    # peak- and envelope-based estimators need the record cut at the noise floor.
    cut = request.trim and method_used in SINGLE_MODE and method_used != "half-power"
    located = locate(record, start=request.start, detrend=request.detrend)
    prepared = located.prepare(detrend=request.detrend, trim=cut)
    dt = prepared.dt
    assumptions = [
        *record.assumptions,
        *prepared.assumptions,
        "model: viscously damped modes, x = sum A exp(-zeta omega_n t) cos(omega_d t + phi), white noise",
        "frequency: damped natural frequency f_d; natural_frequency = f_d / sqrt(1 - zeta^2)",
    ]
    warnings = list(prepared.warnings)
    band_filter = _band_filter(request.band, dt, prepared.segment.size, assumptions)
    try:
        if method_used in SINGLE_MODE:
            fit, window = _single_mode_fit(prepared, request.options(band_filter))
        else:
            fit, window = _multi_mode_fit(prepared, record, request.options(band_filter))
        assumptions.extend(fit.assumptions)
        warnings.extend(fit.warnings)
        modes_found = list(fit.modes)
        _check_decay(method_used, modes_found, record, band_filter, dt, warnings)
    except InputError as error:
        raise _with_drift_hint(error, located) from None
    warnings.extend(_tone_warnings(fit.dropped, prepared.scale))
    if method_used not in SINGLE_MODE and request.onset_uncertainty:
        modes_found = with_onset_uncertainty(modes_found, dt, lambda shift: _refit(located, request, shift, fit),
                                             assumptions, warnings)
    if record.duration * min(m.frequency for m in modes_found) < 3:
        warnings.append("record shorter than 3 periods of the lowest mode: its estimate is poorly conditioned")
    return _result(record, prepared, method_used, replace(fit, modes=tuple(modes_found)), window, band_filter,
                   assumptions, warnings)


def _with_drift_hint(error: InputError, located) -> InputError:
    """``error``, with the warning about a drift kept in the record (``detrend="constant"``) when there is one: the
    ramp left in is then the likely cause of the refusal."""
    if located.drift is None or located.drift_removed:
        return error
    _, drift_warnings = located.drift_notes("constant")
    return InputError(f"{error}; {drift_warnings[0]}", parameter=error.parameter)


def _tone_warnings(dropped, scale: float) -> list[str]:
    """A line for each stationary tone kept in the fit as a nuisance term (amplitudes times ``scale``, the record's
    unit)."""
    lines = [f"a stationary tone at {d.frequency:.6g} Hz (amplitude {d.amplitude * scale:.3g}, zeta "
             f"{d.damping_ratio:.2g}: not distinguishable from zero) was fitted with the modes and left out of them "
             f"(mains hum or a machine nearby?)" for d in dropped if d.category == TONE]
    return lines + [f"a term at {d.frequency:.3g} Hz (fewer than 2 cycles in the fit, amplitude "
                    f"{d.amplitude * scale:.3g}) was fitted as a trend and left out of the modes: if the record "
                    f"drifts, detrend='linear' (--detrend linear) removes it" for d in dropped if d.category == TREND]


def _band_filter(band, dt, size, assumptions):
    """The band-pass asked for (stated in the assumptions), or ``None``."""
    if band is None:
        return None
    band_filter = BandPass(band, dt, size)
    assumptions.append(
        f"band {band_filter.band[0]:g}-{band_filter.band[1]:g} Hz: zero-phase Butterworth band-pass, "
        f"{band_filter.skip} samples left out at each end; only modes in the band are reported"
    )
    return band_filter


def _single_mode_fit(prepared, options: _Options):
    """(fit, (start, stop) of the samples analysed in s): a single-mode estimate of the prepared segment."""
    # the segment is of order one (divided by prepared.scale); amplitudes are scaled back in _result
    fit = single_mode(prepared.segment, prepared.dt, options)
    fit = replace(fit, details=_scaled_details(fit.details, prepared.scale))
    return fit, (prepared.time_origin, prepared.time_origin + prepared.segment.size * prepared.dt)


def _multi_mode_fit(prepared, record, options: _Options):
    """(fit, (start, stop) of the samples fitted in s): the multi-mode fit of the prepared segment; a refusal in a
    band says how the band could be chosen."""
    band_filter = options.band
    data = fit_samples(prepared.segment, prepared.dt, band_filter)
    try:
        fit = multi_mode(data, options)
    except InputError as error:
        if band_filter is None:
            raise
        raise InputError(f"{error}{band_hint(band_filter, prepared.dt, record.duration)}", parameter="band") from None
    if band_filter is not None and band_filter.stride > 1:
        fit = replace(fit, assumptions=(f"band-passed decay decimated by {band_filter.stride} for the fit",
                                        *fit.assumptions))
    fit_start = prepared.time_origin + data.shift
    return fit, (fit_start, fit_start + data.y.size * data.dt)


def _refit(located, request: _Request, shift_samples, fit: _Fit):
    """The modes reported when the identification is run again with the onset moved by ``shift_samples`` (from
    the onset :func:`~.preprocess.locate` found): the whole of it (pencil start, model order, fit, CRLB), or for
    long records the fit from ``fit``'s terms (:func:`~.multi.refit_from`)."""
    prepared = located.prepare(detrend=request.detrend, trim=False, onset_shift=shift_samples)
    band_filter = None if request.band is None else BandPass(request.band, prepared.dt, prepared.segment.size)
    data = fit_samples(prepared.segment, prepared.dt, band_filter)
    clamped = located.start.onset + shift_samples < located.earliest
    return refit_from(data, request.options(band_filter), fit, clamped=clamped).modes


def _check_decay(method_used, modes_found, record, band_filter, dt, warnings):
    """Refuse a multi-mode fit whose damping is indistinguishable from zero; warn for a single-mode estimator."""
    if method_used not in SINGLE_MODE and all(not (m.damping_ratio > 2 * m.damping_ratio_std) for m in modes_found):
        listing = ", ".join(f"{m.frequency:.4g} Hz zeta {m.damping_ratio:.3g} +- {m.damping_ratio_std:.2g}"
                            for m in modes_found[:4])
        listing += f", and {len(modes_found) - 4} more" if len(modes_found) > 4 else ""
        hint = "" if band_filter is None else band_hint(band_filter, dt, record.duration)
        raise InputError(f"{record.name}: no decay: the damping is not distinguishable from zero ({listing}){hint}",
                         parameter="band" if hint else None)
    if method_used in SINGLE_MODE:
        for m in modes_found:
            if not (m.damping_ratio > 2 * m.damping_ratio_std):
                # the peak/envelope estimators can return zeta <= 0 from noisy peaks: say so, do not refuse,
                # since showing how bad e.g. the paper's estimator is on a record is a legitimate use
                warnings.append(
                    f"{method_used}: zeta = {m.damping_ratio:.3g} +- {m.damping_ratio_std:.2g} at "
                    f"{m.frequency:.5g} Hz is not distinguishable from zero (or negative): this estimator "
                    f"cannot resolve the decay here; use the nls method (the default)"
                )


def _scaled_details(details: dict, scale: float) -> dict:
    """An estimator's details with its sample values (``peak_values``) back in the record's unit."""
    if "peak_values" not in details:
        return details
    return {**details, "peak_values": tuple(float(v) * scale for v in details["peak_values"])}


def _result(record, prepared, method_used, fit: _Fit, window, band_filter, assumptions, warnings):
    """The result, amplitudes, noise and offset back in the record's unit."""
    scale = prepared.scale
    offset = prepared.offset if fit.offset is None else prepared.offset + fit.offset * scale
    return IdentificationResult(
        modes=tuple(replace(m, amplitude=m.amplitude * scale, amplitude_std=m.amplitude_std * scale)
                    for m in fit.modes),
        method=method_used,
        residual_std=fit.residual_std * scale,
        assumptions=tuple(assumptions),
        record=record,
        dropped=tuple(replace(d, amplitude=d.amplitude * scale) for d in fit.dropped),
        warnings=tuple(warnings),
        time_origin=prepared.time_origin,
        quantity=record.quantity,
        offset=offset,
        noise_std=float(fit.noise_std) * scale,
        fit_start=window[0],
        fit_stop=window[1],
        criterion=fit.criterion,
        details=dict(fit.details),
        band=None if band_filter is None else band_filter.band,
    )
