"""``identify``: frequency and damping of the modes of a free decay, with uncertainties.

Pipeline: :func:`~.preprocess.prepare` (onset, offset, end) -> optional band-pass (``band``) -> estimator ->
result. The default estimator (``auto`` = ``nls``) is variable-projection least squares of a sum of damped
sinusoids (:mod:`.estimators.varpro`), started from the matrix pencil (:mod:`.estimators.pencil`), with every
candidate mode fitted jointly (close modes included) and the model order chosen by the Bayesian information
criterion: a mode stays when removing it raises ``N ln(RSS) + 4 ln(N)`` per mode. Candidates that are rejected
(growing, too slow to be a mode, too heavily damped, outside the band, beyond ``modes``, not significant) are
reported in ``dropped`` with the reason. Uncertainties are the CRLB at the fitted residual noise (:mod:`.crlb`).

Band-pass. With ``band=(lo, hi)`` the decay is filtered (4th-order Butterworth, forwards and backwards, so
zero phase) and the filter's transients at both ends are left out (``8 / bandwidth`` seconds each). Filtering
keeps the poles of every mode; amplitudes are divided by the filter gain and carried back to the onset. Modes
found outside the band are fitted as nuisance terms and not reported. The noise of the filtered residual is
converted to the white-noise level of the full band (``s sqrt((fs/2) / B_eff)``, ``B_eff`` the filter's noise
bandwidth) before the CRLB is taken.

Single-mode estimators (``logdec``, ``logdec-regression``, ``hilbert``, ``half-power``) work on the strongest
mode in the band; when no band is given, the mode is isolated by a band-pass half-way to its neighbours and at
most up to 3 f0 (wide-band noise biases every sampled peak upwards), stated in the assumptions.
``logdec-paper`` reads the raw trace, as the paper did.
Their uncertainties come from a parametric bootstrap: their own estimate plus white noise at the measured level,
through the same processing.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.signal import butter, sosfiltfilt, sosfreqz
from threadpoolctl import threadpool_limits

from ..errors import InputError
from ._relations import modal_from_pole
from .crlb import crlb
from .estimators import (
    half_power,
    hilbert_envelope,
    logdec_n_periods,
    logdec_paper,
    logdec_regression,
    matrix_pencil,
    spectral_peaks,
    varpro_fit,
)
from .estimators.varpro import LONG_RECORD, solve_or_lstsq
from .model import basis
from .preprocess import prepare
from .record import Record
from .results import DroppedMode, IdentificationResult, IdentifiedMode

__all__ = ["METHODS", "identify", "refusal_reasons"]

METHODS = ("auto", "nls", "pencil", "logdec", "logdec-paper", "logdec-regression", "hilbert", "half-power")
SINGLE_MODE = ("logdec", "logdec-paper", "logdec-regression", "hilbert", "half-power")
MAX_CANDIDATES = 40  # modes fitted jointly at most (cost grows as N K^2)
MAX_ZETA = 0.3  # heavier damping than this is not a resonance a free decay can show in a few cycles
ONSET_FRACTION = 0.25  # onset moved by this fraction of the highest reported mode's period, either way
MIN_ONSET_SHIFT = 3  # samples, at least


# --------------------------------------------------------------------------------------------- band-pass
class _Band:
    """A zero-phase band-pass and what it does to amplitudes, noise and the usable samples."""

    def __init__(self, band, dt, size):
        lo, hi = float(band[0]), float(band[1])
        nyquist = 0.5 / dt
        if not (0 <= lo < hi):
            raise InputError(f"--band {lo:g}:{hi:g}: need 0 <= LO < HI")
        if lo >= nyquist:
            raise InputError(f"--band {lo:g}:{hi:g}: LO is above the Nyquist frequency {nyquist:g} Hz")
        hi = min(hi, 0.98 * nyquist)
        self.band = (lo, hi)
        if lo > 0:
            self.sos = butter(4, [lo, hi], btype="bandpass", fs=1.0 / dt, output="sos")
        else:
            self.sos = butter(4, hi, btype="lowpass", fs=1.0 / dt, output="sos")
        self.skip = int(np.ceil(8.0 / ((hi - lo) * dt)))
        if size - 2 * self.skip < 32:
            raise InputError(
                f"--band {lo:g}:{hi:g}: the filter needs {self.skip} samples to settle at each end, the decay has "
                f"{size}; widen the band or use a longer record"
            )
        f, h = sosfreqz(self.sos, worN=16384, fs=1.0 / dt)
        self._f, self._gain = f, np.abs(h) ** 2  # forwards and backwards: |H|^2
        self.noise_bandwidth = float(np.trapezoid(self._gain**2, f))
        self.white_factor = float(np.sqrt(nyquist / self.noise_bandwidth))

        # after filtering, the content lies below hi: keep every q-th sample with fs/q >= 2.5 hi
        self.stride = max(1, int(np.floor(1.0 / (2.5 * hi * dt))))
        self.decimated_white_factor = float(np.sqrt(nyquist / self.stride / self.noise_bandwidth))

    def apply(self, y, decimate: bool = False):
        z = sosfiltfilt(self.sos, y)[self.skip : y.size - self.skip]
        return z[:: self.stride] if decimate else z

    def gain(self, frequency):
        return np.interp(frequency, self._f, self._gain)

    def contains(self, frequency):
        return (frequency >= self.band[0]) & (frequency <= self.band[1])


# --------------------------------------------------------------------------------------------- helpers
def refusal_reasons(dropped, shown: int = 4) -> str:
    """Why the candidates were rejected, for a one-line refusal: the first ``shown``, then how many more.

    A handful explains the refusal; the dozens of over-damped candidates of a pulse or of noise would bury it.
    """
    text = "; ".join(f"{d.frequency:.4g} Hz: {d.reason}" for d in dropped[:shown]) or "none above the noise"
    if len(dropped) > shown:
        text += f"; and {len(dropped) - shown} more candidates"
    return text


def _band_hint(band, dt: float, duration: float) -> str:
    """What a band-pass cost the record, appended to a refusal in a band."""
    return (f"; the band's filter transient leaves out {2 * band.skip * dt:.3g} s of the {duration:.3g} s record: "
            f"try a wider --band")


def _energy(amplitude, sigma, duration):
    # sum of squares of A exp(-sigma t) cos(...) over the record, per unit dt
    sigma = np.maximum(sigma, 1e-12)
    return amplitude**2 * (1.0 - np.exp(-2.0 * sigma * duration)) / (4.0 * sigma)


def _linear_amplitudes(y, dt, sigma, omega):
    t = np.arange(y.size) * dt
    phi = basis(t, sigma, omega, offset=True)
    if y.size > LONG_RECORD and phi.shape[1] <= 17:
        # normal equations: one matrix product instead of an SVD of a long N x p matrix
        coefficients = solve_or_lstsq(phi.T @ phi, phi.T @ y)
    else:
        coefficients, *_ = np.linalg.lstsq(phi, y, rcond=None)
    residual = y - phi @ coefficients
    return coefficients, residual


def _modes_from_fit(t, sigma, omega, a, b, noise_std, gain, shift, uncertainty="crlb"):
    """IdentifiedModes from fitted parameters, with the CRLB; amplitudes back to the onset (shift s) / gain."""
    bound = crlb(t, sigma, omega, a, b, noise_std, offset=True)
    frequency, zeta = modal_from_pole(sigma, omega)
    modes = []
    for k in range(len(sigma)):
        c = (a[k] - 1j * b[k]) * np.exp(-(-sigma[k] + 1j * omega[k]) * shift) / gain[k]
        modes.append(
            IdentifiedMode(
                frequency=float(frequency[k]),
                damping_ratio=float(zeta[k]),
                frequency_std=float(bound.frequency_std[k]),
                damping_ratio_std=float(bound.damping_ratio_std[k]),
                amplitude=float(abs(c)),
                phase=float(np.angle(c)),
                amplitude_std=float(bound.amplitude_std[k] * abs(c) / max(np.hypot(a[k], b[k]), 1e-300)),
                uncertainty=uncertainty,
            )
        )
    return modes


def _screen(sigma, omega, amplitude, duration, dt, band):
    """Split pencil poles into (keep, dropped): growing, too slow, too damped, out of band (nuisance)."""
    frequency, zeta = modal_from_pole(sigma, omega)
    keep, nuisance, dropped = [], [], []
    for k in range(len(sigma)):
        f, z, amp = float(frequency[k]), float(zeta[k]), float(abs(amplitude[k]))
        if sigma[k] <= 0:
            dropped.append(DroppedMode(f, z, amp, "not decaying (zeta <= 0): noise, a drift or a stationary tone"))
        elif f * duration < 2.0:
            dropped.append(DroppedMode(f, z, amp, "fewer than 2 cycles in the record: treated as trend"))
        elif z > MAX_ZETA:
            dropped.append(DroppedMode(f, z, amp, f"damping ratio above {MAX_ZETA}: noise or trend, not a mode"))
        elif band is not None and not band.contains(f):
            if z <= 0.1:
                nuisance.append(k)
            else:
                dropped.append(DroppedMode(f, z, amp, "outside --band", category="out-of-band"))
        else:
            keep.append(k)
    return keep, nuisance, dropped


def _bic_prune(y, dt, sigma, omega, protected):
    """Indices of modes whose removal does not raise the BIC (N ln RSS + 4 ln N per mode)."""
    n = y.size
    long = n > LONG_RECORD and len(sigma) <= 8
    if long:
        # one basis and its Gram matrix give every sub-model's RSS: yy - b_S^T G_SS^-1 b_S
        phi = basis(np.arange(n) * dt, sigma, omega, offset=True)
        gram, b, yy = phi.T @ phi, phi.T @ y, float(y @ y)

        def rss_of(columns):
            return yy - float(b[columns] @ solve_or_lstsq(gram[np.ix_(columns, columns)], b[columns]))

        rss = rss_of(np.arange(phi.shape[1]))
    else:
        _, residual = _linear_amplitudes(y, dt, sigma, omega)
        rss = float(residual @ residual)
    failing = []
    for k in range(len(sigma)):
        if k in protected:
            continue
        others = np.arange(len(sigma)) != k
        if long:
            columns = np.array([c for c in range(2 * len(sigma) + 1) if c not in (2 * k, 2 * k + 1)])
            rss_k = rss_of(columns)
        else:
            _, r_k = _linear_amplitudes(y, dt, sigma[others], omega[others])
            rss_k = float(r_k @ r_k)
        delta = n * np.log(max(rss_k, 1e-300) / max(rss, 1e-300)) - 4.0 * np.log(n)
        if delta < 0:
            failing.append((k, delta))
    return failing


def _bic(rss, n, n_modes):
    return n * np.log(max(rss, 1e-300)) + 4.0 * n_modes * np.log(n)


def _add_from_residual(y, dt, fit, is_nuisance, band, duration, max_added=6):
    """Greedy forward step: seed a mode at the largest residual spectral peak, keep it when the BIC falls.

    The pencil's noise threshold misses weak, fast-decaying modes that the full-record fit can still resolve;
    this is where they are found (and where a silent drop would otherwise happen).
    """
    added = 0
    n = y.size
    for _ in range(max_added):
        # a low threshold (3 x the median level): the BIC, not the threshold, decides whether a mode is real
        peaks = spectral_peaks(
            fit.residual, dt, band=None if band is None else band.band, max_peaks=1, prominence=3.0
        )
        if peaks.frequency.size == 0:
            break
        f0, z0 = float(peaks.frequency[0]), float(min(peaks.damping_ratio[0], 0.1))
        if f0 * duration < 2.0:
            break
        omega0 = 2 * np.pi * f0
        sigma0 = z0 * omega0
        trial = varpro_fit(y, dt, np.append(fit.sigma, sigma0), np.append(fit.omega, omega0), offset=True)
        f_new, z_new = modal_from_pole(trial.sigma[-1], trial.omega[-1])
        valid = trial.sigma[-1] > 0 and z_new <= MAX_ZETA and np.all(trial.sigma > 0)
        rss_old = float(fit.residual @ fit.residual)
        rss_new = float(trial.residual @ trial.residual)
        k = fit.sigma.size
        if not valid or _bic(rss_new, n, k + 1) >= _bic(rss_old, n, k):
            break
        fit = trial
        outside = band is not None and not band.contains(f_new)
        is_nuisance = np.append(is_nuisance, outside)
        added += 1
    return fit, is_nuisance, added


# --------------------------------------------------------------------------------------------- NLS / pencil
@dataclass(frozen=True)
class _FitInput:
    """What a multi-mode fit takes: the samples, their interval (s), the time from the segment start to the first
    of them (s) and the factor from the residual noise to the white-noise level of the full band."""

    y: np.ndarray
    dt: float
    shift: float
    white_factor: float


@dataclass(frozen=True)
class _FitOptions:
    """What is asked of a multi-mode fit: the estimator, the band-pass, the number of modes (``None``: the BIC
    chooses) and the share of the top energy below which a fitted mode is not reported."""

    method: str
    band: _Band | None
    n_modes: int | None
    min_relative_energy: float = 1e-4


@dataclass(frozen=True)
class _Terms:
    """A fitted sum of damped sinusoids: poles, cosine and sine amplitudes, offset, residual, which are nuisance."""

    sigma: np.ndarray
    omega: np.ndarray
    a: np.ndarray
    b: np.ndarray
    offset: float
    residual: np.ndarray
    iterations: int
    is_nuisance: np.ndarray


@dataclass(frozen=True)
class _Fit:
    """What an estimator gives the result, in units of the prepared segment (``offset`` ``None``: none fitted)."""

    modes: list
    dropped: list
    residual_std: float
    noise_std: float
    offset: float | None
    criterion: str
    warnings: list
    details: dict


def _multi_mode(data: _FitInput, options: _FitOptions) -> _Fit:
    """Pencil start, candidate screening, joint fit (model order by BIC unless given), then the modes reported."""
    duration = data.y.size * data.dt
    warnings = []
    pencil = _pencil_start(data.y, data.dt, options)
    keep, nuisance, dropped = _candidates(pencil, duration, data.dt, options)
    index = list(keep) + list(nuisance)
    sigma, omega = pencil.sigma[index], pencil.omega[index]
    is_nuisance = np.array([False] * len(keep) + [True] * len(nuisance))
    if options.method == "pencil":
        terms, note = _linear_terms(data.y, data.dt, sigma, omega, is_nuisance), ""
    else:
        terms, note = _nls_terms(data.y, data.dt, sigma, omega, is_nuisance, options, dropped, warnings)
    return _report(terms, data, options, dropped, pencil.criterion + note, warnings)


def _pencil_start(y, dt, options: _FitOptions):
    """The matrix pencil: the estimator itself for ``pencil``, only a start for the fit otherwise."""
    peaks = spectral_peaks(y, dt)
    f_max = float(np.max(peaks.frequency)) * 1.3 if peaks.frequency.size else None
    order = None if options.n_modes is None else 2 * options.n_modes + 1
    if options.method == "pencil":
        # the estimator itself: a long pencil (L near N/3 is the statistically efficient choice)
        return matrix_pencil(y, dt, order=order, f_max=f_max, max_lag=500, max_rows=20000)
    # only a start for the fit: a short pencil is enough and cheap
    return matrix_pencil(y, dt, order=order, f_max=f_max, max_lag=120, max_rows=8000)


def _drop_pole(pencil, k, reason, **kwargs) -> DroppedMode:
    f, z = modal_from_pole(pencil.sigma[k], pencil.omega[k])
    return DroppedMode(float(f), float(z), float(abs(pencil.amplitude[k])), reason, **kwargs)


def _candidates(pencil, duration, dt, options: _FitOptions):
    """(kept, nuisance, dropped) pencil poles: screened, at most ``n_modes`` kept, out-of-band terms only when they
    carry energy that leaks into the band, at most :data:`MAX_CANDIDATES` in all (the strongest)."""
    band, n_modes = options.band, options.n_modes
    keep, nuisance, dropped = _screen(pencil.sigma, pencil.omega, pencil.amplitude, duration, dt, band)
    if not keep:
        where = f"band {band.band[0]:g}-{band.band[1]:g} Hz" if band else "full band"
        raise InputError(f"no decaying mode found in the record ({where}): {refusal_reasons(dropped)}")
    energy = _energy(np.abs(pencil.amplitude), pencil.sigma, duration)
    if n_modes is not None and len(keep) > n_modes:
        keep = sorted(keep, key=lambda k: -energy[k])
        dropped.extend(_drop_pole(pencil, k, f"beyond --modes {n_modes}") for k in keep[n_modes:])
        keep = keep[:n_modes]
    # out-of-band terms only matter when they carry energy that leaks into the band
    top = max(energy[k] for k in keep)
    dropped.extend(_drop_pole(pencil, k, "outside --band", category="out-of-band")
                   for k in [k for k in nuisance if energy[k] < 1e-3 * top])
    nuisance = [k for k in nuisance if energy[k] >= 1e-3 * top]
    if len(keep) + len(nuisance) > MAX_CANDIDATES:
        ranked = sorted(list(keep) + list(nuisance), key=lambda k: -energy[k])
        dropped.extend(_drop_pole(pencil, k, f"weakest beyond the {MAX_CANDIDATES} candidates a fit takes")
                       for k in ranked[MAX_CANDIDATES:])
        chosen = set(ranked[:MAX_CANDIDATES])
        keep = [k for k in keep if k in chosen]
        nuisance = [k for k in nuisance if k in chosen]
    return keep, nuisance, dropped


def _linear_terms(y, dt, sigma, omega, is_nuisance) -> _Terms:
    """The pencil's poles with their amplitudes and offset by linear least squares."""
    coefficients, residual = _linear_amplitudes(y, dt, sigma, omega)
    a, b = coefficients[0:-1:2], coefficients[1:-1:2]
    return _Terms(sigma, omega, a, b, float(coefficients[-1]), residual, 0, is_nuisance)


