"""Readers round-trip every format, and every bad file gives its own clear error (exit 2 on the CLI)."""

from __future__ import annotations

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.identify import identify, read_record, synthetic
from flexdyn.identify.preprocess import check_force
from flexdyn.identify.writers import write_record


@pytest.fixture(scope="module")
def record():
    return synthetic.free_decay([39.4, 180.0], [0.0142, 0.02], [1.0, 0.3], fs=2000.0, duration=1.0, noise=0.01,
                                seed=4, force=True, pulse_width=1e-3, pre_trigger=0.05)


@pytest.mark.parametrize("suffix", ["npy", "csv", "uff", "uff-binary", "wav"])
def test_round_trip_and_same_identification(tmp_path, record, suffix):
    binary = suffix == "uff-binary"
    path = write_record(record, tmp_path / f"r.{suffix.split('-')[0]}", binary=binary)
    back = read_record(path, fs=2000.0 if suffix == "wav" else None)
    # float32 WAV keeps 7 digits; the text formats 10
    assert back.signal == pytest.approx(record.signal, abs=1e-6 * np.abs(record.signal).max())
    assert back.fs == pytest.approx(2000.0, rel=1e-9)
    assert back.quantity == "acceleration"
    assert (back.force is not None) == (suffix != "wav")
    f = [m.frequency for m in identify(back).modes]
    assert f == pytest.approx([39.4, 180.0], rel=2e-3)


def test_csv_with_sampling_rate_in_the_header_and_no_time_column(tmp_path):
    t = np.arange(4000) / 1000.0
    x = np.exp(-2 * t) * np.cos(2 * np.pi * 40 * t)
    body = "\n".join(f"{v:.9f}" for v in x)
    path = tmp_path / "v.csv"
    path.write_text(f"# sampling rate: 1 kHz\nvel (mm/s)\n{body}\n")
    record = read_record(path)
    assert record.fs == pytest.approx(1000.0)
    assert record.quantity == "velocity"



@pytest.mark.parametrize(("header", "fs", "said"), [
    ("time,acc", 2.0, "time column 'time' has no unit: read as seconds, a sampling rate of 2 Hz"),
    ("time [ms],acc", 2000.0, None),
])
def test_a_time_column_without_a_unit_is_said_to_be_seconds(tmp_path, header, fs, said):
    # a new user's record with its time in ms under a bare 'time' header (H29-9): read as seconds, the 50 Hz mode
    # came out at 0.05 Hz with nothing in the assumptions about the time column
    path = tmp_path / "ms.csv"
    t_ms = np.arange(400) * 0.5
    np.savetxt(path, np.column_stack([t_ms, np.cos(2 * np.pi * 0.05 * t_ms)]), delimiter=",", header=header,
               comments="")
    record = read_record(path)
    assert record.fs == pytest.approx(fs)
    assert [a for a in record.assumptions if "has no unit" in a] == ([] if said is None else [
        f"{said} (for milliseconds write 'time [ms]' in its header)"])

def _write(tmp_path, name, columns, header="time [s],acc [m/s^2]"):
    path = tmp_path / name
    np.savetxt(path, np.column_stack(columns), delimiter=",", header=header, comments="")
    return path


def _decay(n=2000, fs=1000.0):
    t = np.arange(n) / fs
    return t, np.exp(-2 * t) * np.sin(2 * np.pi * 40 * t)


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("nonuniform", "non-uniform sampling"),
        ("nan", "NaN"),
        ("clipped", "clipped"),
        ("short", "too short"),
        ("noise", "no decaying mode"),
        ("sine", "no decay"),
        ("nofs", "give --fs"),
    ],
)
def test_bad_records_are_reported(tmp_path, case, message, capsys):
    t, x = _decay()
    rng = np.random.default_rng(0)
    if case == "nonuniform":
        t = t.copy()
        t[1000:] += 0.0004  # a 0.4-sample gap: a dropped-sample glitch
    elif case == "nan":
        x = x.copy()
        x[500] = np.nan
    elif case == "clipped":
        x = np.clip(x * 3, -1.0, 1.0)
    elif case == "short":
        t, x = t[:40], x[:40]
    elif case == "noise":
        x = rng.standard_normal(t.size)
    elif case == "sine":
        x = np.sin(2 * np.pi * 40 * t) + 1e-3 * rng.standard_normal(t.size)
    if case == "nofs":
        path = tmp_path / "nofs.csv"
        np.savetxt(path, x[:, None], delimiter=",", header="acc [m/s^2]", comments="")
    else:
        path = _write(tmp_path, f"{case}.csv", [t, x])
    with pytest.raises(InputError, match=message):
        identify(read_record(path))
    assert main(["damping", str(path)]) == 2
    err = capsys.readouterr().err
    assert message.lower() in err.lower() and "Traceback" not in err


def test_double_hit_and_force_overload_are_detected():
    dt = 1e-4
    force = np.zeros(2000)
    force[100:105] = 50.0
    force[300:304] = 20.0  # second hit at 40 % of the first
    check = check_force(force, dt)
    assert check.hits == 2 and check.pulse_end_index == 304
    assert any("double hit" in w for w in check.warnings)
    clipped = np.zeros(2000)
    clipped[100:110] = [10, 40, 80, 80, 80, 80, 80, 40, 10, 0]
    assert check_force(clipped, dt).overload is not None


def test_double_hit_moves_the_onset_after_the_second_hit():
    record = synthetic.free_decay(39.4, 0.0142, 1.0, fs=5000.0, duration=1.0, noise=0.001, seed=0, force=True,
                                  pre_trigger=0.02)
    force = record.force.copy()
    force[250:253] = 4.0  # a rebound 50 ms after the hit
    result = identify(type(record)(**{**record.__dict__, "force": force}))
    assert result.time_origin == pytest.approx(253 * record.dt)
    assert any("double hit" in w for w in result.warnings)
