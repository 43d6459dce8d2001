"""Throughput and accuracy of the hinge compliance: closed forms and vectorised quadrature.

Run:  .venv/bin/python bench/hinges.py            (about a minute on 2 cores; --quick for 10^3..10^5 only)

Geometries are random: R log-uniform in [0.5, 10] mm, t/R log-uniform in [0.01, 10] (the range the test suite
checks), b 10 mm. Rates are hinges per second, best of three runs. The quadrature error is measured against
scipy.integrate.quad (adaptive, epsrel 1e-13, break point at the neck) on a subsample of every profile type,
for the integrals behind C_thz,Mz (int 1/h^3), C_y,Fy (int s^2/h^3) and C_x,Fx (int 1/h), and against the
closed forms on the whole sweep. Targets: >= 1e7 closed-form hinges/s and >= 1e5 quadrature hinges/s at 1e-10.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.integrate import quad

from flexdyn.hinges import compliance, make_profile, moments, stiffness

E, B, NU = 205e9, 10e-3, 0.3


def best_rate(function, n: int, repeats: int = 3) -> float:
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return n / best


def random_geometry(kind: str, n: int, rng: np.random.Generator) -> dict:
    size = 10 ** rng.uniform(math.log10(0.5e-3), math.log10(10e-3), n)
    ratio = 10 ** rng.uniform(-2, 1, n)
    if kind == "circular":
        return {"R": size, "t": ratio * size}
    if kind == "elliptical":
        return {"a": size * rng.uniform(0.3, 3, n), "c": size, "t": ratio * size}
    if kind == "corner-filleted":
        return {"l": 2 * size / rng.uniform(0.05, 1, n), "r": size, "t": ratio * size}
    # parabolic / hyperbolic: H/t from 1.1 to 10^3
    t = size * 10 ** rng.uniform(-2, 0, n)
    return {"l": 2 * size, "t": t, "H": t * 10 ** rng.uniform(math.log10(1.1), 3, n)}


def scipy_moments(p) -> dict:
    half = float(p.length) / 2
    points = [0.0]
    if p.type == "corner-filleted":
        points += [-(half - float(p.params["r"])), half - float(p.params["r"])]

    def integral(f):
        return quad(f, -half, half, points=points, epsabs=0, epsrel=1e-13, limit=400)[0]

    def h(x):
        return float(p.thickness(x))

    return {"h3_0": integral(lambda x: h(x) ** -3), "h3_2": integral(lambda x: (half - x) ** 2 / h(x) ** 3),
            "h1_0": integral(lambda x: 1 / h(x))}


def quadrature_error(kind: str, samples: int, rng: np.random.Generator) -> float:
    geometry = random_geometry(kind, samples, rng)
    ours = moments(make_profile(kind, **geometry))
    worst = 0.0
    for i in range(samples):
        p = make_profile(kind, **{k: float(v[i]) for k, v in geometry.items()})
        for key, value in scipy_moments(p).items():
            worst = max(worst, abs(float(ours[key][i]) / value - 1))
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="batches up to 10^5 only")
    parser.add_argument("--samples", type=int, default=100, help="scipy-quad comparisons per profile type")
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    sizes = [10**3, 10**4, 10**5] + ([] if args.quick else [10**6])

    print("circular hinges, t/R in [0.01, 10]: hinges per second (best of 3)")
    header = (f"{'batch':>9} | {'K lobontiu':>11} | {'K PW simpl.':>11} | {'C lobontiu':>11} | "
              f"{'C quadrature':>12} | {'+ out-of-plane':>14} | {'max |quad/closed - 1|':>21}")
    print(header)
    print("-" * len(header))
    for n in sizes:
        p = make_profile("circular", **random_geometry("circular", n, rng))
        k_lob = best_rate(lambda p=p: stiffness(p, E=E, b=B, model="lobontiu"), n)
        k_pws = best_rate(lambda p=p: stiffness(p, E=E, b=B, model="paros-weisbord-simplified"), n)
        c_lob = best_rate(lambda p=p: compliance(p, E=E, b=B, nu=NU, model="lobontiu"), n)
        c_quad = best_rate(lambda p=p: compliance(p, E=E, b=B, nu=NU), n)
        c_full = best_rate(lambda p=p: compliance(p, E=E, b=B, nu=NU).out_of_plane, n, repeats=1)
        q = compliance(p, E=E, b=B, nu=NU)
        lob = compliance(p, E=E, b=B, nu=NU, model="lobontiu")
        error = max(np.max(np.abs(getattr(q, name) / getattr(lob, name) - 1))
                    for name in ("C_thz_Mz", "C_thz_Fy", "C_y_Fy", "C_x_Fx"))
        print(f"{n:>9.0e} | {k_lob:>11.3g} | {k_pws:>11.3g} | {c_lob:>11.3g} | {c_quad:>12.3g} | "
              f"{c_full:>14.3g} | {error:>21.2e}")
    print("K = stiffness() (angular term only); C = compliance() (4 in-plane terms); "
          "'+ out-of-plane' adds the 4 out-of-plane terms incl. torsion")

    print()
    print(f"quadrature against scipy.integrate.quad ({args.samples} random geometries per type), "
          "and in-plane quadrature throughput at 10^5")
    header = f"{'profile':>16} | {'max rel. error':>14} | {'hinges/s':>9}"
    print(header)
    print("-" * len(header))
    for kind in ("circular", "elliptical", "corner-filleted", "parabolic", "hyperbolic"):
        error = quadrature_error(kind, args.samples, rng)
        p = make_profile(kind, **random_geometry(kind, 10**5, rng))
        rate = best_rate(lambda p=p: compliance(p, E=E, b=B, nu=NU), 10**5)
        print(f"{kind:>16} | {error:>14.2e} | {rate:>9.3g}")


if __name__ == "__main__":
    main()