def _nls_terms(y, dt, sigma, omega, is_nuisance, options: _FitOptions, dropped, warnings):
    """(terms, note on the model order): the pruned joint fit, then weak modes added from the residual."""
    fit, is_nuisance = _pruned_fit(y, dt, sigma, omega, is_nuisance, options.n_modes, dropped, warnings)
    note = ""
    if options.n_modes is None and len(fit.sigma) <= 10 and y.size <= LONG_RECORD:
        fit, is_nuisance, added = _add_from_residual(y, dt, fit, is_nuisance, options.band, y.size * dt)
        if added:
            note = f"; {added} weak mode(s) added from residual spectrum peaks (kept as they lower the BIC)"
    elif options.n_modes is None and y.size > LONG_RECORD:
        note = f"; residual search for weak modes skipped (record longer than {LONG_RECORD} samples)"
    return _Terms(fit.sigma, fit.omega, fit.a, fit.b, fit.offset, fit.residual, fit.iterations, is_nuisance), note


def _pruned_fit(y, dt, sigma, omega, is_nuisance, n_modes, dropped, warnings):
    """(fit, is_nuisance): fit jointly, remove the non-physical terms (then, by the BIC, the insignificant ones)
    and fit again, at most 6 rounds."""
    for _ in range(6):
        fit = varpro_fit(y, dt, sigma, omega, offset=True)
        if not fit.converged:
            warnings.append(f"nls: {fit.message}")
        sigma, omega = fit.sigma, fit.omega
        bad = [k for k in range(len(sigma)) if sigma[k] <= 0 or modal_from_pole(sigma[k], omega[k])[1] > MAX_ZETA]
        # non-decaying modes go first; the BIC is only meaningful among physical ones
        failing = [] if (n_modes is not None or bad) else _bic_prune(y, dt, sigma, omega, protected=set())
        remove = sorted(set(bad) | {k for k, _ in failing})
        if not remove:
            return fit, is_nuisance
        dropped.extend(_removed(fit, remove, bad, is_nuisance))
        mask = np.ones(len(sigma), dtype=bool)
        mask[remove] = False
        sigma, omega, is_nuisance = sigma[mask], omega[mask], is_nuisance[mask]
        if not np.any(~is_nuisance):
            raise InputError(f"no decay: no significant decaying mode in the record: {refusal_reasons(dropped)}")
    return varpro_fit(y, dt, sigma, omega, offset=True), is_nuisance


