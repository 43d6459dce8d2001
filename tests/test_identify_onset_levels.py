"""The onset of a free decay whose pre-trigger is at another level than the decay ends at (a step in the mean),
and of a record held at a level and let go (a release, "snap-back", test); the onset given (``start=``).

A new user's three records (H23: pre-trigger at 0 before a decay ending at 0.3, the same at 0.3, a held-then-
released displacement) are regenerated here with numpy; truth is what they were made from. Before the fix the
first gave 8 modes (120 Hz zeta -2.4 std off, 310 Hz as two modes at zeta 0.0034 for 0.012) from an onset at
sample 6, and the release 11 modes from inside the held part, two of them with zeta above MAX_ZETA.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexdyn.errors import InputError
from flexdyn.identify import identify
from flexdyn.identify._fit import MAX_ZETA
from flexdyn.identify.preprocess import locate
from flexdyn.identify.record import Record
from flexdyn.identify.synthetic import free_decay

FS = 5000.0
ONSET = 0.1  # s: 500 samples of pre-trigger or plateau


def _stepped(level, noise, pre_trigger, seed, offset=0.3):
    """Two modes (120 Hz zeta 0.005, 310 Hz zeta 0.012) excited by an impulse, in acceleration, ending at
    ``offset``; the pre-trigger moved to ``level`` (the user's pre.csv: level 0; pre2.csv: level 0.3)."""
    record = free_decay([120.0, 310.0], [0.005, 0.012], [1.0, 0.5], fs=FS, duration=2.0, noise=noise,
                        pre_trigger=pre_trigger, offset=offset, seed=seed)
    x = record.signal.copy()
    x[: round(record.onset_time * FS)] += level - offset
    truth = [(m.frequency, m.damping_ratio) for m in record.truth]
    return Record(signal=x, dt=record.dt, source="stepped"), truth, record.onset_time


def _released(noise, onset, seed, drift=0.0, modes=((120.0, 0.005, 1.0),)):
    """A displacement held at the sum of the amplitudes and let go at ``onset`` with zero velocity (the user's
    release.csv: one mode, 120 Hz zeta 0.005, held at 1), white noise of ``noise`` of the plateau, a drift."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(2.0 * FS)) / FS
    tau = np.maximum(t - onset, 0.0)
    x = np.zeros(t.size)
    for f, zeta, amplitude in modes:
        omega_d = 2 * np.pi * f
        sigma = zeta * omega_d / np.sqrt(1 - zeta**2)
        # x(0) = amplitude, x'(0) = 0: cos + (sigma / omega_d) sin
        x += amplitude * np.exp(-sigma * tau) * (np.cos(omega_d * tau) + sigma / omega_d * np.sin(omega_d * tau))
    x += drift * t + noise * sum(a for *_, a in modes) * rng.standard_normal(t.size)
    return Record(signal=x, dt=1 / FS, quantity="displacement", source="release"), [m[:2] for m in modes], onset


def _assert_truth(result, truth, onset):
    """Each true mode found once, zeta within 3 std (a 3-sigma test of an unbiased estimate fails 0.3 % of
    the time; the records are seeded), no other mode, the std no smaller than the CRLB and below 5 x it (the
    onset refits add what the onset choice moves, which is small when the onset is found right), the fit
    starting at the onset or within 6 samples after it (never inside the pre-trigger)."""
    assert len(result.modes) == len(truth), [(m.frequency, m.damping_ratio) for m in result.modes]
    for (f, zeta), mode in zip(truth, result.modes, strict=True):
        assert mode.frequency == pytest.approx(f, rel=2e-3)
        assert abs(mode.damping_ratio - zeta) <= 3 * mode.damping_ratio_std, (mode, zeta)
        crlb = mode.damping_ratio_std_crlb if np.isfinite(mode.damping_ratio_std_crlb) else mode.damping_ratio_std
        assert crlb <= mode.damping_ratio_std < 5 * crlb, mode
    assert onset - 0.5 / FS <= result.fit_start <= onset + 6.5 / FS, (result.fit_start, onset)
    assert all(m.damping_ratio <= MAX_ZETA for m in result.modes)


def test_the_users_pre_trigger_at_0_gives_what_the_pre_trigger_at_the_decays_level_gives():
    # pre.csv (pre-trigger at 0, decay ending at 0.3) and pre2.csv (at 0.3): same onset, same modes
    results = []
    for level in (0.0, 0.3):
        record, truth, onset = _stepped(level, 0.01, ONSET, seed=21)
        result = identify(record)
        _assert_truth(result, truth, onset)
        # the offset removed is the decay's final level, not the median of the record
        assert result.offset == pytest.approx(0.3, abs=0.01)
        results.append(result)
    assert results[0].fit_start == results[1].fit_start
    assert results[0].modes[1].damping_ratio == pytest.approx(results[1].modes[1].damping_ratio, rel=1e-6)


def test_the_users_release_starts_where_the_plateau_ends_with_no_overdamped_mode():
    record, truth, onset = _released(0.005, ONSET, seed=22)
    result = identify(record)
    _assert_truth(result, truth, onset)
    assert not result.warnings


@pytest.mark.parametrize(("level", "noise", "pre_trigger"), [
    (-1.0, 0.001, 0.8),   # below the final level by the amplitude, late onset (40 % of the record)
    (1.0, 0.05, 0.1),     # above it, 5 % noise
    (0.0, 0.05, 0.1),     # a step of 4 noise std of a sample
])
def test_a_pre_trigger_at_another_level(level, noise, pre_trigger):
    record, truth, onset = _stepped(level, noise, pre_trigger, seed=23)
    _assert_truth(identify(record), truth, onset)


@pytest.mark.parametrize(("noise", "onset", "drift", "detrend", "modes"), [
    (0.05, 0.8, 0.0, "constant", ((120.0, 0.005, 1.0),)),  # 5 % noise: 10 % of the plateau is only 2 std
    (0.001, 0.8, 0.01, "linear", ((120.0, 0.005, 1.0),)),  # a drift of 8 noise std over the plateau
    (0.01, 0.1, 0.0, "constant", ((120.0, 0.005, 0.7), (310.0, 0.012, 0.3))),
])
def test_a_release(noise, onset, drift, detrend, modes):
    record, truth, onset = _released(noise, onset, seed=24, drift=drift, modes=modes)
    _assert_truth(identify(record, detrend=detrend), truth, onset)


def test_the_onset_given_is_honoured_and_still_moved_for_the_uncertainty():
    record, truth, onset = _stepped(0.0, 0.01, ONSET, seed=21)
    found = identify(record)
    given = identify(record, start=found.fit_start)
    assert given.fit_start == pytest.approx(found.fit_start)
    assert any("onset: given, start = " in a for a in given.assumptions)
    assert all(m.uncertainty == "crlb+onset" for m in given.modes)
    _assert_truth(given, truth, onset)
    assert locate(record, start=0.25).start.onset == 1250  # rounded to the nearest sample


@pytest.mark.parametrize("start", [-0.01, 2.0, 5.0, float("nan"), "soon"])
def test_an_onset_outside_the_record_is_refused_naming_it_and_the_duration(start):
    record, *_ = _stepped(0.0, 0.01, ONSET, seed=21)
    with pytest.raises(InputError) as error:
        identify(record, start=start)
    assert error.value.parameter == "start"
    assert "start" in str(error.value)
    if not isinstance(start, str):
        assert "2 s" in str(error.value)


def test_a_start_that_cannot_be_judged_is_said():
    # noise of half the response's peak: the rise is lost in it, the onset is taken at sample 3 (before: without
    # a word)
    record = free_decay(120.0, 0.005, fs=FS, duration=1.0, noise=0.5, pre_trigger=0.1, seed=25)
    result = identify(record, onset_uncertainty=False)
    assert any("start cannot be judged" in w for w in result.warnings), result.warnings


def test_a_term_damped_above_max_zeta_is_never_reported():
    # the release fitted from inside its held part (start=0.0032 s) reported 3.07 Hz zeta 0.63 after the residual
    # search and the pruning rounds; every term left in the fit is now held to MAX_ZETA before it is reported
    from flexdyn.identify import IdentifiedMode
    from flexdyn.identify.multi import _unphysical_hidden

    modes = [IdentifiedMode(3.07, 0.633, 0.01, 0.006, 1.0, 0.0), IdentifiedMode(120.0, 0.005, 1e-3, 1e-5, 1.0, 0.0),
             IdentifiedMode(50.0, -0.001, 1e-3, 1e-5, 0.1, 0.0)]
    dropped = []
    hidden = _unphysical_hidden(modes, np.zeros(3, dtype=bool), dropped)
    assert hidden.tolist() == [True, False, True]
    assert [d.frequency for d in dropped] == [3.07, 50.0] and str(MAX_ZETA) in dropped[0].reason
    with pytest.raises(InputError, match="no decay"):
        _unphysical_hidden(modes[:1], np.zeros(1, dtype=bool), [])


def test_the_command_takes_the_onset_with_its_unit(tmp_path, capsys):
    import json

    from flexdyn.cli import main

    record, _, _ = _released(0.005, 0.1, seed=3)
    path = tmp_path / "release.csv"
    np.savetxt(path, np.column_stack([np.arange(record.signal.size) * record.dt, record.signal]), delimiter=",",
               header="time [s],displacement [m]", comments="")
    assert main(["damping", str(path), "--start", "100 ms", "--json"]) == 0
    (found,) = json.loads(capsys.readouterr().out)["records"][0]["modes"]
    # the release's truth, 120 Hz at zeta 0.005: within 3 std as everywhere above
    assert abs(found["damping_ratio"] - 0.005) < 3 * found["damping_ratio_std"]
    assert main(["damping", str(path), "--start", "5 s"]) == 2
    assert "--start 5 s is outside the record" in capsys.readouterr().err
