"""Phase and amplitude error of time integrators against the exact free decay (the paper's lumped model).

For the seed paper's lumped model (K_eq = 417.14 N m/rad, J_eq = 1.83e-3 kg m^2, 75.99 Hz) at zeta_1 = 0.0088,
over 2 s (152 periods): the time error of the velocity peaks at periods 32 and the last one, as a fraction of
the damped period, the velocity error there, the drift per period, the steps and the run time.

    .venv/bin/python bench/compare_integrators.py
"""

import time

import numpy as np

from flexdyn.compare import Integrator, compare_free_decay, modal_damping_matrix

M, K = np.array([[1.83e-3]]), np.array([[417.14]])
ZETA, DURATION = 0.0088, 2.0
C = modal_damping_matrix(M, K, ZETA)

INTEGRATORS = [
    Integrator("DOP853", rtol=1e-12, atol=1e-14),
    Integrator("DOP853", rtol=1e-9, atol=1e-11),
    Integrator("RK45", rtol=1e-6, atol=1e-8),
    Integrator("Radau", rtol=1e-8, atol=1e-10),
    Integrator("LSODA", rtol=1e-10, atol=1e-12),
    Integrator("newmark", step=1e-4),
    Integrator("newmark", step=1e-3),
    Integrator("rk4", step=1e-4),
    Integrator("rk4", step=1e-3),
]


def main() -> None:
    print(f"lumped model 75.99 Hz, zeta {ZETA}, {DURATION} s free decay from rest (y0 = -0.1 mm)")
    print(f"{'integrator':44s} {'steps':>7s} {'time (s)':>9s} {'dt/T_d @32':>11s} {'dv/v @32':>10s} "
          f"{'dt/T_d last':>11s} {'dv/v last':>10s} {'drift/period':>12s}")
    for integrator in INTEGRATORS:
        start = time.perf_counter()
        result = compare_free_decay(M, C, K, [-1e-4], [0.0], [1.0], DURATION, integrator)
        elapsed = time.perf_counter() - start
        rows = {r["period"]: r for r in result.rows()}
        last = rows[result.count]
        steps = result.numerical.method.split("(")[-1].split(" steps")[0]
        print(f"{integrator.label:44s} {steps:>7s} {elapsed:9.2f} {rows[32]['time_error']:11.2e} "
              f"{rows[32]['velocity_error']:10.2e} {last['time_error']:11.2e} {last['velocity_error']:10.2e} "
              f"{result.drift():12.2e}   (last = period {result.count})")


if __name__ == "__main__":
    main()