def _removed(fit, remove, bad, is_nuisance) -> list:
    """The dropped-mode entries for the terms removed from a fit (nuisance terms are not listed)."""
    entries = []
    for k in remove:
        f, z = modal_from_pole(fit.sigma[k], fit.omega[k])
        amp = float(np.hypot(fit.a[k], fit.b[k]))
        if is_nuisance[k]:
            continue
        reason = (
            "not decaying after the fit"
            if fit.sigma[k] <= 0
            else f"damping ratio above {MAX_ZETA} after the fit"
            if k in bad
            else "not significant: removing it does not raise the BIC"
        )
        entries.append(DroppedMode(float(f), float(z), amp, reason))
    return entries


def _report(terms: _Terms, data: _FitInput, options: _FitOptions, dropped, criterion, warnings) -> _Fit:
    """Noise levels, the modes with their CRLB, and which of them are reported (in band, above the energy share)."""
    y, band = data.y, options.band
    p = 4 * len(terms.sigma) + 1
    residual_std = float(np.sqrt(terms.residual @ terms.residual / max(y.size - p, 1)))
    noise_std = residual_std * data.white_factor
    gain = np.ones(len(terms.sigma)) if band is None else band.gain(terms.omega / (2 * np.pi))
    t = np.arange(y.size) * data.dt
    modes = _modes_from_fit(t, terms.sigma, terms.omega, terms.a, terms.b, noise_std, gain, data.shift)
    is_nuisance = terms.is_nuisance
    if band is not None:
        # the fit moves poles: a term started in the band can end outside it (and is then not reported either)
        is_nuisance = is_nuisance | ~band.contains(np.array([m.frequency for m in modes]))
        if is_nuisance.all():
            raise InputError(f"no decaying mode in band {band.band[0]:g}-{band.band[1]:g} Hz after the fit: "
                             f"every term converged outside it")
    for k in np.nonzero(is_nuisance)[0]:
        m = modes[k]
        dropped.append(DroppedMode(m.frequency, m.damping_ratio, m.amplitude,
                                   "outside --band: fitted jointly as a nuisance mode, not reported",
                                   category="out-of-band fitted"))
    reported = _above_energy_share(modes, is_nuisance, y.size * data.dt, options.min_relative_energy, dropped)
    n_modes = options.n_modes
    criterion = (
        f"pencil start: {criterion}; " + ("modes kept by BIC (N ln RSS + 4 ln N per mode)" if n_modes is None
                                          else f"{n_modes} modes given")
    )
    return _Fit(reported, dropped, residual_std, noise_std, terms.offset, criterion, warnings,
                {"iterations": terms.iterations})


