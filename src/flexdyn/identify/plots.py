"""Figures of identification results (matplotlib, no screen needed): fit and residual, envelope, spectrum,
estimators side by side, the overlaid decays before and after a treatment (the paper's Fig. 16) and the
stabilisation diagram."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import hilbert

__all__ = ["plot_estimator_comparison", "plot_result", "plot_stabilisation", "plot_treatments"]


def _measured(result):
    record = result.record
    start = round((result.time_origin - record.t0) / record.dt)
    t = record.time[start:]
    return t, record.signal[start:] - result.offset


def _label(result):
    unit = f" [{result.record.unit}]" if result.record is not None and result.record.unit else ""
    return f"{result.quantity}{unit}"


def plot_result(result, kind: str = "fit", ax=None):
    """``fit`` (record, model, residual), ``envelope`` (log scale) or ``spectrum``; returns the Figure."""
    if result.record is None:
        raise ValueError("the result holds no record to plot")
    t, x = _measured(result)
    model = result.model(t)
    if kind == "fit":
        if ax is None:
            fig, (ax, ax_res) = plt.subplots(2, 1, sharex=True, figsize=(8, 5), height_ratios=[3, 1])
        else:
            fig, ax_res = ax.figure, None
        ax.plot(t, x, lw=0.6, color="0.5", label="measured (offset removed)")
        ax.plot(t, model, lw=0.8, color="C0", label=f"model ({result.method}, {len(result.modes)} modes)")
        ax.set_ylabel(_label(result))
        ax.legend(loc="upper right", fontsize=8)
        ax.set_title(result.record.name)
        if ax_res is not None:
            ax_res.plot(t, x - model, lw=0.5, color="C3")
            ax_res.set_ylabel("residual")
            ax_res.set_xlabel("time [s]")
        return fig
    if kind == "envelope":
        fig = ax.figure if ax is not None else plt.figure(figsize=(8, 4))
        ax = ax or fig.add_subplot()
        ax.semilogy(t, np.abs(hilbert(x)), lw=0.6, color="0.5", label="|x + iH[x]| measured")
        tau = t - result.time_origin
        for m in result.modes:
            ax.semilogy(t, m.amplitude * np.exp(-m.decay_rate * tau), lw=1.0,
                        label=f"{m.frequency:.5g} Hz, zeta {m.damping_ratio:.3g}")
        ax.axhline(result.noise_std, color="k", ls=":", lw=0.8, label="noise std")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"envelope of {_label(result)}")
        ax.legend(fontsize=7, loc="upper right")
        return fig
    if kind == "spectrum":
        fig = ax.figure if ax is not None else plt.figure(figsize=(8, 4))
        ax = ax or fig.add_subplot()
        dt = result.record.dt
        n = int(2 ** np.ceil(np.log2(x.size)))
        f = np.fft.rfftfreq(n, dt)
        ax.semilogy(f, np.abs(np.fft.rfft(x, n)) * dt, lw=0.6, color="0.5", label="measured")
        ax.semilogy(f, np.abs(np.fft.rfft(np.nan_to_num(model), n)) * dt, lw=0.8, color="C0", label="model")
        for m in result.modes:
            ax.axvline(m.frequency, color="C1", lw=0.5, alpha=0.6)
        for d in result.dropped:
            ax.axvline(d.frequency, color="C3", lw=0.5, ls=":", alpha=0.6)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("|X| [unit s]")
        ax.legend(fontsize=8)
        return fig
    raise ValueError(f"kind {kind!r}: must be fit, envelope or spectrum")


def plot_estimator_comparison(comparison, ax=None):
    """Damping ratio per estimator with its 1-sigma bar, and the truth when known."""
    fig = ax.figure if ax is not None else plt.figure(figsize=(6, 4))
    ax = ax or fig.add_subplot()
    rows = comparison.rows()
    y = np.arange(len(rows))
    ax.errorbar([r["damping_ratio"] for r in rows], y, xerr=[r["damping_ratio_std"] for r in rows], fmt="o")
    ax.set_yticks(y, [r["method"] for r in rows])
    if comparison.truth:
        true = min(comparison.truth, key=lambda m: abs(m.frequency - comparison.mode_frequency))
        ax.axvline(true.damping_ratio, color="k", ls="--", lw=0.8, label="truth")
        ax.legend()
    ax.set_xlabel(f"damping ratio of the {comparison.mode_frequency:.4g} Hz mode")
    fig.tight_layout()
    return fig


def plot_treatments(comparison, quantity: str = "velocity"):
    """Overlaid free decays before and after: measured, and the identified modes as ``quantity``."""
    fig, (ax_meas, ax_model) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, results, color in (("before", comparison.before, "C0"), ("after", comparison.after, "C3")):
        result = results[0]
        t, x = _measured(result)
        ax_meas.plot(t - result.time_origin, x, lw=0.6, color=color, label=f"{label}: {result.record.name}")
        tm = np.linspace(0, t[-1] - result.time_origin, 4000)
        ax_model.plot(tm, result.model(tm + result.time_origin, quantity=quantity), lw=0.8, color=color,
                      label=f"{label}: zeta {np.mean(getattr(comparison, 'zeta_' + label)):.4g}")
    ax_meas.set_ylabel(f"measured {comparison.before[0].quantity}")
    ax_model.set_ylabel(f"identified modes as {quantity}")
    ax_model.set_xlabel("time from the onset [s]")
    ax_meas.legend(fontsize=8)
    ax_model.legend(fontsize=8)
    ax_meas.set_title(
        f"zeta ratio {comparison.zeta_ratio:.3g} [{comparison.zeta_ratio_ci[0]:.3g}, "
        f"{comparison.zeta_ratio_ci[1]:.3g}] ({comparison.interval}, {comparison.confidence:.0%})"
    )
    fig.tight_layout()
    return fig


def plot_stabilisation(diagram, modes=(), ax=None):
    """Model order against frequency: stable poles filled, the others small crosses, the band shaded and the
    reported ``modes`` (IdentifiedMode) marked by dashed lines; returns the Figure."""
    fig = ax.figure if ax is not None else plt.figure(figsize=(8, 5))
    ax = ax or fig.add_subplot()
    if diagram.band is not None:
        lo, hi = diagram.band
        ax.axvspan(lo, hi, color="C2", alpha=0.08, lw=0, label=f"analysed band {lo:g}-{hi:g} Hz")
        margin = 0.05 * (hi - lo)
        ax.set_xlim(max(lo - margin, 0.0), hi + margin)
    elif diagram.stable.any():
        ax.set_xlim(0.0, 1.1 * float(diagram.frequency[diagram.stable].max()))
    unstable = ~diagram.stable
    ax.plot(diagram.frequency[unstable], diagram.order[unstable], "x", ms=3, color="0.6", mew=0.6,
            label="not stable")
    ax.plot(diagram.frequency[diagram.stable], diagram.order[diagram.stable], "o", ms=3.5, color="C0",
            label="stable pole")
    for k, m in enumerate(modes):
        ax.axvline(m.frequency, color="C3", ls="--", lw=0.7, label="reported mode" if k == 0 else None)
    ax.set_xlabel("damped natural frequency f_d [Hz]")
    ax.set_ylabel("model order [number of modes]")
    ax.set_ylim(0, int(diagram.order.max()) + 1 if diagram.order.size else 1)
    ax.set_title(f"stabilisation diagram{': ' + diagram.source if diagram.source else ''}", fontsize=10)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              title=f"stable: f within {diagram.frequency_tolerance:.0%},\nzeta within "
                    f"{diagram.damping_tolerance:.0%} of the next order", title_fontsize=7)
    fig.tight_layout()
    return fig
