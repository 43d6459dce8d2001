"""What the single-mode estimators return, and helpers they share."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.signal import find_peaks

from ...errors import InputError

__all__ = [
    "SingleModeEstimate",
    "dominant_frequency",
    "half_power_bins",
    "peak_offset",
    "positive_peaks",
    "tail_noise_std",
]


@dataclass(frozen=True)
class SingleModeEstimate:
    """Frequency (damped, Hz), damping ratio, amplitude at t = 0 and what the estimate was based on."""

    frequency: float
    damping_ratio: float
    amplitude: float
    phase: float = float("nan")
    details: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()


def dominant_frequency(x: np.ndarray, dt: float, pad: int = 4) -> float:
    """Frequency of the largest spectral peak, Hz (parabolic interpolation on the log magnitude)."""
    pad = max(1, min(pad, int(2**20 // max(x.size, 1))))
    n = int(2 ** np.ceil(np.log2(max(x.size, 2) * pad)))
    spectrum = np.abs(np.fft.rfft(x - np.mean(x), n))
    k = int(np.argmax(spectrum[1:-1])) + 1
    return float((k + peak_offset(spectrum, k)) / (n * dt))


def peak_offset(spectrum: np.ndarray, k: int) -> float:
    """Offset of a spectral peak from bin ``k``, in bins: a parabola through the log magnitudes of k-1, k, k+1."""
    lo, mid, hi = np.log(spectrum[k - 1 : k + 2] + 1e-300)
    denominator = lo - 2 * mid + hi
    return 0.5 * (lo - hi) / denominator if denominator != 0 else 0.0


def half_power_bins(power: np.ndarray, k: int) -> tuple[int, int]:
    """The bins on either side of the peak at ``k`` where the power first falls to half of ``power[k]`` or below
    (0 or the last bin when it does not)."""
    half = 0.5 * power[k]
    left = k
    while left > 0 and power[left] > half:
        left -= 1
    right = k
    while right < power.size - 1 and power[right] > half:
        right += 1
    return left, right


def positive_peaks(x: np.ndarray, dt: float, frequency: float):
    """Times and values of the positive local maxima, one per period, refined by a parabola through 3 samples."""
    period_samples = 1.0 / (frequency * dt)
    if period_samples < 3:
        raise InputError(
            f"{frequency:.4g} Hz has {period_samples:.2f} samples per period, need >= 3 for peak-based estimators"
        )
    index, _ = find_peaks(x, distance=max(1, int(0.7 * period_samples)))
    index = index[(index > 0) & (index < x.size - 1) & (x[index] > 0)]
    lo, mid, hi = x[index - 1], x[index], x[index + 1]
    denominator = lo - 2 * mid + hi
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(denominator != 0, 0.5 * (lo - hi) / denominator, 0.0)
    shift = np.clip(shift, -0.5, 0.5)
    values = mid - 0.25 * (lo - hi) * shift
    return (index + shift) * dt, values


def tail_noise_std(x: np.ndarray, fraction: float = 0.1) -> float:
    """Noise level from the last ``fraction`` of the record (after a free decay that has died out)."""
    tail = x[-max(16, int(fraction * x.size)) :]
    return float(np.std(tail))