def _above_energy_share(modes, is_nuisance, duration, min_relative_energy, dropped) -> list:
    """The modes reported, by frequency: in band and above ``min_relative_energy`` of the top decay energy.

    Real structures are not exactly sums of damped sinusoids; at high SNR the BIC keeps small terms that model
    that mismatch. They stay in the fit but are reported only above a stated share of the top energy.
    """
    energies = np.array([_energy(m.amplitude, m.decay_rate, duration) for m in modes])
    top = max(energies[k] for k in range(len(modes)) if not is_nuisance[k])
    hidden = is_nuisance.copy()
    for k, m in enumerate(modes):
        if not hidden[k] and energies[k] < min_relative_energy * top:
            hidden[k] = True
            dropped.append(DroppedMode(m.frequency, m.damping_ratio, m.amplitude,
                                       f"energy below {min_relative_energy:g} of the strongest mode: fitted, "
                                       f"not reported"))
    reported = [m for k, m in enumerate(modes) if not hidden[k]]
    reported.sort(key=lambda m: m.frequency)
    return reported

# --------------------------------------------------------------------------------------------- single mode
def _run_single(method, y, dt, frequency, noise_std, band):
    if method == "logdec-paper":
        return logdec_paper(y, dt, frequency)
    if method == "logdec":
        return logdec_n_periods(y, dt, frequency, noise_std)
    if method == "logdec-regression":
        return logdec_regression(y, dt, frequency, noise_std)
    if method == "hilbert":
        return hilbert_envelope(y, dt, frequency, noise_std)
    return half_power(y, dt, frequency, band=None if band is None else band.band)


