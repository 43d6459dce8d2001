"""The large-rotation PRB simulation converges to the exact linear response at small amplitude."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from flexdyn import prb
from flexdyn.errors import InputError
from flexdyn.mechanism.model import Damping
from flexdyn.prb import Excitation
from flexdyn.prb.generators import lever_amplifier


@pytest.fixture(scope="module")
def model():
    mech = dataclasses.replace(lever_amplifier(sensor_mass=0.005), damping=Damping(modal=(0.02,)))
    return prb.build(mech)


def _gap(model, excitation, t):
    nonlinear = prb.simulate_nonlinear(model, [excitation], t, rtol=1e-9, atol=1e-13)
    linear = prb.response(model, [excitation], t)
    return max(np.abs(getattr(nonlinear, q)["output"] - getattr(linear, q)["output"]).max()
               / np.abs(getattr(linear, q)["output"]).max() for q in ("displacement", "velocity", "acceleration"))


def test_converges_to_linear_in_proportion_to_amplitude(model):
    f1 = prb.modal(model).frequencies[0]
    t = np.linspace(0, 2 / f1, 61)
    # Output amplitudes of 0.6 mm and 60 um (lever rotations of 10 and 1 mrad): the relative gap is first order
    # in the amplitude (the mechanism is not symmetric), so it falls tenfold, and is small at 1 mrad.
    gaps = [_gap(model, Excitation("initial-displacement", "output", a), t) for a in (6e-4, 6e-5)]
    assert gaps[1] < 2e-4
    assert gaps[0] / gaps[1] == pytest.approx(10, rel=0.15)


def test_force_pulse_small_amplitude(model):
    t = np.linspace(0, 0.02, 81)
    assert _gap(model, Excitation("pulse", "input", 0.1, duration=2e-3), t) < 1e-4


def test_compliance_model_has_no_nonlinear_form():
    mech = lever_amplifier()
    model = dataclasses.replace(prb.build(mech), hinge_model="compliance")
    with pytest.raises(InputError, match="PRB"):
        prb.simulate_nonlinear(model, [Excitation("step", "output", 1.0)], [0.0, 1.0])


def test_actuator_sensor_point_mass_small_amplitude():
    from flexdyn.mechanism.model import Actuator, PointMass, Sensor
    from flexdyn.prb.generators import lever

    base = lever(stiffness=10.0)
    mech = dataclasses.replace(base, actuators=(Actuator("piezo", "input", 2e5, 0.004, 3.0),),
                               sensors=(Sensor("acc", "output", 0.005),),
                               point_masses=(PointMass("weight", "lever", np.array([0.04, 0.01]), 0.02, 1e-6),))
    model = prb.build(mech)
    t = np.linspace(0, 4 / prb.modal(model).frequencies[0], 41)
    # 1 um at the output: rotations of 1.7e-5 rad, so the large-rotation terms are ~1e-5 of the response.
    assert _gap(model, Excitation("initial-displacement", "output", 1e-6), t) < 1e-4
