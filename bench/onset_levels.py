"""The onset finder on records it was not designed around (docs/damping.md, "Pre-trigger at another level").

Two-mode impulse decays (120 Hz zeta 0.005, 310 Hz zeta 0.012, in acceleration, 2 s at 5 kHz) whose pre-trigger is
at -1 .. +1 of the amplitude while the decay ends at 0.3, onsets at 0, 5 % and 40 % of the record; displacement
records held at the amplitude and let go with zero velocity (one or two modes, a drift of 0.01/s identified with
``detrend`` constant and linear); noise 0.1, 1 and 5 % of the peak. Each identified zeta is compared with the truth
in its standard deviations; a line per record, then the summary that docs/damping.md quotes.

Run: ``.venv/bin/python bench/onset_levels.py`` (about a minute on one core).
"""

from __future__ import annotations

import numpy as np

from flexdyn.errors import InputError
from flexdyn.identify import identify
from flexdyn.identify.record import Record
from flexdyn.identify.synthetic import free_decay

FS = 5000.0
DURATION = 2.0


def stepped(level, noise, onset_fraction, seed):
    """(record, truth, onset s): the impulse decay ending at 0.3 with its pre-trigger at ``level``."""
    record = free_decay([120.0, 310.0], [0.005, 0.012], [1.0, 0.5], fs=FS, duration=DURATION, noise=noise,
                        pre_trigger=onset_fraction * DURATION, offset=0.3, seed=seed)
    x = record.signal.copy()
    x[: round(record.onset_time * FS)] += level - 0.3
    truth = [(m.frequency, m.damping_ratio) for m in record.truth]
    return Record(signal=x, dt=record.dt, source="stepped"), truth, record.onset_time


def released(noise, onset_fraction, seed, drift=0.0, modes=((120.0, 0.005, 1.0),)):
    """(record, truth, onset s): a displacement held at the sum of the amplitudes and let go."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(DURATION * FS)) / FS
    onset = round(onset_fraction * DURATION * FS) / FS
    tau = np.maximum(t - onset, 0.0)
    x = np.zeros(t.size)
    for f, zeta, amplitude in modes:
        omega_d = 2 * np.pi * f
        sigma = zeta * omega_d / np.sqrt(1 - zeta**2)
        x += amplitude * np.exp(-sigma * tau) * (np.cos(omega_d * tau) + sigma / omega_d * np.sin(omega_d * tau))
    x += drift * t + noise * sum(m[2] for m in modes) * rng.standard_normal(t.size)
    return Record(signal=x, dt=1 / FS, quantity="displacement", source="release"), [m[:2] for m in modes], onset


def check(record, truth, onset, **options):
    """(line, ok, [(deviation in std, std / CRLB)]) for one record."""
    try:
        result = identify(record, **options)
    except InputError as error:
        return f"refused: {error}"[:200], False, []
    ok, parts, stats, used = True, [], [], set()
    for f, zeta in truth:
        k = int(np.argmin([abs(m.frequency - f) for m in result.modes]))
        mode = result.modes[k]
        if abs(mode.frequency - f) > 0.01 * f:
            parts.append(f"{f:g} Hz missing")
            ok = False
            continue
        used.add(k)
        deviation = (mode.damping_ratio - zeta) / mode.damping_ratio_std
        crlb = mode.damping_ratio_std_crlb if np.isfinite(mode.damping_ratio_std_crlb) else mode.damping_ratio_std
        stats.append((deviation, mode.damping_ratio_std / crlb))
        ok &= abs(deviation) <= 3
        parts.append(f"{f:g} Hz zeta {mode.damping_ratio:.5f} +- {mode.damping_ratio_std:.1e} ({deviation:+.1f} "
                     f"std, CRLB {crlb:.1e})")
    extra = [m for k, m in enumerate(result.modes) if k not in used]
    ok &= not extra
    if extra:
        parts.append("extra " + ", ".join(f"{m.frequency:.4g} Hz zeta {m.damping_ratio:.3g}" for m in extra))
    late = (result.fit_start - onset) * FS
    ok &= -0.5 <= late
    parts.append(f"fit starts {late:+.0f} samples from the onset; {len(result.warnings)} warnings")
    return "; ".join(parts), ok, stats


def cases():
    """(label, record, truth, onset, options) of the grid."""
    seed = 0
    for level in (-1.0, -0.5, 0.0, 0.3, 0.5, 1.0):
        for noise in (0.001, 0.01, 0.05):
            for fraction in (0.0, 0.05, 0.4):
                if fraction == 0.0 and level != 0.3:
                    continue  # no pre-trigger: its level does not matter
                seed += 1
                yield (f"step level {level:+.1f} noise {noise:.3f} onset {fraction:.2f}",
                       *stepped(level, noise, fraction, seed), {})
    for noise in (0.001, 0.01, 0.05):
        for fraction in (0.05, 0.4):
            for drift, modes in ((0.0, ((120.0, 0.005, 1.0),)), (0.01, ((120.0, 0.005, 1.0),)),
                                 (0.0, ((120.0, 0.005, 0.7), (310.0, 0.012, 0.3)))):
                seed += 1
                record, truth, onset = released(noise, fraction, seed, drift, modes)
                for detrend in ("constant", "linear") if drift else ("constant",):
                    yield (f"release noise {noise:.3f} onset {fraction:.2f} drift {drift} modes {len(modes)} "
                           f"{detrend}", record, truth, onset, {"detrend": detrend})


def main():
    good, total, stats = 0, 0, []
    for label, record, truth, onset, options in cases():
        line, ok, found = check(record, truth, onset, **options)
        good, total = good + ok, total + 1
        stats.extend(found)
        print(f"{label}: {'ok ' if ok else 'BAD'} {line}", flush=True)
    deviation, ratio = np.array(stats).T
    print(f"{good}/{total} records: every zeta within 3 std, no extra mode, fit not before the onset; "
          f"{deviation.size} estimates: largest |deviation| {np.max(np.abs(deviation)):.1f} std, RMS "
          f"{np.sqrt(np.mean(deviation**2)):.2f}; std / CRLB at most {np.max(ratio):.2f}")


if __name__ == "__main__":
    main()