@dataclass(frozen=True)
class _Survey:
    """The modes present (frequency in Hz, damping ratio, decay energy) and the raw record's white-noise level."""

    frequency: np.ndarray
    damping_ratio: np.ndarray
    energy: np.ndarray
    white: float

    @property
    def strongest(self) -> int:
        return int(np.argmax(self.energy))


@dataclass(frozen=True)
class _SingleProcessing:
    """One single-mode estimate of the mode at ``f0``: the optional band-pass, then the estimator."""

    method: str
    dt: float
    f0: float
    white: float
    band: _Band | None

    def __call__(self, y):
        z = y if self.band is None else self.band.apply(y)
        noise = self.white if self.band is None else self.white / self.band.white_factor
        return _run_single(self.method, z, self.dt, self.f0, noise, self.band)


def _single_mode(y_raw, dt, method, band, bootstrap, seed, assumptions) -> _Fit:
    """Run a single-mode estimator on the strongest mode, with a parametric bootstrap for its scatter."""
    criterion = "single mode: the strongest spectral peak" + (" in the band" if band else "")
    survey = _survey(y_raw, dt, band)
    strongest = survey.strongest
    f0 = float(survey.frequency[strongest])
    if band is None and method != "logdec-paper":
        band = _isolating_band(method, f0, np.delete(survey.frequency, strongest), dt, y_raw.size, assumptions)
    process = _SingleProcessing(method, dt, f0, survey.white, band)
    estimate = process(y_raw)
    clean, amplitude, phase = _clean_decay(estimate, band, y_raw.size, dt)
    f_std, z_std, a_std, n_replicates = _bootstrap_std(process, clean, survey.white, bootstrap, seed)
    mode = IdentifiedMode(
        frequency=estimate.frequency,
        damping_ratio=estimate.damping_ratio,
        frequency_std=f_std,
        damping_ratio_std=z_std,
        amplitude=float(amplitude),
        phase=float(phase),
        amplitude_std=a_std,
        uncertainty=f"bootstrap({n_replicates})",
    )
    dropped = [
        DroppedMode(float(f), float(z), float("nan"), f"{method} is a single-mode estimator: not analysed")
        for k, (f, z) in enumerate(zip(survey.frequency, survey.damping_ratio, strict=True))
        if k != strongest
    ]
    residual = y_raw - clean
    return _Fit([mode], dropped, float(np.std(residual)), survey.white, None, criterion, list(estimate.warnings),
                estimate.details)


def _survey(y_raw, dt, band) -> _Survey:
    """The modes present: matrix-pencil poles that are decaying, resonant and carry >= 1 % of the top energy."""
    duration = y_raw.size * dt
    survey = matrix_pencil(y_raw, dt, max_lag=120, max_rows=4000)
    white = survey.noise_std  # white-noise level of the raw record (median singular value)
    if band is not None:
        # the modes in the band are surveyed on the band-passed decay, where they are not drowned by others
        survey = matrix_pencil(band.apply(y_raw), dt, max_lag=120, max_rows=4000, f_max=band.band[1])
    keep, _, _ = _screen(survey.sigma, survey.omega, survey.amplitude, duration, dt, band)
    survey_f, survey_z = modal_from_pole(survey.sigma[keep], survey.omega[keep])
    energy = _energy(np.abs(survey.amplitude[keep]), survey.sigma[keep], duration)
    if energy.size:
        significant = energy >= 0.01 * energy.max()
        survey_f, survey_z, energy = survey_f[significant], survey_z[significant], energy[significant]
    if survey_f.size == 0:
        raise InputError("no decaying mode stands above the noise; no decay to analyse")
    return _Survey(survey_f, survey_z, energy, white)


def _isolating_band(method, f0, others, dt, size, assumptions):
    """A band-pass half-way to the neighbouring modes and at most up to 3 f0, or ``None`` when they are too close.

    It isolates the mode and, alone or not, cuts the wide-band noise that biases every peak upwards.
    """
    gap = float(np.min(np.abs(others - f0))) if others.size else np.inf
    lo, hi = max(f0 - gap / 2, 0.0), min(f0 + gap / 2, 3.0 * f0)
    if lo < 0.5 * f0:
        lo = 0.0
    try:
        band = _Band((lo, hi), dt, size)
    except InputError:
        assumptions.append(f"{method}: other modes present and too close to isolate; raw trace used")
        return None
    assumptions.append(
        f"{method}: mode at {f0:.4g} Hz isolated by a band-pass {lo:.4g}-{hi:.4g} Hz (half-way to the "
        f"neighbouring modes, at most 3 f0); the first and last {band.skip} samples left out"
    )
    return band


