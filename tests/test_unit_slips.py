"""Unit slips a new user makes, and nonsense input that must not pass silently (H28, H29 findings).

Each test states the hand conversion or the rule it checks against.
"""

import math

import pytest

from flexdyn.design.update import measurement
from flexdyn.errors import InputError
from flexdyn.identify.readers import sampling_rate
from flexdyn.units import to_si

TWO_PI = 2.0 * math.pi


# -------------------------------------------------------------------------- frequencies written with an angle

@pytest.mark.parametrize(("text", "hertz"), [
    ("30 rad/s", 30 / TWO_PI),          # omega = 2 pi f
    ("60 rpm", 1.0),                    # 60 revolutions a minute = 1 a second
    ("30 cycle/s", 30.0),               # a cycle per second is a hertz
    ("1 revolution/s", 1.0),
    ("1 turn/s", 1.0),
    ("360 deg/s", 1.0),
    ("120 revolution/min", 2.0),
    ("30 Hz", 30.0), ("0.25 kHz", 250.0), ("30 /s", 30.0),   # no angle: as written
])
def test_frequency_with_an_angle_converts_by_two_pi(text, hertz):
    # Hand conversions; 1e-12 relative is float round-off of one multiplication by pi.
    assert to_si(text, "Hz") == pytest.approx(hertz, rel=1e-12)


def test_angular_rate_written_in_hertz_is_cycles():
    # 1 Hz of rotation is one turn a second, 2 pi rad/s; rpm and deg/s were right before and stay so.
    assert to_si("10 Hz", "rad/s") == pytest.approx(10 * TWO_PI, rel=1e-12)
    assert to_si("60 rpm", "rad/s") == pytest.approx(TWO_PI, rel=1e-12)
    assert to_si("180 deg/s", "rad/s") == pytest.approx(math.pi, rel=1e-12)


def test_a_rate_that_is_not_a_frequency_keeps_its_reading():
    # Rayleigh's alpha is in 1/s (alpha = 2 zeta omega): "1 rad/s" and "1 Hz" are 1 /s as pint has them.
    assert to_si("1 rad/s", "1/s") == 1.0
    assert to_si("1 Hz", "1/s") == 1.0


def test_an_angle_squared_is_not_a_frequency():
    with pytest.raises(InputError, match="angle to the power 2"):
        to_si("5 rad Hz", "Hz")


def test_entries_that_take_a_frequency():
    # update --measured, damping --fs, simulate --excite harmonic and optimize --constraint read through to_si.
    assert measurement("f1=188.5 rad/s").value == pytest.approx(188.5 / TWO_PI, rel=1e-12)   # 30.0007 Hz
    assert measurement("f1 = 1800 rpm +- 6 rpm").std == pytest.approx(0.1, rel=1e-12)
    assert sampling_rate("12566.37 rad/s", "--fs") == pytest.approx(12566.37 / TWO_PI, rel=1e-12)  # 2 kHz
