"""What the identification strategies (:mod:`.multi`, :mod:`.single`) take and give, and the screening they share.

Both take an :class:`_Options` and return one :class:`_Fit`, in units of the prepared segment (of order one:
:func:`~.core.identify` scales amplitudes back to the record's unit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._relations import modal_from_pole
from .band import BandPass
from .results import DroppedMode, IdentifiedMode

__all__ = ["MAX_CANDIDATES", "MAX_ZETA", "refusal_reasons"]

MAX_CANDIDATES = 40  # modes fitted jointly at most (cost grows as N K^2)
MAX_ZETA = 0.3  # heavier damping than this is not a resonance a free decay can show in a few cycles


@dataclass(frozen=True)
class _Options:
    """What is asked of a strategy: the estimator (``nls``, ``pencil`` or a single-mode one), the band-pass, the
    number of modes (``None``: the BIC chooses), the share of the top energy below which a fitted mode is not
    reported, and the bootstrap replicates and seed of the single-mode estimators."""

    method: str
    band: BandPass | None
    n_modes: int | None = None
    min_relative_energy: float = 1e-4
    bootstrap: int = 40
    seed: int = 0


@dataclass(frozen=True)
class _Fit:
    """What a strategy gives the result, in units of the prepared segment (``offset`` ``None``: none fitted).

    ``assumptions`` are the strategy's own (a band-pass it chose), added to the result's; ``terms`` the multi-mode
    fit's poles ``(sigma, omega, is_nuisance)`` of every term fitted (reported or not), to start a refit from.
    """

    modes: tuple[IdentifiedMode, ...]
    dropped: tuple[DroppedMode, ...]
    residual_std: float
    noise_std: float
    offset: float | None
    criterion: str
    warnings: tuple[str, ...]
    details: dict
    assumptions: tuple[str, ...] = ()
    terms: tuple = ()


def refusal_reasons(dropped, shown: int = 4) -> str:
    """Why the candidates were rejected, for a one-line refusal: the first ``shown``, then how many more.

    A handful explains the refusal; the dozens of over-damped candidates of a pulse or of noise would bury it.

    Parameters
    ----------
    dropped : sequence of DroppedMode
        The candidates not reported, in the order found.
    shown : int
        How many to list.

    Returns
    -------
    str
        ``"f Hz: reason; ...; and n more candidates"``, or ``"none above the noise"`` when there are none.

    Examples
    --------
    >>> from flexdyn.identify.results import DroppedMode
    >>> refusal_reasons([DroppedMode(50.0, -0.01, 1.0, "not decaying")] * 6, shown=2)
    '50 Hz: not decaying; 50 Hz: not decaying; and 4 more candidates'
    """
    text = "; ".join(f"{d.frequency:.4g} Hz: {d.reason}" for d in dropped[:shown]) or "none above the noise"
    if len(dropped) > shown:
        text += f"; and {len(dropped) - shown} more candidates"
    return text


def _energy(amplitude, sigma, duration):
    """Sum of squares of ``A exp(-sigma t) cos(...)`` over ``duration`` seconds, per unit sample interval."""
    sigma = np.maximum(sigma, 1e-12)
    return amplitude**2 * (1.0 - np.exp(-2.0 * sigma * duration)) / (4.0 * sigma)


def _screen(sigma, omega, amplitude, duration, band: BandPass | None):
    """Split pencil poles into (keep, nuisance, dropped): growing, too slow, too damped, out of band."""
    frequency, zeta = modal_from_pole(sigma, omega)
    keep, nuisance, dropped, tones = [], [], [], []
    for k in range(len(sigma)):
        f, z, amp = float(frequency[k]), float(zeta[k]), float(abs(amplitude[k]))
        if sigma[k] <= 0:
            if -sigma[k] * duration < 1.0 and f * duration >= 2.0:
                tones.append((k, DroppedMode(f, z, amp, "not decaying (zeta <= 0): noise or a stationary tone")))
            else:
                dropped.append(DroppedMode(f, z, amp, "not decaying (zeta <= 0): noise, a drift or a stationary "
                                                      "tone"))
        elif f * duration < 2.0:
            dropped.append(DroppedMode(f, z, amp, "fewer than 2 cycles in the record: treated as trend"))
        elif z > MAX_ZETA:
            dropped.append(DroppedMode(f, z, amp, f"damping ratio above {MAX_ZETA}: noise or trend, not a mode"))
        elif band is not None and not band.contains(f):
            if z <= 0.1:
                nuisance.append(k)
            else:
                dropped.append(DroppedMode(f, z, amp, "outside the band", category="out-of-band"))
        else:
            keep.append(k)
    # a pole that keeps its amplitude over the record can be a stationary tone (mains hum): fitted beside the modes
    # (left out, it biases them), then pruned as noise or kept as a nuisance tone (:mod:`.multi`); only beside a
    # decaying candidate, so that a record without one is refused as before
    for k, entry in tones:
        if not keep:
            dropped.append(entry)
        elif band is not None and not band.contains(entry.frequency):
            nuisance.append(k)
        else:
            keep.append(k)
    return keep, nuisance, dropped
