"""The multi-mode strategy of :func:`~.core.identify` (``nls``, ``pencil``): every candidate mode fitted jointly.

The matrix pencil (:mod:`.estimators.pencil`) gives the candidates: its poles, screened (growing, too slow to be a
mode, too heavily damped, outside the band, beyond ``modes``), at most :data:`~._fit.MAX_CANDIDATES` of them. For
``pencil`` they are the estimate (amplitudes by linear least squares); for ``nls`` they start a variable-projection
fit (:mod:`.estimators.varpro`) whose model order a likelihood-ratio test chooses (:mod:`.order`): a mode stays
when removing it raises the RSS by at least ``2 ln(M / P_FA)`` times the noise power at its frequency, and weak
modes the pencil missed are added from peaks of the residual spectrum while they pass the same test (false-alarm
probability ``P_FA`` = 1e-3 per record and stage). Modes outside the band are fitted as nuisance terms and not
reported; so are modes below ``min_relative_energy`` of the strongest.

Stationary tones. A term that does not decay, or whose damping ratio is not distinguishable from zero (within 2
of its standard deviations), and whose amplitude changes by less than a factor e over the fit (``|sigma| T < 1``)
is a stationary tone (mains hum, a machine nearby), not a mode: it stays in the fit as a nuisance term (left out,
the tone's energy would bias the modes beside it by many of their standard deviations), is listed in ``dropped``
(category ``"stationary tone"``; ``"trend"`` with fewer than 2 cycles in the fit, a drift left in the record)
and not reported; :func:`~.core.identify` says so in a warning.

Uncertainties are the CRLB at the fitted residual noise (:mod:`.crlb`), the noise converted to the white-noise
level of the full band.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import gammaincc

from ..errors import InputError
from ._fit import MAX_CANDIDATES, MAX_ZETA, _energy, _Fit, _Options, _screen, refusal_reasons
from ._relations import modal_from_pole
from .band import FitSamples
from .crlb import bound_from_information, fisher_information
from .estimators import matrix_pencil, spectral_peaks, varpro_fit
from .estimators.varpro import LONG_RECORD, refine_fit, solve_or_lstsq
from .geometric import Blocks, mode_columns
from .model import basis
from .order import SignificanceTest
from .results import DroppedMode, IdentifiedMode

TONE = "stationary tone"  # the category of the dropped entry of a tone kept in the fit
TREND = "trend"  # ... of such a term with fewer than 2 cycles in the fit (a drift left in the record)


def _tone_like(sigma, duration):
    """Whether terms of decay rates ``sigma`` (1/s) change their amplitude by less than a factor e over
    ``duration`` s: a stationary tone when they do not decay, kept in the fit rather than removed."""
    return np.abs(np.asarray(sigma)) * duration < 1.0

__all__ = ["multi_mode", "refit_from"]


def _linear_amplitudes(y, dt, sigma, omega):
    """(coefficients, residual): amplitudes and offset of the modes ``(sigma, omega)`` by linear least squares."""
    if y.size > LONG_RECORD and 2 * len(sigma) + 1 <= 17:
        # normal equations in closed form (:mod:`.geometric`): one pass over the samples, no N x p basis
        blocks, s_dt = Blocks(y), (-np.asarray(sigma) + 1j * np.asarray(omega)) * dt
        gram, rhs = _normal_system(blocks, s_dt, y)
        coefficients = solve_or_lstsq(gram, rhs)
        return coefficients, blocks.residual(s_dt, coefficients[0:-1:2] - 1j * coefficients[1:-1:2],
                                             float(coefficients[-1]))
    phi = basis(np.arange(y.size) * dt, sigma, omega, offset=True)
    coefficients, *_ = np.linalg.lstsq(phi, y, rcond=None)
    residual = y - phi @ coefficients
    return coefficients, residual


def _normal_system(blocks: Blocks, s_dt, y):
    """``(Phi^T Phi, Phi^T y)`` of the basis with an offset: the Gram matrix in closed form, the sums of ``y``
    against each mode in one pass."""
    m0, _ = blocks.moments(s_dt, first=False)
    rhs = np.empty(2 * s_dt.size + 1)
    rhs[0:-1:2], rhs[1:-1:2], rhs[-1] = m0.real, m0.imag, float(np.sum(y))
    return mode_columns(s_dt, offset=True).gram(y.size), rhs


def _modes_from_fit(size, dt, sigma, omega, a, b, noise_std, gain, shift, uncertainty="crlb"):
    """IdentifiedModes from fitted parameters (``size`` samples every ``dt``), with the CRLB (the Fisher information
    in closed form); amplitudes back to the onset (shift s) / gain."""
    information = fisher_information(size, dt, sigma, omega, a, b, offset=True)
    bound = bound_from_information(information, noise_std, sigma, omega, a, b, offset=True)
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



def _prune_insignificant(y, dt, sigma, omega, test: SignificanceTest):
    """(index, statistic) of the modes whose removal raises the RSS by less than the test's threshold.

    Each mode is left out in turn, the amplitudes of the others refitted by linear least squares; ``T`` is the
    rise of the RSS over the noise power at the mode's frequency (:class:`~.order.SignificanceTest`).
    """
    n = y.size
    long = n > LONG_RECORD and len(sigma) <= 8
    if long:
        # one Gram matrix (closed form) and one pass over the samples give every sub-model's RSS:
        # yy - b_S^T G_SS^-1 b_S
        gram, b = _normal_system(Blocks(y), (-np.asarray(sigma) + 1j * np.asarray(omega)) * dt, y)
        yy = float(y @ y)

        def rss_of(columns):
            return yy - float(b[columns] @ solve_or_lstsq(gram[np.ix_(columns, columns)], b[columns]))

        rss = rss_of(np.arange(gram.shape[0]))
    else:
        _, residual = _linear_amplitudes(y, dt, sigma, omega)
        rss = float(residual @ residual)
    dof = n - 4 * len(sigma) - 1
    failing = []
    for k in range(len(sigma)):
        others = np.arange(len(sigma)) != k
        if long:
            columns = np.array([c for c in range(2 * len(sigma) + 1) if c not in (2 * k, 2 * k + 1)])
            rss_k = rss_of(columns)
        else:
            _, r_k = _linear_amplitudes(y, dt, sigma[others], omega[others])
            rss_k = float(r_k @ r_k)
        statistic = float(test.statistic(rss_k - rss, rss, dof, omega[k] / (2 * np.pi)))
        if statistic < test.threshold_at(dof):
            failing.append((k, statistic))
    return failing


SEED_WIDTHS = (1, 3, 9, 27, 81)  # bins summed: the decay-rate cells the residual search scans
SEEDS_PER_WIDTH = 3  # most significant peaks per width, each at least a width apart
SCREEN_OFFSETS = np.array([-0.5, -0.25, 0.0, 0.25, 0.5])  # frequencies screened about a seed, in its widths' bins
SCREEN_RATES = np.array([0.35, 1.0, 2.8])  # decay rates screened about a seed's, as factors


def _residual_seeds(residual, dt, test: SignificanceTest, dof: int) -> list:
    """(frequency Hz, width in bins) of the most significant residual spectral peaks at each width.

    The residual's periodogram over the noise power, ``2 |X_k|^2 / (N s^2(f_k))``, is ``chi^2_2`` per bin under
    noise alone; summed over ``w`` neighbouring bins it is ``2 Gamma(w)``. A damped mode spreads over its
    half-power width, so the peak is sought at several widths, each the one least likely under noise (its width
    gives the damping's start): the largest bin alone misses a damped mode beside a noise spike.
    """
    n = residual.size
    spectrum = np.fft.rfft(residual)
    frequency = np.fft.rfftfreq(n, dt)
    rss = float(residual @ residual)
    power = 2.0 * np.abs(spectrum) ** 2 / n / test.noise_power(rss, dof, frequency)
    usable = frequency * n * dt >= 2.0
    if test.band is not None:
        usable &= (frequency >= test.band[0]) & (frequency <= test.band[1])
    if not np.any(usable):
        return []
    cumulative = np.concatenate([[0.0], np.cumsum(np.where(usable, 0.5 * power, 0.0))])
    seeds = []
    for w in SEED_WIDTHS:
        if w > usable.sum():
            break
        half = w // 2
        centre = np.arange(half, power.size - half)
        sums = cumulative[centre + half + 1] - cumulative[centre - half]
        ok = usable[centre - half] & usable[centre + half]
        if not np.any(ok):
            continue
        # log tail probability of Gamma(w, 1) (the tie-break by the sum keeps order where it underflows)
        score = np.log(np.maximum(gammaincc(w, sums[ok]), 1e-300)) - 1e-9 * sums[ok]
        where = frequency[centre[ok]]
        for _ in range(SEEDS_PER_WIDTH):
            j = int(np.argmin(score))
            if not np.isfinite(score[j]):
                break
            seeds.append((float(where[j]), w))
            score = np.where(np.abs(where - where[j]) <= w / (n * dt), np.inf, score)  # the next peak, apart
    return seeds


def _screen_seeds(residual, dt, seeds):
    """(drop of the RSS, sigma, omega) of the best damped sinusoid on a small grid about the seeds.

    Each seed's decay rate from its width (``w`` bins ~ twice the half-power width ``sigma / pi``), screened at
    :data:`SCREEN_RATES` of it and :data:`SCREEN_OFFSETS` in frequency; the amplitudes by linear least squares on
    the residual. Every Gram entry of the grid is one matrix product over the samples (no fit, no iteration).
    """
    t = np.arange(residual.size) * dt
    duration = residual.size * dt
    best = (-np.inf, 0.0, 0.0)
    for f0, w in seeds:
        sigma = np.maximum(SCREEN_RATES * np.pi * w / (2.0 * duration), 0.5 / duration)
        omega = 2 * np.pi * (f0 + SCREEN_OFFSETS * max(1.0, w / 2) / duration)
        decay = np.exp(-np.outer(sigma, t))
        cos, sin = np.cos(np.outer(omega, t)), np.sin(np.outer(omega, t))
        d2, dr = decay**2, decay * residual
        g_cc, g_ss, g_cs = d2 @ (cos**2).T, d2 @ (sin**2).T, d2 @ (cos * sin).T
        b_c, b_s = dr @ cos.T, dr @ sin.T
        det = np.maximum(g_cc * g_ss - g_cs**2, 1e-300)
        drop = (g_ss * b_c**2 - 2 * g_cs * b_c * b_s + g_cc * b_s**2) / det
        i, j = np.unravel_index(int(np.argmax(drop)), drop.shape)
        if drop[i, j] > best[0]:
            best = (float(drop[i, j]), float(sigma[i]), float(omega[j]))
    return best


def _residual_trial(y, dt, fit, test: SignificanceTest, duration):
    """The fit with one more mode seeded at the most significant residual spectral peak, or ``None`` when it is
    not significant (or not a decaying mode): a one-mode fit to the residual screens it first (cheap), the joint
    fit decides."""
    n, k = y.size, fit.sigma.size
    rss_old = float(fit.residual @ fit.residual)
    dof = n - 4 * (k + 1) - 1
    seeds = _residual_seeds(fit.residual, dt, test, n - 4 * k - 1)
    if not seeds:
        return None
    drop, sigma0, omega0 = _screen_seeds(fit.residual, dt, seeds)
    # the joint fit lowers the RSS at least as far as the screen's sinusoid does, plus what optimising its pole
    # and re-adjusting the other modes gains (a few units of T): below gamma - 8 it is not tried
    if omega0 * duration < 4 * np.pi or test.statistic(drop, rss_old - drop, dof, omega0 / (2 * np.pi)) < (
            test.threshold_at(dof) - 8):
        return None
    trial = varpro_fit(y, dt, np.append(fit.sigma, sigma0), np.append(fit.omega, omega0), offset=True)
    # every term, not only the new one: the joint fit can push an earlier mode past MAX_ZETA (a held plateau
    # fitted as a 4 Hz term with zeta 0.85 got through here)
    decaying = (trial.sigma > 0) | _tone_like(trial.sigma, duration)
    if not (np.all(decaying) and np.all(modal_from_pole(trial.sigma, trial.omega)[1] <= MAX_ZETA)):
        return None
    rss_new = float(trial.residual @ trial.residual)
    if not test.passes(rss_old - rss_new, rss_new, dof, trial.omega[-1] / (2 * np.pi)):
        return None
    return trial


def _add_from_residual(y, dt, fit, is_nuisance, band, duration, test: SignificanceTest, max_added=6):
    """Greedy forward step: seed a mode at the largest residual spectral peak, keep it while it is significant.

    The pencil's noise threshold misses weak, fast-decaying modes that the full-record fit can still resolve;
    this is where they are found (and where a silent drop would otherwise happen). A mode is added when the
    likelihood-ratio test of :mod:`.order` passes (false-alarm probability ``test.false_alarm`` per record); the
    search stops at the first one that does not.
    """
    added = 0
    for _ in range(max_added):
        trial = _residual_trial(y, dt, fit, test, duration)
        if trial is None:
            break
        fit = trial
        f_new, _ = modal_from_pole(trial.sigma[-1], trial.omega[-1])
        is_nuisance = np.append(is_nuisance, band is not None and not band.contains(f_new))
        added += 1
    return fit, is_nuisance, added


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



def multi_mode(data: FitSamples, options: _Options) -> _Fit:
    """Pencil start, candidate screening, joint fit (model order by a likelihood-ratio test, :mod:`.order`, unless
    given), then the modes reported.

    Parameters
    ----------
    data : FitSamples
        The prepared segment, band-passed and decimated when a band is given (:func:`~.band.fit_samples`).
    options : _Options
        The estimator (``nls`` or ``pencil``), band-pass, number of modes and reporting share.

    Returns
    -------
    _Fit
        The modes reported (by frequency), the candidates dropped with their reasons, noise levels, the offset and
        how the model order was chosen.

    Raises
    ------
    InputError
        When no decaying mode is found, or none in the band after the fit.
    """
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
        test = significance_test(data, options)
        terms, note = _nls_terms(data.y, data.dt, sigma, omega, is_nuisance, options, test, dropped, warnings)
    return _report(terms, data, options, dropped, pencil.criterion + note, warnings)


def refit_from(data: FitSamples, options: _Options, start: _Fit, clamped: bool = False) -> _Fit:
    """The fit of nearly the same samples (the onset moved), started from ``start``'s terms, the model held.

    For records above :data:`~.estimators.varpro.LONG_RECORD` samples (where the residual search is skipped and
    the order comes from the pencil and the test alone) with at most 8 terms: Gauss-Newton steps on all samples from
    the terms of ``start`` (:func:`~.estimators.varpro.refine_fit`), the same terms reported the same way; a term
    that stops decaying or exceeds :data:`~._fit.MAX_ZETA` there makes the refit fail (no estimate at this onset),
    and so does an onset that could not be moved as far as asked (``clamped``: the record starts sooner; the
    refit would start at the record's first sample, often an impulse's spike, which is not the shift asked for).
    Otherwise the whole identification is run again (:func:`multi_mode`).

    Parameters
    ----------
    data : FitSamples
        The samples from the moved onset.
    options : _Options
        As for :func:`multi_mode`.
    start : _Fit
        The fit at the onset found (its ``terms``).
    clamped : bool
        Whether the onset was moved less far than asked (the record's first sample).

    Returns
    -------
    _Fit
        As :func:`multi_mode`.

    Raises
    ------
    InputError
        When no estimate is found at this onset.
    """
    sigma, omega, is_nuisance = start.terms if start.terms else ((),) * 3
    if options.method != "nls" or data.y.size <= LONG_RECORD or not 0 < len(sigma) <= 8:
        return multi_mode(data, options)
    if clamped:
        raise InputError("no estimate at this onset: the record starts before the onset is moved as far as asked")
    fit = refine_fit(data.y, data.dt, sigma, omega, offset=True)
    zeta = modal_from_pole(fit.sigma, fit.omega)[1]
    decaying = (fit.sigma > 0) | _tone_like(fit.sigma, data.y.size * data.dt)
    if not (np.all(decaying) and np.all(zeta <= MAX_ZETA) and np.all(np.isfinite(fit.residual[:1]))):
        raise InputError("no estimate at this onset: a term stops decaying or becomes over-damped in the refit")
    terms = _Terms(fit.sigma, fit.omega, fit.a, fit.b, fit.offset, fit.residual, fit.iterations, is_nuisance)
    return _report(terms, data, options, [], "refit from the fit at the onset found", [])


def _pencil_start(y, dt, options: _Options):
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


def _candidates(pencil, duration, dt, options: _Options):
    """(kept, nuisance, dropped) pencil poles: screened, at most ``n_modes`` kept, out-of-band terms only when they
    carry energy that leaks into the band, at most :data:`~._fit.MAX_CANDIDATES` in all (the strongest)."""
    band, n_modes = options.band, options.n_modes
    keep, nuisance, dropped = _screen(pencil.sigma, pencil.omega, pencil.amplitude, duration, band)
    if not keep:
        where = f"band {band.band[0]:g}-{band.band[1]:g} Hz" if band else "full band"
        raise InputError(f"no decaying mode found in the record ({where}): {refusal_reasons(dropped)}")
    energy = _energy(np.abs(pencil.amplitude), pencil.sigma, duration)
    if n_modes is not None and len(keep) > n_modes:
        keep = sorted(keep, key=lambda k: -energy[k])
        dropped.extend(_drop_pole(pencil, k, f"beyond the {n_modes} strongest (modes={n_modes})")
                       for k in keep[n_modes:])
        keep = keep[:n_modes]
    # out-of-band terms only matter when they carry energy that leaks into the band
    top = max(energy[k] for k in keep)
    dropped.extend(_drop_pole(pencil, k, "outside the band", category="out-of-band")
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


def significance_test(data: FitSamples, options: _Options) -> SignificanceTest:
    """The model-order test of these samples: their size and interval, the band searched, the noise level in it."""
    band = options.band
    if band is None:
        return SignificanceTest(data.y.size, data.dt)
    # the band-passed noise is coloured: its variance estimate has fewer independent degrees of freedom
    f = np.linspace(0.0, 0.5 / data.dt, 2049)
    power = np.square(band.gain(f))
    share = float(np.trapezoid(power, f) ** 2 / (f[-1] * np.trapezoid(power**2, f)))
    return SignificanceTest(data.y.size, data.dt, band=band.band, white_factor=data.white_factor, gain=band.gain,
                            dof_share=min(share, 1.0))


def _nls_terms(y, dt, sigma, omega, is_nuisance, options: _Options, test, dropped, warnings):
    """(terms, note on the model order): the pruned joint fit, then weak modes added from the residual."""
    fit, is_nuisance = _pruned_fit(y, dt, sigma, omega, is_nuisance, options.n_modes, test, dropped, warnings)
    note = ""
    if options.n_modes is None and len(fit.sigma) <= 10 and y.size <= LONG_RECORD:
        fit, is_nuisance, added = _add_from_residual(y, dt, fit, is_nuisance, options.band, y.size * dt, test)
        if added:
            note = f"; {added} weak mode(s) added from residual spectrum peaks (significant by the same test)"
    elif options.n_modes is None and y.size > LONG_RECORD:
        note = f"; residual search for weak modes skipped (record longer than {LONG_RECORD} samples)"
    return _Terms(fit.sigma, fit.omega, fit.a, fit.b, fit.offset, fit.residual, fit.iterations, is_nuisance), note


def _pruned_fit(y, dt, sigma, omega, is_nuisance, n_modes, test, dropped, warnings):
    """(fit, is_nuisance): fit jointly, remove the non-physical terms (then, by the likelihood-ratio test, the
    insignificant ones) and fit again, at most 6 rounds."""
    for _ in range(6):
        fit = varpro_fit(y, dt, sigma, omega, offset=True)
        if not fit.converged:
            warnings.append(f"nls: {fit.message}")
        sigma, omega = fit.sigma, fit.omega
        # a term that does not decay but keeps its amplitude over the record is a stationary tone: it stays (as a
        # nuisance term, :func:`_tones_hidden`), since the modes beside it are biased when it is left out
        tone = _tone_like(sigma, y.size * dt)
        bad = [k for k in range(len(sigma))
               if (sigma[k] <= 0 and not tone[k]) or modal_from_pole(sigma[k], omega[k])[1] > MAX_ZETA]
        # non-decaying modes go first; the test is only meaningful among physical ones
        failing = [] if (n_modes is not None or bad) else _prune_insignificant(y, dt, sigma, omega, test)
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
            else "not significant: removing it raises the RSS by less than the likelihood-ratio threshold"
        )
        entries.append(DroppedMode(float(f), float(z), amp, reason))
    return entries


def _report(terms: _Terms, data: FitSamples, options: _Options, dropped, criterion, warnings) -> _Fit:
    """Noise levels, the modes with their CRLB, and which of them are reported (in band, above the energy share)."""
    y, band = data.y, options.band
    p = 4 * len(terms.sigma) + 1
    residual_std = float(np.sqrt(terms.residual @ terms.residual / max(y.size - p, 1)))
    noise_std = residual_std * data.white_factor
    gain = np.ones(len(terms.sigma)) if band is None else band.gain(terms.omega / (2 * np.pi))
    modes = _modes_from_fit(y.size, data.dt, terms.sigma, terms.omega, terms.a, terms.b, noise_std, gain, data.shift)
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
                                   "outside the band: fitted jointly as a nuisance mode, not reported",
                                   category="out-of-band fitted"))
    is_nuisance = _tones_hidden(modes, is_nuisance, terms.sigma, y.size * data.dt, dropped)
    is_nuisance = _unphysical_hidden(modes, is_nuisance, dropped)
    reported = _above_energy_share(modes, is_nuisance, y.size * data.dt, options.min_relative_energy, dropped)
    n_modes = options.n_modes
    criterion = (
        f"pencil start: {criterion}; " + (_order_rule(significance_test(data, options)) if n_modes is None
                                          else f"{n_modes} modes given")
    )
    return _Fit(tuple(reported), tuple(dropped), residual_std, noise_std, terms.offset, criterion, tuple(warnings),
                {"iterations": terms.iterations}, terms=(terms.sigma, terms.omega, terms.is_nuisance))


def _tones_hidden(modes, is_nuisance, sigma, duration, dropped):
    """``is_nuisance`` with the stationary tones hidden too (module text: fitted, listed in ``dropped``, not
    reported); refuse the record when nothing else is left to report."""
    tone = _tone_like(sigma, duration) & np.array([not (m.damping_ratio > 2 * m.damping_ratio_std) for m in modes])
    tone &= ~is_nuisance
    if not np.any(tone):
        return is_nuisance
    if np.all(tone | is_nuisance):
        listing = ", ".join(f"{modes[k].frequency:.5g} Hz zeta {modes[k].damping_ratio:.2g} +- "
                            f"{modes[k].damping_ratio_std:.2g}" for k in np.nonzero(tone)[0][:4])
        raise InputError(f"no decay: every term fitted is a stationary tone ({listing}): the damping is not "
                         f"distinguishable from zero, the record is a stationary signal, not a free decay")
    for k in np.nonzero(tone)[0]:
        m = modes[k]
        slow = m.frequency * duration < 2.0
        what = "trend (fewer than 2 cycles in the fit)" if slow else "stationary tone"
        dropped.append(DroppedMode(m.frequency, m.damping_ratio, m.amplitude,
                                   f"{what}: zeta {m.damping_ratio:.2g} +- {m.damping_ratio_std:.2g} is not "
                                   f"distinguishable from zero; fitted jointly as a nuisance term, not a mode",
                                   category=TREND if slow else TONE))
    return is_nuisance | tone


def _unphysical_hidden(modes, is_nuisance, dropped):
    """``is_nuisance`` with every term that does not decay or is damped above :data:`~._fit.MAX_ZETA` hidden too
    (fitted, listed in ``dropped``, not reported), whatever path left it in the fit (the last of the pruning
    rounds is not screened again); refuse when no reported mode is left."""
    hidden = is_nuisance.copy()
    for k, m in enumerate(modes):
        if not hidden[k] and not 0 < m.damping_ratio <= MAX_ZETA:
            hidden[k] = True
            dropped.append(DroppedMode(m.frequency, m.damping_ratio, m.amplitude,
                                       f"damping ratio not in (0, {MAX_ZETA}] after the fit: fitted, not reported"))
    if hidden.all():
        raise InputError(f"no decay: no decaying mode with a damping ratio up to {MAX_ZETA} after the fit: "
                         f"{refusal_reasons(dropped)}")
    return hidden


def _order_rule(test: SignificanceTest) -> str:
    return (f"modes kept by a likelihood-ratio test: a mode's drop of the RSS over the noise power at its frequency "
            f">= 2 ln(M/P_FA) = {test.threshold:.1f} (M = {test.cells:.3g} cells searched, false-alarm probability "
            f"P_FA = {test.false_alarm:g} per record)")


def _above_energy_share(modes, is_nuisance, duration, min_relative_energy, dropped) -> list:
    """The modes reported, by frequency: in band and above ``min_relative_energy`` of the top decay energy.

    Real structures are not exactly sums of damped sinusoids; at high SNR the test keeps small terms that model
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
