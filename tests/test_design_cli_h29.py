"""A new user's findings on the design loop's CLI (H29 items 7, 8, 10, 12): a constraint's limit without its unit,
a --set of a parameter to a name or a bare number, a --vary of a list entry, --force as a quantity, a sweep too
large to hold, and the wording of invalid designs, units and notes.
"""

from __future__ import annotations

import pytest

from flexdyn.cli import main
from flexdyn.design.optimize import constraint
from flexdyn.errors import InputError


@pytest.mark.parametrize("text, words", [
    ("max_stress <= 300", ["300 has no unit", "max_stress is a stress", "'max_stress <= 300 MPa'"]),
    ("max_stress <= 2e8", ["'max_stress <= 200 MPa'"]),              # 2e8 meant in Pa: shown converted
    ("stroke >= 0.0001", ["stroke is a length", "'stroke >= 0.1 mm'"]),
    ("stroke_angle >= 1", ["stroke_angle is an angle", "'stroke_angle >= 1 deg'"]),   # 1 rad would be 57 deg
])
def test_a_bare_limit_with_a_dimension_is_refused(text, words):
    with pytest.raises(InputError) as info:
        constraint(text, yield_strength=503e6)
    for word in words:
        assert word in str(info.value), (word, str(info.value))


def test_a_frequency_and_a_ratio_keep_bare_numbers():
    # Hz is a frequency's one SI unit (update --measured reads a bare number as Hz too); a ratio has none
    assert constraint("f1 >= 60").limit == constraint("f1 >= 60 Hz").limit == 60.0
    assert constraint("amplification >= 3").limit == 3.0


def test_the_cli_refuses_a_bare_stress_limit_with_exit_2(capsys):
    argv = ["optimize", "single-hinge-lever", "--vary", "t=0.3 mm:1 mm", "--objective", "max stroke",
            "--constraint", "max_stress <= 300", "--no-fem"]
    assert main(argv) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "--constraint 'max_stress <= 300'" in err and "Traceback" not in err
