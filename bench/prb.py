"""Benchmark of the PRB engine: assembly + modal analysis vs size, 10^6-sample exact response, and Exudyn.

Run: ``.venv/bin/python bench/prb.py`` (add ``--quick`` for a shorter run). Exudyn (the optional ``bench``
extra, ``pip install exudyn``) is the reference multibody code: the same single-hinge model (rigid body,
revolute joint, torsional spring-damper) is built in both, and the table gives the frequency and damping from
Exudyn's eigen solver, the error of its generalized-alpha integration against flexdyn's exact response, and the
time ratio. Without Exudyn the script says so and skips that part.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

# One BLAS thread: the matrices are small, and on a shared 2-core machine threaded BLAS oversubscribes the
# cores (a 90 x 90 SVD took 20x longer with the default threads here).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from flexdyn import prb
from flexdyn.materials import material
from flexdyn.mechanism.model import Body, Damping, Hinge, Mechanism, Port
from flexdyn.prb import Excitation
from flexdyn.prb.generators import chain, lever_amplifier, serial_parallelograms

K, J, ZETA = 417.14, 1.83e-3, 0.0088          # the seed paper's lumped hinge (paper-numbers.md)
MASS, ARM = 0.3, 0.05                          # a body of 0.3 kg with its centre 50 mm from the hinge
PORT = 0.1                                     # read the motion 100 mm from the hinge


def best_of(function, repeat: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), result


def sizes_table(quick: bool) -> None:
    print("\n## Assembly + modal analysis (best of 3), PRB hinge model")
    print(f"{'mechanism':<32}{'bodies':>7}{'hinges':>7}{'DOF':>5}{'build (ms)':>12}{'modal (ms)':>12}"
          f"{'f1 (Hz)':>11}")
    cases = [("chain", n) for n in ((1, 10, 30, 100) if not quick else (1, 10, 30))]
    cases += [("serial parallelograms", s) for s in ((1, 3, 10, 33) if not quick else (1, 3, 10))]
    for kind, n in cases:
        mech = chain(n) if kind == "chain" else serial_parallelograms(n)
        t_build, model = best_of(lambda mech=mech: prb.build(mech), 3)
        t_modal, modes = best_of(lambda model=model: prb.modal(model), 3)
        print(f"{mech.name:<32}{len(mech.moving_bodies):>7}{len(mech.hinges):>7}{model.dof:>5}"
              f"{1e3 * t_build:>12.2f}{1e3 * t_modal:>12.2f}{modes.frequencies[0]:>11.4g}")


def single_hinge(damping_in_hinge: bool = True) -> Mechanism:
    """One body on one hinge at the origin: J about the hinge = 1.83e-3 kg m^2, k = 417.14 N m/rad."""
    c = 2 * ZETA * np.sqrt(K * J)
    body = Body("body", False, MASS, np.array([ARM, 0.0]), J - MASS * ARM**2)
    ground = Body("ground", True, 1.0, np.array([-0.01, 0.0]), 1e-4)
    hinge = Hinge("H", ("ground", "body"), np.zeros(2), 0.0, None, stiffness=K,
                  damping=c if damping_in_hinge else 0.0)
    port = Port("tip", "body", np.array([PORT, 0.0]), np.array([0.0, 1.0]))
    return Mechanism("single hinge", "bench", material("AISI 1045"), 0.01, bodies=(ground, body),
                     hinges=(hinge,), ports=(port,))


def response_table() -> None:
    print("\n## Exact response, 10^6 output samples (best of 3)")
    print(f"{'model':<36}{'DOF':>5}{'excitation':>34}{'time (s)':>10}{'us/sample':>11}")
    t = np.linspace(0.0, 2.0, 1_000_000)
    single = prb.build(single_hinge())
    multi = prb.build(dataclasses.replace(serial_parallelograms(3), damping=Damping(modal=(0.01,))))
    cases = [
        (single, "single hinge (76 Hz)", Excitation("pulse", "tip", 10.0, duration=2e-3)),
        (single, "single hinge (76 Hz)", Excitation("harmonic", "tip", 1.0, frequency=60.0)),
        (single, "single hinge (76 Hz)", Excitation("signal", "tip", samples=(t[:200_001],
                                                     np.sin(2 * np.pi * 40 * t[:200_001])))),
        (multi, "3 serial parallelograms", Excitation("pulse", "top", 1.0, duration=2e-3)),
    ]
    for model, label, excitation in cases:
        elapsed, _ = best_of(lambda m=model, e=excitation: prb.response(m, [e], t), 3)
        print(f"{label:<36}{model.dof:>5}{excitation.describe()[:33]:>34}{elapsed:>10.3f}"
              f"{1e6 * elapsed / len(t):>11.3f}")


def _last_zero_crossing(t: np.ndarray, y: np.ndarray) -> float:
    """Time of the last sign change of y, linearly interpolated between the two samples around it."""
    k = int(np.nonzero(np.diff(np.signbit(y)))[0][-1])
    return float(t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k]))


def nonlinear_table() -> None:
    print("\n## Large-rotation PRB simulation (solve_ivp DOP853, rtol 1e-10), 1001 output samples")
    print(f"{'model':<36}{'DOF':>5}{'periods':>9}{'time (s)':>10}{'gap to linear':>15}")
    amplifier = prb.build(dataclasses.replace(lever_amplifier(sensor_mass=0.005), damping=Damping(modal=(0.01,))))
    for model, label, port in ((prb.build(single_hinge()), "single hinge (76 Hz)", "tip"),
                               (amplifier, "lever amplifier, 5 links, 7 hinges", "output")):
        f1 = prb.modal(model).frequencies[0]
        t = np.linspace(0.0, 10 / f1, 1001)
        excitation = Excitation("initial-velocity", port, 1e-4)
        elapsed, nonlinear = best_of(lambda m=model, t=t, e=excitation: prb.simulate_nonlinear(m, [e], t), 1)
        linear = prb.response(model, [excitation], t)
        gap = np.abs(nonlinear.displacement[port] - linear.displacement[port]).max() / np.abs(
            linear.displacement[port]).max()
        print(f"{label:<36}{model.dof:>5}{10:>9}{elapsed:>10.3f}{gap:>15.2e}")


def exudyn_table() -> None:
    print("\n## Exudyn reference: the same single-hinge model (rigid body, revolute joint, torsional "
          "spring-damper)")
    try:
        import exudyn as exu
        from exudyn.itemInterface import (
            MarkerBodyPosition,
            MarkerNodeCoordinate,
            NodePointGround,
            NodeRigidBody2D,
            ObjectConnectorCoordinateSpringDamper,
            ObjectGround,
            ObjectJointRevolute2D,
            ObjectRigidBody2D,
            SensorNode,
        )
    except ImportError:
        print("EXUDYN IS MISSING: install the optional bench extra (pip install exudyn) to compare; skipped.")
        return
    model = prb.build(single_hinge())
    modes = prb.modal(model)
    omega0 = 1e-3                                   # initial angular velocity, rad/s (tiny: linear regime)

    def build():
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        ground = mbs.AddObject(ObjectGround())
        ground_node = mbs.AddNode(NodePointGround())
        node = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[ARM, 0, 0],
                                           initialVelocities=[0, omega0 * ARM, omega0]))
        body = mbs.AddObject(ObjectRigidBody2D(mass=MASS, inertia=J - MASS * ARM**2, nodeNumber=node))
        on_body = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[-ARM, 0, 0]))
        on_ground = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0, 0, 0]))
        mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[on_ground, on_body]))
        rotation = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=2))
        fixed = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))
        mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[fixed, rotation], stiffness=K,
                                                            damping=2 * ZETA * np.sqrt(K * J)))
        sensor = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True,
                                          outputVariableType=exu.OutputVariableType.Rotation))
        mbs.Assemble()
        return mbs, sensor

    mbs, sensor = build()
    lam = exu.solver.ComputeODE2Eigenvalues(mbs, computeComplexEigenvalues=True, useAbsoluteValues=False)[0]
    lam = lam[np.argmax(np.imag(lam))]
    f_exu, zeta_exu = abs(lam) / (2 * np.pi), -lam.real / abs(lam)
    print(f"{'':<34}{'flexdyn':>14}{'Exudyn eigen':>16}{'rel. diff':>12}")
    print(f"{'natural frequency (Hz)':<34}{modes.frequencies[0]:>14.7f}{f_exu:>16.7f}"
          f"{(f_exu - modes.frequencies[0]) / modes.frequencies[0]:>12.2e}")
    print(f"{'damping ratio':<34}{modes.damping_ratios[0]:>14.7f}{zeta_exu:>16.7f}"
          f"{(zeta_exu - modes.damping_ratios[0]) / modes.damping_ratios[0]:>12.2e}")

    print(f"\n{'time step h (s)':<18}{'end (s)':>8}{'samples':>9}{'Exudyn (s)':>12}{'flexdyn (s)':>13}"
          f"{'ratio':>8}{'max err / peak':>16}{'phase err at end':>18}")
    for h, end in ((1e-4, 1.0), (1e-4, 2.0), (2e-5, 2.0)):
        steps = round(end / h)
        mbs, sensor = build()
        settings = exu.SimulationSettings()
        settings.timeIntegration.numberOfSteps = steps
        settings.timeIntegration.endTime = end
        settings.timeIntegration.verboseMode = 0
        settings.solution.file.write = False
        settings.solution.sensors.writePeriod = h
        start = time.perf_counter()
        mbs.SolveDynamic(settings)
        t_exu = time.perf_counter() - start
        data = mbs.GetSensorStoredData(sensor)
        t = data[:, 0]
        phi_exu = data[:, 3]
        t_ours, r = best_of(lambda t=t: prb.response(model, [Excitation("initial-velocity", "tip",
                                                                         omega0 * PORT)], t), 3)
        phi = r.displacement["tip"] / PORT
        err = np.abs(phi_exu - phi).max() / np.abs(phi).max()
        # Phase error at the end: the shift of the last zero crossing, in periods.
        period = 1 / modes.damped_frequencies[0]
        phase = (_last_zero_crossing(t, phi_exu) - _last_zero_crossing(t, phi)) / period
        print(f"{h:<18.0e}{end:>8.1f}{len(t):>9d}{t_exu:>12.4f}{t_ours:>13.4f}{t_exu / t_ours:>8.2f}"
              f"{err:>16.2e}{phase:>18.2e}")
    print("(flexdyn: exact modal superposition, no time step; Exudyn: its default generalized-alpha integrator; "
          "phase error: shift of the last zero crossing, in periods)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes")
    args = parser.parse_args()
    print(f"# flexdyn PRB benchmark (OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']})")
    sizes_table(args.quick)
    response_table()
    nonlinear_table()
    exudyn_table()


if __name__ == "__main__":
    main()
