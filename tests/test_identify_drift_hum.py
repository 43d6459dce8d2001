"""Real-world disturbances of a free decay: a sensor's linear drift and a stationary tone (mains hum) near a mode.

Found by a new user (2026-12-17): a drift of 2/s under a 50 Hz decay (2 s at 2 kHz) made the 50 Hz mode vanish
(one "0.0118 Hz" mode reported, or a refusal), ``detrend="linear"`` silently fell back to the tail's mean, and a
50 Hz tone of 5 % beside a 52 Hz mode was dropped from the fit as "not decaying", the mode then refitted without
it: f -9.6 std, zeta up to +7.9 std, no warning; a 150 Hz tone was reported as a mode of zeta 1.2e-5.

Truth: the records are made here with numpy (not flexdyn's synthetic module). Tolerance: 3 std of the reported
uncertainty (the CRLB with the onset spread), as the other identify tests use: a 3-sigma test of an unbiased
estimate fails 0.3 % of the time, and the records are seeded.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.identify import identify
from flexdyn.identify.preprocess import find_drift, locate
from flexdyn.identify.readers import record_from_array

FS = 2000.0
DT = 1.0 / FS


def _decay(seed, f=50.0, zeta=0.01, drift=0.0, offset=0.0, tone=0.0, tone_f=50.0, noise=0.01, duration=2.0):
    """One mode of damped frequency ``f`` and amplitude 1, a line ``offset + drift t``, a stationary tone of
    amplitude ``tone`` at ``tone_f`` Hz and white noise of ``noise`` of the largest |response|."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS)) * DT
    wn = 2 * np.pi * f / np.sqrt(1 - zeta**2)
    x = np.exp(-zeta * wn * t) * np.cos(2 * np.pi * f * t) + tone * np.sin(2 * np.pi * tone_f * t + seed)
    return x + noise * np.abs(x).max() * rng.standard_normal(t.size) + offset + drift * t


def _the_mode(result, f, zeta):
    """The one mode reported, checked against the truth within 3 std (module text)."""
    assert len(result.modes) == 1, result.modes
    mode = result.modes[0]
    assert abs(mode.frequency - f) <= 3 * mode.frequency_std, (mode, f)
    assert abs(mode.damping_ratio - zeta) <= 3 * mode.damping_ratio_std, (mode, zeta)
    return mode


def test_find_drift_tells_a_drift_from_slow_modes_and_noise():
    """Drifts of 0.05-2/s under a 50 Hz decay are found (slope within 0.015/s: 5 std of the slope of a line
    through 800 samples over 0.4 s at 1 % noise, 0.01 sqrt(12 / 800) / 0.4 = 0.003/s); slow modes of 1-30 Hz
    (whose period can divide a window, giving equal slopes in it) and noise are not."""
    t = np.arange(4000) * DT
    rng = np.random.default_rng(5)
    for drift in (0.05, 0.5, 2.0):
        x = np.exp(-np.pi * t) * np.cos(2 * np.pi * 50 * t) + drift * t + 0.01 * rng.standard_normal(t.size)
        found = find_drift(x, DT)
        assert found is not None and abs(found.slope - drift) < 0.015, (drift, found)
    for f in np.linspace(1.0, 30.0, 59):
        for zeta, phase in ((0.001, 0.0), (0.01, 1.0), (0.05, 2.0)):
            x = np.exp(-zeta * 2 * np.pi * f * t) * np.cos(2 * np.pi * f * t + phase)
            assert find_drift(x + 0.01 * rng.standard_normal(t.size), DT) is None, (f, zeta, phase)
    assert find_drift(0.01 * rng.standard_normal(t.size), DT) is None


@pytest.mark.parametrize(("drift", "offset"), [(0.5, 0.0), (1.0, 2.0), (2.0, 0.0), (2.0, 2.0)])
def test_a_drifting_sensor_keeps_its_mode(drift, offset):
    """The 50 Hz mode at its truth, the drift removed and said so (the default detrend, auto)."""
    result = identify(_decay(seed=3, drift=drift, offset=offset), dt=DT)
    _the_mode(result, 50.0, 0.01)
    assert any(a.startswith("drift:") and "removed" in a for a in result.assumptions), result.assumptions
    # the reported offset is the line's mean over the fitted decay: offset + drift * (about 1 s)
    assert abs(result.offset - (offset + drift * 1.0)) < 0.05 * drift + 0.01, result.offset


