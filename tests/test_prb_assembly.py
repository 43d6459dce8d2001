"""PRB assembly and kinematics against the energy method worked by hand."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexdyn import prb
from flexdyn.errors import InputError
from flexdyn.materials import material
from flexdyn.mechanism.model import Damping, Hinge, Lumped, LumpedSpring, Mechanism
from flexdyn.prb.generators import chain, four_bar, lever_amplifier, parallelogram, serial_parallelograms

# Exact rational transmission ratios come out of an SVD null space and one solve: round-off only.
RTOL = 1e-9


def test_lever_amplifier_energy_method_by_hand():
    a, rod, post, w, gap, k, kp, ms = 0.02, 0.03, 0.025, 8e-3, 2e-3, 18.961, 7.5, 0.005
    mech = lever_amplifier(a=a, rod=rod, post=post, stiffness=k, post_stiffness=kp, width=w,
                           hinge_length=gap, sensor_mass=ms)
    eq = prb.equivalent(prb.build(mech))
    # q = lever rotation theta. The drive hinge H2 sits h2 below the lever axis, so its point moves
    # (h2 theta, a theta); the block below only moves along y, so the rod (length rod) turns by
    # phi_r = -h2 theta / rod and the block rises by a theta; the guide posts (length post) turn a theta / post.
    h2 = w / 2 + gap / 2
    ratios = {"H1": 1.0, "H2": 1 + h2 / rod, "H3": -h2 / rod, "H4": a / post, "H5": -a / post,
              "H6": a / post, "H7": -a / post}
    for name, ratio in ratios.items():
        assert eq.stiffness_breakdown[f"hinge {name}"]["ratio"] == pytest.approx(ratio, rel=RTOL)
    K_hand = k * (1 + (1 + h2 / rod) ** 2 + (h2 / rod) ** 2) + 4 * kp * (a / post) ** 2
    assert eq.K_eq == pytest.approx(K_hand, rel=RTOL)

    body = {b.name: b for b in mech.bodies}
    lever, rod_b, block = body["lever"], body["rod"], body["block"]
    J_lever = lever.inertia + lever.mass * (lever.centroid @ lever.centroid)
    H3 = np.array([a, -h2 - rod])
    d = rod_b.centroid[1] - H3[1]                # rod centroid above H3; it moves (-phi_r d, a theta)
    J_rod = rod_b.mass * (a**2 + (h2 * d / rod) ** 2) + rod_b.inertia * (h2 / rod) ** 2
    J_posts = sum((body[p].inertia + body[p].mass * (post / 2) ** 2) * (a / post) ** 2 for p in ("post1", "post2"))
    J_hand = J_lever + J_rod + block.mass * a**2 + J_posts + ms * (3 * a) ** 2
    assert eq.J_eq == pytest.approx(J_hand, rel=RTOL)
    assert eq.inertia_breakdown["sensor accelerometer"] == pytest.approx(ms * 9 * a**2, rel=RTOL)
    assert eq.port_ratios["output"] / eq.port_ratios["input"] == pytest.approx(3.0, rel=RTOL)


def test_parallelogram_by_hand_and_port_stiffness():
    height, k = 0.03, 18.961
    mech = parallelogram(height=height, stiffness=k, hinge_length=0.0)
    model = prb.build(mech)
    eq = prb.equivalent(model)
    assert model.dof == 1
    # Every hinge turns by the post rotation: K_eq = 4 k; the platform translates by height * theta.
    assert eq.K_eq == pytest.approx(4 * k, rel=RTOL)
    posts = [b for b in mech.bodies if b.name.startswith("post")]
    platform = next(b for b in mech.bodies if b.name.startswith("platform"))
    J_hand = sum(p.inertia + p.mass * (height / 2) ** 2 for p in posts) + platform.mass * height**2
    assert eq.J_eq == pytest.approx(J_hand, rel=RTOL)
    static = prb.static(model, input_port="top")
    assert static.port_stiffness["top"] == pytest.approx(4 * k / height**2, rel=RTOL)


def test_degrees_of_freedom_with_loops_and_redundant_constraints():
    assert prb.build(serial_parallelograms(4)).dof == 4     # 12 bodies, 16 hinges: 4 redundant rows
    assert prb.build(chain(7)).dof == 7
    assert prb.build(four_bar(((0, 0), (0.01, 0.04), (0.05, 0.05), (0.06, 0)))).dof == 1


def test_port_as_coordinate():
    model = prb.build(parallelogram(height=0.03, stiffness=2.0), coordinates=["top"])
    assert model.coordinates == ("u[top]",) and model.coordinate_units == ("m",)
    assert prb.equivalent(model).K_eq == pytest.approx(4 * 2.0 / 0.03**2, rel=RTOL)


def _paper_lumped(k: float) -> Mechanism:
    hinges = tuple(Hinge(n, None, None, 0.0, None, stiffness=k) for n in ("1", "2-1", "2-2", "3"))
    springs = tuple(LumpedSpring(n, c) for n, c in (("1", 1), ("2-1", 6), ("2-2", 6), ("3", 9)))
    return Mechanism("paper", "test", material("AISI 1045"), 0.01, hinges=hinges,
                     lumped=Lumped("theta_1", 1.83e-3, springs), damping=Damping(modal=(0.0088,)))


def test_paper_lumped_numbers():
    model = prb.build(_paper_lumped(18.96099))
    eq = prb.equivalent(model)
    assert eq.K_eq == pytest.approx(22 * 18.96099, rel=1e-12)
    assert eq.K_eq == pytest.approx(417.14, abs=0.005)
    assert eq.natural_frequency == pytest.approx(75.99, abs=0.005)
    # Modal damping: c = zeta c_c = zeta 2 sqrt(K J); c_c = 1.7474 N m s/rad (paper-numbers.md).
    assert eq.C_eq / 0.0088 == pytest.approx(2 * np.sqrt(eq.K_eq * 1.83e-3), rel=1e-12)
    assert eq.C_eq / 0.0088 == pytest.approx(1.7474, abs=1e-4)
    assert prb.modal(model).damping_ratios[0] == pytest.approx(0.0088, rel=1e-12)


def test_rayleigh_and_hinge_dampers_give_modal_ratios():
    mech = dataclasses.replace(parallelogram(stiffness=2.0, damping=1e-4), damping=Damping(rayleigh=(3.0, 1e-5)))
    model = prb.build(mech)
    modes = prb.modal(model)
    eq = prb.equivalent(model)
    omega = modes.omega[0]
    # zeta = (c_hinges + alpha J + beta K) / (2 J omega), c_hinges = 4 c (each hinge turns by q).
    expected = (4 * 1e-4 + 3.0 * eq.J_eq + 1e-5 * eq.K_eq) / (2 * eq.J_eq * omega)
    assert modes.damping_ratios[0] == pytest.approx(expected, rel=1e-10)


def test_bad_inputs_raise_input_error():
    mech = parallelogram()
    with pytest.raises(InputError, match="hinge model"):
        prb.build(mech, hinge_model="beam")
    with pytest.raises(InputError, match="no port named"):
        prb.build(mech).port("nope")
    massless = dataclasses.replace(mech, bodies=tuple(dataclasses.replace(b, mass=0.0, inertia=0.0)
                                                      for b in mech.bodies))
    with pytest.raises(InputError, match="carries no mass"):
        prb.build(massless)
    with pytest.raises(InputError, match="1 degree of freedom"):
        prb.equivalent(prb.build(serial_parallelograms(2)))


@settings(max_examples=15, deadline=None)
@given(angle=st.floats(-np.pi, np.pi), shift=st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
       ay=st.floats(0.02, 0.06), bx=st.floats(0.03, 0.07))
def test_frequencies_do_not_depend_on_where_the_drawing_sits(angle, shift, ay, bx):
    """A rigid motion of the whole drawing changes nothing physical."""
    points = np.array([(0.0, 0.0), (0.01, ay), (bx, 0.05), (0.08, 0.0)])
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    moved = points @ R.T + np.array(shift)
    stiffness = (1.0, 2.0, 3.0, 4.0)
    f0 = prb.modal(prb.build(four_bar(points, stiffness))).frequencies
    f1 = prb.modal(prb.build(four_bar(moved, stiffness))).frequencies
    np.testing.assert_allclose(f1, f0, rtol=1e-8)


def test_actuator_sensor_and_point_mass_by_hand():
    from flexdyn.mechanism.model import Actuator, PointMass, Sensor
    from flexdyn.prb.generators import lever

    arm, k, ka, ma, ca, ms, mp, Jp = 0.02, 10.0, 2e5, 0.004, 3.0, 0.005, 0.02, 1e-6
    base = lever(arm=arm, stiffness=k)
    at = np.array([0.04, 0.01])
    mech = dataclasses.replace(base, actuators=(Actuator("piezo", "input", ka, ma, ca),),
                               sensors=(Sensor("acc", "output", ms),),
                               point_masses=(PointMass("weight", "lever", at, mp, Jp),))
    model = prb.build(mech)
    eq = prb.equivalent(model)
    bare = prb.equivalent(prb.build(base))
    # q = lever rotation; the input moves arm q along y, the output 3 arm q; the point mass at (0.04, 0.01)
    # moves by q e_z x at, |.|^2 = |at|^2.
    assert eq.K_eq == pytest.approx(k + ka * arm**2, rel=RTOL)
    assert eq.J_eq == pytest.approx(bare.J_eq + ma * arm**2 + ms * (3 * arm) ** 2 + mp * (at @ at) + Jp, rel=RTOL)
    assert eq.C_eq == pytest.approx(ca * arm**2, rel=RTOL)
    assert prb.static(model).port_stiffness["input"] == pytest.approx(k / arm**2 + ka, rel=RTOL)


def test_shipped_lever_1_3_by_hand():
    """The four-bar loop ground - lever - input link - guide of the shipped example, worked by hand."""
    from flexdyn.mechanism import load_example

    mech = load_example("lever-1-3")
    eq = prb.equivalent(prb.build(mech))
    D, G, O2 = (mech.hinge(n).at for n in ("drive", "guide-inner", "guide-outer"))
    # Per unit lever rotation theta about the pivot (origin): D moves (-D_y, D_x). The guide turns by psi about
    # O2, so G (level with O2) moves (0, psi (G_x - O2_x)). The input link turns by phi, rigid between D and G.
    phi = -D[1] / (G[1] - D[1])
    psi = (D[0] + phi * (G[0] - D[0])) / (G[0] - O2[0])
    ratios = {"pivot": 1.0, "drive": phi - 1.0, "guide-inner": psi - phi, "guide-outer": -psi}
    for name, ratio in ratios.items():
        assert eq.stiffness_breakdown[f"hinge {name}"]["ratio"] == pytest.approx(ratio, rel=RTOL)
    K = {h.name: prb.build(mech).hinge_stiffness[h.name] for h in mech.hinges}
    assert eq.K_eq == pytest.approx(sum(K[n] * r**2 for n, r in ratios.items()), rel=RTOL)

    def about(body, centre, rate):      # kinetic-energy coefficient of a body turning at `rate` about `centre`
        d = body.centroid - centre
        return (body.inertia + body.mass * (d @ d)) * rate**2

    link = mech.body("input link")
    v = np.array([-D[1], D[0]]) + phi * np.array([-(link.centroid[1] - D[1]), link.centroid[0] - D[0]])
    J_hand = (about(mech.body("lever"), np.zeros(2), 1.0) + link.mass * (v @ v) + link.inertia * phi**2
              + about(mech.body("guide"), O2, psi))
    assert eq.J_eq == pytest.approx(J_hand, rel=RTOL)
    assert eq.port_ratios["output"] / eq.port_ratios["input"] == pytest.approx(3.0, rel=RTOL)


def test_bridge_amplifier_push_pull_gain_is_the_arm_slope():
    """Rigid arms inclined by atan(1.5/11): output / (sum of the input motions) = 11 / 1.5 (first order)."""
    from flexdyn.mechanism import load_example

    model = prb.build(load_example("bridge-amplifier"))
    st = prb.static(model, loads={"push-left": 10.0, "push-right": 10.0})
    d = st.details["displacements"]
    assert d["push-left"] == pytest.approx(d["push-right"], rel=1e-9)       # symmetric
    assert d["output"] / (d["push-left"] + d["push-right"]) == pytest.approx(11 / 1.5, rel=1e-9)
    assert st.load["ports"] == {"push-left": 10.0, "push-right": 10.0}
