"""Before and after a damping treatment: ratio of damping with a confidence interval, and what changed.

Each side is one or more records (repeated impacts) already identified. The compared mode is the dominant one
(largest decay energy ``A^2 / 4 sigma`` in the first "before" record) unless ``frequency`` is given; in every
record the nearest mode within 25 % of that frequency is taken (a treatment adds mass and shifts it a little).

Damping ratio ``R = mean(zeta_after) / mean(zeta_before)``:

- ``welch``: interval of ``ln R`` by the delta method, ``var = s_a^2/(n_a m_a^2) + s_b^2/(n_b m_b^2)``, with the
  Welch-Satterthwaite degrees of freedom; and Welch's t-test of equal mean damping (``p_value``).
- ``bootstrap``: records resampled with replacement within each side (2000 times, seeded), percentile interval.

With a single record on a side the scatter across records is unknown; the per-record uncertainty (CRLB and onset
parts) is used instead and an assumption says so: such an interval is a lower bound, since real repeat-to-repeat
scatter is usually far above the CRLB.

Also: frequency shift (after - before, with interval), 2 % settling time ``ln(50) / sigma`` and peak amplitude
(the largest |x| after the onset, per unit peak force when every record has a force channel) and their
reductions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from ..errors import InputError
from .results import IdentificationResult, IdentifiedMode

__all__ = ["TreatmentComparison", "compare_treatments"]


@dataclass(frozen=True, repr=False)
class TreatmentComparison:
    """Before/after statistics of one mode; see the module text."""

    frequency: float  # reference frequency of the compared mode, Hz
    zeta_before: tuple[float, ...]
    zeta_after: tuple[float, ...]
    frequency_before: tuple[float, ...]
    frequency_after: tuple[float, ...]
    zeta_ratio: float
    zeta_ratio_ci: tuple[float, float]
    p_value: float
    frequency_shift: float
    frequency_shift_ci: tuple[float, float]
    settling_time_before: float
    settling_time_after: float
    peak_amplitude_before: float
    peak_amplitude_after: float
    interval: str
    confidence: float
    before: tuple[IdentificationResult, ...]
    after: tuple[IdentificationResult, ...]
    assumptions: tuple[str, ...] = ()

    @property
    def settling_time_reduction(self) -> float:
        """Fraction by which the 2 % settling time fell (positive: the treatment shortened the ringing)."""
        return 1.0 - self.settling_time_after / self.settling_time_before

    @property
    def peak_amplitude_reduction(self) -> float:
        return 1.0 - self.peak_amplitude_after / self.peak_amplitude_before

    def to_dict(self) -> dict:
        return {
            "frequency": self.frequency,
            "damping_ratio_before": {"mean": float(np.mean(self.zeta_before)), "values": list(self.zeta_before)},
            "damping_ratio_after": {"mean": float(np.mean(self.zeta_after)), "values": list(self.zeta_after)},
            "damping_ratio_ratio": self.zeta_ratio,
            "damping_ratio_ratio_ci": list(self.zeta_ratio_ci),
            "p_value": self.p_value,
            "frequency_before": float(np.mean(self.frequency_before)),
            "frequency_after": float(np.mean(self.frequency_after)),
            "frequency_shift": self.frequency_shift,
            "frequency_shift_ci": list(self.frequency_shift_ci),
            "settling_time_before": self.settling_time_before,
            "settling_time_after": self.settling_time_after,
            "settling_time_reduction": self.settling_time_reduction,
            "peak_amplitude_before": self.peak_amplitude_before,
            "peak_amplitude_after": self.peak_amplitude_after,
            "peak_amplitude_reduction": self.peak_amplitude_reduction,
            "interval": self.interval,
            "confidence": self.confidence,
            "assumptions": list(self.assumptions),
        }

    def __repr__(self) -> str:
        from ._show import comparison_repr

        return comparison_repr(self)

    def _repr_html_(self) -> str:
        from ._show import comparison_html

        return comparison_html(self)

    def plot(self, quantity: str = "velocity"):
        """The overlaid decays before and after (measured, and the fitted modes as ``quantity``)."""
        from .plots import plot_treatments

        return plot_treatments(self, quantity=quantity)


def _energy(mode: IdentifiedMode) -> float:
    return mode.amplitude**2 / (4.0 * mode.decay_rate)


def _pick(result: IdentificationResult, frequency: float) -> IdentifiedMode:
    if not result.modes:
        raise InputError(f"{result.record.name if result.record else 'record'}: no mode identified")
    mode = min(result.modes, key=lambda m: abs(m.frequency - frequency))
    if abs(mode.frequency - frequency) > 0.25 * frequency:
        raise InputError(
            f"{result.record.name if result.record else 'record'}: no mode within 25 % of {frequency:.4g} Hz "
            f"(nearest {mode.frequency:.4g} Hz)"
        )
    return mode


def _peak(result: IdentificationResult) -> tuple[float, bool]:
    record = result.record
    if record is None:
        return float("nan"), False
    start = round((result.time_origin - record.t0) / record.dt)
    peak = float(np.max(np.abs(record.signal[start:] - result.offset)))
    if record.force is not None:
        force = float(np.max(np.abs(record.force - np.median(record.force))))
        if force > 0:
            return peak / force, True
    return peak, False


def _mean_interval(values, stds, confidence):
    """(mean, std of the mean, degrees of freedom) from records, or from the per-record bound if only one."""
    values = np.asarray(values, dtype=float)
    if values.size >= 2:
        return float(values.mean()), float(values.std(ddof=1) / np.sqrt(values.size)), values.size - 1
    return float(values.mean()), float(np.sqrt(np.sum(np.square(stds))) / values.size), np.inf


def compare_treatments(
    before,
    after,
    frequency: float | None = None,
    interval: str = "welch",
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int = 0,
) -> TreatmentComparison:
    """Compare the damping of one mode before and after a treatment (see the module text).

    Examples
    --------
    >>> from flexdyn.identify import identify, synthetic
    >>> before = [identify(synthetic.paper_record("before", seed=s)) for s in range(3)]
    >>> after = [identify(synthetic.paper_record("after", seed=10 + s)) for s in range(3)]
    >>> c = compare_treatments(before, after)
    >>> bool(c.zeta_ratio_ci[0] < 0.0142 / 0.0088 < c.zeta_ratio_ci[1])
    True
    """
    before, after = tuple(before), tuple(after)
    if not before or not after:
        raise InputError("compare: need at least one record before and one after the treatment")
    if interval not in ("welch", "bootstrap"):
        raise InputError(f"interval {interval!r}: must be 'welch' or 'bootstrap'")
    if frequency is None:
        frequency = max(before[0].modes, key=_energy).frequency
    mb = [_pick(r, frequency) for r in before]
    ma = [_pick(r, frequency) for r in after]
    zb, za = np.array([m.damping_ratio for m in mb]), np.array([m.damping_ratio for m in ma])
    fb, fa = np.array([m.frequency for m in mb]), np.array([m.frequency for m in ma])
    assumptions = [f"compared mode: nearest to {frequency:.5g} Hz in every record"]
    if min(zb.size, za.size) < 2:
        assumptions.append(
            "one record on a side: its interval uses the per-record uncertainty (CRLB and onset parts), a lower "
            "bound on the real repeat-to-repeat scatter; repeat the test"
        )
    ratio = float(za.mean() / zb.mean())
    quantile = 0.5 + confidence / 2
    m_b, se_b, df_b = _mean_interval(zb, [m.damping_ratio_std for m in mb], confidence)
    m_a, se_a, df_a = _mean_interval(za, [m.damping_ratio_std for m in ma], confidence)
    fm_b, fse_b, fdf_b = _mean_interval(fb, [m.frequency_std for m in mb], confidence)
    fm_a, fse_a, fdf_a = _mean_interval(fa, [m.frequency_std for m in ma], confidence)

    def welch_df(v_a, v_b, d_a, d_b):
        denominator = (v_a**2 / d_a if np.isfinite(d_a) else 0.0) + (v_b**2 / d_b if np.isfinite(d_b) else 0.0)
        return (v_a + v_b) ** 2 / denominator if denominator > 0 else np.inf

    if interval == "welch":
        v_a, v_b = (se_a / m_a) ** 2, (se_b / m_b) ** 2
        df = welch_df(v_a, v_b, df_a, df_b)
        half = (stats.t.ppf(quantile, df) if np.isfinite(df) else stats.norm.ppf(quantile)) * np.sqrt(v_a + v_b)
        ratio_ci = (float(ratio * np.exp(-half)), float(ratio * np.exp(half)))
        fdf = welch_df(fse_a**2, fse_b**2, fdf_a, fdf_b)
        fhalf = (stats.t.ppf(quantile, fdf) if np.isfinite(fdf) else stats.norm.ppf(quantile)) * np.hypot(fse_a, fse_b)
        shift = float(fm_a - fm_b)
        shift_ci = (shift - float(fhalf), shift + float(fhalf))
    else:
        rng = np.random.default_rng(seed)

        def draws(values, se):
            if values.size >= 2:
                idx = rng.integers(0, values.size, size=(resamples, values.size))
                return values[idx].mean(axis=1)
            return values.mean() + se * rng.standard_normal(resamples)

        ratios = draws(za, se_a) / draws(zb, se_b)
        shifts = draws(fa, fse_a) - draws(fb, fse_b)
        tail = 100 * (1 - confidence) / 2
        ratio_ci = tuple(float(v) for v in np.percentile(ratios, [tail, 100 - tail]))
        shift = float(fm_a - fm_b)
        shift_ci = tuple(float(v) for v in np.percentile(shifts, [tail, 100 - tail]))
    if zb.size >= 2 and za.size >= 2:
        p_value = float(stats.ttest_ind(za, zb, equal_var=False).pvalue)
    else:
        z = (m_a - m_b) / np.hypot(se_a, se_b)
        p_value = float(2 * stats.norm.sf(abs(z)))
    peaks_b = [_peak(r) for r in before]
    peaks_a = [_peak(r) for r in after]
    if all(p[1] for p in peaks_b + peaks_a):
        assumptions.append("peak amplitude per unit peak force (every record has a force channel)")
    settle_b = float(np.mean([m.settling_time() for m in mb]))
    settle_a = float(np.mean([m.settling_time() for m in ma]))
    return TreatmentComparison(
        frequency=float(frequency),
        zeta_before=tuple(float(v) for v in zb),
        zeta_after=tuple(float(v) for v in za),
        frequency_before=tuple(float(v) for v in fb),
        frequency_after=tuple(float(v) for v in fa),
        zeta_ratio=ratio,
        zeta_ratio_ci=(float(ratio_ci[0]), float(ratio_ci[1])),
        p_value=p_value,
        frequency_shift=shift,
        frequency_shift_ci=(float(shift_ci[0]), float(shift_ci[1])),
        settling_time_before=settle_b,
        settling_time_after=settle_a,
        peak_amplitude_before=float(np.mean([p[0] for p in peaks_b])),
        peak_amplitude_after=float(np.mean([p[0] for p in peaks_a])),
        interval=interval,
        confidence=confidence,
        before=before,
        after=after,
        assumptions=tuple(assumptions),
    )