@pytest.mark.parametrize("drift", [0.5, 2.0])
def test_a_constant_offset_under_a_drift_warns_with_the_fix(drift):
    """``detrend="constant"`` keeps the ramp: the estimate (or a refusal) says the record drifts and to use
    linear."""
    try:
        result = identify(_decay(seed=3, drift=drift), dt=DT, detrend="constant")
    except InputError as error:
        assert "drifts" in str(error) and "--detrend linear" in str(error)
    else:
        assert any("drifts" in w and "--detrend linear" in w for w in result.warnings), result.warnings


def test_linear_without_a_pre_trigger_fits_the_tail_line():
    """``linear`` with fewer than 64 pre-trigger samples: a line through the last 20 %, said so (it fell back to
    the tail's mean before, silently); the segment's end is then flat (its slope below 1 % of the drift)."""
    record = record_from_array(_decay(seed=4, drift=1.0, offset=0.5), dt=DT)
    prepared = locate(record, detrend="none").prepare(detrend="linear")
    assert any("line through the last 20 %" in a and "linear" in a for a in prepared.assumptions)
    tail = prepared.segment[-800:] * prepared.scale
    assert abs(np.polyfit(np.arange(tail.size) * DT, tail, 1)[0]) < 0.01


def test_damping_detrend_option(tmp_path, capsys):
    """``flexdyn damping --detrend``: linear finds the mode of a drifting record; a bad value is one line, rc 2."""
    t = np.arange(4000) * DT
    path = tmp_path / "drift.csv"
    np.savetxt(path, np.c_[t, _decay(seed=6, drift=2.0, offset=2.0)], delimiter=",", header="time [s],acc [m/s^2]",
               comments="")
    assert main(["damping", str(path), "--detrend", "linear", "--json"]) == 0
    mode = json.loads(capsys.readouterr().out)["records"][0]["modes"][0]
    assert abs(mode["frequency"] - 50.0) <= 3 * mode["frequency_std"], mode
    assert main(["damping", str(path), "--detrend", "lin"]) == 2
    err = capsys.readouterr().err
    assert "--detrend 'lin'" in err and "auto, constant, linear, none" in err and "Traceback" not in err


def _tone_warned(result, frequency):
    """Whether a warning names a stationary tone within 0.05 Hz of ``frequency``."""
    named = [re.search(r"stationary tone at ([0-9.]+) Hz", w) for w in result.warnings]
    return any(abs(float(m.group(1)) - frequency) < 0.05 for m in named if m)


@pytest.mark.parametrize("seed", [2, 3, 4])
def test_mains_hum_beside_a_mode_is_fitted_as_a_tone(seed):
    """A 52 Hz mode with a 50 Hz tone of 5 %: the mode at its truth (was f -9.6 std, zeta +7.9 std), the tone kept in
    the fit, listed as a stationary tone with its amplitude (within 10 %: 1 % noise over 4000 samples) and
    named in a warning."""
    result = identify(_decay(seed, f=52.0, tone=0.05, tone_f=50.0), dt=DT)
    _the_mode(result, 52.0, 0.01)
    tones = [d for d in result.dropped if d.category == "stationary tone"]
    assert len(tones) == 1 and abs(tones[0].frequency - 50.0) < 0.05 and abs(tones[0].amplitude / 0.05 - 1) < 0.1
    assert _tone_warned(result, 50.0)


def test_a_tone_with_no_damping_is_not_a_mode():
    """A 150 Hz tone (was reported as a mode of zeta 1.2e-5 +- 8.3e-6): not reported, named as a tone."""
    result = identify(_decay(1, f=52.0, tone=0.05, tone_f=150.0), dt=DT)
    _the_mode(result, 52.0, 0.01)
    assert _tone_warned(result, 150.0)
    assert [d["frequency"] > 149.9 for d in result.to_dict()["dropped"] if d["category"] == "stationary tone"] == [True]


def test_a_tone_in_a_long_record_is_fitted_too():
    """Above 40 000 samples (no residual search: the tone must come from the pencil, which used to drop it as
    "not decaying"): 3 s at 20 kHz, a 52 Hz mode, a 50 Hz tone of 5 % and a drift of 0.3/s: the mode at its truth
    (was f +26 std, zeta +4.9 std), the tone named."""
    fs = 20000.0
    t = np.arange(60000) / fs
    rng = np.random.default_rng(1)
    wn = 2 * np.pi * 52.0 / np.sqrt(1 - 1e-4)
    x = (np.exp(-0.01 * wn * t) * np.cos(2 * np.pi * 52.0 * t) + 0.05 * np.sin(2 * np.pi * 50.0 * t + 1.0)
         + 0.01 * rng.standard_normal(t.size) + 0.3 * t)
    result = identify(x, dt=1 / fs)
    _the_mode(result, 52.0, 0.01)
    assert _tone_warned(result, 50.0)