def _clean_decay(estimate, band, size, dt):
    """(samples, amplitude, phase) of the estimate as a noise-free decay from the onset (the bootstrap's truth)."""
    shift = 0.0 if band is None else band.skip * dt
    t = np.arange(size) * dt
    omega = 2 * np.pi * estimate.frequency
    sigma = estimate.damping_ratio * omega / np.sqrt(max(1 - estimate.damping_ratio**2, 1e-12))
    gain = 1.0 if band is None else float(band.gain(estimate.frequency))
    amplitude = estimate.amplitude * np.exp(sigma * shift) / gain
    phase = estimate.phase if np.isfinite(estimate.phase) else 0.0
    clean = amplitude * np.exp(-sigma * t) * np.cos(omega * t + phase)
    return clean, amplitude, phase


def _bootstrap_std(process, clean, white, bootstrap, seed):
    """(frequency, damping ratio, amplitude std, replicates): the estimate as truth, white noise at the measured
    level, same processing; ``nan`` when fewer than half the replicates (at least 3) give an estimate."""
    rng = np.random.default_rng(seed)
    replicates = []
    for _ in range(bootstrap):
        try:
            replicates.append(process(clean + white * rng.standard_normal(clean.size)))
        except InputError:
            continue
    if len(replicates) >= max(3, bootstrap // 2):
        f_std = float(np.std([r.frequency for r in replicates], ddof=1))
        z_std = float(np.std([r.damping_ratio for r in replicates], ddof=1))
        a_std = float(np.std([r.amplitude for r in replicates], ddof=1))
    else:
        f_std = z_std = a_std = float("nan")
    return f_std, z_std, a_std, len(replicates)

def _scaled_details(details: dict, scale: float) -> dict:
    """An estimator's details with its sample values (``peak_values``) back in the record's unit."""
    if "peak_values" not in details:
        return details
    return {**details, "peak_values": tuple(float(v) * scale for v in details["peak_values"])}


# --------------------------------------------------------------------------------------------- entry point
def identify(
    data,
    dt: float | None = None,
    method: str = "auto",
    band: tuple[float, float] | None = None,
    modes: int | None = None,
    quantity: str | None = None,
    detrend: str = "constant",
    trim: bool = True,
    bootstrap: int = 40,
    seed: int = 0,
    min_relative_energy: float = 1e-4,
    force=None,
    onset_uncertainty: bool = True,
) -> IdentificationResult:
    """Identify frequency and damping of the modes in a free-decay record.

    Parameters
    ----------
    data : Record or array
        A :class:`~.record.Record` (from :func:`~.readers.read_record` or :mod:`.synthetic`) or samples in
        memory, read by :func:`~.readers.record_from_array` with the roles a file of them gets: a 1-D array is
        the response (``dt`` required; ``force`` its force channel, if any), a 2-D array is read like the same
        array saved as NPY (time, force and response channels), so it gives what ``read_record`` of that file
        gives.
    method : str
        ``auto`` (= ``nls``), ``nls``, ``pencil``, ``logdec`` (n periods), ``logdec-paper`` (single period,
        the paper's Eq. 13-14), ``logdec-regression``, ``hilbert`` or ``half-power``.
    band : (lo, hi), optional
        Frequency band in Hz: only modes in it are reported (see the module text).
    modes : int, optional
        Number of modes to fit instead of the automatic order.
    quantity : str, optional
        What raw samples measure (``acceleration``, ``velocity``, ``displacement``).
    bootstrap : int
        Replicates for the uncertainty of the single-mode estimators (0: none).
    min_relative_energy : float
        Modes whose decay energy ``A^2 / 4 sigma`` is below this share of the strongest are fitted but listed
        in ``dropped`` rather than reported (model-mismatch terms of real structures).
    force : array, optional
        Force samples beside a 1-D response (the onset is then the end of the force pulse).
    onset_uncertainty : bool
        For ``nls`` and ``pencil``: run the identification again with the onset moved a quarter period of the
        highest reported mode (at least 3 samples) either way and add the spread of the estimates, less what the
        noise alone explains, to the CRLB in quadrature (``*_std_onset``; ``*_std_crlb`` keeps the bound).

    Examples
    --------
    >>> from flexdyn.identify import synthetic
    >>> record = synthetic.free_decay(39.4, 0.0088, fs=5000, duration=2.0, noise=0.01, seed=1)
    >>> result = identify(record)
    >>> mode = result.modes[0]
    >>> round(mode.frequency, 1), abs(mode.damping_ratio - 0.0088) < 4 * mode.damping_ratio_std
    (39.4, True)
    """
    # Every matrix here is small or tall and thin: BLAS threads do not speed it up, and on a busy machine they
    # contend and make it several times slower (a 251 x 251 eigh: 0.9 s threaded on a loaded 2-core machine, 17 ms
    # on one thread).
    request = _Request(method=method, band=band, modes=modes, detrend=detrend, trim=trim, bootstrap=bootstrap,
                       seed=seed, min_relative_energy=min_relative_energy, onset_uncertainty=onset_uncertainty)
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

    @property
    def method_used(self) -> str:
        return "nls" if self.method == "auto" else self.method


def _sample_interval(dt) -> float:
    """``dt`` of raw samples as a float, checked finite and > 0."""
    if dt is None:
        raise InputError("identify: raw samples need dt (the sample interval in s)")
    try:
        value = float(dt)
    except (TypeError, ValueError):
        raise InputError(f"identify: dt = {dt!r} is not a number (the sample interval in s)") from None
    if not (np.isfinite(value) and value > 0):
        raise InputError(f"identify: dt = {value:g} s: the sample interval must be a finite number > 0")
    return value


def _identify(data, dt, quantity, force, request: _Request) -> IdentificationResult:
    """Check the options, read the data as a record and identify it; errors name the record."""
    method, modes = request.method, request.modes
    if method not in METHODS:
        raise InputError(f"--method {method!r}: must be one of {', '.join(METHODS)}")
    if modes is not None and not 1 <= modes <= MAX_CANDIDATES:
        raise InputError(f"--modes {modes}: must be between 1 and {MAX_CANDIDATES} (the modes one fit takes)")
    if isinstance(data, Record):
        from .readers import check_sample_interval

        record = data
        check_sample_interval(record.dt, record.name)
        if force is not None:
            raise InputError(f"{record.name}: force= is for raw samples; a Record carries its own force channel")
    else:
        from .readers import record_from_array

        two_d = np.ndim(data) == 2 or getattr(np.asarray(data).dtype, "names", None)
        record = record_from_array(data, dt=None if (two_d and dt is None) else _sample_interval(dt), force=force,
                                   quantity=quantity, source="identify")
    try:
        return _identify_record(record, request)
    except InputError as error:
        # the estimators do not know the file: name it, so that a batch of records says which one failed
        if str(error).startswith(record.name):
            raise
        raise InputError(f"{record.name}: {error}") from None


def _fit_input(y, dt, band_filter):
    """(samples, their interval, time from the segment start to the first of them, white-noise factor) that a
    multi-mode fit takes: the segment itself, or band-passed, cut by the filter transient and decimated."""
    if band_filter is None:
        return y, dt, 0.0, 1.0
    return (band_filter.apply(y, decimate=True), dt * band_filter.stride, band_filter.skip * dt,
            band_filter.decimated_white_factor)


def _fit_data(y, dt, band_filter) -> _FitInput:
    """:func:`_fit_input` as a :class:`_FitInput`."""
    return _FitInput(*_fit_input(y, dt, band_filter))


def onset_shift(modes, dt: float) -> int:
    """Samples by which the onset is moved either way for the onset uncertainty: a quarter period of the
    highest reported mode, at least :data:`MIN_ONSET_SHIFT` (an impact's pulse lasts about a period of the highest
    mode it excites, so this is the scale on which its end is uncertain)."""
    highest = max(m.frequency for m in modes)
    return max(MIN_ONSET_SHIFT, round(ONSET_FRACTION / (highest * dt)))


def _refit(record, request: _Request, shift_samples):
    """The modes reported when the whole identification (pencil start, model order, fit, CRLB) is run again with
    the onset moved by ``shift_samples``."""
    prepared = prepare(record, detrend=request.detrend, trim=False, onset_shift=shift_samples)
    band_filter = None if request.band is None else _Band(request.band, prepared.dt, prepared.segment.size)
    options = _FitOptions(request.method_used, band_filter, request.modes, request.min_relative_energy)
    return _multi_mode(_fit_data(prepared.segment, prepared.dt, band_filter), options).modes


def _match(modes, others) -> list:
    """For each of ``modes`` the nearest of ``others`` in frequency, or ``None`` when it is farther than 0.5 % or
    than half the distance to the nearest other mode of ``modes`` (a close pair stays two)."""
    frequencies = np.array([m.frequency for m in modes])
    candidates = np.array([m.frequency for m in others])
    matched = []
    for j, f in enumerate(frequencies):
        gap = np.min(np.abs(np.delete(frequencies, j) - f)) if frequencies.size > 1 else np.inf
        if candidates.size == 0:
            matched.append(None)
            continue
        k = int(np.argmin(np.abs(candidates - f)))
        matched.append(others[k] if abs(candidates[k] - f) <= min(0.005 * f, 0.5 * gap) else None)
    return matched


def _excess_spread(values, stds) -> float:
    """The spread of estimates over onset choices beyond what the noise alone makes (``nan`` if < 2 values).

    The estimates come from nested sample sets (a later onset keeps a subset of the samples); for an efficient
    estimator the covariance of two of them is the smaller variance (Hausman), so white noise alone gives an
    expected sample variance ``(sum v_i - sum_ij min(v_i, v_j) / n) / (n - 1)``. What the onset choice adds is the
    observed sample variance beyond that, clipped at 0.
    """
    keep = np.isfinite(values) & np.isfinite(stds)
    values, variances = np.asarray(values)[keep], np.square(np.asarray(stds)[keep])
    n = values.size
    if n < 2:
        return float("nan")
    expected = (variances.sum() - np.minimum.outer(variances, variances).sum() / n) / (n - 1)
    return float(np.sqrt(max(float(np.var(values, ddof=1)) - expected, 0.0)))


def _with_onset_uncertainty(modes, record, request: _Request, dt, assumptions, warnings):
    """The reported modes with their onset uncertainty added in quadrature to the CRLB (see ``identify``)."""
    q = onset_shift(modes, dt)
    runs = []
    for k in (-q, q):
        try:
            runs.append(_match(modes, _refit(record, request, k)))
        except (InputError, np.linalg.LinAlgError):
            # too few samples left, no mode, or a singular fit (two trial modes met): no estimate at that shift
            continue
    assumptions.append(
        f"uncertainty: std = sqrt(std_CRLB^2 + std_onset^2); std_onset from the identification run again with the "
        f"onset moved by {q} samples ({q * dt:.3g} s, a quarter period of the highest reported mode) either way "
        f"(modes matched within 0.5 % and half the distance to a neighbour), less the share of their spread that "
        f"the noise alone explains"
    )
    updated = []
    for j, m in enumerate(modes):
        found = [m] + [run[j] for run in runs if run[j] is not None]
        if len(runs) and len(found) == 1:
            warnings.append(f"the mode at {m.frequency:.5g} Hz is not found again when the onset moves by {q} "
                            f"samples either way: it may be a term of the fit rather than a mode")
        f_onset = _excess_spread([x.frequency for x in found], [x.frequency_std for x in found])
        z_onset = _excess_spread([x.damping_ratio for x in found], [x.damping_ratio_std for x in found])
        if not (np.isfinite(f_onset) and np.isfinite(z_onset)):
            updated.append(m)  # not assessed: the CRLB alone, and uncertainty says "crlb"
            continue
        updated.append(replace(
            m, frequency_std=float(np.hypot(m.frequency_std, f_onset)),
            damping_ratio_std=float(np.hypot(m.damping_ratio_std, z_onset)),
            frequency_std_crlb=m.frequency_std, damping_ratio_std_crlb=m.damping_ratio_std,
            frequency_std_onset=f_onset, damping_ratio_std_onset=z_onset, uncertainty="crlb+onset",
        ))
    return updated


def _check_decay(method_used, modes_found, record, band_filter, dt, warnings):
    """Refuse a multi-mode fit whose damping is indistinguishable from zero; warn for a single-mode estimator."""
    if method_used not in SINGLE_MODE and all(not (m.damping_ratio > 2 * m.damping_ratio_std) for m in modes_found):
        listing = ", ".join(f"{m.frequency:.4g} Hz zeta {m.damping_ratio:.3g} +- {m.damping_ratio_std:.2g}"
                            for m in modes_found[:4])
        listing += f", and {len(modes_found) - 4} more" if len(modes_found) > 4 else ""
        hint = "" if band_filter is None else _band_hint(band_filter, dt, record.duration)
        raise InputError(f"{record.name}: no decay: the damping is not distinguishable from zero ({listing}){hint}")
    if method_used in SINGLE_MODE:
        for m in modes_found:
            if not (m.damping_ratio > 2 * m.damping_ratio_std):
                # the peak/envelope estimators can return zeta <= 0 from noisy peaks: say so, do not refuse,
                # since showing how bad e.g. the paper's estimator is on a record is a legitimate use
                warnings.append(
                    f"{method_used}: zeta = {m.damping_ratio:.3g} +- {m.damping_ratio_std:.2g} at "
                    f"{m.frequency:.5g} Hz is not distinguishable from zero (or negative): this estimator "
                    f"cannot resolve the decay here; use --method nls"
                )


def _identify_record(record, request: _Request) -> IdentificationResult:
    """Prepare the record, band-pass it if asked, run the estimator, check the decay, add the onset uncertainty."""
    method_used = request.method_used
    # Model fits use every sample after the onset (noise-only samples cost time, not accuracy); the
    # peak- and envelope-based estimators need the record cut at the noise floor.
    cut = request.trim and method_used in SINGLE_MODE and method_used != "half-power"
    prepared = prepare(record, detrend=request.detrend, trim=cut)
    dt = prepared.dt
    assumptions = [
        *record.assumptions,
        *prepared.assumptions,
        "model: viscously damped modes, x = sum A exp(-zeta omega_n t) cos(omega_d t + phi), white noise",
        "frequency: damped natural frequency f_d; natural_frequency = f_d / sqrt(1 - zeta^2)",
    ]
    warnings = list(prepared.warnings)
    band_filter = _band_filter(request.band, dt, prepared.segment.size, assumptions)
    if method_used in SINGLE_MODE:
        # the segment is of order one (divided by prepared.scale); amplitudes are scaled back below
        fit = _single_mode(prepared.segment, dt, method_used, band_filter, request.bootstrap, request.seed,
                           assumptions)
        fit = replace(fit, details=_scaled_details(fit.details, prepared.scale))
        window = prepared.time_origin, prepared.time_origin + prepared.segment.size * dt
    else:
        fit, window = _multi_mode_fit(prepared, record, method_used, band_filter, request, assumptions)
    warnings.extend(fit.warnings)
    modes_found = fit.modes
    _check_decay(method_used, modes_found, record, band_filter, dt, warnings)
    if method_used not in SINGLE_MODE and request.onset_uncertainty:
        modes_found = _with_onset_uncertainty(modes_found, record, request, dt, assumptions, warnings)
    if record.duration * min(m.frequency for m in modes_found) < 3:
        warnings.append("record shorter than 3 periods of the lowest mode: its estimate is poorly conditioned")
    return _result(record, prepared, method_used, replace(fit, modes=modes_found), window, band_filter,
                   assumptions, warnings)


def _band_filter(band, dt, size, assumptions):
    """The band-pass asked for (stated in the assumptions), or ``None``."""
    if band is None:
        return None
    band_filter = _Band(band, dt, size)
    assumptions.append(
        f"band {band_filter.band[0]:g}-{band_filter.band[1]:g} Hz: zero-phase Butterworth band-pass, "
        f"{band_filter.skip} samples left out at each end; only modes in the band are reported"
    )
    return band_filter


def _multi_mode_fit(prepared, record, method_used, band_filter, request: _Request, assumptions):
    """(fit, (start, stop) of the samples fitted in s): the multi-mode fit of the prepared segment; a refusal in a
    band says how the band could be chosen."""
    data = _fit_data(prepared.segment, prepared.dt, band_filter)
    if band_filter is not None and band_filter.stride > 1:
        assumptions.append(f"band-passed decay decimated by {band_filter.stride} for the fit")
    options = _FitOptions(method_used, band_filter, request.modes, request.min_relative_energy)
    try:
        fit = _multi_mode(data, options)
    except InputError as error:
        if band_filter is None:
            raise
        raise InputError(f"{error}{_band_hint(band_filter, prepared.dt, record.duration)}") from None
    fit_start = prepared.time_origin + data.shift
    return fit, (fit_start, fit_start + data.y.size * data.dt)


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
